"""Generate a layout of reflective poles beside the roads that a vehicle class drives on.

Frames and units: positions are net coordinates in metres (see `poles_gis.network`); distances
along a road are arc lengths in metres along the lane centre lines, as driven.

**Streets.** Edges are first grouped into *road units*: a one-way edge, or a two-way pair (an
edge and its reverse: from/to nodes swapped and the same geometry reversed, within 1 m). Units
are then chained into *streets*: a unit continues into the next one at a node when

* exactly two units meet at that node (a plain geometry node, whatever the angle), or
* the next unit is the only one leaving the node within 30 degrees of straight on, and the unit
  is the only one entering within 30 degrees of that next unit (a mutual, unique continuation);

and both are of the same kind (two-way with two-way, one-way with one-way in the same direction).
Distances along a street run across its edges and across the junctions between them (the gap
between the end of one lane and the start of the next counts), so a street of several edges
keeps one rhythm instead of restarting at each edge.

**Kerbs.** A pole stands ``offset_m`` beyond the outer edge of the outermost *vehicle* lane of its
side (a lane some class other than pedestrians may use: bus and bicycle lanes included, sidewalks
excluded), so it may stand on a sidewalk but never on a carriageway. The right kerb of a one-way
street is beyond its rightmost vehicle lane, its left kerb beyond its leftmost one. A two-way
street has two kerbs, each the right kerb of one direction and the left kerb of the other;
``sides`` is applied to each direction that the vehicle class may use (and that is in ``edges``)
and every physical kerb is planted at most once. So a two-way street used in both directions gets
both kerbs whatever ``sides`` is, and a one-way street gets one (right or left) or both kerbs.

**Rhythm and count.** Arc length s along a street is measured along the rightmost vehicle lanes
of its *reference direction*: the direction of its unit with the smallest edge id (for a
two-way pair used one way only, the used direction), kept through the chain. Along a street of
length L, the *first* kerb (the right kerb of the reference direction) gets poles at s = 0,
spacing, 2 spacing, ... <= L; the *second* kerb (the other kerb of a two-way street, or the
left kerb of a one-way street) gets poles at s = spacing/2, 3 spacing/2, ... <= L, so the two
kerbs are staggered by half a spacing. A position on the second kerb is put at the same
fraction of the length of the lane beside it (of the same edge or reverse edge) as on the
reference lane, so the stagger holds on curves, where the two kerbs differ in length. The ends
of a street are the ends of its first and last lanes (at a dead end SUMO's lanes run to the
node). A straight 500 m two-way street with spacing 50 m thus gets 11 poles on its first kerb
(0, 50, ..., 500 m) and 10 on the other (25, 75, ..., 475 m), 21 in all; with only one
direction used and ``sides="right"`` it gets the 11.

**Filters**, in this order: a pole is dropped if it falls in a junction between two edges of its
street, if its kerb has no room for it (the kerb line of a short lane with a tight corner
vanishes when offset by more than the corner's radius: real OSM networks have such lanes), if it
is nearer than ``offset_m`` to any vehicle lane of the network (internal lanes included), if it
is inside or on a junction shape, and finally if it is nearer than ``min_spacing_m`` to a pole
kept before it.

Lane and edge shapes are read through `poles_gis.network.clean_shape`: repeated points and
zero-length lanes (netconvert writes both on real data) change nothing in the layout.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from itertools import pairwise
from typing import Literal, get_args

import numpy as np
import shapely
from numpy.typing import NDArray

from poles_gis.errors import PoleInputError
from poles_gis.network import (
    DEFAULT_VCLASS,
    Edge,
    Lane,
    Network,
    check_vclass,
    clean_shape,
    is_vehicle_lane,
    lane_lines,
    lane_shape,
)
from poles_gis.points import query_points
from poles_gis.pole import Pole, Side

Sides = Literal["right", "left", "both"]

REVERSE_TOLERANCE_M = 1.0
"""Largest Hausdorff distance between an edge and its reversed partner of a two-way pair."""
STRAIGHT_ON_DEG = 30.0
"""Largest change of heading for a unit to continue into the next one at a junction."""
HEADING_WINDOW_M = 10.0
"""Length over which the heading at the end of an edge is measured."""
CLEARANCE_TOLERANCE_M = 1e-4
"""Rounding allowance on the ``offset_m`` clearance from vehicle lanes."""


@dataclass(frozen=True)
class _Unit:
    """A one-way edge, or a two-way pair, in the orientation of `ahead`."""

    ahead: Edge
    behind: Edge | None
    ahead_used: bool
    behind_used: bool

    @property
    def key(self) -> str:
        """The same for both orientations of a pair."""
        return str(min(e.getID() for e in (self.ahead, self.behind) if e is not None))

    def flipped(self) -> _Unit:
        assert self.behind is not None
        return _Unit(self.behind, self.ahead, self.behind_used, self.ahead_used)


@dataclass(frozen=True)
class Street:
    """Road units chained end to end, in the street's reference direction.

    Attributes:
        edges: the edges of the reference direction, in driving order.
        reverse_edges: for each of them, its reverse edge (two-way street) or None.
    """

    edges: tuple[str, ...]
    reverse_edges: tuple[str | None, ...]


@dataclass(frozen=True)
class _Piece:
    """A stretch of kerb beside one lane."""

    lane: Lane
    edge_id: str
    side: Side
    planted: bool


@dataclass(frozen=True)
class _Candidates:
    """Candidate poles before filtering; arrays of the same length."""

    xy: NDArray[np.float64]
    offset_m: NDArray[np.float64]
    piece: list[_Piece]


def generate_layout(
    net: Network,
    *,
    spacing_m: float = 50.0,
    offset_m: float = 1.0,
    sides: Sides = "right",
    vclass: str = DEFAULT_VCLASS,
    edges: Iterable[str] | None = None,
    seed: int = 0,
    jitter_m: float = 0.0,
    min_spacing_m: float | None = None,
    diameter_m: float = 0.05,
) -> list[Pole]:
    """Poles along every street that `vclass` may use (module docstring: the rules).

    Args:
        net: the road network.
        spacing_m: distance between consecutive poles of a kerb along the street (m, > 0).
        offset_m: distance from the outer edge of the outermost vehicle lane (m, > 0).
        sides: which side(s) of each direction of travel: "right", "left" or "both".
        vclass: the SUMO vehicle class whose roads get poles.
        edges: only these edge ids (each must allow `vclass`); default: every edge allowing it.
        seed: seed of ``numpy.random.default_rng`` for the jitter.
        jitter_m: standard deviation (m) of Gaussian planting errors, drawn along the road and
            across it; the across error is taken outwards (its absolute value is added to the
            offset), so jitter never brings a pole nearer to the road than `offset_m`.
        min_spacing_m: no two poles nearer than this (m); default ``spacing_m / 2``.
        diameter_m: diameter of every pole (m, > 0).

    Returns:
        The poles in street order, with ids ``P0001``, ``P0002``, ... in that order.

    Raises:
        PoleInputError: a parameter out of range, an unknown vehicle class or edge id.
    """
    _check_parameters(spacing_m, offset_m, sides, jitter_m, min_spacing_m, diameter_m)
    check_vclass(vclass)
    used = _used_edges(net, vclass, edges)
    streets = _chain_units(_road_units(net, used))
    rng = np.random.default_rng(seed)
    candidates = _place(streets, sides, spacing_m, offset_m, jitter_m, rng)
    keep = _clear_of_roads(net, candidates, offset_m)
    keep = keep[_spread_out(candidates.xy[keep], spacing_m / 2 if min_spacing_m is None
                            else min_spacing_m)]
    digits = max(4, len(str(len(keep))))
    return [
        Pole(
            id=f"P{n:0{digits}d}", x=float(candidates.xy[i, 0]), y=float(candidates.xy[i, 1]),
            edge=candidates.piece[i].edge_id, side=candidates.piece[i].side,
            offset_m=float(candidates.offset_m[i]), diameter_m=diameter_m,
        )
        for n, i in enumerate(keep, start=1)
    ]


def find_streets(
    net: Network, *, vclass: str = DEFAULT_VCLASS, edges: Iterable[str] | None = None
) -> list[Street]:
    """The streets (chained road units) that `generate_layout` plants along, in its order."""
    check_vclass(vclass)
    chains = _chain_units(_road_units(net, _used_edges(net, vclass, edges)))
    return [
        Street(tuple(u.ahead.getID() for u in chain),
               tuple(None if u.behind is None else u.behind.getID() for u in chain))
        for chain in chains
    ]


def _check_parameters(
    spacing_m: float, offset_m: float, sides: str, jitter_m: float,
    min_spacing_m: float | None, diameter_m: float,
) -> None:
    """PoleInputError naming the first parameter out of range."""
    checks = [
        ("spacing_m", spacing_m, spacing_m > 0, "a distance > 0 m"),
        ("offset_m", offset_m, offset_m > 0, "a distance > 0 m"),
        ("jitter_m", jitter_m, jitter_m >= 0, "a distance >= 0 m"),
        ("diameter_m", diameter_m, diameter_m > 0, "a diameter > 0 m"),
    ]
    if min_spacing_m is not None:
        checks.append(("min_spacing_m", min_spacing_m, min_spacing_m >= 0, "a distance >= 0 m"))
    for name, value, ok, expected in checks:
        if not (ok and math.isfinite(value)):
            raise PoleInputError(f"{name} = {value!r}: expected {expected}", field=name)
    if sides not in get_args(Sides):
        raise PoleInputError(
            f"sides = {sides!r}: expected one of {', '.join(get_args(Sides))}", field="sides"
        )


def _used_edges(net: Network, vclass: str, edges: Iterable[str] | None) -> list[Edge]:
    """The edges to plant along: `edges` (checked) or every normal edge allowing `vclass`."""
    if edges is None:
        return [e for e in net.normal_edges() if _allows(e, vclass)]
    chosen = sorted({net.edge(edge_id) for edge_id in edges})
    for edge in chosen:
        if edge.isSpecial() or not _allows(edge, vclass):
            raise PoleInputError(
                f"edge {edge.getID()!r} has no lane for vehicle class {vclass!r}",
                net.source, "edges",
            )
    return chosen


def _allows(edge: Edge, vclass: str) -> bool:
    return any(lane.allows(vclass) and is_vehicle_lane(lane) for lane in edge.getLanes())


def _road_units(net: Network, used: Sequence[Edge]) -> list[_Unit]:
    """One-way edges and two-way pairs covering `used`, sorted by key.

    A pair is oriented along its used edge when only one of the two is used, else along the
    edge with the smaller id.
    """
    used_ids = {e.getID() for e in used}
    units: dict[str, _Unit] = {}
    for edge in used:
        reverse = _reverse_of(edge)
        if reverse is not None and _reverse_of(reverse) is edge:
            reverse_id = reverse.getID()
            unit = _Unit(edge, reverse, True, reverse_id in used_ids)
            if unit.behind_used and reverse_id < unit.ahead.getID():
                unit = unit.flipped()
        else:
            unit = _Unit(edge, None, True, False)
        units.setdefault(unit.key, unit)
    return [units[key] for key in sorted(units)]


def _reverse_of(edge: Edge) -> Edge | None:
    """The edge running the other way over the same geometry, if any (nearest one)."""
    shape = _raw_shape(edge)
    best, best_distance = None, REVERSE_TOLERANCE_M
    for other in edge.getToNode().getOutgoing():
        if other.getToNode() is not edge.getFromNode() or other.isSpecial():
            continue
        if not any(is_vehicle_lane(lane) for lane in other.getLanes()):
            continue
        distance = _shape_distance(shape, _raw_shape(other)[::-1])
        if distance <= best_distance:
            best, best_distance = other, distance
    return best


def _raw_shape(edge: Edge) -> NDArray[np.float64]:
    """An edge's geometry between its nodes (N x 2, m), through `clean_shape`."""
    return clean_shape(edge.getRawShape(), field=f"edge {edge.getID()} shape")


