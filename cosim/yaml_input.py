"""Scenario files as YAML: read with a key given twice refused, the line of any field found
again from its location, and fields replaced by their dotted path before validation.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from cosim.errors import InputError

MAX_FILE_BYTES = 10 * 1024 * 1024
"""Largest scenario file read (10 MB; the largest shipped is a few kB)."""

_BaseLoader: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # the C parser if built


class _UniqueKeyLoader(_BaseLoader):  # type: ignore[misc]
    """Safe YAML loader that refuses a key given twice in one mapping, and a key that is
    not a plain value; merge keys (``<<: *defaults``) work as in YAML 1.1."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: set[object] = set()
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=deep)
            try:
                given_twice = key in seen
            except TypeError:
                raise yaml.constructor.ConstructorError(
                    None, None, "a key must be a plain value (a name or a number), not a "
                    "list or a mapping", key_node.start_mark) from None
            if given_twice:
                raise yaml.constructor.ConstructorError(
                    None, None, f"key {key!r} is given twice", key_node.start_mark
                )
            seen.add(key)
        return super().construct_mapping(node, deep=deep)  # type: ignore[no-any-return]


def read_yaml(path: Path) -> tuple[Any, yaml.Node | None]:
    """The data of a YAML file, and its node tree (which knows the line of every value).

    Raises:
        InputError: a file that cannot be read, is not a regular file, or is larger than
            `MAX_FILE_BYTES`; a syntax error (with its line); a key given twice in one
            mapping, or one that is not a plain value; nesting too deep to read.
    """
    try:
        if not path.is_file():
            raise InputError("file not found" if not path.exists() else
                             "not a regular file", source=path)
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise InputError(f"{size / 1e6:.1f} MB: larger than the {MAX_FILE_BYTES >> 20} MB "
                             "a scenario file may be", source=path)
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read the file ({exc})", source=path) from None
    loader = _UniqueKeyLoader(text)
    try:
        node = loader.get_single_node()
        data = loader.construct_document(node) if node is not None else None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        raise InputError(f"YAML syntax error: {exc.problem or exc}", source=path,
                         line=line) from None
    except yaml.YAMLError as exc:
        raise InputError(f"YAML error: {exc}", source=path) from None
    except RecursionError:
        raise InputError("nested too deep to read", source=path) from None
    finally:
        loader.dispose()
    return data, node


def line_of(node: yaml.Node | None, loc: Sequence[int | str]) -> int | None:
    """1-based line of the YAML node at `loc`, or of the deepest ancestor found."""
    line = node.start_mark.line + 1 if node is not None else None
    for key in loc:
        if isinstance(node, yaml.MappingNode):
            match = [v for k, v in node.value if k.value == key]
            if not match:
                keys = [k for k, _ in node.value if k.value == key]
                return keys[0].start_mark.line + 1 if keys else line
            node = match[0]
        elif isinstance(node, yaml.SequenceNode) and isinstance(key, int):
            if key >= len(node.value):
                return line
            node = node.value[key]
        else:
            return line
        line = node.start_mark.line + 1
    return line


def set_field(data: dict[str, Any], dotted: str, value: Any) -> None:
    """Set a field of raw scenario data by its dotted path, in place.

    ``seed``, ``demand.vehicles_per_hour``, ``cybercars.0.cruise_speed_mps``; ``*`` stands
    for every item of a list: ``cybercars.*.localisation.mode``. Missing sections are
    created; the result is validated with the rest of the scenario.

    Raises:
        InputError: a path that runs through something that is not a section or a list.
    """
    keys = dotted.split(".")
    if not all(keys):
        raise InputError(f"bad field path {dotted!r}", field=dotted)
    _set(data, keys, value, dotted)


def _set(node: Any, keys: list[str], value: Any, dotted: str) -> None:
    key, rest = keys[0], keys[1:]
    if isinstance(node, list):
        if key == "*":
            targets = range(len(node))
        elif key.isdigit() and int(key) < len(node):
            targets = range(int(key), int(key) + 1)
        else:
            raise InputError(f"no item {key!r} in the list at {dotted!r}", field=dotted)
        for i in targets:
            if rest:
                _set(node[i], rest, value, dotted)
            else:
                node[i] = value
        return
    if not isinstance(node, dict):
        raise InputError(f"{dotted!r} runs through a value that is not a section",
                         field=dotted)
    if not rest:
        node[key] = value
        return
    if key not in node or node[key] is None:
        node[key] = {}
    _set(node[key], rest, value, dotted)
