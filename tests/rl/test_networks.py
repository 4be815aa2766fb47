import numpy as np
import torch

from step_sim.rl.features import obs_to_tensors
from step_sim.rl.networks import StepNet, masked_distribution
from step_sim.rl.train_config import ModelConfig

CFG = ModelConfig(d_model=16, n_blocks=2, n_heads=2)


def _net(seed=0):
    torch.manual_seed(seed)
    return StepNet(CFG).eval()


def test_shapes_and_masked_logits(obs_batch):
    obs, prefs = obs_batch
    logits, values = _net()(obs_to_tensors(obs, prefs))
    assert logits.shape == obs["action_mask"].shape and values.shape == (len(prefs), 2)
    masked = obs["action_mask"] == 0
    assert torch.isinf(logits[torch.as_tensor(masked)]).all()
    assert torch.isfinite(logits[torch.as_tensor(~masked)]).all()
    assert torch.isfinite(values).all()


def test_masked_action_never_sampled(obs_batch):
    obs, prefs = obs_batch
    with torch.no_grad():
        logits, _ = _net()(obs_to_tensors(obs, prefs))
    samples = masked_distribution(logits).sample((2000,))  # (2000, B)
    chosen = np.take_along_axis(obs["action_mask"], samples.numpy().T, axis=1)
    assert chosen.shape == (len(prefs), 2000) and (chosen == 1).all()


def test_permutation_equivariance_over_items(obs_batch):
    obs, prefs = obs_batch
    net = _net(1)
    k = obs["item_mask"].shape[1] // 5
    perm_items = np.random.default_rng(3).permutation(k)
    perm = (perm_items[:, None] * 5 + np.arange(5)).ravel()
    permuted = {
        key: (v[:, perm] if v.ndim >= 2 and v.shape[1] == 5 * k else v) for key, v in obs.items()
    }
    with torch.no_grad():
        a, va = net(obs_to_tensors(obs, prefs))
        b, vb = net(obs_to_tensors(permuted, prefs))
    assert torch.allclose(a[:, perm], b, atol=1e-5)
    assert torch.allclose(va, vb, atol=1e-5)


def test_padding_is_ignored(obs_batch):
    obs, prefs = obs_batch
    net = _net(2)
    noisy = {k: v.copy() for k, v in obs.items()}
    noisy["ems"][noisy["ems_mask"] == 0] = 7.0  # garbage in padded EMS slots
    with torch.no_grad():
        a, va = net(obs_to_tensors(obs, prefs))
        b, vb = net(obs_to_tensors(noisy, prefs))
    assert torch.allclose(a, b, atol=1e-5) and torch.allclose(va, vb, atol=1e-5)


def test_any_buffer_size_same_weights():
    from step_sim.rl.features import single_obs_to_tensors
    from tests.rl.conftest import synthetic_obs

    net = _net()
    for k in (1, 3, 5, 10):
        obs = synthetic_obs(np.random.default_rng(k), k=k)
        logits, _ = net(single_obs_to_tensors(obs, np.array([0.5, 0.5])))
        assert logits.shape == (1, 5 * k)


def test_preference_changes_output(obs_batch):
    obs, _ = obs_batch
    net = _net()
    n = obs["ems"].shape[0]
    with torch.no_grad():
        a, _ = net(obs_to_tensors(obs, np.tile([[1.0, 0.0]], (n, 1))))
        b, _ = net(obs_to_tensors(obs, np.tile([[0.0, 1.0]], (n, 1))))
    finite = torch.isfinite(a)
    assert not torch.allclose(a[finite], b[finite])


def test_traced_matches_eager_across_shapes(obs_batch):
    from step_sim.rl.features import single_obs_to_tensors
    from step_sim.rl.networks import traced
    from tests.rl.conftest import synthetic_obs

    obs, prefs = obs_batch
    net = _net(4)
    fast = traced(net, obs_to_tensors(obs, prefs))
    for k in (1, 5):
        o = synthetic_obs(np.random.default_rng(10 + k), k=k, n_ems=12)
        b = single_obs_to_tensors(o, np.array([0.3, 0.7]))
        with torch.no_grad():
            assert torch.allclose(fast(b)[0], net(b)[0], atol=1e-5)
    empty = {k: v.copy() for k, v in obs.items()}
    empty["ems_mask"][:] = 0  # every EMS padded: must stay finite, not NaN
    with torch.no_grad():
        _, v = fast(obs_to_tensors(empty, prefs))
    assert torch.isfinite(v).all()


