"""A kinematics-only stand-in for the IRB 2600 (published joint origins), for IK tests.

Used until/unless the cell's arm model is importable; built here from the datasheet
numbers (d1 0.445, a1 0.150, a2 0.700, a3 0.115, d4 0.795, d6 0.085 m), tool 0.15 m.
"""

import mujoco

XML = """
<mujoco>
  <compiler angle="degree"/>
  <worldbody>
    <body name="base_link">
      <body name="link1" pos="0 0 0">
        <joint name="joint1" axis="0 0 1" range="-180 180"/>
        <geom type="sphere" size="0.05" mass="30"/>
        <body name="link2" pos="0.150 0 0.445">
          <joint name="joint2" axis="0 1 0" range="-95 155"/>
          <geom type="sphere" size="0.05" mass="15"/>
          <body name="link3" pos="0 0 0.700">
            <joint name="joint3" axis="0 1 0" range="-180 75"/>
            <geom type="sphere" size="0.05" mass="10"/>
            <body name="link4" pos="0 0 0.115">
              <joint name="joint4" axis="1 0 0" range="-400 400"/>
              <geom type="sphere" size="0.04" mass="5"/>
              <body name="link5" pos="0.795 0 0">
                <joint name="joint5" axis="0 1 0" range="-120 120"/>
                <geom type="sphere" size="0.04" mass="2"/>
                <body name="link6" pos="0.085 0 0">
                  <joint name="joint6" axis="1 0 0" range="-400 400"/>
                  <geom type="sphere" size="0.03" mass="1"/>
                  <site name="suction_site" pos="0.15 0 0" zaxis="1 0 0"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""
JOINTS = [f"joint{i}" for i in range(1, 7)]


def arm_model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(XML)
