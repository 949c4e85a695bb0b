"""Monte Carlo consistency of the pose filter on a test track with poles (no SUMO).

30 seeded runs of 120 s round the loop of the tiny network (poles every 30 m). For a
consistent filter the NEES of (x, y, heading) averaged over a run and then over the N runs
lies within the two-sided 95 % bounds [chi2(0.025, 3N)/N, chi2(0.975, 3N)/N], and so does
the NIS of the pole updates (2 degrees of freedom).
"""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import chi2

from cosim.metrics.localisation import nees, pose_errors
from cosim.scenario import CybercarSpec
from cosim.track import TrackRun, drive
from tests.conftest import TINY_NET

RUNS = 30
LOOP = {"edges": ["n2p", "p2q", "q2r", "r2n"], "loop": True}
POLES = TINY_NET.parent / "poles.geojson"

pytestmark = pytest.mark.slow  # 30 Monte Carlo runs: run by .ci/run after the default suite


def spec(mode: str = "ekf") -> CybercarSpec:
    return CybercarSpec.model_validate({"id": "cc", "route": LOOP, "cruise_speed_mps": 4.0,
                                        "localisation": {"mode": mode}})


@pytest.fixture(scope="module")
def monte_carlo() -> list[TrackRun]:
    return [drive(spec(), Path(TINY_NET), POLES, 120.0, 1000 + seed) for seed in range(RUNS)]


def test_run_averaged_nees_is_within_the_chi2_bounds(monte_carlo: list[TrackRun]) -> None:
    per_run = [np.nanmean(nees(run.trajectory)) for run in monte_carlo]
    lo, hi = chi2.ppf(0.025, 3 * RUNS) / RUNS, chi2.ppf(0.975, 3 * RUNS) / RUNS
    assert (lo, hi) == pytest.approx((2.19, 3.94), abs=0.01)
    assert lo <= np.mean(per_run) <= hi


def test_no_run_diverges(monte_carlo: list[TrackRun]) -> None:
    """Every run ends where it should, or its integrity monitor stopped it while its error
    was within its own 3-sigma bound (one of the 30 runs: a 3-sigma placement error that
    its first pole updates left it overconfident about, found out at a corner)."""
    stopped = 0
    for run in monte_carlo:
        ex, ey, eh = pose_errors(run.trajectory)
        error = np.hypot(ex, ey)
        assert error.max() < 1.0
        assert np.degrees(np.abs(eh)).max() < 3.0
        end = run.trajectory.slice(run.trajectory.num_rows - 1).to_pylist()[0]
        if end["speed"] == 0.0 and not run.completed and error[-1] >= 0.1:
            stopped += 1
            assert error[-1] < 3.0 * math.sqrt(max(end["var_x"], end["var_y"]))
            continue
        assert error[-1] < 0.1  # it ends where it should
        assert np.degrees(abs(eh[-1])) < 0.5
    assert stopped <= 1


def test_run_averaged_nis_of_pole_updates_is_within_the_chi2_bounds(
        monte_carlo: list[TrackRun]) -> None:
    per_run = [np.mean([o.nis for o in run.observations if o.nis is not None])
               for run in monte_carlo]
    updates = sum(sum(o.nis is not None for o in run.observations) for run in monte_carlo)
    assert updates > 100 * RUNS
    lo, hi = chi2.ppf(0.025, 2 * RUNS) / RUNS, chi2.ppf(0.975, 2 * RUNS) / RUNS
    assert lo <= np.mean(per_run) <= hi


def test_nearly_every_detection_near_a_pole_is_matched(monte_carlo: list[TrackRun]) -> None:
    verdicts = [o.match.verdict.value for run in monte_carlo for o in run.observations]
    assert verdicts.count("matched") / len(verdicts) > 0.98


@pytest.mark.parametrize(("mode", "worse_than_ekf"), [("gps_odometry", 4.0), ("odometry", 4.0)])
def test_without_poles_the_estimate_is_far_worse(monte_carlo: list[TrackRun], mode: str,
                                                 worse_than_ekf: float) -> None:
    def rmse(run: TrackRun) -> float:
        ex, ey, _ = pose_errors(run.trajectory)
        return float(np.sqrt(np.nanmean(ex**2 + ey**2)))

    ekf = np.mean([rmse(run) for run in monte_carlo[:5]])
    other = np.mean([rmse(drive(spec(mode), Path(TINY_NET), POLES, 120.0, 1000 + seed))
                     for seed in range(5)])
    assert other > worse_than_ekf * ekf
