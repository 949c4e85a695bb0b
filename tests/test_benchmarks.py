"""Smoke runs of the benchmark scripts (short; the real runs are not part of the suite).

The ones that start SUMO or take more than a few seconds are marked slow: `.ci/run` runs
them after the default suite."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT


@pytest.mark.slow
def test_localisation_benchmark_smoke(tmp_path: Path) -> None:
    out = tmp_path / "loc.json"
    done = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "localisation.py"), "--seeds", "3",
         "--modes", "ekf,gps_odometry", "--duration", "60", "--workers", "1", "--out",
         str(out)], capture_output=True, text=True, check=False, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    result = json.loads(out.read_text())
    assert set(result["table"]) == {"ekf", "gps_odometry"}
    assert len(result["runs"]["ekf"]) == 2  # two cybercars of the demo, one seed
    assert result["checks"]["ekf_every_run_within_targets"] is True
    assert "gps_odometry / ekf median position RMSE" in done.stdout


def _bench(script: str, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, str(ROOT / "benchmarks" / script), *args],
                          capture_output=True, text=True, check=False, timeout=600)


@pytest.mark.slow
def test_overhead_benchmark_smoke(tmp_path: Path) -> None:
    out = tmp_path / "overhead.json"
    done = _bench("overhead.py", "--scenario", str(ROOT / "scenarios" / "demo.yaml"),
                  "--duration", "40", "--repeats", "1", "--floor", "--out", str(out))
    assert done.returncode == 0, done.stdout + done.stderr
    result = json.loads(out.read_text())
    assert result["window_s"] == 20.0  # from the first departure (20 s) to the end
    alone_s, cosim_s = result["sumo_alone_wall_s"], result["cosim_wall_s"]
    assert alone_s > 0.0 and cosim_s > 0.0
    assert result["ratio"] == cosim_s / alone_s
    # both cybercars drive (after calibration) for at most the 20 s of the window
    assert 0.0 < result["cybercar_seconds"] <= 2 * 20.0 + 1e-9
    assert len(result["runs"]["cosim"]) == len(result["runs"]["sumo_alone"]) == 1
    # the coupling floor (nothing onboard) was measured, once, with its cybercars moving;
    # which of two single runs is faster is not asserted: one repeat cannot tell
    floor = result["runs"]["coupling_floor"]
    assert len(floor) == 1 and floor[0]["cybercar_seconds"] > 0.0
    floor_s = floor[0]["window_wall_s"]
    assert floor_s > 0.0
    reported = result["floor_wall_s"], result["floor_ratio"]
    assert reported == (floor_s, floor_s / alone_s)
    assert result["machine"]["cores"] >= 1
    printed = ("ratio", "cybercar-seconds per wall-second")
    assert all(text in done.stdout for text in printed)


def test_overhead_benchmark_refuses_a_bad_variant(tmp_path: Path) -> None:
    # 10 s of simulation: the demo's cybercars would depart after the end
    done = _bench("overhead.py", "--scenario", str(ROOT / "scenarios" / "demo.yaml"),
                  "--duration", "10", "--out", str(tmp_path / "o.json"))
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "depart" in done.stderr
    assert not (tmp_path / "o.json").exists()


@pytest.mark.slow
def test_scaling_benchmark_smoke(tmp_path: Path) -> None:
    out = tmp_path / "scaling.json"
    done = _bench("scaling.py", "--scenario", str(ROOT / "scenarios" / "demo.yaml"),
                  "--duration", "30", "--cars", "1", "--densities", "low",
                  "--density-cars", "1", "--out", str(out))
    assert done.returncode == 0, done.stdout + done.stderr
    result = json.loads(out.read_text())
    assert [r["cybercars"] for r in result["series"]["cybercars"]] == [1]
    assert [r["pedestrians"] for r in result["series"]["pedestrians"]] == [0.25]
    assert set(result["fits"]) == {"extra_ms_per_step_vs_cybercars",
                                   "cost_per_cybercar_vs_near_objects",
                                   "cost_per_cybercar_vs_persons_in_network"}
    assert out.with_suffix(".png").stat().st_size > 10_000


@pytest.mark.slow
def test_kernels_benchmark_smoke(tmp_path: Path) -> None:
    out = tmp_path / "kernels.json"
    done = _bench("kernels.py", "--warmup", "5", "--steps", "10", "--repeats", "2",
                  "--out", str(out))
    assert done.returncode == 0, done.stdout + done.stderr
    figures = json.loads(out.read_text())["figures"]
    for key in ("ladar_scan_s", "ray_cast_s", "filter_predict_s", "filter_gyro_update_s",
                "pole_matching_s", "target_planning_s", "sumo_sync_s", "sumo_step_s"):
        assert 0.0 < figures[key] < 1.0, key
    assert figures["ladar_beams"] == 721 and figures["scene_objects"] == 30
    # the dense crowd: 10 poles, 55 persons and 20 cars
    assert figures["dense_objects"] == 85
    assert 0.0 < figures["ring_cast_dense_s"] < figures["ray_cast_dense_s"] < 1.0
    assert "a SUMO step costs" in done.stdout


@pytest.mark.slow
def test_real_routes_benchmark_smoke(tmp_path: Path) -> None:
    out = tmp_path / "real_routes.json"
    done = _bench("real_routes.py", "--networks", "kotka", "--routes", "2", "--workers", "1",
                  "--out", str(out))
    assert done.returncode == 0, done.stdout + done.stderr
    result = json.loads(out.read_text())
    assert result["total"]["routes"] == result["total"]["passed"] == 2
    assert all(300.0 <= r["length_m"] <= 900.0 for r in result["rows"])
    assert result["total"]["lateral_error_max_m"] <= result["lateral_limit_m"]
    assert "total: 2/2 passed, 0 stalled" in done.stdout


@pytest.mark.slow
def test_step_responses_benchmark_smoke(tmp_path: Path) -> None:
    out, plot = tmp_path / "steps.json", tmp_path / "steps.png"
    done = _bench("step_responses.py", "--speeds", "5", "--out", str(out), "--plot", str(plot))
    assert done.returncode == 0, done.stdout + done.stderr
    rows = json.loads(out.read_text())["rows"]
    assert len(rows) == 6 and {r["cruise_mps"] for r in rows} == {5.0}
    assert max(r["left_after_15s_m"] for r in rows) < 0.05  # no limit cycle
    assert plot.stat().st_size > 10_000


@pytest.mark.slow
def test_profile_benchmark_smoke(tmp_path: Path) -> None:
    out = tmp_path / "profile.json"
    done = _bench("step_profile.py", "--scenario", str(ROOT / "scenarios" / "demo.yaml"),
                  "--duration", "40", "--out", str(out))
    assert done.returncode == 0, done.stdout + done.stderr
    result = json.loads(out.read_text())
    parts = result["ms_per_step"]
    # the components timed apart add up to the whole step, SUMO's own step among them
    assert {"sumo_step", "sensors", "onboard.localisation", "records", "other"} <= set(parts)
    assert sum(parts.values()) == pytest.approx(result["ms_per_step_total"], abs=0.01)
    assert all(ms >= 0.0 for ms in parts.values())
    # measured from the first departure (20 s) to the end, in steps of 0.1 s
    assert result["steps"] == round((40.0 - result["window_start_s"]) / 0.1)
    assert "total" in done.stdout


@pytest.mark.slow
def test_profile_benchmark_takes_a_variant_and_refuses_a_bad_one(tmp_path: Path) -> None:
    out = tmp_path / "profile.json"
    done = _bench("step_profile.py", "--scenario", str(ROOT / "scenarios" / "demo.yaml"),
                  "--duration", "40", "--set", "demand.pedestrian_reaction.enabled=false",
                  "--out", str(out))
    assert done.returncode == 0, done.stdout + done.stderr
    result = json.loads(out.read_text())
    assert result["overrides"] == {"demand.pedestrian_reaction.enabled": False}
    assert result["ms_per_step"]["reaction"] < 0.05  # the reaction does nothing when off
    bad = _bench("step_profile.py", "--scenario", str(ROOT / "scenarios" / "demo.yaml"),
                 "--duration", "40", "--set", "demand.no_such_field=1")
    assert bad.returncode == 2
    assert bad.stderr.count("\n") == 1 and "no_such_field" in bad.stderr


@pytest.mark.slow
def test_coupling_benchmark_smoke(tmp_path: Path) -> None:
    out = tmp_path / "coupling.json"
    done = _bench("coupling.py", "--scenario", str(ROOT / "scenarios" / "demo.yaml"),
                  "--duration", "60", "--repeats", "1", "--out", str(out))
    assert done.returncode == 0, done.stdout + done.stderr
    result = json.loads(out.read_text())
    assert result["window_s"] == 40.0  # from the first departure (20 s) to the end
    assert set(result["modes"]) == {"placed", "coupled"}
    placed, coupled = result["modes"]["placed"], result["modes"]["coupled"]
    # the parts add up to the measured window, and only the coupled mode reads SUMO
    for mode in ("placed", "coupled"):
        run = result["runs"][mode][0]
        parts = run["ms_per_step"]
        assert sum(parts.values()) * run["steps"] / 1e3 == pytest.approx(
            run["window_wall_s"], rel=1e-9)
        assert min(parts.values()) >= 0.0
    assert placed["ms_per_step"]["bridge_read"] == 0.0
    assert coupled["ms_per_step"]["bridge_read"] > 0.0
    assert coupled["near_objects_mean"] > 0.0 and placed["near_objects_mean"] == 0.0
    assert "coupled" in done.stdout and "ratio" in done.stdout


@pytest.mark.slow
def test_the_coupling_benchmark_compares_reading_radii_within_one_run(tmp_path: Path) -> None:
    out = tmp_path / "radii.json"
    # rush_hour's first minute of cybercars, in the crowd (the demo's streets are empty)
    done = _bench("coupling.py", "--duration", "360", "--radii", "30,30", "5,5", "none",
                  "--block", "5", "--out", str(out))
    assert done.returncode == 0, done.stdout + done.stderr
    result = json.loads(out.read_text())
    by_radii = {str(c["radii"]): c for c in result["comparison"]}
    small, none = by_radii["[5.0, 5.0]"], by_radii["None"]
    # 60 s of cybercars in blocks of 5 steps, each value a third of them
    assert small["pairs"] >= 30 and none["pairs"] >= 30
    assert small["objects_per_step_against"] > 20.0
    assert small["objects_per_step"] < small["objects_per_step_against"]
    assert none["objects_per_step"] == 0.0 and none["objects_per_step_against"] > 0.0
    assert none["read_ratio"][0] < 0.2  # nothing read: the read is a call that returns {}
    assert "against persons 30 m, vehicles 30 m" in done.stdout
    bad = _bench("coupling.py", "--radii", "30,x", "none")
    assert bad.returncode == 2 and "PERSONS,VEHICLES" in bad.stderr


@pytest.mark.slow
def test_sumo_step_benchmark_replays_the_same_traffic(tmp_path: Path) -> None:
    out = tmp_path / "sumo_step.json"
    done = _bench("sumo_step.py", "--scenario", str(ROOT / "scenarios" / "demo.yaml"),
                  "--duration", "60", "--gaps", "spin@0.5,sleep@1", "--block", "5",
                  "--churn-mb", "1", "--out", str(out))
    assert done.returncode == 0, done.stdout + done.stderr
    result = json.loads(out.read_text())
    # every checked result of the replays (departures, counts, collisions) is the recording's
    assert result["replay_mismatches"] == 0
    assert result["calls_recorded"] > 600  # at least one call per step besides the step
    assert set(result["sumo_step_ms"]) == {"alone (whole loop)", "cosim", "replay"}
    assert min(result["sumo_step_ms"].values()) > 0.0
    assert set(result["gaps"]) == {"spin@0.5", "sleep@1"}
    # 40 s from the first departure: 400 steps, 40 pairs of 5-step blocks
    assert [g["pairs"] for g in result["gaps"].values()] == [40, 40]
    spin, sleep = result["gaps"]["spin@0.5"], result["gaps"]["sleep@1"]
    assert spin["gap_ms"] == pytest.approx(0.5 * sleep["gap_ms"], rel=1e-12)
    assert result["gap_ms_per_step"] == pytest.approx(sleep["gap_ms"], rel=1e-12)
    assert sleep["gap_ms"] > 0.0  # the co-simulation works between its steps
    assert all(g["ratio"] > 0.0 and g["ratio_stderr"] >= 0.0 for g in result["gaps"].values())
    assert "warning" not in done.stdout
    bad = _bench("sumo_step.py", "--scenario", str(ROOT / "scenarios" / "demo.yaml"),
                 "--gaps", "nap@1")
    assert bad.returncode == 2 and "--gaps" in bad.stderr


@pytest.mark.slow
def test_the_scaling_plot_is_drawn_again_from_its_results(tmp_path: Path) -> None:
    results = tmp_path / "scaling.json"
    results.write_text((ROOT / "benchmarks" / "scaling.json").read_text())
    done = _bench("scaling.py", "--replot", "--out", str(results))
    assert done.returncode == 0, done.stdout + done.stderr
    png = (tmp_path / "scaling.png").read_bytes()
    assert png.startswith(b"\x89PNG") and len(png) > 20_000
    results.write_text('{"fits": {}}')
    bad = _bench("scaling.py", "--replot", "--out", str(results))
    assert bad.returncode == 2
    assert bad.stderr.count("\n") == 1 and "scaling.json" in bad.stderr


@pytest.mark.slow
def test_the_ssm_comparison_agrees_with_sumo_where_one_follows_another(tmp_path: Path) -> None:
    # a real city's centre (Kotka, OpenStreetMap) in heavy traffic, for four minutes
    out = tmp_path / "ssm.json"
    done = _bench("ssm_comparison.py", str(ROOT / "networks" / "kotka" / "kotka.yaml"),
                  "--set", "demand.vehicles_per_hour=1500", "--set", "duration_s=240",
                  "--out", str(out))
    assert done.returncode == 0, done.stdout + done.stderr
    result = json.loads(out.read_text())
    totals = result["totals"]
    assert totals["pairs_below_3s"]["sumo"] >= 1
    # at the steps SUMO rates below 3 s, both of cosim's TTCs are within 0.05 s of it
    assert totals["straight_steps_sumo_below_3s"] > totals["straight_steps_none"]
    assert totals["straight_step_diff_median_s"] < 0.05
    assert totals["curved_step_diff_median_s"] < 0.05
    assert "pair" in done.stdout and "SUMO (SSM)" in done.stdout
