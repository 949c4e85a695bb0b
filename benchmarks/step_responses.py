"""Step responses of path tracking: a cybercar pushed off a straight path while cruising.

For every cruise speed the vehicle allows (1-5 m/s) and every push (2 m sideways, turned
45 deg away from or towards the path, or only turned), the cybercar's return to its path is
recorded with ground-truth localisation (`cosim.track.step_response`). Prints the overshoot
(largest excursion beyond the path) and what is left of the error after 15 s, writes them as
JSON, and draws the responses.

    python benchmarks/step_responses.py [--out benchmarks/step_responses.json]
        [--plot docs/step_responses.png] [--speeds 1 2 3 4 5]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
SPEEDS_MPS = (1.0, 2.0, 3.0, 4.0, 5.0)
PUSHES = ((2.0, 0.0), (2.0, 45.0), (2.0, -45.0), (0.0, 45.0), (1.0, 20.0), (0.3, -45.0))
"""(lateral offset [m], heading error [deg], positive away from the path)."""


def measure(speeds: tuple[float, ...] = SPEEDS_MPS
            ) -> tuple[list[dict[str, Any]], dict[tuple[float, float, float], Any]]:
    """Overshoot and what is left after 15 s of every push at every speed [m]."""
    from cosim.scenario import CybercarSpec
    from cosim.track import step_response

    rows: list[dict[str, Any]] = []
    responses = {}
    for speed in speeds:
        spec = CybercarSpec.model_validate({"id": "cc", "route": {"edges": ["x"]},
                                            "localisation": {"mode": "ground_truth"},
                                            "cruise_speed_mps": speed})
        for offset, heading_deg in PUSHES:
            heading = math.radians(heading_deg)
            response = step_response(spec, offset, heading, moving=True)
            responses[(speed, offset, heading_deg)] = response
            rows.append({"cruise_mps": speed, "offset_m": offset, "heading_deg": heading_deg,
                         "overshoot_m": response.overshoot_m(offset, heading),
                         "left_after_15s_m": response.swing_m(after_s=15.0)})
    return rows, responses


def plot(responses: dict[tuple[float, float, float], Any], speeds: tuple[float, ...],
         path: Path) -> None:
    """The responses, a panel per push, a line per speed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), sharex=True, constrained_layout=True)
    colours = plt.get_cmap("viridis")(
        [k / max(len(speeds) - 1, 1) for k in range(len(speeds))])
    for ax, (offset, heading) in zip(axes.ravel(), PUSHES, strict=True):
        for colour, speed in zip(colours, speeds, strict=True):
            r = responses[(speed, offset, heading)]
            ax.plot(r.t_s, r.offset_m, color=colour, label=f"{speed:g} m/s")
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.axhspan(-0.2, 0.0, color="tab:red", alpha=0.08)
        ax.set_title(f"pushed {offset:g} m, turned {heading:+g} deg", fontsize=10)
        ax.set_xlim(0.0, 15.0)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time since the push [s]")
    for ax in axes[:, 0]:
        ax.set_ylabel("distance from the path [m]")
    axes[0, 0].legend(title="cruise", fontsize=8)
    fig.suptitle("Return to the path after a push while cruising (shaded: 0.2 m overshoot)")
    from cosim.results.plots import save_png

    save_png(fig, path)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "step_responses.json")
    parser.add_argument("--plot", type=Path, default=ROOT / "docs" / "step_responses.png")
    parser.add_argument("--speeds", type=float, nargs="+", default=list(SPEEDS_MPS),
                        help="cruise speeds [m/s] (default 1 2 3 4 5)")
    args = parser.parse_args(argv)
    speeds = tuple(args.speeds)
    rows, responses = measure(speeds)
    for r in rows:
        print(f"{r['cruise_mps']:3.0f} m/s, pushed {r['offset_m']:3.1f} m {r['heading_deg']:+4.0f}"
              f" deg: overshoot {r['overshoot_m']:.3f} m, left after 15 s "
              f"{r['left_after_15s_m']:.3f} m")
    tmp = args.out.with_name(args.out.name + ".tmp")
    tmp.write_text(json.dumps({"rows": rows}, indent=1) + "\n", encoding="utf-8")
    tmp.replace(args.out)
    plot(responses, speeds, args.plot)
    print(f"{args.out}, {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
