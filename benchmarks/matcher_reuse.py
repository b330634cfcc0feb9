#!/usr/bin/env python3
"""What a Matcher that keeps its working buffers between calls saves over
segstereo.match, which maps them afresh on every call (the kernel zeroes
fresh pages; docs/MATCHER.md). In one process, calls of the two alternate
(which goes first alternates too), on the 6 MP pair of the speed benchmark
(Middlebury 2014 Adirondack H upscaled 2x), with one and with two threads.
Prints, per variant, the median and minimum wall time, the median system
CPU time and minor page faults per call (the kernel's share), the medians
of the selection and grouping stages, and the median peak memory of a call
above the RSS before it, counting for the Matcher the buffers it kept from
the call before (resident all along: what the process needs above the
inputs); checks that both give the same disparities. Each call is preceded
by malloc_trim, as in profiling.measure (the speed benchmark's protocol), so
both variants fault in again the heap pages malloc returned; a video loop
without it has fewer faults in both.

    PYTHONPATH=build/dev/python python3 benchmarks/matcher_reuse.py --calls 15
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: benchmarks/README.md, "BLAS threads"

import numpy as np  # noqa: E402

import segstereo as ss  # noqa: E402
from segstereo import profiling  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default=os.path.join(here, "..", "..", "shared", "data", "middlebury2014_H", "Adirondack"))
    ap.add_argument("--no-upscale", action="store_true", help="the scene as it is (default: upscaled 2x)")
    ap.add_argument("--calls", type=int, default=15, help="calls of each variant per thread count")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    a = ap.parse_args(argv)
    if a.calls < 1:
        ap.error("--calls must be >= 1")
    base = ss.load_scene(a.scene)
    if not a.no_upscale:
        base = ss.resize_scene(base, 2 * base.left.shape[1], 2 * base.left.shape[0])
    left, right, ndisp = base.left, base.right, base.ndisp
    h, w = left.shape[:2]
    print(f"{w}x{h}, ndisp {ndisp}, {a.calls} calls of each variant, alternating; times in ms\n")
    print("| threads | variant | wall median | wall min | system CPU median | minor faults median | "
          "grouping median | selection median | peak above the inputs [MiB] | kept after [MiB] |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for threads in a.threads:
        matcher = ss.Matcher(ndisp=ndisp, threads=threads)
        variants = {
            "segstereo.match (fresh buffers)": lambda: ss.match(left, right, ndisp=ndisp, threads=threads),
            "Matcher.match (kept buffers)": lambda: matcher.match(left, right),
        }
        rec: dict[str, dict[str, list[float]]] = {k: {"wall": [], "sys": [], "flt": [], "grp": [], "sel": [],
                                                       "peak": []} for k in variants}
        ref = None
        matcher.match(left, right)  # the matcher's first call maps its buffers, as match does every time
        for k in range(a.calls):
            names = list(variants) if k % 2 == 0 else list(reversed(variants))
            for name in names:
                kept = matcher.kept_bytes / 2**20 if "Matcher" in name else 0.0
                profiling._trim_heap()  # as profiling.measure does
                profiling.reset_peak()
                before = profiling.rss_mb()
                r0 = resource.getrusage(resource.RUSAGE_SELF)
                t = time.perf_counter()
                res = variants[name]()
                wall = (time.perf_counter() - t) * 1e3
                r1 = resource.getrusage(resource.RUSAGE_SELF)
                peak = profiling.peak_rss_mb()
                d = rec[name]
                if before is not None and peak is not None:
                    d["peak"].append(max(0.0, peak - before) + kept)
                d["wall"].append(wall)
                d["sys"].append((r1.ru_stime - r0.ru_stime) * 1e3)
                d["flt"].append(r1.ru_minflt - r0.ru_minflt)
                d["grp"].append(res.timings["grouping"])
                d["sel"].append(res.timings["selection"])
                if ref is None:
                    ref = res.disparity
                elif not np.array_equal(ref, res.disparity):
                    print(f"error: {name} gave other disparities than the first call", file=sys.stderr)
                    return 1
        for name, d in rec.items():
            med = {k: statistics.median(v) if v else float("nan") for k, v in d.items()}
            print(f"| {threads} | {name} | {med['wall']:.1f} | {min(d['wall']):.1f} | {med['sys']:.1f} | "
                  f"{med['flt']:.0f} | {med['grp']:.1f} | {med['sel']:.1f} | {med['peak']:.0f} | "
                  f"{(matcher.kept_bytes if 'Matcher' in name else 0) / 2**20:.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
