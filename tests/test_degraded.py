"""Degraded mode: a cybercar that cannot watch its corridor stops on its path, and goes on
when it can again."""

import numpy as np

from cosim.scenario import CybercarSpec
from cosim.track import drive
from cosim.world.faults import SensorFaults
from tests.conftest import STRAIGHT_NET


def test_a_silent_scanner_stops_the_cybercar_comfortably_until_scans_return() -> None:
    spec = CybercarSpec.model_validate({
        "id": "cc", "route": {"edges": ["road"]}, "cruise_speed_mps": 4.0,
        "localisation": {"mode": "ekf"}, "anticollision": {"enabled": True}})
    faults = SensorFaults(ladar_dropouts_s=((20.0, 40.0),))
    run = drive(spec, STRAIGHT_NET, STRAIGHT_NET.parent / "poles.geojson", 60.0, 1,
                faults=faults)
    t = np.asarray(run.trajectory["t"].to_pylist())
    v = np.asarray(run.trajectory["speed"].to_pylist())
    before = v[(t > 15.0) & (t < 20.0)]
    assert before.min() > 3.5  # cruising when the scanner falls silent
    # stopped within 4 m/s / 0.8 m/s^2 = 5 s (plus the speed loop's lag), and stays stopped
    assert v[(t > 27.0) & (t < 40.0)].max() < 0.05
    # comfortably: no deceleration beyond 1.5 m/s^2 on the way down
    decel = -np.diff(v[(t >= 20.0) & (t < 30.0)]) * 30.0
    assert decel.max() < 1.5
    # and on its path: the stop does not leave the lane
    offset = np.abs(np.asarray(run.trajectory["path_offset"].to_pylist()))
    assert offset[(t > 20.0) & (t < 40.0)].max() < 0.1
    # scans are back: it drives on
    assert v[(t > 45.0)].max() > 3.0


def test_without_anticollision_there_is_no_corridor_to_watch() -> None:
    spec = CybercarSpec.model_validate({
        "id": "cc", "route": {"edges": ["road"]}, "cruise_speed_mps": 4.0,
        "localisation": {"mode": "ekf"}, "anticollision": {"enabled": False}})
    run = drive(spec, STRAIGHT_NET, STRAIGHT_NET.parent / "poles.geojson", 40.0, 1,
                faults=SensorFaults(ladar_dropouts_s=((20.0, 40.0),)))
    t = np.asarray(run.trajectory["t"].to_pylist())
    v = np.asarray(run.trajectory["speed"].to_pylist())
    assert v[(t > 27.0) & (t < 40.0)].min() > 3.5


def test_a_stuck_gyro_is_found_out_and_the_cybercar_stops_on_its_path() -> None:
    from cosim.world.faults import SensorFaults as Faults
    from tests.conftest import TINY_NET

    spec = CybercarSpec.model_validate({
        "id": "cc", "route": {"edges": ["n2p", "p2q", "q2r", "r2n"], "loop": True},
        "cruise_speed_mps": 3.0, "localisation": {"mode": "ekf"}})
    run = drive(spec, TINY_NET, TINY_NET.parent / "poles.geojson", 90.0, 1,
                faults=Faults(gyro_stuck_s=((20.0, 1e9),)))
    t = np.asarray(run.trajectory["t"].to_pylist())
    v = np.asarray(run.trajectory["speed"].to_pylist())
    assert v[(t > 15.0) & (t < 20.0)].max() > 2.5  # driving when the gyro sticks
    assert v[t > 80.0].max() < 0.05  # found out at a bend, and stopped for good
    offset = np.abs(np.asarray(run.trajectory["path_offset"].to_pylist()))
    assert offset.max() < 0.3  # on its path all along
    error = np.hypot(np.asarray(run.trajectory["est_x"].to_pylist())
                     - np.asarray(run.trajectory["x"].to_pylist()),
                     np.asarray(run.trajectory["est_y"].to_pylist())
                     - np.asarray(run.trajectory["y"].to_pylist()))
    assert error.max() < 0.5
