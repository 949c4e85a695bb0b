"""The error-state pose filter: prediction (eq. 2-3, 7), its Jacobians, and its states."""

import math

import numpy as np
import pytest

from cosim.onboard.localisation import chi2_gate
from cosim.onboard.pose_filter import (
    BIAS,
    EX,
    GYRO_SCALE,
    OMEGA,
    PSI,
    SCALE,
    FilterModel,
    PoseFilter,
    X,
    Y,
)

DT = 1.0 / 30.0
MODEL = FilterModel(
    wheelbase_m=1.65, steering_noise_rad=math.radians(0.04), turn_noise_fraction=0.01,
    position_noise_m_per_sqrt_m=0.001, odometry_scale_std=0.01,
    gyro_noise_radps=math.radians(0.1), gyro_bias_std_radps=math.radians(1.0),
    gyro_bias_walk_radps_per_sqrt_s=math.radians(0.005), gyro_scale_std=0.005,
    gps_bias_std_m=2.5, gps_bias_time_constant_s=60.0, gps_noise_std_m=0.4)


def started(x: float = 0.0, y: float = 0.0, heading: float = 0.0, std: float = 0.1
            ) -> PoseFilter:
    f = PoseFilter(MODEL, DT)
    f.start(0.0, x, y, heading, std, math.radians(0.5))
    return f


def test_prediction_follows_the_odometric_model_of_eq_2_and_3() -> None:
    f = started(heading=0.3)
    f.predict(DT, 0.2, 0.01)
    # eq. 2 with the heading at mid-increment (no scale error believed yet)
    assert f.pose == pytest.approx((0.2 * math.cos(0.305), 0.2 * math.sin(0.305), 0.31))
    assert f.nominal[OMEGA] == pytest.approx(0.01 / DT)


def test_prediction_grows_the_covariance_across_track_with_heading_uncertainty() -> None:
    f = started(heading=0.0, std=0.01)
    for k in range(300):  # 40 m straight east
        f.predict(k * DT, 0.1333, 0.0)
    P = f.P
    # heading uncertainty (0.5 deg) over 40 m: about 40 * 0.0087 = 0.35 m across track
    assert math.sqrt(P[Y, Y]) == pytest.approx(40.0 * math.radians(0.5), rel=0.15)
    # the odometric scale (1 % prior) over 40 m: 0.4 m along track
    assert math.sqrt(P[X, X]) == pytest.approx(40.0 * 0.01, rel=0.05)
    assert P[Y, PSI] > 0.0  # turned left (psi > 0) means further north


def test_pole_model_jacobian_matches_finite_differences() -> None:
    f = started(3.0, -2.0, 0.7)
    pole = (11.0, 4.0)
    h0, H = f.pole_model(*pole)
    eps = 1e-6
    for k in (X, Y, PSI):
        g = started(3.0, -2.0, 0.7)
        g.nominal[k] += eps
        h1, _ = g.pole_model(*pole)
        assert (h1 - h0) / eps == pytest.approx(H[:, k], abs=1e-5)
    # the pole seen from the vehicle frame: rotate the offset by -heading
    c, s = math.cos(0.7), math.sin(0.7)
    assert h0 == pytest.approx([c * 8.0 + s * 6.0, -s * 8.0 + c * 6.0])


def test_the_gyro_bias_is_learnt_at_standstill() -> None:
    rng = np.random.default_rng(5)
    bias = math.radians(1.3)
    f = started()
    for k in range(150):  # 5 s at 30 Hz, wheels still
        f.predict(k * DT, 0.0, 0.0)
        f.gyro(bias + math.radians(0.1) * rng.standard_normal())
    sigma = math.sqrt(f.P[BIAS, BIAS])
    # the same as a scalar Kalman filter on a random-walking bias observed by the gyro
    var, q = math.radians(1.0) ** 2, math.radians(0.005) ** 2 * DT
    r = math.radians(0.1) ** 2 + (1e-6 / DT) ** 2
    for _ in range(150):
        var += q
        var = var * r / (var + r)
    assert sigma == pytest.approx(math.sqrt(var), rel=0.02)
    assert math.degrees(sigma) < 0.015
    assert abs(f.nominal[BIAS] - bias) < 4 * sigma
    assert f.pose[2] == pytest.approx(0.0, abs=1e-4)  # standing: heading did not drift


