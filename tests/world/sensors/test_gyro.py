"""The yaw-rate gyro: white noise, scale-factor error, turn-on bias and bias random walk.

Model: measured = scale * true_rate + bias + noise_std * w, where scale = 1 + scale_error_std
* z, bias starts at turn_on_bias_std * z' and walks by bias_walk * sqrt(dt) * w' before each
reading. Tolerances are ~4 standard errors of the estimator (fixed seeds, so deterministic):
a standard deviation estimated from n independent samples has relative standard error
1/sqrt(2n), a mean has standard error sigma/sqrt(n), a variance 2/sqrt(2n) relative.
"""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cosim.messages import GyroReading
from cosim.world.sensors.gyro import Gyro, GyroParams

DT_S = 1.0 / 30.0
N_SIGMA = 4.0


def _gyro(params: GyroParams, seed: int, dt_s: float = DT_S) -> Gyro:
    return Gyro(params, dt_s, np.random.default_rng(seed))


def _rel_std_of_std(n: int) -> float:
    """Relative standard error of a standard deviation estimated from n Gaussian samples."""
    return 1.0 / math.sqrt(2.0 * n)


def test_all_errors_zero_gives_the_true_rate_exactly() -> None:
    params = GyroParams(turn_on_bias_std_radps=0.0, bias_walk_radps_per_sqrt_s=0.0,
                        noise_std_radps=0.0, scale_error_std=0.0, stuck_s=())
    gyro = _gyro(params, seed=3)
    for k, rate in enumerate([0.0, 1e-6, -0.37, 0.5, math.pi, -12.0]):
        reading = gyro.read(k * DT_S, rate)
        assert isinstance(reading, GyroReading)
        assert reading.t_s == k * DT_S
        assert reading.rate_radps == rate


@settings(max_examples=50, deadline=None)
@given(rate=st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False),
       seed=st.integers(0, 2**32 - 1))
def test_all_errors_zero_exact_for_any_rate(rate: float, seed: int) -> None:
    params = GyroParams(0.0, 0.0, 0.0, 0.0, stuck_s=())
    assert _gyro(params, seed).read(1.0, rate).rate_radps == rate


def test_reading_is_scale_times_rate_plus_bias_without_noise() -> None:
    # no noise and no walk: the reading is exactly scale * rate + bias (both drawn at turn-on)
    params = GyroParams(turn_on_bias_std_radps=math.radians(2.0), bias_walk_radps_per_sqrt_s=0.0,
                        noise_std_radps=0.0, scale_error_std=0.01, stuck_s=())
    for seed in range(5):
        gyro = _gyro(params, seed)
        assert gyro.bias_radps != 0.0 and gyro.scale != 1.0
        for rate in (-0.8, 0.0, 0.3, 1.2):
            expected = gyro.scale * rate + gyro.bias_radps
            assert math.isclose(gyro.read(0.0, rate).rate_radps, expected, rel_tol=1e-12,
                                abs_tol=1e-15)


def test_white_noise_std_at_zero_rate() -> None:
    noise = math.radians(0.1)
    params = GyroParams(turn_on_bias_std_radps=0.0, bias_walk_radps_per_sqrt_s=0.0,
                        noise_std_radps=noise, scale_error_std=0.005, stuck_s=())
    gyro = _gyro(params, seed=11)
    n = 20_000
    r = np.array([gyro.read(k * DT_S, 0.0).rate_radps for k in range(n)])
    # n = 20000 -> relative standard error 0.5 %, tolerance 2 %
    assert abs(r.std(ddof=1) / noise - 1.0) < N_SIGMA * _rel_std_of_std(n)
    assert abs(r.mean()) < N_SIGMA * noise / math.sqrt(n)
    # white: successive readings uncorrelated (standard error 1/sqrt(n))
    lag1 = np.corrcoef(r[:-1], r[1:])[0, 1]
    assert abs(lag1) < N_SIGMA / math.sqrt(n)


