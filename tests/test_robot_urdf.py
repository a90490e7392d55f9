"""A robot folder whose robot.yaml names a URDF (``urdf: panbot.urdf``) instead of an MJCF:
MuJoCo converts it, the loader adds the gaze site and makes the geoms visual only, the MJCF
goes to a cache keyed by the URDF's sha256 (never into the folder); the robot loads, its FK
agrees with MuJoCo's, it is traced in AI mode and renders; a broken URDF folder gets one
InputError (exit 2) naming the folder, the file and what is wrong."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest
from fk_check import assert_fk_agrees_with_mujoco, random_poses
from robot_folders import write_robot_folder
from typer.testing import CliRunner

from rlfd_study.cli import app
from rlfd_study.errors import InputError
from rlfd_study.render.gl import import_mujoco
from rlfd_study.robot import urdf
from rlfd_study.robot.folder import build, folder_problems
from tests.test_robot_folder import CORRESPONDENCE, ROBOT_YAML

mujoco = import_mujoco()

SMOKE = Path(__file__).resolve().parents[1] / "configs" / "smoke.yaml"


def _inertial(mass: float = 0.2) -> str:
    return f'<inertial><mass value="{mass}"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial>'


def _revolute(name: str, parent: str, child: str, xyz: str, axis: str, lo: float, hi: float) -> str:
    return (
        f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}"/><axis xyz="{axis}"/>'
        f'<limit lower="{lo}" upper="{hi}" velocity="3.5" effort="5"/></joint>'
    )


#: the same robot as test_robot_folder's MJCF (a head pan-tilt and one arm), as a URDF of
#: primitives with material colours; some links without an <inertial>, the eyes a fixed link
URDF = f"""<?xml version="1.0"?>
<robot name="panbot">
  <material name="white"><color rgba="0.92 0.92 0.9 1"/></material>
  <material name="orange"><color rgba="0.95 0.45 0.1 1"/></material>
  <link name="base">
    <visual><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.12" length="0.4"/></geometry><material name="white"/></visual>
    <collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.12" length="0.4"/></geometry></collision>
  </link>
  <link name="torso">{_inertial(2.0)}
    <visual><geometry><box size="0.16 0.24 0.2"/></geometry><material name="white"/></visual>
  </link>
  <joint name="base_torso" type="fixed"><parent link="base"/><child link="torso"/><origin xyz="0 0 0.5"/></joint>
  <link name="neck"><visual><geometry><cylinder radius="0.02" length="0.06"/></geometry><material name="orange"/></visual></link>
  {_revolute("pan", "torso", "neck", "0 0 0.15", "0 0 1", -1.5, 1.5)}
  <link name="head">{_inertial()}
    <visual><origin xyz="0 0 0.06"/><geometry><sphere radius="0.07"/></geometry><material name="white"/></visual>
  </link>
  {_revolute("tilt", "neck", "head", "0 0 0", "0 1 0", -0.6, 0.6)}
  <link name="eyes"/>
  <joint name="head_eyes" type="fixed"><parent link="head"/><child link="eyes"/><origin xyz="0.06 0 0.06"/></joint>
  <link name="shoulder"><visual><geometry><sphere radius="0.03"/></geometry><material name="orange"/></visual></link>
  {_revolute("sh_pitch", "torso", "shoulder", "0 0.15 0.05", "0 1 0", -2, 2)}
  <link name="upper">
    <visual><origin xyz="0.075 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.02" length="0.15"/></geometry><material name="white"/></visual>
  </link>
  {_revolute("sh_roll", "shoulder", "upper", "0 0 0", "0 0 1", -0.3, 1.3)}
  <link name="elbow"><visual><geometry><sphere radius="0.02"/></geometry><material name="orange"/></visual></link>
  {_revolute("el_yaw", "upper", "elbow", "0.15 0 0", "1 0 0", -2, 2)}
  <link name="forearm">
    <visual><origin xyz="0.06 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.018" length="0.12"/></geometry><material name="white"/></visual>
  </link>
  {_revolute("el_roll", "elbow", "forearm", "0 0 0", "0 0 1", -1.5, -0.03)}
  <link name="hand"><visual><geometry><sphere radius="0.025"/></geometry><material name="white"/></visual></link>
  <joint name="wrist" type="fixed"><parent link="forearm"/><child link="hand"/><origin xyz="0.12 0 0"/></joint>
