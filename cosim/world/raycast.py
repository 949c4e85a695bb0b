"""Vectorised 2-D ray casting against circles and line segments (pure maths).

A scene is a set of circles (poles, pedestrians) and segments (the sides of vehicles). The
result for each ray is the distance to the nearest surface it meets within the maximum
range, and which object that surface belongs to.

Two casters give the same answers:

- `cast`: any rays, each from its own origin or all from one; every ray is tested against
  every primitive with numpy broadcasting (an N rays x M primitives problem). It is the
  reference, and the right tool for a few rays (the ultrasonic ring).
- `cast_fan`: a scanner's evenly spaced beams from one origin. Each primitive subtends a
  known interval of bearings, so only the beams inside it are tested: the cost grows with
  the beams that actually meet something (a pole 10 m away covers two 0.25 deg beams), not
  with beams x objects. 721 beams against 30 objects cost a few hundred pairs instead of
  21,630. Compiled with numba: a loop over pairs, no temporary arrays.
- `cast_near`: rays from several origins (the ultrasonic ring), against the primitives near
  the body only; compiled too.

All use the same formulas, so a beam meets the same surface at the same distance whichever
caster is used (tests/world/test_raycast.py compares them on random scenes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cosim.geometry import FloatArray

NO_HIT = -1
"""Object index of a ray that meets nothing within range."""

_TWO_PI = 2.0 * math.pi
IntArray = NDArray[np.int64]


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
    circle_owner: IntArray
    segment_ax: FloatArray
    segment_ay: FloatArray
    segment_bx: FloatArray
    segment_by: FloatArray
    segment_owner: IntArray

    @property
    def empty(self) -> bool:
        """No primitive at all."""
        return len(self.circle_owner) == 0 and len(self.segment_owner) == 0


# ---------------------------------------------------------------------- element-wise hits
# wx, wy: from the ray's origin to the circle's centre (or the segment's first end);
# dx, dy: the ray's unit direction. Any broadcastable shapes.

def _circle_t(wx: FloatArray, wy: FloatArray, r: FloatArray, dx: FloatArray,
              dy: FloatArray) -> FloatArray:
    """Distance along the ray to the circle's surface, inf where it misses."""
    along = dx * wx + dy * wy
    miss2 = (wx * wx + wy * wy) - along * along
    r2 = r * r
    half_chord = np.sqrt(np.maximum(r2 - miss2, 0.0))
    t = along - half_chord
    # a ray starting inside a circle meets its surface on the way out
    t = np.where(t < 0.0, along + half_chord, t)
    return np.where((miss2 <= r2) & (t >= 0.0), t, np.inf)


def _segment_t(ax: FloatArray, ay: FloatArray, ex: FloatArray, ey: FloatArray,
               dx: FloatArray, dy: FloatArray) -> FloatArray:
    """Distance along the ray to the segment a + u e (0 <= u <= 1), inf where it misses."""
    denom = dx * ey - dy * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (ax * ey - ay * ex) / denom
        u = (ax * dy - ay * dx) / denom
    ok = (denom != 0.0) & (t >= 0.0) & (u >= 0.0) & (u <= 1.0)
    return np.where(ok, t, np.inf)


def _finish(best: FloatArray, owner: IntArray, max_range_m: float
            ) -> tuple[FloatArray, IntArray]:
    seen = best <= max_range_m
    return np.where(seen, best, np.nan), np.where(seen, owner, NO_HIT)


# ---------------------------------------------------------------------- reference caster

def cast(ox: float | FloatArray, oy: float | FloatArray, angles_rad: FloatArray,
         scene: Scene, max_range_m: float) -> tuple[FloatArray, IntArray]:
    """Cast rays at absolute angles (net frame, rad) from (ox, oy): one origin for all, or
    one per ray (arrays of the angles' shape).

    Returns:
        (range [m] of the first surface met, NaN if none within `max_range_m`;
        index of the object it belongs to, `NO_HIT` if none).
    """
    dx = np.cos(angles_rad)[:, None]
    dy = np.sin(angles_rad)[:, None]
    ox_ = np.reshape(np.asarray(ox, dtype=np.float64), (-1, 1))
    oy_ = np.reshape(np.asarray(oy, dtype=np.float64), (-1, 1))
    n = len(angles_rad)
    best = np.full(n, np.inf)
    owner = np.full(n, NO_HIT, dtype=np.int64)
    rows = np.arange(n)
    if len(scene.circle_owner):
        t = _circle_t(scene.circle_x[None, :] - ox_, scene.circle_y[None, :] - oy_,
                      scene.circle_r[None, :], dx, dy)
        best, owner = _merge(t, scene.circle_owner, rows, best, owner)
    if len(scene.segment_owner):
        t = _segment_t(scene.segment_ax[None, :] - ox_, scene.segment_ay[None, :] - oy_,
                       (scene.segment_bx - scene.segment_ax)[None, :],
                       (scene.segment_by - scene.segment_ay)[None, :], dx, dy)
        best, owner = _merge(t, scene.segment_owner, rows, best, owner)
    return _finish(best, owner, max_range_m)


