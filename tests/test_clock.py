"""The clock: integer ticks, rate dividers, and step lengths that must be whole ticks."""

import pytest

from cosim.clock import Clock, Rate, ticks_per_step


@pytest.mark.parametrize(("step", "ticks"), [(0.1, 3), (1 / 30, 1), (0.2, 6), (1.0, 30)])
def test_whole_ticks_per_step(step: float, ticks: int) -> None:
    assert ticks_per_step(step) == ticks


@pytest.mark.parametrize("step", [0.05, 0.01, 0.125, 0.0])
def test_step_that_is_not_whole_ticks_is_refused(step: float) -> None:
    with pytest.raises(ValueError, match="whole number of base ticks"):
        ticks_per_step(step)


def test_time_is_derived_from_ticks_without_drift() -> None:
    clock = Clock.for_step(0.1)
    assert clock.time_s(30 * 3600 * 10) == 36000.0
    assert clock.step_length_s == pytest.approx(0.1)


def test_rate_dividers() -> None:
    ten_hz = Rate(3)
    one_hz = Rate(30, phase=5)
    due10 = [t for t in range(90) if ten_hz.due(t)]
    due1 = [t for t in range(90) if one_hz.due(t)]
    assert len(due10) == 30 and due10[:3] == [0, 3, 6]
    assert due1 == [5, 35, 65]
    with pytest.raises(ValueError, match="divider"):
        Rate(0)
    with pytest.raises(ValueError, match="phase"):
        Rate(3, phase=3)


def test_every_rate_comes_from_one_table() -> None:
    from cosim.clock import RATES_HZ

    clock = Clock.for_step(0.1)
    assert {name: clock.divider(name) for name in ("gyro", "ladar", "planning", "gps")} == {
        "gyro": 1, "ladar": 3, "planning": 3, "gps": 30}
    assert all(clock.base_rate_hz % rate == 0 for rate in RATES_HZ.values())
    assert Clock(20, 2).divider("ladar") == 2  # a 20 Hz computer scans every 2nd tick
    with pytest.raises(ValueError, match="ladar at 10 Hz does not divide the base rate 25 Hz"):
        Clock(25, 5).divider("ladar")
