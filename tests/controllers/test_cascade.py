"""The cascade in closed loop on an independent numpy rigid-body model of Table 1's vehicle:
the production controller (``controllers.registry.build_controller``, the compiled kernel)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from controllers.config import load_parameter_set
from controllers.interface import Measurement, Reference, VehicleController
from controllers.kernel import CompiledController
from controllers.registry import CONTROLLERS, build_controller
from controllers.settings import PidGains
from controllers.spec import CascadeSpec, ChannelSpec
from controllers.vehicle import VehicleParams, rotor_positions, spin_directions

DT = 0.002  # s; tests run the controller at 500 Hz to stay fast
THRUST_MAX = 9.8  # N per rotor: thrust-to-weight 2 for Table 1's 2 kg


def _axpy(s: tuple, h: float, k: tuple) -> tuple:
    """s + h k for tuples of floats."""
    return tuple(a + h * b for a, b in zip(s, k, strict=True))


class RigidBody:
    """Newton-Euler quadrotor (Qiao et al. 2022, Eqs. 5-6 in body form), RK4 with held forces.

    Written independently of ``controllers``: the rotor wrench is summed rotor by rotor from
    the positions and spins, the attitude is a unit quaternion (w, x, y, z). Plain floats
    (state: a 13-tuple p, v, q, omega_body) keep it fast.
    """

    def __init__(self, params: VehicleParams, position: np.ndarray, yaw: float = 0.0) -> None:
        self.p = params
        # Column i: [thrust, torque] of rotor i at 1 N, from r x F plus the reaction moment.
        columns = []
        arms = rotor_positions(params.layout, params.arm_length)
        for arm, spin in zip(arms, spin_directions(), strict=True):
            reaction = np.array([0.0, 0.0, -spin * params.yaw_coefficient])
            torque = np.cross(arm, [0.0, 0.0, 1.0]) + reaction
            columns.append([1.0, *torque])
        self.per_rotor = np.array(columns).T
        q = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
        self.state = (*map(float, position), 0.0, 0.0, 0.0, *q, 0.0, 0.0, 0.0)

    def wrench(self, forces: np.ndarray) -> tuple[float, tuple]:
        """Collective thrust (N) and body torque (N m) of the rotor thrusts (N)."""
        w = self.per_rotor @ forces
        return float(w[0]), tuple(w[1:])

    def derivative(self, s: tuple, thrust: float, torque: tuple) -> tuple:
        _, _, _, vx, vy, vz, qw, qx, qy, qz, wx, wy, wz = s
        m, c, (jx, jy, jz) = self.p.mass, self.p.drag, self.p.inertia
        # Third column of the rotation matrix: the body z axis in the world frame.
        bx = 2 * (qx * qz + qw * qy)
        by = 2 * (qy * qz - qw * qx)
        bz = 1 - 2 * (qx * qx + qy * qy)
        ax = (bx * thrust - c * vx) / m
        ay = (by * thrust - c * vy) / m
        az = (bz * thrust - c * vz) / m - self.p.gravity
        dwx = (torque[0] - c * wx - (jz - jy) * wy * wz) / jx
        dwy = (torque[1] - c * wy - (jx - jz) * wz * wx) / jy
        dwz = (torque[2] - c * wz - (jy - jx) * wx * wy) / jz
        dq = (
            0.5 * (-qx * wx - qy * wy - qz * wz),
            0.5 * (qw * wx + qy * wz - qz * wy),
            0.5 * (qw * wy - qx * wz + qz * wx),
            0.5 * (qw * wz + qx * wy - qy * wx),
        )
        return (vx, vy, vz, ax, ay, az, *dq, dwx, dwy, dwz)

    def step(self, forces: np.ndarray, dt: float) -> None:
        thrust, torque = self.wrench(forces)
        s = self.state
        k1 = self.derivative(s, thrust, torque)
        k2 = self.derivative(_axpy(s, 0.5 * dt, k1), thrust, torque)
        k3 = self.derivative(_axpy(s, 0.5 * dt, k2), thrust, torque)
        k4 = self.derivative(_axpy(s, dt, k3), thrust, torque)
        new = [
            a + dt / 6 * (b1 + 2 * b2 + 2 * b3 + b4)
            for a, b1, b2, b3, b4 in zip(s, k1, k2, k3, k4, strict=True)
        ]
        norm = math.sqrt(sum(x * x for x in new[6:10]))
        new[6:10] = [x / norm for x in new[6:10]]
        self.state = tuple(new)

    def measure(self) -> Measurement:
        s = self.state
        qw, qx, qy, qz = s[6:10]
        r = np.array(
            [
                [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qw * qz), 2 * (qx * qz + qw * qy)],
                [2 * (qx * qy + qw * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qw * qx)],
                [2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx * qx + qy * qy)],
            ]
        )
        roll = math.atan2(r[2, 1], r[2, 2])
        pitch = -math.asin(max(-1.0, min(1.0, r[2, 0])))
        yaw = math.atan2(r[1, 0], r[0, 0])
        p, q, w = s[10:13]
        sr, cr, tp = math.sin(roll), math.cos(roll), math.tan(pitch)
        rates = [p + (q * sr + w * cr) * tp, q * cr - w * sr, (q * sr + w * cr) / math.cos(pitch)]
        return Measurement(
            position=np.array(s[0:3]),
            velocity=np.array(s[3:6]),
            euler=np.array([roll, pitch, yaw]),
            euler_rates=np.array(rates),
            body_rates=np.array(s[10:13]),
        )


def fly(
    controller: VehicleController,
    body: RigidBody,
    reference: Reference,
    seconds: float,
    *,
    thrust_max: float = THRUST_MAX,
) -> np.ndarray:
    """Closed loop; returns the trajectory of (position, euler), shape (n, 6)."""
    controller.reset(body.measure(), reference)
    n = round(seconds / controller.dt)
    log = np.empty((n, 6))
    for k in range(n):
        m = body.measure()
        forces = controller.update(k * controller.dt, m, reference)
        assert forces.min() >= 0.0 and forces.max() <= thrust_max + 1e-9
        body.step(forces, controller.dt)
        log[k, :3] = m.position
        log[k, 3:] = m.euler
    assert np.all(np.isfinite(log))
    return log


def tuned_controller(name: str, params: VehicleParams) -> VehicleController:
    return build_controller(
        name,
        params=params,
        parameter_set=load_parameter_set("tuned"),
        dt=DT,
        thrust_min=0.0,
        thrust_max=THRUST_MAX,
    )


@pytest.mark.parametrize("name", sorted(CONTROLLERS))
def test_take_off_to_hover_at_two_metres(name: str) -> None:
    params = VehicleParams()
    body = RigidBody(params, np.zeros(3))
    log = fly(tuned_controller(name, params), body, Reference(np.array([0.0, 0.0, 2.0]), 0.0), 8.0)
    final = body.measure()
    assert final.position == pytest.approx([0.0, 0.0, 2.0], abs=0.02)
    assert np.abs(final.velocity).max() < 0.02
    assert np.abs(final.euler).max() < 0.01
    if name != "pid":  # the TD shapes the ADRC references; PID gets the raw 2 m step
        assert log[:, 2].max() < 2.1  # a smooth take-off: overshoot below 5 %


STEPS = {
    "+x": (np.array([1.0, 0.0, 2.0]), 0.0, 0),
    "+y": (np.array([0.0, 1.0, 2.0]), 0.0, 1),
    "+z": (np.array([0.0, 0.0, 3.0]), 0.0, 2),
}


@pytest.mark.parametrize("name", sorted(CONTROLLERS))
@pytest.mark.parametrize("axis", sorted(STEPS))
def test_position_step_moves_the_vehicle_that_way(name: str, axis: str) -> None:
    params = VehicleParams()
    body = RigidBody(params, np.array([0.0, 0.0, 2.0]))
    target, yaw, index = STEPS[axis]
    log = fly(tuned_controller(name, params), body, Reference(target, yaw), 3.0)
    start = np.array([0.0, 0.0, 2.0])
    moved = body.measure().position - start
    assert moved[index] > 0.6  # most of the 1 m step within 3 s
    others = [i for i in range(3) if i != index]
    assert np.abs(log[:, others] - start[others]).max() < 0.05
    if axis == "+x":
        assert log[:, 4].max() > 0.05  # premise of Eq. 11: it pitched (theta > 0) to go +x
    if axis == "+y":
        assert log[:, 3].min() < -0.05  # Eq. 12: it rolled (phi < 0) to go +y


@pytest.mark.parametrize("name", sorted(CONTROLLERS))
def test_yaw_step_turns_the_vehicle(name: str) -> None:
    params = VehicleParams()
    body = RigidBody(params, np.array([0.0, 0.0, 2.0]))
    log = fly(tuned_controller(name, params), body, Reference(np.array([0.0, 0.0, 2.0]), 0.5), 5.0)
    assert body.measure().euler[2] > 0.3
    assert np.abs(log[:, :3] - [0.0, 0.0, 2.0]).max() < 0.05


def test_yaw_turns_the_short_way_across_pi() -> None:
    params = VehicleParams()
    body = RigidBody(params, np.array([0.0, 0.0, 2.0]), yaw=3.0)
    reference = Reference(np.array([0.0, 0.0, 2.0]), -3.0)  # 0.28 rad away through +pi
    log = fly(tuned_controller("ladrc", params), body, reference, 8.0)
    unwrapped = np.unwrap(log[:, 5])
    assert unwrapped.min() > 2.95  # never turned the long way (through 0)
    assert math.remainder(body.measure().euler[2] - (-3.0), 2 * math.pi) == pytest.approx(
        0.0, abs=0.05
    )
    assert unwrapped[-1] > math.pi  # premise: it crossed the wrap


def test_internals_names_and_values() -> None:
    params = VehicleParams()
    controller = tuned_controller("rbf-adrc", params)
    names = controller.internal_names
    assert len(set(names)) == len(names)
    for expected in ("x.z3", "pitch.kp", "yaw.u_robust", "thrust", "roll_target"):
        assert expected in names
    body = RigidBody(params, np.array([0.0, 0.0, 2.0]))
    fly(controller, body, Reference(np.array([0.0, 0.0, 2.0]), 0.0), 0.5)
    values = controller.internals()
    assert values.shape == (len(names),)
    assert values[names.index("thrust")] == pytest.approx(params.weight, rel=0.01)
    adaptation = load_parameter_set("tuned").adaptation.x
    assert adaptation.kp_min <= values[names.index("x.kp")] <= adaptation.kp_max
    assert values[names.index("z.z1")] == pytest.approx(2.0, abs=1e-3)  # observer of z


def test_same_inputs_same_outputs() -> None:
    params = VehicleParams()
    runs = []
    for _ in range(2):
        body = RigidBody(params, np.zeros(3))
        runs.append(
            fly(
                tuned_controller("rbf-adrc", params),
                body,
                Reference(np.array([1.0, 1.0, 1.0]), 0.3),
                1.0,
            )
        )
    np.testing.assert_array_equal(runs[0], runs[1])


PID_GAINS = {
    **dict.fromkeys("xyz", (6.75, 3.375, 4.5)),
    **dict.fromkeys(("roll", "pitch"), (108.0, 216.0, 18.0)),
    "yaw": (1.92, 0.512, 2.4),
}
"""(kp, ki, kd) of a PID cascade; the position loops' tuned for 4 DT."""


