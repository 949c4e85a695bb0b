"""Kinds registered by name: what a scenario's `faults` and `events` lists can hold.

A kind is one pydantic model whose `type` field is the literal of its name, registered with
its registry's decorator (as IR-SIM's `@register_kinematics("diff")`), in a module of its
own:

    @register_fault("gps_offset")
    class GpsOffsetFault(CybercarFault):
        type: Literal["gps_offset"]
        ...

In a model, `Annotated[Base, REGISTRY]` validates as the discriminated union, on `type`, of
the kinds registered so far; the JSON schema and the generated reference list them, and an
unknown `type` is refused naming the kinds expected. Registering a kind rebuilds the models
that use the registry (`used_by`), so a kind registered after the scenario was defined is
one as well.

Some kinds are implemented where the schema may not look (a localisation mode is onboard
code, which the scenario must not load): a `Names` registry holds only their names, and
validates a field as one of them; the code that implements a kind adds its name when it
registers it (`cosim.onboard.localisation.register_mode` for `LOCALISATION_MODES`).
"""

from __future__ import annotations

import functools
import inspect
import operator
import typing
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from importlib.metadata import entry_points
from typing import Annotated, Any, ClassVar, Generic, Literal, TypeVar

from pydantic import BaseModel, Field, GetCoreSchemaHandler
from pydantic_core import CoreSchema

from cosim.spec import StrictModel


class Kind(StrictModel):
    """Base of a registered kind."""

    kind: ClassVar[str]
    """The name it is registered under: the value of its `type` field."""


K = TypeVar("K", bound=Kind)


class _SchemaPart:
    """What a registry and a names list share: the models whose fields use it, rebuilt when
    it changes, and a scope that forgets what was added in it."""

    def __init__(self) -> None:
        self._models: list[type[BaseModel]] = []

    def used_by(self, model: type[BaseModel]) -> None:
        """Rebuild `model` whenever a kind or name is added (a model with a field of this
        registry's type)."""
        self._models.append(model)

    @contextmanager
    def scope(self) -> Iterator[None]:
        """A block whose additions are forgotten at its end (for tests and notebooks that
        add a kind without leaving it to the rest of the process)."""
        before = self._state()
        try:
            yield
        finally:
            if self._state() != before:
                self._restore(before)
                self._rebuild()

    def _state(self) -> Any:
        raise NotImplementedError

    def _restore(self, state: Any) -> None:
        raise NotImplementedError

    def _type(self) -> object:
        raise NotImplementedError

    def _rebuild(self) -> None:
        for model in self._models:
            model.model_rebuild(force=True)

    def __get_pydantic_core_schema__(self, source: Any, handler: GetCoreSchemaHandler
                                     ) -> CoreSchema:
        return handler.generate_schema(self._type())


class Registry(_SchemaPart, Generic[K]):
    """The kinds of one list of a scenario, by name, in the order they were registered.

    Args:
        base: the class every kind derives from.
        what: what a kind is, for error messages (`fault`, `event`).
    """

    def __init__(self, base: type[Kind], what: str) -> None:
        super().__init__()
        self.base = base
        self.what = what
        self._kinds: dict[str, type[K]] = {}

    def register(self, name: str) -> Callable[[type[K]], type[K]]:
        """Decorator registering a kind under `name`.

        Raises:
            TypeError: a class that does not derive from the base, leaves one of its
                abstract methods undefined, or whose `type` field is not `Literal[name]`.
            ValueError: a name registered already.
        """

        def add(kind: type[K]) -> type[K]:
            if not issubclass(kind, self.base):
                raise TypeError(f"{kind.__name__} must derive from {self.base.__name__}")
            if inspect.isabstract(kind):
                raise TypeError(f"{kind.__name__} must define "
                                f"{', '.join(sorted(kind.__abstractmethods__))}")
            field = kind.model_fields.get("type")
            tag = field.annotation if field is not None else None
            if typing.get_origin(tag) is not Literal or typing.get_args(tag) != (name,):
                raise TypeError(f"{kind.__name__} must have a field `type: Literal[{name!r}]`")
            if name in self._kinds:
                raise ValueError(f"{self.what} kind {name!r} is registered already "
                                 f"({self._kinds[name].__name__})")
            kind.kind = name
            self._kinds[name] = kind
            self._rebuild()
            return kind

        return add

    def kinds(self) -> tuple[type[K], ...]:
        """The registered kinds, in registration order."""
        return tuple(self._kinds.values())

    def union(self) -> object:
        """The type a list item validates as: the discriminated union of the kinds."""
        members = functools.reduce(operator.or_, self.kinds())
        return Annotated[members, Field(discriminator="type")]

    def _state(self) -> dict[str, type[K]]:
        return dict(self._kinds)

    def _restore(self, state: dict[str, type[K]]) -> None:
        self._kinds = state

    def _type(self) -> object:
        return self.union()


