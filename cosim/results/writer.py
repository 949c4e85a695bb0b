"""Writers that never leave a corrupt file looking complete, nor write where they should not.

Every output is written to a new file of its own beside its final place, ``.NAME.XXXXXXXX.tmp``
(a name no one can guess, created exclusively and never through a symlink: `private_tmp`),
and renamed over ``NAME`` only once it is whole; the rename replaces whatever is at NAME,
a planted symlink included, and never writes through it. A run killed half-way leaves
``.tmp`` files and no finished-looking output.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import math
import os
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any, Protocol, TextIO

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from cosim.errors import InputError


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_MODE = 0o666 & ~_umask()
"""The mode an output file gets (as `open` would give it under the process's umask)."""


def private_tmp(path: Path, suffix: str = ".tmp") -> tuple[int, Path]:
    """A new, empty file beside `path` to write it in: (its open descriptor, its name).

    The name is unpredictable and the file created exclusively (``O_EXCL``), so nothing
    planted in the directory (a symlink at a guessable name) is ever opened or written
    through. Give it its final name with `finish`.
    """
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=suffix)
    os.fchmod(fd, _MODE)
    return fd, Path(name)


def finish(tmp: Path, path: Path) -> None:
    """Rename a whole temporary file over its final name."""
    os.replace(tmp, path)


@contextlib.contextmanager
def writing(path: Path, tmp: Path | None = None) -> Iterator[None]:
    """An I/O error while writing `path` (a full disk) as an OSError that names `path`, not
    its temporary file nor nothing at all (Arrow's errors name no file); `tmp`, if given,
    is removed then, so that a failed write leaves nothing behind."""
    try:
        yield
    except BaseException as exc:
        if tmp is not None:
            with contextlib.suppress(OSError):
                tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError) and exc.filename != str(path):
            reason = exc.strerror or str(exc).splitlines()[0]
            raise OSError(exc.errno, reason, str(path)) from None
        raise


class _Closable(Protocol):
    def close(self) -> None: ...


def close_all(*writers: _Closable) -> None:
    """Close every writer, even when one fails (its error is raised once all are closed)."""
    failure: BaseException | None = None
    for writer in writers:
        try:
            writer.close()
        except BaseException as exc:  # raised below, once the others are closed
            failure = failure or exc
    if failure is not None:
        raise failure




