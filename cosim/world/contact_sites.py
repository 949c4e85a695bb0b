"""Where a contact happened, as SUMO has it: the lane of the road user that touched a
cybercar, its type, and whether SUMO had that pedestrian jammed (`cosim.world.jams`).

Read only for the road users in a contact that has just begun (a few calls each; contacts
are rare), through the bridge; a run without SUMO (a test track) has no sites.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

from cosim.world.jams import is_jammed
from cosim.world.network import LaneType, RoadNetwork

if TYPE_CHECKING:  # the run hands the bridge in; this module runs without SUMO
    from cosim.world.sumo_bridge import SumoBridge


@dataclass(frozen=True, slots=True)
class Site:
    """Where a road user touching a cybercar was, and whether SUMO had it jammed."""

    lane: str | None
    """Its SUMO lane (None: on none, or no SUMO)."""
    lane_type: LaneType | None
    jammed: bool | None
    """SUMO had the pedestrian jammed (None: a vehicle, or no SUMO)."""
    stood_s: float | None
    """The longest the pedestrian had stood still since it last walked freely [s] (None: a
    vehicle, a person SUMO does not walk, or no SUMO)."""


UNKNOWN_SITE = Site(None, None, None, None)
"""A contact with no SUMO to ask."""


class SiteLookup(Protocol):
    """Tells where a road user touching a cybercar is."""

    def site(self, other_id: str, *, pedestrian: bool, stood_s: float, speed_mps: float
             ) -> Site:
        """The site of road user `other_id`, which this cybercar has seen standing still
        for `stood_s` [s] at most since it last walked freely (`cosim.world.jams`), and which
        moves at `speed_mps` [m/s] now."""
        ...


@dataclass
class SumoSites:
    """Sites read from SUMO (through the bridge) and typed by the network."""

    bridge: SumoBridge
    network: RoadNetwork
    _jam_times_s: tuple[float, float] | None = field(default=None, init=False)

    def site(self, other_id: str, *, pedestrian: bool, stood_s: float, speed_mps: float
             ) -> Site:
        """See `SiteLookup.site`: SUMO's waiting time at the contact counts as a stand
        too (it covers a pedestrian that was standing before it came into sight)."""
        lane, waiting_s = self.bridge.lane_of(other_id, person=pedestrian)
        lane_type = self.network.lane_type(lane)
        if not pedestrian:
            return Site(lane or None, lane_type, None, None)
        if waiting_s is None:  # a scripted person, or one SUMO does not walk now
            return Site(lane or None, lane_type, False, None)
        if self._jam_times_s is None:
            self._jam_times_s = self.bridge.jam_times_s()
        stood = max(stood_s, waiting_s)
        jammed = is_jammed(stood, speed_mps, lane_type, *self._jam_times_s)
        return Site(lane or None, lane_type, jammed, stood)
