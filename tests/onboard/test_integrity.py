"""The integrity monitor alone, fed made-up verdicts: each rule its docstring states (the
gyro, the consistency and silence tests, re-acquisition after a loss, the covariance
thresholds and their hysteresis), with no filter, no map and no clock. Through the filter,
on real detections, it is in test_localiser_integrity.py.

Unless told otherwise the monitor watches with caution at 0.3 m, stop at 0.6 m, a window of
10 near detections of which 6 outside the gate make a loss, and 10 silent scans make one.
"""

from collections.abc import Sequence

import pytest

from cosim.onboard.integrity import (
    GYRO_FAULT_READINGS,
    HYSTERESIS,
    REACQUIRE_JUMP_M,
    REACQUIRE_POLES,
    IntegrityConfig,
    IntegrityMonitor,
    NearDetection,
    Trust,
)
from cosim.onboard.pole_matching import Verdict

M, OUT, AMB = Verdict.MATCHED, Verdict.OUTSIDE_GATE, Verdict.AMBIGUOUS
CONFIG = IntegrityConfig(caution_position_std_m=0.3, stop_position_std_m=0.6,
                         caution_speed_mps=1.0, window=10, max_outside_gate=6)
SILENT_SCANS = 10
SMALL_STD = 0.05
"""A position uncertainty well below every threshold [m]."""


def monitor(config: IntegrityConfig | None = CONFIG, silent: int = SILENT_SCANS
            ) -> IntegrityMonitor:
    return IntegrityMonitor(config, silent)


def scan(m: IntegrityMonitor, *near: tuple[int, Verdict], matched: bool | None = None) -> int:
    """One scan with these (pole, verdict) near detections; `matched` defaults to whether
    one of them matched."""
    if matched is None:
        matched = any(v is M for _, v in near)
    return m.scan([NearDetection(pole, v) for pole, v in near], matched)


def lost(config: IntegrityConfig | None = CONFIG) -> IntegrityMonitor:
    """A monitor that has just admitted its pose lost: 3 scans of poles 1 and 2 both outside
    the gate (6 of the last 6 near detections), then assessed at a small uncertainty."""
    m = monitor(config)
    for _ in range(3):
        scan(m, (1, OUT), (2, OUT))
    assert m.relocalisations == 1 and m.reacquiring
    m.assess(SMALL_STD)
    return m


def reason(m: IntegrityMonitor) -> str:
    return m.integrity.reason or ""


def test_the_rules_constants() -> None:
    # the numbers the tests below are built around
    assert (GYRO_FAULT_READINGS, REACQUIRE_JUMP_M, REACQUIRE_POLES, HYSTERESIS) == (
        15, 0.5, 2, 0.8)


def test_a_fresh_monitor_trusts_its_pose() -> None:
    m = monitor()
    m.assess(SMALL_STD)
    assert m.integrity.trust is Trust.FULL and m.integrity.reason is None
    assert m.gyro_trusted and not m.reacquiring and m.relocalisations == 0


# ---------------------------------------------------------------------- gyro


@pytest.mark.parametrize("config", [CONFIG, None])
def test_refused_gyro_readings_in_a_row_untrust_the_gyro_for_good(
        config: IntegrityConfig | None) -> None:
    m = monitor(config)
    for _ in range(GYRO_FAULT_READINGS - 1):
        m.gyro(False)
    assert m.gyro_trusted and m.integrity.trust is Trust.FULL
    m.gyro(False)
    assert not m.gyro_trusted
    assert m.integrity.trust is Trust.NONE
    assert "gyro" in reason(m) and f"{GYRO_FAULT_READINGS} readings refused" in reason(m)
    for _ in range(100):  # for good: accepted readings and a confident pose change nothing
        m.gyro(True)
    m.assess(0.0)
    scan(m, (1, M), (2, M))
    assert not m.gyro_trusted and m.integrity.trust is Trust.NONE
    assert "gyro" in reason(m)


@pytest.mark.parametrize("readings", [
    [False] * (GYRO_FAULT_READINGS - 1),
    [False] * (GYRO_FAULT_READINGS - 1) + [True] + [False] * (GYRO_FAULT_READINGS - 1),
    ([False] * 7 + [True]) * 10,
])
def test_refused_gyro_readings_not_in_a_row_do_not(readings: list[bool]) -> None:
    m = monitor()
    for accepted in readings:
        m.gyro(accepted)
    assert m.gyro_trusted and m.integrity.trust is Trust.FULL


