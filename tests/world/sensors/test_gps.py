"""The GPS receiver: Gauss-Markov correlated error, white noise, course, latency, outages.

Model: b_k = phi b_{k-1} + sqrt(1 - phi^2) sigma_b w_k per axis with phi = exp(-T / tau),
fix = true + b_k + noise_std * v_k. For a stationary AR(1) series of n samples (used below to
size tolerances at ~4 standard errors; seeds are fixed so the tests are deterministic):
  * sample std:         relative std error sqrt((1 + phi^2) / (2 n (1 - phi^2)))
  * lag-1 correlation:  std error sqrt((1 - phi^2) / n)
  * lag-k correlation:  Bartlett, var = ((1 + phi^2)(1 - phi^2k) / (1 - phi^2) - 2 k phi^2k) / n
"""

import math
from functools import cache

import numpy as np
import pytest

from cosim.messages import GpsFix
from cosim.world.sensors.gps import Gps, GpsParams
from tests import specs

N_SIGMA = 4.0
N_SERIES = 100_000
"""Fixes per long series (per axis; both axes are pooled, so 2 * N_SERIES samples)."""

QUIET = specs.gps(bias_std_m=0.1, bias_time_constant_s=60.0, noise_std_m=0.05,
                  course_min_distance_m=1.0)
"""A receiver with small errors (per-axis difference of successive fixes ~0.07 m)."""


def _gps(params: GpsParams, seed: int) -> Gps:
    return Gps(params, np.random.default_rng(seed))


@cache
def _series(tau_s: float) -> tuple[np.ndarray, np.ndarray]:
    """A long standing series: (correlated error b_k, white part fix - true - b_k), (n, 2)."""
    params = specs.gps(bias_std_m=2.5, bias_time_constant_s=tau_s, noise_std_m=0.4)
    gps = _gps(params, seed=int(tau_s))
    bias = np.empty((N_SERIES, 2))
    white = np.empty((N_SERIES, 2))
    x, y = 100.0, -50.0
    for k in range(N_SERIES):
        t = float(k)
        gps.measure(t, x, y)
        (fix,) = gps.deliver(t)
        bias[k] = gps.error_m
        white[k] = (fix.x_m - x - bias[k, 0], fix.y_m - y - bias[k, 1])
    return bias, white


def _autocorr(b: np.ndarray, lag: int) -> float:
    """Zero-mean autocorrelation of each column at `lag`, pooled over the columns."""
    return float(np.sum(b[:-lag] * b[lag:]) / np.sum(b[:-lag] ** 2))


def _wrap(a: np.ndarray) -> np.ndarray:
    return np.arctan2(np.sin(a), np.cos(a))


@pytest.mark.parametrize("tau_s", [30.0, 60.0])
def test_correlated_error_stationary_std(tau_s: float) -> None:
    bias, _ = _series(tau_s)
    n = bias.size
    phi = math.exp(-1.0 / tau_s)
    rel_se = math.sqrt((1 + phi**2) / (2 * n * (1 - phi**2)))  # 0.9 % (30 s), 1.2 % (60 s)
    std = math.sqrt(float(np.mean(bias**2)))
    assert abs(std / 2.5 - 1.0) < N_SIGMA * rel_se
    for axis in range(2):  # each axis on its own, n / 2 samples
        std_axis = math.sqrt(float(np.mean(bias[:, axis] ** 2)))
        assert abs(std_axis / 2.5 - 1.0) < N_SIGMA * rel_se * math.sqrt(2)
    # mean ~0: variance of the mean of an AR(1) series is sigma^2 (1 + phi) / (n (1 - phi))
    se_mean = 2.5 * math.sqrt((1 + phi) / (n * (1 - phi)))
    assert abs(float(bias.mean())) < N_SIGMA * se_mean
    # the two axes are independent
    assert abs(float(np.corrcoef(bias[:, 0], bias[:, 1])[0, 1])) < N_SIGMA * math.sqrt(
        (1 + phi**2) / (1 - phi**2) / bias.shape[0])


