#!/usr/bin/env python3
"""Scores segmenter options on the Middlebury 2014 Q scenes against ground truth.

For each option set: segments per megapixel, the share of pixels in segments
of >= 64 px (coverage by large segments), and "planebad": the share of valid
ground-truth pixels (mask0nocc == 255, finite disparity) in segments of >= 16 px
whose disparity is more than 1 px (at Q scale) from a least-squares plane
fitted to the segment's ground truth. Planebad counts segments that leak across
depth edges; slanted surfaces fit their plane and do not count.

    PYTHONPATH=build/dev/python python3 benchmarks/segmenter_thresholds.py --data /work/shared/data
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

import segstereo


def read_pfm(path: Path) -> np.ndarray:
    with open(path, "rb") as f:
        f.readline()
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        d = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4").reshape(h, w)
    return np.flipud(d)


def read_png(path: Path) -> np.ndarray:
    from PIL import Image  # only this script needs Pillow

    return np.asarray(Image.open(path))


def plane_bad(seg: segstereo.Segmentation, gt: np.ndarray, valid: np.ndarray) -> tuple[int, int]:
    lab = seg.labels
    keep = (seg.area >= 16)[lab] & valid
    yy, xx = np.nonzero(keep)
    lbl = lab[keep]
    d = gt[keep].astype(np.float64)
    x = xx.astype(np.float64)
    y = yy.astype(np.float64)
    n = len(seg)

    def s(v):
        return np.bincount(lbl, weights=v, minlength=n)

    sxx, sxy, syy, sx, sy, s1 = s(x * x), s(x * y), s(y * y), s(x), s(y), s(np.ones_like(x))
    a = np.stack([np.stack([sxx, sxy, sx], -1), np.stack([sxy, syy, sy], -1), np.stack([sx, sy, s1], -1)], -2)
    b = np.stack([s(x * d), s(y * d), s(d)], -1)
    coef = np.zeros((n, 3))
    ok = s1 >= 3
    coef[ok] = np.linalg.solve(a[ok] + np.eye(3) * 1e-6, b[ok][..., None])[..., 0]
    few = ~ok & (s1 > 0)
    coef[few, 2] = b[few, 2] / s1[few]
    pred = coef[lbl, 0] * x + coef[lbl, 1] * y + coef[lbl, 2]
    return int((np.abs(d - pred) > 1.0).sum()), len(d)


def main(argv: list[str] | None = None) -> int:
    root = Path(__file__).resolve().parents[1]
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", type=Path, default=Path(os.environ.get("SEGSTEREO_DATA", root.parent / "shared" / "data")))
    args = p.parse_args(argv)
    scenes = sorted((args.data / "middlebury2014_Q").glob("*/"))
    if not scenes:
        print(f"no Middlebury Q scenes under {args.data}", file=sys.stderr)
        return 2
    data = []
    for sc in scenes:
        im = read_png(sc / "im0.png")[..., :3]
        gt = read_pfm(sc / "disp0GT.pfm")
        valid = (read_png(sc / "mask0nocc.png") == 255) & np.isfinite(gt)
        data.append((im, gt, valid))
    configs = []
    for colour in (False, True):
        for smoothing in (0, 1, 2):
            for t_run, t_step, t_link in ((8, 10, 6), (8, 12, 4), (12, 16, 4), (12, 16, 6), (16, 24, 4)):
                for absorb in (False, True):
                    configs.append(dict(colour=colour, smoothing=smoothing, run_threshold=t_run,
                                        step_threshold=t_step, link_threshold=t_link, absorb_transitions=absorb))
    print("| colour | smoothing | T_run | T_step | T_link | absorb | seg/MP | cov >= 64 px % | planebad % |")
    print("| --- | --- | ---: | ---: | ---: | --- | ---: | ---: | ---: |")
    for cfg in configs:
        nseg = px = cov = bad = counted = 0
        for im, gt, valid in data:
            seg = segstereo.segment(im, **cfg)
            nseg += len(seg)
            px += seg.labels.size
            cov += int(seg.area[seg.area >= 64].sum())
            b, c = plane_bad(seg, gt, valid)
            bad += b
            counted += c
        print(f"| {'colour' if cfg['colour'] else 'grey'} | {cfg['smoothing']} | {cfg['run_threshold']} | "
              f"{cfg['step_threshold']} | {cfg['link_threshold']} | {'on' if cfg['absorb_transitions'] else 'off'} | "
              f"{nseg / px * 1e6:.0f} | {100 * cov / px:.1f} | {100 * bad / counted:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
