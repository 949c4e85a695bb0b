"""`cosim run` in a child process, and a wait until it is stepping (not a fixed sleep).

The child draws its progress bar as on a terminal (rich's ``TTY_COMPATIBLE``, and
``FORCE_COLOR`` for older releases of rich), so that its standard output says how far the
run is: a simulated time above zero means the stepping loop has begun, where Ctrl-C,
SIGTERM or a closed sumo-gui window stop the run at the end of a step; the bar's
description names the phase the run is in (``generating demand``, ``measuring safety``).
"""

from __future__ import annotations

import os
import re
import select
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

PROGRESS = re.compile(rb"(\d+\.\d)/\d+ s")
"""The progress bar's ``simulated/end s`` column."""


def start_run(scenario: Path, *args: str, env: Mapping[str, str] | None = None
              ) -> subprocess.Popen[str]:
    """``cosim run SCENARIO ARGS`` in a child process that shows its progress bar on its
    standard output (a pipe: read it with `wait_until_stepping`, then `communicate`)."""
    child_env = {**os.environ, "TTY_COMPATIBLE": "1", "FORCE_COLOR": "1", "TERM": "xterm",
                 "COLUMNS": "120", **(env or {})}
    return subprocess.Popen([sys.executable, "-m", "cosim.cli", "run", str(scenario), *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=child_env)


def wait_until_stepping(process: subprocess.Popen[str], past_s: float = 0.0,
                        timeout_s: float = 120.0) -> float:
    """Read the child's progress until its simulated time is above `past_s` [s]; returns
    that time [s].

    Raises:
        AssertionError: the child ended, or `timeout_s` [s] went by, before that.
    """
    def stepped(seen: bytes) -> float | None:
        times = [float(m.group(1)) for m in PROGRESS.finditer(seen)]
        return max(times) if times and max(times) > past_s else None

    found = _read_until(process, stepped, f"a simulated time above {past_s:g} s", timeout_s)
    assert found is not None
    return found


def wait_for_text(process: subprocess.Popen[str], text: str, timeout_s: float = 120.0
                  ) -> None:
    """Read the child's standard output until `text` appears in it (a phase of the
    progress bar's description, say).

    Raises:
        AssertionError: the child ended, or `timeout_s` [s] went by, before that.
    """
    wanted = text.encode()
    _read_until(process, lambda seen: True if wanted in seen else None, repr(text), timeout_s)


def _read_until(process: subprocess.Popen[str], found: Callable[[bytes], Any], what: str,
                timeout_s: float) -> Any:
    """Read the child's standard output until `found` (given the last 2000 bytes read)
    returns something other than None; returns that."""
    assert process.stdout is not None
    fd = process.stdout.fileno()
    seen = b""
    deadline = time.monotonic() + timeout_s
    while (left := deadline - time.monotonic()) > 0.0:
        readable, _, _ = select.select([fd], [], [], left)
        if not readable:
            break
        chunk = os.read(fd, 65536)
        if not chunk:
            raise AssertionError(f"the run ended before {what}: {seen[-500:]!r}")
        seen = seen[-2000:] + chunk
        result = found(seen)
        if result is not None:
            return result
    raise AssertionError(f"no {what} within {timeout_s:g} s: {seen[-500:]!r}")


def long_scenario(directory: Path, duration_s: float = 3000.0, name: str = "long") -> Path:
    """A scenario file on `tiny`: one cybercar looping from 1 s, with traffic, for
    `duration_s` (long enough by default to be stopped while it steps)."""
    from tests.conftest import TINY_NET

    path = directory / f"{name}.yaml"
    path.write_text(f"""\
name: {name}
network: {TINY_NET}
poles: {TINY_NET.parent / "poles.geojson"}
duration_s: {duration_s}
seed: 2
demand: {{pedestrians_per_hour: 600, vehicles_per_hour: 200}}
cybercars:
  - id: loop
    route: {{edges: [n2p, p2q, q2r, r2n], loop: true}}
    depart_s: 1
""")
    return path


class Descendants:
    """The processes a child started (its whole tree), as seen while it runs, so that a
    test can check afterwards that none outlived it."""

    def __init__(self, pid: int) -> None:
        import psutil

        self.root = psutil.Process(pid)
        self.seen: dict[int, psutil.Process] = {}

    def look(self) -> list[str]:
        """Record the child's descendants now; returns their command lines."""
        import psutil

        lines = []
        try:
            children = self.root.children(recursive=True)
        except psutil.Error:
            return []
        for process in children:
            self.seen.setdefault(process.pid, process)
            try:
                lines.append(" ".join(process.cmdline()))
            except psutil.Error:
                continue
        return lines

    def wait_for(self, word: str, timeout_s: float = 120.0) -> None:
        """Look until a descendant's command line has `word` (randomTrips.py, say).

        Raises:
            AssertionError: none did within `timeout_s` [s], or the child ended.
        """
        deadline = time.monotonic() + timeout_s
        pause = threading.Event()
        while time.monotonic() < deadline:
            if any(word in line for line in self.look()):
                return
            if not self.root.is_running():
                break
            pause.wait(0.02)
        raise AssertionError(f"no process running {word} under pid {self.root.pid}")

    def alive(self, grace_s: float = 5.0) -> list[str]:
        """The descendants seen that still run (zombies not counted) once `grace_s` [s]
        went by for those that are ending (a process killed a moment ago, the
        multiprocessing resource tracker seeing its sweep gone)."""
        deadline = time.monotonic() + grace_s
        pause = threading.Event()
        while (left := self._running()) and time.monotonic() < deadline:
            pause.wait(0.05)
        return left

    def _running(self) -> list[str]:
        import psutil

        left = []
        for process in self.seen.values():
            try:
                if process.is_running() and process.status() != psutil.STATUS_ZOMBIE:
                    left.append(f"{process.pid} {process.name()} ({process.status()}): "
                                f"{' '.join(process.cmdline())}")
            except psutil.Error:
                continue
        return left
