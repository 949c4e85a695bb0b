"""The perfect pose sensor of the `ground_truth` localisation mode (for ablation studies).

Even the truth reaches the onboard software as a message, so the wall between the world and
the vehicle's software holds in every mode.
"""

from __future__ import annotations

from cosim.messages import PoseFix
from cosim.world.physics import VehicleState


class PerfectPoseSensor:
    """Reports the true pose of M."""

    def read(self, t_s: float, state: VehicleState) -> PoseFix:
        """The true pose now."""
        return PoseFix(t_s, state.x_m, state.y_m, state.heading_rad)
