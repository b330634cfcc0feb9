"""segstereo I/O from Python: PFM, KITTI PNG, images, calibration, numpy conversion."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

import segstereo
from conftest import data_path

INF = np.float32(np.inf)


def awkward_floats(h: int, w: int, c: int = 1) -> np.ndarray:
    rng = np.random.default_rng(h * 100 + w)
    a = rng.normal(0, 50, size=(h, w, c)).astype(np.float32)
    flat = a.reshape(-1)
    specials = np.array([np.inf, -0.0, np.finfo(np.float32).tiny / 4, np.nan, np.finfo(np.float32).max], np.float32)
    flat[:: 3] = np.resize(specials, flat[::3].shape)
    return a[:, :, 0] if c == 1 else a


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def pfm_bytes(header: bytes, rows_top_to_bottom: np.ndarray, byteorder: str) -> bytes:
    """A PFM written by hand: rows stored bottom first."""
    return header + np.ascontiguousarray(rows_top_to_bottom[::-1]).astype(byteorder + "f4").tobytes()


# ---------------------------------------------------------------------------
# PFM
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("shape", [(1, 1), (5, 7), (9, 1), (1, 13)])
def test_pfm_grey_round_trip_keeps_every_bit(tmp_path, shape):
    a = awkward_floats(*shape)
    segstereo.write_pfm(tmp_path / "a.pfm", a)
    b = segstereo.read_pfm(tmp_path / "a.pfm")
    assert b.dtype == np.float32 and b.shape == shape
    assert same_bits(a, b)


def test_pfm_colour_round_trip(tmp_path):
    a = awkward_floats(3, 5, 3)
    segstereo.write_pfm(str(tmp_path / "c.pfm"), a)
    assert (tmp_path / "c.pfm").read_bytes()[:3] == b"PF\n"
    assert same_bits(a, segstereo.read_pfm(tmp_path / "c.pfm"))


def test_pfm_written_layout_is_middlebury(tmp_path):
    a = np.array([[1, 2], [3, np.inf]], np.float32)
    segstereo.write_pfm(tmp_path / "a.pfm", a)
    assert (tmp_path / "a.pfm").read_bytes() == b"Pf\n2 2\n-1\n" + struct.pack("<4f", 3, np.inf, 1, 2)


@pytest.mark.parametrize("byteorder,scale", [("<", b"-1.0"), (">", b"1.0")])
def test_pfm_reads_both_byte_orders_bottom_to_top(tmp_path, byteorder, scale):
    rows = np.array([[1.5, -2, np.inf], [4, 5.25, 6]], np.float32)
    (tmp_path / "a.pfm").write_bytes(pfm_bytes(b"Pf\n3 2\n" + scale + b"\n", rows, byteorder))
    assert same_bits(segstereo.read_pfm(tmp_path / "a.pfm"), rows)


@pytest.mark.parametrize("content,needle", [
    (b"P5\n2 1\n-1\n" + bytes(8), "bad magic"),
    (b"Pf\n0 1\n-1\n", "width is 0"),
    (b"Pf\n2 0\n-1\n", "height is 0"),
    (b"Pf\n-2 1\n-1\n" + bytes(8), "negative"),
    (b"Pf\nwide 1\n-1\n" + bytes(8), "not a whole number"),
    (b"Pf\n2 1\n0\n" + bytes(8), "scale is 0"),
    (b"Pf\n2 1\nbig\n" + bytes(8), "not a finite number"),
    (b"Pf\n2 1\n-1\n" + bytes(5), "truncated"),
    (b"Pf\n4 4\n-1\n" + bytes(8), "truncated"),
    (b"PF\n2000000000 2000000000\n-1\n" + bytes(16), "truncated"),
    (b"Pf\n2 1\n-1\n" + bytes(12), "unexpected bytes"),
])
def test_pfm_malformed_files_raise_value_error_naming_file(tmp_path, content, needle):
    path = tmp_path / "bad.pfm"
    path.write_bytes(content)
    with pytest.raises(ValueError) as e:
        segstereo.read_pfm(path)
    assert needle in str(e.value) and str(path) in str(e.value)


def test_pfm_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothere.pfm"):
        segstereo.read_pfm(tmp_path / "nothere.pfm")


def test_pfm_write_errors(tmp_path):
    with pytest.raises(TypeError, match="float32"):
        segstereo.write_pfm(tmp_path / "a.pfm", np.zeros((2, 2), np.float64))
    with pytest.raises(TypeError, match="channels"):
        segstereo.write_pfm(tmp_path / "a.pfm", np.zeros((2, 2, 2), np.float32))
    with pytest.raises(OSError, match="nodir"):
        segstereo.write_pfm(tmp_path / "nodir" / "a.pfm", np.zeros((2, 2), np.float32))


def test_pfm_real_middlebury_gt_matches_an_independent_reader():
    path = data_path("middlebury2014_Q/Adirondack/disp0GT.pfm")
    ndisp = segstereo.read_calib(path.parent / "calib.txt")["ndisp"]
    raw = path.read_bytes()
    header = raw.split(b"\n", 3)
    w, h = map(int, header[1].split())
    scale = float(header[2])
    ref = np.frombuffer(header[3], dtype="<f4" if scale < 0 else ">f4").reshape(h, w)[::-1]
    gt = segstereo.read_pfm(path)
    assert same_bits(gt, np.ascontiguousarray(ref, dtype=np.float32))
    finite = gt[np.isfinite(gt)]
    assert np.isposinf(gt).any()
    assert finite.size > gt.size // 2
    assert finite.min() >= 0 and finite.max() <= ndisp


# ---------------------------------------------------------------------------
# KITTI PNG
# ---------------------------------------------------------------------------


def test_kitti_round_trip_and_encoding(tmp_path):
    d = (np.arange(15, dtype=np.float32).reshape(3, 5) * 17 / 256 + 0.5).astype(np.float32)
    d[1, 2] = np.inf
    d[2, 4] = 65535 / 256
    segstereo.write_kitti_disparity(tmp_path / "d.png", d)
    assert same_bits(segstereo.read_kitti_disparity(tmp_path / "d.png"), d)
    raw = segstereo.read_image(tmp_path / "d.png")
    assert raw.dtype == np.uint16 and raw.shape == (3, 5)
    assert raw[1, 2] == 0 and raw[0, 0] == 128 and raw[2, 4] == 65535


def test_kitti_rounding_and_tiny_values(tmp_path):
    d = np.array([[3 + 0.4 / 256, 3 + 0.6 / 256, 0.0, 0.001]], np.float32)
    segstereo.write_kitti_disparity(tmp_path / "d.png", d)
    raw = segstereo.read_image(tmp_path / "d.png")
    assert raw.tolist() == [[768, 769, 1, 1]]  # 0 and 0.001 would round to "invalid": written as 1


@pytest.mark.parametrize("value,needle", [(-1.0, "negative"), (np.nan, "NaN"), (-np.inf, "negative"),
                                          (256.0, "too large"), (255.999, "too large")])
def test_kitti_write_rejects(tmp_path, value, needle):
    d = np.ones((2, 3), np.float32)
    d[1, 2] = value
    with pytest.raises(ValueError, match=needle):
        segstereo.write_kitti_disparity(tmp_path / "d.png", d)


def test_kitti_read_rejects_8bit(tmp_path):
    segstereo.write_image(tmp_path / "g.png", np.zeros((2, 2), np.uint8))
    with pytest.raises(ValueError, match="16-bit"):
        segstereo.read_kitti_disparity(tmp_path / "g.png")


def test_kitti_real_ground_truth():
    gt = segstereo.read_kitti_disparity(data_path("kitti2012/000027_10/disp_noc.png"))
    finite = gt[np.isfinite(gt)]
    assert gt.shape == (376, 1241)
    assert 0 < finite.min() and finite.max() < 256
    assert 0.1 < finite.size / gt.size < 0.9  # sparse LiDAR


# ---------------------------------------------------------------------------
# Images
# ---------------------------------------------------------------------------


def test_read_image_is_rgb_ordered(tmp_path):
    # A PPM made by hand: R G B bytes, so the check does not depend on OpenCV's writer.
    (tmp_path / "a.ppm").write_bytes(b"P6\n2 1\n255\n" + bytes([10, 20, 30, 40, 50, 60]))
    assert segstereo.read_image(tmp_path / "a.ppm").tolist() == [[[10, 20, 30], [40, 50, 60]]]


def test_write_image_is_rgb_ordered(tmp_path):
    segstereo.write_image(tmp_path / "a.ppm", np.array([[[1, 2, 3]]], np.uint8))
    assert (tmp_path / "a.ppm").read_bytes()[-3:] == bytes([1, 2, 3])


@pytest.mark.parametrize("ext,channels", [(".png", 1), (".png", 3), (".ppm", 3), (".pgm", 1)])
@pytest.mark.parametrize("dtype", [np.uint8, np.uint16])
def test_image_round_trip(tmp_path, ext, channels, dtype):
    rng = np.random.default_rng(0)
    shape = (5, 7) if channels == 1 else (5, 7, channels)
    a = rng.integers(0, np.iinfo(dtype).max, size=shape, endpoint=True).astype(dtype)
    segstereo.write_image(tmp_path / f"a{ext}", a)
    b = segstereo.read_image(tmp_path / f"a{ext}")
    assert b.dtype == dtype and np.array_equal(a, b)


def test_image_modes_and_alpha(tmp_path):
    rgba = np.random.default_rng(1).integers(0, 256, size=(4, 6, 4)).astype(np.uint8)
    segstereo.write_image(tmp_path / "a.png", rgba)
    assert np.array_equal(segstereo.read_image(tmp_path / "a.png"), rgba[:, :, :3])
    assert segstereo.read_image(tmp_path / "a.png", "grey").shape == (4, 6)
    grey = np.arange(12, dtype=np.uint16).reshape(3, 4) * 1000
    segstereo.write_image(tmp_path / "g.png", grey)
    colour = segstereo.read_image(tmp_path / "g.png", mode="colour")
    assert colour.shape == (3, 4, 3) and colour.dtype == np.uint16
    assert all(np.array_equal(colour[:, :, k], grey) for k in range(3))
    with pytest.raises(ValueError, match="unchanged"):
        segstereo.read_image(tmp_path / "g.png", mode="rgb")


def test_write_image_bool_mask(tmp_path):
    m = np.array([[True, False], [False, True]])
    segstereo.write_image(tmp_path / "m.png", m)
    assert segstereo.read_image(tmp_path / "m.png").tolist() == [[255, 0], [0, 255]]


def test_palette_png_reads_as_grey_levels(tmp_path):
    pil = pytest.importorskip("PIL.Image")
    idx = np.array([[0, 1, 1], [1, 0, 2]], np.uint8)
    im = pil.new("P", (3, 2))
    im.putdata(idx.reshape(-1).tolist())
    im.putpalette([0, 0, 0, 255, 255, 255, 128, 128, 128] + [0] * (256 * 3 - 9))
    im.save(tmp_path / "p.png")
    with pil.open(tmp_path / "p.png") as check:
        assert check.mode == "P"
    assert segstereo.read_image(tmp_path / "p.png", "grey").tolist() == [[0, 255, 255], [255, 0, 128]]
    assert segstereo.read_image(tmp_path / "p.png").shape == (2, 3, 3)  # unchanged: palette colours as RGB


def test_palette_mask_in_the_data():
    path = data_path("middlebury2003_quarter/teddy/nonocc.png")
    m = segstereo.read_image(path, "grey")
    assert set(np.unique(m).tolist()) == {0, 255}  # not the palette indices {0, 1}


def test_image_errors(tmp_path):
    rgb = np.zeros((2, 2, 3), np.uint8)
    with pytest.raises(ValueError, match=r"\.jpg"):
        segstereo.write_image(tmp_path / "a.jpg", rgb)
    with pytest.raises(TypeError, match="PPM"):
        segstereo.write_image(tmp_path / "a.ppm", np.zeros((2, 2), np.uint8))
    with pytest.raises(TypeError, match="uint8 or uint16"):
        segstereo.write_image(tmp_path / "a.png", np.zeros((2, 2), np.float32))
    with pytest.raises(FileNotFoundError, match="missing.png"):
        segstereo.read_image(tmp_path / "missing.png")
    (tmp_path / "junk.png").write_bytes(b"not an image")
    with pytest.raises(ValueError, match="junk.png"):
        segstereo.read_image(tmp_path / "junk.png")


# ---------------------------------------------------------------------------
# numpy conversion (shared by every binding)
# ---------------------------------------------------------------------------


def non_contiguous_variants(a: np.ndarray):
    """Views of the same pixels with awkward layouts, each with its contiguous twin."""
    yield "flipped rows", a[::-1]
    yield "flipped columns", a[:, ::-1]
    yield "every other row", a[::2]
    yield "every other column", a[:, ::2]
    yield "transposed back", np.ascontiguousarray(np.swapaxes(a, 0, 1)).swapaxes(0, 1)
    yield "big-endian", a.astype(a.dtype.newbyteorder(">"))
    buf = np.zeros(a.nbytes + 1, np.uint8)
    unaligned = buf[1:].view(a.dtype).reshape(a.shape)
    unaligned[...] = a
    yield "unaligned", unaligned
    yield "broadcast row", np.broadcast_to(a[:1], a.shape)


@pytest.mark.parametrize("dtype,channels", [(np.float32, 1), (np.float32, 3)])
def test_non_contiguous_float_input_equals_contiguous(tmp_path, dtype, channels):
    a = awkward_floats(6, 8, channels).astype(dtype)
    for name, v in non_contiguous_variants(a):
        segstereo.write_pfm(tmp_path / "v.pfm", v)
        assert same_bits(segstereo.read_pfm(tmp_path / "v.pfm"), np.ascontiguousarray(v, dtype=np.float32)), name


def test_non_contiguous_image_input_equals_contiguous(tmp_path):
    a = np.random.default_rng(2).integers(0, 65536, size=(6, 8, 3)).astype(np.uint16)
    for name, v in non_contiguous_variants(a):
        segstereo.write_image(tmp_path / "v.png", v)
        assert np.array_equal(segstereo.read_image(tmp_path / "v.png"), v), name
    # channel slice: (H, W, 3) out of (H, W, 4)
    four = np.random.default_rng(3).integers(0, 256, size=(5, 4, 4)).astype(np.uint8)
    segstereo.write_image(tmp_path / "s.png", four[:, :, 1:])
    assert np.array_equal(segstereo.read_image(tmp_path / "s.png"), four[:, :, 1:])


def test_numpy_type_errors_say_what_is_allowed(tmp_path):
    f = tmp_path / "a.pfm"
    with pytest.raises(TypeError, match="float32"):
        segstereo.write_pfm(f, np.zeros((2, 2), np.int32))
    with pytest.raises(TypeError, match=r"2-D \(H, W\) or 3-D"):
        segstereo.write_pfm(f, np.zeros(4, np.float32))
    with pytest.raises(TypeError, match=r"2-D \(H, W\) or 3-D"):
        segstereo.write_pfm(f, np.zeros((2, 2, 1, 1), np.float32))
    with pytest.raises(TypeError, match="numpy array"):
        segstereo.write_pfm(f, [[1.0, 2.0]])
    with pytest.raises(ValueError, match="empty"):
        segstereo.write_pfm(f, np.zeros((0, 3), np.float32))
    with pytest.raises(ValueError, match="empty"):
        segstereo.write_image(tmp_path / "a.png", np.zeros((3, 0), np.uint8))
    with pytest.raises(TypeError, match="uint8 or uint16"):
        segstereo.write_image(tmp_path / "a.png", np.zeros((3, 3), np.int16))


def test_returned_arrays_own_their_memory():
    a = segstereo.read_pfm(data_path("middlebury2014_Q/Teddy/disp0GT.pfm"))
    assert a.flags.c_contiguous and a.flags.writeable
    a[0, 0] = 1.0  # writable without affecting anything else


# ---------------------------------------------------------------------------
# Calibration
# ---------------------------------------------------------------------------

CALIB = {
    "cam0": np.array([[1038.018, 0, 322.037], [0, 1038.018, 243.393], [0, 0, 1]]),
    "cam1": [[1038.018, 0, 375.308], [0, 1038.018, 243.393], [0, 0, 1]],
    "doffs": 53.271, "baseline": 176.252, "width": 718, "height": 496, "ndisp": 73,
    "isint": 0, "vmin": 8, "vmax": 65, "dyavg": 0.184, "dymax": 0.423,
}


def test_calib_round_trip(tmp_path):
    segstereo.write_calib(tmp_path / "calib.txt", CALIB)
    text = (tmp_path / "calib.txt").read_text()
    assert "cam0=[1038.018 0 322.037; 0 1038.018 243.393; 0 0 1]\n" in text
    c = segstereo.read_calib(tmp_path / "calib.txt")
    assert c["cam0"].shape == (3, 3) and c["cam0"].dtype == np.float64
    assert np.array_equal(c["cam1"], np.array(CALIB["cam1"], float))
    for k in ("doffs", "baseline", "width", "height", "ndisp", "isint", "vmin", "vmax", "dyavg", "dymax"):
        assert c[k] == CALIB[k], k
    assert isinstance(c["ndisp"], int) and isinstance(c["baseline"], float)


def test_calib_optional_keys_and_extras(tmp_path):
    minimal = {k: CALIB[k] for k in ("cam0", "cam1", "doffs", "baseline", "width", "height", "ndisp")}
    segstereo.write_calib(tmp_path / "c.txt", dict(minimal, vmin=None, source="synthetic"))
    c = segstereo.read_calib(tmp_path / "c.txt")
    assert "vmin" not in c and "isint" not in c
    assert c["source"] == "synthetic"


def test_calib_real_file():
    c = segstereo.read_calib(data_path("middlebury2014_Q/Adirondack/calib.txt"))
    assert c["ndisp"] == 73 and c["width"] == 718 and c["height"] == 496
    assert c["cam0"][0, 0] == 1038.018 and c["doffs"] == 53.271


@pytest.mark.parametrize("key", ["cam0", "cam1", "doffs", "baseline", "width", "height", "ndisp"])
def test_calib_missing_required_key(tmp_path, key):
    lines = [ln for ln in _calib_text().splitlines() if not ln.startswith(key + "=")]
    (tmp_path / "calib.txt").write_text("\n".join(lines))
    with pytest.raises(ValueError) as e:
        segstereo.read_calib(tmp_path / "calib.txt")
    assert f"'{key}'" in str(e.value) and "calib.txt" in str(e.value) and "missing" in str(e.value)


@pytest.mark.parametrize("bad,needle", [("ndisp=many", "ndisp"), ("cam0=[1 0 2; 0 1 3]", "cam0"),
                                        ("width=12.5", "width"), ("baseline=", "baseline")])
def test_calib_unparseable_values(tmp_path, bad, needle):
    key = bad.split("=")[0]
    lines = [ln for ln in _calib_text().splitlines() if not ln.startswith(key + "=")] + [bad]
    (tmp_path / "calib.txt").write_text("\n".join(lines))
    with pytest.raises(ValueError, match=needle):
        segstereo.read_calib(tmp_path / "calib.txt")


def test_write_calib_errors(tmp_path):
    with pytest.raises(ValueError, match="'ndisp'"):
        segstereo.write_calib(tmp_path / "c.txt", {k: v for k, v in CALIB.items() if k != "ndisp"})
    with pytest.raises(ValueError, match="3x3"):
        segstereo.write_calib(tmp_path / "c.txt", dict(CALIB, cam0=np.eye(4)))
    with pytest.raises(ValueError, match="whole number"):
        segstereo.write_calib(tmp_path / "c.txt", dict(CALIB, width=7.5))
    with pytest.raises(ValueError, match="number"):
        segstereo.write_calib(tmp_path / "c.txt", dict(CALIB, baseline="far"))
    with pytest.raises(ValueError, match="ndisp"):
        segstereo.write_calib(tmp_path / "c.txt", dict(CALIB, ndisp=0))
    with pytest.raises(FileNotFoundError):
        segstereo.read_calib(tmp_path / "nothing.txt")


def _calib_text() -> str:
    return ("cam0=[1038.018 0 322.037; 0 1038.018 243.393; 0 0 1]\ncam1=[1038.018 0 375.308; 0 1038.018 243.393; 0 0 1]\n"
            "doffs=53.271\nbaseline=176.252\nwidth=718\nheight=496\nndisp=73\n")


def test_kitti_calib(tmp_path):
    c = segstereo.read_kitti_calib(data_path("kitti2012/000027_10/calib.txt"))
    assert c["P0"].shape == (3, 4) and "P2" not in c
    assert c["focal"] == c["P0"][0, 0] == 718.856
    assert c["baseline"] == pytest.approx(386.1448 / 718.856, rel=1e-12)
    (tmp_path / "k.txt").write_text("P0: 1 0 0 0 0 1 0 0 0 0 1 0\n")
    with pytest.raises(ValueError, match="'P1'"):
        segstereo.read_kitti_calib(tmp_path / "k.txt")


def test_disparity_to_depth():
    d = np.array([[20.0, np.inf, 35.0, -1.0]], np.float32)
    z = segstereo.disparity_to_depth(d, baseline=0.5, focal=700.0)
    assert z[0, 0] == pytest.approx(17.5) and z[0, 2] == pytest.approx(10.0)
    assert np.isposinf(z[0, 1]) and np.isposinf(z[0, 3])
    z2 = segstereo.disparity_to_depth(d, 176.252, 1038.018, doffs=53.271)
    assert z2[0, 0] == pytest.approx(176.252 * 1038.018 / 73.271, rel=1e-6)
