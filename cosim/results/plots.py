"""Plots written into a run directory (matplotlib, Agg, no display needed)."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pyarrow as pa
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from cosim.metrics.localisation import pose_errors
from cosim.metrics.tracking import cybercar_rows
from cosim.world.central import PlannedPath


def _save(figure: Figure, path: Path) -> None:
    tmp = path.with_name(path.name + ".tmp")
    figure.savefig(tmp, format="png", dpi=110, bbox_inches="tight")
    os.replace(tmp, path)


def plot_localisation(table: pa.Table, run_dir: Path, paths: Sequence[PlannedPath],
                      ids: Sequence[str], poles_xy: np.ndarray) -> None:
    """`map.png` (true and estimated paths, planned paths, poles) and `localisation.png`
    (position and heading errors over time with their 3-sigma bounds), per cybercar."""
    figure = Figure(figsize=(9, 9))
    FigureCanvasAgg(figure)
    ax = figure.add_subplot()
    if len(poles_xy):
        ax.scatter(poles_xy[:, 0], poles_xy[:, 1], s=5, c="black", label="poles", zorder=1)
    for planned, car in zip(paths, ids, strict=True):
        rows = cybercar_rows(table, car)
        m = planned.message
        ax.plot(m.x_m, m.y_m, color="#cccccc", lw=3, zorder=0)
        if rows.num_rows:
            ax.plot(rows["x"].to_numpy(), rows["y"].to_numpy(), lw=1.2, label=f"{car} true")
            ax.plot(rows["est_x"].to_numpy(), rows["est_y"].to_numpy(), lw=0.8, ls="--",
                    label=f"{car} estimated")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("paths (grey: planned), true and estimated trajectories, poles")
    ax.legend(loc="best", fontsize="small")
    _save(figure, run_dir / "map.png")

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
        ax_pos.set_ylabel(f"{car}: m")
        ax_head.set_ylabel("deg")
        ax_pos.set_xlabel("t (s)")
        ax_head.set_xlabel("t (s)")
        ax_pos.legend(loc="upper right", fontsize="small")
        ax_head.legend(loc="upper right", fontsize="small")
    figure.tight_layout()
    _save(figure, run_dir / "localisation.png")
