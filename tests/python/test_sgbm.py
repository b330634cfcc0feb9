"""segstereo.baselines.sgbm: the OpenCV StereoSGBM baseline from Python."""

from __future__ import annotations

import numpy as np
import pytest

import segstereo
from segstereo import _core
from segstereo.baselines import SGBM_OPTIONS, sgbm
from conftest import data_path


def shifted_pair(h=40, w=120, shift=7, channels=3, seed=0):
    """Blocky random texture; right(x) = left(x + shift), i.e. disparity `shift` everywhere."""
    rng = np.random.default_rng(seed)
    cells = rng.integers(0, 256, ((h + 1) // 2, (w + shift + 1) // 2, channels)).astype(np.uint8)
    wide = np.repeat(np.repeat(cells, 2, axis=0), 2, axis=1)[:h, : w + shift]
    if channels == 1:
        wide = wide[:, :, 0]
    return np.ascontiguousarray(wide[:, :w]), np.ascontiguousarray(wide[:, shift: shift + w])


def test_recovers_a_constant_shift():
    left, right = shifted_pair()
    d = sgbm(left, right, 16)
    assert d.dtype == np.float32 and d.shape == left.shape[:2]
    assert np.mean(np.abs(d[:, 16:] - 7) <= 0.5) > 0.9
    finite = d[np.isfinite(d)]
    assert not np.isnan(d).any() and not np.isneginf(d).any()
    assert finite.min() >= 0 and finite.max() <= 15


def test_ndisp_is_rounded_up_to_sixteen():
    o = _core.SgbmOptions()
    for n, expected in ((1, 16), (16, 16), (17, 32), (73, 80)):
        o.ndisp = n
        assert o.num_disparities() == expected
    left, right = shifted_pair(shift=20)
    # 17 searches the same 32 disparities as 32 does.
    assert np.array_equal(sgbm(left, right, 17), sgbm(left, right, 32), equal_nan=True)
    assert not np.array_equal(sgbm(left, right, 17), sgbm(left, right, 16), equal_nan=True)


def test_options_are_passed_through():
    left, right = shifted_pair(channels=1)
    base = sgbm(left, right, 16)
    assert not np.array_equal(base, sgbm(left, right, 16, block_size=9))
    assert not np.array_equal(base, sgbm(left, right, 16, pad_left=False))
    assert np.isposinf(sgbm(left, right, 16, pad_left=False)[:, :15]).all()
    assert np.array_equal(sgbm(left, right, 16, mode="hh"), sgbm(left, right, 16, mode=_core.SgbmMode.HH))
    d = sgbm(left, right, 16, min_disparity=4)
    assert np.nanmin(d[np.isfinite(d)]) >= 4
    assert set(SGBM_OPTIONS) == {"block_size", "p1", "p2", "uniqueness_ratio", "disp12_max_diff",
                                 "speckle_window_size", "speckle_range", "pre_filter_cap", "mode", "pad_left"}
    assert SGBM_OPTIONS["block_size"] == 5 and SGBM_OPTIONS["mode"] == _core.SgbmMode.SGBM


def test_non_contiguous_and_uint16_inputs():
    left, right = shifted_pair()
    ref = sgbm(left, right, 16)
    # The same pixels in wider rows (a padded stride): identical output.
    wl = np.zeros((40, 140, 3), np.uint8)
    wr = np.zeros((40, 140, 3), np.uint8)
    wl[:, 10:130], wr[:, 10:130] = left, right
    assert np.array_equal(sgbm(wl[:, 10:130], wr[:, 10:130], 16), ref)
    # Channel-reversed views (BGR) are copied once and give a valid result too.
    assert np.array_equal(sgbm(left[:, :, ::-1], right[:, :, ::-1], 16),
                          sgbm(np.ascontiguousarray(left[:, :, ::-1]), np.ascontiguousarray(right[:, :, ::-1]), 16))
    # uint16 with the same content (x257, full range) matches uint8.
    l16, r16 = left.astype(np.uint16) * 257, right.astype(np.uint16) * 257
    l16[0, 0, 0], left2 = 65535, left.copy()
    left2[0, 0, 0] = 255
    assert np.array_equal(sgbm(l16, r16, 16), sgbm(left2, right, 16))


def test_bad_inputs():
    left, right = shifted_pair()
    with pytest.raises(ValueError, match="same size"):
        sgbm(left, right[:-1], 16)
    with pytest.raises(ValueError, match="channel"):
        sgbm(left, right[:, :, 0], 16)
    with pytest.raises(TypeError, match="uint8 or uint16"):
        sgbm(left.astype(np.int32), right.astype(np.int32), 16)
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        sgbm(left.astype(np.float32), right.astype(np.float32), 16)
    with pytest.raises(ValueError, match="ndisp"):
        sgbm(left, right, 0)
    with pytest.raises(TypeError, match="ndisp"):
        sgbm(left, right, 16.5)
    with pytest.raises(ValueError, match="block_size"):
        sgbm(left, right, 16, block_size=4)
    with pytest.raises(TypeError, match="unknown option 'blocksize'"):
        sgbm(left, right, 16, blocksize=5)
    with pytest.raises(ValueError, match="mode"):
        sgbm(left, right, 16, mode="fast")
    with pytest.raises(ValueError, match="uniqueness_ratio"):
        sgbm(left, right, 16, uniqueness_ratio=200)


def test_plausible_on_adirondack_q():
    scene = segstereo.load_scene(data_path("middlebury2014_Q/Adirondack"))
    d = sgbm(scene.left, scene.right, scene.ndisp)
    r = scene.score(d)
    assert r.bad2_0 < 30.0  # OpenCV SGBM is far better than chance here (about 10 %)
    assert 0.0 < r.invalid < 20.0
    assert np.isposinf(d).any() and not np.isnan(d).any()
    finite = d[np.isfinite(d)]
    assert finite.min() >= 0 and finite.max() < 80  # inside the searched 0..79


def test_threads_give_the_same_result():
    # The GIL is released during the call; concurrent calls must not disturb each other.
    from concurrent.futures import ThreadPoolExecutor

    left, right = shifted_pair()
    ref = sgbm(left, right, 16)
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda _: sgbm(left, right, 16), range(8)))
    assert all(np.array_equal(r, ref) for r in results)


