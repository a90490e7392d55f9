<mujoco model="pepper">
  <!--
    SoftBank/Aldebaran Pepper (NAOqi 2.5, URDF "JulietteY20MP"), primitive geoms.
    Kinematics from docs/pepper_kinematics.md (joint table): joint origins, axes and
    ranges of SoftBank's URDF, re-rooted at base_footprint on the floor like qiBullet. Body
    frames are the URDF link frames (torso origin 0.820 m above the floor). The leg joints
    are declared at their axes (joint pos) with axes -y / -y / -x, so that the angles keep the
    NAOqi sign: +HipPitch / +KneePitch lean the torso back, +HipRoll tilts it to the left.
    Joints carry the NAOqi names, bodies the URDF link names. Max joint velocities (rad/s,
    URDF <limit velocity>) are the custom numerics "velocity/<joint>" at the end.
    Geoms are visual only (contype/conaffinity 0): playback is kinematic. Ranges are radians:
    a scene that embeds this model must also use <compiler angle="radian"/>.
  -->
  <compiler angle="radian" autolimits="true"/>

  <asset>
    <material name="shell" rgba="0.94 0.94 0.93 1" specular="0.15" shininess="0.3"/>
    <material name="joint_grey" rgba="0.72 0.73 0.75 1" specular="0.3" shininess="0.4"/>
    <material name="base_grey" rgba="0.22 0.23 0.25 1" specular="0.2" shininess="0.3"/>
    <material name="black" rgba="0.03 0.03 0.04 1" specular="0.6" shininess="0.8"/>
    <!-- A switched-on screen: dark grey glass that glows a little (emission), not a black slab. -->
    <material name="screen" rgba="0.20 0.22 0.25 1" emission="0.55" specular="0.5" shininess="0.9"/>
    <material name="bezel" rgba="0.06 0.06 0.07 1" specular="0.3" shininess="0.5"/>
    <!-- The lower-leg skirt: a frustum from the base (r 0.225, 0.11 m up) to the knee (r 0.095). -->
    <mesh name="skirt" vertex="
      0.2250 0.0000 -0.224  0.2140 0.0695 -0.224  0.1820 0.1323 -0.224  0.1323 0.1820 -0.224
      0.0695 0.2140 -0.224  0.0000 0.2250 -0.224  -0.0695 0.2140 -0.224  -0.1323 0.1820 -0.224
      -0.1820 0.1323 -0.224  -0.2140 0.0695 -0.224  -0.2250 0.0000 -0.224  -0.2140 -0.0695 -0.224
      -0.1820 -0.1323 -0.224  -0.1323 -0.1820 -0.224  -0.0695 -0.2140 -0.224  0.0000 -0.2250 -0.224
      0.0695 -0.2140 -0.224  0.1323 -0.1820 -0.224  0.1820 -0.1323 -0.224  0.2140 -0.0695 -0.224
      0.0950 0.0000 0.000  0.0904 0.0294 0.000  0.0769 0.0558 0.000  0.0558 0.0769 0.000
      0.0294 0.0904 0.000  0.0000 0.0950 0.000  -0.0294 0.0904 0.000  -0.0558 0.0769 0.000
      -0.0769 0.0558 0.000  -0.0904 0.0294 0.000  -0.0950 0.0000 0.000  -0.0904 -0.0294 0.000
      -0.0769 -0.0558 0.000  -0.0558 -0.0769 0.000  -0.0294 -0.0904 0.000  0.0000 -0.0950 0.000
      0.0294 -0.0904 0.000  0.0558 -0.0769 0.000  0.0769 -0.0558 0.000  0.0904 -0.0294 0.000"/>
  </asset>

  <default>
    <default class="pepper">
      <joint type="hinge" limited="true" damping="2" armature="0.05"/>
      <geom contype="0" conaffinity="0" group="2" density="400" material="shell"/>
      <site group="4" size="0.01"/>
      <default class="leg">
        <joint damping="20" armature="0.5"/>
      </default>
      <default class="wheel">
        <geom type="cylinder" size="0.07" material="black"/>
      </default>
      <default class="eye">
        <geom type="ellipsoid" size="0.017 0.017 0.004" material="black"/>
      </default>
      <default class="finger">
        <geom type="capsule" size="0.0065" material="joint_grey"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base_footprint" childclass="pepper">
      <body name="Tibia" pos="0 0 0.334">
        <!-- Wheeled base (dark grey), 0.025 to 0.11 m above the floor; three omniwheels at 0.07 m. -->
        <geom name="base" type="cylinder" size="0.245 0.0425" pos="0 0 -0.2665" material="base_grey"/>
        <geom name="wheel_FL" class="wheel" fromto="0.0805 0.1374 -0.264 0.0995 0.1726 -0.264"/>
        <geom name="wheel_FR" class="wheel" fromto="0.0805 -0.1374 -0.264 0.0995 -0.1726 -0.264"/>
        <geom name="wheel_B" class="wheel" fromto="-0.15 0 -0.264 -0.19 0 -0.264"/>
        <geom name="skirt" type="mesh" mesh="skirt"/>
        <geom name="knee" type="sphere" size="0.095" material="joint_grey"/>
        <body name="Pelvis" pos="0 0 0.268">
          <joint name="KneePitch" class="leg" pos="0 0 -0.268" axis="0 -1 0" range="-0.5149 0.5149"/>
          <geom name="thigh" type="capsule" size="0.09" fromto="0 0 -0.268 0 0 0"/>
          <body name="Hip" pos="0 0 0.079">
            <joint name="HipPitch" class="leg" pos="0 0 -0.079" axis="0 -1 0" range="-1.0385 1.0385"/>
            <geom name="hip" type="sphere" size="0.1" pos="0 0 -0.04" material="joint_grey"/>
            <body name="torso" pos="-0.00002 0 0.139">
              <joint name="HipRoll" class="leg" pos="0.00002 0 -0.139" axis="-1 0 0" range="-0.5149 0.5149"/>
              <geom name="waist" type="capsule" size="0.09" fromto="0 0 -0.12 -0.01 0 -0.02"/>
              <geom name="chest" type="ellipsoid" size="0.11 0.155 0.16" pos="-0.02 0 0"/>
              <geom name="shoulders" type="capsule" size="0.055" fromto="-0.05 -0.12 0.08 -0.05 0.12 0.08"/>
              <!-- Tablet_frame: normal +x pitched 30 degrees up. A white housing (a flat box sunk into the
                   chest shell) carries the tablet: a thin black bezel whose face is flush with the housing's
                   front (x = 0.003), and the lit, dark-grey screen 1 mm proud of it. -->
              <body name="Tablet_frame" pos="0.0839 0 0.0625" quat="0.96592567 0 -0.25881964 0">
                <geom name="tablet_housing" type="box" size="0.03 0.138 0.1" pos="-0.027 0 0"/>
                <geom name="tablet_bezel" type="box" size="0.003 0.127 0.09" pos="0.0005 0 0" material="bezel"/>
                <geom name="tablet_screen" type="box" size="0.001 0.118 0.081" pos="0.003 0 0" material="screen"/>
              </body>
              <body name="Neck" pos="-0.038 0 0.1699">
                <joint name="HeadYaw" axis="0 0 1" range="-2.0857 2.0857"/>
                <geom name="neck" type="cylinder" size="0.035" fromto="0 0 -0.05 0 0 0.02" material="joint_grey"/>
                <body name="Head">
                  <joint name="HeadPitch" axis="0 1 0" range="-0.7069 0.637"/>
                  <geom name="head" type="sphere" size="0.105" pos="0 0 0.11"/>
                  <geom name="eye_L" class="eye" pos="0.0956 0.0384 0.1193" zaxis="0.9241 0.3714 0.0895"/>
                  <geom name="eye_R" class="eye" pos="0.0956 -0.0384 0.1193" zaxis="0.9241 -0.3714 0.0895"/>
                  <geom name="camera_top" type="sphere" size="0.006" pos="0.0895 0 0.163" material="black"/>
                  <geom name="mouth" type="capsule" size="0.003" fromto="0.0905 -0.012 0.062 0.0905 0.012 0.062" material="bezel"/>
                  <geom name="ear_L" type="cylinder" size="0.032" fromto="-0.01 0.097 0.11 -0.01 0.107 0.11" material="joint_grey"/>
                  <geom name="ear_R" type="cylinder" size="0.032" fromto="-0.01 -0.097 0.11 -0.01 -0.107 0.11" material="joint_grey"/>
                  <!-- Gaze frame: the eye row (CameraDepth height, 0.1194 m above the neck axis), x = gaze. -->
                  <site name="gaze" pos="0.1 0 0.1194"/>
                </body>
              </body>
              <body name="LShoulder" pos="-0.057 0.14974 0.08682">
                <joint name="LShoulderPitch" axis="0 1 0" range="-2.0857 2.0857"/>
                <geom name="l_shoulder" type="sphere" size="0.052"/>
                <body name="LBicep">
                  <joint name="LShoulderRoll" axis="0 0 1" range="0.0087 1.5621"/>
                  <geom name="l_upper_arm" type="capsule" size="0.04" fromto="0 0 0 0.1812 0.015 0"/>
                  <!-- The elbow frame is pre-rotated -9 degrees in pitch (doc 6.3). -->
                  <body name="LElbow" pos="0.1812 0.015 0.00013" quat="0.99691736 0 -0.07845878 0">
                    <joint name="LElbowYaw" axis="1 0 0" range="-2.0857 2.0857"/>
                    <geom name="l_elbow" type="sphere" size="0.038" material="joint_grey"/>
                    <body name="LForeArm">
                      <joint name="LElbowRoll" axis="0 0 1" range="-1.5621 -0.0087"/>
                      <geom name="l_forearm" type="capsule" size="0.032" fromto="0 0 0 0.15 0 0"/>
                      <body name="l_wrist" pos="0.15 0 0">
                        <joint name="LWristYaw" axis="1 0 0" range="-1.8239 1.8239"/>
                        <geom name="l_palm" type="box" size="0.04 0.028 0.015" pos="0.045 0 -0.004"/>
                        <geom name="l_finger_1" class="finger" fromto="0.085 0.021 -0.006 0.122 0.021 -0.014"/>
                        <geom name="l_finger_2" class="finger" fromto="0.085 0.007 -0.006 0.126 0.007 -0.014"/>
                        <geom name="l_finger_3" class="finger" fromto="0.085 -0.007 -0.006 0.124 -0.007 -0.014"/>
                        <geom name="l_finger_4" class="finger" fromto="0.085 -0.021 -0.006 0.118 -0.021 -0.014"/>
                        <geom name="l_thumb" class="finger" fromto="0.04 -0.03 -0.008 0.072 -0.045 -0.014"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
              <body name="RShoulder" pos="-0.057 -0.14974 0.08682">
                <joint name="RShoulderPitch" axis="0 1 0" range="-2.0857 2.0857"/>
                <geom name="r_shoulder" type="sphere" size="0.052"/>
                <body name="RBicep">
                  <joint name="RShoulderRoll" axis="0 0 1" range="-1.5621 -0.0087"/>
                  <geom name="r_upper_arm" type="capsule" size="0.04" fromto="0 0 0 0.1812 -0.015 0"/>
                  <body name="RElbow" pos="0.1812 -0.015 0.00013" quat="0.99691736 0 -0.07845878 0">
                    <joint name="RElbowYaw" axis="1 0 0" range="-2.0857 2.0857"/>
                    <geom name="r_elbow" type="sphere" size="0.038" material="joint_grey"/>
                    <body name="RForeArm">
                      <joint name="RElbowRoll" axis="0 0 1" range="0.0087 1.5621"/>
                      <geom name="r_forearm" type="capsule" size="0.032" fromto="0 0 0 0.15 0 0"/>
                      <body name="r_wrist" pos="0.15 0 0">
                        <joint name="RWristYaw" axis="1 0 0" range="-1.8239 1.8239"/>
                        <geom name="r_palm" type="box" size="0.04 0.028 0.015" pos="0.045 0 -0.004"/>
                        <geom name="r_finger_1" class="finger" fromto="0.085 -0.021 -0.006 0.122 -0.021 -0.014"/>
                        <geom name="r_finger_2" class="finger" fromto="0.085 -0.007 -0.006 0.126 -0.007 -0.014"/>
                        <geom name="r_finger_3" class="finger" fromto="0.085 0.007 -0.006 0.124 0.007 -0.014"/>
                        <geom name="r_finger_4" class="finger" fromto="0.085 0.021 -0.006 0.118 0.021 -0.014"/>
                        <geom name="r_thumb" class="finger" fromto="0.04 0.03 -0.008 0.072 0.045 -0.014"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Max joint velocity (rad/s), URDF <limit velocity>; docs/pepper_kinematics.md. -->
  <custom>
    <numeric name="velocity/HeadYaw" data="7.34"/>
    <numeric name="velocity/HeadPitch" data="9.23"/>
    <numeric name="velocity/LShoulderPitch" data="7.34"/>
    <numeric name="velocity/LShoulderRoll" data="9.23"/>
    <numeric name="velocity/LElbowYaw" data="7.34"/>
    <numeric name="velocity/LElbowRoll" data="9.23"/>
    <numeric name="velocity/LWristYaw" data="17.38"/>
    <numeric name="velocity/RShoulderPitch" data="7.34"/>
    <numeric name="velocity/RShoulderRoll" data="9.23"/>
    <numeric name="velocity/RElbowYaw" data="7.34"/>
    <numeric name="velocity/RElbowRoll" data="9.23"/>
    <numeric name="velocity/RWristYaw" data="17.38"/>
    <numeric name="velocity/HipRoll" data="2.27"/>
    <numeric name="velocity/HipPitch" data="2.93"/>
    <numeric name="velocity/KneePitch" data="2.93"/>
  </custom>
</mujoco>
