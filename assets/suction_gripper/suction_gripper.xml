<!--
  Six-cup vacuum gripper for step-sim (our own design, primitive geometry), mounted on the
  IRB 2600 flange (`attachment_site`). Frame: +z points out of the flange toward the cups,
  i.e. along the approach direction onto a box face.

  Layout (documented in step_sim/sim/gripper.py):
    adapter flange  cylinder r 50 mm, 30 mm long
    plate           210 x 130 x 16 mm aluminium plate, z 30..46 mm
    cups            2 x 3 grid, pitch 70 mm (x) x 80 mm (y), lip diameter 40 mm,
                    bellows to z = 98 mm, lip plane (suction_site) at z = 110 mm
    cup order       cup0..cup2 at y = -40 mm (x = -70, 0, +70 mm); cup3..cup5 at y = +40 mm
  Mass ~2.4 kg (plate 1.9 kg, adapter 0.3 kg, cups 0.03 kg each).

  Vacuum: each cup is an `adhesion` actuator on its lip body. The gain is the ideal holding
  force dp * A = 60 kPa * pi * (0.020 m)^2 = 75.4 N (60 kPa: a typical working vacuum for
  carton handling with ejector-driven cups, e.g. vacuum-gripper design guides of
  Schmalz/Piab); ctrl in [0, 1] is the seal efficiency times the vacuum command, set each
  physics step by SuctionGripper.update_seal from the surface category of the face under
  the cup. The adhesion only acts through contacts: cups off the face give no force.
  margin = 0, gap = 4 mm (MuJoCo 4 semantics: contacts are detected up to margin + gap, forces
  only within margin) lets the vacuum pull across the last 4 mm (bellows lip reach) while
  contact forces only start at touch.
