"""`cosim sweep`: planning and validation, metrics and statistics, process pool and Dask."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import os
import re
import threading
from pathlib import Path
from typing import Any

import pytest
from rich.console import Console

from cosim import cli, sweep
from cosim.errors import InputError
from cosim.sweep.executors import MAX_TASKS_PER_CHILD
from tests.conftest import TINY_NET

CRUISE = "cybercars.0.cruise_speed_mps"
SETS: list[tuple[str, list[Any]]] = [(CRUISE, [3, 4])]
SEEDS = [1, 2]


def write_scenario(directory: Path, extra: str = "") -> Path:
    path = directory / "tiny.yaml"
    path.write_text(f"""\
name: tiny
network: {TINY_NET}
poles: {TINY_NET.parent / "poles.geojson"}
duration_s: 20
seed: 7
demand: {{pedestrians_per_hour: 300{extra}}}
cybercars:
  - id: cc0
    route: {{edges: [w2c, c2e, e2x]}}
    depart_s: 1
""")
    return path


@pytest.fixture(scope="module")
def scenario(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_scenario(tmp_path_factory.mktemp("scenario"))


def read_csv(path: Path, drop: tuple[str, ...] = sweep.WALL_CLOCK_COLUMNS
             ) -> list[dict[str, str]]:
    with path.open(newline="", encoding="utf-8") as stream:
        return [{k: v for k, v in row.items() if k not in drop}
                for row in csv.DictReader(stream)]


# ---------------------------------------------------------------------- parsing, planning


def test_parse_sets_reads_yaml_scalars() -> None:
    sets = sweep.parse_sets(["a.b=3,2.5,true,ekf", "cybercars.*.x= False , null ",
                             "cybercars.*.anticollision.law=careful,off,no"])
    assert sets == [("a.b", [3, 2.5, True, "ekf"]), ("cybercars.*.x", [False, None]),
                    ("cybercars.*.anticollision.law", ["careful", "off", "no"])]
    assert [type(v) for v in sets[0][1]] == [int, float, bool, str]


@pytest.mark.parametrize(("text", "expected"), [
    ("nokey", "expected KEY=VALUE"),
    ("=3", "expected KEY=VALUE"),
    ("a=3,,4", "empty value"),
    ("a=", "empty value"),
    ("a=[1", "not a YAML scalar"),
    ("a={b: 1}", "not a scalar"),
    ("a=3,3", "given twice"),
    ("seed=1,2", "--seeds"),
])
def test_parse_sets_bad_input(text: str, expected: str) -> None:
    with pytest.raises(InputError, match=re.escape(expected)) as info:
        sweep.parse_sets([text])
    assert info.value.one_line().startswith(f"--set {text}: ")


def test_parse_sets_refuses_a_field_given_twice() -> None:
    with pytest.raises(InputError, match="two --set options"):
        sweep.parse_sets(["a=1", "a=2"])


def test_parse_seeds() -> None:
    assert sweep.parse_seeds("1-3") == [1, 2, 3]
    assert sweep.parse_seeds("5, 1-2,2") == [1, 2, 5]
    for bad in ("", "a", "3-1", "1-", "-1", str(2**31)):
        with pytest.raises(InputError, match="--seeds"):
            sweep.parse_seeds(bad)


def test_the_seeds_in_all_are_capped_before_they_are_built() -> None:
    """6,000 disjoint ranges of 100,000 seeds each (6e8 seeds) are refused at the second
    range, not after a set of them has filled the memory; overlapping ranges count once."""
    many = ",".join(f"{k * 100_000}-{k * 100_000 + 99_999}" for k in range(6000))
    with pytest.raises(InputError, match="more than 100000 seeds"):
        sweep.parse_seeds(many)
    assert len(sweep.parse_seeds("0-99999,0-99999,50000-60000")) == 100_000


def test_plan_is_the_cartesian_product_in_order(scenario: Path, tmp_path: Path) -> None:
    sets = sweep.parse_sets([f"{CRUISE}=3,4.5", "cybercars.*.localisation.mode=ekf,odometry"])
    specs = sweep.plan_runs(scenario, [3, 1, 2], sets, tmp_path)
    assert len(specs) == 2 * 2 * 3
    assert [(s.variant_index, dict(s.params)[CRUISE], dict(s.params)[sets[1][0]], s.seed)
            for s in specs[:4]] == [(0, 3, "ekf", 1), (0, 3, "ekf", 2), (0, 3, "ekf", 3),
                                    (1, 3, "odometry", 1)]
    assert [s.seed for s in specs] == [1, 2, 3] * 4
    first, last = specs[0], specs[-1]
    assert first.variant == f"{CRUISE}=3+cybercars.all.localisation.mode=ekf"
    assert last.variant == f"{CRUISE}=4.5+cybercars.all.localisation.mode=odometry"
    assert first.variant_name == f"{CRUISE}=3,cybercars.*.localisation.mode=ekf"
    assert first.label == f"{CRUISE}=3,cybercars.*.localisation.mode=ekf seed 1"
    assert first.run_dir == tmp_path.resolve() / "runs" / first.variant / "seed-1"
    assert last.overrides == {CRUISE: 4.5, "cybercars.*.localisation.mode": "odometry",
                              "seed": 3}
    assert len({s.run_dir for s in specs}) == len(specs)
    # the inputs digest differs between runs and is stable
    assert len({s.inputs_sha256 for s in specs}) == len(specs)
    again = sweep.plan_runs(scenario, [1, 2, 3], sets, tmp_path)
    assert again == specs


def test_plan_without_sets_has_one_base_variant(scenario: Path) -> None:
    specs = sweep.plan_runs(scenario, [4], [])
    assert [(s.variant, s.params, s.seed) for s in specs] == [("base", (), 4)]


@pytest.mark.parametrize(("sets", "blamed", "expected"), [
    (["cybercars.0.cruse_speed_mps=3"], "--set cybercars.0.cruse_speed_mps=3",
     "did you mean 'cruise_speed_mps'"),
    ([f"{CRUISE}=3,fast"], f"--set {CRUISE}=fast", "cybercars[0].cruise_speed_mps"),
    ([f"{CRUISE}=3,30"], f"--set {CRUISE}=30", "less than or equal to 20"),
    (["cybercars.4.cruise_speed_mps=3"], "--set cybercars.4.cruise_speed_mps=3",
     "no item '4'"),
    (["demand.pedestrians_per_hour.x=3"], "--set demand.pedestrians_per_hour.x=3",
     "not a section"),
    (["cybercars.0.route.edges.1=nowhere"], "--set cybercars.0.route.edges.1=nowhere",
     "nowhere"),
    # each value is fine alone, the combination is not
    ([f"{CRUISE}=3,5", "cybercars.0.vehicle.max_speed_mps=4.5"],
     f"--set {CRUISE}=5 --set cybercars.0.vehicle.max_speed_mps=4.5", "exceeds"),
])
def test_plan_bad_variants_name_their_set_option(scenario: Path, sets: list[str], blamed: str,
                                                 expected: str) -> None:
    with pytest.raises(InputError) as info:
        sweep.plan_runs(scenario, [1], sweep.parse_sets(sets))
    line = info.value.one_line()
    assert line.startswith(f"{blamed}: "), line
    assert expected in line
    assert "\n" not in line


def test_plan_errors_of_the_scenario_itself_are_not_blamed_on_set(tmp_path: Path) -> None:
    path = write_scenario(tmp_path)
    path.write_text(path.read_text().replace("duration_s: 20", "duration_s: -1"))
    with pytest.raises(InputError) as info:
        sweep.plan_runs(path, [1], sweep.parse_sets([f"{CRUISE}=3"]))
    assert info.value.one_line().startswith(f"{path}:")
    with pytest.raises(InputError, match="file not found"):
        sweep.plan_runs(tmp_path / "missing.yaml", [1], [])
    with pytest.raises(InputError, match="no seeds"):
        sweep.plan_runs(write_scenario(tmp_path), [], [])


SAFE_DIR = re.compile(r"[A-Za-z0-9._=+\-]*[A-Za-z0-9_=+\-]")
"""A directory name that SUMO's option parser and every file system take as it is."""


