"""The ``quadsim`` command line.

Exit status: 0 success, 1 a run that diverged or crashed (its outputs are still written),
2 a user error (bad file, key, value or argument), reported as one paragraph, never a
traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import textwrap
from pathlib import Path

from quadsim import __version__
from quadsim.analysis import compare as compare_cmd
from quadsim.analysis import reproduce as reproduce_cmd
from quadsim.analysis import sweep
from quadsim.analysis.sweep_folder import check_sweep_folder
from quadsim.cli import signals, sinks
from quadsim.cli.examples import add_examples
from quadsim.cli.signals import terminate_as_interrupt
from quadsim.errors import ConfigError, QuadsimError
from quadsim.sinks import sweep_plots
from quadsim.sinks.export import add_export_command, run_export

__all__ = ["main"]

EXAMPLES = """\
examples:
  quadsim scenario tilted_deck                       # the main job, on its defaults
  quadsim scenario hover --controller pid --duration 5
  quadsim scenario tilted_deck --set deck.roll_deg=20 --set vehicle.motor_time_constant=0.03
  quadsim scenario my_case.yaml --seed 3 --out runs/my_case
  quadsim list                                       # scenarios, controllers, sweeps, cameras
  quadsim compare case3_attitude --controllers ap-adrc,rbf-adrc
  quadsim reproduce                                  # the paper-vs-measured table
  quadsim sweep scenarios/sweeps/gust_robustness.yaml --workers 2
  quadsim plot-sweep runs/sweeps/gust_robustness      # success rate / metric vs parameter
  quadsim crosscheck                                 # MuJoCo vs the paper's analytic model
  quadsim scenario tilted_deck --rerun --video       # also write run.rrd and video_track.mp4
  quadsim render runs/tilted_deck/<time> --camera deck
  quadsim view runs/tilted_deck/<time>               # open the recording in rerun
  quadsim export runs/tilted_deck/<time> --format mat   # MATLAB .mat (or csv, parquet)
"""


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as ConfigError (exit 2, one paragraph)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise ConfigError(f"{message} (see 'quadsim --help')", source="command line")


def _common_options() -> argparse.ArgumentParser:
    """The options every subcommand accepts (the parent parser of each)."""
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument(
        "--quiet",
        action="store_true",
        help="no progress bars or notes; results still go to stdout, errors to stderr",
    )
    return common


class _Subcommand(_Parser):
    """A subcommand's parser: :func:`_common_options` as its parent, whoever adds it."""

    def __init__(self, **kwargs) -> None:
        kwargs["parents"] = [*kwargs.get("parents", ()), _common_options()]
        super().__init__(**kwargs)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="quadsim",
        description="MuJoCo quadrotor simulator with LADRC / AP-ADRC / RBF-ADRC controllers "
        "(Qiao et al. 2022, reproduced and extended).",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--version", action="version", version=f"quadsim {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Subcommand)
    run = sub.add_parser("scenario", help="run a scenario (packaged name or YAML file)")
    run.add_argument("scenario", metavar="NAME_OR_PATH", help="packaged name or .yaml path")
    run.add_argument("--duration", type=float, help="override the duration, s")
    run.add_argument("--seed", type=int, help="override the seed")
    run.add_argument("--controller", help="controller name (see 'quadsim list')")
    run.add_argument("--parameters", help="parameter set name or YAML path")
    run.add_argument("--out", type=Path, help="output folder (default runs/<scenario>/<time>)")
    run.add_argument(
        "--overwrite", action="store_true", help="replace the run already in --out (if any)"
    )
    run.add_argument(
        "--no-plots",
        dest="plots",
        action="store_false",
        help="skip the PNG figures (most of a short run's time); telemetry and metrics as usual",
    )
    run.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY.PATH=VALUE",
        help="override any scenario key (repeatable), value parsed as YAML",
    )
    sinks.add_sink_arguments(run)
    sub.add_parser("list", help="list scenarios, controllers, parameter sets, sweeps, cameras")
    sub.add_parser("crosscheck", help="compare MuJoCo with the paper's analytic model")
    sinks.add_commands(sub)
    add_export_command(sub)
    compare_cmd.add_compare_command(sub)
    reproduce_cmd.add_reproduce_command(sub)
    sweep.add_sweep_command(sub)
    sweep_plots.add_plot_sweep_command(sub)
    add_examples(sub)
    return p