@pytest.mark.parametrize("tau_s", [30.0, 60.0])
def test_correlation_time_recovered_from_lag_one(tau_s: float) -> None:
    bias, _ = _series(tau_s)
    n = bias.size
    phi = math.exp(-1.0 / tau_s)
    rho1 = _autocorr(bias, 1)
    assert abs(rho1 - phi) < N_SIGMA * math.sqrt((1 - phi**2) / n)
    tau_hat = -1.0 / math.log(rho1)
    # d tau / d rho = tau^2 / rho: 4 sigma is 7 % (30 s) and 10 % (60 s)
    tau_se = tau_s**2 / phi * math.sqrt((1 - phi**2) / n)
    assert abs(tau_hat - tau_s) < N_SIGMA * tau_se, tau_hat


@pytest.mark.parametrize("tau_s", [30.0, 60.0])
def test_autocorrelation_at_lag_tau_is_exp_minus_one(tau_s: float) -> None:
    bias, _ = _series(tau_s)
    n = bias.size
    lag = round(tau_s)
    phi = math.exp(-1.0 / tau_s)
    p2k = phi ** (2 * lag)
    var = ((1 + phi**2) * (1 - p2k) / (1 - phi**2) - 2 * lag * p2k) / n
    rho = _autocorr(bias, lag)
    assert abs(rho - math.exp(-1.0)) < N_SIGMA * math.sqrt(var), rho  # +-0.04 / +-0.05
    # converted to a correlation time: tau = -lag / ln(rho), d tau / d rho = e * lag at e^-1
    tau_hat = -lag / math.log(rho)
    assert abs(tau_hat - tau_s) < N_SIGMA * math.e * lag * math.sqrt(var), tau_hat


@pytest.mark.parametrize("tau_s", [30.0, 60.0])
def test_white_part_of_the_error(tau_s: float) -> None:
    bias, white = _series(tau_s)
    n = white.size
    # fix - true - error_m is the white noise alone: std 0.4 m, rel std error 1/sqrt(2n) = 0.16 %
    assert abs(float(white.std(ddof=1)) / 0.4 - 1.0) < N_SIGMA / math.sqrt(2 * n)
    assert abs(float(white.mean())) < N_SIGMA * 0.4 / math.sqrt(n)
    # white in time and independent of the correlated part (std errors 1/sqrt(n))
    assert abs(_autocorr(white, 1)) < N_SIGMA / math.sqrt(n)
    cross = float(np.sum(white * bias) / math.sqrt(np.sum(white**2) * np.sum(bias**2)))
    assert abs(cross) < N_SIGMA / math.sqrt(n)


def test_no_fix_during_an_outage_window() -> None:
    params = specs.gps(bias_std_m=1.0, noise_std_m=0.2,
                       outages=[{"start_s": 5.0, "end_s": 8.0},
                                {"start_s": 20.0, "end_s": 21.5}])
    assert params.outages_s == ((5.0, 8.0), (20.0, 21.5))
    gps = _gps(params, seed=1)
    got: list[GpsFix] = []
    for k in range(30):
        gps.measure(float(k), 3.0, 4.0)
        got += gps.deliver(float(k))
    times = [f.t_s for f in got]
    # windows are [start, end): 5, 6, 7 and 20, 21 are missing, 8 and 22 are back
    assert times == [float(k) for k in range(30) if not (5 <= k < 8 or 20 <= k < 21.5)]


