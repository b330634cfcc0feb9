#!/usr/bin/env python3
"""Times segstereo.synth.scene (the C++ renderer, both views, all ground truth)
at several sizes; prints a Markdown table for docs/SYNTH.md.

    PYTHONPATH=build/dev/python python3 benchmarks/bench_synth.py [--repeats 5] [--threads 0 1]

Median of --repeats runs per size and thread count, after one warm-up run at
the smallest size: wall time, and the process CPU time (all threads), which
is much less disturbed when other jobs share the machine. The load average
before and after is printed: numbers taken under load are not comparable.
Default options (RGB, 12 objects, noise 1.5, 4x4 edge anti-aliasing), seed 1.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: benchmarks/README.md, "BLAS threads"

from segstereo import synth  # noqa: E402 (after the BLAS setting)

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
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    synth.scene(*SIZES["0.35"], seed=1)  # warm-up: page faults of the first large allocations, imports
    header = "| MP | size | " + " | ".join(f"threads={t}: wall (s) | CPU (s)" for t in args.threads) + " |"
    print(header)
    print("|" + "---|" * (header.count("|") - 1))
    for key in args.sizes:
        w, h = SIZES[key]
        cells = []
        for t in args.threads:
            wall, cpu = [], []
            for _ in range(args.repeats):
                c0, t0 = time.process_time(), time.perf_counter()
                s = synth.scene(w, h, seed=1, threads=t)
                wall.append(time.perf_counter() - t0)
                cpu.append(time.process_time() - c0)
                del s
            cells.append(f"{statistics.median(wall):.2f} | {statistics.median(cpu):.2f}")
        print(f"| {w * h / 1e6:.2f} | {w}x{h} | " + " | ".join(cells) + " |", flush=True)
    print(f"load average after: {os.getloadavg()[0]:.2f}")

if __name__ == "__main__":
    main()
