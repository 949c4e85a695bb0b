"""Which pedestrians SUMO has jammed: a stand-in for a state SUMO does not tell.

SUMO's striping model (`MSPModel_Striping::PState::walk`, SUMO 1.28) jams a pedestrian that
cannot move and has stood still (walking slower than 0.1 m/s, SUMO's halting speed) for
longer than the jam time: ``--pedestrian.striping.jamtime`` (the scenario's
``demand.pedestrian_jam_time_s``), or ``--pedestrian.striping.jamtime.crossing`` on a
crossing and on a walking area crossed by vehicle lanes when the vehicle in its way has
waited that long. A jammed pedestrian walks through everything, vehicles included, at a
quarter of its speed (less its dawdling: 0.05-0.35 m/s for a 1.39 m/s walker); others and
SUMO's vehicles ignore it; it stops being jammed when it has 0.4 m of free way ahead, and
then walks at 0.8-1 times its speed again.

TraCI has no call for that state (``isJammed`` is internal to the model; SUMO only counts
jams, ``stats.persons.jammed``, and logs each onset in a warning) and SUMO's waiting time
(``person.getWaitingTime``) drops back to 0 as soon as the jammed pedestrian squeezes on
faster than 0.1 m/s, so at a contact the waiting time alone would miss it. This module
keeps the evidence instead, from what the co-simulation reads every step anyway (the
speeds of the persons around each cybercar): `JamWatch` remembers, per person, the longest
it has stood still since it last walked freely (`FREE_WALK_MPS` for `FREE_WALK_S`), and
`is_jammed` compares that with the jam time of the lane it is on (and takes one that walks
freely at the contact as not jammed: SUMO has freed it, or it walks where SUMO shows it no
obstacle, which is the cause of the contact then). The proxy is blind to a
pedestrian that got jammed before it came within the cybercar's sensing radius (then only
its waiting time at the contact counts), and takes the crossing's jam time on every walking
area (an upper bound of how soon SUMO jams there) and SUMO's ordinary one on narrow lanes
(where SUMO may jam a pedestrian facing oncoming ones after 1 s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from cosim.world.network import LaneType
from cosim.world.road_users import RoadUsers

HALTING_MPS = 0.1
"""SUMO's halting speed: a pedestrian slower than this is standing still, and its waiting
time grows [m/s]."""
FREE_WALK_MPS = 0.5
"""A pedestrian faster than this walks freely: faster than a jammed one squeezes (a quarter
of a walking speed of up to 1.7 m/s), slower than a freed one walks (0.8 of it) [m/s]."""
FREE_WALK_S = 0.5
"""Walking freely for this long clears a pedestrian's record [s] (a jammed one with a few
centimetres of free way can walk fast for a step)."""
TIME_TOL_S = 1e-6
"""Slack on comparing sums of float steps with a jam time [s]."""


@dataclass
class _Record:
    """What is remembered of one pedestrian that has been slow."""

    standing_since_s: float | None = None
    """When its current stand began (the time of the step before its first still step:
    `t - standing_since_s` is SUMO's waiting time), or None when it is not standing [s]."""
    longest_s: float = 0.0
    """Its longest stand since it last walked freely that it did not end by walking off
    freely [s]: a stand that ends in a squeeze (slower than `FREE_WALK_MPS`)."""
    free_since_s: float | None = None
    """When it began walking freely, or None when it is not [s]."""


@dataclass
class JamWatch:
    """The pedestrians around one cybercar that have stood still, and for how long.

    `update` is given the road users around the cybercar at every SUMO step; a person out
    of sight is forgotten. Only persons slower than `FREE_WALK_MPS`, or remembered, cost
    anything.

    The record follows SUMO's rule: a pedestrian that has stood still for longer than the
    jam time and still cannot move is jammed at the next step, and squeezes on slowly; one
    whose way clears walks off at 0.8 times its speed or more, and was not jammed. So a
    stand counts when the pedestrian ends it slower than `FREE_WALK_MPS` (or has not ended
    it yet), and the record is cleared once it has walked freely for `FREE_WALK_S`.
    """

    _records: dict[str, _Record] = field(default_factory=dict)
    _last_t_s: float | None = None

    def update(self, t_s: float, users: RoadUsers) -> None:
        """The persons around the cybercar at time `t_s` [s], with their speeds."""
        previous = self._last_t_s if self._last_t_s is not None else t_s
        self._last_t_s = t_s
        remembered = self._records
        records: dict[str, _Record] = {}
        for pid, speed in zip(users.person_ids, users.person_speed_mps.tolist(), strict=True):
            record = remembered.get(pid)
            if record is None:
                if speed >= FREE_WALK_MPS:
                    continue
                record = _Record()
            if _step(record, speed, t_s, previous):
                records[pid] = record
        self._records = records

    def stood_s(self, person_id: str) -> float:
        """The longest the person has stood still since it last walked freely (its stand
        now included), as far as this watch has seen it (0 for one it has not) [s]."""
        record = self._records.get(person_id)
        if record is None:
            return 0.0
        now = (0.0 if record.standing_since_s is None or self._last_t_s is None
               else self._last_t_s - record.standing_since_s)
        return max(record.longest_s, now)


def _step(record: _Record, speed_mps: float, t_s: float, previous_s: float) -> bool:
    """Update a person's record with its speed at `t_s` (the previous step at
    `previous_s`); whether it is still worth keeping (False once the person has walked
    freely for `FREE_WALK_S`)."""
    if speed_mps < HALTING_MPS:
        if record.standing_since_s is None:
            record.standing_since_s = previous_s
        record.free_since_s = None
        return True
    stand = None if record.standing_since_s is None else previous_s - record.standing_since_s
    record.standing_since_s = None
    if speed_mps < FREE_WALK_MPS:
        if stand is not None:
            record.longest_s = max(record.longest_s, stand)
        record.free_since_s = None
        return True
    if record.free_since_s is None:
        record.free_since_s = previous_s
    return t_s - record.free_since_s < FREE_WALK_S - TIME_TOL_S


def jam_time_s(lane_type: LaneType | None, jam_time: float, crossing_jam_time: float
               ) -> float:
    """How long a pedestrian on a lane of this type stands still before SUMO jams it [s]:
    the crossing's jam time on a crossing, the shorter of the two on a walking area, the
    ordinary one elsewhere."""
    if lane_type == "crossing":
        return crossing_jam_time
    if lane_type == "walking_area":
        return min(jam_time, crossing_jam_time)
    return jam_time


def is_jammed(stood_s: float, speed_mps: float, lane_type: LaneType | None, jam_time: float,
              crossing_jam_time: float) -> bool:
    """Whether SUMO has jammed a pedestrian that has stood still for `stood_s` [s] since it
    last walked freely, on a lane of this type (`jam_time_s`), and walks at `speed_mps` now.

    One walking freely now (`FREE_WALK_MPS` or faster) is not taken as jammed: SUMO has just
    freed it, or its way is clear of everything SUMO lets it see; a jammed one squeezing
    into what it overlaps moves at a quarter of its speed.
    """
    limit = jam_time_s(lane_type, jam_time, crossing_jam_time)
    return (math.isfinite(limit) and stood_s > limit + TIME_TOL_S
            and speed_mps < FREE_WALK_MPS)
