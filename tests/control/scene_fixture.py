"""A small cell for executor tests, built from the sim layer's entities.

Pick table in front of the arm, a place table to its side (a stand-in for the bin when
the full task is not needed), a staging table on the other side. Boxes are sim Box
entities with free joints, the gripper the real SuctionGripper with its seal model.
"""

import numpy as np
from dm_control import mjcf

from step_sim.control.physics_cell import PhysicsCell
from step_sim.sim.arm import Arm
from step_sim.sim.boxes import Box
from step_sim.sim.gripper import SuctionGripper

PICK_TABLE = (np.array([1.0, 0.0, 0.25]), np.array([0.25, 0.3, 0.25]))  # centre, half size
PLACE_TABLE = (np.array([0.0, -1.1, 0.2]), np.array([0.35, 0.35, 0.2]))
STAGING_TABLE = (np.array([0.1, 1.0, 0.25]), np.array([0.25, 0.25, 0.25]))


def build(specs, seal=None):
    root = mjcf.RootElement(model="control_test_cell")
    root.option.timestep = 0.002
    root.option.integrator = "implicitfast"
    root.worldbody.add("geom", name="floor", type="plane", size=(3, 3, 0.1))
    for name, (c, h) in {
        "pick": PICK_TABLE,
        "place": PLACE_TABLE,
        "staging": STAGING_TABLE,
    }.items():
        root.worldbody.add("geom", name=f"{name}_table", type="box", pos=c, size=h)
    arm = Arm()
    root.attach(arm.mjcf_model)
    gripper = SuctionGripper(seal=seal) if seal is not None else SuctionGripper()
    arm.attachment_site.attach(gripper.mjcf_model)
    boxes = []
    top = PICK_TABLE[0][2] + PICK_TABLE[1][2]
    for k, spec in enumerate(specs):
        box = Box(spec)
        # front face (-y) toward the robot base (at the origin, robot looks along +x):
        # yaw +90 deg maps the box -y to world +x... we want -y -> world -x
        frame = root.worldbody.attach(box.mjcf_model)
        frame.pos = (PICK_TABLE[0][0], PICK_TABLE[0][1] + 0.0 + 0.5 * k, top + spec.size_m[2] / 2)
        frame.quat = (np.cos(-np.pi / 4), 0, 0, np.sin(-np.pi / 4))
        frame.add("freejoint")
        boxes.append(box)
    physics = mjcf.Physics.from_mjcf_model(root)
    arm.set_joints(physics, arm.home_qpos)
    physics.forward()
    staging_top = STAGING_TABLE[0] + np.array([0, 0, STAGING_TABLE[1][2]])
    cell = PhysicsCell(physics, arm, gripper, boxes, staging=(staging_top, 0.0))
    return cell


def place_top(extra=0.0):
    c, h = PLACE_TABLE
    return c[2] + h[2] + extra
