"""Bad input to the Python layer: argument checks of the wrappers and the commands,
atomic JSON files, refusal to overwrite a scene. One test per defect; each checks
that the error names the argument and that nothing was destroyed."""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path

import numpy as np
import pytest

import segstereo
from segstereo import _core, cli, evaluation, matching, methods, synth, viz
from segstereo import io as sio
from segstereo import report as report_mod

W, H = 64, 48


def run_cli(argv, capsys):
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def scene_dir(tmp_path_factory) -> Path:
    """A small synthetic scene in the Middlebury 2014 layout (read only: tests copy what they change)."""
    d = tmp_path_factory.mktemp("bad_input") / "synthetic" / "s0"
    synth.write_middlebury(synth.scene(W, H, seed=5, num_objects=2), d)
    return d


@pytest.fixture
def clean_registry(monkeypatch):
    monkeypatch.setattr(methods, "_REGISTRY", dict(methods._REGISTRY))


def _strict_json(text: str):
    """json.loads that fails on NaN / Infinity (which Python's json accepts by default)."""
    def bad(name):
        raise ValueError(f"not strict JSON: {name}")
    return json.loads(text, parse_constant=bad)


# --------------------------------------------------------------------------- 1. match / Matcher: ndisp, min_disparity


def test_match_accepts_numpy_scalars_for_ndisp_and_min_disparity():
    assert matching.make_options(ndisp=np.int64(16)).max_disparity == 16
    assert matching.make_options(ndisp=np.float32(16)).max_disparity == 16
    o = matching.make_options(ndisp=np.int16(10), min_disparity=np.int32(2))
    assert (o.min_disparity, o.max_disparity) == (2, 12)
    assert matching.make_options(min_disparity=np.float64(1.5)).min_disparity == 1.5
    assert segstereo.Matcher(ndisp=np.int64(16), min_disparity=np.int32(0)).options.max_disparity == 16


@pytest.mark.parametrize("kw, name", [
    (dict(ndisp=True), "ndisp"), (dict(ndisp=np.bool_(True)), "ndisp"), (dict(ndisp="16"), "ndisp"),
    (dict(ndisp=[16]), "ndisp"), (dict(min_disparity=False), "min_disparity"), (dict(min_disparity="0"), "min_disparity"),
])
def test_match_rejects_bool_and_non_numbers(kw, name):
    with pytest.raises(TypeError, match=rf"^{name} must be a real number"):
        matching.make_options(**kw)
    with pytest.raises(TypeError, match=rf"^{name} must be a real number"):
        segstereo.Matcher(**kw)


def test_match_bad_values_still_value_errors():
    for bad in (0, -3, np.float64("nan"), np.inf, 10**400):
        with pytest.raises(ValueError, match="ndisp must be a positive finite number"):
            matching.make_options(ndisp=bad)
    with pytest.raises(ValueError, match="min_disparity must be a finite number"):
        matching.make_options(min_disparity=np.float32("inf"))


def test_ndisp_and_max_disparity_together_is_an_error():
    img = np.zeros((16, 16), np.uint8)
    with pytest.raises(ValueError, match=r"ndisp \(16\) and max_disparity \(10\).*give one of them"):
        matching.make_options(ndisp=16, max_disparity=10)
    with pytest.raises(ValueError, match="ndisp.*max_disparity"):
        segstereo.Matcher(ndisp=16, max_disparity=10.0)
    with pytest.raises(ValueError, match="ndisp.*max_disparity"):
        segstereo.match(img, img, ndisp=16, max_disparity=10)
    # Either alone is fine (and means the same).
    assert matching.make_options(max_disparity=16).max_disparity == matching.make_options(ndisp=16).max_disparity


# --------------------------------------------------------------------------- 2. segstereo match


def _match_args(scene_dir: Path, out: Path, *extra):
    return ["match", scene_dir / "im0.png", scene_dir / "im1.png", "-o", out, *extra]