def _merge(t: FloatArray, owners: IntArray, rows: IntArray, best: FloatArray,
           owner: IntArray) -> tuple[FloatArray, IntArray]:
    k = np.argmin(t, axis=1)
    tk = t[rows, k]
    closer = tk < best
    return np.where(closer, tk, best), np.where(closer, owners[k], owner)


# ---------------------------------------------------------------------- compiled casters
# The same formulas as `_circle_t` and `_segment_t`, one beam and one primitive at a time,
# compiled: the loops visit only the (beam, primitive) pairs that can meet.

@njit(cache=True, nogil=True)
def _circle_hit(wx: float, wy: float, r: float, dx: float, dy: float) -> float:
    along = dx * wx + dy * wy
    miss2 = (wx * wx + wy * wy) - along * along
    r2 = r * r
    if miss2 > r2:
        return math.inf
    half_chord = math.sqrt(max(r2 - miss2, 0.0))
    t = along - half_chord
    if t < 0.0:
        t = along + half_chord
    return t if t >= 0.0 else math.inf


@njit(cache=True, nogil=True)
def _segment_hit(ax: float, ay: float, ex: float, ey: float, dx: float, dy: float) -> float:
    denom = dx * ey - dy * ex
    if denom == 0.0:
        return math.inf
    t = (ax * ey - ay * ex) / denom
    u = (ax * dy - ay * dx) / denom
    return t if (t >= 0.0 and u >= 0.0 and u <= 1.0) else math.inf


@njit(cache=True, nogil=True)
def _point_segment_distance(px: float, py: float, ax: float, ay: float, ex: float,
                            ey: float) -> float:
    wx, wy = px - ax, py - ay
    length2 = ex * ex + ey * ey
    u = (wx * ex + wy * ey) / length2 if length2 > 0.0 else 0.0
    u = min(max(u, 0.0), 1.0)
    return math.hypot(wx - u * ex, wy - u * ey)


@njit(cache=True, nogil=True)
def _bearing_from(angle: float, first: float) -> float:
    """angle - first, in [0, 2 pi)."""
    rel: float = (angle - first) % (2.0 * math.pi)
    return rel


@njit(cache=True, nogil=True)
def _fan_kernel(ox: float, oy: float, first: float, step: float, dx: FloatArray,
                dy: FloatArray, cx: FloatArray, cy: FloatArray, cr: FloatArray,
                cown: IntArray, sax: FloatArray, say: FloatArray, sbx: FloatArray,
                sby: FloatArray, sown: IntArray, max_range: float, best: FloatArray,
                owner: IntArray) -> None:
    count = dx.shape[0]
    turn = 2.0 * math.pi / step
    for i in range(cx.shape[0]):
        wx, wy, r = cx[i] - ox, cy[i] - oy, cr[i]
        d = math.sqrt(wx * wx + wy * wy)
        if d - r > max_range:
            continue
        if d <= r:  # around the origin: every beam
            lo, hi, copies = 0.0, count - 1.0, 1
        else:
            half = math.asin(min(r / d, 1.0))
            rel = _bearing_from(math.atan2(wy, wx), first)
            lo = math.floor((rel - half) / step) - 1.0
            hi = math.ceil((rel + half) / step) + 1.0
            copies = 3
        for c in range(copies):
            shift = 0.0 if c == 0 else (turn if c == 1 else -turn)
            a = int(max(lo + shift, 0.0))
            b = int(min(hi + shift, count - 1.0))
            for k in range(a, b + 1):
                t = _circle_hit(wx, wy, r, dx[k], dy[k])
                if t < best[k]:
                    best[k] = t
                    owner[k] = cown[i]
    for i in range(sax.shape[0]):
        ax, ay = sax[i] - ox, say[i] - oy
        ex, ey = sbx[i] - sax[i], sby[i] - say[i]
        if _point_segment_distance(ox, oy, sax[i], say[i], ex, ey) > max_range:
            continue
        ra = _bearing_from(math.atan2(ay, ax), first)
        arc = _bearing_from(math.atan2(ay + ey, ax + ex), first) - ra
        arc = (arc + math.pi) % (2.0 * math.pi) - math.pi  # in [-pi, pi)
        start = ra + min(arc, 0.0)
        lo = math.floor(start / step) - 1.0
        hi = math.ceil((start + abs(arc)) / step) + 1.0
        for c in range(3):
            shift = 0.0 if c == 0 else (turn if c == 1 else -turn)
            a = int(max(lo + shift, 0.0))
            b = int(min(hi + shift, count - 1.0))
            for k in range(a, b + 1):
                t = _segment_hit(ax, ay, ex, ey, dx[k], dy[k])
                if t < best[k]:
                    best[k] = t
                    owner[k] = sown[i]


