"""The benchmark scripts on tiny synthetic inputs: run_all.py writes every section and skips unregistered methods; the others print what they promise and refuse bad arguments."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from segstereo import synth

_RUN_ALL = Path(__file__).resolve().parents[2] / "benchmarks" / "run_all.py"


def _script(name):
    """benchmarks/<name>.py as a module (they are scripts, not a package)."""
    spec = importlib.util.spec_from_file_location(name, _RUN_ALL.parent / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _tiny_h_pair(root):
    """A small synthetic scene where the scripts look for Middlebury 2014 H Adirondack."""
    synth.write_middlebury(synth.scene(160, 120, seed=4, num_objects=3), root / "middlebury2014_H" / "Adirondack")


def _load_runner():
    return _script("run_all")


def test_run_all_writes_every_section(tmp_path, capsys):
    root = tmp_path / "data"
    synth.write_middlebury(synth.scene(120, 80, seed=4, num_objects=3), root / "toy_Q" / "s0")
    out = tmp_path / "docs" / "BENCHMARKS.md"
    code = _load_runner().main(["--data", str(root), "--real-scene", "toy_Q/s0", "--sizes", "0.02", "0.05",
                                "--repeats", "2", "--out", str(out), "--methods", "segstereo,sgbm",
                                "--hw", "analytic"])
    assert code == 0, capsys.readouterr().err
    md = out.read_text()
    for needle in ("# Benchmarks", "- machine:", "- commit:", "- date:", "- command:", "run_all.py",
                   "## 1. Accuracy against SGBM", "| toy_Q | 1 |", "## 2. Scaling with resolution",
                   "## 3. Peak memory", "## 4. Matching-stage time", "## 5. Hardware model", "| segstereo |"):
        assert needle.lower() in md.lower(), needle
    scaling = md.split("## 2. Scaling")[1].split("## 3.")[0]
    rows = [ln for ln in scaling.splitlines() if ln.startswith(("| synth |", "| real |"))]
    # 2 sizes x (synth, resized real) in the time table, and again in segstereo's per-stage table.
    assert len(rows) == 8
    assert len([ln for ln in rows if "| segstereo |" in ln]) == 4
    assert "| synth | 173x115 |" in scaling  # size_for(0.02): 3:2 at 0.02 MP
    assert (out.parent / "benchmarks" / "scaling.png").is_file()
    hwsec = md.split("## 5. Hardware model")[1]
    assert "segstereo hw --table" in hwsec and "| 1080p60 (1920x1080) | z7020 |" in hwsec
    memory = md.split("## 3. Peak memory")[1].split("## 4.")[0]
    assert len([ln for ln in memory.splitlines() if ln.startswith(("| synth |", "| real |"))]) == 4
    # OpenCV's own SGBM call is measured beside the wrapper, and the ratios are against it.
    assert "| sgbm-opencv [s] |" in scaling and "| segstereo / sgbm-opencv |" in scaling
    assert "sgbm-opencv bad2.0" not in scaling  # it has no float32 output to score
    assert "| sgbm-opencv peak [MB] | segstereo / sgbm-opencv |" in memory
    for ln in memory.splitlines():
        if ln.startswith(("| synth |", "| real |")):
            cells = [c.strip() for c in ln.strip("|").split("|")]
            seg, cv, r = float(cells[4]), float(cells[6]), float(cells[7])
            # (the cells are rounded to 0.1 MB, the ratio to 0.01)
            assert cv > 0.05 and (seg - 0.05) / (cv + 0.05) - 0.005 <= r <= (seg + 0.05) / (cv - 0.05) + 0.005, ln


def test_time_budget_skips_and_says_so(tmp_path):
    runner = _load_runner()
    m = runner.Measurer(repeats=1, time_budget=1.0, memory_budget_mb=1e6, log=lambda s: None)
    m.last[("synth", "sgbm")] = {"width": 100, "height": 100, "ndisp": 10, "seconds": [0.5], "peak_mb": [1.0]}
    res = m.run("synth", {}, "sgbm", 200, 200, 20)  # 8x the work: predicted 4 s
    assert "skipped" in res and "time budget" in res["skipped"]
    m2 = runner.Measurer(repeats=1, time_budget=1e6, memory_budget_mb=10, log=lambda s: None)
    m2.last[("synth", "sgbm")] = {"width": 100, "height": 100, "ndisp": 10, "seconds": [0.1], "peak_mb": [5.0]}
    res = m2.run("synth", {}, "sgbm", 200, 200, 10)  # 4x the pixels: predicted 20 MB
    assert "memory budget" in res["skipped"]


def test_matcher_reuse_benchmark_runs_and_checks_equality(tmp_path, capsys):
    mod = _script("matcher_reuse")
    synth.write_middlebury(synth.scene(160, 120, seed=4, num_objects=3), tmp_path / "s0")
    assert mod.main(["--scene", str(tmp_path / "s0"), "--no-upscale", "--calls", "2", "--threads", "1", "2"]) == 0
    out = capsys.readouterr().out
    rows = [ln for ln in out.splitlines() if ln.startswith(("| 1 |", "| 2 |"))]
    assert len(rows) == 4
    assert sum("Matcher.match (kept buffers)" in ln for ln in rows) == 2


def test_speed_benchmark_measures_every_preset_against_one_sgbm(capsys):
    mod = _script("speed_vs_sgbm")
    args = ["--inputs", "synth 0.35 MP", "--rounds", "1", "--repeats", "1"]
    assert mod.main(args + ["--presets", "accurate", "fast"]) == 0
    rows = [ln.split(" | ") for ln in capsys.readouterr().out.splitlines() if ln.startswith("| synth 0.35 MP |")]
    assert [r[3] for r in rows] == ["accurate", "fast"]
    assert rows[0][4] == rows[1][4]  # the same SGBM processes for both rows
    for r in rows:
        cv, wrapper = (float(v) for v in r[4].split(" / "))  # OpenCV's own call, the wrapper
        assert cv > 0 and wrapper > 0
        peak_cv, peak_wrapper = (float(v) for v in r[9].split(" / "))
        peak_one = float(r[10].split(" / ")[0])
        ratio = float(r[11].split(" / ")[0])  # against OpenCV's call (the peaks are rounded to 1 MB)
        assert peak_cv >= 1 and (peak_one - 0.5) / (peak_cv + 0.5) - 0.005 <= ratio <= (peak_one + 0.5) / (peak_cv - 0.5) + 0.005
        assert float(r[5]) > 0 and float(r[6]) > 0 and r[7].endswith(")")
        # What each call returns: OpenCV's int16 and segstereo's float32
        # disparity of the 720x480 input; the peak beyond it is the peak less that.
        ret_cv, ret_ss = (float(v) for v in r[12].split(" / "))
        assert ret_cv == round(720 * 480 * 2 / 2**20, 1) and ret_ss == round(720 * 480 * 4 / 2**20, 1)
        beyond_cv, beyond_one, beyond_two = (float(v) for v in r[13].split(" / "))
        assert abs(beyond_cv - (peak_cv - ret_cv)) <= 0.6 and abs(beyond_one - (peak_one - ret_ss)) <= 0.6
        assert all(float(v) > 0 for v in r[15].rstrip(" |").split(" / "))  # the first calls' times
    # With warm-up calls: the first call and the warm-up ones are not timed.
    assert mod.main(["--inputs", "synth 0.35 MP", "--rounds", "1", "--repeats", "1", "--warmup", "1"]) == 0
    rows = [ln.split(" | ") for ln in capsys.readouterr().out.splitlines() if ln.startswith("| synth 0.35 MP |")]
    assert len(rows) == 1 and float(rows[0][5]) > 0 and len(rows[0][15].split(" / ")) == 3
    run = mod.measure({"input": "synth", "width": 64, "height": 48, "method": "segstereo", "threads": 1,
                       "repeats": 2, "warmup": 1})
    assert [x["timed"] for x in run["runs"]] == [False, False, True, True]
    assert run["runs"][0]["peak_mb"] is not None and run["runs"][1]["peak_mb"] is None
    try:
        mod.main(args + ["--presets", "quick"])
        raise AssertionError("an unknown preset was accepted")
    except SystemExit as e:
        assert e.code == 2
    assert "unknown presets ['quick']" in capsys.readouterr().err


def test_output_hashes_agree_with_themselves_and_name_a_difference(tmp_path, capsys):
    mod = _script("output_hashes")
    first = tmp_path / "a.json"
    assert mod.main(["--small", "--synthetic-only", "--out", str(first)]) == 0
    import json

    hashes = json.loads(first.read_text())
    assert len(hashes) == 2 * 2 * 2  # 2 pairs x 2 presets x 1/2 threads
    assert mod.main(["--small", "--synthetic-only", "--compare", str(first)]) == 0
    assert capsys.readouterr().out.strip().endswith("identical")
    key = sorted(hashes)[0]
    hashes[key] = "0" * 40
    del hashes[sorted(hashes)[-1]]
    tampered = tmp_path / "b.json"
    tampered.write_text(json.dumps(hashes))
    assert mod.main(["--small", "--synthetic-only", "--compare", str(tampered)]) == 1
    out = capsys.readouterr().out
    assert f"differs: {key}" in out and "only in one file:" in out and "2 difference(s)" in out


def test_option_ab_alternates_calls_and_compares_outputs_and_peaks(tmp_path, capsys):
    mod = _script("option_ab")
    _tiny_h_pair(tmp_path)
    args = ["--data", str(tmp_path), "--scale", "1", "--calls", "2", "--peaks", "1"]
    assert mod.main(["census_ahead=True"] + args) == 0
    out = capsys.readouterr().out
    assert "160x120" in out and "B: census_ahead=True; 2 pairs of calls" in out
    rows = [ln.split(" | ") for ln in out.splitlines() if ln.startswith(("| A |", "| B |"))]
    assert len(rows) == 2 and all(float(r[1]) >= float(r[2]) > 0 for r in rows)  # median >= min > 0
    assert "B faster in" in out and "of 2 pairs" in out and "output identical" in out
    assert out.count("peak above the inputs") == 2
    # An option that changes the output is reported as such.
    assert mod.main(["preset='fast'"] + args[:-2] + ["--peaks", "0"]) == 0
    assert "output differs" in capsys.readouterr().out
    for bad in (["census_ahead"], ["census_ahead=yes"]):
        with pytest.raises(SystemExit) as e:
            mod.main(bad + args)
        assert e.value.code == 2


def test_hw_calibrate_fits_cycles_per_unit_of_work(tmp_path, capsys):
    mod = _script("hw_calibrate")
    for k in range(2):
        synth.write_middlebury(synth.scene(160, 120, seed=4 + k, num_objects=3), tmp_path / "ds" / f"s{k}")
    assert mod.main([str(tmp_path / "ds"), "--ghz", "2.0", "--calls", "1"]) == 0
    out = capsys.readouterr().out
    assert "2 scenes, 1 one-thread calls each, 2.0 GHz" in out
    rows = {ln.split(" | ")[0][2:]: ln.split(" | ") for ln in out.splitlines() if ln.startswith("| ") and "---" not in ln}
    for label in ("plane-selection evaluation", "graph edge", "DP cell (with the plane fits)"):
        fit = float(rows[label][1])
        lo, med, hi = (float(v) for v in rows[label][2].rstrip(" |").split(" / "))
        assert 0 < lo <= med <= hi and lo * 0.999 <= fit <= hi * 1.001  # a weighted mean of the scenes' ratios
    for bad in (["--ghz", "0"], ["--ghz", "2", "--scale", "0"]):
        with pytest.raises(SystemExit) as e:
            mod.main([str(tmp_path / "ds")] + bad)
        assert e.value.code == 2


def test_speed_paired_reports_a_ratio_per_thread_count(tmp_path, capsys):
    mod = _script("speed_paired")
    _tiny_h_pair(tmp_path)
    args = ["--data", str(tmp_path), "--scale", "1", "--rounds", "2", "--calls", "1"]
    assert mod.main(args + ["--threads", "1", "2"]) == 0
    out = capsys.readouterr().out
    assert "160x120" in out and "2 rounds of one OpenCV SGBM call and 1 segstereo calls" in out
    rows = [ln.split(" | ") for ln in out.splitlines() if ln.startswith(("| 1 |", "| 2 |"))]
    assert len(rows) == 2
    for r in rows:
        sgbm, seg = float(r[1]), float(r[2])
        med, rng = r[3].rstrip(" |").split("x (")
        lo, hi = (float(v) for v in rng.rstrip(")").split("-"))
        assert sgbm > 0 and seg > 0 and lo <= float(med) <= hi
    with pytest.raises(SystemExit) as e:
        mod.main(args + ["--threads", "0"])
    assert e.value.code == 2
    with pytest.raises(SystemExit) as e:
        mod.main(["--data", str(tmp_path / "none")])
    assert e.value.code == 2


def test_float_input_benchmark_pairs_the_calls_and_checks_equality(tmp_path, capsys):
    mod = _script("float_input")
    _tiny_h_pair(tmp_path)
    assert mod.main(["--data", str(tmp_path), "--scale", "1", "--threads", "1", "--calls", "2"]) == 0
    out = capsys.readouterr().out
    assert "160x120, 1 thread(s), 2 pairs of calls" in out
    rows = [ln.rstrip(" |").split(" | ") for ln in out.splitlines() if ln.startswith(("| uint16 |", "| float32 |"))]
    assert len(rows) == 2 and all(float(r[1]) >= float(r[2]) > 0 for r in rows)  # median >= min > 0
    assert "paired float32 - uint16: median" in out and "output identical" in out
    with pytest.raises(SystemExit) as e:
        mod.main(["--data", str(tmp_path), "--calls", "0"])
    assert e.value.code == 2
