"""Localisation metrics of one cybercar: belief against truth, from the records.

Position and heading errors are those of the onboard estimate against the true pose at
the same base tick. The NEES (normalised estimation error squared) of the pose filter is
e^T P^-1 e over (x, y, heading): averaged over a run it is 3 for a consistent filter.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pyarrow as pa

from cosim.geometry import wrap_angles
from cosim.metrics.tracking import cybercar_rows

FILTER_MODES = ("ekf", "gps_odometry", "odometry")
"""Modes whose estimate carries a covariance."""


def pose_errors(rows: pa.Table) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x error, y error, heading error) of the estimate, per row [m, m, rad]."""
    ex = rows["est_x"].to_numpy() - rows["x"].to_numpy()
    ey = rows["est_y"].to_numpy() - rows["y"].to_numpy()
    eh = wrap_angles(rows["est_heading"].to_numpy() - rows["heading"].to_numpy())
    return ex, ey, eh


def nees(rows: pa.Table) -> np.ndarray:
    """NEES of (x, y, heading) per row; NaN where the covariance is not positive definite."""
    ex, ey, eh = pose_errors(rows)
    vx, vy, vh = (rows[c].to_numpy() for c in ("var_x", "var_y", "var_heading"))
    cxy = rows["cov_xy"].to_numpy()
    P = np.zeros((len(ex), 3, 3))
    P[:, 0, 0], P[:, 1, 1], P[:, 2, 2] = vx, vy, vh
    P[:, 0, 1] = P[:, 1, 0] = cxy
    e = np.stack([ex, ey, eh], axis=1)
    out = np.full(len(ex), np.nan)
    ok = (vx > 0) & (vy > 0) & (vh > 0) & (vx * vy > cxy * cxy) & np.isfinite(e).all(axis=1)
    if ok.any():
        out[ok] = np.einsum("ni,ni->n", e[ok], np.linalg.solve(P[ok], e[ok][..., None])[..., 0])
    return out


def localisation_metrics(table: pa.Table, events: Sequence[dict[str, Any]], cybercar_id: str,
                         mode: str) -> dict[str, Any]:
    """The `localisation` block of a cybercar in summary.json."""
    rows = cybercar_rows(table, cybercar_id)
    poles = [e for e in events if e.get("type") == "pole" and e.get("cybercar") == cybercar_id]
    matched = sum(e["verdict"] == "matched" for e in poles)
    out: dict[str, Any] = {"mode": mode, "poles_detected": len(poles), "poles_matched": matched,
                           "poles_rejected": len(poles) - matched}
    keys = ("position_rmse_m", "position_p95_m", "position_max_m", "heading_rmse_deg",
            "nees_mean")
    if rows.num_rows == 0:
        return {**out, **dict.fromkeys(keys)}
    ex, ey, eh = pose_errors(rows)
    finite = np.isfinite(ex) & np.isfinite(ey) & np.isfinite(eh)
    if not finite.any():
        return {**out, **dict.fromkeys(keys)}
    distance = np.hypot(ex[finite], ey[finite])
    out.update({
        "position_rmse_m": float(np.sqrt(np.mean(distance**2))),
        "position_p95_m": float(np.percentile(distance, 95)),
        "position_max_m": float(distance.max()),
        "heading_rmse_deg": float(np.degrees(np.sqrt(np.mean(eh[finite] ** 2)))),
        "nees_mean": None,
    })
    if mode in FILTER_MODES:
        values = nees(rows)
        values = values[np.isfinite(values)]
        out["nees_mean"] = float(values.mean()) if len(values) else None
    return out