def test_an_untrusted_gyro_means_no_trust_whatever_else() -> None:
    m = lost()
    scan(m, (1, M))
    scan(m, (2, M))
    m.assess(SMALL_STD)
    assert m.integrity.trust is Trust.FULL  # re-acquired
    for _ in range(GYRO_FAULT_READINGS):
        m.gyro(False)
    assert m.integrity.trust is Trust.NONE and "gyro" in reason(m)


# ---------------------------------------------------------------------- consistency


def test_outside_gate_detections_over_two_poles_are_a_loss() -> None:
    m = monitor()
    assert scan(m, (1, OUT), (2, OUT)) == 0
    assert scan(m, (1, OUT), (2, OUT)) == 0  # 4 of the last 4
    assert m.relocalisations == 0 and not m.reacquiring
    assert scan(m, (1, OUT), (2, OUT)) == 1  # 6 of the last 6
    assert m.relocalisations == 1 and m.reacquiring
    m.assess(SMALL_STD)
    assert m.integrity.trust is Trust.NONE
    assert "6 of the last 6 pole detections disagreed with the pose" in reason(m)


@pytest.mark.parametrize("matched", [False, True])
def test_the_same_count_on_one_pole_is_the_map_not_the_pose(matched: bool) -> None:
    m = monitor()
    for _ in range(30):  # 60 detections of pole 1 outside the gate
        assert scan(m, (1, OUT), (1, OUT), matched=matched) == 0
    m.assess(SMALL_STD)
    assert m.relocalisations == 0 and not m.reacquiring
    assert m.integrity.trust is Trust.FULL


@pytest.mark.parametrize(("verdicts", "losses"), [
    # one near detection per scan, of poles 0, 1, 0, 1, ...; the window holds the last 10
    ("O M M M O O O O O", 1),  # 6 outside among the last 9
    ("O M M M M M O O O O O", 0),  # the 6th is out of the window by the time of the last
    ("O M O M O M O M O M O M O M O M O M O M", 0),  # never more than 5 of the last 10
    ("M M M M M O O O O O O", 1),
])
def test_only_the_latest_window_of_near_detections_counts(verdicts: str, losses: int
                                                          ) -> None:
    m = monitor()
    for k, v in enumerate(verdicts.split()):
        scan(m, (k % 2, OUT if v == "O" else M))
    assert m.relocalisations == losses


def test_ambiguous_detections_are_no_evidence_of_consistency() -> None:
    m = monitor()
    for _ in range(30):  # ambiguous on two poles, in scans that matched another pole
        scan(m, (1, AMB), (2, AMB), matched=True)
    assert m.relocalisations == 0


def test_a_loss_clears_the_window() -> None:
    m = lost()
    # the 6 detections that made the loss are forgotten: 4 more outside make no second one
    scan(m, (1, OUT), (2, OUT), matched=True)
    scan(m, (1, OUT), (2, OUT), matched=True)
    assert m.relocalisations == 1
    scan(m, (1, OUT), (2, OUT), matched=True)
    assert m.relocalisations == 2


# ---------------------------------------------------------------------- silence


@pytest.mark.parametrize("config", [CONFIG, None])
def test_silent_scans_seeing_two_poles_are_a_loss(config: IntegrityConfig | None) -> None:
    m = monitor(config)
    for _ in range(SILENT_SCANS - 1):
        assert scan(m, (1, AMB), (2, AMB)) == 0
    assert m.relocalisations == 0
    assert scan(m, (1, AMB), (2, AMB)) == 1
    assert m.relocalisations == 1 and m.reacquiring
    if config is not None:
        m.assess(SMALL_STD)
        assert m.integrity.trust is Trust.NONE
        assert f"{SILENT_SCANS} scans saw 2 poles but matched none" in reason(m)


def test_silent_scans_may_miss_the_two_poles_in_turn() -> None:
    m = monitor()
    for k in range(SILENT_SCANS):
        scan(m, (k % 2, AMB))
    assert m.relocalisations == 1


@pytest.mark.parametrize("verdict", [OUT, AMB, Verdict.DUPLICATE])
def test_silent_scans_seeing_one_pole_are_not(verdict: Verdict) -> None:
    m = monitor(None)  # no consistency test: only the silence one
    for _ in range(5 * SILENT_SCANS):
        scan(m, (1, verdict), (1, verdict))
    assert m.relocalisations == 0