def test_variant_slugs_are_stable_safe_and_distinct() -> None:
    assert sweep.variant_slug([("anticollision.enabled", False), ("cruise", 4)]) == \
        "anticollision.enabled=false+cruise=4"
    long = [("cybercars.*.localisation.model.gyro_bias_walk_degps_per_sqrt_s", 0.005),
            ("cybercars.*.guidance.lookahead_time_s", 0.55)]
    slug = sweep.variant_slug(long)
    assert len(slug) <= 80
    assert slug == sweep.variant_slug(list(long))
    assert slug != sweep.variant_slug([long[0], (long[1][0], 0.56)])
    odd = sweep.variant_slug([("name", "a/b c")])
    assert SAFE_DIR.fullmatch(odd)
    assert odd != sweep.variant_slug([("name", "a_b_c")])


@pytest.mark.parametrize("params", [
    [("a", "x,y")], [("a", "x+y"), ("b", 1)], [("a", "x"), ("b", "+y")], [("a", "EKF")],
    [("a", "x.")], [("a", " x ")], [("a", "x;y")], [("a", "é")], [("a", "x:y*?<>|\\")],
])
def test_variant_slugs_need_no_quoting_anywhere(params: list[tuple[str, Any]]) -> None:
    slug = sweep.variant_slug(params)
    assert SAFE_DIR.fullmatch(slug), slug
    assert "," not in slug
    # a separator inside a value, or case, never makes two variants share a directory
    others = [[("a", "x"), ("b", "y")], [("a", "x+y")], [("a", "ekf")], [("a", "x")]]
    assert all(slug.casefold() != sweep.variant_slug(o).casefold() for o in others
               if o != params)


