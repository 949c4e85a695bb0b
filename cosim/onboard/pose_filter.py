"""The error-state pose filter of eq. 6-9 (Ollivier & Parent 2002), built on filterpy.

Nominal state: the odometric pose (x, y, psi) of eq. 2 and the estimates of the yaw rate,
the gyro bias, the odometric scale error and the GPS's correlated error. Error state (eq. 6,
extended), in this order:

    0 dx, 1 dy      position error [m]
    2 dpsi          heading error [rad]            } the heading model of eq. 4-5
    3 domega        yaw-rate error [rad/s]          } (`heading_filter.py`)
    4 db            gyro-bias error [rad/s]         }
    5 dk            odometric scale error: true distance = measured (1 + k)
    6 dex, 7 dey    error of the GPS's correlated (Gauss-Markov) error [m]
    8 ds            gyro scale-factor error: gyro = (1 + s) omega + b

Prediction at 30 Hz from the encoder distance and the odometric heading increment
(eq. 2-3, 7); the gyro at 30 Hz; GPS position and course at 1 Hz; each matched pole at 10 Hz
(eq. 9) with its measurement model and Jacobian. After every update the error is folded
into the nominal state and reset to zero. Residuals are computed here, angles wrapped.

The Kalman algebra: the rare updates (GPS position and course, 1 Hz) go through filterpy's
`update` (Joseph form). The hot paths, run 30 or 10 times a second per cybercar, are written
for their structure instead, because numpy's per-call overhead on 9 x 9 matrices dwarfs the
arithmetic: the prediction's F and Q and the propagation F P F^T + Q are compiled (numba),
skipping F's zeros; the gyro update is a compiled scalar update (a rank-one correction of
P, exactly symmetric); a pole's Jacobian touches only (x, y, psi), so its update works on
three columns of P and inverts S (2 x 2) in closed form. tests/onboard/test_pose_filter.py
checks each against filterpy's `predict` and `update` to 1e-12.

Why the extensions: a low-cost GPS error is correlated over tens of seconds, and fed to the
filter as white noise it makes the filter overconfident, so that the pole gate then rejects
the right poles; as a Gauss-Markov state it is modelled honestly, and the poles make it
observable. The gyro bias (1 deg/s class) is learnt at standstill before departure and kept
as a state; the scale states absorb the wheel-radius error and the gyro's scale-factor
error, which bends and poles reveal (unmodelled, a 0.5 % gyro scale error alone turns a
90 deg bend into a 0.45 deg heading error the filter would not believe).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from filterpy.kalman import update
from numba import njit

from cosim.geometry import FloatArray, wrap_angle
from cosim.onboard import heading_filter as hf

N = 9
X, Y, PSI, OMEGA, BIAS, SCALE, EX, EY, GYRO_SCALE = range(N)


@dataclass(frozen=True, slots=True)
class FilterModel:
    """Noise model of the filter, SI units (built by `cosim.compile` from the scenario's
    `FilterModelSpec`)."""

    wheelbase_m: float
    steering_noise_rad: float
    turn_noise_fraction: float
    position_noise_m_per_sqrt_m: float
    odometry_scale_std: float
    gyro_noise_radps: float
    gyro_bias_std_radps: float
    gyro_bias_walk_radps_per_sqrt_s: float
    gyro_scale_std: float
    gps_bias_std_m: float
    gps_bias_time_constant_s: float
    gps_noise_std_m: float
    gps_period_s: float = 1.0
    """Time between GPS fixes the filter assumes [s]: the receiver's 1 Hz, not a scenario
    field."""


@dataclass(frozen=True, slots=True)
class Innovation:
    """An update's residual and its statistics."""

    residual: FloatArray
    S: FloatArray
    nis: float


def nis_of(residual: FloatArray, S: FloatArray) -> float:
    """Normalised innovation squared, residual^T S^-1 residual."""
    if S.shape == (1, 1):
        return float(residual[0] * residual[0] / S[0, 0])
    if S.shape == (2, 2):
        a, b, c, d = float(S[0, 0]), float(S[0, 1]), float(S[1, 0]), float(S[1, 1])
        r0, r1 = float(residual[0]), float(residual[1])
        return (d * r0 * r0 - (b + c) * r0 * r1 + a * r1 * r1) / (a * d - b * c)
    return float(residual @ np.linalg.solve(S, residual))


