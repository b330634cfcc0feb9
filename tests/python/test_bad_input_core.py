"""Bad input the C++ core must refuse with a clear error (not an abort, an
out-of-memory kill, a silently different file or a silent NaN): thread
counts, huge option values, strict option types, calibration extras,
writers that fail, PFM comments, evaluation masks."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import segstereo
from segstereo import _core


def pair(h: int = 48, w: int = 64) -> np.ndarray:
    return np.random.default_rng(0).integers(0, 255, (h, w), dtype=np.uint8)


def run_child(code: str, tmp_path: Path) -> subprocess.CompletedProcess:
    """Runs `code` in a fresh interpreter (for process-wide limits), with this
    process's import path."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=300)


# ---------------------------------------------------------------------------
# Threads
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("threads", [1025, 10**6, 2**31 - 1])
def test_threads_above_the_bound_name_the_field(threads):
    with pytest.raises(ValueError, match=r"threads must be in \[1, 1024\]"):
        segstereo.match(pair(), pair(), threads=threads)


def test_threads_that_do_not_fit_an_int_are_a_value_error():
    o = _core.MatcherOptions()
    with pytest.raises(ValueError, match="MatcherOptions.threads"):
        o.threads = 2**40


def test_threads_that_cannot_start_raise_instead_of_aborting(tmp_path):
    # An address-space limit leaving room for a few thread stacks: starting
    # 64 threads fails part way. That used to end the process with
    # "terminate called without an active exception" (SIGABRT).
    r = run_child("""
        import resource
        import numpy as np
        import segstereo
        img = np.random.default_rng(0).integers(0, 255, (120, 160), dtype=np.uint8)
        segstereo.match(img, img, threads=1)  # warm-up: modules, heap
        with open("/proc/self/statm") as f:
            vm = int(f.read().split()[0]) * resource.getpagesize()
        soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        resource.setrlimit(resource.RLIMIT_AS, (vm + (48 << 20), hard))
        try:
            segstereo.match(img, img, threads=64)
        except RuntimeError as e:
            print("RuntimeError:", e)
        else:
            print("no error")
    """, tmp_path)
    assert r.returncode == 0, (r.returncode, r.stderr[-2000:])
    assert "RuntimeError: could not start thread" in r.stdout, r.stdout + r.stderr[-2000:]
    assert "use fewer threads" in r.stdout


# ---------------------------------------------------------------------------
# Option values far beyond any use (they used to allocate until bad_alloc or
# the out-of-memory killer)
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("options, needle", [
    (dict(edge_candidates=10**8), r"ScanlineOptions.candidates must be in \[1, 4096\], got 100000000"),
    (dict(edge_candidates=4097), r"candidates must be in \[1, 4096\]"),
    (dict(max_skip=10**8), r"ScanlineOptions.max_skip must be in \[0, 1024\]"),
    (dict(radius=10**8, refinement=True), r"RefinerOptions.radius must be in \[1, 64\]"),
    (dict(window=2 * 10**6 + 1, refinement=True), r"RefinerOptions.window must be odd and in \[1, 63\]"),
    (dict(radius=65), r"RefinerOptions.radius"),  # checked with refinement off too, as every option
])
def test_huge_option_values_are_refused_before_any_allocation(options, needle):
    with pytest.raises(ValueError, match=needle):
        segstereo.match(pair(), pair(), **options)


def test_the_bounds_themselves_are_accepted():
    opts = segstereo.matching.make_options(edge_candidates=4096, max_skip=1024, radius=64, window=63, threads=1024)
    assert opts.scanline.edge_candidates == 4096 and opts.refine.window == 63 and opts.threads == 1024


# ---------------------------------------------------------------------------
# Option types: no bool for a number, no number for a bool
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("name, value", [
    ("lr_check", 0.5), ("lr_check", 1), ("lr_check", None), ("keep_labels", "yes"),
    ("sampled_rows", True), ("threads", False), ("sampled_rows", 2.0), ("edge_candidates", np.float32(8.9)),
    ("max_match_cost", True), ("colour", 1), ("subpixel", 0),
])
def test_option_types_are_strict(name, value):
    with pytest.raises(TypeError, match=name):
        segstereo.match(pair(), pair(), **{name: value})


