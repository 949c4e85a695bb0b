"""`cosim sweep`: run a scenario over seeds and parameter variants, then compare them.

A sweep is the cartesian product of the seeds and of the values of each ``--set`` option:
``--set cybercars.0.cruise_speed_mps=3,4 --set cybercars.*.localisation.mode=ekf,odometry``
makes four variants, each run once per seed. Every (variant, seed) is one run, written to
``OUT/runs/<directory>/seed-<n>/`` (a complete run directory, as ``cosim run`` writes it).
``--duration T`` stops every run at T seconds (the scenario's ``stop_at_s``).

A variant has a readable name, ``key=value,key=value`` as the --set options give it
(``cybercars.0.cruise_speed_mps=3,cybercars.*.localisation.mode=ekf``), shown in every
output, and a directory name that SUMO and every file system take as it is
(`variant_slug`): ``key=value+key=value`` with ``*`` written ``all``, made of lower-case
letters, digits and ``. _ = + -`` only, else shortened and ended with a digest of the
variant (no commas, which SUMO splits file lists on; no upper case, which a
case-insensitive file system would merge). ``OUT/runs/<directory>/variant.json`` holds the
readable name and the values.

Execution. libsumo allows one simulation per process, so every run happens in a worker
process, one after the other in each worker:

- by default a local pool of ``--workers`` processes (``spawn`` start method; each worker is
  replaced after `MAX_TASKS_PER_CHILD` runs to bound what a long sweep could leak);
- with ``--scheduler tcp://HOST:PORT``, a Dask distributed cluster, one task per run. Start
  its workers with one thread each (``dask worker tcp://HOST:PORT --nthreads 1``): a worker
  with more threads still runs one simulation at a time (a process-wide lock serialises
  them) and so wastes its other threads. The workers must import this version of cosim and
  see the scenario's files and ``OUT`` at the same paths (a shared filesystem); without a
  shared ``OUT`` the run directories stay on the workers, results.csv is still complete.

Before anything starts, the scenario and every variant are validated like ``cosim validate``
does (schema, routes, pole layout); a bad field path or value is an `InputError` naming the
``--set`` option. A run that fails is recorded (status ``failed`` with a one-line error) and
the others go on, a worker process that dies included. Running the same command again skips
the runs whose ``summary.json`` is complete and was made from the same inputs (status
``skipped-done``, their results still included), so an interrupted sweep is resumed that way.

Outputs in ``OUT``, each written atomically (``NAME.tmp`` renamed over ``NAME``):

- ``results.csv``: one row per run, in plan order (variant, then seed): ``variant`` (its
  readable name), one column per ``--set`` field path (its value), ``seed``, ``status``
  (ok, skipped-done, failed), ``error``, ``run_dir`` (``runs/<directory>/seed-<n>``),
  ``wall_time_s``, then the run metrics in alphabetical order (see `run_metrics`).
  Everything but ``wall_time_s`` (and ``status``, ``ok`` on the run that made a result and
  ``skipped-done`` on later ones) depends only on the runs' summary.json files, whatever
  the executor and the number of workers.
- ``summary.md``: a header (scenario, seeds, variants, the aggregation rule), then per
  variant a table ``metric | n | mean | 95 % CI | min | max`` over its seeds; the confidence
  interval is Student's t on the per-run values (n >= 2).
- ``plots/<metric>.png``: the mean and its 95 % CI per variant, for the headline metrics
  present (`HEADLINE_METRICS`).

Aggregation over the cybercars of a run (`aggregation`): every numeric leaf of a cybercar's
block of summary.json is a metric named by its dotted path (``distance_m``,
``localisation.position_rmse_m``, ``safety.min_ttc_s``; booleans count as 0/1, so
``completed`` becomes the fraction of cybercars that completed their path). The cybercars'
values (nulls left out) are then summed for counts (``collisions``, ``collisions_at_fault``,
``emergency_stops``, ``conflicts*``, ``poles_*``), the minimum is taken for minima (``min_*``,
``*_min_*``, e.g. ``post_encroachment_time_min_s``), the maximum for maxima (``max_*``,
``*_max_*``), and the mean for everything else. The run-level ``sumo.max_persons``,
``sumo.max_vehicles`` and ``sumo.collisions`` are added as they are.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import io
import itertools
import json
import math
import multiprocessing
import os
import re
import threading
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from cosim import argtypes
from cosim.errors import InputError, RunError
from cosim.paths import check_output_dir
from cosim.results.writer import write_json, write_text

__all__ = ["FAILED", "HEADLINE_METRICS", "OK", "SKIPPED_DONE", "WALL_CLOCK_COLUMNS",
           "RunOutcome", "RunSpec", "Stats", "SweepResult", "add_parser", "aggregation",
           "cmd_sweep", "describe", "execute", "parse_seeds", "parse_sets", "plan_runs",
           "run_metrics", "run_sweep", "scalar_text", "t_quantile_975", "variant_name",
           "variant_slug"]

OK, SKIPPED_DONE, FAILED = "ok", "skipped-done", "failed"
"""Statuses of a run: made now, found complete from an earlier sweep, failed."""

MAX_TASKS_PER_CHILD = 25
"""Runs a local worker process does before it is replaced by a fresh one."""
MAX_RUNS = 100_000
"""Largest sweep accepted (runs)."""
DASK_CONNECT_TIMEOUT_S = 20.0
"""How long to try to reach the Dask scheduler [s]."""
DASK_WORKER_WAIT_S = 60.0
"""How long to wait for a first Dask worker to join the scheduler [s]."""

HEADLINE_METRICS = (
    "collisions",
    "safety.collisions_at_fault",
    "safety.min_ttc_s",
    "safety.conflicts_ttc_below_1_5s",
    "mean_speed_mps",
    "safety.travel_time_s",
    "localisation.position_rmse_m",
    "path_lateral_error_rms_m",
)
"""Metrics plotted in plots/, when the runs have them."""

FIXED_COLUMNS = ("seed", "status", "error", "run_dir", "wall_time_s")
"""results.csv columns between the variant parameters and the metrics."""
WALL_CLOCK_COLUMNS = ("wall_time_s",)
"""results.csv columns that depend on the machine, not on the runs' inputs."""

