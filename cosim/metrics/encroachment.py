"""Post-encroachment times (PET) where a road user's path crosses the cybercar's, from
ground truth after a run.

At a crossing point P of the two footprint-centre paths, each footprint covers P during an
interval, found from the signed distance of P to the footprint (`cosim.footprints`) at each
sample; the PET is the time from the first one leaving P to the second one reaching it.

Frames and units: net coordinates [m], headings [rad], times [s].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import shapely

from cosim.footprints import signed_distances
from cosim.geometry import FloatArray
from cosim.metrics.truth import EgoTrack, as_neighbour_arrays, default_max_gap_s, within_track


@dataclass(frozen=True)
class Encroachment:
    """The post-encroachment time (PET) at one crossing of the ego's path with a user's.

    Attributes:
        other, kind: the road user.
        x_m, y_m: the crossing point of the two footprint-centre paths [m].
        pet_s: time from the first one's footprint leaving the point to the second one's
            footprint reaching it [s]; 0 if both covered it at once (a collision).
        first: who passed the point first, ``cybercar`` or ``other``.
        cybercar_interval_s, other_interval_s: when each footprint covered the point [s].
    """

    other: str
    kind: str
    x_m: float
    y_m: float
    pet_s: float
    first: Literal["cybercar", "other"]
    cybercar_interval_s: tuple[float, float]
    other_interval_s: tuple[float, float]


def _coverage(t: FloatArray, f: FloatArray, i: int, t_pass: float) -> tuple[float, float]:
    """When a footprint covers a point it passes between samples i and i+1 [s].

    `f` is the signed distance of the point to the footprint at each sample; the entry and
    exit are the zero crossings of `f` (linearly interpolated between samples) around the
    passing time. A covering that goes on at an end of the record is cut there.
    """
    inside = f <= 0
    n = len(f)
    if inside[i]:
        j = i
    elif inside[i + 1]:
        j = i + 1
    else:  # a footprint too small for its sampling: covered between samples only
        return t_pass, t_pass
    out_before = np.flatnonzero(~inside[:j])
    a = int(out_before[-1]) + 1 if len(out_before) else 0
    out_after = np.flatnonzero(~inside[j:])
    b = j + int(out_after[0]) - 1 if len(out_after) else n - 1
    if a == 0:
        enter = float(t[0])
    else:
        enter = float(t[a - 1] + f[a - 1] / (f[a - 1] - f[a]) * (t[a] - t[a - 1]))
    if b == n - 1:
        leave = float(t[-1])
    else:
        leave = float(t[b] - f[b] / (f[b + 1] - f[b]) * (t[b + 1] - t[b]))
    return min(enter, t_pass), max(leave, t_pass)


def _segments(x: FloatArray, y: FloatArray) -> FloatArray:
    return np.stack([np.stack([x[:-1], y[:-1]], axis=-1), np.stack([x[1:], y[1:]], axis=-1)],
                    axis=1)


def _pet(ego_iv: tuple[float, float], other_iv: tuple[float, float]
         ) -> tuple[float, Literal["cybercar", "other"]]:
    (e0, e1), (o0, o1) = ego_iv, other_iv
    if e0 <= o1 and o0 <= e1:
        return 0.0, "cybercar" if e0 <= o0 else "other"
    if e1 < o0:
        return o0 - e1, "cybercar"
    return e0 - o1, "other"


def post_encroachment_times(ego: EgoTrack, neighbours: object, *,
                            min_crossing_angle_deg: float = 20.0,
                            max_gap_s: float | None = None) -> list[Encroachment]:
    """Post-encroachment times where a road user's path crosses the ego's.

    Paths are the polylines of the true footprint centres (the ego's at its own sample rate,
    each user's at the neighbour rate, cut where the user disappears for more than
    `max_gap_s`). Only crossings count: the two paths must intersect at an angle of at least
    `min_crossing_angle_deg`, so a follower or a leader on the same lane (nearly collinear
    paths) gives none. At each crossing point P, each footprint's covering interval of P is
    found from the signed distance of P to the footprint at each sample (zero crossings
    interpolated linearly), and PET = entry of the second - exit of the first [s], 0 if the
    intervals overlap. Crossings of one user whose covering intervals overlap on both sides
    are one encounter: the smallest PET is kept.

    Returns:
        The encroachments in order of time.
    """
    users = within_track(ego, as_neighbour_arrays(neighbours))
    if len(users) < 2 or len(ego) < 2:
        return []
    gap = default_max_gap_s(users.t) if max_gap_s is None else max_gap_s
    ego_fp = ego.footprints()
    eseg = _segments(ego_fp.x, ego_fp.y)
    elen = np.hypot(*(eseg[:, 1] - eseg[:, 0]).T)
    emoving = np.flatnonzero(elen > 1e-9)
    if len(emoving) == 0:
        return []
    tree = shapely.STRtree(np.asarray(shapely.linestrings(eseg[emoving]), dtype=object))
    sin_min = math.sin(math.radians(min_crossing_angle_deg))
    out: list[Encroachment] = []
    for a, b in users.runs(gap):
        if b - a < 2:
            continue
        fp = users.footprints.take(np.arange(a, b))
        ot = users.t[a:b]
        oseg = _segments(fp.x, fp.y)
        olen = np.hypot(*(oseg[:, 1] - oseg[:, 0]).T)
        omoving = np.flatnonzero(olen > 1e-9)
        if len(omoving) == 0:
            continue
        pairs = tree.query(shapely.linestrings(oseg[omoving]), predicate="intersects")
        if pairs.shape[1] == 0:
            continue
        jo, je = omoving[pairs[0]], emoving[pairs[1]]
        p0, r = eseg[je, 0], eseg[je, 1] - eseg[je, 0]
        q0, q = oseg[jo, 0], oseg[jo, 1] - oseg[jo, 0]
        denom = r[:, 0] * q[:, 1] - r[:, 1] * q[:, 0]
        ok = np.abs(denom) >= sin_min * elen[je] * olen[jo]
        if not ok.any():
            continue
        p0, r, q0, q, denom, je, jo = p0[ok], r[ok], q0[ok], q[ok], denom[ok], je[ok], jo[ok]
        qp = q0 - p0
        u = np.clip((qp[:, 0] * q[:, 1] - qp[:, 1] * q[:, 0]) / denom, 0.0, 1.0)
        v = np.clip((qp[:, 0] * r[:, 1] - qp[:, 1] * r[:, 0]) / denom, 0.0, 1.0)
        points = p0 + u[:, None] * r
        te = ego.t[je] + u * (ego.t[je + 1] - ego.t[je])
        to = ot[jo] + v * (ot[jo + 1] - ot[jo])
        found: list[Encroachment] = []
        for k in np.argsort(to, kind="stable"):
            px, py = float(points[k, 0]), float(points[k, 1])
            ego_iv = _coverage(ego.t, signed_distances(ego_fp, px, py), int(je[k]),
                               float(te[k]))
            other_iv = _coverage(ot, signed_distances(fp, px, py), int(jo[k]), float(to[k]))
            pet, first = _pet(ego_iv, other_iv)
            enc = Encroachment(str(users.other[a]), str(users.kind[a]), px, py, pet, first,
                               ego_iv, other_iv)
            same = next((m for m, e in enumerate(found)
                         if _overlap(e.cybercar_interval_s, ego_iv)
                         and _overlap(e.other_interval_s, other_iv)), None)
            if same is None:
                found.append(enc)
            elif pet < found[same].pet_s:
                found[same] = enc
        out.extend(found)
    out.sort(key=lambda e: (min(e.cybercar_interval_s[0], e.other_interval_s[0]), e.other))
    return out


def _overlap(one: tuple[float, float], two: tuple[float, float]) -> bool:
    return one[0] <= two[1] and two[0] <= one[1]

