"""Odometric sensors (rear encoder, steering potentiometer) and the per-sensor seeding.

The `sensor_rng` tests live here too (the seeding helper has no module of its own).
Statistical tolerances are ~4 standard errors (fixed seeds, so deterministic): a standard
deviation from n samples has relative standard error 1/sqrt(2n), a mean sigma/sqrt(n).
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cosim.messages import EncoderReading, SteeringReading
from cosim.world.sensors import SENSOR_STREAMS, sensor_rng
from cosim.world.sensors.odometric import Encoder, SteeringPotentiometer

N_SIGMA = 4.0
COUNTS = 2048
RADIUS_M = 0.23
STEP_M = 2.0 * math.pi * RADIUS_M / COUNTS
"""Distance per count: 1.4451 m / 2048 = 0.7056 mm."""


# --- encoder -------------------------------------------------------------------------------

def test_encoder_counts_for_ten_metres() -> None:
    enc = Encoder(COUNTS, RADIUS_M)
    assert enc.read(0.0) == EncoderReading(0.0, 0)
    enc.advance(10.0)
    reading = enc.read(2.5)
    # 10 * 2048 / (2 pi 0.23) = 14171.71 -> 14171
    assert reading == EncoderReading(2.5, math.floor(10.0 * COUNTS / (2 * math.pi * RADIUS_M)))
    assert reading.count == 14171
    assert isinstance(reading.count, int)


def test_encoder_accumulates_small_advances() -> None:
    enc = Encoder(COUNTS, RADIUS_M)
    for _ in range(1000):
        enc.advance(0.01)
    assert enc.read(1.0).count == 14171
    enc.advance(0.0)
    assert enc.read(1.1).count == 14171


def test_encoder_quantisation_step() -> None:
    assert math.isclose(STEP_M, 7.0564e-4, rel_tol=1e-4)
    enc = Encoder(COUNTS, RADIUS_M)
    # a quarter of a step at a time, sampled mid-quarter to stay clear of the count edges
    enc.advance(STEP_M / 8)
    distance = STEP_M / 8
    for i in range(4 * 300):
        count = enc.read(0.0).count
        assert count == i // 4, (i, count)
        # converted back, the estimate is within one step below the truth
        assert distance - STEP_M < count * STEP_M <= distance
        enc.advance(STEP_M / 4)
        distance += STEP_M / 4


def test_encoder_one_count_per_step() -> None:
    enc = Encoder(COUNTS, RADIUS_M)
    enc.advance(0.5 * STEP_M)
    counts = []
    for _ in range(100):
        counts.append(enc.read(0.0).count)
        enc.advance(STEP_M)
    assert np.all(np.diff(counts) == 1)
    assert counts[0] == 0


@pytest.mark.parametrize("r_true_m", [0.235, 0.225])
def test_true_radius_error_is_an_odometry_scale_error(r_true_m: float) -> None:
    distance = 1000.0
    enc = Encoder(COUNTS, r_true_m)
    enc.advance(distance)
    count = enc.read(0.0).count
    nominal = Encoder(COUNTS, RADIUS_M)
    nominal.advance(distance)
    if r_true_m > RADIUS_M:
        assert count < nominal.read(0.0).count  # larger wheel: fewer counts per metre
    else:
        assert count > nominal.read(0.0).count
    estimate = count * 2.0 * math.pi * RADIUS_M / COUNTS  # software uses the nominal radius
    scale_error = estimate / distance - 1.0
    expected = RADIUS_M / r_true_m - 1.0  # -2.128 % for 0.235 m, +2.222 % for 0.225 m
    assert expected == pytest.approx(-0.02128 if r_true_m > RADIUS_M else 0.02222, abs=1e-5)
    # floor loses less than one count: < 0.7 mm over 1 km
    assert expected - STEP_M / distance < scale_error <= expected + 1e-12


# --- steering potentiometer ----------------------------------------------------------------

def test_steering_exact_without_noise_and_resolution() -> None:
    pot = SteeringPotentiometer(0.0123, 0.0, 0.0, np.random.default_rng(0))
    for angle in (-0.5, -0.01, 0.0, 0.2, 0.6):
        reading = pot.read(3.0, angle)
        assert reading == SteeringReading(3.0, angle + 0.0123)


@settings(max_examples=200, deadline=None)
@given(angle=st.floats(-0.7, 0.7), offset=st.floats(-0.05, 0.05),
       resolution=st.sampled_from([1e-4, math.radians(0.05), 0.001, 0.0037, 0.01]))
def test_steering_quantised_to_the_adc_step(angle: float, offset: float,
                                            resolution: float) -> None:
    pot = SteeringPotentiometer(offset, 0.0, resolution, np.random.default_rng(0))
    value = pot.read(0.0, angle).angle_rad
    k = value / resolution
    assert abs(k - round(k)) < 1e-6  # a whole number of ADC steps
    assert abs(value - (angle + offset)) <= resolution / 2 * (1 + 1e-9) + 1e-15


def test_steering_noise_std() -> None:
    noise = math.radians(0.1)
    offset = math.radians(0.5)
    angle = 0.3
    pot = SteeringPotentiometer(offset, noise, 0.0, np.random.default_rng(42))
    n = 20_000
    r = np.array([pot.read(k / 30.0, angle).angle_rad for k in range(n)])
    err = r - (angle + offset)
    # n = 20000: relative std error 0.5 %, tolerance 2 %
    assert abs(err.std(ddof=1) / noise - 1.0) < N_SIGMA / math.sqrt(2 * n)
    assert abs(err.mean()) < N_SIGMA * noise / math.sqrt(n)
    assert abs(np.corrcoef(err[:-1], err[1:])[0, 1]) < N_SIGMA / math.sqrt(n)


def test_steering_noise_then_quantisation() -> None:
    res = 0.001
    pot = SteeringPotentiometer(0.002, 0.003, res, np.random.default_rng(1))
    values = np.array([pot.read(0.0, 0.1).angle_rad for _ in range(5000)])
    k = values / res
    assert np.all(np.abs(k - np.round(k)) < 1e-6)
    # noise 3 steps wide: many distinct ADC codes, centred on 0.102 rad
    assert len(np.unique(np.round(k))) > 10
    sigma = math.sqrt(0.003**2 + res**2 / 12)  # noise plus quantisation
    assert abs(values.mean() - 0.102) < N_SIGMA * sigma / math.sqrt(values.size)


# --- sensor_rng ----------------------------------------------------------------------------

def _draws(seed: int, cybercar_id: str, sensor: str, n: int = 64) -> np.ndarray:
    return sensor_rng(seed, cybercar_id, sensor).standard_normal(n)


def test_sensor_rng_same_arguments_same_stream() -> None:
    assert np.array_equal(_draws(7, "cc1", "gps"), _draws(7, "cc1", "gps"))
    assert isinstance(sensor_rng(7, "cc1", "gps"), np.random.Generator)


@pytest.mark.parametrize(("seed", "cybercar_id", "sensor"), [
    (8, "cc1", "gps"),       # other seed
    (7, "cc2", "gps"),       # other cybercar
    (7, "cc1", "gyro"),      # other sensor
    (7, "CC1", "gps"),       # ids are case-sensitive
])
def test_sensor_rng_different_arguments_different_stream(seed: int, cybercar_id: str,
                                                         sensor: str) -> None:
    ref = _draws(7, "cc1", "gps")
    other = _draws(seed, cybercar_id, sensor)
    assert not np.any(ref == other)


def test_sensor_rng_all_sensor_kinds_distinct() -> None:
    streams = {s: _draws(3, "shuttle", s) for s in SENSOR_STREAMS}
    firsts = {float(d[0]) for d in streams.values()}
    assert len(firsts) == len(SENSOR_STREAMS)


def test_sensor_rng_independent_of_other_cybercars() -> None:
    alone = _draws(5, "cc2", "gps", n=1000)
    # a scenario with more cybercars, created (and drawn from) in a different order
    rngs = {(cid, s): sensor_rng(5, cid, s) for cid in ("cc3", "cc1", "cc2", "cc4")
            for s in SENSOR_STREAMS}
    for (cid, _), rng in rngs.items():
        if cid != "cc2":
            rng.standard_normal(500)
    crowded = sensor_rng(5, "cc2", "gps").standard_normal(1000)
    assert np.array_equal(alone, crowded)
    assert np.array_equal(alone, rngs["cc2", "gps"].standard_normal(1000))


def test_sensor_rng_streams_uncorrelated() -> None:
    n = 20_000
    a = _draws(1, "cc1", "gps", n)
    b = _draws(1, "cc2", "gps", n)
    c = _draws(1, "cc1", "gyro", n)
    d = _draws(2, "cc1", "gps", n)
    for other in (b, c, d):
        assert abs(np.corrcoef(a, other)[0, 1]) < N_SIGMA / math.sqrt(n)