_COUNT_LEAVES = frozenset({"collisions", "collisions_at_fault", "emergency_stops"})
_SLUG_MAX = 80
_DIR_PART = re.compile(r"[a-z0-9._=\-]+")
"""A ``key=value`` that a variant's directory name can hold as it is."""
_DEATHS_BEFORE_GIVING_UP = 3
_SEEDS_RE = re.compile(r"^\s*(\d+)\s*(?:-\s*(\d+)\s*)?$")


# ---------------------------------------------------------------------- plan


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
    params: tuple[tuple[str, Any], ...]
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


def scalar_text(value: Any) -> str:
    """A YAML scalar as it would be written: ``true``, ``null``, ``3``, ``2.5``, ``ekf``."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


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
        values: list[Any] = []
        shown: set[str] = set()
        for piece in values_text.split(","):
            piece = piece.strip()
            if not piece:
                raise InputError("empty value (values are separated by commas)", field=option)
            try:
                value = yaml.safe_load(piece)
            except yaml.YAMLError as exc:
                problem = getattr(exc, "problem", None) or exc
                raise InputError(f"value {piece!r} is not a YAML scalar ({problem})",
                                 field=option) from None
            if isinstance(value, dict | list) or not isinstance(
                    value, str | int | float | bool | type(None)):
                raise InputError(f"value {piece!r} is not a scalar (number, boolean or text)",
                                 field=option)
            canonical = scalar_text(value)
            if canonical in shown:
                raise InputError(f"value {piece!r} is given twice", field=option)
            shown.add(canonical)
            values.append(value)
        out.append((key, values))
    return out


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
        seeds.update(range(first, last + 1))
    return sorted(seeds)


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


def _variant_option(params: Sequence[tuple[str, Any]]) -> str:
    return " ".join(f"--set {key}={scalar_text(value)}" for key, value in params)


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
    seeds = sorted(set(seeds))
    if not seeds:
        raise InputError("no seeds", field="--seeds")
    for seed in seeds:
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**31:
            raise InputError(f"seeds must be integers in [0, 2^31), got {seed!r}",
                             field="--seeds")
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
    checker = _Checker(scenario_path, stop_at_s)
    specs: list[RunSpec] = []
    slugs: dict[str, tuple[tuple[str, Any], ...]] = {}
    for index, params in enumerate(variants):
        slug = variant_slug(params)
        if slug.casefold() in slugs:  # a case-insensitive file system would merge them
            raise InputError(f"gives the same run directory {slug!r} as "
                             f"{_variant_option(slugs[slug.casefold()])}",
                             field=_variant_option(params))
        slugs[slug.casefold()] = params
        for seed in seeds:
            inputs = checker.inputs_sha256(params, seed)
            specs.append(RunSpec(scenario_path, seed, params, slug, index, out_dir, inputs,
                                 stop_at_s))
    return specs


class _Checker:
    """Validates the variants of a scenario, blaming the --set option at fault."""

    def __init__(self, path: Path, stop_at_s: float | None = None) -> None:
        self.path = path
        self.stop_at_s = stop_at_s
        self.base_error: InputError | None = None
        try:
            self._load({})
        except InputError as exc:
            self.base_error = exc
        self.semantics: dict[str, InputError | None] = {}
        self.networks: dict[Path, Any] = {}
        self.file_sha: dict[Path, str] = {}

    def _load(self, overrides: Mapping[str, Any]) -> Any:
        from cosim.scenario import load_scenario

        return load_scenario(self.path, overrides)

    def inputs_sha256(self, params: tuple[tuple[str, Any], ...], seed: int) -> str:
        """Load and check the run; the digest of its inputs as its summary.json has them."""
        from cosim.scenario import file_sha256, input_files

        try:
            scenario = self._load({**dict(params), "seed": seed})
        except InputError as exc:
            raise self._blame(params, exc) from None
        if self.stop_at_s is not None:
            scenario = self._stopped(scenario, params, seed)
        error = self._semantic_error(scenario)
        if error is not None:
            raise self._blame_semantics(params, error)
        text = json.dumps(scenario.model_dump(mode="json"), sort_keys=True)
        files = {}
        for path in input_files(scenario):
            if path not in self.file_sha:
                self.file_sha[path] = file_sha256(path)
            files[path.name] = self.file_sha[path]
        inputs = {"scenario_sha256": hashlib.sha256(text.encode("utf-8")).hexdigest(),
                  "files": files}
        return _digest(inputs)

    def _stopped(self, scenario: Any, params: tuple[tuple[str, Any], ...], seed: int) -> Any:
        """The run's scenario with the sweep's --duration as its ``stop_at_s``."""
        assert self.stop_at_s is not None
        if self.stop_at_s > scenario.duration_s:
            which = f" of {_variant_option(params)}" if params else ""
            raise InputError(f"{self.stop_at_s:g} s is longer than the duration_s{which} "
                             f"({scenario.duration_s:g} s): --duration stops the runs early",
                             field="--duration")
        return self._load({**dict(params), "seed": seed, "stop_at_s": self.stop_at_s})

    def _blame(self, params: tuple[tuple[str, Any], ...], exc: InputError) -> InputError:
        if not params:
            return exc
        if self.base_error is not None:
            if self.base_error.one_line() == exc.one_line():
                return exc  # the scenario file's own fault
            return InputError(exc.one_line(), field=_variant_option(params))
        for key, value in params:
            try:
                self._load({key: value})
            except InputError as single:
                return InputError(single.one_line(), field=_variant_option([(key, value)]))
        return InputError(exc.one_line(), field=_variant_option(params))

    def _semantic_error(self, scenario: Any) -> InputError | None:
        """Routes and pole layout against the network, once per distinct content."""
        from cosim.simulation import plan_cybercars
        from cosim.world.network import load_network
        from cosim.world.poles import load_layout

        dump = scenario.model_dump(mode="json")
        key = json.dumps([dump["network"], dump["poles"], dump["cybercars"]], sort_keys=True)
        if key not in self.semantics:
            error = None
            try:
                if scenario.network not in self.networks:
                    self.networks[scenario.network] = load_network(scenario.network)
                network = self.networks[scenario.network]
                if scenario.poles is not None:
                    load_layout(scenario.poles, network, source=self.path)
                plan_cybercars(scenario, network, self.path)
            except InputError as exc:
                error = exc
            self.semantics[key] = error
        return self.semantics[key]

    def _blame_semantics(self, params: tuple[tuple[str, Any], ...], error: InputError
                         ) -> InputError:
        if not params:
            return error
        if self.base_error is None:
            base = self._semantic_error(self._load({}))
            if base is not None and base.one_line() == error.one_line():
                return error  # the scenario file's own fault
        return InputError(error.one_line(), field=_variant_option(params))


def _digest(data: Any) -> str:
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode("utf-8")).hexdigest()


# ---------------------------------------------------------------------- one run (worker)


@dataclass(frozen=True)
class RunOutcome:
    """What became of a run (picklable).

    Attributes:
        spec: the run.
        status: `OK`, `SKIPPED_DONE` or `FAILED`.
        error: the one-line error of a failed run.
        wall_time_s: the run's own wall time (from its summary.json), or the time the failed
            attempt took.
        summary: the run's summary.json, as read back from the file (None if it failed).
    """

    spec: RunSpec
    status: str
    error: str | None = None
    wall_time_s: float | None = None
    summary: dict[str, Any] | None = None


_PROCESS_LOCK = threading.Lock()
"""One simulation at a time in a process (libsumo), even in a multi-threaded Dask worker."""


def _one_line(text: str) -> str:
    return " ".join(text.split())


def _complete_summary(spec: RunSpec) -> dict[str, Any] | None:
    """The run's summary.json if it is complete and made from the spec's inputs."""
    path = spec.run_dir / "summary.json"
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(summary, dict) or summary.get("complete") is not True:
        return None
    if spec.inputs_sha256 is not None and _digest(summary.get("inputs")) != spec.inputs_sha256:
        return None
    return summary


def _wall(summary: Mapping[str, Any]) -> float | None:
    value = summary.get("wall_time_s")
    return float(value) if isinstance(value, int | float) else None


def _done(spec: RunSpec) -> RunOutcome | None:
    summary = _complete_summary(spec)
    if summary is None:
        return None
    return RunOutcome(spec, SKIPPED_DONE, None, _wall(summary), summary)


def execute(spec: RunSpec) -> RunOutcome:
    """Run one (variant, seed) into its run directory, in this process; never raises.

    A run directory with a complete summary.json of the same inputs is not run again
    (`SKIPPED_DONE`). Bad input, a failed run and any other exception give a `FAILED`
    outcome with a one-line message.
    """
    with _PROCESS_LOCK:
        start = time.perf_counter()
        try:
            done = _done(spec)
            if done is not None:
                return done
            from cosim.scenario import load_scenario
            from cosim.simulation import run_scenario

            scenario = load_scenario(spec.scenario, spec.overrides)
            run_scenario(scenario, spec.run_dir, source=spec.scenario)
            summary = json.loads((spec.run_dir / "summary.json").read_text(encoding="utf-8"))
            if summary.get("complete") is not True:  # stopped by a signal
                return RunOutcome(spec, FAILED, _one_line(str(summary.get("reason"))),
                                  _wall(summary))
            return RunOutcome(spec, OK, None, _wall(summary), summary)
        except InputError as exc:
            error = exc.one_line()
        except RunError as exc:
            error = _one_line(str(exc)) or "the run failed"
        except Exception as exc:
            error = _one_line(f"{type(exc).__name__}: {exc}")
        return RunOutcome(spec, FAILED, error, time.perf_counter() - start)


def _failed(spec: RunSpec, error: str) -> RunOutcome:
    return RunOutcome(spec, FAILED, _one_line(error))


# ---------------------------------------------------------------------- executors

Report = Callable[[RunOutcome], None]


def _run_local(specs: Sequence[RunSpec], workers: int, report: Report,
               fn: Callable[[RunSpec], RunOutcome] = execute) -> None:
    """Run `specs` in a pool of worker processes.

    A worker that dies (a crash in SUMO) breaks the pool and every run in it: those runs are
    then run again in a one-process pool, where the first to break it again is the culprit,
    recorded as failed; the others go back to the full pool.
    """
    context = multiprocessing.get_context("spawn")
    order = {spec: i for i, spec in enumerate(specs)}
    remaining = list(specs)
    isolate = False
    deaths_in_a_row = 0
    while remaining:
        size = 1 if isolate else max(1, min(workers, len(remaining)))
        broken: list[RunSpec] = []
        pool = ProcessPoolExecutor(max_workers=size, mp_context=context,
                                   max_tasks_per_child=MAX_TASKS_PER_CHILD)
        try:
            futures: dict[Future[RunOutcome], RunSpec] = {
                pool.submit(fn, spec): spec for spec in remaining}
            for future in as_completed(futures):
                spec = futures[future]
                try:
                    outcome = future.result()
                except BrokenProcessPool:
                    broken.append(spec)
                    continue
                except Exception as exc:
                    outcome = _failed(spec, f"{type(exc).__name__}: {exc}")
                deaths_in_a_row = 0
                report(outcome)
        except BaseException:
            _stop(pool)
            raise
        pool.shutdown(wait=True)
        broken.sort(key=order.__getitem__)
        if broken and isolate:
            deaths_in_a_row += 1
            report(_failed(broken[0], "the worker process running it died "
                                      "(a crash in SUMO or out of memory?)"))
            broken = broken[1:]
            if deaths_in_a_row >= _DEATHS_BEFORE_GIVING_UP:
                for spec in broken:
                    report(_failed(spec, f"not run: {deaths_in_a_row} worker processes died "
                                         "in a row without finishing a run"))
                return
        isolate = bool(broken) and not isolate
        remaining = broken


def _stop(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and end the worker processes (interrupted sweep).

    A run cut short has no summary.json (it is written last), so the next sweep redoes it.
    """
    pool.shutdown(wait=False, cancel_futures=True)
    processes: dict[int, Any] = getattr(pool, "_processes", None) or {}
    for process in list(processes.values()):
        if process.is_alive():
            process.terminate()


