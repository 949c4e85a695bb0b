"""One notion of touching: the live contacts of a run (`cosim.world.contacts`) and the safety
metrics after it, from the records (`cosim.metrics`), agree on whether the cybercar's
footprint touches a vehicle's rectangle or a pedestrian's circle, and both agree with the
distance shapely measures between the same shapes, built here from the poses.

The live side is a fresh `ContactMonitor` (a contact is reported iff the footprints touch);
the metrics side is `minimum_distances` (touching: a gap of at most `TOUCH_M`) and the
minimum TTC (0 when touching), over a standing cybercar's trajectory and a neighbours table
of the one road user, built as the recorder builds them.
"""

import math
from dataclasses import dataclass

import numpy as np
import pyarrow as pa
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, Polygon

from cosim.compile import vehicle_params
from cosim.footprints import TOUCH_M
from cosim.metrics.safety import minimum_distances
from cosim.metrics.truth import EgoTrack, as_neighbour_arrays
from cosim.metrics.ttc import min_ttc_s
from cosim.results.records import NEIGHBOUR_SCHEMA, NeighbourRow
from cosim.scenario import VehicleSpec
from cosim.world.contacts import ContactMonitor
from cosim.world.physics import VehicleParams, VehicleState
from cosim.world.road_users import RoadUsers

PARAMS = vehicle_params(VehicleSpec())
"""The default cybercar: 2.4 m x 1.2 m, its rear axle 0.35 m from the rear bumper (its
footprint centre 0.85 m ahead of the axle, its front 2.05 m)."""


@dataclass(frozen=True)
class Other:
    """One road user: a vehicle rectangle (length, width) or a pedestrian circle (radius)."""

    x: float
    y: float
    heading: float
    length: float = 0.0
    width: float = 0.0
    radius: float | None = None

    def users(self, speed_mps: float = 0.0) -> RoadUsers:
        empty = np.zeros(0)
        one = np.ones(1)
        if self.radius is None:
            return RoadUsers(
                vehicle_ids=("v",), vehicle_x_m=self.x * one, vehicle_y_m=self.y * one,
                vehicle_heading_rad=self.heading * one, vehicle_length_m=self.length * one,
                vehicle_width_m=self.width * one, vehicle_speed_mps=speed_mps * one,
                vehicle_class=("passenger",), person_ids=(), person_x_m=empty,
                person_y_m=empty, person_heading_rad=empty, person_radius_m=empty,
                person_speed_mps=empty)
        return RoadUsers(
            vehicle_ids=(), vehicle_x_m=empty, vehicle_y_m=empty, vehicle_heading_rad=empty,
            vehicle_length_m=empty, vehicle_width_m=empty, vehicle_speed_mps=empty,
            vehicle_class=(), person_ids=("p",), person_x_m=self.x * one,
            person_y_m=self.y * one, person_heading_rad=self.heading * one,
            person_radius_m=self.radius * one, person_speed_mps=speed_mps * one)


def live_contact(state: VehicleState, params: VehicleParams, other: Other) -> bool:
    """Whether the live contact check reports a contact with the road user."""
    contacts = ContactMonitor().update(state, params, other.users())
    assert len(contacts) <= 1
    return len(contacts) == 1


def neighbours_table(users: RoadUsers, t_s: float) -> pa.Table:
    """The rows of neighbours.parquet of these road users, as the recorder makes them."""
    fp = users.footprints()
    rows = [NeighbourRow(t_s, "cc", other, kind, float(fp.x[i]), float(fp.y[i]),
                         float(fp.heading[i]), float(fp.speed[i]), float(fp.length[i]),
                         float(fp.width[i]))._asdict()
            for i, (other, kind) in enumerate(zip(users.ids, users.kinds, strict=True))]
    return pa.Table.from_pylist(rows, schema=NEIGHBOUR_SCHEMA)


