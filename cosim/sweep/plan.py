"""The plan of a sweep: its seeds and variants, parsed and validated, as a list of runs.

A sweep is the cartesian product of the seeds and of the values of each ``--set`` option:
``--set cybercars.0.cruise_speed_mps=3,4 --set cybercars.*.localisation.mode=ekf,odometry``
makes four variants, each run once per seed. Every (variant, seed) is one `RunSpec`, run
into ``OUT/runs/<directory>/seed-<n>/`` (the directory named by `variant_slug`).
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from cosim.errors import InputError
from cosim.sweep.checks import VariantChecker
from cosim.sweep.variants import Params, scalar_text, set_options, variant_name, variant_slug

MAX_RUNS = 100_000
"""Largest sweep accepted (runs)."""

_SEEDS_RE = re.compile(r"^\s*(\d+)\s*(?:-\s*(\d+)\s*)?$")


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: the scenario, a variant of it and a seed (picklable).

    Attributes:
        scenario: the scenario file (absolute).
        seed: the run's seed (overrides the scenario's).
        params: the variant: (dotted field path, value) pairs, in --set order.
        variant: the variant's directory name (`variant_slug`).
        variant_index: position of the variant in the plan.
        out_dir: the sweep's output directory.
        inputs_sha256: digest of the run's inputs (the ``inputs`` of its summary.json), to
            recognise a complete earlier run of the same inputs; None: any complete run.
        stop_at_s: the time the run stops at [s] (``--duration``), None: the scenario's.
    """

    scenario: Path
    seed: int
    params: Params
    variant: str
    variant_index: int
    out_dir: Path
    inputs_sha256: str | None = None
    stop_at_s: float | None = None

    @property
    def run_dir(self) -> Path:
        """``OUT/runs/<variant>/seed-<n>``."""
        return self.out_dir / "runs" / self.variant / f"seed-{self.seed}"

    @property
    def variant_name(self) -> str:
        """The variant's readable name (`variant_name`)."""
        return variant_name(self.params)

    @property
    def overrides(self) -> dict[str, Any]:
        """Field overrides for `load_scenario`: the variant's, the seed, ``stop_at_s``."""
        out = {**dict(self.params), "seed": self.seed}
        if self.stop_at_s is not None:
            out["stop_at_s"] = self.stop_at_s
        return out

    @property
    def label(self) -> str:
        """``variant seed n``, for messages (the readable name)."""
        return f"{self.variant_name} seed {self.seed}"




def parse_sets(strings: Iterable[str]) -> list[tuple[str, list[Any]]]:
    """Parse ``--set KEY=V1,V2`` options into (field path, values).

    Values are split on commas and each is read as a YAML scalar (``3`` int, ``2.5`` float,
    ``true`` bool, ``ekf`` string), as it would be in the scenario file.

    Raises:
        InputError: no ``=``, an empty key or value, a value that is not a scalar, a field
            given twice, a value given twice, or ``seed`` (use --seeds).
    """
    out: list[tuple[str, list[Any]]] = []
    seen: set[str] = set()
    for text in strings:
        option = f"--set {text}"
        key, sep, values_text = text.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InputError("expected KEY=VALUE[,VALUE...], e.g. "
                             "cybercars.0.cruise_speed_mps=3,4", field=option)
        if key == "seed":
            raise InputError("the seed is swept with --seeds, not --set", field=option)
        if key in seen:
            raise InputError(f"field {key!r} is given by two --set options", field=option)
        seen.add(key)
        out.append((key, _set_values(values_text, option)))
    return out


def _set_values(text: str, option: str) -> list[Any]:
    """The comma-separated YAML scalars of one --set option, each given once."""
    values: list[Any] = []
    shown: set[str] = set()
    for piece in text.split(","):
        piece = piece.strip()
        if not piece:
            raise InputError("empty value (values are separated by commas)", field=option)
        try:
            value = yaml.safe_load(piece)
        except yaml.YAMLError as exc:
            problem = getattr(exc, "problem", None) or exc
            raise InputError(f"value {piece!r} is not a YAML scalar ({problem})",
                             field=option) from None
        if isinstance(value, bool) and piece.lower() not in ("true", "false"):
            value = piece  # YAML 1.2: only true and false are booleans (`law=off` is a name)
        if isinstance(value, dict | list) or not isinstance(
                value, str | int | float | bool | type(None)):
            raise InputError(f"value {piece!r} is not a scalar (number, boolean or text)",
                             field=option)
        canonical = scalar_text(value)
        if canonical in shown:
            raise InputError(f"value {piece!r} is given twice", field=option)
        shown.add(canonical)
        values.append(value)
    return values


