"""Why SUMO's step is slower inside the co-simulation than in a plain loop.

`step_profile.py` measures SUMO's step inside the co-simulation at about twice SUMO alone,
while `coupling.py` puts the coupling's own share at about 1.3. The difference can come
from the traffic (the co-simulation's cybercars stop, pedestrians queue round them and
are slowed or stepped aside by the reaction) or from what runs between the steps (the
co-simulation's Python evicting SUMO's data from the caches). This benchmark separates the
two by replaying a co-simulation's calls to SUMO exactly:

- ``cosim``: one full co-simulation, every libsumo call it makes recorded in order
  (arguments, and the results that show the traffic: departures, counts, collisions),
  SUMO's step timed;
- ``replay``: a fresh SUMO started with the same options and files, the recorded calls
  made again in the same order with nothing else between the steps: the same traffic,
  checked step by step against the recording;
- ``spin@F``, ``sleep@F``, ``churn@F``: the replay with, before the steps of every other
  block of `--block` steps, the fraction F of the time the co-simulation spent outside
  SUMO's step at that step, spent busy on a few bytes (a loop on the clock), idle
  (`time.sleep`), or streaming through a buffer (`--churn-mb`, default 64 MB, twice the
  last-level cache).

The machine's speed drifts by 20 to 30 % from one run to the next, more than the effect
looked for, so the gap's effect is measured within one run: each block with gaps against
the block without just before it (the first two steps of each block left out), the mean
ratio and its standard error over the measured window (first cybercar departure to the
end). Between runs, SUMO's step in ms (the co-simulation's, the replays' steps without a
gap, SUMO alone's whole loop as in `overhead.py`) says how the traffic and the coupling
compare, within that drift.

    python benchmarks/sumo_step.py [--scenario scenarios/rush_hour.yaml] [--duration 600]
        [--gaps spin@0.01,spin@0.03,spin@0.1,spin@1,sleep@1,churn@1] [--block 10]
        [--churn-mb 64] [--out benchmarks/sumo_step.json]
"""

from __future__ import annotations

import argparse
import itertools
import pickle
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from overhead import DEFAULT_SCENARIO, _child, machine, run_alone, valid, variant, write_json

CHECKED = {"getDepartedIDList", "getIDCount", "getCollisions"}
"""Calls whose results are recorded and compared in the replay: they show the traffic."""
FILE_OPTIONS = ("--net-file", "--route-files", "--additional-files")
GAPS = ("sleep", "spin", "churn")
DEFAULT_GAPS = "spin@0.01,spin@0.03,spin@0.1,spin@1,sleep@1,churn@1"
DOMAINS = {"vehicle", "person", "simulation", "edge", "lane", "route", "vehicletype",
           "poi", "polygon", "gui", "junction"}


class _Domain:
    """A libsumo domain (``vehicle``, ``person``, ...) whose calls are logged."""

    def __init__(self, recorder: _Recorder, name: str, real: Any) -> None:
        self._recorder, self._name, self._real = recorder, name, real

    def __getattr__(self, attr: str) -> Any:
        real = getattr(self._real, attr)
        if not callable(real):
            return real
        return self._recorder.logged(self._name, attr, real)


class _Recorder:
    """Stands in for the libsumo module in `SumoBridge`: every call is logged, each step is
    timed."""

    def __init__(self, api: Any, files: Path) -> None:
        self._api, self._files = api, files
        self.calls: list[tuple[str, str, tuple[Any, ...], dict[str, Any], Any]] = []
        self.step_s: list[float] = []
        self.start_args: list[str] = []

    def __getattr__(self, attr: str) -> Any:
        real = getattr(self._api, attr)
        if attr == "simulationStep":
            return self.simulation_step
        return _Domain(self, attr, real) if attr in DOMAINS else real

    def start(self, args: list[str]) -> Any:
        """Start SUMO, keeping a copy of its input files for the replay."""
        kept = list(args)
        for i, arg in enumerate(args[:-1]):
            if arg in FILE_OPTIONS:
                copies = []
                for k, path in enumerate(args[i + 1].split(",")):
                    target = self._files / f"{arg[2:]}-{k}-{Path(path).name}"
                    shutil.copyfile(Path(path).resolve(), target)
                    copies.append(str(target))
                kept[i + 1] = ",".join(copies)
            elif arg == "--log":
                kept[i + 1] = str(self._files / "replay-sumo.log")
        self.start_args = kept
        return self._api.start(args)

    def simulation_step(self, *args: Any) -> Any:
        a = time.perf_counter()
        result = self._api.simulationStep(*args)
        self.step_s.append(time.perf_counter() - a)
        self.calls.append(("", "simulationStep", args, {}, None))
        return result

    def logged(self, domain: str, name: str, real: Any) -> Any:
        def call(*args: Any, **kwargs: Any) -> Any:
            try:
                result = real(*args, **kwargs)
            except Exception as exc:
                self.calls.append((domain, name, args, kwargs, ("raised", type(exc).__name__)))
                raise
            seen = _seen(result) if name in CHECKED else None
            self.calls.append((domain, name, args, kwargs, seen))
            return result
        return call


