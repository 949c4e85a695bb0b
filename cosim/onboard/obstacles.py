"""Obstacle perception: the non-reflective returns of a scan, clustered and tracked.

Each scan's returns that do not come from reflective surfaces (the poles) are cut into
clusters of neighbouring beams, projected into the net frame with the estimated pose, and
associated with the tracks of the previous scans (nearest neighbour inside a gate). Each
track is a constant-velocity Kalman filter on the cluster's centre, so that every obstacle
has a position, a velocity and an extent (the radius of its cluster). A track that is not
seen for a few scans is dropped, unless it was last seen close to the vehicle and has gone
out of the scanner's sight beside it: a pedestrian walking along the vehicle's side is kept,
coasting at its last velocity, for a couple of seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from numpy.typing import NDArray

from cosim.geometry import FloatArray
from cosim.messages import LadarScan
from cosim.onboard.localisation import PoseEstimate

RANGE_JUMP_M = 0.35
"""Range difference between neighbouring beams that separates two objects [m]..."""
RAMP_TOLERANCE = 0.25
"""...unless it is one step of a ramp: a surface seen at a grazing angle (the side of a car
beside the path) moves away from beam to beam by about as much as each neighbouring step,
within this fraction of it (plus the range noise), where a gap between two objects stands
out from the steps on either side of it."""
RAMP_NOISE_M = 0.05
POINT_GAP_M = 0.6
"""Largest distance between consecutive points of one object [m]."""
MIN_RADIUS_M = 0.15
"""Smallest extent given to an obstacle [m]."""
ROUND_BELOW_M = 0.6
"""A cluster smaller than this (a pedestrian, a post) is taken for a round body seen from
one side: its centre is set back from the scanner (`clusters`) [m]."""
ARC_MEAN_OFFSET = math.pi / 4.0
"""Where the mean of the returns of a circle lies, as a fraction of its radius, from its
centre towards the scanner: the beams sample the side facing the scanner evenly across the
line of sight, so the mean of cos(angle on the circle) over an even spread of its sine is
pi/4."""
ARC_SPREAD = math.hypot(1.0, ARC_MEAN_OFFSET)
"""The largest distance of those returns from their mean, as a fraction of the radius (the
two tangent points)."""
OUTLINE_STEP_M = 0.5
"""Spacing of the points kept as the outline of a larger cluster (a car, a wall) [m]: a
circle round such a cluster would reach far beyond its visible faces."""


@dataclass(frozen=True, slots=True)
class Cluster:
    """Returns of one object in one scan, in the net frame."""

    x_m: float
    y_m: float
    radius_m: float
    points: int
    outline: tuple[FloatArray, FloatArray] | None = field(default=None, compare=False)
    """For a cluster of `ROUND_BELOW_M` or more, its returns every `OUTLINE_STEP_M` along
    it, as offsets from its centre (x, y) [m]; None for a small, round body."""


@dataclass(frozen=True, slots=True)
class Obstacle:
    """A tracked obstacle (net frame)."""

    id: int
    x_m: float
    y_m: float
    vx_mps: float
    vy_mps: float
    radius_m: float
    hits: int
    """Scans that have seen it."""
    seen: bool = True
    """Seen in the latest scan (False: coasting on its last velocity)."""
    outline: tuple[FloatArray, FloatArray] | None = field(default=None, compare=False)
    """What the scanner saw of a larger obstacle (a car, a wall): its returns of the last
    scan that saw it, every `OUTLINE_STEP_M`, as offsets (x, y) from its centre [m]; the
    obstacle is those points, moving with it. None: a round body of `radius_m`."""

    @property
    def speed_mps(self) -> float:
        """Speed of the track [m/s]."""
        return math.hypot(self.vx_mps, self.vy_mps)


@dataclass(frozen=True, slots=True)
class TrackerConfig:
    """Clustering and tracking parameters."""

    mount_x_m: float
    mount_y_m: float
    gate_m: float = 1.2
    """Largest distance from a track's prediction to a cluster it takes [m]."""
    measurement_std_m: float = 0.12
    """Error of a cluster centre [m]."""
    accel_std_mps2: float = 1.5
    """Unknown accelerations of obstacles (process noise) [m/s^2]."""
    max_missed_scans: int = 5
    """Scans without a cluster after which a track is dropped."""
    blind_missed_scans: int = 25
    """The same, for a track gone out of sight beside the vehicle."""
    blind_radius_m: float = 4.0
    """How close to the vehicle a track must be to count as beside it [m]."""


