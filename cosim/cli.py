"""Command line: parse the arguments, load the scenario, run, print a summary.

Exit codes: 0 success, 1 the run failed, 2 bad input (one line on stderr naming the file and
the field), 130 stopped by Ctrl-C or SIGTERM (`cosim.interrupts`).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeRemainingColumn,
)
from rich.table import Table

from cosim import __version__, argtypes, osm_import, poles_cli, sweep
from cosim.errors import InputError, RunError
from cosim.interrupts import EXIT_INTERRUPTED, Interrupted, handling_stops, set_phase
from cosim.paths import check_output_file
from cosim.results.formatting import format_value

if TYPE_CHECKING:
    from cosim.scenario import Scenario
    from cosim.world.live_view import GuiOptions

EXIT_OK, EXIT_FAILURE, EXIT_BAD_INPUT = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error on one line (exit code 2)."""

    def error(self, message: str) -> NoReturn:
        raise InputError(f"{message} (see '{self.prog} --help')")

    def _get_values(self, action: argparse.Action, arg_strings: list[str]) -> Any:
        # Python 3.11's argparse drops a value "--" (``--spacing=--``) and hands the option
        # an empty list, without calling its type: refuse it as the type would
        if action.nargs is None and action.option_strings and arg_strings == ["--"]:
            self.error(f"argument {'/'.join(action.option_strings)}: expected a value, "
                       "got '--'")
        return super()._get_values(action, arg_strings)


