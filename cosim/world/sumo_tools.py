"""SUMO's programs and SUMO's failures, without starting SUMO: what `osm_import` (netconvert)
and the live view (sumo-gui) need, and what the bridge raises. No libsumo in here.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
from collections.abc import Mapping, Sequence
from pathlib import Path

import sumo

CYBERCAR_TYPE = "cybercar"
"""SUMO vehicle type of the cybercars."""


def write_cybercar_vtype(directory: Path, vclass: str) -> Path:
    """The additional file that defines the cybercars' SUMO type, in `directory`.

    SUMO must never teleport away a vehicle that the co-simulation drives, however long it
    waits (SUMO's default: after 300 s).
    """
    path = directory / "cybercar.vtype.xml"
    path.write_text(f'<additional>\n  <vType id="{CYBERCAR_TYPE}" vClass="{vclass}" '
                    'color="255,40,200" timeToTeleport="-1"/>\n</additional>\n',
                    encoding="utf-8")
    return path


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


def run_tool(cmd: Sequence[str], *, cwd: Path, env: Mapping[str, str] | None = None
             ) -> subprocess.CompletedProcess[str]:
    """Run one of SUMO's programs or tools to its end, its output captured as text.

    The program runs in a process group of its own, so that when anything interrupts the
    wait (`cosim.interrupts.Interrupted`, KeyboardInterrupt) the program and every process
    it started (randomTrips starts duarouter) are killed and reaped before the exception
    goes on: nothing is left running. It also keeps the terminal's Ctrl-C, which goes to
    cosim alone.
    """
    with subprocess.Popen(list(cmd), cwd=cwd, env=None if env is None else dict(env),
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          start_new_session=True) as process:
        try:
            out, err = process.communicate()
        except BaseException:
            _kill_group(process)
            raise
    return subprocess.CompletedProcess(process.args, process.returncode, out, err)


def _kill_group(process: subprocess.Popen[str]) -> None:
    """SIGKILL to the process group that `process` leads (it has not been reaped yet, so
    the group's id is still its own), and `process` reaped."""
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(process.pid, signal.SIGKILL)
    process.wait()
