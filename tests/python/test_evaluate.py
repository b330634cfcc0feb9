"""segstereo.evaluate: hand-computed cases, and agreement with plain numpy on real data."""

from __future__ import annotations

import math

import numpy as np
import pytest

import segstereo
from segstereo.metrics import METRIC_KEYS, downsample_disparity, metric_label
from conftest import data_path

INF = np.inf


def f32(rows):
    return np.array(rows, dtype=np.float32)


def test_hand_computed_small_case():
    gt = f32([[10, 10, 10, 10], [20, 20, INF, 40]])
    d = f32([[10.25, 10.75, 11.5, INF], [23.5, 16, 5, 40.125]])
    # 7 evaluated pixels; errors 0.25 0.75 1.5 (invalid) 3.5 4 0.125.
    r = segstereo.evaluate(d, gt)
    assert r.n == 7 and r.n_valid == 6
    assert r.bad0_5 == pytest.approx(100 * 5 / 7, abs=1e-12)
    assert r.bad1_0 == pytest.approx(100 * 4 / 7, abs=1e-12)
    assert r.bad2_0 == pytest.approx(100 * 3 / 7, abs=1e-12)
    assert r.bad4_0 == pytest.approx(100 * 1 / 7, abs=1e-12)  # 4 is not > 4
    assert r.invalid == pytest.approx(100 / 7, abs=1e-12)
    assert r.density == pytest.approx(600 / 7, abs=1e-12)
    assert r.avgerr == 1.6875                              # 10.125 / 6
    assert r.rms == pytest.approx(math.sqrt(31.140625 / 6), rel=1e-15)
    assert (r.a50, r.a90, r.a95, r.a99) == (0.75, 4.0, 4.0, 4.0)  # ranks 3, 6, 6, 6 of 6
    assert r.d1 == pytest.approx(100 * 3 / 7, abs=1e-12)     # 3.5, 4 (> 3 px and > 5 %) + invalid


def test_d1_needs_both_tests():
    r = segstereo.evaluate(f32([[96, 94, 103.5, 13.5]]), f32([[100, 100, 100, 10]]))
    assert r.d1 == 50.0  # errors 4 (< 5 % of 100), 6 (yes), 3.5 (< 5), 3.5 (> 0.5: yes)


@pytest.mark.parametrize("n,expected", [(1, (1, 1, 1, 1)), (7, (4, 7, 7, 7)), (20, (10, 18, 19, 20)),
                                        (101, (51, 91, 96, 100))])
def test_quantiles_lower_nearest_rank(n, expected):
    values = np.random.default_rng(n).permutation(np.arange(1, n + 1)).astype(np.float32)
    r = segstereo.evaluate(values[None, :], np.zeros((1, n), np.float32))
    assert (r.a50, r.a90, r.a95, r.a99) == expected


def test_mask_uint8_255_only_and_bool():
    gt = f32([[10, 10, 10, 10]])
    d = f32([[10, 15, 15, INF]])
    r = segstereo.evaluate(d, gt, np.array([[255, 128, 0, 255]], np.uint8))
    assert r.n == 2 and r.bad2_0 == 50.0 and r.invalid == 50.0 and r.avgerr == 0.0
    rb = segstereo.evaluate(d, gt, np.array([[True, False, False, True]]))
    assert rb.as_dict() == r.as_dict()
    assert segstereo.evaluate(d, gt).bad2_0 == 75.0


def test_full_resolution_units():
    gt = f32([[10, 10, 10, 30]])
    d = f32([[10.125, 10.25, 10.5, 31.25]])  # errors 0.125 0.25 0.5 1.25
    own = segstereo.evaluate(d, gt, scale=0.25)
    assert own.bad0_5 == 25.0 and own.avgerr == 2.125 / 4
    full = segstereo.evaluate(d, gt, scale=0.25, full_resolution_units=True)  # errors x4: 0.5 1 2 5
    assert (full.bad0_5, full.bad1_0, full.bad2_0, full.bad4_0) == (75.0, 50.0, 25.0, 25.0)
    assert full.avgerr == 8.5 / 4 and full.a50 == 1.0 and full.a99 == 5.0
    assert full.d1 == 0.0  # 5 > 3 but 1.25 < 5 % of 30: the relative test is unscaled


