"""Strip charts drawn into the video frames beside the 3-D view, in step with it.

Each chart covers the video's whole time window (a still's: the whole run). Its background,
axes, labels and both a bright and a dimmed drawing of every line are drawn once with Pillow
(:class:`StripCharts`); a frame then costs two array copies per chart: the bright drawing
up to the frame's time, the dimmed one after it, and a cursor line at the time.

Charts (:data:`CHARTS`):

``attitude``     roll and pitch, flown and target, deg;
``disturbance``  the channel with the largest injected disturbance: the observer's
                 estimate z3 against the injected disturbance as an acceleration, m/s²;
``rotors``       the four rotor thrusts against their limits, N.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from quadsim.config.scenario import Scenario
from quadsim.errors import ConfigError
from quadsim.physics.from_scenario import thrust_limits
from quadsim.sim.telemetry import Telemetry

__all__ = ["CHARTS", "CHART_WIDTH", "Chart", "Line", "StripCharts", "charts_from_telemetry"]

CHARTS = ("attitude", "disturbance", "rotors")
"""Chart names, in the order they are stacked."""
CHART_WIDTH = 0.30
"""Fraction of the frame width the chart column takes (on the right)."""

_ROTOR_COLOURS = ((240, 120, 90), (110, 160, 245), (250, 200, 80), (130, 220, 150))


@dataclass(frozen=True)
class Line:
    """One line of a chart: values at the chart's times, colour, label, dashed or not."""

    values: np.ndarray
    colour: tuple[int, int, int]
    label: str
    dashed: bool = False


@dataclass(frozen=True)
class Chart:
    """A chart: title (plain words with the unit) and its lines."""

    title: str
    lines: tuple[Line, ...]


def _internal(telemetry: Telemetry, name: str) -> np.ndarray | None:
    return telemetry.internal(name) if name in telemetry.internal_names else None


def charts_from_telemetry(
    telemetry: Telemetry, scenario: Scenario, names: Sequence[str], rows: np.ndarray
) -> list[Chart]:
    """The charts ``names`` (a subset of :data:`CHARTS`) sampled at telemetry ``rows``
    (evenly spaced in time)."""
    from quadsim.sinks.recording import true_disturbance

    unknown = [n for n in names if n not in CHARTS]
    if unknown:
        raise ConfigError(f"unknown chart {unknown[0]!r}; expected some of {list(CHARTS)}")
    out = []
    for name in names:
        if name == "attitude":
            euler = np.degrees(telemetry["euler"][rows])
            lines = [
                Line(euler[:, 0], (240, 110, 90), "roll"),
                Line(euler[:, 1], (110, 170, 250), "pitch"),
            ]
            for colour, label in (((255, 190, 170), "roll"), ((180, 215, 255), "pitch")):
                target = _internal(telemetry, f"{label}_target")
                if target is not None:
                    lines.append(Line(np.degrees(target[rows]), colour, f"{label} target", True))
            out.append(Chart("attitude, deg", tuple(lines)))
        elif name == "disturbance":
            truth = true_disturbance(telemetry, scenario)[rows]
            channel = int(np.argmax(np.std(truth[:, :3], axis=0) + np.abs(truth[:, :3]).mean(0)))
            axis = "xyz"[channel]
            lines = [Line(truth[:, channel], (235, 120, 240), "injected")]
            z3 = _internal(telemetry, f"{axis}.z3")
            if z3 is not None:
                lines.append(Line(z3[rows], (120, 230, 200), "observer estimate z3"))
            out.append(Chart(f"{axis} disturbance, m/s^2", tuple(lines)))
        else:
            force = telemetry["rotor_force"][rows]
            lines = [
                Line(force[:, i], _ROTOR_COLOURS[i], f"{i + 1}" if i else "rotor 1")
                for i in range(4)
            ]
            low, high = thrust_limits(scenario)
            if np.isfinite(high):
                lines.append(Line(np.full(len(rows), high), (200, 200, 200), "limit", True))
                lines.append(Line(np.full(len(rows), low), (200, 200, 200), "", True))
            out.append(Chart("rotor thrust, N", tuple(lines)))
    return out


def _font(size: int) -> ImageFont.ImageFont | ImageFont.FreeTypeFont:
    try:
        return ImageFont.load_default(size=size)
    except (TypeError, ValueError, OSError):
        return ImageFont.load_default()


def _dashed(draw: ImageDraw.ImageDraw, xy: np.ndarray, colour, width: int) -> None:
    for k in range(0, len(xy) - 1, 2):
        draw.line([tuple(xy[k]), tuple(xy[k + 1])], fill=colour, width=width)