def parse_seeds(text: str) -> list[int]:
    """Seeds from ``1-20``, ``3``, ``1,4,7`` or ``1-5,10-12``: sorted, without repeats.

    Raises:
        InputError: anything else, a decreasing range, or a seed outside [0, 2^31).
    """
    seeds: set[int] = set()
    for piece in text.split(","):
        match = _SEEDS_RE.match(piece)
        if match is None:
            raise InputError(f"expected seeds like 1-20 or 1,4,7, got {text!r}",
                             field="--seeds")
        first = int(match.group(1))
        last = int(match.group(2)) if match.group(2) is not None else first
        if last < first:
            raise InputError(f"range {piece.strip()!r} decreases", field="--seeds")
        if last >= 2**31:
            raise InputError(f"seeds must be in [0, 2^31), got {last}", field="--seeds")
        if last - first + 1 > MAX_RUNS:
            raise InputError(f"range {piece.strip()!r} has more than {MAX_RUNS} seeds",
                             field="--seeds")
        if len(seeds) + last - first + 1 > MAX_RUNS and len(
                seeds | set(range(first, last + 1))) > MAX_RUNS:
            raise InputError(f"{text!r} names more than {MAX_RUNS} seeds", field="--seeds")
        seeds.update(range(first, last + 1))
    return sorted(seeds)






def plan_runs(scenario_path: str | Path, seeds: Sequence[int],
              sets: Sequence[tuple[str, Sequence[Any]]], out_dir: str | Path = ".",
              stop_at_s: float | None = None) -> list[RunSpec]:
    """Validate a sweep and list its runs: variants in product order, seeds ascending.

    The first --set varies slowest. Every run's scenario is validated (schema, seed), and
    every variant's routes and pole layout are checked against its network.

    Args:
        stop_at_s: stop every run at this time [s] (``--duration``); None: at the
            scenario's own ``stop_at_s`` or ``duration_s``.

    Raises:
        InputError: a bad scenario, seed, field path or value; a variant's error names its
            --set option(s); a `stop_at_s` after a variant's ``duration_s`` names
            ``--duration``.
    """
    scenario_path = Path(scenario_path).resolve()
    out_dir = Path(out_dir).resolve()
    seeds = _checked_seeds(seeds)
    for key, values in sets:
        if not values:
            raise InputError("no values", field=f"--set {key}")
    variants = [tuple(zip([k for k, _ in sets], combo, strict=True))
                for combo in itertools.product(*[list(v) for _, v in sets])]
    if len(variants) * len(seeds) > MAX_RUNS:
        raise InputError(f"{len(variants)} variants x {len(seeds)} seeds is more than "
                         f"{MAX_RUNS} runs", field="--seeds")
    if stop_at_s is not None and not (math.isfinite(stop_at_s) and stop_at_s > 0.0):
        raise InputError(f"expected a time > 0 s, got {stop_at_s!r}", field="--duration")
    checker = VariantChecker(scenario_path, stop_at_s)
    specs: list[RunSpec] = []
    slugs: dict[str, Params] = {}
    for index, params in enumerate(variants):
        slug = variant_slug(params)
        if slug.casefold() in slugs:  # a case-insensitive file system would merge them
            raise InputError(f"gives the same run directory {slug!r} as "
                             f"{set_options(slugs[slug.casefold()])}",
                             field=set_options(params))
        slugs[slug.casefold()] = params
        for seed in seeds:
            inputs = checker.inputs_sha256(params, seed)
            specs.append(RunSpec(scenario_path, seed, params, slug, index, out_dir, inputs,
                                 stop_at_s))
    return specs


def _checked_seeds(seeds: Sequence[int]) -> list[int]:
    """The seeds sorted, without repeats; each an integer in [0, 2^31)."""
    if not seeds:
        raise InputError("no seeds", field="--seeds")
    for seed in seeds:
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**31:
            raise InputError(f"seeds must be integers in [0, 2^31), got {seed!r}",
                             field="--seeds")
    return sorted(set(seeds))
