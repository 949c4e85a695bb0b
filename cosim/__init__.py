"""cosim: co-simulation of automated urban vehicles (cybercars) with Eclipse SUMO.

The Python API (see `cosim.api`): `load_scenario`, `override`, `run`, `load_result`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

if TYPE_CHECKING:
    from cosim.api import (
        CybercarResult,
        InputError,
        Result,
        RunError,
        Summary,
        load_result,
        load_scenario,
        override,
        run,
    )

__all__ = ["CybercarResult", "InputError", "Result", "RunError", "Summary", "__version__",
           "load_result", "load_scenario", "override", "run"]


def __getattr__(name: str) -> Any:
    """The API, imported on first use (`import cosim` stays cheap for the command line)."""
    if name in __all__:
        from cosim import api

        return getattr(api, name)
    raise AttributeError(f"module 'cosim' has no attribute {name!r}")
