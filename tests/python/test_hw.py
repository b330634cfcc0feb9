"""segstereo.hw and ``segstereo hw``: the hardware model from Python."""

from __future__ import annotations

import json
import subprocess
import sys
import threading

import numpy as np
import pytest

import segstereo
from segstereo import hw, synth
from segstereo.io import write_image

REPORT_KEYS = ("fps", "cycles_per_frame", "latency_cycles", "latency_lines", "latency_us", "bram36",
               "limiting_stage", "keeps_up", "memory_bits", "fifo_high_water", "fifo_required_depth",
               "stall_cycles", "stages", "fifos", "buffers", "workload", "warnings")


@pytest.fixture(scope="module")
def pair():
    s = synth.scene(96, 64, seed=3, num_objects=3)
    return s.left, s.right


def test_simulate_report(pair):
    left, right = pair
    r = hw.simulate(left, right, preset="zu9eg", ppc=4, clock=200e6)
    for k in REPORT_KEYS:
        assert k in r, k
    assert r["mode"] == "simulation" and r["preset"] == "zu9eg" and r["ppc"] == 4
    assert r["clock_hz"] == 200e6
    assert r["fps"] == pytest.approx(200e6 / r["cycles_per_frame"])
    assert r["latency_us"] == pytest.approx(r["latency_cycles"] / 200e6 * 1e6)
    assert r["latency_lines"] == pytest.approx(r["latency_cycles"] / r["line_cycles"])
    assert r["bram36"] == (r["bram18_units"] + 1) // 2
    assert r["memory_bits"]["label table (union-find)"] > 0
    assert set(r["fifo_high_water"]) == set(r["fifo_required_depth"])
    assert "input FIFO (left)" in r["fifo_high_water"]
    assert "linker (left)" in r["stall_cycles"]
    assert r["ticked_cycles"] > 0 and r["simulated_cycles_per_second"] > 0
    assert "throughput" in hw.format_report(r)


def test_stream_equals_the_software_segmenter(pair):
    left, right = pair
    r = hw.simulate(left, right, preset="z7020", keep_segments=True, min_segment_fraction=0.0)
    opts = hw.make_options("z7020").segmenter
    fields = {n: getattr(opts, n) for n in segstereo._core.SegmenterOptions.fields}
    for view, seg in (("left_segments", left), ("right_segments", right)):
        sw = segstereo.segment(seg, labels=False, **fields)
        got = r[view]
        assert len(got["id"]) == len(sw.area) > 10
        np.testing.assert_array_equal(got["id"], np.arange(len(sw.area)))
        for name in ("y0", "y1", "x_min", "x_max", "area", "sum", "sum_sq", "run_count", "small"):
            np.testing.assert_array_equal(got[name], getattr(sw, name), err_msg=f"{view} {name}")


def test_estimate_and_memory_agree(pair):
    left, right = pair
    s = hw.simulate(left, right, preset="zu9eg", ppc=2)
    e = hw.estimate(left.shape[1], left.shape[0], preset="zu9eg", ppc=2, scene=s)
    assert e["mode"] == "analytic"
    assert e["bram36"] == s["bram36"]
    assert e["memory_bits"] == s["memory_bits"]
    assert e["fps"] == pytest.approx(s["fps"], rel=0.15)
    d = hw.estimate(4096, 3000, preset="z7020", ppc=2, clock=150e6)
    assert d["width"] == 4096 and d["fps"] > 0 and d["bram36"] > 140 and not d["fits"]
    # 16-bit grey input: narrower beats, wider sums
    g = hw.estimate(4096, 3000, preset="z7020", channels=1, dtype=np.uint16)
    assert g["in_channels"] == 1 and g["sample_bits"] == 16


def test_workload_counts_are_priced(pair):
    left, right = pair
    base = {"dp_cells": 1000, "units": 10, "plane_points": 20, "graph_edges": 30, "selection_evaluations": 40}
    a = hw.simulate(left, right, preset="zu9eg", workload=dict(base))
    b = hw.simulate(left, right, preset="zu9eg", workload=dict(base, selection_evaluations=140))
    o = hw.make_options("zu9eg")
    assert a["workload"]["source"] == "given"
    assert a["dp_cells"] == pytest.approx(1000)  # the DP's rows are scaled to the given total
    assert b["cpu_cycles"] - a["cpu_cycles"] == pytest.approx(100 * o.cpu_cycles_per_selection)
    m = hw.simulate(left, right, preset="zu9eg", workload="matcher")
    assert m["workload"]["source"] == "matcher"
    assert m["dp_cells"] == pytest.approx(m["workload"]["dp_cells"])
    with pytest.raises(ValueError, match="workload"):
        hw.simulate(left, right, workload="magic")
    with pytest.raises(TypeError, match="unknown key"):
        hw.simulate(left, right, workload={"cells": 3})