def test_nan_and_nothing_evaluated():
    r = segstereo.evaluate(f32([[1, np.nan, -INF, 1]]), f32([[1, 1, 1, np.nan]]))
    assert r.n == 3 and r.n_valid == 1 and r.invalid == pytest.approx(200 / 3)
    empty = segstereo.evaluate(np.ones((2, 2), np.float32), np.full((2, 2), INF, np.float32))
    assert empty.n == 0 and math.isnan(empty.bad2_0) and math.isnan(empty.avgerr)


def test_result_access():
    r = segstereo.evaluate(f32([[1, 2]]), f32([[1, 1]]))
    d = r.as_dict()
    assert list(d) == list(METRIC_KEYS)
    assert list(METRIC_KEYS) == ["bad0_5", "bad1_0", "bad2_0", "bad4_0", "invalid", "density", "avgerr", "rms",
                                 "a50", "a90", "a95", "a99", "d1", "n", "n_valid"]
    for k in METRIC_KEYS:
        assert d[k] == getattr(r, k) == r[k]
    assert r["bad2.0"] == r.bad2_0 and r["A90"] == r.a90 and r["D1"] == r.d1
    assert metric_label("bad0_5") == "bad0.5" and metric_label("a99") == "A99"
    with pytest.raises(KeyError, match="bad3"):
        r["bad3"]
    assert "bad2.0" in repr(r)


def test_bad_inputs():
    a = np.zeros((3, 4), np.float32)
    with pytest.raises(ValueError, match="same size"):
        segstereo.evaluate(a, np.zeros((3, 5), np.float32))
    with pytest.raises(ValueError, match="same size"):
        segstereo.evaluate(a, a, np.zeros((2, 4), np.uint8))
    with pytest.raises(TypeError, match="float32"):
        segstereo.evaluate(a.astype(np.float64), a)
    with pytest.raises(TypeError, match="uint8"):
        segstereo.evaluate(a, a, np.zeros((3, 4), np.float32))
    with pytest.raises(TypeError):
        segstereo.evaluate(np.zeros((3, 4, 3), np.float32), a)
    with pytest.raises(ValueError, match="empty"):
        segstereo.evaluate(np.zeros((0, 4), np.float32), np.zeros((0, 4), np.float32))
    with pytest.raises(ValueError, match="scale"):
        segstereo.evaluate(a, a, scale=0.0)
    with pytest.raises(TypeError):
        segstereo.evaluate(a, a, None, 0.5)  # scale is keyword-only


def test_non_contiguous_inputs_equal_contiguous():
    rng = np.random.default_rng(5)
    gt = rng.uniform(0, 50, (9, 11)).astype(np.float32)
    gt[::4, ::3] = INF
    d = (gt + rng.normal(0, 2, gt.shape)).astype(np.float32)
    d[1::5] = INF
    m = np.array([0, 128, 255, 255], np.uint8)[rng.integers(0, 4, gt.shape)]
    for view in (lambda a: a[::-1], lambda a: a[:, ::-1], lambda a: a[::2, 1::3], lambda a: a.T.copy().T):
        r = segstereo.evaluate(view(d), view(gt), view(m))
        c = segstereo.evaluate(*(np.ascontiguousarray(view(x)) for x in (d, gt, m)))
        assert r.n > 0 and r.as_dict() == c.as_dict()


# ---------------------------------------------------------------------------
# Independent numpy implementation, compared on a real scene
# ---------------------------------------------------------------------------


