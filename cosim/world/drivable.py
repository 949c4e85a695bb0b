"""Paths a vehicle can drive: the curvature of a planned path bounded within its lanes.

SUMO's lane geometry is drawn for cars that turn where the lanes turn. On real networks
junction internal lanes bend at radii of 1-2 m and turnarounds at about 1 m, while a
cybercar turns no tighter than R_min = wheelbase / tan(max steer) (2.36 m for the default
golf cart). Where the planned path is sharper than 1 / R with R = R_min (1 + margin), the
corner is rebuilt: the path points are moved sideways, as little as possible, so that the
curvature stays within the bound everywhere and changes smoothly, without leaving the
*corridor* (the route's lanes and the junction areas it crosses, less half the vehicle's
width). A corner that cannot be rebuilt in the corridor (a U-turn in a street narrower
than the vehicle's turning circle) is reported as undrivable, with where it is.

The rebuild is a quadratic programme on the lateral offsets d_i of the points along the
normals of the path (solved with OSQP):

    minimise    sum d_i^2 + lambda sum (kappa_{i+1} - kappa_i)^2
    subject to  |kappa_i| <= kappa_max,   lo_i <= d_i <= hi_i,   d = 0 at the window's ends

with the curvature linearised in d (second differences across the normals). The
linearisation is refined a few times from the moved points (sequential QP) until the
curvature measured on the result meets the bound. Only windows around the stretches that
are too sharp are touched: the rest of the path keeps its points exactly.

Frames and units: net coordinates (x east, y north) [m], curvature [1/m] positive to the
left.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import osqp
import scipy.sparse as sp
import shapely
from shapely.geometry.base import BaseGeometry

from cosim.geometry import FloatArray, polyline_lengths, wrap_angles

WINDOW_REACH_M = 12.0
"""How far before and after a stretch that is too sharp the points may move [m]."""
_SMOOTHNESS = 4.0
"""Weight lambda of the curvature changes against the offsets [m^4]."""
_CORRIDOR_TOLERANCE_M = 0.2
"""The smoothed centre line may stray this far out of its lanes before any rebuild [m]."""
_MAX_ROUNDS = 6
"""Sequential QP rounds before a corner counts as undrivable."""
_ROOM_RAY_M = 6.0
"""Longest sideways move looked for [m]."""
_ACCEPT = 1.02
"""A rebuilt path whose measured curvature is within this factor of the bound is kept."""


class UndrivableError(Exception):
    """A stretch of path that cannot be rebuilt within the corridor."""

    def __init__(self, index: int, curvature_1pm: float) -> None:
        super().__init__(f"curvature {curvature_1pm:.3f} 1/m at point {index}")
        self.index = index
        """Index of the sharpest point of the stretch."""
        self.curvature_1pm = curvature_1pm
        """Its curvature before the rebuild [1/m]."""


def headings_along(x_m: FloatArray, y_m: FloatArray, closed: bool) -> FloatArray:
    """Heading of a polyline at each point [rad] (for a closed path the last point repeats
    the first)."""
    if closed:
        dx = np.roll(x_m[:-1], -1) - np.roll(x_m[:-1], 1)
        dy = np.roll(y_m[:-1], -1) - np.roll(y_m[:-1], 1)
        h = np.arctan2(dy, dx)
        return np.concatenate([h, h[:1]])
    return np.arctan2(np.gradient(y_m), np.gradient(x_m))


def curvature_of(heading_rad: FloatArray, s_m: FloatArray, closed: bool) -> FloatArray:
    """Signed curvature at each point [1/m]: the derivative of the heading along the arc."""
    if closed:
        h = heading_rad[:-1]
        ds = np.diff(s_m)
        dh = wrap_angles(np.roll(h, -1) - np.roll(h, 1))
        k = dh / (ds + np.roll(ds, 1))
        return np.concatenate([k, k[:1]])
    return np.asarray(np.gradient(np.unwrap(heading_rad), s_m), dtype=np.float64)


def curvature_along(x_m: FloatArray, y_m: FloatArray, closed: bool) -> FloatArray:
    """Signed curvature of a polyline at each point [1/m]."""
    return curvature_of(headings_along(x_m, y_m, closed), polyline_lengths(x_m, y_m), closed)


def too_sharp(curvature_1pm: FloatArray, bound_1pm: float) -> list[tuple[int, int]]:
    """Stretches [start, end] (indices, inclusive) where |curvature| exceeds the bound."""
    over = np.abs(curvature_1pm) > bound_1pm
    stretches: list[tuple[int, int]] = []
    i = 0
    n = len(over)
    while i < n:
        if over[i]:
            j = i
            while j + 1 < n and over[j + 1]:
                j += 1
            stretches.append((i, j))
            i = j + 1
        else:
            i += 1
    return stretches


def bound_curvature(x_m: FloatArray, y_m: FloatArray, bound_1pm: float,
                    corridor: BaseGeometry, half_width_m: float, spacing_m: float,
                    closed: bool) -> tuple[FloatArray, FloatArray]:
    """The path with every stretch sharper than `bound_1pm` rebuilt within `corridor`.

    Args:
        x_m, y_m: the path's points, about `spacing_m` apart (closed: last = first).
        bound_1pm: the largest curvature allowed [1/m].
        corridor: where the vehicle may be (lanes and junction areas).
        half_width_m: half the vehicle's width [m]: its centre line keeps that far inside.
        spacing_m: the points' spacing [m].
        closed: the path is a loop.

    Raises:
        UndrivableError: a stretch that cannot meet the bound inside the corridor.
    """
    x, y = x_m.copy(), y_m.copy()
    n = len(x) - 1 if closed else len(x)
    curvature = curvature_along(x, y, closed)[:n]
    reach = max(round(WINDOW_REACH_M / spacing_m), 4)
    area = corridor.buffer(_CORRIDOR_TOLERANCE_M)
    shapely.prepare(area)
    for window in _windows(too_sharp(curvature, bound_1pm), n, reach, closed):
        worst = int(window[np.argmax(np.abs(curvature[window]))])
        wx, wy = _rebuild(x[window], y[window], bound_1pm, area, half_width_m)
        if wx is None or wy is None:
            raise UndrivableError(worst, float(curvature[worst]))
        x[window], y[window] = wx, wy
    if closed:
        x[-1], y[-1] = x[0], y[0]
    return x, y


def _windows(stretches: Sequence[tuple[int, int]], n: int, reach: int,
             closed: bool) -> list[np.ndarray]:
    """Index windows around the stretches, merged where they overlap (modulo n on a loop;
    an open path's windows are clipped to its ends)."""
    spans: list[list[int]] = []
    for start, end in stretches:
        lo, hi = start - reach, end + reach
        if not closed:
            lo, hi = max(lo, 0), min(hi, n - 1)
        if spans and lo <= spans[-1][1] + 1:
            spans[-1][1] = max(spans[-1][1], hi)
        else:
            spans.append([lo, hi])
    if closed and len(spans) > 1 and spans[-1][1] - n + 1 >= spans[0][0]:
        first = spans.pop(0)
        spans[-1][1] = max(spans[-1][1], first[1] + n)
    windows = []
    for lo, hi in spans:
        if closed and hi - lo + 1 >= n:
            lo, hi = 0, n - 1  # the whole loop: keep one point fixed
        idx = np.arange(lo, hi + 1)
        windows.append(idx % n if closed else idx)
    return windows


def _rebuild(x: FloatArray, y: FloatArray, bound: float, area: BaseGeometry,
             half_width: float) -> tuple[FloatArray | None, FloatArray | None]:
    """One window rebuilt (its first and last two points fixed), or (None, None)."""
    cx, cy = x.copy(), y.copy()
    reach = _ROOM_RAY_M + 1.0
    area = shapely.clip_by_rect(area, x.min() - reach, y.min() - reach, x.max() + reach,
                                y.max() + reach)
    shapely.prepare(area)
    for _ in range(_MAX_ROUNDS):
        nx, ny = _normals(cx, cy)
        lo, hi = _room(cx, cy, nx, ny, area, half_width)
        d = _solve(cx, cy, nx, ny, 0.95 * bound, lo, hi)
        if d is None:
            return None, None
        cx, cy = _even(cx + d * nx, cy + d * ny)
        measured = curvature_along(cx, cy, closed=False)[2:-2]
        if np.abs(measured).max(initial=0.0) <= _ACCEPT * bound:
            return cx, cy
    return None, None


def _even(x: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The same number of points, evenly spaced along the polyline (ends kept): moving
    points sideways bunches them on the inside of a bend, which the linearised curvature
    does not see."""
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    even = np.linspace(0.0, s[-1], len(x))
    return np.interp(even, s, x), np.interp(even, s, y)


def _normals(x: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Unit left normals of a polyline at its points."""
    tx, ty = np.gradient(x), np.gradient(y)
    norm = np.maximum(np.hypot(tx, ty), 1e-12)
    return -ty / norm, tx / norm


def _room(x: FloatArray, y: FloatArray, nx: FloatArray, ny: FloatArray, area: BaseGeometry,
          half_width: float) -> tuple[FloatArray, FloatArray]:
    """How far each point may move right (lo <= 0) and left (hi >= 0) along its normal while
    the vehicle's centre line keeps `half_width` inside `area` [m]."""
    lo = np.zeros(len(x))
    hi = np.zeros(len(x))
    for side, out in ((1.0, hi), (-1.0, lo)):
        ends_x = x + side * _ROOM_RAY_M * nx
        ends_y = y + side * _ROOM_RAY_M * ny
        rays = shapely.linestrings(np.stack([np.column_stack([x, ends_x]),
                                             np.column_stack([y, ends_y])], axis=-1))
        inside = np.asarray(shapely.intersection(rays, area), dtype=object)
        origins = np.asarray(shapely.points(x, y), dtype=object)
        for i, (part, origin) in enumerate(zip(inside, origins, strict=True)):
            reach = _reach_from(part, origin)
            out[i] = side * max(reach - half_width, 0.0)
    return lo, hi


def _reach_from(part: BaseGeometry, origin: BaseGeometry) -> float:
    """Length of the piece of `part` (a ray clipped to the corridor) that starts at its
    origin: how far the ray runs inside before it first leaves [m]."""
    if part.is_empty:
        return 0.0
    pieces = list(part.geoms) if hasattr(part, "geoms") else [part]
    for piece in pieces:
        if piece.geom_type == "LineString" and piece.distance(origin) < 1e-6:
            return float(piece.length)
    return 0.0


def _solve(x: FloatArray, y: FloatArray, nx: FloatArray, ny: FloatArray, bound: float,
           lo: FloatArray, hi: FloatArray) -> FloatArray | None:
    """Offsets d along the normals meeting the (linearised) curvature bound with the least
    deviation, or None if there are none within [lo, hi]."""
    m = len(x)
    if m < 7:
        return None
    tx, ty = ny, -nx  # unit tangents
    seg = np.hypot(np.diff(x), np.diff(y))
    h2 = (0.5 * (seg[:-1] + seg[1:])) ** 2
    i = np.arange(1, m - 1)
    # kappa_i ~ cross(t_i, p_{i-1} - 2 p_i + p_{i+1}) / h_i^2, p_j = r_j + d_j n_j
    rows = np.repeat(np.arange(m - 2), 3)
    cols = np.stack([i - 1, i, i + 1], axis=1).ravel()
    cross = [tx[i] * ny[j] - ty[i] * nx[j] for j in (i - 1, i, i + 1)]
    coeff = np.stack([cross[0], -2.0 * cross[1], cross[2]], axis=1) / h2[:, None]
    C = sp.csc_matrix((coeff.ravel(), (rows, cols)), shape=(m - 2, m))
    ax = x[:-2] - 2.0 * x[1:-1] + x[2:]
    ay = y[:-2] - 2.0 * y[1:-1] + y[2:]
    k_ref = (tx[i] * ay - ty[i] * ax) / h2
    D = sp.diags([-np.ones(m - 3), np.ones(m - 3)], [0, 1], shape=(m - 3, m - 2), format="csc")
    M = D @ C
    P = 2.0 * (sp.identity(m, format="csc") + _SMOOTHNESS * (M.T @ M))
    q = 2.0 * _SMOOTHNESS * (M.T @ (D @ k_ref))
    lo, hi = lo.copy(), hi.copy()
    lo[:2] = hi[:2] = lo[-2:] = hi[-2:] = 0.0
    A = sp.vstack([C, sp.identity(m, format="csc")], format="csc")
    lower = np.concatenate([-bound - k_ref, lo])
    upper = np.concatenate([bound - k_ref, hi])
    solver = osqp.OSQP()
    solver.setup(sp.triu(P, format="csc"), q, A, lower, upper, verbose=False,
                 eps_abs=1e-7, eps_rel=1e-7, max_iter=20000, polishing=True)
    result = solver.solve(raise_error=False)
    if result.info.status_val not in (osqp.SolverStatus.OSQP_SOLVED,
                                      osqp.SolverStatus.OSQP_SOLVED_INACCURATE):
        return None
    d = np.asarray(result.x, dtype=np.float64)
    if not np.all(np.isfinite(d)) or np.any(d < lo - 1e-3) or np.any(d > hi + 1e-3):
        return None
    return np.clip(d, lo, hi)


def corridor_of(lanes: Sequence[tuple[FloatArray, FloatArray, float]],
                junctions: Sequence[FloatArray]) -> BaseGeometry:
    """The area a vehicle may use: lanes (centre line x, y and width) and junction
    polygons (N x 2), degenerate ones left out."""
    parts = []
    for lx, ly, width in lanes:
        keep = np.concatenate([[True], np.hypot(np.diff(lx), np.diff(ly)) > 1e-6])
        if keep.sum() >= 2 and width > 0.0:
            parts.append(shapely.linestrings(lx[keep], ly[keep]).buffer(
                0.5 * width, cap_style="flat"))
    for shape in junctions:
        if len(shape) >= 3:
            polygon = shapely.make_valid(shapely.Polygon(shape))
            if not polygon.is_empty and polygon.area > 0.0:
                parts.append(polygon)
    return shapely.union_all(parts) if parts else shapely.Polygon()


def turn_bound_1pm(min_turn_radius_m: float, margin: float) -> float:
    """The largest curvature a path may have for a vehicle of this turning radius [1/m]."""
    return 1.0 / (min_turn_radius_m * (1.0 + margin))


def radius_m(curvature_1pm: float) -> float:
    """Turning radius of a curvature [m] (inf for a straight)."""
    return math.inf if curvature_1pm == 0.0 else 1.0 / abs(curvature_1pm)
