"""Central management: turns a cybercar's route into the path it is sent, and follows it.

The path is a list of poses (x, y, psi) every `spacing_m` along the lanes the cybercar will
drive, junction internal lanes included, with the speed allowed at each pose: the least of
the cruise speed, the lane's speed limit and the curvature limit, made feasible with the
planning acceleration and deceleration (so that the cybercar slows down *before* a bend and
stops at the end of its path). The legal limits are kept with headroom: the path's speed
stays `SPEED_LIMIT_HEADROOM` under them, and a lower one ahead is met `SPEED_LIMIT_LEAD_S`
before its lane, so that the speed loop's overshoot and lag never carry the cybercar above
a limit.

Only paths the vehicle can drive are sent. Where the lanes bend more sharply than the
vehicle turns (junction internal lanes of real networks, turnarounds), the corner is
rebuilt within the lanes and the junction area (`drivable`). A corner that cannot be
rebuilt there makes the route undrivable: a route given from one edge to another is then
planned again without that turn (round the block), as many times as it takes; a route
given edge by edge, or one with no other way, is refused in one line naming the junction.

On the world side the planned path also remembers which SUMO edge and lane each pose lies on,
so that the SUMO bridge can keep the vehicle's SUMO route equal to its remaining path and
give SUMO lane hints when it maps the vehicle.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cosim.compile import vehicle_params
from cosim.errors import InputError
from cosim.geometry import FloatArray, PolylineCursor, polyline_lengths
from cosim.messages import PathMessage
from cosim.scenario import CybercarSpec, RouteSpec
from cosim.world.drivable import (
    UndrivableError,
    bound_curvature,
    corridor_of,
    curvature_of,
    headings_along,
    radius_m,
    turn_bound_1pm,
)
from cosim.world.network import CYBERCAR_VCLASS, Connection, RoadNetwork

PATH_SPACING_M = 0.5
"""Distance between consecutive path poses [m]."""
_SMOOTHING_SIGMA_M = 0.6
"""Gaussian smoothing of the lane polylines, removing the kinks where lanes join [m]."""
_END_MARGIN_M = 1.0
"""Gap left between the front bumper and the end of the last lane at the end of the path [m]."""
_LANE_CHANGE_LENGTH_M = 20.0
"""Length over which the path shifts to an adjacent lane when the route needs it [m]."""
MAX_REROUTES = 20
"""Undrivable turns a route from one edge to another may be planned round [count]."""
SPEED_LIMIT_HEADROOM = 0.04
"""The path's speed stays this fraction under a lane's legal limit: the speed loop
overshoots a step of its command by up to 3.9 % (from a standstill), and lags a falling
one."""
SPEED_LIMIT_LEAD_S = 1.0
"""A lower legal limit ahead is met this long (at the cruise speed) before its lane
begins, so that the speed loop, lagging the falling command, is down to it there [s]."""


@dataclass(frozen=True)
class _Piece:
    """A stretch of lane geometry belonging to one route edge."""

    lane_id: str
    edge_index: int
    x: FloatArray
    y: FloatArray
    speed_limit_mps: float


@dataclass(frozen=True, eq=False)
class PlannedPath:
    """A path with its SUMO bookkeeping.

    Attributes:
        message: the path as sent to the cybercar.
        route_edges: the normal edges of one pass (one lap for a loop), in order.
        edge_index: for each pose, the index in `route_edges` of the edge SUMO counts the
            vehicle on (for a junction internal lane, the edge before the junction).
        lane_ids: the lane ids that poses lie on.
        lane_index: for each pose, the index in `lane_ids` of its lane.
    """

    message: PathMessage
    route_edges: tuple[str, ...]
    edge_index: NDArray[np.int64]
    lane_ids: tuple[str, ...]
    lane_index: NDArray[np.int64]

    @property
    def loop(self) -> bool:
        """True when the path is closed."""
        return self.message.loop


def route_edges(route: RouteSpec, network: RoadNetwork, *, source: Path | None,
                field: str, avoid: frozenset[Connection] = frozenset()) -> list[str]:
    """The edge ids of a route spec, checked against the network (a route from one edge to
    another does not take the turns in `avoid`).

    Raises:
        InputError: bad edge, broken chain, unreachable destination.
    """
    if route.edges is not None:
        network.check_chain(route.edges, loop=route.loop, source=source, field=field)
        return list(route.edges)
    assert route.from_edge is not None
    assert route.to_edge is not None
    edges = network.shortest_route(route.from_edge, route.to_edge, source=source, field=field,
                                   avoid=avoid)
    if route.loop:
        network.check_chain(edges, loop=True, source=source, field=field)
    return edges


def _connections(network: RoadNetwork, a: str, b: str) -> list[Any]:
    net = network.net
    return [c for c in net.getEdge(a).getConnections(net.getEdge(b))
            if c.allows(CYBERCAR_VCLASS) and c.getFromLane().allows(CYBERCAR_VCLASS)
            and c.getToLane().allows(CYBERCAR_VCLASS)]


def _choose_connections(network: RoadNetwork, edges: Sequence[str], loop: bool,
                        first_lane: int | None) -> tuple[list[Any], int]:
    """Connections along the route, preferring to stay in lane; returns (conns, first lane)."""
    pairs = list(itertools.pairwise(edges)) + ([(edges[-1], edges[0])] if loop else [])
    if not pairs:
        lanes = [ln.getIndex() for ln in network.net.getEdge(edges[0]).getLanes()
                 if ln.allows(CYBERCAR_VCLASS)]
        return [], lanes[0]
    chosen: list[Any] = []
    entry = first_lane
    for a, b in pairs:
        options = _connections(network, a, b)
        if entry is None:
            entry = min(c.getFromLane().getIndex() for c in options)
        conn = min(options, key=lambda c: _lane_preference(c, entry))
        chosen.append(conn)
        if first_lane is None:
            first_lane = entry
        entry = conn.getToLane().getIndex()
    assert first_lane is not None
    return chosen, first_lane


def _lane_preference(conn: Any, entry: int | None) -> tuple[int, int, int]:
    """Sort key of connections: stay in the entry lane, else the nearest, rightmost first."""
    start = conn.getFromLane().getIndex()
    return abs(start - (entry or 0)), start, conn.getToLane().getIndex()


def _via_chain(network: RoadNetwork, conn: Any) -> list[Any]:
    """The internal lanes a connection runs through, in order."""
    lanes = []
    target = conn.getToLane().getID()
    via = conn.getViaLaneID()
    while via:
        lane = network.net.getLane(via)
        lanes.append(lane)
        nxt = [c for c in lane.getOutgoing() if c.getToLane().getID() == target]
        via = nxt[0].getViaLaneID() if nxt else ""
    return lanes


def _shape(lane: Any) -> tuple[FloatArray, FloatArray]:
    pts = np.asarray(lane.getShape(), dtype=np.float64)
    return pts[:, 0].copy(), pts[:, 1].copy()


def _resample(x: FloatArray, y: FloatArray, s_new: FloatArray) -> tuple[FloatArray, FloatArray]:
    s = polyline_lengths(x, y)
    return np.interp(s_new, s, x), np.interp(s_new, s, y)


def _lane_change(entry: Any, exit_: Any) -> tuple[FloatArray, FloatArray]:
    """Geometry that starts on `entry` and ends on `exit_` (two lanes of one edge)."""
    xa, ya = _shape(entry)
    xb, yb = _shape(exit_)
    length = float(polyline_lengths(xa, ya)[-1])
    n = max(int(length / 0.25), 2)
    frac = np.linspace(0.0, 1.0, n)
    xa, ya = _resample(xa, ya, frac * polyline_lengths(xa, ya)[-1])
    xb, yb = _resample(xb, yb, frac * polyline_lengths(xb, yb)[-1])
    span = min(_LANE_CHANGE_LENGTH_M, 0.8 * length) / length
    u = np.clip((frac - 0.5 + 0.5 * span) / span, 0.0, 1.0)
    w = u * u * (3.0 - 2.0 * u)
    return (1 - w) * xa + w * xb, (1 - w) * ya + w * yb


def _pieces(network: RoadNetwork, edges: Sequence[str], loop: bool) -> list[_Piece]:
    conns, first_lane = _choose_connections(network, edges, loop, None)
    if loop:
        # Start the lap on the lane the closing connection arrives on, so the lap closes.
        conns, first_lane = _choose_connections(network, edges, loop,
                                                conns[-1].getToLane().getIndex())
    net = network.net
    pieces: list[_Piece] = []
    entry_lane = net.getEdge(edges[0]).getLane(first_lane)
    for i in range(len(edges)):
        conn = conns[i] if i < len(conns) else None
        exit_lane = conn.getFromLane() if conn is not None else entry_lane
        if exit_lane.getID() == entry_lane.getID():
            x, y = _shape(entry_lane)
        else:
            x, y = _lane_change(entry_lane, exit_lane)
        speed = min(entry_lane.getSpeed(), exit_lane.getSpeed())
        pieces.append(_Piece(entry_lane.getID(), i, x, y, speed))
        if conn is None:
            break
        for lane in _via_chain(network, conn):
            vx, vy = _shape(lane)
            pieces.append(_Piece(lane.getID(), i, vx, vy, lane.getSpeed()))
        entry_lane = conn.getToLane()
    return pieces


def _gaussian_smooth(values: FloatArray, sigma_samples: float, closed: bool) -> FloatArray:
    half = max(int(3 * sigma_samples), 1)
    k = np.exp(-0.5 * (np.arange(-half, half + 1) / sigma_samples) ** 2)
    k /= k.sum()
    if closed:
        padded = np.concatenate([values[-half:], values, values[:half]])
    else:
        # Odd reflection about the end points keeps them in place and the ends straight.
        head = 2 * values[0] - values[half:0:-1]
        tail = 2 * values[-1] - values[-2:-half - 2:-1]
        padded = np.concatenate([head, values, tail])
    return np.convolve(padded, k, mode="valid")


def _ahead_min(values: FloatArray, poses: int, loop: bool) -> FloatArray:
    """At each pose, the least of `values` there and at the next `poses` poses (round the
    loop on a closed path, whose last pose is its first again)."""
    if poses <= 0 or len(values) < 2:
        return values.copy()
    padded = (np.concatenate([values, np.resize(values[1:], poses)]) if loop
              else np.concatenate([values, np.full(poses, values[-1])]))
    windows = np.lib.stride_tricks.sliding_window_view(padded, poses + 1)
    return np.asarray(windows.min(axis=1)[:len(values)], dtype=np.float64)


def _speed_profile(limit: FloatArray, ds: float, decel: float, loop: bool) -> FloatArray:
    """Largest speeds under `limit` from which every later limit can be met with `decel`."""
    v = limit.copy()
    for _ in range(2 if loop else 1):
        for i in range(len(v) - 2, -1, -1):
            v[i] = min(v[i], math.sqrt(v[i + 1] ** 2 + 2.0 * decel * ds))
        if loop:
            v[-1] = v[0] = min(v[0], v[-1])
    return v


class _SharpTurnError(Exception):
    """A corner of a route's path that its vehicle cannot drive within the lanes."""

    def __init__(self, avoid: frozenset[Connection], where: str, radius_m: float) -> None:
        super().__init__(where)
        self.avoid = avoid
        """The turns a route round the corner must not take: the turn at a junction, or
        every turn into an edge with a sharp bend of its own (none: it cannot be avoided,
        the bend is on the route's first or last edge)."""
        self.where = where
        """Where it is, for a user."""
        self.radius_m = radius_m
        """The radius the lanes turn at there [m]."""


