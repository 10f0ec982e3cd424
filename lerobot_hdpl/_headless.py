"""Pick a headless MuJoCo rendering backend before anything imports mujoco.

MuJoCo reads MUJOCO_GL once, at its first import; setting it later has no effect. With no
display (a server, CI, a container) the default GLFW backend cannot open a context, so we
choose EGL (Mesa's software EGL works on machines without a GPU). A user's own setting wins.
"""

import os
import sys


def choose_mujoco_gl() -> None:
    if "MUJOCO_GL" in os.environ:
        return
    has_display = bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    if sys.platform.startswith("linux") and not has_display:
        os.environ["MUJOCO_GL"] = "egl"
        # PyOpenGL must agree with MuJoCo about the platform.
        os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
