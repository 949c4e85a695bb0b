"""Paths handed to SUMO (never split at a comma) and output directories (refused in one line)."""

import tempfile
from pathlib import Path

import pytest

from cosim.errors import InputError, RunError
from cosim.paths import check_output_dir, is_sumo_safe, private_directory, sumo_safe_path


@pytest.mark.parametrize(("path", "safe"), [
    ("/runs/demo-s1/sumo.log", True),
    ("/runs/duration_s=120+cybercars.all.anticollision.enabled=true/seed-1", True),
    ("/runs/a,b/demand/cars.rou.xml", False),
    ("/runs/a b/x.xml", False),
    ("/runs/x.xml ", False),
    ("/runs/été/x.xml", False),
    ("/runs/a;b/x.xml", False),
])
def test_what_sumo_takes_as_one_path(path: str, safe: bool) -> None:
    assert is_sumo_safe(path) is safe


def test_an_unsafe_path_is_handed_over_as_a_link_to_the_same_file(tmp_path: Path) -> None:
    target = tmp_path / "a,b c" / "cars.rou.xml"
    target.parent.mkdir()
    target.write_text("<routes/>\n")
    with private_directory("cosim-test-") as work:
        link = sumo_safe_path(target, work, "routes-0-cars, 1.rou.xml")
        assert link == work / "routes-0-cars__1.rou.xml"
        assert is_sumo_safe(link)
        assert link.read_text() == "<routes/>\n"
        assert link.resolve() == target.resolve()
        # an output (SUMO's log) is written at its real place through the link
        log = sumo_safe_path(target.parent / "sumo.log", work, "sumo.log")
        log.write_text("written by SUMO\n")
        assert (target.parent / "sumo.log").read_text() == "written by SUMO\n"
        plain = Path("/data/plain.rou.xml")
        assert sumo_safe_path(plain, work, "x") == plain  # no link needed
        assert not (work / "x").exists()
    assert not work.exists()


def test_a_temporary_directory_sumo_would_split_is_refused(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    bad = tmp_path / "tmp,dir"
    bad.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(bad))
    with pytest.raises(RunError, match="set TMPDIR to a plain path"), \
            private_directory("cosim-test-"):
        pass


def test_output_directories(tmp_path: Path) -> None:
    assert check_output_dir(tmp_path / "a,b c" / "run", "--out") == tmp_path / "a,b c" / "run"
    (tmp_path / "file").write_text("")
    for bad, expected in ((tmp_path / "x\ny", "control characters"),
                          (tmp_path / "x\ty", "control characters"),
                          (tmp_path / "file", "is a file, not a directory"),
                          (tmp_path / "file" / "run", "is a file, not a directory"),
                          (tmp_path / "x\udcff", "not valid UTF-8")):
        with pytest.raises(InputError) as info:
            check_output_dir(bad, "--out")
        line = info.value.one_line()
        assert line.startswith("--out: ") and expected in line and "\n" not in line
