"""Scan segmentation: reflective returns grouped into pole detections.

A pole is a run of consecutive reflective beams whose ranges agree. Its bearing is the mean
bearing of the run; its range is the mean range of the run plus the pole radius, since the
beams end on the pole's near face and the database holds the pole's centre. A single beam
is enough (at 11 m the beams are 5 cm apart, a pole's width), so far poles are kept.
Everything is in the scanner frame (x forward, y left, bearings counter-clockwise).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cosim.messages import LadarScan

RUN_RANGE_JUMP_M = 0.15
"""Largest range difference between neighbouring beams of one pole [m]."""


@dataclass(frozen=True, slots=True)
class PoleDetection:
    """A reflective pole seen in one scan (scanner frame)."""

    range_m: float
    """Distance from the scanner to the pole's centre [m]."""
    bearing_rad: float
    """Bearing of the pole's centre [rad]."""
    beams: int
    """Beams that hit it."""


def pole_detections(scan: LadarScan, pole_radius_m: float) -> list[PoleDetection]:
    """The poles of a scan."""
    reflective = scan.reflective
    if not reflective.any():
        return []
    ranges = scan.ranges_m
    index = np.flatnonzero(reflective)
    breaks = (np.diff(index) > 1) | (np.abs(np.diff(ranges[index])) > RUN_RANGE_JUMP_M)
    run = np.concatenate([[0], np.cumsum(breaks)])
    beams = np.bincount(run)
    centre = np.bincount(run, weights=index.astype(np.float64)) / beams
    mean_range = np.bincount(run, weights=ranges[index]) / beams
    bearing = scan.angle_min_rad + scan.angle_step_rad * centre
    return [PoleDetection(r + pole_radius_m, b, n) for r, b, n in
            zip(mean_range.tolist(), bearing.tolist(), beams.tolist(), strict=True)]
