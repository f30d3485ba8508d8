"""The take-off deck: its motion model, its kinematics in MuJoCo, and resting contact."""

import mujoco
import numpy as np
import pytest

from controllers.vehicle import VehicleParams
from quadsim.errors import ConfigError
from quadsim.physics.conventions import euler_zyx_to_matrix
from quadsim.physics.deck import JITTER_COMPONENTS, DeckMotion, Sinusoid
from quadsim.physics.world import ActuatorConfig, DeckGeometry, PhysicsConfig, World, build_world

SEA = dict(
    heave=[Sinusoid(0.3, 8.0)],
    roll_waves=[Sinusoid(np.deg2rad(5.0), 10.0)],
    pitch_waves=[Sinusoid(np.deg2rad(3.0), 7.0, phase=0.4)],
)
JITTER = dict(jitter_amplitude=0.5e-3, jitter_angle=np.deg2rad(0.02))
FEET = np.array([[x, y, 0.0] for x in (-0.15, 0.15) for y in (-0.15, 0.15)])


def resting_world(integrator: str = "RK4") -> World:
    return build_world(
        vehicle=VehicleParams(),
        actuators=ActuatorConfig(mode="realistic", thrust_max=20.0),  # zero thrust: ctrl = 0
        deck=DeckGeometry(),
        physics=PhysicsConfig(timestep=0.001, integrator=integrator),
    )


# ----------------------------------------------------------------- motion model
def test_sinusoid_motion_and_exact_derivatives():
    motion = DeckMotion(roll=0.1, pitch=-0.2, **SEA)
    t = 1.7
    pose, rates = motion.state(t)
    w = 2 * np.pi / np.array([8.0, 10.0, 7.0])
    amp = np.array([0.3, np.deg2rad(5.0), np.deg2rad(3.0)])
    ph = np.array([0.0, 0.0, 0.4])
    np.testing.assert_allclose(pose, [0.0, 0.1, -0.2] + amp * np.sin(w * t + ph), atol=1e-15)
    np.testing.assert_allclose(rates, amp * w * np.cos(w * t + ph), atol=1e-15)
    np.testing.assert_allclose(motion.acceleration(t), -amp * w**2 * np.sin(w * t + ph), atol=1e-14)


@pytest.mark.parametrize(("t0", "step", "count"), [(0.0, 1e-3, 500), (731.25, 5e-4, 1000)])
def test_the_grid_by_angle_addition_equals_the_direct_sums(t0, step, count):
    """``on_grid`` (tabulated sines of ``omega i step``, angle addition) against
    ``derivatives`` (a sine and a cosine per term and time), jitter included, twice each
    (the second call uses the table of the first). Either rounds its argument ``omega t``
    by ``eps |omega t|``: that, in units of each quantity's largest term, is the bound."""
    motion = DeckMotion(roll=0.1, pitch=-0.2, **SEA, **JITTER, rng=np.random.default_rng(3))
    omega_max = 2 * np.pi * 15.0  # the jitter band's top, rad/s
    offsets = np.arange(count) * step
    for start in (t0, t0 + 2.5):
        grid = motion.on_grid(start, step, count)
        argument = omega_max * (start + offsets[-1])
        for got, direct in zip(grid, motion.derivatives(start + offsets), strict=True):
            scale = max(np.abs(direct).max(), 1.0)
            bound = 8 * np.finfo(float).eps * (1.0 + argument) * scale
            np.testing.assert_allclose(got, direct, rtol=0, atol=bound)
            assert got.shape == (count, 3)


def test_jitter_rates_and_accelerations_are_derivatives():
    motion = DeckMotion(**SEA, **JITTER, rng=np.random.default_rng(1))
    h = 1e-6
    for t in (0.0, 0.37, 5.2):
        (p0, r0), (p1, r1) = motion.state(t - h), motion.state(t + h)
        np.testing.assert_allclose(motion.state(t)[1], (p1 - p0) / (2 * h), rtol=1e-6, atol=1e-9)
        np.testing.assert_allclose(
            motion.acceleration(t), (r1 - r0) / (2 * h), rtol=1e-5, atol=1e-6
        )


