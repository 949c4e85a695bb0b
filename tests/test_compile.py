"""Specs to runtime parameters: every default lives in the scenario schema, and
`cosim.compile` turns the default specs into the values the models are documented with."""

import dataclasses
import math
import re
import subprocess
import sys
import typing

import pytest
from pydantic import BaseModel

from cosim.clock import Clock
from cosim.compile import body_config, onboard_config
from cosim.onboard.anticollision import AnticollisionConfig
from cosim.onboard.cybercar import OnboardConfig
from cosim.onboard.guidance import PlannerConfig
from cosim.onboard.integrity import IntegrityConfig
from cosim.onboard.localisation import LocalisationConfig
from cosim.onboard.obstacles import TrackerConfig
from cosim.onboard.odometry import OdometryCalibration
from cosim.onboard.pole_matching import SensorGeometry
from cosim.onboard.pose_filter import FilterModel
from cosim.onboard.progress import ProgressConfig
from cosim.onboard.tracking import ControllerConfig
from cosim.scenario import Scenario
from cosim.world.physics import VehicleParams
from cosim.world.sensors.gps import GpsParams
from cosim.world.sensors.gyro import GyroParams
from cosim.world.sensors.ladar import LadarParams
from cosim.world.sensors.proximity import ProximityParams
from cosim.world.vehicle import BodyConfig
from tests import specs

INTERNAL_DEFAULTS: dict[type, set[str]] = {
    VehicleParams: set(),
    GpsParams: {"period_s"},
    GyroParams: set(),
    LadarParams: set(),
    ProximityParams: {"blind_m", "rays"},
    BodyConfig: set(),
    AnticollisionConfig: {"moving_above_mps", "min_hits"},
    IntegrityConfig: set(),
    LocalisationConfig: set(),
    FilterModel: {"gps_period_s"},
    SensorGeometry: set(),
    OdometryCalibration: set(),
    PlannerConfig: {"speed_preview_s", "arrival_tolerance_m"},
    ControllerConfig: {"hold_brake_mps2"},
    TrackerConfig: {"gate_m", "measurement_std_m", "accel_std_mps2", "max_missed_scans",
                    "blind_missed_scans", "blind_radius_m"},
    ProgressConfig: {"progress_m", "moving_mps"},
    OnboardConfig: set(),
}
"""The only defaults the runtime parameter classes may have: internal constants that no
scenario field sets. Anything a scenario can say is a required field, passed by
`cosim.compile` from the spec, so that its default exists once, in the schema."""


def defaults_of(cls: type) -> set[str]:
    return {f.name for f in dataclasses.fields(cls)
            if f.default is not dataclasses.MISSING
            or f.default_factory is not dataclasses.MISSING}


def scenario_field_names() -> set[str]:
    """Every field name of the scenario schema, in every section."""
    names: set[str] = set()
    seen: set[type[BaseModel]] = set()

    def sections(annotation: object) -> typing.Iterator[type[BaseModel]]:
        if isinstance(annotation, type) and issubclass(annotation, BaseModel):
            yield annotation
        for arg in typing.get_args(annotation):
            yield from sections(arg)

    def walk(model: type[BaseModel]) -> None:
        if model in seen:
            return
        seen.add(model)
        for name, field in model.model_fields.items():
            names.add(name)
            for section in sections(field.annotation):
                walk(section)

    walk(Scenario)
    return names


def in_scenario_units(name: str) -> str:
    """The scenario's name of a runtime field: radians in the code, degrees in the file."""
    return re.sub(r"_rad(ps)?(?=_|$)", lambda m: "_deg" + (m.group(1) or ""), name)


@pytest.mark.parametrize("cls", list(INTERNAL_DEFAULTS), ids=lambda c: c.__name__)
def test_runtime_classes_have_no_defaults_but_internal_constants(cls: type) -> None:
    assert defaults_of(cls) == INTERNAL_DEFAULTS[cls]


def test_no_internal_constant_is_also_a_scenario_field() -> None:
    assert in_scenario_units("max_steer_rate_radps") == "max_steer_rate_degps"
    assert in_scenario_units("bias_walk_radps_per_sqrt_s") == "bias_walk_degps_per_sqrt_s"
    assert in_scenario_units("half_angle_rad") == "half_angle_deg"
    scenario = scenario_field_names()
    assert {"wheelbase_m", "max_steer_deg", "restart_delay_s", "noise_m"} <= scenario
    for cls, internal in INTERNAL_DEFAULTS.items():
        clash = {n for n in internal if in_scenario_units(n) in scenario}
        assert not clash, f"{cls.__name__}: {clash} are scenario fields, their defaults too"


