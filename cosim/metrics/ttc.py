"""Time to collision (TTC) of the cybercar with the road users around it, and the conflict
episodes it makes, from ground truth after a run.

The TTC of two footprints (`cosim.footprints`) is the first time they touch if both keep
their velocity vectors and headings, computed exactly: a swept separating-axis test for
two rectangles, a ray cast into the radius-grown rectangle for a circle, so its error is
that of floating point only. Over a run it is taken at every neighbour sample
(`ttc_samples`); an episode with one road user is a stretch of samples below a threshold
(`conflicts`).

Frames and units: net coordinates [m], headings [rad], times [s], speeds [m/s].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cosim.footprints import TOUCH_M, Footprints, RoadUserState, by_shape
from cosim.geometry import FloatArray
from cosim.metrics.truth import (
    EgoTrack,
    NeighbourArrays,
    as_neighbour_arrays,
    default_max_gap_s,
    within_track,
)

_EPS_SPEED = 1e-12
"""Relative speeds below this are treated as exactly zero [m/s]."""


def _slab(d: FloatArray, s: FloatArray, r: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Interval of times t where |d + s t| <= r (+ TOUCH_M): (lo, hi); empty as (inf,
    -inf)."""
    r = r + TOUCH_M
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
    """Interval of times t where |p + w t| <= r (+ TOUCH_M): (lo, hi); empty as (inf,
    -inf)."""
    r = r + TOUCH_M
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
    out = by_shape(ego, other, np.full(n, np.inf), _ttc_rect_rect, _ttc_rect_circle,
                   _ttc_circle_circle)
    out[out > horizon_s] = np.inf
    return out


def time_to_collision(ego_state: RoadUserState, other_state: RoadUserState,
                      horizon_s: float = 10.0) -> float:
    """Time to collision of two footprints keeping their velocity vectors and headings [s].

    Both footprints translate at constant velocity (speed along their heading); the result is
    the first time their footprints touch (see the module's docstring). 0 if they already
    overlap, inf if they do not meet within `horizon_s` [s].
    """
    ttc = time_to_collision_many(Footprints.from_states([ego_state]),
                                 Footprints.from_states([other_state]), horizon_s)
    return float(ttc[0])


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
    users = within_track(ego, as_neighbour_arrays(neighbours))
    at = ego.sample(users.t)
    ttc = time_to_collision_many(at.footprints(), users.footprints, horizon_s)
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
    gap = default_max_gap_s(users.t) if max_gap_s is None else max_gap_s
    below = s.ttc < threshold_s
    new_run = users.run_starts(gap)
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
                            float(s.ego_speed[k]), float(users.footprints.speed[k])))
    out.sort(key=lambda c: (c.start_s, c.other))
    return out

