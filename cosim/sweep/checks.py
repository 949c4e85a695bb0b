"""Validation of the variants of a sweep, and the digest of each run's inputs.

Before anything runs, the scenario and every variant are validated like ``cosim validate``
does (the schema, then every check of `cosim.prepare.prepare`: network, route files, pole
layout, routes, events, fault zones); a bad field path or value is an `InputError` naming the
``--set`` option at fault, or the scenario file when the fault is its own. The digest of a
run's inputs (`inputs_digest` of the ``inputs`` its summary.json will hold) lets a later
sweep recognise a complete run of the same inputs.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from cosim.errors import InputError
from cosim.sweep.variants import Params, set_options


def inputs_digest(inputs: Any) -> str:
    """SHA-256 of the ``inputs`` block of a summary.json (its canonical JSON)."""
    return hashlib.sha256(json.dumps(inputs, sort_keys=True).encode("utf-8")).hexdigest()


class VariantChecker:
    """Validates the variants of a scenario, blaming the --set option at fault."""

    def __init__(self, path: Path, stop_at_s: float | None = None) -> None:
        """Args:
            path: the scenario file.
            stop_at_s: the sweep's --duration [s], None: the scenario's own stop.
        """
        self.path = path
        self.stop_at_s = stop_at_s
        self.base_error: InputError | None = None
        try:
            self._load({})
        except InputError as exc:
            self.base_error = exc
        self.semantics: dict[str, InputError | None] = {}
        self.file_sha: dict[Path, str] = {}

    def _load(self, overrides: Mapping[str, Any]) -> Any:
        from cosim.scenario import load_scenario

        return load_scenario(self.path, overrides)

    def inputs_sha256(self, params: Params, seed: int) -> str:
        """Load and check the run; the digest of its inputs as its summary.json has them."""
        from cosim.scenario import input_fingerprint

        try:
            scenario = self._load({**dict(params), "seed": seed})
        except InputError as exc:
            raise self._blame(params, exc) from None
        if self.stop_at_s is not None:
            scenario = self._stopped(scenario, params, seed)
        error = self._semantic_error(scenario)
        if error is not None:
            raise self._blame_semantics(params, error)
        return inputs_digest(input_fingerprint(scenario, self.file_sha))

    def _stopped(self, scenario: Any, params: Params, seed: int) -> Any:
        """The run's scenario with the sweep's --duration as its ``stop_at_s``."""
        assert self.stop_at_s is not None
        if self.stop_at_s > scenario.duration_s:
            which = f" of {set_options(params)}" if params else ""
            raise InputError(f"{self.stop_at_s:g} s is longer than the duration_s{which} "
                             f"({scenario.duration_s:g} s): --duration stops the runs early",
                             field="--duration")
        try:
            return self._load({**dict(params), "seed": seed, "stop_at_s": self.stop_at_s})
        except InputError as exc:
            if exc.field != "stop_at_s":
                raise
            raise InputError(exc.message, field="--duration") from None

    def _blame(self, params: Params, exc: InputError) -> InputError:
        if not params:
            return exc
        if self.base_error is not None:
            if self.base_error.one_line() == exc.one_line():
                return exc  # the scenario file's own fault
            return InputError(exc.one_line(), field=set_options(params))
        for key, value in params:
            try:
                self._load({key: value})
            except InputError as single:
                return InputError(single.one_line(), field=set_options([(key, value)]))
        return InputError(exc.one_line(), field=set_options(params))

    def _semantic_error(self, scenario: Any) -> InputError | None:
        """Every check of a run (`cosim.prepare`), once per distinct scenario but for its
        seed (the checks do not depend on it)."""
        from cosim.prepare import prepare

        dump = scenario.model_dump(mode="json")
        dump.pop("seed", None)
        key = json.dumps(dump, sort_keys=True)
        if key not in self.semantics:
            error = None
            try:
                prepare(scenario, self.path)
            except InputError as exc:
                error = exc
            self.semantics[key] = error
        return self.semantics[key]

    def _blame_semantics(self, params: Params, error: InputError) -> InputError:
        if not params:
            return error
        if self.base_error is None:
            base = self._semantic_error(self._load({}))
            if base is not None and base.one_line() == error.one_line():
                return error  # the scenario file's own fault
        return InputError(error.one_line(), field=set_options(params))