@pytest.mark.parametrize(("near", "matched"), [
    ([(1, M)], True),  # a scan that matched a near pole
    ([(1, AMB), (2, AMB)], True),  # a scan that matched a pole elsewhere
    ([], False),  # a scan that saw no pole near its place
])
def test_a_scan_that_is_not_silent_restarts_the_count(near: list[tuple[int, Verdict]],
                                                      matched: bool) -> None:
    m = monitor()
    for _ in range(SILENT_SCANS - 1):
        scan(m, (1, AMB), (2, AMB))
    scan(m, *near, matched=matched)
    for _ in range(SILENT_SCANS - 1):
        scan(m, (1, AMB), (2, AMB))
    assert m.relocalisations == 0
    scan(m, (1, AMB), (2, AMB))
    assert m.relocalisations == 1


def test_both_tests_can_fire_in_one_scan() -> None:
    m = monitor(silent=1)
    assert scan(m, (1, OUT), (2, OUT), (1, OUT), (2, OUT), (1, OUT), (2, OUT)) == 2
    assert m.relocalisations == 2


# ---------------------------------------------------------------------- re-acquisition


def test_after_a_loss_no_trust_until_a_pole_agrees() -> None:
    m = lost()
    assert m.integrity.trust is Trust.NONE
    assert f"re-acquiring: 0 of {REACQUIRE_POLES} poles agree" in reason(m)
    for _ in range(20):  # scans without near detections, however confident the pose
        scan(m)
        m.assess(0.0)
    assert m.integrity.trust is Trust.NONE and m.reacquiring


@pytest.mark.parametrize(("moves", "trust"), [
    ([(0.3, 0.0)], Trust.CAUTION),
    ([(0.3, 0.4)], Trust.CAUTION),  # 0.5 m: no more than REACQUIRE_JUMP_M
    ([(0.3, 0.41)], Trust.NONE),  # 0.5015 m
    ([(0.4, 0.0), (0.4, 0.0)], Trust.NONE),  # 0.8 m in two updates
    ([(0.4, 0.0), (-0.4, 0.0), (0.0, 0.45)], Trust.CAUTION),  # there and back: 0.45 m
])
def test_one_agreeing_pole_allows_caution_if_the_jump_is_small(
        moves: list[tuple[float, float]], trust: Trust) -> None:
    m = lost()
    scan(m, (1, M))
    for dx, dy in moves:
        m.moved(dx, dy)
    m.assess(SMALL_STD)
    assert m.integrity.trust is trust
    assert m.reacquiring


def test_the_jump_counts_only_while_re_acquiring() -> None:
    m = monitor()
    m.moved(5.0, 5.0)  # before the loss
    for _ in range(3):
        scan(m, (1, OUT), (2, OUT))
    m.moved(0.2, 0.0)
    scan(m, (1, M))
    m.assess(SMALL_STD)
    assert m.integrity.trust is Trust.CAUTION
    assert f"re-acquiring: 1 of {REACQUIRE_POLES} poles agree" in reason(m)
    assert "6 of the last 6 pole detections disagreed" in reason(m)  # why it was lost


def test_a_second_loss_starts_the_jump_over() -> None:
    m = lost()
    m.moved(2.0, 0.0)
    for _ in range(3):
        scan(m, (1, OUT), (2, OUT), matched=True)
    assert m.relocalisations == 2
    scan(m, (1, M))
    m.assess(SMALL_STD)
    assert m.integrity.trust is Trust.CAUTION


@pytest.mark.parametrize("jump_m", [0.1, 3.0])
def test_agreeing_poles_restore_full_trust(jump_m: float) -> None:
    m = lost()
    m.moved(jump_m, 0.0)
    for _ in range(5):  # one pole, again and again: still one pole
        scan(m, (1, M))
        m.assess(SMALL_STD)
        assert m.integrity.trust is not Trust.FULL and m.reacquiring
    scan(m, (2, M))
    m.assess(SMALL_STD)
    assert m.integrity.trust is Trust.FULL and m.integrity.reason is None
    assert not m.reacquiring and m.relocalisations == 1


def test_two_poles_in_one_scan_restore_full_trust_at_once() -> None:
    m = lost()
    scan(m, (1, M), (2, M))
    m.assess(SMALL_STD)
    assert m.integrity.trust is Trust.FULL


