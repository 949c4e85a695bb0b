"""True footprint contacts between a cybercar and the road users around it.

SUMO's own collision check does not see our vehicles' real footprints, so contacts are
computed here, geometrically, from the true pose of the cybercar and SUMO's state of the
others: the cybercar and vehicles are oriented rectangles, persons are circles. A contact
is reported once, when it begins. Touching counts, so degenerate shapes are not missed: a
vehicle of no length or width is a segment or a point, a person of no radius a point, and
each is a contact when it lies on or inside the cybercar's footprint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from cosim.geometry import (
    FloatArray,
    rectangle_circle_distance,
    rectangle_corners,
    rectangle_nearest_points,
    rectangles_overlap,
)
from cosim.world.physics import VehicleParams, VehicleState
from cosim.world.road_users import RoadUsers

_TOUCH_M = 1e-9
"""Rounding allowance of the person-footprint distance [m]: touching counts."""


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


def footprint(state: VehicleState, params: VehicleParams) -> FloatArray:
    """Corners of a cybercar's true footprint, shape (4, 2)."""
    c = params.rear_axle_to_centre_m
    cx = state.x_m + c * np.cos(state.heading_rad)
    cy = state.y_m + c * np.sin(state.heading_rad)
    corners = rectangle_corners(np.array([cx]), np.array([cy]), np.array([state.heading_rad]),
                                np.array([params.length_m]), np.array([params.width_m]))
    return np.asarray(corners[0], dtype=np.float64)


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
        c = params.rear_axle_to_centre_m
        cx = state.x_m + c * math.cos(state.heading_rad)
        cy = state.y_m + c * math.sin(state.heading_rad)
        reach = 0.5 * math.hypot(params.length_m, params.width_m)
        near_v = np.flatnonzero(
            np.hypot(users.vehicle_x_m - cx, users.vehicle_y_m - cy)
            <= reach + 0.5 * np.hypot(users.vehicle_length_m, users.vehicle_width_m))
        near_p = np.flatnonzero(np.hypot(users.person_x_m - cx, users.person_y_m - cy)
                                <= reach + users.person_radius_m)
        now: dict[str, Contact] = {}
        if len(near_v) == 0 and len(near_p) == 0:
            self.touching = set()
            return []
        corners = footprint(state, params)
        if len(near_v):
            others = rectangle_corners(users.vehicle_x_m[near_v], users.vehicle_y_m[near_v],
                                       users.vehicle_heading_rad[near_v],
                                       users.vehicle_length_m[near_v],
                                       users.vehicle_width_m[near_v])
            hit = near_v[rectangles_overlap(corners, others)]
            closing = closing_speeds(state, params, corners, users.vehicle_x_m[hit],
                                     users.vehicle_y_m[hit])
            for i, toward in zip(hit, closing, strict=True):
                vid = users.vehicle_ids[i]
                now[vid] = Contact(vid, users.vehicle_class[i], state.speed_mps,
                                   float(users.vehicle_speed_mps[i]), float(toward))
        if len(near_p):
            gap = rectangle_circle_distance(corners, users.person_x_m[near_p],
                                            users.person_y_m[near_p])
            hit = near_p[gap <= users.person_radius_m[near_p] + _TOUCH_M]
            closing = closing_speeds(state, params, corners, users.person_x_m[hit],
                                     users.person_y_m[hit])
            for i, toward in zip(hit, closing, strict=True):
                pid = users.person_ids[i]
                now[pid] = Contact(pid, "pedestrian", state.speed_mps,
                                   float(users.person_speed_mps[i]), float(toward))
        new = [c for oid, c in now.items() if oid not in self.touching]
        self.touching = set(now)
        self.total += len(new)
        return new
