"""Writers that never leave a corrupt file looking complete.

Every output is written to ``NAME.tmp`` beside its final place and renamed over it only once
it is whole, so a run killed half-way leaves ``.tmp`` files and no finished-looking output.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, TextIO

import pyarrow as pa
import pyarrow.parquet as pq


def _tmp(path: Path) -> Path:
    return path.with_name(path.name + ".tmp")


def _finish(tmp: Path, path: Path) -> None:
    os.replace(tmp, path)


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
    tmp = _tmp(path)
    tmp.write_text(json.dumps(_jsonable(data), indent=2, sort_keys=False) + "\n",
                   encoding="utf-8")
    _finish(tmp, path)


def write_text(path: Path, text: str) -> None:
    """Write a text file atomically."""
    tmp = _tmp(path)
    tmp.write_text(text, encoding="utf-8")
    _finish(tmp, path)


def read_jsonl(path: Path) -> list[dict[str, Any]]:
    """The records of a JSON-lines file written by `JsonlWriter` (events.jsonl)."""
    with path.open(encoding="utf-8") as stream:
        return [json.loads(line) for line in stream]


class JsonlWriter:
    """Appends one JSON object per line; the file appears under its name on `close`."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._tmp = _tmp(path)
        self._stream: TextIO | None = self._tmp.open("w", encoding="utf-8")
        self.count = 0

    def write(self, record: Mapping[str, Any]) -> None:
        """Append one record."""
        assert self._stream is not None, "writer is closed"
        self._stream.write(json.dumps(_jsonable(record), separators=(",", ":")) + "\n")
        self.count += 1

    def close(self) -> None:
        """Flush and give the file its final name (idempotent)."""
        if self._stream is not None:
            self._stream.close()
            self._stream = None
            _finish(self._tmp, self.path)


class ColumnWriter:
    """Buffers rows of a fixed schema and writes them to Parquet in row groups.

    Rows are kept as they come (one list append in the hot loop), turned into columns and
    handed to Arrow every `row_group_rows` rows; the file appears under its name on `close`.
    """

    def __init__(self, path: Path, schema: pa.Schema, row_group_rows: int = 65_536) -> None:
        self.path = path
        self.schema = schema
        self._tmp = _tmp(path)
        self._writer: pq.ParquetWriter | None = pq.ParquetWriter(
            self._tmp, schema, compression="zstd")
        self._rows: list[Sequence[Any]] = []
        self._width = len(schema.names)
        self._row_group_rows = row_group_rows
        self.rows = 0

    def append(self, row: Sequence[Any]) -> None:
        """Append one row, values in schema order."""
        self._rows.append(row)
        self.rows += 1
        if len(self._rows) >= self._row_group_rows:
            self._flush()

    def _flush(self) -> None:
        if not self._rows or self._writer is None:
            return
        rows, self._rows = self._rows, []
        bad = next((r for r in rows if len(r) != self._width), None)
        if bad is not None:
            raise ValueError(f"{self.path.name}: a row of {len(bad)} values for "
                             f"{self._width} columns")
        columns = list(zip(*rows, strict=True))
        table = pa.Table.from_arrays(
            [pa.array(col, type=field.type) for col, field in zip(columns, self.schema,
                                                                   strict=True)],
            schema=self.schema)
        self._writer.write_table(table)

    def close(self) -> None:
        """Write what is buffered and give the file its final name (idempotent)."""
        if self._writer is not None:
            self._flush()
            self._writer.close()
            self._writer = None
            _finish(self._tmp, self.path)
