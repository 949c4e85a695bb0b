"""Footprints: the plane shapes of the cybercar and of the road users, and when they touch.

One module for every part of cosim that asks where a body is or whether two bodies touch:
the live contacts of a run (`cosim.world.contacts`), the safety metrics after it
(`cosim.metrics`) and the anticollision corridor onboard (`cosim.onboard.anticollision`,
through the cybercar's `Outline`). It imports only numpy and `cosim.geometry`, so each of
them may use it without crossing the truth/belief wall.

Shapes. A vehicle, the cybercar among them, is an oriented rectangle centred on its
footprint centre, its long side along its heading; a pedestrian is a circle (its
``width`` is the diameter, its ``length`` equal to it). The cybercar's footprint is placed
by its reference point M, the middle of its rear axle (`Outline`).

Touching. Two footprints touch when the distance between them (`footprint_gaps`) is at
most `TOUCH_M`: overlapping and touching shapes both count, so that degenerate ones (a
vehicle of no length or width is a segment or a point, a pedestrian of no radius a point)
are not missed, and the rounding of the distance cannot separate shapes that meet.

Frames and units: net coordinates (x east, y north) [m], headings [rad] counter-clockwise
from +x, speeds [m/s] along the heading.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from cosim.geometry import FloatArray, rectangle_corners

BoolArray = NDArray[np.bool_]

PEDESTRIAN = "pedestrian"
"""Kind of a road user whose footprint is a circle; every other kind is a rectangle."""

TOUCH_M = 1e-9
"""Footprints this close or closer touch [m]: the rounding allowance of their distance."""


@dataclass(frozen=True, slots=True)
class Outline:
    """The cybercar's body about its reference point M (the middle of its rear axle).

    Attributes:
        length_m: overall length, bumper to bumper [m].
        width_m: overall width [m].
        rear_overhang_m: distance from the rear bumper to M [m].
    """

    length_m: float
    width_m: float
    rear_overhang_m: float

    @property
    def centre_offset_m(self) -> float:
        """Distance from M to the footprint centre, along the heading [m]."""
        return 0.5 * self.length_m - self.rear_overhang_m

    @property
    def front_m(self) -> float:
        """Distance from M to the front bumper [m]."""
        return self.length_m - self.rear_overhang_m

    @property
    def rear_m(self) -> float:
        """Distance from the rear bumper to M [m]."""
        return self.rear_overhang_m

    @property
    def half_width_m(self) -> float:
        """Half the width [m]."""
        return 0.5 * self.width_m

    def footprints(self, x_m: ArrayLike, y_m: ArrayLike, heading_rad: ArrayLike,
                   speed_mps: ArrayLike) -> Footprints:
        """The body's footprints at poses of M (arrays of one shape, or scalars)."""
        x = np.atleast_1d(np.asarray(x_m, dtype=np.float64))
        y = np.atleast_1d(np.asarray(y_m, dtype=np.float64))
        h = np.atleast_1d(np.asarray(heading_rad, dtype=np.float64))
        v = np.broadcast_to(np.asarray(speed_mps, dtype=np.float64), h.shape)
        c = self.centre_offset_m
        n = h.shape[0]
        return Footprints(x + c * np.cos(h), y + c * np.sin(h), h, v,
                          np.full(n, float(self.length_m)), np.full(n, float(self.width_m)),
                          np.zeros(n, dtype=bool))

    def corners(self, x_m: float, y_m: float, heading_rad: float) -> FloatArray:
        """Corners of the footprint of M at one pose, shape (4, 2), counter-clockwise [m]."""
        return np.asarray(self.footprints(x_m, y_m, heading_rad, 0.0).corners()[0],
                          dtype=np.float64)


@dataclass(frozen=True)
class RoadUserState:
    """One footprint at one instant, moving along its heading (the scalar form of
    `Footprints`).

    Attributes:
        x_m, y_m: footprint centre, net frame [m].
        heading_rad: heading, counter-clockwise from +x [rad]; also the direction of motion.
        speed_mps: speed along the heading [m/s].
        length_m, width_m: rectangle sides [m] (along, across the heading); for a circle,
            ``width_m`` is the diameter and ``length_m`` is ignored.
        circle: True for a pedestrian (a circle of radius ``width_m / 2``).
    """

    x_m: float
    y_m: float
    heading_rad: float
    speed_mps: float
    length_m: float
    width_m: float
    circle: bool = False

    @classmethod
    def pedestrian(cls, x_m: float, y_m: float, heading_rad: float, speed_mps: float,
                   radius_m: float) -> RoadUserState:
        """A pedestrian: a circle of radius ``radius_m`` centred on (x, y) [m]."""
        return cls(x_m, y_m, heading_rad, speed_mps, 2.0 * radius_m, 2.0 * radius_m, True)


