#!/usr/bin/env python3
"""The matching stage against resolution: the same real scene at Middlebury
2014 Q and H size and H upscaled 2x (cubic, about 6 MP), single thread,
minimum of --repeats runs per size. Prints a Markdown table (docs/MATCHER.md).

    PYTHONPATH=build/dev/python python3 benchmarks/matching_scaling.py --scenes Adirondack Motorcycle
"""

from __future__ import annotations

import argparse
import os
import sys

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: benchmarks/README.md, "BLAS threads"

import segstereo as ss


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--data", default=os.environ.get("SEGSTEREO_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data")))
    p.add_argument("--scenes", nargs="+", default=["Adirondack", "Motorcycle"])
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args(argv)
    print("| scene | size | MP | segments | groups | edges/row | DP cells | matching [ms] | x Q | total [ms] |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name in args.scenes:
        q = ss.load_scene(os.path.join(args.data, "middlebury2014_Q", name))
        h = ss.load_scene(os.path.join(args.data, "middlebury2014_H", name))
        h2 = ss.resize_scene(h, 2 * h.left.shape[1], 2 * h.left.shape[0])
        base = None
        for tag, sc in (("Q", q), ("H", h), ("2xH", h2)):
            best = {}
            for _ in range(args.repeats):
                r = ss.match(sc.left, sc.right, ndisp=sc.ndisp, threads=1)
                for k, v in r.timings.items():
                    best[k] = min(best.get(k, float("inf")), v)
            base = base or best["matching"]
            hh, ww = sc.left.shape[:2]
            st = r.stats
            print(f"| {name} {tag} | {ww}x{hh} | {ww * hh / 1e6:.2f} | {st['left_segments']} | {st['left_groups']} | "
                  f"{st['left_edges'] / max(1, st['sampled_rows']):.0f} | {st['pairs_evaluated']} | "
                  f"{best['matching']:.1f} | {best['matching'] / base:.2f} | {best['total']:.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
