"""The files of a sweep: results.csv, summary.md, plots/ and each variant's variant.json.

Outputs in ``OUT``, each written atomically (a private temporary file renamed over ``NAME``,
`cosim.results.writer`):

- ``results.csv``: one row per run, in plan order (variant, then seed): ``variant`` (its
  readable name), one column per ``--set`` field path (its value), ``seed``, ``status``
  (ok, skipped-done, failed; interrupted and not-run in a sweep stopped by a signal),
  ``error``, ``run_dir`` (``runs/<directory>/seed-<n>``),
  ``wall_time_s``, then the run metrics in alphabetical order (see `run_metrics`).
  Everything but ``wall_time_s`` (and ``status``, ``ok`` on the run that made a result and
  ``skipped-done`` on later ones) depends only on the runs' summary.json files, whatever
  the executor and the number of workers.
- ``summary.md``: a header (scenario, seeds, variants, the aggregation rule), then per
  variant the runs that failed and the cybercars that did not arrive (told apart: one still
  driving when the run ended had too short a duration), and a table ``metric | n | mean |
  95 % CI | min | max`` over its seeds, the outcomes first (`summarised`); the confidence
  interval is Student's t on the per-run values (n >= 2), cut to the metric's range and
  marked where it would leave it (`interval`).
- ``plots/<metric>.png``: the mean and its 95 % CI per variant, for the headline metrics
  present (`HEADLINE_METRICS`).
- ``runs/<directory>/variant.json``: the variant's readable name and values.
"""

from __future__ import annotations

import csv
import io
import itertools
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from cosim.results.plots import save_figure
from cosim.results.summary import metric_info
from cosim.results.writer import write_json, write_text
from cosim.sweep.aggregate import Aggregate, Variant, aggregate
from cosim.sweep.plan import RunSpec
from cosim.sweep.variants import scalar_text
from cosim.sweep.worker import FAILED, INTERRUPTED, NOT_RUN, OK, SKIPPED_DONE, RunOutcome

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

SUMMARY_FIRST = (
    "completed",
    "safety.collisions",
    "safety.collisions_at_fault",
    "safety.min_distance_pedestrian_m",
    "safety.min_distance_vehicle_m",
    "safety.min_ttc_pedestrian_s",
    "safety.min_ttc_vehicle_s",
    "safety.min_ttc_curved_vehicle_s",
    "safety.conflicts_ttc_below_1_5s",
    "safety.conflicts_standing",
    "safety.emergency_stops",
    "safety.time_above_speed_limit_s",
    "mean_speed_mps",
    "safety.travel_time_s",
    "localisation.position_rmse_m",
    "path_lateral_error_rms_m",
)
"""The metrics summary.md lists first, in this order (the rest follow alphabetically):
how the cybercars fared, closest approaches first."""
NOT_SUMMARISED = ("collisions", "depart_time_s", "path_length_m", "sumo.max_persons",
                  "sumo.max_vehicles")
"""Metrics results.csv keeps but summary.md leaves out: the scenario's inputs (when the
cybercar departs, how long its path is), the size of SUMO's crowd, not outcomes, and
``collisions``, the same count as ``safety.collisions``."""
_NON_NEGATIVE_UNITS = ("count", "m", "s", "m/s", "deg", "fraction")

FIXED_COLUMNS = ("seed", "status", "error", "run_dir", "wall_time_s")
"""results.csv columns between the variant parameters and the metrics."""
WALL_CLOCK_COLUMNS = ("wall_time_s",)
"""results.csv columns that depend on the machine, not on the runs' inputs."""


def write_outputs(out_dir: Path, scenario: Path, seeds: Sequence[int],
                  sets: Sequence[tuple[str, Sequence[Any]]], outcomes: Sequence[RunOutcome]
                  ) -> list[Path]:
    """Write results.csv, summary.md and plots/ of the outcomes (in plan order) into
    `out_dir`; returns the plots written."""
    numbers = aggregate(outcomes)
    write_text(out_dir / "results.csv", results_csv(outcomes, numbers))
    write_text(out_dir / "summary.md", summary_md(scenario, seeds, sets, outcomes, numbers))
    return write_plots(out_dir / "plots", numbers)


def write_variants(specs: Sequence[RunSpec]) -> None:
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


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return str(value)


