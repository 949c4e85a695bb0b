"""The ``cosim`` command (and ``python -m cosim``): `cosim.cli`, with Ctrl-C and SIGTERM
handled from the first moment (`cosim.interrupts`).

Importing the command line takes a few seconds (numba, SUMO's tools, the network code);
a signal then ends the command with one line and exit code 130, like a signal at any later
moment, not with a traceback.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from cosim.interrupts import EXIT_INTERRUPTED, Interrupted, handling_stops


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `cosim` command; returns the exit code."""
    try:
        with handling_stops():
            from cosim.cli import main as command_line

            return command_line(argv)
    except Interrupted as exc:
        sys.stderr.write(f"{exc}\n")
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
    return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
