"""The compiled kernel against the scalar reference cascade, sample by sample.

The independent expectation is the slow, readable scalar implementation
(``controllers.reference``: ``QuadrotorCascade`` around ``AdrcChannel`` / ``PidChannel``
objects and the ``Mixer``), one object per world, driven open loop with the same
measurements and references as the compiled batch. Every world of the batch must equal its
own scalar run in the forces and in every internal at every sample. Tolerance: rtol = atol
= 1e-9. The kernel evaluates each expression with the reference's operations in the same
order; its transcendental functions, sums of products (``A^-1 w``, the network's dot
products) and ``hypot`` may differ from numpy/BLAS/``math`` in the last bit, round-off
(~1e-16 relative) that the stable observers keep far below 1e-9.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from controllers.batch_interface import BatchController, BatchMeasurement, BatchReference
from controllers.config import ChannelSet, ParameterSet, load_parameter_set
from controllers.interface import Measurement, Reference, VehicleController
from controllers.kernel import CompiledCascade, build_compiled_controller
from controllers.reference import build_reference_controller
from controllers.registry import build_controller
from controllers.settings import TakeoffConfig
from controllers.takeoff import min_jerk, pivot_feet, rotation_zyx
from controllers.vehicle import VehicleParams

DT = 0.001  # s
SAMPLES = 2000
N = 5
THRUST_MIN = np.array([0.0, 0.0, 0.0, -np.inf, 0.0])  # N per rotor; world 3 ideal actuator
THRUST_MAX = np.array([9.8, 9.8, 9.8, np.inf, 12.0])
ON_GROUND = np.array([False, False, True, False, True])
TOL = {"rtol": 1e-9, "atol": 1e-9}


def _wrap(angle: np.ndarray) -> np.ndarray:
    return np.remainder(angle + math.pi, 2.0 * math.pi) - math.pi


def _signals(samples: int = SAMPLES) -> tuple[np.ndarray, np.ndarray]:
    """Packed open-loop measurements (samples, N, 15) and references (samples, N, 12).

    World 0: reference steps and ramps, yaw reference and measured yaw crossing +-pi.
    World 1: large steps from a tilted start (the mixer saturates).
    World 2: on a deck, IDLE until the altitude reference rises at 0.4 s, SPOOLED while
    the measured altitude climbs from 0.6 s, FLYING after 0.05 m, with horizontal drift.
    World 3: ideal actuator, sinusoids. World 4: on a deck with the reference already
    above it (spools at once, past the take-over offset's hold stage by 1.7 s), noisy
    measurements, yaw near -pi.
    """
    t = np.arange(samples) * DT
    rng = np.random.default_rng(7)
    pos, vel, eul = np.zeros((3, samples, N, 3))
    ref, ref_vel, ref_acc = np.zeros((3, samples, N, 3))
    ref_yaw, ref_yaw_rate = np.zeros((2, samples, N))
    # World 0
    pos[:, 0] = np.stack([0.3 * t, -0.2 * t, 1.0 + 0.1 * np.sin(3 * t)], axis=1)
    ref[:, 0] = np.where(t[:, None] < 0.2, [0.0, 0.0, 1.0], [1.0, -0.5, 1.5])
    ref[:, 0, 0] += 0.5 * t
    ref_vel[:, 0, 0] = 0.5
    eul[:, 0] = np.stack([0.05 * np.sin(5 * t), -0.04 * np.cos(4 * t), 2.9 + 0.4 * t], axis=1)
    ref_yaw[:, 0] = 3.0 + 0.5 * t
    ref_yaw_rate[:, 0] = 0.5
    # World 1
    pos[:, 1] = [2.0, -1.0, 0.5]
    ref[:, 1] = np.where(t[:, None] < 0.5, [2.0, -1.0, 0.5], [-3.0, 4.0, 6.0])
    eul[:, 1] = np.stack([0.3 - 0.2 * t, -0.25 + 0.1 * t, -1.0 + 0.0 * t], axis=1)
    ref_yaw[:, 1] = np.where(t < 1.0, -1.0, 2.0)
    # World 2: deck take-off with drift
    climb = np.clip(t - 0.6, 0.0, None)
    pos[:, 2] = np.stack([0.02 * climb, 0.01 * climb, 0.3 * climb], axis=1)
    vel[:, 2] = np.stack([0.02 * (t > 0.6), 0.01 * (t > 0.6), 0.3 * (t > 0.6)], axis=1)
    ref[:, 2, 2] = np.clip(t - 0.4, 0.0, None)
    ref_vel[:, 2, 2] = 1.0 * (t > 0.4)
    eul[:, 2] = [0.1, -0.15, 0.5]
    ref_yaw[:, 2] = 0.5
    # World 3
    pos[:, 3] = np.stack([np.sin(t), np.cos(2 * t), 2.0 + 0.2 * t], axis=1)
    ref[:, 3] = np.stack([np.sin(1.1 * t), np.cos(1.9 * t), 2.1 + 0.2 * t], axis=1)
    ref_vel[:, 3] = np.stack([1.1 * np.cos(1.1 * t), -1.9 * np.sin(1.9 * t), 0.2 + 0 * t], 1)
    ref_acc[:, 3] = np.stack([-1.21 * np.sin(1.1 * t), -3.61 * np.cos(1.9 * t), 0 * t], 1)
    eul[:, 3] = np.stack([0.1 * np.sin(7 * t), 0.1 * np.cos(6 * t), 0.3 * np.sin(2 * t)], 1)
    ref_yaw[:, 3] = 0.2
    # World 4: immediate spool-up, noisy
    noise = 0.002 * rng.standard_normal((samples, 3))
    pos[:, 4] = np.stack([0 * t, 0 * t, 0.5 * t], axis=1) + noise
    vel[:, 4, 2] = 0.5
    ref[:, 4] = [0.0, 0.0, 1.0]
    eul[:, 4] = np.stack([0 * t, 0 * t, -math.pi + 0.3 * np.sin(4 * t)], 1)
    eul[:, 4] += 0.003 * rng.standard_normal((samples, 3))
    ref_yaw[:, 4] = math.pi - 0.1
    return _packed(pos, vel, eul, ref, ref_vel, ref_acc, ref_yaw, ref_yaw_rate)


def _packed(pos, vel, eul, ref, ref_vel, ref_acc, ref_yaw, ref_yaw_rate):
    """Packed measurements (samples, n, 15) and references (samples, n, 12) from the
    signals (samples, n, 3) / (samples, n); the yaws are wrapped, the Euler rates (also
    standing in for the body rates) differentiated."""
    eul = eul.copy()
    eul[..., 2] = _wrap(eul[..., 2])
    rates = np.gradient(eul, DT, axis=0)
    rates[..., 2] = np.gradient(np.unwrap(eul[..., 2], axis=0), DT, axis=0)
    meas = np.concatenate([pos, vel, eul, rates, rates], axis=2)
    refs = np.concatenate(
        [
            ref,
            _wrap(ref_yaw)[..., None],
            ref_vel,
            ref_yaw_rate[..., None],
            ref_acc,
            np.zeros((*ref_yaw.shape, 1)),
        ],
        axis=2,
    )
    return meas, refs


@pytest.fixture(scope="module")
def signals() -> tuple[np.ndarray, np.ndarray]:
    return _signals()


def _unpacked(m: np.ndarray, r: np.ndarray) -> tuple[Measurement, Reference]:
    """One world's packed rows as the scalar interface's objects."""
    measurement = Measurement(*(m[3 * j : 3 * j + 3].copy() for j in range(5)))
    reference = Reference(
        r[0:3].copy(),
        float(r[3]),
        velocity=r[4:7].copy(),
        yaw_rate=float(r[7]),
        acceleration=r[8:11].copy(),
        yaw_accel=float(r[11]),
    )
    return measurement, reference


def _reference_run(controller, meas: np.ndarray, refs: np.ndarray):
    """Forces (samples, 4) and internals (samples, K) of a scalar cascade on one world's
    signals (samples, 15), (samples, 12)."""
    samples = meas.shape[0]
    forces = np.empty((samples, 4))
    internals = np.empty((samples, len(controller.internal_names)))
    controller.reset(*_unpacked(meas[0], refs[0]))
    for k in range(samples):
        forces[k] = controller.update(k * DT, *_unpacked(meas[k], refs[k]))
        internals[k] = controller.internals()
    return forces, internals


def _compiled_run(batch: CompiledCascade, meas: np.ndarray, refs: np.ndarray):
    """Forces (samples, N, 4) and internals (samples, N, K) of the compiled batch."""
    samples = meas.shape[0]
    forces = np.empty((samples, batch.n_worlds, 4))
    internals = np.empty((samples, batch.n_worlds, len(batch.internal_names)))
    batch.reset_packed(meas[0], refs[0])
    for k in range(samples):
        forces[k] = batch.step(k * DT, meas[k], refs[k])
        internals[k] = batch.internals_view
    return forces, internals


def _assert_world_equals(batch, i, got_forces, got_internals, want_forces, want_internals):
    """World ``i``'s columns of the batch against its scalar run at every sample (the first
    differing sample and signals are named); columns of signals the world does not have
    are NaN."""
    names = batch.world_internal_names(i)
    columns = [batch.internal_names.index(n) for n in names]
    got = np.concatenate([got_forces[:, i], got_internals[:, i, columns]], axis=1)
    want = np.concatenate([want_forces, want_internals], axis=1)
    bad = ~np.isclose(got, want, **TOL)
    if bad.any():
        k = int(np.flatnonzero(bad.any(axis=1))[0])
        labels = [f"force{j + 1}" for j in range(4)] + list(names)
        details = ", ".join(
            f"{labels[j]} {got[k, j]!r} != {want[k, j]!r}" for j in np.flatnonzero(bad[k])[:5]
        )
        raise AssertionError(f"world {i} differs first at sample {k}: {details}")
    others = np.setdiff1d(np.arange(len(batch.internal_names)), columns)
    assert np.isnan(got_internals[:, i, others]).all()


def _check_batch(names, parameter_sets, meas, refs, *, thrust_min, thrust_max, on_ground):
    """Run the compiled batch and every world's scalar reference; compare; return the
    forces (samples, N, 4) and internals (samples, N, K) for premise checks."""
    n = meas.shape[1]
    names = names if isinstance(names, list) else [names] * n
    sets = parameter_sets if isinstance(parameter_sets, list) else [parameter_sets] * n
    params = VehicleParams()
    batch = build_compiled_controller(
        names,
        n_worlds=n,
        params=params,
        parameter_set=sets,
        dt=DT,
        thrust_min=thrust_min,
        thrust_max=thrust_max,
        rngs=[np.random.default_rng(100 + i) for i in range(n)],
        on_ground=on_ground,
    )
    got_forces, got_internals = _compiled_run(batch, meas, refs)
    for i in range(n):
        scalar = build_reference_controller(
            names[i],
            params=params,
            parameter_set=sets[i],
            dt=DT,
            thrust_min=float(thrust_min[i]),
            thrust_max=float(thrust_max[i]),
            rng=np.random.default_rng(100 + i),
            on_ground=bool(on_ground[i]),
        )
        assert batch.world_internal_names(i) == scalar.internal_names
        want = _reference_run(scalar, meas[:, i], refs[:, i])
        _assert_world_equals(batch, i, got_forces, got_internals, *want)
    return batch, got_forces, got_internals


def _saturated(forces: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """(N,) worlds whose rotor forces sat on a limit at some sample."""
    at_limit = np.isclose(forces, lo[None, :, None]) | np.isclose(forces, hi[None, :, None])
    return at_limit.any(axis=(0, 2))


@pytest.mark.parametrize(
    ("name", "set_name", "samples"),
    [
        ("rbf-adrc", "tuned", SAMPLES),  # world 4 reaches the take-over offset's return stage
        ("ladrc", "tuned", 1000),
        ("pid", "tuned", 1000),
        ("rbf-adrc", "paper-ideal", 1000),
        ("ap-adrc", "paper", 1000),  # TD on every channel, unbounded channel outputs
    ],
)
def test_every_world_equals_its_reference(name: str, set_name: str, samples: int, signals) -> None:
    meas, refs = signals[0][:samples], signals[1][:samples]
    batch, forces, internals = _check_batch(
        name,
        load_parameter_set(set_name),
        meas,
        refs,
        thrust_min=THRUST_MIN,
        thrust_max=THRUST_MAX,
        on_ground=ON_GROUND,
    )
    assert isinstance(batch, BatchController)
    # Premises: the deck worlds went through every phase, some world saturated its rotors,
    # world 0's measured yaw crossed +-pi.
    phase = internals[..., batch.internal_names.index("phase")]
    assert set(phase[:, 2]) == {0.0, 1.0, 2.0} and {1.0, 2.0} <= set(phase[:, 4])
    assert _saturated(forces, THRUST_MIN, THRUST_MAX)[:3].any()
    assert np.abs(np.diff(meas[:, 0, 8])).max() > 6.0
    if samples == SAMPLES:  # world 4 flew past the hold stage of the take-over offset
        take_over = np.flatnonzero(phase[:, 4] == 2.0)[0] * DT
        assert take_over + load_parameter_set(set_name).takeoff.hold_time < (samples - 100) * DT


def _variant(ps: ParameterSet, *, decimation: int) -> ParameterSet:
    """``ps`` with ``decimation`` and mixed observer forms and TDs: Euler LESO on y, roll and
    yaw, TD on x and pitch, off on y and yaw."""
    ladrc = {c: ps.ladrc[c] for c in ("x", "y", "z", "roll", "pitch", "yaw")}
    for c in ("y", "roll", "yaw"):
        ladrc[c] = dataclasses.replace(ladrc[c], observer="euler")
    for c, td in (("x", True), ("pitch", True), ("y", False), ("yaw", False)):
        ladrc[c] = dataclasses.replace(ladrc[c], td=td, r=ladrc[c].r or 2.0, h0=ladrc[c].h0 or 0.05)
    return dataclasses.replace(ps, position_decimation=decimation, ladrc=ChannelSet(**ladrc))


@pytest.mark.parametrize("name", ["rbf-adrc", "pid"])
def test_position_decimation_and_observer_forms(name: str, signals) -> None:
    meas, refs = signals
    ps = _variant(load_parameter_set("tuned"), decimation=3)
    _, _, internals = _check_batch(
        name,
        ps,
        meas[:800],
        refs[:800],
        thrust_min=THRUST_MIN,
        thrust_max=THRUST_MAX,
        on_ground=ON_GROUND,
    )
    assert internals.shape[0] == 800


def test_worlds_of_one_batch_may_differ_in_everything(signals) -> None:
    """Kinds, parameter sets (gains, limits, decimation, observer forms), thrust limits,
    on-deck starts and seeds differ from world to world; each equals its own scalar run."""
    meas, refs = signals
    tuned = load_parameter_set("tuned")
    names = ["rbf-adrc", "pid", "ladrc", "rbf-adrc", "ap-adrc"]
    sets = [
        tuned,
        _variant(tuned, decimation=2),
        load_parameter_set("paper"),
        load_parameter_set("paper-ideal"),
        _variant(tuned, decimation=4),
    ]
    batch, _, internals = _check_batch(
        names,
        sets,
        meas[:1000],
        refs[:1000],
        thrust_min=np.array([0.0, 0.5, 0.0, -np.inf, 0.0]),
        thrust_max=np.array([9.8, 9.0, 9.8, np.inf, 12.0]),
        on_ground=ON_GROUND,
    )
    # The union of the worlds' signals, channel by channel in order of first appearance.
    adrc = ("v1", "v2", "z1", "z2", "z3", "kp", "kd", "u", "u_applied", "error", "integral")
    assert batch.internal_names[:11] == tuple(f"x.{s}" for s in adrc)
    assert "roll.w_norm" in batch.internal_names and "yaw.derivative" in batch.internal_names
    assert np.isnan(internals[:, 1, batch.internal_names.index("x.z3")]).all()


def test_single_vehicle_controller_equals_reference(signals) -> None:
    """``controllers.registry.build_controller`` (N = 1, the per-vehicle interface)."""
    meas, refs = signals
    kwargs = dict(
        params=VehicleParams(),
        parameter_set=load_parameter_set("tuned"),
        dt=DT,
        thrust_min=0.0,
        thrust_max=9.8,
        on_ground=True,
    )
    compiled = build_controller("rbf-adrc", rng=np.random.default_rng(5), **kwargs)
    scalar = build_reference_controller("rbf-adrc", rng=np.random.default_rng(5), **kwargs)
    assert isinstance(compiled, VehicleController)
    assert compiled.internal_names == scalar.internal_names and compiled.dt == DT
    got = _reference_run(compiled, meas[:1000, 2], refs[:1000, 2])  # the deck take-off
    want = _reference_run(scalar, meas[:1000, 2], refs[:1000, 2])
    np.testing.assert_allclose(got[0], want[0], **TOL)
    np.testing.assert_allclose(got[1], want[1], **TOL)
    assert set(got[1][:, -1]) == {0.0, 1.0, 2.0}  # premise: IDLE, SPOOLED, FLYING


def test_batch_interface_equals_packed_step(signals) -> None:
    """``update`` with BatchMeasurement / BatchReference (defaults broadcast) is ``step`` on
    the packed arrays, and returns arrays the next sample does not overwrite."""
    meas, refs = signals
    kwargs = dict(
        n_worlds=N,
        params=VehicleParams(),
        parameter_set=load_parameter_set("tuned"),
        dt=DT,
        thrust_min=THRUST_MIN,
        thrust_max=THRUST_MAX,
        on_ground=ON_GROUND,
    )
    packed = build_compiled_controller("rbf-adrc", **kwargs)
    batch = build_compiled_controller("rbf-adrc", **kwargs)
    refs = refs.copy()
    refs[..., 4:] = 0.0  # what the BatchReference defaults stand for

    def objects(k: int) -> tuple[BatchMeasurement, BatchReference]:
        m = meas[k]
        return (
            BatchMeasurement(*(m[:, 3 * j : 3 * j + 3] for j in range(5))),
            BatchReference(refs[k, :, :3], refs[k, :, 3]),
        )

    batch.reset(*objects(0))
    packed.reset_packed(meas[0], refs[0])
    kept = []
    for k in range(300):
        forces = batch.update(k * DT, *objects(k))
        kept.append((forces, batch.internals()))
        np.testing.assert_array_equal(forces, packed.step(k * DT, meas[k], refs[k]))
        np.testing.assert_array_equal(kept[-1][1], packed.internals_view)
    assert not np.array_equal(kept[0][0], kept[-1][0])  # copies, not the live buffers
    with pytest.raises(ValueError, match="read-only"):
        packed.step(0.0, meas[0], refs[0])[0, 0] = 1.0


def test_invalid_batches_are_refused() -> None:
    tuned = load_parameter_set("tuned")
    kwargs = dict(n_worlds=2, params=VehicleParams(), dt=DT, thrust_min=0.0, thrust_max=9.8)
    with pytest.raises(ValueError, match="unknown controller"):
        build_compiled_controller("ladcr", parameter_set=tuned, **kwargs)
    with pytest.raises(ValueError, match="world 1: thrust_min"):
        build_compiled_controller(
            "ladrc", parameter_set=tuned, **kwargs | dict(thrust_min=[0.0, 5.0], thrust_max=4.5)
        )
    wide = dataclasses.replace(
        tuned,
        network=dataclasses.replace(
            tuned.network, yaw=dataclasses.replace(tuned.network.yaw, hidden=8)
        ),
    )
    with pytest.raises(ValueError, match=r"same hidden size, got \[6, 8\]"):
        build_compiled_controller("rbf-adrc", parameter_set=[tuned, wide], **kwargs)
    with pytest.raises(ValueError, match="one per world"):
        build_compiled_controller("ladrc", parameter_set=[tuned] * 3, **kwargs)
    batch = build_compiled_controller("ladrc", parameter_set=tuned, **kwargs)
    with pytest.raises(TypeError):  # not float64 C-contiguous: refused, never recompiled
        batch.step(0.0, np.zeros((2, 15), dtype=np.float32), np.zeros((2, 12)))


# ---------------------------------------------------------------- slope pivot take-off
PIVOT_SAMPLES = 2600
PIVOT_NAMES = ["rbf-adrc", "ladrc", "ap-adrc", "rbf-adrc", "pid", "rbf-adrc"]
PIVOT_MIN = np.array([0.0, 0.0, 0.0, 0.0, 0.3, 0.0])  # N per rotor
PIVOT_MAX = np.array([9.81, 9.81, 9.81, np.inf, 12.0, 9.81])


def _on_uphill_feet(rest: np.ndarray, euler: np.ndarray) -> np.ndarray:
    """COM positions (samples, 3) turning from the resting pose ``rest`` (x, y, z, roll,
    pitch, yaw) to ``euler`` (samples, 3: one of roll, pitch changing, yaw fixed) about the
    uphill foot, its sphere rolling on the deck without sliding."""
    cfg = TakeoffConfig()
    span, depth, radius = cfg.foot
    foot = np.array(pivot_feet(rest[3], rest[4], (span, depth, radius), cfg.pair_tilt)[0])
    r0 = np.array(rotation_zyx(*rest[3:]))
    centre0 = rest[:3] + r0 @ foot
    yaw = np.array(rotation_zyx(0.0, 0.0, rest[5]))
    out = np.empty((len(euler), 3))
    for k, e in enumerate(euler):
        theta = yaw @ np.array([e[0] - rest[3], e[1] - rest[4], 0.0])
        centre = centre0 + radius * np.cross(theta, r0[:, 2])
        out[k] = centre - np.array(rotation_zyx(*e)) @ foot
    return out


def _ramp(t: np.ndarray, start: float, length: float, a: float, b: float) -> np.ndarray:
    """Minimum-jerk from ``a`` to ``b`` over [start, start + length] s."""
    return a + (b - a) * np.array([min_jerk((x - start) / length)[0] for x in t])


def _pivot_signals() -> tuple[np.ndarray, np.ndarray]:
    """Packed measurements and references of six worlds resting on a deck at 0.7 m whose
    altitude reference rises at 1 m/s from 0.1 s (spool-up at 0.11 s).

    World 0: 15 deg roll slope, yaw at pi (noise wraps it), the attitude levels about the
    uphill feet 0.02 s behind the ramp: PIVOT, SPOOLED (level held), climbing from 0.9 s,
    FLYING. World 1: 12 deg pitch slope, the feet slide downhill from 0.3 s:
    ABORTED_SLID, set-down, rotors idle. World 2: 18 deg roll, never levels
    (collective-first pivot mixer, pivot_timeout 0.4 s): ABORTED_CANNOT_LEVEL, set-down.
    World 3: 17 deg beyond max_slope 0.25 rad (ideal actuator): refused at once. World 4:
    10 deg pitch on a heaving deck, PID: level at 0.7 s but the deck rises until 1.14 s,
    then SPOOLED, climbing from 1.4 s. World 5: normal mode on a 15 deg roll slope, climbing
    from 0.5 s.
    """
    t = np.arange(PIVOT_SAMPLES) * DT
    n = len(PIVOT_NAMES)
    rng = np.random.default_rng(8)
    pos, vel, eul, ref, ref_vel, ref_acc = np.zeros((6, PIVOT_SAMPLES, n, 3))
    ref_yaw, ref_yaw_rate = np.zeros((2, PIVOT_SAMPLES, n))
    slopes = np.radians([(15, 0), (0, 12), (18, 0), (17, 0), (0, 10), (15, 0)])
    for w in range(n):
        eul[:, w, :2] = slopes[w]
        pos[:, w] = [0.0, 0.0, 0.7]
    eul[:, 0, 2] = math.pi
    eul[:, 0, 0] = _ramp(t, 0.13, 0.52, slopes[0, 0], 0.0)
    pos[:, 0] = _on_uphill_feet(np.array([0, 0, 0.7, *slopes[0], math.pi]), eul[:, 0])
    eul[:, 4, 1] = _ramp(t, 0.13, 0.45, slopes[4, 1], 0.0)
    pos[:, 4] = _on_uphill_feet(np.array([0, 0, 0.7, *slopes[4], 0.0]), eul[:, 4])
    heave = np.pi * (t - 0.2)
    pos[:, 4, 2] -= 0.1 / np.pi * (np.cos(heave) - np.cos(heave[0]))
    vel[:, 4, 2] = 0.1 * np.sin(heave)
    for w, start in ((0, 0.9), (4, 1.4), (5, 0.5)):
        climbing = t > start
        pos[:, w, 2] += 0.3 * np.clip(t - start, 0.0, None)
        vel[:, w, 2] += 0.3 * climbing
    slide = np.clip(t - 0.3, 0.0, None)
    pos[:, 1, 0] += 0.02 * slide
    vel[:, 1, 0] = 0.02 * (t > 0.3)
    pos += 0.001 * rng.standard_normal(pos.shape)
    eul += 0.001 * rng.standard_normal(eul.shape)
    ref[:] = [0.0, 0.0, 0.7]
    ref[:, :, 2] += np.clip(t - 0.1, 0.0, None)[:, None]
    ref_vel[:, :, 2] = (t > 0.1)[:, None]
    ref_yaw[:, 0] = math.pi - 0.1
    return _packed(pos, vel, eul, ref, ref_vel, ref_acc, ref_yaw, ref_yaw_rate)


def _pivot_sets() -> list[ParameterSet]:
    tuned = load_parameter_set("tuned")
    changes = [
        {},
        {},
        {"pivot_mixer": "collective_first", "pivot_timeout": 0.4},
        {"max_slope": 0.25},
        {},
        {"mode": "normal"},
    ]
    return [
        dataclasses.replace(
            tuned, takeoff=dataclasses.replace(tuned.takeoff, **{"mode": "pivot", **change})
        )
        for change in changes
    ]


def test_pivot_worlds_equal_their_reference() -> None:
    """Every pivot phase and both aborts (and a normal-mode world in the same batch)."""
    meas, refs = _pivot_signals()
    n = len(PIVOT_NAMES)
    batch, forces, internals = _check_batch(
        PIVOT_NAMES,
        _pivot_sets(),
        meas,
        refs,
        thrust_min=PIVOT_MIN,
        thrust_max=PIVOT_MAX,
        on_ground=np.ones(n, dtype=bool),
    )
    phase = internals[..., batch.internal_names.index("phase")]
    sequences = [
        [int(p) for i, p in enumerate(col) if i == 0 or p != col[i - 1]] for col in phase.T
    ]
    assert sequences == [[0, 3, 1, 2], [0, 3, 4], [0, 3, 5], [0, 5], [0, 3, 1, 2], [0, 1, 2]]
    for w, before in ((1, 0.15), (2, 0.0)):  # thrust before the end (world 1: the slide
        aborted = np.flatnonzero(phase[:, w] >= 4)  # took it away), then the rotors idle
        k = aborted[0] - round(before / DT)
        assert forces[k, w].sum() > 1.0 and np.all(forces[-1, w] == 0.0)
    waited = np.flatnonzero(phase[:, 4] == 1)[0] * DT
    assert waited > 1.1  # premise: world 4 waited for the top of the heave
    assert np.abs(np.diff(meas[:, 0, 8])).max() > 6.0  # world 0's yaw wrapped