def _overrides(args: argparse.Namespace) -> list[str]:
    out = list(args.set)
    for key, value in (
        ("duration", args.duration),
        ("seed", args.seed),
        ("controller.name", args.controller),
        ("controller.parameters", args.parameters),
    ):
        if value is not None:
            out.append(f"{key}={value}")
    return out


def _cmd_scenario(args: argparse.Namespace) -> int:
    sinks.prepare(args)  # chooses MUJOCO_GL before mujoco is imported
    from quadsim.config.scenario import load_scenario
    from quadsim.sim.controller_factory import build_scenario_step_controller
    from quadsim.sim.result import RunStatus
    from quadsim.sim.run import run_one
    from quadsim.sinks import run_folder
    from quadsim.sinks.outputs import default_run_dir, summarise
    from quadsim.sinks.progress import progress_bar, wanted

    scenario, document = load_scenario(args.scenario, overrides=_overrides(args))
    controller = build_scenario_step_controller([scenario])
    out_dir = args.out or default_run_dir(scenario.name)
    needed = run_folder.telemetry_bytes(scenario.n_control_steps, len(controller.internal_names))
    with run_folder.claim(out_dir, overwrite=args.overwrite, needed_bytes=needed):
        result = None
        try:
            with progress_bar(scenario.duration, enabled=wanted(args.quiet)) as bar:
                result = run_one(scenario, controller, name=scenario.controller.name, progress=bar)
        except KeyboardInterrupt:  # after the loop (closing the bar): the rows are kept
            if result is None:
                raise
        metrics, extra, stages = _write_outputs(args, result, document, out_dir)
    s = summarise(result)
    lines = [
        f"scenario   {scenario.name} ({scenario.controller.name}, parameters "
        f"{scenario.controller.parameters}, seed {scenario.seed})",
        f"status     {s['status']}" + (f": {s['reason']}" if s["reason"] else ""),
        f"simulated  {s['end_time']:.3f} s, {s['rows']} controller steps",
    ]
    if "error" in metrics:  # too short to score (NotScorableError)
        lines.append(f"metrics    none: {metrics['error']}")
    if scenario.initial.on_deck and "takeoff" in metrics:
        t = metrics["takeoff"]
        lt = t["liftoff_time_s"]
        lines.append(
            f"lift-off   {'none' if lt is None else f'{lt:.3f} s'}, deck re-contacts "
            f"{t['recontacts']}" + (" before the landing" if scenario.landing is not None else "")
        )
        lines.append(f"take-off   {_takeoff_verdict(metrics)}")
    if scenario.landing is not None:
        lines.append(f"landing    {_landing_verdict(metrics)}")
    if "channels" in metrics and scenario.landing is None:  # a landing ends on the deck
        e = {ch: m["final_error"] for ch, m in metrics["channels"].items()}
        lines.append(
            f"final err  x {e['x']:+.4f} m, y {e['y']:+.4f} m, z {e['z']:+.4f} m, "
            f"yaw {e['yaw']:+.4f} rad"
        )
    lines.append(f"outputs    {out_dir}/ ({', '.join(['telemetry.npz', 'run.json', *extra])})")
    print("\n".join(lines))
    if stages.interrupted is not None:
        stage, sig = stages.interrupted["stage"], stages.interrupted["signal"]
        print(
            _paragraph(
                f"quadsim: interrupted by {signals.signal_text(sig)} while writing the "
                f"{stage}; {out_dir}/complete.json lists what was written whole "
                f"({', '.join(run_folder.outputs_present(out_dir))}) and names the stage "
                f"interrupted; the telemetry is complete: write the rest from it with "
                f"'quadsim render {out_dir}' or 'quadsim view {out_dir}', or run the same "
                "command again with --overwrite"
            ),
            file=sys.stderr,
        )
        return 130
    if result.status is RunStatus.INTERRUPTED:
        print(
            "quadsim: interrupted; to start over, run the same command with --overwrite",
            file=sys.stderr,
        )
        return 130
    if signals.received() is not None:  # came as the last output was being recorded
        print(
            f"quadsim: interrupted by {signals.signal_text(signals.received())} after every "
            f"output was written; {out_dir} is complete",
            file=sys.stderr,
        )
        return 130
    return 0 if result.status is RunStatus.OK else 1


