"""Safety metrics from ground truth: TTC, distances, conflicts, PET, braking, the summary.

Every expected number is derived by hand in a comment next to it. Unless told otherwise the
cybercar (ego) is 2.4 m x 1.2 m (half 1.2 x 0.6), its centre 0.85 m ahead of its rear axle,
driving east along y = 0; pedestrians have a radius of 0.3 m; cars are 4.5 m x 1.8 m (half
2.25 x 0.9).
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cosim.footprints import Footprints, Outline, RoadUserState, footprint_gaps
from cosim.geometry import rectangle_circle_distance, rectangle_corners, rectangles_overlap
from cosim.metrics.encroachment import post_encroachment_times
from cosim.metrics.safety import (
    SAFETY_KEYS,
    at_fault,
    emergency_stops,
    minimum_distances,
    safety_metrics,
    speed_limits_along,
    time_stopped_s,
)
from cosim.metrics.truth import EgoTrack, as_neighbour_arrays
from cosim.metrics.ttc import conflicts, time_to_collision, time_to_collision_many

EGO_L, EGO_W, REAR_TO_CENTRE = 2.4, 1.2, 0.85
EGO = Outline(EGO_L, EGO_W, 0.35)  # centre 1.2 - 0.35 = 0.85 m ahead of the rear axle
CAR_L, CAR_W = 4.5, 1.8
R_PED = 0.3


def ego_at(x: float, y: float = 0.0, heading: float = 0.0, speed: float = 0.0
           ) -> RoadUserState:
    """The ego's footprint with its centre at (x, y)."""
    return RoadUserState(x, y, heading, speed, EGO_L, EGO_W)


def car_at(x: float, y: float, heading: float, speed: float) -> RoadUserState:
    return RoadUserState(x, y, heading, speed, CAR_L, CAR_W)


def ped_at(x: float, y: float, heading: float, speed: float) -> RoadUserState:
    return RoadUserState.pedestrian(x, y, heading, speed, R_PED)


def straight_ego(duration_s: float, centre_x0: float, speed: float, hz: float = 30.0
                 ) -> EgoTrack:
    """Ego driving east along y = 0 at constant speed; centre at centre_x0 at t = 0."""
    t = np.arange(round(duration_s * hz) + 1) / hz
    centre = centre_x0 + speed * t
    return EgoTrack(t, centre - REAR_TO_CENTRE, np.zeros_like(t), np.zeros_like(t),
                    np.full_like(t, speed), EGO)


def user_rows(other: str, kind: str, t: np.ndarray, x: np.ndarray, y: np.ndarray,
              heading: Any, speed: Any, length: float, width: float) -> pd.DataFrame:
    n = len(t)
    return pd.DataFrame({
        "t": t, "other": other, "kind": kind, "x": x, "y": y,
        "heading": np.broadcast_to(heading, n).astype(float),
        "speed": np.broadcast_to(speed, n).astype(float),
        "length": length, "width": width})


def times_10hz(duration_s: float) -> np.ndarray:
    return np.arange(round(duration_s * 10) + 1) / 10.0


# ---------------------------------------------------------------------- TTC


def test_ttc_head_on_rectangles() -> None:
    # ego centre (0, 0) east at 3 m/s; car centre (20, 0) west at 5 m/s, same axis.
    # gap = 20 - 1.2 - 2.25 = 16.55 m, closing speed 3 + 5 = 8 m/s -> TTC = 2.06875 s
    ttc = time_to_collision(ego_at(0, 0, 0, 3), car_at(20, 0, math.pi, 5))
    assert ttc == pytest.approx(16.55 / 8, abs=1e-6)


def test_ttc_pedestrian_crossing_in_front() -> None:
    # ego centre (0, 0) east at 2 m/s, front edge at x = 1.2 + 2t, |y| <= 0.6.
    # Pedestrian r = 0.3 at (6.2, -2) walking north at 1 m/s: its centre is at
    # (6.2, -2 + t). It meets the front edge when 6.2 - 0.3 = 1.2 + 2t -> t = 2.35 s,
    # and then its centre is at y = 0.35, within the edge |y| <= 0.6. Earlier, its centre
    # is within |y| <= 0.6 + 0.3 only from t = 1.1 on, when x - 1.2 - 2t = 2.8 > 0.3: no
    # earlier contact with a side or a corner. TTC = 2.35 s.
    ego, ped = ego_at(0, 0, 0, 2), ped_at(6.2, -2, math.pi / 2, 1)
    ttc = time_to_collision(ego, ped)
    assert ttc == pytest.approx(2.35, abs=1e-6)
    # cross-check with the geometry module, 0.01 s either side
    for dt, touching in ((-0.01, False), (0.01, True)):
        t = ttc + dt
        corners = rectangle_corners(np.array([2 * t]), np.array([0.0]), np.array([0.0]),
                                    np.array([EGO_L]), np.array([EGO_W]))[0]
        gap = rectangle_circle_distance(corners, np.array([6.2]), np.array([-2 + t]))[0]
        assert bool(gap <= R_PED) is touching


