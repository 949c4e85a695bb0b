"""``cosim sweep``: the command line of a sweep (registered by `add_parser`)."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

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
from cosim.errors import InputError
from cosim.interrupts import EXIT_INTERRUPTED
from cosim.sweep.plan import parse_seeds, parse_sets
from cosim.sweep.worker import FAILED, INTERRUPTED, NOT_RUN, OK, SKIPPED_DONE, RunOutcome

if TYPE_CHECKING:  # the command line imports this module: the sweep itself only to run it
    from cosim.sweep.run import SweepResult

USAGE = ("cosim sweep SCENARIO --seeds SEEDS [--set KEY=V1,V2 ...] [--duration S] "
         "[--workers N] [--scheduler tcp://HOST:PORT] --out DIR")

_EPILOG = """\
Each --set names a field of the scenario by its dotted path (cybercars.0.cruise_speed_mps,
cybercars.*.localisation.mode, demand.pedestrians_per_hour) and gives comma-separated
values, read as YAML scalars (3, 2.5, true, ekf; only true and false are booleans, so
law=off names the law off). Every combination of the values is a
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

Ctrl-C or SIGTERM stops the sweep: the runs under way stop as cosim run does, results.csv
and summary.md are written for what finished (the rest: interrupted or not-run), and
rerunning the same command finishes it.

Exit codes: 0 every run done, 1 some run failed (the others are still summarised), 2 bad
input (nothing was run), 130 interrupted."""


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
    """Handler of `cosim sweep`: 0 every run done, 1 some failed, 130 interrupted; raises
    InputError."""
    from cosim.sweep.run import run_sweep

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
    if result.interrupted is not None:
        return EXIT_INTERRUPTED
    return 1 if result.failed or result.unfinished else 0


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
    if result.interrupted is not None:
        stopped = sum(o.status == INTERRUPTED for o in result.outcomes)
        never = sum(o.status == NOT_RUN for o in result.outcomes)
        sys.stderr.write(f"interrupted by {result.interrupted}: {stopped} run(s) stopped "
                         f"part-way, {never} not run; run the same command again to finish "
                         "the sweep\n")