def _write_outputs(args: argparse.Namespace, result, document: dict, out_dir: Path):
    """Write a finished run's folder stage by stage; returns (metrics, the names written
    beyond telemetry.npz and run.json, the :class:`~quadsim.sinks.run_folder.Stages`).

    The telemetry and ``run.json`` are written and sealed first with no signal able to cut
    them short; each later stage is recorded in ``complete.json`` as it starts and ends. A
    signal during one (or any error it causes, such as a figure library left half way)
    removes that stage's partial output, records it as interrupted and skips the rest;
    after a run that was itself interrupted only the metrics are written."""
    from quadsim.sim.result import RunStatus
    from quadsim.sinks import run_folder
    from quadsim.sinks.outputs import write_run
    from quadsim.sinks.progress import wanted

    loop_stopped = result.status is RunStatus.INTERRUPTED
    plan = ["metrics"]
    plan += ["figures"] if args.plots else []
    plan += ["recording"] if args.rerun else []
    plan += ["stream"] if args.rerun_spawn or args.rerun_connect else []
    plan += ["video"] if args.video else []
    stages = run_folder.Stages(out_dir, str(result.status), ["telemetry", *plan])
    with _quietly():
        write_run(result, document, out_dir, complete=False)
        stages.set("telemetry", "done")
    metrics: dict = {}
    extra: list[str] = []
    work = {
        "metrics": lambda: _metrics_stage(result, out_dir, metrics),
        "figures": lambda: _figures_stage(result, out_dir, wanted(args.quiet)),
        "recording": lambda: sinks.write_recording_file(args, result, out_dir),
        "stream": lambda: sinks.stream_sinks(args, result),
        "video": lambda: [sinks.run_video(args, result, out_dir)],
    }
    for name in plan:
        if stages.interrupted is not None:
            break
        received = signals.received()
        if received is not None and not loop_stopped:  # came between two stages
            with signals.deferred():
                stages.interrupt(name, received)
            break
        if loop_stopped and name != "metrics":
            with _quietly():
                stages.set(name, "skipped: the run was interrupted")
            continue
        if name == "figures" and result.telemetry.rows == 0:
            with _quietly():
                stages.set(name, "skipped: no rows to draw")
            continue
        try:
            with signals.deferred():
                stages.set(name, "running")
            extra += work[name]()
        except BaseException as exc:
            received = signals.received()
            _discard(out_dir)
            with signals.deferred():
                if received is None or isinstance(exc, SystemExit):
                    stages.set(name, f"failed: {type(exc).__name__}: {exc}"[:300])
                    raise
                stages.interrupt(name, received)
            continue
        with _quietly():  # a signal now stops the next stage
            stages.set(name, "done")
    return metrics, extra, stages


@contextlib.contextmanager
def _quietly():
    """A block no signal cuts short; one that came during it is left for the next stage."""
    with contextlib.suppress(KeyboardInterrupt), signals.deferred():
        yield


def _metrics_stage(result, out_dir: Path, metrics: dict) -> list[str]:
    from quadsim.analysis.metrics import write_metrics

    metrics.update(compare_cmd.run_metrics(result))
    write_metrics(metrics, out_dir / "metrics.json")
    return ["metrics.json"]


