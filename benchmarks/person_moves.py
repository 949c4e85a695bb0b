"""Which ways of moving or holding a walking SUMO person from outside crash libsumo 1.28.

Builds a tiny network with netconvert in a temporary directory: a junction C with four
crossings and walking areas, four 50 m arms with sidewalks ending in dead ends N, E, S, W.
Three persons cross it: `fwd` (EC -> CW, every lane walked forwards), `bwd` (CE -> WC,
backwards), `uturn` (from mid-SC round the dead end S, back on CS, across C). At the first
and the last step of each walk on each lane and at each place (`sidewalk`: 3 m or more from
the lane's ends; `lane_end`: within 1.5 m of C; `walkingarea`; `crossing`; `dead_end`: on or
within 1.5 m of a dead end's walking area), a trial calls a method for `--steps` steps,
releases the person and runs until it arrives; `crowd` trials do it to up to five random
persons at a time among pedestrian and car flows. Each trial runs in a forked child (a
segfault ends it with exit code -11). Prints a line per trial (call, options, person, place,
time, outcome: ok, crash -11, refused/fatal error, corrupt walk), totals, and the costs of
the calls as ratios to a simulationStep of the crowd, measured in one run (~3 min, 2 cores).

What it shows: moveToXY and moveTo re-guess the walking direction (forwards when the edge
ends at a junction of the walk's next edge) and re-map the person; where the guess is wrong
(backwards on a crossing or walking area, an edge walked towards a U-turn) the person turns
round and jumps, or the walk is "disconnected" (fatal); at a dead end's walking area (a
polygon without area) SUMO segfaults in the next step. setSpeed only sets the walk's speed
and is safe everywhere; the `guarded` mover uses moveToXY only where SUMO keeps the walk.

    python benchmarks/person_moves.py [--seeds 10] [--steps 30] [--json FILE]
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import multiprocessing
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import libsumo as ls  # imported once, before forking: never started in this process

from cosim.world.sumo_tools import sumo_binary

STEP_S = 0.1
"""SUMO step [s], as in the project's scenarios."""
DEAD_ENDS = ("N", "E", "S", "W")
NEAR_END_M, CLEAR_OF_ENDS_M = 1.5, 3.0
"""`lane_end`/`dead_end`: closer than NEAR_END_M to a lane's end; `sidewalk`: at least
CLEAR_OF_ENDS_M from both ends, the only place the guarded mover uses moveToXY [m]."""
JUMP_M = 3.0
"""A step longer than this is a teleport (SUMO's own steps here are at most 2.1 m) [m]."""
END_S = 400.0
PERSONS = ('<person id="fwd" depart="0" departPos="1"><walk edges="EC CW" arrivalPos="30"/>'
           '</person><person id="bwd" depart="0" departPos="40"><walk edges="CE WC" '
           'arrivalPos="10"/></person><person id="uturn" depart="0" departPos="20">'
           '<walk edges="SC CS CW" arrivalPos="30"/></person>')
CROWD = "".join(f'<flow id="v{a}{b}" from="{a}C" to="C{b}" end="300" vehsPerHour="300"/>'
                for a, b in ("WE", "EW", "NS", "SN")) + "".join(
    f'<personFlow id="p{a}{b}" end="300" personsPerHour="400"><walk from="{a}C" to="C{b}"/>'
    '</personFlow>' for a, b in ("WN", "SW", "ES", "NE", "EW"))
PLACES = ("sidewalk", "lane_end", "walkingarea", "crossing", "dead_end")
METHODS: list[dict[str, Any]] = (
    [{"call": "moveToXY", "keepRoute": k, "move": m, "angle": "person", "threshold_m": 100.0}
     for k in (0, 1, 2, 3, 6) for m in ("hold", "side", "back", "jitter")]
    + [{"call": "moveToXY", "keepRoute": k, "move": "hold", "angle": a, "threshold_m": t}
       for k in (1, 2) for a, t in (("invalid", 100.0), ("person", 2.0))]
    + [{"call": "moveTo", "move": "hold"}, {"call": "setSpeed", "speed_mps": 0.0},
       {"call": "setSpeed", "speed_mps": 0.3}, {"call": "guarded", "move": "side"},
       {"call": "appendWaitingStage+removeStage"}])
