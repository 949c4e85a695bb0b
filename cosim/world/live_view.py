"""The live view: what the co-simulation knows, drawn on sumo-gui while it runs.

With ``cosim run --gui`` SUMO runs in sumo-gui, driven through traci (the same functions
as libsumo, over a socket), and this module draws on its map, through the same API as the
bridge (`SumoBridge.api`):

- the database's poles, as POIs (yellow), and the reflectors of the world that are not in
  the database (moved poles, spurious reflectors: red);
- each cybercar (SUMO draws its true position: the vehicle itself) in the colour the run's
  maps and replay give it (`cosim.colours`), with its planned path in that colour, and
  where its onboard software believes it is: the estimated footprint (cyan outline) and
  the 3-sigma ellipse of its position covariance (magenta), and the obstacles it tracks
  (orange discs, hollow while they coast unseen);
- SUMO's pedestrians in purple and its vehicles in grey, as in the replay;
- the view follows one cybercar (the first by default);
- the screenshot, when one is asked for, with a legend of all this (`stamp_legend`).

What it draws of a cybercar comes from the cybercar's telemetry (`CarBelief`), never from the
cybercar itself. Display only: nothing drawn here feeds back into the simulation.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cosim.colours import PERSON_COLOUR, VEHICLE_COLOUR, cybercar_colour, rgba
from cosim.onboard.cybercar import Telemetry
from cosim.onboard.localisation import PoseEstimate
from cosim.onboard.obstacles import Obstacle
from cosim.world.physics import VehicleParams
from cosim.world.sensors.ladar import TruePoles
from poles_gis.pole import Pole

VIEW = "View #0"
POLE_COLOUR = (255, 200, 0, 255)
STRAY_COLOUR = (230, 30, 30, 255)
BELIEF_COLOUR = (0, 220, 255, 255)
ELLIPSE_COLOUR = (255, 0, 255, 255)
OBSTACLE_COLOUR = (255, 140, 0, 200)
VIEW_WIDTH_M = 50.0
"""About how much of the street the view following a cybercar shows [m]."""
LAYER = 20
"""Above the roads and the vehicles."""
PATH_LAYER = LAYER - 1
"""The planned paths: above the roads, under the other drawings."""
PATH_ALPHA = 110
"""A planned path is drawn light, as on the maps."""
PATH_STEP_M = 2.0
"""A planned path is drawn through a pose every this far [m]."""


def _circle(x: float, y: float, r: float, n: int = 12) -> list[tuple[float, float]]:
    a = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
    return [(float(x + r * math.cos(t)), float(y + r * math.sin(t))) for t in a]


def covariance_ellipse(x: float, y: float, cov: np.ndarray, sigmas: float = 3.0,
                       n: int = 24) -> list[tuple[float, float]]:
    """Points of the `sigmas` ellipse of a 2 x 2 position covariance around (x, y)."""
    values, vectors = np.linalg.eigh(0.5 * (cov + cov.T))
    radii = sigmas * np.sqrt(np.maximum(values, 0.0))
    a = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
    unit = np.stack([np.cos(a) * radii[0], np.sin(a) * radii[1]])
    points = vectors @ unit
    return [(float(x + px), float(y + py)) for px, py in points.T]


@dataclass(frozen=True)
class GuiOptions:
    """What `cosim run --gui` asks for."""

    follow: str | None = None
    """The cybercar the view follows (default: the first to depart)."""
    delay_ms: float = 0.0
    """sumo-gui's delay between steps [ms]."""
    screenshot: Path | None = None
    """A picture of the view at the last step, if given."""
    window: tuple[int, int] = (1280, 900)
    """sumo-gui's window size [px]; the screenshot has that size too."""


