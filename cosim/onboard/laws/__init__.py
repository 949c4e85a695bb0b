"""Anticollision laws, by name: the shipped ones, those registered in Python
(`register_law`), those declared by installed packages as entry points of the group
`cosim.anticollision_laws`, and any `package.module:Class` a scenario names.

    @register_law("my_law")
    class MyLaw:
        def __init__(self, config, *, threshold_s=2.0): ...
        def plan(self, situation): ...   # -> Decision

The laws of cosim:

- `careful`: anticipates: predicted paths of the tracked road users with their
  uncertainty, passing speed from the lateral clearance, following a road user walking
  ahead, comfortable jerk-limited braking (`careful.py`);
- `stop_in_corridor`: the seed's law: the stopping-distance law on the corridor ahead, stop
  short of what is, or will be, in it, move off once it has stayed clear
  (`stop_in_corridor.py`);
- `off`: no anticollision (the tracker does not run; the cybercar ignores obstacles).

What a law is fed and returns: `cosim.onboard.law`.
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from importlib.metadata import entry_points
from typing import Any, cast

from cosim.onboard.law import (
    FREE,
    AnticollisionLaw,
    Decision,
    LawChoice,
    LawError,
    LawFactory,
    Situation,
    VehicleLimits,
)
from cosim.onboard.laws.careful import Careful
from cosim.onboard.laws.stop_in_corridor import StopInCorridor
from cosim.registry import ANTICOLLISION_LAWS
from cosim.registry import LAW_ENTRY_POINTS as ENTRY_POINTS

OFF = "off"
"""The name that turns anticollision off."""

LAWS: dict[str, LawFactory] = {}
"""The laws registered in this process, by name."""


def register_law(name: str) -> Callable[[LawFactory], LawFactory]:
    """Decorator registering a law class (or any factory taking ``(config, **params)``)
    under `name`.

    Raises:
        ValueError: a name registered already, or `off`.
    """

    def add(make: LawFactory) -> LawFactory:
        if name in LAWS or name == OFF:
            raise ValueError(f"anticollision law {name!r} is registered already")
        LAWS[name] = make
        if name not in ANTICOLLISION_LAWS:  # cosim's own laws the schema knows already
            ANTICOLLISION_LAWS.add(name)
        return make

    return add


@contextmanager
def law_scope() -> Iterator[None]:
    """A block whose registered laws are forgotten at its end."""
    with ANTICOLLISION_LAWS.scope_with(LAWS):
        yield


class LawConfigError(ValueError):
    """A scenario's law that cannot be used: no such law (`field` "law"), or it refuses
    its params (`field` "params")."""

    def __init__(self, message: str, field: str) -> None:
        super().__init__(message)
        self.field = field


def resolve_law(name: str) -> LawFactory:
    """What makes the law `name`: a registered law, an installed package's entry point,
    or `package.module:Class`.

    Raises:
        LawConfigError: no such law, or its module cannot be imported (one line, saying
            which and why).
    """
    if name in LAWS:
        return LAWS[name]
    found = [ep for ep in entry_points(group=ENTRY_POINTS) if ep.name == name]
    make: Any
    try:
        if found:
            make = found[0].load()
        elif ":" in name:
            module, _, attribute = name.partition(":")
            make = importlib.import_module(module)
            for part in attribute.split("."):
                make = getattr(make, part)
        else:
            known = sorted({*LAWS, OFF, *(ep.name for ep in entry_points(group=ENTRY_POINTS))})
            raise LawConfigError(f"unknown anticollision law {name!r}; known: "
                                 f"{', '.join(known)}, or package.module:Class", "law")
    except (ImportError, AttributeError) as exc:
        raise LawConfigError(f"cannot load anticollision law {name!r}: "
                             f"{type(exc).__name__}: {exc}", "law") from None
    if not callable(make):
        raise LawConfigError(f"anticollision law {name!r} is a {type(make).__name__}, not "
                             "a class or function", "law")
    return cast(LawFactory, make)


def choose_law(name: str, params: Mapping[str, Any]) -> LawChoice:
    """The law `name` with `params` (checked with `check_law` once it has its config).

    Raises:
        LawConfigError: see `resolve_law`.
    """
    return LawChoice(name, resolve_law(name), tuple(sorted(params.items())))


def check_law(config: Any) -> None:
    """Build the law of `config` (an `AnticollisionConfig`) once, so that a law that
    refuses its params, or makes something without a `plan(situation)` method, is refused
    before the run.

    Raises:
        LawConfigError: it cannot be built, naming the law and why.
    """
    name = config.law.name
    try:
        law = config.law.build(config)
    except Exception as exc:
        raise LawConfigError(f"anticollision law {name!r} refused its params: "
                             f"{type(exc).__name__}: {exc}", "params") from None
    plan = getattr(law, "plan", None)
    try:
        arity = len(inspect.signature(plan).parameters) if callable(plan) else -1
    except (TypeError, ValueError):
        arity = 1  # a builtin without a signature: let it be
    if arity != 1:
        raise LawConfigError(f"anticollision law {name!r} makes a {type(law).__name__} "
                             "without a plan(situation) method", "law")


register_law("stop_in_corridor")(StopInCorridor)
register_law("careful")(Careful)

__all__ = [
    "ENTRY_POINTS",
    "FREE",
    "LAWS",
    "OFF",
    "AnticollisionLaw",
    "Careful",
    "Decision",
    "LawChoice",
    "LawConfigError",
    "LawError",
    "LawFactory",
    "Situation",
    "StopInCorridor",
    "VehicleLimits",
    "check_law",
    "choose_law",
    "law_scope",
    "register_law",
    "resolve_law",
]
