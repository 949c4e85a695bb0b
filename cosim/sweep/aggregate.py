"""The numbers of a sweep, from the runs' summaries alone: pure functions, no files.

Aggregation over the cybercars of a run (`run_metrics`): every numeric leaf of a cybercar's
block of summary.json is a metric named by its dotted path (``distance_m``,
``localisation.position_rmse_m``, ``safety.min_ttc_s``; booleans count as 0/1, so
``completed`` becomes the fraction of cybercars that completed their path). The cybercars'
values (nulls left out) are then combined as `aggregation` says, which is what the metric's
field in the typed summary declares (`cosim.results.summary`): summed for counts, the
minimum for minima (closest approaches, TTC, PET), the maximum for maxima, the mean for the
rest. The run-level ``sumo.max_persons``, ``sumo.max_vehicles`` and
``sumo.collisions`` are added as they are.

Statistics over the runs of a variant (`describe`): n, mean, the 95 % confidence interval
of the mean (Student's t on the per-run values, n >= 2), min and max.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

from cosim.results.summary import metric_info
from cosim.sweep.worker import RunOutcome

Metrics = dict[str, float | int | None]
"""The metrics of one run, by dotted name (None: no cybercar had a value)."""
How = Literal["sum", "min", "max", "mean"]
"""How the cybercars' values of a metric make the run's value."""

def aggregation(metric: str) -> How:
    """How a metric is aggregated over the cybercars of a run: as its field in the typed
    summary says (`cosim.results.summary.metric_info`); averaged when it is no metric of
    its own (a label, a single cybercar's time) or unknown to this version."""
    info = metric_info(metric)
    if info is None or info.over == "none":
        return "mean"
    return info.over


def _leaves(block: Mapping[str, Any], prefix: str, out: Metrics) -> None:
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


def _combine(how: How, values: list[float | int]) -> float | int | None:
    if not values:
        return None
    if how == "sum":
        return sum(values) if all(isinstance(v, int) for v in values) else math.fsum(values)
    if how == "min":
        return min(values)
    if how == "max":
        return max(values)
    return math.fsum(values) / len(values)


def run_metrics(summary: Mapping[str, Any]) -> Metrics:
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
        leaves: Metrics = {}
        _leaves(block, "", leaves)
        for name, value in leaves.items():
            values = per_car.setdefault(name, [])
            if value is not None:
                values.append(value)
    out = {name: _combine(aggregation(name), values) for name, values in per_car.items()}
    sumo = summary.get("sumo")
    if isinstance(sumo, Mapping):
        leaves = {}
        _leaves(sumo, "sumo.", leaves)
        out.update(leaves)
    return out


def t_quantile_975(df: int) -> float:
    """The 0.975 quantile of Student's t with `df` degrees of freedom (scipy)."""
    if df < 1:
        raise ValueError(f"degrees of freedom must be >= 1, got {df}")
    from scipy import stats

    return float(stats.t.ppf(0.975, df))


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


@dataclass(frozen=True)
class Variant:
    """The runs of one variant and the statistics of each metric over them."""

    runs: list[RunOutcome]
    """In plan order (seeds ascending)."""
    stats: dict[str, Stats]
    """Per metric (every metric of the sweep; n = 0 where no run of this variant has it)."""


@dataclass(frozen=True)
class Aggregate:
    """The numbers of a sweep: per run its metrics, per variant their statistics."""

    metrics: list[str]
    """Every metric of the runs, in alphabetical order."""
    per_run: list[Metrics]
    """The metrics of each run, in plan order (empty for a run without a summary)."""
    variants: list[Variant]
    """In plan order."""


def aggregate(outcomes: Sequence[RunOutcome]) -> Aggregate:
    """Per-run metrics (`run_metrics`) and per-variant statistics (`describe`) of the
    outcomes of a sweep, given in plan order."""
    per_run = [run_metrics(o.summary) if o.summary is not None else {} for o in outcomes]
    metrics = sorted({name for values in per_run for name in values})
    groups: dict[int, list[tuple[RunOutcome, Metrics]]] = {}
    for outcome, values in zip(outcomes, per_run, strict=True):
        groups.setdefault(outcome.spec.variant_index, []).append((outcome, values))
    variants = []
    for index in sorted(groups):
        runs = groups[index]
        stats = {}
        for metric in metrics:
            found = [values.get(metric) for _, values in runs]
            stats[metric] = describe([v for v in found if v is not None])
        variants.append(Variant([o for o, _ in runs], stats))
    return Aggregate(metrics, per_run, variants)
