"""Where along the lanes a vehicle's laser scanner sees at least one pole, and a map of it.

Frames and units: net coordinates in metres (see `poles_gis.network`); positions along a lane
are arc lengths in metres from the lane's start along its centre line (shape length, which may
differ slightly from SUMO's ``length`` attribute); angles in degrees.

A vehicle at a point of a lane heads along the lane. It sees a pole when the pole is within
``range_m`` of that point and within the scanner's field of view ahead: the angle between the
heading and the direction to the pole is at most ``fov_deg / 2`` (for 180 degrees: the pole's
forward coordinate in the vehicle frame is >= 0).

Each lane is cut into n = ceil(length / step_m) equal intervals; the vehicle is placed at the
middle of each interval, and an interval counts as covered when a pole is seen from there.
Lengths, fractions and gaps are sums of whole intervals, so they are exact to within one
interval (at most ``step_m``) at each end of each covered stretch. Lane shapes are read through
`poles_gis.network.clean_shape`: a zero-length lane (real OSM networks have some) is one sample
of length 0, which weighs nothing in the totals.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
import shapely.ops
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from numpy.typing import NDArray

from poles_gis.database import PoleDatabase
from poles_gis.errors import PoleInputError
from poles_gis.network import DEFAULT_VCLASS, Lane, Network, check_vclass, lane_shape
from poles_gis.points import as_points, query_points
from poles_gis.pole import Pole

Stretch = tuple[float, float]
"""(start, end) along a lane, in metres from its start."""


@dataclass(frozen=True)
class LaneCoverage:
    """Coverage of one lane.

    Attributes:
        lane_id: the SUMO lane id.
        length_m: length of its centre line (m).
        covered_fraction: covered length / length (0..1).
        longest_gap_m: longest stretch without coverage (m).
        covered: the covered stretches, in order along the lane.
    """

    lane_id: str
    length_m: float
    covered_fraction: float
    longest_gap_m: float
    covered: tuple[Stretch, ...]

    @property
    def uncovered(self) -> tuple[Stretch, ...]:
        """The stretches without coverage, in order along the lane."""
        bounds = [0.0, *(x for stretch in self.covered for x in stretch), self.length_m]
        pairs = zip(bounds[::2], bounds[1::2], strict=True)
        return tuple((a, b) for a, b in pairs if b > a)


@dataclass(frozen=True)
class CoverageReport:
    """Coverage of a set of lanes by a pole layout; totals are length-weighted.

    Attributes:
        lanes: per-lane coverage, sorted by lane id.
        range_m: scanner range used (m).
        fov_deg: scanner field of view used (degrees).
        step_m: longest sampling interval used (m).
    """

    lanes: tuple[LaneCoverage, ...]
    range_m: float
    fov_deg: float
    step_m: float

    @property
    def total_length_m(self) -> float:
        """Summed length of the lanes (m)."""
        return sum(lane.length_m for lane in self.lanes)

    @property
    def covered_length_m(self) -> float:
        """Summed covered length (m)."""
        return sum(lane.length_m * lane.covered_fraction for lane in self.lanes)

    @property
    def covered_fraction(self) -> float:
        """Covered length / total length (0..1; 0 for no lanes)."""
        total = self.total_length_m
        return self.covered_length_m / total if total > 0 else 0.0

    @property
    def longest_gap_m(self) -> float:
        """Longest uncovered stretch of any lane (m)."""
        return max((lane.longest_gap_m for lane in self.lanes), default=0.0)


def coverage(
    net: Network,
    poles: PoleDatabase | Sequence[Pole],
    *,
    range_m: float = 12.0,
    fov_deg: float = 180.0,
    vclass: str = DEFAULT_VCLASS,
    lanes: Sequence[str] | None = None,
    step_m: float = 0.5,
) -> CoverageReport:
    """Coverage of the drivable lanes of `vclass` (or of `lanes`) by `poles` (module docstring).

    Args:
        net: the road network.
        poles: the pole layout.
        range_m: scanner range (m, > 0).
        fov_deg: scanner field of view, centred on the heading (degrees, 0 < fov <= 360).
        vclass: the vehicle class whose drivable lanes are analysed.
        lanes: only these lane ids (each must allow `vclass`); default: every drivable lane.
        step_m: longest sampling interval along a lane (m, > 0).

    Raises:
        PoleInputError: a parameter out of range, an unknown class or lane id.
    """
    _check(range_m, fov_deg, step_m)
    chosen = _chosen_lanes(net, vclass, lanes)
    xy = _pole_xy(poles)
    results = []
    tree = shapely.STRtree(as_points(xy))
    for lane in chosen:
        length, mid, heading = _samples(lane_shape(lane), step_m)
        seen = _seen(tree, xy, mid, heading, range_m, fov_deg)
        results.append(_lane_coverage(lane.getID(), length, seen))
    return CoverageReport(tuple(results), range_m, fov_deg, step_m)


def visible_from(
    points_xy: NDArray[np.float64],
    headings_rad: NDArray[np.float64],
    poles: PoleDatabase | Sequence[Pole],
    *,
    range_m: float = 12.0,
    fov_deg: float = 180.0,
) -> NDArray[np.bool_]:
    """For each vehicle pose (point and heading), is a pole within range and field of view?

    This is the test `coverage` applies along lanes, for any path (a cybercar's route, say).

    Args:
        points_xy: N x 2 scanner positions (net coordinates, m); a pose with a non-finite
            coordinate sees nothing.
        headings_rad: N headings (rad, counter-clockwise from east).
        poles: the pole layout.
        range_m: scanner range (m, > 0).
        fov_deg: field of view centred on the heading (degrees, 0 < fov <= 360).
    """
    _check(range_m, fov_deg, 1.0)
    xy = _pole_xy(poles)
    points = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
    return _seen(shapely.STRtree(as_points(xy)), xy, points,
                 np.asarray(headings_rad, dtype=np.float64), range_m, fov_deg)


def _check(range_m: float, fov_deg: float, step_m: float) -> None:
    for name, value, ok, expected in (
        ("range_m", range_m, range_m > 0, "a distance > 0 m"),
        ("fov_deg", fov_deg, 0 < fov_deg <= 360, "an angle in (0, 360] degrees"),
        ("step_m", step_m, step_m > 0, "a distance > 0 m"),
    ):
        if not (ok and math.isfinite(value)):
            raise PoleInputError(f"{name} = {value!r}: expected {expected}", field=name)


def _chosen_lanes(net: Network, vclass: str, lane_ids: Sequence[str] | None) -> list[Lane]:
    check_vclass(vclass)
    if lane_ids is None:
        return net.drivable_lanes(vclass)
    chosen = [net.lane(lane_id) for lane_id in sorted(set(lane_ids))]
    for lane in chosen:
        if not lane.allows(vclass):
            raise PoleInputError(
                f"lane {lane.getID()!r} does not allow vehicle class {vclass!r}",
                net.source, "lanes",
            )
    return chosen


def _pole_xy(poles: PoleDatabase | Sequence[Pole]) -> NDArray[np.float64]:
    """N x 2 pole positions (m); PoleInputError naming a pole whose position is not finite."""
    if isinstance(poles, PoleDatabase):
        return np.asarray(poles.xy)
    for pole in poles:
        if not (math.isfinite(pole.x) and math.isfinite(pole.y)):
            raise PoleInputError(f"pole {pole.id!r} at ({pole.x}, {pole.y}): expected a "
                                 "finite position", field="poles")
    return np.array([(p.x, p.y) for p in poles], dtype=np.float64).reshape(-1, 2)


def _samples(
    shape: NDArray[np.float64], step_m: float
) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """Lane length (m), middles of its n equal intervals (n x 2) and headings there (rad)."""
    seg = np.diff(shape, axis=0)
    seg_len = np.hypot(seg[:, 0], seg[:, 1])
    ends = np.cumsum(seg_len)
    length = float(ends[-1])
    if length <= 0:
        return 0.0, shape[:1], np.zeros(1)
    n = max(1, math.ceil(length / step_m))
    s = (np.arange(n) + 0.5) * (length / n)
    i = np.minimum(np.searchsorted(ends, s, side="right"), len(seg) - 1)
    along = s - (ends[i] - seg_len[i])
    unit = seg[i] / np.where(seg_len[i] > 0, seg_len[i], 1.0)[:, None]
    return length, shape[i] + unit * along[:, None], np.arctan2(unit[:, 1], unit[:, 0])


def _seen(
    tree: shapely.STRtree, xy: NDArray[np.float64], mid: NDArray[np.float64],
    heading: NDArray[np.float64], range_m: float, fov_deg: float,
) -> NDArray[np.bool_]:
    """For each sample: is a pole within range and within the field of view ahead?"""
    sample, pole = query_points(tree, mid, within_m=range_m)
    v = xy[pole] - mid[sample]
    cos_h, sin_h = np.cos(heading[sample]), np.sin(heading[sample])
    ahead = v[:, 0] * cos_h + v[:, 1] * sin_h
    left = -v[:, 0] * sin_h + v[:, 1] * cos_h
    bearing = np.abs(np.arctan2(left, ahead))
    visible = bearing <= math.radians(fov_deg) / 2 + 1e-12
    seen = np.zeros(len(mid), dtype=bool)
    seen[sample[visible]] = True
    return seen


def _lane_coverage(lane_id: str, length: float, seen: NDArray[np.bool_]) -> LaneCoverage:
    """Covered stretches and longest gap from the per-interval flags of a lane."""
    step = length / len(seen)
    starts, ends = _runs(seen)
    gap_starts, gap_ends = _runs(~seen)
    return LaneCoverage(
        lane_id=lane_id,
        length_m=length,
        covered_fraction=float(seen.mean()),
        longest_gap_m=float(np.max(gap_ends - gap_starts, initial=0) * step),
        covered=tuple((float(a * step), float(min(b * step, length)))
                      for a, b in zip(starts, ends, strict=True)),
    )


def _runs(flags: NDArray[np.bool_]) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Start and end (exclusive) indices of the runs of True in `flags`."""
    change = np.flatnonzero(np.diff(np.concatenate([[0], flags.astype(np.int8), [0]])))
    return change[::2], change[1::2]


def plot_coverage(
    net: Network,
    poles: PoleDatabase | Sequence[Pole],
    report: CoverageReport,
    path_png: Path | str,
    streets: Callable[[Axes], object] | None = None,
) -> None:
    """Draw `report` to a PNG: covered stretches green, uncovered red, poles as dots, over
    the streets; equal aspect, net coordinates in metres; title with the totals.

    Args:
        streets: draws the streets underneath on the axes it is given (``cosim poles
            coverage`` passes the lanes as filled polygons, `cosim.results.network_map`);
            None: every lane's centre line in light grey.
    """
    figure = Figure(figsize=_figure_size(net.bounds), dpi=150)
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    if streets is not None:
        streets(axes)
        lanes_handle: Artist = Patch(facecolor="#b3b3b3", label="streets")
    else:
        every_lane = [lane_shape(lane) for edge in net.sumo.getEdges()
                      for lane in edge.getLanes()]
        axes.add_collection(LineCollection(every_lane, colors="#d9d9d9", linewidths=0.6,
                                           zorder=1))
        lanes_handle = Line2D([], [], color="#d9d9d9", label="lanes")
    covered, uncovered = _stretch_lines(net, report)
    axes.add_collection(LineCollection(uncovered, colors="#d62728", linewidths=1.2, zorder=2))
    axes.add_collection(LineCollection(covered, colors="#2ca02c", linewidths=1.6, zorder=3))
    xy = _pole_xy(poles)
    axes.scatter(xy[:, 0], xy[:, 1], s=4, c="black", zorder=4)
    axes.legend(handles=[
        lanes_handle,
        Line2D([], [], color="#2ca02c", label=f"covered ({report.covered_length_m:.0f} m)"),
        Line2D([], [], color="#d62728",
               label=f"uncovered ({report.total_length_m - report.covered_length_m:.0f} m)"),
        Line2D([], [], color="black", marker="o", linestyle="", markersize=3,
               label=f"poles ({len(xy)})"),
    ], loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    axes.set_aspect("equal")
    axes.autoscale_view()
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.set_title(
        f"{100 * report.covered_fraction:.1f} % of {report.total_length_m / 1000:.2f} km of lanes "
        f"covered, longest gap {report.longest_gap_m:.0f} m\n"
        f"scanner range {report.range_m:g} m, field of view {report.fov_deg:g} deg",
        fontsize="medium",
    )
    path = Path(path_png)
    tmp = path.with_name(path.name + ".tmp")
    figure.savefig(tmp, format="png", bbox_inches="tight")
    os.replace(tmp, path)


def _figure_size(bounds: tuple[float, float, float, float]) -> tuple[float, float]:
    """Figure size (inches) of the network's aspect ratio, at most 12 inches wide or high."""
    width, height = max(bounds[2] - bounds[0], 1.0), max(bounds[3] - bounds[1], 1.0)
    scale = 12.0 / max(width, height)
    return max(width * scale, 4.0), max(height * scale, 4.0)


def _stretch_lines(
    net: Network, report: CoverageReport
) -> tuple[list[NDArray[np.float64]], list[NDArray[np.float64]]]:
    """Polylines of the covered and of the uncovered stretches of the report's lanes."""
    covered: list[NDArray[np.float64]] = []
    uncovered: list[NDArray[np.float64]] = []
    for lane in report.lanes:
        line = shapely.LineString(lane_shape(net.lane(lane.lane_id)))
        for stretches, out in ((lane.covered, covered), (lane.uncovered, uncovered)):
            for a, b in stretches:
                part = shapely.ops.substring(line, a, b)
                out.append(shapely.get_coordinates(part))
    return covered, uncovered
