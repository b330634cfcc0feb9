"""``segstereo eval``: run methods on scenes and print Middlebury/KITTI metrics.

    segstereo eval --method sgbm /path/to/data            # every scene of every dataset
    segstereo eval --method sgbm data/middlebury2014_Q    # one dataset
    segstereo eval --method both data/middlebury2014_Q/Adirondack --json out.json
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from typing import Dict, List, Optional, TextIO

from ..methods import get_method, resolve_methods
from ..scenes import list_scenes, load_scene

# Table columns after scene, method and size: (metric key, header, format).
_COLUMNS = [("bad1_0", "bad1.0", "{:7.2f}"), ("bad2_0", "bad2.0", "{:7.2f}"), ("invalid", "invalid", "{:7.2f}"),
            ("avgerr", "avgerr", "{:7.3f}")]


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "eval",
        help="evaluate stereo methods on scenes (Middlebury, KITTI)",
        description="Run one or more methods on every scene under PATH (a data root, a dataset folder or one "
                    "scene folder) and print bad1.0, bad2.0, invalid [% of evaluated pixels] and avgerr [px] "
                    "per scene, with the mean per dataset. Metrics: docs/METRICS.md.")
    p.add_argument("path", help="data root, dataset folder or scene folder")
    p.add_argument("--method", default="sgbm",
                   help="method name, comma-separated names, or 'both' (segstereo and sgbm); default: sgbm")
    p.add_argument("--ndisp", type=int, default=None,
                   help="disparity search range in pixels for every scene (default: each scene's ndisp)")
    p.add_argument("--full-res-units", action="store_true",
                   help="count errors in full-resolution pixels (x1/scale), like Middlebury's web table")
    p.add_argument("--json", metavar="FILE", default=None, help="also write every result to FILE as JSON")
    p.set_defaults(func=run)


def _fmt(value: float, fmt: str) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "{:>7}".format("-")
    return fmt.format(value)


def run(args: argparse.Namespace, out: Optional[TextIO] = None) -> int:
    out = out or sys.stdout
    if args.ndisp is not None and args.ndisp < 1:
        raise ValueError(f"--ndisp must be at least 1, got {args.ndisp}")
    methods = resolve_methods(args.method)
    scene_dirs = list_scenes(args.path)
    if not scene_dirs:
        raise ValueError(f"no scenes found under '{args.path}'")

    rows: List[Dict] = []
    # Wide enough for every scene label and for "mean <dataset> (<count>)".
    count_width = len(str(len(scene_dirs)))
    label_width = max(max(len(f"{d.parent.name}/{d.name}"), len(f"mean {d.parent.name} ()") + count_width)
                      for d in scene_dirs)
    method_width = max(len(m) for m in methods + ["method"])
    header = (f"{'scene':<{label_width}}  {'method':<{method_width}}  {'MP':>5}  {'seconds':>7}  "
              + "  ".join(f"{h:>7}" for _, h, _ in _COLUMNS))
    print(header, file=out)
    print("-" * len(header), file=out)
    for scene_dir in scene_dirs:
        scene = load_scene(scene_dir)
        if args.ndisp is not None:
            scene = dataclasses.replace(scene, ndisp=args.ndisp)
        for method in methods:
            fn = get_method(method)
            t0 = time.perf_counter()
            disp = fn(scene)
            seconds = time.perf_counter() - t0
            metrics = (scene.score(disp, full_resolution_units=args.full_res_units).as_dict()
                       if scene.has_ground_truth else None)
            row = dict(scene=scene.name, dataset=scene.dataset, path=str(scene.path), method=method,
                       megapixels=scene.megapixels, seconds=seconds, ndisp=scene.ndisp, scale=scene.scale,
                       full_resolution_units=bool(args.full_res_units), metrics=metrics)
            rows.append(row)
            print(_row_text(scene.label, method, row["megapixels"], seconds, metrics, label_width, method_width),
                  file=out, flush=True)

    print("-" * len(header), file=out)
    means = _means(rows)
    for m in means:
        label = "mean" if len({r["dataset"] for r in rows}) == 1 else f"mean {m['dataset']}"
        label = f"{label} ({m['scenes']})"
        print(_row_text(label, m["method"], m["megapixels"], m["seconds"], m["metrics"], label_width, method_width),
              file=out)
    if args.json:
        with open(args.json, "w") as fh:
            # NaN (nothing evaluated) becomes null: strict JSON has no NaN.
            json.dump(_nan_to_none({"rows": rows, "means": means}), fh, indent=2, allow_nan=False)
    return 0


def _row_text(label: str, method: str, mp: float, seconds: float, metrics: Optional[Dict], lw: int, mw: int) -> str:
    cells = "  ".join(_fmt(metrics[k] if metrics else None, f) for k, _, f in _COLUMNS)
    return f"{label:<{lw}}  {method:<{mw}}  {mp:5.2f}  {seconds:7.2f}  {cells}"


def _nan_to_none(x):
    if isinstance(x, float) and math.isnan(x):
        return None
    if isinstance(x, dict):
        return {k: _nan_to_none(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_nan_to_none(v) for v in x]
    return x


def _means(rows: List[Dict]) -> List[Dict]:
    """Unweighted mean over the scenes with ground truth, per (dataset, method), in first-seen order."""
    groups: Dict[tuple, List[Dict]] = {}
    for r in rows:
        groups.setdefault((r["dataset"], r["method"]), []).append(r)
    means = []
    for (dataset, method), rs in groups.items():
        scored = [r for r in rs if r["metrics"] is not None]
        metrics = None
        if scored:
            # NaN (a scene with nothing evaluated) is left out of the mean rather than poisoning it.
            metrics = {}
            for k in scored[0]["metrics"]:
                vals = [r["metrics"][k] for r in scored if not math.isnan(r["metrics"][k])]
                metrics[k] = sum(vals) / len(vals) if vals else math.nan
        means.append(dict(dataset=dataset, method=method, scenes=len(scored),
                          megapixels=sum(r["megapixels"] for r in rs) / len(rs),
                          seconds=sum(r["seconds"] for r in rs) / len(rs), metrics=metrics))
    return means
