"""Paths cosim writes to, and paths it hands to SUMO's programs.

SUMO's option parser reads every file option as a comma-separated list and strips the
spaces around each item: ``--route-files /runs/a,b/demand/cars.rou.xml`` is two files,
``/runs/a`` and ``b/demand/cars.rou.xml``, and SUMO offers no way to quote a comma. So a
path is handed to SUMO (sumo, sumo-gui, duarouter through randomTrips) as it is only when
it is made of characters that no option parser minds (`is_sumo_safe`); any other path is
handed over as a symbolic link with a plain name in a private temporary directory
(`sumo_safe_path`). SUMO then reads, and writes, the file at its real place.

An output directory is refused (`check_output_dir`) only when it cannot be used even so:
control characters (a newline or a tab would break every one-line message and log),
bytes that are not UTF-8, or an existing file in the way.
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
from collections.abc import Iterator
from pathlib import Path

from cosim.errors import InputError, RunError

__all__ = ["check_output_dir", "check_output_file", "is_sumo_safe", "private_directory",
           "sumo_safe_path"]

_SUMO_SAFE = re.compile(r"[A-Za-z0-9_./+=@%~-]+")
"""Characters of a path that SUMO's option parser takes as they are (no comma, no space)."""
_UNSAFE_NAME_CHAR = re.compile(r"[^A-Za-z0-9_.+-]")
_CONTROL = re.compile(r"[\x00-\x1f\x7f]")


def is_sumo_safe(path: Path | str) -> bool:
    """Whether SUMO reads `path` as one path when it is given in a file option."""
    return _SUMO_SAFE.fullmatch(str(path)) is not None


def sumo_safe_path(path: Path, directory: Path, name: str) -> Path:
    """`path` if SUMO reads it as it is, else a symbolic link ``directory/name`` to it.

    Args:
        path: the file, existing or (an output) to be created by SUMO.
        directory: a private directory whose own path `is_sumo_safe`.
        name: the link's name; characters other than letters, digits and ``_ . + -``
            are replaced by ``_``.

    Raises:
        RunError: the link cannot be made.
    """
    if is_sumo_safe(path):
        return path
    link = directory / _UNSAFE_NAME_CHAR.sub("_", name)
    try:
        link.symlink_to(Path(os.path.abspath(path)))
    except OSError as exc:
        raise RunError(f"cannot link {path} for SUMO in {directory}: "
                       f"{exc.strerror or exc}") from None
    return link


@contextlib.contextmanager
def private_directory(prefix: str) -> Iterator[Path]:
    """A temporary directory whose path SUMO can be given, removed on exit.

    Raises:
        RunError: the system's temporary directory (``TMPDIR``) has characters that SUMO
            would split a path on.
    """
    base = tempfile.gettempdir()
    if not is_sumo_safe(base):
        raise RunError(f"the temporary directory {base!r} has characters that SUMO splits "
                       "file names on (commas, spaces): set TMPDIR to a plain path")
    with tempfile.TemporaryDirectory(prefix=prefix, dir=base) as work:
        yield Path(work)


def check_output_dir(path: Path, option: str) -> Path:
    """`path` as an output directory, or a one-line refusal naming the `option`.

    Commas, spaces and other characters SUMO minds are fine (see `sumo_safe_path`); what
    cannot be made safe is refused.

    Raises:
        InputError: control characters (newline, tab, ...), bytes that are not UTF-8, or a
            file (not a directory) at the path or at one of its parents.
    """
    _check_name(path, option, "directory")
    for part in (path, *path.parents):
        if part.exists():
            if not part.is_dir():
                raise InputError(f"{part} is a file, not a directory", field=option)
            break
    return path


def check_output_file(path: Path, option: str) -> Path:
    """`path` as an output file (a page, a picture, a layout), its directory created, or a
    one-line refusal naming the `option`.

    Raises:
        InputError: control characters or bytes that are not UTF-8 in the name, a
            directory at the path, or a directory that cannot be created (a file in the
            way, no permission).
    """
    _check_name(path, option, "file")
    if path.is_dir():
        raise InputError(f"{path} is a directory: give the name of the file to write in it "
                         "(DIR/NAME)", field=option)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create the directory of {path}: {exc.strerror or exc}",
                         field=option) from None
    return path


def _check_name(path: Path, option: str, what: str) -> None:
    """Refuse a name that would break one-line messages and logs, or cannot be encoded."""
    text = str(path)
    if _CONTROL.search(text):
        raise InputError(f"{text!r} has control characters (newline, tab, ...): choose a "
                         f"{what} name without them", field=option)
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        raise InputError(f"{text!r} is not valid UTF-8: choose a {what} name that is",
                         field=option) from None