def _run_dask(specs: Sequence[RunSpec], address: str, report: Report, notes: list[str]
              ) -> None:
    """Run `specs` on a Dask distributed cluster, one task per run."""
    import distributed

    dist: Any = distributed  # untyped
    try:
        client = dist.Client(address, timeout=f"{DASK_CONNECT_TIMEOUT_S}s",
                             set_as_default=False)
    except (ValueError, TypeError) as exc:
        raise InputError(f"bad scheduler address {address!r}: {_one_line(str(exc))}",
                         field="--scheduler") from None
    except (OSError, TimeoutError) as exc:
        raise RunError(f"cannot reach the Dask scheduler at {address}: "
                       f"{_one_line(str(exc))}") from None
    futures: list[Any] = []
    try:
        try:
            client.wait_for_workers(1, timeout=DASK_WORKER_WAIT_S)
        except TimeoutError:
            raise RunError(f"no Dask worker joined the scheduler at {address} within "
                           f"{DASK_WORKER_WAIT_S:.0f} s") from None
        many = sorted(w for w, n in client.nthreads().items() if n > 1)
        if many:
            notes.append(f"{len(many)} Dask worker(s) have more than one thread (e.g. "
                         f"{many[0]}): their runs are serialised; start workers with "
                         "'dask worker --nthreads 1'")
        futures = [client.submit(execute, spec, pure=False) for spec in specs]
        by_key = {future.key: spec for future, spec in zip(futures, specs, strict=True)}
        for future in dist.as_completed(futures, loop=client.loop):
            spec = by_key[future.key]
            try:
                outcome = future.result()
            except Exception as exc:
                outcome = _failed(spec, f"on the Dask cluster: {type(exc).__name__}: {exc}")
            report(outcome)
            future.release()
    except BaseException:
        if futures:
            client.cancel(futures)
        raise
    finally:
        client.close()


