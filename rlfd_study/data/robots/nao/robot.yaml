# NAO (SoftBank Robotics, NaoH25V50) for rlfd-study: what the code needs to know besides the MJCF.
# Read by rlfd_study/robot/description.py; the numbers are those of qiBullet's nao.urdf
# (Apache-2.0), as docs/ROBOTS.md describes. Its forward kinematics is read from nao.xml's
# frames (rlfd_study/robot/chain_kinematics.py): no NAO-specific code.
name: nao
title: NAO
mjcf: nao.xml                   # the robot alone; its root body lies on the floor between the soles, facing +x
scene: scene.xml                # the robot on a floor with a light and cameras (includes mjcf)
correspondence: correspondence.yaml   # human -> robot joints (Algorithm 2's input): head and arms only
root_body: base_footprint
gaze_site: gaze                 # site whose x-axis is the gaze direction (the eye row)

# The joints in array order: name: [lower rad, upper rad, max velocity rad/s]. The hands
# (LHand, RHand) are not angles and are not listed. The legs are listed (trace writes them)
# but no correspondence of the package drives them: they hold the stand pose.
joints:
  HeadYaw: [-2.08567, 2.08567, 8.26797]
  HeadPitch: [-0.671952, 0.514872, 7.19407]
  LShoulderPitch: [-2.08567, 2.08567, 8.26797]
  LShoulderRoll: [-0.314159, 1.32645, 7.19407]
  LElbowYaw: [-2.08567, 2.08567, 8.26797]
  LElbowRoll: [-1.54462, -0.0349066, 7.19407]
  LWristYaw: [-1.82387, 1.82387, 24.6229]
  RShoulderPitch: [-2.08567, 2.08567, 8.26797]
  RShoulderRoll: [-1.32645, 0.314159, 7.19407]
  RElbowYaw: [-2.08567, 2.08567, 8.26797]
  RElbowRoll: [0.0349066, 1.54462, 7.19407]
  RWristYaw: [-1.82387, 1.82387, 24.6229]
  LHipYawPitch: [-1.14529, 0.740718, 4.16174]
  LHipRoll: [-0.379435, 0.79046, 4.16174]
  LHipPitch: [-1.53589, 0.48398, 6.40239]
  LKneePitch: [-0.0923279, 2.11255, 6.40239]
  LAnklePitch: [-1.18944, 0.922581, 6.40239]
  LAnkleRoll: [-0.397761, 0.768992, 4.16174]
  RHipYawPitch: [-1.14529, 0.740718, 4.16174]
  RHipRoll: [-0.79046, 0.379435, 4.16174]
  RHipPitch: [-1.53589, 0.48398, 6.40239]
  RKneePitch: [-0.0923279, 2.11255, 6.40239]
  RAnklePitch: [-1.1863, 0.932006, 6.40239]
  RAnkleRoll: [-0.768992, 0.397761, 4.16174]

# The rest pose: the arms and head of ALRobotPosture "StandInit"; the legs in a stand pose
# with the soles flat on the floor (HipPitch + KneePitch + AnklePitch = -0.1 rad, the torso's
# forward tilt built into nao.xml). Keep the legs as they are: nao.xml puts the torso at the
# height where these leg angles set both soles on the floor.
rest:
  HeadYaw: 0.000
  HeadPitch: -0.170
  LShoulderPitch: 1.400
  LShoulderRoll: 0.300
  LElbowYaw: -1.390
  LElbowRoll: -1.010
  LWristYaw: 0.000
  RShoulderPitch: 1.400
  RShoulderRoll: -0.300
  RElbowYaw: 1.390
  RElbowRoll: 1.010
  RWristYaw: 0.000
  LHipYawPitch: 0.000
  LHipRoll: 0.000
  LHipPitch: -0.450
  LKneePitch: 0.700
  LAnklePitch: -0.350
  LAnkleRoll: 0.000
  RHipYawPitch: 0.000
  RHipRoll: 0.000
  RHipPitch: -0.450
  RKneePitch: 0.700
  RAnklePitch: -0.350
  RAnkleRoll: 0.000

# Joint roles the engagement code drives by meaning, not by name. NAO has no trunk joints
# (its hips move the legs): the trunk chain is empty, so the torso never leans.
chains:
  head: [HeadYaw, HeadPitch]                                          # yaw, pitch
  left_arm: [LShoulderPitch, LShoulderRoll, LElbowYaw, LElbowRoll]    # shoulder pitch, roll; elbow yaw, roll
  right_arm: [RShoulderPitch, RShoulderRoll, RElbowYaw, RElbowRoll]
  trunk: []

# The reach envelope the camera fit keeps in view: each pose is the rest pose with these
# joints changed (at rest, arms up, arms out sideways).
envelope:
  - {}
  - {LShoulderPitch: -1.5, RShoulderPitch: -1.5}
  - {LShoulderPitch: 0.0, RShoulderPitch: 0.0, LShoulderRoll: 1.3, RShoulderRoll: -1.3, LElbowRoll: -0.035, RElbowRoll: 0.035}

# How it is staged: a 0.58 m robot stands on a table (as labs show a NAO), so that its head
# and arms read at the instructor's scale. platform_m: the table top's height above the floor;
# downstage_m: how far nearer the audience (the camera's side) it stands off the instructor's
# line, turned to face the instructor: nearer the camera than the instructor, whose height sets
# the camera's distance, NAO's head is drawn larger (docs/ROBOTS.md, Staging).
staging:
  platform_m: 0.72
  downstage_m: 0.8

# The joint groups the QA report gives figures for (columns <group>_at_velocity_limit, ...).
groups:
  head: [HeadYaw, HeadPitch]
  larm: [LShoulderPitch, LShoulderRoll, LElbowYaw, LElbowRoll, LWristYaw]
  rarm: [RShoulderPitch, RShoulderRoll, RElbowYaw, RElbowRoll, RWristYaw]
  legs: [LHipYawPitch, LHipRoll, LHipPitch, LKneePitch, LAnklePitch, LAnkleRoll,
         RHipYawPitch, RHipRoll, RHipPitch, RKneePitch, RAnklePitch, RAnkleRoll]   # held: the stand pose

# The MJCF body at each point of the forward kinematics (rlfd_study.robot.model.BodyPoints):
# tests/test_robots.py checks the FK against MuJoCo's there; the chain kinematics reads its
# points from these bodies (head_top: a site).
fk_bodies:
  torso_pos: torso
  neck: Neck
  l_shoulder: LShoulder
  l_elbow: LElbow
  l_wrist: l_wrist
  r_shoulder: RShoulder
  r_elbow: RElbow
  r_wrist: r_wrist
