"""Parameter-set files and the controller registry."""

from __future__ import annotations

import copy
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from controllers.config import (
    CHANNELS,
    load_parameter_set,
    parameter_set_from_mapping,
    parameter_set_names,
    params_dir,
)
from controllers.interface import VehicleController
from controllers.registry import CONTROLLERS, build_controller
from controllers.vehicle import VehicleParams

SHIPPED = sorted(params_dir().glob("*.yaml"))

# Qiao et al. 2022, Table 2, as transcribed in docs/paper.md, section 3: (Kp, Kd A, Kd B).
TABLE_2 = {
    "x": (800, 7, 75),
    "y": (730, 9, 95),
    "z": (850, 6, 65),
    "pitch": (600, 10, 105),
    "roll": (610, 19, 195),
    "yaw": (900, 36, 365),
}


def test_the_three_sets_are_shipped() -> None:
    assert {"paper", "paper-b", "tuned"} <= set(parameter_set_names())


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_every_parameter_file_loads(path: Path) -> None:
    ps = load_parameter_set(path)
    assert ps.name == path.stem
    assert ps.source.strip()
    assert ps.reconstruction is path.stem.startswith("paper")
    for channel in CHANNELS:
        limits = ps.limits.output[channel]
        assert ps.ladrc[channel].u_min == limits.u_min == ps.pid[channel].u_min
        assert ps.ladrc[channel].u_max == limits.u_max == ps.pid[channel].u_max


@pytest.mark.parametrize(("name", "column"), [("paper", 1), ("paper-b", 2)])
def test_paper_sets_hold_table_2(name: str, column: int) -> None:
    ps = load_parameter_set(name)
    for channel, row in TABLE_2.items():
        gains = ps.ladrc[channel]
        assert (gains.kp, gains.kd) == (row[0], row[column])
        assert (gains.h0, gains.b0, gains.omega_o) == (0.2, 1.0, 50.0)
        assert math.isinf(gains.u_max)  # the paper's ideal actuator
    assert all(ps.ladrc[c].r == 5.0 for c in CHANNELS)


def shipped_mapping() -> dict:
    with open(params_dir() / "tuned.yaml", encoding="utf-8") as handle:
        return yaml.safe_load(handle)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            lambda d: d["ladrc"]["x"].update(kpp=1.0),
            r"key 'ladrc\.x\.kpp': unknown key 'kpp' \(did you mean 'kp'\?\); allowed keys are: b0",
        ),
        (lambda d: d["ladrc"]["x"].pop("kd"), r"key 'ladrc\.x\.kd': is required \(a number\)"),
        (lambda d: d.update(extra=1), r"key 'extra': unknown key 'extra'"),
        (lambda d: d["limits"]["output"].pop("yaw"), r"key 'limits\.output\.yaw': is required"),
        (
            lambda d: d["network"].update(x={}),
            r"key 'network\.x': unknown key 'x'; allowed keys are: pitch, roll, yaw",
        ),
        (
            lambda d: d["pid"]["z"].update(kp="fast"),
            r"key 'pid\.z\.kp': got 'fast', expected a number",
        ),
        (
            lambda d: d["ladrc"]["z"].update(td="yes"),
            r"key 'ladrc\.z\.td': got 'yes', expected true or false",
        ),
        (lambda d: d["network"]["roll"].update(input_scale=[1.0]), r"network\.roll\.input_scale"),
        (lambda d: d["adaptation"]["y"].update(kp_min=-1.0), r"key 'adaptation\.y': .*kp_min"),
        (lambda d: d["limits"].update(max_tilt=2.0), r"limits\.max_tilt"),
        (lambda d: d.update(position_decimation=0), r"position_decimation"),
    ],
)
def test_bad_mappings_are_refused_with_the_key_path(edit, message: str) -> None:
    data = shipped_mapping()
    parameter_set_from_mapping(copy.deepcopy(data))  # premise: the unedited mapping is valid
    edit(data)
    with pytest.raises(ValueError, match=message):
        parameter_set_from_mapping(data)


def test_bad_file_error_names_the_file(tmp_path: Path) -> None:
    data = shipped_mapping()
    data["pid"]["roll"]["kii"] = 1.0
    path = tmp_path / "broken.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    with pytest.raises(ValueError, match=r"broken\.yaml, key 'pid\.roll\.kii': unknown key 'kii'"):
        load_parameter_set(path)


def test_unknown_parameter_set_name_suggests_one() -> None:
    with pytest.raises(ValueError, match=r"'tunned' \(did you mean 'tuned'\?\).*paper-b"):
        load_parameter_set("tunned")


@pytest.mark.parametrize("set_name", ["paper", "paper-b", "tuned"])
@pytest.mark.parametrize("name", sorted(CONTROLLERS))
def test_every_controller_builds_from_every_set(name: str, set_name: str) -> None:
    controller = build_controller(
        name,
        params=VehicleParams(),
        parameter_set=load_parameter_set(set_name),
        dt=0.001,
        thrust_min=0.0,
        thrust_max=9.8,
    )
    assert isinstance(controller, VehicleController)
    names = controller.internal_names
    assert ("roll.u_robust" in names) is (name == "rbf-adrc")
    assert ("x.integral" in names) is (name == "pid")


def test_unknown_controller_lists_names_and_suggests_one() -> None:
    with pytest.raises(ValueError, match=r"'ap-adcr' \(did you mean 'ap-adrc'\?\).*ladrc.*pid"):
        build_controller(
            "ap-adcr",
            params=VehicleParams(),
            parameter_set=load_parameter_set("tuned"),
            dt=0.001,
            thrust_min=0.0,
            thrust_max=9.8,
        )


def test_network_seeds_come_from_the_run_stream() -> None:
    def weights(rng: np.random.Generator | None) -> np.ndarray:
        controller = build_controller(
            "rbf-adrc",
            params=VehicleParams(),
            parameter_set=load_parameter_set("tuned"),
            dt=0.001,
            thrust_min=0.0,
            thrust_max=9.8,
            rng=rng,
        )
        names = controller.internal_names
        return controller.internals()[names.index("roll.w_norm")]

    same = [weights(np.random.default_rng(7)) for _ in range(2)]
    assert same[0] == same[1]
    assert weights(np.random.default_rng(8)) != same[0]
    # Without a stream the file's seed (1 for roll in tuned.yaml) decides.
    file_seed = np.linalg.norm(np.random.default_rng(1).uniform(-1.0, 1.0, size=(6, 3)))
    assert weights(None) == pytest.approx(file_seed)


def test_importing_controllers_stays_light() -> None:
    code = (
        "import sys, controllers.registry, controllers.config; "
        "bad = {'mujoco', 'yaml', 'quadsim'} & set(sys.modules); assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=Path(__file__).parents[2])
