"""PackingTask: the composer task that wires arm, gripper, conveyor, bin and boxes.

Mechanism for the box stream: MuJoCo cannot add bodies at run time, so the task is
built for a known list of items (the episode's seeded stream, drawn up front). Every box
starts parked, asleep (sleep policy "init"), on the floor in rows far outside the work
area; the conveyor's k slots are filled in stream order at episode start and after every
pick (`advance`). Moving a box (qpos write) wakes it, as MuJoCo's island sleep specifies.

Stepping: use `task.step(physics, n)` (or a composer Environment): before every physics
step the gripper refreshes its per-cup seal from the faces the cups touch.
"""

from __future__ import annotations

import mujoco
import numpy as np
from dm_control import composer
from dm_control.composer.observation import observable

from step_sim.errors import ConfigError, SimulationError
from step_sim.sim.arena import CellArena
from step_sim.sim.arm import Arm
from step_sim.sim.bin import Bin
from step_sim.sim.boxes import Box, BoxSpec
from step_sim.sim.conveyor import BOX_QUAT, Conveyor, size_in_world
from step_sim.sim.gripper import SealModel, SuctionGripper
from step_sim.sim.layout import DEFAULT_LAYOUT, CellLayout

_BAD_WARNINGS = (int(mujoco.mjtWarning.mjWARN_BADQACC), int(mujoco.mjtWarning.mjWARN_BADQPOS))
PARK_ORIGIN = np.array([5.0, -5.0, 0.0])
"""First parking spot on the floor (world, m): behind the overview camera, far from the
work area. Parked boxes rest there (asleep from the start); removed boxes return there."""
BELT_RUN_S = 0.4
"""After a feed the belt runs this long (s): FEED_GAP at belt speed takes 0.08 s, the rest
presses the box onto its stop; then the belt stops, so tall boxes that rocked against the
stop settle upright and the buffer falls asleep (a running belt keeps them leaning)."""
PARK_PITCH = 0.5
"""Spacing of parked boxes (m); boxes are at most 0.40 m."""