def _shape_distance(a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
    """Hausdorff distance between two polylines (m), or for polylines with as many vertices the
    largest distance between corresponding vertices (an upper bound of it)."""
    if a.shape == b.shape:
        return float(np.hypot(*(a - b).T).max())
    return float(shapely.hausdorff_distance(shapely.LineString(a), shapely.LineString(b)))


def _chain_units(units: Sequence[_Unit]) -> list[list[_Unit]]:
    """Chain the road units into streets (module docstring), in order of their first unit."""
    links = _Links(units)
    streets: list[list[_Unit]] = []
    done: set[str] = set()
    for unit in units:
        if unit.key in done:
            continue
        chain, members = [unit], {unit.key}
        while (before := links.previous(chain[0])) is not None and before.key not in members:
            chain.insert(0, before)
            members.add(before.key)
        while (after := links.next(chain[-1])) is not None and after.key not in members:
            chain.append(after)
            members.add(after.key)
        done |= members
        streets.append(chain)
    return sorted(streets, key=lambda chain: min(u.key for u in chain))


class _Links:
    """Which oriented unit continues which, at the nodes where they meet."""

    def __init__(self, units: Sequence[_Unit]) -> None:
        self.entering: dict[str, list[_Unit]] = defaultdict(list)
        self.leaving: dict[str, list[_Unit]] = defaultdict(list)
        self.touching: dict[str, set[str]] = defaultdict(set)
        for unit in units:
            for oriented in (unit,) if unit.behind is None else (unit, unit.flipped()):
                self.leaving[oriented.ahead.getFromNode().getID()].append(oriented)
                self.entering[oriented.ahead.getToNode().getID()].append(oriented)
            for node in (unit.ahead.getFromNode(), unit.ahead.getToNode()):
                self.touching[node.getID()].add(unit.key)
        self._headings: dict[tuple[str, bool], float] = {}

    def next(self, unit: _Unit) -> _Unit | None:
        """The unit that `unit` continues into at its end node, if any."""
        node = unit.ahead.getToNode().getID()
        candidates = [u for u in self.leaving[node] if _compatible(unit, u)]
        if len(self.touching[node]) == 2 and len(candidates) == 1:
            return candidates[0]
        ahead = [u for u in candidates if self._turn_deg(unit, u) < STRAIGHT_ON_DEG]
        if len(ahead) != 1:
            return None
        behind = [u for u in self.entering[node]
                  if _compatible(u, ahead[0]) and self._turn_deg(u, ahead[0]) < STRAIGHT_ON_DEG]
        return ahead[0] if len(behind) == 1 else None

    def previous(self, unit: _Unit) -> _Unit | None:
        """The unit that continues into `unit` at its start node, if any."""
        node = unit.ahead.getFromNode().getID()
        candidates = [u for u in self.entering[node] if _compatible(u, unit)]
        if len(self.touching[node]) == 2 and len(candidates) == 1:
            return candidates[0]
        behind = [u for u in candidates if self._turn_deg(u, unit) < STRAIGHT_ON_DEG]
        if len(behind) != 1:
            return None
        ahead = [u for u in self.leaving[node]
                 if _compatible(behind[0], u) and self._turn_deg(behind[0], u) < STRAIGHT_ON_DEG]
        return behind[0] if len(ahead) == 1 else None


    def _turn_deg(self, first: _Unit, then: _Unit) -> float:
        """Change of heading (degrees, 0..180) from the end of `first` to the start of `then`."""
        a = self._heading(first.ahead, at_end=True)
        b = self._heading(then.ahead, at_end=False)
        return abs((math.degrees(b - a) + 180.0) % 360.0 - 180.0)

    def _heading(self, edge: Edge, *, at_end: bool) -> float:
        """Heading (rad) of `edge` over its first or last HEADING_WINDOW_M."""
        key = (edge.getID(), at_end)
        if key not in self._headings:
            self._headings[key] = _heading(
                clean_shape(edge.getShape(), field=f"edge {edge.getID()} shape"), at_end=at_end)
        return self._headings[key]


def _compatible(first: _Unit, then: _Unit) -> bool:
    """Different units of the same kind (both one-way, or both two-way)."""
    return first.key != then.key and (first.behind is None) == (then.behind is None)


def _heading(shape: NDArray[np.float64], *, at_end: bool) -> float:
    """Heading (rad) over the first or last HEADING_WINDOW_M of a polyline (0 for a polyline
    of length 0)."""
    line = shapely.LineString(shape)
    window = min(HEADING_WINDOW_M, line.length)
    if at_end:
        a, b = line.interpolate(line.length - window), line.interpolate(line.length)
    else:
        a, b = line.interpolate(0.0), line.interpolate(window)
    return math.atan2(b.y - a.y, b.x - a.x)


@dataclass(frozen=True)
class _Kerb:
    """One kerb of a street: one piece per road unit of the street, in the street's order.

    `half_phase`: the second kerb of the street (poles at half a spacing).
    `backwards`: its lanes run against the street's reference direction.
    """

    pieces: list[_Piece]
    half_phase: bool
    backwards: bool


def _kerbs(chain: Sequence[_Unit], sides: Sides) -> list[_Kerb]:
    """The kerbs of a street (module docstring), first kerb first."""
    wanted = {"right": {"right"}, "left": {"left"}, "both": {"right", "left"}}[sides]
    if chain[0].behind is None:
        return [
            _Kerb([_Piece(_outer_lane(u.ahead, side), u.ahead.getID(), side, True)
                   for u in chain], half_phase=side == "left", backwards=False)
            for side in ("right", "left") if side in wanted
        ]
    first = [_Piece(_outer_lane(u.ahead, "right"), u.ahead.getID(), "right",
                    _two_way_planted(u, wanted, first_kerb=True)) for u in chain]
    second = [_Piece(_outer_lane(u.behind, "right"), u.behind.getID(), "right",
                     _two_way_planted(u, wanted, first_kerb=False))
              for u in chain if u.behind is not None]
    return [_Kerb(first, half_phase=False, backwards=False),
            _Kerb(second, half_phase=True, backwards=True)]


def _two_way_planted(unit: _Unit, wanted: set[str], *, first_kerb: bool) -> bool:
    """Whether a kerb of a two-way unit is planted: the first kerb is the right side of `ahead`
    and the left side of `behind`; the second kerb the right of `behind`, the left of `ahead`."""
    own, other = (unit.ahead_used, unit.behind_used)
    if not first_kerb:
        own, other = other, own
    return (own and "right" in wanted) or (other and "left" in wanted)


def _outer_lane(edge: Edge, side: Side) -> Lane:
    """The rightmost (or leftmost) lane of `edge` that a class other than pedestrians may use."""
    lanes = [lane for lane in edge.getLanes() if is_vehicle_lane(lane)]
    return lanes[0] if side == "right" else lanes[-1]


def _place(
    streets: Sequence[Sequence[_Unit]], sides: Sides, spacing_m: float, offset_m: float,
    jitter_m: float, rng: np.random.Generator,
) -> _Candidates:
    """Candidate poles of every kerb of every street, in street order."""
    pieces: list[_Piece] = []
    index: list[NDArray[np.intp]] = [np.empty(0, dtype=np.intp)]
    along: list[NDArray[np.float64]] = [np.empty(0)]
    outwards: list[NDArray[np.float64]] = [np.empty(0)]
    for chain in streets:
        frame = _Frame([_outer_lane(u.ahead, "right") for u in chain])
        for kerb in _kerbs(chain, sides):
            i, s, out = _targets(frame, kerb, spacing_m, jitter_m, rng)
            index.append(i + len(pieces))
            along.append(s)
            outwards.append(out)
            pieces += kerb.pieces
    return _on_kerbs(pieces, np.concatenate(index), np.concatenate(along), offset_m,
                     np.concatenate(outwards))


def _length(lane: Lane) -> float:
    """Length of a lane's centre line (m)."""
    return float(np.hypot(*np.diff(lane_shape(lane), axis=0).T).sum())


class _Frame:
    """Arc length along a street: along the right lanes of its reference direction, end to end,
    the gaps between one lane's end and the next one's start included."""

    def __init__(self, lanes: Sequence[Lane]) -> None:
        shapes = [lane_shape(lane) for lane in lanes]
        self.lengths = np.array([_length(lane) for lane in lanes])
        gaps = np.array([0.0] + [float(np.hypot(*(b[0] - a[-1]))) for a, b in pairwise(shapes)])
        self.starts = np.cumsum(gaps) + np.concatenate([[0.0], np.cumsum(self.lengths)[:-1]])
        self.total = float(self.starts[-1] + self.lengths[-1])

    def locate(self, u: NDArray[np.float64]) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
        """For arc lengths `u`: the unit index and the fraction (0..1) along its lane; the
        fraction is outside 0..1 for positions in the gap before a lane."""
        index = np.clip(np.searchsorted(self.starts, u, side="right") - 1, 0, len(self.starts) - 1)
        length = np.where(self.lengths[index] > 0, self.lengths[index], 1.0)
        return index, (u - self.starts[index]) / length


def _targets(
    frame: _Frame, kerb: _Kerb, spacing_m: float, jitter_m: float, rng: np.random.Generator
) -> tuple[NDArray[np.intp], NDArray[np.float64], NDArray[np.float64]]:
    """Pole positions on one kerb: piece index, arc length along the piece's lane (m) and
    outward jitter (m). A position at a fraction of the street's frame lane is put at the same
    fraction of the piece's lane (from its end if the kerb runs backwards); positions in the
    junction gaps of the frame or beside unplanted pieces are dropped."""
    u = np.arange(spacing_m / 2 if kerb.half_phase else 0.0, frame.total + 1e-9, spacing_m)
    noise = rng.normal(0.0, jitter_m, size=(2, len(u))) if jitter_m > 0 else np.zeros((2, len(u)))
    index, fraction = frame.locate(u + noise[0])
    planted = np.array([p.planted for p in kerb.pieces])
    tolerance = 1e-9 / np.maximum(frame.lengths[index], 1e-9)
    ok = (fraction >= -tolerance) & (fraction <= 1 + tolerance) & planted[index]
    index, fraction = index[ok], np.clip(fraction[ok], 0.0, 1.0)
    if kerb.backwards:
        fraction = 1.0 - fraction
    lengths = np.array([_length(kerb.pieces[i].lane) for i in index])
    return index, fraction * lengths, np.abs(noise[1][ok])


def _on_kerbs(
    pieces: Sequence[_Piece], index: NDArray[np.intp], s: NDArray[np.float64], offset_m: float,
    outwards: NDArray[np.float64],
) -> _Candidates:
    """Pole positions from arc lengths along lanes, `offset_m` and outward jitter (m).

    The kerb line of a piece is its lane's centre line offset (mitred) by half the lane width
    plus `offset_m`; a pole is the point of that line nearest to the lane point at `s`, moved
    outwards (away from that lane point) by its jitter. Where the kerb line vanishes (a tight
    corner of a short lane, a zero-length lane) the position is NaN: no room for a pole.
    """
    used, inverse = np.unique(index, return_inverse=True)
    lanes = [pieces[i].lane for i in used]
    lines = lane_lines(lanes)
    widths = np.array([lane.getWidth() for lane in lanes], dtype=np.float64)
    sign = np.array([1.0 if pieces[i].side == "left" else -1.0 for i in used])
    kerbs = np.array([_longest_line(g) for g in shapely.offset_curve(
        lines, sign * (widths / 2 + offset_m), join_style="mitre")], dtype=object)
    centre = shapely.line_interpolate_point(lines[inverse], s)
    on_kerb = shapely.line_interpolate_point(
        kerbs[inverse], shapely.line_locate_point(kerbs[inverse], centre)
    )
    xy = np.column_stack([shapely.get_x(on_kerb), shapely.get_y(on_kerb)])
    away = xy - np.column_stack([shapely.get_x(centre), shapely.get_y(centre)])
    norm = np.hypot(away[:, 0], away[:, 1])
    xy = xy + away * (outwards / np.where(norm > 0, norm, 1.0))[:, None]
    return _Candidates(xy, offset_m + outwards, [pieces[i] for i in index])


def _longest_line(geometry: shapely.Geometry) -> shapely.LineString:
    """`geometry` if it is a LineString, else its longest LineString part (an empty
    LineString if it has none)."""
    if isinstance(geometry, shapely.LineString):
        return geometry
    parts = [g for g in shapely.get_parts(geometry) if isinstance(g, shapely.LineString)]
    return max(parts, key=lambda g: g.length, default=shapely.LineString())


def _clear_of_roads(net: Network, candidates: _Candidates, offset_m: float) -> NDArray[np.intp]:
    """Indices of the candidates clear of every vehicle lane by `offset_m` and of junctions
    (a candidate without a position, NaN, is not)."""
    xy = candidates.xy
    bad = np.asarray(~np.isfinite(xy).all(axis=1), dtype=bool)
    near_lane, _ = query_points(net.vehicle_lane_index, xy,
                                within_m=offset_m - min(CLEARANCE_TOLERANCE_M, offset_m / 2))
    bad[near_lane] = True
    in_junction, _ = query_points(net.junction_index, xy)
    bad[in_junction] = True
    return np.flatnonzero(~bad)


def _spread_out(xy: NDArray[np.float64], min_spacing_m: float) -> NDArray[np.intp]:
    """Indices of the points kept when each point nearer than `min_spacing_m` to an earlier kept
    point is dropped (greedy, in order; a grid of cells of that size finds the neighbours)."""
    if min_spacing_m <= 0:
        return np.arange(len(xy))
    cells: dict[tuple[int, int], list[int]] = defaultdict(list)
    kept: list[int] = []
    for i, (x, y) in enumerate(xy.tolist()):
        cx, cy = math.floor(x / min_spacing_m), math.floor(y / min_spacing_m)
        near = (
            j for dx in (-1, 0, 1) for dy in (-1, 0, 1) for j in cells.get((cx + dx, cy + dy), ())
        )
        if any(math.hypot(x - xy[j, 0], y - xy[j, 1]) < min_spacing_m for j in near):
            continue
        cells[(cx, cy)].append(i)
        kept.append(i)
    return np.array(kept, dtype=np.intp)
