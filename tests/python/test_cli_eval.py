"""``segstereo eval`` and the method registry."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import segstereo
from segstereo import cli, methods
from conftest import data_path


def make_scene(d: Path, shift: int = 4, w: int = 64, h: int = 24) -> Path:
    """A tiny synthetic Middlebury-2014-layout scene with constant disparity `shift`."""
    d.mkdir(parents=True)
    rng = np.random.default_rng(1)
    cells = rng.integers(0, 256, (h // 2, (w + shift) // 2 + 1, 3)).astype(np.uint8)
    wide = np.repeat(np.repeat(cells, 2, axis=0), 2, axis=1)[:h, : w + shift]
    segstereo.write_image(d / "im0.png", np.ascontiguousarray(wide[:, :w]))
    segstereo.write_image(d / "im1.png", np.ascontiguousarray(wide[:, shift: shift + w]))
    segstereo.write_pfm(d / "disp0GT.pfm", np.full((h, w), float(shift), np.float32))
    segstereo.write_calib(d / "calib.txt", dict(cam0=np.eye(3), cam1=np.eye(3), doffs=0.0, baseline=1.0,
                                               width=w, height=h, ndisp=16))
    return d


def run_cli(argv, capsys):
    code = cli.main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_eval_one_scene_prints_the_table(tmp_path, capsys):
    scene = make_scene(tmp_path / "toy_Q" / "shift4")
    code, out, err = run_cli(["eval", "--method", "sgbm", str(scene)], capsys)
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0].split() == ["scene", "method", "MP", "seconds", "bad1.0", "bad2.0", "invalid", "avgerr"]
    row = next(ln for ln in lines if ln.startswith("toy_Q/shift4"))
    cells = row.split()
    assert cells[1] == "sgbm" and float(cells[2]) == pytest.approx(64 * 24 / 1e6, abs=0.005)
    # The numbers are the scene's own metrics.
    s = segstereo.load_scene(scene)
    r = s.score(segstereo.baselines.sgbm(s.left, s.right, 16))
    assert [float(c) for c in cells[4:]] == pytest.approx([r.bad1_0, r.bad2_0, r.invalid, r.avgerr], abs=0.006)
    assert any(ln.startswith("mean (1)") for ln in lines)


def test_eval_means_per_dataset_and_json(tmp_path, capsys):
    make_scene(tmp_path / "root" / "a_Q" / "s1")
    make_scene(tmp_path / "root" / "a_Q" / "s2", shift=6)
    make_scene(tmp_path / "root" / "b_H" / "s3")
    out_json = tmp_path / "r.json"
    code, out, err = run_cli(["eval", str(tmp_path / "root"), "--ndisp", "32", "--full-res-units",
                              "--json", str(out_json)], capsys)
    assert code == 0, err
    assert [ln.split()[0] for ln in out.splitlines() if ln.startswith(("a_", "b_"))] == ["a_Q/s1", "a_Q/s2", "b_H/s3"]
    assert any(ln.startswith("mean a_Q (2)") for ln in out.splitlines())
    assert any(ln.startswith("mean b_H (1)") for ln in out.splitlines())
    data = json.loads(out_json.read_text())
    assert [r["scene"] for r in data["rows"]] == ["s1", "s2", "s3"]
    assert all(r["ndisp"] == 32 and r["full_resolution_units"] for r in data["rows"])
    assert data["rows"][0]["scale"] == 0.25 and data["rows"][2]["scale"] == 0.5
    assert set(data["rows"][0]["metrics"]) >= {"bad1_0", "bad2_0", "invalid", "avgerr", "a90", "d1", "n"}
    mean_a = next(m for m in data["means"] if m["dataset"] == "a_Q")
    assert mean_a["metrics"]["bad2_0"] == pytest.approx(
        (data["rows"][0]["metrics"]["bad2_0"] + data["rows"][1]["metrics"]["bad2_0"]) / 2)


def test_eval_errors_are_one_line_exit_2(tmp_path, capsys):
    code, out, err = run_cli(["eval", str(tmp_path / "missing")], capsys)
    assert code == 2 and err.count("\n") == 1 and "error" in err and "missing" in err
    (tmp_path / "empty").mkdir()
    code, _, err = run_cli(["eval", str(tmp_path / "empty")], capsys)
    assert code == 2 and "no scenes" in err
    scene = make_scene(tmp_path / "x_Q" / "s")
    code, _, err = run_cli(["eval", "--method", "nonsense", str(scene)], capsys)
    assert code == 2 and "nonsense" in err and "sgbm" in err
    code, _, err = run_cli(["eval", "--ndisp", "0", str(scene)], capsys)
    assert code == 2 and "ndisp" in err
    (scene / "disp0GT.pfm").write_bytes(b"Pf\n3 3\n-1\n")
    code, _, err = run_cli(["eval", str(scene)], capsys)
    assert code == 2 and "disp0GT.pfm" in err and err.count("\n") == 1


def test_eval_real_scene_in_a_subprocess():
    scene = data_path("middlebury2014_Q/Teddy")
    pkg = Path(os.path.abspath(segstereo.__file__)).parent.parent  # not resolve(): dev builds symlink the sources
    env = dict(os.environ, PYTHONPATH=str(pkg) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    p = subprocess.run([sys.executable, "-m", "segstereo.cli", "eval", "--method", "sgbm", str(scene)],
                       capture_output=True, text=True, env=env, timeout=120)
    assert p.returncode == 0, p.stderr
    row = next(ln for ln in p.stdout.splitlines() if ln.startswith("middlebury2014_Q/Teddy"))
    bad2 = float(row.split()[5])
    assert 0 < bad2 < 30


# ---------------------------------------------------------------------------
# Method registry
# ---------------------------------------------------------------------------


@pytest.fixture
def clean_registry(monkeypatch):
    monkeypatch.setattr(methods, "_REGISTRY", dict(methods._REGISTRY))


def test_registry(clean_registry):
    assert "sgbm" in methods.available_methods()
    assert methods.resolve_methods("sgbm") == ["sgbm"]
    assert methods.resolve_methods("both") == ["segstereo", "sgbm"]
    assert methods.resolve_methods("sgbm, segstereo,sgbm") == ["sgbm", "segstereo"]
    with pytest.raises(ValueError, match="no_such"):
        methods.resolve_methods("no_such")
    fake = lambda scene: np.zeros(scene.left.shape[:2], np.float32)  # noqa: E731
    methods.register_method("fake", fake)
    assert methods.get_method("fake") is fake
    with pytest.raises(ValueError, match="already registered"):
        methods.register_method("fake", lambda s: None)
    methods.register_method("fake", fake)  # the same function again is fine
    with pytest.raises(ValueError):
        methods.register_method("both", fake)
    with pytest.raises(TypeError):
        methods.register_method("x", 42)


def test_eval_both_runs_each_method(tmp_path, capsys, clean_registry):
    # A stand-in for the matcher, so the row's numbers are known.
    methods.register_method("segstereo", lambda scene: np.full(scene.left.shape[:2], np.inf, np.float32),
                            replace=True)
    scene = make_scene(tmp_path / "t_Q" / "s")
    code, out, err = run_cli(["eval", "--method", "both", str(scene)], capsys)
    assert code == 0, err
    rows = [ln.split() for ln in out.splitlines() if ln.startswith("t_Q/s")]
    assert [r[1] for r in rows] == ["segstereo", "sgbm"]
    assert float(rows[0][6]) == 100.0  # all invalid


def test_json_has_no_nan(tmp_path, capsys, clean_registry):
    # A scene whose gt is all unknown: metrics are NaN, written as null.
    d = make_scene(tmp_path / "n_Q" / "s")
    segstereo.write_pfm(d / "disp0GT.pfm", np.full((24, 64), np.inf, np.float32))
    code, out, err = run_cli(["eval", str(d), "--json", str(tmp_path / "r.json")], capsys)
    assert code == 0, err
    text = (tmp_path / "r.json").read_text()
    assert "NaN" not in text
    assert json.loads(text)["rows"][0]["metrics"]["bad2_0"] is None
