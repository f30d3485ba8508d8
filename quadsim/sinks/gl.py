"""Choose MuJoCo's headless OpenGL backend: EGL by default, OSMesa when EGL is missing.

MuJoCo reads ``MUJOCO_GL`` once, when ``mujoco`` is first imported, so :func:`configure`
should run before that import. Both backends work without a GPU through Mesa:

* EGL — Debian packages ``libegl1 libegl-mesa0 libgl1-mesa-dri libopengl0``;
* OSMesa — ``libosmesa6`` (the fallback; measured as fast as EGL on these CPU-only machines,
  where both use Mesa's llvmpipe rasteriser, but it can never use a GPU).

A ``MUJOCO_GL`` of ``egl`` or ``osmesa`` already set in the environment is respected, and
probed: when its library is missing, :class:`GLUnavailableError` names the Debian packages
instead of a traceback from deep inside PyOpenGL. If ``mujoco``
was imported before :func:`configure` (a test session, a notebook), the offscreen context
class MuJoCo's ``Renderer`` uses is switched to the chosen backend, so rendering still
works without a display.

The probe initialises an EGL display, and so does importing a GL backend into MuJoCo or
dm_control; in a process that goes on to import ``torch._dynamo`` (PyTorch's optimisers do)
that crashes. :func:`defer` therefore imports both with no backend and leaves stand-ins
that call :func:`configure` when the first OpenGL context is made: a process that never
renders never loads EGL, OSMesa or libGL.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import os
import sys
from typing import Any

from quadsim.errors import ConfigError

__all__ = [
    "EGL_PACKAGES",
    "OSMESA_PACKAGES",
    "GLUnavailableError",
    "configure",
    "defer",
    "egl_problem",
    "osmesa_problem",
    "software_renderer",
]

SOFTWARE_RENDERERS = ("llvmpipe", "softpipe", "swrast", "lavapipe")
"""Substrings of ``GL_RENDERER`` that mark a CPU rasteriser (Mesa)."""

EGL_PACKAGES = ("libegl1", "libegl-mesa0", "libgl1-mesa-dri", "libopengl0")
"""Debian packages MuJoCo's EGL backend needs (software rendering through Mesa)."""

OSMESA_PACKAGES = ("libosmesa6",)
"""Debian package of the OSMesa fallback."""

_EGL_PLATFORM_DEVICE_EXT = 0x313F
_MAX_DEVICES = 8

_chosen: str | None = None


class GLUnavailableError(ConfigError):
    """No usable headless OpenGL backend (exit status 2): the message names the packages."""


def egl_problem() -> str | None:
    """Why EGL cannot render offscreen here, or None when it can.

    Opens ``libEGL.so.1``, enumerates EGL devices and initialises a display on the first
    one, as MuJoCo's EGL context does (``mujoco/egl``); no rendering context is created.
    """
    try:
        egl = ctypes.CDLL("libEGL.so.1")
    except OSError as exc:
        return f"libEGL.so.1 cannot be loaded ({exc})"
    get_proc = egl.eglGetProcAddress
    get_proc.restype = ctypes.c_void_p
    get_proc.argtypes = [ctypes.c_char_p]
    query_ptr = get_proc(b"eglQueryDevicesEXT")
    display_ptr = get_proc(b"eglGetPlatformDisplayEXT")
    if not (query_ptr and display_ptr):
        return "libEGL lacks EGL_EXT_device_enumeration / EGL_EXT_platform_device"
    query = ctypes.CFUNCTYPE(
        ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p), ctypes.POINTER(ctypes.c_int)
    )(query_ptr)
    devices = (ctypes.c_void_p * _MAX_DEVICES)()
    count = ctypes.c_int(0)
    if not query(_MAX_DEVICES, devices, ctypes.byref(count)) or count.value < 1:
        return "no EGL device found (is a vendor library such as libegl-mesa0 installed?)"
    get_display = ctypes.CFUNCTYPE(
        ctypes.c_void_p, ctypes.c_uint, ctypes.c_void_p, ctypes.c_void_p
    )(display_ptr)
    display = get_display(_EGL_PLATFORM_DEVICE_EXT, devices[0], None)
    if not display:
        return "eglGetPlatformDisplayEXT returned no display"
    egl.eglInitialize.restype = ctypes.c_uint
    egl.eglInitialize.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    egl.eglTerminate.argtypes = [ctypes.c_void_p]
    major, minor = ctypes.c_int(0), ctypes.c_int(0)
    if not egl.eglInitialize(display, ctypes.byref(major), ctypes.byref(minor)):
        return "eglInitialize failed on the first EGL device"
    egl.eglTerminate(display)
    return None