@dataclass(frozen=True, slots=True, eq=False)
class ScanPoints:
    """The non-reflective returns of one scan, in the net frame."""

    t_s: float
    x_m: FloatArray
    y_m: FloatArray
    range_m: FloatArray
    beam: NDArray[np.intp]
    origin_x_m: float = math.nan
    """Where the scanner was, net frame [m] (NaN: not known, clusters are not corrected)."""
    origin_y_m: float = math.nan


def obstacle_points(scan: LadarScan, pose: PoseEstimate, mount_x_m: float,
                    mount_y_m: float) -> ScanPoints:
    """The returns of a scan that are not reflective (not poles), in the net frame."""
    x, y, r, beam = _points_kernel(scan.ranges_m, scan.reflective, scan.angle_min_rad,
                                   scan.angle_step_rad, pose.x_m, pose.y_m, pose.heading_rad,
                                   mount_x_m, mount_y_m)
    c, s = math.cos(pose.heading_rad), math.sin(pose.heading_rad)
    return ScanPoints(scan.t_s, x, y, r, beam, pose.x_m + c * mount_x_m - s * mount_y_m,
                      pose.y_m + s * mount_x_m + c * mount_y_m)


@njit(cache=True, nogil=True)
def _points_kernel(ranges: FloatArray, reflective: NDArray[np.bool_], angle_min: float,
                   angle_step: float, x: float, y: float, heading: float, mount_x: float,
                   mount_y: float
                   ) -> tuple[FloatArray, FloatArray, FloatArray, NDArray[np.intp]]:
    """`obstacle_points`: the net-frame points, ranges and beams of the returns that are
    not reflective."""
    beam = np.flatnonzero(np.isfinite(ranges) & ~reflective)
    n = beam.shape[0]
    gx, gy, r = np.empty(n), np.empty(n), np.empty(n)
    c, s = math.cos(heading), math.sin(heading)
    for k in range(n):
        r[k] = ranges[beam[k]]
        bearing = angle_min + angle_step * beam[k]
        lx = mount_x + r[k] * math.cos(bearing)
        ly = mount_y + r[k] * math.sin(bearing)
        gx[k] = x + c * lx - s * ly
        gy[k] = y + s * lx + c * ly
    return gx, gy, r, beam


def clusters(points: ScanPoints) -> list[Cluster]:
    """The points of a scan grouped into objects (neighbouring beams, close together)."""
    if len(points.beam) == 0:
        return []
    cx, cy, radius, count, ox, oy, first = _cluster_kernel(
        points.x_m, points.y_m, points.range_m, points.beam, points.origin_x_m,
        points.origin_y_m)
    found = []
    for c, (x, y, rad, k) in enumerate(zip(cx.tolist(), cy.tolist(), radius.tolist(),
                                           count.tolist(), strict=True)):
        a, b = int(first[c]), int(first[c + 1])
        found.append(Cluster(x, y, rad, k, (ox[a:b], oy[a:b]) if b > a else None))
    return found


