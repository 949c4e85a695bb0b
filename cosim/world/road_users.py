"""The road users around a cybercar at one instant (truth): what SUMO reports through the
bridge, what the sensors and contact checks see, what the recorder keeps.

A plain struct of arrays, with no SUMO in it, so that the modules that only read road users
(sensors, contacts, scripted actors, replay, test tracks) run without libsumo. Its
footprints, in the form the geometry of `cosim.footprints` works on, are `footprints()`:
that conversion (a person is a circle of its radius, of kind ``pedestrian``) is made here
only, for the contacts and for the records alike.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cosim.footprints import PEDESTRIAN, Footprints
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
    _footprints: Footprints | None = field(default=None, init=False, repr=False)
    """`footprints()`, made once: the contacts, the pedestrians' reaction and the records
    all read it in the step."""

    @classmethod
    def empty(cls) -> RoadUsers:
        """No road user at all."""
        none = np.zeros(0)
        return cls(vehicle_ids=(), vehicle_x_m=none, vehicle_y_m=none,
                   vehicle_heading_rad=none, vehicle_length_m=none, vehicle_width_m=none,
                   vehicle_speed_mps=none, vehicle_class=(), person_ids=(), person_x_m=none,
                   person_y_m=none, person_heading_rad=none, person_radius_m=none,
                   person_speed_mps=none)

    @property
    def ids(self) -> tuple[str, ...]:
        """Every road user's id, vehicles first, in the order of `footprints`."""
        return self.vehicle_ids + self.person_ids

    @property
    def kinds(self) -> tuple[str, ...]:
        """Every road user's kind (its SUMO vehicle class, or `PEDESTRIAN`), in the order
        of `footprints`."""
        return self.vehicle_class + (PEDESTRIAN,) * len(self.person_ids)

    def footprints(self) -> Footprints:
        """Every road user's footprint, vehicles first: rectangles, then the persons'
        circles (of diameter twice their radius). Made once: treat it as read-only."""
        if self._footprints is not None:
            return self._footprints
        diameter = 2.0 * self.person_radius_m
        made = Footprints(
            _joined(self.vehicle_x_m, self.person_x_m),
            _joined(self.vehicle_y_m, self.person_y_m),
            _joined(self.vehicle_heading_rad, self.person_heading_rad),
            _joined(self.vehicle_speed_mps, self.person_speed_mps),
            _joined(self.vehicle_length_m, diameter), _joined(self.vehicle_width_m, diameter),
            np.concatenate([np.zeros(len(self.vehicle_ids), dtype=bool),
                            np.ones(len(self.person_ids), dtype=bool)]))
        object.__setattr__(self, "_footprints", made)
        return made


def _joined(vehicles: FloatArray, persons: FloatArray) -> FloatArray:
    return np.concatenate([vehicles, persons]).astype(np.float64, copy=False)
