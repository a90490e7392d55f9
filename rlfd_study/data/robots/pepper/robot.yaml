# Pepper (SoftBank Robotics) for rlfd-study: what the code needs to know besides the MJCF.
# Read by rlfd_study/robot/description.py; the numbers are SoftBank's URDF
# (ros-naoqi/pepper_robot) as tabulated in docs/pepper_kinematics.md.
name: pepper
title: Pepper
mjcf: pepper.xml                # the robot alone; its root body stands on the floor facing +x
scene: scene.xml                # the robot on a floor with a light and cameras (includes mjcf)
correspondence: correspondence.yaml   # human -> robot joints (Algorithm 2's input)
root_body: base_footprint
gaze_site: gaze                 # site whose x-axis is the gaze direction

# The actuated joints in array order (every joint-angle array of the package):
# name: [lower rad, upper rad, max velocity rad/s]. The hands are not angles and are not listed.
joints:
  HeadYaw: [-2.0857, 2.0857, 7.34]
  HeadPitch: [-0.7069, 0.6370, 9.23]
  LShoulderPitch: [-2.0857, 2.0857, 7.34]
  LShoulderRoll: [0.0087, 1.5621, 9.23]
  LElbowYaw: [-2.0857, 2.0857, 7.34]
  LElbowRoll: [-1.5621, -0.0087, 9.23]
  LWristYaw: [-1.8239, 1.8239, 17.38]
  RShoulderPitch: [-2.0857, 2.0857, 7.34]
  RShoulderRoll: [-1.5621, -0.0087, 9.23]
  RElbowYaw: [-2.0857, 2.0857, 7.34]
  RElbowRoll: [0.0087, 1.5621, 9.23]
  RWristYaw: [-1.8239, 1.8239, 17.38]
  HipRoll: [-0.5149, 0.5149, 2.27]
  HipPitch: [-1.0385, 1.0385, 2.93]
  KneePitch: [-0.5149, 0.5149, 2.93]

# The rest pose: ALRobotPosture "StandInit" (qiBullet's recorded values), arms hanging.
rest:
  HeadYaw: -0.008
  HeadPitch: -0.212
  LShoulderPitch: 1.580
  LShoulderRoll: 0.117
  LElbowYaw: -1.218
  LElbowRoll: -0.518
  LWristYaw: -0.031
  RShoulderPitch: 1.580
  RShoulderRoll: -0.115
  RElbowYaw: 1.226
  RElbowRoll: 0.518
  RWristYaw: 0.028
  HipRoll: -0.005
  HipPitch: -0.026
  KneePitch: 0.000

# Joint roles the engagement code drives by meaning, not by name.
chains:
  head: [HeadYaw, HeadPitch]                                          # yaw, pitch
  left_arm: [LShoulderPitch, LShoulderRoll, LElbowYaw, LElbowRoll]    # shoulder pitch, roll; elbow yaw, roll
  right_arm: [RShoulderPitch, RShoulderRoll, RElbowYaw, RElbowRoll]
  trunk: [HipPitch, HipRoll]                                          # pitch (+ leans back), roll (+ tilts left)

# The reach envelope the camera fit keeps in view: each pose is the rest pose with these
# joints changed (at rest, arms forward-up, arms out sideways).
envelope:
  - {}
  - {LShoulderPitch: -1.2, RShoulderPitch: -1.2}
  - {LShoulderPitch: 0.0, RShoulderPitch: 0.0, LShoulderRoll: 1.3, RShoulderRoll: -1.3}

# The joint groups the QA report gives figures for (columns <group>_at_velocity_limit, ...).
groups:
  head: [HeadYaw, HeadPitch]
  larm: [LShoulderPitch, LShoulderRoll, LElbowYaw, LElbowRoll, LWristYaw]
  rarm: [RShoulderPitch, RShoulderRoll, RElbowYaw, RElbowRoll, RWristYaw]
  trunk: [HipRoll, HipPitch, KneePitch]   # the imitated torso lean

# The MJCF body at each point of the forward kinematics (rlfd_study.robot.model.BodyPoints):
# tests/test_robots.py checks the FK against MuJoCo's there.
fk_bodies:
  torso_pos: torso
  neck: Neck
  l_shoulder: LShoulder
  l_elbow: LElbow
  l_wrist: l_wrist
  r_shoulder: RShoulder
  r_elbow: RElbow
  r_wrist: r_wrist