def plan_path(spec: CybercarSpec, network: RoadNetwork, *, t_s: float = 0.0,
              source: Path | None = None, field: str = "cybercar") -> PlannedPath:
    """Plan the path of one cybercar along its route (see the module doc).

    Raises:
        InputError: bad route, a route too short to drive, or one with a turn the vehicle
            cannot make (naming the junction).
    """
    avoid: frozenset[Connection] = frozenset()
    bound = turn_bound_1pm(vehicle_params(spec.vehicle).min_turn_radius_m,
                           spec.guidance.turn_radius_margin)
    route = spec.route
    edges = route_edges(route, network, source=source, field=f"{field}.route")
    for _ in range(MAX_REROUTES + 1):
        try:
            return _plan_along(spec, network, edges, bound, t_s, source, field)
        except _SharpTurnError as sharp:
            refusal = _refusal(sharp, route, bound, source, field)
            if route.from_edge is None or route.to_edge is None or not sharp.avoid:
                raise refusal from None
            avoid |= sharp.avoid
            detour = network.route_avoiding(route.from_edge, route.to_edge, avoid)
            if detour is None:
                raise refusal from None
            if route.loop:
                network.check_chain(detour, loop=True, source=source, field=f"{field}.route")
            edges = detour
    raise refusal


def _refusal(sharp: _SharpTurnError, route: RouteSpec, bound: float, source: Path | None,
             field: str) -> InputError:
    """The one-line refusal of a route with a turn its vehicle cannot make."""
    if route.edges is not None:
        others = ""
    elif sharp.avoid:
        others = "; no other route avoids it"
    else:
        others = "; it is where the route starts or ends"
    return InputError(
        f"this vehicle cannot drive the route: {sharp.where} turns at a radius of "
        f"{sharp.radius_m:.1f} m, tighter than the {1.0 / bound:.2f} m it needs (its turning "
        f"radius with guidance.turn_radius_margin), and its lanes leave no room to turn "
        f"wider{others}", source=source, field=f"{field}.route")