# ---------------------------------------------------------------------- metrics


def aggregation(metric: str) -> str:
    """How a metric is aggregated over the cybercars of a run: sum, min, max or mean."""
    leaf = metric.rsplit(".", 1)[-1]
    if leaf in _COUNT_LEAVES or leaf.startswith(("conflicts", "poles_")):
        return "sum"
    if leaf.startswith("min_") or "_min_" in leaf or leaf.endswith("_min"):
        return "min"
    if leaf.startswith("max_") or "_max_" in leaf or leaf.endswith("_max"):
        return "max"
    return "mean"


def _leaves(block: Mapping[str, Any], prefix: str, out: dict[str, float | int | None]
            ) -> None:
    for key, value in block.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            _leaves(value, f"{name}.", out)
        elif isinstance(value, bool):
            out[name] = int(value)
        elif isinstance(value, int):
            out[name] = value
        elif isinstance(value, float):
            out[name] = value if math.isfinite(value) else None
        elif value is None:
            out[name] = None


def _aggregate(how: str, values: list[float | int]) -> float | int | None:
    if not values:
        return None
    if how == "sum":
        return sum(values) if all(isinstance(v, int) for v in values) else math.fsum(values)
    if how == "min":
        return min(values)
    if how == "max":
        return max(values)
    return math.fsum(values) / len(values)