def numpy_metrics(disp, gt, mask=None, scale=1.0, full_res=False):
    """docs/METRICS.md, written again in plain numpy."""
    ev = np.isfinite(gt)
    if mask is not None:
        ev &= mask == 255
    d = disp[ev].astype(np.float64)
    g = gt[ev].astype(np.float64)
    valid = np.isfinite(d)
    raw = np.abs(d[valid] - g[valid])
    e = raw * (1.0 / scale if full_res else 1.0)
    n, nv = ev.sum(), valid.sum()
    out = {}
    for key, t in (("bad0_5", 0.5), ("bad1_0", 1.0), ("bad2_0", 2.0), ("bad4_0", 4.0)):
        out[key] = 100.0 * ((n - nv) + (e > t).sum()) / n
    out["invalid"] = 100.0 * (n - nv) / n
    out["density"] = 100.0 * nv / n
    out["avgerr"] = e.mean()
    out["rms"] = np.sqrt((e * e).mean())
    s = np.sort(e)
    for key, p in (("a50", 50), ("a90", 90), ("a95", 95), ("a99", 99)):
        out[key] = s[(p * nv + 99) // 100 - 1]
    out["d1"] = 100.0 * ((n - nv) + ((e > 3) & (raw > 0.05 * np.abs(g[valid]))).sum()) / n
    out["n"], out["n_valid"] = int(n), int(nv)
    return out


@pytest.mark.parametrize("full_res", [False, True])
def test_agrees_with_numpy_on_a_real_scene(full_res):
    scene_dir = data_path("middlebury2014_Q/Adirondack")
    gt = segstereo.read_pfm(scene_dir / "disp0GT.pfm")
    mask = segstereo.read_image(scene_dir / "mask0nocc.png", "grey")
    left, right = segstereo.read_image(scene_dir / "im0.png"), segstereo.read_image(scene_dir / "im1.png")
    disp = segstereo.baselines.sgbm(left, right, 73)
    assert np.isposinf(disp).any()  # the comparison must include invalid predictions
    got = segstereo.evaluate(disp, gt, mask, scale=0.25, full_resolution_units=full_res).as_dict()
    want = numpy_metrics(disp, gt, mask, 0.25, full_res)
    assert got["n"] == want["n"] and got["n_valid"] == want["n_valid"]
    for k in ("bad0_5", "bad1_0", "bad2_0", "bad4_0", "invalid", "density", "d1", "a50", "a90", "a95", "a99"):
        assert got[k] == want[k], k  # counts and order statistics: bit-identical
    for k in ("avgerr", "rms"):
        assert got[k] == pytest.approx(want[k], rel=1e-12), k  # summation order differs


def test_numpy_quantile_equivalence():
    # The documented method equals numpy's inverted_cdf (away from floating-point ties).
    e = np.random.default_rng(9).exponential(1.0, 1003)
    d = e.astype(np.float32)
    r = segstereo.evaluate(d[None, :], np.zeros((1, d.size), np.float32))
    for key, p in (("a50", 0.5), ("a90", 0.9), ("a95", 0.95), ("a99", 0.99)):
        assert r[key] == np.quantile(d.astype(np.float64), p, method="inverted_cdf")


# ---------------------------------------------------------------------------
# 2x downsampling (the H-vs-Q rule)
# ---------------------------------------------------------------------------


def test_downsample_disparity_hand_computed():
    d = f32([[1, 3, 5, INF, INF, INF, 9],
             [5, 7, INF, INF, INF, 2, 9],
             [8, 8, 1, 2, 3, 4, 9]])
    out = downsample_disparity(d)
    # Blocks: (1+3+5+7)/4 = 4; {5} alone: invalid; {2} alone: invalid. Odd row/column dropped.
    assert out.shape == (1, 3) and out.dtype == np.float32
    assert out[0, 0] == 4.0 and np.isposinf(out[0, 1]) and np.isposinf(out[0, 2])
    two = downsample_disparity(f32([[1, INF], [INF, 2]]))
    assert two[0, 0] == 1.5  # two finite values are enough
    assert downsample_disparity(f32([[1, 2, 3], [4, 5, 6], [7, 8, 9]]), 3)[0, 0] == 5.0


def test_downsample_disparity_errors():
    with pytest.raises(TypeError):
        downsample_disparity(np.zeros((4, 4), np.float64))
    with pytest.raises(ValueError):
        downsample_disparity(np.zeros((4, 4), np.float32), 0)
    with pytest.raises(ValueError):
        downsample_disparity(np.zeros((1, 4), np.float32))
    # Big-endian float32: the message names the byte order, not the type.
    with pytest.raises(TypeError, match="byte order"):
        downsample_disparity(np.zeros((4, 4), ">f4"))
