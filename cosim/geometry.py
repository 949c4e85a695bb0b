"""Pure plane geometry shared by the world, the onboard software and the metrics.

Frames: net coordinates (x east, y north, metres), angles in radians counter-clockwise
from +x. No state, no I/O.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def wrap_angle(angle_rad: float) -> float:
    """Angle wrapped into [-pi, pi) [rad]."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


def wrap_angles(angles_rad: FloatArray) -> FloatArray:
    """Vectorised `wrap_angle` [rad]."""
    return np.asarray((angles_rad + np.pi) % (2.0 * np.pi) - np.pi, dtype=np.float64)


def arc_move(
    x_m: float, y_m: float, heading_rad: float, distance_m: float, curvature_1pm: float
) -> tuple[float, float, float]:
    """Pose after travelling `distance_m` along a circular arc of constant curvature."""
    dpsi = distance_m * curvature_1pm
    if abs(dpsi) < 1e-9:
        # Second-order expansion of the arc: exact to rounding for tiny angles.
        mid = heading_rad + 0.5 * dpsi
        return (x_m + distance_m * math.cos(mid), y_m + distance_m * math.sin(mid),
                heading_rad + dpsi)
    radius = 1.0 / curvature_1pm
    psi1 = heading_rad + dpsi
    return (x_m + radius * (math.sin(psi1) - math.sin(heading_rad)),
            y_m - radius * (math.cos(psi1) - math.cos(heading_rad)),
            psi1)


def to_vehicle_frame(
    x_m: float, y_m: float, heading_rad: float, px_m: float, py_m: float
) -> tuple[float, float]:
    """Coordinates of the point (px, py) in the frame of a pose (x, y, heading).

    Returns (forward, left) [m].
    """
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    dx, dy = px_m - x_m, py_m - y_m
    return c * dx + s * dy, -s * dx + c * dy


def rectangle_corners(
    cx_m: FloatArray, cy_m: FloatArray, heading_rad: FloatArray, length_m: FloatArray,
    width_m: FloatArray,
) -> FloatArray:
    """Corners of oriented rectangles, shape (N, 4, 2), counter-clockwise.

    The rectangle of index i is centred on (cx[i], cy[i]), its long side along heading[i].
    """
    c, s = np.cos(heading_rad), np.sin(heading_rad)
    hl, hw = 0.5 * np.asarray(length_m), 0.5 * np.asarray(width_m)
    # half-length and half-width vectors of each rectangle
    ux, uy = (c * hl)[..., None], (s * hl)[..., None]
    vx, vy = (-s * hw)[..., None], (c * hw)[..., None]
    out = np.empty((*np.shape(cx_m), 4, 2))
    out[..., 0] = cx_m[..., None] + ux * _ALONG + vx * _ACROSS
    out[..., 1] = cy_m[..., None] + uy * _ALONG + vy * _ACROSS
    return out


_ALONG = np.array([1.0, 1.0, -1.0, -1.0])
_ACROSS = np.array([-1.0, 1.0, 1.0, -1.0])


def rectangles_overlap(corners_a: FloatArray, corners_b: FloatArray) -> NDArray[np.bool_]:
    """Separating-axis test between one rectangle and many, or between pairs.

    Args:
        corners_a: corners of one rectangle, shape (4, 2), or of N rectangles, (N, 4, 2),
            one for each of b.
        corners_b: corners of N rectangles, shape (N, 4, 2).

    Returns:
        Boolean array (N,): True where rectangle b[i] overlaps a (or a[i]); touching counts.
    """
    if corners_b.shape[0] == 0:
        return np.zeros(0, dtype=bool)
    a = np.broadcast_to(corners_a, corners_b.shape)
    overlap = np.ones(corners_b.shape[0], dtype=bool)
    for poly in (a, corners_b):
        for k in range(2):
            edge = poly[:, k + 1] - poly[:, k]
            axis = np.stack([-edge[:, 1], edge[:, 0]], axis=-1)
            pa = np.einsum("nij,nj->ni", a, axis)
            pb = np.einsum("nij,nj->ni", corners_b, axis)
            separated = (pa.max(axis=1) < pb.min(axis=1)) | (pb.max(axis=1) < pa.min(axis=1))
            overlap &= ~separated
    return overlap