def run_metrics(summary: Mapping[str, Any]) -> dict[str, float | int | None]:
    """The metrics of one run from its summary.json, aggregated over its cybercars.

    Each numeric leaf of a cybercar's block is a metric named by its dotted path; the
    cybercars' non-null values are combined by `aggregation` (None when all are null), and
    ``sumo.max_persons`` / ``sumo.max_vehicles`` are added. Works with or without the
    ``safety`` block.
    """
    per_car: dict[str, list[float | int]] = {}
    for block in (summary.get("cybercars") or {}).values():
        if not isinstance(block, Mapping):
            continue
        leaves: dict[str, float | int | None] = {}
        _leaves(block, "", leaves)
        for name, value in leaves.items():
            values = per_car.setdefault(name, [])
            if value is not None:
                values.append(value)
    out = {name: _aggregate(aggregation(name), values) for name, values in per_car.items()}
    sumo = summary.get("sumo")
    if isinstance(sumo, Mapping):
        leaves = {}
        _leaves(sumo, "sumo.", leaves)
        out.update(leaves)
    return out


# ---------------------------------------------------------------------- statistics

_T975 = (12.7062047362, 4.30265272975, 3.18244630528, 2.7764451052, 2.57058183564,
         2.44691185114, 2.36462425159, 2.3060041352, 2.2621571628, 2.22813885199,
         2.20098516009, 2.17881282967, 2.16036865646, 2.14478668792, 2.13144954556,
         2.11990529922, 2.10981557783, 2.10092204024, 2.09302405441, 2.08596344727,
         2.07961384473, 2.0738730679, 2.06865761042, 2.06389856163, 2.05953855275,
         2.05552943864, 2.05183051648, 2.0484071418, 2.04522964213, 2.0422724563)
"""Student t 0.975 quantiles for 1..30 degrees of freedom."""
_Z975 = 1.959963984540054


def t_quantile_975(df: int) -> float:
    """The 0.975 quantile of Student's t with `df` degrees of freedom (error < 1e-7)."""
    if df < 1:
        raise ValueError(f"degrees of freedom must be >= 1, got {df}")
    if df <= len(_T975):
        return _T975[df - 1]
    z, v = _Z975, float(df)
    return (z + (z**3 + z) / (4 * v) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * v**2)
            + (3 * z**7 + 19 * z**5 + 17 * z**3 - 15 * z) / (384 * v**3)
            + (79 * z**9 + 776 * z**7 + 1482 * z**5 - 1920 * z**3 - 945 * z)
            / (92160 * v**4))


@dataclass(frozen=True)
class Stats:
    """Statistics of one metric over the runs of a variant."""

    n: int
    mean: float | None
    half_width: float | None
    """Half-width of the 95 % confidence interval of the mean (None when n < 2)."""
    min: float | int | None
    max: float | int | None


def describe(values: Sequence[float | int]) -> Stats:
    """n, mean, 95 % CI half-width (Student t), min and max of some values."""
    n = len(values)
    if n == 0:
        return Stats(0, None, None, None, None)
    mean = math.fsum(values) / n
    half = None
    if n >= 2:
        sd = math.sqrt(math.fsum((v - mean) ** 2 for v in values) / (n - 1))
        half = t_quantile_975(n - 1) * sd / math.sqrt(n)
    return Stats(n, mean, half, min(values), max(values))


# ---------------------------------------------------------------------- outputs


@dataclass
class SweepResult:
    """What a sweep did and where its outputs are."""

    scenario: Path
    seeds: list[int]
    sets: list[tuple[str, list[Any]]]
    outcomes: list[RunOutcome]
    """One per run, in plan order (variant, then seed)."""
    out_dir: Path
    results_csv: Path
    summary_md: Path
    plots: list[Path]
    wall_time_s: float
    notes: list[str] = field(default_factory=list)

    def count(self, status: str) -> int:
        """Runs with this status."""
        return sum(o.status == status for o in self.outcomes)

    @property
    def failed(self) -> list[RunOutcome]:
        """The failed runs."""
        return [o for o in self.outcomes if o.status == FAILED]

    @property
    def variants(self) -> int:
        """Number of variants."""
        return len({o.spec.variant for o in self.outcomes})


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return str(value)


def _rows(outcomes: Sequence[RunOutcome]) -> tuple[list[str], list[str], list[dict[str, Any]]]:
    """(parameter columns, metric columns, rows) of results.csv."""
    params = [key for key, _ in outcomes[0].spec.params] if outcomes else []
    rows: list[dict[str, Any]] = []
    metrics: set[str] = set()
    for outcome in outcomes:
        spec = outcome.spec
        row: dict[str, Any] = {"variant": spec.variant_name}
        row.update({key: scalar_text(value) for key, value in spec.params})
        row.update(seed=spec.seed, status=outcome.status, error=outcome.error,
                   run_dir=f"runs/{spec.variant}/seed-{spec.seed}",
                   wall_time_s=outcome.wall_time_s)
        if outcome.summary is not None:
            values = run_metrics(outcome.summary)
            metrics.update(values)
            row.update(values)
        rows.append(row)
    return params, sorted(metrics), rows


def _results_csv(params: list[str], metrics: list[str], rows: list[dict[str, Any]]) -> str:
    stream = io.StringIO()
    writer = csv.writer(stream, lineterminator="\n")
    columns = ["variant", *params, *FIXED_COLUMNS, *metrics]
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_cell(row.get(column)) for column in columns])
    return stream.getvalue()


