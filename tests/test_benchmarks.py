"""Smoke runs of the benchmark scripts (short; the real runs are not part of the suite)."""

import json
import subprocess
import sys
from pathlib import Path

from tests.conftest import ROOT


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
