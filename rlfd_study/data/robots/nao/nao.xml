<mujoco model="nao">
  <!--
    SoftBank/Aldebaran NAO (NaoH25V50, qiBullet's nao.urdf, Apache-2.0), primitive geoms of our own
    (no SoftBank meshes). Joint origins, axes and ranges are those of the URDF (docs/ROBOTS.md);
    joints carry the NAOqi names, bodies the URDF link names. The root body base_footprint lies
    on the floor between the soles; the torso hangs from it at the height and forward tilt that
    the stand pose (HipPitch -0.45, KneePitch 0.7, AnklePitch
    -0.35, the rest of robot.yaml) needs to put both soles flat on the floor:
    the legs are joints like the others, but the default correspondence never moves them, so
    the feet stay on the floor. Max joint velocities (rad/s, URDF <limit velocity>) are the
    custom numerics "velocity/<joint>" at the end. Geoms are visual only (contype/conaffinity 0):
    playback is kinematic. Ranges are radians: a scene that embeds this model must also use
    <compiler angle="radian"/>.
  -->
  <compiler angle="radian" autolimits="true"/>

  <asset>
    <material name="shell" rgba="0.95 0.95 0.94 1" specular="0.25" shininess="0.5"/>
    <material name="joint_grey" rgba="0.55 0.57 0.60 1" specular="0.3" shininess="0.4"/>
    <material name="dark_grey" rgba="0.22 0.23 0.25 1" specular="0.3" shininess="0.5"/>
    <material name="accent" rgba="0.95 0.45 0.08 1" specular="0.3" shininess="0.5"/>
    <material name="visor" rgba="0.12 0.12 0.14 1" specular="0.7" shininess="0.9"/>
    <!-- The eye LEDs, lit (NAOqi's default blue-white): emissive discs. -->
    <material name="eye_led" rgba="0.35 0.75 1.0 1" emission="1" specular="0.5" shininess="0.9"/>
  </asset>

  <default>
    <default class="nao">
      <joint type="hinge" limited="true" damping="1" armature="0.02"/>
      <geom contype="0" conaffinity="0" group="2" density="400" material="shell"/>
      <site group="4" size="0.008"/>
      <default class="joint_cap">
        <geom material="joint_grey"/>
      </default>
      <default class="accent">
        <geom material="accent"/>
      </default>
      <default class="sole">
        <geom material="dark_grey"/>
      </default>
      <default class="eye">
        <geom type="cylinder" size="0.011 0.002" material="eye_led"/>
      </default>
      <default class="finger">
        <geom type="capsule" size="0.006" material="joint_grey"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base_footprint" childclass="nao">
      <body name="torso" pos="0.00948027 0 0.320284" quat="0.99875 0 0.0499792 0">
        <geom name="chest" type="ellipsoid" size="0.052 0.072 0.072" pos="0.0 0 0.045"/>
        <geom name="chest_plate" class="joint_cap" type="ellipsoid" size="0.012 0.045 0.04" pos="0.043 0 0.05"/>
        <geom name="chest_button" class="accent" type="cylinder" size="0.012 0.003" pos="0.0545 0 0.055" zaxis="1 0 0"/>
        <geom name="shoulder_yoke" type="capsule" size="0.03" fromto="-0.005 -0.07 0.095 -0.005 0.07 0.095"/>
        <geom name="waist" class="joint_cap" type="cylinder" size="0.05 0.018" pos="0 0 -0.03"/>
        <geom name="pelvis" type="box" size="0.045 0.075 0.025" pos="0 0 -0.07"/>
        <geom name="backpack" class="joint_cap" type="box" size="0.022 0.05 0.055" pos="-0.058 0 0.04"/>
        <body name="Neck" pos="0 0 0.1265">
          <joint name="HeadYaw" axis="0 0 1" range="-2.08567 2.08567"/>
          <geom name="neck" class="joint_cap" type="cylinder" size="0.02" fromto="0 0 -0.02 0 0 0.012"/>
          <body name="Head">
            <joint name="HeadPitch" axis="0 1 0" range="-0.671952 0.514872"/>
            <geom name="head" type="sphere" size="0.064" pos="-0.005 0 0.055"/>
            <geom name="face" class="sole" type="ellipsoid" size="0.03 0.05 0.036" pos="0.032 0 0.046"/>
            <geom name="eye_L" class="eye" pos="0.0575 0.026 0.048" zaxis="0.92 0.38 0.05"/>
            <geom name="eye_R" class="eye" pos="0.0575 -0.026 0.048" zaxis="0.92 -0.38 0.05"/>
            <geom name="ear_L" class="accent" type="cylinder" size="0.03 0.009" fromto="-0.008 0.058 0.052 -0.008 0.072 0.052"/>
            <geom name="ear_R" class="accent" type="cylinder" size="0.03 0.009" fromto="-0.008 -0.058 0.052 -0.008 -0.072 0.052"/>
            <geom name="head_top" class="joint_cap" type="ellipsoid" size="0.04 0.035 0.012" pos="-0.005 0 0.113"/>
            <!-- Gaze frame: the eye row, between the CameraTop (0.0636 m) and CameraBottom (0.0177 m)
                 frames of the URDF, 0.048 m above the HeadPitch axis; x = gaze. -->
            <site name="gaze" pos="0.05871 0 0.048"/>
            <site name="head_top" pos="0.001 0 0.1099"/>
          </body>
        </body>

          <body name="LShoulder" pos="0 0.098 0.1">
            <joint name="LShoulderPitch" axis="0 1 0" range="-2.08567 2.08567"/>
            <geom name="l_shoulder" class="accent" type="sphere" size="0.034"/>
            <body name="LBicep">
              <joint name="LShoulderRoll" axis="0 0 1" range="-0.314159 1.32645"/>
              <geom name="l_upper_arm" type="capsule" size="0.024" fromto="0.018 0.004 0 0.09 0.013 0"/>
              <body name="LElbow" pos="0.105 0.015 0">
                <joint name="LElbowYaw" axis="1 0 0" range="-2.08567 2.08567"/>
                <geom name="l_elbow" class="joint_cap" type="sphere" size="0.021"/>
                <body name="LForeArm">
                  <joint name="LElbowRoll" axis="0 0 1" range="-1.54462 -0.0349066"/>
                  <geom name="l_forearm" type="capsule" size="0.021" fromto="0.012 0 0 0.05 0 0"/>
                  <body name="l_wrist" pos="0.05595 0 0">
                    <joint name="LWristYaw" axis="1 0 0" range="-1.82387 1.82387"/>
                    <geom name="l_wrist_band" class="joint_cap" type="cylinder" size="0.021 0.006" zaxis="1 0 0" pos="0.004 0 0"/>
                    <geom name="l_palm" type="ellipsoid" size="0.04 0.024 0.019" pos="0.045 0 -0.006"/>
                        <geom name="l_finger_1" class="finger" fromto="0.085 0.011 -0.012 0.112 0.011 -0.02"/>
                        <geom name="l_finger_2" class="finger" fromto="0.085 -0.011 -0.012 0.112 -0.011 -0.02"/>
                    <geom name="l_thumb" class="finger" fromto="0.05 0.02 -0.022 0.075 0.016 -0.032"/>
                  </body>
                </body>
              </body>
            </body>
          </body>

          <body name="RShoulder" pos="0 -0.098 0.1">
            <joint name="RShoulderPitch" axis="0 1 0" range="-2.08567 2.08567"/>
            <geom name="r_shoulder" class="accent" type="sphere" size="0.034"/>
            <body name="RBicep">
              <joint name="RShoulderRoll" axis="0 0 1" range="-1.32645 0.314159"/>
              <geom name="r_upper_arm" type="capsule" size="0.024" fromto="0.018 -0.004 0 0.09 -0.013 0"/>
              <body name="RElbow" pos="0.105 -0.015 0">
                <joint name="RElbowYaw" axis="1 0 0" range="-2.08567 2.08567"/>
                <geom name="r_elbow" class="joint_cap" type="sphere" size="0.021"/>
                <body name="RForeArm">
                  <joint name="RElbowRoll" axis="0 0 1" range="0.0349066 1.54462"/>
                  <geom name="r_forearm" type="capsule" size="0.021" fromto="0.012 0 0 0.05 0 0"/>
                  <body name="r_wrist" pos="0.05595 0 0">
                    <joint name="RWristYaw" axis="1 0 0" range="-1.82387 1.82387"/>
                    <geom name="r_wrist_band" class="joint_cap" type="cylinder" size="0.021 0.006" zaxis="1 0 0" pos="0.004 0 0"/>
                    <geom name="r_palm" type="ellipsoid" size="0.04 0.024 0.019" pos="0.045 0 -0.006"/>
                        <geom name="r_finger_1" class="finger" fromto="0.085 0.011 -0.012 0.112 0.011 -0.02"/>
                        <geom name="r_finger_2" class="finger" fromto="0.085 -0.011 -0.012 0.112 -0.011 -0.02"/>
                    <geom name="r_thumb" class="finger" fromto="0.05 -0.02 -0.022 0.075 -0.016 -0.032"/>
                  </body>
                </body>
              </body>
            </body>
          </body>

          <body name="LPelvis" pos="0 0.05 -0.085">
            <joint name="LHipYawPitch" axis="0 0.707106 -0.707106" range="-1.14529 0.740718"/>
            <geom name="l_pelvis" class="joint_cap" type="cylinder" size="0.022 0.012" pos="0 0 0.008"/>
            <body name="LHip">
              <joint name="LHipRoll" axis="1 0 0" range="-0.379435 0.79046"/>
              <geom name="l_hip" class="joint_cap" type="sphere" size="0.028"/>
              <body name="LThigh">
                <joint name="LHipPitch" axis="0 1 0" range="-1.53589 0.48398"/>
                <geom name="l_thigh" type="capsule" size="0.032" fromto="0 0 -0.012 0 0 -0.088"/>
                <geom name="l_thigh_plate" class="accent" type="box" size="0.006 0.02 0.028" pos="0.03 0 -0.05"/>
                <body name="LTibia" pos="0 0 -0.1">
                  <joint name="LKneePitch" axis="0 1 0" range="-0.0923279 2.11255"/>
                  <geom name="l_knee" class="joint_cap" type="sphere" size="0.03"/>
                  <geom name="l_shin" type="capsule" size="0.029" fromto="0 0 -0.01 0 0 -0.09"/>
                  <geom name="l_knee_plate" class="accent" type="ellipsoid" size="0.008 0.022 0.02" pos="0.027 0 -0.012"/>
                  <body name="LAnklePitch" pos="0 0 -0.1029">
                    <joint name="LAnklePitch" axis="0 1 0" range="-1.18944 0.922581"/>
                    <geom name="l_ankle_pitch" class="joint_cap" type="cylinder" size="0.02 0.018" zaxis="0 1 0"/>
                    <body name="l_ankle">
                      <joint name="LAnkleRoll" axis="1 0 0" range="-0.397761 0.768992"/>
                      <geom name="l_ankle" class="joint_cap" type="sphere" size="0.024"/>
                      <geom name="l_foot" type="box" size="0.078 0.042 0.013" pos="0.024 0.004 -0.032"/>
                      <geom name="l_toe" type="cylinder" size="0.042 0.013" pos="0.102 0.004 -0.032"/>
                      <geom name="l_sole" class="sole" type="box" size="0.08 0.043 0.0025" pos="0.024 0.004 -0.04261"/>
                      <site name="l_sole" pos="0 0 -0.04511"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>

          <body name="RPelvis" pos="0 -0.05 -0.085">
            <joint name="RHipYawPitch" axis="0 0.707106 0.707106" range="-1.14529 0.740718"/>
            <geom name="r_pelvis" class="joint_cap" type="cylinder" size="0.022 0.012" pos="0 0 0.008"/>
            <body name="RHip">
              <joint name="RHipRoll" axis="1 0 0" range="-0.79046 0.379435"/>
              <geom name="r_hip" class="joint_cap" type="sphere" size="0.028"/>
              <body name="RThigh">
                <joint name="RHipPitch" axis="0 1 0" range="-1.53589 0.48398"/>
                <geom name="r_thigh" type="capsule" size="0.032" fromto="0 0 -0.012 0 0 -0.088"/>
                <geom name="r_thigh_plate" class="accent" type="box" size="0.006 0.02 0.028" pos="0.03 0 -0.05"/>
                <body name="RTibia" pos="0 0 -0.1">
                  <joint name="RKneePitch" axis="0 1 0" range="-0.0923279 2.11255"/>
                  <geom name="r_knee" class="joint_cap" type="sphere" size="0.03"/>
                  <geom name="r_shin" type="capsule" size="0.029" fromto="0 0 -0.01 0 0 -0.09"/>
                  <geom name="r_knee_plate" class="accent" type="ellipsoid" size="0.008 0.022 0.02" pos="0.027 0 -0.012"/>
                  <body name="RAnklePitch" pos="0 0 -0.1029">
                    <joint name="RAnklePitch" axis="0 1 0" range="-1.1863 0.932006"/>
                    <geom name="r_ankle_pitch" class="joint_cap" type="cylinder" size="0.02 0.018" zaxis="0 1 0"/>
                    <body name="r_ankle">
                      <joint name="RAnkleRoll" axis="1 0 0" range="-0.768992 0.397761"/>
                      <geom name="r_ankle" class="joint_cap" type="sphere" size="0.024"/>
                      <geom name="r_foot" type="box" size="0.078 0.042 0.013" pos="0.024 -0.004 -0.032"/>
                      <geom name="r_toe" type="cylinder" size="0.042 0.013" pos="0.102 -0.004 -0.032"/>
                      <geom name="r_sole" class="sole" type="box" size="0.08 0.043 0.0025" pos="0.024 -0.004 -0.04261"/>
                      <site name="r_sole" pos="0 0 -0.04511"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
      </body>
    </body>
  </worldbody>

  <!-- Max joint velocity (rad/s), URDF <limit velocity>; docs/ROBOTS.md. -->
  <custom>
    <numeric name="velocity/HeadYaw" data="8.26797"/>
    <numeric name="velocity/HeadPitch" data="7.19407"/>
    <numeric name="velocity/LShoulderPitch" data="8.26797"/>
    <numeric name="velocity/LShoulderRoll" data="7.19407"/>
    <numeric name="velocity/LElbowYaw" data="8.26797"/>
    <numeric name="velocity/LElbowRoll" data="7.19407"/>
    <numeric name="velocity/LWristYaw" data="24.6229"/>
    <numeric name="velocity/RShoulderPitch" data="8.26797"/>
    <numeric name="velocity/RShoulderRoll" data="7.19407"/>
    <numeric name="velocity/RElbowYaw" data="8.26797"/>
    <numeric name="velocity/RElbowRoll" data="7.19407"/>
    <numeric name="velocity/RWristYaw" data="24.6229"/>
    <numeric name="velocity/LHipYawPitch" data="4.16174"/>
    <numeric name="velocity/LHipRoll" data="4.16174"/>
    <numeric name="velocity/LHipPitch" data="6.40239"/>
    <numeric name="velocity/LKneePitch" data="6.40239"/>
    <numeric name="velocity/LAnklePitch" data="6.40239"/>
    <numeric name="velocity/LAnkleRoll" data="4.16174"/>
    <numeric name="velocity/RHipYawPitch" data="4.16174"/>
    <numeric name="velocity/RHipRoll" data="4.16174"/>
    <numeric name="velocity/RHipPitch" data="6.40239"/>
    <numeric name="velocity/RKneePitch" data="6.40239"/>
    <numeric name="velocity/RAnklePitch" data="6.40239"/>
    <numeric name="velocity/RAnkleRoll" data="4.16174"/>
  </custom>
</mujoco>
