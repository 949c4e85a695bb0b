"""`cosim replay`: an animation of a run from its records, without running SUMO again.

Each frame shows, around the cybercar followed (or over the whole map): the planned paths,
the database's poles, each cybercar's true footprint with the last seconds of its track
and, dashed, the footprint where its onboard software believes it is; the pedestrians
(circles) and vehicles (footprints) recorded near the cybercars, at the 10 Hz of
``neighbours.parquet``; and the LADAR rays of the followed cybercar at 10 Hz, red where they
return from a reflective surface. The rays are cast again from the recorded true pose
against the recorded road users and the reflectors of ``poles.parquet`` with the scanner of
``scenario.json`` (without its range noise): they are what the scanner saw, up to noise.

A GIF is written with Pillow, an MP4 with the ffmpeg that the imageio-ffmpeg package
carries; either under a temporary name, renamed when complete.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.compute as pc
from matplotlib import animation
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection, PatchCollection, PolyCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Polygon, Wedge

from cosim.colours import PERSON_COLOUR, PERSON_EDGE, VEHICLE_COLOUR, cybercar_colour
from cosim.compile import ladar_params, vehicle_params
from cosim.errors import InputError
from cosim.geometry import rectangle_corners
from cosim.results.network_map import draw_network, recorded_network
from cosim.results.writer import damaged_records, private_tmp, read_json_object, read_table
from cosim.scenario import CybercarSpec
from cosim.world.network import RoadNetwork
from cosim.world.road_users import RoadUsers
from cosim.world.sensors.ladar import Ladar, TruePoles, build_scene

FORMATS = (".gif", ".mp4")
MAX_FRAMES = 100_000
"""Most frames a film may have (about 3 hours at 10 frames/s)."""
CLIP_S = 10.0
"""Length of the clip `cosim replay --at T` makes around T [s]."""
TRAIL_S = 20.0
"""Seconds of track drawn behind each cybercar."""


@dataclass(frozen=True)
class ReplayOptions:
    """What to animate, and how."""

    cybercar: str | None = None
    """The cybercar followed (default: the first); its rays are drawn."""
    start_s: float | None = None
    end_s: float | None = None
    speed: float = 10.0
    """Simulated seconds per second of video."""
    fps: int = 10
    view_m: float = 60.0
    """Width of the view around the followed cybercar [m] (0: the whole map)."""


@dataclass
class RecordedCar:
    """One cybercar of a run, as its records have it: true and estimated poses over time
    (net coordinates [m], heading [rad], speed [m/s]) and its scenario spec."""

    id: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    speed: np.ndarray
    est: tuple[np.ndarray, np.ndarray, np.ndarray]
    spec: CybercarSpec

    def at(self, t_s: float) -> int:
        """Index of the last sample not after `t_s` (the first before the records start)."""
        return int(np.clip(np.searchsorted(self.t, t_s, side="right") - 1, 0, len(self.t) - 1))

    def footprint(self, x: float, y: float, heading: float) -> np.ndarray:
        """Corners of the body at rear-axle pose (x, y, heading) [m, m, rad]."""
        return vehicle_params(self.spec.vehicle).outline.corners(float(x), float(y),
                                                                 float(heading))


def read_run(run_dir: Path) -> tuple[dict[str, Any], list[RecordedCar], Any, Any, Any]:
    """What an animation of `run_dir` draws: (summary.json, the cybercars that recorded
    rows, neighbours, planned paths or None, poles or None; the last three as Arrow tables).

    Raises:
        InputError: not a run directory, or no cybercar recorded.
    """
    for name in ("trajectories.parquet", "neighbours.parquet", "summary.json"):
        if not (run_dir / name).is_file():
            raise InputError(f"not a run directory: it has no {name}", source=run_dir)
    with damaged_records(run_dir):
        return _read_run(run_dir)


def _read_run(run_dir: Path) -> tuple[dict[str, Any], list[RecordedCar], Any, Any, Any]:
    summary = read_json_object(run_dir / "summary.json")
    specs: dict[str, CybercarSpec] = {}
    scenario_file = run_dir / "scenario.json"
    if scenario_file.is_file():
        scenario = read_json_object(scenario_file)
        specs = {c["id"]: CybercarSpec.model_validate(c) for c in scenario["cybercars"]}
    table = read_table(run_dir / "trajectories.parquet")
    cars = []
    for car in summary.get("cybercars", {}):
        rows = table.filter(pc.equal(table["cybercar"], car))
        if not rows.num_rows:
            continue
        col = {k: rows[k].to_numpy() for k in ("t", "x", "y", "heading", "speed", "est_x",
                                                "est_y", "est_heading")}
        spec = specs.get(car) or CybercarSpec.model_validate(
            {"id": car, "route": {"edges": ["unknown"]}})
        cars.append(RecordedCar(car, col["t"], col["x"], col["y"], col["heading"],
                                col["speed"], (col["est_x"], col["est_y"], col["est_heading"]),
                                spec))
    if not cars:
        raise InputError("the run recorded no cybercar to animate", source=run_dir)
    neighbours = read_table(run_dir / "neighbours.parquet")
    paths = read_table(run_dir / "paths.parquet") if (run_dir / "paths.parquet").is_file() \
        else None
    poles = read_table(run_dir / "poles.parquet") if (run_dir / "poles.parquet").is_file() \
        else None
    return summary, cars, neighbours, paths, poles


def _users(neighbours: Any, car: str, t_s: float) -> RoadUsers:
    """The road users recorded around `car` at the last sample not after `t_s`."""
    mine = neighbours.filter(pc.equal(neighbours["cybercar"], car))
    times = mine["t"].to_numpy()
    before = times[times <= t_s + 1e-9]
    if not len(before):
        return _EMPTY
    rows = mine.filter(pc.equal(mine["t"], float(before.max()))).to_pydict()
    kind = np.asarray(rows["kind"])
    person = kind == "pedestrian"

    def pick(name: str, which: np.ndarray) -> np.ndarray:
        values: np.ndarray = np.asarray(rows[name], dtype=np.float64)[which]
        return values

    vehicle = ~person
    return RoadUsers(
        vehicle_ids=tuple(np.asarray(rows["other"])[vehicle]), vehicle_x_m=pick("x", vehicle),
        vehicle_y_m=pick("y", vehicle), vehicle_heading_rad=pick("heading", vehicle),
        vehicle_length_m=pick("length", vehicle), vehicle_width_m=pick("width", vehicle),
        vehicle_speed_mps=pick("speed", vehicle), vehicle_class=tuple(kind[vehicle]),
        person_ids=tuple(np.asarray(rows["other"])[person]), person_x_m=pick("x", person),
        person_y_m=pick("y", person), person_heading_rad=pick("heading", person),
        person_radius_m=0.5 * pick("width", person), person_speed_mps=pick("speed", person))


_EMPTY = RoadUsers.empty()


def replay(run_dir: Path, out: Path, options: ReplayOptions = ReplayOptions(),
           progress: Callable[[int, int], None] | None = None) -> Path:
    """Animate the run of `run_dir` into `out` (.gif or .mp4); returns `out`.

    Raises:
        InputError: not a run directory, an unknown cybercar, an empty time window, or an
            output format other than GIF and MP4.
    """
    if out.suffix.lower() not in FORMATS:
        raise InputError(f"cannot write {out.suffix or 'a file without extension'}: "
                         "expected .gif or .mp4", field="--out")
    summary, cars, neighbours, paths, poles = read_run(run_dir)
    ids = [c.id for c in cars]
    if options.cybercar is not None and options.cybercar not in ids:
        raise InputError(f"no cybercar {options.cybercar!r} in this run (it has "
                         f"{', '.join(ids)})", field="--cybercar")
    followed = next(c for c in cars if c.id == (options.cybercar or ids[0]))
    start = options.start_s if options.start_s is not None else float(followed.t[0])
    end = options.end_s if options.end_s is not None else max(float(c.t[-1]) for c in cars)
    step = options.speed / options.fps
    frames = (end - start) / step
    if frames > MAX_FRAMES:
        raise InputError(f"{frames:.3g} frames ({end - start:g} s at --speed "
                         f"{options.speed:g} and --fps {options.fps}): more than "
                         f"{MAX_FRAMES:,}; raise --speed or narrow --start/--end",
                         field="--speed")
    times = np.arange(start, end + 1e-9, step)
    if not len(times) or end <= start:
        raise InputError(f"nothing to animate between {start:g} s and {end:g} s",
                         field="--start/--end")
    scene = Scene(summary, cars, followed, neighbours, paths, poles, options,
                  recorded_network(run_dir))
    writer: animation.AbstractMovieWriter
    if out.suffix.lower() == ".gif":
        writer = animation.PillowWriter(fps=options.fps)
    else:
        import imageio_ffmpeg
        from matplotlib import rcParams

        rcParams["animation.ffmpeg_path"] = imageio_ffmpeg.get_ffmpeg_exe()
        writer = animation.FFMpegWriter(fps=options.fps, codec="libx264",
                                        extra_args=["-pix_fmt", "yuv420p"])
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = private_tmp(out, suffix=".tmp" + out.suffix)  # ffmpeg goes by the suffix
    os.close(fd)
    try:
        with writer.saving(scene.figure, str(tmp), dpi=100):
            for k, t in enumerate(times):
                scene.draw(float(t))
                writer.grab_frame()
                if progress is not None:
                    progress(k + 1, len(times))
        os.replace(tmp, out)
    finally:
        tmp.unlink(missing_ok=True)
    return out


class Scene:
    """The figure and its artists, updated frame by frame (`draw`)."""

    def __init__(self, summary: dict[str, Any], cars: list[RecordedCar],
                 followed: RecordedCar, neighbours: Any, paths: Any, poles: Any,
                 options: ReplayOptions, network: RoadNetwork | None = None) -> None:
        self.cars, self.followed, self.neighbours = cars, followed, neighbours
        self.options = options
        self.title = f"{summary.get('scenario')} seed {summary.get('seed')}"
        self.figure = Figure(figsize=(8.6, 7.2))
        FigureCanvasAgg(self.figure)
        ax = self.ax = self.figure.add_subplot()
        self.figure.subplots_adjust(left=0.08, right=0.77, bottom=0.08, top=0.93)
        self.streets = draw_network(ax, network, legend=False) if network is not None \
            else None
        """The network's areas drawn under the animation (None: no network at hand)."""
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        if paths is not None:
            for car in cars:
                rows = paths.filter(pc.equal(paths["cybercar"], car.id))
                ax.plot(rows["x"].to_numpy(), rows["y"].to_numpy(), color="#8c8c8c", lw=1.0,
                        ls=":", zorder=0.5)
        world = TruePoles(np.zeros(0), np.zeros(0), np.zeros(0))
        if poles is not None and poles.num_rows:
            source = np.asarray(poles["source"].to_pylist())
            x, y, d = (poles[k].to_numpy() for k in ("x", "y", "diameter"))
            db, w = source == "database", source == "world"
            ax.scatter(x[db], y[db], s=8, c="black", zorder=1, label="poles")
            world = TruePoles(x[w], y[w], 0.5 * d[w])
        self.world = world
        self.rays = LineCollection([], colors="#f4a582", linewidths=0.4, zorder=2)
        self.reflective = LineCollection([], colors="red", linewidths=0.9, zorder=2)
        ax.add_collection(self.rays)
        ax.add_collection(self.reflective)
        self.field = Wedge((0.0, 0.0), 0.0, 0.0, 0.0, facecolor="#fde0c5", alpha=0.35,
                           edgecolor="none", zorder=1, label="scanner's field")
        ax.add_patch(self.field)
        self.hits = ax.scatter([], [], s=6, c="#d6604d", zorder=6)
        self.returns = ax.scatter([], [], s=18, c="red", marker="*", zorder=7,
                                  label="reflective returns")
        self.vehicles = PolyCollection([], facecolors=VEHICLE_COLOUR, edgecolors="black",
                                       linewidths=0.5, zorder=3)
        ax.add_collection(self.vehicles)
        self.people: PatchCollection | None = None
        self.bodies: dict[str, Polygon] = {}
        self.beliefs: dict[str, Polygon] = {}
        self.trails: dict[str, Any] = {}
        for k, car in enumerate(cars):
            color = cybercar_colour(k)
            self.trails[car.id], = ax.plot([], [], color=color, lw=1.0, zorder=4)
            self.bodies[car.id] = Polygon(np.zeros((4, 2)), closed=True, facecolor=color,
                                          edgecolor="black", zorder=5, label=f"{car.id}")
            self.beliefs[car.id] = Polygon(np.zeros((4, 2)), closed=True, fill=False,
                                           edgecolor=color, ls="--", lw=1.2, zorder=6)
            ax.add_patch(self.bodies[car.id])
            ax.add_patch(self.beliefs[car.id])
        handles, _ = ax.get_legend_handles_labels()
        handles += [Line2D([], [], ls="", marker="o", markersize=5, markerfacecolor=PERSON_COLOUR,
                           markeredgecolor=PERSON_EDGE, label="pedestrians"),
                    Patch(facecolor=VEHICLE_COLOUR, edgecolor="black", label="vehicles"),
                    Patch(fill=False, edgecolor="black", ls="--", label="belief (dashed)")]
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                  fontsize="small", frameon=False)
        if options.view_m <= 0.0:  # the whole map: the network's, or all the tracks'
            if self.streets is not None:
                xmin, ymin, xmax, ymax = self.streets.bounds
            else:
                xs = np.concatenate([c.x for c in cars])
                ys = np.concatenate([c.y for c in cars])
                xmin, ymin, xmax, ymax = xs.min(), ys.min(), xs.max(), ys.max()
            pad = 10.0
            ax.set_xlim(xmin - pad, xmax + pad)
            ax.set_ylim(ymin - pad, ymax + pad)
        ladar = dataclasses.replace(ladar_params(followed.spec), range_noise_m=0.0)
        self.ladar = Ladar(ladar, np.random.default_rng(0))

    def draw(self, t_s: float) -> None:
        ax = self.ax
        for car in self.cars:
            k = car.at(t_s)
            alive = car.t[0] <= t_s <= car.t[-1] + 1.0
            body = car.footprint(car.x[k], car.y[k], car.heading[k]) if alive else np.zeros((4, 2))
            self.bodies[car.id].set_xy(body)
            ex, ey, eh = car.est
            belief = (car.footprint(ex[k], ey[k], eh[k]) if alive and np.isfinite(ex[k])
                      else np.zeros((4, 2)))
            self.beliefs[car.id].set_xy(belief)
            trail = (car.t >= t_s - TRAIL_S) & (car.t <= t_s)
            self.trails[car.id].set_data(car.x[trail], car.y[trail])
        users = [_users(self.neighbours, car.id, t_s) for car in self.cars]
        boxes = [rectangle_corners(u.vehicle_x_m, u.vehicle_y_m, u.vehicle_heading_rad,
                                   u.vehicle_length_m, u.vehicle_width_m) for u in users]
        self.vehicles.set_verts([b for group in boxes for b in group])
        if self.people is not None:
            self.people.remove()
        circles = [Circle((x, y), r) for u in users for x, y, r in
                   zip(u.person_x_m, u.person_y_m, u.person_radius_m, strict=True)]
        self.people = PatchCollection(circles, facecolors=PERSON_COLOUR,
                                      edgecolors=PERSON_EDGE, zorder=3)
        ax.add_collection(self.people)
        self._rays(t_s, users[self.cars.index(self.followed)])
        car = self.followed
        k = car.at(t_s)
        if self.options.view_m > 0.0:
            half = 0.5 * self.options.view_m
            ax.set_xlim(car.x[k] - half, car.x[k] + half)
            ax.set_ylim(car.y[k] - half, car.y[k] + half)
        ax.set_title(f"{self.title}   t = {t_s:6.1f} s   {car.id} {car.speed[k]:4.1f} m/s")

    def _rays(self, t_s: float, users: RoadUsers) -> None:
        car = self.followed
        scan_t = np.floor(t_s * 10.0 + 1e-9) / 10.0  # the scanner's 10 Hz
        if not car.t[0] <= scan_t <= car.t[-1]:
            self.rays.set_segments([])
            self.reflective.set_segments([])
            self.field.set_radius(0.0)
            self.hits.set_offsets(np.zeros((0, 2)))
            self.returns.set_offsets(np.zeros((0, 2)))
            return
        k = car.at(scan_t)
        x, y, heading = float(car.x[k]), float(car.y[k]), float(car.heading[k])
        p = self.ladar.params
        reach = p.max_range_m + p.mount_x_m + 1.0
        scan = self.ladar.scan(scan_t, x, y, heading, build_scene(x, y, reach, self.world,
                                                                  users))
        ox, oy = self.ladar.origin(x, y, heading)
        angles = heading + scan.angle_min_rad + scan.angle_step_rad * np.arange(
            len(scan.ranges_m))
        hit = np.isfinite(scan.ranges_m)
        ends = np.column_stack([ox + scan.ranges_m * np.cos(angles),
                                oy + scan.ranges_m * np.sin(angles)])
        starts = np.broadcast_to([ox, oy], ends.shape)
        segments = np.stack([starts, ends], axis=1)
        plain = hit & ~scan.reflective
        shiny = hit & scan.reflective
        self.rays.set_segments(list(segments[plain][::2]))  # every other beam: readable
        self.reflective.set_segments(list(segments[shiny]))
        self.hits.set_offsets(ends[plain])
        self.returns.set_offsets(ends[shiny])
        self.field.set_center((ox, oy))
        self.field.set_radius(p.max_range_m)
        half = np.degrees(0.5 * p.fov_rad)
        self.field.set_theta1(np.degrees(heading) - half)
        self.field.set_theta2(np.degrees(heading) + half)