@dataclass(frozen=True, slots=True)
class CarBelief:
    """One driving cybercar as the live view draws it: what its onboard software believes,
    on the footprint of its body."""

    car_id: str
    pose: PoseEstimate | None
    """Estimated pose and covariance (None: no estimate yet; nothing is drawn)."""
    obstacles: Sequence[Obstacle]
    """The obstacles it tracks (net frame)."""
    params: VehicleParams
    """The body's dimensions, for the estimated footprint."""

    @classmethod
    def of(cls, car_id: str, telemetry: Telemetry, params: VehicleParams) -> CarBelief:
        """The belief in a cybercar's `telemetry`, on a body of `params`."""
        return cls(car_id, telemetry.pose, telemetry.obstacles, params)


class LiveView:
    """Drawings on sumo-gui, kept up to date step by step."""

    def __init__(self, api: Any, follow: str | None, skip_type: str | None = None) -> None:
        """`skip_type`: the cybercars' vehicle type, left out of `paint_road_users`."""
        self.api = api
        self.follow = follow
        self.skip_type = skip_type
        self._obstacles: dict[str, int] = {}
        self._drawn: set[str] = set()
        self._types = 0

    def draw_poles(self, layout: Sequence[Pole], world: TruePoles) -> None:
        """POIs for the poles of the database, and for the stray reflectors of the world."""
        known = {(round(p.x, 3), round(p.y, 3)) for p in layout}
        for p in layout:
            self.api.poi.add(f"pole {p.id}", p.x, p.y, POLE_COLOUR, poiType="pole",
                             layer=LAYER, width=0.8, height=0.8)
        stray = [(float(x), float(y)) for x, y in zip(world.x_m, world.y_m, strict=True)
                 if (round(float(x), 3), round(float(y), 3)) not in known]
        for k, (x, y) in enumerate(stray):
            self.api.poi.add(f"reflector {k}", x, y, STRAY_COLOUR, poiType="reflector",
                             layer=LAYER, width=0.8, height=0.8)

    def paint_road_users(self) -> None:
        """Pedestrians purple and vehicles grey, by their types (once more whenever SUMO has
        loaded a new type)."""
        count = self.api.vehicletype.getIDCount()  # a number per step, not every id
        if count == self._types:
            return
        self._types = count
        for type_id in self.api.vehicletype.getIDList():
            if type_id == self.skip_type:
                continue
            pedestrian = self.api.vehicletype.getVehicleClass(type_id) == "pedestrian"
            self.api.vehicletype.setColor(
                type_id, rgba(PERSON_COLOUR if pedestrian else VEHICLE_COLOUR))

    def departed(self, car_id: str, index: int = 0,
                 path: tuple[ArrayLike, ArrayLike] | None = None) -> None:
        """Colour the `index`-th cybercar of the scenario as the maps do, draw its planned
        `path` (x, y) [m], and follow it once SUMO has it (the first one when none was
        chosen)."""
        colour = cybercar_colour(index)
        self.api.vehicle.setColor(car_id, rgba(colour))
        x, y = (np.asarray(path[0], dtype=float), np.asarray(path[1], dtype=float)) \
            if path is not None else (np.zeros(0), np.zeros(0))
        if len(x) >= 2:
            along = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
            keep = np.flatnonzero(np.diff(np.floor(along / PATH_STEP_M), prepend=-1.0) > 0)
            shape = [(float(x[k]), float(y[k])) for k in [*keep[keep < len(x) - 1], len(x) - 1]]
            self.api.polygon.add(f"{car_id} path", shape, rgba(colour, PATH_ALPHA),
                                 fill=False, layer=PATH_LAYER, lineWidth=0.5)
        if self.follow is None:
            self.follow = car_id
        if car_id == self.follow:
            self.api.gui.trackVehicle(VIEW, car_id)
            # sumo-gui's zoom is relative to the whole network in the window (100 %)
            (xmin, ymin), (xmax, ymax) = self.api.simulation.getNetBoundary()
            extent = max(xmax - xmin, ymax - ymin, 1.0)
            self.api.gui.setZoom(VIEW, 100.0 * extent / VIEW_WIDTH_M)

    def update(self, cars: Sequence[CarBelief]) -> None:
        """Beliefs, covariance ellipses and tracked obstacles of the driving cybercars."""
        for car in cars:
            pose = car.pose
            if pose is None:
                continue
            believed = car.params.outline.corners(pose.x_m, pose.y_m, pose.heading_rad)
            body = [(float(x), float(y)) for x, y in believed]
            self._shape(f"{car.car_id} belief", body, BELIEF_COLOUR, fill=False)
            ellipse = covariance_ellipse(pose.x_m, pose.y_m, pose.covariance[:2, :2])
            self._shape(f"{car.car_id} 3 sigma", ellipse, ELLIPSE_COLOUR, fill=False)
            self._draw_obstacles(car.car_id, car.obstacles)

    def _draw_obstacles(self, car_id: str, obstacles: Sequence[Obstacle]) -> None:
        before = self._obstacles.get(car_id, 0)
        for k, o in enumerate(obstacles):
            shape = _circle(o.x_m, o.y_m, max(o.radius_m, 0.3))
            self._shape(f"{car_id} obstacle {k}", shape, OBSTACLE_COLOUR, fill=o.seen)
        for k in range(len(obstacles), before):
            name = f"{car_id} obstacle {k}"
            self.api.polygon.remove(name)
            self._drawn.discard(name)
        self._obstacles[car_id] = len(obstacles)

    def _shape(self, name: str, shape: list[tuple[float, float]],
               colour: tuple[int, int, int, int], *, fill: bool) -> None:
        if name in self._drawn:
            self.api.polygon.setShape(name, shape)
            self.api.polygon.setFilled(name, fill)
        else:
            self.api.polygon.add(name, shape, colour, fill=fill, layer=LAYER + 1,
                                 lineWidth=0.15)
            self._drawn.add(name)

    def screenshot(self, path: Path, size: tuple[int, int]) -> None:
        """Ask sumo-gui for a picture of the view of `size` pixels (taken when it next
        draws)."""
        self.api.gui.screenshot(VIEW, str(path), *size)


