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
from numba import njit
from numpy.typing import NDArray

from cosim.geometry import FloatArray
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
    mean_range, centre, beams = _runs(scan.ranges_m, reflective)
    bearing = scan.angle_min_rad + scan.angle_step_rad * centre
    return [PoleDetection(r + pole_radius_m, b, n) for r, b, n in
            zip(mean_range.tolist(), bearing.tolist(), beams.tolist(), strict=True)]


@njit(cache=True, nogil=True)
def _runs(ranges: FloatArray, reflective: NDArray[np.bool_]
          ) -> tuple[FloatArray, FloatArray, NDArray[np.intp]]:
    """The runs of reflective beams: mean range, mean beam index and beams of each."""
    index = np.flatnonzero(reflective)
    n = index.shape[0]
    total_range = np.zeros(n)
    total_index = np.zeros(n)
    beams = np.zeros(n, dtype=np.intp)
    run = 0
    for k in range(n):
        if k > 0 and (index[k] - index[k - 1] > 1
                      or abs(ranges[index[k]] - ranges[index[k - 1]]) > RUN_RANGE_JUMP_M):
            run += 1
        beams[run] += 1
        total_index[run] += float(index[k])
        total_range[run] += ranges[index[k]]
    runs = run + 1 if n else 0
    return (total_range[:runs] / beams[:runs], total_index[:runs] / beams[:runs],
            beams[:runs])
