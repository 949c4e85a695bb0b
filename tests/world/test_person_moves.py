"""Holding and slowing walking SUMO persons with person.setSpeed on walking areas, crossings
and a dead end's walking area, without crashing libsumo 1.28 (where person.moveToXY and
person.moveTo do crash it or corrupt the walk: benchmarks/person_moves.py).

Each trial runs in a child process of the benchmark, so that a segfault in SUMO fails the
test (return code -11) instead of killing pytest.
"""

import importlib.util
from types import ModuleType
from typing import Any

import pytest

from tests.conftest import ROOT

HOLD_STEPS = 30
"""Steps of 0.1 s a person is held or slowed (3 s)."""


def _benchmark() -> ModuleType:
    spec = importlib.util.spec_from_file_location(
        "person_moves", ROOT / "benchmarks" / "person_moves.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


BENCH = _benchmark()


@pytest.fixture(scope="module")
def walks(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The benchmark's network and walks; each person's arrival time left alone [s] and the
    moments of its walk (time [s], place)."""
    work = tmp_path_factory.mktemp("person-moves")
    routes = work / "walk.rou.xml"
    routes.write_text(f"<routes>{BENCH.PERSONS}</routes>")
    common = {"net": str(BENCH.build_network(work)), "routes": str(routes),
              "steps": HOLD_STEPS, "seed": 1}
    alone = {person: BENCH.forked(BENCH.run, {**common, "person": person, "place": "none",
                                              "at_s": -1.0, "method": BENCH.ALONE})
             for person in ("fwd", "bwd", "uturn")}
    assert all(code == 0 and out["t_s"] < BENCH.END_S for code, out in alone.values())
    return {"common": common, "alone_s": {p: out["t_s"] for p, (_, out) in alone.items()},
            "moments": {p: BENCH.moments(out["walk"]) for p, (_, out) in alone.items()}}


def _trial(walks: dict[str, Any], person: str, place: str, method: dict[str, Any]) -> Any:
    """The trial of `method` on `person` from its first step at `place`."""
    at_s = min(t for t, where in walks["moments"][person] if where == place)
    trial = {**walks["common"], "person": person, "place": place, "at_s": at_s,
             "method": method}
    return BENCH.run_trial(trial, walks["alone_s"][person])


@pytest.mark.parametrize(("person", "place"), [
    ("fwd", "walkingarea"), ("fwd", "crossing"),      # walked forwards
    ("bwd", "walkingarea"), ("bwd", "crossing"),      # walked backwards
    ("uturn", "crossing"), ("uturn", "dead_end"),     # where moveToXY is fatal or segfaults
])
def test_set_speed_zero_holds_a_person_where_it_is(walks: dict[str, Any], person: str,
                                                    place: str) -> None:
    result = _trial(walks, person, place, {"call": "setSpeed", "speed_mps": 0.0})
    assert result["outcome"] == "ok", result
    assert result["calls"] == HOLD_STEPS
    assert result["away_m"] < 1e-9  # not a millimetre while held
    # released with setSpeed(-1), it walks on at once: it arrives 3 s later than alone
    delay_s = result["t_s"] - walks["alone_s"][person]
    assert 0.1 * HOLD_STEPS - 0.3 <= delay_s <= 0.1 * HOLD_STEPS + 0.5


@pytest.mark.parametrize(("person", "place"), [("fwd", "crossing"), ("bwd", "walkingarea")])
def test_set_speed_slows_a_person_down_and_lets_it_go(walks: dict[str, Any], person: str,
                                                      place: str) -> None:
    result = _trial(walks, person, place, {"call": "setSpeed", "speed_mps": 0.3})
    assert result["outcome"] == "ok", result
    # 3 s at 0.3 m/s, less SUMO's dawdling: 0.9 m at most, from where the first call was made
    assert 0.5 <= result["away_m"] <= 0.9 + 0.15
    delay_s = result["t_s"] - walks["alone_s"][person]
    assert 1.0 <= delay_s <= 0.1 * HOLD_STEPS  # it lost time, less than when held


def test_the_guarded_mover_steps_aside_only_where_moveto_keeps_the_walk(
        walks: dict[str, Any]) -> None:
    side = {"call": "guarded", "move": "side"}
    forwards = _trial(walks, "fwd", "sidewalk", side)
    # 0.1 m a step to its right, stopped by the edge of its 2 m sidewalk
    assert forwards["outcome"] == "ok" and 0.5 <= forwards["away_m"] <= 1.3, forwards
    # walking towards a U-turn, moveToXY would turn it round (a 43 m jump): it is held
    u_turn = _trial(walks, "uturn", "sidewalk", side)
    assert u_turn["outcome"] == "ok" and u_turn["away_m"] < 1e-9, u_turn
