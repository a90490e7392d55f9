"""Off-screen rendering of a study condition: scene, cameras, frames, H.264 video, sheets.

Importing this package chooses MuJoCo's GL backend (:mod:`rlfd_study.render.gl`) before
any module here imports ``mujoco``; a machine without GL only fails when it renders.
"""

from rlfd_study.render import gl as _gl

try:
    _gl.choose_backend()
except _gl.GLUnavailable:  # reported again, with the packages to install, on first render
    pass