def _num(value: float | int | None) -> str:
    if value is None:
        return "-"
    if isinstance(value, int):
        return str(value)
    return f"{value:.5g}"


def _seed_ranges(seeds: Sequence[int]) -> str:
    parts: list[str] = []
    for _, group in itertools.groupby(enumerate(seeds), key=lambda p: p[1] - p[0]):
        run = [s for _, s in group]
        parts.append(str(run[0]) if len(run) == 1 else f"{run[0]}-{run[-1]}")
    return ",".join(parts)


def _by_variant(outcomes: Sequence[RunOutcome]) -> list[list[RunOutcome]]:
    groups: dict[int, list[RunOutcome]] = {}
    for outcome in outcomes:
        groups.setdefault(outcome.spec.variant_index, []).append(outcome)
    return [groups[i] for i in sorted(groups)]


def _variant_values(group: Sequence[RunOutcome], metrics: Sequence[str],
                    rows_by_run: Mapping[tuple[int, int], Mapping[str, Any]]
                    ) -> dict[str, Stats]:
    out = {}
    for metric in metrics:
        values = [rows_by_run[(o.spec.variant_index, o.spec.seed)].get(metric) for o in group]
        out[metric] = describe([v for v in values if v is not None])
    return out


def _summary_md(result_scenario: Path, seeds: Sequence[int],
                sets: Sequence[tuple[str, Sequence[Any]]], outcomes: Sequence[RunOutcome],
                metrics: Sequence[str], stats: Sequence[dict[str, Stats]]) -> str:
    groups = _by_variant(outcomes)
    name = next((o.summary.get("scenario") for o in outcomes if o.summary), None)
    done = sum(o.status != FAILED for o in outcomes)
    lines = [f"# Sweep of {name or result_scenario.stem}", "",
             f"- scenario: `{result_scenario}`",
             f"- seeds: {_seed_ranges(seeds)} ({len(seeds)})"]
    if sets:
        shown = "; ".join(f"`{key}` = {', '.join(scalar_text(v) for v in values)}"
                          for key, values in sets)
        lines.append(f"- variants: {len(groups)} ({shown})")
    else:
        lines.append("- variants: 1 (the scenario as it is)")
    stop = outcomes[0].spec.stop_at_s if outcomes else None
    if stop is not None:
        lines.append(f"- every run stopped at {stop:g} s (--duration)")
    lines += [
        f"- runs: {len(outcomes)}, {done} done, {len(outcomes) - done} failed",
        "- metrics: per run, aggregated over its cybercars: the sum of counts (collisions, "
        "conflicts, emergency stops, poles), the minimum of minima, the maximum of maxima, "
        "the mean of the rest (`completed`: the fraction of cybercars that completed)",
        "- statistics over the runs of a variant that have the metric (n): mean, 95 % "
        "confidence interval of the mean (Student t), min, max",
    ]
    for group, table in zip(groups, stats, strict=True):
        spec = group[0].spec
        failed = [o for o in group if o.status == FAILED]
        title = (", ".join(f"{k} = {scalar_text(v)}" for k, v in spec.params)
                 if spec.params else "base")
        lines += ["", f"## {title}", "",
                  f"Runs in `runs/{spec.variant}/`: {len(group) - len(failed)} done, "
                  f"{len(failed)} failed.", ""]
        for outcome in failed:
            lines.append(f"- failed: seed {outcome.spec.seed}: {outcome.error}")
        if failed:
            lines.append("")
        lines += ["| metric | n | mean | 95 % CI | min | max |",
                  "|---|--:|--:|--:|--:|--:|"]
        for metric in metrics:
            s = table[metric]
            ci = ("-" if s.mean is None or s.half_width is None else
                  f"[{_num(s.mean - s.half_width)}, {_num(s.mean + s.half_width)}]")
            lines.append(f"| {metric} | {s.n} | {_num(s.mean)} | {ci} | {_num(s.min)} | "
                         f"{_num(s.max)} |")
    return "\n".join(lines) + "\n"


def _variant_labels(groups: Sequence[Sequence[RunOutcome]]) -> list[str]:
    params = [g[0].spec.params for g in groups]
    keys = [k for k, _ in params[0]] if params else []
    leaves = [k.rsplit(".", 1)[-1] for k in keys]
    names = [leaf if leaves.count(leaf) == 1 else key for key, leaf in zip(keys, leaves,
                                                                           strict=True)]
    if not keys:
        return ["base" for _ in groups]
    return ["\n".join(f"{n}={scalar_text(v)}" for n, (_, v) in zip(names, p, strict=True))
            for p in params]


