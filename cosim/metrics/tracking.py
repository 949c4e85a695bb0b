"""Path-tracking metrics of one cybercar, from trajectories.parquet."""

from __future__ import annotations

from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc


def cybercar_rows(table: pa.Table, cybercar_id: str) -> pa.Table:
    """The trajectory rows of one cybercar, in time order."""
    return table.filter(pc.equal(pc.cast(table["cybercar"], pa.string()), cybercar_id))


def cybercar_metrics(table: pa.Table, cybercar_id: str) -> dict[str, Any]:
    """Distance, speed and lateral path error of one cybercar.

    Returns a dict with ``distance_m`` (true distance travelled), ``driving_time_s`` (from
    departure to the last recorded tick), ``mean_speed_mps`` (distance over driving time),
    ``path_lateral_error_rms_m`` and ``path_lateral_error_max_m`` (true distance of M from
    the path it was sent); all None for a cybercar that never drove.
    """
    rows = cybercar_rows(table, cybercar_id)
    if rows.num_rows == 0:
        keys = ("distance_m", "driving_time_s", "mean_speed_mps", "path_lateral_error_rms_m",
                "path_lateral_error_max_m")
        return dict.fromkeys(keys)
    t = rows["t"].to_numpy()
    odometer = rows["odometer"].to_numpy()
    offset = np.abs(rows["path_offset"].to_numpy())
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    duration = float(t[-1] - t[0]) + dt
    distance = float(odometer[-1])
    return {
        "distance_m": distance,
        "driving_time_s": duration,
        "mean_speed_mps": distance / duration if duration > 0 else 0.0,
        "path_lateral_error_rms_m": float(np.sqrt(np.mean(offset**2))),
        "path_lateral_error_max_m": float(offset.max()),
    }