@njit(cache=True, nogil=True)
def _cluster_kernel(gx: FloatArray, gy: FloatArray, r: FloatArray, beam: NDArray[np.intp],
                    origin_x: float, origin_y: float
                    ) -> tuple[FloatArray, FloatArray, FloatArray, NDArray[np.intp],
                               FloatArray, FloatArray, NDArray[np.intp]]:
    """`clusters` in one pass: the clusters' centres, radii and point counts, and their
    outlines (`OUTLINE_STEP_M`), as offsets ox, oy with cluster c's outline at
    first[c]:first[c + 1] (empty for a small, round body)."""
    n_pts = len(gx)
    # where one object ends and the next begins
    label = np.zeros(n_pts, dtype=np.intp)
    for i in range(n_pts - 1):
        dr = r[i + 1] - r[i]
        split = abs(dr) > RANGE_JUMP_M
        if split:  # unless it is one step of a ramp
            slack = RAMP_TOLERANCE * abs(dr) + RAMP_NOISE_M
            before = r[i] - r[i - 1] if i > 0 else np.inf
            after = r[i + 2] - r[i + 1] if i + 2 < n_pts else np.inf
            if abs(dr - before) <= slack or abs(dr - after) <= slack:
                split = False
        if (math.hypot(gx[i + 1] - gx[i], gy[i + 1] - gy[i]) > POINT_GAP_M
                or beam[i + 1] - beam[i] > 2):
            split = True
        label[i + 1] = label[i] + (1 if split else 0)
    n = label[n_pts - 1] + 1
    count = np.zeros(n, dtype=np.intp)
    cx = np.zeros(n)
    cy = np.zeros(n)
    start = np.zeros(n, dtype=np.intp)
    for i in range(n_pts):
        c = label[i]
        if count[c] == 0:
            start[c] = i
        count[c] += 1
        cx[c] += gx[i]
        cy[c] += gy[i]
    for c in range(n):
        cx[c] /= count[c]
        cy[c] /= count[c]
    radius = np.zeros(n)
    for i in range(n_pts):
        c = label[i]
        radius[c] = max(radius[c], math.hypot(gx[i] - cx[c], gy[i] - cy[c]))
    if math.isfinite(origin_x):
        # a small cluster is the near side of a round body: its returns' mean lies short
        # of the body's centre, and spreads wider than its radius
        for c in range(n):
            dx, dy = cx[c] - origin_x, cy[c] - origin_y
            d = max(math.hypot(dx, dy), 1e-9)
            body = radius[c] / ARC_SPREAD
            shift = 0.0
            if radius[c] < ROUND_BELOW_M and count[c] >= 3:
                shift = ARC_MEAN_OFFSET * body
                radius[c] = body
            cx[c] = cx[c] + shift * dx / d
            cy[c] = cy[c] + shift * dy / d
    for c in range(n):
        radius[c] = max(radius[c], MIN_RADIUS_M)
    # the outline of each larger cluster: its first and last returns, and one wherever
    # the distance along its chain of returns enters another OUTLINE_STEP_M
    along = np.zeros(n_pts)  # distance along the chain of returns, from the scan's start
    for i in range(1, n_pts):
        step = 0.0
        if label[i] == label[i - 1]:
            step = math.hypot(gx[i] - gx[i - 1], gy[i] - gy[i - 1])
        along[i] = along[i - 1] + step
    ox = np.empty(n_pts)
    oy = np.empty(n_pts)
    first = np.zeros(n + 1, dtype=np.intp)
    kept = 0
    for c in range(n):
        first[c] = kept
        if radius[c] < ROUND_BELOW_M:
            continue
        a = start[c]
        b = a + count[c]
        bucket = 0.0
        for i in range(a, b):
            now = math.floor((along[i] - along[a]) / OUTLINE_STEP_M)
            if i == a or i == b - 1 or now != bucket:
                ox[kept] = gx[i] - cx[c]
                oy[kept] = gy[i] - cy[c]
                kept += 1
            bucket = now
    first[n] = kept
    return cx, cy, radius, count, ox[:kept], oy[:kept], first