# ---------------------------------------------------------------------- metrics, statistics


def car(**safety: Any) -> dict[str, Any]:
    block: dict[str, Any] = {
        "completed": True, "distance_m": 10.0, "mean_speed_mps": 2.0, "collisions": 1,
        "path_lateral_error_rms_m": 0.1, "path_lateral_error_max_m": 0.3,
        "localisation": {"mode": "ekf", "position_rmse_m": 0.02, "position_max_m": 0.1,
                         "poles_matched": 10, "nees_mean": None},
    }
    if safety:
        block["safety"] = safety
    return block


def test_run_metrics_aggregate_over_the_cybercars() -> None:
    a = car(collisions_at_fault=1, min_ttc_s=2.0, post_encroachment_time_min_s=None,
            conflicts_ttc_below_1_5s=2, emergency_stops=0, travel_time_s=50.0)
    b = car(collisions_at_fault=0, min_ttc_s=1.0, post_encroachment_time_min_s=3.0,
            conflicts_ttc_below_1_5s=1, emergency_stops=2, travel_time_s=70.0)
    b.update(completed=False, distance_m=30.0, path_lateral_error_max_m=0.5, collisions=2)
    b["localisation"].update(position_rmse_m=0.04, position_max_m=0.2, poles_matched=5)
    metrics = sweep.run_metrics({"cybercars": {"a": a, "b": b},
                                 "sumo": {"max_persons": 4, "max_vehicles": 2}})
    assert metrics == {
        "completed": 0.5, "distance_m": 20.0, "mean_speed_mps": 2.0, "collisions": 3,
        "path_lateral_error_rms_m": pytest.approx(0.1), "path_lateral_error_max_m": 0.5,
        "localisation.position_rmse_m": pytest.approx(0.03),
        "localisation.position_max_m": 0.2, "localisation.poles_matched": 15,
        "localisation.nees_mean": None,
        "safety.collisions_at_fault": 1, "safety.min_ttc_s": 1.0,
        "safety.post_encroachment_time_min_s": 3.0, "safety.conflicts_ttc_below_1_5s": 3,
        "safety.emergency_stops": 2, "safety.travel_time_s": 60.0,
        "sumo.max_persons": 4, "sumo.max_vehicles": 2,
    }


def test_run_metrics_without_a_safety_block() -> None:
    metrics = sweep.run_metrics({"cybercars": {"a": car()}})
    assert not any(name.startswith("safety.") for name in metrics)
    assert metrics["collisions"] == 1
    assert metrics["completed"] == 1.0


@pytest.mark.parametrize(("metric", "how"), [
    ("collisions", "sum"), ("safety.collisions_at_fault", "sum"),
    ("safety.conflicts_ttc_below_1_5s", "sum"), ("localisation.poles_rejected", "sum"),
    ("safety.emergency_stops", "sum"), ("safety.min_ttc_s", "min"),
    ("safety.min_distance_pedestrian_m", "min"), ("safety.post_encroachment_time_min_s", "min"),
    ("path_lateral_error_max_m", "max"), ("localisation.position_max_m", "max"),
    ("safety.time_stopped_s", "mean"), ("localisation.position_rmse_m", "mean"),
])
def test_aggregation_rule(metric: str, how: str) -> None:
    assert sweep.aggregation(metric) == how


