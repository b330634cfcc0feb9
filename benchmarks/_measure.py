#!/usr/bin/env python3
"""One measurement in a fresh process (run by benchmarks/run_all.py, not by hand).

    python3 benchmarks/_measure.py '{"source": "synth", "width": 1200, "height": 800, "method": "sgbm", "repeats": 3}'

Builds the input (a synthetic scene, a real scene, or a real scene resized),
then calls the method ``repeats`` times and prints one JSON object on the last
line of stdout: wall and CPU seconds per call, the method's stage timings per
call, the peak RSS increase of each call (MB; the first call's is the one a
fresh process sees), the RSS before the first call, the input size (left +
right bytes) and the first call's metrics when the input has ground truth.
A fresh process per measurement keeps one measurement's allocations (and
the allocator's retained memory) out of the next one's peak.
"""

from __future__ import annotations

import gc
import os
import json
import math
import sys
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: benchmarks/README.md, "BLAS threads"

import segstereo
from segstereo import methods, profiling, synth


def build_scene(spec: dict) -> segstereo.Scene:
    src = spec["source"]
    if src == "synth":
        s = synth.scene(int(spec["width"]), int(spec["height"]), seed=int(spec.get("seed", 1)))
        scene = segstereo.Scene(name=f"synth@{s.width}x{s.height}", dataset="synth", path=Path("synth"),
                                left=s.left, right=s.right, gt=s.gt, mask=s.mask, calib=s.calib, ndisp=s.ndisp,
                                scale=1.0)
        del s  # the right-view gt, labels etc. are not part of the input
        return scene
    scene = segstereo.load_scene(spec["scene"])
    if src == "scene":
        return scene
    if src == "resize":
        return segstereo.resize_scene(scene, int(spec["width"]), int(spec["height"]))
    raise ValueError(f"unknown source {src!r}")


# Not an evaluation method (no float32 disparity): OpenCV's StereoSGBM as a
# user calls it (segstereo.baselines.sgbm_opencv: no copies, no padding, its
# int16 output), the reference for time and memory ratios. The "sgbm"
# method's conversions cost about as much memory as SGBM itself at 6 MP.
OPENCV_SGBM = "sgbm-opencv"


def main(argv) -> int:
    spec = json.loads(argv[1])
    scene = build_scene(spec)
    if spec.get("ndisp"):
        scene.ndisp = int(spec["ndisp"])
    options = dict(spec.get("options") or {})
    opencv = spec["method"] == OPENCV_SGBM
    if opencv:
        from segstereo.baselines import sgbm_opencv
        call = lambda: sgbm_opencv(scene.left, scene.right, int(scene.ndisp))  # noqa: E731
    else:
        if "threads" in methods.method_info(spec["method"]).options:
            options.setdefault("threads", 1)  # single-threaded, like segstereo eval
        call = lambda: methods.run_method(spec["method"], scene, options)  # noqa: E731
    gc.collect()
    out = dict(width=int(scene.left.shape[1]), height=int(scene.left.shape[0]), ndisp=int(scene.ndisp),
               megapixels=scene.megapixels, input_mb=(scene.left.nbytes + scene.right.nbytes) / 2**20,
               seconds=[], cpu_seconds=[], peak_mb=[], timings=[], metrics=None)
    for i in range(int(spec.get("repeats", 1))):
        m = profiling.measure(call)
        if i == 0:
            out["rss_before_mb"] = m.rss_before_mb
            out["peak_method"] = m.peak_method
            if scene.has_ground_truth and not opencv:  # int16 output: nothing to score
                r = scene.score(m.value.disparity).as_dict()
                out["metrics"] = {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items()}
        out["seconds"].append(m.seconds)
        out["cpu_seconds"].append(m.cpu_seconds)
        out["peak_mb"].append(m.peak_increase_mb)
        out["timings"].append(None if opencv else m.value.timings)
        m = None
        gc.collect()
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
