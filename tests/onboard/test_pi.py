"""The PI loops of eq. 12, with anti-windup."""

import pytest

from cosim.onboard.pi import PI


def test_proportional_and_integral_terms() -> None:
    pi = PI(kp=2.0, ki=0.5, low=-10.0, high=10.0)
    assert pi.update(1.0, 0.1) == pytest.approx(2.0 + 0.5 * 0.1)
    assert pi.update(1.0, 0.1) == pytest.approx(2.0 + 0.5 * 0.2)


def test_output_is_clamped_and_the_integral_does_not_wind_up() -> None:
    pi = PI(kp=1.0, ki=1.0, low=-1.0, high=1.0)
    for _ in range(100):
        assert pi.update(5.0, 0.1) == 1.0
    assert pi.integral < 1.0  # frozen while saturated
    # once the error reverses, the output leaves saturation at once
    assert pi.update(-0.5, 0.1) < 0.0


def test_integral_removes_steady_error_of_a_biased_integrator() -> None:
    """A PI drives the integrator plant x' = u - 0.3 to its set point."""
    pi = PI(kp=2.0, ki=1.0, low=-5.0, high=5.0)
    x, dt = 0.0, 0.01
    for _ in range(3000):
        x += (pi.update(1.0 - x, dt) - 0.3) * dt
    assert x == pytest.approx(1.0, abs=1e-3)