def _plots(plot_dir: Path, groups: Sequence[Sequence[RunOutcome]], metrics: Sequence[str],
           stats: Sequence[dict[str, Stats]]) -> list[Path]:
    wanted = [m for m in HEADLINE_METRICS
              if m in metrics and any(table[m].n for table in stats)]
    if not wanted:
        return []
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    plot_dir.mkdir(parents=True, exist_ok=True)
    labels = _variant_labels(groups)
    written = []
    for metric in wanted:
        figure = Figure(figsize=(max(5.0, 1.5 + 1.1 * len(groups)), 3.8),
                        layout="constrained")
        FigureCanvasAgg(figure)
        ax = figure.add_subplot()
        xs = [i for i, table in enumerate(stats) if table[metric].mean is not None]
        means = [stats[i][metric].mean or 0.0 for i in xs]
        errors = [stats[i][metric].half_width or 0.0 for i in xs]
        ax.errorbar(xs, means, yerr=errors, fmt="o", capsize=5, color="tab:blue")
        for i in xs:
            ax.annotate(f"n={stats[i][metric].n}", (i, stats[i][metric].mean or 0.0),
                        textcoords="offset points", xytext=(8, 0), fontsize=7,
                        va="center")
        ax.set_xticks(range(len(groups)), labels, fontsize=8,
                      rotation=30 if len(groups) > 4 else 0)
        ax.set_xlim(-0.5, len(groups) - 0.5)
        ax.set_ylabel(metric)
        ax.set_title(f"{metric}: mean and 95 % CI over seeds", fontsize=10)
        ax.grid(axis="y", alpha=0.3)
        path = plot_dir / f"{metric}.png"
        tmp = path.with_name(path.name + ".tmp")
        figure.savefig(tmp, format="png", dpi=100)
        os.replace(tmp, path)
        written.append(path)
    return written


def _write_outputs(result: SweepResult) -> None:
    outcomes = result.outcomes
    params, metrics, rows = _rows(outcomes)
    write_text(result.results_csv, _results_csv(params, metrics, rows))
    rows_by_run = {(r_o.spec.variant_index, r_o.spec.seed): row
                   for r_o, row in zip(outcomes, rows, strict=True)}
    groups = _by_variant(outcomes)
    stats = [_variant_values(g, metrics, rows_by_run) for g in groups]
    write_text(result.summary_md,
                  _summary_md(result.scenario, result.seeds, result.sets, outcomes, metrics,
                              stats))
    result.plots = _plots(result.out_dir / "plots", groups, metrics, stats)


# ---------------------------------------------------------------------- sweep

ProgressCallback = Callable[[RunOutcome, int, int], None]
"""Called after each run with (its outcome, runs finished, runs in all)."""


def run_sweep(scenario_path: str | Path, seeds: Sequence[int],
              sets: Sequence[tuple[str, Sequence[Any]]], out_dir: str | Path,
              workers: int = 2, scheduler: str | None = None,
              progress: ProgressCallback | None = None,
              stop_at_s: float | None = None) -> SweepResult:
    """Validate, run (skipping complete runs) and summarise a sweep.

    Args:
        scenario_path: the scenario file.
        seeds: the seeds.
        sets: (dotted field path, values) per swept field, as `parse_sets` returns them.
        out_dir: where runs/, results.csv, summary.md and plots/ go.
        workers: processes of the local pool (ignored with `scheduler`).
        scheduler: address of a Dask scheduler (``tcp://HOST:PORT``): run there instead.
        progress: called after each run (see `ProgressCallback`).
        stop_at_s: stop every run at this time [s] (``--duration``; the scenario's
            ``stop_at_s``); None: as the scenario says.

    Raises:
        InputError: bad scenario, seeds, --set, --duration, --workers, --scheduler or
            --out; nothing has been run then.
        RunError: the Dask cluster cannot be used.
    """
    start = time.perf_counter()
    if workers < 1:
        raise InputError(f"expected at least 1 worker, got {workers}", field="--workers")
    out = check_output_dir(Path(out_dir), "--out").resolve()
    specs = plan_runs(scenario_path, seeds, sets, out, stop_at_s)
    try:
        out.mkdir(parents=True, exist_ok=True)
        _write_variants(specs)
    except OSError as exc:
        raise InputError(f"cannot create {out}: {exc.strerror or exc}", field="--out") from None
    outcomes: dict[RunSpec, RunOutcome] = {}

    def report(outcome: RunOutcome) -> None:
        outcomes[outcome.spec] = outcome
        if progress is not None:
            progress(outcome, len(outcomes), len(specs))

    pending = []
    for spec in specs:
        done = _done(spec)
        if done is None:
            pending.append(spec)
        else:
            report(done)
    notes: list[str] = []
    if pending:
        if scheduler is not None:
            _run_dask(pending, scheduler, report, notes)
        else:
            _run_local(pending, workers, report)
    result = SweepResult(
        scenario=specs[0].scenario, seeds=sorted({s.seed for s in specs}),
        sets=[(key, list(values)) for key, values in sets],
        outcomes=[outcomes[spec] for spec in specs], out_dir=out,
        results_csv=out / "results.csv", summary_md=out / "summary.md", plots=[],
        wall_time_s=0.0, notes=notes)
    _write_outputs(result)
    result.wall_time_s = time.perf_counter() - start
    return result


def _write_variants(specs: Sequence[RunSpec]) -> None:
    """``runs/<directory>/variant.json`` of each variant: its readable name and values."""
    written: set[str] = set()
    for spec in specs:
        if spec.variant in written:
            continue
        written.add(spec.variant)
        directory = spec.out_dir / "runs" / spec.variant
        directory.mkdir(parents=True, exist_ok=True)
        write_json(directory / "variant.json", {
            "variant": spec.variant_name, "directory": spec.variant,
            "set": {key: value for key, value in spec.params}})


# ---------------------------------------------------------------------- command line

USAGE = ("cosim sweep SCENARIO --seeds SEEDS [--set KEY=V1,V2 ...] [--duration S] "
         "[--workers N] [--scheduler tcp://HOST:PORT] --out DIR")

