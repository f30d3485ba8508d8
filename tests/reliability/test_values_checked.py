"""Every value is checked wherever it enters: the settings dataclasses, ``--set`` paths,
command-line numbers, the landing time, sweep samples, the Gymnasium action and the Python
API's parameters."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from cli_checks import assert_user_error, run_cli

import quadsim
from controllers import settings

TakeoffConfig, LandingConfig, PidGains = (
    settings.TakeoffConfig,
    settings.LandingConfig,
    settings.PidGains,
)
AdrcGains, AdaptiveGainConfig, RbfConfig = (
    settings.AdrcGains,
    settings.AdaptiveGainConfig,
    settings.RbfConfig,
)

ADRC = {"kp": 1.0, "kd": 1.0, "b0": 1.0, "omega_o": 10.0, "r": 10.0, "h0": 0.01}
ADAPT = {
    "gamma_p": 0.1, "gamma_d": 0.1, "sigma_p": 0.1, "sigma_d": 0.1,
    "kp_min": 1.0, "kp_max": 10.0, "kd_min": 0.0, "kd_max": 10.0,
}  # fmt: skip
PID = {"kp": 1.0, "ki": 0.0, "kd": 0.1, "derivative_tau": 0.01}
BAD = [math.inf, -math.inf, math.nan]


def _cases():
    yield TakeoffConfig, {}, "pivot_rate"
    yield TakeoffConfig, {}, "pivot_friction"
    yield TakeoffConfig, {}, "clearance"
    yield TakeoffConfig, {}, "foot"
    yield LandingConfig, {}, "wait_max"
    yield LandingConfig, {}, "start"
    yield AdrcGains, {**ADRC, "td": True}, "r"
    yield AdaptiveGainConfig, ADAPT, "e_scale"
    yield RbfConfig, {}, "leakage"
    yield RbfConfig, {}, "input_scale"
    yield PidGains, PID, "ki"
    yield PidGains, PID, "derivative_tau"


@pytest.mark.parametrize("bad", BAD, ids=["inf", "-inf", "nan"])
@pytest.mark.parametrize(
    ("cls", "base", "name"), list(_cases()), ids=lambda v: getattr(v, "__name__", str(v))
)
def test_settings_refuse_non_finite_numbers(cls, base, name, bad) -> None:
    default = cls(**base)
    current = getattr(default, name)
    value = (bad, *current[1:]) if isinstance(current, tuple) else bad
    with pytest.raises(ValueError, match=name):
        cls(**{**base, name: value})


@pytest.mark.parametrize("name", ["u_min", "u_max"])
def test_output_limits_may_be_infinite_but_not_nan(name: str) -> None:
    sign = -1 if name == "u_min" else 1
    PidGains(**PID, **{name: sign * math.inf})
    with pytest.raises(ValueError, match=name):
        PidGains(**PID, **{name: math.nan})


@pytest.mark.parametrize(
    "assignment",
    [
        "controller.overrides.takeoff.pivot_rate=.inf",
        "controller.overrides.takeoff.pivot_friction=.inf",
        "controller.overrides.takeoff.clearance=.nan",
        "controller.overrides.ladrc.z.omega_o=.inf",
    ],
)
def test_controller_overrides_refuse_non_finite_values(tmp_path, capsys, assignment: str) -> None:
    key = assignment.split("=")[0].removeprefix("controller.overrides.")
    code, err = run_cli(
        ["scenario", "tilted_deck", "--quiet", "--out", str(tmp_path / "o"), "--set", assignment],
        capsys,
    )
    assert_user_error(code, err, key)


@pytest.mark.parametrize(
    ("scenario", "assignment", "holder"),
    [
        ("tilted_deck", "deck.roll_deg.x=1", "deck.roll_deg"),
        ("hover", "initial.position.0.x=1", "initial.position.0"),
        ("hover", "seed.a=1", "seed"),
        ("hover", "name.first=x", "name"),
    ],
)
def test_set_below_a_value_is_one_paragraph(tmp_path, capsys, scenario, assignment, holder) -> None:
    code, err = run_cli(
        ["scenario", scenario, "--quiet", "--out", str(tmp_path / "o"), "--set", assignment], capsys
    )
    assert_user_error(code, err, assignment.split("=")[0])
    assert holder in " ".join(err.split())


@pytest.mark.parametrize(("start", "duration"), [("100", "12"), ("5", "5"), ("20.5", "20")])
def test_a_landing_after_the_end_is_refused_naming_both_times(
    tmp_path, capsys, start: str, duration: str
) -> None:
    code, err = run_cli(
        ["scenario", "deck_landing", "--quiet", "--out", str(tmp_path / "o"), "--duration",
         duration, "--set", f"landing.start={start}"], capsys,
    )  # fmt: skip
    assert_user_error(code, err, "landing.start", f"{float(start):g} s", f"{float(duration):g} s")


@pytest.mark.parametrize(
    "argv",
    [
        ["--still", "nan"], ["--still", "inf"], ["--t-start", "nan"], ["--t-end", "-inf"],
        ["--azimuth", "nan"], ["--fps", "inf"], ["--still", "x"],
    ],
)  # fmt: skip
def test_render_numbers_must_be_finite(pristine_run: Path, capsys, argv: list[str]) -> None:
    code, err = run_cli(["render", str(pristine_run), *argv], capsys)
    assert_user_error(code, err, argv[0])


def test_a_reference_of_1e300_ends_as_a_sealed_diverged_run(tmp_path: Path, capsys) -> None:
    out = tmp_path / "o"
    code, err = run_cli(
        ["scenario", "hover", "--quiet", "--duration", "1", "--out", str(out), "--set",
         "reference.z=[{type: step, time: 0.0, value: 1.0e+300}]"], capsys,
    )  # fmt: skip
    assert code == 1 and "Traceback" not in err
    marker = json.loads((out / "complete.json").read_text())
    assert marker["status"] == "diverged" and marker["complete"] is True
    assert marker["stages"]["figures"].startswith("skipped")
    assert quadsim.sinks.run_folder.read_run(out).info["summary"]["status"] == "diverged"


# ---------------------------------------------------------------------------- the API
def test_api_takes_one_override_string() -> None:
    assert quadsim.run("hover", overrides="duration=0.1").telemetry.rows == 100
    assert quadsim.load("hover", overrides="seed=4").seed == 4


@pytest.mark.parametrize("overrides", [3, [1, 2], {"duration": 1}, b"duration=1", [None]])
def test_api_refuses_overrides_that_are_not_strings(overrides) -> None:
    with pytest.raises(TypeError, match="overrides"):
        quadsim.run("hover", overrides=overrides)


@pytest.mark.parametrize("seeds", [3, "012", None, 2.5, [0, 1.5], [True]])
def test_run_many_refuses_seeds_that_are_not_integers(seeds) -> None:
    with pytest.raises(TypeError, match="seeds"):
        quadsim.run_many("hover", seeds=seeds, duration=0.1)


def test_run_many_refuses_no_seeds_and_takes_a_range() -> None:
    with pytest.raises(ValueError, match="seeds"):
        quadsim.run_many("hover", seeds=[], duration=0.1)
    assert len(quadsim.run_many("hover", seeds=range(2), duration=0.05)) == 2


# ---------------------------------------------------------------------- the Gymnasium env
gymnasium = pytest.importorskip("gymnasium")


@pytest.fixture
def env():
    import quadsim.envs  # noqa: F401  (registers the ids)

    e = gymnasium.make("quadsim/DeckTakeoff-v0", overrides=["duration=1"]).unwrapped
    e.reset(seed=0)
    yield e
    e.close()


@pytest.mark.parametrize("bad", [math.inf, -math.inf, math.nan])
@pytest.mark.parametrize("where", [0, 3])
def test_a_non_finite_action_ends_the_episode_as_diverged(env, bad: float, where: int) -> None:
    action = np.zeros(4)
    action[where] = bad
    _, reward, terminated, truncated, info = env.step(action)
    assert terminated and not truncated and info["status"] == "diverged"
    assert math.isfinite(reward)


@pytest.mark.parametrize(
    "action", [np.zeros((2, 2)), np.zeros(3), np.zeros(5), np.zeros((1, 4)), "abcd", [[0, 0], 0]]
)
def test_an_action_of_the_wrong_shape_is_refused(env, action) -> None:
    with pytest.raises(ValueError, match="action"):
        env.step(action)
