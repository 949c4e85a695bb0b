"""Time to collision along curved paths: each vehicle keeps its speed and its yaw rate.

The straight-line TTC (`cosim.metrics.ttc`) extrapolates both footprints along their
headings. In a bend that is wrong both ways: a cybercar turning past a standing car is
predicted to drive into it, and a bicycle following it round the bend is predicted to
leave the road. Here each vehicle (the cybercar, cars, bicycles) drives on a circular arc
at its speed and yaw rate (the constant turn rate and velocity model of automotive
tracking), until it has turned a quarter turn (`MAX_TURN_RAD`) counting what it turned
over the last `TURN_HISTORY_S` (a street turn is no longer, and a yaw rate read in one bend
must not make a vehicle circle for the whole horizon), then straight on. Pedestrians walk
straight: they change direction on the spot rather than along arcs (on the demo 94 % of
the 10 Hz samples of those around cc0 show no change of heading at all, the rest jumps of
up to 16 rad/s), so a yaw rate read from them predicts nothing.

How each body turns. The cybercar turns about the middle of its rear axle, which moves
along its heading (the kinematic bicycle); a SUMO vehicle about its footprint centre (SUMO
places it by its front and rear on the lane, so the centre follows the lane). The pivot
is given as its distance behind the footprint centre.

How contact is found. Over a short step both footprints are moved as translations along
the chords of their arcs, at their headings at the step's middle; the swept
separating-axis test of `cosim.metrics.ttc` then finds the first contact within the step
exactly. The step is as long as keeps every point of both footprints within `tolerance_m`
of its true place (the arc's sagitta and the heading's error, bounded together), and
steps are skipped by conservative advancement while the circles that hold the footprints
are apart (no contact can come sooner than their gap over the largest closing speed). A
pair that does not turn is one step: its TTC equals the straight-line one to rounding.

Yaw rates. A road user's is a turn it held over the last two windows of `YAW_WINDOW_S`
of its recorded samples, the smaller of the two rates when they agree in sign, else none:
SUMO's headings kink at the vertices of lane shapes, and a kink turns a vehicle in one
window, not in two. The cybercar's is its true one, the change over one sample of its 30
Hz track.

Where it falls short: a yaw rate says nothing of where the road goes next. A car in a
bend that straightens is predicted to keep turning, into a cybercar standing beside the
straight (`benchmarks/ssm_comparison.py` measures this against SUMO, which follows the
lanes); the conflicts therefore use the straight-line TTC.

Frames and units: net coordinates [m], headings [rad], yaw rates [rad/s], times [s].
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from cosim.footprints import TOUCH_M, Footprints
from cosim.geometry import FloatArray
from cosim.metrics.truth import (
    EgoTrack,
    NeighbourArrays,
    as_neighbour_arrays,
    default_max_gap_s,
    within_track,
)
from cosim.metrics.ttc import TTCSamples

MAX_TURN_RAD = 0.5 * math.pi
"""A vehicle is predicted to keep turning for at most this heading change, then to drive
straight on [rad]."""
YAW_WINDOW_S = 0.5
"""A road user's yaw rate is the turn it held over two windows of this length [s]."""
TURN_HISTORY_S = 3.0
"""A vehicle's turn so far is its heading change over this much of its past [s]."""
TOLERANCE_M = 0.01
"""Every point of both footprints stays this close to its place on the arcs [m]."""


