"""True footprint contacts between a cybercar and the road users around it.

SUMO's own collision check does not see our vehicles' real footprints, so contacts are
computed here, geometrically, from the true pose of the cybercar and SUMO's state of the
others, with the footprint geometry the safety metrics use after the run
(`cosim.footprints`): the cybercar and vehicles are oriented rectangles, persons are
circles, and touching counts (a gap of at most `cosim.footprints.TOUCH_M`). A contact is
reported once, when it begins.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from cosim import footprints
from cosim.geometry import FloatArray, rectangle_nearest_points
from cosim.world.physics import VehicleParams, VehicleState
from cosim.world.road_users import RoadUsers


@dataclass(frozen=True, slots=True)
class Contact:
    """A footprint overlap that has just begun."""

    other_id: str
    kind: str
    """``pedestrian`` or the SUMO vehicle class of the other vehicle."""
    cybercar_speed_mps: float
    other_speed_mps: float
    cybercar_closing_mps: float
    """The cybercar's own speed towards the other at the contact [m/s]: its velocity
    along the normal from its footprint to the other's centre (0 for a pedestrian walking
    into its side, its full speed for one it drives into)."""


def closing_speeds(state: VehicleState, params: VehicleParams, corners: FloatArray,
                   x_m: FloatArray, y_m: FloatArray) -> FloatArray:
    """The cybercar's speed towards each of the points (x, y) [m/s], along the normal from
    its footprint; from the footprint's centre for a point inside it."""
    nx, ny = rectangle_nearest_points(corners, x_m, y_m)
    c = params.rear_axle_to_centre_m
    cos, sin = np.cos(state.heading_rad), np.sin(state.heading_rad)
    inside = np.hypot(x_m - nx, y_m - ny) < 1e-6
    nx = np.where(inside, state.x_m + c * cos, nx)
    ny = np.where(inside, state.y_m + c * sin, ny)
    dx, dy = x_m - nx, y_m - ny
    norm = np.maximum(np.hypot(dx, dy), 1e-9)
    return np.asarray(state.speed_mps * (cos * dx + sin * dy) / norm, dtype=np.float64)


@dataclass
class ContactMonitor:
    """Remembers which road users touch a cybercar, to report each contact once."""

    touching: set[str] = field(default_factory=set)
    total: int = 0

    def update(self, state: VehicleState, params: VehicleParams, users: RoadUsers
               ) -> list[Contact]:
        """Contacts that begin now.

        Only the road users whose bounding circle meets the cybercar's are tested exactly:
        in a crowd, most of them are metres away.
        """
        outline = params.outline
        c = outline.centre_offset_m
        cx = state.x_m + c * math.cos(state.heading_rad)
        cy = state.y_m + c * math.sin(state.heading_rad)
        reach = 0.5 * math.hypot(outline.length_m, outline.width_m)
        others = users.footprints()
        near = np.flatnonzero(np.hypot(others.x - cx, others.y - cy)
                              <= reach + others.reach() + footprints.TOUCH_M)
        if len(near) == 0:
            self.touching = set()
            return []
        gaps = footprints.rectangle_gaps(cx, cy, state.heading_rad, outline.length_m,
                                         outline.width_m, others, near)
        hit = near[gaps <= footprints.TOUCH_M]
        if len(hit) == 0:
            self.touching = set()
            return []
        corners = outline.corners(state.x_m, state.y_m, state.heading_rad)
        closing = closing_speeds(state, params, corners, others.x[hit], others.y[hit])
        ids, kinds = users.ids, users.kinds
        now = {ids[i]: Contact(ids[i], kinds[i], state.speed_mps, float(others.speed[i]),
                               float(toward))
               for i, toward in zip(hit, closing, strict=True)}
        new = [c for oid, c in now.items() if oid not in self.touching]
        self.touching = set(now)
        self.total += len(new)
        return new