def test_face_feature_network_needs_its_features(obs_batch):
    import pytest

    from step_sim.errors import ConfigError

    obs, prefs = obs_batch
    torch.manual_seed(0)
    net = StepNet(ModelConfig(d_model=16, n_blocks=1, n_heads=2, face_features=2)).eval()
    with pytest.raises(ConfigError, match="face_features"):
        net(obs_to_tensors(obs, prefs))
    feats = np.random.default_rng(0).integers(0, 20, (*obs["action_mask"].shape, 2))
    with torch.no_grad():
        a, _ = net(obs_to_tensors({**obs, "face_features": feats}, prefs))
        b, _ = net(obs_to_tensors({**obs, "face_features": feats * 0}, prefs))
    live = obs["action_mask"] == 1
    assert not torch.allclose(a[torch.as_tensor(live)], b[torch.as_tensor(live)])


def test_a_network_widened_to_the_key_margin_computes_what_it_did(obs_batch):
    """Two face features widened to three with a zero column: same logits and values for
    any margin; the two-feature network reads only the first two columns."""
    from step_sim.rl.networks import widen_face_features

    obs, prefs = obs_batch
    torch.manual_seed(0)
    small = StepNet(ModelConfig(d_model=16, n_blocks=1, n_heads=2, face_features=2)).eval()
    wide = StepNet(ModelConfig(d_model=16, n_blocks=1, n_heads=2, face_features=3)).eval()
    wide.load_state_dict(widen_face_features(small.state_dict(), 3))
    rng = np.random.default_rng(1)
    feats = rng.integers(0, 20, (*obs["action_mask"].shape, 3)).astype(np.float32)
    batch = obs_to_tensors({**obs, "face_features": feats}, prefs)
    with torch.no_grad():
        (a, va), (b, vb) = small(batch), wide(batch)
    torch.testing.assert_close(a, b)
    torch.testing.assert_close(va, vb)


def test_written_out_attention_is_the_modules_attention():
    """_Attn.attend computes what nn.MultiheadAttention's own forward does with its
    weights (self- and cross-attention, padded keys), so checkpoints mean the same."""
    from step_sim.rl.networks import _Attn

    torch.manual_seed(0)
    layer = _Attn(ModelConfig(d_model=32, n_heads=4))
    x, kv = torch.randn(3, 5, 32), torch.randn(3, 7, 32)
    pad = torch.zeros(3, 7, dtype=torch.bool)
    pad[0, 4:], pad[2, 1:] = True, True
    for q, k, p in ((x, x, pad[:, :5]), (x, kv, pad)):
        want, _ = layer.attn(q, k, k, key_padding_mask=p, need_weights=False)
        torch.testing.assert_close(layer.attend(q, k, p), want, atol=1e-6, rtol=1e-5)
    want, _ = layer.attn(x, kv, kv, key_padding_mask=pad, need_weights=False)
    assert not torch.allclose(layer.attend(x, kv, torch.zeros_like(pad)), want, atol=1e-3)


def test_the_acting_trace_follows_the_modules_parameters(obs_batch):
    """A learner acts through the trace while SGD and resumes change the module's weights
    in place: the trace must compute what the module computes after each change."""
    from step_sim.rl.networks import acting_trace

    torch.manual_seed(0)
    net = StepNet(ModelConfig(d_model=16, n_blocks=1, n_heads=2))
    batch = obs_to_tensors(*obs_batch)
    trace = acting_trace(net, batch)
    assert trace is not net
    with torch.no_grad():
        before = trace(batch)[1].clone()
        for p in net.parameters():
            p.mul_(1.5)
        torch.testing.assert_close(trace(batch)[1], net(batch)[1])
        assert not torch.allclose(trace(batch)[1], before)
        net.load_state_dict(StepNet(net.cfg).state_dict())
        torch.testing.assert_close(trace(batch)[1], net(batch)[1])