def _jsonable(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    return value


def write_json(path: Path, data: Mapping[str, Any]) -> None:
    """Write a JSON document atomically (non-finite numbers become null)."""
    write_text(path, json.dumps(_jsonable(data), indent=2, sort_keys=False) + "\n")


def write_text(path: Path, text: str) -> None:
    """Write a text file atomically."""
    write_bytes(path, text.encode("utf-8"))


def write_bytes(path: Path, data: bytes) -> None:
    """Write a file atomically."""
    with writing(path):
        fd, tmp = private_tmp(path)
    with writing(path, tmp):
        with os.fdopen(fd, "wb") as stream:
            stream.write(data)
        finish(tmp, path)


def read_jsonl(path: Path) -> list[dict[str, Any]]:
    """The records of a JSON-lines file written by `JsonlWriter` (events.jsonl).

    Raises:
        InputError: the file is missing or damaged (naming it, and the line).
    """
    records = []
    with _reading(path), path.open(encoding="utf-8") as stream:
        for number, line in enumerate(stream, 1):
            try:
                record = json.loads(line)
            except json.JSONDecodeError as exc:
                raise InputError(f"damaged: {exc.msg}", source=path, line=number) from None
            if not isinstance(record, dict):
                raise InputError("damaged: not a JSON object", source=path, line=number)
            records.append(record)
    return records


def read_json_object(path: Path) -> dict[str, Any]:
    """A JSON object written by `write_json` (summary.json, scenario.json).

    Raises:
        InputError: the file is missing, damaged or not an object (naming it).
    """
    with _reading(path):
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as exc:
            raise InputError(f"damaged: {exc.msg} (line {exc.lineno})", source=path) from None
    if not isinstance(data, dict):
        raise InputError("damaged: not a JSON object", source=path)
    return data


def read_table(path: Path, columns: Sequence[str] | None = None) -> pa.Table:
    """A Parquet file written by `ColumnWriter`.

    Raises:
        InputError: the file is missing or damaged (naming it).
    """
    with _reading(path):
        try:
            return pq.read_table(path, columns=list(columns) if columns else None)
        except (pa.ArrowException, ValueError) as exc:
            raise InputError(f"damaged: {str(exc).splitlines()[0]}", source=path) from None


@contextlib.contextmanager
def damaged_records(run_dir: Path) -> Iterator[None]:
    """Records that do not hold what cosim writes (a summary without its keys, a
    scenario.json without cybercars), as a one-line input error naming the directory."""
    try:
        yield
    except (KeyError, TypeError, AttributeError, IndexError, ValueError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"damaged run records ({type(exc).__name__}: {exc})",
                         source=run_dir) from None


@contextlib.contextmanager
def _reading(path: Path) -> Iterator[None]:
    """A missing or unreadable record file, as a one-line input error naming it."""
    try:
        yield
    except FileNotFoundError:
        raise InputError("missing: not a complete run directory", source=path) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot be read ({exc})", source=path) from None


def _joined(parts: list[Sequence[Any] | np.ndarray]) -> Sequence[Any] | np.ndarray:
    """One column from its parts: an array if they are all arrays, else a list."""
    if all(isinstance(p, np.ndarray) for p in parts):
        return np.concatenate(parts)
    return list(itertools.chain.from_iterable(parts))


class JsonlWriter:
    """Appends one JSON object per line; the file appears under its name on `close`."""

    def __init__(self, path: Path) -> None:
        self.path = path
        with writing(path):
            fd, self._tmp = private_tmp(path)
        self._stream: TextIO | None = os.fdopen(fd, "w", encoding="utf-8")
        self.count = 0

    def write(self, record: Mapping[str, Any]) -> None:
        """Append one record."""
        assert self._stream is not None, "writer is closed"
        with writing(self.path):
            self._stream.write(json.dumps(_jsonable(record), separators=(",", ":")) + "\n")
        self.count += 1

    def close(self) -> None:
        """Flush and give the file its final name (idempotent); if that fails, the
        temporary file is removed."""
        if self._stream is not None:
            stream, self._stream = self._stream, None
            with writing(self.path, self._tmp):
                stream.close()
                finish(self._tmp, self.path)


class ColumnWriter:
    """Buffers rows of a fixed schema and writes them to Parquet in row groups.

    Rows are kept as they come (one list append in the hot loop), turned into columns and
    handed to Arrow every `row_group_rows` rows; the file appears under its name on `close`.
    A writer fed with columns instead (`extend_columns`: numpy arrays or sequences, many
    rows at a time) keeps them as they come and joins them once per row group; it writes
    the same file as one fed the same rows one by one.
    """

    def __init__(self, path: Path, schema: pa.Schema, row_group_rows: int = 65_536) -> None:
        self.path = path
        self.schema = schema
        with writing(path):
            fd, self._tmp = private_tmp(path)
        self._file = os.fdopen(fd, "wb")
        self._writer: pq.ParquetWriter | None = pq.ParquetWriter(
            self._file, schema, compression="zstd")
        self._rows: list[Sequence[Any]] = []
        self._chunks: list[Sequence[Sequence[Any] | np.ndarray]] = []
        self._chunk_rows = 0
        self._width = len(schema.names)
        self._row_group_rows = row_group_rows
        self.rows = 0

    def append(self, row: Sequence[Any]) -> None:
        """Append one row, values in schema order."""
        if self._chunks:
            raise ValueError(f"{self.path.name}: rows after columns")
        self._rows.append(row)
        self.rows += 1
        if len(self._rows) >= self._row_group_rows:
            self._flush()

    def extend_columns(self, columns: Sequence[Sequence[Any] | np.ndarray]) -> None:
        """Append rows given as columns in schema order, all of one length (numpy arrays,
        or sequences of values)."""
        if self._rows:
            raise ValueError(f"{self.path.name}: columns after rows")
        lengths = {len(c) for c in columns}
        if len(columns) != self._width or len(lengths) > 1:
            raise ValueError(f"{self.path.name}: {len(columns)} columns of lengths "
                             f"{sorted(lengths)} for {self._width} columns of one length")
        n = lengths.pop() if lengths else 0
        if n == 0:
            return
        self._chunks.append(columns)
        self._chunk_rows += n
        self.rows += n
        while self._chunk_rows >= self._row_group_rows:
            self._flush_columns(self._row_group_rows)

    def _flush_columns(self, rows: int) -> None:
        """Write the first `rows` buffered rows of the columns as one row group."""
        joined = [_joined([chunk[j] for chunk in self._chunks]) for j in range(self._width)]
        rest = self._chunk_rows - rows
        self._chunks = [[col[rows:] for col in joined]] if rest else []
        self._chunk_rows = rest
        self._write([col[:rows] for col in joined])

    def _write(self, columns: Sequence[Sequence[Any] | np.ndarray]) -> None:
        assert self._writer is not None
        table = pa.Table.from_arrays(
            [pa.array(col, type=field.type) for col, field in zip(columns, self.schema,
                                                                   strict=True)],
            schema=self.schema)
        with writing(self.path):
            self._writer.write_table(table)

    def _flush(self) -> None:
        if self._chunk_rows and self._writer is not None:
            self._flush_columns(self._chunk_rows)
        if not self._rows or self._writer is None:
            return
        rows, self._rows = self._rows, []
        bad = next((r for r in rows if len(r) != self._width), None)
        if bad is not None:
            raise ValueError(f"{self.path.name}: a row of {len(bad)} values for "
                             f"{self._width} columns")
        self._write(list(zip(*rows, strict=True)))

    def close(self) -> None:
        """Write what is buffered and give the file its final name (idempotent); if that
        fails, the temporary file is removed."""
        if self._writer is None:
            return
        with writing(self.path, self._tmp):
            try:
                self._flush()
                self._writer.close()
            finally:
                self._writer = None
                self._file.close()
            finish(self._tmp, self.path)