def test_student_t_quantiles() -> None:
    from scipy import stats

    # the two-sided 95 % quantiles of the tables (df 1, 2, 10, 30, infinity)
    for df, table in [(1, 12.706), (2, 4.303), (10, 2.228), (30, 2.042), (10**9, 1.960)]:
        assert sweep.t_quantile_975(df) == pytest.approx(table, abs=5e-4)
    with pytest.raises(ValueError, match="degrees of freedom"):
        sweep.t_quantile_975(0)
    summary = sweep.describe([1.0, 2.0, 4.0])
    assert summary.mean == pytest.approx(7 / 3)
    low, high = stats.t.interval(0.95, 2, loc=7 / 3, scale=stats.sem([1.0, 2.0, 4.0]))
    assert summary.half_width == pytest.approx((high - low) / 2)
    assert sweep.describe([5]).half_width is None


def test_execute_reports_bad_input_as_a_failed_outcome(tmp_path: Path) -> None:
    spec = sweep.RunSpec(tmp_path / "missing.yaml", 1, (), "base", 0, tmp_path)
    outcome = sweep.execute(spec)
    assert outcome.status == sweep.FAILED
    assert outcome.error is not None and "file not found" in outcome.error
    assert "\n" not in outcome.error


# ---------------------------------------------------------------------- sweeps


@dataclasses.dataclass
class Swept:
    out: Path
    result: sweep.SweepResult
    results_csv: str
    summary_md: str


@pytest.fixture(scope="module")
def pool_sweep(scenario: Path, tmp_path_factory: pytest.TempPathFactory) -> Swept:
    out = tmp_path_factory.mktemp("pool")
    seen: list[tuple[int, int]] = []
    result = sweep.run_sweep(scenario, SEEDS, SETS, out, workers=2,
                             progress=lambda o, done, total: seen.append((done, total)))
    assert seen == [(1, 4), (2, 4), (3, 4), (4, 4)]
    return Swept(out, result, (out / "results.csv").read_text(),
                 (out / "summary.md").read_text())


def test_pool_sweep_results_csv(pool_sweep: Swept) -> None:
    result = pool_sweep.result
    assert [o.status for o in result.outcomes] == [sweep.OK] * 4, result.failed
    rows = read_csv(pool_sweep.out / "results.csv", drop=())
    assert [(r["variant"], r[CRUISE], r["seed"], r["run_dir"]) for r in rows] == [
        (f"{CRUISE}=3", "3", "1", f"runs/{CRUISE}=3/seed-1"),
        (f"{CRUISE}=3", "3", "2", f"runs/{CRUISE}=3/seed-2"),
        (f"{CRUISE}=4", "4", "1", f"runs/{CRUISE}=4/seed-1"),
        (f"{CRUISE}=4", "4", "2", f"runs/{CRUISE}=4/seed-2")]
    columns = list(rows[0])
    assert columns[:7] == ["variant", CRUISE, "seed", "status", "error", "run_dir",
                           "wall_time_s"]
    metrics = columns[7:]
    assert metrics == sorted(metrics)
    assert {"collisions", "distance_m", "mean_speed_mps", "localisation.position_rmse_m",
            "localisation.poles_matched", "completed", "sumo.max_persons",
            "sumo.collisions"} <= set(metrics)
    assert all(r["status"] == "ok" and r["error"] == "" for r in rows)
    run_seconds = [float(r["wall_time_s"]) for r in rows]
    assert min(run_seconds) > 0.0  # each run's own time, from its summary.json
    # the values are those of each run's summary.json
    for outcome, row in zip(result.outcomes, rows, strict=True):
        summary = outcome.summary
        assert summary is not None
        assert summary["seed"] == outcome.spec.seed
        assert (outcome.spec.run_dir / "summary.json").is_file()
        assert float(row["distance_m"]) == summary["cybercars"]["cc0"]["distance_m"]
    # a slower cruise speed drives a shorter distance in 20 s
    assert float(rows[0]["distance_m"]) < float(rows[2]["distance_m"])
    assert not list(pool_sweep.out.rglob("*.tmp"))