def _seen(result: Any) -> Any:
    """A comparable form of a checked call's result."""
    if isinstance(result, (tuple, list)):
        return tuple(str(r) if not isinstance(r, str) else r for r in result)
    return result


def record(scenario_file: str, overrides: dict[str, Any], work: str) -> dict[str, Any]:
    """The co-simulation with its libsumo calls recorded (in a child process)."""
    import libsumo

    import cosim.world.sumo_bridge as sumo_bridge
    from cosim.scenario import load_scenario
    from cosim.simulation import Simulation

    files = Path(work)
    recorder = _Recorder(libsumo, files)
    original = sumo_bridge.SumoBridge.__init__

    def init(self: Any, gui: Any = None) -> None:
        original(self, gui)
        self.api = recorder

    sumo_bridge.SumoBridge.__init__ = init  # type: ignore[method-assign]
    scenario = load_scenario(scenario_file, overrides)
    start_s = min(c.depart_s for c in scenario.cybercars)
    ends: list[float] = []
    with tempfile.TemporaryDirectory(prefix="cosim-sumo-step-") as run_dir:
        sim = Simulation(scenario, Path(run_dir), source=Path(scenario_file),
                         progress=lambda _t, _d: ends.append(time.perf_counter()))
        sim.run()
    calls = recorder.calls
    with open(files / "calls.pickle", "wb") as f:
        pickle.dump({"start": recorder.start_args, "calls": calls}, f)
    h = scenario.step_length_s
    steps = recorder.step_s
    walls = [b - a for a, b in itertools.pairwise(ends)]
    return {"sumo_step_s": steps, "step_wall_s": walls, "first": round(start_s / h),
            "calls": len(calls)}