class PoseFilter:
    """Error-state EKF over the pose, the heading model and the sensor error states."""

    def __init__(self, model: FilterModel, dt_s: float) -> None:
        self.model = model
        self.dt_s = dt_s
        self.nominal = np.zeros(N)
        self.P = np.zeros((N, N))
        self._zero = np.zeros(N)
        self._eye = np.eye(N)
        # odometric track (sum of increments), to refer a late GPS fix to its own time
        self._odometric = [0.0, 0.0]
        self._history: deque[tuple[float, float, float]] = deque(maxlen=int(5.0 / dt_s))
        self._phi_gps = math.exp(-dt_s / model.gps_bias_time_constant_s)
        # the process noise that does not depend on the motion: gyro-bias walk, GPS error
        self._q_constant = np.zeros((N, N))
        self._q_constant[BIAS, BIAS] = model.gyro_bias_walk_radps_per_sqrt_s**2 * dt_s
        self._q_constant[EX, EX] = self._q_constant[EY, EY] = (
            model.gps_bias_std_m**2 * (1.0 - self._phi_gps**2))
        self._q_position = model.position_noise_m_per_sqrt_m**2
        """Position noise per metre travelled [m^2/m]."""

    # ------------------------------------------------------------------ set-up

    def start(self, t_s: float, x_m: float, y_m: float, heading_rad: float,
              position_std_m: float, heading_std_rad: float) -> None:
        """Initial belief: a pose with its uncertainty; rates and sensor errors unknown."""
        m = self.model
        self.nominal = np.array([x_m, y_m, heading_rad, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        self.P = np.diag([position_std_m**2, position_std_m**2, heading_std_rad**2,
                          (10.0 * m.gyro_noise_radps) ** 2, m.gyro_bias_std_radps**2,
                          m.odometry_scale_std**2, m.gps_bias_std_m**2, m.gps_bias_std_m**2,
                          m.gyro_scale_std**2])
        self._odometric = [0.0, 0.0]
        self._history.clear()
        self._history.append((t_s, 0.0, 0.0))

    # ------------------------------------------------------------------ prediction

    def predict(self, t_s: float, distance_m: float, heading_increment_rad: float) -> None:
        """Eq. 2-3 and 7: move the nominal pose by one odometry increment, grow P."""
        m = self.model
        self.nominal, self.P, dx, dy = _predict(
            self.nominal, self.P, self._q_constant, distance_m, heading_increment_rad,
            self.dt_s, self._phi_gps, m.steering_noise_rad, m.wheelbase_m,
            m.turn_noise_fraction, self._q_position)
        self._odometric[0] += dx
        self._odometric[1] += dy
        self._history.append((t_s, self._odometric[0], self._odometric[1]))

    def transition(self, distance_m: float, heading_increment_rad: float
                   ) -> tuple[FloatArray, FloatArray]:
        """Jacobian F of the error state and process noise Q of one increment, from here."""
        m, dt = self.model, self.dt_s
        e_std = hf.heading_increment_std(distance_m, heading_increment_rad,
                                         m.steering_noise_rad, m.wheelbase_m,
                                         m.turn_noise_fraction)
        g_psi, g_omega = hf.increment_error_gain(dt)
        return _transition(float(self.nominal[PSI]), float(self.nominal[SCALE]), distance_m,
                           heading_increment_rad, dt, self._phi_gps, e_std, g_psi, g_omega,
                           self._q_position * abs(distance_m),
                           1e-10 * abs(distance_m), self._q_constant)

    # ------------------------------------------------------------------ updates

    def _apply(self, residual: FloatArray, H: FloatArray, R: FloatArray) -> None:
        delta, self.P = update(self._zero, self.P, residual, R, H)
        self.nominal += delta
        self.nominal[PSI] = wrap_angle(float(self.nominal[PSI]))
        self.P = 0.5 * (self.P + self.P.T)

    def innovation(self, residual: FloatArray, H: FloatArray, R: FloatArray) -> Innovation:
        """Residual statistics of a candidate update (for gating)."""
        S = H @ self.P @ H.T + R
        return Innovation(residual, S, nis_of(residual, S))

    def _scalar_update(self, h: FloatArray, residual: float, r: float,
                       gate: float = math.inf) -> bool:
        """A scalar measurement with observation row h (shape (N,)) and variance r; not
        used (False) if its NIS exceeds `gate`."""
        if not _scalar_update(self.P, self.nominal, h, residual, r, gate):
            return False
        self.nominal[PSI] = wrap_angle(float(self.nominal[PSI]))
        return True

    def gyro(self, rate_radps: float, gate: float = math.inf) -> bool:
        """Eq. 5, second row: the gyro observes its scaled yaw rate plus its bias.

        A reading whose NIS exceeds `gate` disagrees with the odometry beyond the noise:
        it is not used. Returns whether it was.
        """
        n = self.nominal
        omega, scale = float(n[OMEGA]), float(n[GYRO_SCALE])
        h = hf.gyro_row(N, omega, scale)[0]
        residual = rate_radps - (1.0 + scale) * omega - float(n[BIAS])
        return self._scalar_update(h, residual, self.model.gyro_noise_radps**2, gate)

    def gps_position(self, t_fix_s: float, x_m: float, y_m: float, gate: float
                     ) -> Innovation | None:
        """Eq. 8: a fix observes the position plus the GPS's correlated error.

        A fix that refers to an earlier time is compared with the nominal position of that
        time. Returns the innovation if it passed the gate (None if rejected).
        """
        n = self.nominal
        px, py = self._position_at(t_fix_s)
        H = np.zeros((2, N))
        H[0, X] = H[0, EX] = 1.0
        H[1, Y] = H[1, EY] = 1.0
        R = np.eye(2) * self.model.gps_noise_std_m**2
        residual = np.array([x_m - px - n[EX], y_m - py - n[EY]])
        inn = self.innovation(residual, H, R)
        if inn.nis > gate:
            return None
        self._apply(residual, H, R)
        return inn

    def gps_course(self, course_rad: float, speed_mps: float, gate: float
                   ) -> Innovation | None:
        """Eq. 5, first row: the GPS course observes the heading of the last chord."""
        m = self.model
        lag = m.gps_period_s
        n = self.nominal
        H = hf.course_row(N, lag)
        bias_change = m.gps_bias_std_m * math.sqrt(
            2.0 * (1.0 - math.exp(-lag / m.gps_bias_time_constant_s)))
        std = hf.course_std(speed_mps, lag, m.gps_noise_std_m, bias_change)
        predicted = n[PSI] - 0.5 * lag * n[OMEGA]
        residual = np.array([wrap_angle(course_rad - predicted)])
        R = np.array([[std * std]])
        inn = self.innovation(residual, H, R)
        if inn.nis > gate:
            return None
        self._apply(residual, H, R)
        return inn

    def pole_model(self, pole_x_m: float, pole_y_m: float) -> tuple[FloatArray, FloatArray]:
        """Eq. 9: predicted position of a known pole in the vehicle frame, and its Jacobian.

            h = R(-psi) (p - [x, y]),  dh/d(dx, dy, dpsi) = [[-c, -s,  h_y],
                                                             [ s, -c, -h_x]]
        """
        n = self.nominal
        c, s = math.cos(n[PSI]), math.sin(n[PSI])
        dx, dy = pole_x_m - n[X], pole_y_m - n[Y]
        h = np.array([c * dx + s * dy, -s * dx + c * dy])
        H = np.zeros((2, N))
        H[0, X], H[0, Y], H[0, PSI] = -c, -s, h[1]
        H[1, X], H[1, Y], H[1, PSI] = s, -c, -h[0]
        return h, H

    def pole(self, measured: FloatArray, pole_x_m: float, pole_y_m: float, R: FloatArray
             ) -> Innovation:
        """Update with a matched pole (measured position in the vehicle frame, eq. 9).

        The Jacobian has non-zero columns (x, y, psi) only: P H^T is three columns of P.
        """
        h, H = self.pole_model(pole_x_m, pole_y_m)
        residual = measured - h
        H3 = H[:, :3]
        PHt = self.P[:, :3] @ H3.T
        S = H3 @ PHt[:3] + R
        S = 0.5 * (S + S.T)
        a, b, d = float(S[0, 0]), float(S[0, 1]), float(S[1, 1])
        det = a * d - b * b
        S_inv = np.array([[d, -b], [-b, a]]) / det
        K = PHt @ S_inv
        self.nominal += K @ residual
        self.nominal[PSI] = wrap_angle(float(self.nominal[PSI]))
        P = self.P - K @ PHt.T
        self.P = 0.5 * (P + P.T)
        return Innovation(residual, S, nis_of(residual, S))

    def widen(self, position_std_m: float, heading_std_rad: float) -> None:
        """Admit being lost: add uncertainty to the pose so that gates open again."""
        self.P[X, X] += position_std_m**2
        self.P[Y, Y] += position_std_m**2
        self.P[PSI, PSI] += heading_std_rad**2

    # ------------------------------------------------------------------ read-out

    def _position_at(self, t_s: float) -> tuple[float, float]:
        """Estimated position at an earlier time: now, less the odometry since then."""
        then = self._history[0]
        for record in reversed(self._history):
            if record[0] <= t_s + 1e-9:
                then = record
                break
        n = self.nominal
        return (float(n[X]) - (self._odometric[0] - then[1]),
                float(n[Y]) - (self._odometric[1] - then[2]))

    @property
    def pose(self) -> tuple[float, float, float]:
        """(x, y, heading) of the nominal state [m, m, rad]."""
        n = self.nominal
        return float(n[X]), float(n[Y]), float(n[PSI])

    @property
    def pose_covariance(self) -> FloatArray:
        """3x3 covariance of (x, y, heading)."""
        return self.P[:3, :3].copy()


# ---------------------------------------------------------------------- compiled algebra

@njit(cache=True, nogil=True)
def _transition(psi: float, k: float, distance: float, increment: float, dt: float,
                phi: float, e_std: float, g_psi: float, g_omega: float, q_pos: float,
                q_scale: float, q_constant: FloatArray) -> tuple[FloatArray, FloatArray]:
    """F and Q of one odometry increment (see `PoseFilter.predict`)."""
    dl = distance * (1.0 + k)
    mid = psi + 0.5 * increment * (1.0 + k)
    c, s = math.cos(mid), math.sin(mid)
    F = np.eye(N)
    F[X, PSI] = -dl * s
    F[Y, PSI] = dl * c
    F[X, SCALE] = distance * c - 0.5 * dl * s * increment
    F[Y, SCALE] = distance * s + 0.5 * dl * c * increment
    F[PSI, SCALE] = increment
    F[OMEGA, OMEGA] = 0.0
    F[OMEGA, SCALE] = increment / dt
    F[EX, EX] = phi
    F[EY, EY] = phi
    # the odometric increment error e moves heading, rate and (half a tick) position:
    # Q = var(e) g g^T on (x, y, psi, omega), plus the random walks of the other states
    g = np.array([-0.5 * dl * s, 0.5 * dl * c, g_psi, g_omega]) * e_std
    Q = q_constant.copy()
    for i in range(4):
        for j in range(4):
            Q[i, j] += g[i] * g[j]
    Q[X, X] += q_pos
    Q[Y, Y] += q_pos
    Q[SCALE, SCALE] += q_scale
    return F, Q


@njit(cache=True, nogil=True)
def _propagate(P: FloatArray, F: FloatArray, Q: FloatArray) -> FloatArray:
    """F P F^T + Q."""
    n = P.shape[0]
    FP = np.zeros((n, n))
    for i in range(n):
        for k in range(n):
            f = F[i, k]
            if f != 0.0:
                for j in range(n):
                    FP[i, j] += f * P[k, j]
    out = Q.copy()
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for k in range(n):
                acc += FP[i, k] * F[j, k]
            out[i, j] += acc
    return out


@njit(cache=True, nogil=True)
def _predict(nominal: FloatArray, P: FloatArray, q_constant: FloatArray, distance: float,
             increment: float, dt: float, phi: float, steering_noise: float,
             wheelbase: float, turn_fraction: float, q_position: float
             ) -> tuple[FloatArray, FloatArray, float, float]:
    """`PoseFilter.predict` in one call: the new nominal state and P, and the odometric
    track's step (dx, dy) [m]."""
    e_std = hf.heading_increment_std(distance, increment, steering_noise, wheelbase,
                                     turn_fraction)
    F, Q = _transition(nominal[PSI], nominal[SCALE], distance, increment, dt, phi, e_std, 1.0,
                       1.0 / dt, q_position * abs(distance), 1e-10 * abs(distance),
                       q_constant)
    k = nominal[SCALE]
    dl = distance * (1.0 + k)
    dpsi = increment * (1.0 + k)
    mid = nominal[PSI] + 0.5 * dpsi
    c, s = math.cos(mid), math.sin(mid)
    out = nominal.copy()
    out[X] = nominal[X] + dl * c
    out[Y] = nominal[Y] + dl * s
    out[PSI] = (nominal[PSI] + dpsi + math.pi) % (2.0 * math.pi) - math.pi  # wrap_angle
    out[OMEGA] = dpsi / dt
    out[EX] = nominal[EX] * phi
    out[EY] = nominal[EY] * phi
    return out, _propagate(P, F, Q), dl * c, dl * s


@njit(cache=True, nogil=True)
def _scalar_update(P: FloatArray, nominal: FloatArray, h: FloatArray, residual: float,
                   r: float, gate: float) -> bool:
    """Kalman update with one scalar measurement, in place: P - P h h^T P / S; nothing
    (False) when its NIS, residual^2 / S, exceeds `gate`."""
    n = P.shape[0]
    ph = np.zeros(n)
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += P[i, j] * h[j]
        ph[i] = acc
    s = r
    for i in range(n):
        s += h[i] * ph[i]
    if residual * residual > gate * s:
        return False
    inv = 1.0 / s
    for i in range(n):
        nominal[i] += ph[i] * (residual * inv)
    for i in range(n):
        for j in range(n):
            # the product of a vector with itself, in the same order: exactly symmetric
            P[i, j] -= (ph[i] * ph[j]) * inv
    return True