@dataclass(frozen=True, eq=False)
class Footprints:
    """Many footprints (N,), as arrays.

    Attributes:
        x, y: footprint centres, net frame [m].
        heading: headings [rad]; speed: speeds along them [m/s].
        length, width: rectangle sides [m] (for a circle, width is the diameter).
        circle: True where the footprint is a circle (pedestrian).
    """

    x: FloatArray
    y: FloatArray
    heading: FloatArray
    speed: FloatArray
    length: FloatArray
    width: FloatArray
    circle: BoolArray

    def __len__(self) -> int:
        return int(self.x.shape[0])

    @classmethod
    def from_states(cls, states: Sequence[RoadUserState]) -> Footprints:
        """Footprints of a sequence of states."""
        def col(name: str) -> FloatArray:
            return np.array([float(getattr(s, name)) for s in states], dtype=np.float64)

        return cls(col("x_m"), col("y_m"), col("heading_rad"), col("speed_mps"),
                   col("length_m"), col("width_m"),
                   np.array([s.circle for s in states], dtype=bool))

    @classmethod
    def concatenate(cls, parts: Sequence[Footprints]) -> Footprints:
        """The footprints of `parts`, one after the other (none for no part)."""
        if not parts:
            none = np.zeros(0)
            return cls(none, none, none, none, none, none, np.zeros(0, dtype=bool))
        return cls(*(np.concatenate([getattr(p, name) for p in parts])
                     for name in ("x", "y", "heading", "speed", "length", "width", "circle")))

    def take(self, index: ArrayLike) -> Footprints:
        """The footprints at `index` (integer indices or a boolean mask)."""
        i = np.asarray(index)
        return Footprints(self.x[i], self.y[i], self.heading[i], self.speed[i],
                          self.length[i], self.width[i], self.circle[i])

    def velocity(self) -> tuple[FloatArray, FloatArray]:
        """Velocity vectors (vx, vy) [m/s], net frame."""
        return self.speed * np.cos(self.heading), self.speed * np.sin(self.heading)

    def corners(self) -> FloatArray:
        """Corners of the rectangles, shape (N, 4, 2), counter-clockwise [m]."""
        return rectangle_corners(self.x, self.y, self.heading, self.length, self.width)

    def reach(self) -> FloatArray:
        """Radius of the smallest circle about each centre that holds the footprint [m]."""
        return np.asarray(np.where(self.circle, 0.5 * self.width,
                                   0.5 * np.hypot(self.length, self.width)), dtype=np.float64)


PairFunction = Callable[[Footprints, Footprints], FloatArray]


def by_shape(a: Footprints, b: Footprints, out: FloatArray, rect_rect: PairFunction,
             rect_circle: PairFunction, circle_circle: PairFunction) -> FloatArray:
    """`out` with each pair (a[i], b[i]) computed by the function for its two shapes (a
    circle and a rectangle in either order go to `rect_circle`, rectangle first)."""
    rr = ~a.circle & ~b.circle
    rc = ~a.circle & b.circle
    cr = a.circle & ~b.circle
    cc = a.circle & b.circle
    if rr.any():
        out[rr] = rect_rect(a.take(rr), b.take(rr))
    if rc.any():
        out[rc] = rect_circle(a.take(rc), b.take(rc))
    if cr.any():
        out[cr] = rect_circle(b.take(cr), a.take(cr))
    if cc.any():
        out[cc] = circle_circle(a.take(cc), b.take(cc))
    return out


def footprint_gaps(a: Footprints, b: Footprints) -> FloatArray:
    """Footprint-to-footprint distances of pairs (a[i], b[i]) [m], 0 where they overlap.

    Two rectangles: 0 where they overlap (separating axes), else the nearest corner-to-edge
    distance of either to the other. A rectangle and a circle: the circle's distance to the
    rectangle, in the rectangle's frame. Two circles: the distance between their rims.
    """
    n = len(a)
    if len(b) != n:
        raise ValueError("a and b must hold the same number of footprints")
    if n == 0:
        return np.zeros(0)
    return _gaps_kernel(a.x, a.y, np.cos(a.heading), np.sin(a.heading), a.length, a.width,
                        a.circle, b.x, b.y, np.cos(b.heading), np.sin(b.heading), b.length,
                        b.width, b.circle)


