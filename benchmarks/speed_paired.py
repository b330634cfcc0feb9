#!/usr/bin/env python3
"""The speed-up over single-thread SGBM (OpenCV's own call) with the calls
paired in one process: each round is one SGBM call followed by --calls
calls of segstereo with each thread count, and the round's ratio is SGBM's
time over the median of segstereo's, so both sides of a ratio are measured
within seconds of each other.

    PYTHONPATH=build/dev/python python3 benchmarks/speed_paired.py --rounds 10 --calls 5

Why: this host's speed drifts by up to a third over minutes, and
speed_vs_sgbm.py runs each method in a process of its own, tens of seconds
apart, so its rounds' ratios spread widely (e.g. 26-48x). Here a slow
spell falls on both sides of a ratio. Time only: peaks are
speed_vs_sgbm.py's (a fresh process per method). The input is the speed
benchmark's 6 MP pair (Middlebury 2014 Adirondack H upscaled 2x, ndisp
doubled); after one untimed call of each, the rounds run in turn.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: benchmarks/README.md, "BLAS threads"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    default_data = Path(__file__).resolve().parents[1].parent / "shared" / "data"
    p.add_argument("--data", default=os.environ.get("SEGSTEREO_DATA", str(default_data)))
    p.add_argument("--scene", default="Adirondack")
    p.add_argument("--scale", type=int, default=2, help="upscale factor of the H pair (1: H as it is)")
    p.add_argument("--rounds", type=int, default=10)
    p.add_argument("--calls", type=int, default=5, help="segstereo calls per thread count and round")
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    p.add_argument("--preset", default="accurate")
    args = p.parse_args(argv)
    if args.rounds < 1 or args.calls < 1 or args.scale < 1 or min(args.threads) < 1:
        p.error("--rounds, --calls, --scale and --threads must be >= 1")
    import segstereo as ss

    scene = Path(args.data) / "middlebury2014_H" / args.scene
    if not scene.is_dir():
        p.error(f"{scene} not found (--data, --scene)")
    base = ss.load_scene(str(scene))
    if args.scale != 1:
        base = ss.resize_scene(base, args.scale * base.left.shape[1], args.scale * base.left.shape[0])
    left, right, ndisp = base.left, base.right, int(base.ndisp)

    def sgbm():
        t = time.perf_counter()
        ss.baselines.sgbm_opencv(left, right, ndisp)
        return time.perf_counter() - t

    def seg(threads):
        t = time.perf_counter()
        ss.match(left, right, ndisp=ndisp, threads=threads, preset=args.preset)
        return time.perf_counter() - t

    sgbm()
    for th in args.threads:
        seg(th)
    rounds = []  # (sgbm seconds, {threads: median segstereo seconds})
    for _ in range(args.rounds):
        s = sgbm()
        rounds.append((s, {th: statistics.median(seg(th) for _ in range(args.calls)) for th in args.threads}))
    print(f"{left.shape[1]}x{left.shape[0]}, ndisp {ndisp}, preset {args.preset}: {args.rounds} rounds of one "
          f"OpenCV SGBM call and {args.calls} segstereo calls per thread count, in one process")
    print("| threads | SGBM median [s] | segstereo median [s] | speed-up: median of the rounds (range) |")
    print("| --- | --- | --- | --- |")
    s_med = statistics.median(r[0] for r in rounds)
    for th in args.threads:
        ratios = [r[0] / r[1][th] for r in rounds]
        print(f"| {th} | {s_med:.3f} | {statistics.median(r[1][th] for r in rounds):.3f} | "
              f"{statistics.median(ratios):.1f}x ({min(ratios):.1f}-{max(ratios):.1f}) |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