def test_pool_sweep_summary_md_and_plots(pool_sweep: Swept) -> None:
    text = pool_sweep.summary_md
    assert text.startswith("# Sweep of tiny\n")
    assert "- seeds: 1-2 (2)" in text
    assert f"`{CRUISE}` = 3, 4" in text
    sections = text.split("\n## ")[1:]
    assert [s.splitlines()[0] for s in sections] == [f"{CRUISE} = 3", f"{CRUISE} = 4"]
    rows = read_csv(pool_sweep.out / "results.csv")
    for section, cruise in zip(sections, ["3", "4"], strict=True):
        assert "| metric | n | mean | 95 % CI | min | max |" in section
        line = next(ln for ln in section.splitlines() if ln.startswith("| distance_m |"))
        cells = [c.strip() for c in line.strip("|").split("|")]
        values = [float(r["distance_m"]) for r in rows if r[CRUISE] == cruise]
        mean = sum(values) / 2
        assert cells[1] == "2"
        assert float(cells[2]) == pytest.approx(mean, rel=1e-4)
        low, high = (float(x) for x in cells[3].strip("[]").split(","))
        half = sweep.t_quantile_975(1) * abs(values[0] - values[1]) / 2
        assert low == pytest.approx(mean - half, rel=1e-4, abs=1e-3)
        assert high == pytest.approx(mean + half, rel=1e-4, abs=1e-3)
    plots = {p.name for p in (pool_sweep.out / "plots").iterdir()}
    assert {"collisions.png", "mean_speed_mps.png", "localisation.position_rmse_m.png"} <= plots
    assert {p.name for p in pool_sweep.result.plots} == plots
    for plot in pool_sweep.result.plots:
        assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def no_runs(*args: Any, **kwargs: Any) -> list[str]:
    raise AssertionError("a run was handed to the local pool")


def test_rerun_skips_the_complete_runs(pool_sweep: Swept, scenario: Path,
                                       monkeypatch: pytest.MonkeyPatch) -> None:
    summaries = sorted(pool_sweep.out.glob("runs/*/seed-*/summary.json"))
    assert len(summaries) == 4
    before = [(p.stat().st_mtime_ns, p.read_bytes()) for p in summaries]
    monkeypatch.setattr(sweep.ProcessPool, "run", no_runs)
    result = sweep.run_sweep(scenario, SEEDS, SETS, pool_sweep.out, workers=2)
    # nothing was run again: no run handed to an executor, no run directory rewritten
    assert [o.status for o in result.outcomes] == [sweep.SKIPPED_DONE] * 4
    assert result.count(sweep.OK) == 0
    assert [(p.stat().st_mtime_ns, p.read_bytes()) for p in summaries] == before
    drop = (*sweep.WALL_CLOCK_COLUMNS, "status")
    assert read_csv(pool_sweep.out / "results.csv", drop) == \
        read_csv_text(pool_sweep.results_csv, drop)
    assert (pool_sweep.out / "summary.md").read_text() == pool_sweep.summary_md
    # a run made from other inputs is not taken as done
    spec = result.outcomes[0].spec
    assert sweep.execute(spec).status == sweep.SKIPPED_DONE
    assert sweep.already_done(dataclasses.replace(spec, inputs_sha256="other")) is None


def read_csv_text(text: str, drop: tuple[str, ...]) -> list[dict[str, str]]:
    return [{k: v for k, v in row.items() if k not in drop}
            for row in csv.DictReader(io.StringIO(text))]


@pytest.mark.slow
def test_dask_cluster_gives_the_same_results_as_the_pool(
        pool_sweep: Swept, scenario: Path, tmp_path: Path,
        monkeypatch: pytest.MonkeyPatch) -> None:
    from distributed import LocalCluster

    monkeypatch.setattr(sweep.ProcessPool, "run", no_runs)  # Dask runs them all
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        result = sweep.run_sweep(scenario, SEEDS, SETS, tmp_path, workers=1,
                                 scheduler=cluster.scheduler_address)
    assert [o.status for o in result.outcomes] == [sweep.OK] * 4, result.failed
    assert result.notes == []
    assert read_csv(tmp_path / "results.csv") == read_csv_text(
        pool_sweep.results_csv, sweep.WALL_CLOCK_COLUMNS)
    assert (tmp_path / "summary.md").read_text() == pool_sweep.summary_md


@pytest.mark.slow
def test_dask_workers_with_many_threads_still_run_one_simulation_at_a_time(
        pool_sweep: Swept, scenario: Path, tmp_path: Path) -> None:
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=2, processes=True,
                      dashboard_address=None) as cluster:
        result = sweep.run_sweep(scenario, SEEDS, SETS, tmp_path,
                                 scheduler=cluster.scheduler_address)
    assert [o.status for o in result.outcomes] == [sweep.OK] * 4, result.failed
    assert len(result.notes) == 1
    assert "--nthreads 1" in result.notes[0]
    assert read_csv(tmp_path / "results.csv") == read_csv_text(
        pool_sweep.results_csv, sweep.WALL_CLOCK_COLUMNS)