class PackingTask(composer.Task):
    """The packing cell for a known item list and a conveyor buffer of k slots."""

    def __init__(
        self,
        specs: list[BoxSpec],
        buffer_size: int = 3,
        layout: CellLayout = DEFAULT_LAYOUT,
        seal: SealModel | None = None,
        name: str = "pack",
    ) -> None:
        if not specs:
            raise ConfigError("a PackingTask needs at least one box")
        self.name, self.layout, self.k = name, layout, int(buffer_size)
        self._arena = CellArena(layout)
        self.arm = Arm()
        self.gripper = SuctionGripper(seal=seal)
        self.arm.attach(self.gripper)
        self._arena.attach(self.arm, attach_site=self._arena.robot_mount)
        self.conveyor = Conveyor(layout, self.k)
        self._arena.attach(self.conveyor)
        self.bin = Bin(layout)
        self._arena.attach(self.bin)
        self.boxes: list[Box] = []
        self._box_joints = []
        for i, spec in enumerate(specs):
            box = Box(spec, name=f"box{i:02d}")
            frame = self._arena.add_free_entity(box)
            self.boxes.append(box)
            frame.pos = self.park_position(i)
            self._box_joints.append(frame.freejoint)
        self.staging_top_center = self._arena.staging_top_center
        self.slots: list[int | None] = [None] * self.k
        self._next_feed = 0
        self._belt_until = 0.0
        self._build_observables()
        self.set_timesteps(control_timestep=0.01, physics_timestep=0.002)

    # ---- composer plumbing ---------------------------------------------------------
    @property
    def root_entity(self) -> CellArena:
        return self._arena

    def _build_observables(self) -> None:
        arm, grip = self.arm, self.gripper
        obs = {
            "joint_pos": observable.MJCFFeature("qpos", arm.joints),
            "joint_vel": observable.MJCFFeature("qvel", arm.joints),
            "tool_pos": observable.MJCFFeature("xpos", grip.tool_site),
            "tool_xmat": observable.MJCFFeature("xmat", grip.tool_site),
            "cup_contacts": observable.Generic(
                lambda physics: grip.cup_contact_mask(physics).astype(np.float64)
            ),
            "box_poses": observable.Generic(self.box_poses),
        }
        for o in obs.values():
            o.enabled = True
        self._task_observables = obs

    @property
    def task_observables(self):
        return self._task_observables

    def after_compile(self, physics, random_state) -> None:
        # dm_control's attachment frames cannot carry body/sleep="init", so the policy is
        # set on the compiled model; mj_resetData then starts the parked boxes asleep.
        model = physics.model.ptr
        for j in physics.bind(self._box_joints).element_id:
            tree = model.body_treeid[model.jnt_bodyid[j]]
            model.tree_sleep_policy[tree] = mujoco.mjtSleepPolicy.mjSLEEP_INIT
        self._belt_id = int(physics.bind(self.conveyor.belt).element_id)
        self.gripper.register_boxes(physics, self.boxes)

    def resurface(self, physics, i: int, surfaces: dict[str, int]) -> None:
        """Give box i other surface categories (``Box.resurface``); the gripper's seal
        model reads them from the next reset on (``initialize_episode`` registers the
        boxes), so call it between episodes."""
        self._check_box(i)
        self.boxes[i].resurface(physics, surfaces)

    def initialize_episode(self, physics, random_state) -> None:
        self.arm.set_joints(physics, self.arm.home_qpos)
        self.gripper.register_boxes(physics, self.boxes)
        self.gripper.set_vacuum(physics, False)
        self.slots = [None] * self.k
        self._next_feed = 0
        self._belt_until = 0.0
        # the belt's speed lives in the model (geom_surfacevel): the compiled MJCF has it
        # running and a reset keeps the last episode's, so stop it before the reset's
        # forward pass, or the first step of an episode depends on the cell's history (a
        # calibration trial on a fresh cell ended up to 4.6 s apart from the same trial
        # on a cell that had run another)
        self._belt_control(physics)
        for s in range(self.k):
            self._feed_next(physics, s, settled=True)

    def before_substep(self, physics, action, random_state) -> None:
        self.gripper.update_seal(physics)
        self._belt_control(physics)

    def _belt_control(self, physics, d=None, m=None) -> None:
        """Run the belt for BELT_RUN_S after a feed, then stop it so boxes can sleep
        (``d`` / ``m``: the raw MjData / MjModel, when the caller has them at hand: this
        runs before every physics step)."""
        d = physics.data.ptr if d is None else d
        speed = -self.layout.belt_speed if d.time < self._belt_until else 0.0
        vel = (physics.model.ptr if m is None else m).geom_surfacevel
        if vel[self._belt_id, 1] != speed:
            vel[self._belt_id, 1] = speed

    def get_reward(self, physics) -> float:
        return 0.0

    # ---- stepping ------------------------------------------------------------------
    def step(self, physics, n: int = 1) -> None:
        """Advance n physics steps, refreshing the suction seal and belt before each.

        Same stepping as dm_control's ``physics.step()`` (mj_step2 then mj_step1, so
        positions, contacts and sites are current when it returns) without its
        per-call overhead; a NaN state or a new bad-qacc/qpos warning raises."""
        m, d = physics.model.ptr, physics.data.ptr
        warnings = d.warning.number  # a live view of the warning counters
        bad_qacc, bad_qpos = _BAD_WARNINGS
        before = warnings[bad_qacc] + warnings[bad_qpos]
        seal, belt = self.gripper.update_seal, self._belt_control
        for _ in range(n):
            seal(physics)
            belt(physics, d, m)
            mujoco.mj_step2(m, d)
            mujoco.mj_step1(m, d)
        # MuJoCo flags NaN/inf accelerations and positions itself (and then resets the
        # state), so a new warning of either kind is the divergence signal
        if warnings[bad_qacc] + warnings[bad_qpos] > before:
            self.diverged(d)

    bad_warnings = _BAD_WARNINGS
    """The MuJoCo warnings (bad qacc, bad qpos) whose count rising means divergence."""

    @staticmethod
    def diverged(d) -> None:
        """Raise the divergence error of a step at ``d.time`` (a bad-qacc/qpos warning)."""
        raise SimulationError(
            f"physics diverged (NaN/bad qacc) at t={d.time:.3f} s; "
            f"warnings {d.warning.number.tolist()}"
        )

    # ---- boxes ---------------------------------------------------------------------
    def park_position(self, i: int) -> np.ndarray:
        """Resting pose (top face up) of box i in the parking rows."""
        h = self.boxes[i].spec.size_m[2]
        return PARK_ORIGIN + [(i // 10) * PARK_PITCH, -(i % 10) * PARK_PITCH, h / 2 + 0.0005]

    def box_poses(self, physics) -> np.ndarray:
        """(n, 7) world position + quaternion of every box (item order)."""
        return np.array(physics.bind(self._box_joints).qpos, float).reshape(len(self.boxes), 7)

    def box_joint(self, i: int):
        return self._box_joints[i]

    def teleport_box(self, physics, i: int, pos, quat=(1.0, 0.0, 0.0, 0.0)) -> None:
        """Put box i at a pose with zero velocity (this wakes it)."""
        self._check_box(i)
        self.boxes[i].set_pose(
            physics, position=np.asarray(pos, float), quaternion=np.asarray(quat, float)
        )
        self.boxes[i].set_velocity(physics, velocity=np.zeros(3), angular_velocity=np.zeros(3))

    def park_box(self, physics, i: int) -> None:
        self.teleport_box(physics, i, self.park_position(i))

    def place_in_bin(self, physics, i: int, position, quat=(1.0, 0.0, 0.0, 0.0)) -> None:
        """Teleport box i into the bin with its FLB corner at grid `position` (resting)."""
        self._check_box(i)
        size = world_extent(self.boxes[i].spec.size_m, quat)
        flb = self.bin.cell_to_world(*position)
        c = flb + size / 2 + np.array([0.002, 0.002, 0.0])  # half the clearance on each side
        self.teleport_box(physics, i, c, quat)

    def _check_box(self, i: int) -> None:
        if not 0 <= i < len(self.boxes):
            raise ConfigError(f"box index {i} out of range 0..{len(self.boxes) - 1}")

    # ---- conveyor queue ------------------------------------------------------------
    def feed_slot(self, physics, slot: int, i: int, settled: bool = False) -> None:
        """Put box i on the belt in `slot` (front face toward the robot)."""
        self._check_box(i)
        size = size_in_world(self.boxes[i].spec.size_m)
        pos = (self.conveyor.rest_position if settled else self.conveyor.feed_position)(slot, size)
        self.teleport_box(physics, i, pos, BOX_QUAT)
        self.slots[slot] = i
        if not settled:  # a box put down at its rest pose needs no belt
            self._belt_until = physics.data.time + BELT_RUN_S

    def _feed_next(self, physics, slot: int, settled: bool = False) -> None:
        if self._next_feed < len(self.boxes):
            self.feed_slot(physics, slot, self._next_feed, settled)
            self._next_feed += 1
        else:
            self.slots[slot] = None

    def advance(self, physics, picked_slot: int) -> list[int | None]:
        """After a pick from `picked_slot`: boxes upstream move one slot on, the next box
        of the stream enters the last slot. Returns the new slot -> box index list.
        The picked box must already have left the slot (picked, or `park_box`ed after a
        failure), or the next box is fed on top of it."""
        if not 0 <= picked_slot < self.k:
            raise ConfigError(f"slot {picked_slot} out of range 0..{self.k - 1}")
        for s in range(picked_slot, self.k - 1):
            nxt = self.slots[s + 1]
            if nxt is not None:
                self.feed_slot(physics, s, nxt)
            else:
                self.slots[s] = None
        self._feed_next(physics, self.k - 1)
        return list(self.slots)

    def slot_box(self, slot: int) -> int | None:
        return self.slots[slot]

    @property
    def fed_count(self) -> int:
        """How many boxes of the stream have entered the conveyor so far."""
        return self._next_feed


def world_extent(size_local: np.ndarray, quat) -> np.ndarray:
    """Axis-aligned world extents of a box of local size `size_local` at orientation quat."""
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, np.asarray(quat, float))
    return np.abs(rot.reshape(3, 3)) @ np.asarray(size_local, float)