def test_jitter_rms_band_and_determinism():
    rms, angle = 1e-3, 0.01
    t = np.arange(0.0, 200.0, 1e-3)

    def make(seed: int) -> DeckMotion:
        return DeckMotion(jitter_amplitude=rms, jitter_angle=angle, rng=np.random.default_rng(seed))

    motion = make(5)
    poses = np.array([motion.state(ti)[0] for ti in t[::10]])
    # Long-run RMS of JITTER_COMPONENTS sinusoids of distinct frequencies = stated RMS.
    np.testing.assert_allclose(np.sqrt(np.mean(poses**2, axis=0)), [rms, angle, angle], rtol=0.03)
    # Frequencies inside the 5-15 Hz band: the spectrum peaks lie there.
    heave = np.array([motion.state(ti)[0][0] for ti in t[:20000]])
    spectrum = np.abs(np.fft.rfft(heave))
    freqs = np.fft.rfftfreq(heave.size, 1e-3)
    top = freqs[np.argsort(spectrum)[-JITTER_COMPONENTS:]]
    assert np.all((top >= 4.9) & (top <= 15.1))
    assert make(5).state(3.3)[0].tolist() == make(5).state(3.3)[0].tolist()
    assert make(5).state(3.3)[0].tolist() != make(6).state(3.3)[0].tolist()


def test_bad_motion_is_refused():
    with pytest.raises(ConfigError, match="Generator"):
        DeckMotion(jitter_amplitude=1e-3)
    with pytest.raises(ConfigError, match="period"):
        Sinusoid(0.1, 0.0)
    with pytest.raises(ConfigError, match="jitter_band"):
        DeckMotion(jitter_band=(10.0, 5.0))


# --------------------------------------------------------------- MuJoCo deck
def test_deck_surface_pose_matches_mujoco_kinematics():
    w = resting_world()
    pose, rates = np.array([0.12, 0.2, -0.3]), np.array([0.1, 0.05, -0.02])
    w.set_deck_state(pose, rates)
    mujoco.mj_forward(w.model, w.data)
    position, R = w.deck_surface_pose()
    deck = w.model.body("deck").id
    np.testing.assert_allclose(position, [0.0, 0.0, 0.5 + 0.12], atol=1e-15)
    np.testing.assert_allclose(position, w.data.xpos[deck], atol=1e-15)
    np.testing.assert_allclose(R, w.data.xmat[deck].reshape(3, 3), atol=1e-15)
    np.testing.assert_allclose(R, euler_zyx_to_matrix(0.2, -0.3, 0.0), atol=1e-15)
    # Deck angular velocity: pitch about world y, then roll about the pitched x axis.
    vel = np.zeros(6)
    mujoco.mj_objectVelocity(w.model, w.data, mujoco.mjtObj.mjOBJ_XBODY, deck, vel, 0)
    omega = rates[2] * np.array([0, 1, 0]) + rates[1] * euler_zyx_to_matrix(0, -0.3, 0)[:, 0]
    np.testing.assert_allclose(vel[:3], omega, atol=1e-15)
    np.testing.assert_allclose(vel[3:], [0, 0, 0.1], atol=1e-15)


