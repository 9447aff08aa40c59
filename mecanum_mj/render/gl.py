"""Choice of the headless OpenGL backend for offscreen rendering, made when rendering is
first used.

Importing :mod:`mecanum_mj` (or this module) changes nothing in the process: no
environment variable is set and no GL library is loaded. The first renderer
(:class:`~mecanum_mj.render.FrameRenderer`) calls :func:`choice`, which decides once:

1. ``MUJOCO_GL`` when the user set it (respected, not probed);
2. else ``egl``: Mesa's EGL (software rasteriser on the CPU, or a GPU driver's EGL);
3. else ``osmesa``: Mesa's off-screen software renderer, as a fallback.

Each candidate is probed in-process through ``ctypes`` only (an EGL display is initialised
and released; an OSMesa context is created and destroyed), so the probe touches neither
PyOpenGL nor MuJoCo and costs a few milliseconds. When no backend works, the error says what
to install (:func:`require_backend`).

MuJoCo's Python package reads ``MUJOCO_GL`` once, when ``import mujoco`` first runs, and
``mujoco.Renderer`` creates its GL context from the class
``mujoco.rendering.classic.gl_context.GLContext`` chosen then (GLFW when the variable is
unset, which needs a display). So that rendering works whenever ``mujoco`` was imported,
:func:`headless_context` puts the chosen backend's class there while our renderer creates
its context, and puts the previous one back afterwards; other users of ``mujoco.Renderer``
keep what MuJoCo chose for them.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import dataclasses
import functools
import importlib
import importlib.util
import os
import sys
from collections.abc import Iterator
from types import ModuleType
from typing import Any

from analytic.core.errors import MecanumError

BACKENDS = ("egl", "osmesa")
"""Headless backends this project tries, in order of preference."""

INSTALL_HINT = (
    "install Mesa's EGL (Debian/Ubuntu: apt-get install libegl1 libgl1-mesa-dri; or a GPU "
    "driver that ships EGL) or Mesa's OSMesa (apt-get install libosmesa6), plus the Python "
    "package PyOpenGL, then set MUJOCO_GL=egl or MUJOCO_GL=osmesa"
)

_EGL_PLATFORM_DEVICE_EXT = 0x313F
_EGL_OPENGL_API = 0x30A2
_OSMESA_RGBA = 0x1908


class GLBackendError(MecanumError, RuntimeError):
    """No usable OpenGL backend for offscreen rendering; the message says what to install."""


@dataclasses.dataclass(frozen=True)
class BackendChoice:
    """The backend chosen for this process and why.

    Attributes:
      backend: The headless backend in use (``"egl"``, ``"osmesa"``, or what the user set
        in ``MUJOCO_GL``).
      user_set: True when ``MUJOCO_GL`` was set when rendering was first used.
      problems: Why each rejected candidate failed, ``{backend: reason}``.
    """

    backend: str
    user_set: bool
    problems: dict[str, str]

    @property
    def usable(self) -> bool:
        """Whether the chosen backend passed its probe (or was set by the user)."""
        return self.backend not in self.problems


def _load(names: tuple[str, ...]) -> ctypes.CDLL:
    errors = []
    for name in names:
        path = ctypes.util.find_library(name) if "." not in name else name
        if path is None:
            errors.append(f"{name}: not found")
            continue
        try:
            return ctypes.CDLL(path)
        except OSError as exc:
            errors.append(str(exc))
    raise OSError("; ".join(errors))


def _probe_egl() -> str | None:
    """Initialise an EGL display on the first device that accepts one; None on success.

    The display is left initialised: EGL keeps one display per device for the whole
    process, so terminating it here would break the contexts of renderers already open
    (or opened later on the same device); initialising it again is a no-op."""
    try:
        lib = _load(("libEGL.so.1", "EGL"))
    except OSError as exc:
        return f"libEGL could not be loaded ({exc})"
    lib.eglGetProcAddress.restype = ctypes.c_void_p
    lib.eglGetProcAddress.argtypes = [ctypes.c_char_p]
    query_ptr = lib.eglGetProcAddress(b"eglQueryDevicesEXT")
    display_ptr = lib.eglGetProcAddress(b"eglGetPlatformDisplayEXT")
    if not query_ptr or not display_ptr:
        return "libEGL lacks the EGL_EXT_device_enumeration / platform_device extensions"
    query_devices = ctypes.CFUNCTYPE(
        ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p),
        ctypes.POINTER(ctypes.c_int))(query_ptr)
    get_display = ctypes.CFUNCTYPE(
        ctypes.c_void_p, ctypes.c_uint, ctypes.c_void_p, ctypes.c_void_p)(display_ptr)
    lib.eglInitialize.restype = ctypes.c_uint
    lib.eglInitialize.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    lib.eglBindAPI.restype = ctypes.c_uint
    lib.eglBindAPI.argtypes = [ctypes.c_uint]
    devices = (ctypes.c_void_p * 16)()
    count = ctypes.c_int(0)
    if not query_devices(16, devices, ctypes.byref(count)) or count.value < 1:
        return "EGL found no device"
    for k in range(count.value):
        display = get_display(_EGL_PLATFORM_DEVICE_EXT, devices[k], None)
        if display and lib.eglInitialize(display, None, None):
            if lib.eglBindAPI(_EGL_OPENGL_API):
                return None
    return f"none of {count.value} EGL devices could be initialised for desktop OpenGL"


def _probe_osmesa() -> str | None:
    """Create and destroy an OSMesa context; None on success."""
    try:
        lib = _load(("libOSMesa.so.8", "OSMesa"))
    except OSError as exc:
        return f"libOSMesa could not be loaded ({exc})"
    lib.OSMesaCreateContextExt.restype = ctypes.c_void_p
    lib.OSMesaCreateContextExt.argtypes = [ctypes.c_uint, ctypes.c_int, ctypes.c_int,
                                           ctypes.c_int, ctypes.c_void_p]
    lib.OSMesaDestroyContext.argtypes = [ctypes.c_void_p]
    context = lib.OSMesaCreateContextExt(_OSMESA_RGBA, 24, 8, 0, None)
    if not context:
        return "OSMesaCreateContextExt returned no context"
    lib.OSMesaDestroyContext(context)
    return None


_PROBES = {"egl": _probe_egl, "osmesa": _probe_osmesa}

_OPENED = False
"""Whether this process has initialised a GL display or context through this module."""


def opened() -> bool:
    """Whether this process has initialised a GL display or context: through this module (a
    probe, a renderer) or through MuJoCo's EGL backend directly. Loading a GL library alone
    does not count (``import mujoco`` does that under ``MUJOCO_GL=egl``)."""
    egl = sys.modules.get("mujoco.egl")
    return _OPENED or getattr(egl, "EGL_DISPLAY", None) is not None


def probe(backend: str) -> str | None:
    """Probe one backend in this process without loading PyOpenGL or MuJoCo.

    Args:
      backend: ``"egl"`` or ``"osmesa"``.

    Returns:
      None when the backend's library initialises, else the reason it does not.
    """
    if backend not in _PROBES:
        from analytic.core.errors import ParameterError

        raise ParameterError("backend", backend, f"must be one of {BACKENDS}")
    if importlib.util.find_spec("OpenGL") is None:
        return "the Python package PyOpenGL is not installed"
    global _OPENED
    _OPENED = True
    try:
        return _PROBES[backend]()
    except (OSError, AttributeError, ValueError) as exc:
        return f"{type(exc).__name__}: {exc}"


def choice() -> BackendChoice:
    """The backend for this process: decided on the first call (see the module docstring)."""
    return _choose()


@functools.cache
def _choose() -> BackendChoice:
    user = os.environ.get("MUJOCO_GL", "").strip().lower()
    if user:
        return BackendChoice(backend=user, user_set=True, problems={})
    problems: dict[str, str] = {}
    chosen = BACKENDS[0]
    for backend in BACKENDS:
        reason = probe(backend)
        if reason is None:
            chosen = backend
            break
        problems[backend] = reason
    return BackendChoice(backend=chosen, user_set=False, problems=problems)


def require_backend() -> str:
    """The headless backend to render with, or :class:`GLBackendError` saying how to get one.

    Raises:
      GLBackendError: when every candidate failed its probe.
    """
    chosen = choice()
    if not chosen.user_set and len(chosen.problems) == len(BACKENDS):
        details = "; ".join(f"{name}: {why}" for name, why in chosen.problems.items())
        raise GLBackendError(f"no OpenGL backend for offscreen rendering ({details}); "
                             f"{INSTALL_HINT}")
    return chosen.backend


def _context_module() -> ModuleType:
    """The module whose ``GLContext`` ``mujoco.Renderer`` instantiates."""
    import mujoco

    module = sys.modules[mujoco.Renderer.__module__]
    return getattr(module, "gl_context", module)


def _context_class(backend: str) -> Any:
    """MuJoCo's GL context class of a headless backend, or None for any other backend."""
    if backend not in BACKENDS:
        return None
    try:
        return importlib.import_module(f"mujoco.{backend}").GLContext
    except (ImportError, AttributeError, OSError, RuntimeError) as exc:
        raise GLBackendError(f"MuJoCo's {backend!r} GL backend could not be loaded ({exc}); "
                             f"{INSTALL_HINT}") from exc


