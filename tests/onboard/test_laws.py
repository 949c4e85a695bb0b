"""Anticollision laws as plug-ins: found by name (registered, an installed package's entry
point, or `package.module:Class`), handed only what the onboard software knows, checked
before the run, and stopped with a one-line error when they misbehave."""

from __future__ import annotations

import math
import sys
from dataclasses import replace
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest
from pydantic import ValidationError

from cosim.clock import Clock
from cosim.compile import onboard_config
from cosim.errors import InputError, RunError
from cosim.onboard.law import Decision, LawError, Situation
from cosim.onboard.laws import LAWS, OFF, LawConfigError, law_scope, register_law, resolve_law
from cosim.prepare import prepare
from cosim.registry import ANTICOLLISION_LAWS
from cosim.scenario import CybercarSpec, Scenario
from cosim.track import drive, follow, straight_path
from cosim.world.road_users import RoadUsers
from tests.conftest import ROOT, STRAIGHT_NET

EXAMPLE = ROOT / "examples" / "ttc_law"
POLES = STRAIGHT_NET.parent / "poles.geojson"


class Cap:
    """A law that allows `speed_mps` at most, and records what it is shown."""

    seen: ClassVar[list[Situation]] = []

    def __init__(self, config: object, *, speed_mps: float = 1.0) -> None:
        self.speed_mps = speed_mps

    def plan(self, situation: Situation) -> Decision:
        Cap.seen.append(situation)
        return Decision(self.speed_mps)


class Nonsense:
    def __init__(self, config: object, *, answer: object = math.nan) -> None:
        self.answer = answer

    def plan(self, situation: Situation) -> object:
        if self.answer == "raise":
            raise ZeroDivisionError("division by zero")
        if self.answer == "nan":  # a scenario cannot hold NaN: the law makes it
            return Decision(math.nan)
        return self.answer if not isinstance(self.answer, float) else Decision(self.answer)


def spec(law: str, **params: object) -> CybercarSpec:
    """A cybercar driving with `law` and its `params` (and a perfect pose sensor, so that
    `follow` can drive it without poles)."""
    return CybercarSpec.model_validate({"id": "cc", "route": {"edges": ["road"]},
                                        "localisation": {"mode": "ground_truth"},
                                        "anticollision": {"law": law, "params": params}})


def scenario(car: CybercarSpec) -> Scenario:
    return Scenario.model_validate({"name": "laws", "network": STRAIGHT_NET, "poles": POLES,
                                    "duration_s": 30.0, "cybercars": [car.model_dump()]})


def test_the_schema_knows_the_laws_cosim_ships() -> None:
    assert set(ANTICOLLISION_LAWS.names()) == {*LAWS, OFF}
    assert spec("stop_in_corridor").anticollision.law == "stop_in_corridor"


@pytest.mark.parametrize("name", ["careless", "my package:Law", "a.b:"])
def test_an_unknown_law_is_refused_naming_the_known_ones(name: str) -> None:
    with pytest.raises(ValidationError, match=r"unknown anticollision law .*'stop_in_corridor'"):
        spec(name)


def test_off_turns_anticollision_off() -> None:
    config = onboard_config(spec(OFF), Clock.for_step(0.1))
    assert config.planner.anticollision is None and config.tracker is None


def test_a_registered_law_decides_the_speed_from_what_the_vehicle_knows() -> None:
    Cap.seen.clear()
    with law_scope():
        register_law("cap")(Cap)
        run = follow(spec("cap", speed_mps=1.2), straight_path(40.0, 4.0), 20.0)
    assert "cap" not in LAWS
    late = run.t_s > 10.0
    assert float(np.mean(run.speed_mps[late])) == pytest.approx(1.2, abs=0.03)
    assert float(run.speed_mps.max()) < 1.2 * 1.1  # the speed loop's overshoot
    # at 10 Hz, for the 20 s (no calibration standstill with a perfect pose sensor)
    assert len(Cap.seen) == pytest.approx(10 * 20, abs=3)
    first = Cap.seen[0]
    assert first.pose.covariance.shape == (3, 3)
    assert first.limits.max_speed_mps == 4.0 and first.limits.max_braking_mps2 > 3.0
    assert first.limits.outline.front_m > 2.0
    assert first.path.length_m == pytest.approx(40.0)
    assert Cap.seen[-1].progress_m > 15.0


