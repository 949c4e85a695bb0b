"""SUMO's frames and cosim's, and the conversions between them (here and nowhere else).

cosim works at the middle of the rear axle M, heading psi in radians counter-clockwise from
east (x east, y north, metres: SUMO's Cartesian net frame). SUMO places a vehicle by the
centre of its *front bumper* and gives its angle in degrees clockwise from north. The road
users around a cybercar are footprints, placed by their centre. Pure functions of numbers:
no SUMO in here.
"""

from __future__ import annotations

import math

from cosim.world.physics import VehicleParams


def compass_deg(heading_rad: float) -> float:
    """SUMO angle [deg, clockwise from north] of a heading [rad, counter-clockwise from east]."""
    return (90.0 - math.degrees(heading_rad)) % 360.0


def heading_rad(compass_angle_deg: float) -> float:
    """Heading [rad, counter-clockwise from east, in [-pi, pi)] of a SUMO angle [deg]."""
    return math.remainder(math.radians(90.0 - compass_angle_deg), 2.0 * math.pi)


def front_bumper(x_m: float, y_m: float, heading: float, params: VehicleParams
                 ) -> tuple[float, float]:
    """SUMO's reference point (front bumper centre) of a vehicle whose M is at (x, y)."""
    a = params.rear_axle_to_front_m
    return x_m + a * math.cos(heading), y_m + a * math.sin(heading)


def rear_axle(x_front_m: float, y_front_m: float, heading: float, params: VehicleParams
              ) -> tuple[float, float]:
    """M of a vehicle whose front bumper centre is at (x, y): the inverse of `front_bumper`."""
    a = params.rear_axle_to_front_m
    return x_front_m - a * math.cos(heading), y_front_m - a * math.sin(heading)


def front_of_footprint(cx_m: float, cy_m: float, heading: float, length_m: float
                       ) -> tuple[float, float]:
    """SUMO's reference point (front bumper centre) of a footprint centred on (cx, cy)."""
    return cx_m + 0.5 * length_m * math.cos(heading), cy_m + 0.5 * length_m * math.sin(heading)


def footprint_centre(x_front_m: float, y_front_m: float, heading: float, length_m: float
                     ) -> tuple[float, float]:
    """Centre of the footprint of a vehicle whose front bumper centre is at (x, y): the
    inverse of `front_of_footprint`."""
    return (x_front_m - 0.5 * length_m * math.cos(heading),
            y_front_m - 0.5 * length_m * math.sin(heading))