def test_ttc_perpendicular_car_crossing() -> None:
    # ego centre (0, 0) east at 5 m/s; car centre (10, -10) heading north at 5 m/s: both
    # axis-aligned, the car's half extents are 0.9 in x and 2.25 in y. Car relative to the
    # ego: (10 - 5t, -10 + 5t). Overlap in x: |10 - 5t| <= 1.2 + 0.9 = 2.1 -> t in
    # [1.58, 2.42]; in y: |-10 + 5t| <= 0.6 + 2.25 = 2.85 -> t in [1.43, 2.57].
    # First contact when both hold: TTC = 1.58 s.
    ttc = time_to_collision(ego_at(0, 0, 0, 5), car_at(10, -10, math.pi / 2, 5))
    assert ttc == pytest.approx(1.58, abs=1e-6)


def test_ttc_follower_faster_than_leader() -> None:
    # ego centre (0, 0) east at 3 m/s behind a car centred at (10, 0) east at 1 m/s:
    # gap = 10 - 1.2 - 2.25 = 6.55 m, closing 2 m/s -> TTC = 3.275 s
    assert time_to_collision(ego_at(0, 0, 0, 3), car_at(10, 0, 0, 1)) == pytest.approx(3.275)
    # the same gap with the ego as the slow leader and the car behind it (centre at -10):
    # gap = 10 - 1.2 - 2.25 = 6.55 m, closing 4 - 1 = 3 m/s -> TTC = 2.18333 s
    assert time_to_collision(ego_at(0, 0, 0, 1), car_at(-10, 0, 0, 4)) == pytest.approx(
        6.55 / 3)


@pytest.mark.parametrize(("ego", "other"), [
    # diverging: the car ahead drives away faster
    (ego_at(0, 0, 0, 2), car_at(10, 0, 0, 4)),
    # diverging at right angles: the pedestrian walks away from the ego's lane
    (ego_at(0, 0, 0, 2), ped_at(5, 2, math.pi / 2, 1.4)),
    # parallel, same speed, next lane (3 m apart, 3 - 0.6 - 0.9 = 1.5 m gap)
    (ego_at(0, 0, 0, 5), car_at(2, 3, 0, 5)),
    # passing in the opposite lane
    (ego_at(0, 0, 0, 5), car_at(30, 3, math.pi, 10)),
    # both at rest, apart
    (ego_at(0, 0, 0, 0), car_at(4, 0, 0, 0)),
    # head-on but 100 m away at 2 m/s closing: contact after 48.3 s, beyond the horizon
    (ego_at(0, 0, 0, 1), car_at(100, 0, math.pi, 1)),
])
def test_ttc_no_collision_is_inf(ego: RoadUserState, other: RoadUserState) -> None:
    assert time_to_collision(ego, other) == math.inf


def test_ttc_horizon() -> None:
    # gap 100 - 1.2 - 2.25 = 96.55 m closing at 2 m/s: 48.275 s, found with a long horizon
    ttc = time_to_collision(ego_at(0, 0, 0, 1), car_at(100, 0, math.pi, 1), horizon_s=60)
    assert ttc == pytest.approx(48.275)


def test_ttc_already_overlapping_is_zero() -> None:
    # the car's rear edge midpoint, 2.25 m behind its centre along 0.3 rad, lies at
    # (2.5 - 2.25 cos 0.3, 0.5 - 2.25 sin 0.3) = (0.35, -0.16): inside the ego
    assert time_to_collision(ego_at(0, 0, 0, 2), car_at(2.5, 0.5, 0.3, 1)) == 0.0
    assert time_to_collision(ego_at(0, 0, 0, 0), ped_at(1.4, 0, 0, 1)) == 0.0
    # touching counts: front edge at 1.2, the car's rear edge at 3.45 - 2.25 = 1.2
    assert time_to_collision(ego_at(0, 0, 0, 0), car_at(3.45, 0, 0, 0)) == 0.0


def test_ttc_two_pedestrians() -> None:
    # circles of radius 0.3 head-on, centres 5 m apart closing at 2 m/s: (5 - 0.6) / 2 = 2.2
    a, b = ped_at(0, 0, 0, 1), ped_at(5, 0, math.pi, 1)
    assert time_to_collision(a, b) == pytest.approx(2.2)