def results_csv(outcomes: Sequence[RunOutcome], numbers: Aggregate) -> str:
    """The text of results.csv: one row per run, in the order of `outcomes`."""
    params = [key for key, _ in outcomes[0].spec.params] if outcomes else []
    stream = io.StringIO()
    writer = csv.writer(stream, lineterminator="\n")
    columns = ["variant", *params, *FIXED_COLUMNS, *numbers.metrics]
    writer.writerow(columns)
    for outcome, values in zip(outcomes, numbers.per_run, strict=True):
        spec = outcome.spec
        row: dict[str, Any] = {"variant": spec.variant_name}
        row.update({key: scalar_text(value) for key, value in spec.params})
        row.update(seed=spec.seed, status=outcome.status, error=outcome.error,
                   run_dir=f"runs/{spec.variant}/seed-{spec.seed}",
                   wall_time_s=outcome.wall_time_s)
        row.update(values)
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


def summary_md(scenario: Path, seeds: Sequence[int], sets: Sequence[tuple[str, Sequence[Any]]],
               outcomes: Sequence[RunOutcome], numbers: Aggregate) -> str:
    """The text of summary.md: the sweep, then a table of statistics per variant."""
    name = next((o.summary.get("scenario") for o in outcomes if o.summary), None)
    lines = [f"# Sweep of {name or scenario.stem}", "",
             f"- scenario: `{scenario}`",
             f"- seeds: {_seed_ranges(seeds)} ({len(seeds)})"]
    if sets:
        shown = "; ".join(f"`{key}` = {', '.join(scalar_text(v) for v in values)}"
                          for key, values in sets)
        lines.append(f"- variants: {len(numbers.variants)} ({shown})")
    else:
        lines.append("- variants: 1 (the scenario as it is)")
    stop = outcomes[0].spec.stop_at_s if outcomes else None
    if stop is not None:
        lines.append(f"- every run stopped at {stop:g} s (--duration)")
    lines += [f"- runs: {len(outcomes)}, " + _counts(outcomes)]
    unfinished = sum(o.status in (INTERRUPTED, NOT_RUN) for o in outcomes)
    if unfinished:
        lines.append(f"- **the sweep was interrupted**: {unfinished} run(s) not finished; "
                     "run the same command again to finish them")
    lines += [
        "- metrics: per run, aggregated over its cybercars: the sum of counts (collisions, "
        "conflicts, emergency stops, poles), the minimum of minima, the maximum of maxima, "
        "the mean of the rest (`completed`: the fraction of cybercars that completed)",
        "- statistics over the runs of a variant that have the metric (n): mean, 95 % "
        "confidence interval of the mean (Student t), min, max; an interval that would "
        "reach beyond what the metric can be (below 0, a fraction above 1), as Student's "
        "does with few runs, is cut there and marked *",
    ]
    metrics = summarised(numbers.metrics)
    for variant in numbers.variants:
        lines += _variant_section(variant, metrics)
    return "\n".join(lines) + "\n"


def summarised(metrics: Sequence[str]) -> list[str]:
    """The metrics of summary.md, in its order (`SUMMARY_FIRST`, then alphabetical),
    without those it leaves out (`NOT_SUMMARISED`)."""
    first = [m for m in SUMMARY_FIRST if m in metrics]
    return first + [m for m in metrics if m not in first and m not in NOT_SUMMARISED]


def interval(metric: str, mean: float, half_width: float) -> tuple[float, float, bool]:
    """The 95 % interval of a metric's mean, cut to the values the metric can take (not
    below 0 for counts, lengths, times, speeds and angles' errors; not above 1 for a
    fraction): (low, high, whether it was cut)."""
    low, high = mean - half_width, mean + half_width
    info = metric_info(metric)
    unit = info.unit if info is not None else ""
    cut = False
    if unit in _NON_NEGATIVE_UNITS and low < 0.0:
        low, cut = 0.0, True
    if unit == "fraction" and high > 1.0:
        high, cut = 1.0, True
    return low, high, cut


def _counts(outcomes: Sequence[RunOutcome]) -> str:
    """``3 done, 1 failed``: the runs done, then those of each other status there is."""
    done = sum(o.status in (OK, SKIPPED_DONE) for o in outcomes)
    parts = [f"{done} done"]
    for status in (FAILED, INTERRUPTED, NOT_RUN):
        n = sum(o.status == status for o in outcomes)
        if n or status == FAILED:
            parts.append(f"{n} {status}")
    return ", ".join(parts)