def metrics(state: VehicleState, params: VehicleParams, other: Other
            ) -> tuple[float, float | None]:
    """The metrics' footprint gap to the road user [m] and their minimum TTC [s], the
    cybercar standing at `state` for 0.1 s."""
    t = np.array([0.0, 0.1])
    ego = EgoTrack(t, np.full(2, state.x_m), np.full(2, state.y_m),
                   np.full(2, state.heading_rad), np.zeros(2), params.outline)
    users = as_neighbour_arrays(neighbours_table(other.users(), 0.0))
    ped, veh = minimum_distances(ego, users)
    gap = ped if other.radius is not None else veh
    assert gap is not None and (veh if other.radius is not None else ped) is None
    return gap, min_ttc_s(ego, users)


def shapely_gap(state: VehicleState, params: VehicleParams, other: Other) -> float:
    """The same distance, by shapely, between shapes built from the poses here."""
    h = state.heading_rad
    ahead = 0.5 * params.length_m - params.rear_overhang_m
    body = rectangle(state.x_m + ahead * math.cos(h), state.y_m + ahead * math.sin(h), h,
                     params.length_m, params.width_m)
    if other.radius is not None:
        return max(body.distance(Point(other.x, other.y)) - other.radius, 0.0)
    return float(body.distance(rectangle(other.x, other.y, other.heading, other.length,
                                         other.width)))


def rectangle(x: float, y: float, heading: float, length: float, width: float) -> Polygon:
    c, s = math.cos(heading), math.sin(heading)
    return Polygon([(x + a * 0.5 * length * c - b * 0.5 * width * s,
                     y + a * 0.5 * length * s + b * 0.5 * width * c)
                    for a, b in ((1, 1), (-1, 1), (-1, -1), (1, -1))])


def cybercar(length: float, width: float, overhang_fraction: float) -> VehicleParams:
    """A cybercar of this length and width [m], its rear overhang a fraction of what the
    schema allows with a wheelbase of half its length."""
    wheelbase = max(0.5 * length, 0.51)
    return vehicle_params(VehicleSpec(length_m=length, width_m=width, wheelbase_m=wheelbase,
                                      rear_overhang_m=overhang_fraction
                                      * 0.99 * (length - wheelbase)))


cybercars = st.builds(cybercar, st.floats(1.2, 6.0), st.floats(0.6, 2.5), st.floats(0.0, 1.0))
poses = st.builds(VehicleState, st.floats(-50.0, 50.0), st.floats(-50.0, 50.0),
                  st.floats(-math.pi, math.pi))
angles = st.floats(-math.pi, math.pi)


# ---------------------------------------------------------------------- random poses


@settings(max_examples=200, deadline=None, derandomize=True)
@given(params=cybercars, state=poses, distance=st.floats(0.0, 7.0), bearing=angles,
       heading=angles, length=st.floats(0.3, 12.0), width=st.floats(0.3, 3.0),
       radius=st.none() | st.floats(0.1, 0.6))
def test_live_contacts_and_metrics_agree_on_touching(
        params: VehicleParams, state: VehicleState, distance: float, bearing: float,
        heading: float, length: float, width: float, radius: float | None) -> None:
    # the road user's centre `distance` from the cybercar's rear axle, in any direction
    other = Other(state.x_m + distance * math.cos(bearing),
                  state.y_m + distance * math.sin(bearing), heading, length, width, radius)
    expected = shapely_gap(state, params, other)
    gap, ttc = metrics(state, params, other)
    assert gap == pytest.approx(expected, abs=1e-9)
    touching = gap <= TOUCH_M
    assert live_contact(state, params, other) is touching
    assert (ttc == 0.0) is touching  # standing: TTC 0 when touching, never otherwise
    assert ttc is None or touching


# ---------------------------------------------------------------------- tangent poses

GAPS = [0.0, 1e-12, 0.5 * TOUCH_M, 2.0 * TOUCH_M, 1e-6, 1e-3]
"""Gaps at and about the limit of touching [m]."""


