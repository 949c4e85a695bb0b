"""Pedestrians who react to the cybercars: world side, from the true footprints.

SUMO's pedestrians already evade a vehicle on their lane, but through a model of it that
ignores its rotation (a lane-aligned box of its width), that does not see it on a crossing
until SUMO's junction logic reports it there, and that lets a jammed pedestrian walk
through it. This layer, applied before every SUMO step, keeps each walking person clear of
every cybercar's *true* footprint at the end of the step:

- **Slow down, wait.** A person within `reaction_distance_m` of a cybercar whose next
  step, straight along its heading, would bring its body nearer than `clearance_m` to the
  cybercar's body is slowed to what keeps that clearance: at most the free distance ahead
  of it divided by `approach_time_s` (people slow down as they near a vehicle they walk
  towards), and never more than that distance in one step. With no free distance it waits
  (speed 0). This is ``person.setSpeed``, the one person call libsumo 1.28 survives
  everywhere (``benchmarks/person_moves.py``).
- **Yield to it.** A person outside the space a moving cybercar will cover in the next
  `yield_time_s` (its body stretched ahead by speed x `yield_time_s`) does not step into
  it either: it waits at its edge, as pedestrians wait for a vehicle about to pass. One
  already inside that space is not held by it (only by the body).
- **Make way.** A person already in that space, ahead of the cybercar, steps sideways out
  of it (away from the cybercar's centre line, on the side it is on, at
  `step_aside_speed_mps`) while it walks on, where moving it is safe.
- **Step round it.** A person held this way on an ordinary lane, where moving it is safe,
  slides along the cybercar's outline on the side it is on, at `step_aside_speed_mps`,
  instead of waiting for it to leave: the part of its motion aimed at the cybercar is
  removed. On walking areas and crossings, and near a lane's ends, it only waits (moving a
  person there crashes or corrupts SUMO's walk; the bridge decides, see
  `SumoBridge.step_person_aside`).
- **Go another way.** A person held for `give_up_s` where it cannot be moved round (on a
  walking area or a crossing, in front of a cybercar that stands on its way) leaves the
  simulation, as if it had taken another way: SUMO cannot move it round, and left alone
  it would walk through the cybercar. Each one is counted.
- **Hand back.** A person no longer limited is given back to SUMO's own model
  (``setSpeed(-1)``).

A jammed pedestrian is treated like any other: SUMO may let it squeeze past pedestrians,
never into a cybercar. Scripted persons (moved by `cosim.world.scripted`) are left alone.

Geometry. A person is a circle of radius r; the cybercar's body its rectangle. The person
may move until the distance between centre and rectangle falls to r + clearance: the free
distance along its heading is found by sphere tracing the rectangle's distance function
(exact for a convex shape, conservative when stopped after `TRACE_ITERATIONS`). A person
is predicted to walk at `max(speed now, WALK_BOUND_MPS)`: SUMO's pedestrians have no
acceleration, so one standing now may walk at full speed in the next step.

Units: metres, seconds, radians counter-clockwise from +x (net frame).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numba import njit

from cosim.footprints import Footprints, body_distance, point_body_distance
from cosim.geometry import FloatArray
from cosim.world.road_users import RoadUsers

WALK_BOUND_MPS = 2.0
"""Fastest a SUMO pedestrian is taken to walk in the coming step [m/s] (SUMO's default
walker, 1.39 m/s, with its speed factor's spread of 0.1 and dawdling, stays below it)."""
TRACE_ITERATIONS = 12
"""Sphere-tracing steps of the free distance ahead of a person."""
TRACE_TOLERANCE_M = 1e-3
"""A trace this close to the clearance boundary has reached it [m]."""
MOVED_M = 0.01
"""A person that moved less than this in a step is not taken to move in any direction [m]."""
STOP_MPS = 0.05
"""A limit below this is a wait: speed 0 [m/s]."""


@dataclass(frozen=True, slots=True)
class ReactionParams:
    """How pedestrians react to a cybercar (the scenario's `demand.pedestrian_reaction`).

    Attributes:
        clearance_m: least distance between a person's body and a cybercar's body that a
            person's own step may leave [m].
        reaction_distance_m: a person nearer than this to a cybercar's body reacts to it
            [m]; farther, SUMO's model alone moves it.
        approach_time_s: a person walking towards a cybercar walks at most its free
            distance divided by this [s].
        step_aside_speed_mps: speed of a held person stepping round a cybercar [m/s].
        yield_time_s: a person does not step into the space a moving cybercar covers in
            this time (its body stretched ahead by speed x this) [s]; 0: only its body.
        give_up_s: a person held this long without being able to step round a cybercar
            goes another way: it leaves the simulation [s].
    """

    clearance_m: float
    reaction_distance_m: float
    approach_time_s: float
    step_aside_speed_mps: float
    yield_time_s: float
    give_up_s: float


@dataclass(frozen=True, slots=True)
class Reaction:
    """What one person does in the coming step.

    Attributes:
        person_id: its SUMO id.
        speed_mps: the most it may walk [m/s] (0: it waits).
        aside_xy: where it steps to, sliding round the cybercar, when it is held and may
            step round (the bridge moves it there only where that is safe), else None.
        heading_rad: its heading (kept when it steps aside) [rad].
    """

    person_id: str
    speed_mps: float
    aside_xy: tuple[float, float] | None
    heading_rad: float


def free_distance(body: Footprints, x_m: FloatArray, y_m: FloatArray,
                  heading_rad: FloatArray, keep_m: FloatArray, limit_m: float) -> FloatArray:
    """How far each point may move along its heading before it comes within `keep_m` of a
    body [m], at most `limit_m` (`limit_m` when it never does); 0 for a point within
    `keep_m` already that is not moving away."""
    return _free_distance_kernel(body.x, body.y, np.cos(body.heading), np.sin(body.heading),
                                 body.length, body.width, x_m, y_m, np.cos(heading_rad),
                                 np.sin(heading_rad), keep_m, limit_m)


@njit(cache=True, nogil=True)
def _free_distance_kernel(bx: FloatArray, by: FloatArray, bc: FloatArray, bs: FloatArray,
                          length: FloatArray, width: FloatArray, x: FloatArray,
                          y: FloatArray, ux: FloatArray, uy: FloatArray, keep: FloatArray,
                          limit: float) -> FloatArray:
    """`free_distance` point by point, the bodies' headings given by cosine and sine, the
    points' by their unit vectors (ux, uy): sphere tracing along each heading."""
    out = np.empty(x.shape[0])
    for i in range(x.shape[0]):
        d0 = point_body_distance(x[i], y[i], bx, by, bc, bs, length, width) - keep[i]
        if d0 > TRACE_TOLERANCE_M:
            travelled, gap = 0.0, d0
            for _ in range(TRACE_ITERATIONS):
                travelled = min(travelled + gap, limit)
                gap = point_body_distance(x[i] + travelled * ux[i], y[i] + travelled * uy[i],
                                          bx, by, bc, bs, length, width) - keep[i]
                if not (gap > TRACE_TOLERANCE_M and travelled < limit):
                    break
            out[i] = travelled
        else:
            # one already within keep_m may walk on if its step takes it away from the body
            eps = 1e-3
            ahead = point_body_distance(x[i] + eps * ux[i], y[i] + eps * uy[i], bx, by, bc,
                                        bs, length, width)
            out[i] = limit if ahead > d0 + keep[i] + 0.5 * eps else 0.0
    return out


def swept_zones(bodies: Footprints, yield_time_s: float) -> Footprints | None:
    """The space each moving body covers in the next `yield_time_s`: its rectangle
    stretched ahead by speed x `yield_time_s` [m]; None when no body moves."""
    ahead = np.maximum(bodies.speed, 0.0) * yield_time_s
    if not len(bodies) or float(ahead.max()) <= 1e-6:
        return None
    return Footprints(bodies.x + 0.5 * ahead * np.cos(bodies.heading),
                      bodies.y + 0.5 * ahead * np.sin(bodies.heading), bodies.heading,
                      bodies.speed, bodies.length + ahead, bodies.width, bodies.circle)


def _outward_normal(body: Footprints, x_m: float, y_m: float) -> tuple[float, float]:
    """Unit vector from the nearest body's nearest point to (x, y) (from its centre when
    the point is inside)."""
    d = body_distance(body, np.array([x_m]), np.array([y_m]))[0]
    e = 1e-4
    gx = (body_distance(body, np.array([x_m + e]), np.array([y_m]))[0] - d) / e
    gy = (body_distance(body, np.array([x_m]), np.array([y_m + e]))[0] - d) / e
    n = float(np.hypot(gx, gy))
    if n < 1e-9:
        return 1.0, 0.0
    return float(gx / n), float(gy / n)


class PersonMover(Protocol):
    """What the reactions are carried out through (`cosim.world.sumo_bridge.SumoBridge`)."""

    def limit_person(self, person_id: str, speed_mps: float) -> None:
        """Let the person walk at most `speed_mps` from the coming step."""

    def release_person(self, person_id: str) -> None:
        """Give the person back to SUMO's model."""

    def step_person_aside(self, person_id: str, x_m: float, y_m: float,
                          heading: float) -> bool:
        """Move the person to (x, y) for the coming step if that is safe; whether it was."""

    def remove_person(self, person_id: str) -> bool:
        """Take the person out of the simulation; whether it was."""


@dataclass
class PedestrianReaction:
    """The reactions of the persons around the cybercars, step by step.

    `plan` is given, before each SUMO step of `step_s`, the cybercars' true footprints at
    the end of the step and the persons around each of them; it returns what each person
    that must react does, and the persons that reacted before and are free now
    (`released`).
    """

    params: ReactionParams
    step_s: float
    _limited: set[str] = field(default_factory=set)
    _last_xy: dict[str, tuple[float, float]] = field(default_factory=dict)
    released: tuple[str, ...] = ()
    reacted: set[str] = field(default_factory=set)
    """Every person that has reacted so far."""
    steps_aside: int = 0
    """Steps in which a person was moved round a cybercar so far."""
    gave_up: set[str] = field(default_factory=set)
    """The persons that went another way after waiting `give_up_s` (`apply`)."""
    _held_s: dict[str, float] = field(default_factory=dict)

    def apply(self, mover: PersonMover, bodies: Footprints,
              around: Sequence[RoadUsers]) -> None:
        """Plan the coming step's reactions (`plan`) and carry them out: persons slowed
        down or held, moved aside where `mover` allows it (held where it does not), the
        ones free again handed back."""
        if not len(bodies) and not self._limited:
            return
        held: dict[str, float] = {}
        for reaction in self.plan(bodies, around):
            pid = reaction.person_id
            self.reacted.add(pid)
            if reaction.aside_xy is not None and mover.step_person_aside(
                    pid, *reaction.aside_xy, reaction.heading_rad):
                mover.release_person(pid)
                self.steps_aside += 1
                continue
            if reaction.speed_mps == 0.0:
                held[pid] = self._held_s.get(pid, 0.0) + self.step_s
                if held[pid] >= self.params.give_up_s - 1e-9 and mover.remove_person(pid):
                    self.gave_up.add(pid)
                    self._limited.discard(pid)
                    del held[pid]
                    continue
            mover.limit_person(pid, reaction.speed_mps)
        self._held_s = held
        for person in self.released:
            mover.release_person(person)

    def release_all(self, mover: PersonMover) -> None:
        """Hand every person still slowed or held back to SUMO's model."""
        for person in sorted(self._limited):
            mover.release_person(person)
        self._limited = set()
        self.released = ()

    def plan(self, bodies: Footprints, around: Sequence[RoadUsers]) -> list[Reaction]:
        """The reactions for the coming step; the persons to hand back to SUMO are left in
        `released`."""
        p = self.params
        seen: set[str] = set()
        xs: list[float] = []
        ys: list[float] = []
        hs: list[float] = []
        rs: list[float] = []
        vs: list[float] = []
        ids: list[str] = []
        for users in around:
            for i, pid in enumerate(users.person_ids):
                if pid in seen:
                    continue
                seen.add(pid)
                ids.append(pid)
                xs.append(float(users.person_x_m[i]))
                ys.append(float(users.person_y_m[i]))
                hs.append(float(users.person_heading_rad[i]))
                rs.append(float(users.person_radius_m[i]))
                vs.append(float(users.person_speed_mps[i]))
        reactions: list[Reaction] = []
        if ids and len(bodies):
            x, y, h = np.array(xs), np.array(ys), np.array(hs)
            r = np.array(rs)
            near = body_distance(bodies, x, y) - r < p.reaction_distance_m
            idx = np.flatnonzero(near)
            if idx.size:
                reactions = self._react(bodies, [ids[i] for i in idx], x[idx], y[idx],
                                        h[idx], r[idx], np.array(vs)[idx])
        self._last_xy = dict(zip(ids, zip(xs, ys, strict=True), strict=True))
        limited = {rx.person_id for rx in reactions}
        self.released = tuple(sorted(self._limited - limited))
        self._limited = limited
        return reactions

    def _react(self, bodies: Footprints, ids: list[str], x: FloatArray, y: FloatArray,
               h: FloatArray, r: FloatArray, v: FloatArray) -> list[Reaction]:
        p = self.params
        step = self.step_s
        reach = np.maximum(v, WALK_BOUND_MPS) * step
        keep = r + p.clearance_m
        limit = max(float(reach.max()), WALK_BOUND_MPS * p.approach_time_s)
        free = free_distance(bodies, x, y, h, keep, limit)
        # SUMO moves a person sideways too (changing stripes, on walking areas): the way
        # it moved in the last step counts as well as the way it faces
        moved = self._moved_heading(ids, x, y, h)
        free = np.minimum(free, free_distance(bodies, x, y, moved, keep, limit))
        zones = swept_zones(bodies, p.yield_time_s)
        in_way = np.zeros(len(ids), dtype=bool)
        if zones is not None:
            outside = body_distance(zones, x, y) - keep > TRACE_TOLERANCE_M
            in_way = ~outside & (body_distance(bodies, x, y) - keep > TRACE_TOLERANCE_M)
            if outside.any():
                zone_free = np.minimum(free_distance(zones, x, y, h, keep, limit),
                                       free_distance(zones, x, y, moved, keep, limit))
                free = np.where(outside, np.minimum(free, zone_free), free)
        allowed = np.minimum(free / p.approach_time_s, free / step)
        out: list[Reaction] = []
        for i in np.flatnonzero((allowed < np.maximum(v, WALK_BOUND_MPS)) | in_way):
            speed = float(allowed[i])
            if speed < STOP_MPS:
                speed = 0.0
            if in_way[i] and zones is not None:
                aside = self._out_of_the_way(bodies, zones, float(x[i]), float(y[i]),
                                             float(h[i]), min(float(v[i]), speed),
                                             float(keep[i]))
            elif speed == 0.0:
                aside = self._aside(bodies, float(x[i]), float(y[i]), float(h[i]),
                                    float(keep[i]))
            else:
                aside = None
            out.append(Reaction(ids[i], speed, aside, float(h[i])))
        return out

    def _out_of_the_way(self, bodies: Footprints, zones: Footprints, x: float, y: float,
                        heading: float, speed: float, keep_m: float
                        ) -> tuple[float, float] | None:
        """Where a person in the way of a moving cybercar steps to in one step: on with its
        walk (at `speed`), and sideways away from the cybercar's centre line, on the side
        it is on, at `step_aside_speed_mps`; None when that would not keep `keep_m` from a
        body."""
        j = int(np.argmin([body_distance(zones.take([k]), np.array([x]), np.array([y]))[0]
                           for k in range(len(zones))]))
        c, s = math.cos(float(zones.heading[j])), math.sin(float(zones.heading[j]))
        across = -s * (x - float(zones.x[j])) + c * (y - float(zones.y[j]))
        side = 1.0 if across >= 0.0 else -1.0
        d_side = self.params.step_aside_speed_mps * self.step_s
        d_on = speed * self.step_s
        gx = x + d_on * math.cos(heading) - side * s * d_side
        gy = y + d_on * math.sin(heading) + side * c * d_side
        if body_distance(bodies, np.array([gx]), np.array([gy]))[0] < keep_m:
            return None
        return gx, gy

    def _moved_heading(self, ids: list[str], x: FloatArray, y: FloatArray,
                       heading: FloatArray) -> FloatArray:
        """The direction each person moved in since the last plan [rad]; its heading when
        it moved less than `MOVED_M` or was not seen then."""
        last = self._last_xy
        out = np.empty(len(ids))
        for i, pid in enumerate(ids):
            before = last.get(pid)
            dx = dy = 0.0
            if before is not None:
                dx, dy = float(x[i]) - before[0], float(y[i]) - before[1]
            out[i] = (math.atan2(dy, dx) if math.hypot(dx, dy) >= MOVED_M
                      else float(heading[i]))
        return out

    def _aside(self, bodies: Footprints, x: float, y: float, heading: float,
               keep_m: float) -> tuple[float, float] | None:
        """Where a held person slides to in one step, round the body on its side, keeping
        `keep_m`; None when no slide keeps it (a corner, another body)."""
        nx, ny = _outward_normal(bodies, x, y)
        ux, uy = np.cos(heading), np.sin(heading)
        # the tangent that continues its motion best (head-on: either, the same each time)
        tx, ty = -ny, nx
        along = ux * tx + uy * ty
        sign = 1.0 if along >= 0.0 else -1.0
        d = self.params.step_aside_speed_mps * self.step_s
        gx, gy = x + sign * tx * d, y + sign * ty * d
        # pushed back out to the clearance if the outline curves away under it
        gap = body_distance(bodies, np.array([gx]), np.array([gy]))[0] - keep_m
        if gap < 0.0:
            gx, gy = gx + nx * (-gap), gy + ny * (-gap)
            gap = body_distance(bodies, np.array([gx]), np.array([gy]))[0] - keep_m
            if gap < -TRACE_TOLERANCE_M:
                return None
        return float(gx), float(gy)
