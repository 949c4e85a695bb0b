"""Where the runs of a sweep happen: a local process pool or a Dask cluster.

libsumo allows one simulation per process, so every run happens in a worker process, one
after the other in each worker:

- by default a local pool of ``--workers`` processes (`ProcessPool`; ``spawn`` start
  method; each worker is replaced after `MAX_TASKS_PER_CHILD` runs to bound what a long
  sweep could leak);
- with ``--scheduler tcp://HOST:PORT``, a Dask distributed cluster, one task per run
  (`DaskCluster`). Start its workers with one thread each (``dask worker tcp://HOST:PORT
  --nthreads 1``): a worker with more threads still runs one simulation at a time (a
  process-wide lock serialises them) and so wastes its other threads. The workers must
  import this version of cosim and see the scenario's files and ``OUT`` at the same paths
  (a shared filesystem); without a shared ``OUT`` the run directories stay on the workers,
  results.csv is still complete.

A run that fails is reported failed and the others go on, a worker process that dies
included.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import (
    FIRST_COMPLETED,
    Future,
    ProcessPoolExecutor,
    as_completed,
    wait,
)
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any, Protocol

from cosim.errors import InputError, RunError
from cosim.interrupts import STOP_SIGNALS, patient
from cosim.sweep.plan import RunSpec
from cosim.sweep.worker import RunOutcome, execute, failed_outcome, one_line, stop_asked

MAX_TASKS_PER_CHILD = 25
"""Runs a local worker process does, at most, before the pool is replaced by a fresh one."""
DASK_CONNECT_TIMEOUT_S = 20.0
"""How long to try to reach the Dask scheduler [s]."""
DASK_WORKER_WAIT_S = 60.0
"""How long to wait for a first Dask worker to join the scheduler [s]."""
DEATHS_BEFORE_GIVING_UP = 3
"""Worker processes dying in a row, without finishing a run, that end a local sweep."""
STOP_GRACE_S = 30.0
"""How long an interrupted sweep's workers have to stop their runs (measure what was
recorded, write the summary) before they are killed [s]."""
PR_SET_PDEATHSIG = 1
"""prctl option: the signal a process gets when its parent dies (linux/prctl.h)."""

Report = Callable[[RunOutcome], None]
"""Called with the outcome of each run as it finishes."""


class Executor(Protocol):
    """Runs the runs of a sweep and reports each outcome once, in any order."""

    def run(self, specs: Sequence[RunSpec], report: Report) -> list[str]:
        """Run `specs`, calling `report` once per run; returns notes for the user.

        Raises:
            InputError: the executor cannot be used as configured (nothing has run).
            RunError: the executor failed as a whole (e.g. the cluster is unreachable).
        """
        ...


@dataclass(frozen=True)
class ProcessPool:
    """A local pool of worker processes (``spawn``), replaced after `MAX_TASKS_PER_CHILD`.

    A worker that dies (a crash in SUMO) breaks the pool and every run in it: those runs are
    then run again in a one-process pool, where the first to break it again is the culprit,
    reported failed; the others go back to the full pool.
    """

    workers: int = 2
    """Processes of the pool."""
    fn: Callable[[RunSpec], RunOutcome] = execute
    """What runs one run (picklable: a module-level function)."""

    def run(self, specs: Sequence[RunSpec], report: Report) -> list[str]:
        """Run `specs` in the pool (see `Executor.run`); no notes.

        The runs go to a fresh pool every `MAX_TASKS_PER_CHILD` runs per worker, so that no
        worker grows old. (Python 3.11's own ``max_tasks_per_child`` hangs the pool for
        ever once its workers have all been replaced: the replacements are never started.)
        """
        chunk = self.workers * MAX_TASKS_PER_CHILD
        for first in range(0, len(specs), chunk):
            if not self._run_chunk(specs[first:first + chunk], report):
                return []
        return []

    def _run_chunk(self, specs: Sequence[RunSpec], report: Report) -> bool:
        """Run `specs` in pools of at most `workers` processes, isolating a run that kills
        its worker; False if the sweep must give up (workers dying in a row)."""
        order = {spec: i for i, spec in enumerate(specs)}
        remaining = list(specs)
        isolate = False
        deaths_in_a_row = 0
        while remaining:
            broken, finished = self._round(remaining, 1 if isolate else self.workers, report)
            broken.sort(key=order.__getitem__)
            if finished:
                deaths_in_a_row = 0
            if broken and isolate:  # alone in its pool, the first broken run is the culprit
                deaths_in_a_row += 1
                culprit, *broken = broken
                report(failed_outcome(culprit, "the worker process running it died (a crash "
                                               "in SUMO or out of memory?)"))
                if deaths_in_a_row >= DEATHS_BEFORE_GIVING_UP:
                    for spec in broken:
                        report(failed_outcome(spec, f"not run: {deaths_in_a_row} worker "
                                                    "processes died in a row without "
                                                    "finishing a run"))
                    return False
            isolate = bool(broken) and not isolate
            remaining = broken
        return True

    def _round(self, specs: Sequence[RunSpec], workers: int, report: Report
               ) -> tuple[list[RunSpec], int]:
        """Run `specs` in one pool of `workers` processes: (the runs a dying worker broke,
        the number of runs reported)."""
        pool = ProcessPoolExecutor(max_workers=max(1, min(workers, len(specs))),
                                   mp_context=multiprocessing.get_context("spawn"),
                                   initializer=_start_worker)
        broken: list[RunSpec] = []
        finished = 0
        futures: dict[Future[RunOutcome], RunSpec] = {}
        seen: set[Future[RunOutcome]] = set()
        try:
            # the workers start in submit: started with the stop signals blocked, they hold
            # back one that comes before they can handle it (`_start_worker`)
            previous = signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
            try:
                for spec in specs:
                    futures[pool.submit(self.fn, spec)] = spec
            finally:
                signal.pthread_sigmask(signal.SIG_SETMASK, previous)
            for future in as_completed(futures):
                seen.add(future)
                spec = futures[future]
                failure = future.exception()  # a signal here is this process's own
                if isinstance(failure, BrokenProcessPool):
                    broken.append(spec)
                    continue
                if failure is not None:  # the worker's: even an Interrupted is its run's
                    outcome = failed_outcome(spec, f"{type(failure).__name__}: {failure}")
                else:
                    outcome = future.result()
                finished += 1
                report(outcome)
        except BaseException:
            _stop(pool, [f for f in futures if f not in seen], report)
            raise
        pool.shutdown(wait=True)
        return broken, finished


def _stop(pool: ProcessPoolExecutor, unseen: Sequence[Future[RunOutcome]],
          report: Report) -> None:
    """End an interrupted round: cancel the runs not started, ask the workers to stop
    (SIGTERM: each stops its run as `cosim run` does, writing a summary.json that says
    ``complete: false``, and starts no other), report the outcomes of the `unseen` runs
    they hand back within `STOP_GRACE_S`, and kill what is still alive then.
    """
    # the pool forgets its processes on shutdown: take them first
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    deadline = time.monotonic() + STOP_GRACE_S
    # the pool cancels what has not started in its own thread, and a future cancelled so
    # wakes no `wait`: poll until every future is done or cancelled
    while (not all(future.done() for future in unseen)
           and (left := deadline - time.monotonic()) > 0.0):
        wait(unseen, timeout=min(left, 0.1), return_when=FIRST_COMPLETED)
    for future in unseen:
        if future.done() and not future.cancelled() and future.exception() is None:
            report(future.result())
    for process in processes:
        process.join(max(deadline - time.monotonic(), 0.0))
        if process.is_alive():
            process.kill()
            process.join()


def _start_worker() -> None:
    """Worker initializer.

    - The worker is killed when the sweep process dies, however it dies (Linux
      `PR_SET_PDEATHSIG`), so that no worker outlives its sweep and goes on writing into
      its directory; its run is left without a summary.json, so resuming the sweep runs
      it again.
    - It leaves the terminal's process group, so that Ctrl-C reaches the sweep alone: the
      sweep asks its workers to stop (`_stop`), once each.
    - The stop signals are blocked until it can handle them (it starts with them blocked),
      and a repeated one is ignored (`cosim.interrupts.patient`): a batch system signals
      every process of the job, and the sweep then asks its workers too.
    - SIGTERM between runs marks it stopping (`cosim.sweep.worker.stop_asked`): it starts
      no other run. During a run, the run handles it.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, stop_asked)
    patient()
    if sys.platform.startswith("linux"):
        os.setpgid(0, 0)
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
        if os.getppid() == 1:  # the parent died before the call
            os._exit(1)
    # started with them blocked (`ProcessPool._round`): one sent meanwhile comes now
    signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)