def test_no_fix_inside_an_outage_zone() -> None:
    # driving east at 2 m/s through a disc of radius 6 m centred on (20, 0): inside for
    # x = 14 .. 26 m (t = 7 .. 13 s, the boundary x = 14 and 26 m counts as inside)
    params = specs.gps(bias_std_m=0.1, noise_std_m=0.05, course_min_distance_m=1.0,
                       outage_zones=[{"x_m": 20.0, "y_m": 0.0, "radius_m": 6.0}])
    gps = _gps(params, seed=2)
    got: list[GpsFix] = []
    for k in range(25):
        gps.measure(float(k), 2.0 * k, 0.0)
        got += gps.deliver(float(k))
    times = [f.t_s for f in got]
    assert times == [float(k) for k in range(25) if not 7 <= k <= 13]
    # first fix after the zone has no previous fix to compute a course from
    after = next(f for f in got if f.t_s == 14.0)
    assert after.course_rad is None
    assert got[got.index(after) + 1].course_rad is not None


def test_outage_does_not_disturb_the_error_process() -> None:
    # the error keeps evolving during an outage: fixes after it are those of an unbroken run
    base = specs.gps(bias_std_m=2.5, noise_std_m=0.4)
    broken = specs.gps(bias_std_m=2.5, noise_std_m=0.4,
                       outages=[{"start_s": 10.0, "end_s": 20.0}])
    a, b = _gps(base, seed=7), _gps(broken, seed=7)
    fa: dict[float, GpsFix] = {}
    fb: dict[float, GpsFix] = {}
    for k in range(40):
        t = float(k)
        a.measure(t, 2.0 * k, 0.0)
        b.measure(t, 2.0 * k, 0.0)
        fa.update((f.t_s, f) for f in a.deliver(t))
        fb.update((f.t_s, f) for f in b.deliver(t))
        assert a.error_m == b.error_m
    assert set(fb) == set(fa) - {float(k) for k in range(10, 20)}
    for t, fix in fb.items():
        assert (fix.x_m, fix.y_m) == (fa[t].x_m, fa[t].y_m)
        if t != 20.0:
            assert fix.course_rad == fa[t].course_rad
    assert fb[20.0].course_rad is None


def test_course_is_none_for_a_standing_receiver() -> None:
    # per-axis difference of successive fixes: s^2 = 2 noise^2 + 2 sigma_b^2 (1 - phi)
    # = 0.0053 m^2; P(|d| >= 1 m) = exp(-1 / (2 s^2)) ~ 1e-41
    gps = _gps(QUIET, seed=3)
    got: list[GpsFix] = []
    for k in range(1000):
        gps.measure(float(k), 12.0, 34.0)
        got += gps.deliver(float(k))
    assert len(got) == 1000
    assert all(f.course_rad is None for f in got)


def _standing_course_rate(params: GpsParams, n: int, seed: int) -> float:
    gps = _gps(params, seed)
    with_course = 0
    for k in range(n):
        gps.measure(float(k), 0.0, 0.0)
        with_course += sum(f.course_rad is not None for f in gps.deliver(float(k)))
    return with_course / (n - 1)


def test_standing_receiver_spurious_course_rate_matches_the_model() -> None:
    # characterisation with the shipped error figures (2.5 m, 60 s, 0.4 m, 1 m threshold):
    # s^2 = 2 * 0.4^2 + 2 * 2.5^2 * (1 - exp(-1/60)) = 0.527 m^2, so a standing receiver
    # reports a (meaningless) course on P = exp(-1 / (2 s^2)) = 38.7 % of its fixes
    params = specs.gps(bias_std_m=2.5, bias_time_constant_s=60.0, noise_std_m=0.4,
                       course_min_distance_m=1.0)
    assert params.period_s == 1.0
    s2 = 2 * 0.4**2 + 2 * 2.5**2 * (1 - math.exp(-1 / 60))
    p = math.exp(-1.0 / (2 * s2))
    n = 10_000
    # binomial std error, inflated by 1.5 for the correlation of successive differences
    se = math.sqrt(1.5 * p * (1 - p) / n)
    assert abs(_standing_course_rate(params, n, seed=4) - p) < N_SIGMA * se


def test_course_is_none_for_a_standing_receiver_with_default_params() -> None:
    # default 3 m threshold: exp(-9 / (2 * 0.527)) = 0.02 % of standing fixes
    assert _standing_course_rate(specs.gps(), 3000, seed=5) < 0.002


