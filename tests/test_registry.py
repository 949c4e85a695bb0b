"""Kinds registered by name: a fault or event kind added from outside cosim, as one class,
is one a scenario can list and the world applies; the registries refuse what is not a kind;
localisation modes are registered and looked up by name.

Kinds added here are added inside `Registry.scope()`, so that they are gone at its end.
"""

from dataclasses import replace
from typing import Any, ClassVar, Literal

import numpy as np
import pytest
from pydantic import Field

from cosim.clock import Clock
from cosim.compile import onboard_config
from cosim.errors import InputError
from cosim.events import EVENTS, Actor, EventSpec, PathFrame, path_frame, register_event
from cosim.faults import FAULTS, CybercarFault, FaultSpec, LayoutPoles, SensorFaults, register_fault
from cosim.messages import PathMessage
from cosim.onboard.localisation import (
    MODES,
    GroundTruthLocaliser,
    LocalisationConfig,
    localisation_mode,
    make_localiser,
    mode_scope,
    register_mode,
)
from cosim.registry import LOCALISATION_MODES, Registry
from cosim.scenario import Scenario, load_scenario, scenario_json_schema
from cosim.spec import StrictModel
from cosim.world.actors import actors_of
from cosim.world.faults import poles_in_the_world, sensor_faults
from cosim.world.sensors.ladar import TruePoles
from tests import specs
from tests.conftest import SCENARIOS

DEMO = SCENARIOS / "demo.yaml"
BUILT_IN_FAULTS = ("gps_outage", "gps_multipath", "ladar_dropout", "gyro_stuck",
                   "encoder_slip", "poles_missing", "poles_moved", "spurious_reflectors",
                   "reflective_jackets")
BUILT_IN_EVENTS = ("pedestrian_crossing", "parked_vehicle", "stopped_vehicle",
                   "pedestrian_along_path")


def demo(**fields: object) -> Scenario:
    """The demo scenario (two cybercars cc0 and cc1, a pole layout) with these fields."""
    return load_scenario(DEMO, fields)


def kinds(registry: Registry[Any]) -> tuple[str, ...]:
    """The names of a registry's kinds, in registration order."""
    return tuple(k.kind for k in registry.kinds())


def test_the_built_in_kinds_are_registered_in_the_schemas_order() -> None:
    assert kinds(FAULTS) == BUILT_IN_FAULTS
    assert kinds(EVENTS) == BUILT_IN_EVENTS


# ---------------------------------------------------------------------- a new fault kind


def test_a_sensor_fault_kind_registered_as_one_class_is_listed_and_applied() -> None:
    with FAULTS.scope():

        @register_fault("ladar_blinded")
        class LadarBlindedFault(CybercarFault):
            """The sun in the scanner's window, from the start of the run."""

            type: Literal["ladar_blinded"]
            until_s: float = Field(gt=0.0)

            def on_sensors(self, faults: SensorFaults) -> SensorFaults:
                return replace(faults, ladar_dropouts_s=(*faults.ladar_dropouts_s,
                                                         (0.0, self.until_s)))

        assert LadarBlindedFault.kind == "ladar_blinded"
        assert kinds(FAULTS) == (*BUILT_IN_FAULTS, "ladar_blinded")
        scenario = demo(faults=[{"type": "ladar_blinded", "cybercar": "cc1", "until_s": 4.5},
                                {"type": "ladar_dropout", "window": {"start_s": 10.0,
                                                                     "end_s": 12.0}}])
        blinded = scenario.faults[0]
        assert isinstance(blinded, LadarBlindedFault) and blinded.until_s == 4.5
        cc0, cc1 = (sensor_faults(scenario.faults, car) for car in ("cc0", "cc1"))
        assert cc0.ladar_dropouts_s == ((10.0, 12.0),)
        assert cc1.ladar_dropouts_s == ((0.0, 4.5), (10.0, 12.0))
        out = [t for t in np.arange(0.0, 15.0, 0.5) if cc1.ladar_out(float(t))]
        assert out == [*np.arange(0.0, 4.5, 0.5), 10.0, 10.5, 11.0, 11.5]
        assert not cc0.ladar_out(1.0)
        # validated as any kind: its own field's bounds, and the cybercar it names
        with pytest.raises(InputError, match="until_s"):
            demo(faults=[{"type": "ladar_blinded", "until_s": -1.0}])
        with pytest.raises(InputError, match="no cybercar 'cc9'"):
            demo(faults=[{"type": "ladar_blinded", "cybercar": "cc9", "until_s": 1.0}])
        assert "ladar_blinded" in str(scenario_json_schema())
    assert kinds(FAULTS) == BUILT_IN_FAULTS
    assert "ladar_blinded" not in str(scenario_json_schema())
    with pytest.raises(InputError, match="ladar_blinded") as info:
        demo(faults=[{"type": "ladar_blinded", "until_s": 4.5}])
    for known in ("gps_outage", "ladar_dropout", "poles_missing"):
        assert known in info.value.message