def test_ttc_vectorised_matches_scalar() -> None:
    pairs = [(ego_at(0, 0, 0, 3), car_at(20, 0, math.pi, 5)),
             (ego_at(0, 0, 0, 2), ped_at(6.2, -2, math.pi / 2, 1)),
             (ego_at(0, 0, 0, 5), car_at(10, -10, math.pi / 2, 5)),
             (ego_at(0, 0, 0, 5), car_at(2, 3, 0, 5))]
    many = time_to_collision_many(Footprints.from_states([p[0] for p in pairs]),
                                  Footprints.from_states([p[1] for p in pairs]))
    assert many.tolist() == [time_to_collision(*p) for p in pairs]


def _brute_first_contact(ego: RoadUserState, other: RoadUserState, horizon: float,
                         dt: float) -> float | None:
    """First sampled time of overlap, from cosim.geometry, in the ego's frame of motion."""
    t = np.arange(round(horizon / dt) + 1) * dt
    wx = other.speed_mps * math.cos(other.heading_rad) - ego.speed_mps * math.cos(
        ego.heading_rad)
    wy = other.speed_mps * math.sin(other.heading_rad) - ego.speed_mps * math.sin(
        ego.heading_rad)
    ox, oy = other.x_m + wx * t, other.y_m + wy * t
    ego_corners = rectangle_corners(np.array([ego.x_m]), np.array([ego.y_m]),
                                    np.array([ego.heading_rad]), np.array([ego.length_m]),
                                    np.array([ego.width_m]))[0]
    if other.circle:
        hit = rectangle_circle_distance(ego_corners, ox, oy) <= 0.5 * other.width_m
    else:
        n = len(t)
        corners = rectangle_corners(ox, oy, np.full(n, other.heading_rad),
                                    np.full(n, other.length_m), np.full(n, other.width_m))
        hit = rectangles_overlap(ego_corners, corners)
    idx = np.flatnonzero(hit)
    return float(t[idx[0]]) if len(idx) else None


@settings(max_examples=80, deadline=None)
@given(x=st.floats(-15, 15), y=st.floats(-15, 15), h_ego=st.floats(-math.pi, math.pi),
       h_other=st.floats(-math.pi, math.pi), v_ego=st.floats(0, 6), v_other=st.floats(0, 6),
       length=st.floats(0.4, 6), width=st.floats(0.4, 2.5), circle=st.booleans())
def test_ttc_agrees_with_sampled_overlap(x: float, y: float, h_ego: float, h_other: float,
                                         v_ego: float, v_other: float, length: float,
                                         width: float, circle: bool) -> None:
    # the exact TTC against the first overlap found by sampling every 2 ms with
    # cosim.geometry: it may not be later, nor earlier by more than one step (<= 0.01 s).
    ego = ego_at(0.0, 0.0, h_ego, v_ego)
    other = (RoadUserState.pedestrian(x, y, h_other, v_other, 0.5 * width) if circle
             else RoadUserState(x, y, h_other, v_other, length, width))
    dt = 0.002
    ttc = time_to_collision(ego, other, horizon_s=10.0)
    brute = _brute_first_contact(ego, other, 10.0, dt)
    if brute is not None:
        assert brute - dt - 1e-9 <= ttc <= brute + 1e-9
    elif math.isfinite(ttc):
        # a graze shorter than the sampling step: the footprints do touch at the TTC
        t = ttc
        moved_ego = RoadUserState(ego.x_m + v_ego * math.cos(h_ego) * t,
                                  ego.y_m + v_ego * math.sin(h_ego) * t, h_ego, 0, EGO_L,
                                  EGO_W)
        moved = RoadUserState(x + v_other * math.cos(h_other) * t,
                              y + v_other * math.sin(h_other) * t, h_other, 0,
                              other.length_m, other.width_m, other.circle)
        gap = footprint_gaps(Footprints.from_states([moved_ego]),
                             Footprints.from_states([moved]))[0]
        assert gap < 1e-6


# ---------------------------------------------------------------------- ego track


def test_ego_track_sampling() -> None:
    # heading from 3.0 to -3.0 rad: the short way round goes through pi, so the midpoint is
    # +-pi (not 0); x and speed are interpolated linearly
    ego = EgoTrack(np.array([0.0, 1.0]), np.array([0.0, 2.0]), np.zeros(2),
                   np.array([3.0, -3.0]), np.array([1.0, 3.0]), EGO)
    mid = ego.sample([0.5])
    assert abs(mid.heading[0]) == pytest.approx(math.pi)
    assert mid.x[0] == pytest.approx(1.0) and mid.speed[0] == pytest.approx(2.0)
    near = ego.sample([0.2, 0.9], method="nearest")
    assert near.x.tolist() == [0.0, 2.0]
    # footprint centre 0.85 m ahead of the rear axle, along the heading (here 3.0 rad)
    assert ego.footprints().x[0] == pytest.approx(0.85 * math.cos(3.0))
    with pytest.raises(ValueError, match="increasing"):
        EgoTrack(np.array([1.0, 0.0]), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2),
                 EGO)


# ---------------------------------------------------------------------- minimum distances