def test_unreachable_dask_scheduler_is_a_run_error(scenario: Path, tmp_path: Path) -> None:
    from cosim.errors import RunError

    assert sweep.executor_for(2, "tcp://127.0.0.1:9") == sweep.DaskCluster("tcp://127.0.0.1:9")
    assert sweep.executor_for(3, None) == sweep.ProcessPool(3)
    cluster = sweep.DaskCluster("tcp://127.0.0.1:9", connect_timeout_s=1.0)
    specs = sweep.plan_runs(scenario, [1], [], tmp_path)
    reported: list[sweep.RunOutcome] = []
    with pytest.raises(RunError, match=re.escape("cannot reach the Dask scheduler at tcp://127.0.0.1:9")):
        cluster.run(specs, reported.append)
    assert reported == []
    with pytest.raises(InputError, match="--scheduler"):
        sweep.run_sweep(scenario, [1], [], tmp_path, scheduler="nonsense://x")


# ---------------------------------------------------------------------- failures, CLI


def run_cli(*argv: str) -> tuple[int, str]:
    args = cli.build_parser().parse_args(["sweep", *argv])
    stream = io.StringIO()
    code = args.handler(args, Console(file=stream, width=200, highlight=False))
    return code, stream.getvalue()


@pytest.mark.slow
def test_a_failing_run_is_recorded_and_the_others_complete(tmp_path: Path) -> None:
    (tmp_path / "good.rou.xml").write_text("<routes/>\n")
    # a walk SUMO finds disconnected only when the person departs: the run fails then
    (tmp_path / "bad.rou.xml").write_text(
        '<routes><person id="p" depart="0"><walk edges="n2p r2n"/></person></routes>\n')
    path = write_scenario(tmp_path, ", route_files: [good.rou.xml]")
    out = tmp_path / "out"
    argv = (str(path), "--seeds", "1", "--set", "demand.route_files.0=good.rou.xml,bad.rou.xml",
            "--out", str(out))
    code, text = run_cli(*argv)
    assert code == 1
    assert "2 run(s) (2 variant(s) x 1 seed(s)): 1 ran, 0 already done, 1 failed" in text
    assert ("failed: demand.route_files.0=bad.rou.xml seed 1: SUMO failed at t = 0.1 s: "
            "Disconnected walk for person 'p'") in text
    rows = read_csv(out / "results.csv")
    assert [(r["demand.route_files.0"], r["status"]) for r in rows] == [
        ("good.rou.xml", "ok"), ("bad.rou.xml", "failed")]
    assert rows[1]["error"].startswith("SUMO failed at t = 0.1 s: Disconnected walk")
    # not a terminal: one progress line per finished run
    assert re.search(r"^\[\d/2\] demand.route_files.0=good.rou.xml seed 1: ok in \d+ s$",
                     text, re.MULTILINE)
    assert re.search(r"^\[\d/2\] demand.route_files.0=bad.rou.xml seed 1: failed in \d+ s$", text,
                     re.MULTILINE)
    assert rows[1]["distance_m"] == "" and rows[0]["distance_m"] != ""
    summary = (out / "summary.md").read_text()
    assert "- runs: 2, 1 done, 1 failed" in summary
    assert "- failed: seed 1: SUMO failed" in summary
    # a rerun retries the failed run only
    code, text = run_cli(*argv)
    assert code == 1
    assert "2 run(s) (2 variant(s) x 1 seed(s)): 0 ran, 1 already done, 1 failed" in text


def test_two_sets_with_traffic_into_a_directory_with_a_comma(tmp_path: Path) -> None:
    path = write_scenario(tmp_path, ", vehicles_per_hour: 1800")
    out = tmp_path / "sweeps, first"  # SUMO would split this path at the comma
    mode = "cybercars.*.localisation.mode"
    argv = (str(path), "--seeds", "1", "--set", f"{CRUISE}=3,4", "--set",
            f"{mode}=ekf", "--duration", "12", "--out", str(out))
    code, text = run_cli(*argv)
    assert code == 0, text
    assert "2 run(s) (2 variant(s) x 1 seed(s)): 2 ran, 0 already done, 0 failed" in text
    assert f"{CRUISE}=3,{mode}=ekf seed 1: ok" in text  # readable in the log
    rows = read_csv(out / "results.csv")
    assert [(r["variant"], r["status"], r["run_dir"]) for r in rows] == [
        (f"{CRUISE}={v},{mode}=ekf", "ok",
         f"runs/{CRUISE}={v}+cybercars.all.localisation.mode=ekf/seed-1") for v in (3, 4)]
    for row in rows:
        assert "," not in row["run_dir"]
        summary = json.loads((out / row["run_dir"] / "summary.json").read_text())
        assert (summary["complete"], summary["sim_time_s"], summary["duration_s"]) == (
            True, pytest.approx(12.0), 20.0)
        assert summary["sumo"]["max_vehicles"] >= 2  # background cars beside cc0
        variant = json.loads((out / row["run_dir"]).parent.joinpath("variant.json").read_text())
        assert variant["variant"] == row["variant"]
        assert variant["set"] == {CRUISE: int(row[CRUISE]), mode: "ekf"}
    assert f"## {CRUISE} = 3, {mode} = ekf" in (out / "summary.md").read_text()
    assert "- every run stopped at 12 s (--duration)" in (out / "summary.md").read_text()
    # the same command resumes: nothing to run again
    code, text = run_cli(*argv)
    assert code == 0
    assert "2 run(s) (2 variant(s) x 1 seed(s)): 0 ran, 2 already done, 0 failed" in text
    # another --duration is another run
    specs = sweep.plan_runs(path, [1], sweep.parse_sets([f"{CRUISE}=3,4", f"{mode}=ekf"]),
                            out, stop_at_s=6.0)
    assert [sweep.already_done(spec) for spec in specs] == [None, None]


