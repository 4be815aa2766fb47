"""The caption band of the episode video (pure image work: no GL needed)."""

import numpy as np

from step_sim.bridge.video import VIDEO_SIZE, overlay


def test_overlay_writes_text_on_a_dark_band_and_keeps_the_frame_size():
    w, h = VIDEO_SIZE
    frame = np.full((h, w, 3), 200, np.uint8)
    out = overlay(frame, ["item 3  face front  level 1", "last: item 2 top L0: 4.10 s, placed"])
    assert out.shape == (h, w, 3) and out.dtype == np.uint8
    band = out[:40]
    assert band.min() < 120 and band.max() > 240  # darkened band with white text
    np.testing.assert_array_equal(out[100:], frame[100:])  # below the band untouched
    assert frame.max() == 200  # the input is not modified


def test_the_video_frame_puts_the_bin_view_beside_the_overview():
    import pytest

    from step_sim import sim
    from step_sim.bridge.video import BIN_PANEL_WIDTH, LEGACY_STYLE, VIDEO_STYLE, compose_frame
    from step_sim.errors import ConfigError
    from step_sim.sim.boxes import FACES, BoxSpec

    e = sim.load("pack_buffer1", specs=[BoxSpec(0, (2, 2, 2), dict.fromkeys(FACES, 0))])
    e.reset()
    try:
        legacy = compose_frame(e.physics, LEGACY_STYLE, (160, 120))
    except ConfigError as exc:  # pragma: no cover - depends on the host's GL stack
        pytest.skip(f"no headless GL here: {exc}")
    fast = compose_frame(e.physics, VIDEO_STYLE, (160, 120))
    assert legacy.shape == (120, 160, 3)
    assert fast.shape == (120, 160 + BIN_PANEL_WIDTH, 3)
    assert fast[:, 160:].std() > 5  # the bin view is not blank
