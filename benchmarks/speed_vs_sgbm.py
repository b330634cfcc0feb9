#!/usr/bin/env python3
"""End-to-end time and peak memory of segstereo (1 and 2 threads) beside
single-thread OpenCV StereoSGBM, side by side in one run, on a real scene at
Middlebury 2014 Q and H size and H upscaled 2x (cubic, about 6 MP; SGBM with
the doubled disparity range), and on synthetic scenes of the same sizes.
Each (input, method) is measured in a fresh process (peak RSS during the call
minus RSS before it), `--repeats` calls per process. SGBM is measured two
ways: OpenCV's own call (segstereo.baselines.sgbm_opencv: the images passed
without a copy, no padding, OpenCV's int16 output), which the speed-ups and
the memory ratios are against, and the wrapper the evaluation uses
(baselines.sgbm: 8-bit copies, left padding, float32 output; at 6 MP these
cost about as much memory as SGBM itself). The methods run in turn, input by input, and the whole is repeated `--rounds` times: this
host's speed drifts over seconds to minutes, so each round's ratio compares
processes measured seconds apart. Times: the median over all calls; speed-up:
the median of the rounds' ratios (their range in brackets); peak: the first
call of each round's process (the only call measured after malloc_trim; the later
calls are timed as an application makes them, without returning the heap to
the system before each; `--trim-every-call` trims before every call, the
protocol before 2026-12-16's fourth session), median over the rounds.
`--warmup N` leaves the first call and N more untimed before the
`--repeats` timed calls: the steady state of a video loop (on the EPYC
host of docs/MATCHER.md segstereo's first call in a process, two threads
at 6 MP, took 5-10 % longer than its fourth to sixth, in seven processes);
the first call's time has a column of its own.
Prints a Markdown
table (docs/MATCHER.md); three of its columns set what each call returns
(OpenCV's int16 disparity; segstereo's float32 disparity, and what else was
asked for) apart from the peak: the working memory beyond the output. With `--reuse`, segstereo runs through one
`segstereo.Matcher` per process, which keeps its working buffers between
calls (video use; the peak is still the first call's, when nothing is kept).
`--inputs` picks inputs by name (e.g. --inputs "real 2xH"). `--presets accurate
fast` measures segstereo with each named preset (segstereo.matching.PRESETS),
one table row per input and preset, against the same SGBM processes.

    PYTHONPATH=build/dev/python python3 benchmarks/speed_vs_sgbm.py --rounds 3 --repeats 3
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
import segstereo as ss
from segstereo import profiling
spec = json.loads(sys.argv[1])
if spec["input"] == "synth":
    sc = ss.synth.scene(spec["width"], spec["height"], seed=1)
    left, right, ndisp = sc.left, sc.right, sc.ndisp
else:
    base = ss.load_scene(spec["path"])
    if spec.get("upscale"):
        base = ss.resize_scene(base, 2 * base.left.shape[1], 2 * base.left.shape[0])
    left, right, ndisp = base.left, base.right, base.ndisp
out = []
preset = spec.get("preset", "accurate")
matcher = ss.Matcher(ndisp=ndisp, threads=spec["threads"], preset=preset) if spec.get("reuse") else None
if spec["method"] == "sgbm":
    call = lambda: ss.baselines.sgbm(left, right, int(ndisp))
elif spec["method"] == "sgbm_opencv":  # OpenCV's own call: no copies, no padding, int16 out
    call = lambda: ss.baselines.sgbm_opencv(left, right, int(ndisp))
elif matcher is not None:  # its first call maps the buffers, as match does on every call
    call = lambda: matcher.match(left, right)
else:
    call = lambda: ss.match(left, right, ndisp=ndisp, threads=spec["threads"], preset=preset)
def returned_mb(value):
    # What the call hands back and the caller keeps: an array (SGBM), or a
    # MatchResult's arrays (the disparity; confidence and labels when asked;
    # .valid is computed from the disparity when read).
    if hasattr(value, "nbytes"):
        return value.nbytes / 2**20
    arrays = (getattr(value, k, None) for k in ("disparity", "confidence", "labels", "right_labels"))
    return sum(a.nbytes for a in arrays if a is not None) / 2**20
returned = None
warmup = spec.get("warmup", 0)
# Without warm-up calls every call is timed; with them, the first call (its
# peak is the one reported) and the warm-up calls are not, and `repeats`
# calls follow that are.
total = spec["repeats"] if warmup == 0 else 1 + warmup + spec["repeats"]
for k in range(total):
    timed = warmup == 0 or k > warmup
    if k == 0 or spec.get("trim_every_call"):
        # The peak: malloc_trim first (profiling.measure), so that memory
        # freed before the call does not hide what the call needs.
        m = profiling.measure(call)
        if returned is None:
            returned = returned_mb(m.value)
        out.append({"seconds": m.seconds, "peak_mb": m.peak_increase_mb, "timed": timed})
    else:
        # Later calls are timed as an application runs them: without
        # returning the heap to the system in between.
        t = time.perf_counter()
        call()
        out.append({"seconds": time.perf_counter() - t, "peak_mb": None, "timed": timed})
print(json.dumps({"runs": out, "width": int(left.shape[1]), "height": int(left.shape[0]), "ndisp": int(ndisp),
                  "returned_mb": returned}))
"""