def test_a_gyro_scale_error_is_learnt_in_bends_against_odometry() -> None:
    f = started(std=0.01)
    scale, bias = 0.01, math.radians(0.7)
    for k in range(150):  # standing: the bias alone
        f.predict(k * DT, 0.0, 0.0)
        f.gyro(bias)
    for k in range(600):  # 20 s of circling left at 0.3 rad/s, 2 m/s
        f.predict(k * DT, 2.0 * DT, 0.3 * DT)
        f.gyro((1.0 + scale) * 0.3 + bias)
    # odometry and gyro disagree by 1 % in the bend: gyro = (1 + s)(1 + k) odometric rate,
    # so without an absolute reference the filter learns the sum s + k of the two errors
    total = f.nominal[GYRO_SCALE] + f.nominal[SCALE]
    P = f.P
    sigma = math.sqrt(P[GYRO_SCALE, GYRO_SCALE] + P[SCALE, SCALE] + 2 * P[GYRO_SCALE, SCALE])
    assert total == pytest.approx(scale, abs=3 * sigma)
    assert sigma < 0.1 * scale


def test_a_correlated_gps_error_does_not_make_the_filter_overconfident() -> None:
    """The trap: two minutes of 1 Hz fixes at standstill, over 40 receivers.

    Fed as white noise the fixes would claim 0.4 / sqrt(120) = 4 cm; with the correlated
    error as a state the claimed uncertainty is the real one.
    """
    phi = math.exp(-1.0 / 60.0)
    gate = chi2_gate(0.99, 2)
    errors, claimed = [], []
    for seed in range(40):
        rng = np.random.default_rng(seed)
        f = started(std=10.0)
        e = 2.5 * rng.standard_normal(2)
        for second in range(120):
            for k in range(30):
                f.predict(second + k * DT, 0.0, 0.0)
            e = phi * e + math.sqrt(1 - phi * phi) * 2.5 * rng.standard_normal(2)
            z = e + 0.4 * rng.standard_normal(2)
            f.gps_position(float(second), float(z[0]), float(z[1]), gate)
        errors.append(f.pose[0])
        claimed.append(f.P[X, X])
    rms, sigma = math.sqrt(np.mean(np.square(errors))), math.sqrt(np.mean(claimed))
    assert sigma > 1.5
    # consistent: the spread of the errors over 40 runs matches what the filter claims
    assert rms == pytest.approx(sigma, rel=0.3)
    assert f.P[X, EX] < 0.0  # position and GPS error share the fix: anti-correlated


def test_poles_separate_the_gps_error_from_the_position() -> None:
    f = started(std=0.05)
    gate = chi2_gate(0.99, 2)
    f.gps_position(0.0, 2.0, -1.0, gate)  # the receiver is 2.2 m off
    R = np.diag([0.02**2, 0.02**2])
    for _ in range(10):
        f.pole(np.array([10.0, 3.0]), 10.0, 3.0, R)  # and the poles say we are at (0, 0)
    x, y, _ = f.pose
    assert math.hypot(x, y) < 0.03
    assert f.nominal[EX] == pytest.approx(2.0, abs=0.3)
    assert f.nominal[EX + 1] == pytest.approx(-1.0, abs=0.3)


def test_course_residuals_are_wrapped() -> None:
    f = started(heading=math.pi - 0.01)
    inn = f.gps_course(-math.pi + 0.01, 4.0, chi2_gate(0.99, 1))
    assert inn is not None
    assert inn.residual[0] == pytest.approx(0.02, abs=1e-9)
    assert abs(f.pose[2]) == pytest.approx(math.pi, abs=0.02)


