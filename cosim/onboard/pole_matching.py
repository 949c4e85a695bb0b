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


def match_poles(detections: list[PoleDetection], pose_filter: PoseFilter,
                database: PoleDatabase, sensor: SensorGeometry, gate: float) -> list[Match]:
    """Match each detection of one scan against the database."""
    if not detections:
        return []
    x, y, heading = pose_filter.pose
    P = pose_filter.P
    spread = 3.0 * math.sqrt(max(P[0, 0], P[1, 1]))
    cx = x + sensor.mount_x_m * math.cos(heading)
    cy = y + sensor.mount_x_m * math.sin(heading)
    candidates = database.within(cx, cy, sensor.max_range_m + spread + 1.0)
    xy = database.xy
    matches = []
    for detection in detections:
        z, R = measured_in_vehicle_frame(detection, sensor)
        d2 = []
        for i in candidates:
            h, H = pose_filter.pole_model(float(xy[i, 0]), float(xy[i, 1]))
            d2.append(pose_filter.innovation(z - h, H, R).nis)
        matches.append(_verdict(detection, candidates, np.array(d2), gate, z, R))
    return _one_claim_per_pole(matches)


def _verdict(detection: PoleDetection, candidates: np.ndarray, d2: FloatArray, gate: float,
             z: FloatArray, R: FloatArray) -> Match:
    if len(candidates) == 0:
        return Match(detection, Verdict.NO_CANDIDATE, None, math.inf, z, R)
    order = np.argsort(d2, kind="stable")
    best = int(order[0])
    pole, distance = int(candidates[best]), float(d2[best])
    if distance > gate:
        return Match(detection, Verdict.OUTSIDE_GATE, pole, distance, z, R)
    if len(order) > 1 and d2[order[1]] <= gate:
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