class StripCharts:
    """The chart column of a video at ``width`` x ``height`` pixels.

    ``charts``: what to draw (:func:`charts_from_telemetry`), every line sampled at the same
    evenly spaced times; ``span`` (s): the time axis, named in each title. :attr:`left` is
    the column's left edge, px.
    """

    def __init__(
        self,
        charts: Sequence[Chart],
        width: int,
        height: int,
        span: tuple[float, float] | None = None,
    ):
        self.frames = len(charts[0].lines[0].values) if charts else 2
        self._span = "" if span is None else f"   {span[0]:.3g}-{span[1]:.3g} s"
        margin = max(4, height // 90)
        self.left = int(width * (1.0 - CHART_WIDTH))
        w = width - self.left - margin
        count = max(1, len(charts))
        h = min(int(height * 0.3), (height - margin * (count + 1)) // count)
        font = _font(max(9, height // 50))
        small = _font(max(8, height // 62))
        self._panels = []
        for k, chart in enumerate(charts):
            top = margin + k * (h + margin)
            bright, dim, plot = self._draw(chart, w, h, font, small)
            self._panels.append((top, bright, dim, plot))
        self._w, self._h = w, h

    def _draw(self, chart: Chart, w: int, h: int, font, small):
        """Bright and dimmed RGBA panels and the plot area (x0, x1) in panel pixels."""
        pad = max(3, h // 24)
        title_h = font.getbbox("Ag")[3] + pad
        legend_h = small.getbbox("Ag")[3] + pad
        x0, x1 = pad + small.getbbox("-00.0")[2] + pad, w - pad
        y0, y1 = title_h + pad, h - legend_h - pad
        values = [ln.values for ln in chart.lines]
        low = min(float(np.nanmin(v)) for v in values)
        high = max(float(np.nanmax(v)) for v in values)
        if high - low < 1e-6:
            low, high = low - 1.0, high + 1.0
        span = high - low
        low, high = low - 0.08 * span, high + 0.08 * span
        panels = []
        for bright in (True, False):
            img = Image.new("RGBA", (w, h), (10, 14, 20, 200))
            draw = ImageDraw.Draw(img)
            title = chart.title + self._span
            draw.text((pad, pad // 2), title, font=font, fill=(255, 255, 255, 255))
            for value in (low + 0.08 * (high - low) / 1.16, high - 0.08 * (high - low) / 1.16):
                y = y1 - (value - low) / (high - low) * (y1 - y0)
                draw.line([(x0, y), (x1, y)], fill=(90, 95, 100, 255), width=1)
                label = f"{0.0 if abs(value) < 1e-3 * (high - low) else value:.2g}"
                draw.text((pad, y - 6), label, font=small, fill=(200, 200, 200, 255))
            if low < 0.0 < high:
                y = y1 - (0.0 - low) / (high - low) * (y1 - y0)
                draw.line([(x0, y), (x1, y)], fill=(130, 130, 130, 255), width=1)
            n = max(2, self.frames)
            xs = x0 + np.arange(len(values[0])) * (x1 - x0) / (n - 1)
            for line in chart.lines:
                ys = y1 - (line.values - low) / (high - low) * (y1 - y0)
                xy = np.column_stack([xs, ys])
                colour = line.colour if bright else tuple(int(0.35 * c + 40) for c in line.colour)
                if line.dashed:
                    _dashed(draw, xy, (*colour, 255), 1)
                elif len(xy) > 1:
                    draw.line([tuple(p) for p in xy], fill=(*colour, 255), width=2)
            x = x0
            for line in chart.lines:
                if not line.label:
                    continue
                draw.line(
                    [(x, h - legend_h / 2 - pad / 2), (x + 10, h - legend_h / 2 - pad / 2)],
                    fill=(*line.colour, 255),
                    width=2,
                )
                draw.text(
                    (x + 13, h - legend_h - pad / 2),
                    line.label,
                    font=small,
                    fill=(230, 230, 230, 255),
                )
                x += 13 + small.getbbox(line.label)[2] + 10
            panels.append(np.asarray(img).astype(np.float32))
        return panels[0], panels[1], (x0, x1)

    def draw(self, image: np.ndarray, fraction: float) -> np.ndarray:
        """``image`` (height, width, 3) uint8 with the charts drawn in, the cursor at
        ``fraction`` (0..1) of the time axis."""
        out = image.copy()
        for top, bright, dim, (x0, x1) in self._panels:
            cursor = round(x0 + min(max(fraction, 0.0), 1.0) * (x1 - x0))
            panel = dim.copy()
            panel[:, : cursor + 1] = bright[:, : cursor + 1]
            panel[:, max(0, cursor - 1) : cursor + 1, :3] = 255.0
            panel[:, max(0, cursor - 1) : cursor + 1, 3] = 230.0
            h, w = panel.shape[:2]
            region = out[top : top + h, self.left : self.left + w].astype(np.float32)
            alpha = panel[..., 3:4] / 255.0
            region = region * (1.0 - alpha) + panel[..., :3] * alpha
            out[top : top + h, self.left : self.left + w] = region.astype(np.uint8)
        return out
