"""The reproduction table: every claim of Qiao et al. 2022, section 4, re-measured.

``quadsim reproduce`` runs the paper's three cases with ideal actuators (as the paper's
Simulink model) and again with realistic ones, measures each claim from fresh telemetry
and writes a markdown table (``docs/reproduction.md`` in the repository): the claim, the
paper's number, ours in ideal mode, ours in realistic mode, and the command that
regenerates the row. A claim is never adjusted to fit; where we differ the notes say why.

How each claim is measured (all from ``quadsim.analysis.metrics`` or the telemetry directly):

* "reaches the reference at T": the time after which the error stays inside the band
  (0.01 m on x, y, z; 0.01 rad on roll, pitch, yaw) -- the largest over the channels named;
  for case 3 measured over [0, 5) s, before the first disturbance;
* "stays within +-0.01": the largest |error| after the paper's time;
* "faster than LADRC": the tracking settling time and the IAE of x, y, z, both controllers;
* "overshoots more after the step": the peak attitude deviation in the step window;
* "smaller noise band": the peak-to-peak attitude error in the white-noise window.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from quadsim.analysis.metrics import channel_errors

__all__ = [
    "BAND",
    "Claim",
    "add_reproduce_command",
    "equilibrium_time",
    "reproduce",
    "run_reproduce",
    "window_attitude",
]

BAND = 0.01
"""The paper's "+-0.01" tracking band, m or rad."""
_POSITION = ("x", "y", "z")
_ATTITUDE = ("roll", "pitch", "yaw")


def equilibrium_time(
    telemetry, channels: Sequence[str], *, until: float | None = None, band: float = BAND
) -> float | None:
    """Time after which |error| stays within ``band`` on every one of ``channels``, s.

    Only rows before ``until`` (s) count; 0 if never outside, None if still outside at the
    last counted row.
    """
    t = telemetry["time"]
    keep = t < (np.inf if until is None else until)
    signals = channel_errors(telemetry)
    worst = 0.0
    for ch in channels:
        out, ref = signals[ch]
        err = np.abs(ref - out)[keep]
        outside = np.flatnonzero(err > band)
        if not outside.size:
            continue
        k = int(outside[-1])
        if k >= err.size - 1:
            return None
        worst = max(worst, float(t[k + 1]))
    return worst


def max_error_after(
    telemetry, channels: Sequence[str], after: float, until: float | None = None
) -> float:
    """Largest |error| over ``channels`` for ``after <= t < until``, channel units."""
    t = telemetry["time"]
    keep = (t >= after) & (t < (np.inf if until is None else until))
    signals = channel_errors(telemetry)
    return max(float(np.max(np.abs(signals[ch][1] - signals[ch][0])[keep])) for ch in channels)


def window_attitude(metrics: dict, index: int, key: str) -> float:
    """Largest ``key`` (e.g. ``peak_deviation``) over roll, pitch, yaw in window ``index``."""
    channels = metrics["windows"][index]["channels"]
    return max(float(channels[ch][key]) for ch in _ATTITUDE)


@dataclass(frozen=True)
class Claim:
    """One row of the table."""

    claim: str
    paper: str
    ideal: str
    realistic: str
    command: str


# ------------------------------------------------------------------ the runs
_RUNS = {
    # key: (scenario, controller)
    "c1": ("case1_tracking", "rbf-adrc"),
    "c1r": ("case1_tracking_realistic", "rbf-adrc"),
    "c2a": ("case2_position", "ap-adrc"),
    "c2l": ("case2_position", "ladrc"),
    "c2ar": ("case2_position_realistic", "ap-adrc"),
    "c2lr": ("case2_position_realistic", "ladrc"),
    "c3a": ("case3_attitude", "ap-adrc"),
    "c3r": ("case3_attitude", "rbf-adrc"),
    "c3ar": ("case3_attitude_realistic", "ap-adrc"),
    "c3rr": ("case3_attitude_realistic", "rbf-adrc"),
}


def _one(job: tuple[str, str, tuple[str, ...]]):
    from quadsim.analysis.compare import metrics_for, run_controller

    scenario, controller, overrides = job
    result = run_controller(scenario, controller, overrides)
    return result.telemetry, metrics_for(result), str(result.status), result.reason


def _fmt(v: float | None, unit: str = "s", digits: int = 3) -> str:
    return "never" if v is None else f"{v:.{digits}g} {unit}".strip()


def _settle(tel, channels) -> float | None:
    return equilibrium_time(tel, channels)


