"""Vectorised 2-D ray casting against circles and line segments (pure maths).

A scene is a set of circles (poles, pedestrians) and segments (the sides of vehicles). Every
ray starts at one origin; the result for each ray is the distance to the nearest surface it
meets within the maximum range, and which object that surface belongs to. All rays and
objects are handled at once with numpy broadcasting: an (N rays x M objects) problem, with
no Python loop over beams or objects.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cosim.geometry import FloatArray

NO_HIT = -1
"""Object index of a ray that meets nothing within range."""


@dataclass(frozen=True, slots=True, eq=False)
class Scene:
    """What a scanner can see, in the net frame.

    Attributes:
        circle_x, circle_y, circle_r: circles, shape (C,) [m].
        segment_ax, segment_ay, segment_bx, segment_by: segment end points, shape (S,) [m].
        circle_owner, segment_owner: index of the object each primitive belongs to.
    """

    circle_x: FloatArray
    circle_y: FloatArray
    circle_r: FloatArray
    circle_owner: NDArray[np.int64]
    segment_ax: FloatArray
    segment_ay: FloatArray
    segment_bx: FloatArray
    segment_by: FloatArray
    segment_owner: NDArray[np.int64]


def _circle_hits(ox: float, oy: float, dx: FloatArray, dy: FloatArray, scene: Scene
                 ) -> FloatArray:
    """Distance along each ray to each circle, inf where it misses, shape (N, C)."""
    wx = scene.circle_x - ox
    wy = scene.circle_y - oy
    along = dx[:, None] * wx[None, :] + dy[:, None] * wy[None, :]
    miss2 = (wx * wx + wy * wy)[None, :] - along * along
    r2 = (scene.circle_r * scene.circle_r)[None, :]
    half_chord = np.sqrt(np.maximum(r2 - miss2, 0.0))
    t = along - half_chord
    # a ray starting inside a circle meets its surface on the way out
    t = np.where(t < 0.0, along + half_chord, t)
    return np.where((miss2 <= r2) & (t >= 0.0), t, np.inf)


def _segment_hits(ox: float, oy: float, dx: FloatArray, dy: FloatArray, scene: Scene
                  ) -> FloatArray:
    """Distance along each ray to each segment, inf where it misses, shape (N, S)."""
    ex = scene.segment_bx - scene.segment_ax
    ey = scene.segment_by - scene.segment_ay
    ax = scene.segment_ax - ox
    ay = scene.segment_ay - oy
    denom = dx[:, None] * ey[None, :] - dy[:, None] * ex[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (ax * ey - ay * ex)[None, :] / denom
        u = (ax[None, :] * dy[:, None] - ay[None, :] * dx[:, None]) / denom
    ok = (denom != 0.0) & (t >= 0.0) & (u >= 0.0) & (u <= 1.0)
    return np.where(ok, t, np.inf)


def cast(ox: float, oy: float, angles_rad: FloatArray, scene: Scene, max_range_m: float
         ) -> tuple[FloatArray, NDArray[np.int64]]:
    """Cast rays from (ox, oy) at absolute angles (net frame, rad).

    Returns:
        (range [m] of the first surface met, NaN if none within `max_range_m`;
        index of the object it belongs to, `NO_HIT` if none).
    """
    dx, dy = np.cos(angles_rad), np.sin(angles_rad)
    n = len(angles_rad)
    best = np.full(n, np.inf)
    owner = np.full(n, NO_HIT, dtype=np.int64)
    for hits, owners in ((_circle_hits, scene.circle_owner),
                         (_segment_hits, scene.segment_owner)):
        if len(owners) == 0:
            continue
        t = hits(ox, oy, dx, dy, scene)
        k = np.argmin(t, axis=1)
        tk = t[np.arange(n), k]
        closer = tk < best
        best = np.where(closer, tk, best)
        owner = np.where(closer, owners[k], owner)
    seen = best <= max_range_m
    return np.where(seen, best, np.nan), np.where(seen, owner, NO_HIT)
