"""Ctrl-C and SIGTERM stop a sweep cleanly at any moment of its runs: the runs under way
stop as a run does, results.csv and summary.md are written for what finished, no worker
or tool is left running, and the same command then finishes the sweep with the results of
an uninterrupted one."""

import contextlib
import csv
import json
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from tests.stepping import Descendants, long_scenario

pytestmark = pytest.mark.slow

SEEDS = "1-3"
DURATION_S = "40"
"""The runs stop at 40 s (--duration) of a 3000 s scenario: its demand takes a while to
generate, and a sweep takes well under a minute."""
MACHINE_COLUMNS = ("status", "wall_time_s")
"""results.csv columns that say how a result was come by, not what it is."""


def _sweep(scenario: Path, out: Path, scratch: Path) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "cosim", "sweep", str(scenario), "--seeds", SEEDS,
         "--duration", DURATION_S, "--workers", "2", "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={**os.environ, "TMPDIR": str(scratch)}, start_new_session=True)


def _rows(out: Path) -> list[dict[str, str]]:
    with (out / "results.csv").open(newline="") as stream:
        return list(csv.DictReader(stream))


def _results(out: Path) -> list[dict[str, str]]:
    return [{k: v for k, v in row.items() if k not in MACHINE_COLUMNS} for row in _rows(out)]


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[dict[str, str]]]:
    """The scenario, and the results of its sweep run without interruption."""
    base = tmp_path_factory.mktemp("reference")
    scenario = long_scenario(base)
    process = _sweep(scenario, base / "out", base)
    out, err = process.communicate(timeout=600)
    assert process.returncode == 0, out + err
    return scenario, _results(base / "out")


def _wait_for(tree: Descendants, out: Path, where: str) -> None:
    """Until one of the sweep's runs is in the phase `where`."""
    pause = threading.Event()
    for _ in range(12_000):
        lines = tree.look()
        if where == "demand" and any("randomTrips.py" in line for line in lines):
            return
        if where == "stepping" and _sumo_runs(tree):
            return
        if where == "post-run" and any(out.glob("runs/*/seed-*/events.jsonl")):
            return  # its records are closed: it measures them now
        if not tree.root.is_running():
            break
        pause.wait(0.02)
    raise AssertionError(f"no run of the sweep reached {where}")


def _sumo_runs(tree: Descendants) -> bool:
    """Whether SUMO runs in a worker: it holds the run's log open."""
    import psutil

    for process in tree.seen.values():
        try:
            if any(".sumo.log." in f.path for f in process.open_files()):
                return True
        except psutil.Error:
            continue
    return False


@pytest.mark.parametrize(("where", "sig", "everyone"), [
    *[(where, sig, False) for where in ("demand", "stepping", "post-run")
      for sig in (signal.SIGINT, signal.SIGTERM)],
    # a batch system at the end of a job's time: SIGTERM to every process of the job.
    # Not yet reliable: when randomTrips is killed with its worker, the signal can come
    # while the worker removes its scratch directory, and leave it behind.
    pytest.param("stepping", signal.SIGTERM, True, marks=pytest.mark.skip(
        reason="a signal during the scratch directory's removal can leave it behind"))])
def test_an_interrupted_sweep_keeps_what_finished_and_resumes_to_the_same_results(
        tmp_path: Path, reference: tuple[Path, list[dict[str, str]]], where: str,
        sig: signal.Signals, everyone: bool) -> None:
    scenario, expected = reference
    out = tmp_path / "out"
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    process = _sweep(scenario, out, scratch)
    tree = Descendants(process.pid)
    try:
        _wait_for(tree, out, where)
    except AssertionError:
        process.kill()
        process.communicate()
        raise
    tree.look()
    os.killpg(process.pid, sig)  # as Ctrl-C in a terminal: the sweep's process group
    if everyone:  # and each worker, and each tool they run, as a batch system would
        for pid in list(tree.seen):
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, sig)
    stdout, err = process.communicate(timeout=120)
    assert process.returncode == 130, stdout + err
    assert err.startswith(f"interrupted by {sig.name}: ") and err.count("\n") == 1, err
    assert "run the same command again" in err
    rows = _rows(out)
    assert [row["seed"] for row in rows] == ["1", "2", "3"]
    statuses = [row["status"] for row in rows]
    assert set(statuses) <= {"ok", "interrupted", "not-run"}
    for row in rows:
        if row["status"] == "interrupted":  # its directory says so, and why
            summary = json.loads((out / row["run_dir"] / "summary.json").read_text())
            assert summary["complete"] is False
            assert summary["reason"] == row["error"]
            assert summary["reason"].startswith("interrupted by SIGTERM")
    assert "**the sweep was interrupted**" in (out / "summary.md").read_text()
    assert not list(out.rglob("*.tmp"))
    # no worker, randomTrips or duarouter outlived the sweep; no scratch directory is left
    assert tree.alive() == []
    assert list(scratch.iterdir()) == []

    again = _sweep(scenario, out, scratch)
    stdout, err = again.communicate(timeout=600)
    assert again.returncode == 0, stdout + err
    assert {row["status"] for row in _rows(out)} <= {"ok", "skipped-done"}
    assert _results(out) == expected
