"""Every text of every run figure lies inside the picture, and names no raw key.

Each packaged scenario is flown for a short time and its figures drawn in this process
(``plt.close`` held back), then every visible text artist's window extent is compared with
the figure's.
"""

from __future__ import annotations

import re

import pytest
from matplotlib.text import Text

from quadsim.analysis import plots
from quadsim.config.scenario import list_scenarios, load_scenario
from quadsim.sim.run import run

RAW_KEY = re.compile(r"\b[a-z0-9]+_[a-z0-9_]+\b")
"""A snake_case identifier (``u_robust``, ``one_minus_cos``)."""
ALLOWED = {"tilted_deck"}
"""Scenario names, which the titles quote."""


def _undrawn_tick_labels(fig) -> set[int]:
    """ids of the tick labels an axis keeps but does not draw (ticks outside its view)."""
    out = set()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            drawn = {id(lb) for t in axis._update_ticks() for lb in (t.label1, t.label2)}
            every = [*axis.majorTicks, *axis.minorTicks]
            out |= {id(lb) for t in every for lb in (t.label1, t.label2)} - drawn
    return out


def _outside(fig) -> list[str]:
    renderer = fig.canvas.get_renderer()
    frame = fig.bbox
    bad = []
    if any(ax.name == "3d" for ax in fig.axes):  # 3-D tick labels: the drawn ones' union
        box = fig.get_tightbbox(renderer)
        inside = fig.bbox_inches.padded(0.01)
        if not (inside.x0 <= box.x0 and box.x1 <= inside.x1):
            bad.append(f"3-D axes {box} beyond {inside}")
        if not (inside.y0 <= box.y0 and box.y1 <= inside.y1):
            bad.append(f"3-D axes {box} beyond {inside}")
    texts = fig.findobj(Text)
    if any(ax.name == "3d" for ax in fig.axes):  # its tick labels keep stale extents
        legends = [t for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]
        texts = [*fig.texts, *legends]
    skip = _undrawn_tick_labels(fig)
    for text in texts:
        if not text.get_visible() or not text.get_text().strip() or id(text) in skip:
            continue
        box = text.get_window_extent(renderer)
        if (
            box.x0 < frame.x0 - 1
            or box.y0 < frame.y0 - 1
            or box.x1 > frame.x1 + 1
            or box.y1 > frame.y1 + 1
        ):
            bad.append(text.get_text())
    return bad


def _raw_keys(fig, allowed: set[str]) -> list[str]:
    words = []
    for text in fig.findobj(Text):
        if text.get_visible():
            words += [w for w in RAW_KEY.findall(text.get_text()) if w not in allowed]
    return words


@pytest.mark.parametrize("name", sorted(list_scenarios()))
def test_run_figures_keep_their_text_inside(name: str, figures, tmp_path) -> None:
    landing = load_scenario(name)[0].landing  # a landing must begin within the run
    duration = 1.2 if landing is None else landing.start + 1.2
    scenario, _ = load_scenario(name, overrides=[f"duration={duration}"])
    result = run([scenario])[0]
    runs = [(result.controller_name, result.telemetry)]
    if name == "tilted_deck":  # two runs: titled rotor panels and a longer legend
        runs.append(("second", result.telemetry))
    written = plots.plot_runs(runs, scenario, tmp_path)
    drawn = figures()
    assert len(drawn) == len(written) >= 5
    for fig in drawn:
        fig.canvas.draw()
        assert _outside(fig) == [], fig.get_suptitle()
        assert _raw_keys(fig, {name, result.controller_name}) == [], fig.get_suptitle()


def test_rotor_force_legend_clears_the_limit_lines(figures, tmp_path) -> None:
    scenario, _ = load_scenario("tilted_deck", overrides=["duration=1.2"])
    result = run([scenario])[0]
    from quadsim.physics.from_scenario import thrust_limits

    plots.rotor_forces(
        [("a", result.telemetry)], tmp_path / "r.png", "t", (), thrust_limits(scenario)
    )
    fig = figures()[-1]
    fig.canvas.draw()
    ax = fig.axes[0]
    renderer = fig.canvas.get_renderer()
    legend = ax.get_legend().get_window_extent(renderer)
    assert legend.y0 >= ax.get_window_extent(renderer).y1 - 1  # above the panel


def test_observer_figure_says_why_z3_is_zero_on_the_deck(figures, tmp_path) -> None:
    scenario, _ = load_scenario("tilted_deck", overrides=["duration=2.5"])
    result = run([scenario])[0]
    tel = result.telemetry
    reset = plots.observer_reset(tel, "y")
    assert reset[0] and not reset[-1]  # premise: on the deck, then airborne
    assert (tel.internal("y.z3")[reset] == 0.0).all()
    plots.observer_z3([("a", tel)], tmp_path / "z.png", "t", (), 2.0, (0.02, 0.02, 0.04))
    fig = figures()[-1]
    labels = fig.axes[1].get_legend_handles_labels()[1] + fig.axes[0].get_legend_handles_labels()[1]
    assert any("re-initialised" in label for label in labels)
    assert any("re-initialised every sample" in t.get_text() for t in fig.texts)


def test_sweep_figures_keep_their_text_inside(figures, tmp_path) -> None:
    from quadsim.sinks import sweep_maps, sweep_plots

    rows = [
        {
            "controller": c,
            "status": "ok",
            "param.seed": "0",
            "param.controller.name": c,
            "param.controller.overrides.takeoff.mode": mode,
            "param.disturbances.0.force.1": str(gust),
            "param.deck.roll_deg": str(roll),
            "metric.takeoff.clean": str(gust < 6),
            "metric.takeoff.slope_goal": str(gust < 6),
            "metric.takeoff.abort": "" if gust < 6 else "cannot_level",
            "metric.takeoff.recontacts": "0",
            "metric.takeoff.time_to_level_s": str(0.1 * gust),
        }
        for c in ("ladrc", "rbf-adrc")
        for mode in ("pivot", "normal")
        for gust in (-6.0, 0.0, 6.0, 12.0)
        for roll in (5.0, 15.0)
    ]
    sweep_plots.plot_sweep(rows, tmp_path, metric="takeoff.time_to_level_s")
    spec = sweep_maps.MapSpec(x=("deck.roll_deg",), y="disturbances.0.force.1")
    sweep_maps.plot_map(rows, tmp_path, spec)
    drawn = figures()
    assert len(drawn) == 4  # mode, gust, roll; the map
    for fig in drawn:
        fig.canvas.draw()
        assert _outside(fig) == [], fig.get_suptitle()
        assert _raw_keys(fig, {"rbf-adrc"}) == [], fig.get_suptitle()
