"""Localisation modes registered by name: cosim's own are the names the schema knows, and a
mode a user registers is one class and one registration, which a scenario can then name."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from pydantic import ValidationError

from cosim.clock import Clock
from cosim.compile import body_config, onboard_config
from cosim.onboard.localisation import (
    MODES,
    LocalisationConfig,
    localisation_mode,
    make_localiser,
    mode_scope,
    register_mode,
)
from cosim.onboard.odometry import OdometryIncrement
from cosim.registry import LOCALISATION_MODES
from cosim.track import follow, straight_path
from poles_gis.database import PoleDatabase
from tests.specs import cybercar


class CountingOdometry:
    """A plug-in mode: dead reckoning (cosim's `odometry` mode) that counts what it is
    fed."""

    def __init__(self, config: LocalisationConfig, database: PoleDatabase | None,
                 dt_s: float) -> None:
        self.inner = localisation_mode("odometry").make(config, database, dt_s)
        self.increments = 0
        made.append(self)

    def __getattr__(self, name: str) -> object:
        return getattr(self.inner, name)

    def on_odometry(self, t_s: float, increment: OdometryIncrement) -> None:
        self.increments += 1
        self.inner.on_odometry(t_s, increment)


made: list[CountingOdometry] = []


def test_the_schema_knows_the_modes_cosim_registers() -> None:
    assert LOCALISATION_MODES.names() == tuple(MODES)
    assert set(MODES) == {"ekf", "gps_odometry", "odometry", "ground_truth"}


def test_an_unknown_mode_is_refused_naming_the_known_ones() -> None:
    with pytest.raises(ValidationError, match="'ekf', 'gps_odometry', 'odometry' or "
                                              "'ground_truth'"):
        cybercar(localisation={"mode": "counting"})
    with pytest.raises(KeyError, match=r"known: .*ekf"):
        localisation_mode("counting")


def test_a_mode_is_registered_once() -> None:
    with mode_scope(), pytest.raises(ValueError, match="registered already"):
        register_mode("odometry")(CountingOdometry)
    assert localisation_mode("odometry").make is not CountingOdometry


def test_a_registered_mode_drives_a_cybercar_and_is_forgotten_after_its_scope() -> None:
    made.clear()
    with mode_scope():
        register_mode("counting")(CountingOdometry)
        spec = cybercar(localisation={"mode": "counting", "calibration_s": 1.0})
        assert spec.localisation.mode == "counting"
        clock = Clock.for_step(0.1)
        assert onboard_config(spec, clock).calibration_s == 1.0
        assert body_config(spec).pose_sensor is False
        run = follow(spec, straight_path(20.0, 2.0), 20.0)
    assert len(made) == 1
    # one odometry increment per base tick (30 Hz) for the 20 s of the run
    assert made[0].increments == pytest.approx(20.0 * clock.base_rate_hz, abs=2)
    assert run.progress_m[-1] == pytest.approx(20.0, abs=1.0)
    assert "counting" not in MODES
    with pytest.raises(ValidationError):
        cybercar(localisation={"mode": "counting"})


def test_a_pose_sensor_mode_gets_the_perfect_sensor_and_no_calibration() -> None:
    with mode_scope():
        register_mode("oracle", pose_sensor=True)(
            lambda config, database, dt_s: make_localiser(
                replace(config, mode="ground_truth"), database, dt_s))
        spec = cybercar(localisation={"mode": "oracle"})
        assert body_config(spec).pose_sensor is True
        assert onboard_config(spec, Clock.for_step(0.1)).calibration_s == 0.0
        run = follow(spec, straight_path(20.0, 2.0), 20.0)
    assert float(np.abs(run.offset_m).max()) < 0.05
    assert run.progress_m[-1] == pytest.approx(20.0, abs=1.0)