def placed(state: VehicleState, params: VehicleParams, along: float, left: float
           ) -> tuple[float, float]:
    """The point `along` ahead of the footprint centre and `left` to its left."""
    h = state.heading_rad
    ahead = 0.5 * params.length_m - params.rear_overhang_m + along
    return (state.x_m + ahead * math.cos(h) - left * math.sin(h),
            state.y_m + ahead * math.sin(h) + left * math.cos(h))


@settings(max_examples=100, deadline=None, derandomize=True)
@given(params=cybercars, state=poses, gap=st.sampled_from(GAPS), side=st.integers(0, 3),
       quarter_turns=st.integers(0, 3), slide=st.floats(-0.9, 0.9),
       length=st.floats(0.3, 12.0), width=st.floats(0.3, 3.0))
def test_a_rectangle_at_a_gap_from_a_side(params: VehicleParams, state: VehicleState,
                                          gap: float, side: int, quarter_turns: int,
                                          slide: float, length: float, width: float) -> None:
    # a rectangle turned by quarter turns from the cybercar's heading, its near edge `gap`
    # from the cybercar's front, left, rear or right side, facing it along a part of it
    half_l, half_w = 0.5 * params.length_m, 0.5 * params.width_m
    along, across = ((0.5 * length, 0.5 * width) if quarter_turns % 2 == 0
                     else (0.5 * width, 0.5 * length))  # its half extents, cybercar frame
    if side % 2 == 0:  # front or rear
        sign = 1.0 if side == 0 else -1.0
        x, y = placed(state, params, sign * (half_l + along + gap), slide * (half_w + across))
    else:  # left or right
        sign = 1.0 if side == 1 else -1.0
        x, y = placed(state, params, slide * (half_l + along), sign * (half_w + across + gap))
    other = Other(x, y, state.heading_rad + 0.5 * math.pi * quarter_turns, length, width)
    measured, _ = metrics(state, params, other)
    assert measured == pytest.approx(gap, abs=1e-12)
    touching = gap <= TOUCH_M
    assert (measured <= TOUCH_M) is touching
    assert live_contact(state, params, other) is touching


@settings(max_examples=100, deadline=None, derandomize=True)
@given(params=cybercars, state=poses, gap=st.sampled_from(GAPS), corner=st.integers(0, 3),
       angle=st.floats(0.0, 0.5 * math.pi), radius=st.floats(0.1, 0.6))
def test_a_pedestrian_at_a_gap_from_a_corner(params: VehicleParams, state: VehicleState,
                                             gap: float, corner: int, angle: float,
                                             radius: float) -> None:
    # a circle `gap` from a corner of the cybercar, in the quarter beyond it (0 and pi/2:
    # beside the sides that meet there)
    half_l, half_w = 0.5 * params.length_m, 0.5 * params.width_m
    # not on the footprint's diagonal: there the live check misses a contact (see below)
    assume(abs(angle - math.atan2(half_w, half_l)) > 1e-3)
    sx, sy = ((1, 1), (-1, 1), (-1, -1), (1, -1))[corner]
    reach = radius + gap
    x, y = placed(state, params, sx * (half_l + reach * math.cos(angle)),
                  sy * (half_w + reach * math.sin(angle)))
    other = Other(x, y, 0.0, radius=radius)
    measured, _ = metrics(state, params, other)
    assert measured == pytest.approx(gap, abs=1e-12)
    assert live_contact(state, params, other) is (gap <= TOUCH_M)


# ---------------------------------------------------------------------- exact cases


