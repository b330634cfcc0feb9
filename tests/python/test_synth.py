"""Tests of segstereo.synth and ``segstereo synth`` (the C++ renderer itself is
tested against its oracle in tests/cpp/test_synth.cpp)."""

from __future__ import annotations

import os

import numpy as np
import pytest
from PIL import Image  # a dependency of matplotlib, which segstereo requires

from segstereo import _core, cli, synth


# ---------------------------------------------------------------- helpers


def grey(img: np.ndarray) -> np.ndarray:
    return img.astype(np.float64).mean(axis=2) if img.ndim == 3 else img.astype(np.float64)


def warp_mad(s: synth.SynthScene, d: np.ndarray) -> float:
    """Mean |left - right(x - d)| (linear interpolation) over non-occluded
    pixels away from surface edges."""
    h, w = s.gt.shape
    L, R = grey(s.left), grey(s.right)
    ys, xs = np.mgrid[0:h, 0:w]
    lab = s.labels
    interior = np.zeros((h, w), bool)
    interior[1:-1, 1:-1] = True
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            interior[1:-1, 1:-1] &= lab[1 + dy : h - 1 + dy, 1 + dx : w - 1 + dx] == lab[1:-1, 1:-1]
    xr_true = xs - s.gt
    k = np.floor(xr_true).astype(int)
    ok = s.mask & interior & (k >= 1) & (k + 2 < w)
    for off in (-1, 0, 1, 2):
        kk = np.clip(k + off, 0, w - 1)
        ok &= s.labels_right[ys, kk] == lab
    xr = xs - d
    i0 = np.floor(xr).astype(int)
    ok &= (i0 >= 0) & (i0 + 1 < w)
    i0c = np.clip(i0, 0, w - 2)
    t = xr - i0c
    r = (1 - t) * R[ys, i0c] + t * R[ys, i0c + 1]
    assert ok.sum() > h * w // 3
    return float(np.abs(L - r)[ok].mean())