def _figures_stage(result, out_dir: Path, progress: bool) -> list[str]:
    """The single-run figures, drawn into ``plots.partial/`` and renamed ``plots/``
    (``progress``: a bar over them)."""
    import os
    import shutil

    tmp = out_dir / "plots.partial"
    shutil.rmtree(tmp, ignore_errors=True)
    figures = compare_cmd.plot_run(result, tmp, progress=progress)
    with signals.deferred():
        os.replace(tmp, out_dir / "plots")
    return [f"plots/ ({len(figures)} PNG)"]


def _discard(out_dir: Path) -> None:
    """Remove what an unfinished stage left: its temporary output."""
    import shutil

    for path in out_dir.glob("*.partial*"):
        if path.name == "complete.json.partial":
            continue
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path, ignore_errors=True)
        else:
            path.unlink(missing_ok=True)


_ABORTS = {
    "slid": (
        "aborted on the deck: slid (a pivot foot slid past takeoff.slip_limit; set down "
        "on its feet)"
    ),
    "cannot_level": (
        "aborted on the deck: cannot_level (a slope steeper than the feet's friction holds "
        "through the pivot, or not level within takeoff.pivot_timeout; docs/slope_takeoff.md)"
    ),
}
"""The take-off line of a pivot that ended on the deck, by ``takeoff.abort``."""


def _takeoff_verdict(metrics: dict) -> str:
    """The take-off line of the summary, from the run's metrics (``metrics.json``)."""
    if "takeoff" not in metrics:
        return "no take-off metrics in metrics.json"
    t = metrics["takeoff"]
    if t is None or t["liftoff_time_s"] is None:
        return _ABORTS.get(t["abort"], "never lifted off") if t else "never lifted off"
    if not t["clean"]:
        criteria = textwrap.fill(
            f"(clean: {_clean_criteria(t)})",
            100,
            initial_indent=" " * 11,
            subsequent_indent=" " * 12,
        )
        return f"not clean: {t['problems']}\n{criteria}"
    return (
        f"clean: foot slip {1000 * t['foot_slip_m']:.1f} mm, level {t['time_to_level_s']:.2f} s "
        f"and hover {t['time_to_hover_s']:.2f} s after lift-off"
    )


def _landing_verdict(metrics: dict) -> str:
    """The landing line of the summary, from the run's metrics (``metrics.json``)."""
    from quadsim.analysis import metrics as m

    if "landing" not in metrics:
        return "no landing metrics in metrics.json"
    land = metrics["landing"]
    if land is None or not land["touched_down"]:
        return "no touchdown"
    facts = (
        f"touchdown {land['touchdown_time_s']:.2f} s at {land['touchdown_speed_m_s']:.2f} m/s, "
        f"{land['tilt_to_deck_deg']:.1f} deg to the deck, {land['bounces']} bounces, "
        f"{100 * land['offset_m']:.1f} cm off centre"
    )
    if land["clean"]:
        return f"clean: {facts}"
    return (
        f"not clean: {land['problems']} ({facts}; clean: <= {m.CLEAN_TOUCHDOWN_SPEED_M_S:g} "
        f"m/s, <= {m.CLEAN_TILT_TO_DECK_DEG:g} deg, no bounce, <= {m.CLEAN_OFFSET_M:g} m, at rest)"
    )


def _clean_criteria(t: dict) -> str:
    """The clean-take-off criteria in words, from ``quadsim.analysis.metrics``."""
    import math

    from quadsim.analysis import metrics as m

    level = math.degrees(t["level_tolerance_rad"])
    return (
        f"lifted off, tilt < {math.degrees(m.CLEAN_MAX_TILT_RAD):.0f} deg, slip on the deck < "
        f"{1000 * m.CLEAN_MAX_SLIP_M:.0f} mm, no deck re-contact, |roll| and |pitch| < "
        f"{level:g} deg for {t['hold_s']:g} s within {m.CLEAN_LEVEL_WITHIN_S:g} s of lift-off, "
        f"within {t['hover_tolerance_m']:g} m of the hover point at the end"
    )


