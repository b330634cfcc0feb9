"""Tests of segstereo.segment / segment_overlay / LineSegmenter (the Python side of the segmenter)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import segstereo

DATA = Path(os.environ.get("SEGSTEREO_DATA", Path(__file__).resolve().parents[2] / ".." / "shared" / "data"))


def blobs(h: int, w: int, channels: int = 0, dtype=np.uint8, seed: int = 0) -> np.ndarray:
    """Piecewise-constant discs on a background plus small noise: many merges and splits."""
    rng = np.random.default_rng(seed)
    top = np.iinfo(dtype).max
    shape = (h, w) if channels == 0 else (h, w, channels)
    img = np.full(shape, top // 2, dtype=np.int64)
    yy, xx = np.mgrid[0:h, 0:w]
    for _ in range(8):
        cy, cx, r = rng.uniform(0, h), rng.uniform(0, w), rng.uniform(2, (h + w) / 4)
        inside = (yy - cy) ** 2 + (xx - cx) ** 2 < r * r
        img[inside] = rng.integers(0, top + 1, size=channels or None)
    img += rng.integers(-top // 60, top // 60 + 1, size=shape)
    return np.clip(img, 0, top).astype(dtype)


def label_adjacency(labels: np.ndarray, connectivity: int) -> set:
    """Pairs (a, b), a < b, of labels of touching pixels."""
    pairs = set()

    def add(a, b):
        m = a != b
        lo, hi = np.minimum(a[m], b[m]), np.maximum(a[m], b[m])
        pairs.update(zip(lo.tolist(), hi.tolist()))

    add(labels[:, 1:], labels[:, :-1])
    add(labels[1:, :], labels[:-1, :])
    if connectivity == 8:
        add(labels[1:, 1:], labels[:-1, :-1])
        add(labels[1:, :-1], labels[:-1, 1:])
    return pairs


def assert_same_segmentation(a: segstereo.Segmentation, b: segstereo.Segmentation) -> None:
    assert len(a) == len(b)
    for key in ("id", "y0", "y1", "x_min", "x_max", "area", "sum", "sum_sq", "sum_x", "sum_y", "run_count",
                "small", "sample_stride", "edge_offsets", "edge_y", "edge_x_left", "edge_x_right", "edge_left",
                "edge_right", "neighbour_offsets", "earlier_neighbours"):
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key), err_msg=key)
    if a.labels is not None and b.labels is not None:
        np.testing.assert_array_equal(a.labels, b.labels)


# ---------------------------------------------------------------- shapes and dtypes


@pytest.mark.parametrize("channels", [0, 3, 4])
@pytest.mark.parametrize("dtype", [np.uint8, np.uint16])
def test_shapes_and_dtypes(channels, dtype):
    img = blobs(23, 37, channels, dtype)
    seg = segstereo.segment(img)
    n = len(seg)
    assert n > 1
    c = 3 if channels else 1
    assert seg.channels == c
    assert seg.labels.shape == (23, 37) and seg.labels.dtype == np.int32
    for key in ("id", "y0", "y1", "x_min", "x_max", "run_count", "sample_stride"):
        assert getattr(seg, key).shape == (n,) and getattr(seg, key).dtype == np.int32, key
    for key in ("area", "sum_x", "sum_y"):
        assert getattr(seg, key).shape == (n,) and getattr(seg, key).dtype == np.int64, key
    assert seg.sum.shape == (n, c) and seg.sum.dtype == np.int64
    assert seg.sum_sq.shape == (n, c)
    assert seg.mean.shape == (n, c) and seg.mean.dtype == np.float64
    assert seg.var.shape == (n, c)
    assert seg.cx.shape == (n,) and seg.cy.shape == (n,)
    assert seg.small.dtype == np.bool_
    assert seg.edge_offsets.shape == (n + 1,) and seg.edge_offsets[-1] == len(seg.edge_y)
    assert seg.edge_left.dtype == np.float32
    assert seg.neighbour_offsets.shape == (n + 1,) and seg.neighbour_offsets[-1] == len(seg.earlier_neighbours)
    np.testing.assert_array_equal(seg.id, np.arange(n))
    assert seg.stats["segments"] == n
    assert "Segmentation(" in repr(seg)


def test_labels_optional_and_spans():
    img = blobs(20, 30)
    without = segstereo.segment(img, labels=False)
    assert without.labels is None
    assert not hasattr(without, "span_y")
    with_spans = segstereo.segment(img, keep_spans=True)
    assert with_spans.span_offsets[-1] == len(with_spans.span_y) == with_spans.run_count.sum()
    # The spans paint the label image.
    painted = np.full(img.shape, -1, np.int32)
    for i in range(len(with_spans)):
        a, b = with_spans.span_offsets[i], with_spans.span_offsets[i + 1]
        for y, x0, x1 in zip(with_spans.span_y[a:b], with_spans.span_x0[a:b], with_spans.span_x1[a:b]):
            painted[y, x0:x1] = i
    np.testing.assert_array_equal(painted, with_spans.labels)
    assert_same_segmentation(without, segstereo.segment(img))


# ---------------------------------------------------------------- agreement with the C++ properties


@pytest.mark.parametrize("connectivity", [4, 8])
@pytest.mark.parametrize("absorb", [False, True])
def test_descriptors_and_adjacency_match_the_label_image(connectivity, absorb):
    # smoothing 0 on a grey image: the work image is the input, so every sum can be recomputed here.
    img = blobs(31, 43, seed=3)
    seg = segstereo.segment(img, smoothing=0, connectivity=connectivity, absorb_transitions=absorb,
                            min_segment_area=10)
    lab = seg.labels
    n = len(seg)
    assert lab.min() == 0 and lab.max() == n - 1
    area = np.bincount(lab.ravel(), minlength=n)
    np.testing.assert_array_equal(seg.area, area)
    v = img.astype(np.int64).ravel()
    np.testing.assert_array_equal(seg.sum[:, 0], np.bincount(lab.ravel(), weights=v, minlength=n).astype(np.int64))
    np.testing.assert_array_equal(seg.sum_sq[:, 0],
                                  np.bincount(lab.ravel(), weights=v * v, minlength=n).astype(np.int64))
    yy, xx = np.mgrid[0:lab.shape[0], 0:lab.shape[1]]
    np.testing.assert_array_equal(seg.sum_x, np.bincount(lab.ravel(), weights=xx.ravel(), minlength=n))
    np.testing.assert_array_equal(seg.sum_y, np.bincount(lab.ravel(), weights=yy.ravel(), minlength=n))
    for i in range(n):
        ys, xs = np.nonzero(lab == i)
        assert (seg.y0[i], seg.y1[i], seg.x_min[i], seg.x_max[i]) == (ys.min(), ys.max(), xs.min(), xs.max())
    np.testing.assert_allclose(seg.mean[:, 0], seg.sum[:, 0] / seg.area)
    np.testing.assert_array_equal(seg.small, seg.area < 10)
    assert np.all(np.diff(seg.y1) >= 0)  # emission order: by last row
    # Adjacency: symmetrised earlier_neighbours == touching pixels.
    got = {tuple(p) for p in seg.adjacency().tolist()}
    assert got == label_adjacency(lab, connectivity)
    for i in range(n):
        nb = seg.neighbours_of(i)
        assert np.all(nb < i) and np.all(np.diff(nb) > 0)
    # Edge samples: leftmost/rightmost pixel of the segment in the sampled rows.
    for i in range(0, n, max(1, n // 20)):
        e = seg.edges_of(i)
        assert len(e["y"]) > 0
        for y, xl, xr, left, right in zip(e["y"], e["x_left"], e["x_right"], e["left"], e["right"]):
            xs = np.nonzero(lab[y] == i)[0]
            assert (xl, xr) == (xs.min(), xs.max())
            assert xl - 1 <= left <= xl and xr <= right <= xr + 1


@pytest.mark.parametrize("colour", [False, True])
def test_no_edge_samples_changes_only_the_samples(colour):
    img = blobs(40, 50, 3, seed=5)
    with_samples = segstereo.segment(img, colour=colour, edge_samples=2)
    none = segstereo.segment(img, colour=colour, edge_samples=0)
    assert len(none) == len(with_samples) > 1
    np.testing.assert_array_equal(none.sample_stride, 0)
    np.testing.assert_array_equal(none.edge_offsets, 0)
    assert len(none.edge_y) == len(none.edge_left) == 0 and len(none.edges_of(0)["y"]) == 0
    assert len(with_samples.edge_y) >= len(with_samples)
    for key in ("id", "y0", "y1", "x_min", "x_max", "area", "sum", "sum_sq", "sum_x", "sum_y", "run_count",
                "small", "neighbour_offsets", "earlier_neighbours"):
        np.testing.assert_array_equal(getattr(none, key), getattr(with_samples, key), err_msg=key)
    np.testing.assert_array_equal(none.labels, with_samples.labels)
    # Streaming too.
    ls = segstereo.LineSegmenter(img.shape[1], 3, np.uint8, colour=colour, edge_samples=0)
    for row in img:
        ls.push_row(row)
    ls.finish()
    streamed = ls.take()
    np.testing.assert_array_equal(streamed.sample_stride, 0)
    np.testing.assert_array_equal(streamed.area, none.area)


@pytest.mark.parametrize("colour", [False, True])
def test_no_second_moments_changes_only_sum_sq(colour):
    img = blobs(57, 83, channels=3, seed=5)
    a = segstereo.segment(img, colour=colour)
    b = segstereo.segment(img, colour=colour, second_moments=False)
    assert len(a) > 10 and np.count_nonzero(a.sum_sq) == a.sum_sq.size
    assert not b.sum_sq.any() and np.isnan(b.var).all()
    np.testing.assert_array_equal(a.labels, b.labels)
    for key in ("area", "sum", "sum_x", "sum_y", "run_count", "edge_left", "edge_right", "earlier_neighbours"):
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key), err_msg=key)
    s = segstereo.LineSegmenter(img.shape[1], 3, np.uint8, colour=colour, second_moments=False)
    s.push_rows(img)
    s.finish()
    t = s.take()
    assert not t.sum_sq.any() and np.isnan(t.var).all()
    np.testing.assert_array_equal(t.sum, a.sum)


def test_uint16_scaled_equals_uint8():
    img = blobs(25, 40, seed=5)
    a = segstereo.segment(img, smoothing=0, run_threshold=10, step_threshold=20, link_threshold=5)
    b = segstereo.segment(img.astype(np.uint16) * 257, smoothing=0, run_threshold=10, step_threshold=20,
                          link_threshold=5)
    np.testing.assert_array_equal(a.labels, b.labels)
    np.testing.assert_array_equal(a.sum * 257, b.sum)


def test_colour_and_grey():
    img = blobs(20, 30, 3, seed=7)
    colour = segstereo.segment(img, colour=True)
    grey = segstereo.segment(img, colour=False)
    assert colour.channels == 3 and grey.channels == 1
    assert colour.sum.shape[1] == 3 and grey.sum.shape[1] == 1
    # Colour distinguishes what grey cannot: discs of equal grey but different colour.
    img2 = np.zeros((20, 20, 3), np.uint8)
    img2[:, :10] = (200, 100, 0)
    img2[:, 10:] = (0, 100, 200)  # same grey (r + 2g + b + 2) >> 2
    assert len(segstereo.segment(img2, colour=True, smoothing=0)) == 2
    assert len(segstereo.segment(img2, colour=False, smoothing=0)) == 1


# ---------------------------------------------------------------- memory layouts


@pytest.mark.parametrize("make_view", [
    lambda a: a[::-1],                 # negative row stride
    lambda a: a[:, ::-1],              # negative pixel stride (copied)
    lambda a: a[::2],                  # every other row
    lambda a: a[:, ::2],               # every other column (copied)
    lambda a: a[3:, 5:-2],             # padded rows
    lambda a: np.asfortranarray(a),    # column-major
])
def test_non_contiguous_equals_contiguous_copy(make_view):
    base = blobs(40, 50, 3, seed=11)
    view = make_view(base)
    assert_same_segmentation(segstereo.segment(view), segstereo.segment(np.ascontiguousarray(view)))


def test_rgba_channel_views():
    rgba = np.dstack([blobs(30, 33, 3, seed=2), np.full((30, 33), 77, np.uint8)])
    assert_same_segmentation(segstereo.segment(rgba), segstereo.segment(np.ascontiguousarray(rgba[..., :3])))
    assert_same_segmentation(segstereo.segment(rgba[..., :3]), segstereo.segment(np.ascontiguousarray(rgba[..., :3])))


# ---------------------------------------------------------------- streaming


@pytest.mark.parametrize("smoothing", [0, 1, 2])
def test_line_segmenter_row_by_row_equals_whole(smoothing):
    img = blobs(29, 41, 3, seed=smoothing)
    whole = segstereo.segment(img, smoothing=smoothing, labels=False)
    ls = segstereo.LineSegmenter(41, 3, np.uint8, smoothing=smoothing)
    early = 0
    for y in range(img.shape[0]):
        ls.push_row(img[y])
        if y == img.shape[0] // 2:
            early = len(ls.take())  # segments closed so far are available before the end
    ls.finish()
    rest = ls.take()
    assert early > 0
    assert early + len(rest) == len(whole)
    np.testing.assert_array_equal(rest.id, np.arange(early, len(whole)))
    np.testing.assert_array_equal(rest.area, whole.area[early:])
    # Several rows at once, after a reset: the whole frame again.
    ls.reset()
    ls.push_rows(img[:10])
    ls.push_rows(img[10:])
    ls.finish()
    assert_same_segmentation(ls.take(), whole)
    assert ls.stats["peak_live_segments"] <= 2 * 41


def test_line_segmenter_errors():
    ls = segstereo.LineSegmenter(8, 1, np.uint8, height=2)
    with pytest.raises(ValueError):
        ls.push_row(np.zeros(7, np.uint8))          # wrong width
    with pytest.raises(TypeError):
        ls.push_row(np.zeros(8, np.uint16))         # wrong dtype
    with pytest.raises(TypeError):
        ls.push_row(np.zeros((8, 3), np.uint8))     # wrong channel count
    with pytest.raises(ValueError):
        ls.finish()                                 # no rows
    ls.push_rows(np.zeros((2, 8), np.uint8))
    with pytest.raises(ValueError):
        ls.push_row(np.zeros(8, np.uint8))          # more rows than declared
    ls.finish()
    with pytest.raises(ValueError):
        ls.finish()                                 # twice
    with pytest.raises(TypeError):
        segstereo.LineSegmenter(8, 1, np.float32)
    # Float rows (in [0, 1]) are uint16 rows: a uint8 segmenter says so.
    ls8 = segstereo.LineSegmenter(8, 1, np.uint8)
    with pytest.raises(TypeError, match="float rows are used as uint16.*made for uint8.*dtype uint16"):
        ls8.push_rows(np.zeros(8, np.float32))
    ls16 = segstereo.LineSegmenter(8, 1, np.uint16, height=2)
    ls16.push_rows(np.full((2, 8), 0.5, np.float32))
    ls16.finish()
    assert ls16.take().area.sum() == 16
    with pytest.raises(TypeError):
        segstereo.LineSegmenter(8, 2, np.uint8)
    with pytest.raises(ValueError):
        segstereo.LineSegmenter(0, 1, np.uint8)


# ---------------------------------------------------------------- errors


def test_option_errors():
    img = blobs(10, 10)
    with pytest.raises(TypeError, match="unknown segmenter option"):
        segstereo.segment(img, run_thresh=3)
    with pytest.raises(TypeError):
        segstereo.segment(img, smoothing="1")
    with pytest.raises(TypeError):
        segstereo.segment(img, smoothing=1.5)
    with pytest.raises(TypeError):
        segstereo.segment(img, colour=1)
    with pytest.raises(ValueError, match="smoothing"):
        segstereo.segment(img, smoothing=3)
    with pytest.raises(ValueError, match="connectivity"):
        segstereo.segment(img, connectivity=6)
    with pytest.raises(ValueError, match="run_threshold"):
        segstereo.segment(img, run_threshold=256)
    with pytest.raises(ValueError, match="edge_samples"):
        segstereo.segment(img, edge_samples=1)
    with pytest.raises(ValueError, match="edge_samples"):
        segstereo.segment(img, edge_samples=-1)
    with pytest.raises(ValueError, match="input_max"):
        segstereo.segment(img, input_max=300)  # above 255 for uint8
    with pytest.raises(ValueError):
        segstereo.segment(img, min_segment_area=2**70)


def test_image_errors():
    with pytest.raises(TypeError, match="dtype int8"):
        segstereo.segment(np.zeros((5, 5), np.int8))
    with pytest.raises(ValueError, match=r"\(x=0, y=0, channel 0\) is 7.*divide by 255"):
        segstereo.segment(np.full((5, 5), 7, np.float32))
    with pytest.raises(TypeError):
        segstereo.segment(np.zeros(5, np.uint8))
    with pytest.raises(TypeError):
        segstereo.segment(np.zeros((5, 5, 2), np.uint8))
    with pytest.raises(ValueError):
        segstereo.segment(np.zeros((0, 5), np.uint8))
    with pytest.raises(TypeError):
        segstereo.segment([[1, 2], [3, 4]])


def test_float_image_segments_as_its_uint16_copy():
    rng = np.random.default_rng(5)
    u8 = (rng.integers(0, 4, (40, 60, 3)) * 60).astype(np.uint8)
    want = segstereo.segment(u8.astype(np.uint16) * 257)
    for f in (u8.astype(np.float32) / 255, u8 / 255.0):  # float32 and float64
        got = segstereo.segment(f)
        np.testing.assert_array_equal(got.labels, want.labels)
        assert len(got.area) == len(want.area) > 1
        np.testing.assert_array_equal(got.mean, want.mean)


# ---------------------------------------------------------------- overlay


@pytest.mark.parametrize("mode", ["mean", "random", "image"])
def test_overlay(mode):
    img = blobs(24, 36, 3, seed=4)
    seg = segstereo.segment(img)
    out = segstereo.segment_overlay(img, seg, mode=mode)
    assert out.shape == (24, 36, 3) and out.dtype == np.uint8
    edge = np.zeros(seg.labels.shape, bool)
    edge[:, :-1] |= seg.labels[:, :-1] != seg.labels[:, 1:]
    edge[:-1] |= seg.labels[:-1] != seg.labels[1:]
    assert edge.any()
    assert np.all(out[edge] == (255, 0, 0))
    plain = segstereo.segment_overlay(img, seg, mode=mode, boundaries=False)
    if mode == "mean":
        inside = ~edge
        expect = np.clip(seg.mean[seg.labels] + 0.5, 0, 255).astype(np.uint8)
        np.testing.assert_array_equal(plain[inside], expect[inside])
    if mode == "image":
        np.testing.assert_array_equal(plain, img)


def test_overlay_grey_uint16_and_errors():
    img = blobs(12, 15, 0, np.uint16)
    seg = segstereo.segment(img)
    out = segstereo.segment_overlay(img, seg, boundaries=False)
    assert out.shape == (12, 15, 3) and np.all(out[..., 0] == out[..., 1]) and np.all(out[..., 1] == out[..., 2])
    np.testing.assert_array_equal(out[..., 0], np.clip(seg.mean[seg.labels, 0] / 257 + 0.5, 0, 255).astype(np.uint8))
    with pytest.raises(ValueError):
        segstereo.segment_overlay(img, segstereo.segment(img, labels=False))
    with pytest.raises(ValueError):
        segstereo.segment_overlay(img[:5], seg)
    with pytest.raises(ValueError):
        segstereo.segment_overlay(img, seg, mode="fancy")


# ---------------------------------------------------------------- real data


@pytest.mark.data
def test_real_image_properties():
    pil = pytest.importorskip("PIL.Image")
    path = DATA / "middlebury2014_Q" / "Adirondack" / "im0.png"
    if not path.exists():
        pytest.skip(f"no stereo data at {DATA}")
    img = np.asarray(pil.open(path).convert("RGB"))
    seg = segstereo.segment(img)
    assert seg.area.sum() == img.shape[0] * img.shape[1]
    np.testing.assert_array_equal(np.bincount(seg.labels.ravel(), minlength=len(seg)), seg.area)
    assert {tuple(p) for p in seg.adjacency().tolist()} == label_adjacency(seg.labels, 4)
    # Large segments cover most of the image even though most segments are small.
    assert seg.area[~seg.small].sum() > 0.8 * seg.area.sum()
