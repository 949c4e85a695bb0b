"""`cosim sweep`: run a scenario over seeds and parameter variants, then compare them.

A sweep is the cartesian product of the seeds and of the values of each ``--set`` option:
``--set cybercars.0.cruise_speed_mps=3,4 --set cybercars.*.localisation.mode=ekf,odometry``
makes four variants, each run once per seed. Every (variant, seed) is one run, written to
``OUT/runs/<directory>/seed-<n>/`` (a complete run directory, as ``cosim run`` writes it).
``--duration T`` stops every run at T seconds (the scenario's ``stop_at_s``). Running the
same command again skips the runs whose ``summary.json`` is complete and was made from the
same inputs (status ``skipped-done``, their results still included), so an interrupted
sweep is resumed that way.

The package, along the stages of a sweep:

- `cosim.sweep.variants`: a variant's readable name and its directory name;
- `cosim.sweep.plan`: ``--seeds`` and ``--set`` parsed, the runs listed (`plan_runs`);
- `cosim.sweep.checks`: every variant validated up front, the digest of each run's inputs;
- `cosim.sweep.worker`: one run in a worker process (`execute`), never raising;
- `cosim.sweep.executors`: where the runs happen, behind one `Executor` protocol: a local
  `ProcessPool` or a `DaskCluster`;
- `cosim.sweep.aggregate`: pure: the metrics of each run, the statistics of each variant;
- `cosim.sweep.outputs`: results.csv, summary.md, plots/;
- `cosim.sweep.run`: the whole sweep (`run_sweep`);
- `cosim.sweep.command`: the ``cosim sweep`` command line (`add_parser`).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

# the module `aggregate` holds a function of its name: imported now, the package's name is
# the function's, as it was before the lazy exports (the module is light)
from cosim.sweep.aggregate import (
    Aggregate,
    Stats,
    aggregate,
    aggregation,
    describe,
    run_metrics,
    t_quantile_975,
)

if TYPE_CHECKING:
    from cosim.sweep.checks import VariantChecker, inputs_digest
    from cosim.sweep.command import USAGE, add_parser, cmd_sweep
    from cosim.sweep.executors import (
        DASK_CONNECT_TIMEOUT_S,
        DASK_WORKER_WAIT_S,
        MAX_TASKS_PER_CHILD,
        DaskCluster,
        Executor,
        ProcessPool,
        Report,
        executor_for,
    )
    from cosim.sweep.outputs import (
        FIXED_COLUMNS,
        HEADLINE_METRICS,
        WALL_CLOCK_COLUMNS,
        results_csv,
        summary_md,
        write_outputs,
    )
    from cosim.sweep.plan import MAX_RUNS, RunSpec, parse_seeds, parse_sets, plan_runs
    from cosim.sweep.run import ProgressCallback, SweepResult, run_sweep
    from cosim.sweep.variants import scalar_text, variant_name, variant_slug
    from cosim.sweep.worker import FAILED, OK, SKIPPED_DONE, RunOutcome, already_done, execute

_EXPORTS = {
    "Aggregate": "cosim.sweep.aggregate",
    "DASK_CONNECT_TIMEOUT_S": "cosim.sweep.executors",
    "DASK_WORKER_WAIT_S": "cosim.sweep.executors",
    "DaskCluster": "cosim.sweep.executors",
    "Executor": "cosim.sweep.executors",
    "FAILED": "cosim.sweep.worker",
    "FIXED_COLUMNS": "cosim.sweep.outputs",
    "HEADLINE_METRICS": "cosim.sweep.outputs",
    "MAX_RUNS": "cosim.sweep.plan",
    "MAX_TASKS_PER_CHILD": "cosim.sweep.executors",
    "OK": "cosim.sweep.worker",
    "ProcessPool": "cosim.sweep.executors",
    "ProgressCallback": "cosim.sweep.run",
    "Report": "cosim.sweep.executors",
    "RunOutcome": "cosim.sweep.worker",
    "RunSpec": "cosim.sweep.plan",
    "SKIPPED_DONE": "cosim.sweep.worker",
    "Stats": "cosim.sweep.aggregate",
    "SweepResult": "cosim.sweep.run",
    "USAGE": "cosim.sweep.command",
    "VariantChecker": "cosim.sweep.checks",
    "WALL_CLOCK_COLUMNS": "cosim.sweep.outputs",
    "add_parser": "cosim.sweep.command",
    "aggregate": "cosim.sweep.aggregate",
    "aggregation": "cosim.sweep.aggregate",
    "already_done": "cosim.sweep.worker",
    "cmd_sweep": "cosim.sweep.command",
    "describe": "cosim.sweep.aggregate",
    "execute": "cosim.sweep.worker",
    "executor_for": "cosim.sweep.executors",
    "inputs_digest": "cosim.sweep.checks",
    "parse_seeds": "cosim.sweep.plan",
    "parse_sets": "cosim.sweep.plan",
    "plan_runs": "cosim.sweep.plan",
    "results_csv": "cosim.sweep.outputs",
    "run_metrics": "cosim.sweep.aggregate",
    "run_sweep": "cosim.sweep.run",
    "scalar_text": "cosim.sweep.variants",
    "summary_md": "cosim.sweep.outputs",
    "t_quantile_975": "cosim.sweep.aggregate",
    "variant_name": "cosim.sweep.variants",
    "variant_slug": "cosim.sweep.variants",
    "write_outputs": "cosim.sweep.outputs",
}
"""Where each name of the package is defined: imported on first use, so that the command
line (which registers `cosim sweep`) does not load the simulation to parse its options."""

__all__ = ["DASK_CONNECT_TIMEOUT_S", "DASK_WORKER_WAIT_S", "FAILED", "FIXED_COLUMNS",
           "HEADLINE_METRICS", "MAX_RUNS", "MAX_TASKS_PER_CHILD", "OK", "SKIPPED_DONE",
           "USAGE", "WALL_CLOCK_COLUMNS", "Aggregate", "DaskCluster", "Executor",
           "ProcessPool", "ProgressCallback", "Report", "RunOutcome", "RunSpec", "Stats",
           "SweepResult", "VariantChecker", "add_parser", "aggregate", "aggregation",
           "already_done", "cmd_sweep", "describe", "execute", "executor_for",
           "inputs_digest", "parse_seeds", "parse_sets", "plan_runs", "results_csv",
           "run_metrics", "run_sweep", "scalar_text", "summary_md", "t_quantile_975",
           "variant_name", "variant_slug", "write_outputs"]


def __getattr__(name: str) -> Any:
    """A name of the package, imported from its module on first use."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)
