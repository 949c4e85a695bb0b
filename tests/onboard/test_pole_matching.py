"""Pole matching: the right pole is chosen; wrong, ambiguous and duplicate claims rejected."""

import math

import pytest

from cosim.onboard.localisation import chi2_gate
from cosim.onboard.perception import PoleDetection
from cosim.onboard.pole_matching import (
    SensorGeometry,
    Verdict,
    match_poles,
    measured_in_vehicle_frame,
)
from cosim.onboard.pose_filter import FilterModel, PoseFilter
from poles_gis.database import PoleDatabase

SENSOR = SensorGeometry(mount_x_m=2.0, mount_y_m=0.0, range_std_m=0.02,
                        bearing_std_rad=math.radians(0.05), max_range_m=20.0)
MODEL = FilterModel(1.65, 1e-3, 0.01, 0.001, 0.005, 1e-3, 0.02, 1e-4, 0.005, 2.5, 60.0, 0.4)
GATE = chi2_gate(0.99, 2)


def pose_filter(x: float, y: float, heading: float, std: float) -> PoseFilter:
    f = PoseFilter(MODEL, 1 / 30)
    f.start(0.0, x, y, heading, std, math.radians(0.2))
    return f


def seen(pole_xy: tuple[float, float], pose: tuple[float, float, float]) -> PoleDetection:
    """The exact detection of a pole from a true pose (scanner 2 m ahead of M)."""
    x, y, h = pose
    ox, oy = x + 2.0 * math.cos(h), y + 2.0 * math.sin(h)
    dx, dy = pole_xy[0] - ox, pole_xy[1] - oy
    return PoleDetection(math.hypot(dx, dy), math.atan2(dy, dx) - h, 2)


def test_chi2_gates() -> None:
    assert chi2_gate(0.99, 2) == pytest.approx(9.2103, abs=1e-4)
    assert chi2_gate(0.95, 2) == pytest.approx(5.9915, abs=1e-4)
    assert chi2_gate(0.99, 1) == pytest.approx(6.6349, abs=1e-4)


def test_measurement_in_the_vehicle_frame_and_its_covariance() -> None:
    z, R = measured_in_vehicle_frame(PoleDetection(10.0, math.pi / 2, 4), SENSOR)
    assert z == pytest.approx([2.0, 10.0])
    # along the beam (vehicle y): range noise / sqrt(beams); across it: 10 m x bearing noise
    assert R[1, 1] == pytest.approx(0.02**2 / 4)
    assert R[0, 0] == pytest.approx((10.0 * math.radians(0.05)) ** 2)


def test_the_right_pole_is_chosen_among_neighbours() -> None:
    db = PoleDatabase(["A", "B", "C", "D"], [(10.0, 3.0), (10.0, -3.0), (35.0, 3.0),
                                             (60.0, 3.0)])
    truth = (0.0, 0.0, 0.0)
    f = pose_filter(0.05, -0.04, 0.002, 0.1)
    matches = match_poles([seen((10.0, 3.0), truth), seen((10.0, -3.0), truth)], f, db,
                          SENSOR, GATE)
    assert [(m.verdict, db.ids[m.pole]) for m in matches] == [(Verdict.MATCHED, "A"),
                                                              (Verdict.MATCHED, "B")]
    assert all(m.mahalanobis2 < GATE for m in matches)


def test_a_reflector_where_no_pole_stands_is_rejected() -> None:
    db = PoleDatabase(["A"], [(10.0, 3.0)])
    f = pose_filter(0.0, 0.0, 0.0, 0.05)
    # a shop sign 1.5 m from the only pole: not that pole, at this certainty
    (m,) = match_poles([seen((11.5, 3.0), (0.0, 0.0, 0.0))], f, db, SENSOR, GATE)
    assert m.verdict is Verdict.OUTSIDE_GATE
    assert db.ids[m.pole] == "A"
    assert m.mahalanobis2 > GATE


def test_an_ambiguous_detection_is_rejected() -> None:
    # two poles 0.4 m apart and a belief uncertain by 0.5 m: either could be the one seen
    db = PoleDatabase(["A", "B"], [(10.0, 3.0), (10.4, 3.0)])
    f = pose_filter(0.2, 0.0, 0.0, 0.5)
    (m,) = match_poles([seen((10.0, 3.0), (0.0, 0.0, 0.0))], f, db, SENSOR, GATE)
    assert m.verdict is Verdict.AMBIGUOUS
    # the same detection with a confident belief is no longer ambiguous
    f = pose_filter(0.0, 0.0, 0.0, 0.02)
    (m,) = match_poles([seen((10.0, 3.0), (0.0, 0.0, 0.0))], f, db, SENSOR, GATE)
    assert (m.verdict, db.ids[m.pole]) == (Verdict.MATCHED, "A")


def test_two_detections_cannot_claim_one_pole() -> None:
    db = PoleDatabase(["A"], [(10.0, 3.0)])
    f = pose_filter(0.0, 0.0, 0.0, 0.3)
    truth = (0.0, 0.0, 0.0)
    near, off = seen((10.0, 3.0), truth), seen((10.0, 3.3), truth)
    verdicts = [m.verdict for m in match_poles([off, near], f, db, SENSOR, GATE)]
    assert verdicts == [Verdict.DUPLICATE, Verdict.MATCHED]


def test_nothing_to_match_far_from_any_pole() -> None:
    db = PoleDatabase(["A"], [(500.0, 3.0)])
    f = pose_filter(0.0, 0.0, 0.0, 0.1)
    (m,) = match_poles([seen((10.0, 3.0), (0.0, 0.0, 0.0))], f, db, SENSOR, GATE)
    assert m.verdict is Verdict.NO_CANDIDATE
    assert m.pole is None
    assert match_poles([], f, db, SENSOR, GATE) == []


def test_candidates_are_searched_around_the_scanner_not_the_rear_axle() -> None:
    db = PoleDatabase(["A"], [(21.9, 0.5)])  # 19.9 m from the scanner, 21.9 m from M
    f = pose_filter(0.0, 0.0, 0.0, 0.05)
    (m,) = match_poles([seen((21.9, 0.5), (0.0, 0.0, 0.0))], f, db, SENSOR, GATE)
    assert m.verdict is Verdict.MATCHED
