"""Names of the variants of a sweep: readable (``key=value,key=value``) and as a directory.

A variant has a readable name, ``key=value,key=value`` as the --set options give it
(``cybercars.0.cruise_speed_mps=3,cybercars.*.localisation.mode=ekf``), shown in every
output, and a directory name that SUMO and every file system take as it is
(`variant_slug`): ``key=value+key=value`` with ``*`` written ``all``, made of lower-case
letters, digits and ``. _ = + -`` only, else shortened and ended with a digest of the
variant (no commas, which SUMO splits file lists on; no upper case, which a
case-insensitive file system would merge).
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Sequence
from typing import Any

_SLUG_MAX = 80
_DIR_PART = re.compile(r"[a-z0-9._=\-]+")
"""A ``key=value`` that a variant's directory name can hold as it is."""

Params = tuple[tuple[str, Any], ...]
"""A variant: (dotted field path, value) pairs, in --set order."""


def scalar_text(value: Any) -> str:
    """A YAML scalar as it would be written: ``true``, ``null``, ``3``, ``2.5``, ``ekf``."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)

def variant_name(params: Sequence[tuple[str, Any]]) -> str:
    """The readable name of a variant: ``key=value,key=value`` as the --set options give it;
    ``base`` for a sweep without --set."""
    if not params:
        return "base"
    return ",".join(f"{key}={scalar_text(value)}" for key, value in params)

def variant_slug(params: Sequence[tuple[str, Any]]) -> str:
    """The directory name of a variant: ``key=value+key=value`` (``*`` written ``all``).

    Stable, distinct for distinct variants, and safe for SUMO's option parser and for every
    file system: made of lower-case letters, digits and ``. _ = + -`` only, at most 80
    characters, never ending with a dot. Any other variant (other characters, upper case, a
    ``+`` in a value, a longer text) is shortened and ends with a digest of the variant. A
    sweep without --set has the single variant ``base``.
    """
    if not params:
        return "base"
    parts = [f"{key.replace('*', 'all')}={scalar_text(value)}" for key, value in params]
    text = "+".join(parts)
    if (all(_DIR_PART.fullmatch(part) for part in parts) and len(text) <= _SLUG_MAX
            and not text.endswith(".")):
        return text
    exact = json.dumps([[key, scalar_text(value)] for key, value in params])
    digest = hashlib.sha256(exact.encode("utf-8")).hexdigest()[:10]
    safe = re.sub(r"[^A-Za-z0-9._=+\-]", "_", text)
    return f"{safe[:_SLUG_MAX - 11].rstrip('._=+-')}-{digest}"


def set_options(params: Sequence[tuple[str, Any]]) -> str:
    """The --set options that give a variant: ``--set a=1 --set b=x``, to blame them."""
    return " ".join(f"--set {key}={scalar_text(value)}" for key, value in params)
