"""`careful`: anticipate as a careful driver does.

Where the seed's law (`stop_in_corridor`) brakes for anything that will be in a straight
corridor ahead and stops until it has cleared, this law asks of every tracked road user
*when* it will be in the vehicle's way, and plans a speed that is comfortable to follow:

- **Predicted paths with their uncertainty.** Each track is continued at its estimated
  velocity for `prediction_s`, every 0.25 s, its radius grown by `spread_mps` per second
  of prediction (a pedestrian may change pace or direction). The vehicle's own pose
  uncertainty is left to integrity monitoring, which slows the vehicle above 0.2 m and
  stops it above 0.3 m: widening the corridor by it would close narrow passages (a car
  parked 0.1 m outside the corridor).
- **In the way now** (points of the scan, or a track, inside the corridor ahead): stop
  `min_distance_m` short of it, planning `braking_mps2`; standing, move off once the
  corridor has stayed clear for `restart_delay_s` (the seed's rule). A road user walking
  towards the vehicle comes nearer while it brakes: the stop is planned short of where it
  will be when the vehicle stands.
- **Walking ahead along the path**: follow it, at its speed along the path plus
  `follow_gain_per_s` times the excess of the gap over `min_distance_m` + `headway_s` x its
  speed (a following law with no limit cycle).
- **About to cross** (heading for the path at 0.2 m/s or more, and in the corridor at some
  predicted instant, not now): the vehicle may
  arrive `behind_s` after the road user has left the corridor (`gap / (t_out + behind_s)`:
  a post-encroachment time of at least 1 s, below which traffic-conflict studies count a
  serious conflict), or drive at the speed
  from which it could stop short of the crossing point braking at half the planned braking;
  it takes the higher of the two,
  so it slows early and passes behind a crossing pedestrian rather than stopping for it, and
  can still stop if the pedestrian stops in its way.
- **Beside the path** (a moving pedestrian-sized track, not in the corridor, ahead; what
  stands is known by its points, as walls and parked cars are): pass at a speed
  that grows with the lateral clearance when the vehicle draws level (less the spread of
  the prediction by then), from `pass_speed_mps` at the corridor's edge to the cruise speed
  at `full_speed_clearance_m` from the vehicle's side, reached by braking at
  `braking_mps2` before it.

The speed it allows falls at most at `braking_mps2`, the fall itself ramped at `jerk_mps3`,
so that the vehicle slows down comfortably; what the prediction could not foresee (a road
user stepping into the corridor close ahead) is left to the controller, which brakes to stop
short of the gap this law reports, with the emergency brake when the planned braking cannot.

The defaults: planned braking 2.0 m/s^2 (comfortable braking of road vehicles is 1.5-2.5
m/s^2; bus drivers brake at up to 2 m/s^2 in service); a jerk of 2 m/s^3 (the comfort limit
of public transport, 1.5-3 m/s^3); a passing speed of 1.5 m/s at the corridor's edge (about
a brisk walking pace, that of shuttles in shared space) rising to the cruise speed 2 m clear
of the vehicle's side; a headway of 1 s behind a walking road user.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from cosim.geometry import FloatArray
from cosim.onboard.anticollision import AnticollisionConfig, corridor_coordinates
from cosim.onboard.law import STANDING_MPS, Decision, Situation
from cosim.onboard.obstacles import OUTLINE_STEP_M, Obstacle

STEP_S = 0.25
"""Interval of the predicted instants [s]."""
FALL_MPS = 0.3
"""The allowed speed must fall this far below the vehicle's before the law plans the fall
and asks for its deceleration [m/s]; smaller corrections are left to the speed loop."""
CATCH_UP_S = 1.0
"""A vehicle faster than its planned fall brakes harder to regain it in this time [s]."""
YIELD_FRACTION = 0.5
"""Approaching a road user about to cross, the vehicle keeps to the speed from which it
could stop short of it braking at this fraction of the planned braking: it yields early and
gently, and still has the full planned braking in hand should the road user stop in its
way."""
PEDESTRIAN_RADIUS_M = 0.6
"""Tracks up to this radius are taken for people, whom the vehicle passes with care [m]."""


OUTLINE_POINT_M = 0.15
"""Radius given to each point of a larger obstacle's outline [m]."""
VEHICLE_ABOVE_MPS = 2.0
"""A larger obstacle moving faster than this is taken for a vehicle [m/s]."""
VEHICLE_LENGTH_M = 5.0
"""A vehicle is taken to be at least this long along its motion: what the scanner saw of it
(the front of a car coming out of a side street) is continued behind to that length [m]."""