def _plan_along(spec: CybercarSpec, network: RoadNetwork, edges: list[str], bound: float,
                t_s: float, source: Path | None, field: str) -> PlannedPath:
    """The path along `edges`.

    Raises:
        _SharpTurnError: a corner the vehicle cannot drive within its lanes.
        InputError: a route too short to drive.
    """
    loop = spec.route.loop
    pieces = _pieces(network, edges, loop)
    xs: list[FloatArray] = []
    ys: list[FloatArray] = []
    lane_of_pt: list[NDArray[np.int64]] = []
    edge_of_pt: list[NDArray[np.int64]] = []
    speed_of_pt: list[FloatArray] = []
    lane_ids = tuple(dict.fromkeys(p.lane_id for p in pieces))
    lane_number = {lane: k for k, lane in enumerate(lane_ids)}
    for p in pieces:
        if xs and len(xs[-1]) and math.hypot(p.x[0] - xs[-1][-1], p.y[0] - ys[-1][-1]) <= 1e-3:
            # The point two lanes share begins the next one: a stretch of path takes the
            # lane (speed limit, edge) of the point it starts from.
            xs[-1], ys[-1], speed_of_pt[-1] = xs[-1][:-1], ys[-1][:-1], speed_of_pt[-1][:-1]
            lane_of_pt[-1], edge_of_pt[-1] = lane_of_pt[-1][:-1], edge_of_pt[-1][:-1]
        xs.append(p.x)
        ys.append(p.y)
        lane_of_pt.append(np.full(len(p.x), lane_number[p.lane_id]))
        edge_of_pt.append(np.full(len(p.x), p.edge_index))
        speed_of_pt.append(np.full(len(p.x), p.speed_limit_mps))
    x, y = np.concatenate(xs), np.concatenate(ys)
    s_raw = polyline_lengths(x, y)
    length = float(s_raw[-1])
    params = vehicle_params(spec.vehicle)
    if loop:
        length += math.hypot(x[0] - x[-1], y[0] - y[-1])
        end = length
    else:
        end = length - params.rear_axle_to_front_m - _END_MARGIN_M
    if end < 4 * PATH_SPACING_M:
        raise InputError(f"the route is too short to drive ({length:.1f} m)", source=source,
                         field=f"{field}.route")
    n = round(end / PATH_SPACING_M)
    s = np.linspace(0.0, end, n + 1)
    if loop:
        s_closed = np.concatenate([s_raw, [length]])
        x_closed, y_closed = np.concatenate([x, x[:1]]), np.concatenate([y, y[:1]])
        px, py = np.interp(s, s_closed, x_closed), np.interp(s, s_closed, y_closed)
    else:
        px, py = np.interp(s, s_raw, x), np.interp(s, s_raw, y)
    nearest = np.clip(np.searchsorted(s_raw, s, side="right") - 1, 0, len(s_raw) - 1)
    sigma = _SMOOTHING_SIGMA_M / PATH_SPACING_M
    if loop:
        sx = _gaussian_smooth(px[:-1], sigma, closed=True)
        sy = _gaussian_smooth(py[:-1], sigma, closed=True)
        px, py = np.concatenate([sx, sx[:1]]), np.concatenate([sy, sy[:1]])
    else:
        px, py = _gaussian_smooth(px, sigma, False), _gaussian_smooth(py, sigma, False)
    edge_index = np.concatenate(edge_of_pt)[nearest]
    lane_index = np.concatenate(lane_of_pt)[nearest]
    s_m = polyline_lengths(px, py)
    heading = headings_along(px, py, loop)
    curvature = curvature_of(heading, s_m, loop)
    if np.abs(curvature).max() > bound:
        try:
            px, py = bound_curvature(px, py, bound, _corridor(network, edges, lane_ids),
                                     0.5 * params.width_m, PATH_SPACING_M, loop)
        except UndrivableError as corner:
            raise _sharp_turn(network, edges, loop, lane_ids, lane_index, edge_index,
                              corner.index, corner.curvature_1pm) from None
        s_m = polyline_lengths(px, py)
        heading = headings_along(px, py, loop)
        curvature = curvature_of(heading, s_m, loop)
    spec_g = spec.guidance
    legal = _ahead_min(np.concatenate(speed_of_pt)[nearest] * (1.0 - SPEED_LIMIT_HEADROOM),
                       math.ceil(SPEED_LIMIT_LEAD_S * spec.cruise_speed_mps / PATH_SPACING_M),
                       loop)
    limit = np.minimum(legal, spec.cruise_speed_mps)
    limit = np.minimum(limit, np.sqrt(spec_g.lateral_accel_max_mps2
                                      / np.maximum(np.abs(curvature), 1e-6)))
    if not loop:
        limit[-1] = 0.0
    ds = float(np.mean(np.diff(s_m)))
    speed = _speed_profile(limit, ds, spec_g.decel_comfort_mps2, loop)
    message = PathMessage(t_s, s_m, px, py, heading, curvature, speed, loop)
    return PlannedPath(message, tuple(edges), edge_index.astype(np.int64), lane_ids,
                       lane_index.astype(np.int64))


