"""Choose MuJoCo's off-screen GL backend once, before anything imports ``mujoco``.

MuJoCo binds its GL context class when ``mujoco`` is first imported, from ``MUJOCO_GL``.
So this module decides first: a value the user set is respected; otherwise EGL (Mesa's
llvmpipe on CPU-only machines, NVIDIA's EGL on GPU servers, no display needed) when an
EGL device display can be initialised, else OSMesa, else :class:`GLUnavailable` naming
the Debian/Ubuntu packages to install. Every render module calls :func:`import_mujoco`
instead of ``import mujoco``.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys
from types import ModuleType
from typing import Any

from rlfd_study.errors import InputError

EGL_PACKAGES = "libegl1 libgl1-mesa-dri libegl-mesa0"
OSMESA_PACKAGES = "libosmesa6"
_INSTALL_HINT = (
    f"install EGL (sudo apt-get install {EGL_PACKAGES}) or OSMesa "
    f"(sudo apt-get install {OSMESA_PACKAGES}), or set MUJOCO_GL to a backend that works here"
)

_chosen: str | None = None


class GLUnavailable(InputError):
    """No off-screen OpenGL works on this machine (reported like bad input: exit code 2)."""


def _egl_works() -> bool:
    """True when an EGL *device* display initialises (what mujoco.egl needs, headless)."""
    name = ctypes.util.find_library("EGL") or "libEGL.so.1"
    try:
        egl = ctypes.CDLL(name)
    except OSError:
        return False
    egl.eglGetProcAddress.restype = ctypes.c_void_p
    egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
    query_addr = egl.eglGetProcAddress(b"eglQueryDevicesEXT")
    display_addr = egl.eglGetProcAddress(b"eglGetPlatformDisplayEXT")
    if not query_addr or not display_addr:
        return False
    query = ctypes.CFUNCTYPE(
        ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p), ctypes.POINTER(ctypes.c_int)
    )(query_addr)
    get_display = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_uint, ctypes.c_void_p, ctypes.c_void_p)(
        display_addr
    )
    egl.eglInitialize.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    egl.eglTerminate.argtypes = [ctypes.c_void_p]
    devices = (ctypes.c_void_p * 16)()
    count = ctypes.c_int()
    if not query(16, devices, ctypes.byref(count)):
        return False
    for i in range(count.value):
        display = get_display(0x313F, devices[i], None)  # EGL_PLATFORM_DEVICE_EXT
        if display and egl.eglInitialize(display, None, None):
            egl.eglTerminate(display)
            return True
    return False


def _osmesa_works() -> bool:
    name = ctypes.util.find_library("OSMesa") or "libOSMesa.so.8"
    try:
        ctypes.CDLL(name)
    except OSError:
        return False
    return True


def choose_backend() -> str:
    """Set ``MUJOCO_GL`` (and ``PYOPENGL_PLATFORM``) once; returns the backend name.

    Raises :class:`GLUnavailable` when neither EGL nor OSMesa can be loaded.
    """
    global _chosen
    if _chosen is not None:
        return _chosen
    user = os.environ.get("MUJOCO_GL", "").strip().lower()
    if user:
        _chosen = user
    elif "mujoco" in sys.modules:
        # Too late to choose: mujoco already bound its context (GLFW without MUJOCO_GL).
        _chosen = "glfw"
    elif _egl_works():
        _chosen = "egl"
    elif _osmesa_works():
        _chosen = "osmesa"
    else:
        raise GLUnavailable(
            f"no off-screen OpenGL works on this machine (tried EGL, then OSMesa): {_INSTALL_HINT}"
        )
    os.environ["MUJOCO_GL"] = _chosen
    if _chosen in ("egl", "osmesa"):
        os.environ.setdefault("PYOPENGL_PLATFORM", _chosen)
    return _chosen


def import_mujoco() -> ModuleType:
    """``mujoco``, imported after the backend has been chosen."""
    choose_backend()
    import mujoco

    return mujoco


def make_renderer(model: Any, width: int, height: int, max_geom: int = 10000) -> Any:
    """A ``mujoco.Renderer`` of ``width`` x ``height``, or one clear error saying why not."""
    mujoco = import_mujoco()
    off_w, off_h = model.vis.global_.offwidth, model.vis.global_.offheight
    if width > off_w or height > off_h:
        raise InputError(
            f"{width}x{height} is larger than the model's off-screen framebuffer {off_w}x{off_h} "
            "(<visual><global offwidth offheight>); build the scene with this size",
            field="size",
        )
    try:
        return mujoco.Renderer(model, height=height, width=width, max_geom=max_geom)
    except Exception as exc:  # any GL failure becomes one clear message
        backend = os.environ.get("MUJOCO_GL", "glfw (MUJOCO_GL unset when mujoco was imported)")
        raise GLUnavailable(
            f"cannot create an off-screen OpenGL context with MUJOCO_GL={backend}: {exc}. {_INSTALL_HINT}"
        ) from None