def test_sweep_duration_longer_than_the_scenario_is_refused(scenario: Path,
                                                            tmp_path: Path) -> None:
    with pytest.raises(InputError) as info:
        sweep.plan_runs(scenario, [1], [], tmp_path, stop_at_s=30.0)
    assert info.value.one_line() == (
        "--duration: 30 s is longer than the duration_s (20 s): --duration stops the runs "
        "early")
    with pytest.raises(InputError) as info:
        sweep.plan_runs(scenario, [1], sweep.parse_sets(["duration_s=40,10"]), tmp_path,
                        stop_at_s=15.0)
    assert info.value.one_line().startswith(
        "--duration: 15 s is longer than the duration_s of --set duration_s=10 (10 s)")


def test_cli_bad_set_is_one_input_error_before_anything_runs(scenario: Path,
                                                             tmp_path: Path) -> None:
    out = tmp_path / "out"
    with pytest.raises(InputError) as info:
        run_cli(str(scenario), "--seeds", "1-2", "--set", f"{CRUISE}=3,-1", "--out", str(out))
    line = info.value.one_line()
    assert line.startswith(f"--set {CRUISE}=-1: {scenario}")
    assert not out.exists()
    with pytest.raises(InputError, match="--set"):
        run_cli(str(scenario), "--seeds", "1", "--set", "oops", "--out", str(out))


def test_the_registered_command_end_to_end(scenario: Path, tmp_path: Path) -> None:
    from tests.test_cli import cosim, one_error_line

    done = cosim("sweep", str(scenario), "--seeds", "1-2", "--set", "cybercars.0.cruse=3",
                 "--out", str(tmp_path / "out"))
    assert one_error_line(done).startswith("error: --set cybercars.0.cruse=3: ")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("argv", [
    ("--seeds", "3-1", "--out", "d"),
    ("--seeds", "1", "--workers", "0", "--out", "d"),
    ("--seeds", "1"),
])
def test_cli_bad_arguments_are_input_errors(scenario: Path, argv: tuple[str, ...]) -> None:
    with pytest.raises(InputError, match="see 'cosim sweep --help'"):
        cli.build_parser().parse_args(["sweep", str(scenario), *argv])


