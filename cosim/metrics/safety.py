"""Safety metrics of one cybercar, from ground truth, after a run.

Everything here is measured on the *true* motion recorded by the simulation: the onboard
software (what the cybercar believed) plays no part.

Frames and units: net coordinates (x east, y north) [m], headings [rad] counter-clockwise
from +x, times [s], speeds [m/s] (along the heading, >= 0), accelerations [m/s^2].

Footprints. The cybercar (the *ego*) is an oriented rectangle ``length_m`` x ``width_m``
whose centre lies ``rear_axle_to_centre_m`` ahead of the middle of its rear axle (the point
its trajectory is recorded at). A road user around it is an oriented rectangle centred on its
recorded (x, y), or, for a ``pedestrian``, a circle of radius ``width / 2``.

Inputs:

- the ego trajectory, an `EgoTrack` (30 Hz in a run);
- the road users around it (``neighbours.parquet`` rows of this cybercar, 10 Hz): a pyarrow
  Table, a pandas DataFrame or a mapping of columns ``t, other, kind, x, y, heading, speed,
  length, width`` (see `as_neighbour_arrays`);
- the contact events of the run (computed during the run by `cosim.world.contacts`).

Metrics:

- time to collision (TTC): exact swept test under constant velocities (`time_to_collision`);
- footprint-to-footprint minimum distances (`minimum_distances`);
- TTC conflict episodes (`conflicts`) and the run's minimum TTC (`min_ttc_s`);
- post-encroachment times where paths cross (`post_encroachment_times`);
- emergency braking episodes (`emergency_stops`) and time at standstill (`time_stopped_s`);
- the ``safety`` block of a cybercar in summary.json (`safety_metrics`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import shapely
from numpy.typing import ArrayLike, NDArray

from cosim.geometry import FloatArray, rectangle_corners, wrap_angles

BoolArray = NDArray[np.bool_]

PEDESTRIAN = "pedestrian"
"""Kind of a road user drawn as a circle; every other kind is an oriented rectangle."""

NEIGHBOUR_COLUMNS = ("t", "other", "kind", "x", "y", "heading", "speed", "length", "width")
"""Columns read from the neighbours table."""

_TIME_TOL_S = 1e-9
"""Slack on time comparisons (sample times are sums of float steps) [s]."""

_EPS_SPEED = 1e-12
"""Relative speeds below this are treated as exactly zero [m/s]."""


# ---------------------------------------------------------------------- footprints


@dataclass(frozen=True)
class RoadUserState:
    """One footprint at one instant, moving along its heading.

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
    """Many footprints (N,), as arrays: the vectorised form of `RoadUserState`.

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


# ---------------------------------------------------------------------- ego track


@dataclass(frozen=True, eq=False)
class EgoPoses:
    """Poses of the cybercar at given times (in any order), e.g. sampled from an `EgoTrack`.

    Attributes:
        t: times [s].
        x, y: middle of the rear axle, net frame [m].
        heading: heading, counter-clockwise from +x [rad].
        speed: speed along the heading, >= 0 [m/s].
        length_m, width_m: footprint rectangle [m].
        rear_axle_to_centre_m: distance from the rear axle to the footprint centre, along
            the heading [m].
    """

    t: FloatArray
    x: FloatArray
    y: FloatArray
    heading: FloatArray
    speed: FloatArray
    length_m: float = 2.4
    width_m: float = 1.2
    rear_axle_to_centre_m: float = 0.85

    def __post_init__(self) -> None:
        n = None
        for name in ("t", "x", "y", "heading", "speed"):
            value = np.asarray(getattr(self, name), dtype=np.float64)
            if value.ndim != 1:
                raise ValueError(f"{type(self).__name__}.{name} must be one-dimensional")
            if n is not None and value.shape[0] != n:
                raise ValueError(f"{type(self).__name__} arrays must have the same length")
            n = value.shape[0]
            object.__setattr__(self, name, value)

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def centre_x(self) -> FloatArray:
        """x of the footprint centre [m]."""
        return self.x + self.rear_axle_to_centre_m * np.cos(self.heading)

    @property
    def centre_y(self) -> FloatArray:
        """y of the footprint centre [m]."""
        return self.y + self.rear_axle_to_centre_m * np.sin(self.heading)

    def footprints(self) -> Footprints:
        """The ego's footprint at each pose (rectangles centred on the footprint centre)."""
        n = len(self)
        return Footprints(self.centre_x, self.centre_y, self.heading, self.speed,
                          np.full(n, float(self.length_m)), np.full(n, float(self.width_m)),
                          np.zeros(n, dtype=bool))