@njit(cache=True, nogil=True)
def _corners(x: float, y: float, c: float, s: float, length: float, width: float
             ) -> FloatArray:
    """The corners of one rectangle, (4, 2), as `cosim.geometry.rectangle_corners`."""
    hl, hw = 0.5 * length, 0.5 * width
    ux, uy, vx, vy = c * hl, s * hl, -s * hw, c * hw
    out = np.empty((4, 2))
    out[0, 0], out[0, 1] = x + ux * 1.0 + vx * -1.0, y + uy * 1.0 + vy * -1.0
    out[1, 0], out[1, 1] = x + ux * 1.0 + vx * 1.0, y + uy * 1.0 + vy * 1.0
    out[2, 0], out[2, 1] = x + ux * -1.0 + vx * 1.0, y + uy * -1.0 + vy * 1.0
    out[3, 0], out[3, 1] = x + ux * -1.0 + vx * -1.0, y + uy * -1.0 + vy * -1.0
    return out


@njit(cache=True, nogil=True)
def _separated(poly: FloatArray, a: FloatArray, b: FloatArray) -> bool:
    """Whether one of the first two edges' normals of `poly` separates rectangles a and b."""
    for k in range(2):
        ax, ay = -(poly[k + 1, 1] - poly[k, 1]), poly[k + 1, 0] - poly[k, 0]
        a_lo, a_hi, b_lo, b_hi = np.inf, -np.inf, np.inf, -np.inf
        for i in range(4):
            pa = a[i, 0] * ax + a[i, 1] * ay
            pb = b[i, 0] * ax + b[i, 1] * ay
            a_lo, a_hi = min(a_lo, pa), max(a_hi, pa)
            b_lo, b_hi = min(b_lo, pb), max(b_hi, pb)
        if a_hi < b_lo or b_hi < a_lo:
            return True
    return False


@njit(cache=True, nogil=True)
def _corner_edge_distance(p: FloatArray, q: FloatArray) -> float:
    """The nearest distance of a corner of rectangle p to an edge of rectangle q [m]."""
    best = np.inf
    for i in range(4):
        for j in range(4):
            k = (j + 1) % 4
            dx, dy = q[k, 0] - q[j, 0], q[k, 1] - q[j, 1]
            wx, wy = p[i, 0] - q[j, 0], p[i, 1] - q[j, 1]
            dd = dx * dx + dy * dy
            u = min(max((wx * dx + wy * dy) / (dd if dd > 0 else 1.0), 0.0), 1.0)
            best = min(best, math.hypot(p[i, 0] - (q[j, 0] + u * dx),
                                        p[i, 1] - (q[j, 1] + u * dy)))
    return best


@njit(cache=True, nogil=True)
def _rect_circle(x: float, y: float, c: float, s: float, length: float, width: float,
                 px: float, py: float, diameter: float) -> float:
    dx, dy = px - x, py - y
    ox = max(abs(c * dx + s * dy) - 0.5 * length, 0.0)
    oy = max(abs(-s * dx + c * dy) - 0.5 * width, 0.0)
    return max(math.hypot(ox, oy) - 0.5 * diameter, 0.0)


@njit(cache=True, nogil=True)
def _gaps_kernel(ax: FloatArray, ay: FloatArray, ac: FloatArray, as_: FloatArray,
                 al: FloatArray, aw: FloatArray, acircle: BoolArray, bx: FloatArray,
                 by: FloatArray, bc: FloatArray, bs: FloatArray, bl: FloatArray,
                 bw: FloatArray, bcircle: BoolArray) -> FloatArray:
    """`footprint_gaps` pair by pair (headings given by their cosines and sines)."""
    out = np.zeros(ax.shape[0])
    for i in range(ax.shape[0]):
        out[i] = _pair_gap(ax[i], ay[i], ac[i], as_[i], al[i], aw[i], acircle[i], bx[i],
                           by[i], bc[i], bs[i], bl[i], bw[i], bcircle[i])
    return out


@njit(cache=True, nogil=True)
def _pair_gap(ax: float, ay: float, ac: float, as_: float, al: float, aw: float,
              acircle: bool, bx: float, by: float, bc: float, bs: float, bl: float,
              bw: float, bcircle: bool) -> float:
    """The gap between two footprints [m] (see `footprint_gaps`)."""
    if acircle and bcircle:
        return max(math.hypot(bx - ax, by - ay) - 0.5 * (aw + bw), 0.0)
    if bcircle:
        return _rect_circle(ax, ay, ac, as_, al, aw, bx, by, bw)
    if acircle:
        return _rect_circle(bx, by, bc, bs, bl, bw, ax, ay, aw)
    ca = _corners(ax, ay, ac, as_, al, aw)
    cb = _corners(bx, by, bc, bs, bl, bw)
    if not (_separated(ca, ca, cb) or _separated(cb, ca, cb)):
        return 0.0
    return min(_corner_edge_distance(ca, cb), _corner_edge_distance(cb, ca))


