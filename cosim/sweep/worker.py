"""One run of a sweep, in the process that runs it (a local worker or a Dask worker).

libsumo allows one simulation per process: `execute` holds a process-wide lock, so that a
Dask worker with several threads still runs one simulation at a time.
"""

from __future__ import annotations

import json
import signal
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass
from types import FrameType
from typing import Any

from cosim.errors import InputError, RunError
from cosim.interrupts import Interrupted, Stops, handling_stops
from cosim.sweep.checks import inputs_digest
from cosim.sweep.plan import RunSpec

OK, SKIPPED_DONE, FAILED = "ok", "skipped-done", "failed"
"""Statuses of a run: made now, found complete from an earlier sweep, failed."""
INTERRUPTED, NOT_RUN = "interrupted", "not-run"
"""Statuses of the runs an interrupted sweep did not finish: stopped part-way (its
summary.json says ``complete: false``), never started. Resuming the sweep runs both."""

_PROCESS_LOCK = threading.Lock()
"""One simulation at a time in a process (libsumo), even in a multi-threaded Dask worker."""
_stopping: list[str] = []
"""The stop signal this worker process got, if any: it then starts no other run."""


def stop_asked(signum: int, _frame: FrameType | None = None) -> None:
    """Signal handler of a local worker between runs: its sweep is stopping (see
    `cosim.sweep.executors`), so it starts no other run."""
    _stopping.append(signal.Signals(signum).name)


@dataclass(frozen=True)
class RunOutcome:
    """What became of a run (picklable).

    Attributes:
        spec: the run.
        status: `OK`, `SKIPPED_DONE`, `FAILED`, `INTERRUPTED` or `NOT_RUN`.
        error: the one-line error of a failed run, why one was interrupted or not run.
        wall_time_s: the run's own wall time (from its summary.json), or the time the failed
            attempt took.
        summary: the run's summary.json, as read back from the file (None if it failed).
    """

    spec: RunSpec
    status: str
    error: str | None = None
    wall_time_s: float | None = None
    summary: dict[str, Any] | None = None


def one_line(text: str) -> str:
    """`text` with every run of white space (new lines included) made one space."""
    return " ".join(text.split())


def failed_outcome(spec: RunSpec, error: str) -> RunOutcome:
    """The `FAILED` outcome of `spec`, its error on one line."""
    return RunOutcome(spec, FAILED, one_line(error))


def _complete_summary(spec: RunSpec) -> dict[str, Any] | None:
    """The run's summary.json if it is complete and made from the spec's inputs."""
    path = spec.run_dir / "summary.json"
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(summary, dict) or summary.get("complete") is not True:
        return None
    if (spec.inputs_sha256 is not None
            and inputs_digest(summary.get("inputs")) != spec.inputs_sha256):
        return None
    return summary


def already_done(spec: RunSpec) -> RunOutcome | None:
    """The `SKIPPED_DONE` outcome of a run complete in its directory from the same inputs
    (an earlier sweep made it); None when it has to be run."""
    summary = _complete_summary(spec)
    if summary is None:
        return None
    return RunOutcome(spec, SKIPPED_DONE, None, _wall(summary), summary)


def unfinished_outcome(spec: RunSpec, signal_name: str, since: float) -> RunOutcome:
    """What became of a run that an interrupted sweep did not see finish, from the
    summary.json its directory holds if it was written since `since` (a `time.time`: by
    this sweep's attempt): `INTERRUPTED` if it says ``complete: false``, `OK` if it is
    complete, else `NOT_RUN`."""
    path = spec.run_dir / "summary.json"
    try:
        fresh = path.stat().st_mtime >= since
        summary = json.loads(path.read_text(encoding="utf-8")) if fresh else None
    except (OSError, ValueError):
        summary = None
    if isinstance(summary, dict) and summary.get("complete") is False:
        return RunOutcome(spec, INTERRUPTED, one_line(str(summary.get("reason"))),
                          _wall(summary))
    done = _complete_summary(spec) if isinstance(summary, dict) else None
    if done is not None:  # it ended just as the sweep stopped: a result all the same
        return RunOutcome(spec, OK, None, _wall(done), done)
    return RunOutcome(spec, NOT_RUN, f"not run: the sweep was interrupted by {signal_name}")


def _wall(summary: Mapping[str, Any]) -> float | None:
    value = summary.get("wall_time_s")
    return float(value) if isinstance(value, int | float) else None


def execute(spec: RunSpec) -> RunOutcome:
    """Run one (variant, seed) into its run directory, in this process; never raises.

    A run directory with a complete summary.json of the same inputs is not run again
    (`SKIPPED_DONE`). Bad input, a failed run and any other exception give a `FAILED`
    outcome with a one-line message; a run stopped by a signal, `INTERRUPTED`; a signal
    before the run took its directory, `NOT_RUN`. Once a signal came, this process starts
    no other run.
    """
    with _PROCESS_LOCK:
        if _stopping:
            return RunOutcome(spec, NOT_RUN, f"not run: the sweep was interrupted by "
                                             f"{_stopping[0]}")
        try:
            with handling_stops() as stops, stops.deferred():
                outcome = _execute(spec, stops)
        except Interrupted as exc:  # while the handlers were being put in place
            _stopping.append(exc.signal_name)
            return RunOutcome(spec, NOT_RUN, f"not run: {exc}")
        if stops.signal is not None:
            _stopping.append(stops.signal)
        return outcome


def _execute(spec: RunSpec, stops: Stops) -> RunOutcome:
    """`execute`, its signals deferred but while the run is prepared."""
    start = time.perf_counter()
    try:
        done = already_done(spec)
        if done is not None:
            return done
        from cosim.scenario import load_scenario
        from cosim.simulation import Simulation

        with stops.interruptible():
            stops.phase = "preparing the run"
            scenario = load_scenario(spec.scenario, spec.overrides)
            simulation = Simulation(scenario, spec.run_dir, source=spec.scenario)
        simulation.run()  # a signal from here on stops the run, which says so
        summary = json.loads((spec.run_dir / "summary.json").read_text(encoding="utf-8"))
        if summary.get("complete") is not True:  # stopped by a signal
            return RunOutcome(spec, INTERRUPTED, one_line(str(summary.get("reason"))),
                              _wall(summary))
        return RunOutcome(spec, OK, None, _wall(summary), summary)
    except Interrupted as exc:  # before the run took its directory: nothing written
        return RunOutcome(spec, NOT_RUN, f"not run: {exc}")
    except InputError as exc:
        error = exc.one_line()
    except RunError as exc:
        error = one_line(str(exc)) or "the run failed"
    except Exception as exc:
        error = one_line(f"{type(exc).__name__}: {exc}")
    return RunOutcome(spec, FAILED, error, time.perf_counter() - start)
