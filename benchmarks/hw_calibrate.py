#!/usr/bin/env python3
"""The software matcher's cycles per unit of work, the measurement behind
the hardware model's processor costs (HwOptions::cpu_cycles_per_*,
docs/HARDWARE.md): on every scene of a dataset, one-thread calls, the
median stage time of --calls calls against the work the stage did
(MatcherStats), least squares through the origin over the scenes.

    PYTHONPATH=build/dev/python python3 benchmarks/hw_calibrate.py ../shared/data/middlebury2014_Q --ghz 2.445

--ghz is the host's clock (cycles = seconds x clock; /proc/cpuinfo's "cpu
MHz" on a host without frequency scaling). --scale N upscales each scene N
times first (cubic): how the costs move with the resolution. Rows:

- plane-selection evaluation: selection time / selection_evaluations (the
  selection's time includes the right view's census, a per-pixel cost);
- graph edge: graph time (adjacency, weights, fill) / graph_edges;
- DP cell: matching time (the sampled rows' DP and the plane fits) /
  pairs_evaluated.

The hardware model's defaults are these x86 cycles times 3, for the lower
instructions per clock of an in-order Cortex-A53 / A9 (an estimate).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: benchmarks/README.md, "BLAS threads"

ROWS = (("plane-selection evaluation", "selection", "selection_evaluations"),
        ("graph edge", "graph", "graph_edges"),
        ("DP cell (with the plane fits)", "matching", "pairs_evaluated"))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("dataset", help="a dataset folder, e.g. ../shared/data/middlebury2014_Q")
    p.add_argument("--ghz", type=float, required=True, help="the host's clock in GHz")
    p.add_argument("--calls", type=int, default=3, help="calls per scene (median stage times)")
    p.add_argument("--scale", type=int, default=1, help="upscale each scene this many times first")
    args = p.parse_args(argv)
    if not args.ghz > 0 or args.calls < 1 or args.scale < 1:
        p.error("--ghz must be > 0, --calls and --scale >= 1")
    import numpy as np
    import segstereo as ss
    from segstereo.scenes import list_scenes

    scenes = list_scenes(args.dataset)
    if not scenes:
        p.error(f"no scenes in {args.dataset}")
    per_scene = []  # (name, {stage: ms}, stats)
    for path in scenes:
        sc = ss.load_scene(str(path))
        if args.scale != 1:
            sc = ss.resize_scene(sc, args.scale * sc.left.shape[1], args.scale * sc.left.shape[0])
        results = [ss.match(sc.left, sc.right, ndisp=sc.ndisp, threads=1) for _ in range(args.calls)]
        ms = {k: statistics.median(r.timings[k] for r in results) for k in results[0].timings}
        per_scene.append((path.name, ms, results[0].stats))
    print(f"{args.dataset}, x{args.scale}, {len(scenes)} scenes, {args.calls} one-thread calls each, {args.ghz} GHz")
    print("| work | cycles (least squares) | per scene: min / median / max |")
    print("| --- | --- | --- |")
    for label, stage, count in ROWS:
        t = np.array([s[1][stage] * 1e-3 * args.ghz * 1e9 for s in per_scene])  # cycles
        n = np.array([float(s[2][count]) for s in per_scene])
        if not (n > 0).all():
            print(f"| {label} | (no work counted) | |")
            continue
        fit = float((t * n).sum() / (n * n).sum())
        each = t / n
        print(f"| {label} | {fit:.0f} | {each.min():.0f} / {np.median(each):.0f} / {each.max():.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
