#!/usr/bin/env python3
"""One matcher call on the speed benchmark's 6 MP pair (Middlebury 2014
Adirondack H upscaled 2x), for profilers. This host kind has no hardware
performance counters, so kernels are compared by instruction counts:

    PY=$(python3 -c 'import sys; print(sys.executable)')
    PYTHONPATH=build/dev/python valgrind --tool=callgrind --collect-atstart=no \\
        --toggle-collect='segstereo::StereoMatcher::Compute*' $PY benchmarks/one_call.py --preset accurate
    callgrind_annotate callgrind.out.<pid>

(--toggle-collect counts only the call itself, not loading and resizing;
a build with -g added to the release flags gives per-line counts.)
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path


def main(argv=None) -> int:
    import segstereo as ss
    import segstereo.matching

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    default_data = Path(__file__).resolve().parents[1].parent / "shared" / "data"
    ap.add_argument("--data", type=Path, default=Path(os.environ.get("SEGSTEREO_DATA", default_data)))
    ap.add_argument("--preset", default="accurate", choices=sorted(segstereo.matching.PRESETS))
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args(argv)
    scene = args.data / "middlebury2014_H" / "Adirondack"
    if not scene.is_dir():
        print(f"one_call.py: {scene} not found (--data)", file=sys.stderr)
        return 2
    base = ss.load_scene(str(scene))
    base = ss.resize_scene(base, 2 * base.left.shape[1], 2 * base.left.shape[0])
    r = ss.match(base.left, base.right, ndisp=base.ndisp, threads=args.threads, preset=args.preset)
    print(f"{base.left.shape[1]}x{base.left.shape[0]} {args.preset}, {args.threads} thread(s): "
          f"{r.timings['total']:.1f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
