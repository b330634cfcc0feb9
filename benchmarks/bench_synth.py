#!/usr/bin/env python3
"""Times segstereo.synth.scene (the C++ renderer, both views, all ground truth)
at several sizes; prints a Markdown table for docs/SYNTH.md.

    PYTHONPATH=build/dev/python python3 benchmarks/bench_synth.py [--repeats 5] [--threads 0 1]

Median of --repeats runs per size and thread count, after one warm-up run at
the smallest size. Default options (RGB, 12 objects, noise 1.5, 4x4 edge
anti-aliasing), seed 1.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

from segstereo import synth

SIZES = {"0.35": (720, 480), "1.4": (1440, 960), "6": (3000, 2000), "25": (6000, 4200)}


def cpu_name() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, nargs="+", default=[0, 1], help="thread counts (0 = all cores)")
    ap.add_argument("--sizes", nargs="+", default=list(SIZES), choices=list(SIZES), help="megapixel classes")
    args = ap.parse_args()

    print(f"machine: {cpu_name()}, {os.cpu_count()} logical cores, Python {platform.python_version()}")
    synth.scene(*SIZES["0.35"], seed=1)  # warm-up: page faults of the first large allocations, imports
    header = "| MP | size | " + " | ".join(f"threads={t} (s)" for t in args.threads) + " | MP/s (first) |"
    print(header)
    print("|" + "---|" * (header.count("|") - 1))
    for key in args.sizes:
        w, h = SIZES[key]
        cells = []
        first = None
        for t in args.threads:
            times = []
            for _ in range(args.repeats):
                t0 = time.perf_counter()
                s = synth.scene(w, h, seed=1, threads=t)
                times.append(time.perf_counter() - t0)
                del s
            med = statistics.median(times)
            first = med if first is None else first
            cells.append(f"{med:.2f}")
        print(f"| {w * h / 1e6:.2f} | {w}x{h} | " + " | ".join(cells) + f" | {w * h / 1e6 / first:.1f} |", flush=True)


if __name__ == "__main__":
    main()