CROWD_METHODS = [{"call": "setSpeed", "speed_mps": 0.0}, {"call": "guarded", "move": "jitter"},
                 {"call": "moveToXY", "keepRoute": 1, "move": "jitter", "angle": "person",
                  "threshold_m": 100.0}]
ALONE = {"call": "setSpeed", "speed_mps": -1.0}
"""The baseline: setSpeed(-1) keeps the walk's own speed."""


def build_network(directory: Path) -> Path:
    """The junction, its arms and their sidewalks, crossings and walking areas (netconvert)."""
    at = {"C": (0, 0), "N": (0, 50), "E": (50, 0), "S": (0, -50), "W": (-50, 0)}
    (directory / "n.nod.xml").write_text("<nodes>" + "".join(
        f'<node id="{n}" x="{x}" y="{y}" type="priority"/>' for n, (x, y) in at.items())
        + "</nodes>")
    (directory / "e.edg.xml").write_text("<edges>" + "".join(
        f'<edge id="{a}{b}" from="{a}" to="{b}" speed="8.33" sidewalkWidth="2"/>'
        for d in DEAD_ENDS for a, b in ((d, "C"), ("C", d))) + "</edges>")
    net = directory / "net.net.xml"
    subprocess.run([sumo_binary("netconvert"), "-n", str(directory / "n.nod.xml"), "-e",
                    str(directory / "e.edg.xml"), "--crossings.guess", "--walkingareas",
                    "--offset.disable-normalization", "-o", str(net)],
                   check=True, capture_output=True)
    return net


def place_of(pid: str) -> str:
    """Where the person is: one of PLACES, `near_end` (1.5-3 m from an end) or `other` (not
    on a lane, or on a vehicles' lane)."""
    lane, pos = ls.person.getLaneID(pid), ls.person.getLanePosition(pid)
    if not lane:
        return "other"
    if lane.startswith(":"):
        kind = "walkingarea" if lane[3] == "w" else "crossing" if lane[3] == "c" else "other"
        return "dead_end" if kind == "walkingarea" and lane[1] in DEAD_ENDS else kind
    edge, to_end_m = lane.rsplit("_", 1)[0], ls.lane.getLength(lane) - pos
    if min(pos, to_end_m) >= CLEAR_OF_ENDS_M:
        return "sidewalk"
    end = ls.edge.getFromJunction(edge) if pos < to_end_m else ls.edge.getToJunction(edge)
    if min(pos, to_end_m) >= NEAR_END_M:
        return "near_end"
    return "dead_end" if end in DEAD_ENDS else "lane_end"


def lane_heading_deg(lane: str, pos_m: float) -> float:
    """Compass heading of a lane at a position along it [deg, 0 = north, clockwise]."""
    shape = ls.lane.getShape(lane)
    segments = list(itertools.pairwise(shape))
    along_m = pos_m * sum(math.dist(a, b) for a, b in segments) / ls.lane.getLength(lane)
    for (x0, y0), (x1, y1) in segments:
        along_m -= math.dist((x0, y0), (x1, y1))
        if along_m <= 0.0:
            break
    return math.degrees(math.atan2(x1 - x0, y1 - y0))


def moveto_keeps_direction(pid: str) -> bool:
    """Whether moveToXY/moveTo would keep the walking direction of a person on a lane.

    SUMO takes "forwards" when the person's edge ends at a junction of the next edge of its
    walk; the person walks forwards when it faces the way its lane runs.
    """
    edge, edges = ls.person.getRoadID(pid), list(ls.person.getEdges(pid))
    if edge not in edges or edges.index(edge) + 1 == len(edges):
        return bool(edge in edges)
    after = edges[edges.index(edge) + 1]
    guess = ls.edge.getToJunction(edge) in (ls.edge.getFromJunction(after),
                                            ls.edge.getToJunction(after))
    turn = ls.person.getAngle(pid) - lane_heading_deg(ls.person.getLaneID(pid),
                                                      ls.person.getLanePosition(pid))
    return bool(guess == (abs((turn + 180.0) % 360.0 - 180.0) < 90.0))


