"""Compare StereoSGBM option choices on a dataset (the measurement behind SgbmOptions' defaults).

    PYTHONPATH=build/dev/python python3 benchmarks/sgbm_defaults.py ../shared/data/middlebury2014_Q

Prints the mean bad1.0 / bad2.0 / invalid [%] / avgerr [px] over the scenes
(scene units, non-occluded masks) and the total SGBM time for each setting.
"""

from __future__ import annotations

import sys
import time

import numpy as np

import segstereo

SETTINGS = [
    ("defaults (block 5, pad_left)", {}),
    ("pad_left=False (plain OpenCV)", {"pad_left": False}),
    ("block_size=3", {"block_size": 3}),
    ("block_size=7", {"block_size": 7}),
    ("mode=hh", {"mode": "hh"}),
    ("speckle_window_size=0", {"speckle_window_size": 0}),
]


def main(root: str) -> None:
    scenes = [segstereo.load_scene(p) for p in segstereo.list_scenes(root)]
    print(f"{'setting':<32} {'bad1.0':>7} {'bad2.0':>7} {'invalid':>7} {'avgerr':>7} {'seconds':>8}")
    for name, opts in SETTINGS:
        rows, seconds = [], 0.0
        for s in scenes:
            t0 = time.perf_counter()
            d = segstereo.baselines.sgbm(s.left, s.right, s.ndisp, **opts)
            seconds += time.perf_counter() - t0
            r = s.score(d)
            rows.append((r.bad1_0, r.bad2_0, r.invalid, r.avgerr))
        m = np.mean(rows, axis=0)
        print(f"{name:<32} {m[0]:7.2f} {m[1]:7.2f} {m[2]:7.2f} {m[3]:7.3f} {seconds:8.2f}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "../shared/data/middlebury2014_Q")