def road_user_turns(users: NeighbourArrays, window_s: float = YAW_WINDOW_S,
                    history_s: float = TURN_HISTORY_S, max_gap_s: float | None = None
                    ) -> tuple[FloatArray, FloatArray]:
    """Each row's yaw rate and how much more it may turn [rad/s, rad].

    The yaw rate is that of a turn held over the last two windows of `window_s`: the
    heading change over each, per second, the smaller of the two when they agree in sign,
    else 0 (a kink of a lane's shape turns a vehicle in one window, not in two). It may
    turn `MAX_TURN_RAD` less what it has turned over the last `history_s` more. Rows
    reach back within their run only (0 at its first sample); pedestrians do not turn.

    Args:
        users: rows sorted by (other, t) (`as_neighbour_arrays`).
        max_gap_s: samples further apart than this start a new run (default 1.5 sampling
            periods).
    """
    n = len(users)
    if n == 0:
        return np.zeros(0), np.zeros(0)
    gap = default_max_gap_s(users.t) if max_gap_s is None else max_gap_s
    new_run = users.run_starts(gap)
    starts = np.flatnonzero(new_run)
    run_start = np.repeat(starts, np.diff(np.append(starts, n)))
    step = np.zeros(n)
    step[1:] = np.angle(np.exp(1j * np.diff(users.footprints.heading)))
    step[starts] = 0.0
    turned = np.cumsum(step)  # the heading unwrapped: differences within a run are turns
    turned -= turned[run_start]  # from the run's first sample, not the table's
    # the runs laid end to end on one time axis, each shifted past the one before by more
    # than any reach back, so that a search back in time stays within its run
    run = np.cumsum(new_run) - 1
    shift = float(users.t.max() - users.t.min()) + 2.0 * (window_s + history_s) + 1.0
    key = run * shift + (users.t - users.t.min())
    index = np.arange(n)

    def back(rows: NDArray[np.intp], by_s: float) -> NDArray[np.intp]:
        found = np.searchsorted(key, key[rows] - by_s - 1e-9, side="left")
        return np.asarray(np.clip(np.minimum(found, rows), run_start[rows], None),
                          dtype=np.intp)

    one = back(index, window_s)
    recent = _rate(turned, users.t, index, one)
    before = _rate(turned, users.t, one, back(one, window_s))
    rate = np.where(np.sign(recent) == np.sign(before),
                    np.sign(recent) * np.minimum(np.abs(recent), np.abs(before)), 0.0)
    left = np.maximum(MAX_TURN_RAD - np.abs(turned - turned[back(index, history_s)]), 0.0)
    circle = users.footprints.circle
    rate[circle] = 0.0
    left[circle] = 0.0
    return np.asarray(rate, dtype=np.float64), np.asarray(left, dtype=np.float64)


def _rate(turned: FloatArray, t: FloatArray, now: NDArray[np.intp], then: NDArray[np.intp]
          ) -> FloatArray:
    """Heading change per second from rows `then` to rows `now` (0 where no time passed)."""
    elapsed = t[now] - t[then]
    moving = elapsed > 0
    return np.asarray(np.where(moving, (turned[now] - turned[then])
                               / np.where(moving, elapsed, 1.0), 0.0), dtype=np.float64)


def ego_turns(ego: EgoTrack, times: ArrayLike, history_s: float = TURN_HISTORY_S
              ) -> tuple[FloatArray, FloatArray]:
    """The cybercar's true yaw rate at `times` (its heading change over the sample of its
    track before each time) and how much more it may turn (`MAX_TURN_RAD` less what it
    turned over the last `history_s`) [rad/s, rad]."""
    tt = np.atleast_1d(np.asarray(times, dtype=np.float64))
    if len(ego) < 2:
        return np.zeros(tt.shape), np.full(tt.shape, MAX_TURN_RAD)
    heading = np.unwrap(ego.heading)
    rate = np.diff(heading) / np.diff(ego.t)
    i = np.clip(np.searchsorted(ego.t, tt, side="left"), 1, len(ego) - 1)
    turned = np.abs(np.interp(tt, ego.t, heading) - np.interp(tt - history_s, ego.t, heading))
    return (np.asarray(rate[i - 1], dtype=np.float64),
            np.asarray(np.maximum(MAX_TURN_RAD - turned, 0.0), dtype=np.float64))