def osmesa_problem() -> str | None:
    """Why OSMesa cannot be used here, or None when its library loads."""
    name = ctypes.util.find_library("OSMesa")
    if name is None:
        return "libOSMesa is not installed"
    try:
        ctypes.CDLL(name)
    except OSError as exc:
        return f"{name} cannot be loaded ({exc})"
    return None


def configure(*, quiet: bool = False) -> str:
    """Set ``MUJOCO_GL`` for headless rendering and return the backend chosen.

    Call before ``import mujoco``. Order: a ``MUJOCO_GL`` already in the environment
    (``egl`` and ``osmesa`` are probed first), else ``egl`` when :func:`egl_problem` finds
    none, else ``osmesa`` (with a message on stderr saying why and what to install, unless
    ``quiet``).

    Raises
    ------
    GLUnavailableError
        When the backend ``MUJOCO_GL`` names cannot be loaded, or neither EGL nor OSMesa
        can; the message names the Debian packages.
    """
    global _chosen
    if _chosen is not None:
        return _chosen
    backend = os.environ.get("MUJOCO_GL", "").strip().lower()
    if backend in _PACKAGES:
        why = egl_problem() if backend == "egl" else osmesa_problem()
        if why is not None:
            packages = _PACKAGES[backend]
            raise GLUnavailableError(
                f"MUJOCO_GL={backend} is set but cannot render here: {why}. Install the Debian "
                f"package{'s' if len(packages) > 1 else ''} {' '.join(packages)}, or unset "
                "MUJOCO_GL to let quadsim choose a backend"
            )
    if not backend:
        egl = egl_problem()
        if egl is None:
            backend = "egl"
        else:
            osmesa = osmesa_problem()
            if osmesa is not None:
                raise GLUnavailableError(
                    f"no headless OpenGL available: EGL: {egl}; OSMesa: {osmesa}. Install the "
                    f"Debian packages {' '.join(EGL_PACKAGES)} (or {' '.join(OSMESA_PACKAGES)})"
                )
            backend = "osmesa"
            if not quiet:
                print(
                    f"quadsim: EGL unavailable ({egl}); rendering with OSMesa instead (CPU only). "
                    f"For EGL install {' '.join(EGL_PACKAGES)}.",
                    file=sys.stderr,
                )
        os.environ["MUJOCO_GL"] = backend
    if "mujoco" in sys.modules:
        _switch_loaded_mujoco(backend)
    _chosen = backend
    return backend


_PACKAGES = {"egl": EGL_PACKAGES, "osmesa": OSMESA_PACKAGES}


def software_renderer() -> str | None:
    """The ``GL_RENDERER`` of the current OpenGL context when it is a CPU rasteriser
    (e.g. ``llvmpipe (LLVM 15.0.6, 256 bits)``), else None. Call with a context current
    (after ``mujoco.Renderer`` is made)."""
    from OpenGL import GL

    name = GL.glGetString(GL.GL_RENDERER)
    text = name.decode(errors="replace") if name else ""
    return text if any(s in text.lower() for s in SOFTWARE_RENDERERS) else None


_DISABLED = ("disable", "disabled", "off", "false", "0")
"""``MUJOCO_GL`` values under which MuJoCo and dm_control import no OpenGL backend."""


