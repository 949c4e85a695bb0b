"""SUMO's programs and SUMO's failures, without starting SUMO: what `osm_import` (netconvert)
and the live view (sumo-gui) need, and what the bridge raises. No libsumo in here.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import sumo


class SumoError(RuntimeError):
    """SUMO refused a command or failed; the message is SUMO's, on one line."""


def sumo_binary(name: str) -> str:
    """A SUMO program (sumo, sumo-gui, netconvert) of the installed eclipse-sumo, else on PATH.

    Raises:
        SumoError: it is nowhere to be found.
    """
    candidate = Path(sumo.__file__).parent / "bin" / name
    if candidate.is_file():
        return str(candidate)
    found = shutil.which(name)
    if found is None:
        raise SumoError(f"{name} not found (pip install eclipse-sumo)")
    return found