def _corridor(network: RoadNetwork, edges: Sequence[str], lane_ids: Sequence[str]) -> Any:
    """Where the vehicle may be along its route: the lanes of its edges that it may use,
    the internal lanes it crosses and their junctions' areas."""
    net = network.net
    lanes = [lane for e in dict.fromkeys(edges) for lane in net.getEdge(e).getLanes()
             if lane.allows(CYBERCAR_VCLASS)]
    junctions = []
    for lane_id in lane_ids:
        if lane_id.startswith(":"):
            lanes.append(net.getLane(lane_id))
            junction = _junction_of(lane_id)
            if net.hasNode(junction):
                junctions.append(np.asarray(net.getNode(junction).getShape(), dtype=np.float64))
    shapes = [(*_shape(lane), float(lane.getWidth())) for lane in lanes]
    return corridor_of(shapes, [j for j in junctions if j.ndim == 2 and len(j) >= 3])


def _junction_of(internal_lane_id: str) -> str:
    """The junction of an internal lane (':J_3_0' -> 'J')."""
    return internal_lane_id[1:].rsplit("_", 2)[0]


_CORNER_REACH = 4
"""Poses either side of the sharpest point of a corner in which a junction makes it the
corner of a turn (SUMO's lanes end short of the junction) [count]."""


