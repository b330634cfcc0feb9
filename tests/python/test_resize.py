"""segstereo._core.resize (cv::resize in segstereo's conventions)."""

from __future__ import annotations

import numpy as np
import pytest

from segstereo import _core

MODES = ("nearest", "linear", "cubic", "area")


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.float32])
@pytest.mark.parametrize("channels", [None, 3, 4])
def test_sizes_dtypes_channels(dtype, channels):
    shape = (5, 7) if channels is None else (5, 7, channels)
    img = (np.arange(np.prod(shape)) % 200).astype(dtype).reshape(shape)
    for mode in MODES:
        out = _core.resize(img, 13, 4, mode)
        assert out.dtype == dtype
        assert out.shape == ((4, 13) if channels is None else (4, 13, channels))
        assert out.flags.c_contiguous


def test_default_is_linear_and_keyword_arguments():
    rng = np.random.default_rng(0)
    img = rng.integers(0, 256, (6, 9, 3), dtype=np.uint8)
    assert np.array_equal(_core.resize(img, 20, 11), _core.resize(img, width=20, height=11, interpolation="linear"))
    assert not np.array_equal(_core.resize(img, 20, 11, "linear"), _core.resize(img, 20, 11, "nearest"))


def test_nearest_integer_upscale_equals_repetition():
    rng = np.random.default_rng(1)
    img = rng.integers(0, 65535, (4, 5, 3), dtype=np.uint16)
    for f in (2, 3):
        rep = np.repeat(np.repeat(img, f, axis=0), f, axis=1)
        assert np.array_equal(_core.resize(img, 5 * f, 4 * f, "nearest"), rep)


def test_linear_is_centre_aligned_so_disparities_scale_by_the_width_ratio():
    w, w_out = 20, 50
    ramp = np.tile(np.arange(w, dtype=np.float32), (3, 1))
    out = _core.resize(ramp, w_out, 3, "linear")
    x = np.arange(2, w_out - 2)
    assert out[1, 2:-2] == pytest.approx((x + 0.5) * w / w_out - 0.5, abs=1e-4)


def test_non_finite_float_becomes_inf_not_nan():
    d = np.full((16, 16), 10.0, np.float32)
    d[3, 3] = np.inf
    d[12, 12] = np.nan
    for mode in MODES:
        out = _core.resize(d, 32, 32, mode)
        assert not np.isnan(out).any()
        assert np.isinf(out[7, 7]) and np.isinf(out[24, 24])
        assert out[20, 6] == 10.0
        finite = out[np.isfinite(out)]
        assert np.allclose(finite, 10.0, atol=1e-4)


def test_non_contiguous_input_gives_the_same_result():
    rng = np.random.default_rng(2)
    img = rng.integers(0, 256, (9, 12, 3), dtype=np.uint8)
    ref = _core.resize(img, 17, 5, "cubic")
    flipped = np.ascontiguousarray(img[::-1])[::-1]    # negative row stride
    assert np.array_equal(_core.resize(flipped, 17, 5, "cubic"), ref)
    padded = np.zeros((9, 20, 3), np.uint8)
    padded[:, :12] = img
    assert np.array_equal(_core.resize(padded[:, :12], 17, 5, "cubic"), ref)
    mirrored = np.ascontiguousarray(img[:, ::-1])[:, ::-1]  # negative pixel stride: copied
    assert np.array_equal(_core.resize(mirrored, 17, 5, "cubic"), ref)


def test_errors():
    img = np.zeros((4, 4), np.uint8)
    with pytest.raises(ValueError, match="at least 1x1"):
        _core.resize(img, 0, 4)
    with pytest.raises(ValueError, match="at least 1x1"):
        _core.resize(img, 4, -2)
    with pytest.raises(ValueError, match="interpolation 'bilinear'.*nearest, linear, cubic, area"):
        _core.resize(img, 2, 2, "bilinear")
    for dtype in (np.int32, np.float64, np.bool_, np.int8):
        with pytest.raises(TypeError, match="uint8, uint16, float32"):
            _core.resize(np.zeros((4, 4), dtype), 2, 2)
    with pytest.raises(TypeError, match="channels"):
        _core.resize(np.zeros((4, 4, 2), np.uint8), 2, 2)
    with pytest.raises(TypeError):
        _core.resize(np.zeros(16, np.uint8), 2, 2)  # rank 1
    with pytest.raises(ValueError):
        _core.resize(np.zeros((0, 4), np.uint8), 2, 2)
    with pytest.raises(TypeError):
        _core.resize([[1, 2], [3, 4]], 2, 2)  # not an array


def test_resize_scene_scales_gt_ndisp_and_calib():
    import segstereo
    from segstereo import synth

    s = synth.scene(60, 40, seed=3)
    scene = segstereo.Scene(name="t", dataset="synth", path=segstereo.scenes.Path("."), left=s.left, right=s.right,
                            gt=s.gt, mask=s.mask, calib=s.calib, ndisp=s.ndisp, scale=1.0)
    big = segstereo.resize_scene(scene, 120, 80)
    assert big.left.shape == (80, 120, 3) and big.left.dtype == np.uint8 and big.name == "t@120x80"
    assert np.array_equal(big.gt, np.repeat(np.repeat(s.gt, 2, 0), 2, 1) * np.float32(2))
    assert np.array_equal(big.mask, np.repeat(np.repeat(s.mask, 2, 0), 2, 1))
    assert big.ndisp == 2 * s.ndisp and big.scale == 2.0
    assert big.calib["cam0"][0, 0] == 2 * s.calib["cam0"][0, 0] and big.calib["width"] == 120
    assert big.calib["cam0"][1, 2] == (s.calib["cam0"][1, 2] + 0.5) * 2 - 0.5  # pixel centres move
    # Enlarged images are interpolated, not repeated pixels.
    assert not np.array_equal(big.left, np.repeat(np.repeat(s.left, 2, 0), 2, 1))
    small = segstereo.resize_scene(scene, 30, 20)
    assert small.left.shape == (20, 30, 3) and small.ndisp == int(np.ceil(s.ndisp / 2))
    with pytest.raises(ValueError, match="at least 1x1"):
        segstereo.resize_scene(scene, 0, 20)
