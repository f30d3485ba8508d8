"""Outputs that read finished telemetry; none reaches into the physics loop.

``outputs`` (a run folder: ``telemetry.npz``, ``run.json``), ``run_folder`` (a run
folder's checks and lock before a run, its completeness marker, the one validating
reader), ``export`` (CSV, MAT, Parquet), ``sweep_plots`` and ``sweep_labels`` (PNG figures of
a sweep and their axis names), ``recording`` (rerun ``.rrd``), ``video``,
``video_camera`` and ``video_marks`` (MP4 and stills through MuJoCo's offscreen renderer:
the tracking camera, the arrows and deck marks drawn into the scene), ``gl`` (choosing the
OpenGL backend before MuJoCo loads) and ``progress`` (progress bars).

May import: :mod:`quadsim.config`, :mod:`quadsim.sim` (telemetry, results),
:mod:`quadsim.physics` (to rebuild a world for rendering), :mod:`quadsim.units`. Never the
command line nor :mod:`quadsim.analysis` (the figures of runs, which need the metrics, are
:mod:`quadsim.analysis.plots`).
"""
