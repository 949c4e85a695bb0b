"""Points in net coordinates (m) as shapely sees them: building them and querying trees.

Shapely and numpy only, so that the pole database (and the onboard software that queries it)
does not load sumolib or pyproj.
"""

from __future__ import annotations

import numpy as np
import shapely
from numpy.typing import NDArray


def as_points(xy: NDArray[np.float64]) -> NDArray[np.object_]:
    """Shapely Points of the rows of an N x 2 array (net coordinates)."""
    return np.asarray(shapely.points(np.asarray(xy, dtype=np.float64).reshape(-1, 2)),
                      dtype=object).reshape(-1)


def query_points(
    tree: shapely.STRtree, xy: NDArray[np.float64], *, within_m: float | None = None
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """The tree geometries that the points of an N x 2 array (net coordinates) intersect, or
    that lie within `within_m` metres of them; rows with a non-finite coordinate are left out
    (they match nothing; GEOS would raise on them).

    Returns:
        (row indices into `xy`, indices of the tree geometries they match), pair by pair.
    """
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    finite = np.flatnonzero(np.isfinite(xy).all(axis=1))
    if len(finite) == 0:
        return np.empty(0, dtype=np.intp), np.empty(0, dtype=np.intp)
    points = as_points(xy[finite])
    if within_m is None:
        rows, matches = tree.query(points, predicate="intersects")
    else:
        rows, matches = tree.query(points, predicate="dwithin", distance=within_m)
    return np.asarray(finite[rows], dtype=np.intp), np.asarray(matches, dtype=np.intp)
