"""Routes drawn at random on a network, kept only if central management can plan a path
the cybercar can drive along them (for starter scenarios and benchmarks on real cities).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np

from cosim.errors import InputError
from cosim.scenario import CybercarSpec
from cosim.world.central import PlannedPath, plan_path
from cosim.world.network import CYBERCAR_VCLASS, RoadNetwork


@dataclass(frozen=True)
class DrawnRoute:
    """A route from one edge to another with its planned path."""

    from_edge: str
    to_edge: str
    planned: PlannedPath


@dataclass
class RouteDraw:
    """What a draw found: the routes, and the pairs of edges it turned down and why."""

    routes: list[DrawnRoute] = field(default_factory=list)
    refused: list[tuple[str, str, str]] = field(default_factory=list)
    """(from edge, to edge, why) of pairs whose route the vehicle cannot drive."""
    tried: int = 0
    """Pairs of edges drawn."""


def cybercar_edges(network: RoadNetwork) -> list[str]:
    """The normal edges cybercars may drive on, sorted by id."""
    return sorted(e.getID() for e in network.net.getEdges(withInternal=False)
                  if e.getFunction() == "" and e.allows(CYBERCAR_VCLASS))


def draw_routes(network: RoadNetwork, template: CybercarSpec, rng: np.random.Generator, *,
                count: int, min_m: float, max_m: float, max_tries: int = 2000,
                accept: Callable[[PlannedPath], str | None] | None = None) -> RouteDraw:
    """Up to `count` routes between edges drawn at random, each with a path of `min_m` to
    `max_m` that `template`'s vehicle can drive (its route replaced by from/to edges) and
    that `accept` does not turn down (it returns why, or None).

    The draw depends only on the network and `rng`: the same seed gives the same routes.
    """
    edges = cybercar_edges(network)
    draw = RouteDraw()
    for a, b in _pairs(network, edges, rng, max_tries, min_m, max_m):
        if len(draw.routes) >= count:
            break
        draw.tried += 1
        path, cost = network.net.getShortestPath(network.net.getEdge(a), network.net.getEdge(b),
                                                 vClass=CYBERCAR_VCLASS)
        if path is None or not min_m <= cost <= max_m + 50.0:
            continue
        spec = template.model_copy(update={"route": template.route.model_validate(
            {"from_edge": a, "to_edge": b})})
        try:
            planned = plan_path(spec, network)
        except InputError as exc:
            draw.refused.append((a, b, exc.message))
            continue
        if not min_m <= planned.message.length_m <= max_m:
            continue
        why = accept(planned) if accept is not None else None
        if why is not None:
            draw.refused.append((a, b, why))
            continue
        draw.routes.append(DrawnRoute(a, b, planned))
    return draw


def _pairs(network: RoadNetwork, edges: list[str], rng: np.random.Generator, tries: int,
           min_m: float, max_m: float) -> Iterator[tuple[str, str]]:
    """Pairs of edges whose middles lie between half of `min_m` and `max_m` apart as the
    crow flies (a route between them may then have a length in range)."""
    net = network.net
    middle = np.array([net.getEdge(e).getShape()[len(net.getEdge(e).getShape()) // 2]
                       for e in edges], dtype=np.float64)
    for _ in range(tries):
        i = int(rng.integers(len(edges)))
        gap = np.hypot(*(middle - middle[i]).T)
        near = np.flatnonzero((gap >= 0.5 * min_m) & (gap <= max_m))
        if len(near):
            yield edges[i], edges[int(near[rng.integers(len(near))])]