def test_a_map_fault_kind_moves_the_poles_of_the_world() -> None:
    layout = TruePoles(np.array([0.0, 50.0, 100.0]), np.array([0.0, 0.0, 5.0]),
                       np.full(3, 0.025))
    with FAULTS.scope():

        @register_fault("poles_leaning")
        class PolesLeaningFault(FaultSpec):
            """Every pole of the layout stands `east_m` east of its place in the map."""

            needs_poles: ClassVar[bool] = True
            type: Literal["poles_leaning"]
            east_m: float

            def on_layout(self, poles: LayoutPoles, rng: np.random.Generator) -> None:
                poles.x_m += self.east_m

        scenario = demo(faults=[{"type": "poles_leaning", "east_m": 0.75},
                                {"type": "poles_missing", "fraction": 1.0,
                                 "zone": {"x_m": 100.0, "y_m": 5.0, "radius_m": 0.5}}])
        world = poles_in_the_world(layout, scenario.faults, seed=scenario.seed)
        # moved first, then the pole at (100, 5), now at (100.75, 5), is out of the zone
        assert world.x_m.tolist() == [0.75, 50.75, 100.75]
        assert world.y_m.tolist() == [0.0, 0.0, 5.0]
        # in the other order, the pole is removed before it leans
        reverse = poles_in_the_world(layout, scenario.faults[::-1], seed=scenario.seed)
        assert reverse.x_m.tolist() == [0.75, 50.75]
        assert sensor_faults(scenario.faults, "cc0") == SensorFaults(jacket_seed=0)
        # a map fault needs the scenario's poles
        with pytest.raises(InputError, match="poles_leaning needs the scenario's poles"):
            demo(poles=None, faults=[{"type": "poles_leaning", "east_m": 0.75}],
                 **{"cybercars.*.localisation.mode": "odometry"})
    with pytest.raises(InputError, match="poles_leaning"):
        demo(faults=[{"type": "poles_leaning", "east_m": 0.75}])


# ---------------------------------------------------------------------- refusals


def test_a_kind_must_derive_from_the_registrys_base() -> None:
    class NotAFault(StrictModel):
        type: Literal["not_a_fault"]

    with FAULTS.scope(), pytest.raises(TypeError, match="must derive from FaultSpec"):
        register_fault("not_a_fault")(NotAFault)
    with EVENTS.scope(), pytest.raises(TypeError, match="must derive from EventSpec"):
        register_event("not_a_fault")(NotAFault)
    assert kinds(FAULTS) == BUILT_IN_FAULTS and kinds(EVENTS) == BUILT_IN_EVENTS


class WrongTag(CybercarFault):
    type: Literal["something_else"]


class TwoTags(CybercarFault):
    type: Literal["gps_bias", "gps_offset"]


class AnyTag(CybercarFault):
    type: str


class NoTag(CybercarFault):
    bias_m: float = 1.0


@pytest.mark.parametrize("kind", [WrongTag, TwoTags, AnyTag, NoTag])
def test_a_kinds_type_must_be_the_literal_of_its_name(kind: type[FaultSpec]) -> None:
    with FAULTS.scope(), pytest.raises(TypeError,
                                       match=r"must have a field `type: Literal\['gps_bias'\]`"):
        register_fault("gps_bias")(kind)
    assert "gps_bias" not in kinds(FAULTS)
    with pytest.raises(InputError, match="gps_bias"):
        demo(faults=[{"type": "gps_bias"}])


def test_a_name_is_registered_once() -> None:
    with FAULTS.scope():

        class AnotherOutage(CybercarFault):
            type: Literal["gps_outage"]

        with pytest.raises(ValueError, match=r"fault kind 'gps_outage' is registered already "
                                             r"\(GpsOutageFault\)"):
            register_fault("gps_outage")(AnotherOutage)

        @register_fault("gps_bias")
        class GpsBias(CybercarFault):
            type: Literal["gps_bias"]

        class GpsBiasAgain(CybercarFault):
            type: Literal["gps_bias"]

        with pytest.raises(ValueError, match=r"'gps_bias' is registered already \(GpsBias\)"):
            register_fault("gps_bias")(GpsBiasAgain)
        assert FAULTS.kinds()[-1] is GpsBias
        # the first registration stands: a scenario's gps_outage is still the built-in one
        [outage] = demo(faults=[{"type": "gps_outage",
                                 "window": {"start_s": 1.0, "end_s": 2.0}}]).faults
        assert type(outage).__name__ == "GpsOutageFault"
        assert sensor_faults([outage], "cc0").gps_outages_s == ((1.0, 2.0),)
    assert kinds(FAULTS) == BUILT_IN_FAULTS


def test_an_event_kind_must_define_its_actors() -> None:
    class Silent(EventSpec):
        type: Literal["silent"]

    with EVENTS.scope(), pytest.raises(TypeError, match="Silent must define actors"):
        register_event("silent")(Silent)
    assert kinds(EVENTS) == BUILT_IN_EVENTS


# ---------------------------------------------------------------------- a new event kind


