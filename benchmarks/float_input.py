#!/usr/bin/env python3
"""What float input costs: segstereo.match on the speed benchmark's 6 MP pair
(Middlebury 2014 Adirondack H upscaled 2x) given as uint16 (u * 257) and as
float32 (u / 255), which the binding converts to exactly that uint16
(FloatToU16, image.hpp), with the calls alternated in one process:

    PYTHONPATH=build/dev/python python3 benchmarks/float_input.py --threads 2 --calls 15

Reports the wall-time medians and the median of the paired differences
(float32 - uint16): the conversion, its fresh pages and the numpy copy.
The outputs must be identical (checked).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: benchmarks/README.md, "BLAS threads"

import numpy as np  # noqa: E402


def main(argv=None) -> int:
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import option_ab
    import segstereo as ss

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    default_data = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "data")
    ap.add_argument("--data", default=os.environ.get("SEGSTEREO_DATA", default_data))
    ap.add_argument("--scale", type=int, default=2, help="upscaling of the H pair (1: H itself)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--calls", type=int, default=15, help="pairs of calls after one warm-up pair")
    args = ap.parse_args(argv)
    if args.calls < 1:
        ap.error("--calls must be >= 1")
    left, right, ndisp = option_ab.load_pair(args.data, args.scale)
    inputs = {"uint16": (left.astype(np.uint16) * 257, right.astype(np.uint16) * 257),
              "float32": (left.astype(np.float32) / 255, right.astype(np.float32) / 255)}
    times = {k: [] for k in inputs}
    out = {}
    for call in range(args.calls + 1):
        order = ("uint16", "float32") if call % 2 == 0 else ("float32", "uint16")
        for k in order:
            t = time.perf_counter()
            r = ss.match(*inputs[k], ndisp=ndisp, threads=args.threads)
            if call:  # the first pair warms up
                times[k].append((time.perf_counter() - t) * 1e3)
            out[k] = r.disparity
    same = np.array_equal(out["uint16"], out["float32"])
    diffs = [f - u for f, u in zip(times["float32"], times["uint16"])]
    h, w = left.shape[:2]
    print(f"{w}x{h}, {args.threads} thread(s), {args.calls} pairs of calls")
    print("| input | wall median [ms] | wall min [ms] |")
    print("| --- | --- | --- |")
    for k in inputs:
        print(f"| {k} | {statistics.median(times[k]):.1f} | {min(times[k]):.1f} |")
    print(f"paired float32 - uint16: median {statistics.median(diffs):.1f} ms; output {'identical' if same else 'DIFFERENT'}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
