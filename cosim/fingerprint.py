"""Input-file fingerprints: the SHA-256 of a scenario and of every file it reads, so that a
run's summary and a sweep's resume know what a result was computed from.
"""

from __future__ import annotations

import functools
import hashlib
import json
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the schema re-exports these functions
    from cosim.scenario import Scenario


def input_files(scenario: Scenario) -> Iterator[Path]:
    """Every file a scenario reads."""
    yield scenario.network
    if scenario.poles is not None:
        yield scenario.poles
    yield from scenario.demand.route_files


def file_sha256(path: Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    digest = hashlib.sha256()
    with path.open("rb") as stream:
        for chunk in iter(lambda: stream.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


def input_fingerprint(scenario: Scenario, known: dict[Path, str] | None = None
                      ) -> dict[str, Any]:
    """The ``inputs`` block of a run's summary.json: the SHA-256 of the scenario (its
    canonical JSON) and of every file it reads, keyed by the file's resolved path (two
    files of the same name in different folders are two inputs), and of the code that
    ran it (`code_sha256`), so that a sweep resumed after cosim changed runs again.

    Args:
        known: digests already computed, by resolved path; filled in as files are read.
    """
    text = json.dumps(scenario.model_dump(mode="json"), sort_keys=True)
    files: dict[str, str] = {}
    for path in input_files(scenario):
        resolved = path.resolve()
        if known is not None and resolved in known:
            digest = known[resolved]
        else:
            digest = file_sha256(resolved)
            if known is not None:
                known[resolved] = digest
        files[str(resolved)] = digest
    return {"scenario_sha256": hashlib.sha256(text.encode("utf-8")).hexdigest(),
            "files": files, "code_sha256": code_sha256()}


@functools.cache
def code_sha256() -> str:
    """SHA-256 of cosim's own source: every Python file of the `cosim` and `poles_gis`
    packages, by its path in the package."""
    digest = hashlib.sha256()
    root = Path(__file__).resolve().parent.parent
    for package in ("cosim", "poles_gis"):
        for path in sorted((root / package).rglob("*.py")):
            digest.update(path.relative_to(root).as_posix().encode("utf-8") + b"\0")
            digest.update(path.read_bytes())
    return digest.hexdigest()
