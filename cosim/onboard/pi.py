"""Discrete PI controller of eq. 12 (Ollivier & Parent 2002), with anti-windup.

    u_k = K_P e_k + K_I sum_{i<=k} e_i dt

The sum is scaled by the period so that the gains keep their meaning at any rate. The
integral stops growing while the output is saturated in the direction of the error
(conditional integration), which keeps the loop from winding up against actuator limits.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class PI:
    """A PI controller.

    Attributes:
        kp: proportional gain [output unit / error unit].
        ki: integral gain [output unit / (error unit s)].
        low: lowest output.
        high: highest output.
        integral: the running integral of the error [error unit s].
    """

    kp: float
    ki: float
    low: float
    high: float
    integral: float = 0.0

    def update(self, error: float, dt_s: float) -> float:
        """Output for the error at this sample."""
        candidate = self.integral + error * dt_s
        raw = self.kp * error + self.ki * candidate
        if self.low <= raw <= self.high or (raw > self.high) == (error < 0.0):
            self.integral = candidate
        out = self.kp * error + self.ki * self.integral
        return max(self.low, min(self.high, out))

    def reset(self) -> None:
        """Forget the integral."""
        self.integral = 0.0
