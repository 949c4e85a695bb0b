"""The incidents of a run, as a safety review lists them: every collision, conflict,
emergency stop, degraded-mode episode (a stall among them) and scripted actor's start, with
when and where it happened, the speeds, and one plain sentence, from the run's records.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from cosim.footprints import Outline, footprint_gaps
from cosim.metrics.collisions import classify
from cosim.metrics.safety import STANDING_MPS, emergency_stop_episodes
from cosim.metrics.tracking import cybercar_rows
from cosim.metrics.truth import EgoTrack, as_neighbour_arrays


@dataclass(frozen=True)
class Incident:
    """One incident of a run.

    Attributes:
        t_s: when [s] (a conflict: its least TTC; an emergency stop: its start).
        cybercar: the cybercar it happened to.
        kind: ``collision``, ``conflict``, ``emergency stop``, ``degraded``, ``stall`` or
            ``scripted actor``.
        x_m, y_m: where the cybercar was (net frame) [m], None when it had not driven.
        description: what happened, in one sentence.
    """

    t_s: float
    cybercar: str
    kind: str
    x_m: float | None
    y_m: float | None
    description: str


def run_incidents(table: pa.Table, events: Sequence[Mapping[str, Any]],
                  cars: Sequence[str], neighbours: pa.Table | None = None,
                  bodies: Mapping[str, Outline] | None = None) -> list[Incident]:
    """The incidents of a run in time order (then by cybercar), from its trajectories and
    its events (conflicts included); with the road users around the cybercars and their
    bodies, a scripted actor's incident says how close the cybercar came to it and whether
    it stopped for it (`actor_outcome`)."""
    tracks = {}
    for car in cars:
        rows = cybercar_rows(table, car)
        if rows.num_rows:
            tracks[car] = tuple(rows[c].to_numpy() for c in ("t", "x", "y", "speed"))
    out: list[Incident] = []

    def add(t_s: float, car: str, kind: str, text: str) -> None:
        where: tuple[float | None, float | None] = (None, None)
        if car in tracks:
            t, x, y, _ = tracks[car]
            where = (float(np.interp(t_s, t, x)), float(np.interp(t_s, t, y)))
        out.append(Incident(t_s, car, kind, *where, text))

    for event in events:
        car = str(event.get("cybercar", ""))
        kind = event.get("type")
        if car not in cars:
            continue
        if kind == "collision":
            add(float(event["t"]), car, "collision", _collision_text(event))
        elif kind == "conflict":
            at = float(event.get("t_min_ttc_s", event["t"]))
            add(at, car, "conflict", _conflict_text(event))
        elif kind == "degraded":
            reason = str(event.get("reason"))
            stall = reason == "stalled"
            add(float(event["t"]), car, "stall" if stall else "degraded",
                _degraded_text(car, reason, event.get("speed_limit_mps")))
        elif kind == "actor_start":
            actor, start = str(event.get("actor")), float(event["t"])
            text = f"scripted actor {actor} starts (its trigger on {car} fired)"
            if neighbours is not None and bodies is not None and car in bodies:
                text += actor_outcome(cybercar_rows(table, car), neighbours, car, actor,
                                      bodies[car], start)
            add(start, car, "scripted actor", text)
    for car, (t, _, _, speed) in tracks.items():
        for start, _, v0, peak in emergency_stop_episodes(t, speed):
            add(start, car, "emergency stop",
                f"{car} braked at up to {peak:.1f} m/s² from {v0:.1f} m/s")
    return sorted(out, key=lambda i: (i.t_s, i.cybercar, i.kind))


def _speed_of(value: Any) -> str:
    return f"{float(value):.1f} m/s" if isinstance(value, int | float) else "an unknown speed"


def _collision_text(event: Mapping[str, Any]) -> str:
    car, other, kind = event.get("cybercar"), event.get("other"), event.get("kind")
    speed = event.get("cybercar_speed_mps")
    moving = (f"moving at {_speed_of(speed)}" if isinstance(speed, int | float)
              and speed >= STANDING_MPS else "standing")
    return (f"{car}, {moving}, touched {kind} {other} ({_speed_of(event.get('other_speed_mps'))})"
            f": {classify(event).replace('_', ' ')}")


def _conflict_text(event: Mapping[str, Any]) -> str:
    car, other, kind = event.get("cybercar"), event.get("other"), event.get("kind")
    speed = event.get("cybercar_speed_mps")
    ego = (f"{car} standing" if isinstance(speed, int | float) and speed < STANDING_MPS
           else f"{car} at {_speed_of(speed)}")
    ttc = event.get("min_ttc_s")
    ttc_text = f"{float(ttc):.2f} s" if isinstance(ttc, int | float) else "under 1.5 s"
    return (f"{kind} {other} at {_speed_of(event.get('other_speed_mps'))} came within "
            f"{ttc_text} of collision with {ego}")


def _degraded_text(car: str, reason: str, limit: Any) -> str:
    if reason == "stalled":
        return f"{car} stalled: no progress while free to move, it stops on its path"
    keeps = ("and stops" if not isinstance(limit, int | float) or limit <= 0.0
             else f"and slows to {float(limit):.1f} m/s")
    return f"{car} enters degraded mode ({reason}) {keeps}"


STOPPED_FOR_M = 10.0
"""A cybercar that comes to a stop with the actor this near has stopped for it [m]."""


def actor_outcome(rows: pa.Table, neighbours: pa.Table, car: str, actor: str, body: Outline,
                  start_s: float) -> str:
    """What came of a scripted actor from `start_s` on: the cybercar's closest approach to
    it (footprint to footprint) and when, and whether it stopped for it (came to a stand
    with the actor within `STOPPED_FOR_M`) and how far short; as the end of a sentence."""
    users = as_neighbour_arrays(neighbours, car)
    keep = np.flatnonzero((users.other == actor) & (users.t >= start_s - 1e-9))
    if not len(keep) or rows.num_rows < 2:
        return "; the cybercar never had it in its surroundings"
    theirs = users.take(keep)
    t = theirs.t
    track = EgoTrack(rows["t"].to_numpy(), rows["x"].to_numpy(), rows["y"].to_numpy(),
                     rows["heading"].to_numpy(), rows["speed"].to_numpy(), body)
    at = track.sample(t)
    gaps = footprint_gaps(at.footprints(), theirs.footprints)
    k = int(np.argmin(gaps))
    text = f"; closest approach {gaps[k]:.2f} m at {t[k]:.1f} s"
    stood = np.flatnonzero((at.speed < STANDING_MPS) & (gaps <= STOPPED_FOR_M))
    if len(stood):
        j = int(stood[0])
        return text + f"; {car} stopped {gaps[j]:.2f} m short of it at {t[j]:.1f} s"
    return text + f"; {car} did not stop for it"
