"""A lab's own robot from a folder of files and no code (``robot: path/to/folder``): a small
robot built here, a head pan-tilt and one arm, loads, poses, follows the instructor with its
gaze and renders; a broken folder gets one InputError naming every missing piece."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest
from fk_check import assert_fk_agrees_with_mujoco, random_poses
from robot_folders import write_robot_folder

from rlfd_study.errors import InputError
from rlfd_study.render.gl import import_mujoco
from rlfd_study.robot.folder import build

mujoco = import_mujoco()

MJCF = """<mujoco model="panbot">
  <compiler angle="radian"/>
  <default><geom contype="0" conaffinity="0" rgba="0.8 0.8 0.8 1"/></default>
  <worldbody>
    <body name="base">
      <geom type="cylinder" size="0.12 0.2" pos="0 0 0.2"/>
      <body name="torso" pos="0 0 0.5">
        <geom type="box" size="0.08 0.12 0.1"/>
        <body name="neck" pos="0 0 0.15">
          <joint name="pan" axis="0 0 1" range="-1.5 1.5"/>
          <geom type="cylinder" size="0.02 0.03"/>
          <body name="head">
            <joint name="tilt" axis="0 1 0" range="-0.6 0.6"/>
            <geom type="sphere" size="0.07" pos="0 0 0.06"/>
            <site name="eyes" pos="0.06 0 0.06"/>
          </body>
        </body>
        <body name="shoulder" pos="0 0.15 0.05">
          <joint name="sh_pitch" axis="0 1 0" range="-2 2"/>
          <geom type="sphere" size="0.03"/>
          <body name="upper">
            <joint name="sh_roll" axis="0 0 1" range="-0.3 1.3"/>
            <geom type="capsule" size="0.02" fromto="0 0 0 0.15 0 0"/>
            <body name="elbow" pos="0.15 0 0">
              <joint name="el_yaw" axis="1 0 0" range="-2 2"/>
              <geom type="sphere" size="0.02"/>
              <body name="forearm">
                <joint name="el_roll" axis="0 0 1" range="-1.5 -0.03"/>
                <geom type="capsule" size="0.018" fromto="0 0 0 0.12 0 0"/>
                <body name="hand" pos="0.12 0 0"><geom type="sphere" size="0.025"/></body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""

ROBOT_YAML = """\
name: panbot
title: Panbot
mjcf: panbot.xml
correspondence: correspondence.yaml
root_body: base
gaze_site: eyes
joints:
  pan: [-1.5, 1.5, 3.0]
  tilt: [-0.6, 0.6, 3.0]
  sh_pitch: [-2.0, 2.0, 4.0]
  sh_roll: [-0.3, 1.3, 4.0]
  el_yaw: [-2.0, 2.0, 4.0]
  el_roll: [-1.5, -0.03, 4.0]
rest: {pan: 0.0, tilt: 0.0, sh_pitch: 1.4, sh_roll: 0.1, el_yaw: 0.0, el_roll: -0.3}
chains:
  head: [pan, tilt]
  left_arm: [sh_pitch, sh_roll, el_yaw, el_roll]
  right_arm: []
  trunk: []
envelope:
  - {}
  - {sh_pitch: -1.2}
groups:
  head: [pan, tilt]
  arm: [sh_pitch, sh_roll, el_yaw, el_roll]
fk_bodies:
  torso_pos: torso
  neck: neck
  l_shoulder: shoulder
  l_elbow: elbow
  l_wrist: hand
staging:
  platform_m: 0.0
"""

CORRESPONDENCE = """\
entries:
  - human: lhumerus
    parent: thorax
    joints: [sh_pitch, sh_roll, el_yaw]
    axes: yzx
    rest: [1, 0, 0]
    length: 0.15
  - human: lradius
    parent: lhumerus
    joints: [el_roll]
    axes: z
    rest: [1, 0, 0]
    length: 0.12
  - human: head
    parent: thorax
    joints: [pan, tilt]
    axes: zy
    rest: [0, 0, 1]
    length: 0.1
"""


def _folder(root: Path, mjcf: str = MJCF, robot: str = ROBOT_YAML, corr: str = CORRESPONDENCE) -> Path:
    return write_robot_folder(root, {"panbot.xml": mjcf, "robot.yaml": robot, "correspondence.yaml": corr})


