"""The output writers: a failed write (a full disk) names the file it was writing and
leaves neither a temporary file nor a finished-looking output behind."""

import errno
import math
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest

from cosim.results.writer import ColumnWriter, JsonlWriter, close_all, write_text, writing

DISK_FULL = OSError(errno.ENOSPC, "No space left on device")
"""What a write on a full disk raises (Arrow's own errors name no file at all)."""


def test_an_error_while_writing_names_the_final_file_and_removes_the_temporary(
        tmp_path: Path) -> None:
    page = tmp_path / "report.html"
    tmp = tmp_path / ".report.html.x.tmp"
    tmp.write_text("half a page")
    with pytest.raises(OSError, match="No space left on device") as raised, writing(page, tmp):
        raise DISK_FULL
    assert (raised.value.errno, raised.value.filename) == (errno.ENOSPC, str(page))
    assert str(raised.value) == f"[Errno 28] No space left on device: '{page}'"
    assert list(tmp_path.iterdir()) == []


def test_a_writer_that_cannot_finish_leaves_nothing_and_the_others_still_close(
        tmp_path: Path) -> None:
    events = JsonlWriter(tmp_path / "events.jsonl")
    events.write({"type": "departure", "t": 1.0})
    table = ColumnWriter(tmp_path / "trajectories.parquet", pa.schema([("t", pa.float64())]))
    table.append((0.5,))
    (tmp_path / "blocker").mkdir()
    table.path = tmp_path / "blocker"  # its final name is taken by a directory
    with pytest.raises(IsADirectoryError) as raised:
        close_all(table, events)
    assert raised.value.filename == str(tmp_path / "blocker")
    # the events were still written out whole; the table left no temporary file
    assert (tmp_path / "events.jsonl").read_text() == '{"type":"departure","t":1.0}\n'
    assert sorted(p.name for p in tmp_path.iterdir()) == ["blocker", "events.jsonl"]


def test_a_text_output_appears_whole_under_its_name(tmp_path: Path) -> None:
    write_text(tmp_path / "summary.md", "# Sweep\n")
    assert [p.name for p in tmp_path.iterdir()] == ["summary.md"]
    assert (tmp_path / "summary.md").read_text() == "# Sweep\n"


def one_by_one(path: Path, schema: pa.Schema, rows: list[tuple[object, ...]]) -> None:
    """The reference file: `rows` appended one at a time, in row groups of 64."""
    writer = ColumnWriter(path, schema, row_group_rows=64)
    for row in rows:
        writer.append(row)
    writer.close()


def test_rows_appended_as_columns_make_the_same_file_as_rows_appended_one_by_one(
        tmp_path: Path) -> None:
    """`extend_columns` (numpy arrays and sequences, many rows at a time) cuts the same row
    groups and writes the same bytes as `append`; mixing rows and columns is refused."""
    schema = pa.schema([("t", pa.float64()), ("id", pa.string()), ("x", pa.float64())])
    rows = [(0.1 * k, f"p{k % 7}", math.sin(k)) for k in range(1000)]
    one_by_one(tmp_path / "one.parquet", schema, rows)
    cols = ColumnWriter(tmp_path / "cols.parquet", schema, row_group_rows=64)
    start = 0
    for size in [0, 1, 63, 64, 65, 200, 7] * 2:  # 800 rows, the last 200 as lists
        part = rows[start:start + size]
        cols.extend_columns((np.array([r[0] for r in part]), tuple(r[1] for r in part),
                             np.array([r[2] for r in part])))
        start += size
    cols.extend_columns(tuple(list(c) for c in zip(*rows[start:], strict=True)))
    with pytest.raises(ValueError, match="rows after columns"):
        cols.append(rows[0])
    with pytest.raises(ValueError, match="3 columns of lengths"):
        cols.extend_columns((np.zeros(2), ("a",), np.zeros(2)))
    cols.close()
    assert cols.rows == 1000
    assert (tmp_path / "cols.parquet").read_bytes() == (tmp_path / "one.parquet").read_bytes()
