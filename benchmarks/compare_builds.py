#!/usr/bin/env python3
"""Per-stage matcher timings of two (or more) builds of the Python package,
side by side: each round runs every build once, in a fresh process, in turn
(so slow phases of a noisy machine hit all builds alike), several calls per
process. Prints the median and the minimum over all calls of every stage of
`segstereo.match(...).timings`, the wall time of the call and, with one
thread, its CPU time.

    cp -r build/dev/python /tmp/before_py     # before a change
    ... change, rebuild ...
    python3 benchmarks/compare_builds.py /tmp/before_py build/dev/python --threads 1 --rounds 5

The default input is Middlebury 2014 Adirondack H upscaled 2x (about 6 MP),
the pair of the speed benchmark (speed_vs_sgbm.py).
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
sys.path.insert(0, sys.argv[1])
import segstereo as ss
spec = json.loads(sys.argv[2])
base = ss.load_scene(spec["scene"])
if spec["upscale"]:
    base = ss.resize_scene(base, 2 * base.left.shape[1], 2 * base.left.shape[0])
out = []
for k in range(spec["calls"]):
    t = time.perf_counter(); c = time.thread_time()
    extra = {"preset": spec["preset"]} if spec["preset"] != "accurate" else {}  # builds before presets: accurate
    r = ss.match(base.left, base.right, ndisp=base.ndisp, threads=spec["threads"], **extra)
    wall = time.perf_counter() - t; cpu = time.thread_time() - c
    out.append(dict(r.timings, wall=wall * 1000.0, cpu=cpu * 1000.0))
print(json.dumps(out))
"""

STAGES = ["segmentation", "grouping", "matching", "graph", "selection", "painting", "total", "wall", "cpu"]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("builds", nargs="+", help="directories holding the segstereo package (e.g. build/dev/python)")
    data = os.environ.get("SEGSTEREO_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data"))
    p.add_argument("--scene", default=os.path.join(data, "middlebury2014_H", "Adirondack"))
    p.add_argument("--no-upscale", action="store_true", help="the scene as it is (default: upscaled 2x)")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--calls", type=int, default=3, help="calls per process")
    p.add_argument("--preset", default="accurate", help="segstereo.match preset (accurate, fast)")
    args = p.parse_args(argv)
    spec = {"scene": args.scene, "upscale": not args.no_upscale, "threads": args.threads, "calls": args.calls,
            "preset": args.preset}
    res = {b: [] for b in args.builds}
    for _ in range(args.rounds):
        for b in args.builds:
            r = subprocess.run([sys.executable, "-c", _CHILD, os.path.abspath(b), json.dumps(spec)],
                               capture_output=True, text=True)
            if r.returncode != 0:
                sys.stderr.write(r.stderr)
                return 1
            res[b] += json.loads(r.stdout.strip().splitlines()[-1])
    stages = [s for s in STAGES if s != "cpu" or args.threads == 1]  # CPU time of the calling thread only
    width = max(len(b) for b in args.builds)
    print(f"{args.rounds} rounds x {args.calls} calls, threads {args.threads}, preset {args.preset}, scene {args.scene}"
          f"{' upscaled 2x' if spec['upscale'] else ''}; times in ms")
    for label, fn in (("median", statistics.median), ("min", min)):
        print(f"\n{label}:")
        print("build".ljust(width), " ".join(s[:9].rjust(9) for s in stages))
        for b in args.builds:
            print(b.ljust(width), " ".join(f"{fn(x[s] for x in res[b]):9.1f}" for s in stages))
    return 0


if __name__ == "__main__":
    sys.exit(main())