def rectangle_gaps(x_m: float, y_m: float, heading_rad: float, length_m: float,
                   width_m: float, others: Footprints, index: NDArray[np.intp]
                   ) -> FloatArray:
    """`footprint_gaps` of one rectangle, centred on (x, y), against the footprints
    others[index] [m]: the same distances, without building the pairs."""
    return _rectangle_gaps_kernel(x_m, y_m, math.cos(heading_rad), math.sin(heading_rad),
                                  length_m, width_m, others.x, others.y,
                                  np.cos(others.heading), np.sin(others.heading),
                                  others.length, others.width, others.circle,
                                  np.asarray(index, dtype=np.intp))


@njit(cache=True, nogil=True)
def _rectangle_gaps_kernel(x: float, y: float, c: float, s: float, length: float,
                           width: float, bx: FloatArray, by: FloatArray, bc: FloatArray,
                           bs: FloatArray, bl: FloatArray, bw: FloatArray,
                           bcircle: BoolArray, index: NDArray[np.intp]) -> FloatArray:
    out = np.empty(index.shape[0])
    for k in range(index.shape[0]):
        j = index[k]
        out[k] = _pair_gap(x, y, c, s, length, width, False, bx[j], by[j], bc[j], bs[j],
                           bl[j], bw[j], bcircle[j])
    return out


def signed_distances(fp: Footprints, px_m: float, py_m: float) -> FloatArray:
    """Signed distance of a point to each footprint [m]: negative inside, 0 on the border."""
    dx, dy = px_m - fp.x, py_m - fp.y
    c, s = np.cos(fp.heading), np.sin(fp.heading)
    ox = np.abs(c * dx + s * dy) - 0.5 * fp.length
    oy = np.abs(-s * dx + c * dy) - 0.5 * fp.width
    rect = np.where((ox > 0) | (oy > 0), np.hypot(np.maximum(ox, 0), np.maximum(oy, 0)),
                    np.maximum(ox, oy))
    circ = np.hypot(dx, dy) - 0.5 * fp.width
    return np.asarray(np.where(fp.circle, circ, rect), dtype=np.float64)


def body_distance(body: Footprints, x_m: FloatArray, y_m: FloatArray) -> FloatArray:
    """Signed distance from points (N,) to the nearest of the rectangles of `body` (M,)
    [m]: negative inside, `inf` when there is none (`signed_distances` for one point and
    any footprint)."""
    if len(body) == 0:
        return np.full(np.shape(x_m), np.inf)
    return _body_distance_kernel(body.x, body.y, np.cos(body.heading), np.sin(body.heading),
                                 body.length, body.width,
                                 np.asarray(x_m, dtype=np.float64).ravel(),
                                 np.asarray(y_m, dtype=np.float64).ravel())


@njit(cache=True, nogil=True)
def _body_distance_kernel(bx: FloatArray, by: FloatArray, c: FloatArray, s: FloatArray,
                          length: FloatArray, width: FloatArray, x: FloatArray,
                          y: FloatArray) -> FloatArray:
    """`body_distance` over rectangles at (bx, by) with headings of cosine c and sine s."""
    out = np.empty(x.shape[0])
    for i in range(x.shape[0]):
        out[i] = point_body_distance(x[i], y[i], bx, by, c, s, length, width)
    return out


@njit(cache=True, nogil=True)
def point_body_distance(x: float, y: float, bx: FloatArray, by: FloatArray, c: FloatArray,
                        s: FloatArray, length: FloatArray, width: FloatArray) -> float:
    """`body_distance` of one point, for compiled callers: the rectangles at (bx, by) with
    headings of cosine c and sine s, sides length x width [m] (inf for none)."""
    best = np.inf
    for j in range(bx.shape[0]):
        dx, dy = x - bx[j], y - by[j]
        ox = abs(c[j] * dx + s[j] * dy) - 0.5 * length[j]
        oy = abs(-s[j] * dx + c[j] * dy) - 0.5 * width[j]
        best = min(best, math.hypot(max(ox, 0.0), max(oy, 0.0)) + min(max(ox, oy), 0.0))
    return best
