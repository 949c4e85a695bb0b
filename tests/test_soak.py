"""Soak: two simulated hours with ten cybercars, without a crash and without a leak.

Slow (about 20 minutes on 2 cores): run with `pytest -m slow tests/test_soak.py`.
COSIM_SOAK_S shortens it (the memory is then compared at a sixth of the run). Resident memory
is read at 10 minutes and at the last step (the measuring of the results after the run
reads the records back and is not part of the loop).
"""

import os
from pathlib import Path

import pytest

from cosim.scenario import load_scenario
from cosim.simulation import Simulation
from tests.conftest import OLD_TOWN_NET

DURATION_S = float(os.environ.get("COSIM_SOAK_S", 7200.0))
EARLY_S = min(600.0, DURATION_S / 6.0)


def _rss_bytes() -> int:
    pages = int(Path("/proc/self/statm").read_text().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE")


@pytest.mark.slow
def test_ten_cybercars_for_two_hours_keep_their_memory(tmp_path: Path) -> None:
    cars = "\n".join(f"""\
  - id: loop{k}
    route:
      edges: [cloitre_Notre_Dame_S, cloitre_Notre_Dame_SE, cloitre_Notre_Dame_NE,
              cloitre_Notre_Dame_N]
      loop: true
    depart_s: {12 * k}
    cruise_speed_mps: 3.0""" for k in range(10))
    path = tmp_path / "soak.yaml"
    path.write_text(f"""\
name: soak
network: {OLD_TOWN_NET}
poles: {OLD_TOWN_NET.parent / "poles.geojson"}
duration_s: {DURATION_S}
demand: {{pedestrians_per_hour: 2000, vehicles_per_hour: 300, bicycles_per_hour: 60}}
cybercars:
{cars}
""")
    memory: dict[str, int] = {}

    def watch(sim_s: float, total_s: float) -> None:
        if "early" not in memory and sim_s >= EARLY_S:
            memory["early"] = _rss_bytes()
        if sim_s >= total_s - 1e-9:  # the last step, before the results are measured
            memory["end"] = _rss_bytes()

    summary = Simulation(load_scenario(path), tmp_path / "run", source=path,
                         progress=watch).run()
    assert summary["complete"] is True
    assert summary["sim_time_s"] == pytest.approx(DURATION_S)
    assert all(m["distance_m"] > 0.0 for m in summary["cybercars"].values())
    print(f"\nsoak: {DURATION_S:g} s simulated; resident memory {memory['early'] / 2**20:.1f} MiB "
          f"at {EARLY_S:g} s, {memory['end'] / 2**20:.1f} MiB at the end "
          f"({100.0 * (memory['end'] / memory['early'] - 1.0):+.1f} %)")
    assert memory["end"] <= 1.10 * memory["early"], memory
