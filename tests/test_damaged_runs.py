"""`cosim report`, `cosim replay` and `load_result` on a damaged run directory: one line,
exit 2, naming the file; never a traceback."""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path

import pytest

import cosim
from cosim.cli import EXIT_BAD_INPUT, main
from cosim.errors import InputError


@pytest.fixture
def run_dir(finished_run: Path) -> Path:
    return finished_run


def _truncate(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _replace(text: str) -> Callable[[Path], None]:
    return lambda path: path.write_text(text)


def _break_a_line(path: Path) -> None:
    lines = path.read_text().splitlines(keepends=True)
    lines[1] = lines[1][: len(lines[1]) // 2] + "\n"
    path.write_text("".join(lines))


DAMAGES = {
    "summary-is-a-list": ("summary.json", _replace("[]\n"), "summary.json: damaged: not a "
                                                           "JSON object"),
    "summary-truncated": ("summary.json", _truncate, "summary.json: damaged: "),
    "summary-without-its-keys": ("summary.json", _replace('{"complete": true}\n'),
                                 "damaged run records"),
    "events-line-broken": ("events.jsonl", _break_a_line, "events.jsonl:2: damaged: "),
    "trajectories-truncated": ("trajectories.parquet", _truncate,
                               "trajectories.parquet: damaged: "),
    "scenario-without-cybercars": ("scenario.json", _replace('{"name": "x"}\n'),
                                   "damaged run records"),
}


def _damaged(run_dir: Path, tmp_path: Path, case: str) -> tuple[Path, str]:
    """A copy of the run with one file damaged: (the copy, the message expected)."""
    name, damage, expected = DAMAGES[case]
    copy = tmp_path / "run"
    shutil.copytree(run_dir, copy)
    damage(copy / name)
    return copy, expected


def _refused(capsys: pytest.CaptureFixture[str], *args: str) -> str:
    """`cosim ARGS` (in this process): exit 2 with one line on stderr, which it returns."""
    code = main(list(args))
    out, err = capsys.readouterr()
    assert code == EXIT_BAD_INPUT, out + err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err


# the report does not read scenario.json, and shows what a summary has (saying what it
# lacks)
@pytest.mark.parametrize("case", ["summary-is-a-list", "summary-truncated",
                                  "events-line-broken", "trajectories-truncated"])
def test_report_refuses_a_damaged_run_in_one_line(run_dir: Path, tmp_path: Path, case: str,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    directory, expected = _damaged(run_dir, tmp_path, case)
    assert expected in _refused(capsys, "report", str(directory))
    assert not (directory / "report.html").exists()


# the replay does not read events.jsonl; a summary without its keys lists no cybercar
@pytest.mark.parametrize("case", ["summary-is-a-list", "summary-truncated",
                                  "trajectories-truncated", "scenario-without-cybercars"])
def test_replay_refuses_a_damaged_run_in_one_line(run_dir: Path, tmp_path: Path, case: str,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    directory, expected = _damaged(run_dir, tmp_path, case)
    assert expected in _refused(capsys, "replay", str(directory), "--out",
                                str(directory / "film.gif"), "--end", "4")
    assert not list(directory.glob("*film*"))


@pytest.mark.parametrize("case", ["summary-is-a-list", "summary-truncated",
                                  "summary-without-its-keys"])
def test_load_result_names_the_damaged_file(run_dir: Path, tmp_path: Path,
                                            case: str) -> None:
    directory, expected = _damaged(run_dir, tmp_path, case)
    with pytest.raises(InputError, match=expected.replace(".", r"\.")):
        cosim.load_result(directory)