@pytest.mark.parametrize("extra, message", [
    (["--png", "d.jpg"], r"--png '.*d\.jpg': extension '\.jpg' is not supported.*allowed: \.png, \.ppm"),
    (["--png", "d.pgm"], r"extension '\.pgm' is not supported"),  # the picture is RGB
    (["--png", "d.png", "--range", "5", "5"], r"--range must be finite with VMAX > VMIN, got 5 5"),
    (["--png", "d.png", "--range", "0", "inf"], r"--range must be finite"),
])
def test_match_checks_png_and_range_before_matching(scene_dir, tmp_path, capsys, extra, message):
    out = tmp_path / "d.pfm"
    out.write_bytes(b"old result")
    extra = [str(tmp_path / e) if e.startswith("d.") else e for e in extra]
    code, stdout, err = run_cli(_match_args(scene_dir, out, *extra), capsys)
    assert out.read_bytes() == b"old result"  # -o was not replaced
    assert "segstereo match (" not in stdout  # the matcher did not run
    assert code == 2 and re.search(message, err), err


def test_match_refuses_to_overwrite_an_input(scene_dir, tmp_path, capsys):
    d = tmp_path / "scene"
    d.mkdir()
    for name in ("im0.png", "im1.png", "calib.txt"):
        (d / name).write_bytes((scene_dir / name).read_bytes())
    before = {name: (d / name).read_bytes() for name in ("im0.png", "im1.png", "calib.txt")}
    left, right = d / "im0.png", d / "im1.png"
    os.link(right, tmp_path / "hard.png")  # another name of the right image
    (tmp_path / "soft.png").symlink_to(left)
    cases = [
        (["-o", left], "-o .* is the same file as the LEFT input"),
        (["-o", d / ".." / "scene" / "im1.png"], "-o .* is the same file as the RIGHT input"),
        (["-o", tmp_path / "soft.png"], "-o .* is the same file as the LEFT input"),
        (["-o", tmp_path / "d.pfm", "--png", left], "--png .* is the same file as the LEFT input"),
        (["-o", tmp_path / "d.pfm", "--png", tmp_path / "hard.png"], "--png .* is the same file as the RIGHT input"),
        (["-o", d / "calib.txt", "--calib", d / "calib.txt"], "-o .* is the same file as the --calib input"),
        (["-o", tmp_path / "d.png", "--png", tmp_path / "." / "d.png"], "-o and --png name the same file"),
    ]
    for extra, message in cases:
        code, stdout, err = run_cli(["match", left, right, *extra], capsys)
        assert code == 2 and re.search(message, err), (extra, err)
        assert "segstereo match (" not in stdout
    assert {name: (d / name).read_bytes() for name in before} == before
    assert not (tmp_path / "d.pfm").exists() and not (tmp_path / "d.png").exists()


def test_match_calib_of_another_size_is_an_error(scene_dir, tmp_path, capsys):
    calib = segstereo.read_calib(scene_dir / "calib.txt")
    calib.update(width=2 * W, height=2 * H, ndisp=2 * calib["ndisp"])
    segstereo.write_calib(tmp_path / "calib.txt", calib)
    out = tmp_path / "d.pfm"
    code, stdout, err = run_cli(_match_args(scene_dir, out, "--calib", tmp_path / "calib.txt"), capsys)
    assert code == 2, err
    assert f"is for {2 * W}x{2 * H} images" in err and f"is {W}x{H}" in err and "--calib" in err
    assert not out.exists()
    # The scene's own calib.txt is fine.
    code, stdout, err = run_cli(_match_args(scene_dir, out, "--calib", scene_dir / "calib.txt"), capsys)
    assert code == 0, err