@pytest.mark.parametrize("cls, name, value", [
    (_core.MatcherOptions, "lr_check", 0.5),
    (_core.MatcherOptions, "sampled_rows", True),
    (_core.MatcherOptions, "lr_tolerance", True),
    (_core.RefinerOptions, "subpixel", 1),
    (_core.ScanlineOptions, "edge_candidates", 3.0),
    (_core.SegmenterOptions, "colour", 0),
    (_core.SgbmOptions, "pad_left", 1),
    (_core.SgbmOptions, "ndisp", True),
    (_core.SynthOptions, "threads", True),
])
def test_core_setters_are_strict(cls, name, value):
    o = cls()
    before = getattr(o, name)
    with pytest.raises(TypeError, match=f"{cls.__name__}.{name} must be"):
        setattr(o, name, value)
    assert getattr(o, name) == before


def test_core_setters_take_numpy_scalars_and_ints_for_floats():
    o = _core.MatcherOptions()
    o.lr_check = np.bool_(True)
    o.sampled_rows = np.int64(120)
    o.lr_tolerance = 2  # an int is a real number
    o.max_match_cost = np.float32(1.5)
    assert o.lr_check is True and o.sampled_rows == 120 and o.lr_tolerance == 2.0 and o.max_match_cost == 1.5


# ---------------------------------------------------------------------------
# write_calib: what it writes reads back as it was
# ---------------------------------------------------------------------------

CALIB = {
    "cam0": np.array([[1038.018, 0, 322.037], [0, 1038.018, 243.393], [0, 0, 1]]),
    "cam1": np.array([[1038.018, 0, 375.308], [0, 1038.018, 243.393], [0, 0, 1]]),
    "doffs": 53.271, "baseline": 176.252, "width": 718, "height": 496, "ndisp": 73,
}


@pytest.mark.parametrize("key, value, needle", [
    ("ndisp ", "5", "whitespace"),   # would read back as a second ndisp
    ("cam0 ", "x", "whitespace"),
    (" ", "x", "empty"),             # empty once trimmed
    ("#note", "lost", "'#'"),        # would read back as a comment
    ("note", "  padded  ", "whitespace"),  # would read back trimmed
])
def test_write_calib_refuses_extras_that_would_not_read_back(tmp_path, key, value, needle):
    with pytest.raises(ValueError, match=f"extra key '{key}'.*{needle}"):
        segstereo.write_calib(tmp_path / "calib.txt", dict(CALIB, **{key: value}))
    assert not (tmp_path / "calib.txt").exists()


def test_write_calib_extras_round_trip_exactly(tmp_path):
    extra = {"made by": "hand # not a comment", "formula": "Z = f * b / (d + doffs)", "empty": "", "x#y": "1"}
    segstereo.write_calib(tmp_path / "calib.txt", dict(CALIB, **extra))
    back = segstereo.read_calib(tmp_path / "calib.txt")
    assert {k: back[k] for k in extra} == extra
    assert set(back) == set(CALIB) | set(extra)


# ---------------------------------------------------------------------------
# Writers: a failed write leaves the old file and no temporary
# ---------------------------------------------------------------------------

def _noise(shape, dtype):
    rng = np.random.default_rng(1)
    return rng.integers(0, 255, shape).astype(dtype)


WRITERS = [
    ("write_pfm", "a.pfm", lambda p: segstereo.write_pfm(p, _noise((48, 64), np.float32))),
    ("write_image", "a.png", lambda p: segstereo.write_image(p, _noise((48, 64, 3), np.uint8))),
    ("write_kitti_disparity", "k.png",
     lambda p: segstereo.write_kitti_disparity(p, _noise((48, 64), np.float32) / np.float32(4))),
    ("write_calib", "calib.txt", lambda p: segstereo.write_calib(p, dict(CALIB, note="n" * 8000))),
]


@pytest.mark.parametrize("name, file, write", WRITERS, ids=[w[0] + ":" + w[1] for w in WRITERS])
def test_writer_errors_name_the_path_and_keep_the_directory_clean(tmp_path, name, file, write):
    missing = tmp_path / "no" / "such" / file
    with pytest.raises(OSError, match=r"does not exist") as e:
        write(missing)
    assert str(missing) in str(e.value)
    (tmp_path / "plain").write_text("a file")
    with pytest.raises(OSError, match=r"not a directory"):
        write(tmp_path / "plain" / file)
    target = tmp_path / file
    target.mkdir()
    (target / "inside").write_text("kept")
    with pytest.raises(OSError, match="directory"):
        write(target)
    assert (target / "inside").read_text() == "kept"
    assert sorted(os.listdir(tmp_path)) == sorted([file, "plain"])


