"""Exclusive locks on output directories: one writer per run or sweep directory.

A writer takes the lock before it writes anything and holds it to the end. The lock is an
advisory `flock` on a file `.cosim.lock` inside the directory, which also names the
holder's pid: a second writer is refused in one line naming it. The operating system
releases the lock when its holder dies, however it dies, so a stale lock file left by a
killed run is simply taken over.
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path
from types import TracebackType

from cosim.errors import InputError

LOCK_NAME = ".cosim.lock"
"""The lock file inside a locked directory."""


class DirectoryLock:
    """The exclusive lock on one output directory (created if need be), as a context.

    Args:
        directory: the run or sweep directory.
        option: the command-line option or argument that named it, for the refusal.
    """

    def __init__(self, directory: Path, option: str = "--out") -> None:
        self.directory = directory
        self.option = option
        self._fd: int | None = None

    def acquire(self) -> None:
        """Take the lock.

        Raises:
            InputError: another process holds it (naming its pid), or the lock file
                cannot be opened (a symlink or a directory planted at its name, say).
        """
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"cannot create {self.directory}: {exc.strerror or exc}",
                             field=self.option) from None
        path = self.directory / LOCK_NAME
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
        except OSError as exc:
            raise InputError(f"{path}: cannot be opened as a lock file ({exc.strerror})",
                             field=self.option) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "unknown"
            os.close(fd)
            raise InputError(f"{self.directory} is being written by another cosim "
                             f"(pid {holder}): wait for it, or choose another directory",
                             field=self.option) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
        self._fd = fd

    def release(self) -> None:
        """Give the lock up (idempotent); the lock file stays, unlocked."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> DirectoryLock:
        self.acquire()
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 traceback: TracebackType | None) -> None:
        self.release()