def test_match_option_list_is_what_minus_o_accepts(scene_dir, tmp_path, capsys):
    out = tmp_path / "d.pfm"
    for name, flag in (("max_disparity", "--ndisp"), ("min_disparity", "--min-disparity")):
        code, _, err = run_cli(_match_args(scene_dir, out, "-O", f"{name}=10"), capsys)
        assert code == 2 and f"-O {name}" in err and flag in err, err
        assert "unknown matcher option" not in err
    code, _, err = run_cli(_match_args(scene_dir, out, "-O", "bogus=1"), capsys)
    assert code == 2 and "unknown matcher option 'bogus'" in err
    allowed = set(err.split("allowed: ", 1)[1].strip().split(", "))
    assert "max_disparity" not in allowed and "min_disparity" not in allowed
    assert {"sampled_rows", "preset", "threads"} <= allowed
    for name in sorted(allowed - {"preset", "correspondence"})[:3]:  # a few listed names are really accepted
        assert name in matching.option_names()
    assert not out.exists()


# --------------------------------------------------------------------------- 3. atomic JSON files


def _inf_stats_method(scene, **options):
    return {"disparity": scene.gt.astype(np.float32), "stats": {"ratio": math.inf, "low": -math.inf, "n": 3}}


def test_eval_json_writes_inf_as_null_over_an_old_file(scene_dir, tmp_path, capsys, clean_registry):
    methods.register_method("inf_stats", _inf_stats_method)
    path = tmp_path / "out.json"
    path.write_text('{"old": true}')
    code, _, err = run_cli(["eval", "--method", "inf_stats", "--jobs", "1", scene_dir, "--json", path], capsys)
    assert code == 0, err
    data = _strict_json(path.read_text())
    assert data["rows"][0]["stats"] == {"ratio": None, "low": None, "n": 3}
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]  # no temporary left behind


def test_eval_json_directory_is_checked_before_the_evaluation(scene_dir, tmp_path, capsys, clean_registry):
    calls = []
    methods.register_method("counting", lambda scene: calls.append(1) or scene.gt.astype(np.float32))
    for path, message in ((tmp_path / "missing" / "out.json", "--json: the directory of .* does not exist"),
                          (tmp_path, "--json: .* is a directory")):
        code, out, err = run_cli(["eval", "--method", "counting", "--jobs", "1", scene_dir, "--json", path], capsys)
        assert code == 2 and re.search(message, err), err
    assert calls == []  # the method never ran
    assert not (tmp_path / "missing").exists()


@pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0, reason="root may write anywhere")
def test_eval_json_unwritable_directory_is_checked_first(scene_dir, tmp_path, capsys, clean_registry):
    calls = []
    methods.register_method("counting", lambda scene: calls.append(1) or scene.gt.astype(np.float32))
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        code, _, err = run_cli(["eval", "--method", "counting", "--jobs", "1", scene_dir, "--json", ro / "o.json"],
                               capsys)
    finally:
        ro.chmod(0o700)
    assert code == 2 and "--json: cannot write into" in err and calls == []


def test_report_results_json_with_inf_is_valid(scene_dir, tmp_path, clean_registry):
    methods.register_method("inf_stats", _inf_stats_method)
    rows = evaluation.run_evaluation([scene_dir], evaluation.EvalConfig(methods=["inf_stats"]), jobs=1)
    out = tmp_path / "rep"
    out.mkdir()
    (out / "results.json").write_text('{"old": true}')
    files = report_mod.write_report(out, rows, {"command": "test", "ratio": np.float64("inf")})
    data = _strict_json(Path(files["json"]).read_text())
    assert data["rows"][0]["stats"]["ratio"] is None and data["meta"]["ratio"] is None
    assert not [p for p in out.iterdir() if p.name.endswith(".tmp")]


def test_atomic_json_write_keeps_the_old_file_on_error(tmp_path, monkeypatch):
    path = tmp_path / "results.json"
    path.write_text('{"old": true}')
    path.chmod(0o640)
    with pytest.raises(TypeError):
        sio._write_json_atomic(path, {"rows": [1, 2, {3}]})  # a set is not JSON: fails while serialising
    assert path.read_text() == '{"old": true}'

    def failing_replace(src, dst):
        raise OSError(28, "No space left on device")  # a failure once the temporary is written

    with monkeypatch.context() as m:
        m.setattr(sio.os, "replace", failing_replace)
        with pytest.raises(OSError, match="No space left"):
            sio._write_json_atomic(path, {"new": 1})
    assert path.read_text() == '{"old": true}'
    assert [p.name for p in tmp_path.iterdir()] == ["results.json"]  # the temporary was removed
    sio._write_json_atomic(path, {"a": np.float32("nan"), "b": np.arange(2), "c": (np.int64(4), np.inf)})
    assert _strict_json(path.read_text()) == {"a": None, "b": [0, 1], "c": [4, None]}
    assert path.stat().st_mode & 0o777 == 0o640  # the old file's mode is kept
    fresh = tmp_path / "fresh.json"
    sio._write_json_atomic(fresh, {})
    umask = os.umask(0o022)
    os.umask(umask)
    assert fresh.stat().st_mode & 0o777 == 0o666 & ~umask  # as open() would make it, not mkstemp's 0600