def _parts(tracks: list[Obstacle]) -> tuple[NDArray[np.intp], FloatArray, FloatArray,
                                             FloatArray]:
    """The tracks as parts: the index of the track each part is of, its position and its
    radius (one part per round body, one per point of an outline) [m]."""
    owner: list[int] = []
    xs: list[FloatArray] = []
    ys: list[FloatArray] = []
    rs: list[FloatArray] = []
    for k, ob in enumerate(tracks):
        if ob.outline is None:
            owner.append(k)
            xs.append(np.array([ob.x_m]))
            ys.append(np.array([ob.y_m]))
            rs.append(np.array([ob.radius_m]))
        else:
            dx, dy = ob.outline
            if ob.speed_mps > VEHICLE_ABOVE_MPS:
                dx, dy = _with_body_behind(dx, dy, ob.vx_mps / ob.speed_mps,
                                           ob.vy_mps / ob.speed_mps)
            owner.extend([k] * len(dx))
            xs.append(ob.x_m + dx)
            ys.append(ob.y_m + dy)
            rs.append(np.full(len(dx), OUTLINE_POINT_M))
    return (np.array(owner, dtype=np.intp), np.concatenate(xs), np.concatenate(ys),
            np.concatenate(rs))


def _with_body_behind(dx: FloatArray, dy: FloatArray, ux: float, uy: float
                      ) -> tuple[FloatArray, FloatArray]:
    """A vehicle's outline continued behind it, along its direction of motion (ux, uy),
    to `VEHICLE_LENGTH_M`: the two sides and the rear of the rectangle it then covers,
    every `OUTLINE_STEP_M`."""
    ahead = dx * ux + dy * uy
    side = -dx * uy + dy * ux
    missing = VEHICLE_LENGTH_M - float(ahead.max() - ahead.min())
    if missing <= 0.0:
        return dx, dy
    rear = float(ahead.min())
    steps = math.ceil(missing / OUTLINE_STEP_M)
    back = rear - np.arange(1, steps + 1) * (missing / steps)
    lo, hi = float(side.min()), float(side.max())
    across = np.linspace(lo, hi, max(math.ceil((hi - lo) / OUTLINE_STEP_M), 1) + 1)
    a = np.concatenate([back, back, np.full(len(across), back[-1])])
    b = np.concatenate([np.full(len(back), lo), np.full(len(back), hi), across])
    return (np.concatenate([dx, a * ux - b * uy]), np.concatenate([dy, a * uy + b * ux]))


