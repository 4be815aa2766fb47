<!--
  ABB IRB 2600-20/1.65 industrial arm, built for step-sim from published kinematics.
  Primitive link geometry only (no meshes or model files from other projects).

  Facts (ABB, "IRB 2600 product specification", 3HAC035959-001, and the IRB 2600
  data sheet ROB0142EN; variant 20 kg / 1.65 m):
    joint origins from the base, m: d1 = 0.445, a1 = 0.150, a2 = 0.700, a3 = 0.115,
    d4 = 0.795, d6 = 0.085 (reach to wrist centre ~1.65 m)
    axis ranges, deg: 1 -180/180, 2 -95/155, 3 -180/75, 4 -400/400, 5 -120/120, 6 -400/400
    max axis speeds, deg/s: 175, 175, 175, 360, 360, 500 (stored below as custom numeric
      "irb2600_velocity_limits" in rad/s; MuJoCo joints have no velocity limit of their own)
    payload 20 kg; robot weight 272 kg.
  Zero configuration (ABB calibration pose): lower arm vertical, forearm horizontal along +x,
  flange facing +x. Axes: 1 about +z, 2/3/5 about +y (positive tilts forward/down), 4/6 about
  +x (the forearm / flange axis), matching ABB's sign conventions.

  Estimates (not published by ABB; documented in step_sim/sim/kinematics.py):
    link masses split the 272 kg robot weight roughly by link volume (base 85, link1 70,
    link2 45, link3 40, link4 20, link5 8, link6 4 kg); inertias are the compiler's
    solid-primitive inertia of the collision geoms carrying that mass.
    Armature models reflected motor inertia behind the gearboxes; gravcomp="1" models the
    controller's gravity feed-forward (a real IRB controller compensates the arm's own weight,
    so the position servos only see payload and inertial loads).
    Position servos (kp) plus velocity actuators (kv, fed the planned joint velocity) form a
    PD with feed-forward; gains were tuned in tests/sim/test_arm.py to track time-parametrized
    trajectories; force limits are plausible motor-torque bounds, not ABB numbers.

  Menagerie conventions: the scene file includes this file; `visual` / `collision` default
  classes; `*_link` bodies and `*_joint` joints; `attachment_site` at the flange (its +z
  axis points out of the flange); position actuators; a `home` keyframe (tool down).