class Names(_SchemaPart):
    """The names of the kinds of one scenario field, in the order they were added, when the
    kinds themselves live where the schema must not look.

    In a model, `Annotated[str, NAMES]` validates as the literal of the names added so far:
    the JSON schema and the generated reference list them, and an unknown name is refused
    naming the expected ones.

    Args:
        what: what a name names, for error messages (`localisation mode`).
        names: the names the schema knows without loading their code (cosim's own).
    """

    def __init__(self, what: str, names: tuple[str, ...]) -> None:
        super().__init__()
        self.what = what
        self._names = list(names)

    def add(self, name: str) -> None:
        """Accept `name` from now on (a kind its code has just registered).

        Raises:
            ValueError: a name added already.
        """
        if name in self._names:
            raise ValueError(f"{self.what} {name!r} is known already")
        self._names.append(name)
        self._rebuild()

    def names(self) -> tuple[str, ...]:
        """The names, in the order they were added."""
        return tuple(self._names)

    def __contains__(self, name: object) -> bool:
        return name in self._names

    def literal(self) -> object:
        """The type a field validates as: the literal of the names."""
        return Literal[tuple(self._names)]

    def _state(self) -> list[str]:
        return list(self._names)

    def _restore(self, state: list[str]) -> None:
        self._names = state

    def _type(self) -> object:
        return self.literal()

    @contextmanager
    def scope_with(self, table: dict[str, Any]) -> Iterator[None]:
        """`scope`, restoring too the `table` of what implements the names (a localisation
        mode's factory, a law's class) at its end."""
        before = dict(table)
        with self.scope():
            try:
                yield
            finally:
                table.clear()
                table.update(before)


LOCALISATION_MODES = Names("localisation mode", ("ekf", "gps_odometry", "odometry",
                                                 "ground_truth"))
"""The localisation modes a scenario can name: cosim's own, and those registered since
with `cosim.onboard.localisation.register_mode`."""


ANTICOLLISION_LAWS = Names("anticollision law", ("stop_in_corridor", "careful", "off"))
"""The anticollision laws a scenario can name besides `package.module:Class` and installed
packages' entry points: cosim's own, and those registered since with
`cosim.onboard.laws.register_law`."""

LAW_ENTRY_POINTS = "cosim.anticollision_laws"
"""The entry-point group through which an installed package adds anticollision laws."""


def check_law_name(name: str) -> str:
    """`name` if a scenario may name it as an anticollision law: a known one, an installed
    package's entry point, or `package.module:Class` (whether that imports is checked when
    the run is prepared).

    Raises:
        ValueError: otherwise, listing the known laws.
    """
    if name in ANTICOLLISION_LAWS or _is_import_path(name):
        return name
    installed = [ep.name for ep in entry_points(group=LAW_ENTRY_POINTS)]
    if name in installed:
        return name
    known = ", ".join(repr(n) for n in (*ANTICOLLISION_LAWS.names(), *installed))
    raise ValueError(f"unknown anticollision law {name!r}: expected {known}, or "
                     "'package.module:Class'")


def _is_import_path(name: str) -> bool:
    module, sep, attribute = name.partition(":")
    return bool(sep) and all(part.isidentifier() for part in
                             (*module.split("."), *attribute.split(".")))


def expand(annotation: object) -> object:
    """`annotation` with the union of a registry's kinds in place of `Annotated[Base,
    registry]` (the literal of the names for a `Names`): what a field validates as, for
    code that reads annotations (the reference, the "did you mean" hints)."""
    if typing.get_origin(annotation) is Annotated:
        for meta in typing.get_args(annotation)[1:]:
            if isinstance(meta, Registry):
                return meta.union()
            if isinstance(meta, Names):
                return meta.literal()
    return annotation


def field_type(annotation: object, metadata: list[Any]) -> object:
    """What a model field validates as, given pydantic's split of it (`FieldInfo.annotation`
    and `.metadata`): `expand(annotation)`, or the literal of the names of a `Names` the
    field is annotated with."""
    for meta in metadata:
        if isinstance(meta, Names):
            return meta.literal()
    return expand(annotation)
