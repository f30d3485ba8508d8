"""Property tests: any scenario file either runs to a complete run folder or is refused with
status 2 and one paragraph, driven end to end through ``quadsim scenario FILE``.

Hypothesis mutates the packaged scenarios (replacing values with other types, extreme or
non-finite numbers, deleting and adding keys, keys with control characters) and draws the
duration against the controller rate, so runs of zero, one and many control periods all
occur. Each mutant is written as a YAML file and run through the CLI, output folder
included. Anything but exit status 0/1 with a complete folder or 2 with one paragraph is
a bug.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from cli_checks import assert_user_error, run_cli
from hypothesis import event, given, settings
from hypothesis import strategies as st

from quadsim.config.schema import load_yaml
from quadsim.resources import scenarios_dir
from quadsim.sinks.run_folder import read_run

BASES = {p.stem: load_yaml(p) for p in sorted(scenarios_dir().glob("*.yaml"))}

WEIRD = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**12), max_value=10**12),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, -1, 1e-12, 1e12, math.nan, math.inf, -math.inf, 0.5, 2, 90]),
    st.text(max_size=12),
    st.sampled_from(["../x", "a/b", "\n", "x" * 300]),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=5),
    st.dictionaries(st.text(max_size=6), st.integers(), max_size=3),
)

DURATIONS = [0.02, 0.05, 0.003, 0.001, 0.0005]
"""s; with the rates below: no, one, a few and many control periods."""
RATES = [1000.0, 500.0, 100.0, 10.0, 2000.0]
STATUSES = {0: {"ok"}, 1: {"diverged", "crashed"}}


def _paths(node: Any, prefix: tuple = ()) -> list[tuple]:
    out = [prefix] if prefix else []
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += _paths(v, (*prefix, i))
    return out


def _set(doc: Any, path: tuple, value: Any, delete: bool) -> None:
    node = doc
    for part in path[:-1]:
        node = node[part]
    if delete and isinstance(node, dict):
        del node[path[-1]]
    else:
        node[path[-1]] = value


@st.composite
def mutants(draw: st.DrawFn) -> dict:
    name = draw(st.sampled_from(sorted(BASES)))
    doc = copy.deepcopy(BASES[name])
    for _ in range(draw(st.sampled_from([0, 0, 0, 1, 1, 2, 3]))):  # often a valid document
        paths = _paths(doc)
        path = draw(st.sampled_from(paths))
        _set(doc, path, draw(WEIRD), delete=draw(st.booleans()))
    if draw(st.integers(0, 3)) == 0:
        doc[draw(st.sampled_from(["\n", "nmae", "Duration", "x" * 200]))] = 1
    doc["duration"] = draw(st.sampled_from(DURATIONS))
    controller = doc.get("controller")
    if isinstance(controller, dict):
        controller["rate"] = draw(st.sampled_from(RATES))
    return doc


@pytest.mark.slow
@settings(max_examples=max(10, 2 * settings.default.max_examples // 3))
@given(doc=mutants())
def test_mutated_scenarios_run_to_a_complete_folder_or_exit_2(
    doc: dict, tmp_path_factory, capsys
) -> None:
    folder = tmp_path_factory.mktemp("mutant")
    path = folder / "mutant.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    out: Path = folder / "run"
    code, err = run_cli(["scenario", str(path), "--quiet", "--out", str(out)], capsys)
    event(f"exit status {code}")  # --hypothesis-show-statistics: how many reach the folder
    if code == 2:
        assert_user_error(code, err)
        assert not out.exists()
        return
    assert code in STATUSES, err
    run = read_run(out)
    assert run.info["summary"]["status"] in STATUSES[code]
    assert run.telemetry.rows >= 1