-->
<mujoco model="irb2600">
  <compiler angle="radian" autolimits="true"/>

  <custom>
    <numeric name="irb2600_velocity_limits"
             data="3.0543262 3.0543262 3.0543262 6.2831853 6.2831853 8.7266463"/>
  </custom>

  <default>
    <default class="irb2600">
      <joint damping="2" frictionloss="0"/>
      <general gaintype="fixed" biastype="affine"/>
      <default class="visual">
        <geom type="box" contype="0" conaffinity="0" group="2" density="0" material="abb_white"/>
      </default>
      <!-- arm geoms collide with the world/boxes (contype 1) but not with each other -->
      <default class="collision">
        <geom type="box" contype="2" conaffinity="1" group="3" density="0" rgba="0.4 0.4 0.4 1"/>
      </default>
      <default class="big_joint">
        <joint armature="3.0" damping="20"/>
      </default>
      <default class="wrist_joint">
        <joint armature="0.4" damping="2"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="abb_white" rgba="0.92 0.92 0.90 1" specular="0.4" shininess="0.3"/>
    <material name="abb_dark" rgba="0.15 0.15 0.16 1" specular="0.3"/>
    <material name="abb_orange" rgba="0.95 0.42 0.08 1"/>
  </asset>

  <worldbody>
    <body name="base_link" childclass="irb2600">
      <geom class="visual" type="box" size="0.24 0.24 0.03" pos="0 0 0.03" material="abb_dark"/>
      <geom class="visual" type="cylinder" size="0.19 0.085" pos="0 0 0.145"/>
      <geom class="collision" type="cylinder" size="0.24 0.115" pos="0 0 0.115" mass="85"/>
      <body name="link1_link" gravcomp="1">
        <joint name="joint1_joint" class="big_joint" axis="0 0 1" range="-3.1415927 3.1415927"/>
        <geom class="visual" type="cylinder" size="0.17 0.06" pos="0 0 0.29"/>
        <geom class="visual" type="box" size="0.15 0.13 0.12" pos="0.07 0 0.42"/>
        <geom class="visual" type="cylinder" size="0.07 0.07" pos="-0.06 0.19 0.33" material="abb_dark"/>
        <geom class="collision" type="cylinder" size="0.17 0.06" pos="0 0 0.29" mass="30"/>
        <geom class="collision" type="box" size="0.15 0.13 0.12" pos="0.07 0 0.42" mass="40"/>
        <body name="link2_link" pos="0.150 0 0.445" gravcomp="1">
          <joint name="joint2_joint" class="big_joint" axis="0 1 0" range="-1.6580628 2.7052603"/>
          <geom class="visual" type="cylinder" size="0.12 0.09" pos="0 0.20 0" zaxis="0 1 0" material="abb_dark"/>
          <geom class="visual" type="cylinder" size="0.13 0.07" pos="0 0.06 0" zaxis="0 1 0"/>
          <geom class="visual" type="box" size="0.075 0.06 0.35" pos="0 0.08 0.35"/>
          <geom class="visual" type="cylinder" size="0.11 0.07" pos="0 0.06 0.7" zaxis="0 1 0"/>
          <geom class="collision" type="box" size="0.08 0.07 0.42" pos="0 0.08 0.35" mass="45"/>
          <body name="link3_link" pos="0 0 0.700" gravcomp="1">
            <joint name="joint3_joint" class="big_joint" axis="0 1 0" range="-3.1415927 1.3089969"/>
            <geom class="visual" type="cylinder" size="0.11 0.08" pos="0 -0.06 0" zaxis="0 1 0"/>
            <geom class="visual" type="box" size="0.16 0.09 0.09" pos="0.02 -0.03 0.1"/>
            <geom class="visual" type="cylinder" size="0.08 0.06" pos="-0.2 -0.03 0.115" zaxis="1 0 0" material="abb_dark"/>
            <geom class="collision" type="box" size="0.2 0.1 0.12" pos="-0.02 -0.03 0.08" mass="40"/>
            <body name="link4_link" pos="0.200 0 0.115" gravcomp="1">
              <joint name="joint4_joint" class="wrist_joint" axis="1 0 0" range="-6.9813170 6.9813170"/>
              <geom class="visual" type="capsule" size="0.075" fromto="0 0 0 0.45 0 0"/>
              <geom class="visual" type="box" size="0.03 0.07 0.06" pos="0.52 0.07 0"/>
              <geom class="visual" type="box" size="0.03 0.07 0.06" pos="0.52 -0.07 0"/>
              <geom class="collision" type="capsule" size="0.08" fromto="0 0 0 0.45 0 0" mass="20"/>
              <body name="link5_link" pos="0.595 0 0" gravcomp="1">
                <joint name="joint5_joint" class="wrist_joint" axis="0 1 0" range="-2.0943951 2.0943951"/>
                <geom class="visual" type="cylinder" size="0.055 0.045" zaxis="0 1 0" material="abb_orange"/>
                <geom class="visual" type="cylinder" size="0.05 0.02" pos="0.045 0 0" zaxis="1 0 0"/>
                <geom class="collision" type="cylinder" size="0.06 0.05" zaxis="0 1 0" mass="8"/>
                <body name="link6_link" pos="0.070 0 0" gravcomp="1">
                  <joint name="joint6_joint" class="wrist_joint" axis="1 0 0" range="-6.9813170 6.9813170"/>
                  <geom class="visual" type="cylinder" size="0.045 0.0075" pos="0.0075 0 0" zaxis="1 0 0" material="abb_dark"/>
                  <geom class="collision" type="cylinder" size="0.045 0.0075" pos="0.0075 0 0" zaxis="1 0 0" mass="4"/>
                  <!-- flange face, d6 = 0.070 + 0.015 = 0.085 m from the wrist centre -->
                  <site name="attachment_site" pos="0.015 0 0" quat="0.70710678 0 0.70710678 0"
                        size="0.01" rgba="1 0 0 0.5" group="5"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- gains sit on each element: all actuator shortcuts in one default class share a single
         <general> default, so a <velocity> default would overwrite the <position> one. -->
    <!-- forcerange: plausible motor-torque bounds (estimates, see header) -->
    <position class="big_joint" kp="120000" name="joint1" joint="joint1_joint" ctrlrange="-3.1415927 3.1415927" forcerange="-6000 6000"/>
    <position class="big_joint" kp="120000" name="joint2" joint="joint2_joint" ctrlrange="-1.6580628 2.7052603" forcerange="-8000 8000"/>
    <position class="big_joint" kp="120000" name="joint3" joint="joint3_joint" ctrlrange="-3.1415927 1.3089969" forcerange="-5000 5000"/>
    <position class="wrist_joint" kp="8000" name="joint4" joint="joint4_joint" ctrlrange="-6.9813170 6.9813170" forcerange="-800 800"/>
    <position class="wrist_joint" kp="8000" name="joint5" joint="joint5_joint" ctrlrange="-2.0943951 2.0943951" forcerange="-800 800"/>
    <position class="wrist_joint" kp="8000" name="joint6" joint="joint6_joint" ctrlrange="-6.9813170 6.9813170" forcerange="-400 400"/>
    <!-- velocity feed-forward / damping: force = kv * (ctrl - qdot); ctrl = planned joint velocity
         (0 gives plain PD damping). ctrlrange = datasheet axis speeds. -->
    <velocity class="big_joint" kv="8000" name="joint1_vel" joint="joint1_joint" ctrlrange="-3.0543262 3.0543262" forcerange="-6000 6000"/>
    <velocity class="big_joint" kv="8000" name="joint2_vel" joint="joint2_joint" ctrlrange="-3.0543262 3.0543262" forcerange="-8000 8000"/>
    <velocity class="big_joint" kv="8000" name="joint3_vel" joint="joint3_joint" ctrlrange="-3.0543262 3.0543262" forcerange="-5000 5000"/>
    <velocity class="wrist_joint" kv="250" name="joint4_vel" joint="joint4_joint" ctrlrange="-6.2831853 6.2831853" forcerange="-800 800"/>
    <velocity class="wrist_joint" kv="250" name="joint5_vel" joint="joint5_joint" ctrlrange="-6.2831853 6.2831853" forcerange="-800 800"/>
    <velocity class="wrist_joint" kv="250" name="joint6_vel" joint="joint6_joint" ctrlrange="-8.7266463 8.7266463" forcerange="-400 400"/>
  </actuator>

  <keyframe>
    <!-- tool down: arm upright, wrist pitched +90 deg so the flange faces -z -->
    <key name="home" qpos="0 0 0 0 1.5707963 0" ctrl="0 0 0 0 1.5707963 0 0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