@dataclass(frozen=True, eq=False)
class EgoTrack(EgoPoses):
    """The true trajectory of the cybercar: `EgoPoses` at strictly increasing times.

    At least one sample; t [s] strictly increasing (30 Hz in a run).
    """

    def __post_init__(self) -> None:
        super().__post_init__()
        if len(self) == 0:
            raise ValueError("EgoTrack needs at least one sample")
        if np.any(np.diff(self.t) <= 0):
            raise ValueError("EgoTrack.t must be strictly increasing")

    def covers(self, times: ArrayLike) -> BoolArray:
        """True where a time lies within the recorded span [t[0], t[-1]]."""
        tt = np.asarray(times, dtype=np.float64)
        return np.asarray((tt >= self.t[0] - _TIME_TOL_S) & (tt <= self.t[-1] + _TIME_TOL_S))

    def sample(self, times: ArrayLike, method: Literal["linear", "nearest"] = "linear"
               ) -> EgoPoses:
        """The poses at other times, in their order (clamped to the recorded span).

        Linear interpolation of x, y and speed; headings are interpolated on the circle
        (along the shorter arc between samples). ``nearest`` takes the nearest sample.
        """
        tt = np.atleast_1d(np.asarray(times, dtype=np.float64))
        if method == "nearest":
            i = np.clip(np.searchsorted(self.t, tt), 1, max(len(self) - 1, 1))
            if len(self) == 1:
                j = np.zeros(tt.shape, dtype=np.intp)
            else:
                j = np.where(tt - self.t[i - 1] <= self.t[i] - tt, i - 1, i)
            x, y, h, v = self.x[j], self.y[j], self.heading[j], self.speed[j]
        elif method == "linear":
            x = np.interp(tt, self.t, self.x)
            y = np.interp(tt, self.t, self.y)
            h = wrap_angles(np.interp(tt, self.t, np.unwrap(self.heading)))
            v = np.interp(tt, self.t, self.speed)
        else:
            raise ValueError(f"unknown sampling method {method!r}")
        return EgoPoses(tt, x, y, h, v, self.length_m, self.width_m,
                        self.rear_axle_to_centre_m)

    def between(self, start_s: float, end_s: float) -> EgoTrack | None:
        """The samples within [start, end] [s]; None if there is none."""
        keep = (self.t >= start_s - _TIME_TOL_S) & (self.t <= end_s + _TIME_TOL_S)
        if not keep.any():
            return None
        return EgoTrack(self.t[keep], self.x[keep], self.y[keep], self.heading[keep],
                        self.speed[keep], self.length_m, self.width_m,
                        self.rear_axle_to_centre_m)

    def state_at(self, t_s: float) -> RoadUserState:
        """The ego's footprint state at one time (linear interpolation)."""
        s = self.sample([t_s])
        return RoadUserState(float(s.centre_x[0]), float(s.centre_y[0]), float(s.heading[0]),
                             float(s.speed[0]), self.length_m, self.width_m)


# ---------------------------------------------------------------------- neighbours


@dataclass(frozen=True, eq=False)
class NeighbourArrays:
    """The road users around the ego, as arrays sorted by (other, t).

    Attributes:
        t: sample times [s]; other: road user ids; kind: ``pedestrian`` or a SUMO vehicle
            class; x, y: footprint centres [m]; heading [rad]; speed [m/s]; length, width [m].
    """

    t: FloatArray
    other: NDArray[np.str_]
    kind: NDArray[np.str_]
    x: FloatArray
    y: FloatArray
    heading: FloatArray
    speed: FloatArray
    length: FloatArray
    width: FloatArray

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def footprints(self) -> Footprints:
        """The footprints of all rows."""
        return Footprints(self.x, self.y, self.heading, self.speed, self.length, self.width,
                          np.asarray(self.kind == PEDESTRIAN))

    def take(self, index: ArrayLike) -> NeighbourArrays:
        """The rows at `index` (integer indices or a boolean mask), order kept."""
        i = np.asarray(index)
        return NeighbourArrays(self.t[i], self.other[i], self.kind[i], self.x[i], self.y[i],
                               self.heading[i], self.speed[i], self.length[i], self.width[i])

    def runs(self, max_gap_s: float) -> list[tuple[int, int]]:
        """Runs of consecutive rows of one road user: [(start, stop)] row slices.

        A run ends where the user changes or where its samples are more than `max_gap_s`
        apart (the user went out of sight).
        """
        n = len(self)
        if n == 0:
            return []
        new = np.ones(n, dtype=bool)
        new[1:] = (self.other[1:] != self.other[:-1]) | (np.diff(self.t) > max_gap_s)
        starts = np.flatnonzero(new)
        stops = np.append(starts[1:], n)
        return [(int(a), int(b)) for a, b in zip(starts, stops, strict=True)]


def _column(table: Any, name: str, text: bool) -> NDArray[Any]:
    if isinstance(table, pa.Table):
        col = table.column(name)
        if text:
            col = pc.cast(col, pa.string())
            return np.asarray(col.to_numpy(), dtype=str)
        return np.asarray(col.to_numpy(), dtype=np.float64)
    values = np.asarray(table[name])
    return values.astype(str) if text else values.astype(np.float64)