-->
<mujoco model="suction_gripper">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="suction">
      <default class="visual">
        <geom type="box" contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom type="box" contype="2" conaffinity="1" group="3" density="0"/>
      </default>
      <!-- cup lips: rubber on carton, mu ~ 0.8 (nitrile/silicone on corrugated board).
           Stiff contact (solref 0.004 = 2 timesteps, solimp 0.95-0.99): with MuJoCo's default
           soft contact a light box pulled in by the full vacuum force sank 4-6 mm into the
           lips and rocked loose at 35 m/s^2 (measured in suction_rig); now it holds.
           solmix 10: MuJoCo averages the contact parameters of the two geoms, weighted by
           solmix, and the boxes keep MuJoCo's defaults (solref 0.02, solimp 0.9-0.95), so at
           equal weights a lip-box contact got solref 0.012 instead of the lip's 0.004. The
           friction rows are damped with the same time constant, and a held box slid across
           the lips at about a * timeconst / 2 under a sustained acceleration a (35 mm/s at
           the 6.4 m/s^2 of a 2.5 m/s swing at 1 m radius, far inside the friction cone:
           0.3 N tangential of 14 N per contact point), up to 45 mm in one carry; impratio,
           solimp and solver iterations did not change it. At 10:1 (solref 0.0055) peak
           creep over 40 calibration trials fell from a median of 19 to 7 mm. -->
      <default class="cup_lip">
        <geom type="cylinder" size="0.020 0.006" pos="0 0 0.104" contype="2" conaffinity="1"
              group="3" mass="0.02" friction="0.8 0.01 0.001" margin="0" gap="0.004"
              condim="4" solref="0.004 1" solimp="0.95 0.99 0.001" solmix="10"
              rgba="0.1 0.1 0.1 1"/>
      </default>
      <default class="vacuum">
        <adhesion ctrlrange="0 1" gain="75.4"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="aluminium" rgba="0.7 0.72 0.75 1" specular="0.6" shininess="0.5"/>
    <material name="rubber" rgba="0.08 0.08 0.09 1"/>
    <material name="cup_blue" rgba="0.15 0.35 0.8 1"/>
  </asset>

  <worldbody>
    <body name="suction_link" childclass="suction">
      <geom class="visual" type="cylinder" size="0.05 0.015" pos="0 0 0.015" material="aluminium"/>
      <geom class="visual" type="box" size="0.105 0.065 0.008" pos="0 0 0.038" material="aluminium"/>
      <geom class="collision" type="cylinder" size="0.05 0.015" pos="0 0 0.015" mass="0.3"/>
      <geom class="collision" type="box" size="0.105 0.065 0.008" pos="0 0 0.038" mass="1.9"/>
      <site name="suction_site" pos="0 0 0.110" size="0.008" rgba="0 1 0 0.5" group="5"/>
      <camera name="gripper" pos="0.13 0 0.04" xyaxes="0 1 0 0.95 0 0.3" fovy="75"/>
      <body name="cup0" pos="-0.07 -0.04 0">
        <geom class="visual" type="cylinder" size="0.012 0.026" pos="0 0 0.072" material="cup_blue"/>
        <geom class="visual" type="cylinder" size="0.020 0.006" pos="0 0 0.104" material="rubber"/>
        <geom name="cup0_lip" class="cup_lip"/>
        <site name="cup0_site" pos="0 0 0.110" size="0.005" group="5"/>
      </body>
      <body name="cup1" pos="0 -0.04 0">
        <geom class="visual" type="cylinder" size="0.012 0.026" pos="0 0 0.072" material="cup_blue"/>
        <geom class="visual" type="cylinder" size="0.020 0.006" pos="0 0 0.104" material="rubber"/>
        <geom name="cup1_lip" class="cup_lip"/>
        <site name="cup1_site" pos="0 0 0.110" size="0.005" group="5"/>
      </body>
      <body name="cup2" pos="0.07 -0.04 0">
        <geom class="visual" type="cylinder" size="0.012 0.026" pos="0 0 0.072" material="cup_blue"/>
        <geom class="visual" type="cylinder" size="0.020 0.006" pos="0 0 0.104" material="rubber"/>
        <geom name="cup2_lip" class="cup_lip"/>
        <site name="cup2_site" pos="0 0 0.110" size="0.005" group="5"/>
      </body>
      <body name="cup3" pos="-0.07 0.04 0">
        <geom class="visual" type="cylinder" size="0.012 0.026" pos="0 0 0.072" material="cup_blue"/>
        <geom class="visual" type="cylinder" size="0.020 0.006" pos="0 0 0.104" material="rubber"/>
        <geom name="cup3_lip" class="cup_lip"/>
        <site name="cup3_site" pos="0 0 0.110" size="0.005" group="5"/>
      </body>
      <body name="cup4" pos="0 0.04 0">
        <geom class="visual" type="cylinder" size="0.012 0.026" pos="0 0 0.072" material="cup_blue"/>
        <geom class="visual" type="cylinder" size="0.020 0.006" pos="0 0 0.104" material="rubber"/>
        <geom name="cup4_lip" class="cup_lip"/>
        <site name="cup4_site" pos="0 0 0.110" size="0.005" group="5"/>
      </body>
      <body name="cup5" pos="0.07 0.04 0">
        <geom class="visual" type="cylinder" size="0.012 0.026" pos="0 0 0.072" material="cup_blue"/>
        <geom class="visual" type="cylinder" size="0.020 0.006" pos="0 0 0.104" material="rubber"/>
        <geom name="cup5_lip" class="cup_lip"/>
        <site name="cup5_site" pos="0 0 0.110" size="0.005" group="5"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <adhesion class="vacuum" name="cup0_vacuum" body="cup0"/>
    <adhesion class="vacuum" name="cup1_vacuum" body="cup1"/>
    <adhesion class="vacuum" name="cup2_vacuum" body="cup2"/>
    <adhesion class="vacuum" name="cup3_vacuum" body="cup3"/>
    <adhesion class="vacuum" name="cup4_vacuum" body="cup4"/>
    <adhesion class="vacuum" name="cup5_vacuum" body="cup5"/>
  </actuator>
</mujoco>
