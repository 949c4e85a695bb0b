"""Ctrl-C and SIGTERM stop a run cleanly: what was recorded is kept, and marked incomplete."""

import json
import signal
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from tests.stepping import long_scenario, start_run, wait_until_stepping


def _scenario(tmp_path: Path) -> Path:
    return long_scenario(tmp_path)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_stops_the_run_and_keeps_what_was_recorded(tmp_path: Path,
                                                            sig: signal.Signals) -> None:
    run_dir = tmp_path / "run"
    process = start_run(_scenario(tmp_path), "--out", str(run_dir))
    try:
        stepped_s = wait_until_stepping(process, past_s=5.0)  # the cybercar left at 1 s
    except AssertionError:
        process.kill()
        process.communicate()
        raise
    process.send_signal(sig)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130, err
    assert err.count("\n") == 1
    assert f"interrupted by {sig.name} at t = " in err
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["complete"] is False
    assert summary["reason"].startswith(f"interrupted by {sig.name} at t = ")
    assert stepped_s <= summary["sim_time_s"] < 3000.0
    # every output was written out whole, under its final name
    assert not list(run_dir.glob("*.tmp"))
    rows = pq.read_table(run_dir / "trajectories.parquet")
    assert rows.num_rows > 0
    assert max(rows["t"].to_pylist()) <= summary["sim_time_s"] + 1e-9
    assert summary["cybercars"]["loop"]["distance_m"] > 0.0
