"""Ctrl-C and SIGTERM at any moment of a command.

A run or a sweep can be stopped by SIGINT (Ctrl-C) or SIGTERM (``kill``, a batch system
at the end of a job's time) whatever it is doing, with one result: what was done is written
out and marked incomplete, child processes are ended, scratch directories are removed, and
the command exits with 130.

`handling_stops` installs the handlers for as long as a command (or one run) lasts. What a
signal does then depends on where the main thread is:

- inside a `Stops.deferred` block (the stepping loop, the measurement of a run, the writing
  of outputs), the signal is only recorded (`Stops.signal`, with the `Stops.phase` it came
  in); the code checks it where stopping is safe, at the end of a step, say;
- elsewhere, and inside a `Stops.interruptible` block within a deferred one (demand
  generation, SUMO's start, plots: the long waits), it raises `Interrupted` there and then;
  the code on the way ends what it started (``with`` blocks, ``finally``) as for any
  exception, a child process included (`cosim.world.sumo_tools.run_tool`).

A second signal raises `KeyboardInterrupt` at once, wherever the main thread is, for a user
who will not wait for the first to be honoured (nothing is then written). In a sweep's
worker (`patient`) a repeated signal is ignored instead: a batch system signals every
process of a job and the sweep asks its workers again, and neither should cut short the
stop the first signal began.

Python runs signal handlers in the main thread only: in another thread (a Dask worker's
task) nothing is installed and a run there is stopped only by its process ending.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from types import FrameType

__all__ = ["EXIT_INTERRUPTED", "STOP_SIGNALS", "Interrupted", "Stops", "handling_stops",
           "patient", "set_phase"]

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
"""The signals that stop a command cleanly."""
EXIT_INTERRUPTED = 130
"""The exit code of a command stopped by one (the shell's code for an interrupted one)."""


class Interrupted(BaseException):
    """A stop asked for by a signal.

    A BaseException, as KeyboardInterrupt is, so that no ``except Exception`` on the way
    takes it for a failure of the run.

    Attributes:
        signal_name: ``SIGINT`` or ``SIGTERM``.
        phase: what the command was doing when it came (`Stops.phase`), if it says.
    """

    def __init__(self, signal_name: str, phase: str | None) -> None:
        super().__init__(f"interrupted by {signal_name}"
                         + (f" while {phase}" if phase is not None else ""))
        self.signal_name = signal_name
        self.phase = phase


class Stops:
    """The stop requests of one command (see the module's description)."""

    def __init__(self) -> None:
        self.signal: str | None = None
        """The first stop signal received (``SIGINT``, ``SIGTERM``), None before."""
        self.phase: str | None = None
        """What the command is doing now (``generating demand``), set by the command as it
        goes on; None if it does not say."""
        self.signal_phase: str | None = None
        """`phase` when the first signal came."""
        self._raise: list[bool] = []

    @contextlib.contextmanager
    def deferred(self) -> Iterator[None]:
        """Inside, a first signal is only recorded, for the code to check (`signal`)."""
        self._raise.append(False)
        try:
            yield
        finally:
            self._raise.pop()

    @contextlib.contextmanager
    def interruptible(self) -> Iterator[None]:
        """Inside (a long wait within a deferred block), a signal raises `Interrupted`; one
        that came before the block is raised on entering it."""
        self._raise.append(True)
        try:
            self.check()
            yield
        finally:
            self._raise.pop()

    def check(self) -> None:
        """Raise `Interrupted` if a stop was asked for."""
        if self.signal is not None:
            raise Interrupted(self.signal, self.signal_phase or self.phase)

    def handle(self, signum: int, _frame: FrameType | None = None) -> None:
        """The signal handler."""
        if self.signal is not None:
            if _patient:
                return
            raise KeyboardInterrupt
        self.signal = signal.Signals(signum).name
        self.signal_phase = self.phase
        if not self._raise or self._raise[-1]:
            raise Interrupted(self.signal, self.phase)


_installed: Stops | None = None
_patient = False


def patient() -> None:
    """In this process a repeated stop signal is ignored (a sweep's worker)."""
    global _patient
    _patient = True


@contextlib.contextmanager
def handling_stops() -> Iterator[Stops]:
    """SIGINT and SIGTERM handled by a `Stops` while inside; the one of an enclosing block
    if there is one (the command's, for the run it makes). Outside the main thread nothing
    is installed and the `Stops` never sees a signal."""
    global _installed
    if _installed is not None:
        yield _installed
        return
    stops = Stops()
    if threading.current_thread() is not threading.main_thread():
        yield stops
        return
    previous = {}
    _installed = stops
    try:
        for sig in STOP_SIGNALS:
            previous[sig] = signal.signal(sig, stops.handle)
        yield stops
    finally:
        stops._raise.append(False)  # a signal while the handlers are put back is recorded
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        _installed = None


def set_phase(phase: str) -> None:
    """Say what the command does now, for the message of a signal that comes (no-op
    outside `handling_stops`)."""
    if _installed is not None:
        _installed.phase = phase
