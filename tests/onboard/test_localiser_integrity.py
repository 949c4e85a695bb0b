"""Integrity monitoring of the pose filter, through the filter: what counts as evidence that
the pose is wrong, when the filter admits it is lost, and how it earns trust back (no SUMO,
no vehicle). The monitor alone, on made-up verdicts, is in test_integrity.py."""

import math

import numpy as np

from cosim.clock import Clock
from cosim.compile import onboard_config
from cosim.onboard.integrity import REACQUIRE_JUMP_M, REACQUIRE_POLES, Trust
from cosim.onboard.localisation import FilterLocaliser, make_localiser
from cosim.onboard.odometry import OdometryIncrement
from cosim.onboard.perception import PoleDetection
from cosim.scenario import CybercarSpec
from poles_gis.database import PoleDatabase
from poles_gis.pole import Pole

POLES = {"A": (12.0, 3.0), "B": (14.0, -3.0), "C": (40.0, 3.0), "D": (420.0, 3.0)}
"""Database poles around a vehicle standing at the origin, facing east (and one far
east)."""
MOUNT_X = 1.95


def localiser(**integrity: object) -> FilterLocaliser:
    spec = CybercarSpec.model_validate({
        "id": "cc", "route": {"edges": ["road"]},
        "localisation": {"mode": "ekf", "initial_position_std_m": 0.02,
                         "initial_heading_std_deg": 0.1, "integrity": integrity}})
    config = onboard_config(spec, Clock.for_step(0.1)).localisation
    database = PoleDatabase.from_poles([Pole(k, x, y) for k, (x, y) in POLES.items()])
    loc = make_localiser(config, database, 1.0 / 30.0)
    assert isinstance(loc, FilterLocaliser)
    loc.start(0.0, 0.0, 0.0, 0.0)
    return loc


def seen_at(x: float, y: float) -> PoleDetection:
    """A detection of a reflector at (x, y) in the frame of the vehicle at the origin."""
    return PoleDetection(math.hypot(x - MOUNT_X, y), math.atan2(y, x - MOUNT_X), 3)


def scan(loc: FilterLocaliser, t: float, *where: tuple[float, float]) -> None:
    loc.on_poles(t, [seen_at(x, y) for x, y in where])


def test_reflectors_far_from_every_pole_say_nothing_about_the_pose() -> None:
    loc = localiser()
    for k in range(60):  # 6 s of a sign 4 m from pole A, and nothing else
        scan(loc, 0.1 * k, (12.0, 7.0))
    assert loc.monitor.relocalisations == 0
    assert loc.integrity.trust is Trust.FULL
    assert loc.position_std_m() < 0.03


def test_one_pole_missed_again_and_again_is_the_map_not_the_pose() -> None:
    loc = localiser()
    for k in range(60):  # pole A stands 1 m from where the database puts it
        scan(loc, 0.1 * k, (12.0, 4.0))
    assert loc.monitor.relocalisations == 0
    assert loc.integrity.trust is Trust.FULL


def test_two_poles_missed_for_ten_scans_make_the_filter_admit_it_is_lost() -> None:
    loc = localiser(enabled=False)  # the relocalisation of every filter mode
    for k in range(9):  # the vehicle is really 1 m further south than it believes
        scan(loc, 0.1 * k, (12.0, 4.0), (14.0, -2.0))
    assert loc.monitor.relocalisations == 0
    scan(loc, 0.9, (12.0, 4.0), (14.0, -2.0))
    assert loc.monitor.relocalisations == 1
    assert loc.position_std_m() > 0.9  # widened by 1 m: the gates are open again
    assert loc.integrity.trust is Trust.FULL  # unmonitored


def test_after_a_loss_one_agreeing_pole_lets_it_creep_and_two_restore_trust() -> None:
    # standing, one pole leaves 0.33 m of uncertainty (heading and position trade off): a
    # stop threshold above it, so that only re-acquisition decides
    loc = localiser(stop_position_std_m=0.5)
    for k in range(3):  # 0.3 m off: 6 near detections outside the gate, over 2 poles
        scan(loc, 0.1 * k, (12.0, 3.3), (14.0, -2.7))
    assert loc.monitor.relocalisations == 1
    assert loc.integrity.trust is Trust.NONE
    assert "6 of the last 6 pole detections disagreed" in (loc.integrity.reason or "")
    for k in range(10):  # pole A alone, matched through the open gate: a 0.3 m correction
        scan(loc, 1.0 + 0.1 * k, (12.0, 3.3))
    assert loc.integrity.trust is Trust.CAUTION  # on to the next pole, slowly
    assert "re-acquiring: 1 of 2 poles agree" in (loc.integrity.reason or "")
    scan(loc, 2.0, (12.0, 3.3), (14.0, -2.7))  # pole B agrees with the new pose
    assert REACQUIRE_POLES == 2
    assert loc.integrity.trust is Trust.FULL
    x, y, _ = loc.filter.pose
    assert abs(x) < 0.1 and abs(y + 0.3) < 0.05  # where the vehicle really is


