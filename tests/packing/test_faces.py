import pytest

from step_sim.errors import UnknownNameError
from step_sim.packing import FACES, face_index, placed_size


def test_face_order_is_the_action_order():
    assert FACES == ("top", "front", "back", "left", "right")
    assert [face_index(f) for f in FACES] == [0, 1, 2, 3, 4]


@pytest.mark.parametrize(
    "face, expected",
    [
        ("top", (2, 3, 5)),
        ("front", (2, 5, 3)),
        ("back", (2, 5, 3)),
        ("left", (3, 5, 2)),
        ("right", (3, 5, 2)),
    ],
)
def test_face_mapping_table(face, expected):
    assert placed_size((2, 3, 5), face) == expected
    sx, sy, sz = expected
    assert placed_size((2, 3, 5), face, rotated=True) == (sy, sx, sz)


def test_every_face_keeps_the_volume_and_the_grasped_axis_up():
    dims = (2, 3, 5)
    # the grasped face's normal axis becomes vertical: top->h, front/back->w, left/right->l
    up = {"top": 5, "front": 3, "back": 3, "left": 2, "right": 2}
    for face in FACES:
        s = placed_size(dims, face)
        assert s[0] * s[1] * s[2] == 30
        assert s[2] == up[face]


def test_unknown_face_lists_valid_names():
    with pytest.raises(UnknownNameError, match="unknown face 'bottom'.*allowed: back, front"):
        placed_size((1, 2, 3), "bottom")
    with pytest.raises(UnknownNameError, match="bottom"):
        face_index("bottom")
