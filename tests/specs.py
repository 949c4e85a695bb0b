"""Runtime parameters for tests, built the way a run builds them: from scenario specs, whose
defaults are the only ones (`cosim.scenario`), through `cosim.compile`.

Each helper takes fields of one scenario section, in the scenario's units (`*_deg` in
degrees); every other field keeps the schema's default.
"""

from typing import Any

from cosim.compile import gps_params, gyro_params, ladar_params, proximity_params, vehicle_params
from cosim.scenario import CybercarSpec, VehicleSpec
from cosim.world.physics import VehicleParams
from cosim.world.sensors.gps import GpsParams
from cosim.world.sensors.gyro import GyroParams
from cosim.world.sensors.ladar import LadarParams
from cosim.world.sensors.proximity import ProximityParams


def cybercar(**sections: Any) -> CybercarSpec:
    """A cybercar `cc` on the one-edge route `road`, with these sections (raw scenario data,
    e.g. ``sensors={"gps": {"latency_s": 0.5}}``)."""
    return CybercarSpec.model_validate({"id": "cc", "route": {"edges": ["road"]}, **sections})


def vehicle(**fields: Any) -> VehicleParams:
    """The true vehicle of a `vehicle:` section with these fields."""
    return vehicle_params(VehicleSpec.model_validate(fields))


def gps(**fields: Any) -> GpsParams:
    """The receiver of a `sensors.gps:` section with these fields (no faults)."""
    return gps_params(cybercar(sensors={"gps": fields}))


def gyro(**fields: Any) -> GyroParams:
    """The gyro of a `sensors.gyro:` section with these fields (no faults)."""
    return gyro_params(cybercar(sensors={"gyro": fields}))


def ladar(**fields: Any) -> LadarParams:
    """The scanner of a `sensors.ladar:` section with these fields."""
    return ladar_params(cybercar(sensors={"ladar": fields}))


def proximity(**fields: Any) -> ProximityParams:
    """The proximity ring of a `sensors.proximity:` section with these fields."""
    return proximity_params(cybercar(sensors={"proximity": fields}))