def test_minimum_distances() -> None:
    # ego centre x = -10 + 2t on y = 0 for 10 s (alongside x = 0 around t = 5).
    ego = straight_ego(10, -10, 2)
    t = times_10hz(10)
    # a pedestrian walking west along y = 2 (centre x = 7 - 1.4t): alongside the ego (centre
    # between the ego's ends) for a few samples around t = 5: gap = 2 - 0.3 - 0.6 = 1.1 m
    ped = user_rows("p", "pedestrian", t, 7 - 1.4 * t, np.full_like(t, 2.0), math.pi, 1.4,
                    2 * R_PED, 2 * R_PED)
    # a car driving west along y = -3 (centre x = 20 - 4t): gap = 3 - 0.9 - 0.6 = 1.5 m
    car = user_rows("c", "passenger", t, 20 - 4 * t, np.full_like(t, -3.0), math.pi, 4,
                    CAR_L, CAR_W)
    both = pd.concat([ped, car], ignore_index=True)
    ped_gap, car_gap = minimum_distances(ego, both)
    assert ped_gap == pytest.approx(1.1)
    assert car_gap == pytest.approx(1.5)
    assert minimum_distances(ego, ped) == (pytest.approx(1.1), None)
    assert minimum_distances(ego, pa.Table.from_pandas(car)) == (None, pytest.approx(1.5))
    assert minimum_distances(ego, None) == (None, None)


def test_footprint_gap_rotated_and_touching() -> None:
    # a 2 m x 2 m square turned by 45 deg, centred on (1.2 + 0.5 + sqrt 2, 0): its left
    # vertex is at x = 1.7, 0.5 m ahead of the ego's front edge (x = 1.2) -> gap 0.5 m.
    # A car whose rear edge is on the ego's front edge touches it -> 0.
    ego = Footprints.from_states([ego_at(0, 0), ego_at(0, 0)])
    others = Footprints.from_states([RoadUserState(1.7 + math.sqrt(2), 0, math.pi / 4, 0, 2, 2),
                                     car_at(3.45, 0, 0, 0)])
    assert footprint_gaps(ego, others) == pytest.approx([0.5, 0.0])


# ---------------------------------------------------------------------- conflicts


def test_conflict_pedestrian_on_collision_course() -> None:
    # ego centre x = -20 + 2t on y = 0 (front edge at -18.8 + 2t). A pedestrian walks north
    # on x = 0 at 1 m/s, centre y = -9.25 + t, and stops at t = 8 (y = -1.25, 0.35 m from
    # the ego's side as it passes: no contact).
    # While both walk/drive on, the contact would come when the front edge is 0.3 m short
    # of x = 0 (-18.8 + 2t = -0.3 -> t = 9.25) with the pedestrian centred on the lane
    # (y = 0): at sample time t, TTC = 9.25 - t. It is below 1.5 s from t > 7.75, i.e. at
    # samples 7.8, 7.9, 8.0; after the stop the pedestrian is out of the ego's swept band
    # (|y| <= 0.9) and TTC is inf. One episode, start 7.8, end 8.0, min TTC 1.25 s at 8.0,
    # ego at 2 m/s, pedestrian at 1 m/s.
    ego = straight_ego(20, -20, 2)
    t = times_10hz(20)
    y = -9.25 + np.minimum(t, 8.0)
    ped = user_rows("p1", "pedestrian", t, np.zeros_like(t), y, math.pi / 2,
                    np.where(t <= 8.0, 1.0, 0.0), 2 * R_PED, 2 * R_PED)
    found = conflicts(ego, ped)
    assert len(found) == 1
    c = found[0]
    assert (c.other, c.kind) == ("p1", "pedestrian")
    assert c.start_s == pytest.approx(7.8) and c.end_s == pytest.approx(8.0)
    assert c.min_ttc_s == pytest.approx(1.25, abs=1e-6)
    assert c.t_min_ttc_s == pytest.approx(8.0)
    assert (c.cybercar_speed_mps, c.other_speed_mps) == (pytest.approx(2.0), 1.0)