def test_a_law_named_by_its_module_is_loaded_and_checked_before_the_run(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(Path(__file__).parent))
    good = prepare(scenario(spec("test_laws:Cap", speed_mps=2.0)))
    law = good.cybercars[0].onboard.planner.anticollision
    assert law is not None and law.law.params == (("speed_mps", 2.0),)
    with pytest.raises(InputError, match=r"cybercars\[0\]\.anticollision\.params: .*'test_laws:"
                                         r"Cap' refused its params: TypeError: .*'bogus'"):
        prepare(scenario(spec("test_laws:Cap", bogus=1)))
    with pytest.raises(InputError, match=r"cybercars\[0\]\.anticollision\.law: cannot load "
                                         r"anticollision law 'no_such_module:Law': "
                                         "ModuleNotFoundError"):
        prepare(scenario(spec("no_such_module:Law")))
    with pytest.raises(InputError, match=r"anticollision\.law: cannot load .*AttributeError"):
        prepare(scenario(spec("test_laws:Missing")))


@pytest.mark.parametrize(("answer", "says"), [
    ("nan", "speed_mps = nan"), (-1.0, "speed_mps = -1.0"),
    ("raise", "raised ZeroDivisionError at t = 0.00 s: division by zero"),
    ("slow", "returned a str, not a Decision")])
def test_a_law_that_raises_or_answers_nonsense_stops_the_run_naming_it(
        answer: object, says: str) -> None:
    with law_scope():
        register_law("nonsense")(Nonsense)
        with pytest.raises(LawError, match=f"anticollision law 'nonsense'.*{says}") as caught:
            follow(spec("nonsense", answer=answer), straight_path(20.0, 2.0), 10.0)
    assert isinstance(caught.value, RunError)
    assert "\n" not in str(caught.value)


@pytest.mark.parametrize(("decision", "problem"), [
    (Decision(), None), (Decision(0.0, 0.0, 3, 2.0), None),
    (Decision(gap_m=-0.1), "gap_m"), (Decision(deceleration_mps2=math.inf), "deceleration"),
    (Decision(deceleration_mps2=-1.0), "deceleration")])
def test_what_counts_as_nonsense(decision: Decision, problem: str | None) -> None:
    found = decision.problem()
    assert (found is None) if problem is None else (found is not None and problem in found)


def test_an_unknown_name_lists_the_laws_and_the_import_form() -> None:
    with pytest.raises(LawConfigError, match="known: careful, off, stop_in_corridor, or package"):
        resolve_law("careless")


def installed_example(site: Path) -> None:
    """The example package as pip would install it: its module and its entry point."""
    info = site / "cosim_ttc_law-0.1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: cosim-ttc-law\n"
                                   "Version: 0.1.0\n")
    (info / "entry_points.txt").write_text("[cosim.anticollision_laws]\n"
                                           "ttc = ttc_law:TtcLaw\n")
    (site / "ttc_law.py").write_text((EXAMPLE / "ttc_law.py").read_text())


def test_the_example_package_declares_the_entry_point_the_test_installs() -> None:
    text = (EXAMPLE / "pyproject.toml").read_text()
    assert '[project.entry-points."cosim.anticollision_laws"]' in text
    assert 'ttc = "ttc_law:TtcLaw"' in text


def test_the_example_ttc_law_installed_as_a_package_stops_short_of_a_parked_car(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    installed_example(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "ttc_law", raising=False)
    car_x, car_length = 60.0, 4.5  # on the lane, which runs along y = -1.6
    users = replace(RoadUsers.empty(), vehicle_ids=("car",), vehicle_x_m=np.array([car_x]),
                    vehicle_y_m=np.array([-1.6]), vehicle_heading_rad=np.array([0.0]),
                    vehicle_length_m=np.array([car_length]), vehicle_width_m=np.array([1.8]),
                    vehicle_speed_mps=np.array([0.0]), vehicle_class=("passenger",))
    car = CybercarSpec.model_validate({"id": "cc", "route": {"edges": ["road"]},
                                       "cruise_speed_mps": 4.0,
                                       "anticollision": {"law": "ttc",
                                                         "params": {"brake_below_s": 4.0}}})
    run = drive(car, Path(STRAIGHT_NET), POLES, 40.0, 2, road_users=users)
    table = run.trajectory.to_pandas()
    final = table.iloc[-1]
    front = final.x + 2.05 * math.cos(final.heading)
    gap = (car_x - car_length / 2) - front
    assert final.speed < 0.01
    assert 0.5 < gap < 2.5  # it stops short, about min_distance_m (1.5 m) away
    assert table.speed.max() > 3.8  # and drove at cruise speed until the car was near
    with pytest.raises(ValidationError, match="unknown anticollision law 'ttc2'"):
        spec("ttc2")
