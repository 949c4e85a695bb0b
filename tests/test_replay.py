"""`cosim replay`: a run animated from its records, GIF or MP4, without SUMO."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cosim import cli
from cosim.results.network_map import network_polygons, recorded_network
from cosim.results.replay import ReplayOptions, Scene, read_run, replay
from cosim.scenario import load_scenario
from cosim.simulation import run_scenario
from tests.conftest import CROSSING, LOOP, colour_shares, write_tiny_scenario


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    directory = tmp_path_factory.mktemp("replay")
    path = write_tiny_scenario(
        directory, seed=4, demand="pedestrians_per_hour: 1200, vehicles_per_hour: 300",
        cybercars=(("cc0", LOOP, 2), ("cc1", CROSSING, 3)))
    run_scenario(load_scenario(path), directory / "run", source=path)
    return directory / "run"


def test_a_film_of_too_many_frames_is_refused_before_a_frame_is_drawn(run_dir: Path
                                                                       ) -> None:
    """20 s at 0.01 simulated seconds per second of video and 120 frames/s would be
    240,000 frames (the whole of a long run at the slowest speed, a film of hours)."""
    from cosim.errors import InputError

    with pytest.raises(InputError, match=r"2\.4e\+05 frames .* more than 100,000"):
        replay(run_dir, run_dir / "slow.gif", ReplayOptions(start_s=0.0, end_s=20.0,
                                                            speed=0.01, fps=120))
    assert not list(run_dir.glob("slow*")) and not list(run_dir.glob(".slow*"))


def test_a_gif_has_a_frame_per_step_of_the_window(run_dir: Path) -> None:
    from PIL import Image

    out = replay(run_dir, run_dir / "run.gif", ReplayOptions(start_s=10.0, end_s=20.0,
                                                             speed=5.0, fps=10))
    assert not list(run_dir.glob("*.tmp.*"))
    with Image.open(out) as gif:
        assert gif.n_frames == 21  # 10 s at 5 simulated seconds per second, 10 fps
        assert gif.size == (860, 720)
        frames = []
        for k in (0, 20):
            gif.seek(k)
            frames.append(np.asarray(gif.convert("RGB"), dtype=np.int16))
    # the view follows the cybercar: 40 m further on, 2 % of the pixels differ
    assert np.abs(frames[0] - frames[1]).mean() > 0.5


def test_an_mp4_is_encoded_with_the_bundled_ffmpeg(run_dir: Path) -> None:
    import imageio_ffmpeg

    out = replay(run_dir, run_dir / "run.mp4", ReplayOptions(start_s=5.0, end_s=15.0,
                                                             speed=10.0, fps=10))
    assert out.read_bytes()[4:8] == b"ftyp"
    frames, seconds = imageio_ffmpeg.count_frames_and_secs(str(out))
    assert frames == 11 and seconds == pytest.approx(1.1, abs=0.05)


def test_frames_show_the_bodies_the_beliefs_and_the_scanner(run_dir: Path) -> None:
    summary, cars, neighbours, paths, poles = read_run(run_dir)
    scene = Scene(summary, cars, cars[0], neighbours, paths, poles, ReplayOptions())
    reflective = people = 0
    for t in np.arange(5.0, 30.0, 0.5):
        scene.draw(float(t))
        car = cars[0]
        k = car.at(float(t))
        body = scene.bodies["cc0"].get_xy()[:4]
        # the footprint is drawn round the true pose: its centre lies ahead of M
        centre = body.mean(axis=0)
        assert np.hypot(*(centre - (car.x[k], car.y[k]))) == pytest.approx(
            0.5 * car.spec.vehicle.length_m - car.spec.vehicle.rear_overhang_m, abs=1e-6)
        reflective += len(scene.reflective.get_segments())
        assert scene.people is not None
        people += len(scene.people.get_paths())
    assert reflective > 20  # the poles of the loop, seen at 10 Hz
    assert people > 0


def test_bad_requests_are_refused_in_one_line(
        run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cases = [
        (["replay", str(run_dir), "--out", str(tmp_path / "run.avi")], "expected .gif or .mp4"),
        (["replay", str(run_dir), "--out", str(tmp_path / "a.gif"), "--cybercar", "cc9"],
         "no cybercar 'cc9' in this run (it has cc0, cc1)"),
        (["replay", str(run_dir), "--out", str(tmp_path / "a.gif"), "--start", "50",
          "--end", "40"], "nothing to animate"),
        (["replay", str(tmp_path), "--out", str(tmp_path / "a.gif")],
         "not a run directory"),
    ]
    for argv, expected in cases:
        assert cli.main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and expected in err[0], err
    assert not list(tmp_path.glob("*.gif"))


def test_the_whole_map_frames_the_whole_network_with_its_streets(run_dir: Path,
                                                                 tmp_path: Path) -> None:
    network = recorded_network(run_dir)
    assert network is not None and network.path.name == "tiny.net.xml"
    summary, cars, neighbours, paths, poles = read_run(run_dir)
    scene = Scene(summary, cars, cars[0], neighbours, paths, poles, ReplayOptions(view_m=0.0),
                  network)
    scene.draw(10.0)
    xmin, ymin, xmax, ymax = network_polygons(network).bounds
    (x0, x1), (y0, y1) = scene.ax.get_xlim(), scene.ax.get_ylim()
    # every lane, sidewalk included, is in view, and no more than 10 m of margin round it
    assert x0 <= xmin and x1 >= xmax and y0 <= ymin and y1 >= ymax
    assert xmin - x0 <= 10.0 + 1e-9 and y1 - ymax <= 10.0 + 1e-9
    # the tracks alone cover far less than the network: the loop and one crossing
    tracks_x = np.concatenate([c.x for c in cars])
    assert tracks_x.max() - tracks_x.min() < 0.8 * (xmax - xmin)
    legend = [t.get_text() for t in scene.ax.get_legend().get_texts()]
    assert {"cc0", "cc1", "pedestrians", "vehicles"} <= set(legend)
    # a run directory whose network is gone is still animated, without streets
    moved = tmp_path / "moved"
    moved.mkdir()
    for f in run_dir.iterdir():
        if f.is_file():
            (moved / f.name).write_bytes(f.read_bytes())
    text = (moved / "scenario.json").read_text()
    (moved / "scenario.json").write_text(text.replace(str(network.path),
                                                      str(tmp_path / "gone.net.xml")))
    assert recorded_network(moved) is None
    out = replay(moved, moved / "a.gif", ReplayOptions(start_s=10.0, end_s=11.0, view_m=0.0))
    assert out.is_file()


def test_the_run_map_shows_the_streets_and_each_cybercar_in_its_colour(run_dir: Path) -> None:
    from cosim.results.network_map import BACKGROUND, LANE_COLOURS

    share = colour_shares(run_dir / "map.png")
    # the town between the streets, the roads, the sidewalks and the pedestrian zone
    assert share.get(BACKGROUND, 0.0) > 0.2
    assert share.get(LANE_COLOURS["lane"], 0.0) > 0.01
    assert share.get(LANE_COLOURS["sidewalk"], 0.0) > 0.01
    assert share.get(LANE_COLOURS["shared_lane"], 0.0) > 0.001
    # the two cybercars' tracks in matplotlib's first two colours
    assert share.get("#1f77b4", 0.0) > 5e-5 and share.get("#ff7f0e", 0.0) > 5e-5


def test_a_clip_of_ten_seconds_round_an_incident(run_dir: Path, tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    from PIL import Image

    out = tmp_path / "incident.gif"
    assert cli.main(["replay", str(run_dir), "--at", "12", "--fps", "2", "--out",
                     str(out)]) == 0
    with Image.open(out) as gif:
        assert gif.n_frames == 21  # 7 s to 17 s in real time, 2 frames a second
    # near the start, the clip begins at 0
    assert cli.main(["replay", str(run_dir), "--at", "2", "--fps", "1", "--speed", "2",
                     "--out", str(out)]) == 0
    with Image.open(out) as gif:
        assert gif.n_frames == 4  # 0 s to 7 s at 2 simulated seconds a second: 0, 2, 4, 6
    capsys.readouterr()
    assert cli.main(["replay", str(run_dir), "--at", "12", "--start", "5", "--out",
                     str(out)]) == 2
    assert "--at gives the clip's window" in capsys.readouterr().err