def _rows(r: dict) -> list[Claim]:
    cmd = "quadsim reproduce"
    t = {k: v[0] for k, v in r.items()}
    m = {k: v[1] for k, v in r.items()}
    st = {k: v[2] for k, v in r.items()}

    def status(k: str) -> str:
        return "" if st[k] == "ok" else f" (run {st[k]}: {r[k][3]})"

    rows = []
    rows.append(
        Claim(
            "Case 1 (RBF-ADRC): x, y, z reach the reference at",
            "0.3 s",
            _fmt(_settle(t["c1"], _POSITION)) + status("c1"),
            _fmt(_settle(t["c1r"], _POSITION)) + status("c1r"),
            f"{cmd}; quadsim scenario case1_tracking",
        )
    )
    rows.append(
        Claim(
            "Case 1: then stays within +-0.01 m (largest abs(e) on x, y, z after 0.3 s)",
            "<= 0.01 m",
            _fmt(max_error_after(t["c1"], _POSITION, 0.3), "m"),
            _fmt(max_error_after(t["c1r"], _POSITION, 0.3), "m"),
            "quadsim scenario case1_tracking_realistic",
        )
    )
    rows.append(
        Claim(
            "Case 1: yaw reaches pi/4 within 0.01 rad at",
            "(0.3 s)",
            _fmt(_settle(t["c1"], ("yaw",))),
            _fmt(_settle(t["c1r"], ("yaw",))),
            "quadsim scenario case1_tracking",
        )
    )
    rows.append(
        Claim(
            "Case 2 (AP-ADRC): x, y, z track within 0.01 m after",
            "0.4 s",
            _fmt(_settle(t["c2a"], _POSITION)) + status("c2a"),
            _fmt(_settle(t["c2ar"], _POSITION)) + status("c2ar"),
            "quadsim compare case2_position --controllers ladrc,ap-adrc",
        )
    )

    def iae(k: str) -> float:
        return sum(float(m[k]["channels"][c]["iae"]) for c in _POSITION)

    rows.append(
        Claim(
            "Case 2: AP-ADRC faster than LADRC (settling AP / LADRC; IAE x+y+z AP / LADRC)",
            "AP faster",
            f"{_fmt(_settle(t['c2a'], _POSITION))} / {_fmt(_settle(t['c2l'], _POSITION))}; "
            f"{iae('c2a'):.4g} / {iae('c2l'):.4g} m s",
            f"{_fmt(_settle(t['c2ar'], _POSITION))} / {_fmt(_settle(t['c2lr'], _POSITION))}; "
            f"{iae('c2ar'):.4g} / {iae('c2lr'):.4g} m s",
            "quadsim compare case2_position_realistic --controllers ladrc,ap-adrc",
        )
    )
    for ch, paper in (("pitch", "1 s"), ("roll", "0.3 s"), ("yaw", "0.3 s")):
        rows.append(
            Claim(
                f"Case 3 (RBF-ADRC): {ch} reaches equilibrium (within 0.01 rad, before 5 s) at",
                paper,
                _fmt(equilibrium_time(t["c3r"], (ch,), until=5.0)) + status("c3r"),
                _fmt(equilibrium_time(t["c3rr"], (ch,), until=5.0)) + status("c3rr"),
                "quadsim compare case3_attitude --controllers ap-adrc,rbf-adrc",
            )
        )

    def pair(a: str, b: str, index: int, key: str) -> str:
        va, vb = window_attitude(m[a], index, key), window_attitude(m[b], index, key)
        return f"{va:.5g} / {vb:.5g} rad ({100.0 * (va - vb) / vb:+.2f} %)"

    rows.append(
        Claim(
            "Case 3: after the step AP-ADRC overshoots more (peak attitude deviation AP / RBF)",
            "AP > RBF",
            pair("c3a", "c3r", 0, "peak_deviation"),
            pair("c3ar", "c3rr", 0, "peak_deviation"),
            "quadsim compare case3_attitude --controllers ap-adrc,rbf-adrc",
        )
    )
    rows.append(
        Claim(
            "Case 3: under noise RBF-ADRC's band is smaller (peak-to-peak attitude error AP / RBF)",
            "RBF < AP",
            pair("c3a", "c3r", 1, "peak_to_peak"),
            pair("c3ar", "c3rr", 1, "peak_to_peak"),
            "quadsim compare case3_attitude_realistic --controllers ap-adrc,rbf-adrc",
        )
    )
    return rows


def markdown(rows: Sequence[Claim]) -> str:
    """The table as markdown."""
    lines = [
        "| claim (Qiao et al. 2022, section 4) | paper | ours, ideal actuators | "
        "ours, realistic actuators | regenerate |",
        "|---|---|---|---|---|",
    ]
    lines += [
        f"| {r.claim} | {r.paper} | {r.ideal} | {r.realistic} | `{r.command}` |" for r in rows
    ]
    return "\n".join(lines) + "\n"


def reproduce(out_dir: Path, *, workers: int = 2, progress: bool = True) -> str:
    """Run every case, write ``reproduction.md`` into ``out_dir`` and return the table.

    Runs are spread over ``workers`` processes (each run is deterministic, so the table
    does not depend on it); ``progress`` draws a bar over the finished runs on stderr.
    """
    from quadsim.sinks.progress import runs_bar

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with (
        ProcessPoolExecutor(max_workers=workers) as pool,
        runs_bar(len(_RUNS), enabled=progress, desc="reproduce") as bar,
    ):
        futures = {pool.submit(_one, (s, c, ())): key for key, (s, c) in _RUNS.items()}
        outputs = {}
        for future in as_completed(futures):
            outputs[futures[future]] = future.result()
            bar.update()
    results = {key: outputs[key] for key in _RUNS}
    text = markdown(_rows(results))
    (out_dir / "reproduction.md").write_text(text, encoding="utf-8")
    return text


def add_reproduce_command(sub: argparse._SubParsersAction) -> None:
    """Add ``quadsim reproduce [--out DIR] [--workers N]``."""
    p = sub.add_parser("reproduce", help="re-measure every claim of the paper; markdown table")
    p.add_argument("--out", type=Path, default=Path("runs/reproduce"), help="output folder")
    p.add_argument("--workers", type=int, default=2, help="parallel runs (default 2)")


def run_reproduce(args: argparse.Namespace) -> int:
    """Run ``quadsim reproduce``: print the table, write it to ``--out``/reproduction.md."""
    from quadsim.sinks.progress import wanted

    print(reproduce(args.out, workers=args.workers, progress=wanted(args.quiet)))
    print(f"outputs    {args.out}/reproduction.md")
    return 0
