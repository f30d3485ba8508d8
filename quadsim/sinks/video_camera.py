"""Video cameras that keep the vehicle in the picture, composed and smooth.

A camera is a MuJoCo free camera given per frame by its look-at point, distance, azimuth
and elevation (:class:`CameraPath`); the whole path is computed before the first frame,
from the whole telemetry, so it can be smoothed without lag.

Composition, for ``track``, ``chase``, ``deck`` and ``side`` (:func:`camera_path`):

* the vehicle sits on a rule-of-thirds point (:data:`THIRD`: the left third, upper third
  line; the strip charts take the right of the frame);
* its distance makes the vehicle :data:`VEHICLE_FRACTION` of the frame width, and grows
  while the deck must be in view (on the deck, lifting off, approaching, descending, landed,
  or less than :data:`DECK_CLEARANCE` above it) until the whole deck is inside;
* look-at point, distance and angles are smoothed forward and backward with a critically
  damped filter of time constant :data:`SMOOTHING` (no jumps, no lag);
* afterwards, wherever the smoothed camera would leave the vehicle (or a needed deck) out
  of the clear part of the frame, the distance is raised there, smoothly.

Projection (:meth:`CameraPath.project`) uses MuJoCo's free-camera convention: forward
``(cos el cos az, cos el sin az, sin el)``, up ``(-sin el cos az, -sin el sin az, cos el)``,
the camera ``distance`` behind the look-at point, vertical field of view ``fovy``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from controllers.phase import Phase

__all__ = [
    "DECK_CLEARANCE",
    "MARGIN",
    "SMOOTHING",
    "THIRD",
    "VEHICLE_FRACTION",
    "VEHICLE_RADIUS",
    "CameraPath",
    "Frame",
    "camera_path",
    "deck_needed",
    "enclosing_sphere",
    "smooth",
    "track_camera",
]

VEHICLE_RADIUS = 0.6
"""m around the centre of mass kept in view by :func:`track_camera` (the ``fixed`` fit)."""
MARGIN = 1.05
"""Distance factor beyond the one that makes the sphere just touch the frame."""
MIN_RADIUS = 1.0
"""m, smallest radius framed by :func:`track_camera`."""

THIRD = (-1.0 / 3.0, 1.0 / 3.0)
"""Where the vehicle is placed, normalised image coordinates (x right, y up, ±1 edges)."""
VEHICLE_FRACTION = {"track": 0.10, "chase": 0.12, "side": 0.11, "deck": 0.08}
"""Rotor span (0.5 m) as a fraction of the frame width, by camera."""
SPAN = 0.5
"""m, rotor-centre span of the airframe used for framing."""
DECK_CLEARANCE = 1.0
"""m above the deck below which the deck is kept in view even when flying."""
SMOOTHING = 0.45
"""s, time constant of each of the filter's two poles."""
VIEWS = {"track": (None, None), "chase": (0.0, -16.0), "side": (180.0, -14.0)}
"""Azimuth and elevation, deg (None: the ``azimuth``/``elevation`` asked for; the chase
azimuth is relative to the heading)."""


@dataclass(frozen=True)
class Frame:
    """The clear part of the picture in normalised image coordinates (what the charts and
    the status text leave free)."""

    left: float = -0.92
    right: float = 0.92
    bottom: float = -0.90
    top: float = 0.75


def smooth(values: np.ndarray, dt: float, tau: float = SMOOTHING) -> np.ndarray:
    """Critically damped (two equal poles) smoothing of ``values`` (frames along axis 0),
    run forward then backward so the result has no lag."""
    out = np.asarray(values, dtype=float).copy()
    if out.shape[0] < 2 or tau <= 0.0:
        return out
    alpha = 1.0 - math.exp(-dt / tau)
    for _ in range(2):  # forward, backward
        for _pole in range(2):
            acc = out[0].copy()
            for i in range(out.shape[0]):
                acc += alpha * (out[i] - acc)
                out[i] = acc
        out = out[::-1]
    return out


