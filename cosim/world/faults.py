"""The scenario's faults applied to the world: what each cybercar's sensors suffer, and which
reflectors stand in the world.

Each fault kind says what it does (`cosim.faults`); here every fault of the scenario acts in
its order, whatever its kind. The onboard software is never told: it has to find out from
its measurements.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from cosim.faults import NO_FAULTS, FaultSpec, LayoutPoles, SensorFaults
from cosim.messages import PathMessage
from cosim.world.sensors import sensor_rng
from cosim.world.sensors.ladar import TruePoles

__all__ = ["NO_FAULTS", "SensorFaults", "poles_in_the_world", "sensor_faults"]


def sensor_faults(faults: Sequence[FaultSpec], cybercar_id: str, seed: int = 0
                  ) -> SensorFaults:
    """The sensor faults of one cybercar (those that concern it: naming it, or naming
    none), and the reflective jackets its scanner sees (drawn from `seed`)."""
    out = SensorFaults(jacket_seed=seed)
    for fault in faults:
        if fault.concerns(cybercar_id):
            out = fault.on_sensors(out)
    return out


def poles_in_the_world(poles: TruePoles, faults: Sequence[FaultSpec], seed: int,
                       paths: tuple[PathMessage, ...] = ()) -> TruePoles:
    """The reflectors that stand in the world once the map faults are applied: the poles
    (some missing, some moved) and the reflectors the faults add beside the `paths`.

    Which, and where, is drawn from the scenario seed: the same seed, the same faulty world.
    """
    rng = sensor_rng(seed, "world", "poles")
    layout = LayoutPoles(poles.x_m.copy(), poles.y_m.copy(), poles.radius_m.copy(),
                         np.ones(len(poles.x_m), dtype=bool))
    for fault in faults:
        fault.on_layout(layout, rng)
    keep = layout.standing
    parts = [(layout.x_m[keep], layout.y_m[keep], layout.radius_m[keep]),
             *(fault.reflectors(paths, rng) for fault in faults)]
    x, y, r = (np.concatenate([part[i] for part in parts]) for i in range(3))
    return TruePoles(x, y, r)