def rectangle_nearest_points(
    corners: FloatArray, x_m: FloatArray, y_m: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """The point of one rectangle (its inside included) nearest to each of N points [m].

    Args:
        corners: corners of the rectangle, shape (4, 2), counter-clockwise, as given by
            `rectangle_corners`.
        x_m, y_m: the points, shape (N,).
    """
    origin = corners[0]
    u = corners[1] - corners[0]
    v = corners[3] - corners[0]
    lu, lv = float(np.hypot(*u)), float(np.hypot(*v))
    d = np.stack([x_m - origin[0], y_m - origin[1]], axis=-1)
    pu = np.clip(d @ (u / lu), 0.0, lu)
    pv = np.clip(d @ (v / lv), 0.0, lv)
    nx = origin[0] + pu * u[0] / lu + pv * v[0] / lv
    ny = origin[1] + pu * u[1] / lu + pv * v[1] / lv
    return np.asarray(nx, dtype=np.float64), np.asarray(ny, dtype=np.float64)


def rectangle_circle_distance(
    corners: FloatArray, cx_m: FloatArray, cy_m: FloatArray
) -> FloatArray:
    """Distance from circle centres to one rectangle, 0 inside [m].

    Args:
        corners: corners of the rectangle, shape (4, 2), counter-clockwise, as given by
            `rectangle_corners`.
        cx_m, cy_m: centres, shape (N,).
    """
    nx, ny = rectangle_nearest_points(corners, cx_m, cy_m)
    return np.asarray(np.hypot(cx_m - nx, cy_m - ny), dtype=np.float64)


def polyline_lengths(x_m: FloatArray, y_m: FloatArray) -> FloatArray:
    """Cumulative arc length along a polyline, starting at 0 [m]."""
    seg = np.hypot(np.diff(x_m), np.diff(y_m))
    return np.concatenate([[0.0], np.cumsum(seg)])


def project_on_polyline(
    x_m: FloatArray, y_m: FloatArray, s_m: FloatArray, px_m: float, py_m: float,
    lo: int = 0, hi: int | None = None,
) -> tuple[float, float, int]:
    """Orthogonal projection of a point on the segments lo..hi of a polyline.

    Args:
        x_m, y_m, s_m: polyline vertices and their cumulative arc length.
        px_m, py_m: the point.
        lo, hi: first and one-past-last vertex of the search window.

    Returns:
        (s, signed lateral offset, segment index): arc length of the foot point [m], offset of
        the point from the polyline [m] (positive to the left of the direction of travel),
        index i of the segment [i, i+1] holding the foot point.
    """
    hi = len(x_m) if hi is None else min(hi, len(x_m))
    xs, ys = x_m[lo:hi], y_m[lo:hi]
    ax, ay = xs[:-1], ys[:-1]
    ex, ey = np.diff(xs), np.diff(ys)
    seg2 = ex * ex + ey * ey
    t = np.clip(((px_m - ax) * ex + (py_m - ay) * ey) / np.where(seg2 > 0, seg2, 1.0), 0, 1)
    fx, fy = ax + t * ex, ay + t * ey
    d2 = (px_m - fx) ** 2 + (py_m - fy) ** 2
    k = int(np.argmin(d2))
    i = lo + k
    cross = ex[k] * (py_m - ay[k]) - ey[k] * (px_m - ax[k])
    s = float(s_m[i] + t[k] * (s_m[i + 1] - s_m[i]))
    return s, math.copysign(math.sqrt(float(d2[k])), float(cross)), i


class PolylineCursor:
    """Follows a moving point along a polyline by local projections.

    The search for the foot point is limited to a window around the last one, so a path
    that passes the same place twice is not confused, and the cost does not grow with the
    length of the path. The first search, and any search whose local foot point lies more
    than `relocate_m` away, covers the whole polyline. A closed polyline (`loop`) repeats
    its first vertex at the end.

    Attributes:
        index: segment of the last foot point.
        laps: times the point went past the end of a closed polyline.
    """

    BEHIND = 4
    AHEAD = 40
    LOCAL_M = 0.5
    """A foot point found on the last segment or the next two, nearer than this, is the
    foot point: within a path's radius of curvature the projection is unique."""

    def __init__(self, x_m: FloatArray, y_m: FloatArray, s_m: FloatArray, loop: bool,
                 relocate_m: float = 3.0) -> None:
        self.x_m, self.y_m, self.s_m, self.loop = x_m, y_m, s_m, loop
        self.relocate_m = relocate_m
        self.index = 0
        self.laps = 0
        self._located = False
        # plain floats for the scalar fast path (numpy item access costs more than the maths)
        self._xs: list[float] = x_m.tolist()
        self._ys: list[float] = y_m.tolist()
        self._ss: list[float] = s_m.tolist()

    def _near_last(self, px: float, py: float) -> tuple[float, float] | None:
        """The foot point on the last segment or the next two, if it is one (see LOCAL_M)."""
        xs, ys = self._xs, self._ys
        for i in range(self.index, min(self.index + 3, len(xs) - 1)):
            ax, ay = xs[i], ys[i]
            ex, ey = xs[i + 1] - ax, ys[i + 1] - ay
            seg2 = ex * ex + ey * ey
            if seg2 <= 0.0:
                continue
            t = ((px - ax) * ex + (py - ay) * ey) / seg2
            if not 0.0 <= t <= 1.0:
                continue
            fx, fy = ax + t * ex, ay + t * ey
            d = math.sqrt((px - fx) ** 2 + (py - fy) ** 2)
            if d >= self.LOCAL_M:
                return None
            self.index = i
            s = self._ss[i] + t * (self._ss[i + 1] - self._ss[i])
            return s, math.copysign(d, ex * (py - ay) - ey * (px - ax))
        return None

    def locate(self, px_m: float, py_m: float) -> tuple[float, float]:
        """Foot point of (px, py) near the last one: (arc length [m], lateral offset [m]).

        The offset is positive to the left of the direction of travel.
        """
        if not self._located:
            self._located = True
            return self._global(px_m, py_m)
        near = self._near_last(px_m, py_m)
        if near is not None:
            return near
        last = len(self.s_m) - 1
        lo = max(self.index - self.BEHIND, 0)
        hi = self.index + self.AHEAD
        s, offset, i = project_on_polyline(self.x_m, self.y_m, self.s_m, px_m, py_m, lo, hi)
        if self.loop and hi > last:
            s2, offset2, j = project_on_polyline(self.x_m, self.y_m, self.s_m, px_m, py_m, 0,
                                                 max(hi - last, 2))
            if abs(offset2) < abs(offset) and j < i:
                self.laps += 1
                s, offset, i = s2, offset2, j
        if abs(offset) > self.relocate_m:
            return self._global(px_m, py_m)
        self.index = i
        return s, offset

    def _global(self, px_m: float, py_m: float) -> tuple[float, float]:
        s, offset, self.index = project_on_polyline(self.x_m, self.y_m, self.s_m, px_m, py_m)
        return s, offset