def test_a_large_correction_at_re_acquisition_waits_for_a_second_pole() -> None:
    loc = localiser()
    for k in range(3):  # 1 m off
        scan(loc, 0.1 * k, (12.0, 4.0), (14.0, -2.0))
    for k in range(10):  # pole A alone moves the estimate by about 1 m: it could be a
        scan(loc, 1.0 + 0.1 * k, (12.0, 4.0))  # pole misplaced in the map
    assert loc.position_std_m() < 0.16
    assert REACQUIRE_JUMP_M == 0.5
    assert loc.integrity.trust is Trust.NONE
    assert "re-acquiring: 1 of 2 poles agree" in (loc.integrity.reason or "")
    scan(loc, 2.0, (12.0, 4.0), (14.0, -2.0))  # pole B agrees: it was the pose
    assert loc.integrity.trust is Trust.FULL
    x, y, _ = loc.filter.pose
    assert abs(x) < 0.1 and abs(y + 1.0) < 0.1


def test_a_pole_that_disagrees_while_re_acquiring_stops_the_vehicle_again() -> None:
    loc = localiser(stop_position_std_m=0.5)
    for k in range(3):
        scan(loc, 0.1 * k, (12.0, 3.3), (14.0, -2.7))
    for k in range(5):  # re-acquired on pole A
        scan(loc, 1.0 + 0.1 * k, (12.0, 3.3))
    assert loc.integrity.trust is Trust.CAUTION
    scan(loc, 2.0, (14.0, -1.7))  # pole B, 1 m from where the new pose puts it
    assert loc.integrity.trust is Trust.NONE
    assert "re-acquiring: 0 of 2 poles agree" in (loc.integrity.reason or "")


def test_pole_detections_that_keep_disagreeing_with_a_confident_pose_are_a_loss() -> None:
    loc = localiser()
    rng = np.random.default_rng(3)
    for k in range(3):  # good matches of A and B, then both 0.3 m off: inside 2 m, and
        scan(loc, 0.1 * k, (12.0, 3.0), (14.0, -3.0))  # outside the gate
    assert loc.integrity.trust is Trust.FULL
    for k in range(3, 6):
        scan(loc, 0.1 * k, (12.0 + 0.01 * rng.standard_normal(), 3.3),
             (14.0, -2.7 + 0.01 * rng.standard_normal()))
    assert loc.monitor.relocalisations == 1
    assert "disagreed with the pose" in (loc.integrity.reason or "")


def test_growing_uncertainty_slows_then_stops_and_a_pole_restores_trust() -> None:
    loc = localiser(caution_position_std_m=0.1, stop_position_std_m=0.2)
    levels = []
    t = 0.0
    for _ in range(3000):  # dead reckoning east at 4 m/s, no pole in range, no GPS
        t += 1.0 / 30.0
        loc.on_odometry(t, OdometryIncrement(4.0 / 30.0, 0.0, 0.0, 4.0))
        loc.on_poles(t, [])
        levels.append((loc.position_std_m(), loc.integrity.trust))
    stds = np.array([s for s, _ in levels])
    trust = [level for _, level in levels]
    first_caution = trust.index(Trust.CAUTION)
    first_stop = trust.index(Trust.NONE)
    assert 0.1 < stds[first_caution] < 0.102
    assert 0.2 < stds[first_stop] < 0.202
    assert set(trust[:first_caution]) == {Trust.FULL}
    assert set(trust[first_caution:first_stop]) == {Trust.CAUTION}
    assert "position uncertainty" in (loc.integrity.reason or "")
    # 400 m on, pole D comes into view where the map puts it: trust is back at once
    x, y, _ = loc.filter.pose
    assert abs(x - 400.0) < 1e-6 and abs(y) < 1e-6
    scan(loc, t, (20.0, 3.0))
    assert loc.position_std_m() < 0.05
    assert loc.integrity.trust is Trust.FULL