@pytest.mark.parametrize("heading_deg", [0.0, 30.0, -135.0])
def test_a_car_one_centimetre_ahead_does_not_touch(heading_deg: float) -> None:
    h = math.radians(heading_deg)
    state = VehicleState(3.0, -7.0, h)
    # a 4.5 m x 1.8 m car on the axis, its rear 0.01 m ahead of the front at 2.05 m
    x, y = placed(state, PARAMS, 1.2 + 0.01 + 2.25, 0.0)
    car = Other(x, y, h, 4.5, 1.8)
    gap, ttc = metrics(state, PARAMS, car)
    assert gap == pytest.approx(0.01, abs=1e-9)
    assert shapely_gap(state, PARAMS, car) == pytest.approx(0.01, abs=1e-9)
    assert not live_contact(state, PARAMS, car)
    assert ttc is None


@pytest.mark.parametrize("heading_deg", [0.0, 30.0, -135.0])
def test_a_car_overlapping_by_one_centimetre_touches(heading_deg: float) -> None:
    h = math.radians(heading_deg)
    state = VehicleState(3.0, -7.0, h)
    x, y = placed(state, PARAMS, 1.2 - 0.01 + 2.25, 0.3)
    car = Other(x, y, h + 0.2, 4.5, 1.8)
    gap, ttc = metrics(state, PARAMS, car)
    assert gap == 0.0
    assert live_contact(state, PARAMS, car)
    assert ttc == 0.0


def test_a_pedestrian_tangent_to_the_side_touches() -> None:
    state = VehicleState(0.0, 0.0, 0.0, speed_mps=1.0)
    # radius 0.25 m, centred 0.6 + 0.25 m left of the footprint centre (0.85, 0)
    ped = Other(0.85, 0.85, 0.0, radius=0.25)
    gap, ttc = metrics(state, PARAMS, ped)
    assert gap <= TOUCH_M
    assert live_contact(state, PARAMS, ped)
    assert ttc == 0.0
    further = Other(0.85, 0.86, 0.0, radius=0.25)
    assert metrics(state, PARAMS, further)[0] == pytest.approx(0.01, abs=1e-9)
    assert not live_contact(state, PARAMS, further)


@pytest.mark.parametrize("radius", [None, 0.3])
def test_a_road_user_touching_a_corner_along_the_diagonal_is_a_contact(
        radius: float | None) -> None:
    # a car of the cybercar's proportions (4 m x 2 m, as 2.4 m x 1.2 m), or a pedestrian,
    # 0.5 nm from its front-left corner (2.05, 0.6), along the footprint's diagonal
    state = VehicleState(0.0, 0.0, 0.0)
    d = 0.5 * TOUCH_M
    diagonal = (2.0 / math.sqrt(5.0), 1.0 / math.sqrt(5.0))
    if radius is None:
        other = Other(2.05 + 2.0 + d * diagonal[0], 0.6 + 1.0 + d * diagonal[1], 0.0,
                      4.0, 2.0)
    else:
        other = Other(2.05 + (radius + d) * diagonal[0], 0.6 + (radius + d) * diagonal[1],
                      0.0, radius=radius)
    gap, _ = metrics(state, PARAMS, other)
    assert gap == pytest.approx(d, abs=1e-12)  # the metrics: touching
    assert live_contact(state, PARAMS, other)


@pytest.mark.parametrize(("heading", "radius"), [(0.1, None), (0.3, 0.25)])
def test_footprints_that_touch_have_a_ttc_of_zero(heading: float, radius: float | None
                                                   ) -> None:
    # a car on the axis, its rear at the front of the cybercar, or a pedestrian tangent to
    # its left side: touching, to rounding (a gap of 0 and of 1.1e-16 m)
    state = VehicleState(0.0, 0.0, heading)
    if radius is None:
        other = Other(*placed(state, PARAMS, 1.2 + 2.25, 0.0), heading, 4.5, 1.8)
    else:
        other = Other(*placed(state, PARAMS, 0.0, 0.6 + radius), 0.0, radius=radius)
    gap, ttc = metrics(state, PARAMS, other)
    assert gap <= 1e-15 and live_contact(state, PARAMS, other)
    assert ttc == 0.0
