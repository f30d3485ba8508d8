"""Examples shown at the end of each subcommand's ``--help`` (argparse epilog).

:func:`add_examples` attaches them to the subparsers after they are all created, so the
modules that define the subcommands keep their argument definitions alone.
"""

from __future__ import annotations

import argparse

__all__ = ["EXAMPLES", "add_examples"]

RUN = "runs/tilted_deck/<time>"

EXAMPLES: dict[str, tuple[tuple[str, str], ...]] = {
    "scenario": (
        ("quadsim scenario tilted_deck", "the main job, on its defaults"),
        ("quadsim scenario hover --controller pid --duration 5", ""),
        ("quadsim scenario tilted_deck --set deck.roll_deg=20", "change any key"),
        ("quadsim scenario my_case.yaml --seed 3 --out runs/my_case", "your own file"),
        ("quadsim scenario tilted_deck --rerun --video", "+ run.rrd and video_track.mp4"),
    ),
    "list": (("quadsim list", "scenarios, controllers, parameter sets, sweeps, cameras"),),
    "crosscheck": (("quadsim crosscheck", "MuJoCo against the paper's analytic model"),),
    "render": (
        (f"quadsim render {RUN}", "RUN/video_track.mp4"),
        (f"quadsim render {RUN} --camera deck", "RUN/video_deck.mp4"),
        (f"quadsim render {RUN} --still 1.3", "RUN/still_track_1.3s.png"),
        (f"quadsim render {RUN} --t-end 4 --speed 0.5 --overwrite", "slow motion, replace"),
    ),
    "view": (
        (f"quadsim view {RUN}", "open run.rrd in the rerun viewer"),
        (f"quadsim view {RUN} --screenshot layout.png --at 1.6", "needs a Vulkan driver"),
    ),
    "export": (
        (f"quadsim export {RUN}", "RUN/telemetry.csv"),
        (f"quadsim export {RUN} --format mat", "MATLAB (pip install 'quadsim[export]')"),
    ),
    "compare": (
        ("quadsim compare case3_attitude --controllers ap-adrc,rbf-adrc", ""),
        (
            "quadsim compare tilted_deck --controllers rbf-adrc,pid "
            "--variant no-ge:vehicle.ground_effect.enabled=false",
            "",
        ),
    ),
    "reproduce": (("quadsim reproduce", "the paper-vs-measured table (6-15 s on 2 cores)"),),
    "sweep": (
        ("quadsim sweep scenarios/sweeps/gust_strength.yaml --batch 21", ""),
        ("quadsim sweep scenarios/sweeps/gust_robustness.yaml --workers 2", ""),
        ("quadsim sweep SPEC.yaml --scheduler local:4", "Dask (pip install 'quadsim[cluster]')"),
    ),
    "plot-sweep": (
        ("quadsim plot-sweep runs/sweeps/gust_strength", "redraw sweep_<parameter>.png"),
        ("quadsim plot-sweep runs/sweeps/gust_strength --metric takeoff.slip_m", ""),
    ),
}
"""Per subcommand: (command line, comment) pairs."""


def _epilog(pairs: tuple[tuple[str, str], ...]) -> str:
    lines = ["examples:"]
    for command, comment in pairs:
        lines.append(f"  {command}" + (f"   # {comment}" if comment else ""))
    return "\n".join(lines) + "\n"


def add_examples(subparsers: argparse._SubParsersAction) -> None:
    """Set the epilog of every subcommand in :data:`EXAMPLES` (kept verbatim)."""
    for name, pairs in EXAMPLES.items():
        parser = subparsers.choices.get(name)
        if parser is not None:
            parser.epilog = _epilog(pairs)
            parser.formatter_class = argparse.RawDescriptionHelpFormatter