</robot>
"""

URDF_YAML = ROBOT_YAML.replace("mjcf: panbot.xml", "urdf: panbot.urdf")


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch) -> Path:
    """Each test converts into its own cache folder."""
    folder = tmp_path / "cache"
    monkeypatch.setenv("RLFD_CACHE_DIR", str(folder))
    return folder


def _folder(root: Path, text: str = URDF, robot: str = URDF_YAML, corr: str = CORRESPONDENCE) -> Path:
    return write_robot_folder(root, {"panbot.urdf": text, "robot.yaml": robot, "correspondence.yaml": corr})


def test_a_urdf_folder_converts_into_the_cache_and_its_fk_agrees_with_mujoco(tmp_path, cache):
    folder = _folder(tmp_path)
    robot = build(folder)
    # the converted MJCF lives in the cache under the URDF's sha256; the folder is untouched
    sha = hashlib.sha256((folder / "panbot.urdf").read_bytes()).hexdigest()
    assert robot.mjcf.parent == cache / "urdf" and robot.mjcf.name.startswith(sha)
    assert sorted(p.name for p in folder.iterdir()) == ["correspondence.yaml", "panbot.urdf", "robot.yaml"]
    assert robot.scene == robot.mjcf and robot.files[:2] == (folder / "panbot.urdf", folder / "robot.yaml")
    model = mujoco.MjModel.from_xml_path(str(robot.mjcf))
    # what a scene needs: visual geoms only (the base's collision twin dropped), the colours,
    # the gaze site on the head's pitch body, the velocity numerics
    assert model.ngeom == 9 and not model.geom_contype.any() and not model.geom_conaffinity.any()
    assert {tuple(np.round(c.astype(float), 2)) for c in model.geom_rgba} == {
        (0.92, 0.92, 0.9, 1.0),
        (0.95, 0.45, 0.1, 1.0),
    }
    assert model.site("eyes").bodyid[0] == model.body("head").id
    np.testing.assert_allclose(model.site("eyes").pos, [0.06, 0, 0.06], atol=1e-9)
    assert model.numeric("velocity/tilt").data[0] == 3.5
    np.testing.assert_allclose(model.jnt_range[model.joint("el_roll").id], [-1.5, -0.03])
    assert robot.fk_bodies["l_wrist"] == "hand" and robot.gaze_site == "eyes"
    assert_fk_agrees_with_mujoco(robot, model, random_poses(robot, 10, seed=3))
    # converted once: a second load reads the cached file
    mtime = robot.mjcf.stat().st_mtime_ns
    assert build(folder).mjcf == robot.mjcf and robot.mjcf.stat().st_mtime_ns == mtime


def test_a_urdf_folder_is_traced_in_ai_mode_and_renders(tmp_path):
    import csv

    from rlfd_study.data import DEMO_BVH
    from rlfd_study.engagement.modes import TrajectorySettings, robot_trajectory
    from rlfd_study.mocap.load import load_motion
    from rlfd_study.render import pipeline as P

    _folder(tmp_path)
    study = tmp_path / "study.yaml"
    study.write_text(SMOKE.read_text().replace("name: smoke", "name: smoke\nrobot: ./panbot", 1))
    out = tmp_path / "trace.csv"
    result = CliRunner().invoke(
        app,
        [
            "trace",
            str(study),
            "--skill",
            "wave",
            "--mode",
            "AI",
            "--delay",
            "0",
            "--end",
            "1",
            "-o",
            str(out),
        ],
    )
    assert result.exit_code == 0, result.output
    rows = list(csv.reader(line for line in out.open() if not line.startswith("#")))
    assert rows[0][-6:] == ["pan", "tilt", "sh_pitch", "sh_roll", "el_yaw", "el_roll"] and len(rows) > 10
    arm = np.array([[float(v) for v in r[-4:]] for r in rows[1:]])
    assert np.ptp(arm, axis=0).max() > 0.01  # the arm imitates the instructor

    robot = build(tmp_path / "panbot")
    motion = load_motion(DEMO_BVH).resample(30.0).clip_frames(0, 12)
    traj = robot_trajectory(
        motion, "AI", TrajectorySettings(fps=30.0, tracked=["head", "lhand"], seed=1, robot=robot)
    )
    info = P.render_clip(
        motion, traj, tmp_path / "clip.mp4", P.RenderSettings(width=64, height=48), P.Staging(robot=robot)
    )
    assert info.frames == motion.n_frames and (tmp_path / "clip.mp4").stat().st_size > 0


def test_a_urdf_folder_missing_a_joint_is_one_error_naming_folder_file_and_joint(tmp_path):
    """The joint table lists el_roll, which the URDF lacks: validate exits 2 and says so."""
    text = URDF.replace(_revolute("el_roll", "elbow", "forearm", "0 0 0", "0 0 1", -1.5, -0.03), "")
    text = text.replace('<parent link="forearm"/>', '<parent link="elbow"/>').replace(
        '<link name="forearm">', '<link name="forearm_unused">'
    )
    folder = _folder(tmp_path, text=text)
    study = tmp_path / "study.yaml"
    study.write_text(SMOKE.read_text().replace("name: smoke", "name: smoke\nrobot: ./panbot", 1))
    result = CliRunner().invoke(app, ["validate", str(study)])
    assert result.exit_code == 2, result.output
    out = " ".join(result.output.split())
    line = URDF_YAML[: URDF_YAML.index("  el_roll:")].count("\n") + 1
    assert f"{folder / 'robot.yaml'}:{line}" in out
    assert f"robot folder {folder}" in out
    assert "joint 'el_roll' of the joint table is not in the URDF 'panbot.urdf'" in out
    assert "Traceback" not in result.output


def test_a_urdf_mujoco_cannot_read_or_with_a_missing_mesh_says_so(tmp_path):
    # a joint whose parent link does not exist: MuJoCo's own message, at the URDF
    bad = URDF.replace('<parent link="upper"/>', '<parent link="uper"/>')
    folder = _folder(tmp_path, text=bad)
    problems = folder_problems(folder)
    assert len(problems) == 1 and problems[0].file == str(folder / "panbot.urdf")
    assert "MuJoCo cannot read the URDF" in problems[0].message and str(folder) in problems[0].message
    with pytest.raises(InputError, match="MuJoCo cannot read the URDF"):
        build(folder)
    # meshes: one missing (named with its link, line and where it was looked for), one found
    meshes = URDF.replace(
        '<sphere radius="0.07"/>', '<mesh filename="package://panbot_description/meshes/head.stl"/>'
    ).replace('<sphere radius="0.03"/>', '<mesh filename="meshes/shoulder.stl"/>')
    (tmp_path / "m").mkdir()
    folder = _folder(tmp_path / "m", text=meshes)
    (folder / "meshes").mkdir()
    (folder / "meshes" / "head.stl").write_text(
        "solid h\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.1 0 0\nvertex 0 0.1 0\n"
        "endloop\nendfacet\nendsolid h\n"
    )
    problems = urdf.urdf_problems(folder / "panbot.urdf")
    assert len(problems) == 1
    message, line = problems[0]
    assert message.startswith("link 'shoulder': mesh 'meshes/shoulder.stl' not found (looked for ")
    assert line == meshes[: meshes.index("meshes/shoulder.stl")].count("\n") + 1
    assert urdf.mesh_files(folder / "panbot.urdf") == [(folder / "meshes" / "head.stl").resolve()]


def test_robot_yaml_names_exactly_one_model(tmp_path):
    folder = _folder(
        tmp_path, robot=URDF_YAML.replace("urdf: panbot.urdf", "urdf: panbot.urdf\nmjcf: panbot.xml")
    )
    problems = folder_problems(folder)
    assert any("exactly one" in p.message for p in problems)


def test_the_inputs_hash_covers_the_urdf(tmp_path):
    from rlfd_study.study.config import load_study
    from rlfd_study.study.plan import _file_hashes

    folder = _folder(tmp_path)
    study = tmp_path / "study.yaml"
    study.write_text(SMOKE.read_text().replace("name: smoke", "name: smoke\nrobot: ./panbot", 1))
    cfg = load_study(study)
    before = _file_hashes(cfg, "wave")
    assert {"robot:panbot.urdf", "robot:robot.yaml"} <= set(before)
    (folder / "panbot.urdf").write_text(URDF.replace("0.92 0.92 0.9 1", "0.9 0.9 0.9 1"))
    assert _file_hashes(cfg, "wave")["robot:panbot.urdf"] != before["robot:panbot.urdf"]