def defer() -> None:
    """Import MuJoCo and dm_control's renderer without loading OpenGL; the first context
    made (a frame wanted) runs :func:`configure`.

    Both import their GL backend when first imported, as ``MUJOCO_GL`` says (dm_control's
    EGL backend initialises a display then); here they are imported with ``MUJOCO_GL``
    disabled, which is then restored, and their context classes replaced by stand-ins.
    Nothing is done once a backend is chosen or when ``MUJOCO_GL`` names another backend
    (e.g. ``glfw`` with a display).
    """
    if _chosen is not None:
        return
    backend = os.environ.get("MUJOCO_GL")
    if (backend or "").strip().lower() not in ("", *_PACKAGES):
        return
    os.environ["MUJOCO_GL"] = "disable"
    try:
        import mujoco  # noqa: F401

        with contextlib.suppress(ImportError):  # dm_control is optional here
            import dm_control._render  # noqa: F401
    finally:
        if backend is None:
            del os.environ["MUJOCO_GL"]
        else:
            os.environ["MUJOCO_GL"] = backend
    _set_mujoco_context(_FirstGLContext)
    dm_render = sys.modules.get("dm_control._render")
    if dm_render is not None:
        dm_render.Renderer = _first_dm_control_context


class _FirstGLContext:
    """MuJoCo's ``GLContext`` until a backend is chosen: making one runs :func:`configure`
    and returns the chosen backend's context (None when ``MUJOCO_GL`` disables GL)."""

    def __new__(cls, *args: Any, **kwargs: Any) -> Any:
        configure()
        from mujoco.rendering.classic import gl_context

        real = gl_context.GLContext
        if real is None:
            return None
        if real is _FirstGLContext:
            raise RuntimeError("no OpenGL backend was switched in for MuJoCo")
        if cls is not _FirstGLContext:  # a subclass (MuJoCo's Renderer adds a __del__)
            extra = {k: v for k, v in vars(cls).items() if k not in ("__dict__", "__weakref__")}
            real = type(cls.__name__, (real,), extra)
        return real(*args, **kwargs)


def _first_dm_control_context(*args: Any, **kwargs: Any) -> Any:
    """dm_control's ``_render.Renderer`` until a backend is chosen: runs :func:`configure`,
    then makes the chosen backend's context."""
    configure()
    from dm_control import _render

    if _render.Renderer is _first_dm_control_context:
        raise RuntimeError("no OpenGL backend was switched in for dm_control")
    return _render.Renderer(*args, **kwargs)


def _set_mujoco_context(cls: type | None) -> None:
    """Make ``cls`` the context class of MuJoCo's offscreen ``Renderer``."""
    import mujoco
    from mujoco.rendering.classic import gl_context

    gl_context.GLContext = cls
    mujoco.GLContext = cls


def _switch_loaded_mujoco(backend: str) -> None:
    """Point an already imported MuJoCo's offscreen ``Renderer`` (and dm_control's, when
    imported) at ``backend``'s context: always for EGL and OSMesa, for another backend only
    where :func:`defer` left a stand-in."""
    from mujoco.rendering.classic import gl_context

    standing_in = getattr(gl_context, "GLContext", None) is _FirstGLContext
    if backend == "egl":
        from mujoco.egl import GLContext

        _set_mujoco_context(GLContext)
    elif backend == "osmesa":
        from mujoco.osmesa import GLContext

        _set_mujoco_context(GLContext)
    elif standing_in and backend in _DISABLED:
        _set_mujoco_context(None)
    elif standing_in:
        from mujoco.glfw import GLContext

        _set_mujoco_context(GLContext)
    dm_render = sys.modules.get("dm_control._render")
    if dm_render is not None:
        _switch_dm_control(dm_render, backend)


def _switch_dm_control(dm_render: Any, backend: str) -> None:
    """Point dm_control's ``_render.Renderer`` at ``backend`` through dm_control's own
    importers, as its import with that ``MUJOCO_GL`` would have."""
    standing_in = dm_render.Renderer is _first_dm_control_context
    if not standing_in and (backend not in _PACKAGES or backend == dm_render.BACKEND):
        return
    for names, importer in dm_render._ALL_RENDERERS + dm_render._NO_RENDERER:
        if backend in names:
            dm_render.Renderer = importer()
            dm_render.BACKEND = names[0]
            dm_render.USING_GPU = names[0] in dm_render.constants.EGL + dm_render.constants.GLFW
            return