@dataclass(frozen=True)
class DaskCluster:
    """A Dask distributed cluster, one task per run (workers with one thread each)."""

    address: str
    """The scheduler's address, ``tcp://HOST:PORT``."""
    connect_timeout_s: float = DASK_CONNECT_TIMEOUT_S
    """How long to try to reach the scheduler [s]."""
    worker_wait_s: float = DASK_WORKER_WAIT_S
    """How long to wait for a first worker to join the scheduler [s]."""

    def run(self, specs: Sequence[RunSpec], report: Report) -> list[str]:
        """Run `specs` on the cluster (see `Executor.run`); notes on multi-threaded workers.

        Raises:
            InputError: a bad scheduler address (``--scheduler``).
            RunError: the scheduler is unreachable, or no worker joined it in time.
        """
        import distributed

        dist: Any = distributed  # untyped
        address = self.address
        try:
            client = dist.Client(address, timeout=f"{self.connect_timeout_s}s",
                                 set_as_default=False)
        except (ValueError, TypeError) as exc:
            raise InputError(f"bad scheduler address {address!r}: {one_line(str(exc))}",
                             field="--scheduler") from None
        except (OSError, TimeoutError) as exc:
            raise RunError(f"cannot reach the Dask scheduler at {address}: "
                           f"{one_line(str(exc))}") from None
        futures: list[Any] = []
        try:
            try:
                client.wait_for_workers(1, timeout=self.worker_wait_s)
            except TimeoutError:
                raise RunError(f"no Dask worker joined the scheduler at {address} within "
                               f"{self.worker_wait_s:.0f} s") from None
            notes = []
            many = sorted(w for w, n in client.nthreads().items() if n > 1)
            if many:
                notes.append(f"{len(many)} Dask worker(s) have more than one thread (e.g. "
                             f"{many[0]}): their runs are serialised; start workers with "
                             "'dask worker --nthreads 1'")
            futures = [client.submit(execute, spec, pure=False) for spec in specs]
            by_key = {future.key: spec for future, spec in zip(futures, specs, strict=True)}
            for future in dist.as_completed(futures, loop=client.loop):
                spec = by_key[future.key]
                try:
                    outcome = future.result()
                except Exception as exc:
                    outcome = failed_outcome(
                        spec, f"on the Dask cluster: {type(exc).__name__}: {exc}")
                report(outcome)
                future.release()
            return notes
        except BaseException:
            if futures:
                client.cancel(futures)
            raise
        finally:
            client.close()


def executor_for(workers: int, scheduler: str | None) -> Executor:
    """The Dask cluster at `scheduler`, or without one a local pool of `workers` processes."""
    if scheduler is not None:
        return DaskCluster(scheduler)
    return ProcessPool(workers)
