"""compare.py: metrics on 0-255, NVIDIA FLIP, tolerances and the pictures of a difference."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shadertoy_cli.golden import compare


def grey(w: int = 32, h: int = 16, v: int = 100, alpha: bool = True) -> np.ndarray:
    a = np.full((h, w, 4 if alpha else 3), v, np.uint8)
    if alpha:
        a[..., 3] = 255
    return a


def test_identical_frames_measure_zero_and_pass_even_exact():
    a = grey()
    c = compare.compare(a, a.copy(), compare.Tolerance.exact())
    assert c.passed and c.summary() == ""
    assert c.metrics == compare.Metrics(0, 0.0, 0, 32 * 16, 0, 0.0)


def test_one_pixel_changed_gives_exact_metrics():
    a, b = grey(), grey()
    b[3, 5, 0] = 140  # one channel of one pixel, +40
    m, fmap = compare.measure(a, b, threshold=2)
    assert m.max_abs == 40
    assert m.rmse == pytest.approx(math.sqrt(40 ** 2 / (32 * 16 * 3)))
    assert (m.differing, m.pixels, m.fraction) == (1, 512, 1 / 512)
    assert fmap is not None and fmap.shape == (16, 32)
    assert 0 < m.flip_mean < 0.01
    assert m.flip_mean == pytest.approx(float(fmap.mean()), rel=1e-4)


def test_threshold_decides_which_pixels_differ():
    a, b = grey(), grey()
    b[0, :10, 1] += 2  # ten pixels differ by exactly the threshold: not counted
    b[1, :4, 2] += 3   # four beyond it
    m, _ = compare.measure(a, b, threshold=2)
    assert (m.differing, m.max_abs) == (4, 3)


def test_alpha_is_not_compared():
    a, b = grey(), grey()
    b[..., 3] = 0
    assert compare.compare(a, b, compare.Tolerance.exact()).passed


def test_size_mismatch_is_its_own_error():
    c = compare.compare(grey(32, 16), grey(16, 8))
    assert not c.passed and c.metrics is None
    assert c.summary() == "size mismatch: the reference is 32x16, the render is 16x8"


def test_failures_name_metric_value_and_tolerance():
    a, b = grey(), grey()
    b[:8] = 110  # half the pixels +10 on every channel
    c = compare.compare(a, b, compare.Tolerance())
    assert [f.metric for f in c.failures] == ["rmse", "max_differing", "flip_mean"]
    assert c.summary() == ("rmse 7.071 > 1.500; differing pixels (> 2/255) 50% > 0.5%; "
                           f"flip_mean {c.metrics.flip_mean:.4f} > 0.0300")
    loose = compare.Tolerance(rmse=8, max_fraction=None, flip_mean=None, max_abs=9)
    assert compare.compare(a, b, loose).summary() == "max_abs 10 > 9"


def test_tolerance_keys_round_trip():
    t = compare.Tolerance().updated({"rmse": 3.0, "max_differing": 0.01, "flip_mean": None})
    assert t.as_keys() == {"max_abs": None, "rmse": 3.0, "pixel_threshold": 2.0,
                           "max_differing": 0.01, "flip_mean": None}


def test_flip_of_one_lsb_noise_is_not_small():
    # why flip_mean's default is loose: FLIP scores invisible +-1/255 noise above 0.01
    rng = np.random.default_rng(0)
    a = grey(64, 64, 128, alpha=False)
    b = (a.astype(int) + rng.integers(-1, 2, a.shape)).astype(np.uint8)
    assert 0.01 < compare.flip_error(a, b)[1] < compare.Tolerance().flip_mean


def test_heatmap_colours():
    a, b = grey(4, 1, 0, alpha=False), grey(4, 1, 0, alpha=False)
    b[0, 1, 0] = 2    # within the threshold: blue
    b[0, 2, 0] = 3    # just beyond: red end of the ramp
    b[0, 3, :] = 255  # as far as can be: white
    h = compare.heatmap(a, b, threshold=2)
    assert h[0, 0].tolist() == [0, 0, 0]
    assert h[0, 1].tolist() == [40, 110, 230]
    assert h[0, 2, 0] > 150 and h[0, 2, 1] < 60
    assert h[0, 3].tolist() == [255, 255, 255]


def test_triptych_magnifies_small_frames_and_keeps_three_panels():
    a, b = grey(40, 20), grey(40, 20, 120)
    t = compare.triptych(a, b, "title", ("expected", "actual", "difference"))
    assert t.dtype == np.uint8 and t.shape[2] == 3
    # 4x magnified panels (160 wide) side by side with 8 px gaps
    assert t.shape[1] == 8 + 3 * (160 + 8)
    assert (t[26 + 40, 8 + 80] == [100, 100, 100]).all()       # expected panel
    assert (t[26 + 40, 8 + 168 + 80] == [120, 120, 120]).all()  # actual panel
