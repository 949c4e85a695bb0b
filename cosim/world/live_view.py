"""The live view: what the co-simulation knows, drawn on sumo-gui while it runs.

With ``cosim run --gui`` SUMO runs in sumo-gui, driven through traci (the same functions
as libsumo, over a socket), and this module draws on its map, through the same API as the
bridge (`SumoBridge.api`):

- the database's poles, as POIs (yellow), and the reflectors of the world that are not in
  the database (moved poles, spurious reflectors: red);
- for each cybercar (SUMO draws its true position: the vehicle itself), where its onboard
  software believes it is: the estimated footprint (cyan outline) and the 3-sigma ellipse of
  its position covariance (magenta), and the obstacles it tracks (orange discs, hollow
  while they coast unseen);
- the view follows one cybercar (the first by default).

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

    def __init__(self, api: Any, follow: str | None) -> None:
        self.api = api
        self.follow = follow
        self._obstacles: dict[str, int] = {}
        self._drawn: set[str] = set()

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

    def departed(self, car_id: str) -> None:
        """Follow the cybercar once SUMO has it (the first one when none was chosen)."""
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