def test_default_specs_compile_to_the_documented_values() -> None:
    """The golf cart of the schema's defaults, by hand, in the units the models run on."""
    spec = specs.cybercar()
    body = body_config(spec)
    onboard = onboard_config(spec, Clock.for_step(0.1))
    v = body.vehicle
    assert (v.wheelbase_m, v.length_m, v.width_m, v.rear_overhang_m) == (1.65, 2.4, 1.2, 0.35)
    assert v.max_steer_rad == pytest.approx(math.radians(35.0))
    assert v.max_steer_rate_radps == pytest.approx(math.radians(60.0))
    assert (v.max_accel_mps2, v.max_brake_mps2, v.max_speed_mps) == (1.5, 4.0, 5.0)
    assert body.gyro.turn_on_bias_std_radps == pytest.approx(math.radians(1.0))
    assert (body.gps.bias_std_m, body.gps.noise_std_m, body.gps.course_min_distance_m) == (
        2.5, 0.4, 3.0)
    assert body.ladar.step_rad == pytest.approx(math.radians(0.25))
    assert body.ladar.beam_count == 721
    assert (body.ladar.max_range_m, body.ladar.mount_x_m) == (20.0, 1.95)
    assert body.proximity is not None
    assert body.proximity.half_angle_rad == pytest.approx(math.radians(30.0))
    assert body.steering_resolution_rad == pytest.approx(math.radians(0.07))
    loc = onboard.localisation
    assert loc.mode == "ekf" and loc.pole_radius_m == 0.025
    assert loc.integrity == IntegrityConfig(0.2, 0.3, 1.0, 10, 5)
    assert loc.model.gps_noise_std_m == 0.4
    ac = onboard.planner.anticollision
    assert ac is not None and ac == onboard.controller.anticollision
    body = ac.outline
    assert (body.half_width_m, body.front_m, body.rear_m) == pytest.approx((0.6, 2.05, 0.35))
    assert (ac.min_distance_m, ac.margin_m, ac.braking_mps2) == (1.5, 0.4, 2.5)
    assert (ac.restart_delay_s, ac.scan_timeout_s) == (1.0, 0.35)
    assert (ac.proximity_hold_m, ac.proximity_stop_m) == (0.4, 0.25)
    assert ac.proximity_groups == ("front",) * 3 + ("left",) * 3 + ("right",) * 3 + ("rear",) * 3
    # half the steering's response, motor lag + 1 / steer_kp: 0.5 (0.08 + 1 / 8) s
    assert onboard.planner.lead_time_s == pytest.approx(0.1025)
    c = onboard.controller
    assert c.steering_response_s == pytest.approx(0.205)
    assert c.max_accel_mps2 == 0.8  # the comfort limit, below the traction limit
    assert c.end_brake_mps2 == pytest.approx(0.8)  # 0.8 x the 1.0 m/s^2 comfort deceleration
    assert onboard.tracker == TrackerConfig(mount_x_m=1.95, mount_y_m=0.0)
    assert onboard.progress == ProgressConfig(timeout_s=10.0)
    assert (onboard.calibration_s, onboard.planning_divider) == (5.0, 3)
    assert onboard.odometry == OdometryCalibration(1.65, 0.23, 2048)


def test_what_is_off_in_the_spec_is_none_in_the_parameters() -> None:
    spec = specs.cybercar(anticollision={"enabled": False}, localisation={"mode": "odometry"},
                          sensors={"proximity": {"enabled": False}})
    onboard = onboard_config(spec, Clock.for_step(0.1))
    assert onboard.planner.anticollision is None and onboard.controller.anticollision is None
    assert onboard.tracker is None
    assert onboard.localisation.integrity is None
    assert body_config(spec).proximity is None


def test_truth_and_belief_agree_where_one_value_feeds_both() -> None:
    spec = specs.cybercar(vehicle={"wheelbase_m": 1.9, "length_m": 2.8},
                          sensors={"ladar": {"mount_x_m": 2.2, "max_range_m": 15.0}})
    body, onboard = body_config(spec), onboard_config(spec, Clock.for_step(0.1))
    sensor = onboard.localisation.sensor
    assert (sensor.mount_x_m, sensor.max_range_m) == (2.2, 15.0)
    assert onboard.tracker is not None and onboard.tracker.mount_x_m == 2.2
    assert (onboard.localisation.model.wheelbase_m, onboard.odometry.wheelbase_m,
            onboard.controller.wheelbase_m, body.vehicle.wheelbase_m) == (1.9,) * 4
    # the GPS period is not a scenario field: the filter and the receiver must still agree
    assert onboard.localisation.model.gps_period_s == body.gps.period_s == 1.0


def test_the_schema_loads_neither_the_world_nor_the_onboard_software() -> None:
    code = ("import sys, cosim.scenario; print(sorted(m for m in sys.modules if "
            "m.startswith(('cosim.world', 'cosim.onboard', 'cosim.compile'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"