def build_parser() -> argparse.ArgumentParser:
    """The parser of the `cosim` command line, every subcommand registered; a usage error
    raises `InputError` (one line), and each subcommand sets its ``handler``."""
    parser = _Parser(prog="cosim", description="Co-simulation of cybercars with SUMO.")
    parser.add_argument("--version", action="version", version=f"cosim {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    run = sub.add_parser("run", help="run a scenario file")
    run.add_argument("scenario", type=Path, help="scenario YAML file")
    run.add_argument("--out", type=Path, help="run directory (default: runs/NAME-sSEED)")
    run.add_argument("--seed", type=argtypes.seed, help="override the scenario's seed")
    run.add_argument("--duration", type=argtypes.positive, metavar="S",
                     help="stop the run at S seconds, at most the scenario's duration_s (the "
                          "first S seconds of the full run: the demand stays that of "
                          "duration_s)")
    run.add_argument("--quiet", action="store_true", help="print nothing but errors")
    run.add_argument("--gui", action="store_true",
                     help="run in sumo-gui (through traci) and draw what the cybercars believe")
    run.add_argument("--follow", metavar="ID",
                     help="with --gui: the cybercar the view follows (default: the first)")
    run.add_argument("--delay", type=argtypes.between(0.0, 60_000.0, "ms"), default=0.0,
                     metavar="MS",
                     help="with --gui: sumo-gui's delay between steps [ms] (default 0)")
    run.add_argument("--screenshot", type=Path, metavar="FILE.png",
                     help="with --gui: a picture of the view at the last step, of the "
                          "window's size")
    run.add_argument("--window", type=argtypes.window_size, metavar="WxH",
                     help="with --gui: sumo-gui's window (and the screenshot's) size in "
                          "pixels (default 1280x900)")
    run.set_defaults(handler=_cmd_run)

    validate = sub.add_parser("validate", help="check a scenario file against its network")
    validate.add_argument("scenario", type=Path)
    validate.set_defaults(handler=_cmd_validate)

    poles_cli.add_parser(sub)
    sweep.add_parser(sub)
    osm_import.add_parser(sub)

    analyse = sub.add_parser(
        "analyse", help="derive a run's metrics again from its records (no SUMO)")
    analyse.add_argument("directory", type=Path, help="run directory")
    analyse.set_defaults(handler=_cmd_analyse)

    report = sub.add_parser("report", help="write report.html for a run or a sweep directory")
    report.add_argument("directory", type=Path, help="a run directory or a sweep directory")
    report.add_argument("--out", type=Path, help="the page (default: DIRECTORY/report.html)")
    report.set_defaults(handler=_cmd_report)

    replay = sub.add_parser("replay", help="animate a run from its records (GIF or MP4)")
    replay.add_argument("run_dir", type=Path, help="a run directory")
    replay.add_argument("--out", type=Path, required=True, help="run.gif or run.mp4")
    replay.add_argument("--cybercar", help="the cybercar followed (default: the first)")
    replay.add_argument("--start", type=argtypes.non_negative, metavar="S",
                        help="from this time [s] (default: its departure)")
    replay.add_argument("--end", type=argtypes.positive, metavar="S",
                        help="to this time [s] (default: the end of the records)")
    replay.add_argument("--at", type=argtypes.non_negative, metavar="T",
                        help="a clip of the 10 s around T [s] (an incident of the report), "
                             "in real time unless --speed says otherwise; instead of "
                             "--start and --end")
    replay.add_argument("--speed", type=argtypes.between(0.01, 10_000.0), default=None,
                        help="simulated seconds per second of video (default 10; 1 with "
                             "--at)")
    replay.add_argument("--fps", type=argtypes.int_between(1, 120), default=10,
                        help="frames per second (default 10)")
    replay.add_argument("--view", type=argtypes.between(0.0, 100_000.0, "m"),
                        default=60.0, metavar="M",
                        help="width of the view around the cybercar [m]; 0: the whole map "
                             "(default 60)")
    replay.set_defaults(handler=_cmd_replay)

    schema = sub.add_parser("schema", help="print the JSON Schema of scenario files")
    schema.add_argument("--markdown", action="store_true",
                        help="print the field reference as Markdown tables instead")
    schema.set_defaults(handler=_cmd_schema)
    return parser


def _load_run(args: argparse.Namespace) -> Scenario:
    """The scenario of `cosim run`, with its --seed and --duration (as ``stop_at_s``).

    Raises:
        InputError: a bad scenario, or a --duration longer than its ``duration_s``.
    """
    from cosim.scenario import load_scenario

    overrides: dict[str, Any] = {}
    if args.seed is not None:
        overrides["seed"] = args.seed
    scenario = load_scenario(args.scenario, overrides)
    if args.duration is None:
        return scenario
    if args.duration > scenario.duration_s:
        raise InputError(f"{args.duration:g} s is longer than the scenario's duration_s "
                         f"({scenario.duration_s:g} s): --duration stops a run early; to "
                         "make it longer, change duration_s", field="--duration")
    try:
        return load_scenario(args.scenario, {**overrides, "stop_at_s": args.duration})
    except InputError as exc:
        if exc.field != "stop_at_s":
            raise
        raise InputError(exc.message, field="--duration") from None  # not the file's


def _cmd_run(args: argparse.Namespace, console: Console) -> int:
    from cosim.paths import check_output_dir
    from cosim.simulation import Simulation

    set_phase("preparing the run")
    scenario = _load_run(args)
    run_dir = check_output_dir(args.out or Path("runs") / f"{scenario.name}-s{scenario.seed}",
                               "--out")
    simulation = Simulation(scenario, run_dir, source=args.scenario,
                            gui=_gui_options(args, scenario))
    show_progress = not args.quiet and console.is_terminal
    if show_progress:
        with Progress(TextColumn("[bold]{task.description}"), BarColumn(),
                      TextColumn("{task.completed:>7.1f}/{task.total:.0f} s"),
                      TimeRemainingColumn(), console=console, transient=True) as bar:
            task = bar.add_task(scenario.name, total=scenario.end_s)
            simulation.progress = _progress_to(bar, task)
            simulation.phase = lambda what: bar.update(
                task, description=f"{scenario.name}: {what}", refresh=True)
            summary = simulation.run()
    else:
        summary = simulation.run()
    if not args.quiet:
        _print_summary(console, summary, run_dir)
    if not summary["complete"]:
        sys.stderr.write(f"{summary['reason']}: what was recorded is in {run_dir} "
                         "(summary.json: complete false)\n")
        return EXIT_INTERRUPTED
    return EXIT_OK


def _gui_options(args: argparse.Namespace, scenario: Scenario) -> GuiOptions | None:
    """The live view asked for, checked before anything starts (None without --gui)."""
    from cosim.world.live_view import GuiOptions

    if not args.gui:
        for option in ("follow", "screenshot", "window"):
            if getattr(args, option) is not None:
                raise InputError(f"--{option} needs --gui", field=f"--{option}")
        return None
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise InputError("no display to open sumo-gui on (DISPLAY is not set): run without "
                         "--gui, or under a virtual screen (xvfb-run cosim run ...)",
                         field="--gui")
    ids = [c.id for c in scenario.cybercars]
    if args.follow is not None and args.follow not in ids:
        raise InputError(f"no cybercar {args.follow!r} to follow (the scenario has "
                         f"{', '.join(ids)})", field="--follow")
    if args.screenshot is not None:
        check_output_file(args.screenshot, "--screenshot")
    return GuiOptions(follow=args.follow, delay_ms=args.delay, screenshot=args.screenshot,
                      window=args.window or GuiOptions.window)


def _progress_to(bar: Progress, task: Any) -> Callable[[float, float], None]:
    last = [0.0]

    def update(sim_s: float, total_s: float) -> None:
        if sim_s - last[0] >= 1.0 or sim_s >= total_s:
            last[0] = sim_s
            bar.update(task, completed=sim_s)

    return update


_fmt = format_value


def _seconds(value: float) -> str:
    """A time [s] to a tenth, without a trailing ``.0``: ``720``, ``1.5``."""
    return f"{value:.1f}".removesuffix(".0")


def _print_summary(console: Console, summary: dict[str, Any], run_dir: Path) -> None:
    simulated, duration = summary["sim_time_s"], summary["duration_s"]
    of = f" of {_seconds(duration)}" if simulated < duration else ""
    sumo = summary["sumo"]
    console.print(
        f"[bold]{summary['scenario']}[/] seed {summary['seed']}: "
        f"{_seconds(simulated)}{of} s simulated in {summary['wall_time_s']:.1f} s "
        f"(x{summary['real_time_factor']:.1f} real time); up to "
        f"{sumo['max_persons']} persons and {sumo['max_vehicles']} vehicles in SUMO, "
        f"{sumo['collisions']} collision(s) among SUMO's own road users")
    table = Table(show_edge=False, header_style="bold")
    for column in ("cybercar", "status", "distance m", "speed m/s", "path RMS/max m",
                   "localisation", "pose RMS/max m", "collisions/at fault", "min TTC s"):
        table.add_column(column, justify="left" if column == "cybercar" else "right",
                         no_wrap=True)
    for car_id, m in summary["cybercars"].items():
        loc = m["localisation"]
        table.add_row(car_id, _status(m), _fmt(m["distance_m"], 1),
                      _fmt(m["mean_speed_mps"]),
                      f"{_fmt(m['path_lateral_error_rms_m'], 3)} / "
                      f"{_fmt(m['path_lateral_error_max_m'], 3)}",
                      loc["mode"],
                      f"{_fmt(loc['position_rmse_m'], 3)} / {_fmt(loc['position_max_m'], 3)}",
                      f"{_fmt(m['safety']['collisions'])} / "
                      f"{_fmt(m['safety']['collisions_at_fault'])}",
                      _fmt(m["safety"]["min_ttc_s"]))
    console.print(table)
    for car_id, m in summary["cybercars"].items():
        stall = m.get("stall")
        if stall is not None:
            console.print(
                f"[bold red]{car_id} stalled[/] at t = {stall['t']:.1f} s, "
                f"{stall['path_m']:.1f} m along its path ({stall['x']:.1f}, {stall['y']:.1f}): "
                "no progress while nothing held it back; it stopped there")
        elif m.get("stop_reason") not in (None, "driving", "not departed", "stopped for an "
                                          "obstacle"):
            console.print(f"{car_id} ended in degraded mode: {m['stop_reason']}")
    console.print(f"outputs in {run_dir}")


def _status(metrics: dict[str, Any]) -> str:
    """One word for where a cybercar stood at the end of the run."""
    reason = metrics.get("stop_reason")
    if metrics["completed"]:
        return "arrived"
    if reason in ("stalled", "driving", "not departed"):
        return str(reason)
    if reason == "stopped for an obstacle":
        return "waiting"
    return "degraded" if reason else "-"


def _cmd_validate(args: argparse.Namespace, console: Console) -> int:
    from cosim.prepare import prepare
    from cosim.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    run = prepare(scenario, args.scenario)
    lengths = ", ".join(f"{spec.id} {car.planned.message.length_m:.0f} m"
                        for spec, car in zip(scenario.cybercars, run.cybercars, strict=True))
    console.print(f"{args.scenario}: valid; {len(run.cybercars)} cybercar(s)"
                  + (f": {lengths}" if lengths else "")
                  + (f"; {len(run.layout)} poles" if run.layout else ""))
    return EXIT_OK


def _cmd_analyse(args: argparse.Namespace, console: Console) -> int:
    from cosim.analysis import analyse
    from cosim.results.plots import plot_run
    from cosim.results.records import write_conflicts
    from cosim.results.writer import write_json

    run_dir = args.directory
    analysis = analyse(run_dir)
    write_conflicts(run_dir, analysis.conflicts)
    plot_run(run_dir)
    summary = analysis.summary.to_json()
    write_json(run_dir / "summary.json", summary)
    _print_summary(console, summary, run_dir)
    return EXIT_OK


def _cmd_report(args: argparse.Namespace, console: Console) -> int:
    from cosim.results.report import write_report

    if args.out is not None:
        check_output_file(args.out, "--out")
    page = write_report(args.directory, args.out)
    console.print(f"report in {page}")
    return EXIT_OK


def _cmd_replay(args: argparse.Namespace, console: Console) -> int:
    from cosim.results.replay import CLIP_S, ReplayOptions, replay

    check_output_file(args.out, "--out")
    start, end, speed = args.start, args.end, args.speed
    if args.at is not None:
        if start is not None or end is not None:
            raise InputError("--at gives the clip's window: leave out --start and --end",
                             field="--at")
        start, end = max(args.at - CLIP_S / 2, 0.0), args.at + CLIP_S / 2
        speed = 1.0 if speed is None else speed
    options = ReplayOptions(cybercar=args.cybercar, start_s=start, end_s=end,
                            speed=10.0 if speed is None else speed, fps=int(args.fps),
                            view_m=args.view)
    if console.is_terminal:
        with Progress(TextColumn("[bold]replay"), BarColumn(), MofNCompleteColumn(),
                      TimeRemainingColumn(), console=console, transient=True) as bar:
            task = bar.add_task("frames", total=None)
            out = replay(args.run_dir, args.out, options,
                         lambda done, total: bar.update(task, completed=done, total=total))
    else:
        out = replay(args.run_dir, args.out, options)
    console.print(f"animation in {out}")
    return EXIT_OK


def _cmd_schema(args: argparse.Namespace, console: Console) -> int:
    from cosim.scenario import scenario_json_schema
    from cosim.schema_doc import scenario_reference_markdown

    if args.markdown:
        sys.stdout.write(scenario_reference_markdown())
    else:
        sys.stdout.write(json.dumps(scenario_json_schema(), indent=2) + "\n")
    return EXIT_OK


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `cosim` command; returns the exit code."""
    console = Console(highlight=False)
    if not console.is_terminal:
        console = Console(highlight=False, width=160)
    errors = Console(stderr=True, highlight=False, soft_wrap=True)
    try:
        with handling_stops():
            args = build_parser().parse_args(argv)
            handler: Callable[[argparse.Namespace, Console], int] = args.handler
            return handler(args, console)
    except Interrupted as exc:
        errors.print(str(exc), markup=False)
        return EXIT_INTERRUPTED
    except InputError as exc:
        errors.print(f"error: {exc.one_line()}", markup=False)
        return EXIT_BAD_INPUT
    except RunError as exc:
        errors.print(f"run failed: {' '.join(str(exc).split())}", markup=False)
        return EXIT_FAILURE
    except KeyboardInterrupt:
        errors.print("interrupted", markup=False)
        return EXIT_INTERRUPTED
    except OSError as exc:
        errors.print(f"error: {exc.filename or ''}: {exc.strerror or exc}", markup=False)
        return EXIT_FAILURE


if __name__ == "__main__":
    sys.exit(main())