def test_two_approaches_give_two_episodes() -> None:
    # ego at rest, centre (0, 0): contact when a pedestrian walking west on y = 0 has its
    # centre at x = 1.2 + 0.3 = 1.5, so TTC = (x - 1.5) / 1 while it walks west at 1 m/s.
    # t in [0, 3): x = 5.55 - t walking west    -> TTC = 4.05 - t, < 1.5 at t = 2.6 .. 2.9
    # t in [3, 5): stands at 2.55               -> inf
    # t in [5, 8): walks back east              -> inf
    # t in [8, 11): x = 5.55 - (t - 8) west      -> TTC < 1.5 at t = 10.6 .. 10.9
    # t >= 11: stands                           -> inf
    # Two episodes, each with min TTC 4.05 - 2.9 = 1.15 s (at 2.9 and at 10.9).
    ego = EgoTrack(np.array([0.0, 12.0]), np.full(2, -REAR_TO_CENTRE), np.zeros(2),
                   np.zeros(2), np.zeros(2), EGO)
    t = times_10hz(12)
    x = np.select([t < 3, t < 5, t < 8, t < 11], [5.55 - t, 2.55, 2.55 + (t - 5), 13.55 - t],
                  2.55)
    heading = np.where((t >= 5) & (t < 8), 0.0, math.pi)
    speed = np.where((t < 3) | ((t >= 5) & (t < 11)), 1.0, 0.0)
    ped = user_rows("p", "pedestrian", t, x, np.zeros_like(t), heading, speed, 0.6, 0.6)
    found = conflicts(ego, pa.Table.from_pandas(ped))
    assert [(c.start_s, c.end_s) for c in found] == [
        (pytest.approx(2.6), pytest.approx(2.9)), (pytest.approx(10.6), pytest.approx(10.9))]
    assert [c.min_ttc_s for c in found] == [pytest.approx(1.15), pytest.approx(1.15)]
    assert [c.t_min_ttc_s for c in found] == [pytest.approx(2.9), pytest.approx(10.9)]


def test_conflict_ends_when_the_user_disappears() -> None:
    # ego at rest, centre (0, 0); a car centred at x = 10 - 2t drives west at 2 m/s:
    # gap = x - 1.2 - 2.25, TTC = (6.55 - 2t) / 2 = 3.275 - t, < 1.5 from t = 1.8. Its rows
    # between 2.1 and 2.4 are missing (out of sight for 0.5 s > 1.5 sampling periods):
    # episodes [1.8, 2.0] (min 3.275 - 2.0 = 1.275) and [2.5, 3.2] (min 0.075 at 3.2).
    ego = EgoTrack(np.array([0.0, 5.0]), np.full(2, -REAR_TO_CENTRE), np.zeros(2),
                   np.zeros(2), np.zeros(2), EGO)
    t = times_10hz(3.2)
    t = t[(t < 2.05) | (t > 2.45)]
    car = user_rows("c", "passenger", t, 10 - 2 * t, np.zeros_like(t), math.pi, 2.0, CAR_L,
                    CAR_W)
    found = conflicts(ego, car)
    assert [(c.start_s, c.end_s) for c in found] == [
        (pytest.approx(1.8), pytest.approx(2.0)), (pytest.approx(2.5), pytest.approx(3.2))]
    assert [c.min_ttc_s for c in found] == [pytest.approx(1.275), pytest.approx(0.075)]


# ---------------------------------------------------------------------- PET


def crossing_pedestrian(y0: float, name: str = "p") -> pd.DataFrame:
    """A pedestrian walking north on x = 0 at 1 m/s, centre y = y0 + t, 10 Hz, 0..20 s."""
    t = times_10hz(20)
    return user_rows(name, "pedestrian", t, np.zeros_like(t), y0 + t, math.pi / 2, 1.0,
                     2 * R_PED, 2 * R_PED)


def test_pet_cybercar_first() -> None:
    # ego centre x = -20 + 2t: it covers the crossing point (0, 0) while |x| <= 1.2, i.e.
    # t in [9.4, 10.6]. The pedestrian (y = -12 + t) covers it while |y| <= 0.3, i.e.
    # t in [11.7, 12.3]. PET = 11.7 - 10.6 = 1.1 s, the cybercar first.
    ego = straight_ego(20, -20, 2)
    (enc,) = post_encroachment_times(ego, crossing_pedestrian(-12))
    assert enc.first == "cybercar"
    assert enc.pet_s == pytest.approx(1.1, abs=0.05)
    assert (enc.x_m, enc.y_m) == (pytest.approx(0.0, abs=1e-9), pytest.approx(0.0, abs=1e-9))
    assert enc.cybercar_interval_s == (pytest.approx(9.4, abs=0.05), pytest.approx(10.6,
                                                                                  abs=0.05))


def test_pet_pedestrian_first_and_collision() -> None:
    # pedestrian y = -6 + t covers (0, 0) for t in [5.7, 6.3]; the ego from 9.4:
    # PET = 9.4 - 6.3 = 3.1 s, the pedestrian first.
    ego = straight_ego(20, -20, 2)
    (enc,) = post_encroachment_times(ego, pa.Table.from_pandas(crossing_pedestrian(-6)))
    assert enc.first == "other" and enc.kind == "pedestrian"
    assert enc.pet_s == pytest.approx(3.1, abs=0.05)
    # y = -10 + t: covers it for t in [9.7, 10.3], within the ego's [9.4, 10.6]: PET 0
    (hit,) = post_encroachment_times(ego, crossing_pedestrian(-10))
    assert hit.pet_s == 0.0 and hit.first == "cybercar"


