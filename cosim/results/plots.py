"""Plots written into a run directory (matplotlib, Agg, no display needed)."""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from cosim.colours import cybercar_colour
from cosim.compile import vehicle_params
from cosim.footprints import Outline, footprint_gaps
from cosim.metrics.localisation import pose_errors
from cosim.metrics.tracking import cybercar_rows
from cosim.metrics.truth import EgoTrack, as_neighbour_arrays
from cosim.results.network_map import (
    LANE_COLOURS,
    LANE_LABELS,
    draw_network,
    recorded_network,
)
from cosim.results.records import read_events
from cosim.results.writer import damaged_records, read_json_object, write_bytes
from cosim.scenario import CybercarSpec


def save_png(figure: Figure, path: Path) -> None:
    """Write `figure` as a PNG under its final name only once it is complete."""
    save_figure(figure, path, dpi=110, bbox_inches="tight")


def save_figure(figure: Figure, path: Path, **savefig: Any) -> None:
    """Write `figure` as a PNG atomically (`cosim.results.writer`), `savefig` options
    passed on."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", **savefig)
    write_bytes(path, buffer.getvalue())


def plot_run(run_dir: Path) -> None:
    """The pictures of a run, drawn from its records: map.png, localisation.png and
    safety.png."""
    table = pq.read_table(run_dir / "trajectories.parquet")
    around = pq.read_table(run_dir / "neighbours.parquet")
    paths = pq.read_table(run_dir / "paths.parquet", columns=["cybercar", "x", "y"])
    poles = pq.read_table(run_dir / "poles.parquet", columns=["source", "x", "y"])
    bodies = body_outlines(run_dir)
    ids = list(bodies)
    if ids:
        events = read_events(run_dir) if (run_dir / "events.jsonl").is_file() else []
        save_png(map_figure(run_dir, table, paths, poles, events, ids), run_dir / "map.png")
        plot_localisation(table, run_dir, ids)
    plot_safety(table, around, run_dir, bodies)


def body_outlines(run_dir: Path) -> dict[str, Outline]:
    """Each cybercar's body, in the order of the run's scenario.json.

    Raises:
        InputError: scenario.json is missing or damaged (naming it).
    """
    scenario = read_json_object(run_dir / "scenario.json")
    with damaged_records(run_dir):
        return {c["id"]: vehicle_params(CybercarSpec.model_validate(c).vehicle).outline
                for c in scenario["cybercars"]}


INCIDENT_MARKERS: Mapping[str, tuple[str, str, str]] = {
    "collision": ("X", "#d7191c", "collision"),
    "conflict": ("^", "#fdae61", "conflict (TTC < 1.5 s)"),
    "degraded": ("D", "#2b2b2b", "degraded mode"),
    "recovered": ("D", "#1a9641", "degraded mode ends"),
    "actor_start": ("*", "#008080", "scripted actor starts"),
}
"""How the map marks each kind of incident: (marker, colour, legend)."""


def map_figure(run_dir: Path, table: pa.Table, paths: pa.Table | None,
               poles: pa.Table | None, events: Sequence[Mapping[str, Any]],
               ids: Sequence[str]) -> Figure:
    """The map of a run (`map.png`, and the report's): the network's streets (when its file
    is at hand), each cybercar's planned path (wide and light), true track (solid) and
    estimated track (dashed) in its own colour, its start and arrival, the database's
    poles and the reflectors that are not in it, and the incidents where they happened."""
    from matplotlib.lines import Line2D

    figure = Figure(figsize=(10.5, 8.5))
    FigureCanvasAgg(figure)
    ax = figure.add_subplot()
    figure.subplots_adjust(left=0.07, right=0.74, bottom=0.07, top=0.94)
    network = recorded_network(run_dir)
    streets = draw_network(ax, network, legend=False) if network is not None else None
    handles: list[Any] = []
    if poles is not None and poles.num_rows:
        source = np.asarray(pc.cast(poles["source"], pa.string()).to_pylist())
        x, y = poles["x"].to_numpy(), poles["y"].to_numpy()
        db, world = source == "database", source == "world"
        ax.scatter(x[db], y[db], s=4, c="black", zorder=2)
        handles.append(Line2D([], [], ls="", marker="o", markersize=3, color="black",
                              label="poles"))
        known = {(round(a, 3), round(b, 3)) for a, b in zip(x[db], y[db], strict=True)}
        odd = np.array([(round(a, 3), round(b, 3)) not in known
                        for a, b in zip(x[world], y[world], strict=True)], dtype=bool)
        if odd.any():
            ax.scatter(x[world][odd], y[world][odd], s=18, facecolors="none",
                       edgecolors="red", zorder=2)
            handles.append(Line2D([], [], ls="", marker="o", markersize=5, mfc="none",
                                  mec="red", label="reflectors not in the database"))
    tracks = {}
    for k, car in enumerate(ids):
        colour = cybercar_colour(k)
        if paths is not None:
            planned = cybercar_rows(paths, car)
            ax.plot(planned["x"].to_numpy(), planned["y"].to_numpy(), color=colour, lw=5,
                    alpha=0.25, solid_capstyle="round", zorder=1)
        rows = cybercar_rows(table, car)
        handles.append(Line2D([], [], color=colour, lw=1.4, label=car))
        if not rows.num_rows:
            continue
        t, x, y = (rows[c].to_numpy() for c in ("t", "x", "y"))
        tracks[car] = (t, x, y, colour)
        ax.plot(x, y, color=colour, lw=1.1, zorder=3)
        ax.plot(rows["est_x"].to_numpy(), rows["est_y"].to_numpy(), color=colour, lw=0.9,
                ls=(0, (3, 2)), zorder=4)
        ax.plot(x[0], y[0], marker="o", ms=7, mfc="white", mec=colour, mew=2, zorder=6)
        ax.annotate(car, (x[0], y[0]), xytext=(5, 5), textcoords="offset points",
                    fontsize=8, color=colour, zorder=7)
    arrived = False
    seen: set[str] = set()
    for event in events:
        kind, car = str(event.get("type")), str(event.get("cybercar"))
        if car not in tracks:
            continue
        t, x, y, colour = tracks[car]
        if kind == "arrival":
            ax.plot(x[-1], y[-1], marker="s", ms=7, mfc=colour, mec="black", zorder=6)
            arrived = True
        elif kind in INCIDENT_MARKERS:
            at = float(event["t"])
            where = ((float(event["x"]), float(event["y"])) if "x" in event and "y" in event
                     else (float(np.interp(at, t, x)), float(np.interp(at, t, y))))
            marker, fill, _ = INCIDENT_MARKERS[kind]
            ax.plot(*where, marker=marker, ms=8, mfc=fill, mec="black", mew=0.6, ls="",
                    zorder=8)
            seen.add(kind)
    handles += [Line2D([], [], color="#555555", lw=5, alpha=0.3, label="planned path"),
                Line2D([], [], color="#555555", lw=1.1, label="true track"),
                Line2D([], [], color="#555555", lw=0.9, ls=(0, (3, 2)),
                       label="estimated track"),
                Line2D([], [], ls="", marker="o", ms=7, mfc="white", mec="#555555", mew=2,
                       label="start")]
    if arrived:
        handles.append(Line2D([], [], ls="", marker="s", ms=7, mfc="#999999", mec="black",
                              label="arrival"))
    for kind, (marker, fill, label) in INCIDENT_MARKERS.items():
        if kind in seen:
            handles.append(Line2D([], [], ls="", marker=marker, ms=8, mfc=fill, mec="black",
                                  mew=0.6, label=label))
    if streets is not None:
        handles += [Patch(facecolor=LANE_COLOURS[kind], edgecolor="#9a9a9a", linewidth=0.5,
                          label=LANE_LABELS[kind])
                    for kind in ("lane", "shared_lane", "sidewalk", "crossing")]
    else:
        ax.set_aspect("equal")
        ax.autoscale()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("paths, true and estimated tracks, incidents")
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              fontsize="small", frameon=False)
    return figure


def plot_localisation(table: pa.Table, run_dir: Path, ids: Sequence[str]) -> None:
    """`localisation.png`: position and heading errors over time with their 3-sigma
    bounds, per cybercar."""
    figure = Figure(figsize=(10, 3.2 * max(len(ids), 1)))
    FigureCanvasAgg(figure)
    for k, car in enumerate(ids):
        rows = cybercar_rows(table, car)
        ax_pos = figure.add_subplot(len(ids), 2, 2 * k + 1)
        ax_head = figure.add_subplot(len(ids), 2, 2 * k + 2)
        if rows.num_rows:
            t = rows["t"].to_numpy()
            ex, ey, eh = pose_errors(rows)
            bound = 3.0 * np.sqrt(rows["var_x"].to_numpy() + rows["var_y"].to_numpy())
            ax_pos.plot(t, np.hypot(ex, ey), lw=0.8, label="position error")
            ax_pos.plot(t, bound, lw=0.8, color="tab:red", label="3 sigma")
            hb = 3.0 * np.degrees(np.sqrt(rows["var_heading"].to_numpy()))
            ax_head.plot(t, np.degrees(eh), lw=0.8, label="heading error")
            ax_head.plot(t, hb, lw=0.8, color="tab:red", label="+-3 sigma")
            ax_head.plot(t, -hb, lw=0.8, color="tab:red")
            ax_pos.legend(loc="upper right", fontsize="small")
            ax_head.legend(loc="upper right", fontsize="small")
        else:  # not departed yet when the run stopped
            ax_pos.set_title(f"{car} did not drive", fontsize="small")
        ax_pos.set_ylabel(f"{car}: m")
        ax_head.set_ylabel("deg")
        ax_pos.set_xlabel("t (s)")
        ax_head.set_xlabel("t (s)")
    figure.tight_layout()
    save_png(figure, run_dir / "localisation.png")


def plot_safety(table: pa.Table, neighbours: pa.Table, run_dir: Path,
                bodies: Mapping[str, Outline]) -> None:
    """`safety.png`: speed and the distance to the nearest road user over time, per
    cybercar (true footprint gap, and the gap the onboard anticollision saw ahead); a line
    breaks where nobody was near (no neighbour sample) or nothing was seen ahead."""
    ids = list(bodies)
    figure = Figure(figsize=(12, 3.0 * max(len(ids), 1)))
    FigureCanvasAgg(figure)
    for k, car in enumerate(ids):
        rows = cybercar_rows(table, car)
        ax = figure.add_subplot(len(ids), 1, k + 1)
        twin = ax.twinx()
        far = 25.0
        if rows.num_rows:
            t = rows["t"].to_numpy()
            ax.plot(t, rows["speed"].to_numpy(), lw=1.0, color="tab:blue", label="speed")
            ax.plot(t, rows["speed_cmd"].to_numpy(), lw=0.6, color="tab:cyan",
                    label="speed the tracking law asks for\n(braking for an obstacle or the "
                          "end\nof the path may hold the speed below)")
            gap_t, gap = nearest_gaps(rows, neighbours, car, bodies[car])
            twin.plot(*with_breaks(gap_t, gap, NEIGHBOUR_GAP_S), lw=0.8, color="tab:red",
                      label="nearest road user (true)")
            seen = rows["obstacle_gap"].to_numpy()
            twin.plot(t, seen, lw=0.8, color="tab:orange", ls="--",
                      label="obstacle on the path (onboard)")
            finite = np.concatenate([gap[np.isfinite(gap)], seen[np.isfinite(seen)]])
            if len(finite):
                far = max(5.0, 1.05 * float(finite.max()))
        ax.set_ylabel(f"{car}: speed (m/s)")
        twin.set_ylabel("distance (m)")
        twin.set_ylim(0.0, far)
        ax.set_xlabel("t (s)")
        lines = ax.get_legend_handles_labels()
        others = twin.get_legend_handles_labels()
        ax.legend(lines[0] + others[0], lines[1] + others[1], loc="upper left",
                  bbox_to_anchor=(1.07, 1.0), fontsize="small", frameon=False)
    figure.tight_layout()
    save_png(figure, run_dir / "safety.png")


NEIGHBOUR_GAP_S = 0.15
"""Neighbour samples further apart than this [s] (10 Hz) had nobody near in between."""


def with_breaks(t: np.ndarray, y: np.ndarray, max_gap_s: float
                ) -> tuple[np.ndarray, np.ndarray]:
    """(t, y) with a NaN between two samples more than `max_gap_s` apart, so that a line
    plot breaks there instead of joining them straight across."""
    if len(t) < 2:
        return t, y
    cut = np.flatnonzero(np.diff(t) > max_gap_s) + 1
    return (np.insert(t.astype(float), cut, np.nan), np.insert(y.astype(float), cut, np.nan))


def nearest_gaps(rows: pa.Table, neighbours: pa.Table, car: str, body: Outline
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Times and true footprint gap to the nearest road user of a cybercar [s, m]."""
    users = as_neighbour_arrays(neighbours, car)
    if len(users.t) == 0:
        return np.zeros(0), np.zeros(0)
    track = EgoTrack(rows["t"].to_numpy(), rows["x"].to_numpy(), rows["y"].to_numpy(),
                     rows["heading"].to_numpy(), rows["speed"].to_numpy(), body)
    ego = track.sample(users.t, method="nearest").footprints()
    gaps = footprint_gaps(ego, users.footprints)
    times = np.unique(users.t)
    nearest = np.full(len(times), np.inf)
    np.minimum.at(nearest, np.searchsorted(times, users.t), gaps)
    return times, nearest