def time_to_collision_curved_many(ego: Footprints, ego_yaw_rate: ArrayLike,
                                  ego_pivot_m: ArrayLike, other: Footprints,
                                  other_yaw_rate: ArrayLike, horizon_s: float = 10.0, *,
                                  ego_turn_left_rad: ArrayLike = MAX_TURN_RAD,
                                  other_turn_left_rad: ArrayLike = MAX_TURN_RAD,
                                  tolerance_m: float = TOLERANCE_M) -> FloatArray:
    """TTC of pairs (ego[i], other[i]) on curved paths [s], shape (N,).

    Args:
        ego, other: the footprints now; a circle (pedestrian) never turns.
        ego_yaw_rate, other_yaw_rate: yaw rates [rad/s] (scalars or (N,)).
        ego_pivot_m: how far behind its footprint centre the ego turns about [m] (the
            cybercar's `Outline.centre_offset_m`); road users turn about their centre.
        horizon_s: contacts later than this are not looked for [s] (inf: none is left out).
        ego_turn_left_rad, other_turn_left_rad: how much more each turns before it drives
            straight on [rad] (scalars or (N,); `turns_left`).
        tolerance_m: how close to the arcs the footprints are moved [m].

    Returns:
        The first time the footprints touch, 0 where they already do, inf where they do
        not within `horizon_s`.

    Raises:
        ValueError: an input is not finite, or the horizon is negative.
    """
    n = len(ego)
    if len(other) != n:
        raise ValueError("ego and other must hold the same number of footprints")
    if n == 0:
        return np.zeros(0)

    def full(value: ArrayLike) -> FloatArray:
        return np.ascontiguousarray(np.broadcast_to(np.asarray(value, dtype=np.float64), (n,)))

    inputs = [ego.x, ego.y, ego.heading, ego.speed, ego.length, ego.width, other.x, other.y,
              other.heading, other.speed, other.length, other.width, full(ego_yaw_rate),
              full(ego_pivot_m), full(other_yaw_rate), full(ego_turn_left_rad),
              full(other_turn_left_rad)]
    if not all(np.isfinite(values).all() for values in inputs):
        raise ValueError("the footprints, speeds, yaw rates and turns must be finite")
    if math.isnan(horizon_s) or horizon_s < 0.0:
        raise ValueError(f"the horizon must be 0 or more (got {horizon_s})")

    return np.asarray(_curved_kernel(
        ego.x, ego.y, ego.heading, ego.speed, ego.length, ego.width, ego.circle,
        full(ego_yaw_rate), full(ego_pivot_m), full(ego_turn_left_rad),
        other.x, other.y, other.heading, other.speed, other.length, other.width,
        other.circle, full(other_yaw_rate), np.zeros(n), full(other_turn_left_rad),
        float(horizon_s), float(tolerance_m)), dtype=np.float64)


def curved_ttc_samples(ego: EgoTrack, neighbours: object, horizon_s: float = 10.0
                       ) -> TTCSamples:
    """The curved-path TTC with every road user at every neighbour sample (the rows and
    order of `cosim.metrics.ttc.ttc_samples`)."""
    users = within_track(ego, as_neighbour_arrays(neighbours))
    at = ego.sample(users.t)
    ego_rate, ego_left = ego_turns(ego, users.t)
    rate, left = road_user_turns(users)
    ttc = time_to_collision_curved_many(at.footprints(), ego_rate, ego.outline.centre_offset_m,
                                        users.footprints, rate, horizon_s,
                                        ego_turn_left_rad=ego_left, other_turn_left_rad=left)
    return TTCSamples(users, ttc, at.speed)


# ---------------------------------------------------------------------- the kernel


@njit(cache=True, nogil=True)
def _pose(x: float, y: float, heading: float, speed: float, rate: float, pivot: float,
          turn_s: float, t: float) -> tuple[float, float, float]:
    """Footprint centre and heading at time t: the pivot (`pivot` behind the centre) on an
    arc at `rate` for `turn_s`, then straight on."""
    px = x - pivot * math.cos(heading)
    py = y - pivot * math.sin(heading)
    arc = min(t, turn_s) if rate != 0.0 else 0.0
    half = 0.5 * rate * arc
    h = heading + 2.0 * half
    # the chord of the arc, 2 (v / w) sin(w t / 2), written so that it holds for w -> 0
    shrink = math.sin(half) / half if abs(half) > 1e-8 else 1.0 - half * half / 6.0
    chord = speed * arc * shrink
    px += chord * math.cos(heading + half)
    py += chord * math.sin(heading + half)
    rest = t - arc
    if rest > 0.0:
        px += speed * rest * math.cos(h)
        py += speed * rest * math.sin(h)
    return px + pivot * math.cos(h), py + pivot * math.sin(h), h


@njit(cache=True, nogil=True)
def _slab(d: float, s: float, r: float) -> tuple[float, float]:
    """Times t with |d + s t| <= r (+ TOUCH_M): (lo, hi); empty as (inf, -inf)."""
    r = r + TOUCH_M
    if abs(s) > 1e-12:
        t1 = (-r - d) / s
        t2 = (r - d) / s
        return min(t1, t2), max(t1, t2)
    if abs(d) <= r:
        return -math.inf, math.inf
    return math.inf, -math.inf