def straight_north(length_m: float = 200.0) -> PathMessage:
    """A path north from (10, 20), every metre."""
    s = np.arange(0.0, length_m + 0.5, 1.0)
    n = len(s)
    return PathMessage(0.0, s, np.full(n, 10.0), 20.0 + s, np.full(n, np.pi / 2),
                       np.zeros(n), np.full(n, 4.0), False)


def test_an_event_kind_registered_as_one_class_puts_its_actors_in_the_world() -> None:
    with EVENTS.scope():

        @register_event("standing_pedestrian")
        class StandingPedestrianEvent(EventSpec):
            """A pedestrian standing beside the path, `left_m` to its left."""

            type: Literal["standing_pedestrian"]
            left_m: float = 2.0

            def actors(self, name: str, path: PathMessage, cybercar_width_m: float
                       ) -> list[Actor]:
                frame: PathFrame = path_frame(path, self.at_path_distance_m)
                x, y = frame.at(0.0, self.left_m + 0.5 * cybercar_width_m)
                return [Actor(name, "person", 0.5, 0.5, self.cybercar, x, y, 0.0)]

        scenario = demo(events=[
            {"type": "standing_pedestrian", "cybercar": "cc0", "at_path_distance_m": 30.0},
            {"type": "standing_pedestrian", "id": "bob", "cybercar": "cc1",
             "at_path_distance_m": 55.5, "left_m": -3.0}])
        assert [type(e).__name__ for e in scenario.events] == ["StandingPedestrianEvent"] * 2
        path = straight_north()
        first, bob = actors_of(scenario.events, {"cc0": path, "cc1": path},
                               {"cc0": 1.2, "cc1": 1.0})
        # north along x = 10: left is west; 2 m + half of 1.2 m west of (10, 50)
        assert first.id == "standing_pedestrian0" and first.cybercar == "cc0"
        assert (first.start_x, first.start_y) == pytest.approx((7.4, 50.0), abs=1e-9)
        # 3 m + half of 1.0 m to the right, i.e. east, of (10, 75.5)
        assert bob.id == "bob" and bob.kind == "person"
        assert (bob.start_x, bob.start_y) == pytest.approx((12.5, 75.5), abs=1e-9)
        # beyond the end of its cybercar's path: refused
        with pytest.raises(InputError, match="beyond the end of cc0's path"):
            actors_of(demo(events=[{"type": "standing_pedestrian", "cybercar": "cc0",
                                    "at_path_distance_m": 250.0}]).events,
                      {"cc0": path}, {"cc0": 1.2})
    assert kinds(EVENTS) == BUILT_IN_EVENTS
    with pytest.raises(InputError, match="standing_pedestrian") as info:
        demo(events=[{"type": "standing_pedestrian", "cybercar": "cc0",
                      "at_path_distance_m": 30.0}])
    assert "pedestrian_crossing" in info.value.message


# ---------------------------------------------------------------------- localisation modes


def test_the_built_in_localisation_modes() -> None:
    assert list(MODES)[:4] == ["ekf", "gps_odometry", "odometry", "ground_truth"]
    assert localisation_mode("ekf").monitored and not localisation_mode("ekf").pose_sensor
    assert localisation_mode("ground_truth").pose_sensor
    assert not localisation_mode("odometry").monitored


def test_an_unknown_localisation_mode_is_refused_listing_the_known_ones() -> None:
    with pytest.raises(KeyError, match="unknown localisation mode 'nope'") as info:
        localisation_mode("nope")
    for known in ("ekf", "gps_odometry", "odometry", "ground_truth"):
        assert f"'{known}'" in str(info.value)


@pytest.mark.parametrize("name", ["ekf", "odometry", "ground_truth"])
def test_a_localisation_mode_name_is_registered_once(name: str) -> None:
    before = dict(MODES)
    with pytest.raises(ValueError, match=f"localisation mode '{name}' is registered already"):
        register_mode(name)(lambda config, database, dt_s: GroundTruthLocaliser())
    assert before == MODES


def test_a_registered_localisation_mode_is_made_by_name() -> None:
    made: list[float] = []

    def make(config: LocalisationConfig, database: object, dt_s: float
             ) -> GroundTruthLocaliser:
        made.append(dt_s)
        return GroundTruthLocaliser()

    with mode_scope():
        register_mode("test_oracle", pose_sensor=True)(make)
        mode = localisation_mode("test_oracle")
        assert (mode.name, mode.pose_sensor, mode.monitored) == ("test_oracle", True, False)
        # make_localiser builds it from a configuration that names it
        config = replace(onboard_config(specs.cybercar(), Clock.for_step(0.1)).localisation,
                         mode="test_oracle")
        assert isinstance(make_localiser(config, None, 1 / 30), GroundTruthLocaliser)
        assert made == [pytest.approx(1 / 30)]
        with pytest.raises(ValueError, match="'test_oracle' is registered already"):
            register_mode("test_oracle")(make)
    assert "test_oracle" not in MODES and "test_oracle" not in LOCALISATION_MODES
    with pytest.raises(KeyError, match="test_oracle"):
        localisation_mode("test_oracle")
