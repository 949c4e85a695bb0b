"""Write the small plain-XML test networks of poles_gis and build them with netconvert.

* ``straight``: a straight two-way road of 500 m from W (0, 0) to E (500, 0): edges ``WE`` and
  ``EW``, one 3.2 m lane each way and a 2 m sidewalk on each side; no geo projection.
* ``tee``: a two-way main road of 500 m split into three edges (``a1`` 0-170 m, ``a2`` 170-300 m,
  ``a3`` 300-500 m; reverse edges ``a1_r``...) with a two-way side road ``side`` leaving it at
  right angles at x = 300 m; no geo projection.

Usage (from the repository root)::

    .venv/bin/python tests/poles_gis/data/make_plain_nets.py

Standard library only; netconvert is found next to the running Python, or on PATH.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROAD = 'numLanes="1" speed="8.33" width="3.2" sidewalkWidth="2" allow="passenger bicycle custom1"'

NETWORKS: dict[str, tuple[dict[str, tuple[float, float]], list[tuple[str, str, str]]]] = {
    "straight": (
        {"W": (0.0, 0.0), "E": (500.0, 0.0)},
        [("WE", "W", "E"), ("EW", "E", "W")],
    ),
    "tee": (
        {"W": (0.0, 0.0), "M": (170.0, 0.0), "T": (300.0, 0.0), "E": (500.0, 0.0),
         "S": (300.0, -150.0)},
        [("a1", "W", "M"), ("a1_r", "M", "W"), ("a2", "M", "T"), ("a2_r", "T", "M"),
         ("a3", "T", "E"), ("a3_r", "E", "T"), ("side", "T", "S"), ("side_r", "S", "T")],
    ),
}


def write_plain(name: str) -> tuple[Path, Path]:
    """Write NAME.nod.xml and NAME.edg.xml; their paths."""
    nodes, edges = NETWORKS[name]
    nod = HERE / f"{name}.nod.xml"
    edg = HERE / f"{name}.edg.xml"
    nod.write_text("<nodes>\n" + "".join(
        f'    <node id="{n}" x="{x:.2f}" y="{y:.2f}"/>\n' for n, (x, y) in nodes.items()
    ) + "</nodes>\n", encoding="utf-8")
    edg.write_text("<edges>\n" + "".join(
        f'    <edge id="{e}" from="{a}" to="{b}" {ROAD}/>\n' for e, a, b in edges
    ) + "</edges>\n", encoding="utf-8")
    return nod, edg


def netconvert() -> str:
    """Path of the netconvert binary."""
    beside_python = Path(sys.executable).with_name("netconvert")
    binary = str(beside_python) if beside_python.exists() else shutil.which("netconvert")
    if binary is None:
        raise SystemExit("netconvert not found (install eclipse-sumo)")
    return binary


def main() -> None:
    for name in NETWORKS:
        nod, edg = write_plain(name)
        net = HERE / f"{name}.net.xml"
        subprocess.run(
            [netconvert(), "-n", nod.name, "-e", edg.name, "-o", net.name, "--walkingareas",
             "--no-warnings"],
            check=True, cwd=HERE,
        )


if __name__ == "__main__":
    main()
