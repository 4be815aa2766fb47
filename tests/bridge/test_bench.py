"""The physics bench's timers add up wrapped methods' wall time and leave no trace."""

from step_sim.bridge.bench import TIMED, timers
from step_sim.control.ik import IKSolver
from step_sim.sim.task import PackingTask


def test_timers_wrap_and_restore_the_timed_methods():
    before = IKSolver.solve, PackingTask.step
    totals: dict[str, float] = {}
    with timers(totals):
        assert IKSolver.solve is not before[0] and PackingTask.step is not before[1]
        assert set(totals) == set(TIMED) and all(v == 0.0 for v in totals.values())
    assert (IKSolver.solve, PackingTask.step) == before


def test_a_wrapped_call_is_timed_and_returns_its_value(monkeypatch):
    import time

    def slow_step(self, physics, n=1):
        time.sleep(0.01)
        return n

    monkeypatch.setattr(PackingTask, "step", slow_step)
    totals: dict[str, float] = {}
    with timers(totals):
        assert PackingTask.step(None, None, 3) == 3
    assert totals["stepping"] >= 0.01 and totals["ik"] == 0.0


def test_a_timed_call_inside_another_is_taken_out_of_the_outer_one(monkeypatch):
    import time

    from step_sim.control.physics_cell import PhysicsCell

    def step(self, physics, n=1):
        time.sleep(0.02)

    def servo(self, q):
        time.sleep(0.01)
        PackingTask.step(None, None)

    monkeypatch.setattr(PackingTask, "step", step)
    monkeypatch.setattr(PhysicsCell, "step", servo)
    totals: dict[str, float] = {}
    with timers(totals):
        PhysicsCell.step(None, None)
    assert totals["stepping"] >= 0.02
    assert 0.01 <= totals["servo"] < 0.02  # its own part, not the stepping inside it
