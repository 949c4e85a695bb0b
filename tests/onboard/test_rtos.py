"""Periodic tasks and mailboxes."""

import pytest

from cosim.clock import Rate
from cosim.onboard.rtos import Mailbox, PeriodicTask, Scheduler


def test_mailbox_fifo_latest_and_overflow() -> None:
    box: Mailbox[int] = Mailbox("m", capacity=3)
    for i in range(5):
        box.post(i)
    assert box.dropped == 2
    assert list(box.drain()) == [2, 3, 4]
    assert len(box) == 0
    assert box.latest == 4


def test_tasks_run_at_their_rates_in_registration_order() -> None:
    log: list[tuple[str, int]] = []
    scheduler = Scheduler(30)
    scheduler.add(PeriodicTask("fast", Rate(1), lambda tick, t: log.append(("fast", tick))))
    scheduler.add(PeriodicTask("slow", Rate(3), lambda tick, t: log.append(("slow", tick))))
    for tick in range(6):
        scheduler.run_tick(tick)
    assert log == [("fast", 0), ("slow", 0), ("fast", 1), ("fast", 2), ("fast", 3),
                   ("slow", 3), ("fast", 4), ("fast", 5)]
    with pytest.raises(ValueError, match="already registered"):
        scheduler.add(PeriodicTask("fast", Rate(1), lambda tick, t: None))