def _pid_spec(params: VehicleParams, **changes) -> CascadeSpec:
    channels = tuple(
        ChannelSpec(PidGains(kp, ki, kd, derivative_tau=0.01)) for kp, ki, kd in PID_GAINS.values()
    )
    spec = {"thrust_min": 0.0, "thrust_max": THRUST_MAX, "max_tilt": 0.35} | changes
    return CascadeSpec(params, channels, **spec)


def test_position_decimation() -> None:
    """The position loops run every fourth sample at four times the sample time."""
    params = VehicleParams()
    spec = _pid_spec(params, position_decimation=4)
    assert spec.channel_dt("x", DT) == 4 * DT and spec.channel_dt("roll", DT) == DT
    controller = CompiledController(spec, DT)
    body = RigidBody(params, np.zeros(3))
    fly(controller, body, Reference(np.array([0.0, 0.0, 1.0]), 0.0), 8.0)
    assert body.measure().position == pytest.approx([0.0, 0.0, 1.0], abs=0.03)


def test_channels_must_be_complete() -> None:
    params = VehicleParams()
    spec = _pid_spec(params)
    with pytest.raises(ValueError, match="need 6 channels"):
        CompiledController(CascadeSpec(params, spec.channels[:5], 0.0, THRUST_MAX, 0.35), DT)
