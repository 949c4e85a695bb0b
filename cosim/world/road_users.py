"""The road users around a cybercar at one instant (truth): what SUMO reports through the
bridge, what the sensors and contact checks see, what the recorder keeps.

A plain struct of arrays, with no SUMO in it, so that the modules that only read road users
(sensors, contacts, scripted actors, replay, test tracks) run without libsumo.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cosim.geometry import FloatArray


@dataclass(frozen=True, slots=True, eq=False, kw_only=True)
class RoadUsers:
    """Road users near a cybercar at one instant, as footprints in the net frame.

    Vehicles are oriented rectangles; persons are circles. All arrays have one entry per
    road user of that kind.
    """

    vehicle_ids: tuple[str, ...]
    vehicle_x_m: FloatArray
    """Footprint centre, east [m]."""
    vehicle_y_m: FloatArray
    vehicle_heading_rad: FloatArray
    vehicle_length_m: FloatArray
    vehicle_width_m: FloatArray
    vehicle_speed_mps: FloatArray
    vehicle_class: tuple[str, ...]
    person_ids: tuple[str, ...]
    person_x_m: FloatArray
    person_y_m: FloatArray
    person_heading_rad: FloatArray
    person_radius_m: FloatArray
    person_speed_mps: FloatArray

    @classmethod
    def empty(cls) -> RoadUsers:
        """No road user at all."""
        none = np.zeros(0)
        return cls(vehicle_ids=(), vehicle_x_m=none, vehicle_y_m=none,
                   vehicle_heading_rad=none, vehicle_length_m=none, vehicle_width_m=none,
                   vehicle_speed_mps=none, vehicle_class=(), person_ids=(), person_x_m=none,
                   person_y_m=none, person_heading_rad=none, person_radius_m=none,
                   person_speed_mps=none)