def _most_in_way(owner: NDArray[np.intp], n: int, along: FloatArray, across: FloatArray,
                 grown: FloatArray, front: float, end: float
                 ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Per track and predicted instant, the coordinates and grown radius of its part
    nearest the path among those ahead (of all its parts if none is)."""
    ahead = (along + grown > front) & (along - grown < end)
    key = np.where(np.isfinite(across), across - grown, np.inf) + np.where(ahead, 0.0, 1e6)
    out = np.empty((3, n, along.shape[1]))
    cols = np.arange(along.shape[1])
    starts = np.flatnonzero(np.r_[True, np.diff(owner) != 0])
    for k, (a, b) in enumerate(zip(starts, np.r_[starts[1:], len(owner)], strict=True)):
        j = a + np.argmin(key[a:b], axis=0)
        out[0, k], out[1, k], out[2, k] = along[j, cols], across[j, cols], grown[j, cols]
    return out[0], out[1], out[2]


class Careful:
    """The anticipating law (see the module's docstring)."""

    def __init__(self, config: AnticollisionConfig, *, braking_mps2: float = 2.0,
                 jerk_mps3: float = 2.0, pass_speed_mps: float = 1.5,
                 full_speed_clearance_m: float = 2.0, headway_s: float = 1.0,
                 follow_gain_per_s: float = 0.5, spread_mps: float = 0.3,
                 behind_s: float = 1.0) -> None:
        if not 0.0 < braking_mps2 <= config.max_braking_mps2:
            raise ValueError(f"braking_mps2 must be in (0, {config.max_braking_mps2:g}] "
                             "(the vehicle's full braking)")
        if (jerk_mps3 <= 0.0 or pass_speed_mps < 0.0 or headway_s < 0.0 or spread_mps < 0.0
                or behind_s < 0.0):
            raise ValueError("jerk_mps3 must be > 0; pass_speed_mps, headway_s, spread_mps "
                             "and behind_s >= 0")
        if full_speed_clearance_m <= config.margin_m:
            raise ValueError("full_speed_clearance_m must exceed the corridor margin "
                             f"({config.margin_m:g} m)")
        if follow_gain_per_s <= 0.0:
            raise ValueError("follow_gain_per_s must be > 0")
        self.config = config
        self.braking_mps2 = braking_mps2
        self.jerk_mps3 = jerk_mps3
        self.pass_speed_mps = pass_speed_mps
        self.full_speed_clearance_m = full_speed_clearance_m
        self.headway_s = headway_s
        self.follow_gain_per_s = follow_gain_per_s
        self.spread_mps = spread_mps
        self.behind_s = behind_s
        self.steps_s = np.arange(0.0, config.prediction_s + 1e-9, STEP_S)
        self._planned: float | None = None
        """The speed allowed at the last decision, while falling [m/s] (None: not)."""
        self._decel = 0.0
        """The deceleration of the planned fall, ramped at the jerk limit [m/s^2]."""
        self._t_s: float | None = None
        self._blocked_s = -math.inf

    def stop_speed(self, gap_m: float, closing_mps: float = 0.0,
                   braking_mps2: float | None = None) -> float:
        """The speed from which the vehicle stops `min_distance_m` short of a road user
        `gap_m` ahead that comes towards it at `closing_mps`, braking at `braking_mps2`
        after the reaction time and the time the jerk limit takes to build half of it
        [m/s] (or at `braking_mps2`). With the stopping time T = t_r + v / a the road user
        comes w T nearer:

            v t_r + v^2 / (2 a) + w (t_r + v / a) = d - d_min
            ->  v = sqrt((a t_r + w)^2 + 2 a (d - d_min - w t_r)) - (a t_r + w)
        """
        a = self.braking_mps2 if braking_mps2 is None else braking_mps2
        w = closing_mps
        tr = self.config.reaction_time_s + 0.5 * a / self.jerk_mps3
        room = gap_m - self.config.min_distance_m - w * tr
        if room <= 0.0:
            return 0.0
        return math.sqrt((a * tr + w) ** 2 + 2.0 * a * room) - (a * tr + w)

    def plan(self, situation: Situation) -> Decision:
        now, cfg = situation, self.config
        body = cfg.outline
        front = now.progress_m + body.front_m
        end = front + cfg.range_m
        margin = cfg.margin_m
        half = body.half_width_m + margin
        limit, gap, decider = math.inf, math.inf, None
        if now.points is not None and len(now.points.x_m):
            along, across = corridor_coordinates(now.path, front, end, now.points.x_m,
                                                 now.points.y_m, half)
            inside = (across <= half) & (along > front) & (along < end)
            if inside.any():
                gap = max(float(along[inside].min()) - front, 0.0)
                limit = self.stop_speed(gap)
        # a standing obstacle seen in this scan is known by its points
        tracks = [ob for ob in now.obstacles if ob.hits >= cfg.min_hits
                  and (not ob.seen or ob.speed_mps > cfg.moving_above_mps)]
        if tracks:
            track_limit, track_gap, decider = self._tracks(now, tracks, front, end, half,
                                                           margin)
            limit = min(limit, track_limit)
            if track_gap < gap:
                gap = track_gap
        if now.standing and gap <= cfg.range_m and self.stop_speed(gap) < STANDING_MPS:
            self._blocked_s = now.t_s
        if now.standing and now.t_s - self._blocked_s < cfg.restart_delay_s:
            limit = 0.0
        speed, decel = self._comfortable(now, limit)
        return Decision(speed, gap, decider, decel)

    def _tracks(self, now: Situation, tracks: list[Obstacle], front: float, end: float,
                half: float, margin: float) -> tuple[float, float, int | None]:
        """The speed the tracks allow, the gap to the nearest one in the corridor now, and
        the track that decides the speed."""
        cfg, body, t = self.config, self.config.outline, self.steps_s
        vx = np.array([ob.vx_mps for ob in tracks])
        vy = np.array([ob.vy_mps for ob in tracks])
        radius = np.array([ob.radius_m for ob in tracks])
        moving = np.hypot(vx, vy) > cfg.moving_above_mps
        vx, vy = np.where(moving, vx, 0.0), np.where(moving, vy, 0.0)
        # a round body is its centre and radius; a larger one the points of its outline
        owner, px, py, pr = _parts(tracks)
        x = px[:, None] + vx[owner, None] * t[None, :]
        y = py[:, None] + vy[owner, None] * t[None, :]
        grown = pr[:, None] + self.spread_mps * t[None, :] * moving[owner, None]
        # all that is near enough now to be in the corridor, or beside it, by the horizon
        travel = float(np.hypot(vx, vy).max()) * float(t[-1])
        reach = half + float(grown.max()) + max(self.full_speed_clearance_m, travel)
        along, across = corridor_coordinates(now.path, front - body.length_m, end,
                                             x.ravel(), y.ravel(), reach)
        along, across = along.reshape(x.shape), across.reshape(x.shape)
        if len(owner) > len(tracks):  # each track at each instant: its part most in the way
            along, across, grown = _most_in_way(owner, len(tracks), along, across, grown,
                                                front, end)
        side_gap = across - grown - body.half_width_m  # from the vehicle's side [m]
        ahead = (along + grown > front) & (along - grown < end)
        in_way = ahead & (side_gap <= margin)
        # heading for the path (not walking beside it, whose spread alone would reach it)
        near, next_ = across[:, 0], across[:, min(1, len(t) - 1)]
        approaching = np.isfinite(near) & np.isfinite(next_)
        approaching[approaching] = near[approaching] - next_[approaching] > 0.2 * STEP_S
        v = max(now.speed_mps, 0.0)
        limit, gap, decider = math.inf, math.inf, None
        for k, ob in enumerate(tracks):
            g0 = float(along[k, 0] - grown[k, 0]) - front
            if in_way[k, 0]:  # in the way now
                u = self._speed_along(now, ob, float(along[k, 0]))
                if moving[k] and u > cfg.moving_above_mps:
                    allowed = max(u + self.follow_gain_per_s * (
                        g0 - cfg.min_distance_m - self.headway_s * u), 0.0)
                    allowed = min(allowed, max(self.stop_speed(g0), u))
                else:  # standing, or coming towards the vehicle
                    allowed = self.stop_speed(g0, max(-u, 0.0) if moving[k] else 0.0)
                    gap = min(gap, max(g0, 0.0))
            elif in_way[k].any() and approaching[k]:  # about to cross
                first = int(np.argmax(in_way[k]))
                after = np.flatnonzero(~in_way[k, first:])
                g = float(along[k, first] - grown[k, first]) - front
                if len(after):
                    t_out = float(t[first + after[0]])
                else:  # still in the corridor at the horizon: across it at its pace
                    across_mps = max((near[k] - next_[k]) / STEP_S, 0.2)
                    t_out = float(t[first]) + 2.0 * (half + float(grown[k, first])) / across_mps
                passes_by = (g + body.length_m + 2.0 * float(grown[k, first])) / max(v, 0.1)
                if v > 0.5 and passes_by + 1.0 < float(t[first]):
                    continue  # the vehicle is past long before it comes
                arrive_after = g / (t_out + self.behind_s)
                allowed = max(arrive_after,
                              self.stop_speed(g, braking_mps2=YIELD_FRACTION * self.braking_mps2))
            elif (moving[k] and radius[k] <= PEDESTRIAN_RADIUS_M and ahead[k, 0]
                  and g0 > -body.length_m):
                # the clearance when the vehicle draws level, with the spread by then
                u = self._speed_along(now, ob, float(along[k, 0]))
                meet_s = min(max(g0, 0.0) / max(v - u, 0.5), cfg.prediction_s)
                clearance = (float(across[k, 0] - radius[k]) - body.half_width_m
                             - self.spread_mps * meet_s)
                share = (clearance - margin) / (self.full_speed_clearance_m - margin)
                passing = self.pass_speed_mps + (
                    cfg.cruise_speed_mps - self.pass_speed_mps) * min(max(share, 0.0), 1.0)
                allowed = math.sqrt(passing**2 + 2.0 * self.braking_mps2 * max(g0, 0.0))
            else:
                continue
            if allowed < limit:
                limit, decider = allowed, ob.id
        return limit, gap, decider

    def _speed_along(self, now: Situation, ob: Obstacle, along_m: float) -> float:
        """The track's speed along the path where it is [m/s] (negative: towards the
        vehicle)."""
        path = now.path
        s = along_m % path.length_m if path.loop else along_m
        i = min(max(int(np.searchsorted(path.s_m, s)) - 1, 0), len(path.s_m) - 1)
        h = float(path.heading_rad[i])
        return ob.vx_mps * math.cos(h) + ob.vy_mps * math.sin(h)

    def _comfortable(self, now: Situation, limit: float) -> tuple[float, float]:
        """The allowed speed, falling at most at the planned braking with its rise ramped
        at the jerk limit (it rises at once: the speed loop limits the acceleration), and
        the deceleration that keeps the vehicle on that fall [m/s, m/s^2]: the speed loop
        alone lags a falling command by a second."""
        dt = 0.1 if self._t_s is None else max(now.t_s - self._t_s, 0.0)
        self._t_s = now.t_s
        v = max(now.speed_mps, 0.0)
        start = v if self._planned is None else min(self._planned, v + 0.2)
        if limit >= start - FALL_MPS and self._planned is None:
            return limit, 0.0  # small corrections are the speed loop's
        if limit >= start:
            self._planned, self._decel = None, 0.0
            return limit, 0.0
        self._decel = min(self._decel + self.jerk_mps3 * dt, self.braking_mps2)
        self._planned = max(limit, start - self._decel * dt)
        if self._planned <= 0.0:
            return 0.0, 0.0  # standing still is the speed loop's (and the hold brake's)
        behind = max(v - self._planned, 0.0)
        return self._planned, min(self._decel + behind / CATCH_UP_S, self.config.braking_mps2)