@njit(cache=True, nogil=True)
def _rays_near_kernel(cx0: float, cy0: float, reach: float, ox: FloatArray, oy: FloatArray,
                      dx: FloatArray, dy: FloatArray, cx: FloatArray, cy: FloatArray,
                      cr: FloatArray, cown: IntArray, sax: FloatArray, say: FloatArray,
                      sbx: FloatArray, sby: FloatArray, sown: IntArray, best: FloatArray,
                      owner: IntArray) -> None:
    n = dx.shape[0]
    for i in range(cx.shape[0]):
        if math.hypot(cx[i] - cx0, cy[i] - cy0) - cr[i] > reach:
            continue
        for k in range(n):
            t = _circle_hit(cx[i] - ox[k], cy[i] - oy[k], cr[i], dx[k], dy[k])
            if t < best[k]:
                best[k] = t
                owner[k] = cown[i]
    for i in range(sax.shape[0]):
        ex, ey = sbx[i] - sax[i], sby[i] - say[i]
        if _point_segment_distance(cx0, cy0, sax[i], say[i], ex, ey) > reach:
            continue
        for k in range(n):
            t = _segment_hit(sax[i] - ox[k], say[i] - oy[k], ex, ey, dx[k], dy[k])
            if t < best[k]:
                best[k] = t
                owner[k] = sown[i]


def cast_fan(ox: float, oy: float, first_rad: float, step_rad: float, dx: FloatArray,
             dy: FloatArray, scene: Scene, max_range_m: float) -> tuple[FloatArray, IntArray]:
    """Cast a scanner's beams from (ox, oy): beam k at the absolute angle first + k step,
    with unit direction (dx[k], dy[k]).

    Same result as `cast` on those beams; only the beams within each primitive's interval
    of bearings (one beam of slack each side) are tested.
    """
    count = len(dx)
    best = np.full(count, np.inf)
    owner = np.full(count, NO_HIT, dtype=np.int64)
    if count and step_rad > 0.0 and not scene.empty:
        _fan_kernel(ox, oy, first_rad, step_rad, dx, dy, scene.circle_x, scene.circle_y,
                    scene.circle_r, scene.circle_owner, scene.segment_ax, scene.segment_ay,
                    scene.segment_bx, scene.segment_by, scene.segment_owner, max_range_m,
                    best, owner)
    return _finish(best, owner, max_range_m)


def cast_fan_at(ox: float, oy: float, heading_rad: float, bearings_rad: FloatArray,
                step_rad: float, scene: Scene, max_range_m: float
                ) -> tuple[FloatArray, IntArray]:
    """`cast_fan` of a scanner at (ox, oy) facing `heading_rad`, its beams at
    `bearings_rad` (evenly spaced by `step_rad`) from its axis: the angles, the beams'
    directions and the cast in one compiled call."""
    if not len(bearings_rad) or step_rad <= 0.0 or scene.empty:
        return (np.full(len(bearings_rad), np.nan),
                np.full(len(bearings_rad), NO_HIT, dtype=np.int64))
    return _fan_at_kernel(ox, oy, heading_rad, bearings_rad, step_rad, scene.circle_x,
                          scene.circle_y, scene.circle_r, scene.circle_owner,
                          scene.segment_ax, scene.segment_ay, scene.segment_bx,
                          scene.segment_by, scene.segment_owner, max_range_m)


@njit(cache=True, nogil=True)
def _finish_in_place(best: FloatArray, owner: IntArray, max_range: float) -> None:
    """`_finish` in a compiled kernel: NaN and no owner where nothing was met in range."""
    for k in range(best.shape[0]):
        if not best[k] <= max_range:
            best[k] = np.nan
            owner[k] = NO_HIT


