"""Periodic tasks and mailboxes, after the RTAI modules of the emulated vehicle.

Tasks run at integer dividers of the base rate and talk only through mailboxes. Within one
base tick the due tasks run in the order they were added, which makes the data flow of a
tick explicit (sensing -> localisation -> planning -> control) and deterministic.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Generic, TypeVar

from cosim.clock import Rate

T = TypeVar("T")


class Mailbox(Generic[T]):
    """A bounded FIFO of messages; the oldest is dropped when it is full.

    Attributes:
        name: for diagnostics.
        dropped: messages lost to overflow so far.
    """

    def __init__(self, name: str, capacity: int = 64) -> None:
        if capacity < 1:
            raise ValueError("mailbox capacity must be >= 1")
        self.name = name
        self._queue: deque[T] = deque(maxlen=capacity)
        self._last: T | None = None
        self.dropped = 0

    def post(self, message: T) -> None:
        """Add a message."""
        if len(self._queue) == self._queue.maxlen:
            self.dropped += 1
        self._queue.append(message)
        self._last = message

    def drain(self) -> Iterator[T]:
        """Take every waiting message, oldest first."""
        while self._queue:
            yield self._queue.popleft()

    def clear(self) -> None:
        """Drop every waiting message (`latest` is kept)."""
        self._queue.clear()

    @property
    def latest(self) -> T | None:
        """The last message ever posted (kept after it was drained), or None."""
        return self._last

    def __len__(self) -> int:
        return len(self._queue)


@dataclass(frozen=True, slots=True)
class PeriodicTask:
    """A task body run at a fixed rate.

    Attributes:
        name: for diagnostics.
        rate: when it runs.
        body: called with the base tick index and the time [s].
    """

    name: str
    rate: Rate
    body: Callable[[int, float], None]


class Scheduler:
    """Runs the due periodic tasks of each base tick, in the order they were added."""

    def __init__(self, base_rate_hz: int) -> None:
        self.base_rate_hz = base_rate_hz
        self._tasks: list[PeriodicTask] = []

    def add(self, task: PeriodicTask) -> None:
        """Register a task (after the ones already registered)."""
        if any(t.name == task.name for t in self._tasks):
            raise ValueError(f"task {task.name!r} is already registered")
        self._tasks.append(task)

    def run_tick(self, tick: int) -> None:
        """Run every task due at base tick `tick`."""
        t_s = tick / self.base_rate_hz
        for task in self._tasks:
            if task.rate.due(tick):
                task.body(tick, t_s)