def _sharp_turn(network: RoadNetwork, edges: Sequence[str], loop: bool,
                lane_ids: Sequence[str], lane_index: NDArray[np.int64],
                edge_index: NDArray[np.int64], at: int, curvature: float) -> _SharpTurnError:
    """What to tell about the corner at pose `at` that cannot be driven, and which turns a
    route round it must not take: the turn at a junction when the corner lies on or next
    to one, else every turn into the edge whose own geometry bends."""
    radius = radius_m(curvature)
    near = range(max(at - _CORNER_REACH, 0), min(at + _CORNER_REACH + 1, len(lane_index)))
    internal = [k for k in near if lane_ids[lane_index[k]].startswith(":")]
    crossing = [k for k in near if edge_index[k] != edge_index[at]]
    if internal or crossing:
        k = min(internal, key=lambda j: abs(j - at)) if internal else crossing[0]
        before = int(edge_index[k]) if internal else int(min(edge_index[k], edge_index[at]))
        after = before + 1 if before + 1 < len(edges) else (0 if loop else before)
        turn = (edges[before], edges[after])
        kind = "turnaround" if network.is_turnaround(*turn) else "turn"
        junction = (f" at junction {_junction_of(lane_ids[lane_index[k]])!r}" if internal
                    else "")
        return _SharpTurnError(frozenset({turn}), f"the {kind} from edge {turn[0]!r} into "
                               f"{turn[1]!r}{junction}", radius)
    i = int(edge_index[at])
    edge = edges[i]
    into = (frozenset((e.getID(), edge) for e in network.net.getEdge(edge).getIncoming())
            if loop or 0 < i < len(edges) - 1 else frozenset())
    return _SharpTurnError(into, f"edge {edge!r}", radius)


