#!/usr/bin/env python3
"""Simulation speed of the hardware model on 12 MP pairs (docs/HARDWARE.md).

    PYTHONPATH=build/dev/python python3 benchmarks/hw_speed.py [--data /work/shared/data] [--repeats 3]

Pairs: a synthetic 4000x3000 scene (segstereo.synth.scene, seed 1) and
Middlebury 2014 Q Adirondack upscaled to 12 MP with segstereo._core.resize
(cubic). For each preset and pixels per clock: the clock cycles the
simulation ticked (both of its passes; idle stretches are skipped and not
counted), the wall time of segstereo.hw.simulate (median of --repeats, the
process otherwise idle; the model is single-threaded) and ticked cycles per
second, plus the pixels simulated per second (2 views x 2 passes x the frame).
Prints a Markdown table and the machine.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: benchmarks/README.md, "BLAS threads"

from segstereo import _core, hw, profiling, synth  # noqa: E402 (after the BLAS setting)
from segstereo.scenes import load_scene

REPO = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", default=os.environ.get("SEGSTEREO_DATA", str(REPO.parent / "shared" / "data")))
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)

    pairs = []
    s = synth.scene(4000, 3000, seed=1)
    pairs.append(("synthetic 4000x3000", s.left, s.right))
    adi = Path(args.data) / "middlebury2014_Q" / "Adirondack"
    if adi.is_dir():
        q = load_scene(adi)
        f = math.sqrt(12e6 / (q.left.shape[0] * q.left.shape[1]))
        w, h = int(round(q.left.shape[1] * f)), int(round(q.left.shape[0] * f))
        pairs.append((f"Adirondack Q resized to {w}x{h}", _core.resize(q.left, w, h, "cubic"),
                      _core.resize(q.right, w, h, "cubic")))
    m = profiling.machine_info()
    print(f"Machine: {m['cpu']}, {m['nproc']} logical cores, {m['os']}, Python {m['python']}; "
          f"load average before: {os.getloadavg()[0]:.2f}")
    print()
    print("| pair | preset | ppc | ticked cycles | wall [s] | M cycles/s | M pixels/s |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for name, left, right in pairs:
        for preset, ppcs in (("z7020", (1, 2)), ("zu9eg", (1, 4, 8))):
            for ppc in ppcs:
                walls, ticked = [], 0
                for _ in range(args.repeats):
                    r = hw.simulate(left, right, preset=preset, ppc=ppc)
                    walls.append(r["wall_seconds"])
                    ticked = r["ticked_cycles"]
                wall = statistics.median(walls)
                px = 2 * 2 * left.shape[0] * left.shape[1]
                print(f"| {name} | {preset} | {ppc} | {ticked:,} | {wall:.2f} | {ticked / wall / 1e6:.1f} | "
                      f"{px / wall / 1e6:.1f} |", flush=True)
    print(f"\nload average after: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