def target(pid: str, method: dict[str, Any], hold: dict[str, Any],
           rng: random.Random) -> tuple[float, float]:
    """Where a moving call puts the person this step: held, 0.1 m to its right or back, or
    jittered (0.3 m either side, 0.05 m back to 0.12 m ahead, as a reaction layer did)."""
    if method["move"] == "hold":
        return float(hold["xy"][0]), float(hold["xy"][1])
    x, y = ls.person.getPosition(pid)
    heading = math.radians(90.0 - ls.person.getAngle(pid))
    side, ahead = {"side": (0.1, 0.0), "back": (0.0, -0.1)}.get(
        method["move"], (rng.uniform(-0.3, 0.3), rng.uniform(-0.05, 0.12)))
    return (x + ahead * math.cos(heading) + side * math.sin(heading),
            y + ahead * math.sin(heading) - side * math.cos(heading))


def apply(pid: str, method: dict[str, Any], hold: dict[str, Any], rng: random.Random) -> None:
    """One step's call of `method` on the person; `hold`: where the first call found it."""
    call = method["call"]
    if call == "guarded":  # moveToXY where SUMO keeps the walk, setSpeed(0) elsewhere
        movable = place_of(pid) == "sidewalk" and moveto_keeps_direction(pid)
        ls.person.setSpeed(pid, -1.0 if movable else 0.0)
        if movable:
            x, y = target(pid, method, hold, rng)
            ls.person.moveToXY(pid, "", x, y, ls.person.getAngle(pid), 1, 100.0)
    elif call == "setSpeed":
        ls.person.setSpeed(pid, method["speed_mps"])
    elif call == "moveTo":
        ls.person.moveTo(pid, hold["lane"], hold["pos_m"], 0.0)
    elif call == "appendWaitingStage+removeStage" and hold["left"] == hold["steps"]:
        walk = ls.person.getStage(pid, 0)
        ls.person.appendWaitingStage(pid, STEP_S * hold["steps"])
        ls.person.appendStage(pid, walk)
        ls.person.removeStage(pid, 0)
    elif call == "moveToXY":
        x, y = target(pid, method, hold, rng)
        angle = (ls.person.getAngle(pid) if method["angle"] == "person"
                 else ls.constants.INVALID_DOUBLE_VALUE)
        ls.person.moveToXY(pid, "", x, y, angle, method["keepRoute"], method["threshold_m"])


def to_treat(trial: dict[str, Any], ids: list[str], treated: dict[str, Any],
             rng: random.Random) -> list[str]:
    """Persons whose treatment starts now: the trial's person at its time, if it is at its
    place, or up to five random persons of the crowd on sidewalks, crossings, walking areas."""
    pid = trial["person"]
    if pid != "crowd":
        now = abs(ls.simulation.getTime() - trial["at_s"]) < 0.5 * STEP_S
        return [pid] if now and pid in ids and place_of(pid) == trial["place"] else []
    busy = sum(state["left"] > 0 for state in treated.values())
    free = [p for p in ids if p not in treated and place_of(p) != "other"
            and rng.random() < 0.3]
    return free[:max(0, 5 - busy)]


