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
    `root`, naming the other fields at fault.

    An unknown key comes first: it is usually the misspelling of the field reported missing,
    which is then not reported again.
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
    others = _other_fields(root, errors, loc)
    if others:
        listed = ", ".join(others[:3])
        if len(others) > 3:
            listed += f" and {len(others) - 3} other field{'s' if len(others) > 4 else ''}"
        message += f" (also wrong: {listed})"
    return InputError(message, source=path, field=field_path(loc) or None,
                      line=line_of(node, loc))


def _other_fields(root: type[BaseModel], errors: Sequence[Any], first: list[int | str]
                  ) -> list[str]:
    """The fields of `errors` at fault besides `first` (the field of ``errors[0]``), once
    each, in order. A required field reported missing where an unknown key beside it
    misspells it is the same mistake, and so are the errors of the other members of a
    union the first error is in (the alternatives the input did not choose)."""
    misspelt = set()
    for error in errors:
        if error["type"] == "extra_forbidden":
            loc, _ = _without_members(root, [k for k in error["loc"]
                                             if isinstance(k, int | str)])
            close = _closest(str(loc[-1]), _known_keys(root, error))
            if close is not None:
                misspelt.add(field_path([*loc[:-1], close]))
    _, chosen = _without_members(root, [k for k in errors[0]["loc"] if isinstance(k, int | str)])
    out: list[str] = []
    for error in errors[1:]:
        loc, members = _without_members(root, [k for k in error["loc"]
                                               if isinstance(k, int | str)])
        name = field_path(loc)
        alternative = any(site == at and member != which for site, member in members
                          for at, which in chosen)  # another member of the first's union
        if (loc == first or name in out or alternative or not name
                or (error["type"] == "missing" and name in misspelt)):
            continue
        out.append(name)
    return out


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
    """A location as a scenario writer names it: `cybercars[0].route.edges`; a key that is
    not a name is quoted (`cybercars[0]['\\n']`), so that the message stays on one line and
    says which key."""
    out = ""
    for key in loc:
        if isinstance(key, int):
            out += f"[{key}]"
        elif not _NAME.fullmatch(str(key)):
            out += f"[{str(key)!r}]"
        else:
            out += f".{key}" if out else str(key)
    return out


_NAME = re.compile(r"[A-Za-z_][\w\-]*")
"""A key written as it is in a field's path."""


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


def _known_keys(root: type[BaseModel], error: Mapping[str, Any]) -> list[str]:
    """The keys the schema section holding the field of `error` accepts (for "did you
    mean" hints and the list of expected keys).

    In a union, pydantic's location names the member after the field: by its `type` for a
    registered kind (that member's keys), by its class name otherwise (a trigger: the keys
    of every member, for the input says nothing of which one it meant).
    """
    loc = [k for k in error["loc"] if isinstance(k, int | str)]
    models = [root]
    for key in loc[:-1]:
        if isinstance(key, int):
            continue
        if any(key == getattr(m, "kind", None) for m in models):
            models = [m for m in models if key == getattr(m, "kind", None)]
            continue
        if any(key == m.__name__ for m in models):
            continue  # an untagged union: all its members stay
        field = models[0].model_fields.get(key)
        if field is None:
            return []
        models = list(_sections_of(field.annotation))
        if not models:
            return []
    return sorted({name for m in models for name in m.model_fields})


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
        known = _known_keys(root, error)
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
