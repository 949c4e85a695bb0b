"""`cosim report`: one self-contained HTML page for a run directory or a sweep directory.

A run's page: the run (scenario, seed, versions, input hashes), one table row per cybercar,
the map (planned, true and estimated paths, the poles of the database and the reflectors of
the world, the events where they happened), per cybercar the position and heading errors
with their 3-sigma bounds, then speed, nearest road user, obstacle seen onboard and time to
collision over time, the collisions (counted by class, then each with its class, the type
of lane where it happened and the speeds) and the table of events. A sweep's page: per
variant the statistics of the headline metrics over its seeds (mean, 95 % interval, min,
max), and the comparison plots. Plots are PNG embedded as base64: the page is one file that
can be mailed or archived without its directory. It is written under a temporary name and
renamed.
"""

from __future__ import annotations

import base64
import csv
import html
import io
import re
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from cosim.errors import InputError
from cosim.footprints import Outline
from cosim.metrics.collisions import COLLISION_CLASSES, class_counts, classify
from cosim.metrics.localisation import pose_errors
from cosim.metrics.tracking import cybercar_rows
from cosim.metrics.truth import EgoTrack
from cosim.metrics.ttc import ttc_samples
from cosim.results.formatting import format_value
from cosim.results.incidents import Incident, run_incidents
from cosim.results.network_map import draw_network, recorded_network
from cosim.results.plots import (
    NEIGHBOUR_GAP_S,
    body_outlines,
    map_figure,
    nearest_gaps,
    with_breaks,
)
from cosim.results.records import read_events
from cosim.results.writer import damaged_records, read_json_object, read_table, write_text
from cosim.world.network import RoadNetwork

EVENT_ROWS_MAX = 300
"""Events listed in a run's table (pole detections are never listed: they are thousands)."""
TTC_SHOWN_S = 10.0
"""Times to collision above this are not plotted."""
_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 75em;
       color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 2em;
       border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.5em 0 1em; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }
th { background: #f3f3f3; } td.text, th.text { text-align: left; }
img { max-width: 100%; } .bad { color: #b00; font-weight: bold; }
.note { color: #555; font-size: 0.9em; }
"""


def write_report(directory: Path, out: Path | None = None) -> Path:
    """The report of a run directory (summary.json) or of a sweep directory (results.csv).

    Returns:
        The page written (`directory/report.html` unless `out` is given).

    Raises:
        InputError: the directory is neither a finished run nor a sweep.
    """
    if not directory.is_dir():
        raise InputError("no such directory", source=directory)
    target = out if out is not None else directory / "report.html"
    if (directory / "summary.json").is_file():
        page = run_page(directory)
    elif (directory / "results.csv").is_file():
        page = sweep_page(directory)
    else:
        raise InputError("neither a run directory (summary.json) nor a sweep directory "
                         "(results.csv)", source=directory)
    write_text(target, page)
    return target


# ---------------------------------------------------------------------- HTML pieces

def _esc(value: Any) -> str:
    return html.escape(str(value))


def _fmt(value: Any, digits: int = 3) -> str:
    return "&ndash;" if value is None else _esc(format_value(value, digits))


def _table(header: Sequence[str], rows: Iterable[Sequence[str]], text_columns: int = 1
           ) -> str:
    """An HTML table of already-formatted cells (the first `text_columns` left-aligned)."""
    def cell(tag: str, k: int, content: str) -> str:
        cls = ' class="text"' if k < text_columns else ""
        return f"<{tag}{cls}>{content}</{tag}>"

    head = "".join(cell("th", k, _esc(h)) for k, h in enumerate(header))
    body = "".join("<tr>" + "".join(cell("td", k, c) for k, c in enumerate(row)) + "</tr>"
                   for row in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _image(figure: Figure, alt: str) -> str:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=100, bbox_inches="tight")
    data = base64.b64encode(buffer.getvalue()).decode("ascii")
    return f'<p><img alt="{_esc(alt)}" src="data:image/png;base64,{data}"></p>'


def _png_file(path: Path, alt: str) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<p><img alt="{_esc(alt)}" src="data:image/png;base64,{data}"></p>'


def _page(title: str, body: str) -> str:
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f"<title>{_esc(title)}</title><style>{_STYLE}</style></head>"
            f"<body><h1>{_esc(title)}</h1>{body}</body></html>\n")


def _figure(width: float, height: float) -> Figure:
    figure = Figure(figsize=(width, height))
    FigureCanvasAgg(figure)
    return figure


# ---------------------------------------------------------------------- a run

def _read_events(run_dir: Path) -> list[dict[str, Any]]:
    if not (run_dir / "events.jsonl").is_file():
        return []
    return [e for e in read_events(run_dir) if e.get("type") != "pole"]


def _optional(path: Path) -> pa.Table | None:
    return read_table(path) if path.is_file() else None


def run_page(run_dir: Path) -> str:
    """The HTML page of a run directory.

    Raises:
        InputError: a record file is missing or damaged, naming it.
    """
    with damaged_records(run_dir):
        return _run_page(run_dir)


def _run_page(run_dir: Path) -> str:
    summary = read_json_object(run_dir / "summary.json")
    table = read_table(run_dir / "trajectories.parquet")
    paths = _optional(run_dir / "paths.parquet")
    poles = _optional(run_dir / "poles.parquet")
    neighbours = _optional(run_dir / "neighbours.parquet")
    events = _read_events(run_dir)
    cars = list(summary.get("cybercars", {}))
    bodies = body_outlines(run_dir)
    parts = [_run_table(summary), "<h2>Safety</h2>", safety_table(summary),
             "<h2>Cybercars</h2>", _cybercar_table(summary)]
    parts += ["<h2>Map</h2>", _image(map_figure(run_dir, table, paths, poles, events, cars),
                                     "map")]
    for car in cars:
        rows = cybercar_rows(table, car)
        if not rows.num_rows:
            continue
        parts += [f"<h2>{_esc(car)}</h2>",
                  _image(_error_figure(rows, car), f"{car} localisation errors"),
                  _image(_safety_figure(rows, neighbours, car, bodies[car],
                                        degraded_spans(events, car)), f"{car} safety")]
    parts += ["<h2>Incidents</h2>", incidents_section(run_dir, table, events, cars,
                                                     neighbours, bodies)]
    parts += ["<h2>Collisions</h2>", collisions_table(events, cars)]
    actors = {str(e.get("actor")) for e in events if e.get("type") == "actor_start"}
    parts += ["<h2>SUMO's own collisions</h2>", sumo_collisions_table(run_dir,
                                                                      {*cars, *actors})]
    parts += ["<h2>Events</h2>", _events_table(events)]
    return _page(f"cosim run: {summary.get('scenario')} seed {summary.get('seed')}",
                 "".join(parts))


def _run_table(summary: dict[str, Any]) -> str:
    complete = summary.get("complete")
    status = ("complete" if complete else
              f'<span class="bad">incomplete: {_esc(summary.get("reason"))}</span>')
    sumo = summary.get("sumo", {})
    simulated, duration = summary.get("sim_time_s"), summary.get("duration_s")
    of = (f" of {_fmt(duration, 1)}" if isinstance(simulated, int | float)
          and isinstance(duration, int | float) and simulated < duration else "")
    rows = [("status", status),
            ("simulated", f"{_fmt(simulated, 1)}{of} s in "
                          f"{_fmt(summary.get('wall_time_s'), 1)} s "
                          f"(x{_fmt(summary.get('real_time_factor'), 1)} real time)"),
            ("SUMO at most", f"{_fmt(sumo.get('max_persons'))} persons, "
                             f"{_fmt(sumo.get('max_vehicles'))} vehicles"),
            ("SUMO's own collisions", _fmt(sumo.get("collisions"))),
            ("versions", f"cosim {_esc(summary.get('cosim_version'))}, SUMO "
                         f"{_esc(summary.get('sumo_version'))}")]
    inputs = summary.get("inputs", {})
    rows.append(("scenario SHA-256", f"<code>{_esc(inputs.get('scenario_sha256'))}</code>"))
    for name, digest in sorted(inputs.get("files", {}).items()):
        rows.append((_esc(name), f"<code>{_esc(digest)}</code>"))
    return _table(("run", ""), rows, text_columns=2)


_CAR_COLUMNS = (
    ("done", ("completed",), 0), ("distance m", ("distance_m",), 1),
    ("mean speed m/s", ("mean_speed_mps",), 2),
    ("travel time s", ("safety", "travel_time_s"), 1),
    ("path RMS m", ("path_lateral_error_rms_m",), 3),
    ("path max m", ("path_lateral_error_max_m",), 3),
    ("localisation", ("localisation", "mode"), 0),
    ("pose RMSE m", ("localisation", "position_rmse_m"), 3),
    ("pose max m", ("localisation", "position_max_m"), 3),
    ("heading RMSE deg", ("localisation", "heading_rmse_deg"), 3),
    ("poles matched / refused", None, 0),
)
"""How each cybercar drove and localised itself (its safety is in `safety_table`)."""


_SAFETY_COLUMNS: tuple[tuple[str, str | tuple[str, str], int], ...] = (
    ("closest pedestrian m", "min_distance_pedestrian_m", 2),
    ("closest vehicle m", "min_distance_vehicle_m", 2),
    ("least TTC pedestrians s (straight / curved)",
     ("min_ttc_pedestrian_s", "min_ttc_curved_pedestrian_s"), 2),
    ("least TTC vehicles s (straight / curved)",
     ("min_ttc_vehicle_s", "min_ttc_curved_vehicle_s"), 2),
    ("least PET pedestrians s", "post_encroachment_time_pedestrian_min_s", 2),
    ("least PET vehicles s", "post_encroachment_time_vehicle_min_s", 2),
)


def safety_table(summary: dict[str, Any]) -> str:
    """The page's headline: per cybercar, what a safety review reads first (from
    summary.json): how close it came to pedestrians and to vehicles, the least TTC and PET
    with each, the conflicts it met moving and standing, its collisions by class, its
    emergency stops, its time stopped after the calibration standstill, and whether it
    arrived (or why not)."""
    header = ["cybercar", *(c[0] for c in _SAFETY_COLUMNS), "conflicts moving / standing",
              "collisions (at fault)", "emergency stops", "time stopped s", "outcome"]
    rows = []
    for car, block in summary.get("cybercars", {}).items():
        safety = block.get("safety", {})
        row = [_esc(car)]
        for _, keys, digits in _SAFETY_COLUMNS:
            cell = " / ".join(_fmt(safety.get(key), digits) if safety.get(key) is not None
                              else "none" for key in ((keys,) if isinstance(keys, str) else keys))
            value = safety.get(keys) if isinstance(keys, str) else None
            close = (isinstance(keys, str) and keys.startswith("min_distance")
                     and isinstance(value, int | float) and value < 0.5)
            row.append(f'<span class="bad">{cell}</span>' if close else cell)
        conflicts, standing = safety.get("conflicts_ttc_below_1_5s"), safety.get(
            "conflicts_standing")
        row.append(f"{_fmt(_minus(conflicts, standing))} / {_fmt(standing)}")
        collisions, at_fault = safety.get("collisions"), safety.get("collisions_at_fault")
        classes = safety.get("collisions_by_class") or {}
        named = ", ".join(f"{n} {k.replace('_', ' ')}" for k, n in classes.items() if n)
        cell = f"{_fmt(collisions)} ({_fmt(at_fault)})" + (f": {_esc(named)}" if named else "")
        row.append(f'<span class="bad">{cell}</span>' if collisions else cell)
        row.append(_fmt(safety.get("emergency_stops")))
        row.append(_fmt(safety.get("time_stopped_after_calibration_s"), 1))
        reason = block.get("stop_reason")
        row.append("arrived" if block.get("completed") else
                   f'<span class="bad">{_esc(reason or "did not arrive")}</span>')
        rows.append(row)
    note = ("<p>Closest: footprint to footprint. TTC: both keeping their velocity "
            "(straight), or the vehicles, the cybercar among them, keeping their yaw rates "
            "too for what is left of a quarter turn (curved); PET: at the crossings of the "
            "two paths; a conflict is a stretch of straight-line TTC below 1.5 s, "
            "standing when the cybercar stood (below 0.1 m/s). Time stopped leaves out the "
            "calibration standstill at the departure. Under 0.5 m in red.</p>")
    return _table(header, rows) + note


def _minus(total: Any, part: Any) -> Any:
    return total - part if isinstance(total, int) and isinstance(part, int) else None


def _dig(block: dict[str, Any], keys: Sequence[str]) -> Any:
    value: Any = block
    for key in keys:
        value = value.get(key) if isinstance(value, dict) else None
    return value


def _cybercar_table(summary: dict[str, Any]) -> str:
    rows = []
    for car, block in summary.get("cybercars", {}).items():
        row = [_esc(car)]
        for title, keys, digits in _CAR_COLUMNS:
            if title.startswith("poles"):
                loc = block.get("localisation", {})
                row.append(f"{_fmt(loc.get('poles_matched'))} / "
                           f"{_fmt(loc.get('poles_rejected'))}")
            else:
                assert keys is not None
                row.append(_fmt(_dig(block, keys), digits))
        rows.append(row)
    return _table(["cybercar", *(c[0] for c in _CAR_COLUMNS)], rows)


def _error_figure(rows: pa.Table, car: str) -> Figure:
    figure = _figure(11, 5)
    ax_pos = figure.add_subplot(2, 1, 1)
    ax_head = figure.add_subplot(2, 1, 2, sharex=ax_pos)
    t = rows["t"].to_numpy()
    ex, ey, eh = pose_errors(rows)
    bound = 3.0 * np.sqrt(rows["var_x"].to_numpy() + rows["var_y"].to_numpy())
    ax_pos.plot(t, np.hypot(ex, ey), lw=0.8, label="position error")
    ax_pos.plot(t, bound, lw=0.8, color="tab:red", label="3 sigma")
    ax_pos.set_ylabel("m")
    ax_pos.set_title(f"{car}: localisation error (true minus estimated)")
    hb = 3.0 * np.degrees(np.sqrt(rows["var_heading"].to_numpy()))
    ax_head.plot(t, np.degrees(eh), lw=0.8, label="heading error")
    ax_head.plot(t, hb, lw=0.8, color="tab:red", label="+-3 sigma")
    ax_head.plot(t, -hb, lw=0.8, color="tab:red")
    ax_head.set_ylabel("deg")
    ax_head.set_xlabel("t (s)")
    for ax in (ax_pos, ax_head):
        ax.legend(loc="upper right", fontsize="small")
    figure.tight_layout()
    return figure


def degraded_spans(events: list[dict[str, Any]], car: str
                   ) -> list[tuple[float, float, float]]:
    """(start, end, speed allowed) of each stretch of degraded mode of a cybercar [s, s,
    m/s]; a stretch still open at the end of the records ends at infinity."""
    spans: list[tuple[float, float, float]] = []
    open_at: tuple[float, float] | None = None
    for e in sorted((e for e in events if e.get("cybercar") == car
                     and e.get("type") in ("degraded", "recovered")), key=lambda e: e["t"]):
        if open_at is not None:
            spans.append((open_at[0], float(e["t"]), open_at[1]))
            open_at = None
        if e["type"] == "degraded":
            open_at = (float(e["t"]), float(e.get("speed_limit_mps") or 0.0))
    if open_at is not None:
        spans.append((open_at[0], float("inf"), open_at[1]))
    return spans


def _safety_figure(rows: pa.Table, neighbours: pa.Table | None, car: str, body: Outline,
                   degraded: Sequence[tuple[float, float, float]] = ()) -> Figure:
    figure = _figure(13, 6.5)
    ax_speed = figure.add_subplot(3, 1, 1)
    ax_gap = figure.add_subplot(3, 1, 2, sharex=ax_speed)
    ax_ttc = figure.add_subplot(3, 1, 3, sharex=ax_speed)
    t = rows["t"].to_numpy()
    shown: set[str] = set()
    for start, end, limit in degraded:
        label = "degraded: slow" if limit > 0.0 else "degraded: stop"
        ax_speed.axvspan(start, min(end, float(t[-1])), color="orange" if limit > 0.0
                         else "red", alpha=0.15, lw=0, label=None if label in shown else label)
        shown.add(label)
    ax_speed.plot(t, rows["speed"].to_numpy(), lw=1.0, label="speed")
    ax_speed.plot(t, rows["speed_cmd"].to_numpy(), lw=0.6,
                  label="speed the tracking law asks for\n(braking for an obstacle or the "
                        "end\nof the path may hold the speed below)")
    ax_speed.set_ylabel("m/s")
    ax_speed.set_title(f"{car}: speed, nearest road user, time to collision")
    seen = rows["obstacle_gap"].to_numpy()
    ax_gap.plot(t, seen, lw=0.8, ls="--", color="tab:orange",
                label="obstacle on the path (onboard)")
    far = [seen[np.isfinite(seen)]]
    if neighbours is not None and neighbours.num_rows:
        gap_t, gap = nearest_gaps(rows, neighbours, car, body)
        ax_gap.plot(*with_breaks(gap_t, gap, NEIGHBOUR_GAP_S), lw=0.8, color="tab:red",
                    label="nearest road user (true)")
        far.append(gap[np.isfinite(gap)])
        ttc_t, ttc = _ttc_series(rows, neighbours, car, body)
        near = ttc <= TTC_SHOWN_S
        ax_ttc.scatter(ttc_t[near], ttc[near], s=4, color="tab:purple",
                       label="smallest TTC (true)")
    ax_ttc.axhline(1.5, color="grey", lw=0.6, ls=":", label="conflict threshold 1.5 s")
    largest = np.concatenate(far)
    ax_gap.set_ylim(0.0, max(5.0, 1.05 * float(largest.max())) if len(largest) else 25.0)
    ax_gap.set_ylabel("m")
    ax_ttc.set_ylim(0.0, TTC_SHOWN_S)
    ax_ttc.set_ylabel("s")
    ax_ttc.set_xlabel("t (s)")
    for ax in (ax_speed, ax_gap, ax_ttc):
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small",
                  frameon=False)
    figure.tight_layout()
    return figure


def _ttc_series(rows: pa.Table, neighbours: pa.Table, car: str, body: Outline
                ) -> tuple[np.ndarray, np.ndarray]:
    """Times and the smallest TTC with any road user at each neighbour sample [s, s]."""
    mine = neighbours.filter(pa.compute.equal(neighbours["cybercar"], car))
    if not mine.num_rows:
        return np.zeros(0), np.zeros(0)
    ego = EgoTrack(rows["t"].to_numpy(), rows["x"].to_numpy(), rows["y"].to_numpy(),
                   rows["heading"].to_numpy(), rows["speed"].to_numpy(), body)
    samples = ttc_samples(ego, mine)
    times = np.unique(samples.users.t)
    smallest = np.full(len(times), np.inf)
    np.minimum.at(smallest, np.searchsorted(times, samples.users.t), samples.ttc)
    return times, smallest


_NOUNS = {"degraded": "degraded-mode episode"}
INCIDENT_CROPS_MAX = 24
"""Incidents shown with a map of where they happened (the first ones; the rest listed)."""
CROP_M = 50.0
"""Width of an incident's map [m]."""


def incidents_section(run_dir: Path, table: pa.Table, events: Sequence[dict[str, Any]],
                      cars: Sequence[str], neighbours: pa.Table | None = None,
                      bodies: dict[str, Outline] | None = None) -> str:
    """The run's incidents (`cosim.results.incidents`), one row each (up to
    `EVENT_ROWS_MAX`): when, which cybercar, what, where, a map of the place for the first
    `INCIDENT_CROPS_MAX`, and the command that makes a 10 s clip around it; each row has an
    anchor (``#incident-N``)."""
    found = run_incidents(table, events, cars, neighbours, bodies)
    if not found:
        return "<p>No incidents: no collision, conflict, emergency stop or degraded mode.</p>"
    network = recorded_network(run_dir)
    tracks = {car: cybercar_rows(table, car) for car in cars}
    head = ["#", "t (s)", "cybercar", "incident", "x, y (m)", "what happened", "where",
            "clip"]
    cells = "".join(f'<th class="text">{_esc(h)}</th>' for h in head)
    rows = []
    for k, incident in enumerate(found[:EVENT_ROWS_MAX], start=1):
        where = ("&ndash;" if incident.x_m is None or incident.y_m is None
                 else f"{incident.x_m:.1f}, {incident.y_m:.1f}")
        crop = ""
        if k <= INCIDENT_CROPS_MAX and incident.x_m is not None:
            crop = _inline_png(_crop_figure(network, tracks[incident.cybercar], incident),
                               f"incident {k}")
        clip = (f"<code>cosim replay {_esc(run_dir)} --at {incident.t_s:.1f} --cybercar "
                f"{_esc(incident.cybercar)} --out incident-{k}.gif</code>")
        row = [str(k), f"{incident.t_s:.1f}", _esc(incident.cybercar), _esc(incident.kind),
               where, _esc(incident.description), crop, clip]
        rows.append(f'<tr id="incident-{k}">' + "".join(
            f'<td class="text">{c}</td>' for c in row) + "</tr>")
    more = len(found) - EVENT_ROWS_MAX
    note = (f'<p class="note">{more} more incidents not listed.</p>' if more > 0 else "")
    tally = {i.kind: sum(j.kind == i.kind for j in found) for i in found}
    counts = ", ".join(f"{n} {_NOUNS.get(kind, kind)}{'s' if n > 1 else ''}"
                       for kind, n in sorted(tally.items()))
    return (f"<p>{len(found)} incident{'s' if len(found) > 1 else ''}: {_esc(counts)}.</p>"
            f"<table><tr>{cells}</tr>"
            + "".join(rows) + "</table>" + note)


def _crop_figure(network: RoadNetwork | None, rows: pa.Table, incident: Incident) -> Figure:
    """A small map of the place of an incident: the streets, the cybercar's track 15 s
    either side, and where it was."""
    figure = _figure(2.4, 2.4)
    ax = figure.add_axes((0.0, 0.0, 1.0, 1.0))
    if network is not None:
        draw_network(ax, network, legend=False)
    t = rows["t"].to_numpy()
    near = (t >= incident.t_s - 15.0) & (t <= incident.t_s + 15.0)
    ax.plot(rows["x"].to_numpy()[near], rows["y"].to_numpy()[near], color="#1f77b4", lw=1.2)
    marker = {"collision": "X", "conflict": "^", "emergency stop": "v"}.get(incident.kind,
                                                                            "D")
    assert incident.x_m is not None and incident.y_m is not None
    x, y = incident.x_m, incident.y_m
    ax.plot(x, y, marker=marker, ms=9, mfc="#d7191c", mec="black", ls="")
    half = 0.5 * CROP_M
    ax.set_xlim(x - half, x + half)
    ax.set_ylim(y - half, y + half)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    return figure


def _inline_png(figure: Figure, alt: str) -> str:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=90)
    data = base64.b64encode(buffer.getvalue()).decode("ascii")
    return f'<img alt="{_esc(alt)}" src="data:image/png;base64,{data}">'


_SUMO_COLLISION = re.compile(
    r"Warning: (?:(?:Vehicle|Person) '(?P<who>[^']+)';? (?:junction )?collision with "
    r"(?P<kind>vehicle|person) '(?P<other>[^']+)'|Collision of (?:vehicle|person) "
    r"'(?P<who2>[^']+)' and (?P<kind2>vehicle|person) '(?P<other2>[^']+)')"
    r"[^\n]*?lane='(?P<lane>[^']*)'[^\n]*?time=(?P<t>[0-9]+(?:\.[0-9]+)?)")
"""SUMO's warnings of a collision (``--collision.action warn``), in the forms SUMO 1.28
writes: a vehicle's (on a lane or in a junction) and two persons'."""
_STRETCH_S = 1.0
"""Warnings of one pair less than this apart [s] are one collision going on."""


def sumo_collisions(log: str, ours: Iterable[str] = ()) -> list[tuple[float, str, str, str,
                                                                        str]]:
    """The collisions SUMO warned of in its log among its own road users (`ours`, the
    cybercars and scripted actors, left out): (time, one, the other's kind, the other,
    lane), the first warning of each, in time order."""
    skip = set(ours)
    last: dict[frozenset[str], float] = {}
    out = []
    for m in _SUMO_COLLISION.finditer(log):
        who, kind, other = ((m["who"], m["kind"], m["other"]) if m["who"] else
                            (m["who2"], m["kind2"], m["other2"]))
        if who in skip or other in skip:
            continue
        t, pair = float(m["t"]), frozenset((who, other))
        before = last.get(pair)
        last[pair] = t
        if before is not None and t - before < _STRETCH_S:
            continue
        out.append((t, who, kind, other, m["lane"]))
    return sorted(out)


def sumo_collisions_table(run_dir: Path, ours: Iterable[str] = ()) -> str:
    """SUMO's own collisions (`sumo_collisions` of sumo.log), so that a reader need not
    find them in the log: between its road users, never a cybercar or a scripted actor
    (`ours`: their contacts cosim measures on the true footprints, above)."""
    log = run_dir / "sumo.log"
    found = sumo_collisions(log.read_text(encoding="utf-8", errors="replace"), ours) \
        if log.is_file() else []
    if not found:
        return "<p>None in sumo.log.</p>"
    rows = [[_fmt(t, 1), _esc(who), _esc(kind), _esc(other), _esc(lane)]
            for t, who, kind, other, lane in found[:EVENT_ROWS_MAX]]
    return (f"<p>SUMO warned in sumo.log of {len(found)} overlaps among its own road users "
            "(the first warning of each pair, warnings less than 1 s apart being one); the "
            "cybercars' contacts are measured on their true footprints, above. A collision "
            "does not stop SUMO's run: the two road users go on. (The run's table counts "
            "those SUMO reports to TraCI, a pair once per unbroken stretch of steps.)</p>"
            + _table(["t (s)", "road user", "with a", "other", "lane"], rows, text_columns=5))


def collisions_table(events: Sequence[dict[str, Any]], cars: Sequence[str]) -> str:
    """The HTML of a run's collisions: each cybercar's counted by class, then every one
    (up to `EVENT_ROWS_MAX`): when, with whom, its class, where (the lane the other road
    user was on and its type, SUMO's jam) and the speeds at its onset."""
    contacts = sorted((e for e in events if e.get("type") == "collision"),
                      key=lambda e: (e.get("t", 0.0), e.get("cybercar", "")))
    if not contacts:
        return "<p>No collisions.</p>"
    classes = {car: class_counts(e for e in contacts if e.get("cybercar") == car)
               for car in cars}
    counts = _table(["cybercar", *(c.replace("_", " ") for c in COLLISION_CLASSES)],
                    [[_esc(car), *(_fmt(n) for n in by_class.values())]
                     for car, by_class in classes.items()])
    rows = [_collision_row(e) for e in contacts[:EVENT_ROWS_MAX]]
    more = len(contacts) - EVENT_ROWS_MAX
    note = (f'<p class="note">{more} more collisions in events.jsonl.</p>' if more > 0
            else "")
    return counts + _table(
        ["t (s)", "cybercar", "other", "kind", "class", "lane type", "lane", "jammed",
         "cybercar m/s", "closing m/s", "other m/s", "other stood s"], rows,
        text_columns=8) + note


def _collision_row(event: dict[str, Any]) -> list[str]:
    kind = classify(event)
    return [_fmt(event.get("t"), 1), _esc(event.get("cybercar", "")),
            _esc(event.get("other", "")), _esc(event.get("kind", "")),
            f'<span class="bad">{_esc(kind)}</span>' if kind == "cybercar_at_fault"
            else _esc(kind),
            _fmt(event.get("lane_type")), _fmt(event.get("lane")),
            _fmt(event.get("jammed")),
            _fmt(event.get("cybercar_speed_mps"), 2), _fmt(event.get("cybercar_closing_mps"), 2),
            _fmt(event.get("other_speed_mps"), 2), _fmt(event.get("other_stood_s"), 1)]


def _events_table(events: list[dict[str, Any]]) -> str:
    if not events:
        return "<p>No events.</p>"
    listed = sorted(events, key=lambda e: (e.get("t", 0.0), e.get("cybercar", "")))
    rows = []
    for e in listed[:EVENT_ROWS_MAX]:
        detail = {k: v for k, v in e.items() if k not in ("t", "type", "cybercar", "route")}
        text = ", ".join(f"{k} {_fmt(v, 2)}" for k, v in detail.items())
        kind = e.get("type", "")
        rows.append([_fmt(e.get("t"), 1),
                     f'<span class="bad">{_esc(kind)}</span>' if kind == "collision"
                     else _esc(kind), _esc(e.get("cybercar", "")), text])
    more = len(listed) - EVENT_ROWS_MAX
    note = (f'<p class="note">{more} more events in events.jsonl.</p>' if more > 0 else "")
    return _table(["t (s)", "event", "cybercar", "details"], rows, text_columns=4) + note


# ---------------------------------------------------------------------- a sweep

def sweep_page(sweep_dir: Path) -> str:
    """The HTML page of a sweep directory."""
    from cosim.sweep import FIXED_COLUMNS, HEADLINE_METRICS, describe

    with (sweep_dir / "results.csv").open(encoding="utf-8", newline="") as stream:
        reader = csv.DictReader(stream)
        columns = list(reader.fieldnames or [])
        rows = list(reader)
    if "variant" not in columns:
        raise InputError("results.csv has no 'variant' column", source=sweep_dir)
    start = columns.index("seed") if "seed" in columns else 1
    params = columns[1:start]
    metrics = [c for c in columns[start:] if c not in FIXED_COLUMNS]
    shown = [m for m in HEADLINE_METRICS if m in metrics] or metrics[:8]
    variants: dict[str, list[dict[str, str]]] = {}
    for row in rows:
        variants.setdefault(row["variant"], []).append(row)
    status = {s: sum(r.get("status") == s for r in rows)
              for s in sorted({r.get("status", "") for r in rows})}
    parts = [f"<p>{len(rows)} runs in {len(variants)} variants: "
             + ", ".join(f"{n} {_esc(s)}" for s, n in status.items()) + ".</p>"]
    failed = [r for r in rows if r.get("status") == "failed"]
    if failed:
        parts.append("<h2>Failed runs</h2>" + _table(
            ["variant", "seed", "error"],
            [[_esc(r["variant"]), _esc(r.get("seed")), _esc(r.get("error"))]
             for r in failed], text_columns=3))
    for name, group in variants.items():
        parts.append(f"<h2>{_esc(name)}</h2>")
        if params:
            parts.append("<p>" + ", ".join(f"<code>{_esc(p)}</code> = {_esc(group[0][p])}"
                                           for p in params) + "</p>")
        table_rows = []
        for metric in shown:
            values = [float(r[metric]) for r in group if r.get(metric) not in (None, "")]
            stats = describe(values)
            ci = ("&ndash;" if stats.mean is None or stats.half_width is None else
                  f"[{stats.mean - stats.half_width:.3f}, {stats.mean + stats.half_width:.3f}]")
            table_rows.append([_esc(metric), str(stats.n), _fmt(stats.mean), ci,
                               _fmt(stats.min), _fmt(stats.max)])
        parts.append(_table(["metric", "n", "mean", "95 % CI", "min", "max"], table_rows))
    plots = sorted((sweep_dir / "plots").glob("*.png")) if (sweep_dir / "plots").is_dir() else []
    if plots:
        parts.append("<h2>Comparison</h2>")
        parts += [_png_file(p, p.stem) for p in plots]
    return _page(f"cosim sweep: {sweep_dir.name}", "".join(parts))
