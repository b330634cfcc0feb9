#!/usr/bin/env python3
"""Runs hdl_model/rtl/synth.sh (Yosys synth_xilinx, xc7) for several front-end
configurations and prints a Markdown table of LUTs, flip-flops, carry chains,
DSPs, distributed and block RAM (docs/HARDWARE.md).

    python3 hdl_model/rtl/synth_table.py
"""
import re
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
CONFIGS = [  # P, IC, COLOUR, ABSORB, D_IN, top
    (1, 3, 1, 1, 512, "seg_front_end"),
    (2, 3, 1, 1, 512, "seg_front_end"),
    (1, 3, 0, 1, 512, "seg_front_end"),
    (4, 1, 0, 1, 512, "seg_front_end"),
    (1, 3, 1, 1, 512, "seg_run_detector"),
    (2, 3, 1, 1, 512, "seg_run_detector"),
    (1, 3, 1, 1, 512, "seg_absorber"),
]
# The back end (tables as register arrays, asynchronous reads): channels,
# label slots, runs per row, area bits.
BACK_END = [(1, 64, 32, 16), (3, 256, 128, 20)]


def stats(text):
    last = text.split("=== design hierarchy ===")[-1]
    cells = {m.group(1): int(m.group(2)) for m in re.finditer(r"^\s+(\w+)\s+(\d+)\s*$", last, re.M)}
    return {
        "LUT": sum(v for k, v in cells.items() if re.fullmatch(r"LUT\d", k)),
        "FF": sum(v for k, v in cells.items() if re.fullmatch(r"FD\w+", k)),
        "CARRY4": cells.get("CARRY4", 0),
        "MUXF7/8": cells.get("MUXF7", 0) + cells.get("MUXF8", 0),
        "DSP48E1": cells.get("DSP48E1", 0),
        "LUTRAM": sum(v for k, v in cells.items() if k.startswith("RAM") and not k.startswith("RAMB")),
        "RAMB18E1": cells.get("RAMB18E1", 0),
        "RAMB36E1": cells.get("RAMB36E1", 0),
    }


def main():
    print("| module | ppc | channels | LUTs | FFs | CARRY4 | MUXF7/8 | DSP48E1 | LUTRAM cells | RAMB18 | RAMB36 |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for p, ic, col, ab, din, top in CONFIGS:
        out = subprocess.run([str(HERE / "synth.sh"), str(p), str(ic), str(col), str(ab), str(din), top],
                             capture_output=True, text=True, check=True).stdout
        s = stats(out)
        ch = "RGB" if ic == 3 and col else ("grey (RGB in)" if ic == 3 else "grey")
        print(f"| {top} | {p} | {ch} | {s['LUT']:,} | {s['FF']:,} | {s['CARRY4']} | {s['MUXF7/8']} | "
              f"{s['DSP48E1']} | {s['LUTRAM']} | {s['RAMB18E1']} | {s['RAMB36E1']} |", flush=True)
    for c, slots, runs, ab in BACK_END:
        lb, rnb = (slots - 1).bit_length(), (runs - 1).bit_length() + 1
        script = (f"read_verilog seg_fifo.v seg_back_end.v; chparam -set C {c} -set SLOTS {slots} -set LB {lb} "
                  f"-set RUNS {runs} -set RNB {rnb} -set AB {ab} seg_back_end; "
                  f"synth_xilinx -family xc7 -top seg_back_end; tee -o /dev/stdout stat")
        out = subprocess.run(["yosys", "-q", "-p", script], cwd=HERE, capture_output=True, text=True,
                             check=True).stdout
        s = stats(out)
        ch = "RGB" if c == 3 else "grey"
        print(f"| seg_back_end ({slots} labels, {runs} runs/row) | - | {ch} | {s['LUT']:,} | {s['FF']:,} | "
              f"{s['CARRY4']} | {s['MUXF7/8']} | {s['DSP48E1']} | {s['LUTRAM']} | {s['RAMB18E1']} | "
              f"{s['RAMB36E1']} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