def test_a_failed_write_leaves_the_old_file_unchanged(tmp_path):
    # A file size limit (root is bound by it too) makes every writer fail part
    # way, as a full disk does; it runs in a child so that this process keeps
    # its limits. Each old file must survive intact, with no temporary beside it.
    r = run_child("""
        import os, resource, signal
        import numpy as np
        import segstereo
        CALIB = dict(cam0=np.eye(3), cam1=np.eye(3), doffs=0.0, baseline=1.0, width=64, height=48, ndisp=16)
        noise = np.random.default_rng(1).integers(0, 255, (48, 64, 3))
        writers = {
            "a.pfm": lambda p: segstereo.write_pfm(p, noise[:, :, 0].astype(np.float32)),
            "a.png": lambda p: segstereo.write_image(p, noise.astype(np.uint8)),
            "k.png": lambda p: segstereo.write_kitti_disparity(p, noise[:, :, 0].astype(np.float32) / 4),
            "calib.txt": lambda p: segstereo.write_calib(p, dict(CALIB, note="n" * 8000)),
        }
        old = b"old contents that must survive"
        for name in writers:
            with open(name, "wb") as f:
                f.write(old)
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, resource.getrlimit(resource.RLIMIT_FSIZE)[1]))
        for name, write in writers.items():
            try:
                write(name)
                print(name, "no error")
            except OSError as e:
                print(name, "OSError", "File too large" in str(e))
            with open(name, "rb") as f:
                print(name, "unchanged" if f.read() == old else "CHANGED")
        print("entries", sorted(os.listdir(".")))
    """, tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    for name in ("a.pfm", "a.png", "k.png", "calib.txt"):
        assert f"{name} OSError True" in r.stdout, r.stdout
        assert f"{name} unchanged" in r.stdout, r.stdout
    assert "entries ['a.pfm', 'a.png', 'calib.txt', 'k.png']" in r.stdout, r.stdout


# ---------------------------------------------------------------------------
# PFM: a comment after the scale line is named as such
# ---------------------------------------------------------------------------

def test_pfm_comment_after_the_scale_line_is_named(tmp_path):
    data = np.array([[1.0, 2.0]], "<f4").tobytes()
    (tmp_path / "c.pfm").write_bytes(b"Pf\n2 1\n-1\n# written by hand\n" + data)
    with pytest.raises(ValueError, match=r"comment or extra text after the scale line \('# written by hand'"):
        segstereo.read_pfm(tmp_path / "c.pfm")
    # Comments between the header's tokens are read as before.
    (tmp_path / "ok.pfm").write_bytes(b"Pf\n# written by hand\n2 1\n-1\n" + data)
    assert segstereo.read_pfm(tmp_path / "ok.pfm").tolist() == [[1.0, 2.0]]
    # Bytes after the data that are no text: the header's size is wrong.
    (tmp_path / "x.pfm").write_bytes(b"Pf\n1 1\n-1\n" + data)
    with pytest.raises(ValueError, match="header's size is probably wrong"):
        segstereo.read_pfm(tmp_path / "x.pfm")


# ---------------------------------------------------------------------------
# evaluate: a mask outside the 0 / 128 / 255 convention
# ---------------------------------------------------------------------------

def test_evaluate_refuses_a_zero_one_mask_naming_the_values():
    gt = np.full((4, 5), 10, np.float32)
    d = gt + np.float32(0.25)
    m01 = np.zeros((4, 5), np.uint8)
    m01[1:3] = 1
    with pytest.raises(ValueError, match=r"mask holds 1 \(10 pixels\).*255 = evaluate"):
        segstereo.evaluate(d, gt, m01)
    with pytest.raises(ValueError, match=r"7 \(1 pixel\)"):
        segstereo.evaluate(d, gt, np.where(np.arange(20).reshape(4, 5) == 3, 7, 255).astype(np.uint8))
    # The convention's values, and the bool mask, evaluate as before.
    r = segstereo.evaluate(d, gt, (m01 * 255).astype(np.uint8))
    assert r.n == 10 and r.avgerr == 0.25
    assert segstereo.evaluate(d, gt, m01.astype(bool)).as_dict() == r.as_dict()
    assert segstereo.evaluate(d, gt, np.full((4, 5), 128, np.uint8)).n == 0
