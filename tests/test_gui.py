"""`cosim run --gui`: the same co-simulation in sumo-gui, with what the cybercars believe
drawn on it; on a virtual screen (Debian's xvfb), with a screenshot."""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from cosim import cli
from cosim.colours import cybercar_colour, rgba
from cosim.world.live_view import BELIEF_COLOUR, covariance_ellipse, legend_entries
from tests.conftest import CROSSING, LOOP, write_tiny_scenario
from tests.stepping import start_run, wait_until_stepping

XVFB = shutil.which("Xvfb")


def scenario(directory: Path) -> Path:
    return write_tiny_scenario(directory, duration_s=20, seed=5,
                               demand="pedestrians_per_hour: 600",
                               cybercars=(("cc0", CROSSING, 1), ("cc1", LOOP, 2)))


@pytest.fixture
def display() -> Iterator[str]:
    if XVFB is None:
        pytest.skip("needs Debian's xvfb (apt install xvfb)")
    server = subprocess.Popen([XVFB, "-displayfd", "1", "-screen", "0", "1600x1200x24",
                               "-nolisten", "tcp"], stdout=subprocess.PIPE,
                              stderr=subprocess.DEVNULL)
    assert server.stdout is not None
    number = server.stdout.readline().decode().strip()
    try:
        yield f":{number}"
    finally:
        server.terminate()
        server.wait(timeout=10)


def test_the_live_view_draws_the_beliefs_and_follows_the_cybercar(
        display: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capfd: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("DISPLAY", display)
    shot = tmp_path / "view.png"
    path = scenario(tmp_path)
    assert cli.main(["run", str(path), "--out", str(tmp_path / "run"), "--quiet", "--gui",
                     "--follow", "cc1", "--screenshot", str(shot), "--window", "1000x700"]) == 0
    out, err = capfd.readouterr()
    assert "Retrying" not in out + err and "Could not connect" not in out + err
    summary = (tmp_path / "run" / "summary.json").read_text()
    assert '"complete": true' in summary
    from matplotlib.image import imread

    pixels = (imread(shot)[..., :3] * 255).round().astype(int)
    assert pixels.shape[:2] == (700, 1000)  # the window's size, as asked
    # the estimated footprint (cyan) is drawn at the middle of the view: the view follows
    cyan = np.all(np.abs(pixels - np.array(BELIEF_COLOUR[:3])) < 30, axis=2)
    rows, cols = np.nonzero(cyan)
    assert len(rows) > 20
    h, w = cyan.shape
    assert abs(rows.mean() - h / 2) < 0.2 * h and abs(cols.mean() - w / 2) < 0.2 * w
    # the legend in the top left corner, each entry's swatch in the colour it names
    entries = legend_entries(["cc0", "cc1"])
    for k, (_, colour) in enumerate(entries):
        top = 4 + 6 + k * 16
        swatch = pixels[top + 4:top + 11, 4 + 6 + 2:4 + 6 + 9]
        assert np.all(np.abs(swatch - np.array(colour[:3])) <= 1), entries[k]
    # cc1, followed at the middle of the view, in its colour on the maps (orange)
    orange = np.all(np.abs(pixels - np.array(rgba(cybercar_colour(1))[:3])) < 40, axis=2)
    orange[:4 + 12 + 16 * len(entries), :300] = False  # not the legend's swatch
    assert orange.sum() > 20
    # and the same run without the view gives the same trajectories
    assert cli.main(["run", str(path), "--out", str(tmp_path / "plain"), "--quiet"]) == 0
    import pyarrow.parquet as pq

    with_gui = pq.read_table(tmp_path / "run" / "trajectories.parquet")
    plain = pq.read_table(tmp_path / "plain" / "trajectories.parquet")
    assert with_gui.num_rows == plain.num_rows
    assert np.allclose(with_gui["x"].to_numpy(), plain["x"].to_numpy(), atol=1e-6)


def test_a_screenshot_in_another_format_is_left_as_sumo_gui_writes_it(
        display: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("DISPLAY", display)
    shot = tmp_path / "view.svg"
    assert cli.main(["run", str(scenario(tmp_path)), "--out", str(tmp_path / "run"),
                     "--quiet", "--gui", "--duration", "3", "--screenshot", str(shot)]) == 0
    assert '"complete": true' in (tmp_path / "run" / "summary.json").read_text()
    assert shot.read_bytes().lstrip()[:5] in (b"<?xml", b"<svg ")  # no PNG legend on it


def test_without_a_display_it_says_so_in_one_line(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    path = scenario(tmp_path)
    assert cli.main(["run", str(path), "--out", str(tmp_path / "run"), "--gui"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no display to open sumo-gui on" in err[0]
    assert not (tmp_path / "run").exists()
    assert cli.main(["run", str(path), "--screenshot", str(tmp_path / "x.png")]) == 2
    assert "--screenshot needs --gui" in capsys.readouterr().err
    assert cli.main(["run", str(path), "--window", "800x600"]) == 2
    assert "--window needs --gui" in capsys.readouterr().err
    assert cli.main(["run", str(path), "--gui", "--window", "800 by 600"]) == 2
    assert "expected WIDTHxHEIGHT in pixels" in capsys.readouterr().err


def test_the_covariance_ellipse_has_the_3_sigma_axes() -> None:
    cov = np.array([[0.04, 0.0], [0.0, 0.01]])  # 0.2 m along x, 0.1 m along y
    points = np.array(covariance_ellipse(10.0, 5.0, cov))
    assert np.abs(points[:, 0] - 10.0).max() == pytest.approx(0.6)
    assert np.abs(points[:, 1] - 5.0).max() == pytest.approx(0.3, abs=0.01)
    rotated = np.array([[0.025, 0.015], [0.015, 0.025]])  # axes along the diagonals
    p = np.array(covariance_ellipse(0.0, 0.0, rotated))
    r = np.hypot(p[:, 0], p[:, 1])
    assert r.max() == pytest.approx(3.0 * np.sqrt(0.04), abs=1e-3)
    assert r.min() == pytest.approx(3.0 * np.sqrt(0.01), abs=0.01)


def sumo_gui(directory: Path) -> list[int]:
    """The sumo-gui processes whose command line names `directory`."""
    pids = []
    for entry in Path("/proc").iterdir():
        try:
            command = (entry / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if command and command[0].endswith(b"sumo-gui") and str(directory).encode() in (
                b" ".join(command)):
            pids.append(int(entry.name))
    return pids


def test_closing_sumo_gui_stops_the_run_like_ctrl_c(display: str, tmp_path: Path) -> None:
    import json
    import signal

    path = scenario(tmp_path)
    path.write_text(path.read_text().replace("duration_s: 20", "duration_s: 600"))
    process = start_run(path, "--out", str(tmp_path / "run"), "--gui",
                        env={"DISPLAY": display})
    try:
        wait_until_stepping(process)
        windows = sumo_gui(tmp_path)
        assert windows, "no sumo-gui of this run"
        for pid in windows:  # closed as the window manager would: the process ends
            os.kill(pid, signal.SIGTERM)
        _, err = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    assert process.returncode == 130, err
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["complete"] is False
    assert summary["reason"].startswith("interrupted by closing the sumo-gui window at t = ")
    assert 0.0 < summary["sim_time_s"] < 600.0