def test_bad_options(pair):
    left, right = pair
    with pytest.raises(ValueError, match="clock_hz"):
        hw.simulate(left, right, clock=0)
    with pytest.raises(ValueError, match="ppc"):
        hw.estimate(640, 480, ppc=3)
    with pytest.raises(ValueError, match="does not divide the width"):
        hw.estimate(642, 480, ppc=4, partial_beats=False)
    with pytest.raises(ValueError, match="run_fifo_depth"):
        hw.simulate(left, right, run_fifo_depth=0)
    with pytest.raises(ValueError, match="unknown hardware preset 'zynq'"):
        hw.estimate(640, 480, preset="zynq")
    with pytest.raises(TypeError, match="unknown hardware-model option 'warp'"):
        hw.estimate(640, 480, warp=9)
    with pytest.raises(ValueError, match="segmenter.neighbours"):
        hw.estimate(640, 480, neighbours=True)
    with pytest.raises(ValueError, match="dp_engine"):
        hw.estimate(640, 480, dp_engine="gpu")
    with pytest.raises(TypeError):
        hw.simulate(left.astype(np.int32), right.astype(np.int32))
    with pytest.raises(ValueError, match="divide by 255"):
        hw.simulate(left.astype(np.float32), right.astype(np.float32))
    with pytest.raises(ValueError):
        hw.simulate(left, right[:-1])
    with pytest.raises(TypeError, match="unknown scene statistic"):
        hw.estimate(640, 480, scene={"runs": 5})


def test_presets_and_overrides():
    assert hw.preset_names() == ["z7020", "zu9eg"]
    z = hw.preset("z7020")
    assert z["options"].bram36_available == 140 and z["ppc_max"] == 2
    o = hw.make_options("z7020", ppc=2, clock=120e6, smoothing=2, label_slots=512, dp_engine="processor")
    assert (o.ppc, o.clock_hz, o.segmenter.smoothing, o.label_slots, o.dp_engine) == (2, 120e6, 2, 512, "processor")
    assert "cpu_cycles_per_selection" in hw.option_names() and "run_threshold" in hw.option_names()
    r = hw.estimate(1920, 1080, preset="z7020", ppc=8)
    assert any("8 pixels per clock" in w for w in r["warnings"])


def test_simulate_releases_the_gil(pair):
    # A Python thread keeps running while another simulates: with the GIL
    # held it could not take a single step until the simulation returned.
    left, right = (np.ascontiguousarray(np.tile(a, (4, 4, 1))) for a in pair)
    started, done = threading.Event(), threading.Event()
    steps, errors = 0, []

    def work():
        started.set()
        try:
            hw.simulate(left, right, preset="zu9eg", ppc=1)
        except BaseException as e:  # reported below; `done` must be set either way
            errors.append(e)
        finally:
            done.set()

    t = threading.Thread(target=work)
    t.start()
    started.wait()
    while not done.is_set():
        steps += 1
    t.join()
    if errors:
        raise errors[0]
    assert steps > 1


def _cli(*args, check=True):
    p = subprocess.run([sys.executable, "-m", "segstereo.cli", "hw", *args], capture_output=True, text=True)
    if check:
        assert p.returncode == 0, p.stderr
    return p


def test_cli_simulate_analytic_table_and_errors(tmp_path, pair):
    left, right = pair
    lp, rp = tmp_path / "l.png", tmp_path / "r.png"
    write_image(str(lp), left)
    write_image(str(rp), right)
    r = json.loads(_cli("--preset", "zu9eg", "--ppc", "4", "--clock", "200e6", str(lp), str(rp), "--json").stdout)
    assert r["mode"] == "simulation" and r["ppc"] == 4 and r["clock_hz"] == 200e6
    text = _cli("--preset", "zu9eg", str(lp), str(rp)).stdout
    assert "keeps up" in text and "BRAM36" in text
    a = json.loads(_cli("--analytic", "--width", "4096", "--height", "3000", "--preset", "z7020", "--json",
                        "--set", "label_slots=1024", "--set", "overlap_end_of_row=false").stdout)
    assert a["mode"] == "analytic" and a["width"] == 4096
    run_tables = next(b for b in a["buffers"] if b["name"] == "run tables")
    assert run_tables["instances"] == 4  # two banks per view without the overlap
    assert next(b for b in a["buffers"] if b["name"] == "label table (union-find)")["depth"] == 1024
    t = _cli().stdout
    for fmt in ("1080p60", "4K30", "12MP30"):
        assert fmt in t
    assert t.count("| z7020 |") == 3 and t.count("| zu9eg |") == 3
    f = _cli("--fabric-only").stdout
    assert "--fabric-only" in f
    for bad, msg in ((["--analytic", "--width", "10"], "--height"), (["--set", "bogus=1"], "unknown"),
                     (["--analytic", "--width", "10", "--height", "10", "--clock", "0"], "clock_hz"),
                     ([str(lp)], "LEFT RIGHT")):
        p = _cli(*bad, check=False)
        assert p.returncode == 2 and msg in p.stderr, (bad, p.stderr)


def test_reachable_from_the_package():
    # `import segstereo` alone gives segstereo.hw (the spelling).
    import segstereo as ss

    r = ss.hw.estimate(width=640, height=480, preset="z7020")
    assert r["fps"] > 0 and r["bram36"] > 0