# --------------------------------------------------------------------------- 4. synth / demo do not overwrite a scene


def _fake_real_scene(d: Path) -> dict:
    d.mkdir(parents=True, exist_ok=True)
    files = {"im0.png": b"real left", "im1.png": b"real right", "calib.txt": b"real calib"}
    for name, data in files.items():
        (d / name).write_bytes(data)
    return files


def _unchanged(d: Path, files: dict) -> bool:
    return all((d / name).read_bytes() == data for name, data in files.items())


def test_write_middlebury_refuses_existing_scene_files(tmp_path):
    d = tmp_path / "real"
    files = _fake_real_scene(d)
    s = synth.scene(32, 24, seed=1)
    with pytest.raises(FileExistsError, match=r"already holds im0\.png, im1\.png, calib\.txt.*overwrite=True"):
        synth.write_middlebury(s, d)
    assert _unchanged(d, files) and sorted(os.listdir(d)) == sorted(files)
    (tmp_path / "gt1").mkdir()
    (tmp_path / "gt1" / "disp1GT.pfm").write_bytes(b"x")
    synth.write_middlebury(s, tmp_path / "gt1")  # a right-view file is only in the way with right_gt
    with pytest.raises(FileExistsError, match="disp1GT.pfm"):
        synth.write_middlebury(s, tmp_path / "gt1", right_gt=True, overwrite=False)
    with pytest.raises(TypeError, match="overwrite must be a bool"):
        synth.write_middlebury(s, d, overwrite="yes")
    written = synth.write_middlebury(s, d, overwrite=True)
    assert len(written) == 5 and np.array_equal(segstereo.read_image(d / "im0.png"), s.left)


def test_synth_command_refuses_without_force(tmp_path, capsys):
    d = tmp_path / "real"
    files = _fake_real_scene(d)
    code, out, err = run_cli(["synth", "--width", "32", "--height", "24", "-o", d], capsys)
    assert code == 2 and "already holds im0.png" in err and "--force" in err, err
    assert _unchanged(d, files)
    code, out, err = run_cli(["synth", "--width", "32", "--height", "24", "-o", d, "--force"], capsys)
    assert code == 0, err
    assert segstereo.read_image(d / "im0.png").shape == (24, 32, 3)


def test_demo_keep_refuses_without_force(tmp_path, capsys):
    d = tmp_path / "real"
    files = _fake_real_scene(d)
    code, out, err = run_cli(["demo", "--width", "48", "--height", "32", "--keep", d], capsys)
    assert code == 2 and "already holds" in err and "--force" in err, err
    assert _unchanged(d, files) and "sgbm" not in out  # nothing was evaluated
    code, out, err = run_cli(["demo", "--width", "48", "--height", "32", "--force"], capsys)
    assert code == 2 and "--force goes with --keep" in err
    code, out, err = run_cli(["demo", "--width", "48", "--height", "32", "--keep", d, "--force"], capsys)
    assert code == 0, err
    assert "sgbm" in out and segstereo.read_image(d / "im0.png").shape == (32, 48, 3)


# --------------------------------------------------------------------------- 5. integers: resize_scene and the others


@pytest.fixture(scope="module")
def small_scene(scene_dir):
    return segstereo.load_scene(scene_dir)