def test_pet_crossing_car() -> None:
    # a car driving north on x = 0 at 5 m/s, centre y = -60 + 5t: it covers (0, 0) while
    # |y| <= 2.25, t in [11.55, 12.45]; the ego left it at 10.6: PET = 0.95 s.
    ego = straight_ego(20, -20, 2)
    t = times_10hz(20)
    car = user_rows("c", "passenger", t, np.zeros_like(t), -60 + 5 * t, math.pi / 2, 5.0,
                    CAR_L, CAR_W)
    (enc,) = post_encroachment_times(ego, car)
    assert enc.first == "cybercar" and enc.pet_s == pytest.approx(0.95, abs=0.05)


def test_no_pet_without_crossing() -> None:
    ego = straight_ego(20, -20, 2)
    t = times_10hz(20)
    # a walker on the pavement, parallel to the ego (y = 2)
    walker = user_rows("w", "pedestrian", t, -10 + 1.2 * t, np.full_like(t, 2.0), 0.0, 1.2,
                       0.6, 0.6)
    # a car following on the same lane, 15 m behind
    follower = user_rows("f", "passenger", t, -35 + 2 * t, np.zeros_like(t), 0.0, 2.0, CAR_L,
                         CAR_W)
    assert post_encroachment_times(ego, pd.concat([walker, follower])) == []


# ---------------------------------------------------------------------- speed profile


def test_emergency_stops_count_hard_brakes_only() -> None:
    # 30 Hz, speed knots: 5 m/s until 2 s, brake at 4 m/s^2 to 1 m/s (2 -> 3 s), cruise,
    # accelerate at 1 m/s^2 to 5 m/s (6 -> 10 s), brake at 2 m/s^2 to rest (12 -> 14.5 s).
    # One brake harder than 3 m/s^2; both harder than 1.5 m/s^2 (the acceleration never
    # counts).
    t = np.arange(16.5 * 30 + 1) / 30
    v = np.interp(t, [0, 2, 3, 6, 10, 12, 14.5, 16.5], [5, 5, 1, 1, 5, 5, 0, 0])
    assert emergency_stops(t, v) == 1
    assert emergency_stops(t, v, decel_threshold_mps2=1.5) == 2


def test_quantised_speed_noise_is_not_braking() -> None:
    # 3.03 m/s with 0.05 m/s noise, quantised to 0.1 m/s at 30 Hz: the raw differences
    # reach 0.2 / (1/30) = 6 m/s^2, but over a 0.2 s window a few quanta make < 3 m/s^2.
    rng = np.random.default_rng(4)
    t = np.arange(60 * 30) / 30
    v = np.round((3.03 + 0.05 * rng.standard_normal(len(t))) / 0.1) * 0.1
    assert (-np.diff(v) / np.diff(t)).max() > 3.0
    assert emergency_stops(t, v) == 0


def test_time_stopped() -> None:
    # 10 Hz, stopped (0 m/s) at the samples 0.0 .. 2.0 and 5.0 .. 6.0, 1 m/s otherwise.
    # Intervals stopped at both ends: 20 + 10 -> 3.0 s; stopped at one end only (half):
    # 2.0-2.1, 4.9-5.0, 6.0-6.1 -> 3 x 0.05 s. Total 3.15 s.
    t = times_10hz(8)
    v = np.where((t <= 2.0 + 1e-9) | ((t >= 5.0 - 1e-9) & (t <= 6.0 + 1e-9)), 0.0, 1.0)
    assert time_stopped_s(t, v) == pytest.approx(3.15)
    assert time_stopped_s(t, np.full_like(t, 2.0)) == 0.0


# ---------------------------------------------------------------------- summary


def stopping_pedestrian() -> pd.DataFrame:
    """The pedestrian of test_conflict_pedestrian_on_collision_course (stops at y = -1.25)."""
    t = times_10hz(20)
    return user_rows("p2", "pedestrian", t, np.zeros_like(t), -9.25 + np.minimum(t, 8.0),
                     math.pi / 2, np.where(t <= 8.0, 1.0, 0.0), 2 * R_PED, 2 * R_PED)


