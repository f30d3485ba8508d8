"""The package layers hold: the import contracts of ``pyproject.toml`` and a light config.

``[tool.importlinter]`` in ``pyproject.toml`` lists which package may import which;
import-linter checks every static import (module level and inside functions) against it.
The second check is what the config layer's contract is for: reading a scenario needs no
compiler, so ``import quadsim.config`` and loading a packaged scenario leave numba (and
the controller kernel, the physics) unloaded.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_import_contracts_hold():
    """``lint-imports`` over the contracts of ``pyproject.toml``: all kept."""
    done = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys; from importlinter.cli import lint_imports; "
            "sys.exit(lint_imports(config_filename='pyproject.toml', no_cache=True, "
            "no_logo=True))",
        ],
        cwd=ROOT,
        env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert "0 broken" in done.stdout


def test_config_loads_without_numba():
    """A fresh interpreter imports ``quadsim.config`` and loads ``tilted_deck`` (which has
    disturbances) without loading numba, the controller kernel or the physics."""
    code = (
        "import json, sys\n"
        "import quadsim.config, quadsim.config.scenario\n"
        "after_import = sorted(sys.modules)\n"
        "quadsim.config.scenario.load_scenario('tilted_deck')\n"
        "print(json.dumps([after_import, sorted(sys.modules)]))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code],
        cwd=ROOT,
        env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    for loaded in json.loads(done.stdout):
        heavy = [
            m
            for m in loaded
            if m.split(".")[0] in ("numba", "mujoco")
            or m.startswith(("controllers.kernel", "quadsim.physics", "quadsim.sim"))
        ]
        assert heavy == []


def test_the_cli_contract_covers_every_other_module():
    """The contract that nothing imports quadsim.cli lists the importers by name; every module
    of the two packages but the command line itself must be on that list."""
    import pkgutil
    import tomllib

    import controllers
    import quadsim

    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    (contract,) = [
        c
        for c in config["tool"]["importlinter"]["contracts"]
        if c["forbidden_modules"] == ["quadsim.cli"]
    ]
    modules = {f"quadsim.{m.name}" for m in pkgutil.iter_modules(quadsim.__path__)}
    modules -= {"quadsim._data", "quadsim.cli"}
    assert set(contract["source_modules"]) == modules | {controllers.__name__}
