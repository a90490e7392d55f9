# Joint correspondence for Approximate imitation (paper Algorithm 2): instructor -> NAO.
#
# Head and both arms only. NAO is a biped whose hips move its legs, not its torso: an
# entry for a hip joint would swing a leg and lift a foot off the floor. So no entry drives
# the legs: they hold the stand pose of robot.yaml's rest and both soles stay flat on the
# floor (the table top, when staged). NAO's arm joints have Pepper's axes (shoulder pitch y,
# roll z, elbow yaw x, roll z, wrist yaw x) without Pepper's -9 degree elbow pre-rotation.
#
# Each entry reads the rotation of one human frame relative to another and turns it into
# the angles of a short chain of NAO joints.
#   human:   CMU ASF bone whose frame is read (BVH names are accepted through the alias
#            tables of rlfd_study/mocap/names.py when they are unambiguous)
#   parent:  the human frame it is measured against: a CMU bone, or "root_heading" (the
#            root's heading only, i.e. the pelvis yaw without its tilt). Every bone between
#            parent and human is folded in (lhumerus relative to thorax includes the clavicle).
#   joints:  NAO joints (NAOqi names) in chain order, proximal first
#   axes:    the rotation axis of each of those joints in NAO's joint frame (x roll,
#            y pitch, z yaw in NAOqi's naming; docs/ROBOTS.md)
#   rest:    direction of the robot link this chain moves, in the joint frame at NAO's
#            zero pose (arms point forward: +x; head and torso point up: +z)
#   length:  length of that robot link (m, docs/ROBOTS.md); used only
#            by the translation alignment, which moves frames but never changes an angle
#   sign:    optional per-joint factor (+1 / -1) applied after the Euler decomposition
#   hinge:   optional {bone, axis, sign}: fix the twist of the alignment so that NAO's
#            joint axis `axis` (times `sign`) lies on the hinge axis of human `bone` (its
#            flexion axis, taken from the clip). Used along the whole arm: NAO's ElbowRoll
#            flexes the left elbow with negative angles (sign -1), the right with positive.
#   invert:  optional; true when the robot joints move the *parent* relative to the child
#            (NAOqi's leg joints move the legs relative to the torso)
#
# The human rest pose is the skeleton with every local rotation identity (CMU T-pose);
# rotation alignment maps each robot rest link onto the human rest bone (see
# rlfd_study/engagement/imitation.py). Signs below are checked by tests/test_imitation.py.
entries:
  - human: lhumerus        # upper arm relative to the thorax (clavicle folded in)
    parent: thorax
    joints: [LShoulderPitch, LShoulderRoll, LElbowYaw]
    axes: yzx
    rest: [1, 0, 0]
    length: 0.105
    hinge: {bone: lradius, axis: z, sign: -1}
  - human: lradius         # elbow flexion relative to the upper arm
    parent: lhumerus
    joints: [LElbowRoll]
    axes: z
    rest: [1, 0, 0]
    length: 0.05595
    hinge: {bone: lradius, axis: z, sign: -1}
  - human: lwrist          # forearm twist
    parent: lradius
    joints: [LWristYaw]
    axes: x
    rest: [1, 0, 0]
    length: 0.05775
    hinge: {bone: lradius, axis: z, sign: -1}
  - human: rhumerus
    parent: thorax
    joints: [RShoulderPitch, RShoulderRoll, RElbowYaw]
    axes: yzx
    rest: [1, 0, 0]
    length: 0.105
    hinge: {bone: rradius, axis: z, sign: 1}
  - human: rradius
    parent: rhumerus
    joints: [RElbowRoll]
    axes: z
    rest: [1, 0, 0]
    length: 0.05595
    hinge: {bone: rradius, axis: z, sign: 1}
  - human: rwrist
    parent: rradius
    joints: [RWristYaw]
    axes: x
    rest: [1, 0, 0]
    length: 0.05775
    hinge: {bone: rradius, axis: z, sign: 1}
  - human: head            # neck chain relative to the thorax; NAO has no head roll
    parent: thorax
    joints: [HeadYaw, HeadPitch]
    axes: zy
    rest: [0, 0, 1]
    length: 0.1099
