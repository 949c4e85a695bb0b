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
"""

from __future__ import annotations

import functools
import inspect
import operator
import typing
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Annotated, Any, ClassVar, Generic, Literal, TypeVar

from pydantic import BaseModel, Field, GetCoreSchemaHandler
from pydantic_core import CoreSchema

from cosim.spec import StrictModel


class Kind(StrictModel):
    """Base of a registered kind."""

    kind: ClassVar[str]
    """The name it is registered under: the value of its `type` field."""


K = TypeVar("K", bound=Kind)


class Registry(Generic[K]):
    """The kinds of one list of a scenario, by name, in the order they were registered.

    Args:
        base: the class every kind derives from.
        what: what a kind is, for error messages (`fault`, `event`).
    """

    def __init__(self, base: type[Kind], what: str) -> None:
        self.base = base
        self.what = what
        self._kinds: dict[str, type[K]] = {}
        self._models: list[type[BaseModel]] = []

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

    def used_by(self, model: type[BaseModel]) -> None:
        """Rebuild `model` whenever a kind is registered (a model with a field of this
        registry's union)."""
        self._models.append(model)

    @contextmanager
    def scope(self) -> Iterator[None]:
        """A block whose registrations are forgotten at its end (for tests and notebooks
        that add a kind without leaving it to the rest of the process)."""
        before = dict(self._kinds)
        try:
            yield
        finally:
            if self._kinds != before:
                self._kinds = before
                self._rebuild()

    def _rebuild(self) -> None:
        for model in self._models:
            model.model_rebuild(force=True)

    def __get_pydantic_core_schema__(self, source: Any, handler: GetCoreSchemaHandler
                                     ) -> CoreSchema:
        return handler.generate_schema(self.union())


def expand(annotation: object) -> object:
    """`annotation` with the union of a registry's kinds in place of `Annotated[Base,
    registry]`: what a field validates as, for code that reads annotations (the reference,
    the "did you mean" hints)."""
    if typing.get_origin(annotation) is Annotated:
        for meta in typing.get_args(annotation)[1:]:
            if isinstance(meta, Registry):
                return meta.union()
    return annotation