def test_scale_factor_error_over_many_gyros() -> None:
    scale_std = 0.005
    params = GyroParams(turn_on_bias_std_radps=math.radians(1.0),
                        bias_walk_radps_per_sqrt_s=0.0, noise_std_radps=0.0,
                        scale_error_std=scale_std, stuck_s=())
    n = 4000
    rate = 0.5
    errors = np.empty(n)
    for seed in range(n):
        gyro = _gyro(params, seed)
        # bias cancels in the difference; with no walk and no noise this is exact
        at_zero = gyro.read(0.0, 0.0).rate_radps
        at_rate = gyro.read(DT_S, rate).rate_radps
        errors[seed] = (at_rate - at_zero) / rate - 1.0
    # n = 4000 gyros -> relative standard error 1.1 %, tolerance 4.5 %
    assert abs(errors.std(ddof=1) / scale_std - 1.0) < N_SIGMA * _rel_std_of_std(n)
    assert abs(errors.mean()) < N_SIGMA * scale_std / math.sqrt(n)


def test_turn_on_bias_over_many_gyros() -> None:
    bias_std = math.radians(1.0)
    params = GyroParams(turn_on_bias_std_radps=bias_std, bias_walk_radps_per_sqrt_s=0.0,
                        noise_std_radps=0.0, scale_error_std=0.005, stuck_s=())
    n = 4000
    biases = np.array([_gyro(params, seed).read(0.0, 0.0).rate_radps for seed in range(n)])
    assert abs(biases.std(ddof=1) / bias_std - 1.0) < N_SIGMA * _rel_std_of_std(n)
    assert abs(biases.mean()) < N_SIGMA * bias_std / math.sqrt(n)  # 0.063 sigma


def test_bias_random_walk_variance_grows_linearly_over_many_gyros() -> None:
    walk = math.radians(0.05)
    dt = 0.1
    params = GyroParams(turn_on_bias_std_radps=0.0, bias_walk_radps_per_sqrt_s=walk,
                        noise_std_radps=0.0, scale_error_std=0.0, stuck_s=())
    checkpoints = {10: 1.0, 30: 3.0, 60: 6.0}  # reading count -> elapsed time [s]
    n = 3000
    bias = np.empty((n, len(checkpoints)))
    for seed in range(n):
        gyro = _gyro(params, seed, dt_s=dt)
        col = 0
        for k in range(1, max(checkpoints) + 1):
            value = gyro.read(k * dt, 0.0).rate_radps  # = bias exactly (no noise, rate 0)
            if k in checkpoints:
                assert value == gyro.bias_radps
                bias[seed, col] = value
                col += 1
    # variance of a zero-mean sample of n = 3000: relative standard error sqrt(2/n) = 2.6 %
    tol = N_SIGMA * math.sqrt(2.0 / n)
    for col, t in enumerate(checkpoints.values()):
        var = float(np.mean(bias[:, col] ** 2))
        assert abs(var / (walk**2 * t) - 1.0) < tol, (t, var)
    # independent increments: var(b(6 s) - b(3 s)) = walk^2 * 3 s
    inc = bias[:, 2] - bias[:, 1]
    assert abs(float(np.mean(inc**2)) / (walk**2 * 3.0) - 1.0) < tol


def test_bias_walk_increment_std_scales_with_sqrt_dt() -> None:
    # the walk intensity is per sqrt(second): the per-read increment is walk * sqrt(dt)
    walk = math.radians(0.005)
    params = GyroParams(turn_on_bias_std_radps=math.radians(1.0),
                        bias_walk_radps_per_sqrt_s=walk, noise_std_radps=math.radians(0.1),
                        scale_error_std=0.005, stuck_s=())
    n = 20_000
    for dt in (1.0 / 30.0, 0.1):
        gyro = _gyro(params, seed=5, dt_s=dt)
        b = np.empty(n + 1)
        b[0] = gyro.bias_radps
        for k in range(n):
            gyro.read(k * dt, 0.2)
            b[k + 1] = gyro.bias_radps
        inc = np.diff(b)
        assert abs(inc.std(ddof=1) / (walk * math.sqrt(dt)) - 1.0) < (
            N_SIGMA * _rel_std_of_std(n))