def test_safety_metrics_small_run() -> None:
    # ego 2 m/s for 20 s (40 m), departs 0, arrives 20: mean speed 2 m/s, no stop, no brake.
    # - pedestrian p crosses ahead: PET 3.1 s (see test_pet_pedestrian_first_and_collision);
    #   it clears the lane (|y| <= 0.9 for t in [5.1, 6.9]) with the ego 8 m away: TTC inf;
    # - pedestrian p2 walks towards the lane and stops beside it: one conflict, min TTC 1.25 s
    #   (see test_conflict_pedestrian_on_collision_course); standing at y = -1.25 as the ego
    #   passes, its gap is 1.25 - 0.3 - 0.6 = 0.35 m; its path ends before the ego's: no PET;
    # - a car follows 15 m behind at the same speed: gap 15 - 1.2 - 2.25 = 11.55 m, TTC inf.
    # Two contacts, one with the cybercar at rest: 2 collisions, 1 at fault.
    ego = straight_ego(20, -20, 2)
    t = times_10hz(20)
    follower = user_rows("f", "passenger", t, -35 + 2 * t, np.zeros_like(t), 0.0, 2.0, CAR_L,
                         CAR_W)
    users = pd.concat([crossing_pedestrian(-6), stopping_pedestrian(), follower],
                      ignore_index=True)
    contacts = [
        {"t": 3.0, "other": "x", "kind": "passenger", "cybercar_speed_mps": 0.0,
         "other_speed_mps": 3.0},
        {"t": 9.0, "other": "y", "kind": "pedestrian", "cybercar_speed_mps": 1.5,
         "other_speed_mps": 1.0},
    ]
    out = safety_metrics(ego, pa.Table.from_pandas(users), contacts, 0.0, 20.0)
    assert tuple(out) == SAFETY_KEYS
    json.dumps(out, allow_nan=False)
    for key in ("collisions", "collisions_at_fault", "conflicts_ttc_below_1_5s",
                "emergency_stops"):
        assert type(out[key]) is int
    for key, value in out.items():
        if key != "collisions_by_class":
            assert value is None or type(value) in (int, float), key
    assert out["collisions"] == 2 and out["collisions_at_fault"] == 1
    # a car into the standing cybercar; an older event (no closing speed) with the cybercar
    # at 1.5 m/s: at fault
    assert out["collisions_by_class"] == {
        "cybercar_at_fault": 1, "vehicle_into_cybercar": 1, "jammed_pedestrian": 0,
        "on_crossing": 0, "pedestrian_into_standing": 0, "pedestrian_into_moving": 0}
    assert out["travel_time_s"] == pytest.approx(20.0)
    assert out["mean_speed_mps"] == pytest.approx(2.0)
    assert out["time_stopped_s"] == 0.0 and out["emergency_stops"] == 0
    assert out["post_encroachment_time_min_s"] == pytest.approx(3.1, abs=0.05)
    assert out["min_distance_pedestrian_m"] == pytest.approx(0.35)
    assert out["min_distance_vehicle_m"] == pytest.approx(11.55)
    assert out["min_ttc_s"] == pytest.approx(1.25, abs=1e-6)
    assert out["conflicts_ttc_below_1_5s"] == 1
    # by class: the pedestrians make the least TTC and PET; the car that follows at the
    # ego's speed never closes in and crosses no path
    assert out["min_ttc_pedestrian_s"] == out["min_ttc_s"]
    assert out["min_ttc_vehicle_s"] is None
    assert out["post_encroachment_time_pedestrian_min_s"] == out["post_encroachment_time_min_s"]
    assert out["post_encroachment_time_vehicle_min_s"] is None
    assert out["conflicts_standing"] == 0  # met at 2 m/s
    assert out["time_stopped_after_calibration_s"] == 0.0


def test_a_conflict_met_standing_and_the_time_stopped_after_the_calibration() -> None:
    # the ego stands 5 s to calibrate, then 15 s more. The pedestrian of
    # test_conflict_pedestrian_on_collision_course walks at it at 1 m/s and stops 0.35 m
    # from its side: TTC 0.35 s at its last step. A car passes head-on in the next lane
    # (TTC inf); another comes head-on in the ego's lane at 3 m/s and stops 2 m short (its
    # last sample moving, 2.15 m short). Both conflicts are met standing.
    t30 = np.arange(20 * 30 + 1) / 30.0
    ego = EgoTrack(t30, np.full_like(t30, -REAR_TO_CENTRE), np.zeros_like(t30),
                   np.zeros_like(t30), np.zeros_like(t30), EGO)
    t = times_10hz(20)
    passing = user_rows("c", "passenger", t, 30.0 - 3.0 * t, np.full_like(t, 3.5), math.pi,
                        3.0, CAR_L, CAR_W)
    gap_x = np.maximum(20.0 - 3.0 * t, 0.5 * EGO_L + 0.5 * CAR_L + 2.0)
    oncoming = user_rows("d", "passenger", t, gap_x, np.zeros_like(t), math.pi,
                         np.where(gap_x > gap_x.min(), 3.0, 0.0), CAR_L, CAR_W)
    users = pd.concat([stopping_pedestrian(), passing, oncoming], ignore_index=True)
    out = safety_metrics(ego, pa.Table.from_pandas(users), [], 0.0, None, calibration_s=5.0)
    assert out["time_stopped_s"] == pytest.approx(20.0)
    assert out["time_stopped_after_calibration_s"] == pytest.approx(15.0)
    assert out["min_ttc_pedestrian_s"] == pytest.approx(0.35, abs=1e-6)
    assert out["min_ttc_vehicle_s"] == pytest.approx(2.15 / 3.0, abs=1e-6)  # 2.15 m at 3 m/s
    assert out["min_ttc_s"] == out["min_ttc_pedestrian_s"]
    assert out["conflicts_ttc_below_1_5s"] == 2
    assert out["conflicts_standing"] == 2