def run(trial: dict[str, Any]) -> dict[str, Any]:
    """One trial, in this process: its numbers, and the error SUMO raised if any.

    `walk`: (time [s], lane, place) of the trial's person at every step.
    """
    ls.start(["sumo", "-n", trial["net"], "-r", trial["routes"], "--step-length", str(STEP_S),
              "--seed", str(trial["seed"]), "--no-step-log", "true", "--no-warnings", "true",
              "--pedestrian.striping.jamtime", "10"])
    rng, method, crowd = random.Random(trial["seed"]), trial["method"], trial["person"] == "crowd"
    treated: dict[str, dict[str, Any]] = {}
    out: dict[str, Any] = {"calls": 0, "jump_m": 0.0, "away_m": 0.0, "walk": []}
    try:
        while ls.simulation.getTime() < END_S:
            ls.simulationStep()
            ids, now = sorted(ls.person.getIDList()), ls.simulation.getTime()
            if trial["person"] in ids:
                pid = trial["person"]
                out["walk"].append((now, ls.person.getLaneID(pid), place_of(pid)))
            for pid, state in treated.items():
                if pid in ids:
                    xy = ls.person.getPosition(pid)
                    out["jump_m"] = max(out["jump_m"], math.dist(xy, state["last"]))
                    state["last"] = xy
                    if state["left"] > 0:
                        out["away_m"] = max(out["away_m"], math.dist(xy, state["xy"]))
            for pid in to_treat(trial, ids, treated, rng):
                steps = rng.randint(5, trial["steps"]) if crowd else trial["steps"]
                xy = ls.person.getPosition(pid)
                treated[pid] = {"left": steps, "steps": steps, "xy": xy, "last": xy,
                                "lane": ls.person.getLaneID(pid),
                                "pos_m": ls.person.getLanePosition(pid)}
            for pid, state in treated.items():
                if pid in ids and state["left"] > 0:
                    apply(pid, method, state, rng)
                    out["calls"] += 1
                    state["left"] -= 1
                    if state["left"] == 0 and method["call"] in ("setSpeed", "guarded"):
                        ls.person.setSpeed(pid, -1.0)
            if not crowd and trial["person"] not in ids and now > 1.0:
                break
    except ls.TraCIException as exc:  # the call was refused; SUMO goes on
        out["error"] = f"refused: {str(exc).splitlines()[0]}"
    except ls.FatalTraCIError as exc:  # SUMO's step failed; the simulation is lost
        out["error"] = f"fatal: {str(exc).splitlines()[0]}"
    left = set(ls.person.getIDList())
    out.update(t_s=ls.simulation.getTime(), started=bool(treated),
               arrived=not any(pid in left for pid in treated))
    return out


def forked(fn: Callable[[Any], Any], arg: Any) -> tuple[int, Any]:
    """(exit code, result) of fn(arg) in a forked process, SUMO's messages silenced; the
    exit code is -11 if SUMO segfaulted."""
    context = multiprocessing.get_context("fork")
    receiver, sender = context.Pipe(duplex=False)

    def child() -> None:
        os.dup2(os.open(os.devnull, os.O_WRONLY), 2)
        sender.send(fn(arg))

    process = context.Process(target=child)
    process.start()
    sender.close()
    try:
        result = receiver.recv() if receiver.poll(600.0) else None
    except EOFError:  # it died before sending
        result = None
    process.join()
    return process.exitcode or 0, result


def run_trial(trial: dict[str, Any], alone_s: float | None = None) -> dict[str, Any]:
    """One trial in a child process, and what became of it: ok, crash -11, refused or fatal
    error, corrupt (a teleport, stuck, arriving 5 s before or after `alone_s` and the hold),
    or not there."""
    code, out = forked(run, trial)
    if code != 0 or out is None:
        return {**trial, "outcome": f"crash {code}"}
    bad = [f"teleport {out['jump_m']:.1f} m"] if out["jump_m"] > JUMP_M else []
    late_s = out["t_s"] - (alone_s or 0.0) - STEP_S * trial["steps"]
    if not out["arrived"]:
        bad.append("stuck")
    elif alone_s is not None and not -STEP_S * trial["steps"] - 5.0 < late_s < 5.0:
        bad.append(f"arrived {late_s:+.0f} s late")
    text = ("not there" if not out["started"] else out.get("error") or
            ("corrupt: " + ", ".join(bad) if bad else "ok"))
    return {**trial, **{k: v for k, v in out.items() if k != "walk"}, "outcome": text}


def moments(walk: list[tuple[float, str, str]]) -> list[tuple[float, str]]:
    """(time, place) of the first and last step of a walk on each of its lanes and at each of
    its places."""
    firsts: dict[str, tuple[float, str]] = {}
    lasts: dict[str, tuple[float, str]] = {}
    for t_s, lane, place in walk:
        for key in (lane, place):
            firsts.setdefault(key, (t_s, place))
            lasts[key] = (t_s, place)
    return sorted({*firsts.values(), *lasts.values()})


def label(method: dict[str, Any]) -> str:
    return " ".join([method["call"], *(f"{k}={v}" for k, v in method.items() if k != "call")])


