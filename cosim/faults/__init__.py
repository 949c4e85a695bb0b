"""Faults injected in the world, one module per kind (`cosim/faults/<kind>.py`), each its
scenario spec and what it does, registered by name (`register_fault`, `FAULTS`).

A scenario's `faults:` list validates as the union of the registered kinds (`Fault`). Sensor
faults change what a cybercar's sensors report; map faults change which poles stand in the
world, while the cybercars' GIS database keeps the layout as it was planned. The world
applies them (`cosim.world.faults`); the onboard software is never told.

The package needs neither the world nor the scenario, so that the schema can list the kinds
without loading the simulator.
"""

from typing import Annotated

# isort: off
from cosim.faults import (  # noqa: F401 -- each registers its kind, in the schema's order
    gps_outage,
    gps_multipath,
    ladar_dropout,
    gyro_stuck,
    encoder_slip,
    poles_missing,
    poles_moved,
    spurious_reflectors,
    reflective_jackets,
)
# isort: on
from cosim.faults.base import (
    FAULTS,
    NO_FAULTS,
    CybercarFault,
    FaultSpec,
    LayoutPoles,
    OutageZone,
    Reflectors,
    SensorFaults,
    register_fault,
)

Fault = Annotated[FaultSpec, FAULTS]
"""One item of a scenario's `faults:`: any registered kind, told apart by its `type`."""

__all__ = ["FAULTS", "NO_FAULTS", "CybercarFault", "Fault", "FaultSpec", "LayoutPoles",
           "OutageZone", "Reflectors", "SensorFaults", "register_fault"]
