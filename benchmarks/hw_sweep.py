#!/usr/bin/env python3
"""Hardware-model sweep: frame rate and block RAM against resolution and pixels per clock.

    PYTHONPATH=build/dev/python python3 benchmarks/hw_sweep.py --out docs/hw_sweep.png
    PYTHONPATH=build/dev/python python3 benchmarks/hw_sweep.py --preset z7020 --simulate --out docs/hw_sweep_z7020.png

Left panel: the frame rate the fabric sustains with the sensor running at the
fabric clock (no blanking, so the input itself is the limit when nothing is
slower) for 1, 2, 4 and 8 pixels per clock, with the processor's
segment-level work taken off the frame (segstereo.hw.SEGMENT_WORK_OFF); the
dashed line is the frame rate with that work on the preset's processor (it does
not depend on the pixels per clock). Right panel: block RAM (BRAM36) of the
whole pipeline (both views) against the device's. Lines: the analytic estimate
(segstereo.hw.estimate, default scene statistics); with --simulate, markers:
the cycle-level simulation of a synthetic scene (segstereo.synth.scene) of that
size. Prints the numbers as a Markdown table too.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from segstereo import hw, synth

ASPECT = 1.5
SIZES_MP = [0.3, 0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 12.0, 18.0, 25.0]
SIM_MP = [0.5, 2.0, 6.0]


def size_for(mp: float) -> tuple:
    w = int(round(math.sqrt(mp * 1e6 * ASPECT) / 8)) * 8  # a multiple of 8: full beats at every ppc
    return w, int(round(w / ASPECT))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="zu9eg", help="z7020 or zu9eg")
    ap.add_argument("--clock", type=float, default=None, help="fabric clock in Hz (default: the preset's)")
    ap.add_argument("--ppc", type=int, nargs="+", default=[1, 2, 4, 8], help="pixels per clock to sweep")
    ap.add_argument("--simulate", action="store_true", help=f"add simulated points at {SIM_MP} MP")
    ap.add_argument("--out", default="docs/hw_sweep.png", help="the PNG to write")
    args = ap.parse_args(argv)

    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    dev = hw.preset(args.preset)
    clock = args.clock or dev["options"].clock_hz
    fig, (ax_f, ax_b) = plt.subplots(1, 2, figsize=(11, 4.4))
    rows = []
    for ppc in args.ppc:
        fps, bram = [], []
        for mp in SIZES_MP:
            w, h = size_for(mp)
            e = hw.estimate(w, h, preset=args.preset, ppc=ppc, clock=clock, **hw.SEGMENT_WORK_OFF)
            fps.append(e["fps"])
            bram.append(e["bram36"])
            rows.append((ppc, w, h, e["fps"], e["limiting_stage"], e["bram36"]))
        line, = ax_f.plot(SIZES_MP, fps, "-", label=f"{ppc} px/clock")
        ax_b.plot(SIZES_MP, bram, "-", color=line.get_color(), label=f"{ppc} px/clock")
        if args.simulate:
            sf, sb = [], []
            for mp in SIM_MP:
                w, h = size_for(mp)
                s = synth.scene(w, h, seed=1)
                r = hw.simulate(s.left, s.right, preset=args.preset, ppc=ppc, clock=clock, **hw.SEGMENT_WORK_OFF)
                print(f"simulated {w}x{h} ppc {ppc}: {r['fps']:.1f} fps ({r['limiting_stage']}), "
                      f"{r['bram36']} BRAM36, {r['wall_seconds']:.1f} s", file=sys.stderr, flush=True)
                sf.append(r["fps"])
                sb.append(r["bram36"])
            ax_f.plot(SIM_MP, sf, "o", color=line.get_color())
            ax_b.plot(SIM_MP, sb, "o", color=line.get_color())
    full = [hw.estimate(*size_for(mp), preset=args.preset, clock=clock)["fps"] for mp in SIZES_MP]
    ax_f.plot(SIZES_MP, full, "k--", label=f"with the segment-level work on the {args.preset} processor")
    ax_b.axhline(dev["options"].bram36_available, color="k", ls=":", label=f"{args.preset}: "
                 f"{dev['options'].bram36_available} BRAM36")
    for ax in (ax_f, ax_b):
        ax.set_xscale("log")
        ax.set_xlabel("megapixels (3:2)")
        ax.grid(True, which="both", alpha=0.3)
    ax_f.set_yscale("log")
    ax_f.set_ylabel("frames per second")
    ax_f.set_title(f"{args.preset} at {clock / 1e6:g} MHz: fabric frame rate"
                   + (" (lines: estimate, dots: simulation)" if args.simulate else ""), fontsize=9)
    ax_b.set_ylabel("BRAM36 blocks (both views)")
    ax_b.set_title("on-chip memory, worst-case table depths", fontsize=9)
    ax_f.legend(fontsize=7)
    ax_b.legend(fontsize=7)
    fig.tight_layout()
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=90)
    plt.close(fig)
    print(f"| ppc | size | fps (fabric) | limiting stage | BRAM36 |")
    print("| --- | --- | --- | --- | --- |")
    for ppc, w, h, f, lim, b in rows:
        print(f"| {ppc} | {w}x{h} | {f:.1f} | {lim} | {b} |")
    print(f"wrote {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