def costs(paths: tuple[str, str]) -> dict[str, float]:
    """Cost of the calls in the crowd, as ratios to a plain simulationStep, in one run: one
    call per step on a person it is safe for, in turn with steps without a call (moveToXY's
    move is applied in the next step: its cost is in `step after`)."""
    ls.start(["sumo", "-n", paths[0], "-r", paths[1], "--step-length", str(STEP_S),
              "--no-step-log", "true", "--no-warnings", "true"])
    calls: dict[str, Callable[[str], object]] = {
        "none": lambda p: None, "setSpeed": lambda p: ls.person.setSpeed(p, 0.0),
        "moveToXY keepRoute=1": lambda p: ls.person.moveToXY(
            p, "", *ls.person.getPosition(p), ls.person.getAngle(p), 1, 100.0),
        "guarded check": moveto_keeps_direction}
    times: dict[str, list[float]] = {f"{name} {kind}": [] for name in calls
                                     for kind in ("call", "step after")}
    for k in range(2100):
        name = list(calls)[k % len(calls)]
        for p in [p for p in ls.person.getIDList() if place_of(p) == "sidewalk"
                  and moveto_keeps_direction(p)][:1 if k >= 600 else 0]:
            began = time.perf_counter()
            calls[name](p)
            times[f"{name} call"].append(time.perf_counter() - began)
            ls.person.setSpeed(p, -1.0)  # not held: only the call's cost is wanted
        began = time.perf_counter()
        ls.simulationStep()
        if k >= 600:  # traffic built up for 60 s
            times[f"{name} step after"].append(time.perf_counter() - began)
    step_s = statistics.median(times["none step after"])
    return {"step_us": 1e6 * step_s,
            **{key: statistics.median(t) / step_s for key, t in times.items() if t}}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="crowd runs per method")
    parser.add_argument("--steps", type=int, default=30, help="steps of calls per trial")
    parser.add_argument("--json", type=Path, help="write the trials, totals and costs here")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="person-moves-") as tmp:
        report(Path(tmp), args)
    return 0


def report(work: Path, args: argparse.Namespace) -> None:
    """Build the network in `work`, run and print the trials and the costs."""
    walk, crowd = work / "walk.rou.xml", work / "crowd.rou.xml"
    walk.write_text(f"<routes>{PERSONS}</routes>")
    crowd.write_text(f"<routes>{CROWD}</routes>")
    common = {"net": str(build_network(work)), "steps": args.steps, "seed": 1}
    trials: list[tuple[dict[str, Any], float | None]] = []
    for person in ("fwd", "bwd", "uturn"):
        alone = forked(run, {**common, "routes": str(walk), "person": person,
                             "place": "none", "at_s": -1.0, "method": ALONE})[1]
        trials += [({**common, "routes": str(walk), "person": person, "place": place,
                     "at_s": at_s, "method": method}, alone["t_s"])
                   for at_s, place in moments(alone["walk"]) if place in PLACES
                   for method in METHODS]
    trials += [({**common, "routes": str(crowd), "person": "crowd", "place": "any",
                 "seed": seed, "method": method}, None)
               for seed in range(1, args.seeds + 1) for method in CROWD_METHODS]
    results: list[dict[str, Any]] = []
    totals: dict[str, Counter[str]] = {}
    for trial, alone_s in trials:
        result = run_trial(trial, alone_s)
        results.append(result)
        totals.setdefault(label(trial["method"]), Counter())[
            f"{trial['place']} {result['outcome'].split(':')[0].split(' -')[0]}"] += 1
        print(f"{label(trial['method']):58} {trial['person']:5} {trial['place']:11} "
              f"{trial.get('at_s', 0.0):5.1f} s  {result['outcome']}  (calls "
              f"{result.get('calls', '?')}, at most {result.get('away_m', math.nan):.2f} m "
              "from the start while called)", flush=True)
    print("\ntotals (place outcome: trials)")
    for name, counts in totals.items():
        print(f"{name:58} " + ", ".join(f"{k}: {v}" for k, v in sorted(counts.items())))
    cost = forked(costs, (common["net"], str(crowd)))[1]
    print(f"\ncosts, as ratios to one simulationStep of the crowd ({cost['step_us']:.0f} us):")
    for key, value in cost.items():
        if key != "step_us":
            print(f"  {key:35} {value:.3f}")
    if args.json:
        args.json.write_text(json.dumps({"trials": results, "totals": totals, "costs": cost},
                                        indent=1))


if __name__ == "__main__":
    sys.exit(main())
