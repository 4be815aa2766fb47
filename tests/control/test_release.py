"""The move home's start (control/release.py): every box the arm rests against."""

from types import SimpleNamespace

from step_sim.control.release import MAX_RESTING, resting_against


class _Cell:
    """The arm touches ``touching`` (and a wall where ``wall``), reported one at a time."""

    def __init__(self, touching, wall=False):
        self.touching, self.wall = tuple(touching), wall
        self.collision = SimpleNamespace(last_collision_boxes=())

    def arm_collides(self, q, box, held=None, clearance=0.0):
        ignored = box if isinstance(box, tuple) else (() if box is None else (box,))
        left = [b for b in self.touching if b not in ignored]
        self.collision.last_collision_boxes = tuple(left[:1])
        return bool(left) or self.wall


def test_every_box_the_arm_touches_is_found():
    assert resting_against(_Cell([7, 3]), None) == (7, 3)
    assert resting_against(_Cell([]), None) is None


def test_a_wall_alone_gives_none_and_a_wall_beside_boxes_stops_the_search():
    assert resting_against(_Cell([], wall=True), None) is None
    assert resting_against(_Cell([5], wall=True), None) == (5,)


def test_the_search_is_bounded():
    assert len(resting_against(_Cell(range(10)), None)) == MAX_RESTING
