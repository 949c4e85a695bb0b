"""What the recorder kept of a cybercar and of the road users around it, as arrays.

The safety metrics (`cosim.metrics.safety`, `.ttc`, `.encroachment`) read these and nothing
else:

- the cybercar's true trajectory, an `EgoTrack` (30 Hz in a run), placed by the middle of
  its rear axle, its footprint given by its `cosim.footprints.Outline`;
- the road users around it (``neighbours.parquet`` rows of this cybercar, 10 Hz), as
  `NeighbourArrays`: a pyarrow Table, a pandas DataFrame or a mapping of columns ``t,
  other, kind, x, y, heading, speed, length, width`` (see `as_neighbour_arrays`), each row
  a footprint centred on its (x, y): a circle of diameter ``width`` for a ``pedestrian``,
  an oriented rectangle otherwise.

Frames and units: net coordinates (x east, y north) [m], headings [rad] counter-clockwise
from +x, times [s], speeds [m/s] (along the heading, >= 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
from numpy.typing import ArrayLike, NDArray

from cosim.footprints import PEDESTRIAN, BoolArray, Footprints, Outline, RoadUserState
from cosim.geometry import FloatArray, wrap_angles

NEIGHBOUR_COLUMNS = ("t", "other", "kind", "x", "y", "heading", "speed", "length", "width")
"""Columns read from the neighbours table."""

TIME_TOL_S = 1e-9
"""Slack on time comparisons (sample times are sums of float steps) [s]."""


# ---------------------------------------------------------------------- ego track


@dataclass(frozen=True, eq=False)
class EgoPoses:
    """Poses of the cybercar at given times (in any order), e.g. sampled from an `EgoTrack`.

    Attributes:
        t: times [s].
        x, y: middle of the rear axle, net frame [m].
        heading: heading, counter-clockwise from +x [rad].
        speed: speed along the heading, >= 0 [m/s].
        outline: the cybercar's body about the middle of its rear axle.
    """

    t: FloatArray
    x: FloatArray
    y: FloatArray
    heading: FloatArray
    speed: FloatArray
    outline: Outline

    def __post_init__(self) -> None:
        n = None
        for name in ("t", "x", "y", "heading", "speed"):
            value = np.asarray(getattr(self, name), dtype=np.float64)
            if value.ndim != 1:
                raise ValueError(f"{type(self).__name__}.{name} must be one-dimensional")
            if n is not None and value.shape[0] != n:
                raise ValueError(f"{type(self).__name__} arrays must have the same length")
            n = value.shape[0]
            object.__setattr__(self, name, value)

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def footprints(self) -> Footprints:
        """The ego's footprint at each pose (rectangles centred on the footprint centre)."""
        return self.outline.footprints(self.x, self.y, self.heading, self.speed)


@dataclass(frozen=True, eq=False)
class EgoTrack(EgoPoses):
    """The true trajectory of the cybercar: `EgoPoses` at strictly increasing times.

    At least one sample; t [s] strictly increasing (30 Hz in a run).
    """

    def __post_init__(self) -> None:
        super().__post_init__()
        if len(self) == 0:
            raise ValueError("EgoTrack needs at least one sample")
        if np.any(np.diff(self.t) <= 0):
            raise ValueError("EgoTrack.t must be strictly increasing")

    def covers(self, times: ArrayLike) -> BoolArray:
        """True where a time lies within the recorded span [t[0], t[-1]]."""
        tt = np.asarray(times, dtype=np.float64)
        return np.asarray((tt >= self.t[0] - TIME_TOL_S) & (tt <= self.t[-1] + TIME_TOL_S))

    def sample(self, times: ArrayLike, method: Literal["linear", "nearest"] = "linear"
               ) -> EgoPoses:
        """The poses at other times, in their order (clamped to the recorded span).

        Linear interpolation of x, y and speed; headings are interpolated on the circle
        (along the shorter arc between samples). ``nearest`` takes the nearest sample.
        """
        tt = np.atleast_1d(np.asarray(times, dtype=np.float64))
        if method == "nearest":
            i = np.clip(np.searchsorted(self.t, tt), 1, max(len(self) - 1, 1))
            if len(self) == 1:
                j = np.zeros(tt.shape, dtype=np.intp)
            else:
                j = np.where(tt - self.t[i - 1] <= self.t[i] - tt, i - 1, i)
            x, y, h, v = self.x[j], self.y[j], self.heading[j], self.speed[j]
        elif method == "linear":
            x = np.interp(tt, self.t, self.x)
            y = np.interp(tt, self.t, self.y)
            h = wrap_angles(np.interp(tt, self.t, np.unwrap(self.heading)))
            v = np.interp(tt, self.t, self.speed)
        else:
            raise ValueError(f"unknown sampling method {method!r}")
        return EgoPoses(tt, x, y, h, v, self.outline)

    def between(self, start_s: float, end_s: float) -> EgoTrack | None:
        """The samples within [start, end] [s]; None if there is none."""
        keep = (self.t >= start_s - TIME_TOL_S) & (self.t <= end_s + TIME_TOL_S)
        if not keep.any():
            return None
        return EgoTrack(self.t[keep], self.x[keep], self.y[keep], self.heading[keep],
                        self.speed[keep], self.outline)

    def state_at(self, t_s: float) -> RoadUserState:
        """The ego's footprint state at one time (linear interpolation)."""
        fp = self.sample([t_s]).footprints()
        return RoadUserState(float(fp.x[0]), float(fp.y[0]), float(fp.heading[0]),
                             float(fp.speed[0]), self.outline.length_m, self.outline.width_m)


