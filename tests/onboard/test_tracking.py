"""The tracking law of eq. 10-11 (read as a curvature command) and the controller."""

import math

import pytest

from cosim.onboard.guidance import Target
from cosim.onboard.localisation import PoseEstimate
from cosim.onboard.tracking import tracking_law

K_XY, K_PSI, WHEELBASE = 1.6, 0.2, 1.65


def target_on_circle(radius: float, arc: float) -> Target:
    """Target `arc` metres along a circle of `radius` turning left from the origin, heading +x."""
    a = arc / radius
    return Target(0.0, radius * math.sin(a), radius * (1 - math.cos(a)), a, 4.0, arc, 0.0,
                  False)


@pytest.mark.parametrize("radius", [6.0, 10.0, 20.0, 50.0])
@pytest.mark.parametrize("lookahead", [1.5, 2.2, 3.0])
def test_on_a_circle_the_law_commands_the_circle(radius: float, lookahead: float) -> None:
    pose = PoseEstimate(0.0, 0.0, 0.0, 0.0)
    law = tracking_law(pose, target_on_circle(radius, lookahead), K_XY, K_PSI, WHEELBASE,
                       math.radians(35))
    curvature = math.tan(law.steering_rad) / WHEELBASE
    # exact for k_xy / 2 + k_psi = 1 up to the small-angle terms of (lookahead / radius)^2
    assert curvature == pytest.approx(1 / radius, rel=0.02 + 0.2 * (lookahead / radius) ** 2)


def test_on_a_straight_line_offsets_steer_back() -> None:
    target = Target(0.0, 3.0, 0.0, 0.0, 4.0, 3.0, 0.0, False)
    left_of_path = tracking_law(PoseEstimate(0.0, 0.0, 0.5, 0.0), target, K_XY, K_PSI,
                                WHEELBASE, 0.6)
    right_of_path = tracking_law(PoseEstimate(0.0, 0.0, -0.5, 0.0), target, K_XY, K_PSI,
                                 WHEELBASE, 0.6)
    on_path = tracking_law(PoseEstimate(0.0, 0.0, 0.0, 0.0), target, K_XY, K_PSI, WHEELBASE,
                           0.6)
    assert left_of_path.steering_rad < 0.0 < right_of_path.steering_rad
    assert left_of_path.steering_rad == pytest.approx(-right_of_path.steering_rad)
    assert on_path.steering_rad == 0.0
    assert on_path.speed_mps == 4.0


def test_speed_command_is_vmax_cos_epsi_and_steering_is_clamped() -> None:
    target = Target(0.0, 3.0, 0.0, 0.0, 4.0, 3.0, 0.0, False)
    law = tracking_law(PoseEstimate(0.0, 0.0, 0.0, math.radians(60)), target, K_XY, K_PSI,
                       WHEELBASE, math.radians(35))
    assert law.speed_mps == pytest.approx(4.0 * math.cos(math.radians(60)))
    assert law.steering_rad == pytest.approx(-math.radians(35))


def test_far_off_the_path_the_speed_is_bounded_by_the_curvature_commanded() -> None:
    target = Target(0.0, 3.0, 0.0, 0.0, 4.0, 3.0, 0.0, False)
    law = tracking_law(PoseEstimate(0.0, 0.0, 1.5, 0.0), target, K_XY, K_PSI, WHEELBASE,
                       math.radians(35), lateral_accel_max_mps2=1.0)
    # D = hypot(3, 1.5) = 3.354; kappa_c = 1.6 * -1.5 / 3 / 3.354 = -0.2385 1/m
    assert law.speed_mps == pytest.approx(math.sqrt(1.0 / 0.23851), rel=1e-3)
