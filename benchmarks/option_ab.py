#!/usr/bin/env python3
"""One matcher option off and on, side by side: time with the calls
alternated in one process, peak memory in fresh processes, and whether the
output is the same.

    PYTHONPATH=build/dev/python python3 benchmarks/option_ab.py census_ahead=True --threads 2 --calls 30 --peaks 5

The input is the speed benchmark's 6 MP pair (Middlebury 2014 Adirondack H
upscaled 2x; --scale 1 for H itself). Time: after two warm-up calls of
each, `--calls` pairs of calls, A (the preset as it is) and B (with the
option), in the order AB, BA, AB, ... so that the host's drift falls on
both alike; reported are the medians and minima of the wall time and of the
stage timings, and the median of the paired differences A - B with how
many pairs B won (this host's speed moves by a third over minutes, so
separate runs cannot resolve a few percent). Peak: `--peaks` fresh
processes per variant, in turn, each measuring its first call as
speed_vs_sgbm.py does (malloc_trim, then peak RSS above the RSS before the
call).
"""

from __future__ import annotations

import argparse
import ast
import hashlib
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: benchmarks/README.md, "BLAS threads"

_CHILD = r"""
import json, sys
sys.path[:0] = json.loads(sys.argv[2])
import option_ab
spec = json.loads(sys.argv[1])
from segstereo import profiling
left, right, ndisp = option_ab.load_pair(spec["data"], spec["scale"])
import segstereo as ss
m = profiling.measure(lambda: ss.match(left, right, ndisp=ndisp, **spec["options"]))
print(json.dumps({"peak_mb": m.peak_increase_mb}))
"""


def load_pair(data: str, scale: int):
    import segstereo as ss

    scene = Path(data) / "middlebury2014_H" / "Adirondack"
    if not scene.is_dir():
        raise SystemExit(f"option_ab.py: {scene} not found (--data)")
    base = ss.load_scene(str(scene))
    if scale != 1:
        base = ss.resize_scene(base, scale * base.left.shape[1], scale * base.left.shape[0])
    return base.left, base.right, base.ndisp


def parse_option(text: str):
    name, sep, value = text.partition("=")
    if not sep or not name.isidentifier():
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    try:
        return name, ast.literal_eval(value)
    except (ValueError, SyntaxError):
        raise argparse.ArgumentTypeError(f"{name}: {value!r} is not a Python literal (True, 3, 0.5, 'x')")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    default_data = Path(__file__).resolve().parents[1].parent / "shared" / "data"
    p.add_argument("option", type=parse_option, help="NAME=VALUE, e.g. census_ahead=True")
    p.add_argument("--data", default=os.environ.get("SEGSTEREO_DATA", str(default_data)))
    p.add_argument("--scale", type=int, default=2, help="upscale factor of the H pair (1: H as it is)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--preset", default="accurate")
    p.add_argument("--calls", type=int, default=20, help="pairs of timed calls")
    p.add_argument("--peaks", type=int, default=0, help="fresh processes per variant for the peak (0: none)")
    args = p.parse_args(argv)
    if args.calls < 1 or args.peaks < 0 or args.scale < 1:
        p.error("--calls and --scale must be >= 1, --peaks >= 0")
    import numpy as np
    import segstereo as ss

    name, value = args.option
    base = {"threads": args.threads, "preset": args.preset}
    variants = {"A": dict(base), "B": dict(base, **{name: value})}
    left, right, ndisp = load_pair(args.data, args.scale)

    def call(v):
        t = time.perf_counter()
        r = ss.match(left, right, ndisp=ndisp, **variants[v])
        return (time.perf_counter() - t) * 1e3, r

    digest = {}
    for v in "AB":  # warm-up; also the output of each
        for _ in range(2):
            _, r = call(v)
        digest[v] = hashlib.sha1(np.ascontiguousarray(r.disparity).tobytes()).hexdigest()
    wall = {"A": [], "B": []}
    stages = {"A": [], "B": []}
    for i in range(args.calls):
        for v in ("AB" if i % 2 == 0 else "BA"):
            ms, r = call(v)
            wall[v].append(ms)
            stages[v].append(r.timings)
    print(f"{left.shape[1]}x{left.shape[0]}, preset {args.preset}, {args.threads} thread(s); "
          f"A: as the preset is, B: {name}={value!r}; {args.calls} pairs of calls")
    keys = [k for k in stages["A"][0] if k != "total" and any(t[k] >= 0.05 for t in stages["A"] + stages["B"])]
    print("| variant | wall median [ms] | wall min [ms] | " + " | ".join(f"{k} median" for k in keys) + " |")
    print("| --- | --- | --- | " + " | ".join("---" for _ in keys) + " |")
    for v in "AB":
        med = [statistics.median(t[k] for t in stages[v]) for k in keys]
        print(f"| {v} | {statistics.median(wall[v]):.1f} | {min(wall[v]):.1f} | " +
              " | ".join(f"{x:.1f}" for x in med) + " |")
    diff = [a - b for a, b in zip(wall["A"], wall["B"])]
    print(f"paired A - B: median {statistics.median(diff):.1f} ms "
          f"({100 * statistics.median(diff) / statistics.median(wall['A']):.1f} % of A's median); "
          f"B faster in {sum(d > 0 for d in diff)} of {len(diff)} pairs")
    print("output identical" if digest["A"] == digest["B"] else "output differs")
    if args.peaks:
        here = str(Path(__file__).resolve().parent)
        peaks = {"A": [], "B": []}
        for _ in range(args.peaks):
            for v in "AB":
                spec = {"data": args.data, "scale": args.scale, "options": variants[v]}
                res = subprocess.run([sys.executable, "-c", _CHILD, json.dumps(spec), json.dumps([here])],
                                     capture_output=True, text=True)
                if res.returncode != 0:
                    raise RuntimeError(res.stderr.strip().splitlines()[-1] if res.stderr else "child failed")
                peaks[v].append(json.loads(res.stdout.strip().splitlines()[-1])["peak_mb"])
        for v in "AB":
            print(f"peak above the inputs, {v}: median {statistics.median(peaks[v]):.1f} MB "
                  f"(range {min(peaks[v]):.1f}-{max(peaks[v]):.1f}, {args.peaks} processes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