def test_a_robot_folder_loads_and_its_fk_agrees_with_mujoco(tmp_path):
    robot = build(_folder(tmp_path))
    assert robot.joint_names == ("pan", "tilt", "sh_pitch", "sh_roll", "el_yaw", "el_roll")
    assert robot.arms["R"] == [] and robot.trunk == [] and robot.scene == robot.mjcf
    assert robot.fk_bodies["l_wrist"] == "hand" and robot.gaze_site == "eyes"
    assert_fk_agrees_with_mujoco(
        robot, mujoco.MjModel.from_xml_path(str(robot.mjcf)), random_poses(robot, 10, seed=2)
    )
    fk = robot.kinematics.fk(robot.rest_pose[None, :])
    assert np.isnan(fk.r_wrist).all()  # it has no right arm


@pytest.mark.parametrize("mode", ["A", "AI"])
def test_a_robot_folder_attends_imitates_and_renders(tmp_path, mode):
    from rlfd_study.data import DEMO_BVH
    from rlfd_study.engagement.modes import TrajectorySettings, robot_trajectory
    from rlfd_study.mocap.load import load_motion
    from rlfd_study.render import pipeline as P

    robot = build(_folder(tmp_path))
    motion = load_motion(DEMO_BVH).resample(30.0).clip_frames(0, 15)
    settings = TrajectorySettings(fps=30.0, tracked=["head", "lhand"], seed=1, robot=robot)
    traj = robot_trajectory(motion, mode, settings)
    assert ((robot.lower - 1e-9 <= traj.angles) & (traj.angles <= robot.upper + 1e-9)).all()
    assert np.ptp(traj.angles[:, robot.head], axis=0).max() > 0 or np.isfinite(traj.attention_point).any()
    info = P.render_clip(
        motion, traj, tmp_path / "clip.mp4", P.RenderSettings(width=64, height=48), P.Staging(robot=robot)
    )
    assert info.frames == motion.n_frames


def test_a_broken_robot_folder_names_every_missing_piece_in_one_error(tmp_path):
    robot_yaml = (
        ROBOT_YAML.replace("  tilt: [-0.6, 0.6, 3.0]\n", "  tilt: [-0.6, 0.6]\n")
        .replace("  head: [pan, tilt]\n", "")
        .replace("gaze_site: eyes", "gaze_site: eye")
    )
    corr = CORRESPONDENCE.replace("[el_roll]", "[el_rol]")
    folder = _folder(tmp_path, robot=robot_yaml, corr=corr)
    with pytest.raises(InputError) as err:
        build(folder)
    text = str(err.value)
    assert len(err.value.problems) >= 4
    assert all(str(folder) in p.message for p in err.value.problems)  # each names the folder
    assert "correspondence.yaml" in text and "joint 'el_rol' is not in the MJCF" in text
    assert "robot.yaml" in text and "joint 'tilt': a limit is missing" in text
    assert "no head chain for gaze" in text
    assert "no site 'eye'" in text


def test_a_study_names_a_robot_folder_relative_to_its_file(tmp_path):
    """``robot: ./panbot`` in a study YAML: validate reports the folder's problems (exit 2)."""
    from typer.testing import CliRunner

    from rlfd_study.cli import app

    smoke = Path(__file__).resolve().parents[1] / "configs" / "smoke.yaml"
    study = tmp_path / "study.yaml"
    text = smoke.read_text()
    study.write_text(textwrap.dedent(text).replace("name:", "robot: ./panbot\nname:", 1))
    _folder(tmp_path, corr=CORRESPONDENCE.replace("[el_roll]", "[el_rol]"))
    result = CliRunner().invoke(app, ["validate", str(study)])
    assert result.exit_code == 2, result.output
    assert "panbot" in result.output and "el_rol" in result.output and "correspondence.yaml" in result.output


@pytest.mark.parametrize("robot", ["nao", "./panbot"])
def test_trace_writes_the_robots_own_joint_columns(tmp_path, robot):
    """``robot: nao`` or a folder in the study YAML: ``trace`` writes that robot's joints."""
    import csv

    from typer.testing import CliRunner

    from rlfd_study.cli import app

    smoke = Path(__file__).resolve().parents[1] / "configs" / "smoke.yaml"
    study = tmp_path / "study.yaml"
    study.write_text(smoke.read_text().replace("name: smoke", f"name: smoke\nrobot: {robot}", 1))
    _folder(tmp_path)
    out = tmp_path / "trace.csv"
    result = CliRunner().invoke(
        app, ["trace", str(study), "--skill", "wave", "--mode", "AI", "--end", "0.5", "-o", str(out)]
    )
    assert result.exit_code == 0, result.output
    from rlfd_study.robot.registry import load_robot

    header = next(csv.reader(line for line in out.open() if not line.startswith("#")))  # the preset comment
    joints = load_robot("nao" if robot == "nao" else str(tmp_path / "panbot")).joint_names
    assert header[-len(joints) :] == list(joints) and len(joints) == (24 if robot == "nao" else 6)
