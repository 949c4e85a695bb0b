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

from cosim.sweep.aggregate import (
    Aggregate,
    Stats,
    aggregate,
    aggregation,
    describe,
    run_metrics,
    t_quantile_975,
)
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

__all__ = ["DASK_CONNECT_TIMEOUT_S", "DASK_WORKER_WAIT_S", "FAILED", "FIXED_COLUMNS",
           "HEADLINE_METRICS", "MAX_RUNS", "MAX_TASKS_PER_CHILD", "OK", "SKIPPED_DONE",
           "USAGE", "WALL_CLOCK_COLUMNS", "Aggregate", "DaskCluster", "Executor",
           "ProcessPool", "ProgressCallback", "Report", "RunOutcome", "RunSpec", "Stats",
           "SweepResult", "VariantChecker", "add_parser", "aggregate", "aggregation",
           "already_done", "cmd_sweep", "describe", "execute", "executor_for",
           "inputs_digest", "parse_seeds", "parse_sets", "plan_runs", "results_csv",
           "run_metrics", "run_sweep", "scalar_text", "summary_md", "t_quantile_975",
           "variant_name", "variant_slug", "write_outputs"]
