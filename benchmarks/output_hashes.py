#!/usr/bin/env python3
"""Hashes of the matcher's output (disparity and left labels) on a fixed set
of inputs, presets and thread counts: the check behind "identical output"
when a kernel is rewritten. Run it with the build before a change and with
the build after, and compare:

    PYTHONPATH=/tmp/before_py python3 benchmarks/output_hashes.py --out /tmp/before.json
    PYTHONPATH=build/dev/python python3 benchmarks/output_hashes.py --out /tmp/after.json --compare /tmp/before.json

Inputs: two synthetic pairs (always) and, when the data directory has them,
the first five Middlebury 2014 Q scenes, the first KITTI 2012 pair and
Adirondack H upscaled 2x (about 6 MP, the speed benchmark's pair). Each is
matched with every preset (segstereo.matching.PRESETS) at 1 and 2 threads.
With --compare the exit status is 1 if any hash differs or the two files
cover different cases (each difference is printed).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
from pathlib import Path


def _inputs(data: Path | None, synthetic_only: bool, small: bool):
    import segstereo as ss

    sizes = [(96, 64, 1), (160, 120, 2)] if small else [(720, 480, 1), (1000, 700, 2)]
    for w, h, seed in sizes:
        sc = ss.synth.scene(w, h, seed=seed)
        yield f"synth{w}x{h}", sc.left, sc.right, sc.ndisp
    if synthetic_only or data is None:
        return
    q = data / "middlebury2014_Q"
    if q.is_dir():
        for name in sorted(p.name for p in q.iterdir() if p.is_dir())[:5]:
            sc = ss.load_scene(str(q / name))
            yield f"2014Q/{name}", sc.left, sc.right, sc.ndisp
    kitti = data / "kitti2012"
    if kitti.is_dir():
        names = sorted(p.name for p in kitti.iterdir() if p.is_dir())
        if names:
            sc = ss.load_scene(str(kitti / names[0]))
            yield f"kitti2012/{names[0]}", sc.left, sc.right, sc.ndisp
    adirondack = data / "middlebury2014_H" / "Adirondack"
    if adirondack.is_dir():
        base = ss.load_scene(str(adirondack))
        base = ss.resize_scene(base, 2 * base.left.shape[1], 2 * base.left.shape[0])
        yield "2014H/Adirondack 2x", base.left, base.right, base.ndisp


def compute(data: Path | None, synthetic_only: bool = False, small: bool = False) -> dict:
    import segstereo as ss
    import segstereo.matching

    out = {}
    for name, left, right, ndisp in _inputs(data, synthetic_only, small):
        for preset in segstereo.matching.PRESETS:
            for threads in (1, 2):
                r = ss.match(left, right, ndisp=ndisp, threads=threads, preset=preset, keep_labels=True)
                h = hashlib.sha1(r.disparity.tobytes())
                h.update(r.labels.tobytes())
                out[f"{name} | {preset} | {threads} thread(s)"] = h.hexdigest()
    return out


def differences(a: dict, b: dict) -> list:
    diffs = [f"only in one file: {k}" for k in sorted(set(a) ^ set(b))]
    diffs += [f"differs: {k}" for k in sorted(set(a) & set(b)) if a[k] != b[k]]
    return diffs


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    default_data = Path(__file__).resolve().parents[1].parent / "shared" / "data"
    ap.add_argument("--data", type=Path, default=Path(os.environ.get("SEGSTEREO_DATA", default_data)),
                    help="data directory (default: $SEGSTEREO_DATA or ../shared/data)")
    ap.add_argument("--synthetic-only", action="store_true", help="only the synthetic pairs")
    ap.add_argument("--small", action="store_true", help="tiny synthetic pairs (a smoke test)")
    ap.add_argument("--out", type=Path, help="write the hashes here (JSON)")
    ap.add_argument("--compare", type=Path, help="hashes of another build (JSON) to compare with")
    args = ap.parse_args(argv)
    data = args.data if args.data.is_dir() else None
    hashes = compute(data, args.synthetic_only, args.small)
    if args.out:
        args.out.write_text(json.dumps(hashes, indent=1, sort_keys=True) + "\n")
    print(f"{len(hashes)} cases hashed" + ("" if data else " (no data directory: synthetic pairs only)"))
    if args.compare:
        diffs = differences(json.loads(args.compare.read_text()), hashes)
        for d in diffs:
            print(d)
        print("identical" if not diffs else f"{len(diffs)} difference(s)")
        return 1 if diffs else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