def test_cli_help_mentions_dask_threads(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        cli.main(["sweep", "--help"])
    assert info.value.code == 0
    text = capsys.readouterr().out
    assert text.startswith("usage: cosim sweep SCENARIO --seeds SEEDS [--set KEY=V1,V2 ...]")
    assert "--nthreads 1" in text


# ---------------------------------------------------------------------- dying workers


def crash_on_seed_2(spec: sweep.RunSpec) -> sweep.RunOutcome:
    """Stands for a run that takes its worker process down (a segfault in SUMO)."""
    if spec.seed == 2:
        os._exit(3)
    return sweep.RunOutcome(spec, sweep.OK, None, 0.0, {"cybercars": {}})


@pytest.mark.slow
def test_a_dying_worker_fails_its_own_run_only(scenario: Path, tmp_path: Path) -> None:
    specs = sweep.plan_runs(scenario, [1, 2, 3, 4, 5], [], tmp_path)
    outcomes: list[sweep.RunOutcome] = []
    assert sweep.ProcessPool(2, crash_on_seed_2).run(specs, outcomes.append) == []
    status = {o.spec.seed: (o.status, o.error) for o in outcomes}
    assert sorted(status) == [1, 2, 3, 4, 5]
    assert status[2][0] == sweep.FAILED
    assert "worker process running it died" in str(status[2][1])
    assert all(status[s] == (sweep.OK, None) for s in (1, 3, 4, 5))
    assert len(outcomes) == 5


def quick_run(spec: sweep.RunSpec) -> sweep.RunOutcome:
    """Stands for a run that finishes at once."""
    return sweep.RunOutcome(spec, sweep.OK, None, 0.0, {"cybercars": {}})


@pytest.mark.slow
def test_a_pool_longer_than_its_workers_last_runs_to_the_end(scenario: Path,
                                                            tmp_path: Path) -> None:
    """56 runs on 2 workers that each do at most 25: the pool is replaced after 50 runs,
    and the last 6 run. (With Python 3.11's max_tasks_per_child the pool hung there for
    ever: its replacement workers never started.)"""
    specs = sweep.plan_runs(scenario, list(range(1, 57)), [], tmp_path)
    assert len(specs) > 2 * MAX_TASKS_PER_CHILD
    outcomes: list[sweep.RunOutcome] = []
    runner = threading.Thread(target=sweep.ProcessPool(2, quick_run).run,
                              args=(specs, outcomes.append), daemon=True)
    runner.start()
    runner.join(timeout=240.0)
    assert not runner.is_alive(), f"the pool hung after {len(outcomes)} runs"
    assert sorted(o.spec.seed for o in outcomes) == list(range(1, 57))
    assert all(o.status == sweep.OK for o in outcomes)


def test_a_run_of_other_code_is_not_taken_for_done(scenario: Path, tmp_path: Path) -> None:
    """A complete summary.json whose `inputs` say another cosim made it (another
    `code_sha256`) is run again on resume; with this code's, it is done."""
    from cosim.fingerprint import code_sha256

    (spec,) = sweep.plan_runs(scenario, [1], [], tmp_path)
    assert spec.inputs_sha256 is not None
    spec.run_dir.mkdir(parents=True)
    inputs = json.loads(json.dumps(_inputs_of(spec)))
    assert inputs["code_sha256"] == code_sha256()
    (spec.run_dir / "summary.json").write_text(json.dumps({"complete": True,
                                                            "inputs": inputs}))
    assert sweep.already_done(spec) is not None
    inputs["code_sha256"] = "0" * 64
    (spec.run_dir / "summary.json").write_text(json.dumps({"complete": True,
                                                            "inputs": inputs}))
    assert sweep.already_done(spec) is None


def _inputs_of(spec: sweep.RunSpec) -> dict[str, Any]:
    from cosim.fingerprint import input_fingerprint
    from cosim.scenario import load_scenario

    return input_fingerprint(load_scenario(spec.scenario, spec.overrides))


def test_an_interval_is_cut_to_what_its_metric_can_be() -> None:
    from cosim.sweep.outputs import interval

    # an error of 5 cm +- 15 cm cannot go below 0; a fraction of 0.9 +- 0.3 not above 1
    assert interval("localisation.position_rmse_m", 0.05, 0.15) == pytest.approx(
        (0.0, 0.2, True))
    assert interval("completed", 0.9, 0.3) == pytest.approx((0.6, 1.0, True))
    assert interval("safety.min_ttc_s", 2.0, 0.5) == pytest.approx((1.5, 2.5, False))


def test_the_summary_lists_the_outcomes_first_and_not_the_inputs() -> None:
    from cosim.sweep.outputs import summarised

    metrics = sorted(["distance_m", "depart_time_s", "safety.min_distance_pedestrian_m",
                      "completed", "sumo.max_persons", "path_length_m", "collisions",
                      "safety.collisions"])
    assert summarised(metrics) == ["completed", "safety.collisions",
                                   "safety.min_distance_pedestrian_m", "distance_m"]


def test_a_cybercar_still_driving_at_the_end_is_told_apart_from_a_failure(
        pool_sweep: Swept) -> None:
    text = pool_sweep.summary_md
    unfinished = [line for line in text.splitlines() if "did not arrive" in line
                  or "still driving" in line]
    summaries = [json.loads(p.read_text())
                 for p in sorted(pool_sweep.out.glob("runs/*/seed-*/summary.json"))]
    expected = sum(not c["completed"] for s in summaries for c in s["cybercars"].values())
    assert len(unfinished) == expected
    for line in unfinished:
        if "still driving" in line:
            assert "not a failure" in line
    rows = [line.split("|")[1].strip() for line in text.splitlines()
            if line.startswith("| ") and not line.startswith("| metric")]
    assert rows[0] == "completed"
    assert "depart_time_s" not in rows and "sumo.max_persons" not in rows