def loaded_backend() -> str:
    """Name of the GL backend our renderers create contexts with: egl, osmesa, glfw, cgl,
    or missing."""
    wanted = _context_class(choice().backend)
    context = wanted if wanted is not None else getattr(_context_module(), "GLContext", None)
    module = getattr(context, "__module__", "") or ""
    for name in ("egl", "osmesa", "glfw", "cgl"):
        if module.startswith(f"mujoco.{name}"):
            return name
    return "missing"


@contextlib.contextmanager
def headless_context() -> Iterator[str]:
    """While active, ``mujoco.Renderer`` creates its GL context with the chosen backend;
    yields the backend's name.

    Raises:
      GLBackendError: no usable backend, or the chosen one is not headless and there is no
        display (says what to set or install).
    """
    global _OPENED
    backend = require_backend()
    _OPENED = True
    module: Any = _context_module()
    previous = getattr(module, "GLContext", None)
    wanted = _context_class(backend)
    if wanted is None:
        loaded = loaded_backend()
        if loaded == "missing" or (loaded == "glfw" and not os.environ.get("DISPLAY")):
            raise GLBackendError(
                f"MuJoCo loaded the {loaded!r} GL backend (MUJOCO_GL={backend!r}), which "
                "cannot render headless. Set MUJOCO_GL=egl (or osmesa), or leave it unset; "
                f"if neither backend is present, {INSTALL_HINT}")
        yield loaded
        return
    module.GLContext = wanted
    try:
        yield backend
    finally:
        module.GLContext = previous