@njit(cache=True, nogil=True)
def _associate(tx: FloatArray, ty: FloatArray, reach: FloatArray, cx: FloatArray,
               cy: FloatArray) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Track-cluster pairs, nearest first, each track and each cluster used once (greedy),
    a cluster within `reach` of a track's predicted centre only: the tracks and the
    clusters paired, in the order they were."""
    n, m = tx.shape[0], cx.shape[0]
    key = np.empty(n * m)
    within = 0
    for i in range(n):
        for k in range(m):
            d = math.hypot(tx[i] - cx[k], ty[i] - cy[k])
            key[i * m + k] = d if d <= reach[i] else np.inf
            within += d <= reach[i]
    order = np.argsort(key, kind="mergesort")
    track_used = np.zeros(n, dtype=np.bool_)
    cluster_used = np.zeros(m, dtype=np.bool_)
    tracks = np.empty(min(n, m), dtype=np.intp)
    clusters = np.empty(min(n, m), dtype=np.intp)
    pairs = 0
    for flat in order[:within]:
        i, k = flat // m, flat % m
        if track_used[i] or cluster_used[k]:
            continue
        track_used[i] = cluster_used[k] = True
        tracks[pairs], clusters[pairs] = i, k
        pairs += 1
    return tracks[:pairs], clusters[:pairs]


@dataclass(slots=True)
class _Track:
    """A constant-velocity filter on (x, vx) and (y, vy).

    The two axes are independent, start with the same variances and see the same noises,
    so they share one 2 x 2 covariance [[pp, pv], [pv, vv]] (position, velocity): the
    filter is four scalar equations, not 4 x 4 matrix products.
    """

    id: int
    x: float
    y: float
    vx: float
    vy: float
    pp: float
    pv: float
    vv: float
    radius: float
    t_s: float
    outline: tuple[FloatArray, FloatArray] | None = None
    hits: int = 1
    missed: int = 0


@dataclass
class ObstacleTracker:
    """Tracks obstacles from scan to scan (constant-velocity Kalman filter per track)."""

    config: TrackerConfig
    _tracks: list[_Track] = field(default_factory=list)
    _next_id: int = 0

    def update(self, t_s: float, found: list[Cluster], pose: PoseEstimate) -> list[Obstacle]:
        """Predict every track to `t_s`, associate the clusters, update; the tracks now."""
        for track in self._tracks:
            self._predict(track, t_s)
        used_tracks: set[int] = set()
        used_clusters: set[int] = set()
        if self._tracks and found:
            tracks, clusters_ = _associate(
                np.array([t.x for t in self._tracks]), np.array([t.y for t in self._tracks]),
                self.config.gate_m + np.array([t.radius for t in self._tracks]),
                np.array([c.x_m for c in found]), np.array([c.y_m for c in found]))
            for i, k in zip(tracks.tolist(), clusters_.tolist(), strict=True):
                self._correct(self._tracks[i], found[k])
            used_tracks.update(tracks.tolist())
            used_clusters.update(clusters_.tolist())
        for i, track in enumerate(self._tracks):
            if i not in used_tracks:
                track.missed += 1
        self._tracks = [t for t in self._tracks if t.missed <= self._patience(t, pose)]
        for k, cluster in enumerate(found):
            if k not in used_clusters:
                self._start(t_s, cluster)
        return [Obstacle(t.id, t.x, t.y, t.vx, t.vy, t.radius, t.hits, t.missed == 0,
                         t.outline) for t in self._tracks]

    def _patience(self, track: _Track, pose: PoseEstimate) -> int:
        """Scans a track may go unseen: longer beside the vehicle, behind the scanner."""
        cfg = self.config
        dx, dy = track.x - pose.x_m, track.y - pose.y_m
        ahead = dx * math.cos(pose.heading_rad) + dy * math.sin(pose.heading_rad)
        beside = math.hypot(dx, dy) <= cfg.blind_radius_m and ahead < cfg.mount_x_m
        return cfg.blind_missed_scans if beside else cfg.max_missed_scans

    def _start(self, t_s: float, cluster: Cluster) -> None:
        sigma2 = self.config.measurement_std_m**2
        self._tracks.append(_Track(self._next_id, cluster.x_m, cluster.y_m, 0.0, 0.0, sigma2,
                                   0.0, 2.0**2, cluster.radius_m, t_s, cluster.outline))
        self._next_id += 1

    def _predict(self, track: _Track, t_s: float) -> None:
        """x += v dt; P = F P F^T + q G G^T with G = [dt^2 / 2, dt] (white acceleration)."""
        dt = t_s - track.t_s
        if dt <= 0.0:
            return
        q = self.config.accel_std_mps2**2
        pp, pv, vv = track.pp, track.pv, track.vv
        track.x += track.vx * dt
        track.y += track.vy * dt
        track.pp = pp + 2.0 * dt * pv + dt * dt * vv + 0.25 * q * dt**4
        track.pv = pv + dt * vv + 0.5 * q * dt**3
        track.vv = vv + q * dt * dt
        track.t_s = t_s

    def _correct(self, track: _Track, cluster: Cluster) -> None:
        """The cluster's centre observes the position: gain [pp, pv] / (pp + r)."""
        r = self.config.measurement_std_m**2
        pp, pv, vv = track.pp, track.pv, track.vv
        S = pp + r
        kp, kv = pp / S, pv / S
        ex, ey = cluster.x_m - track.x, cluster.y_m - track.y
        track.x += kp * ex
        track.y += kp * ey
        track.vx += kv * ex
        track.vy += kv * ey
        track.pp = pp * r / S
        track.pv = pv * r / S
        track.vv = vv - pv * pv / S
        track.radius = 0.7 * track.radius + 0.3 * cluster.radius_m
        track.outline = cluster.outline
        track.hits += 1
        track.missed = 0
