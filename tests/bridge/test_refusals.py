"""What the closed loop tells the grid after a refusal: a carry that failed in planning
moves the item's target, up to SPOTS_PER_ITEM spots; any other refusal masks the face."""

from types import SimpleNamespace

import numpy as np

from step_sim.bridge.refusals import SPOTS_PER_ITEM, Refusals
from step_sim.packing import FACES, PackingEnv
from step_sim.packing.placement_tool import on_spots


class _Loop(Refusals):
    def __init__(self, target_failed: bool):
        self.env = PackingEnv(buffer_size=3, placement="contact-tool")
        self.obs, _ = self.env.reset(seed=1)
        self.done = False
        self.executor = SimpleNamespace(target_failed=target_failed)


def _placement(loop, item=None):
    """The placement of the first offered action (of ``item``, if given)."""
    valid = np.flatnonzero(loop.obs["action_mask"])
    if item is not None:
        valid = [a for a in valid if loop.env.buffer[a // len(FACES)].id == item]
    a = int(valid[0])
    slot, fi = divmod(a, len(FACES))
    row = [int(v) for v in loop.obs["item_faces"][a]]
    pl = SimpleNamespace(
        item=loop.env.buffer[slot].id, face=FACES[fi], position=tuple(row[3:6]), size=tuple(row[:3])
    )
    return pl, a


def _spot(pl):
    x, y = pl.position[:2]
    return (x, y, x + pl.size[0], y + pl.size[1])


def test_a_failed_carry_moves_the_target_until_the_item_has_used_its_spots():
    loop = _Loop(target_failed=True)
    item = _placement(loop)[0].item
    spots = set()
    for _ in range(SPOTS_PER_ITEM):
        pl, a = _placement(loop, item)
        assert loop._move_target(pl)
        spots.add(_spot(pl))
        assert loop.env.excluded == {item: spots}
        row = loop.obs["item_faces"][a].astype(int)
        assert not on_spots(spots, row[3:5], row[:2])
    # the item's spots are used up: the caller masks the face
    assert not loop._move_target(_placement(loop, item)[0])
    assert loop.env.excluded == {item: spots}


def test_a_failed_grasp_does_not_move_the_target():
    loop = _Loop(target_failed=False)
    pl, _ = _placement(loop)
    assert not loop._move_target(pl) and loop.env.excluded == {}


def test_a_spot_refused_again_masks_the_face_instead_of_asking_for_it_a_third_time():
    loop = _Loop(target_failed=True)
    pl, _ = _placement(loop)
    assert loop._move_target(pl)
    # a module that proposed the excluded spot again would otherwise loop for ever
    assert not loop._move_target(pl)
    assert loop.env.excluded == {pl.item: {_spot(pl)}}