@pytest.mark.parametrize("width, height, exc, message", [
    (40.9, 30, TypeError, "resize_scene: width must be an integer, got float 40.9"),
    (40, 30.0, TypeError, "resize_scene: height must be an integer, got float 30.0"),
    ("abc", 30, TypeError, "resize_scene: width must be an integer, got str 'abc'"),
    (True, 30, TypeError, "resize_scene: width must be an integer, got bool True"),
    (2**31, 30, ValueError, "resize_scene: width must be at most 2147483647, got 2147483648"),
    (40, -(2**40), ValueError, "resize_scene: height is -1099511627776; the size must be at least 1x1"),
])
def test_resize_scene_requires_integer_sizes(small_scene, width, height, exc, message):
    with pytest.raises(exc, match=re.escape(message)):
        segstereo.resize_scene(small_scene, width, height)


def test_resize_scene_takes_numpy_integers(small_scene):
    r = segstereo.resize_scene(small_scene, np.int64(32), np.int32(24))
    assert r.left.shape[:2] == (24, 32) and r.name.endswith("@32x24")
    with pytest.raises(TypeError, match="interpolation must be a string"):
        segstereo.resize_scene(small_scene, 32, 24, interpolation=1)


def test_other_public_functions_require_integers():
    with pytest.raises(TypeError, match="LineSegmenter: width must be an integer, got float 5.7"):
        segstereo.LineSegmenter(5.7)
    with pytest.raises(TypeError, match="LineSegmenter: channels must be an integer"):
        segstereo.LineSegmenter(8, 3.0)
    with pytest.raises(TypeError, match="LineSegmenter: height must be an integer"):
        segstereo.LineSegmenter(8, 1, np.uint8, height="2")
    assert segstereo.LineSegmenter(np.int64(8), np.int32(1)).width == 8
    with pytest.raises(TypeError, match="run_evaluation: jobs must be an integer"):
        evaluation.run_evaluation([], evaluation.EvalConfig(methods=["sgbm"]), jobs=1.5)
    with pytest.raises(ValueError, match="run_evaluation: jobs must be at least 1"):
        evaluation.run_evaluation([], evaluation.EvalConfig(methods=["sgbm"]), jobs=0)
    with pytest.raises(TypeError, match="EvalConfig.ndisp must be an integer"):
        evaluation.run_evaluation([], evaluation.EvalConfig(methods=["sgbm"], ndisp=40.9), jobs=1)
    with pytest.raises(TypeError, match="make_calib: width must be an integer"):
        synth.make_calib(64.5, 48, 16)
    if hasattr(_core, "hw_simulate"):
        with pytest.raises(TypeError, match="estimate: width must be an integer, got float 100.5"):
            segstereo.hw.estimate(100.5, 96)
        with pytest.raises(TypeError, match="estimate: channels must be an integer"):
            segstereo.hw.estimate(128, 96, channels="3")
        assert segstereo.hw.estimate(np.int64(128), np.int32(96))["width"] == 128


def test_bool_and_number_arguments_are_not_converted_silently():
    img = np.zeros((8, 8), np.uint8)
    with pytest.raises(TypeError, match="segment: labels must be a bool"):
        segstereo.segment(img, labels="no")
    d = np.ones((4, 4), np.float32)
    with pytest.raises(TypeError, match="evaluate: full_resolution_units must be a bool"):
        segstereo.evaluate(d, d, full_resolution_units="no")
    with pytest.raises(TypeError, match="evaluate: scale must be a real number"):
        segstereo.evaluate(d, d, scale="0.5")
    with pytest.raises(TypeError, match="disparity_to_depth: baseline must be a real number"):
        segstereo.disparity_to_depth(d, "1", 700.0)
    with pytest.raises(TypeError, match="disparity_to_depth: doffs must be a real number"):
        segstereo.disparity_to_depth(d, 1.0, 700.0, doffs=True)
    with pytest.raises(TypeError, match="colorize_disparity: vmin must be a real number"):
        viz.colorize_disparity(d, "0", 1)


# --------------------------------------------------------------------------- 6. sgbm pad_left, hw --json


