"""Pole matching: which pole of the GIS database each detection is (eq. 9's data association).

For each detection, the candidate poles are those of the database within reach of the
scanner. Each candidate's predicted position in the vehicle frame (`PoseFilter.pole_model`)
is compared with the measured one by the Mahalanobis distance under the innovation
covariance S = H P H^T + R. The nearest candidate is accepted if it lies inside the
chi-square gate (2 degrees of freedom) and no other candidate does: a detection that two
poles could explain is ambiguous and rejected, as is a pole claimed by two detections of
one scan (the closer claim keeps it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cosim.geometry import FloatArray
from cosim.onboard.perception import PoleDetection
from cosim.onboard.pose_filter import PoseFilter
from poles_gis.database import PoleDatabase


class Verdict(Enum):
    """Outcome of matching one detection."""

    MATCHED = "matched"
    NO_CANDIDATE = "no_candidate"
    OUTSIDE_GATE = "outside_gate"
    AMBIGUOUS = "ambiguous"
    DUPLICATE = "duplicate"


@dataclass(frozen=True, slots=True, eq=False)
class Match:
    """A detection and what matching made of it."""

    detection: PoleDetection
    verdict: Verdict
    pole: int | None
    """Index of the pole in the database (the best candidate, whatever the verdict)."""
    mahalanobis2: float
    """Squared Mahalanobis distance to the best candidate (inf without candidate)."""
    measured: FloatArray
    """Measured pole position in the vehicle frame [m]."""
    R: FloatArray
    """Its covariance [m^2]."""


@dataclass(frozen=True, slots=True)
class SensorGeometry:
    """Scanner mounting and measurement noise, as the software knows them."""

    mount_x_m: float
    mount_y_m: float
    range_std_m: float
    bearing_std_rad: float
    max_range_m: float


def measured_in_vehicle_frame(detection: PoleDetection, sensor: SensorGeometry
                              ) -> tuple[FloatArray, FloatArray]:
    """Pole position in the vehicle frame and its covariance (range/bearing noise mapped).

    The range is the mean of the beams that hit the pole: its error falls as 1/sqrt(beams).
    """
    c, s = math.cos(detection.bearing_rad), math.sin(detection.bearing_rad)
    r = detection.range_m
    z = np.array([sensor.mount_x_m + r * c, sensor.mount_y_m + r * s])
    J = np.array([[c, -r * s], [s, r * c]])
    range_var = sensor.range_std_m**2 / detection.beams
    R = J @ np.diag([range_var, sensor.bearing_std_rad**2]) @ J.T
    return z, R


class CandidateCache:
    """The database's poles around the scanner, queried again only after it has moved.

    A query covers `margin_m` more than asked; while the scanner stays within half of that
    margin of the last query's centre, the poles within reach are a subset of the last
    answer, found with one distance computation instead of a spatial-index query.
    """

    def __init__(self, margin_m: float = 10.0) -> None:
        self.margin_m = margin_m
        self._centre = (math.inf, math.inf)
        self._radius = -math.inf
        self._poles = np.zeros(0, dtype=np.intp)

    def within(self, database: PoleDatabase, x: float, y: float, radius_m: float
               ) -> NDArray[np.intp]:
        """`database.within(x, y, radius_m)`: same poles, same order (nearest first)."""
        moved = math.hypot(x - self._centre[0], y - self._centre[1])
        if moved + radius_m > self._radius:
            self._centre = (x, y)
            self._radius = radius_m + self.margin_m
            self._poles = database.within(x, y, self._radius)
        xy = database.xy[self._poles]
        distance = np.hypot(xy[:, 0] - x, xy[:, 1] - y)
        inside = distance <= radius_m
        poles, distance = self._poles[inside], distance[inside]
        return np.asarray(poles[np.lexsort((poles, distance))], dtype=np.intp)


def match_poles(detections: list[PoleDetection], pose_filter: PoseFilter,
                database: PoleDatabase, sensor: SensorGeometry, gate: float,
                cache: CandidateCache | None = None) -> list[Match]:
    """Match each detection of one scan against the database."""
    if not detections:
        return []
    x, y, heading = pose_filter.pose
    P = pose_filter.P
    spread = 3.0 * math.sqrt(max(P[0, 0], P[1, 1]))
    cx = x + sensor.mount_x_m * math.cos(heading)
    cy = y + sensor.mount_x_m * math.sin(heading)
    reach = sensor.max_range_m + spread + 1.0
    candidates = (cache.within(database, cx, cy, reach) if cache is not None
                  else database.within(cx, cy, reach))
    measured = [measured_in_vehicle_frame(d, sensor) for d in detections]
    d2 = _mahalanobis2(pose_filter, database.xy[candidates],
                       np.array([z for z, _ in measured]), np.array([R for _, R in measured]))
    matches = [_verdict(detection, candidates, d2[k], gate, z, R)
               for k, (detection, (z, R)) in enumerate(zip(detections, measured, strict=True))]
    return _one_claim_per_pole(matches)


def _mahalanobis2(pose_filter: PoseFilter, poles_xy: FloatArray, z: FloatArray,
                  R: FloatArray) -> FloatArray:
    """Squared Mahalanobis distance of every detection to every candidate, shape (D, K).

    The same quantity as `PoseFilter.innovation(z - h, H, R).nis` for each pair, computed
    for all pairs at once: the pole Jacobian (eq. 9) touches (x, y, psi) only.
    """
    x, y, heading = pose_filter.pose
    return _mahalanobis2_kernel(x, y, math.cos(heading), math.sin(heading),
                                np.ascontiguousarray(pose_filter.P[:3, :3]),
                                np.ascontiguousarray(poles_xy, dtype=np.float64), z, R)


@njit(cache=True, nogil=True)
def _mahalanobis2_kernel(x: float, y: float, c: float, s: float, P: FloatArray,
                         poles_xy: FloatArray, z: FloatArray, R: FloatArray) -> FloatArray:
    """`_mahalanobis2` for a pose (x, y) of heading cosine c and sine s, with P its 3 x 3
    covariance: S = H P H^T + R for each pair, and r^T S^-1 r."""
    k, n = poles_xy.shape[0], z.shape[0]
    out = np.empty((n, k))
    H = np.empty((2, 3))
    HPH = np.empty((2, 2))
    for q in range(k):
        dx, dy = poles_xy[q, 0] - x, poles_xy[q, 1] - y
        hx, hy = c * dx + s * dy, -s * dx + c * dy
        H[0, 0], H[0, 1], H[0, 2] = -c, -s, hy
        H[1, 0], H[1, 1], H[1, 2] = s, -c, -hx
        for i in range(2):
            for m in range(2):
                acc = 0.0
                for j in range(3):
                    for col in range(3):
                        acc += H[i, j] * P[j, col] * H[m, col]
                HPH[i, m] = acc
        for p in range(n):
            a, b = HPH[0, 0] + R[p, 0, 0], HPH[0, 1] + R[p, 0, 1]
            cc, d = HPH[1, 0] + R[p, 1, 0], HPH[1, 1] + R[p, 1, 1]
            r0, r1 = z[p, 0] - hx, z[p, 1] - hy
            out[p, q] = (d * r0 * r0 - (b + cc) * r0 * r1 + a * r1 * r1) / (a * d - b * cc)
    return out


def _verdict(detection: PoleDetection, candidates: np.ndarray, d2: FloatArray, gate: float,
             z: FloatArray, R: FloatArray) -> Match:
    if len(candidates) == 0:
        return Match(detection, Verdict.NO_CANDIDATE, None, math.inf, z, R)
    values = d2.tolist()
    if any(math.isnan(v) for v in values):  # as a stable sort orders them: NaN last
        order = np.argsort(d2, kind="stable")
        best, second = int(order[0]), (float(d2[order[1]]) if len(order) > 1 else math.inf)
    else:  # the first of the smallest, and the next smallest, without sorting
        best = values.index(min(values))
        second = min(values[:best] + values[best + 1:], default=math.inf)
    pole, distance = int(candidates[best]), float(d2[best])
    if distance > gate:
        return Match(detection, Verdict.OUTSIDE_GATE, pole, distance, z, R)
    if second <= gate:
        return Match(detection, Verdict.AMBIGUOUS, pole, distance, z, R)
    return Match(detection, Verdict.MATCHED, pole, distance, z, R)


def _one_claim_per_pole(matches: list[Match]) -> list[Match]:
    best: dict[int, int] = {}
    for k, m in enumerate(matches):
        if m.verdict is Verdict.MATCHED and m.pole is not None:
            other = best.get(m.pole)
            if other is None or m.mahalanobis2 < matches[other].mahalanobis2:
                best[m.pole] = k
    out = []
    for k, m in enumerate(matches):
        if m.verdict is Verdict.MATCHED and m.pole is not None and best[m.pole] != k:
            m = Match(m.detection, Verdict.DUPLICATE, m.pole, m.mahalanobis2, m.measured, m.R)
        out.append(m)
    return out