def test_opencv_call_is_the_wrapper_without_its_conversions():
    """sgbm_opencv (what the speed benchmark measures SGBM by) gives the
    wrapper's unpadded disparities in OpenCV's fixed point."""
    from segstereo.baselines import sgbm_opencv
    for channels in (1, 3):
        left, right = shifted_pair(shift=5, channels=channels, seed=channels)
        ref = sgbm(left, right, 16, min_disparity=1, pad_left=False)
        raw = sgbm_opencv(left, right, 16, min_disparity=1)
        assert raw.dtype == np.int16 and raw.shape == left.shape[:2]
        valid = np.isfinite(ref)
        assert valid.mean() > 0.5
        np.testing.assert_array_equal(raw[valid] / 16.0, ref[valid])
        assert (raw[~valid] < 16).all()  # below min_disparity * 16: no match
    # A column-strided view (the binding copies it) gives the same.
    left, right = shifted_pair(w=240, shift=5)
    np.testing.assert_array_equal(sgbm_opencv(left[:, ::2], right[:, ::2], 16),
                                  sgbm_opencv(np.ascontiguousarray(left[:, ::2]), np.ascontiguousarray(right[:, ::2]), 16))


def test_opencv_call_refuses_what_it_would_have_to_convert():
    from segstereo.baselines import sgbm_opencv
    left, right = shifted_pair()
    with pytest.raises(ValueError, match="pad_left"):
        sgbm_opencv(left, right, 16, pad_left=True)
    with pytest.raises(TypeError, match="uint8"):
        sgbm_opencv(left.astype(np.uint16), right.astype(np.uint16), 16)
    four = np.dstack([left, left[:, :, :1]])
    with pytest.raises(TypeError, match="1 or 3"):
        sgbm_opencv(four, four, 16)
    with pytest.raises(ValueError, match="positive strides"):
        sgbm_opencv(left[::-1], right[::-1], 16)
    with pytest.raises(ValueError):
        sgbm_opencv(left, right[:-1], 16)
    with pytest.raises(TypeError, match="unknown option"):
        sgbm_opencv(left, right, 16, blocksize=5)