def test_a_disagreeing_pole_restarts_the_count() -> None:
    m = lost()
    scan(m, (1, M))
    m.assess(SMALL_STD)
    assert m.integrity.trust is Trust.CAUTION
    scan(m, (2, OUT), matched=False)
    m.assess(SMALL_STD)
    assert m.integrity.trust is Trust.NONE
    assert f"re-acquiring: 0 of {REACQUIRE_POLES} poles agree" in reason(m)
    scan(m, (2, M))  # pole 1's agreement was forgotten: one pole agrees
    m.assess(SMALL_STD)
    assert m.integrity.trust is Trust.CAUTION
    assert f"re-acquiring: 1 of {REACQUIRE_POLES} poles agree" in reason(m)
    scan(m, (1, M))
    m.assess(SMALL_STD)
    assert m.integrity.trust is Trust.FULL


def test_a_large_uncertainty_stops_a_re_acquiring_vehicle() -> None:
    m = lost()
    scan(m, (1, M))
    m.assess(0.7)
    assert m.integrity.trust is Trust.NONE
    assert "position uncertainty 0.700 m > 0.6 m" in reason(m)
    assert "disagreed with the pose" in reason(m)


def test_the_reason_counts_the_poles_that_agree() -> None:
    m = lost()
    m.moved(1.0, 0.0)  # too large a jump: one agreeing pole leaves no trust
    scan(m, (1, M))
    m.assess(SMALL_STD)
    assert m.integrity.trust is Trust.NONE
    assert f"re-acquiring: 1 of {REACQUIRE_POLES} poles agree" in reason(m)


def test_re_acquired_trust_is_full_below_the_caution_threshold() -> None:
    m = lost()
    scan(m, (1, M))
    m.assess(0.25)
    assert m.integrity.trust is Trust.CAUTION  # re-acquiring, 1 pole
    scan(m, (2, M))
    m.assess(0.25)  # below caution_position_std_m: the level was not set by uncertainty
    assert m.integrity.trust is Trust.FULL, m.integrity.reason


# ---------------------------------------------------------------------- covariance


@pytest.mark.parametrize(("stds", "expected"), [
    # caution above 0.3 m, left below 0.8 x 0.3 = 0.24 m
    ([0.3, 0.301, 0.25, 0.241, 0.239], "FCCCF"),
    # stop above 0.6 m, left below 0.8 x 0.6 = 0.48 m (to caution, itself left below 0.24)
    ([0.6, 0.601, 0.5, 0.481, 0.479, 0.25, 0.2], "CNNNCCF"),
    # from full trust, straight to stop, straight back to full
    ([0.1, 5.0, 0.1], "FNF"),
    # caution does not stop below 0.6 m, stop returns to caution, not to full
    ([0.35, 0.59, 0.61, 0.3], "CCNC"),
])
def test_thresholds_of_the_uncertainty_with_hysteresis(stds: Sequence[float], expected: str
                                                       ) -> None:
    m = monitor()
    got = ""
    for std in stds:
        m.assess(std)
        got += m.integrity.trust.name[0]
    assert got == expected


def test_the_reason_of_uncertainty_names_it_and_its_threshold() -> None:
    m = monitor()
    m.assess(0.42)
    assert m.integrity.trust is Trust.CAUTION
    assert reason(m) == "position uncertainty 0.420 m > 0.3 m"
    m.assess(0.75)
    assert m.integrity.trust is Trust.NONE
    assert reason(m) == "position uncertainty 0.750 m > 0.6 m"
    m.assess(0.1)
    assert m.integrity.reason is None


def test_without_a_config_only_the_gyro_withdraws_trust() -> None:
    m = monitor(None)
    m.assess(100.0)  # the covariance is not watched
    assert m.integrity.trust is Trust.FULL
    for _ in range(30):  # nor the consistency of matches (the scans matched other poles)
        scan(m, (1, OUT), (2, OUT), matched=True)
    assert m.relocalisations == 0
    for _ in range(SILENT_SCANS):  # the silence test is, but trust stays full
        scan(m, (1, OUT), (2, OUT))
    assert m.relocalisations == 1 and m.reacquiring
    m.assess(100.0)
    assert m.integrity.trust is Trust.FULL
    for _ in range(GYRO_FAULT_READINGS):
        m.gyro(False)
    assert m.integrity.trust is Trust.NONE and "gyro" in reason(m)
