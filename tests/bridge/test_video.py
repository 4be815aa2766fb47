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
