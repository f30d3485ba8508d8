"""Scoring and studies built on finished runs.

``metrics`` (control-quality, take-off and landing metrics), ``score`` (the one scoring
of a run: metrics with the scenario's windows, limits and deck), ``plots`` (the PNG
figures of runs, which draw the metrics' channel errors), ``compare`` (controllers
side by side), ``reproduce`` (the paper's cases and table), ``sweep`` (parameter studies,
resumable), ``sweep_folder`` (a sweep folder read back and validated) and ``cluster`` (the
Dask backend of a sweep).

May import: :mod:`quadsim.config`, :mod:`quadsim.sim`, :mod:`quadsim.sinks` (to write
run folders and sweep figures). Never the command line; :mod:`quadsim.sinks` never imports
this package (``pyproject.toml``, ``[tool.importlinter]``).
"""