def as_neighbour_arrays(table: object, cybercar_id: str | None = None) -> NeighbourArrays:
    """The neighbours table as sorted arrays.

    Args:
        table: a pyarrow Table, a pandas DataFrame, a mapping of column arrays, or an already
            converted `NeighbourArrays` (returned as is), with the columns
            `NEIGHBOUR_COLUMNS`; None for no road user at all.
        cybercar_id: keep only the rows of this cybercar (needs a ``cybercar`` column, as in
            neighbours.parquet); None keeps every row.

    Rows with a non-finite number are dropped; the rest are sorted by (other, t).
    """
    if isinstance(table, NeighbourArrays):
        return table
    if table is None:
        empty = np.zeros(0)
        no_text = np.zeros(0, dtype=str)
        return NeighbourArrays(empty, no_text, no_text, empty, empty, empty, empty, empty,
                               empty)
    cols = {name: _column(table, name, name in ("other", "kind")) for name in NEIGHBOUR_COLUMNS}
    keep = np.ones(cols["t"].shape[0], dtype=bool)
    if cybercar_id is not None:
        keep &= _column(table, "cybercar", True) == cybercar_id
    for name in NEIGHBOUR_COLUMNS:
        if name not in ("other", "kind"):
            keep &= np.isfinite(cols[name])
    order = np.flatnonzero(keep)
    order = order[np.lexsort((cols["t"][order], cols["other"][order]))]
    c = {name: value[order] for name, value in cols.items()}
    return NeighbourArrays(c["t"], c["other"], c["kind"], c["x"], c["y"], c["heading"],
                           c["speed"], c["length"], c["width"])


def _default_max_gap_s(t: FloatArray) -> float:
    """1.5 sampling periods of the neighbours table (median step of its distinct times)."""
    steps = np.diff(np.unique(t))
    steps = steps[steps > 1e-6]
    return 1.5 * float(np.median(steps)) if len(steps) else math.inf


# ---------------------------------------------------------------------- time to collision


