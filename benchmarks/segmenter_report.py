#!/usr/bin/env python3
"""Segmenter memory and segment-count report (tables for docs/SEGMENTER.md).

Runs ``segmenter_stream`` (built with -DSEGSTEREO_BUILD_BENCHMARKS=ON) once per
measurement, in its own process, so each peak RSS belongs to one run:

1. O(width) memory: rows generated on the fly (no frame in memory) at a fixed
   width for heights 1k .. 20k; peak RSS and segmenter state must stay flat.
2. Segments per megapixel against resolution for the same real scenes at
   Middlebury Q, H, 2x-upscaled H (~6 MP) and ~25 MP (H upscaled), with the
   time per pixel and the peak RSS (there the frame itself is in memory).

    python3 benchmarks/segmenter_report.py --build build/bench --data /work/shared/data [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
from pathlib import Path


def run(tool: Path, args: list[str]) -> dict:
    out = subprocess.run([str(tool), *args], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def main(argv: list[str] | None = None) -> int:
    root = Path(__file__).resolve().parents[1]
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build", type=Path, default=root / "build" / "bench", help="CMake build dir with benchmarks")
    p.add_argument("--data", type=Path, default=Path(os.environ.get("SEGSTEREO_DATA", root.parent / "shared" / "data")))
    p.add_argument("--width", type=int, default=4000, help="row width of the streaming memory run")
    p.add_argument("--heights", type=int, nargs="+", default=[1000, 2000, 5000, 10000, 20000])
    p.add_argument("--scenes", nargs="+", default=["Adirondack", "Motorcycle", "Piano"])
    p.add_argument("--reps", type=int, default=3, help="frames per timing (median)")
    p.add_argument("--json", type=Path, help="also write all raw results here")
    args = p.parse_args(argv)

    tool = args.build / "benchmarks" / "segmenter_stream"
    if not tool.exists():
        print(f"{tool} not found: configure with -DSEGSTEREO_BUILD_BENCHMARKS=ON and build", file=sys.stderr)
        return 2
    results: dict = {"machine": {"nproc": os.cpu_count(), "cpu": cpu_model()}, "stream": [], "scenes": []}
    print(f"machine: {os.cpu_count()} CPUs, {cpu_model()}\n")

    print(f"## Streaming memory: width {args.width}, rows generated on the fly (no frame in memory)\n")
    print("| mode | height | MP | segments | peak live labels | label table | segmenter state | peak RSS | RSS before segmenter |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for grey in (True, False):
        for h in args.heights:
            r = run(tool, ["synthetic", str(args.width), str(h)] + (["--grey"] if grey else []))
            r["grey"] = grey
            results["stream"].append(r)
            print(f"| {'grey' if grey else 'colour'} | {h} | {r['megapixels']:.0f} | {r['segments']} | "
                  f"{r['peak_live_segments']} | {r['label_table_size']} | {r['state_bytes'] / 1e6:.2f} MB | "
                  f"{r['peak_rss_kb'] / 1024:.1f} MB | {r['rss_before_segmenter_kb'] / 1024:.1f} MB |")

    print("\n## Segments per megapixel against resolution (same scene), default options\n")
    print("| scene | size | W x H | MP | mode | segments | seg/MP | small (< 16 px) | px in small | "
          "ns/px (median) | segmenter state | peak RSS | frame |")
    print("| --- | --- | --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for scene in args.scenes:
        q = args.data / "middlebury2014_Q" / scene / "im0.png"
        hpath = args.data / "middlebury2014_H" / scene / "im0.png"
        if not q.exists() or not hpath.exists():
            print(f"| {scene} | (missing under {args.data}) |")
            continue
        # 25 MP from H: the same factor for every scene would not give 25 MP; use the H size.
        hr = run(tool, ["image", str(hpath), "--grey"])
        f25 = math.sqrt(25e6 / (hr["width"] * hr["height"]))
        for size, path, scale in (("Q", q, 1.0), ("H", hpath, 1.0), ("2xH", hpath, 2.0), ("25MP", hpath, f25)):
            for grey in (True, False):
                reps = args.reps if size != "25MP" else 1
                r = run(tool, ["image", str(path), "--scale", f"{scale:.6f}", "--reps", str(reps)] +
                        (["--grey"] if grey else []))
                r.update(scene=scene, size=size, grey=grey)
                results["scenes"].append(r)
                print(f"| {scene} | {size} | {r['width']}x{r['height']} | {r['megapixels']:.2f} | "
                      f"{'grey' if grey else 'colour'} | {r['segments']} | {r['segments_per_mp']:.0f} | "
                      f"{r['small_segments']} | {100 * r['small_area_fraction']:.1f}% | {r['median_ns_per_px']:.2f} | "
                      f"{r['state_bytes'] / 1e6:.2f} MB | {r['peak_rss_kb'] / 1024:.0f} MB | "
                      f"{r['frame_bytes'] / 1e6:.1f} MB |")
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
