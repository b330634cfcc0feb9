"""segstereo.load_scene / list_scenes / evaluate_scene on every data layout."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

import segstereo
from conftest import data_path

# One scene of every dataset: (relative dir, scale, ndisp, has mask, image channels, image dtype).
ONE_OF_EACH = [
    ("middlebury2014_Q/Adirondack", 0.25, 73, True, 3),
    ("middlebury2014_H/ArtL", 0.5, 128, True, 3),
    ("middlebury2005_2006_half/Art", 0.5, 128, False, 3),
    ("middlebury2003_half/cones", 0.5, 128, False, 3),
    ("middlebury2003_quarter/teddy", 0.25, 64, True, 3),
    ("middlebury2001/barn1", 1.0, 32, False, 3),
    ("middlebury2001/tsukuba", 1.0, 16, True, 3),
    ("middlebury2001/venus", 1.0, 32, True, 3),
    ("kitti2012/000027_10", 1.0, 256, False, 1),
    ("kitti2015/000046_10", 1.0, 256, False, 3),
]


def grey(a: np.ndarray) -> np.ndarray:
    return a.astype(np.float64).mean(axis=2) if a.ndim == 3 else a.astype(np.float64)


def warp_error(scene, d: np.ndarray) -> float:
    """Mean |left(x) - right(x - d)| (linear interpolation) over finite d that land inside the right image."""
    left, right = grey(scene.left), grey(scene.right)
    keep = np.isfinite(d)
    if scene.mask is not None:
        keep &= scene.mask
    ys, xs = np.nonzero(keep)
    xr = xs - d[ys, xs].astype(np.float64)
    ok = (xr >= 0) & (xr <= left.shape[1] - 1)
    ys, xs, xr = ys[ok], xs[ok], xr[ok]
    x0 = np.floor(xr).astype(int)
    x1 = np.minimum(x0 + 1, left.shape[1] - 1)
    a = xr - x0
    return float(np.mean(np.abs(left[ys, xs] - (right[ys, x0] * (1 - a) + right[ys, x1] * a))))


@pytest.mark.parametrize("rel,scale,ndisp,has_mask,channels", ONE_OF_EACH, ids=[c[0] for c in ONE_OF_EACH])
def test_load_scene_every_dataset(rel, scale, ndisp, has_mask, channels):
    scene = segstereo.load_scene(data_path(rel))
    h, w = scene.left.shape[:2]
    assert scene.name == Path(rel).name and scene.dataset == Path(rel).parent.name
    assert scene.left.shape == scene.right.shape and scene.left.dtype == np.uint8
    assert scene.left.ndim == (3 if channels == 3 else 2)
    assert scene.scale == scale and scene.ndisp == ndisp and isinstance(scene.ndisp, int)
    gt = scene.gt
    assert gt.dtype == np.float32 and gt.shape == (h, w)
    finite = gt[np.isfinite(gt)]
    assert not np.isnan(gt).any() and not np.isneginf(gt).any()
    assert finite.size > 0.1 * gt.size
    assert finite.min() > 0 and finite.max() <= ndisp  # decoded values inside the encoding's bound
    if has_mask:
        assert scene.mask.dtype == np.bool_ and scene.mask.shape == (h, w)
        assert 0.5 < scene.mask.mean() < 1.0
    else:
        assert scene.mask is None
    # The decoded gt explains the pair: warping the right image with it matches the left image
    # far better than with a wrongly scaled gt.
    e = warp_error(scene, gt)
    assert e < 0.6 * warp_error(scene, gt * 2) and e < 0.6 * warp_error(scene, gt * 0.5), rel


def test_middlebury2005_dmin_is_not_added():
    path = data_path("middlebury2005_2006_half/Aloe")
    scene = segstereo.load_scene(path)
    dmin = float((path / "dmin.txt").read_text())
    assert dmin > 100  # a full-size offset: adding it would be absurd at half size
    assert warp_error(scene, scene.gt) < 0.3 * warp_error(scene, scene.gt + np.float32(dmin))
    raw = segstereo.read_image(path / "disp1.png", "grey")
    assert np.array_equal(np.isposinf(scene.gt), raw == 0)
    assert np.array_equal(scene.gt[raw > 0], raw[raw > 0].astype(np.float32) / 2)


def test_middlebury2001_special_ground_truth_files():
    tsukuba = segstereo.load_scene(data_path("middlebury2001/tsukuba"))
    raw = segstereo.read_image(tsukuba.path / "truedisp.pgm", "grey")
    assert np.array_equal(tsukuba.gt[raw > 0], raw[raw > 0] / np.float32(16))  # info.txt: scale 16
    venus = segstereo.load_scene(data_path("middlebury2001/venus"))
    gt_png = segstereo.read_image(venus.path / "groundtruth.png", "grey")
    assert np.array_equal(venus.gt, gt_png.astype(np.float32) / 8)  # info.txt: scale 8
    # disp6.pgm belongs to the right view: it explains the pair worse from the left.
    disp6 = segstereo.read_image(venus.path / "disp6.pgm", "grey").astype(np.float32) / 8
    assert warp_error(venus, venus.gt) < 0.93 * warp_error(venus, disp6)


def test_palette_masks_are_read_as_grey():
    scene = segstereo.load_scene(data_path("middlebury2003_quarter/cones"))
    idx = segstereo.read_image(scene.path / "nonocc.png", "grey")
    assert set(np.unique(idx).tolist()) == {0, 255}
    assert np.array_equal(scene.mask, idx == 255)


def test_middlebury2014_mask_excludes_occluded():
    scene = segstereo.load_scene(data_path("middlebury2014_Q/Adirondack"))
    raw = segstereo.read_image(scene.path / "mask0nocc.png", "grey")
    assert set(np.unique(raw).tolist()) == {0, 128, 255}
    assert np.array_equal(scene.mask, raw == 255)
    assert scene.calib["ndisp"] == 73 and scene.calib["cam0"].shape == (3, 3)


def test_kitti_calib_and_noc_ground_truth():
    scene = segstereo.load_scene(data_path("kitti2012/000027_10"))
    assert scene.calib["baseline"] == pytest.approx(0.537, abs=0.001)
    noc = segstereo.read_kitti_disparity(scene.path / "disp_noc.png")
    assert np.array_equal(scene.gt, noc, equal_nan=False)
    assert segstereo.load_scene(data_path("kitti2015/000046_10")).calib is None


# ---------------------------------------------------------------------------
# Middlebury 2014 H without H ground truth: scored against Q
# ---------------------------------------------------------------------------


def test_h_scene_without_gt_is_scored_against_q():
    h = segstereo.load_scene(data_path("middlebury2014_H/Adirondack"))
    q = segstereo.load_scene(data_path("middlebury2014_Q/Adirondack"))
    assert h.gt is None and h.has_ground_truth
    assert h.score_ref.gt.shape == q.gt.shape == (h.left.shape[0] // 2, h.left.shape[1] // 2)
    assert h.ndisp == 145 and h.scale == 0.5
    # An H disparity that is Q's gt upsampled (x2 in value, 2x2 blocks) scores perfectly.
    perfect = np.kron(np.where(np.isfinite(q.gt), q.gt * 2, np.inf), np.ones((2, 2))).astype(np.float32)
    r = h.score(perfect)
    assert r.n == int((np.isfinite(q.gt) & q.mask).sum())
    assert r.bad0_5 == 0.0 and r.invalid == 0.0 and r.avgerr == 0.0
    # Off by 1.5 H px everywhere = 0.75 Q px: bad0.5 but not bad1.0.
    r2 = h.score(perfect + np.float32(1.5))
    assert r2.bad0_5 == 100.0 and r2.bad1_0 == 0.0
    # Full-resolution units use Q's scale (0.25): 0.75 Q px = 3 full-res px.
    r3 = h.score(perfect + np.float32(1.5), full_resolution_units=True)
    assert r3.bad2_0 == 100.0 and r3.bad4_0 == 0.0 and r3.avgerr == pytest.approx(3.0)
    with pytest.raises(ValueError, match="shape"):
        h.score(perfect[:-1])


def test_h_scene_with_its_own_gt_uses_it():
    h = segstereo.load_scene(data_path("middlebury2014_H/Teddy"))
    assert h.gt is not None and h.gt.shape == h.left.shape[:2] and h.score_ref is None
    assert h.score(h.gt).bad0_5 == 0.0


def test_scene_without_any_gt_cannot_be_scored(tmp_path):
    scene = _plain_scene(tmp_path / "set_F" / "s", gt=False)
    assert not scene.has_ground_truth
    with pytest.raises(ValueError, match="no ground truth"):
        scene.score(np.zeros(scene.left.shape[:2], np.float32))


# ---------------------------------------------------------------------------
# list_scenes
# ---------------------------------------------------------------------------


def _readme_scenes(root: Path):
    text = (root / "README.md").read_text()
    out = []
    for dataset, names in re.findall(r"^- (\w+): (.+)$", text, flags=re.M):
        out += [root / dataset / n for n in names.split()]
    return sorted(out)


def test_list_scenes_finds_every_scene(data):
    if not (data / "README.md").is_file():
        pytest.skip("no README.md listing the scenes")
    found = segstereo.list_scenes(data)
    assert found == _readme_scenes(data)
    assert len(found) == 52
    assert found == sorted(found)
    assert segstereo.list_scenes(str(data)) == found  # str or Path


def test_list_scenes_dataset_and_scene_dirs(data):
    q = data / "middlebury2014_Q"
    if not q.is_dir():
        pytest.skip("middlebury2014_Q absent")
    scenes = segstereo.list_scenes(q)
    assert [p.name for p in scenes] == sorted(p.name for p in q.iterdir() if p.is_dir())
    assert segstereo.list_scenes(q / "Teddy") == [q / "Teddy"]


def test_list_scenes_errors_and_empty(tmp_path):
    with pytest.raises(FileNotFoundError):
        segstereo.list_scenes(tmp_path / "nothing")
    (tmp_path / "empty").mkdir()
    assert segstereo.list_scenes(tmp_path / "empty") == []


# ---------------------------------------------------------------------------
# Plain Middlebury 2014 layout anywhere, and malformed scenes
# ---------------------------------------------------------------------------


def _plain_scene(d: Path, w=20, h=12, gt=True, mask=True, calib=True):
    d.mkdir(parents=True)
    rng = np.random.default_rng(0)
    left = rng.integers(0, 256, (h, w, 3)).astype(np.uint8)
    segstereo.write_image(d / "im0.png", left)
    segstereo.write_image(d / "im1.png", np.roll(left, -3, axis=1))
    if gt:
        g = np.full((h, w), 3.0, np.float32)
        g[0, 0] = np.inf
        segstereo.write_pfm(d / "disp0GT.pfm", g)
    if mask:
        m = np.full((h, w), 255, np.uint8)
        m[:, :3] = 128
        segstereo.write_image(d / "mask0nocc.png", m)
    if calib:
        segstereo.write_calib(d / "calib.txt", dict(cam0=np.eye(3), cam1=np.eye(3), doffs=0.0, baseline=100.0,
                                                   width=w, height=h, ndisp=16))
    return segstereo.load_scene(d) if gt or mask or calib else None


@pytest.mark.parametrize("parent,scale", [("mine_Q", 0.25), ("trainingH", 0.5), ("stuff_F", 1.0), ("anything", 1.0)])
def test_plain_2014_layout_anywhere(tmp_path, parent, scale):
    scene = _plain_scene(tmp_path / parent / "synthetic")
    assert scene.dataset == parent and scene.name == "synthetic"
    assert scene.scale == scale and scene.ndisp == 16
    assert scene.gt.shape == (12, 20) and np.isposinf(scene.gt[0, 0]) and scene.gt[5, 5] == 3.0
    assert scene.mask[:, :3].sum() == 0 and scene.mask[:, 3:].all()
    perfect = scene.gt.copy()
    assert scene.score(perfect).bad0_5 == 0.0
    assert segstereo.evaluate_scene(scene, perfect).n == int((scene.mask & np.isfinite(scene.gt)).sum())


def test_scene_errors_name_the_file(tmp_path):
    d = tmp_path / "set_Q" / "s"
    _plain_scene(d)
    # Images of different sizes.
    segstereo.write_image(d / "im1.png", np.zeros((12, 21, 3), np.uint8))
    with pytest.raises(ValueError, match="im1.png"):
        segstereo.load_scene(d)
    segstereo.write_image(d / "im1.png", np.zeros((12, 20, 3), np.uint8))
    # Ground truth of the wrong size.
    segstereo.write_pfm(d / "disp0GT.pfm", np.zeros((11, 20), np.float32))
    with pytest.raises(ValueError, match="disp0GT.pfm"):
        segstereo.load_scene(d)
    # Truncated ground truth.
    segstereo.write_pfm(d / "disp0GT.pfm", np.zeros((12, 20), np.float32))
    (d / "disp0GT.pfm").write_bytes((d / "disp0GT.pfm").read_bytes()[:-7])
    with pytest.raises(ValueError, match=r"disp0GT.pfm.*truncated"):
        segstereo.load_scene(d)
    segstereo.write_pfm(d / "disp0GT.pfm", np.zeros((12, 20), np.float32))
    # Mask of the wrong size.
    segstereo.write_image(d / "mask0nocc.png", np.zeros((12, 19), np.uint8))
    with pytest.raises(ValueError, match="mask0nocc.png"):
        segstereo.load_scene(d)
    segstereo.write_image(d / "mask0nocc.png", np.zeros((12, 20), np.uint8))
    # Calibration without ndisp, then missing.
    text = (d / "calib.txt").read_text()
    (d / "calib.txt").write_text("\n".join(ln for ln in text.splitlines() if not ln.startswith("ndisp")))
    with pytest.raises(ValueError, match=r"calib.txt.*'ndisp'"):
        segstereo.load_scene(d)
    (d / "calib.txt").write_text(text.replace("width=20", "width=40"))
    with pytest.raises(ValueError, match="calib.txt"):
        segstereo.load_scene(d)
    (d / "calib.txt").unlink()
    with pytest.raises(ValueError, match="calib.txt"):
        segstereo.load_scene(d)
    # Grey right image with a colour left one.
    _plain_scene(tmp_path / "set_Q" / "t")
    segstereo.write_image(tmp_path / "set_Q" / "t" / "im1.png", np.zeros((12, 20), np.uint8))
    with pytest.raises(ValueError, match="im1.png"):
        segstereo.load_scene(tmp_path / "set_Q" / "t")


def test_not_a_scene(tmp_path):
    with pytest.raises(FileNotFoundError):
        segstereo.load_scene(tmp_path / "nope")
    (tmp_path / "x").mkdir()
    with pytest.raises(ValueError, match="not a scene directory"):
        segstereo.load_scene(tmp_path / "x")


def test_ambiguous_old_middlebury_layouts_are_refused(tmp_path):
    src = data_path("middlebury2003_quarter/teddy")
    for name, needle in (("elsewhere", "2001 or 2003"), ("middlebury2003_tiny", "half, quarter or full")):
        d = tmp_path / name / "teddy"
        shutil.copytree(src, d)
        with pytest.raises(ValueError, match=needle):
            segstereo.load_scene(d)


def test_scene_repr_is_short():
    scene = segstereo.load_scene(data_path("middlebury2014_Q/Teddy"))
    text = repr(scene)
    assert "middlebury2014_Q/Teddy" in text and len(text) < 200