def test_sgbm_pad_left_must_be_a_bool(small_scene):
    with pytest.raises(TypeError, match=r"sgbm: pad_left must be a bool \(True or False\), got str 'no'"):
        segstereo.baselines.sgbm(small_scene.left, small_scene.right, 16, pad_left="no")
    with pytest.raises(TypeError, match="pad_left must be a bool"):
        segstereo.baselines.sgbm(small_scene.left, small_scene.right, 16, pad_left=1)
    a = segstereo.baselines.sgbm(small_scene.left, small_scene.right, 16, pad_left=np.bool_(False))
    b = segstereo.baselines.sgbm(small_scene.left, small_scene.right, 16, pad_left=False)
    np.testing.assert_array_equal(a, b)


@pytest.mark.skipif(not hasattr(_core, "hw_simulate"), reason="built without the hardware model")
def test_hw_json_is_strict_for_numpy_floats(monkeypatch, capsys):
    real = segstereo.hw.estimate

    def estimate(*args, **kwargs):
        r = real(*args, **kwargs)
        r.update(fps=np.float64("inf"), latency_us=np.float32("nan"), extra=np.array([1.0, np.inf]),
                 count=np.int64(7), left_segments=[1, 2])
        return r

    monkeypatch.setattr(segstereo.hw, "estimate", estimate)
    code, out, err = run_cli(["hw", "--analytic", "--width", "128", "--height", "96", "--json"], capsys)
    assert code == 0, err
    data = _strict_json(out)
    assert data["fps"] is None and data["latency_us"] is None and data["extra"] == [1.0, None]
    assert data["count"] == 7 and "left_segments" not in data and data["width"] == 128


# --------------------------------------------------------------------------- 7. masked arrays


def test_evaluate_rejects_masked_arrays(small_scene):
    gt = small_scene.gt
    disp = np.where(np.isfinite(gt), gt, 0).astype(np.float32)
    gt_m = np.ma.masked_array(gt, mask=np.zeros(gt.shape, bool))
    gt_m[: H // 2] = np.ma.masked
    with pytest.raises(TypeError, match=r"evaluate: gt is a numpy masked array.*mask=~np.ma.getmaskarray\(gt\)"):
        segstereo.evaluate(disp, gt_m)
    with pytest.raises(TypeError, match="evaluate: mask is a numpy masked array"):
        segstereo.evaluate(disp, gt, np.ma.masked_array(np.ones(gt.shape, bool)))
    with pytest.raises(TypeError, match=r"evaluate: disp is a numpy masked array.*disp.filled\(np.inf\)"):
        segstereo.evaluate(np.ma.masked_invalid(disp), gt)
    with pytest.raises(TypeError, match="evaluate_scene: disp is a numpy masked array"):
        segstereo.evaluate_scene(small_scene, np.ma.masked_array(disp))
    with pytest.raises(TypeError, match="downsample_disparity: disp is a numpy masked array"):
        segstereo.downsample_disparity(np.ma.masked_array(disp))
    # What the message says to do works, and evaluates only the unmasked half.
    r = segstereo.evaluate(disp, gt_m.filled(np.inf), ~np.ma.getmaskarray(gt_m))
    assert r.n == int(np.isfinite(gt[H // 2:]).sum())


def test_sixteen_bit_masks_are_read_at_full_scale(scene_dir, tmp_path):
    # A 16-bit mask0nocc.png marks its pixels 65535, not 255: read as 255 only,
    # it would evaluate nothing (every metric NaN) without a word.
    import shutil

    d = tmp_path / "s16"
    shutil.copytree(scene_dir, d)
    m8 = sio.read_image(d / "mask0nocc.png", "grey")
    sio.write_image(d / "mask0nocc.png", (m8.astype(np.uint16) * 257))
    assert sio.read_image(d / "mask0nocc.png", "grey").dtype == np.uint16
    s8, s16 = segstereo.load_scene(str(scene_dir)), segstereo.load_scene(str(d))
    assert s16.mask.any()
    np.testing.assert_array_equal(s16.mask, s8.mask)
