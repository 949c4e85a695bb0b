"""The pole database that a cybercar's localisation queries: positions, ids, diameters.

Frames and units: net coordinates in metres (see `poles_gis.network`). Distances are Euclidean,
computed as ``numpy.hypot(dx, dy)``; results are sorted by distance, ties by pole index.

A cybercar's onboard software queries it, so it loads neither sumolib nor pyproj: a pole file
is read with `poles_gis.formats.read_poles` and handed over with `PoleDatabase.from_poles`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from poles_gis.errors import PoleInputError
from poles_gis.points import as_points
from poles_gis.pole import Pole


class PoleDatabase:
    """Immutable set of poles with fast spatial queries (a shapely STRtree over the points).

    Args:
        ids: unique pole ids.
        xy: N x 2 positions in net coordinates (m).
        diameter_m: one diameter for all poles, or one per pole (m, > 0).

    Raises:
        PoleInputError: duplicate ids, positions not N x 2 finite numbers, bad diameters.
    """

    def __init__(
        self, ids: Sequence[str], xy: ArrayLike, diameter_m: ArrayLike = 0.05
    ) -> None:
        self._ids = tuple(str(i) for i in ids)
        self._xy = _readonly(np.array(xy, dtype=np.float64).reshape(-1, 2))
        self._diameter = _readonly(
            np.broadcast_to(np.asarray(diameter_m, dtype=np.float64), (len(self._ids),)).copy()
        )
        self._index = {pole_id: i for i, pole_id in enumerate(self._ids)}
        self._check()
        self._tree = shapely.STRtree(as_points(self._xy))

    def _check(self) -> None:
        if len(self._index) != len(self._ids):
            duplicate = next(i for i in self._ids if self._ids.count(i) > 1)
            raise PoleInputError(f"duplicate pole id {duplicate!r}", field="ids")
        if len(self._xy) != len(self._ids) or not np.isfinite(self._xy).all():
            raise PoleInputError(
                f"expected {len(self._ids)} finite (x, y) positions, got {self._xy.shape[0]}",
                field="xy",
            )
        if not (np.isfinite(self._diameter).all() and (self._diameter > 0).all()):
            raise PoleInputError("expected diameters > 0 m", field="diameter_m")

    @classmethod
    def from_poles(cls, poles: Sequence[Pole]) -> PoleDatabase:
        """The database of `poles`, in their order."""
        return cls(
            [p.id for p in poles],
            np.array([(p.x, p.y) for p in poles], dtype=np.float64).reshape(-1, 2),
            np.array([p.diameter_m for p in poles], dtype=np.float64),
        )

    def __len__(self) -> int:
        return len(self._ids)

    @property
    def ids(self) -> tuple[str, ...]:
        """Pole ids, in index order."""
        return self._ids

    @property
    def xy(self) -> NDArray[np.float64]:
        """N x 2 positions in net coordinates (m); read-only."""
        return self._xy

    @property
    def diameter_m(self) -> NDArray[np.float64]:
        """Pole diameters (m); read-only."""
        return self._diameter

    def index_of(self, pole_id: str) -> int:
        """Index of the pole `pole_id`; KeyError if there is none."""
        try:
            return self._index[pole_id]
        except KeyError:
            raise KeyError(f"no pole {pole_id!r} in the database") from None

    def within(self, x: float, y: float, radius_m: float) -> NDArray[np.intp]:
        """Indices of the poles at distance <= `radius_m` from (x, y), nearest first."""
        # The box is padded so that rounding can never drop a pole whose distance, as
        # computed below, is within the radius.
        pad = radius_m + 1e-9 * max(1.0, abs(x), abs(y), radius_m)
        candidates = self._tree.query(shapely.box(x - pad, y - pad, x + pad, y + pad))
        distance = np.hypot(self._xy[candidates, 0] - x, self._xy[candidates, 1] - y)
        inside = distance <= radius_m
        candidates, distance = candidates[inside], distance[inside]
        return np.asarray(candidates[np.lexsort((candidates, distance))], dtype=np.intp)

    def nearest(self, x: float, y: float, k: int = 1) -> NDArray[np.intp]:
        """Indices of the `k` poles nearest to (x, y) (fewer if the database is smaller)."""
        if k < 1:
            raise PoleInputError(f"k = {k!r}: expected an integer >= 1", field="k")
        if len(self) == 0:
            return np.empty(0, dtype=np.intp)
        first = self._tree.query_nearest(shapely.Point(x, y))[0]
        radius = math.hypot(self._xy[first, 0] - x, self._xy[first, 1] - y)
        while len(found := self.within(x, y, radius)) < min(k, len(self)):
            radius = max(2.0 * radius, 1.0)
        return found[:k]


def _readonly(array: NDArray[np.float64]) -> NDArray[np.float64]:
    array.flags.writeable = False
    return array
