"""Configuration: what a run is, read from YAML and validated into frozen dataclasses.

``schema`` (the YAML-to-dataclass converter, units and bounds, ``did you mean`` errors),
``scenario`` (the :class:`Scenario` document and the packaged scenario files),
``reference`` (the reference trajectory pieces a scenario names) and ``aerodynamics``
(the ``vehicle.aerodynamics`` entry).

May import: :mod:`quadsim.errors`, :mod:`quadsim.resources` and :mod:`controllers`'
pure-data modules. Never MuJoCo, numba, the physics, the disturbances, the loop or the sinks
(``pyproject.toml``, ``[tool.importlinter]``); the entry types of ``disturbances:`` and
``faults:`` are reached through ``registries``, which imports their package only when a
scenario lists such an entry.
"""
