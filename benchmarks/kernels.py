"""Per-call cost of the co-simulation's kernels, and of one SUMO step at rush hour.

Kernels, on one cybercar of scenarios/rush_hour.yaml standing on its path among 30 objects
within 20 m (10 poles, 15 pedestrians, 5 cars, at random but seeded positions):

- one LADAR scan (all beams, with noise) and the ray cast alone;
- one filter prediction, one gyro update, one pole update, one matching of a scan's poles;
- one target-planning cycle (scan points, clusters, tracks, corridor, speed law);
- one proximity-ring reading;
- one SUMO sync of a cybercar (pose and speed written, route kept, surroundings read),
  and one SUMO step, with rush_hour's traffic built up for `--warmup` simulated seconds.

Each figure is the median over `--repeats` batches of the mean time per call. Prints a
table and the check of issue 6: a LADAR scan costs at most 1/20 of a SUMO step.

    python benchmarks/kernels.py [--warmup 300] [--repeats 7] [--out FILE.json]
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from overhead import DEFAULT_SCENARIO, machine, write_json

ROOT = Path(__file__).resolve().parent.parent


def per_call(fn: Callable[[], Any], repeats: int, min_batch_s: float = 0.05) -> float:
    """Median over `repeats` batches of the mean wall time of one call [s]."""
    calls = 1
    while True:  # size a batch to last at least min_batch_s
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        if time.perf_counter() - start >= min_batch_s or calls >= 1 << 20:
            break
        calls *= 2
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        samples.append((time.perf_counter() - start) / calls)
    return statistics.median(samples)


def crowd(x: float, y: float, heading: float, seed: int, persons: int = 15,
          vehicles: int = 5) -> tuple[Any, Any]:
    """10 poles, `persons` pedestrians and `vehicles` cars within 3-20 m of (x, y), mostly
    ahead."""
    from cosim.world.road_users import RoadUsers
    from cosim.world.sensors.ladar import TruePoles

    rng = np.random.default_rng(seed)

    def around(n: int, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
        d = rng.uniform(lo, hi, n)
        a = heading + rng.uniform(-0.6 * math.pi, 0.6 * math.pi, n)
        return x + d * np.cos(a), y + d * np.sin(a)

    px, py = around(10, 3.0, 20.0)
    poles = TruePoles(px, py, np.full(10, 0.025))
    qx, qy = around(persons, 3.0, 20.0)
    vx, vy = around(vehicles, 6.0, 20.0)
    zv, zp = np.zeros(vehicles), np.zeros(persons)
    users = RoadUsers(vehicle_ids=tuple(f"car{i}" for i in range(vehicles)), vehicle_x_m=vx,
                      vehicle_y_m=vy, vehicle_heading_rad=rng.uniform(-3, 3, vehicles),
                      vehicle_length_m=np.full(vehicles, 4.5),
                      vehicle_width_m=np.full(vehicles, 1.8), vehicle_speed_mps=zv,
                      vehicle_class=("passenger",) * vehicles,
                      person_ids=tuple(f"ped{i}" for i in range(persons)), person_x_m=qx,
                      person_y_m=qy, person_heading_rad=zp,
                      person_radius_m=np.full(persons, 0.3),
                      person_speed_mps=np.full(persons, 1.3))
    return poles, users


def onboard_kernels(repeats: int) -> dict[str, float]:
    """Kernels of one cybercar, without SUMO."""
    from cosim.agent import CybercarAgent
    from cosim.clock import Clock
    from cosim.compile import body_config, onboard_config
    from cosim.messages import LadarScan
    from cosim.onboard.perception import pole_detections
    from cosim.onboard.pole_matching import match_poles
    from cosim.onboard.pose_filter import PoseFilter
    from cosim.prepare import PreparedCybercar
    from cosim.scenario import load_scenario
    from cosim.world.central import plan_path
    from cosim.world.faults import NO_FAULTS
    from cosim.world.network import load_network
    from cosim.world.raycast import cast_fan, cast_near_at
    from cosim.world.sensors.ladar import build_scene
    from poles_gis.database import PoleDatabase
    from poles_gis.pole import Pole

    scenario = load_scenario(DEFAULT_SCENARIO)
    spec = scenario.cybercars[0]
    clock = Clock.for_step(scenario.step_length_s)
    network = load_network(scenario.network)
    plan = plan_path(spec, network)
    x0, y0 = float(plan.message.x_m[40]), float(plan.message.y_m[40])
    h0 = float(plan.message.heading_rad[40])
    poles, users = crowd(x0, y0, h0, seed=7)
    database = PoleDatabase.from_poles([Pole(f"p{i}", float(x), float(y), 0.05) for i, (x, y)
                                        in enumerate(zip(poles.x_m, poles.y_m, strict=True))])
    prepared = PreparedCybercar(plan, body_config(spec), onboard_config(spec, clock, 0.05),
                                NO_FAULTS)
    agent = CybercarAgent(spec, prepared, clock, 1, poles, database)
    agent.depart(0.0)
    agent.users = users
    body = agent.body
    assert body is not None
    from cosim.world.physics import VehicleState
    body.state = VehicleState(x0, y0, h0, speed_mps=3.0)
    scene = build_scene(x0, y0, 23.0, poles, users)
    ladar = body.ladar
    scan: LadarScan = ladar.scan(0.0, x0, y0, h0, scene)
    ox, oy = ladar.origin(x0, y0, h0)
    p = ladar.params
    first = h0 + float(-0.5 * p.fov_rad)
    out: dict[str, float] = {"ladar_beams": float(p.beam_count),
                             "scene_objects": float(len(scene.reflective))}
    out["ladar_scan_s"] = per_call(lambda: ladar.scan(0.0, x0, y0, h0, scene), repeats)
    angles = first + p.step_rad * np.arange(p.beam_count)
    dx, dy = np.cos(angles), np.sin(angles)
    out["ray_cast_s"] = per_call(lambda: cast_fan(ox, oy, first, p.step_rad, dx, dy,
                                                  scene.scene, p.max_range_m), repeats)
    out["scene_build_s"] = per_call(lambda: build_scene(x0, y0, 23.0, poles, users), repeats)
    ring = body.proximity
    if ring is not None:
        out["proximity_reading_s"] = per_call(lambda: ring.read(0.0, x0, y0, h0, scene),
                                              repeats)
    # the compiled casts alone in a crowd as dense as rush_hour's (74 road users read
    # around a cybercar on average, `coupling.py --radii`)
    dense_poles, dense_users = crowd(x0, y0, h0, seed=8, persons=55, vehicles=20)
    dense = build_scene(x0, y0, 23.0, dense_poles, dense_users)
    out["dense_objects"] = float(len(dense.reflective))
    out["ray_cast_dense_s"] = per_call(lambda: cast_fan(ox, oy, first, p.step_rad, dx, dy,
                                                        dense.scene, p.max_range_m), repeats)
    if ring is not None:
        rays = ring.ray_geometry()
        out["ring_cast_dense_s"] = per_call(
            lambda: cast_near_at(x0, y0, h0, *rays, dense.scene, ring.params.max_range_m),
            repeats)
    # the pose filter, on a belief at the truth
    loc = agent.onboard.config.localisation
    f = PoseFilter(loc.model, clock.dt_s)
    f.start(0.0, x0, y0, h0, 0.05, math.radians(0.3))
    out["filter_predict_s"] = per_call(lambda: f.predict(0.0, 0.1, 0.001), repeats)
    out["filter_gyro_update_s"] = per_call(lambda: f.gyro(0.01), repeats)
    detections = pole_detections(scan, agent.onboard.config.localisation.pole_radius_m)
    out["poles_detected"] = float(len(detections))
    out["pole_detection_s"] = per_call(
        lambda: pole_detections(scan, loc.pole_radius_m), repeats)
    matches = match_poles(detections, f, database, loc.sensor, 9.21)
    out["pole_matching_s"] = per_call(
        lambda: match_poles(detections, f, database, loc.sensor, 9.21), repeats)
    matched = [m for m in matches if m.pole is not None]
    if matched:
        m0 = matched[0]
        assert m0.pole is not None
        pxy = database.xy[m0.pole]
        P_saved, n_saved = f.P.copy(), f.nominal.copy()

        def pole_update() -> None:
            f.pole(m0.measured, float(pxy[0]), float(pxy[1]), m0.R)
            f.P[:], f.nominal[:] = P_saved, n_saved

        out["filter_pole_update_s"] = per_call(pole_update, repeats)
    # one target-planning cycle: the onboard task, with a fresh scan waiting
    onboard = agent.onboard
    onboard.pose = agent.onboard.localiser.estimate()
    from cosim.onboard.odometry import OdometryIncrement
    onboard.increment = OdometryIncrement(0.1, 0.0, 0.0, 3.0)

    def planning() -> None:
        onboard.obstacle_scan_box.post(scan)
        onboard._target_planning(3, 0.1)

    out["target_planning_s"] = per_call(planning, repeats)
    return out


def sumo_kernels(warmup_s: float, repeats: int, steps: int) -> dict[str, float]:
    """One SUMO step of rush_hour after `warmup_s`, and one sync of a cybercar in it."""
    from cosim.compile import vehicle_params
    from cosim.prepare import prepare
    from cosim.scenario import load_scenario
    from cosim.simulation import sensing_radii
    from cosim.world.demand import generate_demand
    from cosim.world.sumo_bridge import SumoBridge
    from cosim.world.vehicle import sensor_reach_m

    scenario = load_scenario(DEFAULT_SCENARIO, {"duration_s": warmup_s + steps * 0.1 + 60,
                                                 "cybercars.*.depart_s": 0.0})
    car = prepare(scenario).cybercars[0]
    plan = car.planned
    params = vehicle_params(scenario.cybercars[0].vehicle)
    bridge = SumoBridge()
    with tempfile.TemporaryDirectory(prefix="cosim-kernels-") as work:
        routes = generate_demand(scenario.demand, scenario.network, scenario.duration_s,
                                 scenario.seed, Path(work) / "demand")
        bridge.start(scenario.network, routes, step_length_s=scenario.step_length_s,
                     seed=scenario.seed, log_file=Path(work) / "sumo.log",
                     extra_args=("--pedestrian.striping.jamtime", "10"))
        try:
            for _ in range(round(warmup_s / scenario.step_length_s)):
                bridge.step()
            persons, vehicles = bridge.counts()
            m = plan.message
            k = 40
            x, y, h = float(m.x_m[k]), float(m.y_m[k]), float(m.heading_rad[k])
            radii = sensing_radii(sensor_reach_m(car.body),
                                  params.max_speed_mps * scenario.step_length_s,
                                  bridge.largest_person_m, bridge.largest_vehicle_m)
            bridge.insert("bench", plan.route_edges, x, y, h, 0.0, params, *radii)
            bridge.step()
            start = time.perf_counter()
            for _ in range(steps):
                bridge.step()
            step_s = (time.perf_counter() - start) / steps
            lane = plan.lane_ids[int(plan.lane_index[k])]
            route = plan.route_edges

            def sync() -> None:
                bridge.place("bench", x, y, h, 2.0, lane)
                bridge.keep_route("bench", route)
                bridge.neighbours("bench")

            sync_s = per_call(sync, repeats)
            near = bridge.neighbours("bench")
        finally:
            bridge.close()
    return {"sumo_step_s": step_s, "sumo_sync_s": sync_s, "sumo_persons": float(persons),
            "sumo_vehicles": float(vehicles),
            "sync_neighbours": float(len(near.person_ids) + len(near.vehicle_ids))}


ROWS = [
    ("ladar_scan_s", "LADAR scan ({ladar_beams:.0f} beams, {scene_objects:.0f} objects)"),
    ("ray_cast_s", "  of which the ray cast"),
    ("ray_cast_dense_s", "ray cast alone, in a crowd ({dense_objects:.0f} objects)"),
    ("ring_cast_dense_s", "proximity ring's cast alone, in that crowd"),
    ("scene_build_s", "scene around the scanner"),
    ("proximity_reading_s", "proximity-ring reading (12 transducers)"),
    ("filter_predict_s", "filter prediction (9 states)"),
    ("filter_gyro_update_s", "filter gyro update"),
    ("filter_pole_update_s", "filter pole update"),
    ("pole_detection_s", "pole detection in a scan ({poles_detected:.0f} poles)"),
    ("pole_matching_s", "pole matching of a scan"),
    ("target_planning_s", "target-planning cycle (tracks, corridor, law)"),
    ("sumo_sync_s", "SUMO sync of a cybercar ({sync_neighbours:.0f} road users around)"),
    ("sumo_step_s", "SUMO step of rush_hour ({sumo_persons:.0f} persons, "
                    "{sumo_vehicles:.0f} vehicles)"),
]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--warmup", type=float, default=300.0,
                        help="simulated seconds of rush_hour before SUMO is timed")
    parser.add_argument("--steps", type=int, default=200, help="SUMO steps timed")
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "kernels.json")
    args = parser.parse_args(argv)
    if args.warmup < 0 or args.steps < 1 or args.repeats < 1:
        parser.error("--warmup must be >= 0, --steps and --repeats >= 1")
    figures = onboard_kernels(args.repeats) | sumo_kernels(args.warmup, args.repeats,
                                                            args.steps)
    for key, label in ROWS:
        if key in figures:
            print(f"{label.format(**figures):<66} {1e6 * figures[key]:>10.1f} us")
    ratio = figures["sumo_step_s"] / figures["ladar_scan_s"]
    print(f"a SUMO step costs {ratio:.0f} LADAR scans (issue 6: at least 20)")
    write_json(args.out, {"figures": figures, "sumo_step_over_ladar_scan": ratio,
                          "warmup_s": args.warmup, "machine": machine()})
    return 0


if __name__ == "__main__":
    sys.exit(main())