@dataclass(frozen=True)
class CameraPath:
    """A free camera per frame: ``lookat`` (n, 3) m, ``distance`` (n,) m, ``azimuth`` and
    ``elevation`` (n,) deg; ``fovy`` deg and ``aspect`` (width / height) of the picture."""

    lookat: np.ndarray
    distance: np.ndarray
    azimuth: np.ndarray
    elevation: np.ndarray
    fovy: float
    aspect: float

    def __len__(self) -> int:
        return int(self.distance.shape[0])

    def axes(self, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Position, forward, up and right unit vectors of frame ``i``."""
        forward, up = _axes(self.azimuth[i], self.elevation[i])
        right = np.cross(forward, up)
        return self.lookat[i] - self.distance[i] * forward, forward, up, right

    def project(self, i: int, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Normalised image coordinates (k, 2) (±1: the frame's edges) and depths (k,) m of
        world ``points`` (k, 3) in frame ``i``."""
        pos, forward, up, right = self.axes(i)
        rel = np.atleast_2d(points) - pos
        depth = rel @ forward
        ty = math.tan(math.radians(self.fovy) / 2.0)
        tx = self.aspect * ty
        safe = np.where(depth > 1e-9, depth, 1e-9)
        return np.column_stack([rel @ right / (safe * tx), rel @ up / (safe * ty)]), depth

    def pixels(self, i: int, points: np.ndarray, width: int, height: int) -> np.ndarray:
        """Pixel coordinates (k, 2), column and row from the top-left corner."""
        ndc, _ = self.project(i, points)
        return np.column_stack([(ndc[:, 0] + 1.0) * width / 2.0, (1.0 - ndc[:, 1]) * height / 2.0])

    def camera(self, i: int, camera: mujoco.MjvCamera | None = None) -> mujoco.MjvCamera:
        """Frame ``i`` as a MuJoCo free camera (``camera`` updated in place if given)."""
        camera = camera or mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        camera.lookat[:] = self.lookat[i]
        camera.distance = float(self.distance[i])
        camera.azimuth = float(self.azimuth[i])
        camera.elevation = float(self.elevation[i])
        return camera


def _axes(azimuth: float, elevation: float) -> tuple[np.ndarray, np.ndarray]:
    az, el = math.radians(azimuth), math.radians(elevation)
    forward = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    up = np.array([-math.sin(el) * math.cos(az), -math.sin(el) * math.sin(az), math.cos(el)])
    return forward, up


def deck_needed(
    phase: np.ndarray | None, airborne: np.ndarray, clearance: np.ndarray
) -> np.ndarray:
    """Per frame, whether the deck must be in view: any phase but FLYING (on the deck,
    lifting off, pivoting, approaching, descending, touching down, landed), else (no phase
    recorded) before lift-off; and whenever the vehicle is within :data:`DECK_CLEARANCE`."""
    if phase is None:
        near = ~np.asarray(airborne, dtype=bool)
    else:
        near = np.rint(phase) != int(Phase.FLYING)
    return near | (clearance < DECK_CLEARANCE)


def _needed_distance(
    w: np.ndarray,
    forward: np.ndarray,
    up: np.ndarray,
    right: np.ndarray,
    q: tuple[float, float],
    box: Frame,
    tx: float,
    ty: float,
) -> np.ndarray:
    """Least distance that keeps points at offsets ``w`` (k, 3) from the vehicle inside
    ``box`` when the vehicle sits at ``q`` (closed form: each edge is linear in d)."""
    wf, wu, wr = w @ forward, w @ up, w @ right
    need = [0.3 - wf]
    for offset, t, qc, low, high in (
        (wr, tx, q[0], box.left, box.right),
        (wu, ty, q[1], box.bottom, box.top),
    ):
        need.append((offset - high * wf * t) / ((high - qc) * t))
        need.append((low * wf * t - offset) / ((qc - low) * t))
    return np.max(np.stack(need), axis=0)


def _guard_distance(
    rel: np.ndarray,
    forward: np.ndarray,
    up: np.ndarray,
    right: np.ndarray,
    box: Frame,
    tx: float,
    ty: float,
) -> np.ndarray:
    """Least distance, look-at point kept, that puts points at ``rel`` (k, 3) from the
    look-at point inside ``box``."""
    wf, wu, wr = rel @ forward, rel @ up, rel @ right
    need = [0.3 - wf]
    for offset, t, low, high in ((wr, tx, box.left, box.right), (wu, ty, box.bottom, box.top)):
        need.append(np.where(offset > 0, offset / (high * t), offset / (low * t)) - wf)
    return np.max(np.stack(need), axis=0)


def camera_path(
    name: str,
    *,
    position: np.ndarray,
    yaw: np.ndarray,
    deck_centre: np.ndarray | None,
    deck_corners: np.ndarray | None,
    needed: np.ndarray,
    dt: float,
    fovy: float,
    aspect: float,
    box: Frame = Frame(),
    azimuth: float = 160.0,
    elevation: float = -28.0,
    deck_camera: np.ndarray | None = None,
) -> CameraPath:
    """The path of camera ``name`` (``track``, ``chase``, ``deck``, ``side``) over frames.

    ``position`` (n, 3) vehicle centre of mass; ``yaw`` (n,) rad heading; ``deck_centre``
    (n, 3) and ``deck_corners`` (n, 4, 3) of its top surface, or None without a deck;
    ``needed`` (n,) bool, deck to keep in view (:func:`deck_needed`); ``dt`` s of simulated
    time per frame; ``fovy`` deg, ``aspect`` width / height; ``box`` the clear part of the
    frame; ``azimuth``, ``elevation`` deg of ``track``; ``deck_camera`` (3,) where the
    ``deck`` camera stands (world).
    """
    n = position.shape[0]
    ty = math.tan(math.radians(fovy) / 2.0)
    tx = aspect * ty
    steady = smooth(position, dt, 0.25)
    if name == "deck":
        if deck_camera is None:
            raise ValueError("the deck camera needs deck_camera")
        aim = steady - deck_camera
        az = np.degrees(np.unwrap(np.arctan2(aim[:, 1], aim[:, 0])))
        el = np.degrees(np.arctan2(aim[:, 2], np.hypot(aim[:, 0], aim[:, 1])))
        el = np.clip(el - 8.0, -70.0, 40.0)  # the vehicle above centre
        base = np.linalg.norm(aim, axis=1)
    else:
        view_az, el0 = VIEWS[name]
        if name == "chase":
            az = np.degrees(np.unwrap(yaw)) + view_az
        else:
            az = np.full(n, azimuth if view_az is None else view_az)
        el = np.full(n, elevation if el0 is None else el0)
        base = np.full(n, SPAN / (VEHICLE_FRACTION[name] * 2.0 * tx))
    az, el = smooth(az, dt), smooth(el, dt)
    q = (min(max(THIRD[0], box.left + 0.3), box.right - 0.3), THIRD[1])
    dist = base.copy()
    vehicle_box = np.array(
        [[s * SPAN, 0, 0] for s in (-1, 1)] + [[0, 0, s * SPAN] for s in (-1, 1)]
    )
    for i in range(n):
        forward, up = _axes(az[i], el[i])
        right = np.cross(forward, up)
        w = [vehicle_box]
        if needed[i] and deck_corners is not None:
            w.append(deck_corners[i] - position[i])
        need = _needed_distance(np.vstack(w), forward, up, right, q, box, tx, ty)
        dist[i] = max(base[i], float(np.max(need)))
    window = max(1, round(1.0 / dt))
    dist = smooth(_max_filter(dist, window), dt)
    lookat = np.empty((n, 3))
    for i in range(n):
        forward, up = _axes(az[i], el[i])
        right = np.cross(forward, up)
        lookat[i] = steady[i] - q[0] * dist[i] * tx * right - q[1] * dist[i] * ty * up
    # Guard: raise the distance smoothly wherever the vehicle (or a needed deck) would leave.
    inner = Frame(box.left * 0.97, box.right * 0.97, box.bottom * 0.97, box.top * 0.97)
    for attempt in range(8):
        short = np.zeros(n)
        for i in range(n):
            forward, up = _axes(az[i], el[i])
            right = np.cross(forward, up)
            pts = [position[i] + vehicle_box * 0.7]
            if needed[i] and deck_corners is not None:
                pts.append(deck_corners[i])
            need = _guard_distance(np.vstack(pts) - lookat[i], forward, up, right, inner, tx, ty)
            short[i] = max(0.0, float(np.max(need)) - dist[i])
        if not np.any(short > 1e-6):
            break
        # The last attempt, never reached in the tested runs, steps: the vehicle comes first.
        raise_by = short if attempt == 7 else 1.1 * smooth(_max_filter(short, window), dt)
        dist = dist + raise_by
    return CameraPath(lookat, dist, az, el, fovy, aspect)


def _max_filter(values: np.ndarray, window: int) -> np.ndarray:
    """Largest of ``values`` within ``window`` frames either side (so that the smoothing
    that follows starts to move before a step, not after it)."""
    padded = np.pad(values, window, mode="edge")
    return np.array([padded[i : i + 2 * window + 1].max() for i in range(values.shape[0])])


def enclosing_sphere(spheres: Sequence[tuple[np.ndarray, float]]) -> tuple[np.ndarray, float]:
    """Centre and radius of a sphere holding every (centre, radius) of ``spheres``.

    Grown one sphere at a time (exact for two; for more, a bound at most a few per cent
    larger than the smallest, which is all framing needs).
    """
    centre, radius = np.asarray(spheres[0][0], dtype=float), float(spheres[0][1])
    for c, r in spheres[1:]:
        c = np.asarray(c, dtype=float)
        d = float(np.linalg.norm(c - centre))
        if d + r <= radius:
            continue
        if d + radius <= r:
            centre, radius = c, float(r)
            continue
        new_radius = (d + radius + r) / 2.0
        centre = centre + (c - centre) * ((new_radius - radius) / d)
        radius = new_radius
    return centre, radius


def track_camera(
    camera: mujoco.MjvCamera,
    spheres: Sequence[tuple[np.ndarray, float]],
    *,
    fovy_deg: float,
    aspect: float,
    azimuth: float,
    elevation: float,
) -> None:
    """Point free camera ``camera`` so that every sphere of ``spheres`` is in frame, at the
    given azimuth and elevation (used by the ``fixed`` camera's fit)."""
    centre, radius = enclosing_sphere(spheres)
    radius = max(radius, MIN_RADIUS)
    half_y = math.radians(fovy_deg) / 2.0
    half = min(half_y, math.atan(aspect * math.tan(half_y)))
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = centre
    camera.distance = MARGIN * radius / math.sin(half)
    camera.azimuth = azimuth
    camera.elevation = elevation