def test_the_odometric_scale_error_is_learnt_from_poles() -> None:
    """The wheels are 1 % larger than believed; poles along a straight reveal it."""
    f = started(std=0.02)
    R = np.diag([0.02**2, 0.02**2])
    x_true = 0.0
    for k in range(1500):  # 50 s at 2 m/s
        x_true += 2.0 * DT
        f.predict(k * DT, 2.0 * DT / 1.01, 0.0)
        f.gyro(0.0)
        if k % 3 == 0:
            pole = 10.0 * (math.floor(x_true / 10.0) + 1.0)  # the next pole, 10 m spacing
            f.pole(np.array([pole - x_true, 2.0]), pole, 2.0, R)
    assert f.nominal[SCALE] == pytest.approx(0.01, abs=0.002)
    assert f.pose[0] == pytest.approx(x_true, abs=0.02)


# ---------------------------------------------------------------------- against filterpy
# The hot paths are written for their structure; filterpy's general predict/update is the
# reference they must agree with.

def _wandered(seed: int) -> PoseFilter:
    """A filter with a full, correlated covariance: driven, turned, fixed by GPS."""
    rng = np.random.default_rng(seed)
    f = started(x=3.0, y=-2.0, heading=0.4, std=0.3)
    for k in range(90):
        f.predict((k + 1) * DT, 0.13 + 0.01 * rng.standard_normal(), 0.004 * math.sin(k / 9))
        f.gyro(0.12 * math.sin(k / 9) + 0.002 * rng.standard_normal())
    f.gps_position(90 * DT, 14.0, 3.0, gate=1e9)
    return f


def _close(a: np.ndarray, b: np.ndarray) -> None:
    scale = max(float(np.abs(b).max()), 1e-300)
    assert float(np.abs(a - b).max()) <= 1e-12 * scale


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_prediction_equals_filterpy_predict(seed: int) -> None:
    from filterpy.kalman import predict

    f = _wandered(seed)
    P0 = f.P.copy()
    F, Q = f.transition(0.15, 0.006)
    assert F[X, PSI] == pytest.approx(-0.15 * (1 + f.nominal[SCALE]) * math.sin(
        f.nominal[PSI] + 0.003 * (1 + f.nominal[SCALE])))
    assert np.allclose(Q, Q.T, rtol=0.0, atol=0.0)
    f.predict(4.0, 0.15, 0.006)
    _, P_ref = predict(np.zeros(9), P0, F, Q)
    _close(f.P, P_ref)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_gyro_update_equals_filterpy_update(seed: int) -> None:
    from filterpy.kalman import update

    from cosim.onboard import heading_filter as hf

    f = _wandered(seed)
    P0, n0 = f.P.copy(), f.nominal.copy()
    f.gyro(0.05)
    H = hf.gyro_row(9, float(n0[OMEGA]), float(n0[GYRO_SCALE]))
    residual = np.array([0.05 - (1.0 + n0[GYRO_SCALE]) * n0[OMEGA] - n0[BIAS]])
    delta, P_ref = update(np.zeros(9), P0, residual, np.array([[MODEL.gyro_noise_radps**2]]),
                          H)
    _close(f.P, P_ref)
    _close(f.nominal - n0, delta)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_pole_update_equals_filterpy_update(seed: int) -> None:
    from filterpy.kalman import update

    f = _wandered(seed)
    P0, n0 = f.P.copy(), f.nominal.copy()
    R = np.array([[0.0004, 0.0001], [0.0001, 0.0009]])
    h, H = f.pole_model(20.0, 8.0)
    measured = h + np.array([0.05, -0.03])
    inn = f.pole(measured, 20.0, 8.0, R)
    delta, P_ref = update(np.zeros(9), P0, measured - h, R, H)
    _close(f.P, P_ref)
    _close(f.nominal - n0, delta)
    S = H @ P0 @ H.T + R
    expected_nis = float((measured - h) @ np.linalg.solve(S, measured - h))
    assert inn.nis == pytest.approx(expected_nis, rel=1e-12)
