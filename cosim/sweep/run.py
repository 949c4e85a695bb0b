"""A whole sweep: validate, run what is not done yet, write the outputs."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cosim.errors import InputError
from cosim.interrupts import Interrupted, Stops, handling_stops
from cosim.locks import DirectoryLock
from cosim.paths import check_output_dir
from cosim.sweep.executors import executor_for
from cosim.sweep.outputs import write_outputs, write_variants
from cosim.sweep.plan import RunSpec, plan_runs
from cosim.sweep.worker import (
    FAILED,
    INTERRUPTED,
    NOT_RUN,
    RunOutcome,
    already_done,
    unfinished_outcome,
)

ProgressCallback = Callable[[RunOutcome, int, int], None]
"""Called after each run with (its outcome, runs finished, runs in all)."""


@dataclass
class SweepResult:
    """What a sweep did and where its outputs are."""

    scenario: Path
    seeds: list[int]
    sets: list[tuple[str, list[Any]]]
    outcomes: list[RunOutcome]
    """One per run, in plan order (variant, then seed)."""
    out_dir: Path
    results_csv: Path
    summary_md: Path
    plots: list[Path]
    wall_time_s: float
    notes: list[str] = field(default_factory=list)
    interrupted: str | None = None
    """The signal that stopped the sweep (``SIGINT``, ``SIGTERM``), None if none did."""

    def count(self, status: str) -> int:
        """Runs with this status."""
        return sum(o.status == status for o in self.outcomes)

    @property
    def failed(self) -> list[RunOutcome]:
        """The failed runs."""
        return [o for o in self.outcomes if o.status == FAILED]

    @property
    def unfinished(self) -> list[RunOutcome]:
        """The runs not finished: interrupted part-way, or never started."""
        return [o for o in self.outcomes if o.status in (INTERRUPTED, NOT_RUN)]

    @property
    def variants(self) -> int:
        """Number of variants."""
        return len({o.spec.variant for o in self.outcomes})


def run_sweep(scenario_path: str | Path, seeds: Sequence[int],
              sets: Sequence[tuple[str, Sequence[Any]]], out_dir: str | Path,
              workers: int = 2, scheduler: str | None = None,
              progress: ProgressCallback | None = None,
              stop_at_s: float | None = None) -> SweepResult:
    """Validate, run (skipping complete runs) and summarise a sweep.

    Args:
        scenario_path: the scenario file.
        seeds: the seeds.
        sets: (dotted field path, values) per swept field, as `parse_sets` returns them.
        out_dir: where runs/, results.csv, summary.md and plots/ go.
        workers: processes of the local pool (ignored with `scheduler`).
        scheduler: address of a Dask scheduler (``tcp://HOST:PORT``): run there instead.
        progress: called after each run (see `ProgressCallback`).
        stop_at_s: stop every run at this time [s] (``--duration``; the scenario's
            ``stop_at_s``); None: as the scenario says.

    Ctrl-C (SIGINT) or SIGTERM while the runs run stops the sweep: the runs not started
    are cancelled, those under way stop as `cosim run` does (their summary.json says
    ``complete: false``), and results.csv and summary.md are written for what finished,
    the rest marked `INTERRUPTED` or `NOT_RUN` (`SweepResult.interrupted` names the
    signal). Running the same sweep again completes it.

    Raises:
        InputError: bad scenario, seeds, --set, --duration, --workers, --scheduler or
            --out; nothing has been run then.
        RunError: the Dask cluster cannot be used.
        Interrupted: a signal came before the sweep took its directory (nothing written).
    """
    start = time.perf_counter()
    with handling_stops() as stops:
        stops.phase = "planning the sweep"
        if workers < 1:
            raise InputError(f"expected at least 1 worker, got {workers}", field="--workers")
        out = check_output_dir(Path(out_dir), "--out").resolve()
        specs = plan_runs(scenario_path, seeds, sets, out, stop_at_s)
        with stops.deferred(), DirectoryLock(out, "--out"):
            return _sweep(specs, out, sets, workers, scheduler, progress, start, stops)


def _sweep(specs: list[RunSpec], out: Path, sets: Sequence[tuple[str, Sequence[Any]]],
           workers: int, scheduler: str | None, progress: ProgressCallback | None,
           start: float, stops: Stops) -> SweepResult:
    """The sweep, its directory locked (signals deferred but while the runs run)."""
    try:
        write_variants(specs)
    except OSError as exc:
        raise InputError(f"cannot create {out}: {exc.strerror or exc}", field="--out") from None
    outcomes: dict[RunSpec, RunOutcome] = {}

    def report(outcome: RunOutcome) -> None:
        outcomes[outcome.spec] = outcome
        if progress is not None:
            progress(outcome, len(outcomes), len(specs))

    pending = []
    for spec in specs:
        done = already_done(spec)
        if done is None:
            pending.append(spec)
        else:
            report(done)
    notes: list[str] = []
    since = time.time()
    stops.phase = "running"
    stopped_by = None
    try:
        with stops.interruptible():
            if pending:
                notes = executor_for(workers, scheduler).run(pending, report)
    except Interrupted as exc:
        stopped_by = exc.signal_name
    stopped_by = stops.signal or stopped_by
    if stopped_by is not None:
        for spec in specs:
            if spec not in outcomes:
                outcomes[spec] = unfinished_outcome(spec, stopped_by, since)
    stops.phase = "writing the outputs"
    in_order = [outcomes[spec] for spec in specs]
    scenario, swept = specs[0].scenario, sorted({s.seed for s in specs})
    plots = write_outputs(out, scenario, swept, sets, in_order)
    return SweepResult(
        scenario=scenario, seeds=swept, sets=[(key, list(values)) for key, values in sets],
        outcomes=in_order, out_dir=out, results_csv=out / "results.csv",
        summary_md=out / "summary.md", plots=plots, wall_time_s=time.perf_counter() - start,
        notes=notes, interrupted=stopped_by)
