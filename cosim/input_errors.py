"""Validation errors of a scenario file as one line: the file, the line, the field, what was
expected, and for an unknown key the field it most likely misspells.
"""

from __future__ import annotations

import difflib
import re
import typing
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from cosim.errors import InputError
from cosim.registry import expand
from cosim.yaml_input import line_of, read_yaml


def input_error(exc: ValidationError, root: type[BaseModel], path: Path,
                node: yaml.Node | None) -> InputError:
    """The first of the errors of validating the file at `path` (parsed as `node`) as a
    `root`, with how many more there are.

    An unknown key comes first: it is usually the misspelling of the field reported missing.
    """
    errors = _best_members(root, exc.errors())
    errors.sort(key=lambda e: e["type"] != "extra_forbidden")
    first = errors[0]
    loc, _ = _without_members(root, [k for k in first["loc"] if isinstance(k, int | str)])
    message = _describe(root, first)
    named = _NAMED_FIELD.match(message)
    if named is not None:  # a check of several fields names the one at fault first
        inner = _parse_path(named.group(1))
        if inner[:len(loc)] == loc:
            loc, message = inner, message[named.end():]
    more = f" [+{len(errors) - 1} more]" if len(errors) > 1 else ""
    return InputError(message + more, source=path, field=field_path(loc) or None,
                      line=line_of(node, loc))


def with_line(exc: InputError) -> InputError:
    """`exc` with the line of its field in its scenario file, when it names a field of the
    file but no line (a check made after the file was read: routes, poles, departures)."""
    if exc.line is not None or exc.source is None or exc.field is None:
        return exc
    if not _WHOLE_PATH.fullmatch(exc.field):
        return exc  # a command-line option, say
    try:
        _, node = read_yaml(Path(exc.source))
    except (InputError, OSError):
        return exc
    line = line_of(node, _parse_path(exc.field))
    if line is None:
        return exc
    return InputError(exc.message, source=exc.source, field=exc.field, line=line)


_NAMED_FIELD = re.compile(r"([A-Za-z_]\w*(?:\[\d+\]|\.[A-Za-z_]\w*)*): ")
"""A message that begins with the path of the field at fault (``cybercars[0].depart_s: ``)."""
_WHOLE_PATH = re.compile(r"[A-Za-z_]\w*(?:\[\d+\]|\.[A-Za-z_]\w*)*")


def _parse_path(text: str) -> list[int | str]:
    """``cybercars[0].depart_s`` as a location: ``["cybercars", 0, "depart_s"]``."""
    return [int(index) if index else name
            for name, index in re.findall(r"([A-Za-z_]\w*)|\[(\d+)\]", text)]


def field_path(loc: Sequence[int | str]) -> str:
    """A location as a scenario writer names it: `cybercars[0].route.edges`."""
    out = ""
    for key in loc:
        out += f"[{key}]" if isinstance(key, int) else (f".{key}" if out else str(key))
    return out


def _best_members(root: type[BaseModel], errors: Sequence[Any]) -> list[Any]:
    """The errors, those of a union member left out where another member of the same union
    fits the input better (has fewer errors): a trigger written ``time_s: .inf`` is a bad
    time trigger, not a time-to-arrival trigger with an unknown key."""
    placed = []
    counts: dict[tuple[Any, ...], dict[str, int]] = {}
    for error in errors:
        _, members = _without_members(root, [k for k in error["loc"] if isinstance(k, int | str)])
        placed.append((error, members))
        for site, member in members:
            per_member = counts.setdefault(site, {})
            per_member[member] = per_member.get(member, 0) + 1
    best = {site: min(per_member.values()) for site, per_member in counts.items()}
    return [error for error, members in placed
            if all(counts[site][member] == best[site] for site, member in members)]


def _without_members(root: type[BaseModel], loc: Sequence[int | str]
                     ) -> tuple[list[int | str], list[tuple[tuple[Any, ...], str]]]:
    """`loc` as the file has it, without the union members pydantic names in it (an
    event's kind, a trigger's class), and those members: (where, which)."""
    models = [root]
    kept: list[int | str] = []
    members: list[tuple[tuple[Any, ...], str]] = []
    for key in loc:
        if isinstance(key, int):
            kept.append(key)
            continue
        named = [m for m in models if key in (getattr(m, "kind", None), m.__name__)]
        if named and len(models) > 1:
            members.append((tuple(kept), key))
            models = named
            continue
        kept.append(key)
        field = models[0].model_fields.get(key) if models else None
        models = list(_sections_of(field.annotation)) if field is not None else []
    return kept, members


def _model_at(root: type[BaseModel], loc: Sequence[int | str]) -> type[BaseModel] | None:
    """The schema section that holds the field at `loc` (for "did you mean" hints).

    In a union, pydantic's location names the member after the field: by its `type` for a
    registered kind, by its class name otherwise.
    """
    models = [root]
    for key in loc[:-1]:
        if isinstance(key, int):
            continue
        named = [m for m in models if key in (getattr(m, "kind", None), m.__name__)]
        if named:
            models = named
            continue
        field = models[0].model_fields.get(key)
        if field is None:
            return None
        models = list(_sections_of(field.annotation))
        if not models:
            return None
    return models[0]


def _sections_of(annotation: object) -> Iterator[type[BaseModel]]:
    """The schema sections an annotation can hold (the members of a union, the items of a
    list)."""
    annotation = expand(annotation)
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        yield annotation
        return
    for arg in typing.get_args(annotation):
        yield from _sections_of(arg)


def _closest(key: str, known: Sequence[str]) -> str | None:
    """The known field most like `key`, whole or by one of its words (`sped` -> speed)."""

    def score(name: str) -> float:
        parts = [name, *name.split("_")]
        return max(difflib.SequenceMatcher(None, key, part).ratio() for part in parts)

    best = max(known, key=score, default=None)
    return best if best is not None and score(best) >= 0.75 else None


def _describe(root: type[BaseModel], error: Mapping[str, Any]) -> str:
    loc = [k for k in error["loc"] if isinstance(k, int | str)]
    kind = error["type"]
    if kind == "extra_forbidden":
        model = _model_at(root, loc)
        known = sorted(model.model_fields) if model is not None else []
        close = _closest(str(loc[-1]), known)
        hint = f" (did you mean {close!r}?)" if close else ""
        return f"unknown key{hint}; expected one of: {', '.join(known)}"
    message = str(error["msg"])
    if message.startswith("Value error, "):
        message = message[len("Value error, "):]
    if kind == "missing":
        return "required field is missing"
    value = error.get("input")
    if "input" in error and not isinstance(value, dict | list):
        shown = repr(value)
        if len(shown) <= 60:
            message += f" (got {shown})"
    return message
