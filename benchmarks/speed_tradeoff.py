#!/usr/bin/env python3
"""Speed against accuracy for lighter plane-selection settings (docs/MATCHER.md).

The plane selection (census cost on samples, neighbours' planes, local
search) is the largest stage at 6 MP. This measures, for a few settings of
its options, side by side in one run:

- time: segstereo.match on Middlebury 2014 Adirondack H upscaled 2x (cubic,
  about 6 MP, ndisp doubled), `--threads` threads, the variants called in
  turn (round robin, so that a slow spell of a shared machine hits all of
  them), median of `--repeats` calls each; single-thread SGBM on the same
  pair, median of `--sgbm-repeats`;
- accuracy: mean bad2.0 and bad1.0 (invalid counted bad, non-occluded, each
  scene's own pixels) over the training datasets (Middlebury 2005/2006 half,
  2003 quarter, 2001) and over Middlebury 2014 Q.

Prints a Markdown table.

    PYTHONPATH=build/dev/python python3 benchmarks/speed_tradeoff.py --repeats 5
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: benchmarks/README.md, "BLAS threads"

import segstereo as ss

# name -> MatcherOptions overrides (flat names, segstereo.matching.option_names()).
VARIANTS = [
    ("default", {}),
    ("refine_min_step=0.5", {"refine_min_step": 0.5}),
    ("refine_min_step=1", {"refine_min_step": 1.0}),
    ("select_samples=48", {"select_samples": 48}),
    ("select_samples=32", {"select_samples": 32}),
    ("select_passes=1", {"select_passes": 1}),
    ("select_passes=1, refine_min_step=1", {"select_passes": 1, "refine_min_step": 1.0}),
    ("no local search (refine_area=-1)", {"refine_area": -1}),
    ("no selection (select_passes=0)", {"select_passes": 0}),
]
TRAINING = ["middlebury2005_2006_half", "middlebury2003_quarter", "middlebury2001"]
TEST = ["middlebury2014_Q"]


def load_all(data: str, datasets: list[str]) -> list:
    return [ss.load_scene(path) for d in datasets for path in ss.list_scenes(os.path.join(data, d))]


def mean_scores(scenes: list, options: dict) -> tuple[float, float]:
    bad2, bad1 = [], []
    for sc in scenes:
        r = ss.match(sc.left, sc.right, ndisp=sc.ndisp, threads=1, **options)
        e = ss.evaluate_scene(sc, r.disparity)
        bad2.append(e.bad2_0)
        bad1.append(e.bad1_0)
    return statistics.mean(bad2), statistics.mean(bad1)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--data", default=os.environ.get(
        "SEGSTEREO_DATA", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "data")))
    p.add_argument("--scene", default="Adirondack")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--sgbm-repeats", type=int, default=3)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--only", nargs="*", default=None, help="variant names to run (default: all)")
    args = p.parse_args(argv)
    variants = [v for v in VARIANTS if args.only is None or v[0] in args.only]

    base = ss.load_scene(os.path.join(args.data, "middlebury2014_H", args.scene))
    big = ss.resize_scene(base, 2 * base.left.shape[1], 2 * base.left.shape[0])
    h, w = big.left.shape[:2]

    sgbm = []
    for _ in range(args.sgbm_repeats):
        t = time.perf_counter()
        ss.baselines.sgbm(big.left, big.right, int(big.ndisp))
        sgbm.append(time.perf_counter() - t)
    seconds = {name: [] for name, _ in variants}
    selection = {name: [] for name, _ in variants}
    for k in range(args.repeats):
        for name, opts in variants:
            t = time.perf_counter()
            r = ss.match(big.left, big.right, ndisp=big.ndisp, threads=args.threads, **opts)
            seconds[name].append(time.perf_counter() - t)
            selection[name].append(r.timings["selection"])
    sgbm_s = statistics.median(sgbm)

    print(f"{args.scene} H upscaled 2x ({w}x{h}, ndisp {big.ndisp}), {args.threads} thread(s), "
          f"median of {args.repeats}; SGBM (1 thread) {sgbm_s:.3f} s, median of {args.sgbm_repeats}\n")
    print("| settings | time [s] | selection [ms] | speed-up vs SGBM | training bad2.0 | "
          "training bad1.0 | 2014 Q bad2.0 | 2014 Q bad1.0 |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    training, test = load_all(args.data, TRAINING), load_all(args.data, TEST)  # once, for every variant
    for name, opts in variants:
        tr2, tr1 = mean_scores(training, opts)
        q2, q1 = mean_scores(test, opts)
        s = statistics.median(seconds[name])
        print(f"| {name} | {s:.3f} | {statistics.median(selection[name]):.0f} | {sgbm_s / s:.1f}x | "
              f"{tr2:.2f} | {tr1:.2f} | {q2:.2f} | {q1:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