@njit(cache=True, nogil=True)
def _disc(px: float, py: float, wx: float, wy: float, r: float) -> tuple[float, float]:
    """Times t with |p + w t| <= r (+ TOUCH_M): (lo, hi); empty as (inf, -inf)."""
    r = r + TOUCH_M
    a = wx * wx + wy * wy
    c = px * px + py * py - r * r
    if a <= 1e-24:
        if c <= 0.0:
            return -math.inf, math.inf
        return math.inf, -math.inf
    b = px * wx + py * wy
    disc = b * b - a * c
    if disc < 0.0:
        return math.inf, -math.inf
    root = math.sqrt(disc)
    return (-b - root) / a, (-b + root) / a


@njit(cache=True, nogil=True)
def _first(lo: float, hi: float, span: float) -> float:
    """First time of [lo, hi] within [0, span]; inf if none."""
    if lo <= hi and hi >= 0.0 and lo <= span:
        return max(lo, 0.0)
    return math.inf


@njit(cache=True, nogil=True)
def _swept(ax: float, ay: float, ah: float, al: float, aw: float, acirc: bool,
           bx: float, by: float, bh: float, bl: float, bw: float, bcirc: bool,
           wx: float, wy: float, span: float) -> float:
    """First contact within [0, span] of two footprints, b translating at (wx, wy)
    relative to a."""
    dx, dy = bx - ax, by - ay
    if acirc and bcirc:
        lo, hi = _disc(dx, dy, wx, wy, 0.5 * (aw + bw))
        return _first(lo, hi, span)
    if acirc:  # the rectangle first
        return _swept(bx, by, bh, bl, bw, bcirc, ax, ay, ah, al, aw, acirc, -wx, -wy, span)
    ca, sa = math.cos(ah), math.sin(ah)
    if bcirc:
        px, py = ca * dx + sa * dy, -sa * dx + ca * dy
        qx, qy = ca * wx + sa * wy, -sa * wx + ca * wy
        hl, hw, r = 0.5 * al, 0.5 * aw, 0.5 * bw
        best = math.inf
        lx, hx = _slab(px, qx, hl + r)
        ly, hy = _slab(py, qy, hw)
        best = min(best, _first(max(lx, ly), min(hx, hy), span))
        lx, hx = _slab(px, qx, hl)
        ly, hy = _slab(py, qy, hw + r)
        best = min(best, _first(max(lx, ly), min(hx, hy), span))
        for kx in (1.0, -1.0):
            for ky in (1.0, -1.0):
                lo, hi = _disc(px - kx * hl, py - ky * hw, qx, qy, r)
                best = min(best, _first(lo, hi, span))
        return best
    cb, sb = math.cos(bh), math.sin(bh)
    lo, hi = -math.inf, math.inf
    for k in range(4):
        if k == 0:
            nx, ny = ca, sa
        elif k == 1:
            nx, ny = -sa, ca
        elif k == 2:
            nx, ny = cb, sb
        else:
            nx, ny = -sb, cb
        radius = (0.5 * al * abs(ca * nx + sa * ny) + 0.5 * aw * abs(-sa * nx + ca * ny)
                  + 0.5 * bl * abs(cb * nx + sb * ny) + 0.5 * bw * abs(-sb * nx + cb * ny))
        l_k, h_k = _slab(dx * nx + dy * ny, wx * nx + wy * ny, radius)
        lo = max(lo, l_k)
        hi = min(hi, h_k)
    return _first(lo, hi, span)


@njit(cache=True, nogil=True)
def _step_s(ra: float, va: float, wa: float, rb: float, vb: float, wb: float,
            tolerance: float) -> float:
    """The longest step that keeps both footprints within `tolerance` of their arcs: the
    sagitta of each centre's arc (|v w| h^2 / 8) and the heading's error at the step's ends
    (reach |w| h / 2) together."""
    q = abs(va * wa) + abs(vb * wb)
    o = ra * abs(wa) + rb * abs(wb)
    if q <= 0.0 and o <= 0.0:
        return math.inf
    if q <= 0.0:
        return 2.0 * tolerance / o
    return (-0.5 * o + math.sqrt(0.25 * o * o + 0.5 * q * tolerance)) / (0.25 * q)


@njit(cache=True, nogil=True)
def _reach(length: float, width: float, circle: bool) -> float:
    return 0.5 * width if circle else 0.5 * math.hypot(length, width)


