#!/usr/bin/env python3
"""End-to-end time and peak memory of segstereo (1 and 2 threads) beside
single-thread OpenCV StereoSGBM, side by side in one run, on a real scene at
Middlebury 2014 Q and H size and H upscaled 2x (cubic, about 6 MP; SGBM with
the doubled disparity range), and on synthetic scenes of the same sizes.
Each (input, method) is measured in a fresh process (peak RSS during the call
minus RSS before it). Prints a Markdown table (docs/MATCHER.md).

    PYTHONPATH=build/dev/python python3 benchmarks/speed_vs_sgbm.py --repeats 3
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: benchmarks/README.md, "BLAS threads"

_CHILD = r"""
import json, sys, time
import segstereo as ss
from segstereo import profiling
spec = json.loads(sys.argv[1])
if spec["input"] == "synth":
    sc = ss.synth.scene(spec["width"], spec["height"], seed=1)
    left, right, ndisp = sc.left, sc.right, sc.ndisp
else:
    base = ss.load_scene(spec["path"])
    if spec.get("upscale"):
        base = ss.resize_scene(base, 2 * base.left.shape[1], 2 * base.left.shape[0])
    left, right, ndisp = base.left, base.right, base.ndisp
out = []
for k in range(spec["repeats"]):
    if spec["method"] == "sgbm":
        m = profiling.measure(ss.baselines.sgbm, left, right, int(ndisp))
    else:
        m = profiling.measure(ss.match, left, right, ndisp=ndisp, threads=spec["threads"])
    out.append({"seconds": m.seconds, "peak_mb": m.peak_increase_mb})
print(json.dumps({"runs": out, "width": int(left.shape[1]), "height": int(left.shape[0]), "ndisp": int(ndisp)}))
"""


def measure(spec):
    env = dict(os.environ)
    res = subprocess.run([sys.executable, "-c", _CHILD, json.dumps(spec)], capture_output=True, text=True, env=env)
    if res.returncode != 0:
        raise RuntimeError(res.stderr.strip().splitlines()[-1] if res.stderr else "child failed")
    return json.loads(res.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--data", default=os.environ.get("SEGSTEREO_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data")))
    p.add_argument("--scene", default="Adirondack")
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args(argv)
    inputs = [
        ("real Q", {"input": "real", "path": os.path.join(args.data, "middlebury2014_Q", args.scene)}),
        ("real H", {"input": "real", "path": os.path.join(args.data, "middlebury2014_H", args.scene)}),
        ("real 2xH", {"input": "real", "path": os.path.join(args.data, "middlebury2014_H", args.scene), "upscale": True}),
        ("synth 0.35 MP", {"input": "synth", "width": 720, "height": 480}),
        ("synth 1.4 MP", {"input": "synth", "width": 1440, "height": 960}),
        ("synth 6 MP", {"input": "synth", "width": 3000, "height": 2000}),
    ]
    print("| input | size | ndisp | SGBM 1 thread [s] | segstereo 1 thread [s] | segstereo 2 threads [s] | "
          "speed-up (1 / 2 threads) | SGBM peak [MB] | segstereo peak 1 / 2 threads [MB] | memory ratio (1 / 2 threads) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, spec in inputs:
        res = {}
        for method, threads in (("sgbm", 1), ("segstereo", 1), ("segstereo", 2)):
            r = measure(dict(spec, method=method, threads=threads, repeats=args.repeats))
            res[(method, threads)] = r
        med = {k: statistics.median(x["seconds"] for x in v["runs"]) for k, v in res.items()}
        peak = {k: v["runs"][0]["peak_mb"] for k, v in res.items()}
        r0 = res[("sgbm", 1)]
        print(f"| {name} | {r0['width']}x{r0['height']} | {r0['ndisp']} | {med[('sgbm', 1)]:.3f} | "
              f"{med[('segstereo', 1)]:.3f} | {med[('segstereo', 2)]:.3f} | "
              f"{med[('sgbm', 1)] / med[('segstereo', 1)]:.1f}x / {med[('sgbm', 1)] / med[('segstereo', 2)]:.1f}x | "
              f"{peak[('sgbm', 1)]:.0f} | {peak[('segstereo', 1)]:.0f} / {peak[('segstereo', 2)]:.0f} | "
              f"{peak[('segstereo', 1)] / peak[('sgbm', 1)]:.2f} / {peak[('segstereo', 2)] / peak[('sgbm', 1)]:.2f} |",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