def test_vehicle_placed_on_moving_deck_moves_with_it():
    w = resting_world()
    motion = DeckMotion(roll=0.1, pitch=0.15, **SEA)
    w.drive_deck(motion, 2.3)
    w.place_vehicle_on_deck(yaw=0.7)
    position, R = w.deck_surface_pose()
    quad = w.model.body("quadrotor").id
    R_quad = w.data.xmat[quad].reshape(3, 3)
    np.testing.assert_allclose(R.T @ R_quad, euler_zyx_to_matrix(0, 0, 0.7), atol=1e-12)
    # Feet touch the top surface: every foot's lowest point is at deck height.
    for i in range(1, 5):
        foot = w.data.geom_xpos[w.model.geom(f"foot_{i}").id]
        assert (R.T @ (foot - position))[2] == pytest.approx(0.02, abs=1e-12)
    # Zero velocity relative to the deck, at every foot: compare point velocities.
    deck = w.model.body("deck").id
    for i in range(1, 5):
        gid = w.model.geom(f"foot_{i}").id
        v_quad, v_deck = np.zeros(6), np.zeros(6)
        mujoco.mj_objectVelocity(w.model, w.data, mujoco.mjtObj.mjOBJ_GEOM, gid, v_quad, 0)
        mujoco.mj_objectVelocity(w.model, w.data, mujoco.mjtObj.mjOBJ_XBODY, deck, v_deck, 0)
        r = w.data.geom_xpos[gid] - w.data.xpos[deck]
        np.testing.assert_allclose(v_quad[3:], v_deck[3:] + np.cross(v_deck[:3], r), atol=1e-12)
        np.testing.assert_allclose(v_quad[:3], v_deck[:3], atol=1e-12)
    assert np.linalg.norm(w.measure().velocity) > 0.01  # premise: the deck really moves


@pytest.mark.parametrize("integrator", ["RK4", "implicitfast"])
def test_resting_quad_creeps_less_than_1mm_in_10s_on_20deg_deck(integrator):
    w = resting_world(integrator)
    pose, rest = np.array([0.0, 0.0, np.deg2rad(20.0)]), np.zeros(3)
    w.set_deck_state(pose, rest)
    w.place_vehicle_on_deck()
    for _ in range(200):  # settle into the contact
        w.set_deck_state(pose, rest)
        w.step()
    start = w.measure().position
    for _ in range(10_000):
        w.set_deck_state(pose, rest)
        w.step()
    creep = np.linalg.norm(w.measure().position - start)
    # Premise: the slope is steep enough to matter (tan 20 deg = 0.36 of the weight
    # pushes along it) and the quad is really resting on the deck with its weight.
    normal = VehicleParams().weight * np.cos(np.deg2rad(20.0))
    assert w.deck_contact_force() == pytest.approx(normal, rel=0.01)
    assert creep < 1e-3
    assert w.warnings() == {}


def foot_accelerations(motion: DeckMotion, t: np.ndarray) -> np.ndarray:
    """World accelerations (n-2, 4, 3) of the deck points under the feet, by differences."""
    pts = []
    for ti in t:
        pose, _ = motion.state(ti)
        pts.append(
            pose[0] * np.array([0, 0, 1]) + FEET @ euler_zyx_to_matrix(pose[1], pose[2], 0).T
        )
    return np.diff(np.array(pts), 2, axis=0) / (t[1] - t[0]) ** 2


def test_moving_deck_keeps_resting_quad_in_contact():
    motion = DeckMotion(**SEA, **JITTER, rng=np.random.default_rng(3))
    dt, n = 0.001, 10_000
    # Premise: the deck never drops away faster than gravity, so a resting quad can stay.
    acc = foot_accelerations(motion, np.arange(0.0, n * dt, 0.002))
    assert acc[..., 2].min() > -0.6 * 9.8
    w = resting_world()
    w.drive_deck(motion, 0.0)
    w.place_vehicle_on_deck(yaw=0.4)
    force, depth = np.empty(n), np.empty(n)
    for k in range(n):
        w.drive_deck(motion, k * dt)
        w.step()
        force[k], depth[k] = w.deck_contact_force(), w.deck_penetration()
    assert force[10:].min() > 0.0, "the quad lost contact with the deck"
    assert depth.max() < 1e-3
    # It stays where it was put, in deck coordinates (no creep, no walking).
    position, R = w.deck_surface_pose()
    rel = R.T @ (w.measure().position - position)
    np.testing.assert_allclose(rel, [0.0, 0.0, 0.14], atol=1e-3)
    assert w.warnings() == {}