def ss_presets():
    import segstereo.matching  # here, not at the top: the children import it themselves

    return segstereo.matching.PRESETS


def measure(spec):
    env = dict(os.environ)
    res = subprocess.run([sys.executable, "-c", _CHILD, json.dumps(spec)], capture_output=True, text=True, env=env)
    if res.returncode != 0:
        raise RuntimeError(res.stderr.strip().splitlines()[-1] if res.stderr else "child failed")
    return json.loads(res.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--data", default=os.environ.get("SEGSTEREO_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data")))
    p.add_argument("--scene", default="Adirondack")
    p.add_argument("--repeats", type=int, default=3, help="timed calls per process")
    p.add_argument("--warmup", type=int, default=0,
                   help="untimed calls per process after the first (whose peak is reported) and before "
                        "the timed ones; 0: every call is timed, the first included")
    p.add_argument("--rounds", type=int, default=3, help="times every (input, method) process is run, in turn")
    p.add_argument("--reuse", action="store_true", help="segstereo through one Matcher per process (buffers kept)")
    p.add_argument("--inputs", nargs="+", help="only these inputs (names as in the table)")
    p.add_argument("--presets", nargs="+", default=["accurate"],
                   help="segstereo presets to measure (accurate, fast); one row per input and preset")
    p.add_argument("--trim-every-call", action="store_true",
                   help="malloc_trim before every call, not only the first (the older protocol)")
    args = p.parse_args(argv)
    if args.repeats < 1 or args.rounds < 1 or args.warmup < 0:
        p.error("--repeats and --rounds must be >= 1, --warmup >= 0")
    inputs = [
        ("real Q", {"input": "real", "path": os.path.join(args.data, "middlebury2014_Q", args.scene)}),
        ("real H", {"input": "real", "path": os.path.join(args.data, "middlebury2014_H", args.scene)}),
        ("real 2xH", {"input": "real", "path": os.path.join(args.data, "middlebury2014_H", args.scene), "upscale": True}),
        ("synth 0.35 MP", {"input": "synth", "width": 720, "height": 480}),
        ("synth 1.4 MP", {"input": "synth", "width": 1440, "height": 960}),
        ("synth 6 MP", {"input": "synth", "width": 3000, "height": 2000}),
    ]
    if args.inputs:
        unknown = set(args.inputs) - {name for name, _ in inputs}
        if unknown:
            p.error(f"unknown inputs {sorted(unknown)}; known: {[name for name, _ in inputs]}")
        inputs = [(name, spec) for name, spec in inputs if name in args.inputs]
    unknown = set(args.presets) - set(ss_presets())
    if unknown:
        p.error(f"unknown presets {sorted(unknown)}; known: {list(ss_presets())}")
    cv, sg = ("sgbm_opencv", 1, None), ("sgbm", 1, None)
    methods = [cv, sg] + [("segstereo", t, pr) for pr in args.presets for t in (1, 2)]
    res = {name: {m: [] for m in methods} for name, _ in inputs}  # per round: the child's result
    for _ in range(args.rounds):
        for name, spec in inputs:
            for m in methods:
                method, threads, preset = m
                res[name][m].append(
                    measure(dict(spec, method=method, threads=threads, repeats=args.repeats, warmup=args.warmup, reuse=args.reuse,
                                 trim_every_call=args.trim_every_call, preset=preset or "accurate")))
    print("| input | size | ndisp | preset | SGBM 1 thread [s] (OpenCV call / wrapper) | segstereo 1 thread [s] | "
          "segstereo 2 threads [s] | speed-up 1 thread | speed-up 2 threads | "
          "SGBM peak [MB] (OpenCV call / wrapper) | segstereo peak 1 / 2 threads [MB] | memory ratio (1 / 2 threads) | "
          "returned arrays [MB] (OpenCV call / segstereo) | peak beyond them [MB] (OpenCV call / segstereo 1 / 2 threads) | "
          "ratio beyond them (1 / 2 threads) | first call [s] (OpenCV call / segstereo 1 / 2 threads) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for (name, _), preset in [(i, pr) for i in inputs for pr in args.presets]:
        rounds = res[name]
        one, two = ("segstereo", 1, preset), ("segstereo", 2, preset)
        ms = (cv, sg, one, two)
        def timed(run):  # the timed calls of one process
            return [x["seconds"] for x in run["runs"] if x["timed"]]

        med = {m: statistics.median(t for r in rounds[m] for t in timed(r)) for m in ms}
        first = {m: statistics.median(r["runs"][0]["seconds"] for r in rounds[m]) for m in ms}
        peak = {m: statistics.median(r["runs"][0]["peak_mb"] for r in rounds[m]) for m in ms}
        # The same size every round (the input and the options fix it).
        ret = {m: rounds[m][0]["returned_mb"] for m in ms}
        # The working memory: the peak less what the call returns (a goal
        # stated against the peak counts the output, which a quarter of
        # OpenCV's peak cannot hold as float32 at 6 MP).
        beyond = {m: statistics.median(r["runs"][0]["peak_mb"] for r in rounds[m]) - ret[m] for m in ms}

        def speedup(m):  # against OpenCV's own call, round by round
            ratios = [statistics.median(timed(a)) / statistics.median(timed(b)) for a, b in zip(rounds[cv], rounds[m])]
            return f"{statistics.median(ratios):.1f}x ({min(ratios):.1f}-{max(ratios):.1f})"

        r0 = rounds[sg][0]
        print(f"| {name} | {r0['width']}x{r0['height']} | {r0['ndisp']} | {preset} | {med[cv]:.3f} / {med[sg]:.3f} | "
              f"{med[one]:.3f} | {med[two]:.3f} | {speedup(one)} | {speedup(two)} | "
              f"{peak[cv]:.0f} / {peak[sg]:.0f} | {peak[one]:.0f} / {peak[two]:.0f} | "
              f"{peak[one] / peak[cv]:.2f} / {peak[two] / peak[cv]:.2f} | "
              f"{ret[cv]:.1f} / {ret[one]:.1f} | {beyond[cv]:.1f} / {beyond[one]:.1f} / {beyond[two]:.1f} | "
              f"{beyond[one] / beyond[cv]:.2f} / {beyond[two] / beyond[cv]:.2f} | "
              f"{first[cv]:.3f} / {first[one]:.3f} / {first[two]:.3f} |",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