def _slab(d: FloatArray, s: FloatArray, r: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Interval of times t where |d + s t| <= r: (lo, hi); empty as (inf, -inf)."""
    moving = np.abs(s) > _EPS_SPEED
    rate = np.where(moving, s, 1.0)
    t1 = (-r - d) / rate
    t2 = (r - d) / rate
    inside = np.abs(d) <= r
    lo = np.where(moving, np.minimum(t1, t2), np.where(inside, -np.inf, np.inf))
    hi = np.where(moving, np.maximum(t1, t2), np.where(inside, np.inf, -np.inf))
    return lo, hi


def _disc(px: FloatArray, py: FloatArray, wx: FloatArray, wy: FloatArray, r: FloatArray
          ) -> tuple[FloatArray, FloatArray]:
    """Interval of times t where |p + w t| <= r: (lo, hi); empty as (inf, -inf)."""
    a = wx * wx + wy * wy
    b = px * wx + py * wy
    c = px * px + py * py - r * r
    moving = a > _EPS_SPEED**2
    aa = np.where(moving, a, 1.0)
    disc = b * b - a * c
    root = np.sqrt(np.maximum(disc, 0.0))
    hit = disc >= 0
    lo = np.where(moving, np.where(hit, (-b - root) / aa, np.inf),
                  np.where(c <= 0, -np.inf, np.inf))
    hi = np.where(moving, np.where(hit, (-b + root) / aa, -np.inf),
                  np.where(c <= 0, np.inf, -np.inf))
    return lo, hi


def _first_contact(lo: FloatArray, hi: FloatArray) -> FloatArray:
    """First time >= 0 in [lo, hi]; inf if the interval is empty or in the past."""
    valid = (lo <= hi) & (hi >= 0)
    return np.asarray(np.where(valid, np.maximum(lo, 0.0), np.inf), dtype=np.float64)


def _ttc_rect_rect(a: Footprints, b: Footprints) -> FloatArray:
    """Swept separating-axis test between rectangles a[i] and b[i] (pure translations).

    Under constant velocities the relative motion is a translation, so the rectangles overlap
    at time t iff their projections overlap on each of the 4 edge normals; on each axis that
    is an interval of t, and the contact interval is the intersection of the 4.
    """
    va, vb = a.velocity(), b.velocity()
    wx, wy = vb[0] - va[0], vb[1] - va[1]
    dx, dy = b.x - a.x, b.y - a.y
    ca, sa = np.cos(a.heading), np.sin(a.heading)
    cb, sb = np.cos(b.heading), np.sin(b.heading)
    lo = np.full(len(a), -np.inf)
    hi = np.full(len(a), np.inf)
    for nx, ny in ((ca, sa), (-sa, ca), (cb, sb), (-sb, cb)):
        radius = (0.5 * a.length * np.abs(ca * nx + sa * ny)
                  + 0.5 * a.width * np.abs(-sa * nx + ca * ny)
                  + 0.5 * b.length * np.abs(cb * nx + sb * ny)
                  + 0.5 * b.width * np.abs(-sb * nx + cb * ny))
        l_k, h_k = _slab(dx * nx + dy * ny, wx * nx + wy * ny, radius)
        lo = np.maximum(lo, l_k)
        hi = np.minimum(hi, h_k)
    return _first_contact(lo, hi)


def _ttc_rect_circle(rect: Footprints, circ: Footprints) -> FloatArray:
    """First contact of circles circ[i] with rectangles rect[i] (pure translations).

    In the rectangle's frame the circle's centre moves on a straight line; contact is its
    entry into the rectangle grown by the radius (a rounded rectangle), the union of two
    grown boxes and four corner discs, each entered at an exactly computable time.
    """
    vr, vc = rect.velocity(), circ.velocity()
    wx, wy = vc[0] - vr[0], vc[1] - vr[1]
    dx, dy = circ.x - rect.x, circ.y - rect.y
    c, s = np.cos(rect.heading), np.sin(rect.heading)
    px, py = c * dx + s * dy, -s * dx + c * dy
    qx, qy = c * wx + s * wy, -s * wx + c * wy
    hl, hw, r = 0.5 * rect.length, 0.5 * rect.width, 0.5 * circ.width
    best = np.full(len(rect), np.inf)
    for ex, ey in ((hl + r, hw), (hl, hw + r)):
        lx, hx = _slab(px, qx, ex)
        ly, hy = _slab(py, qy, ey)
        best = np.minimum(best, _first_contact(np.maximum(lx, ly), np.minimum(hx, hy)))
    for kx, ky in ((1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)):
        lo, hi = _disc(px - kx * hl, py - ky * hw, qx, qy, r)
        best = np.minimum(best, _first_contact(lo, hi))
    return best


def _ttc_circle_circle(a: Footprints, b: Footprints) -> FloatArray:
    va, vb = a.velocity(), b.velocity()
    lo, hi = _disc(b.x - a.x, b.y - a.y, vb[0] - va[0], vb[1] - va[1],
                   0.5 * (a.width + b.width))
    return _first_contact(lo, hi)


def time_to_collision_many(ego: Footprints, other: Footprints, horizon_s: float = 10.0
                           ) -> FloatArray:
    """Vectorised `time_to_collision` of pairs (ego[i], other[i]) [s], shape (N,).

    Either side may hold rectangles or circles. 0 where the footprints already overlap (or
    touch), inf where they do not meet within `horizon_s`.
    """
    n = len(ego)
    if len(other) != n:
        raise ValueError("ego and other must hold the same number of footprints")
    out = _by_shape(ego, other, np.full(n, np.inf), _ttc_rect_rect, _ttc_rect_circle,
                    _ttc_circle_circle)
    out[out > horizon_s] = np.inf
    return out


PairFunction = Callable[["Footprints", "Footprints"], FloatArray]


def _by_shape(a: Footprints, b: Footprints, out: FloatArray, rect_rect: PairFunction,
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


def time_to_collision(ego_state: RoadUserState, other_state: RoadUserState,
                      horizon_s: float = 10.0) -> float:
    """Time to collision of two footprints keeping their velocity vectors and headings [s].

    Both footprints translate at constant velocity (speed along their heading); the result is
    the first time their footprints touch, computed exactly (a swept separating-axis test for
    two rectangles, a ray cast into the radius-grown rectangle for a circle), so its error is
    that of floating point only. 0 if they already overlap, inf if they do not meet within
    `horizon_s` [s].
    """
    ttc = time_to_collision_many(Footprints.from_states([ego_state]),
                                 Footprints.from_states([other_state]), horizon_s)
    return float(ttc[0])


# ---------------------------------------------------------------------- distances


def _point_segment_distance(p: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """Distances from points p (..., 2) to segments [a, b] (..., 2), broadcast [m]."""
    d = b - a
    ap = p - a
    dd = np.sum(d * d, axis=-1)
    u = np.clip(np.sum(ap * d, axis=-1) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    foot = a + u[..., None] * d
    return np.asarray(np.hypot(*np.moveaxis(p - foot, -1, 0)), dtype=np.float64)


def _rectangles_overlap_pairwise(ca: FloatArray, cb: FloatArray) -> BoolArray:
    """Separating-axis test of rectangles ca[i] and cb[i], corners (N, 4, 2); touching counts."""
    overlap = np.ones(ca.shape[0], dtype=bool)
    for poly in (ca, cb):
        for k in range(2):
            edge = poly[:, k + 1] - poly[:, k]
            axis = np.stack([-edge[:, 1], edge[:, 0]], axis=-1)
            pa_ = np.einsum("nij,nj->ni", ca, axis)
            pb_ = np.einsum("nij,nj->ni", cb, axis)
            separated = (pa_.max(axis=1) < pb_.min(axis=1)) | (pb_.max(axis=1) < pa_.min(axis=1))
            overlap &= ~separated
    return overlap


def _rect_rect_gap(a: Footprints, b: Footprints) -> FloatArray:
    ca, cb = a.corners(), b.corners()
    ea, eb = np.roll(ca, -1, axis=1), np.roll(cb, -1, axis=1)
    # corners of one against edges of the other: (N, 4 corners, 4 edges)
    d1 = _point_segment_distance(ca[:, :, None, :], cb[:, None, :, :], eb[:, None, :, :])
    d2 = _point_segment_distance(cb[:, :, None, :], ca[:, None, :, :], ea[:, None, :, :])
    gap = np.minimum(d1.min(axis=(1, 2)), d2.min(axis=(1, 2)))
    return np.asarray(np.where(_rectangles_overlap_pairwise(ca, cb), 0.0, gap),
                      dtype=np.float64)


def _rect_circle_gap(rect: Footprints, circ: Footprints) -> FloatArray:
    c, s = np.cos(rect.heading), np.sin(rect.heading)
    dx, dy = circ.x - rect.x, circ.y - rect.y
    px, py = c * dx + s * dy, -s * dx + c * dy
    ox = np.maximum(np.abs(px) - 0.5 * rect.length, 0.0)
    oy = np.maximum(np.abs(py) - 0.5 * rect.width, 0.0)
    return np.asarray(np.maximum(np.hypot(ox, oy) - 0.5 * circ.width, 0.0), dtype=np.float64)


def footprint_gaps(a: Footprints, b: Footprints) -> FloatArray:
    """Footprint-to-footprint distances of pairs (a[i], b[i]) [m], 0 where they touch."""
    n = len(a)
    if len(b) != n:
        raise ValueError("a and b must hold the same number of footprints")
    return _by_shape(a, b, np.zeros(n), _rect_rect_gap, _rect_circle_gap, _circle_circle_gap)


def _circle_circle_gap(a: Footprints, b: Footprints) -> FloatArray:
    return np.asarray(np.maximum(np.hypot(b.x - a.x, b.y - a.y) - 0.5 * (a.width + b.width),
                                 0.0), dtype=np.float64)


def _within_track(ego: EgoTrack, users: NeighbourArrays) -> NeighbourArrays:
    return users.take(np.flatnonzero(ego.covers(users.t)))


def minimum_distances(ego: EgoTrack, neighbours: object) -> tuple[float | None, float | None]:
    """Smallest footprint gaps over the run: (to pedestrians, to vehicles) [m].

    Gaps are taken at the neighbour sample times within the ego's recorded span (the ego is
    interpolated there); 0 when the footprints touch; None for a kind never seen.
    """
    users = _within_track(ego, as_neighbour_arrays(neighbours))
    if len(users) == 0:
        return None, None
    gaps = footprint_gaps(ego.sample(users.t).footprints(), users.footprints())
    walking = users.kind == PEDESTRIAN
    ped = float(gaps[walking].min()) if walking.any() else None
    veh = float(gaps[~walking].min()) if (~walking).any() else None
    return ped, veh


# ---------------------------------------------------------------------- TTC over a run


@dataclass(frozen=True, eq=False)
class TTCSamples:
    """TTC of the ego with each road user at each neighbour sample, sorted by (other, t).

    Attributes:
        users: the neighbour rows used (within the ego's recorded span).
        ttc: time to collision at each row [s], inf when none within the horizon.
        ego_speed: ego speed at each row's time [m/s].
    """

    users: NeighbourArrays
    ttc: FloatArray
    ego_speed: FloatArray


def ttc_samples(ego: EgoTrack, neighbours: object, horizon_s: float = 10.0) -> TTCSamples:
    """TTC with every road user at every neighbour sample time (vectorised)."""
    users = _within_track(ego, as_neighbour_arrays(neighbours))
    at = ego.sample(users.t)
    ttc = time_to_collision_many(at.footprints(), users.footprints(), horizon_s)
    return TTCSamples(users, ttc, at.speed)


def min_ttc_s(ego: EgoTrack, neighbours: object, horizon_s: float = 10.0,
              samples: TTCSamples | None = None) -> float | None:
    """Smallest TTC over the run [s]; None if it was never finite (within the horizon)."""
    s = ttc_samples(ego, neighbours, horizon_s) if samples is None else samples
    finite = s.ttc[np.isfinite(s.ttc)]
    return float(finite.min()) if len(finite) else None


@dataclass(frozen=True)
class Conflict:
    """An episode of TTC below the threshold with one road user.

    Attributes:
        other, kind: the road user.
        start_s, end_s: first and last neighbour sample of the episode with TTC below the
            threshold [s].
        min_ttc_s: smallest TTC in the episode [s]; t_min_ttc_s: when [s].
        cybercar_speed_mps, other_speed_mps: speeds then [m/s].
    """

    other: str
    kind: str
    start_s: float
    end_s: float
    min_ttc_s: float
    t_min_ttc_s: float
    cybercar_speed_mps: float
    other_speed_mps: float


def conflicts(ego: EgoTrack, neighbours: object, threshold_s: float = 1.5, *,
              horizon_s: float = 10.0, max_gap_s: float | None = None,
              samples: TTCSamples | None = None) -> list[Conflict]:
    """TTC conflict episodes, in order of start time.

    An episode with one road user begins at the first neighbour sample where the TTC is
    below `threshold_s` [s], and ends at the last one before it rises to the threshold or
    above again, or before the user disappears (no sample for more than `max_gap_s` [s],
    default 1.5 sampling periods of the table).

    Args:
        samples: TTCs already computed by `ttc_samples` (then `neighbours` is not read).
    """
    s = ttc_samples(ego, neighbours, horizon_s) if samples is None else samples
    users = s.users
    n = len(users)
    if n == 0:
        return []
    gap = _default_max_gap_s(users.t) if max_gap_s is None else max_gap_s
    below = s.ttc < threshold_s
    new_run = np.ones(n, dtype=bool)
    new_run[1:] = (users.other[1:] != users.other[:-1]) | (np.diff(users.t) > gap)
    prev_below = np.zeros(n, dtype=bool)
    prev_below[1:] = below[:-1]
    starts = np.flatnonzero(below & (new_run | ~prev_below))
    next_below = np.zeros(n, dtype=bool)
    next_below[:-1] = below[1:] & ~new_run[1:]
    ends = np.flatnonzero(below & ~next_below)
    out = []
    for a, b in zip(starts, ends, strict=True):
        k = int(a + np.argmin(s.ttc[a:b + 1]))
        out.append(Conflict(str(users.other[a]), str(users.kind[a]), float(users.t[a]),
                            float(users.t[b]), float(s.ttc[k]), float(users.t[k]),
                            float(s.ego_speed[k]), float(users.speed[k])))
    out.sort(key=lambda c: (c.start_s, c.other))
    return out


# ---------------------------------------------------------------------- post-encroachment


@dataclass(frozen=True)
class Encroachment:
    """The post-encroachment time (PET) at one crossing of the ego's path with a user's.

    Attributes:
        other, kind: the road user.
        x_m, y_m: the crossing point of the two footprint-centre paths [m].
        pet_s: time from the first one's footprint leaving the point to the second one's
            footprint reaching it [s]; 0 if both covered it at once (a collision).
        first: who passed the point first, ``cybercar`` or ``other``.
        cybercar_interval_s, other_interval_s: when each footprint covered the point [s].
    """

    other: str
    kind: str
    x_m: float
    y_m: float
    pet_s: float
    first: Literal["cybercar", "other"]
    cybercar_interval_s: tuple[float, float]
    other_interval_s: tuple[float, float]


def _signed_distance(fp: Footprints, px: float, py: float) -> FloatArray:
    """Signed distance of a point to each footprint [m]: negative inside, 0 on the border."""
    dx, dy = px - fp.x, py - fp.y
    c, s = np.cos(fp.heading), np.sin(fp.heading)
    ox = np.abs(c * dx + s * dy) - 0.5 * fp.length
    oy = np.abs(-s * dx + c * dy) - 0.5 * fp.width
    rect = np.where((ox > 0) | (oy > 0), np.hypot(np.maximum(ox, 0), np.maximum(oy, 0)),
                    np.maximum(ox, oy))
    circ = np.hypot(dx, dy) - 0.5 * fp.width
    return np.asarray(np.where(fp.circle, circ, rect), dtype=np.float64)


def _coverage(t: FloatArray, f: FloatArray, i: int, t_pass: float) -> tuple[float, float]:
    """When a footprint covers a point it passes between samples i and i+1 [s].

    `f` is the signed distance of the point to the footprint at each sample; the entry and
    exit are the zero crossings of `f` (linearly interpolated between samples) around the
    passing time. A covering that goes on at an end of the record is cut there.
    """
    inside = f <= 0
    n = len(f)
    if inside[i]:
        j = i
    elif inside[i + 1]:
        j = i + 1
    else:  # a footprint too small for its sampling: covered between samples only
        return t_pass, t_pass
    out_before = np.flatnonzero(~inside[:j])
    a = int(out_before[-1]) + 1 if len(out_before) else 0
    out_after = np.flatnonzero(~inside[j:])
    b = j + int(out_after[0]) - 1 if len(out_after) else n - 1
    if a == 0:
        enter = float(t[0])
    else:
        enter = float(t[a - 1] + f[a - 1] / (f[a - 1] - f[a]) * (t[a] - t[a - 1]))
    if b == n - 1:
        leave = float(t[-1])
    else:
        leave = float(t[b] - f[b] / (f[b + 1] - f[b]) * (t[b + 1] - t[b]))
    return min(enter, t_pass), max(leave, t_pass)


def _segments(x: FloatArray, y: FloatArray) -> FloatArray:
    return np.stack([np.stack([x[:-1], y[:-1]], axis=-1), np.stack([x[1:], y[1:]], axis=-1)],
                    axis=1)


def _pet(ego_iv: tuple[float, float], other_iv: tuple[float, float]
         ) -> tuple[float, Literal["cybercar", "other"]]:
    (e0, e1), (o0, o1) = ego_iv, other_iv
    if e0 <= o1 and o0 <= e1:
        return 0.0, "cybercar" if e0 <= o0 else "other"
    if e1 < o0:
        return o0 - e1, "cybercar"
    return e0 - o1, "other"


def post_encroachment_times(ego: EgoTrack, neighbours: object, *,
                            min_crossing_angle_deg: float = 20.0,
                            max_gap_s: float | None = None) -> list[Encroachment]:
    """Post-encroachment times where a road user's path crosses the ego's.

    Paths are the polylines of the true footprint centres (the ego's at its own sample rate,
    each user's at the neighbour rate, cut where the user disappears for more than
    `max_gap_s`). Only crossings count: the two paths must intersect at an angle of at least
    `min_crossing_angle_deg`, so a follower or a leader on the same lane (nearly collinear
    paths) gives none. At each crossing point P, each footprint's covering interval of P is
    found from the signed distance of P to the footprint at each sample (zero crossings
    interpolated linearly), and PET = entry of the second - exit of the first [s], 0 if the
    intervals overlap. Crossings of one user whose covering intervals overlap on both sides
    are one encounter: the smallest PET is kept.

    Returns:
        The encroachments in order of time.
    """
    users = _within_track(ego, as_neighbour_arrays(neighbours))
    if len(users) < 2 or len(ego) < 2:
        return []
    gap = _default_max_gap_s(users.t) if max_gap_s is None else max_gap_s
    ex, ey = ego.centre_x, ego.centre_y
    ego_fp = ego.footprints()
    eseg = _segments(ex, ey)
    elen = np.hypot(*(eseg[:, 1] - eseg[:, 0]).T)
    emoving = np.flatnonzero(elen > 1e-9)
    if len(emoving) == 0:
        return []
    tree = shapely.STRtree(np.asarray(shapely.linestrings(eseg[emoving]), dtype=object))
    sin_min = math.sin(math.radians(min_crossing_angle_deg))
    all_fp = users.footprints()
    out: list[Encroachment] = []
    for a, b in users.runs(gap):
        if b - a < 2:
            continue
        ox, oy, ot = users.x[a:b], users.y[a:b], users.t[a:b]
        oseg = _segments(ox, oy)
        olen = np.hypot(*(oseg[:, 1] - oseg[:, 0]).T)
        omoving = np.flatnonzero(olen > 1e-9)
        if len(omoving) == 0:
            continue
        pairs = tree.query(shapely.linestrings(oseg[omoving]), predicate="intersects")
        if pairs.shape[1] == 0:
            continue
        jo, je = omoving[pairs[0]], emoving[pairs[1]]
        p0, r = eseg[je, 0], eseg[je, 1] - eseg[je, 0]
        q0, q = oseg[jo, 0], oseg[jo, 1] - oseg[jo, 0]
        denom = r[:, 0] * q[:, 1] - r[:, 1] * q[:, 0]
        ok = np.abs(denom) >= sin_min * elen[je] * olen[jo]
        if not ok.any():
            continue
        p0, r, q0, q, denom, je, jo = p0[ok], r[ok], q0[ok], q[ok], denom[ok], je[ok], jo[ok]
        qp = q0 - p0
        u = np.clip((qp[:, 0] * q[:, 1] - qp[:, 1] * q[:, 0]) / denom, 0.0, 1.0)
        v = np.clip((qp[:, 0] * r[:, 1] - qp[:, 1] * r[:, 0]) / denom, 0.0, 1.0)
        points = p0 + u[:, None] * r
        te = ego.t[je] + u * (ego.t[je + 1] - ego.t[je])
        to = ot[jo] + v * (ot[jo + 1] - ot[jo])
        fp = all_fp.take(np.arange(a, b))
        found: list[Encroachment] = []
        for k in np.argsort(to, kind="stable"):
            px, py = float(points[k, 0]), float(points[k, 1])
            ego_iv = _coverage(ego.t, _signed_distance(ego_fp, px, py), int(je[k]),
                               float(te[k]))
            other_iv = _coverage(ot, _signed_distance(fp, px, py), int(jo[k]), float(to[k]))
            pet, first = _pet(ego_iv, other_iv)
            enc = Encroachment(str(users.other[a]), str(users.kind[a]), px, py, pet, first,
                               ego_iv, other_iv)
            same = next((m for m, e in enumerate(found)
                         if _overlap(e.cybercar_interval_s, ego_iv)
                         and _overlap(e.other_interval_s, other_iv)), None)
            if same is None:
                found.append(enc)
            elif pet < found[same].pet_s:
                found[same] = enc
        out.extend(found)
    out.sort(key=lambda e: (min(e.cybercar_interval_s[0], e.other_interval_s[0]), e.other))
    return out


def _overlap(one: tuple[float, float], two: tuple[float, float]) -> bool:
    return one[0] <= two[1] and two[0] <= one[1]


# ---------------------------------------------------------------------- speed profile


def _speed_profile(t: ArrayLike, speed: ArrayLike) -> tuple[FloatArray, FloatArray]:
    tt = np.asarray(t, dtype=np.float64)
    vv = np.asarray(speed, dtype=np.float64)
    if tt.shape != vv.shape or tt.ndim != 1:
        raise ValueError("t and speed must be one-dimensional arrays of the same length")
    if np.any(np.diff(tt) <= 0):
        raise ValueError("t must be strictly increasing")
    return tt, vv


def deceleration(t: ArrayLike, speed: ArrayLike, window_s: float = 0.2) -> FloatArray:
    """Deceleration (positive when braking) at each sample [m/s^2], lightly smoothed.

    The slope of the speed over a centred window of `window_s` [s] (the derivative of the
    speed averaged over that window), shortened at the ends of the record: a quantisation
    step q of the speed signal moves it by at most q / window_s.
    """
    tt, vv = _speed_profile(t, speed)
    if len(tt) < 2:
        return np.zeros(len(tt))
    half = 0.5 * window_s
    hi = np.minimum(tt + half, tt[-1])
    lo = np.maximum(tt - half, tt[0])
    span = hi - lo
    dv = np.interp(lo, tt, vv) - np.interp(hi, tt, vv)
    return np.asarray(np.where(span > 0, dv / np.where(span > 0, span, 1.0), 0.0),
                      dtype=np.float64)


def emergency_stops(t: ArrayLike, speed: ArrayLike, decel_threshold_mps2: float = 3.0, *,
                    window_s: float = 0.2, release_fraction: float = 0.8) -> int:
    """Number of braking episodes harder than `decel_threshold_mps2` [m/s^2].

    The deceleration is that of `deceleration` (smoothed over `window_s` [s]). An episode
    begins when it exceeds the threshold and ends when it falls below
    ``release_fraction * threshold`` (hysteresis, so one brake is counted once).

    Args:
        t: sample times, strictly increasing [s]; speed: speed at those times [m/s].
    """
    decel = deceleration(t, speed, window_s)
    if len(decel) == 0:
        return 0
    braking = decel >= release_fraction * decel_threshold_mps2
    hard = decel > decel_threshold_mps2
    run = np.cumsum(braking & ~np.concatenate([[False], braking[:-1]]))
    return len(np.unique(run[hard & braking]))


def time_stopped_s(t: ArrayLike, speed: ArrayLike, below_mps: float = 0.1) -> float:
    """Time spent with the speed below `below_mps` [s].

    Each sampling interval counts in full when the speed is below at both its ends, half when
    at one end only.
    """
    tt, vv = _speed_profile(t, speed)
    if len(tt) < 2:
        return 0.0
    stopped = (vv < below_mps).astype(np.float64)
    return float(np.sum(np.diff(tt) * 0.5 * (stopped[:-1] + stopped[1:])))


# ---------------------------------------------------------------------- summary


SAFETY_KEYS = ("collisions", "collisions_at_fault", "min_distance_pedestrian_m",
               "min_distance_vehicle_m", "min_ttc_s", "conflicts_ttc_below_1_5s",
               "post_encroachment_time_min_s", "emergency_stops", "time_stopped_s",
               "mean_speed_mps", "travel_time_s")
"""Keys of the dict returned by `safety_metrics`, in order."""

AT_FAULT_SPEED_MPS = 0.1
"""A contact counts against the cybercar when it was moving towards the other road user
faster than this [m/s] (``cybercar_closing_mps`` of the contact event; its speed, for events
that do not carry it)."""


def at_fault(event: Mapping[str, Any]) -> bool:
    """Whether a contact event counts against the cybercar: it drove into the other road
    user, rather than standing or being walked or driven into from the side."""
    closing = event.get("cybercar_closing_mps")
    if closing is None:
        closing = event.get("cybercar_speed_mps")
    return float(closing or 0.0) > AT_FAULT_SPEED_MPS


def _json_float(value: float | None) -> float | None:
    if value is None or not math.isfinite(value):
        return None
    return float(value)


def safety_metrics(ego: EgoTrack, neighbours: object, contacts: Iterable[Mapping[str, Any]],
                   depart_s: float | None, arrival_s: float | None, *,
                   ttc_threshold_s: float = 1.5, horizon_s: float = 10.0
                   ) -> dict[str, float | int | None]:
    """The ``safety`` block of a cybercar in summary.json.

    Measured over the trip, from departure to arrival (or to the last sample if the cybercar
    never arrived); `depart_s` None means the first sample.

    Args:
        ego: the cybercar's true trajectory.
        neighbours: the road users around it (see `as_neighbour_arrays`).
        contacts: contact events of this cybercar, ``{"t", "other", "kind",
            "cybercar_speed_mps", "other_speed_mps", "cybercar_closing_mps"}``, one per
            contact onset.
        depart_s, arrival_s: departure and arrival times [s].

    Returns:
        A dict with exactly the keys `SAFETY_KEYS`: plain int, float or None (no numpy
        type, no inf or NaN), so it goes through ``json.dumps`` as it is.
    """
    events = list(contacts)
    faults = sum(at_fault(e) for e in events)
    start = float(ego.t[0]) if depart_s is None else float(depart_s)
    end = float(ego.t[-1]) if arrival_s is None else float(arrival_s)
    travel = end - start
    trip = ego.between(start, end)
    out: dict[str, float | int | None] = dict.fromkeys(SAFETY_KEYS)
    out["collisions"] = len(events)
    out["collisions_at_fault"] = int(faults)
    out["travel_time_s"] = _json_float(travel) if travel >= 0 else None
    out["conflicts_ttc_below_1_5s"] = 0
    out["emergency_stops"] = 0
    out["time_stopped_s"] = 0.0
    if trip is None:
        return out
    users = as_neighbour_arrays(neighbours)
    ped, veh = minimum_distances(trip, users)
    samples = ttc_samples(trip, users, horizon_s)
    pets = post_encroachment_times(trip, users)
    distance = float(np.sum(np.diff(trip.t) * 0.5 * (trip.speed[:-1] + trip.speed[1:])))
    out.update({
        "min_distance_pedestrian_m": _json_float(ped),
        "min_distance_vehicle_m": _json_float(veh),
        "min_ttc_s": _json_float(min_ttc_s(trip, users, horizon_s, samples)),
        "conflicts_ttc_below_1_5s": len(conflicts(trip, users, ttc_threshold_s,
                                                  samples=samples)),
        "post_encroachment_time_min_s": _json_float(min(e.pet_s for e in pets)) if pets
        else None,
        "emergency_stops": emergency_stops(trip.t, trip.speed),
        "time_stopped_s": time_stopped_s(trip.t, trip.speed),
        "mean_speed_mps": _json_float(distance / travel) if travel > 0 else None,
    })
    return out