@njit(cache=True, nogil=True)
def _fan_at_kernel(ox: float, oy: float, heading: float, bearings: FloatArray, step: float,
                   cx: FloatArray, cy: FloatArray, cr: FloatArray, cown: IntArray,
                   sax: FloatArray, say: FloatArray, sbx: FloatArray, sby: FloatArray,
                   sown: IntArray, max_range: float) -> tuple[FloatArray, IntArray]:
    n = bearings.shape[0]
    dx, dy = np.empty(n), np.empty(n)
    for k in range(n):
        angle = heading + bearings[k]
        dx[k], dy[k] = math.cos(angle), math.sin(angle)
    best = np.full(n, np.inf)
    owner = np.full(n, NO_HIT, dtype=np.int64)
    _fan_kernel(ox, oy, heading + bearings[0], step, dx, dy, cx, cy, cr, cown, sax, say,
                sbx, sby, sown, max_range, best, owner)
    _finish_in_place(best, owner, max_range)
    return best, owner


def cast_near_at(x_m: float, y_m: float, heading_rad: float, reach_m: float,
                 ray_x_m: FloatArray, ray_y_m: FloatArray, ray_angle_rad: FloatArray,
                 scene: Scene, max_range_m: float) -> tuple[FloatArray, IntArray]:
    """`cast_near` of rays fixed to a body at pose (x, y, heading): ray k starts at
    (ray_x[k], ray_y[k]) in the body's frame and points `ray_angle[k]` from its axis. The
    rays are placed in the net frame and cast in one compiled call, with the arithmetic of
    placing them with numpy first (``x + c * ray_x - s * ray_y``)."""
    n = len(ray_angle_rad)
    if not n or scene.empty:
        return np.full(n, np.nan), np.full(n, NO_HIT, dtype=np.int64)
    return _near_at_kernel(x_m, y_m, heading_rad, reach_m, ray_x_m, ray_y_m, ray_angle_rad,
                           scene.circle_x, scene.circle_y, scene.circle_r, scene.circle_owner,
                           scene.segment_ax, scene.segment_ay, scene.segment_bx,
                           scene.segment_by, scene.segment_owner, max_range_m)


@njit(cache=True, nogil=True)
def _near_at_kernel(x: float, y: float, heading: float, reach: float, rx: FloatArray,
                    ry: FloatArray, rangle: FloatArray, cx: FloatArray, cy: FloatArray,
                    cr: FloatArray, cown: IntArray, sax: FloatArray, say: FloatArray,
                    sbx: FloatArray, sby: FloatArray, sown: IntArray, max_range: float
                    ) -> tuple[FloatArray, IntArray]:
    n = rangle.shape[0]
    c, s = math.cos(heading), math.sin(heading)
    ox, oy = np.empty(n), np.empty(n)
    dx, dy = np.empty(n), np.empty(n)
    for k in range(n):
        ox[k] = x + c * rx[k] - s * ry[k]
        oy[k] = y + s * rx[k] + c * ry[k]
        angle = heading + rangle[k]
        dx[k], dy[k] = math.cos(angle), math.sin(angle)
    best = np.full(n, np.inf)
    owner = np.full(n, NO_HIT, dtype=np.int64)
    _rays_near_kernel(x, y, reach, ox, oy, dx, dy, cx, cy, cr, cown, sax, say, sbx, sby, sown,
                      best, owner)
    _finish_in_place(best, owner, max_range)
    return best, owner


def cast_near(x_m: float, y_m: float, reach_m: float, ox: FloatArray, oy: FloatArray,
              angles_rad: FloatArray, scene: Scene, max_range_m: float
              ) -> tuple[FloatArray, IntArray]:
    """`cast` with one origin per ray, against the primitives within `reach_m` of (x, y)
    only (the ultrasonic ring: short rays from around a body)."""
    best = np.full(len(angles_rad), np.inf)
    owner = np.full(len(angles_rad), NO_HIT, dtype=np.int64)
    if len(angles_rad) and not scene.empty:
        _rays_near_kernel(x_m, y_m, reach_m, ox, oy, np.cos(angles_rad), np.sin(angles_rad),
                          scene.circle_x, scene.circle_y, scene.circle_r, scene.circle_owner,
                          scene.segment_ax, scene.segment_ay, scene.segment_bx,
                          scene.segment_by, scene.segment_owner, best, owner)
    return _finish(best, owner, max_range_m)
