"""The one check that a robot's numpy FK agrees with MuJoCo's kinematics of its own MJCF."""

from __future__ import annotations

import mujoco
import numpy as np


def random_poses(robot, n: int, *, seed: int) -> np.ndarray:
    """``n`` poses drawn uniformly within the robot's joint ranges."""
    return np.random.default_rng(seed).uniform(robot.lower, robot.upper, size=(n, robot.n_joints))


def assert_fk_agrees_with_mujoco(robot, model, qs: np.ndarray) -> None:
    """At each pose of ``qs``: every ``fk_bodies`` point at its body, the gaze point at the gaze
    site, the gaze direction along the site's x axis (1e-6 m)."""
    data = mujoco.MjData(model)
    addr = robot.qpos_addresses(model)
    fk = robot.kinematics.fk(qs)
    for i, pose in enumerate(qs):
        data.qpos[addr] = pose
        mujoco.mj_kinematics(model, data)
        for point, body in robot.fk_bodies.items():
            np.testing.assert_allclose(getattr(fk, point)[i], data.body(body).xpos, atol=1e-6, err_msg=point)
        site = data.site(robot.gaze_site)
        np.testing.assert_allclose(fk.gaze[i], site.xpos, atol=1e-6)
        np.testing.assert_allclose(fk.gaze_dir[i], site.xmat.reshape(3, 3)[:, 0], atol=1e-6)