@njit(cache=True, nogil=True)
def _pair(ax: float, ay: float, ah: float, av: float, al: float, aw: float, acirc: bool,
          arate: float, apivot: float, aleft: float, bx: float, by: float, bh: float,
          bv: float, bl: float, bw: float, bcirc: bool, brate: float, bpivot: float,
          bleft: float, horizon: float, tolerance: float) -> float:
    if acirc:
        arate = 0.0
    if bcirc:
        brate = 0.0
    if aleft <= 0.0:
        arate = 0.0
    if bleft <= 0.0:
        brate = 0.0
    a_turn = aleft / abs(arate) if arate != 0.0 else 0.0
    b_turn = bleft / abs(brate) if brate != 0.0 else 0.0
    ra, rb = _reach(al, aw, acirc), _reach(bl, bw, bcirc)
    # the centres' speeds (a pivot behind the centre swings it sideways in a turn)
    ca_v = math.hypot(av, arate * apivot)
    cb_v = math.hypot(bv, brate * bpivot)
    closing = ca_v + cb_v
    # touching now, with the headings they have now
    if _swept(ax, ay, ah, al, aw, acirc, bx, by, bh, bl, bw, bcirc, 0.0, 0.0, 0.0) == 0.0:
        return 0.0
    t = 0.0
    while t < horizon:
        x0, y0, h0 = _pose(ax, ay, ah, av, arate, apivot, a_turn, t)
        x1, y1, h1 = _pose(bx, by, bh, bv, brate, bpivot, b_turn, t)
        wa = arate if t < a_turn else 0.0
        wb = brate if t < b_turn else 0.0
        if wa == 0.0 and wb == 0.0:  # both straight on from here: one exact step
            wx = bv * math.cos(h1) - av * math.cos(h0)
            wy = bv * math.sin(h1) - av * math.sin(h0)
            hit = _swept(x0, y0, h0, al, aw, acirc, x1, y1, h1, bl, bw, bcirc, wx, wy,
                         horizon - t)
            return t + hit if t + hit <= horizon else math.inf
        gap = math.hypot(x1 - x0, y1 - y0) - ra - rb
        span = min(_step_s(ra, ca_v, wa, rb, cb_v, wb, tolerance), horizon - t)
        if wa != 0.0:
            span = min(span, a_turn - t)
        if wb != 0.0:
            span = min(span, b_turn - t)
        span = max(span, 1e-6)
        if gap > 0.0:  # the circles that hold the footprints are apart
            if closing <= 0.0:
                return math.inf
            if gap >= closing * span:  # no contact sooner than this: skip to it
                t += gap / closing
                continue
        xa, ya, _ = _pose(ax, ay, ah, av, arate, apivot, a_turn, t + span)
        xb, yb, _ = _pose(bx, by, bh, bv, brate, bpivot, b_turn, t + span)
        _, _, ma = _pose(ax, ay, ah, av, arate, apivot, a_turn, t + 0.5 * span)
        _, _, mb = _pose(bx, by, bh, bv, brate, bpivot, b_turn, t + 0.5 * span)
        wx = ((xb - x1) - (xa - x0)) / span
        wy = ((yb - y1) - (ya - y0)) / span
        hit = _swept(x0, y0, ma, al, aw, acirc, x1, y1, mb, bl, bw, bcirc, wx, wy, span)
        if hit < math.inf:
            contact = t + hit
            return contact if contact <= horizon else math.inf
        t += span
    return math.inf


@njit(cache=True, nogil=True)
def _curved_kernel(ax: FloatArray, ay: FloatArray, ah: FloatArray, av: FloatArray,
                   al: FloatArray, aw: FloatArray, acirc: np.ndarray, arate: FloatArray,
                   apivot: FloatArray, aleft: FloatArray, bx: FloatArray, by: FloatArray,
                   bh: FloatArray, bv: FloatArray, bl: FloatArray, bw: FloatArray,
                   bcirc: np.ndarray, brate: FloatArray, bpivot: FloatArray,
                   bleft: FloatArray, horizon: float, tolerance: float) -> FloatArray:
    out = np.empty(ax.shape[0])
    for i in range(ax.shape[0]):
        out[i] = _pair(ax[i], ay[i], ah[i], av[i], al[i], aw[i], acirc[i], arate[i],
                       apivot[i], aleft[i], bx[i], by[i], bh[i], bv[i], bl[i], bw[i],
                       bcirc[i], brate[i], bpivot[i], bleft[i], horizon, tolerance)
    return out