def pyramid_bands(img: np.ndarray, levels: int) -> list[float]:
    """Std of the Laplacian-pyramid bands (2x2 box pyramid): texture energy
    per octave of scale, finest first."""
    g = grey(img)
    out = []
    for _ in range(levels):
        h, w = (g.shape[0] // 2) * 2, (g.shape[1] // 2) * 2
        g = g[:h, :w]
        coarse = g.reshape(h // 2, 2, w // 2, 2).mean(axis=(1, 3))
        out.append(float((g - np.repeat(np.repeat(coarse, 2, axis=0), 2, axis=1)).std()))
        g = coarse
    return out


def local_std(img: np.ndarray, r: int) -> np.ndarray:
    """Std in (2r+1)^2 windows (valid part), by integral images."""
    g = grey(img)

    def box(a):
        c = np.pad(a, ((1, 0), (1, 0))).cumsum(0).cumsum(1)
        n = 2 * r + 1
        return (c[n:, n:] - c[:-n, n:] - c[n:, :-n] + c[:-n, :-n]) / (n * n)

    m = box(g)
    return np.sqrt(np.maximum(box(g * g) - m * m, 0.0))


def read_pfm(path: str) -> tuple[np.ndarray, bytes, float]:
    """Independent Middlebury PFM reader: header lines, then rows bottom to top."""
    with open(path, "rb") as f:
        data = f.read()
    magic, dims, scale, rest = data.split(b"\n", 3)
    w, h = (int(v) for v in dims.split())
    scale = float(scale)
    endian = "<" if scale < 0 else ">"
    arr = np.frombuffer(rest, dtype=endian + "f4", count=w * h).reshape(h, w)
    return np.flipud(arr), magic, scale


# ---------------------------------------------------------------- the scene


@pytest.mark.parametrize("w,h", [(64, 64), (65, 97), (97, 65), (16, 16), (300, 17)])
def test_shapes_and_dtypes(w, h):
    s = synth.scene(w, h, seed=1)
    assert s.left.shape == s.right.shape == (h, w, 3)
    assert s.left.dtype == s.right.dtype == np.uint8
    assert s.gt.shape == s.gt_right.shape == (h, w) and s.gt.dtype == np.float32
    assert s.mask.shape == (h, w) and s.mask.dtype == bool
    assert s.nonocc.dtype == np.uint8 and s.labels.dtype == np.int32
    assert s.left.flags["C_CONTIGUOUS"] and s.left.flags["OWNDATA"] is False  # moved, not copied
    assert (s.width, s.height) == (w, h)


def test_grey_scene():
    s = synth.scene(80, 60, seed=2, channels=1)
    assert s.left.shape == s.right.shape == (60, 80)


@pytest.mark.parametrize("w,h,name", [(15, 64, "width"), (64, 15, "height"), (1, 64, "width"), (64, 1, "height"), (0, 0, "width")])
def test_below_minimum_size_rejected(w, h, name):
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        synth.scene(w, h)
    assert synth.MIN_SIZE == 16


@pytest.mark.parametrize(
    "options,name",
    [
        ({"num_objects": -1}, "num_objects"),
        ({"noise_sigma": -0.5}, "noise_sigma"),
        ({"noise_sigma": float("nan")}, "noise_sigma"),
        ({"channels": 2}, "channels"),
        ({"aa_samples": 0}, "aa_samples"),
        ({"max_disparity": 1000.0}, "max_disparity"),
        ({"min_disparity": 30.0, "max_disparity": 20.0}, "min_disparity"),
        ({"max_slant": 0.9}, "max_slant"),
        ({"weak_texture_fraction": 2.0}, "weak_texture_fraction"),
        ({"right_gain": 0.0}, "right_gain"),
        ({"texture_min_wavelength": 0.1}, "texture_min_wavelength"),
        ({"threads": -1}, "threads"),
        ({"seed": -1}, "seed"),
        ({"width": 2**40}, "width"),
        ({"no_such_option": 1}, "no_such_option"),
    ],
)
def test_bad_options_raise_value_error_naming_the_option(options, name):
    args = {"width": 64, "height": 48, **options}
    with pytest.raises(ValueError, match=name):
        synth.scene(**args)


@pytest.mark.parametrize("options,name", [({"noise_sigma": "high"}, "noise_sigma"), ({"channels": 1.5}, "channels"), ({"num_objects": None}, "num_objects")])
def test_wrong_option_types_raise_type_error_naming_the_option(options, name):
    with pytest.raises(TypeError, match=name):
        synth.scene(64, 48, **options)


def test_integral_floats_accepted_for_int_options():
    a, b = synth.scene(64, 48, seed=3), synth.scene(64.0, 48, seed=3.0, num_objects=12.0)
    assert np.array_equal(a.left, b.left)


def test_deterministic_and_seeded():
    a = synth.scene(97, 65, seed=7)
    b = synth.scene(97, 65, seed=7, threads=1)
    c = synth.scene(97, 65, seed=7, threads=3)
    for x, y in ((a, b), (a, c)):
        for field in ("left", "right", "gt", "gt_right", "nonocc", "labels"):
            assert getattr(x, field).tobytes() == getattr(y, field).tobytes(), field
    d = synth.scene(97, 65, seed=8)
    assert a.left.tobytes() != d.left.tobytes()
    assert a.right.tobytes() != d.right.tobytes()
    assert a.gt.tobytes() != d.gt.tobytes()


def test_ground_truth_range_mask_and_ndisp():
    s = synth.scene(240, 180, seed=4)
    assert np.isfinite(s.gt).all() and np.isfinite(s.gt_right).all()
    assert s.gt.min() >= 0 and s.gt.max() < s.ndisp and s.gt_right.max() < s.ndisp
    assert s.ndisp == int(np.ceil(max(s.gt.max(), s.gt_right.max()))) + s.options["ndisp_margin"]
    assert set(np.unique(s.nonocc)) == {128, 255}
    assert np.array_equal(s.mask, s.nonocc == 255)
    assert 0.5 < s.mask.mean() < 0.995
    # The default range is a fraction of the width: 0.01 .. 0.1.
    assert s.gt.min() >= 0.01 * 240 - 1e-4 and s.gt.max() <= 0.1 * 240 + 1e-4


def test_ground_truth_is_slanted():
    s = synth.scene(160, 120, seed=6)
    spans = [np.ptp(s.gt[s.labels == l]) for l in np.unique(s.labels)]
    assert max(spans) > 1.0  # some surface is not fronto-parallel
    assert any(abs(p["a"]) > 0 or abs(p["b"]) > 0 for p in s.surfaces)


def test_views_are_wired_right():
    # The C++ tests verify the ground truth by warping in detail; here the
    # arrays the binding returns must still satisfy it, and a swapped pair or
    # a flipped sign must not.
    s = synth.scene(200, 150, seed=9, noise_sigma=0.0, texture_min_wavelength=8.0)
    good = warp_mad(s, s.gt)
    assert good < 0.6
    assert warp_mad(s, s.gt + 1.0) > 2.0 * good
    assert warp_mad(s, -s.gt) > 5.0 * good
    swapped = synth.SynthScene(**{**s.__dict__, "left": s.right, "right": s.left})
    assert warp_mad(swapped, s.gt) > 5.0 * good


def test_texture_has_detail_at_several_scales():
    # Background only (no object edges), noise-free: energy in every octave band.
    def bands(**kw):
        s = synth.scene(512, 512, seed=5, num_objects=0, noise_sigma=0.0, weak_texture_fraction=0.0, **kw)
        return pyramid_bands(s.left, 5)

    assert min(bands()) > 2.0
    # The check can fail: a texture without fine octaves, or without texture.
    assert bands(texture_min_wavelength=32.0)[0] < 2.0
    assert max(bands(texture_contrast=0.0)) < 2.0


def test_weakly_textured_area_exists_and_follows_the_option():
    # "Flat": grey-level std below 2 in a 9x9 window of a noise-free view.
    # Less than the requested fraction looks flat (soft patch borders, object
    # edges crossing patches), but it must be there and grow with the option.
    def flat_fraction(fraction):
        s = synth.scene(320, 240, seed=11, noise_sigma=0.0, weak_texture_fraction=fraction)
        return float((local_std(s.left, 4) < 2.0).mean())

    none, default, half = flat_fraction(0.0), flat_fraction(0.15), flat_fraction(0.5)
    assert default > 0.04
    assert half > default + 0.1
    assert none < 0.5 * default


def test_calibration_is_consistent():
    s = synth.scene(320, 240, seed=12)
    c = s.calib
    for key in ("cam0", "cam1", "doffs", "baseline", "width", "height", "ndisp", "vmin", "vmax"):
        assert key in c
    assert c["cam0"].shape == c["cam1"].shape == (3, 3)
    assert (c["width"], c["height"], c["ndisp"]) == (320, 240, s.ndisp)
    assert c["doffs"] == c["cam1"][0, 2] - c["cam0"][0, 2]
    assert c["vmin"] <= s.gt.min() and c["vmax"] >= s.gt.max()
    # The same scene at twice the resolution has the same depths.
    big = synth.scene(640, 480, seed=12)

    def depth(scene):
        f, b, doffs = scene.calib["cam0"][0, 0], scene.calib["baseline"], scene.calib["doffs"]
        return b * f / (scene.gt + doffs)

    za, zb = depth(s), depth(big)[::2, ::2]
    same = s.labels == big.labels[::2, ::2]
    assert same.mean() > 0.95
    assert np.median(np.abs(za - zb)[same] / za[same]) < 0.01


# ---------------------------------------------------------------- the command


def test_cli_writes_middlebury_layout(tmp_path, capsys):
    out = tmp_path / "scene"
    assert cli.main(["synth", "--width", "97", "--height", "65", "--seed", "3", "-o", str(out), "--noise-sigma", "2"]) == 0
    assert "97x65" in capsys.readouterr().out
    assert sorted(os.listdir(out)) == sorted(synth.MIDDLEBURY_FILES)
    s = synth.scene(97, 65, seed=3, noise_sigma=2.0)
    im0, im1 = np.asarray(Image.open(out / "im0.png")), np.asarray(Image.open(out / "im1.png"))
    assert im0.shape == (65, 97, 3)
    assert np.array_equal(im0, s.left) and np.array_equal(im1, s.right)
    gt, magic, scale = read_pfm(str(out / "disp0GT.pfm"))
    assert magic == b"Pf" and scale == -1.0
    assert np.array_equal(gt, s.gt)  # rows bottom to top, little-endian, exact
    mask = np.asarray(Image.open(out / "mask0nocc.png"))
    assert mask.shape == (65, 97) and np.array_equal(mask, s.nonocc)
    calib = dict(line.split("=", 1) for line in (out / "calib.txt").read_text().splitlines())
    assert (int(calib["width"]), int(calib["height"]), int(calib["ndisp"])) == (97, 65, s.ndisp)
    rows = [[float(v) for v in r.split()] for r in calib["cam0"].strip("[]").split(";")]
    assert np.allclose(rows, s.calib["cam0"])


def test_cli_right_gt_and_grey(tmp_path):
    out = tmp_path / "grey"
    assert cli.main(["synth", "--width", "48", "--height", "32", "-o", str(out), "--channels", "1", "--right-gt"]) == 0
    s = synth.scene(48, 32, channels=1)
    assert np.array_equal(np.asarray(Image.open(out / "im1.png")), s.right)
    gt1, _, _ = read_pfm(str(out / "disp1GT.pfm"))
    assert np.array_equal(gt1, s.gt_right)
    assert np.array_equal(np.asarray(Image.open(out / "mask1nocc.png")) == 255, s.mask_right)


def test_cli_bad_option_is_one_line_error(tmp_path, capsys):
    assert cli.main(["synth", "--width", "8", "--height", "32", "-o", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert "width" in err and "Traceback" not in err
    assert not (tmp_path / "x").exists()


