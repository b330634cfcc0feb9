#!/usr/bin/env python3
"""Regenerate docs/BENCHMARKS.md from scratch on this machine: one command.

    PYTHONPATH=build/dev/python python3 benchmarks/run_all.py --out docs/BENCHMARKS.md           # full (tens of minutes)
    PYTHONPATH=build/dev/python python3 benchmarks/run_all.py --quick --out docs/BENCHMARKS.md   # a few minutes

Sections (docs/REPORTS.md describes each):

1. accuracy against SGBM on every dataset under the data root (mean bad1.0,
   bad2.0, invalid, avgerr, time per scene; one run, one scene at a time);
2. scaling from 0.1 to 25 MP: synthetic scenes (segstereo.synth.scene) and a
   real pair resized (segstereo.resize_scene: cubic images, nearest gt times
   the scale): median wall time of --repeats calls per method, segstereo's
   time per stage, peak memory;
3. peak memory per method and size (each measurement in a fresh subprocess:
   peak RSS during the first call minus the RSS before it; the input size for
   reference);
4. segstereo's matching-stage time for the same real scene at Q, H and 2xH;
5. the hardware model's table (``segstereo hw``, when the command exists).

SGBM and segstereo are measured side by side in the same run, size by size;
ratios are segstereo / SGBM. A call whose predicted time (from the previous
size, scaled by pixels x disparities) exceeds --time-budget, or predicted
peak memory exceeds --memory-budget-gb, is skipped and the table says so.
Methods that are not registered (segstereo before the matcher lands) are
skipped with a note. The machine's load average is recorded before and
after: numbers taken under load are not comparable.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import shlex
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Dict, List, Optional

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: benchmarks/README.md, "BLAS threads"

from segstereo import cli, evaluation, methods, profiling
from segstereo.scenes import list_scenes, load_scene

REPO = Path(__file__).resolve().parents[1]
OPENCV_SGBM = "sgbm-opencv"  # _measure.py's name for OpenCV's own call (not an evaluation method)
MEASURE = Path(__file__).resolve().with_name("_measure.py")

FULL_SIZES = [0.1, 0.35, 1.0, 2.5, 6.0, 12.0, 25.0]
QUICK_SIZES = [0.1, 0.35, 1.0, 2.5, 6.0]
ASPECT = 1.5  # width / height of the scaling inputs (3:2, like most sensors)


def size_for(mp: float, aspect: float = ASPECT) -> tuple:
    w = int(round(math.sqrt(mp * 1e6 * aspect)))
    return w, int(round(w / aspect))


# --------------------------------------------------------------------------- measurement


class Measurer:
    """Runs _measure.py per (input, method) in a fresh process, with time and memory budgets."""

    def __init__(self, repeats: int, time_budget: float, memory_budget_mb: float, log) -> None:
        self.repeats, self.time_budget, self.memory_budget_mb, self.log = repeats, time_budget, memory_budget_mb, log
        self.last: Dict[tuple, Dict[str, Any]] = {}  # (series, method) -> the last successful measurement

    def predict(self, key: tuple, width: int, height: int, ndisp: int) -> Optional[tuple]:
        prev = self.last.get(key)
        if prev is None:
            return None
        # SGBM's work and buffers grow with pixels x disparities; a bound for segstereo too.
        f_time = (width * height * max(ndisp, 1)) / (prev["width"] * prev["height"] * max(prev["ndisp"], 1))
        f_mem = max(f_time, (width * height) / (prev["width"] * prev["height"]))
        return statistics.median(prev["seconds"]) * f_time, (prev["peak_mb"][0] or 0.0) * f_mem

    def run(self, series: str, spec: Dict[str, Any], method: str, width: int, height: int,
            ndisp: int) -> Dict[str, Any]:
        key = (series, method)
        pred = self.predict(key, width, height, ndisp)
        if pred is not None:
            t, mem = pred
            if t > self.time_budget:
                return {"skipped": f"predicted {t:.0f} s > time budget {self.time_budget:.0f} s"}
            if mem > self.memory_budget_mb:
                return {"skipped": f"predicted {mem:.0f} MB > memory budget {self.memory_budget_mb:.0f} MB"}
        full = dict(spec, method=method, repeats=self.repeats)
        timeout = (pred[0] if pred else self.time_budget) * self.repeats * 3 + 300
        self.log(f"  {series} {f'{width}x{height} ' if width else ''}{method} ...")
        t0 = time.perf_counter()
        try:
            p = subprocess.run([sys.executable, str(MEASURE), json.dumps(full)], capture_output=True, text=True,
                               timeout=timeout)
        except subprocess.TimeoutExpired:
            return {"skipped": f"timed out after {timeout:.0f} s"}
        if p.returncode != 0:
            last = (p.stderr.strip().splitlines() or ["?"])[-1]
            return {"skipped": f"failed: {last[:200]}"}
        res = json.loads(p.stdout.strip().splitlines()[-1])
        self.log(f"    {statistics.median(res['seconds']):.2f} s, peak {res['peak_mb'][0]:.0f} MB "
                 f"({time.perf_counter() - t0:.0f} s with set-up)")
        self.last[key] = res
        return res


def median_timings(res: Dict[str, Any]) -> Dict[str, float]:
    stages: Dict[str, List[float]] = {}
    for t in res.get("timings") or []:
        for k, v in (t or {}).items():
            stages.setdefault(k, []).append(v)
    return {k: statistics.median(v) for k, v in stages.items()}


# --------------------------------------------------------------------------- formatting


def f(v: Any, fmt: str = "{:.2f}") -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    return fmt.format(v)


def table(header: List[str], rows: List[List[str]]) -> List[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join(" --- " for _ in header) + "|"]
    return out + ["| " + " | ".join(r) + " |" for r in rows]


def ratio(a: Optional[float], b: Optional[float]) -> str:
    if a is None or b is None or b == 0 or (isinstance(a, float) and math.isnan(a)) or math.isnan(b):
        return "-"
    return f"{a / b:.2f}"


# --------------------------------------------------------------------------- sections


def section_accuracy(data_root: Path, meths: List[str], log) -> List[str]:
    L = ["## 1. Accuracy against SGBM", "",
         "Every scene of every dataset under the data root, one run, one scene at a time (`--jobs 1`), each "
         "scene's own ndisp, errors in each scene's own pixels, non-occluded masks where the dataset has them "
         "(docs/METRICS.md, docs/DATA.md). Means are unweighted over the scenes; time is the mean wall time per "
         "scene. Middlebury 2014 H scenes without H ground truth are scored against Q (docs/METRICS.md). "
         "Ratios are segstereo / SGBM of the means (below 1 is better).", ""]
    datasets = sorted({d.parent for d in list_scenes(data_root)}, key=lambda p: p.name)
    header = ["dataset", "scenes", "MP", "method", "bad1.0", "bad2.0", "invalid", "avgerr", "time [s]"]
    body: List[List[str]] = []
    ratios: List[List[str]] = []
    for ds in datasets:
        dirs = list_scenes(ds)
        log(f"accuracy: {ds.name} ({len(dirs)} scenes)")
        rows = evaluation.run_evaluation(dirs, evaluation.EvalConfig(methods=meths), jobs=1)
        means = {m["method"]: m for m in evaluation.summarise(rows)}
        for name in meths:
            m = means[name]
            mt = m["metrics"] or {}
            body.append([ds.name, str(m["scenes"]), f(m["megapixels"]), name, f(mt.get("bad1_0")),
                         f(mt.get("bad2_0")), f(mt.get("invalid")), f(mt.get("avgerr"), "{:.3f}"),
                         f(m["seconds"], "{:.3f}")])
        if "segstereo" in means and "sgbm" in means:
            a, b = means["segstereo"], means["sgbm"]
            ratios.append([ds.name] + [ratio((a["metrics"] or {}).get(k), (b["metrics"] or {}).get(k))
                                       for k in ("bad1_0", "bad2_0", "invalid", "avgerr")]
                          + [ratio(a["seconds"], b["seconds"])])
    L += table(header, body) + [""]
    if ratios:
        L += ["segstereo / SGBM:", ""]
        L += table(["dataset", "bad1.0", "bad2.0", "invalid", "avgerr", "time"], ratios) + [""]
    return L


def section_scaling(measurer: Measurer, sizes: List[float], meths: List[str], real_scene: Path) -> tuple:
    real = load_scene(real_scene)
    rw, rh = real.left.shape[1], real.left.shape[0]
    records: List[Dict[str, Any]] = []
    for mp in sizes:
        for series in ("synth", "real"):
            if series == "synth":
                w, h = size_for(mp)
                spec = {"source": "synth", "width": w, "height": h, "seed": 1}
                ndisp = int(math.ceil(0.1 * w)) + 2  # synth's default range: up to 0.1 w (+ margin)
            else:
                s = math.sqrt(mp * 1e6 / (rw * rh))
                w, h = int(round(rw * s)), int(round(rh * s))
                spec = {"source": "resize", "scene": str(real_scene), "width": w, "height": h}
                ndisp = int(math.ceil(real.ndisp * w / rw))
            rec = {"series": series, "mp_class": mp, "width": w, "height": h, "ndisp": ndisp, "results": {}}
            for name in meths:
                res = measurer.run(series, spec, name, w, h, ndisp)
                rec["results"][name] = res
                if "ndisp" in res:
                    rec["ndisp"] = res["ndisp"]  # the exact value the input had
            records.append(rec)
    return records, real


def ratio_base(meths: List[str]):
    """The methods compared with SGBM, and the SGBM they are compared with:
    OpenCV's own call when it was measured (the wrapper's conversions are
    the evaluation's, not SGBM's), else the wrapper, else none."""
    others = [m for m in meths if m not in ("sgbm", OPENCV_SGBM)]
    base = OPENCV_SGBM if OPENCV_SGBM in meths else "sgbm" if "sgbm" in meths else None
    return others, base


def scaling_markdown(records: List[Dict[str, Any]], meths: List[str], real, real_scene: Path,
                     time_budget: float, repeats: int) -> List[str]:
    L = ["## 2. Scaling with resolution", "",
         f"Wall time per call, median of {repeats} call(s) in a fresh process per (input, method), methods "
         f"single-threaded. *synth*: `segstereo.synth.scene(w, h, seed=1)` (default options: disparities up to "
         f"about 0.1 w, so ndisp grows with the width). *real*: `{real.dataset}/{real.name}` "
         f"({real.left.shape[1]}x{real.left.shape[0]}, ndisp {real.ndisp}) resampled with "
         f"`segstereo.resize_scene` (cubic images when enlarging, area when shrinking; ground truth nearest "
         f"x scale; ndisp x scale). Time budget per call {time_budget:.0f} s: a size whose predicted time "
         f"(the previous size's, scaled by pixels x ndisp) is larger is skipped. bad2.0 is in each input's own "
         f"pixels (non-occluded). A resized real pair has no detail beyond the original's (cubic interpolation "
         f"only smooths), and its bad2.0 counts in the resized pixels, so on *real* the accuracy at large sizes "
         f"measures robustness to smooth, weakly textured images rather than what a real high-resolution sensor "
         f"would give; *synth* renders every size with full detail.", ""]
    others, base = ratio_base(meths)
    header = ["input", "size", "MP", "ndisp"]
    for m in meths:
        header += [f"{m} [s]"] + ([] if m == OPENCV_SGBM else [f"{m} bad2.0"])
    header += [f"{m} / {base}" for m in others if base]
    body = []
    for rec in records:
        row = [rec["series"], f"{rec['width']}x{rec['height']}", f(rec["width"] * rec["height"] / 1e6),
               str(rec.get("ndisp", "-"))]
        med = {}
        for m in meths:
            res = rec["results"][m]
            if "skipped" in res:
                row += [f"skipped ({res['skipped']})"] + ([] if m == OPENCV_SGBM else ["-"])
                med[m] = None
            else:
                med[m] = statistics.median(res["seconds"])
                row += [f(med[m], "{:.3f}")] + (
                    [] if m == OPENCV_SGBM else [f((res.get("metrics") or {}).get("bad2_0"))])
        if base:
            row += [ratio(med[m], med[base]) for m in others]
        body.append(row)
    L += table(header, body) + [""]

    staged = [(rec, m) for rec in records for m in others
              if "skipped" not in rec["results"][m] and any(rec["results"][m].get("timings") or [])]
    if staged:
        stages: List[str] = []
        for rec, m in staged:
            for s in median_timings(rec["results"][m]):
                if s not in stages:
                    stages.append(s)
        L += ["Time per stage [ms] (median over the calls, as the method reports it):", ""]
        body = [[rec["series"], f"{rec['width']}x{rec['height']}", m]
                + [f(median_timings(rec["results"][m]).get(s), "{:.1f}") for s in stages] for rec, m in staged]
        L += table(["input", "size", "method"] + stages, body) + [""]
    elif others:
        L += [f"Time per stage: no stage timings ({', '.join(others)} did not run or report timings).", ""]
    return L


def memory_markdown(records: List[Dict[str, Any]], meths: List[str]) -> List[str]:
    L = ["## 3. Peak memory", "",
         "Peak resident memory of the first call in a fresh process minus the resident memory just before it "
         "(Linux VmHWM after a clear_refs reset; MB), so the input images, which exist before the call, are not "
         "counted; their size (left + right) is given for reference. "
         f"*{OPENCV_SGBM}* is OpenCV's StereoSGBM as a user calls it (`segstereo.baselines.sgbm_opencv`: the "
         "images passed without a copy, no padding, OpenCV's int16 output); *sgbm* is the evaluation's wrapper "
         "(8-bit copies of the images, left padding, float32 output), whose conversions cost about as much "
         "memory as SGBM itself. The ratio is against the former.", ""]
    others, base = ratio_base(meths)
    header = ["input", "size", "MP", "input [MB]"] + [f"{m} peak [MB]" for m in meths]
    header += [f"{m} / {base}" for m in others if base]
    body = []
    for rec in records:
        res0 = next((r for r in rec["results"].values() if "input_mb" in r), None)
        row = [rec["series"], f"{rec['width']}x{rec['height']}", f(rec["width"] * rec["height"] / 1e6),
               f(res0["input_mb"], "{:.1f}") if res0 else "-"]
        for m in meths:
            res = rec["results"][m]
            row.append("skipped" if "skipped" in res else f(res["peak_mb"][0], "{:.1f}"))
        if base:
            peak = {m: (None if "skipped" in rec["results"][m] else rec["results"][m]["peak_mb"][0])
                    for m in others + [base]}
            row += [ratio(peak[m], peak[base]) for m in others]
        body.append(row)
    return L + table(header, body) + [""]


def section_matching(measurer: Measurer, data_root: Path, scene_name: str, meths: List[str], log) -> List[str]:
    L = ["## 4. Matching-stage time against resolution", "",
         f"The same real scene, `{scene_name}`, at Middlebury 2014 Q and H size and H resized 2x "
         f"(`segstereo.resize_scene`). segstereo's `matching` timing is the segment-space correspondence alone; "
         f"total times of every method are given for reference. Median of the calls, fresh process each.", ""]
    q, hdir = data_root / "middlebury2014_Q" / scene_name, data_root / "middlebury2014_H" / scene_name
    if not (q.is_dir() and hdir.is_dir()):
        return L + [f"Not available: {q} or {hdir} is missing.", ""]
    h = load_scene(hdir)
    hw, hh = h.left.shape[1], h.left.shape[0]
    inputs = [("Q", {"source": "scene", "scene": str(q)}), ("H", {"source": "scene", "scene": str(hdir)}),
              ("2xH", {"source": "resize", "scene": str(hdir), "width": 2 * hw, "height": 2 * hh})]
    header = ["input", "size", "ndisp"] + [f"{m} total [ms]" for m in meths]
    has_seg = "segstereo" in meths
    if has_seg:
        header.append("segstereo matching [ms]")
    body = []
    for label, spec in inputs:
        log(f"matching: {scene_name} {label}")
        row_res = {m: measurer.run(f"matching-{label}", spec, m, 0, 0, 0) for m in meths}
        any_res = next((r for r in row_res.values() if "width" in r), {})
        row = [label, f"{any_res.get('width', '-')}x{any_res.get('height', '-')}", str(any_res.get("ndisp", "-"))]
        for m in meths:
            r = row_res[m]
            row.append("skipped" if "skipped" in r else f(statistics.median(r["seconds"]) * 1e3, "{:.0f}"))
        if has_seg:
            r = row_res["segstereo"]
            row.append("-" if "skipped" in r else f(median_timings(r).get("matching"), "{:.1f}"))
        body.append(row)
    L += table(header, body) + [""]
    if not has_seg:
        L += ["segstereo is not registered on this build: its matching-stage times are not available.", ""]
    return L


def section_hardware(log, mode: str) -> List[str]:
    """The hardware model's standard table: ``segstereo hw --table`` (simulated on synthetic scenes in the
    full run, the analytic estimate in quick mode or with --hw analytic)."""
    L = ["## 5. Hardware model", ""]
    if "hw" not in cli.COMMANDS:
        return L + ["Not available: this build has no `segstereo hw` command (issue 5 adds it).", ""]
    args = ["hw", "--table"] + (["--simulate"] if mode == "simulate" else [])
    log(f"hardware model: segstereo {' '.join(args)}")
    p = subprocess.run([sys.executable, "-m", "segstereo.cli", *args], capture_output=True, text=True, timeout=3600)
    if p.returncode != 0:
        return L + [f"`segstereo hw` failed (exit {p.returncode}): {(p.stderr.strip().splitlines() or ['?'])[-1]}",
                    ""]
    return L + [f"Output of `segstereo {' '.join(args)}` (docs/HARDWARE.md explains the model, the columns and the "
                f"assumptions):", "", p.stdout.rstrip(), ""]


def scaling_chart(records: List[Dict[str, Any]], meths: List[str], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for m in meths:
        for series, style in (("synth", "o-"), ("real", "s--")):
            pts = [(r["width"] * r["height"] / 1e6, statistics.median(r["results"][m]["seconds"]))
                   for r in records if r["series"] == series and "skipped" not in r["results"][m]]
            if pts:
                ax.plot(*zip(*pts), style, label=f"{m} ({series})")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("megapixels")
    ax.set_ylabel("wall time per call [s]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)


# --------------------------------------------------------------------------- main


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(REPO / "docs" / "BENCHMARKS.md"), help="the Markdown file to write")
    ap.add_argument("--quick", action="store_true",
                    help=f"sizes {QUICK_SIZES} MP, 1 repeat, 30 s budget (a few minutes), instead of "
                         f"{FULL_SIZES} MP, 3 repeats, 120 s")
    ap.add_argument("--data", default=os.environ.get("SEGSTEREO_DATA", str(REPO.parent / "shared" / "data")),
                    help="data root (default: SEGSTEREO_DATA or ../shared/data)")
    ap.add_argument("--methods", default="segstereo,sgbm", help="methods to compare (unregistered ones are skipped)")
    ap.add_argument("--repeats", type=int, default=None, help="calls per measurement (median reported)")
    ap.add_argument("--time-budget", type=float, default=None, help="skip calls predicted to take longer [s]")
    ap.add_argument("--memory-budget-gb", type=float, default=None,
                    help="skip calls predicted to need more memory [GB] (default: half the RAM)")
    ap.add_argument("--sizes", type=float, nargs="+", default=None, help="megapixel sizes of the scaling runs")
    ap.add_argument("--real-scene", default="middlebury2014_Q/Adirondack",
                    help="the real pair resized for the scaling runs (relative to --data)")
    ap.add_argument("--matching-scene", default="Adirondack",
                    help="Middlebury 2014 scene for the matching-stage section (needs Q and H)")
    ap.add_argument("--skip-accuracy", action="store_true", help="leave section 1 out (for quick experiments)")
    ap.add_argument("--hw", choices=("simulate", "analytic"), default=None,
                    help="section 5: simulate the hardware model on synthetic scenes (default; a few minutes) or "
                         "take its analytic estimate (default with --quick)")
    ap.add_argument("--json", default=None, help="also write the raw measurements here")
    args = ap.parse_args(argv)

    repeats = args.repeats or (1 if args.quick else 3)
    budget = args.time_budget or (30.0 if args.quick else 120.0)
    sizes = args.sizes or (QUICK_SIZES if args.quick else FULL_SIZES)
    machine = profiling.machine_info()
    mem_budget = (args.memory_budget_gb * 1024 if args.memory_budget_gb
                  else (machine["ram_gb"] or 8.0) * 1024 / 2)
    data_root = Path(args.data)
    if not data_root.is_dir():
        print(f"run_all: error: data root '{data_root}' is not a directory (--data or SEGSTEREO_DATA)",
              file=sys.stderr)
        return 2

    def log(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    requested = [m.strip() for m in args.methods.split(",") if m.strip()]
    available = set(methods.available_methods())
    meths = [m for m in requested if m in available]
    missing = [m for m in requested if m not in available]
    if not meths:
        print(f"run_all: error: none of {requested} is registered; available: {sorted(available)}", file=sys.stderr)
        return 2

    started = datetime.datetime.now().astimezone()
    # Before anything is written: the run's own outputs (this file, the chart) would mark the tree dirty.
    commit = profiling.git_commit(REPO) or "unknown"
    load_before = os.getloadavg()
    command = "PYTHONPATH=" + os.environ.get("PYTHONPATH", "") + " python3 " + " ".join(
        shlex.quote(a) for a in [os.path.relpath(__file__, REPO)] + (sys.argv[1:] if argv is None else argv))
    measurer = Measurer(repeats, budget, mem_budget, log)

    body: List[str] = []
    if not args.skip_accuracy:
        body += section_accuracy(data_root, meths, log)
    log("scaling: " + ", ".join(f"{mp:g}" for mp in sizes) + " MP")
    # OpenCV's own SGBM call beside the wrapper, for the time and memory ratios.
    scaled = meths + ([OPENCV_SGBM] if "sgbm" in meths else [])
    records, real = section_scaling(measurer, sizes, scaled, data_root / args.real_scene)
    body += scaling_markdown(records, scaled, real, data_root / args.real_scene, budget, repeats)
    out_path = Path(args.out)
    chart = out_path.parent / "benchmarks" / "scaling.png"
    scaling_chart(records, scaled, chart)
    body += [f"![time against megapixels]({os.path.relpath(chart, out_path.parent)})", ""]
    body += memory_markdown(records, scaled)
    body += section_matching(measurer, data_root, args.matching_scene, meths, log)
    body += section_hardware(log, args.hw or ("analytic" if args.quick else "simulate"))
    load_after = os.getloadavg()
    finished = datetime.datetime.now().astimezone()

    head = ["# Benchmarks", "",
            "Generated by `benchmarks/run_all.py` (docs/REPORTS.md says how to regenerate it); do not edit by hand.",
            ""]
    if args.quick:
        head += [f"**Quick mode** (`--quick`): sizes up to {max(sizes):g} MP, {repeats} call(s) per measurement, "
                 f"{budget:.0f} s budget. Run without `--quick` for the full 0.1-25 MP tables.", ""]
    if missing:
        head += [f"**Not measured: {', '.join(missing)}** (not registered on this build; "
                 f"`segstereo eval --list-methods` shows what is). Only {', '.join(meths)} below.", ""]
    ram = machine["ram_gb"]
    head += [f"- machine: {machine['cpu']}, {machine['nproc']} logical cores (nproc), "
             f"{'%.1f GB' % ram if ram else '?'} RAM, {machine['os']}, Python {machine['python']}",
             f"- commit: {commit}",
             f"- date: {started.isoformat(timespec='seconds')} (took {(finished - started).total_seconds() / 60:.1f} min)",
             f"- command: `{command}`",
             f"- load average (1 min) before / after: {load_before[0]:.2f} / {load_after[0]:.2f} "
             f"(other jobs on the machine slow the numbers down)",
             f"- methods: {', '.join(meths)}; all single-threaded; times are wall-clock seconds", ""]
    out_path.parent.mkdir(parents=True, exist_ok=True)
    out_path.write_text("\n".join(head + body))
    if args.json:
        Path(args.json).write_text(json.dumps({"records": records, "machine": machine, "command": command}, indent=1))
    log(f"wrote {out_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