_EPILOG = """\
Each --set names a field of the scenario by its dotted path (cybercars.0.cruise_speed_mps,
cybercars.*.localisation.mode, demand.pedestrians_per_hour) and gives comma-separated
values, read as YAML scalars (3, 2.5, true, ekf). Every combination of the values is a
variant, run once per seed into DIR/runs/VARIANT/seed-N/ (VARIANT: key=value+key=value,
shortened with a digest when it has other characters than a-z 0-9 . _ = + -; its
variant.json has the readable name). Runs already complete in DIR are not run again: rerun
the same command to resume an interrupted sweep. --duration S stops every run at S seconds
(the first S seconds of the full run; the demand stays that of duration_s).

Outputs: DIR/results.csv (one row per run), DIR/summary.md (per variant: mean, 95 % CI,
min, max of each metric), DIR/plots/METRIC.png.

With --scheduler the runs go to a Dask distributed cluster; start its workers with one
thread each (dask worker tcp://HOST:PORT --nthreads 1), since libsumo runs one simulation
per process, with cosim installed and DIR and the scenario's files at the same paths.

Exit codes: 0 every run done, 1 some run failed (the others are still summarised), 2 bad
input (nothing was run)."""


def _seeds_arg(text: str) -> list[int]:
    try:
        return parse_seeds(text)
    except InputError as exc:
        raise argparse.ArgumentTypeError(exc.message) from None


def _workers_arg(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected at least 1, got {text!r}")
    return value


def add_parser(sub: Any) -> None:
    """Register `cosim sweep` on the subparsers of the command line."""
    sweep = sub.add_parser(
        "sweep", help="run a scenario over seeds and parameter variants, then compare",
        usage=USAGE.replace("cosim sweep", "%(prog)s", 1),
        description="Run a scenario for every combination of seeds and --set values, in "
                    "parallel, and summarise the results per variant.",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    sweep.add_argument("scenario", type=Path, help="scenario YAML file")
    sweep.add_argument("--seeds", type=_seeds_arg, required=True, metavar="SEEDS",
                       help="seeds to run: 1-20, 1,4,7 or 1-5,10")
    sweep.add_argument("--set", action="append", default=[], metavar="KEY=V1,V2",
                       dest="sets", help="a field to vary and its values (repeatable)")
    sweep.add_argument("--duration", type=argtypes.positive, metavar="S",
                       help="stop every run at S seconds, at most the scenario's duration_s")
    sweep.add_argument("--workers", type=_workers_arg, default=2, metavar="N",
                       help="local worker processes (default 2; not used with --scheduler)")
    sweep.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                       help="run on this Dask scheduler instead of local processes")
    sweep.add_argument("--out", type=Path, required=True, metavar="DIR",
                       help="sweep directory (runs/, results.csv, summary.md, plots/)")
    sweep.set_defaults(handler=cmd_sweep)


def cmd_sweep(args: argparse.Namespace, console: Console) -> int:
    """Handler of `cosim sweep`: 0 every run done, 1 some failed; raises InputError."""
    sets = parse_sets(args.sets)
    seeds: list[int] = args.seeds
    if console.is_terminal:
        with Progress(TextColumn("[bold]{task.description}"), BarColumn(),
                      MofNCompleteColumn(), TextColumn("runs, {task.fields[failed]} failed"),
                      TimeElapsedColumn(), TimeRemainingColumn(), console=console,
                      transient=True) as bar:
            total = math.prod(len(values) for _, values in sets) * len(seeds)
            task = bar.add_task(f"sweep {args.scenario.name}", total=total, failed=0)
            failed = [0]

            def progress(outcome: RunOutcome, finished: int, total: int) -> None:
                failed[0] += outcome.status == FAILED
                bar.update(task, completed=finished, total=total, failed=failed[0])

            result = run_sweep(args.scenario, seeds, sets, args.out, workers=args.workers,
                               scheduler=args.scheduler, progress=progress,
                               stop_at_s=args.duration)
    else:  # a log: one line per finished run
        def log(outcome: RunOutcome, finished: int, total: int) -> None:
            took = (f" in {outcome.wall_time_s:.0f} s" if outcome.wall_time_s is not None
                    else "")
            console.print(f"[{finished}/{total}] {outcome.spec.label}: {outcome.status}{took}",
                          markup=False, highlight=False)

        result = run_sweep(args.scenario, seeds, sets, args.out, workers=args.workers,
                           scheduler=args.scheduler, progress=log, stop_at_s=args.duration)
    _print_result(console, result)
    return 1 if result.failed else 0


def _print_result(console: Console, result: SweepResult) -> None:
    n = len(result.outcomes)
    console.print(
        f"sweep of {result.scenario.name}: {n} run(s) ({result.variants} variant(s) x "
        f"{len(result.seeds)} seed(s)): {result.count(OK)} ran, "
        f"{result.count(SKIPPED_DONE)} already done, {result.count(FAILED)} failed, in "
        f"{result.wall_time_s:.1f} s", markup=False, highlight=False)
    for outcome in result.failed[:5]:
        console.print(f"failed: {outcome.spec.label}: {outcome.error}", markup=False,
                      highlight=False, soft_wrap=True)
    if len(result.failed) > 5:
        console.print(f"... and {len(result.failed) - 5} more failed run(s), see "
                      f"{result.results_csv}", markup=False, highlight=False)
    for note in result.notes:
        console.print(f"note: {note}", markup=False, highlight=False)
    console.print(f"results in {result.results_csv} and {result.summary_md}; "
                  f"{len(result.plots)} plot(s) in {result.out_dir / 'plots'}",
                  markup=False, highlight=False)
