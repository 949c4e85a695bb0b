"""The casters agree: the compiled fan and near-ray casters give the reference's answers."""

import math

import numpy as np
import pytest

from cosim.world.raycast import (
    NO_HIT,
    Scene,
    cast,
    cast_fan,
    cast_fan_at,
    cast_near,
    cast_near_at,
)


def random_scene(rng: np.random.Generator) -> Scene:
    c, s = int(rng.integers(0, 40)), int(rng.integers(0, 30))
    return Scene(rng.uniform(-25, 25, c), rng.uniform(-25, 25, c), rng.uniform(0.01, 1.5, c),
                 np.arange(c), rng.uniform(-25, 25, s), rng.uniform(-25, 25, s),
                 rng.uniform(-25, 25, s), rng.uniform(-25, 25, s), c + np.arange(s) // 4)


@pytest.mark.parametrize("seed", range(6))
def test_the_fan_caster_gives_the_references_ranges_to_the_last_bit(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(100):
        scene = random_scene(rng)
        ox, oy = rng.uniform(-3, 3, 2)
        first = rng.uniform(-10, 10)
        step = math.radians(float(rng.choice([0.25, 0.5, 1.0, 7.0])))
        count = int(rng.integers(1, int(2 * math.pi / step) + 3))  # up to a full turn
        angles = first + step * np.arange(count)
        ref_r, ref_o = cast(ox, oy, angles, scene, 20.0)
        r, o = cast_fan(ox, oy, first, step, np.cos(angles), np.sin(angles), scene, 20.0)
        assert np.array_equal(r, ref_r, equal_nan=True)
        assert np.array_equal(o, ref_o)


@pytest.mark.parametrize("seed", range(3))
def test_the_scanner_s_fan_from_its_heading_gives_the_reference_s_ranges(seed: int) -> None:
    """`cast_fan_at` (the angles and directions made in the compiled call) casts the same
    beams as the reference, to the last bit, empty scenes included."""
    rng = np.random.default_rng(50 + seed)
    for k in range(100):
        scene = random_scene(rng) if k % 10 else random_scene(np.random.default_rng(0))
        ox, oy = rng.uniform(-3, 3, 2)
        heading = rng.uniform(-10, 10)
        step = math.radians(float(rng.choice([0.25, 0.5, 1.0])))
        count = int(rng.integers(1, min(722, int(2 * math.pi / step) + 2)))  # a full turn
        bearings = -0.5 * step * (count - 1) + step * np.arange(count, dtype=np.float64)
        ref_r, ref_o = cast(ox, oy, heading + bearings, scene, 20.0)
        r, o = cast_fan_at(ox, oy, heading, bearings, step, scene, 20.0)
        assert np.array_equal(r, ref_r, equal_nan=True)
        assert np.array_equal(o, ref_o)


@pytest.mark.parametrize("seed", range(3))
def test_rays_fixed_to_a_body_are_placed_and_cast_as_with_numpy(seed: int) -> None:
    """`cast_near_at` (the rays placed in the net frame in the compiled call) gives what
    placing them with numpy and casting them with `cast_near` gives, to the last bit."""
    rng = np.random.default_rng(200 + seed)
    hits = 0
    for k in range(100):
        scene = random_scene(rng) if k % 10 else random_scene(np.random.default_rng(0))
        n = int(rng.integers(1, 90))
        rx, ry = rng.uniform(-1.5, 1.5, n), rng.uniform(-1, 1, n)
        ra = rng.uniform(-math.pi, math.pi, n)
        x, y = rng.uniform(-5, 5, 2)
        heading = rng.uniform(-10, 10)
        c, s = math.cos(heading), math.sin(heading)
        ref_r, ref_o = cast_near(x, y, 6.0, x + c * rx - s * ry, y + s * rx + c * ry,
                                 heading + ra, scene, 4.0)
        r, o = cast_near_at(x, y, heading, 6.0, rx, ry, ra, scene, 4.0)
        assert np.array_equal(r, ref_r, equal_nan=True)
        assert np.array_equal(o, ref_o)
        hits += int(np.isfinite(r).sum())
    assert hits > 100  # the rays met something, often


@pytest.mark.parametrize("seed", range(3))
def test_the_near_caster_gives_the_references_ranges(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    for _ in range(100):
        scene = random_scene(rng)
        n = int(rng.integers(1, 90))
        ox, oy = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
        angles = rng.uniform(-math.pi, math.pi, n)
        # everything that can echo within 4 m of rays starting within 1.5 m of the centre
        ref_r, ref_o = cast(ox, oy, angles, scene, 4.0)
        r, o = cast_near(0.0, 0.0, 6.0, ox, oy, angles, scene, 4.0)
        assert np.array_equal(r, ref_r, equal_nan=True)
        assert np.array_equal(o, ref_o)


def test_a_pole_between_two_beams_is_missed_by_both_casters() -> None:
    # 5 cm pole 20 m ahead, exactly between two 0.25 deg beams (8.7 cm apart there)
    step = math.radians(0.25)
    half = 0.5 * step
    scene = Scene(np.array([20.0]), np.array([0.0]), np.array([0.025]), np.array([0]),
                  *(np.zeros(0),) * 4, np.zeros(0, dtype=np.int64))
    angles = np.array([-half, half])
    r, o = cast_fan(0.0, 0.0, -half, step, np.cos(angles), np.sin(angles), scene, 30.0)
    assert np.isnan(r).all() and (o == NO_HIT).all()
    r2, _ = cast(0.0, 0.0, angles, scene, 30.0)
    assert np.isnan(r2).all()
