"""One writer per output directory, nothing written outside it, and no sweep worker that
outlives its sweep."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from cosim.cli import main
from cosim.errors import InputError
from cosim.locks import LOCK_NAME, DirectoryLock
from tests.stepping import long_scenario, start_run, wait_until_stepping


def _scenario(tmp_path: Path, duration_s: float = 3000.0, name: str = "long") -> Path:
    return long_scenario(tmp_path, duration_s, name)


def _cosim(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cosim.cli", *args], capture_output=True,
                          text=True, timeout=300)


def _main(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str]:
    """`cosim ARGS` in this process: (exit code, stderr)."""
    code = main(list(args))
    return code, capsys.readouterr().err


@pytest.mark.slow
def test_of_two_runs_into_one_directory_one_is_refused_and_the_other_is_as_if_alone(
        tmp_path: Path) -> None:
    """Two runs started into one directory: the second is refused, and the first ends
    complete with the very records of the same run made alone elsewhere."""
    scenario = _scenario(tmp_path, 300.0, "medium")
    shared = tmp_path / "shared"
    first = start_run(scenario, "--out", str(shared))
    try:
        wait_until_stepping(first)
        second = _cosim("run", str(_scenario(tmp_path, 5.0, "short")), "--out", str(shared))
    finally:
        _, err = first.communicate(timeout=300)
    assert second.returncode == 2 and "being written by another cosim" in second.stderr
    assert first.returncode == 0, err
    alone = _cosim("run", str(scenario), "--out", str(tmp_path / "alone"), "--quiet")
    assert alone.returncode == 0, alone.stderr
    for name in ("trajectories.parquet", "neighbours.parquet", "events.jsonl",
                 "conflicts.jsonl", "map.png", "safety.png"):
        assert (shared / name).read_bytes() == (tmp_path / "alone" / name).read_bytes(), name
    summaries = [json.loads((d / "summary.json").read_text())
                 for d in (shared, tmp_path / "alone")]
    for summary in summaries:  # all but the two machine-dependent fields
        for field in ("wall_time_s", "real_time_factor"):
            del summary[field]
    assert summaries[0] == summaries[1] and summaries[0]["complete"] is True


@pytest.mark.slow
def test_a_second_run_into_a_directory_in_use_is_refused_naming_the_writer(
        tmp_path: Path) -> None:
    """While one run writes D, a second `cosim run --out D` is refused in one line with
    exit 2, naming the first one's pid, and writes nothing; the first goes on to its end;
    once it has ended, D can be written again."""
    run_dir = tmp_path / "run"
    first = start_run(_scenario(tmp_path), "--out", str(run_dir))
    try:
        wait_until_stepping(first, past_s=2.0)
        before = sorted(p.name for p in run_dir.iterdir())
        second = _cosim("run", str(_scenario(tmp_path, 5.0, "short")), "--out", str(run_dir))
        after = sorted(p.name for p in run_dir.iterdir())
    finally:
        first.send_signal(signal.SIGINT)
        _, err = first.communicate(timeout=120)
    assert second.returncode == 2, second.stderr
    assert second.stderr.count("\n") == 1 and "Traceback" not in second.stderr
    assert f"being written by another cosim (pid {first.pid})" in second.stderr
    assert after == before  # the second run wrote nothing
    assert first.returncode == 130, err
    assert json.loads((run_dir / "summary.json").read_text())["scenario"] == "long"
    third = _cosim("run", str(_scenario(tmp_path, 5.0, "short")), "--out", str(run_dir),
                   "--quiet")
    assert third.returncode == 0, third.stderr
    assert json.loads((run_dir / "summary.json").read_text())["scenario"] == "short"


def test_the_lock_file_of_a_dead_writer_is_taken_over(tmp_path: Path) -> None:
    """A lock file left by a killed run (its pid written, nobody holding it) does not
    stand in the way: the operating system released the lock with the process."""
    (tmp_path / LOCK_NAME).write_text("999999\n")
    with DirectoryLock(tmp_path):
        assert (tmp_path / LOCK_NAME).read_text() == f"{os.getpid()}\n"
    with DirectoryLock(tmp_path):  # released on leaving
        pass


def test_a_lock_file_planted_as_a_symlink_is_refused(tmp_path: Path) -> None:
    """The lock file is never opened through a symlink (which could point anywhere)."""
    victim = tmp_path / "victim"
    victim.write_text("keep\n")
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / LOCK_NAME).symlink_to(victim)
    with pytest.raises(InputError, match="cannot be opened as a lock file"):
        DirectoryLock(run_dir).acquire()
    assert victim.read_text() == "keep\n"


def test_a_second_sweep_into_a_directory_in_use_is_refused(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sweep"
    with DirectoryLock(out):  # flock: another open of the file conflicts, even in-process
        code, err = _main(capsys, "sweep", str(_scenario(tmp_path, 5.0, "short")),
                          "--seeds", "1", "--out", str(out))
    assert code == 2, err
    assert f"(pid {os.getpid()})" in err and err.count("\n") == 1
    assert not (out / "runs").exists()


@pytest.mark.slow
def test_the_workers_of_a_killed_sweep_do_not_outlive_it(tmp_path: Path) -> None:
    """kill -9 of a sweep with two workers running: both workers end within seconds
    (each asked the kernel to be killed when its parent dies), instead of going on with
    the queued runs into the sweep's directory."""
    sweep = subprocess.Popen([sys.executable, "-m", "cosim.cli", "sweep",
                              str(_scenario(tmp_path)), "--seeds", "1-4", "--workers", "2",
                              "--out", str(tmp_path / "sweep")],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    parent = psutil.Process(sweep.pid)
    deadline = time.monotonic() + 120.0
    workers: list[psutil.Process] = []
    while time.monotonic() < deadline:
        workers = [p for p in parent.children(recursive=True)
                   if "spawn_main" in " ".join(p.cmdline())]
        runs = list((tmp_path / "sweep" / "runs").glob("*/seed-*/.trajectories.parquet.*.tmp"))
        if len(workers) == 2 and len(runs) == 2:  # both are running a run
            break
        with contextlib.suppress(psutil.TimeoutExpired):  # wait a little on the sweep
            parent.wait(timeout=0.5)
            raise AssertionError("the sweep ended before its workers were running")
    assert len(workers) == 2, "the sweep did not start its two workers in 120 s"
    sweep.kill()
    sweep.wait()
    _, alive = psutil.wait_procs(workers, timeout=30.0)
    alive = [p for p in alive if _running(p)]  # a zombie has ended, its parent gone
    for process in alive:
        process.kill()
    assert not alive, f"{len(alive)} worker(s) still running 30 s after the sweep died"


def _running(process: psutil.Process) -> bool:
    try:
        return process.status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


OUTPUTS = ("scenario.json", "summary.json", "trajectories.parquet", "neighbours.parquet",
           "paths.parquet", "poles.parquet", "events.jsonl", "conflicts.jsonl", "sumo.log",
           "map.png", "localisation.png", "safety.png", "demand")


def test_symlinks_planted_at_every_output_name_are_replaced_not_written_through(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A symlink at the name of each output (and of the demand directory), pointing outside
    `--out`: the run writes its outputs as files of their own in `--out`, and what the
    links point to is left as it was."""
    victims = tmp_path / "victims"
    victims.mkdir()
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    for name in OUTPUTS:
        target = victims / name
        if name == "demand":
            target.mkdir()
        else:
            target.write_text("keep\n")
        (run_dir / name).symlink_to(target)
    code, err = _main(capsys, "run", str(_scenario(tmp_path, 5.0, "short")), "--out",
                      str(run_dir), "--quiet")
    assert code == 0, err
    for name in OUTPUTS:
        assert not (run_dir / name).is_symlink(), name
    assert (run_dir / "demand").is_dir() and list((run_dir / "demand").glob("*.rou.xml"))
    assert sorted(p.name for p in victims.iterdir()) == sorted(OUTPUTS)
    assert list((victims / "demand").iterdir()) == []
    for name in OUTPUTS:
        if name != "demand":
            assert (victims / name).read_text() == "keep\n", name
    assert json.loads((run_dir / "summary.json").read_text())["complete"] is True
    assert not list(run_dir.rglob("*.tmp"))


def test_a_rerun_leaves_no_output_of_the_earlier_run(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]
                                                     ) -> None:
    """Into a directory an earlier run (and `cosim report`) wrote: its outputs and the
    temporary files of a killed run are gone before the new run writes; a file of the
    user's own is left alone."""
    run_dir = tmp_path / "run"
    (run_dir / "demand").mkdir(parents=True)
    stale = [run_dir / "report.html", run_dir / "map.png", run_dir / ".events.jsonl.ab12.tmp",
             run_dir / "demand" / "buses.rou.xml"]
    for path in stale:
        path.write_text("old\n")
    (run_dir / "notes.txt").write_text("mine\n")
    code, err = _main(capsys, "run", str(_scenario(tmp_path, 5.0, "short")), "--out",
                      str(run_dir), "--quiet")
    assert code == 0, err
    assert not (run_dir / "report.html").exists()
    assert not (run_dir / ".events.jsonl.ab12.tmp").exists()
    assert not (run_dir / "demand" / "buses.rou.xml").exists()
    assert (run_dir / "map.png").read_bytes()[:4] == b"\x89PNG"  # the new run's
    assert (run_dir / "notes.txt").read_text() == "mine\n"
