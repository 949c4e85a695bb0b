"""Degraded mode: a cybercar that cannot watch its corridor stops on its path, and goes on
when it can again."""

import numpy as np
from pydantic import TypeAdapter

from cosim.scenario import CybercarSpec, Fault
from cosim.track import drive
from tests.conftest import STRAIGHT_NET


def faults(*specs: dict[str, object]) -> list[Fault]:
    return [TypeAdapter(Fault).validate_python(f) for f in specs]


LADAR_OUT_20_40 = {"type": "ladar_dropout", "window": {"start_s": 20.0, "end_s": 40.0}}


def test_a_silent_scanner_stops_the_cybercar_comfortably_until_scans_return() -> None:
    spec = CybercarSpec.model_validate({
        "id": "cc", "route": {"edges": ["road"]}, "cruise_speed_mps": 4.0,
        "localisation": {"mode": "ekf"}, "anticollision": {"enabled": True}})
    run = drive(spec, STRAIGHT_NET, STRAIGHT_NET.parent / "poles.geojson", 60.0, 1,
                faults=faults(LADAR_OUT_20_40))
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
                faults=faults(LADAR_OUT_20_40))
    t = np.asarray(run.trajectory["t"].to_pylist())
    v = np.asarray(run.trajectory["speed"].to_pylist())
    assert v[(t > 27.0) & (t < 40.0)].min() > 3.5


def test_a_stuck_gyro_is_found_out_and_the_cybercar_stops_on_its_path() -> None:
    from tests.conftest import TINY_NET

    spec = CybercarSpec.model_validate({
        "id": "cc", "route": {"edges": ["n2p", "p2q", "q2r", "r2n"], "loop": True},
        "cruise_speed_mps": 3.0, "localisation": {"mode": "ekf"}})
    run = drive(spec, TINY_NET, TINY_NET.parent / "poles.geojson", 90.0, 1,
                faults=faults({"type": "gyro_stuck", "window": {"start_s": 20.0, "end_s": 1e9}}))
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


def position_std(run: "object") -> np.ndarray:
    table = run.trajectory  # type: ignore[attr-defined]
    a, b, c = (np.asarray(table[k].to_pylist()) for k in ("var_x", "var_y", "cov_xy"))
    return np.sqrt(0.5 * (a + b) + np.sqrt(0.25 * (a - b) ** 2 + c * c))


def road_works(centre_x: float, radius_m: float) -> list[Fault]:
    """Poles gone and GPS hidden within a zone of the straight road (poles every 50 m)."""
    zone = {"x_m": centre_x, "y_m": 0.0, "radius_m": radius_m}
    return faults({"type": "gps_outage", "zone": zone}, {"type": "poles_missing", "zone": zone})


EKF = CybercarSpec.model_validate({"id": "cc", "route": {"edges": ["road"]},
                                   "cruise_speed_mps": 4.0, "localisation": {"mode": "ekf"}})


def test_an_uncertain_pose_slows_the_cybercar_until_the_next_pole() -> None:
    works = road_works(400.0, 100.0)  # no pole, no GPS from x = 300 m to 500 m
    run = drive(EKF, STRAIGHT_NET, STRAIGHT_NET.parent / "poles.geojson", 200.0, 1,
                faults=works)
    t = np.asarray(run.trajectory["t"].to_pylist())
    v = np.asarray(run.trajectory["speed"].to_pylist())
    std = position_std(run)
    slow = np.flatnonzero(std > 0.2)
    assert len(slow) > 0
    start, end = t[slow[0]], t[slow[-1]]
    assert v[(t > 15.0) & (t < start)].min() > 3.9  # full speed while the pose is good
    # down to the caution speed at the comfortable rate, and not faster until trusted
    assert v[(t > start + 5.0) & (t <= end)].max() < 1.05
    assert end - start > 5.0
    assert std.max() < 0.3  # never uncertain enough to stop
    assert run.completed  # the pole at the end of the road restored it
    offset = np.abs(np.asarray(run.trajectory["path_offset"].to_pylist()))
    assert offset.max() < 0.4


def test_a_pose_too_uncertain_to_drive_on_stops_the_cybercar_in_its_lane() -> None:
    works = road_works(300.0, 200.0)  # no pole, no GPS beyond x = 100 m
    run = drive(EKF, STRAIGHT_NET, STRAIGHT_NET.parent / "poles.geojson", 200.0, 1,
                faults=works)
    t = np.asarray(run.trajectory["t"].to_pylist())
    v = np.asarray(run.trajectory["speed"].to_pylist())
    std = position_std(run)
    stop = t[np.argmax(std > 0.3)]
    assert v[(t > stop + 3.0)].max() < 0.05  # stopped in 1 m/s / 0.8 m/s^2 and stays
    assert not run.completed
    error = np.hypot(np.asarray(run.trajectory["est_x"].to_pylist())
                     - np.asarray(run.trajectory["x"].to_pylist()),
                     np.asarray(run.trajectory["est_y"].to_pylist())
                     - np.asarray(run.trajectory["y"].to_pylist()))
    assert error.max() < 3.0 * 0.3  # within the 3-sigma bound it stopped at
    offset = np.abs(np.asarray(run.trajectory["path_offset"].to_pylist()))
    assert offset.max() < 0.5


def test_spurious_reflectors_move_no_estimate() -> None:
    signs = faults({"type": "spurious_reflectors", "per_km": 50, "offset_m": 2.0})
    runs = [drive(EKF, STRAIGHT_NET, STRAIGHT_NET.parent / "poles.geojson", 140.0, 2,
                  faults=m) for m in ([], signs)]
    errors = []
    for run in runs:
        table = run.trajectory
        error = np.hypot(np.asarray(table["est_x"].to_pylist())
                         - np.asarray(table["x"].to_pylist()),
                         np.asarray(table["est_y"].to_pylist())
                         - np.asarray(table["y"].to_pylist()))
        errors.append(error[np.asarray(table["t"].to_pylist()) > 15.0])  # after the start
    refused = sum(o.nis is None for o in runs[1].observations)
    assert refused > 100 + sum(o.nis is None for o in runs[0].observations)  # they are seen
    assert errors[1].max() < 0.1
    assert errors[1].max() < errors[0].max() + 0.02
