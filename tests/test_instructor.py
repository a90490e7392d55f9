"""The MJCF instructor: MuJoCo FK of the generated model equals the numpy FK."""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from rlfd_study.mocap.load import load_motion  # noqa: E402
from rlfd_study.render.instructor import body_order, instructor_qpos, instructor_xml  # noqa: E402


def _mujoco_positions(motion, frames, prefix="instructor/"):
    x = instructor_xml(motion.skeleton, prefix=prefix)
    model = mujoco.MjModel.from_xml_string(x.standalone())
    data = mujoco.MjData(model)
    qpos = instructor_qpos(motion)
    assert qpos.shape == (motion.n_frames, model.nq)
    out = np.empty((len(frames), motion.skeleton.n_nodes, 3))
    for i, t in enumerate(frames):
        data.qpos[:] = qpos[t]
        mujoco.mj_kinematics(model, data)
        for j, name in enumerate(motion.skeleton.names):
            obj = data.site(prefix + name) if j in motion.skeleton.end_sites else data.body(prefix + name)
            out[i, j] = obj.xpos
    return out, model, data


@pytest.mark.parametrize("clip", [("13_17.amc", "13.asf"), ("126_10.bvh", None), ("124_01.amc", "124.asf")])
def test_mujoco_fk_equals_numpy_fk_on_cmu(cmu_dir, clip):
    motion = load_motion(cmu_dir / clip[0], None if clip[1] is None else cmu_dir / clip[1]).clip_frames(
        0, 400
    )
    frames = [0, 137, 399]
    got, _, _ = _mujoco_positions(motion, frames)
    want, _ = motion.forward_kinematics()
    np.testing.assert_allclose(got, want[frames], atol=1e-6)


def test_demo_fk_and_standalone_loads_without_warnings(repo):
    motion = load_motion(repo / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh")
    frames = [0, 100, 170]
    got, model, data = _mujoco_positions(motion, frames, prefix="")
    want, _ = motion.forward_kinematics()
    np.testing.assert_allclose(got, want[frames], atol=1e-6)
    data.qpos[:] = instructor_qpos(motion)[0]
    for _ in range(3):
        mujoco.mj_step(model, data)
    assert all(w.number == 0 for w in data.warning)
    assert model.ngeom > 20 and model.nmat >= 5


def test_model_structure(repo):
    motion = load_motion(repo / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh")
    x = instructor_xml(motion.skeleton)
    sk = motion.skeleton
    model = mujoco.MjModel.from_xml_string(x.standalone())
    bodies = [sk.names[j] for j in body_order(sk)]
    assert [model.body(i).name for i in range(1, model.nbody)] == ["instructor/" + n for n in bodies]
    assert model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    assert all(model.jnt_type[1:] == mujoco.mjtJoint.mjJNT_BALL)
    assert model.nsite == len(sk.end_sites)
    assert "instructor/skin" in x.assets and "<body" in x.body and "floor" not in x.body
    assert "floor" not in x.standalone(stage=False)
    # zero-length bones get no capsule: every capsule is longer than 1 cm
    caps = model.geom_type == mujoco.mjtGeom.mjGEOM_CAPSULE
    assert (model.geom_size[caps, 1] > 0.005).all()


def test_instructor_faces_plus_x_at_origin(repo):
    motion = load_motion(repo / "rlfd_study" / "data" / "mocap" / "demo_wave.bvh")
    got, model, data = _mujoco_positions(motion, [0])
    sk = motion.skeleton
    toes = got[0, sk.point_index("ltoes")]
    ankle = got[0, sk.point_index("ltibia")]
    root = got[0, 0]
    assert np.allclose(root[:2], 0.0)
    assert toes[0] > ankle[0] + 0.05  # feet point to +x
    assert got[0, sk.point_index("lhand"), 1] > 0.1  # left hand at +y
