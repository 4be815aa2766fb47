"""A test rig that measures what the suction seal holds: a lift at a given acceleration.

The gripper hangs (cups down) from a 500 kg carriage on a vertical slide; the box rests
on the floor with the face under test on top. The carriage is driven kinematically (its
velocity is prescribed each step, so contacts see the true relative motion): approach,
vacuum on, then lift at constant acceleration `accel` for `burst_s`, then coast. The box
is held if it still sits on the cups at the end. `detach_acceleration` bisects the
smallest acceleration that drops the box. Same physics options as the cell (implicitfast,
2 ms, elliptic
cones, impratio 10); nothing random.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from dm_control import composer, mjcf

from step_sim.sim.boxes import Box, BoxSpec
from step_sim.sim.gripper import SealModel, SuctionGripper

G = 9.81
QUASI_STATIC = 0.2
"""Lift acceleration (m/s^2) used as 'holds its own weight'."""

# quaternion turning the box so that `face` points up (+z), item frame -> world
_FACE_UP = {
    "top": (1.0, 0.0, 0.0, 0.0),
    "front": (np.cos(-np.pi / 4), np.sin(-np.pi / 4), 0.0, 0.0),  # -y -> +z: rotate -90 about x
    "back": (np.cos(np.pi / 4), np.sin(np.pi / 4), 0.0, 0.0),
    "left": (np.cos(np.pi / 4), 0.0, np.sin(np.pi / 4), 0.0),  # -x -> +z: +90 about y
    "right": (np.cos(-np.pi / 4), 0.0, np.sin(-np.pi / 4), 0.0),
}


@dataclass
class RigResult:
    """Outcome of one lift."""

    held: bool
    """Box still on the cups at the end."""
    cups_in_contact: int
    """Cups touching the face after the seal was made."""
    max_gap_mm: float
    """Largest box-to-cup separation seen during the lift (mm)."""


class _Rig(composer.Entity):
    def _build(self, spec: BoxSpec, face: str, seal: SealModel) -> None:
        root = mjcf.RootElement(model="suction_rig")
        root.option.timestep = 0.002
        root.option.integrator = "implicitfast"
        root.option.cone = "elliptic"  # as in assets/cell/arena.xml
        root.option.impratio = 10
        root.worldbody.add("geom", name="floor", type="plane", size=(2, 2, 0.1))
        self.gripper = SuctionGripper(seal=seal)
        carriage = root.worldbody.add("body", name="carriage", pos=(0, 0, 1.0), quat=(0, 1, 0, 0))
        self.slide = carriage.add(
            "joint", name="lift", type="slide", axis=(0, 0, 1)
        )  # local +z = world down
        carriage.add(
            "geom", type="box", size=(0.02, 0.02, 0.02), mass=500, contype=0, conaffinity=0
        )
        site = carriage.add("site", name="mount")
        site.attach(self.gripper.mjcf_model)
        self.box = Box(spec)
        frame = root.worldbody.attach(self.box.mjcf_model)
        frame.add("freejoint")
        self._mjcf_root = root
        self.face = face

    @property
    def mjcf_model(self):
        return self._mjcf_root


def lift_test(
    spec: BoxSpec,
    face: str = "top",
    accel: float = 2.0,
    burst_s: float = 0.3,
    seal: SealModel | None = None,
) -> RigResult:
    """Grasp `face` of a box and lift it at `accel` (m/s^2, on top of gravity); accel must
    be positive (a lift at 0 would never leave the floor)."""
    if accel <= 0:
        from step_sim.errors import ConfigError

        raise ConfigError(f"lift acceleration must be positive, got {accel}")
    rig = _Rig(spec, face, seal or SealModel())
    physics = mjcf.Physics.from_mjcf_model(rig.mjcf_model)
    box, grip = rig.box, rig.gripper
    grip.register_boxes(physics, [box])
    half_up = _half_extent_up(spec, face)
    box.set_pose(physics, position=(0, 0, half_up), quaternion=_FACE_UP[face])
    slide = physics.bind(rig.slide)
    # carriage origin at z = 1.0; cups' lip plane 110 mm below it; start 1 mm above the face
    face_z = 2 * half_up
    slide.qpos = 1.0 - 0.110 - face_z - 0.001
    dt = physics.model.opt.timestep

    def step(v: float) -> None:
        slide.qvel = -v  # slide axis points down (body is flipped)
        grip.update_seal(physics)
        physics.step()

    grip.set_vacuum(physics, True)
    for _ in range(int(0.3 / dt)):  # seal and settle
        step(0.0)
    cups = int(grip.cup_contact_mask(physics).sum())
    v, max_gap = 0.0, 0.0
    for n in range(int((burst_s + 0.3) / dt)):
        if n * dt < burst_s:
            v += accel * dt
        step(v)
        tool_z = physics.bind(grip.tool_site).xpos[2]
        top_z = physics.bind(box.geom).xpos[2] + half_up
        max_gap = max(max_gap, tool_z - top_z)
    held = bool(max_gap < 0.01)
    return RigResult(held=held, cups_in_contact=cups, max_gap_mm=1000 * max_gap)


def detach_acceleration(
    spec: BoxSpec,
    face: str = "top",
    seal: SealModel | None = None,
    hi: float = 80.0,
    tol: float = 0.25,
    burst_s: float = 0.3,
) -> float:
    """Smallest lift acceleration (m/s^2) that drops the box; 0 if even a quasi-static
    lift (QUASI_STATIC m/s^2) drops it; `hi` if it is still held at `hi`."""
    if not lift_test(spec, face, QUASI_STATIC, burst_s, seal).held:
        return 0.0
    if lift_test(spec, face, hi, burst_s, seal).held:
        return hi
    lo = QUASI_STATIC
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if lift_test(spec, face, mid, burst_s, seal).held:
            lo = mid
        else:
            hi = mid
    return hi


def _half_extent_up(spec: BoxSpec, face: str) -> float:
    size = spec.size_m
    axis = {"top": 2, "front": 1, "back": 1, "left": 0, "right": 0}[face]
    return float(size[axis] / 2)