def _variant_section(variant: Variant, metrics: Sequence[str]) -> list[str]:
    spec = variant.runs[0].spec
    failed = [o for o in variant.runs if o.status not in (OK, SKIPPED_DONE)]
    title = (", ".join(f"{k} = {scalar_text(v)}" for k, v in spec.params)
             if spec.params else "base")
    lines = ["", f"## {title}", "",
             f"Runs in `runs/{spec.variant}/`: {_counts(variant.runs)}.", ""]
    for outcome in failed:
        lines.append(f"- {outcome.status}: seed {outcome.spec.seed}: {outcome.error}")
    unfinished = [(o.spec.seed, car, block.get("stop_reason"))
                  for o in variant.runs if o.summary is not None
                  for car, block in o.summary.get("cybercars", {}).items()
                  if not block.get("completed")]
    for seed, car, reason in unfinished:
        what = ("still driving when the run ended (it ended before the cybercar could "
                "arrive: not a failure)" if reason == "driving" else
                f"did not arrive: {reason}")
        lines.append(f"- seed {seed}: {car} {what}")
    if failed or unfinished:
        lines.append("")
    lines += ["| metric | n | mean | 95 % CI | min | max |",
              "|---|--:|--:|--:|--:|--:|"]
    for metric in metrics:
        s = variant.stats[metric]
        ci = "-"
        if s.mean is not None and s.half_width is not None:
            low, high, cut = interval(metric, s.mean, s.half_width)
            ci = f"[{_num(low)}, {_num(high)}]" + (" *" if cut else "")
        lines.append(f"| {metric} | {s.n} | {_num(s.mean)} | {ci} | {_num(s.min)} | "
                     f"{_num(s.max)} |")
    return lines


def _variant_labels(variants: Sequence[Variant]) -> list[str]:
    """Tick labels: one ``name=value`` line per --set, the name shortened to its last part
    where that is unambiguous."""
    params = [v.runs[0].spec.params for v in variants]
    keys = [k for k, _ in params[0]] if params else []
    if not keys:
        return ["base" for _ in variants]
    leaves = [k.rsplit(".", 1)[-1] for k in keys]
    names = [leaf if leaves.count(leaf) == 1 else key
             for key, leaf in zip(keys, leaves, strict=True)]
    return ["\n".join(f"{n}={scalar_text(v)}" for n, (_, v) in zip(names, p, strict=True))
            for p in params]


def write_plots(plot_dir: Path, numbers: Aggregate) -> list[Path]:
    """``plot_dir/<metric>.png`` for each headline metric some run has: the mean and its
    95 % CI per variant. Returns the files written."""
    variants = numbers.variants
    wanted = [m for m in HEADLINE_METRICS
              if m in numbers.metrics and any(v.stats[m].n for v in variants)]
    if not wanted:
        return []
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    plot_dir.mkdir(parents=True, exist_ok=True)
    labels = _variant_labels(variants)
    written = []
    for metric in wanted:
        figure = Figure(figsize=(max(5.0, 1.5 + 1.1 * len(variants)), 3.8),
                        layout="constrained")
        FigureCanvasAgg(figure)
        ax = figure.add_subplot()
        stats = [v.stats[metric] for v in variants]
        xs = [i for i, s in enumerate(stats) if s.mean is not None]
        means = [stats[i].mean or 0.0 for i in xs]
        errors = [stats[i].half_width or 0.0 for i in xs]
        ax.errorbar(xs, means, yerr=errors, fmt="o", capsize=5, color="tab:blue")
        for i in xs:
            ax.annotate(f"n={stats[i].n}", (i, stats[i].mean or 0.0),
                        textcoords="offset points", xytext=(8, 0), fontsize=7,
                        va="center")
        ax.set_xticks(range(len(variants)), labels, fontsize=8,
                      rotation=30 if len(variants) > 4 else 0)
        ax.set_xlim(-0.5, len(variants) - 0.5)
        ax.set_ylabel(metric)
        ax.set_title(f"{metric}: mean and 95 % CI over seeds", fontsize=10)
        ax.grid(axis="y", alpha=0.3)
        path = plot_dir / f"{metric}.png"
        save_figure(figure, path, dpi=100)
        written.append(path)
    return written
