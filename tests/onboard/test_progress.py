"""The progress watchdog on synthetic sequences of (time, headway, allowed speed)."""

from cosim.onboard.progress import ProgressConfig, ProgressWatch

CONFIG = ProgressConfig(timeout_s=10.0, progress_m=0.5, moving_mps=0.2)
DT = 0.1


def first_stall(samples: list[tuple[float, float, float]]) -> float | None:
    watch = ProgressWatch(CONFIG)
    for t, progress, allowed in samples:
        if watch.update(t, progress, allowed):
            return watch.stalled_at_s
    return None


def test_free_to_move_without_headway_stalls_after_the_timeout() -> None:
    samples = [(k * DT, 12.0 + 0.01 * k * DT, 3.0) for k in range(300)]  # 1 cm/s
    assert first_stall(samples) == 100 * DT  # the first sample with 10 s behind it


def test_waiting_for_an_obstacle_is_not_stalling() -> None:
    held = [(k * DT, 12.0, 0.0) for k in range(600)]  # a minute behind a pedestrian
    moving_off = [(60.0 + k * DT, 12.0 + 0.5 * (k * DT) ** 2, 3.0) for k in range(100)]
    assert first_stall(held + moving_off) is None


def test_slow_headway_is_progress() -> None:
    samples = [(k * DT, 0.06 * k * DT, 3.0) for k in range(1200)]  # 0.6 m per 10 s
    assert first_stall(samples) is None


def test_a_wait_restarts_the_clock() -> None:
    free = [(k * DT, 5.0, 3.0) for k in range(90)]  # 9 s without headway
    held = [(9.0 + k * DT, 5.0, 0.1) for k in range(20)]  # held back 2 s
    free_again = [(11.0 + k * DT, 5.0, 3.0) for k in range(120)]
    assert first_stall(free + held + free_again) == 21.0


def test_a_stall_is_final() -> None:
    watch = ProgressWatch(CONFIG)
    for k in range(101):
        watch.update(k * DT, 0.0, 3.0)
    assert watch.stalled_at_s == 10.0
    assert watch.update(10.1, 50.0, 3.0)  # moving again does not clear it