def _cmd_list() -> int:
    from controllers.registry import CONTROLLERS
    from quadsim.config.scenario import list_scenarios
    from quadsim.config.schema import describe_folder
    from quadsim.resources import scenarios_dir
    from quadsim.sim.controller_factory import parameter_set_names

    sweeps = scenarios_dir() / "sweeps"
    sections = (
        ("scenarios (quadsim scenario NAME):", list_scenarios()),
        ("controllers (--controller NAME):", CONTROLLERS),
        ("parameter sets (--parameters NAME):", parameter_set_names()),
        (f"sweep specs (quadsim sweep {sweeps}/NAME.yaml):", describe_folder(sweeps)),
        ("video cameras (--camera NAME):", sinks.CAMERA_HELP),
    )
    width = 2 + max(len(name) for _, table in sections for name in table)
    blocks = []
    for title, table in sections:
        lines = [title]
        for name, text in table.items():
            lines.append(
                textwrap.fill(
                    text,
                    100,
                    initial_indent=f"  {name:<{width}}",
                    subsequent_indent=" " * (width + 2),
                )
            )
        blocks.append("\n".join(lines))
    print("\n\n".join(blocks))
    return 0


def _cmd_crosscheck() -> int:
    from quadsim.physics.analytic import crosscheck_report, crosscheck_verdicts

    rows = crosscheck_verdicts(crosscheck_report())
    values = [f"{r.value:.4g} {r.unit}".strip() for r in rows]
    key_w, value_w = max(len(r.key) for r in rows) + 2, max(map(len, values)) + 2
    print("MuJoCo (RK4) vs independent models, same zero-order-held rotor forces:")
    for r, value in zip(rows, values, strict=True):
        criterion = f"{r.criterion}: " if r.criterion else ""
        print(f"  {r.key:<{key_w}}{value:<{value_w}}{r.verdict:<6}{criterion}{r.why}")
    return 0 if all(r.verdict != "FAIL" for r in rows) else 1


def _paragraph(text: str) -> str:
    """``text`` wrapped at 100 columns without splitting a name or path at a hyphen."""
    return textwrap.fill(text, 100, break_on_hyphens=False, break_long_words=False)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``quadsim`` console script (SIGTERM and SIGHUP act as Ctrl-C)."""
    with terminate_as_interrupt():
        return _main(argv)


def _main(argv: list[str] | None) -> int:
    try:
        args = _parser().parse_args(argv)
        if args.command == "scenario":
            return _cmd_scenario(args)
        if args.command == "list":
            return _cmd_list()
        if args.command == "crosscheck":
            return _cmd_crosscheck()
        if args.command == "export":
            return run_export(args)
        if args.command == "compare":
            return compare_cmd.run_compare(args)
        if args.command == "reproduce":
            return reproduce_cmd.run_reproduce(args)
        if args.command == "sweep":
            return sweep.run_sweep_command(args)
        if args.command == "plot-sweep":
            check_sweep_folder(args.folder)
            return sweep_plots.run_plot_sweep_command(args)
        if args.command in sinks.COMMANDS:
            sinks.prepare(args)
            return sinks.run_command(args)
        _parser().print_help()
        return 0
    except ConfigError as exc:
        print(_paragraph(f"quadsim: error: {exc}"), file=sys.stderr)
        return exc.exit_code
    except QuadsimError as exc:
        print(f"quadsim: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("quadsim: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into e.g. `head`, which closed early
        return 0
    except OSError as exc:  # the file system refused a path given by the user
        where = f"{exc.filename}: " if exc.filename else ""
        print(_paragraph(f"quadsim: error: {where}{exc.strerror or exc}"), file=sys.stderr)
        return 2
