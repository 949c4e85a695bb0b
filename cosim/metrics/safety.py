"""Safety metrics of one cybercar, from ground truth, after a run: the ``safety`` block of
summary.json.

Everything here is measured on the *true* motion recorded by the simulation: the onboard
software (what the cybercar believed) plays no part. The inputs, as arrays, are those of
`cosim.metrics.truth` (the cybercar's `EgoTrack`, the road users around it) and the contact
events of the run (computed during the run by `cosim.world.contacts`, with the footprint
geometry of `cosim.footprints` that the distances here use too).

Metrics:

- footprint-to-footprint minimum distances (`minimum_distances`);
- time to collision, its conflict episodes and the run's minimum (`cosim.metrics.ttc`),
  and the least along curved paths beside it (`cosim.metrics.ttc_curved`);
- post-encroachment times where paths cross (`cosim.metrics.encroachment`);
- what each collision was, counted by class (`cosim.metrics.collisions`);
- emergency braking episodes (`emergency_stops`) and time at standstill (`time_stopped_s`);
- the ``safety`` block itself (`safety_metrics`).

Units: distances [m], times [s], speeds [m/s], accelerations [m/s^2].
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cosim.footprints import PEDESTRIAN, footprint_gaps
from cosim.geometry import FloatArray, PolylineCursor
from cosim.metrics.collisions import at_fault, class_counts
from cosim.metrics.encroachment import post_encroachment_times
from cosim.metrics.truth import EgoTrack, as_neighbour_arrays, within_track
from cosim.metrics.ttc import conflicts, min_ttc_s, ttc_samples
from cosim.metrics.ttc_curved import curved_ttc_samples


def minimum_distances(ego: EgoTrack, neighbours: object) -> tuple[float | None, float | None]:
    """Smallest footprint gaps over the run: (to pedestrians, to vehicles) [m].

    Gaps are taken at the neighbour sample times within the ego's recorded span (the ego is
    interpolated there); 0 when the footprints touch; None for a kind never seen.
    """
    users = within_track(ego, as_neighbour_arrays(neighbours))
    if len(users) == 0:
        return None, None
    gaps = footprint_gaps(ego.sample(users.t).footprints(), users.footprints)
    walking = users.kind == PEDESTRIAN
    ped = float(gaps[walking].min()) if walking.any() else None
    veh = float(gaps[~walking].min()) if (~walking).any() else None
    return ped, veh


def _speed_profile(t: ArrayLike, speed: ArrayLike) -> tuple[FloatArray, FloatArray]:
    tt = np.asarray(t, dtype=np.float64)
    vv = np.asarray(speed, dtype=np.float64)
    if tt.shape != vv.shape or tt.ndim != 1:
        raise ValueError("t and speed must be one-dimensional arrays of the same length")
    if np.any(np.diff(tt) <= 0):
        raise ValueError("t must be strictly increasing")
    return tt, vv


def deceleration(t: ArrayLike, speed: ArrayLike, window_s: float = 0.2) -> FloatArray:
    """Deceleration (positive when braking) at each sample [m/s^2], lightly smoothed.

    The slope of the speed over a centred window of `window_s` [s] (the derivative of the
    speed averaged over that window), shortened at the ends of the record: a quantisation
    step q of the speed signal moves it by at most q / window_s.
    """
    tt, vv = _speed_profile(t, speed)
    if len(tt) < 2:
        return np.zeros(len(tt))
    half = 0.5 * window_s
    hi = np.minimum(tt + half, tt[-1])
    lo = np.maximum(tt - half, tt[0])
    span = hi - lo
    dv = np.interp(lo, tt, vv) - np.interp(hi, tt, vv)
    return np.asarray(np.where(span > 0, dv / np.where(span > 0, span, 1.0), 0.0),
                      dtype=np.float64)


def emergency_stops(t: ArrayLike, speed: ArrayLike, decel_threshold_mps2: float = 3.0, *,
                    window_s: float = 0.2, release_fraction: float = 0.8) -> int:
    """Number of braking episodes harder than `decel_threshold_mps2` [m/s^2]
    (`emergency_stop_episodes`)."""
    return len(emergency_stop_episodes(t, speed, decel_threshold_mps2, window_s=window_s,
                                       release_fraction=release_fraction))


def emergency_stop_episodes(t: ArrayLike, speed: ArrayLike, decel_threshold_mps2: float = 3.0,
                            *, window_s: float = 0.2, release_fraction: float = 0.8
                            ) -> list[tuple[float, float, float, float]]:
    """The braking episodes harder than `decel_threshold_mps2` [m/s^2]: (start, end [s],
    speed at the start [m/s], peak deceleration [m/s^2]) each.

    The deceleration is that of `deceleration` (smoothed over `window_s` [s]). An episode
    begins when it exceeds ``release_fraction * threshold`` and ends when it falls below
    (hysteresis, so one brake is counted once); it counts if it exceeds the threshold.

    Args:
        t: sample times, strictly increasing [s]; speed: speed at those times [m/s].
    """
    tt, vv = _speed_profile(t, speed)
    decel = deceleration(tt, vv, window_s)
    if len(decel) == 0:
        return []
    braking = decel >= release_fraction * decel_threshold_mps2
    starts = np.flatnonzero(braking & ~np.concatenate([[False], braking[:-1]]))
    ends = np.flatnonzero(braking & ~np.concatenate([braking[1:], [False]]))
    out = []
    for a, b in zip(starts.tolist(), ends.tolist(), strict=True):
        peak = float(decel[a:b + 1].max())
        if peak > decel_threshold_mps2:
            out.append((float(tt[a]), float(tt[b]), float(vv[a]), peak))
    return out


def _above_limit(ego: EgoTrack, limit: ArrayLike | None, start_s: float, end_s: float
                 ) -> dict[str, float | None]:
    """Time above the speed limit [s] (each sample counting for the interval to the next)
    and the largest excess [m/s] (0 if never above) over [start, end]; None without
    limits."""
    if limit is None:
        return {"time_above_speed_limit_s": None, "speed_limit_excess_max_mps": None}
    lim = np.asarray(limit, dtype=np.float64)
    if lim.shape != ego.t.shape:
        raise ValueError("one speed limit per sample of the ego's track")
    keep = (ego.t >= start_s) & (ego.t <= end_s)
    t, excess = ego.t[keep], (ego.speed - lim)[keep]
    if len(t) < 2:
        return {"time_above_speed_limit_s": 0.0, "speed_limit_excess_max_mps": 0.0}
    above = excess[:-1] > 0.0
    return {"time_above_speed_limit_s": float(np.sum(np.diff(t)[above])),
            "speed_limit_excess_max_mps": float(max(excess.max(), 0.0))}


def speed_limits_along(ego_x: ArrayLike, ego_y: ArrayLike, path_x: ArrayLike,
                       path_y: ArrayLike, path_s: ArrayLike, path_limit: ArrayLike,
                       loop: bool) -> FloatArray:
    """The legal speed limit at each point of a track [m/s]: that of the lane of the path
    pose the point's foot point on the path falls after (the path followed point by point,
    as the cybercar drove it)."""
    px, py = np.asarray(path_x, dtype=np.float64), np.asarray(path_y, dtype=np.float64)
    ps, pl = np.asarray(path_s, dtype=np.float64), np.asarray(path_limit, dtype=np.float64)
    cursor = PolylineCursor(px, py, ps, loop)
    foot = np.array([cursor.locate(x, y)[0] for x, y in zip(np.asarray(ego_x).tolist(),
                                                             np.asarray(ego_y).tolist(),
                                                             strict=True)])
    index = np.clip(np.searchsorted(ps, foot, side="right") - 1, 0, len(ps) - 1)
    return pl[index]


STANDING_MPS = 0.1
"""A cybercar slower than this stands [m/s] (time stopped, conflicts met standing)."""


def time_stopped_s(t: ArrayLike, speed: ArrayLike, below_mps: float = STANDING_MPS) -> float:
    """Time spent with the speed below `below_mps` [s].

    Each sampling interval counts in full when the speed is below at both its ends, half when
    at one end only.
    """
    tt, vv = _speed_profile(t, speed)
    if len(tt) < 2:
        return 0.0
    stopped = (vv < below_mps).astype(np.float64)
    return float(np.sum(np.diff(tt) * 0.5 * (stopped[:-1] + stopped[1:])))


SAFETY_KEYS = ("collisions", "collisions_at_fault", "collisions_by_class",
               "min_distance_pedestrian_m", "min_distance_vehicle_m", "min_ttc_s",
               "min_ttc_pedestrian_s", "min_ttc_vehicle_s", "min_ttc_curved_pedestrian_s",
               "min_ttc_curved_vehicle_s", "conflicts_ttc_below_1_5s",
               "conflicts_standing", "post_encroachment_time_min_s",
               "post_encroachment_time_pedestrian_min_s",
               "post_encroachment_time_vehicle_min_s", "emergency_stops", "time_stopped_s",
               "time_stopped_after_calibration_s", "time_above_speed_limit_s",
               "speed_limit_excess_max_mps", "mean_speed_mps", "travel_time_s")
"""Keys of the dict returned by `safety_metrics`, in order."""
SafetyValue = float | int | dict[str, int] | None
"""A value of the dict returned by `safety_metrics` (the counts by class are a dict)."""


def _json_float(value: float | None) -> float | None:
    if value is None or not math.isfinite(value):
        return None
    return float(value)


def safety_metrics(ego: EgoTrack, neighbours: object, contacts: Iterable[Mapping[str, Any]],
                   depart_s: float | None, arrival_s: float | None, *,
                   ttc_threshold_s: float = 1.5, horizon_s: float = 10.0,
                   calibration_s: float = 0.0, speed_limit_mps: ArrayLike | None = None
                   ) -> dict[str, SafetyValue]:
    """The ``safety`` block of a cybercar in summary.json.

    Measured over the trip, from departure to arrival (or to the last sample if the cybercar
    never arrived); `depart_s` None means the first sample.

    Args:
        ego: the cybercar's true trajectory.
        neighbours: the road users around it (see `as_neighbour_arrays`).
        contacts: contact events of this cybercar, ``{"t", "other", "kind",
            "cybercar_speed_mps", "other_speed_mps", "cybercar_closing_mps", "lane_type",
            "jammed"}`` (the last two may be missing), one per contact onset.
        depart_s, arrival_s: departure and arrival times [s].
        calibration_s: how long the cybercar stands at its departure to calibrate its gyro
            [s], left out of ``time_stopped_after_calibration_s``.
        speed_limit_mps: the legal speed limit where the cybercar was, at each sample of
            `ego` [m/s] (`speed_limits_along`); None: not known (the two speed-limit
            metrics are None).

    Returns:
        A dict with exactly the keys `SAFETY_KEYS`: plain int, float or None (no numpy
        type, no inf or NaN), so it goes through ``json.dumps`` as it is;
        ``collisions_by_class`` is the count of each collision class
        (`cosim.metrics.collisions.class_counts`).
    """
    events = list(contacts)
    faults = sum(at_fault(e) for e in events)
    start = float(ego.t[0]) if depart_s is None else float(depart_s)
    end = float(ego.t[-1]) if arrival_s is None else float(arrival_s)
    travel = end - start
    trip = ego.between(start, end)
    out: dict[str, SafetyValue] = dict.fromkeys(SAFETY_KEYS)
    out["collisions"] = len(events)
    out["collisions_at_fault"] = int(faults)
    out["collisions_by_class"] = class_counts(events)
    out["travel_time_s"] = _json_float(travel) if travel >= 0 else None
    out["conflicts_ttc_below_1_5s"] = out["conflicts_standing"] = 0
    out["emergency_stops"] = 0
    out["time_stopped_s"] = out["time_stopped_after_calibration_s"] = 0.0
    if trip is None:
        return out
    users = as_neighbour_arrays(neighbours)
    ped, veh = minimum_distances(trip, users)
    samples = ttc_samples(trip, users, horizon_s)
    curved = curved_ttc_samples(trip, samples.users, horizon_s).ttc  # the same rows
    pets = post_encroachment_times(trip, users)
    episodes = conflicts(trip, users, ttc_threshold_s, samples=samples)
    distance = float(np.sum(np.diff(trip.t) * 0.5 * (trip.speed[:-1] + trip.speed[1:])))
    walking = samples.users.kind == PEDESTRIAN
    finite = np.isfinite(samples.ttc)
    en_route = ego.between(start + calibration_s, end) if calibration_s > 0.0 else trip

    def least(values: Iterable[float]) -> float | None:
        return _json_float(min(values, default=math.inf))

    out.update({
        "min_distance_pedestrian_m": _json_float(ped),
        "min_distance_vehicle_m": _json_float(veh),
        "min_ttc_s": _json_float(min_ttc_s(trip, users, horizon_s, samples)),
        "min_ttc_pedestrian_s": least(samples.ttc[finite & walking].tolist()),
        "min_ttc_vehicle_s": least(samples.ttc[finite & ~walking].tolist()),
        "min_ttc_curved_pedestrian_s": least(curved[np.isfinite(curved) & walking].tolist()),
        "min_ttc_curved_vehicle_s": least(curved[np.isfinite(curved) & ~walking].tolist()),
        "conflicts_ttc_below_1_5s": len(episodes),
        "conflicts_standing": sum(c.cybercar_speed_mps < STANDING_MPS for c in episodes),
        "post_encroachment_time_min_s": least(e.pet_s for e in pets),
        "post_encroachment_time_pedestrian_min_s": least(
            e.pet_s for e in pets if e.kind == PEDESTRIAN),
        "post_encroachment_time_vehicle_min_s": least(
            e.pet_s for e in pets if e.kind != PEDESTRIAN),
        "emergency_stops": emergency_stops(trip.t, trip.speed),
        "time_stopped_s": time_stopped_s(trip.t, trip.speed),
        "time_stopped_after_calibration_s": time_stopped_s(en_route.t, en_route.speed)
        if en_route is not None else 0.0,
        **_above_limit(ego, speed_limit_mps, start, end),
        "mean_speed_mps": _json_float(distance / travel) if travel > 0 else None,
    })
    return out