def test_neighbours_of_one_cybercar_from_parquet_schema() -> None:
    # neighbours.parquet holds every cybercar's rows, with dictionary-encoded strings: only
    # those of the named cybercar are used (here c2's car would touch the ego: gap 0)
    ego = straight_ego(20, -20, 2)
    t = times_10hz(20)
    mine = user_rows("f", "passenger", t, -35 + 2 * t, np.zeros_like(t), 0.0, 2.0, CAR_L,
                     CAR_W).assign(cybercar="c1")
    theirs = user_rows("g", "passenger", t, -20 + 2 * t, np.zeros_like(t), 0.0, 2.0, CAR_L,
                       CAR_W).assign(cybercar="c2")
    table = pa.Table.from_pandas(pd.concat([mine, theirs], ignore_index=True))
    table = table.set_column(table.schema.get_field_index("kind"), "kind",
                             table.column("kind").dictionary_encode())
    table = table.set_column(table.schema.get_field_index("cybercar"), "cybercar",
                             table.column("cybercar").dictionary_encode())
    users = as_neighbour_arrays(table, cybercar_id="c1")
    assert set(users.other.tolist()) == {"f"} and len(users) == len(t)
    assert minimum_distances(ego, users) == (None, pytest.approx(11.55))


def test_safety_metrics_no_arrival_no_neighbours() -> None:
    # never arrived: travel time to the last sample, 10 s; no road user: distances, TTC and
    # PET are None (not inf)
    ego = straight_ego(10, 0, 1.5)
    empty = pd.DataFrame({c: [] for c in ("t", "other", "kind", "x", "y", "heading", "speed",
                                          "length", "width")})
    for users in (empty, None):
        out = safety_metrics(ego, users, [], 0.0, None)
        json.dumps(out, allow_nan=False)
        assert out["travel_time_s"] == pytest.approx(10.0)
        assert out["mean_speed_mps"] == pytest.approx(1.5)
        assert out["collisions"] == 0 and out["conflicts_ttc_below_1_5s"] == 0
        for key in ("min_distance_pedestrian_m", "min_distance_vehicle_m", "min_ttc_s",
                    "post_encroachment_time_min_s"):
            assert out[key] is None


def test_at_fault_is_driving_into_the_other_not_being_walked_into() -> None:
    walked_into = {"cybercar_speed_mps": 1.2, "cybercar_closing_mps": 0.0}
    drove_into = {"cybercar_speed_mps": 1.2, "cybercar_closing_mps": 1.1}
    old_event = {"cybercar_speed_mps": 1.2}  # recorded before closing speeds were
    assert [at_fault(e) for e in (walked_into, drove_into, old_event)] == [False, True, True]
    assert not at_fault({"cybercar_speed_mps": 0.05, "cybercar_closing_mps": 0.05})


def test_time_and_excess_above_the_speed_limit_of_the_lanes() -> None:
    # a straight 40 m path limited to 4 m/s for its first 20 m, 3 m/s after; the ego drives
    # it at 3.5 m/s: above the limit once its M passes x = 20 m, at 20 / 3.5 = 5.7 s
    ego = straight_ego(10, REAR_TO_CENTRE, 3.5)  # M from 0 to 35 m
    s = np.linspace(0.0, 40.0, 401)
    limit = np.where(s < 20.0, 4.0, 3.0)
    along = speed_limits_along(ego.x, ego.y, s, np.zeros_like(s), s, limit, loop=False)
    assert along[ego.x < 19.9].tolist() == [4.0] * int((ego.x < 19.9).sum())
    assert set(along[ego.x > 20.1].tolist()) == {3.0}
    out = safety_metrics(ego, None, [], 0.0, 10.0, speed_limit_mps=along)
    assert out["speed_limit_excess_max_mps"] == pytest.approx(0.5)
    assert out["time_above_speed_limit_s"] == pytest.approx(10.0 - 20.0 / 3.5, abs=1 / 30)
    # without the limits (a run of an older version), no verdict
    unknown = safety_metrics(ego, None, [], 0.0, 10.0)
    assert unknown["time_above_speed_limit_s"] is None
    assert unknown["speed_limit_excess_max_mps"] is None
    # never above: no time, no excess
    slow = safety_metrics(ego, None, [], 0.0, 10.0, speed_limit_mps=np.full_like(ego.t, 5.0))
    assert (slow["time_above_speed_limit_s"], slow["speed_limit_excess_max_mps"]) == (0.0, 0.0)