def legend_entries(cars: Sequence[str]) -> list[tuple[str, tuple[int, int, int, int]]]:
    """What the live view draws, in its colours: each cybercar first (by scenario order)."""
    return [*((f"{car} (its planned path light)", rgba(cybercar_colour(k)))
              for k, car in enumerate(cars)),
            ("believed footprint", BELIEF_COLOUR), ("3-sigma ellipse", ELLIPSE_COLOUR),
            ("tracked obstacle (hollow: unseen)", OBSTACLE_COLOUR),
            ("pole in the database", POLE_COLOUR), ("reflector not in it", STRAY_COLOUR),
            ("pedestrians", rgba(PERSON_COLOUR)), ("vehicles", rgba(VEHICLE_COLOUR))]


def stamp_legend(picture: Path, cars: Sequence[str]) -> bool:
    """Draw the legend (`legend_entries`) in the top left corner of sumo-gui's screenshot,
    in place (through a temporary file); False if the picture is not there."""
    from PIL import Image, ImageDraw

    if not picture.is_file():
        return False
    entries = legend_entries(cars)
    with Image.open(picture) as opened:
        image = opened.convert("RGB")
    draw = ImageDraw.Draw(image)
    line, swatch, pad = 16, 11, 6
    width = pad * 3 + swatch + max(int(draw.textlength(text)) for text, _ in entries)
    height = pad * 2 + line * len(entries)
    draw.rectangle((4, 4, 4 + width, 4 + height), fill=(255, 255, 255), outline=(90, 90, 90))
    for k, (text, colour) in enumerate(entries):
        top = 4 + pad + k * line
        draw.rectangle((4 + pad, top + 2, 4 + pad + swatch, top + 2 + swatch),
                       fill=colour[:3], outline=(60, 60, 60))
        draw.text((4 + 2 * pad + swatch, top), text, fill=(20, 20, 20))
    tmp = picture.with_name(f".{picture.name}.legend.tmp")
    image.save(tmp, format="PNG")
    tmp.replace(picture)
    return True
