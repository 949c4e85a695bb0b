"""Odd command lines and damaged run directories: whatever is given, the commands end with
0 or 2 and one line, never a traceback nor an unbounded allocation.

- Every number option of the commands that refuse or finish quickly is given a value drawn
  from the odd (negative, zero, huge, NaN, text, empty) and the plausible.
- A real run directory is damaged at random (a file truncated, a byte flipped, replaced by
  another JSON document, removed) and read back by `load_result` and `cosim report`.
"""

import os
import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import cosim
from cosim.cli import main
from cosim.errors import InputError
from tests.conftest import TINY_NET

EXAMPLES = int(os.environ.get("COSIM_MUTATIONS", "40"))
"""How many examples of each (COSIM_MUTATIONS: more, for a longer search)."""

NUMBERS = st.one_of(
    st.sampled_from(["-1", "0", "0.0", "1e308", "-1e308", "nan", "inf", "-inf", "1e-9",
                     "abc", "", "1,2", "--", "0x10", "99999999999999999999", "1_000"]),
    st.floats(allow_nan=False, allow_infinity=False, width=32).map(repr),
    st.integers(-10**6, 10**6).map(str))
"""Values for number options."""

COMMANDS = {
    "poles generate": (["poles", "generate", str(TINY_NET), "--out", "{tmp}/p.geojson"],
                       ["--spacing", "--offset", "--jitter", "--seed"]),
    "replay": (["replay", "{tmp}/no-run", "--out", "{tmp}/r.gif"],
               ["--speed", "--fps", "--view", "--start", "--end"]),
    "run": (["run", "{tmp}/missing.yaml", "--out", "{tmp}/run"],
            ["--duration", "--seed", "--delay"]),
    "sweep": (["sweep", "{tmp}/missing.yaml", "--out", "{tmp}/sweep"],
              ["--seeds", "--workers", "--duration"]),
    "import-osm": (["network", "import-osm", "{tmp}/missing.osm", "--out", "{tmp}/net"],
                   ["--spacing", "--seed"]),
}
"""Commands that, with any options, refuse at once or finish in a moment: (the command
line, its number options)."""


def _one_line_or_nothing(code: int, out: str, err: str) -> None:
    assert code in (0, 2), out + err
    assert "Traceback" not in err
    if code == 2:
        assert err.startswith("error: ") and err.count("\n") == 1, err


@settings(max_examples=EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_odd_numbers_on_the_command_line_are_refused_in_one_line(
        data: st.DataObject, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    command = data.draw(st.sampled_from(sorted(COMMANDS)), label="command")
    base, options = COMMANDS[command]
    argv = [part.format(tmp=tmp_path) for part in base]
    chosen = data.draw(st.lists(st.sampled_from(options), min_size=1, max_size=len(options),
                                unique=True), label="options")
    for option in chosen:
        argv += [f"{option}={data.draw(NUMBERS, label=option)}"]
    code = main(argv)
    out, err = capsys.readouterr()
    _one_line_or_nothing(code, out, err)


@pytest.fixture
def run_dir(finished_run: Path) -> Path:
    return finished_run


def _damage(path: Path, how: str, where: float) -> None:
    data = path.read_bytes()
    at = min(int(where * len(data)), max(len(data) - 1, 0))
    if how == "truncate":
        path.write_bytes(data[:at])
    elif how == "flip" and data:
        path.write_bytes(data[:at] + bytes([data[at] ^ 0xFF]) + data[at + 1:])
    elif how == "list":
        path.write_text("[]")
    elif how == "null":
        path.write_text("null")
    elif how == "remove":
        path.unlink()


@pytest.mark.slow
@settings(max_examples=EXAMPLES // 2, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_a_damaged_run_directory_is_reported_or_refused_in_one_line(
        data: st.DataObject, run_dir: Path, tmp_path_factory: pytest.TempPathFactory,
        capsys: pytest.CaptureFixture[str]) -> None:
    copy = tmp_path_factory.mktemp("damaged") / "run"
    shutil.copytree(run_dir, copy)
    files = sorted(p.name for p in copy.iterdir() if p.is_file() and p.suffix != ".png")
    name = data.draw(st.sampled_from(files), label="file")
    _damage(copy / name, data.draw(st.sampled_from(["truncate", "flip", "list", "null",
                                                    "remove"]), label="how"),
            data.draw(st.floats(0.0, 1.0), label="where"))
    error = ""
    try:
        result = cosim.load_result(copy)
        result.trajectories  # noqa: B018 (read on first use: reading is the test)
        result.events  # noqa: B018
    except InputError as exc:
        error = exc.one_line()
    assert "\n" not in error
    code = main(["report", str(copy), "--out", str(copy.parent / "page.html")])
    out, err = capsys.readouterr()
    _one_line_or_nothing(code, out, err)
