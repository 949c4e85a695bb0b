"""Background demand: random origin-destination trips per mode, made by SUMO's own tools.

Each mode (pedestrians, cars, bicycles) gets trips from SUMO's `randomTrips.py`, with a seed
derived from the scenario seed, departures spread at random over the run, and `--validate`
so that every vehicle trip is routable (routing is done by duarouter). Pedestrian walks are
routed by SUMO at departure. The files go into the run directory; the generation-date
header that SUMO's tools write is removed so that the same seed gives the same bytes.
"""

from __future__ import annotations

import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import sumo

from cosim.errors import InputError
from cosim.paths import private_directory, sumo_safe_path
from cosim.results.writer import write_text
from cosim.scenario import DemandSpec
from cosim.world.sumo_tools import run_tool

_HEADER = re.compile(r"<!-- generated on .*?-->\s*", re.DOTALL)


@dataclass(frozen=True, slots=True)
class _Mode:
    key: str
    field: str
    prefix: str
    args: tuple[str, ...]
    min_distance_m: float


_MODES = (
    _Mode("pedestrians", "pedestrians_per_hour", "ped",
          ("--pedestrians", "--random-departpos", "--random-arrivalpos"), 60.0),
    _Mode("vehicles", "vehicles_per_hour", "car",
          ("--vehicle-class", "passenger", "--validate", "--fringe-factor", "4"), 150.0),
    _Mode("bicycles", "bicycles_per_hour", "bike",
          ("--vehicle-class", "bicycle", "--validate"), 100.0),
)


def sumo_environment() -> dict[str, str]:
    """Environment for SUMO's tools: SUMO_HOME of the installed SUMO release."""
    env = dict(os.environ)
    env["SUMO_HOME"] = str(sumo.SUMO_HOME)
    return env


def _mode_seed(seed: int, index: int) -> int:
    state = np.random.SeedSequence(seed, spawn_key=(0xDE, index)).generate_state(1)
    return int(state[0] & 0x7FFFFFFF)


def generate_demand(demand: DemandSpec, net_file: Path, duration_s: float, seed: int,
                    out_dir: Path, source: Path | None = None) -> list[Path]:
    """Write the trip files of each mode with a non-zero rate into `out_dir`.

    The trips depart over [0, `duration_s`): the scenario's whole duration, also when the
    run stops earlier (`Scenario.stop_at_s`), so that a shortened run is the beginning of
    the full one.

    Returns:
        The generated route files, then the scenario's own route files.

    Raises:
        InputError: when the network cannot carry a requested mode.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    files: list[Path] = []
    for index, mode in enumerate(_MODES):
        rate = float(getattr(demand, mode.field))
        if rate <= 0.0:
            continue
        out = out_dir / f"{mode.key}.rou.xml"
        with private_directory("cosim-demand-") as work:
            trips = work / out.name
            net = sumo_safe_path(net_file, work, f"net-{net_file.name}")
            _random_trips(net, trips, mode, rate, duration_s, _mode_seed(seed, index), source)
            text = _HEADER.sub("", trips.read_text(encoding="utf-8"), count=1)
        write_text(out, text)
        files.append(out)
    return [*files, *demand.route_files]


def _random_trips(net_file: Path, out: Path, mode: _Mode, rate: float, duration_s: float,
                  seed: int, source: Path | None) -> None:
    """Run SUMO's randomTrips.py for one mode, in the directory of `out`."""
    tool = Path(sumo.SUMO_HOME) / "tools" / "randomTrips.py"
    cmd = [
        sys.executable, str(tool), "--net-file", str(net_file), "--output-trip-file", str(out),
        "--seed", str(seed), "--begin", "0", "--end", repr(float(duration_s)),
        "--insertion-rate", repr(rate), "--random-depart", "--prefix", mode.prefix,
        "--min-distance", repr(mode.min_distance_m), *mode.args,
    ]
    done = run_tool(cmd, cwd=out.parent, env=sumo_environment())
    if done.returncode != 0 or not out.is_file():
        lines = [ln for ln in (done.stderr + done.stdout).splitlines() if ln.strip()]
        reason = lines[-1] if lines else f"exit code {done.returncode}"
        raise InputError(f"cannot generate {mode.key} on this network: {reason}",
                         source=source, field=f"demand.{mode.field}")