# ---------------------------------------------------------------------- neighbours


@dataclass(frozen=True, eq=False)
class NeighbourArrays:
    """The road users around the ego, sorted by (other, t): who, when, and their footprints.

    Attributes:
        t: sample times [s].
        other: road user ids.
        kind: `PEDESTRIAN` or a SUMO vehicle class.
        footprints: each row's footprint (a circle where kind is `PEDESTRIAN`).
    """

    t: FloatArray
    other: NDArray[np.str_]
    kind: NDArray[np.str_]
    footprints: Footprints

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def take(self, index: ArrayLike) -> NeighbourArrays:
        """The rows at `index` (integer indices or a boolean mask), order kept."""
        i = np.asarray(index)
        return NeighbourArrays(self.t[i], self.other[i], self.kind[i], self.footprints.take(i))

    def run_starts(self, max_gap_s: float) -> BoolArray:
        """True at each row that begins a run of consecutive rows of one road user: where
        the user changes or where its samples are more than `max_gap_s` apart (the user
        went out of sight)."""
        new = np.ones(len(self), dtype=bool)
        new[1:] = (self.other[1:] != self.other[:-1]) | (np.diff(self.t) > max_gap_s)
        return new

    def runs(self, max_gap_s: float) -> list[tuple[int, int]]:
        """Runs of consecutive rows of one road user (see `run_starts`): [(start, stop)] row
        slices."""
        n = len(self)
        if n == 0:
            return []
        starts = np.flatnonzero(self.run_starts(max_gap_s))
        stops = np.append(starts[1:], n)
        return [(int(a), int(b)) for a, b in zip(starts, stops, strict=True)]


def _column(table: Any, name: str, text: bool) -> NDArray[Any]:
    if isinstance(table, pa.Table):
        col = table.column(name)
        if text:
            col = pc.cast(col, pa.string())
            return np.asarray(col.to_numpy(), dtype=str)
        return np.asarray(col.to_numpy(), dtype=np.float64)
    values = np.asarray(table[name])
    return values.astype(str) if text else values.astype(np.float64)


def as_neighbour_arrays(table: object, cybercar_id: str | None = None) -> NeighbourArrays:
    """The neighbours table as sorted arrays.

    Args:
        table: a pyarrow Table, a pandas DataFrame, a mapping of column arrays, or an already
            converted `NeighbourArrays` (returned as is), with the columns
            `NEIGHBOUR_COLUMNS`; None for no road user at all.
        cybercar_id: keep only the rows of this cybercar (needs a ``cybercar`` column, as in
            neighbours.parquet); None keeps every row.

    Rows with a non-finite number are dropped; the rest are sorted by (other, t).
    """
    if isinstance(table, NeighbourArrays):
        return table
    if table is None:
        empty = np.zeros(0)
        no_text = np.zeros(0, dtype=str)
        return NeighbourArrays(empty, no_text, no_text,
                               Footprints(empty, empty, empty, empty, empty, empty,
                                          np.zeros(0, dtype=bool)))
    cols = {name: _column(table, name, name in ("other", "kind")) for name in NEIGHBOUR_COLUMNS}
    keep = np.ones(cols["t"].shape[0], dtype=bool)
    if cybercar_id is not None:
        keep &= _column(table, "cybercar", True) == cybercar_id
    for name in NEIGHBOUR_COLUMNS:
        if name not in ("other", "kind"):
            keep &= np.isfinite(cols[name])
    order = np.flatnonzero(keep)
    order = order[np.lexsort((cols["t"][order], cols["other"][order]))]
    c = {name: value[order] for name, value in cols.items()}
    return NeighbourArrays(c["t"], c["other"], c["kind"],
                           Footprints(c["x"], c["y"], c["heading"], c["speed"], c["length"],
                                      c["width"], np.asarray(c["kind"] == PEDESTRIAN)))


def default_max_gap_s(t: FloatArray) -> float:
    """1.5 sampling periods of the neighbours table (median step of its distinct times)."""
    steps = np.diff(np.unique(t))
    steps = steps[steps > 1e-6]
    return 1.5 * float(np.median(steps)) if len(steps) else math.inf


def within_track(ego: EgoTrack, users: NeighbourArrays) -> NeighbourArrays:
    """The neighbour rows within the ego's recorded span."""
    return users.take(np.flatnonzero(ego.covers(users.t)))
