"""Ctrl-C and SIGTERM stop a run cleanly at any moment: what was recorded is kept, and
marked incomplete with the phase and the reason; nothing is left running or lying about."""

import json
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from cosim.interrupts import Interrupted, handling_stops
from cosim.results.writer import read_jsonl
from cosim.world.sumo_tools import run_tool
from tests.stepping import (
    Descendants,
    long_scenario,
    start_run,
    wait_for_text,
    wait_until_stepping,
)

PHASES = {
    "demand": ("generating demand", {"generating demand"}),
    "stepping": (None, {"running"}),
    "post-run": ("measuring safety", {"measuring safety", "drawing the plots"}),
}
"""Where the run is signalled: (the progress bar's text to wait for, the phases its
summary.json may then name)."""
DEFAULT_SET = {("demand", signal.SIGTERM), ("stepping", signal.SIGINT)}


def _records_are_whole(run_dir: Path) -> None:
    assert not [p.name for p in run_dir.rglob("*.tmp")]
    for name in ("trajectories.parquet", "neighbours.parquet", "paths.parquet",
                 "poles.parquet"):
        pq.read_table(run_dir / name)
    read_jsonl(run_dir / "events.jsonl")
    read_jsonl(run_dir / "conflicts.jsonl")


@pytest.mark.parametrize(("where", "sig"), [
    pytest.param(where, sig, id=f"{where}-{sig.name}",
                 # two in the default suite, the four others in CI's slow set
                 marks=() if (where, sig) in DEFAULT_SET else pytest.mark.slow)
    for where in PHASES for sig in (signal.SIGINT, signal.SIGTERM)])
def test_a_signal_in_any_phase_ends_the_run_with_an_incomplete_summary(
        tmp_path: Path, where: str, sig: signal.Signals) -> None:
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    run_dir = tmp_path / "run"
    text, phases = PHASES[where]
    scenario = long_scenario(tmp_path, duration_s=60.0 if where == "post-run" else 3000.0)
    process = start_run(scenario, "--out", str(run_dir), env={"TMPDIR": str(scratch)})
    tree = Descendants(process.pid)
    try:
        if where == "stepping":
            wait_until_stepping(process, past_s=5.0)  # the cybercar left at 1 s
        else:
            wait_for_text(process, text)
        if where == "demand":
            tree.wait_for("randomTrips.py")
    except AssertionError:
        process.kill()
        process.communicate()
        raise
    tree.look()
    process.send_signal(sig)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130, err
    assert err.count("\n") == 1, err
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["complete"] is False
    assert summary["phase"] in phases
    assert summary["reason"].startswith(f"interrupted by {sig.name} ")
    assert summary["reason"] in err
    if where == "stepping":
        assert summary["reason"].startswith(f"interrupted by {sig.name} at t = ")
        assert 5.0 <= summary["sim_time_s"] < 3000.0
        assert summary["cybercars"]["loop"]["distance_m"] > 0.0
    elif where == "demand":
        assert summary["reason"].endswith("before the first step")
        assert summary["sim_time_s"] == 0.0
        assert summary["cybercars"]["loop"]["stop_reason"] == "not departed"
    else:
        assert "after the last step" in summary["reason"]
        assert summary["sim_time_s"] == 60.0
        if summary["phase"] == "measuring safety":  # the plots are what is left out
            assert not list(run_dir.glob("*.png"))
    _records_are_whole(run_dir)
    rows = pq.read_table(run_dir / "trajectories.parquet")
    assert max(rows["t"].to_pylist(), default=0.0) <= summary["sim_time_s"] + 1e-9
    # randomTrips and duarouter ended with the run; its scratch directories are gone
    assert tree.alive() == []
    assert list(scratch.iterdir()) == []


def test_a_signal_while_the_command_starts_ends_it_in_one_line(tmp_path: Path) -> None:
    """Before the run takes its directory (the command's imports, the preparation of the
    run) a signal ends the command with nothing written."""
    run_dir = tmp_path / "run"
    process = subprocess.Popen(
        [sys.executable, "-m", "cosim", "run", str(long_scenario(tmp_path)), "--out",
         str(run_dir)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    status = Path(f"/proc/{process.pid}/status")
    sigterm_bit = 1 << (signal.SIGTERM - 1)
    pause = threading.Event()
    while process.poll() is None:  # until cosim handles SIGTERM (SigCgt, the caught mask)
        caught = next(line for line in status.read_text().splitlines()
                      if line.startswith("SigCgt:"))
        if int(caught.split()[1], 16) & sigterm_bit:
            break
        pause.wait(0.005)
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert err.startswith("interrupted by SIGTERM") and err.count("\n") == 1, err
    assert not run_dir.exists()


def test_inside_a_deferred_block_a_signal_is_only_recorded() -> None:
    with handling_stops() as stops, stops.deferred():
        stops.phase = "running"
        os.kill(os.getpid(), signal.SIGINT)
        assert stops.signal == "SIGINT"
        assert stops.signal_phase == "running"
        stops.phase = "measuring safety"
        with pytest.raises(Interrupted) as raised, stops.interruptible():
            pass  # a stop asked for before the long wait is raised on entering it
    assert str(raised.value) == "interrupted by SIGINT while running"


def test_outside_a_deferred_block_a_signal_raises_there_and_a_second_one_at_once() -> None:
    with handling_stops() as stops:
        stops.phase = "generating demand"
        with pytest.raises(Interrupted) as raised:
            _signal_and_wait(signal.SIGTERM)  # the handler raises in the wait
        assert raised.value.signal_name == "SIGTERM"
        assert raised.value.phase == "generating demand"
        with pytest.raises(KeyboardInterrupt), stops.deferred():
            _signal_and_wait(signal.SIGINT)
    # the handlers are those from before again
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL


def _signal_and_wait(sig: signal.Signals) -> None:
    """Send `sig` to this process, and wait (5 s at most) for its handler to raise."""
    os.kill(os.getpid(), sig)
    threading.Event().wait(5.0)


def test_an_interrupted_tool_is_killed_with_what_it_started(tmp_path: Path) -> None:
    """A SUMO tool is ended, with the processes it started (randomTrips starts
    duarouter), when its wait is interrupted."""
    pids = tmp_path / "pids"
    script = (
        "import subprocess, sys\n"
        "child = subprocess.Popen([sys.executable, '-c',\n"
        "                          'import threading; threading.Event().wait(600)'])\n"
        f"open({str(pids)!r}, 'w').write(str(child.pid))\n"
        "child.wait()\n")
    timer = threading.Thread(target=_signal_once_written, args=(pids,), daemon=True)
    with handling_stops():
        timer.start()
        with pytest.raises(Interrupted):
            run_tool([sys.executable, "-c", script], cwd=tmp_path)
    timer.join()
    stat = Path(f"/proc/{int(pids.read_text())}/stat")
    pause = threading.Event()
    for _ in range(500):  # SIGKILL takes effect in a moment, not at once
        if not _runs(stat):
            break
        pause.wait(0.01)
    assert not _runs(stat)


def _runs(stat: Path) -> bool:
    """Whether the process of /proc/PID/stat runs (exists and is not a zombie)."""
    try:
        return not stat.read_text().split(") ")[1].startswith("Z")
    except FileNotFoundError:
        return False


def _signal_once_written(path: Path) -> None:
    pause = threading.Event()
    while not (path.exists() and path.read_text()):
        pause.wait(0.01)
    os.kill(os.getpid(), signal.SIGINT)