class PathFollower:
    """Where a vehicle truly is along its planned path (world side, from the true pose)."""

    def __init__(self, path: PlannedPath) -> None:
        self.path = path
        msg = path.message
        self.cursor = PolylineCursor(msg.x_m, msg.y_m, msg.s_m, msg.loop)
        self.s_m = 0.0
        """Arc length of the last located position [m]."""

    def update(self, x_m: float, y_m: float) -> float:
        """Locate the true position on the path; returns the lateral offset [m], left > 0."""
        self.s_m, offset = self.cursor.locate(x_m, y_m)
        return offset

    @property
    def edge_index(self) -> int:
        """Index in the route of the edge SUMO counts the vehicle on."""
        return int(self.path.edge_index[self.cursor.index])

    @property
    def lane_id(self) -> str:
        """Lane the vehicle's path runs on here."""
        return self.path.lane_ids[int(self.path.lane_index[self.cursor.index])]

    def remaining_route(self) -> list[str]:
        """The SUMO route from the current edge on (for a loop, with the next lap too)."""
        edges = list(self.path.route_edges)
        rest = edges[self.edge_index:]
        return rest + edges if self.path.loop else rest

    def at_end(self, x_m: float, y_m: float, tolerance_m: float) -> bool:
        """True when the vehicle is within `tolerance_m` of the end of an open path."""
        msg = self.path.message
        if msg.loop or self.cursor.index < len(msg.s_m) - 1 - PolylineCursor.AHEAD:
            return False
        return math.hypot(msg.x_m[-1] - x_m, msg.y_m[-1] - y_m) <= tolerance_m