def replay(work: str, gap: str, gap_s: list[float], churn_mb: float, block: int
           ) -> dict[str, Any]:
    """The recorded calls made again on a fresh SUMO (in a child process), with `gap`
    ("sleep", "spin" or "churn"; "" for none) before the steps of every other block of
    `block` steps (the second, the fourth, ...)."""
    import libsumo
    import numpy as np

    with open(Path(work) / "calls.pickle", "rb") as f:
        log = pickle.load(f)
    buffer = np.ones(max(int(churn_mb * 2**20 / 8), 1)) if gap == "churn" else None
    libsumo.start(log["start"])
    step_s: list[float] = []
    mismatches = 0
    try:
        for domain, name, args, kwargs, seen in log["calls"]:
            if name == "simulationStep":
                k = len(step_s)
                if gap and (k // block) % 2 == 1 and k < len(gap_s):
                    _between(gap, gap_s[k], buffer)
                a = time.perf_counter()
                libsumo.simulationStep(*args)
                step_s.append(time.perf_counter() - a)
                continue
            real = getattr(getattr(libsumo, domain), name)
            try:
                result = real(*args, **kwargs)
                got = _seen(result) if name in CHECKED else None
            except Exception as exc:
                got = ("raised", type(exc).__name__)
            mismatches += got != seen
    finally:
        libsumo.close()
    return {"sumo_step_s": step_s, "mismatches": mismatches}


def _between(gap: str, seconds: float, buffer: Any) -> None:
    """Spend `seconds` between two steps as `gap` says."""
    if gap == "sleep":
        time.sleep(seconds)
        return
    end = time.perf_counter() + seconds
    if gap == "spin":
        while time.perf_counter() < end:
            pass
        return
    while time.perf_counter() < end:  # churn: stream through the buffer, in slices
        for k in range(0, buffer.size, 1 << 17):
            buffer[k:k + (1 << 17)] += 1.0
            if time.perf_counter() >= end:
                return


def _ms(step_s: list[float], first: int) -> float:
    window = step_s[first:]
    return 1e3 * sum(window) / len(window)


def gap_modes(text: str) -> list[tuple[str, float]]:
    """``spin@0.3,sleep@1`` as [("spin", 0.3), ("sleep", 1.0)].

    Raises:
        ValueError: an unknown gap or a fraction that is not a positive number.
    """
    modes = []
    for item in text.split(","):
        gap, _, fraction = item.strip().partition("@")
        if gap not in GAPS:
            raise ValueError(f"{item!r}: the gap is one of {', '.join(GAPS)}")
        try:
            f = float(fraction or "1")
        except ValueError:
            raise ValueError(f"{item!r}: the fraction after @ is a number") from None
        if not 0 < f < 100:
            raise ValueError(f"{item!r}: the fraction after @ is in (0, 100)")
        modes.append((gap, f))
    return modes


def paired(step_s: list[float], first: int, block: int) -> dict[str, float]:
    """SUMO's step in the blocks with a gap against the blocks without just before them:
    the mean of the ratios, its standard error, and the mean step of each kind [ms]."""
    ratios, plain, gapped = [], [], []
    skip = 2  # a block's first steps still feel the block before
    start = -(-first // (2 * block)) * 2 * block
    for b0 in range(start, len(step_s) - 2 * block + 1, 2 * block):
        without = step_s[b0 + skip:b0 + block]
        with_gap = step_s[b0 + block + skip:b0 + 2 * block]
        ratios.append(statistics.fmean(with_gap) / statistics.fmean(without))
        plain += without
        gapped += with_gap
    return {"ratio": statistics.fmean(ratios),
            "ratio_stderr": statistics.stdev(ratios) / len(ratios) ** 0.5,
            "pairs": len(ratios),
            "without_gap_ms": 1e3 * statistics.fmean(plain),
            "with_gap_ms": 1e3 * statistics.fmean(gapped)}


def measure(scenario_file: Path, overrides: dict[str, Any], gaps: list[tuple[str, float]],
            block: int, churn_mb: float, log: Any = print) -> dict[str, Any]:
    """Record one co-simulation, then SUMO alone, the plain replay and the replays with
    gaps, each in a fresh process."""
    with tempfile.TemporaryDirectory(prefix="cosim-replay-") as work:
        recorded = _child(record, str(scenario_file), overrides, work)
        first = recorded["first"]
        # before step k: from the end of step k-1 to the end of step k, less SUMO's step k
        walls, steps = recorded["step_wall_s"], recorded["sumo_step_s"]
        gap_s = [0.0, *(max(w - s, 0.0) for w, s in zip(walls, steps[1:], strict=False))]
        cosim_ms = _ms(steps, first)
        log(f"  co-simulation: SUMO's step {cosim_ms:.2f} ms, "
            f"{1e3 * statistics.fmean(gap_s[first:]):.2f} ms between steps, "
            f"{recorded['calls']:,} calls recorded")
        alone = _child(run_alone, str(scenario_file), overrides)
        plain = _child(replay, work, "", gap_s, churn_mb, block)
        log(f"  replay without gaps: SUMO's step {_ms(plain['sumo_step_s'], first):.2f} ms")
        modes: dict[str, Any] = {}
        mismatches = plain["mismatches"]
        for gap, f in gaps:
            run = _child(replay, work, gap, [f * g for g in gap_s], churn_mb, block)
            mismatches = max(mismatches, run["mismatches"])
            mode = f"{gap}@{f:g}"
            modes[mode] = paired(run["sumo_step_s"], first, block) | {
                "gap_ms": 1e3 * f * statistics.fmean(gap_s[first:])}
            m = modes[mode]
            log(f"  {mode:<10} {m['gap_ms']:6.2f} ms gaps: SUMO's step x{m['ratio']:.3f} "
                f"+- {m['ratio_stderr']:.3f} ({m['without_gap_ms']:.2f} -> "
                f"{m['with_gap_ms']:.2f} ms)")
    alone_ms = 1e3 * alone["window_wall_s"] / (alone["window_s"] / alone["step_s"])
    return {
        "window_s": alone["window_s"],
        "block_steps": block,
        "churn_mb": churn_mb,
        "gap_ms_per_step": 1e3 * statistics.fmean(gap_s[first:]),
        "sumo_step_ms": {"alone (whole loop)": alone_ms, "cosim": cosim_ms,
                         "replay": _ms(plain["sumo_step_s"], first)},
        "gaps": modes,
        "replay_mismatches": mismatches,
        "calls_recorded": recorded["calls"],
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=DEFAULT_SCENARIO)
    parser.add_argument("--duration", type=float, default=600.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--gaps", default=DEFAULT_GAPS,
                        help=f"the replays with a gap, GAP@FRACTION (default {DEFAULT_GAPS})")
    parser.add_argument("--block", type=int, default=10,
                        help="steps per block, blocks with and without gaps alternating")
    parser.add_argument("--churn-mb", type=float, default=64.0)
    parser.add_argument("--out", type=Path, help="write the result as JSON to this file")
    args = parser.parse_args(argv)
    if args.block < 3:
        parser.error("--block must be at least 3 steps")
    if not args.churn_mb > 0:
        parser.error("--churn-mb must be positive")
    try:
        gaps = gap_modes(args.gaps)
    except ValueError as exc:
        parser.error(f"--gaps: {exc}")
    overrides = variant(args.scenario, cybercars=None, pedestrians=1.0,
                        duration_s=args.duration, seed=args.seed)
    if not valid(args.scenario, overrides):
        return 2
    print(f"{args.scenario.name}: one recorded co-simulation ({args.duration:g} s), SUMO "
          f"alone, then {1 + len(gaps)} replays", flush=True)
    result = measure(args.scenario, overrides, gaps, args.block, args.churn_mb)
    ms = result["sumo_step_ms"]
    alone = ms["alone (whole loop)"]
    print("SUMO's step, ms: " + ", ".join(f"{k} {v:.2f} (x{v / alone:.2f})"
                                          for k, v in ms.items()))
    if result["replay_mismatches"]:
        print(f"warning: the replay's traffic differs from the recording "
              f"({result['replay_mismatches']} checked results)")
    if args.out is not None:
        write_json(args.out, result | {"machine": machine()})
    return 0


if __name__ == "__main__":
    sys.exit(main())