@pytest.mark.parametrize(("speed_mps", "heading_rad"), [(3.0, 0.7), (6.0, -2.5), (10.0, 3.1)])
def test_course_is_the_direction_of_travel(speed_mps: float, heading_rad: float) -> None:
    gps = _gps(QUIET, seed=int(10 * speed_mps))
    n = 1000
    courses = np.empty(n)
    for k in range(n):
        d = speed_mps * k
        gps.measure(float(k), 500.0 + d * math.cos(heading_rad), d * math.sin(heading_rad))
        (fix,) = gps.deliver(float(k))
        if k == 0:
            assert fix.course_rad is None
            courses[k] = heading_rad
        else:
            assert fix.course_rad is not None
            courses[k] = fix.course_rad
    err = _wrap(courses[1:] - heading_rad)
    # cross-track difference of successive fixes: s = sqrt(2 * 0.05^2 + 2 * 0.1^2 (1 - phi))
    s = math.sqrt(2 * 0.05**2 + 2 * 0.1**2 * (1 - math.exp(-1 / 60)))
    sigma = s / speed_mps  # course error std [rad]: 0.024 (3 m/s) .. 0.0073 (10 m/s)
    m = err.size
    assert float(np.max(np.abs(err))) < 6 * sigma
    assert abs(float(err.mean())) < N_SIGMA * sigma / math.sqrt(m)
    # successive course errors share a fix (lag-1 correlation -0.5): var inflation 1.5
    assert abs(float(err.std(ddof=1)) / sigma - 1.0) < N_SIGMA * math.sqrt(1.5 / (2 * m))


def test_latency_delays_delivery_and_keeps_the_measurement_time() -> None:
    latency = 0.35
    lagging = _gps(specs.gps(latency_s=latency), seed=8)
    prompt = _gps(specs.gps(latency_s=0.0), seed=8)
    dt = 1.0 / 30.0
    delivered: list[tuple[float, GpsFix]] = []
    reference: list[GpsFix] = []
    for tick in range(30 * 9 + 11):  # last tick 9.333 s
        t = tick * dt
        if tick % 30 == 0:
            lagging.measure(t, 1.0 * t, 0.0)
            prompt.measure(t, 1.0 * t, 0.0)
        delivered += [(t, f) for f in lagging.deliver(t)]
        reference += prompt.deliver(t)
    # the last fix (t = 9 s) is still pending at 9.33 s; all others arrived
    assert [f for _, f in delivered] == reference[:-1]
    assert reference[-1].t_s == pytest.approx(9.0)
    for t_deliver, fix in delivered:
        # delivered on the first tick at or after t + latency
        assert fix.t_s + latency - 1e-9 <= t_deliver < fix.t_s + latency + dt
    assert lagging.deliver(100.0) == reference[-1:]


def test_latency_exact_boundary() -> None:
    gps = _gps(specs.gps(latency_s=0.5), seed=9)
    gps.measure(3.0, 1.0, 2.0)
    assert gps.deliver(3.0) == []
    assert gps.deliver(3.499) == []
    (fix,) = gps.deliver(3.5)
    assert fix.t_s == 3.0
    assert gps.deliver(10.0) == []


def _run(params: GpsParams, seed: int, n: int = 50) -> list[GpsFix]:
    gps = _gps(params, seed)
    out: list[GpsFix] = []
    for k in range(n):
        gps.measure(float(k), 4.0 * k, 1.0 * k)
        out += gps.deliver(float(k))
    return out


def test_same_seed_same_fixes_different_seed_different() -> None:
    params = specs.gps()
    a, b, c = _run(params, 21), _run(params, 21), _run(params, 22)
    assert a == b
    assert len(a) == len(c) == 50
    assert all(fa.x_m != fc.x_m and fa.y_m != fc.y_m for fa, fc in zip(a, c, strict=True))
