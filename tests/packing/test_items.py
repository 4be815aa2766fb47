import numpy as np
import pytest

from step_sim.errors import ConfigError, InfeasibleItemError
from step_sim.packing import FACES, ItemSampler, check_item_fits, make_item


def _stream(n, **kw):
    s = ItemSampler(rng=np.random.default_rng(kw.pop("seed", 0)), **kw)
    return [s.next() for _ in range(n)]


def test_ids_increase_and_dims_in_range():
    items = _stream(500)
    assert [it.id for it in items] == list(range(500))
    dims = np.array([it.dims for it in items])
    assert dims.min() == 1 and dims.max() == 5
    for it in items:
        assert set(it.surfaces) == set(FACES)
        assert set(it.surfaces.values()) <= {0, 1, 2}
    cats = np.array([list(it.surfaces.values()) for it in items]).ravel()
    assert {0, 1, 2} == set(cats.tolist())


def test_same_seed_same_stream_other_seed_differs():
    assert _stream(50, seed=3) == _stream(50, seed=3)
    assert _stream(50, seed=3) != _stream(50, seed=4)


def test_custom_range():
    dims = np.array([it.dims for it in _stream(300, low=2, high=3)])
    assert set(np.unique(dims).tolist()) == {2, 3}


@pytest.mark.parametrize("share", [0.0, 0.3, 1.0])
def test_variability_mix(share):
    items = _stream(2000, variable_share=share)
    spread = np.array([max(it.dims) - min(it.dims) for it in items])
    dims = np.array([it.dims for it in items])
    assert dims.min() >= 1 and dims.max() <= 6
    assert np.all((spread >= 3) | (spread <= 2))
    frac = float(np.mean(spread >= 3))
    assert abs(frac - share) < 0.04


@pytest.mark.parametrize("dims", [(0, 1, 1), (1, -2, 1), (1, 1)])
def test_non_positive_dims_rejected(dims):
    with pytest.raises(InfeasibleItemError, match="positive"):
        check_item_fits(dims, (10, 10, 10))


def test_item_larger_than_bin_rejected_with_dims_and_bin():
    with pytest.raises(InfeasibleItemError, match=r"\(11, 1, 1\).*\(10, 10, 10\)"):
        make_item(0, (11, 1, 1), bin_size=(10, 10, 10))
    # fits lying down through a side face, even though not by its top face
    check_item_fits((1, 1, 7), (10, 10, 5))
    with pytest.raises(InfeasibleItemError, match="none of the faces"):
        check_item_fits((1, 1, 7), (10, 10, 5), faces=("top",))


def test_bad_sampler_config():
    with pytest.raises(InfeasibleItemError):
        ItemSampler(low=0)
    with pytest.raises(InfeasibleItemError):
        ItemSampler(low=4, high=3)
    with pytest.raises(ConfigError, match="variable_share"):
        ItemSampler(variable_share=1.5)
    with pytest.raises(ConfigError, match="max-min >= 3"):
        ItemSampler(low=1, high=3, variable_share=0.5)
    with pytest.raises(InfeasibleItemError, match="exceeds bin size"):
        ItemSampler(low=6, high=7, bin_size=(5, 5, 5))
