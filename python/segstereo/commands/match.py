"""``segstereo match``: dense disparity of one rectified pair.

    segstereo match im0.png im1.png -o disp.pfm --png disp.png --ndisp 256
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from .. import io as _io
from .. import viz
from ..matching import PRESETS, match, option_names
from ..methods import parse_option_value


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "match",
        help="compute the disparity of a rectified pair (segstereo matcher)",
        description="Match a rectified stereo pair (left image is the reference, x_right = x_left - d) and "
                    "write the float32 disparity as a Middlebury PFM (+inf invalid).",
    )
    p.add_argument("left", help="left image (PNG, PPM/PGM; 8 or 16 bit; grey or colour)")
    p.add_argument("right", help="right image, same size and type")
    p.add_argument("-o", "--output", required=True, metavar="DISP.pfm", help="output disparity (PFM)")
    p.add_argument("--png", metavar="DISP.png", default=None,
                   help="also write a colour-mapped picture over a fixed range (invalid black)")
    p.add_argument("--ndisp", type=float, default=None,
                   help="pixel bound on the disparity range: search [min, min + ndisp] (default: unbounded, "
                        "the range is counted in edges/segments); read from --calib if given")
    p.add_argument("--min-disparity", type=float, default=0.0, help="smallest disparity searched (pixels)")
    p.add_argument("--calib", metavar="calib.txt", default=None,
                   help="Middlebury calib.txt: its ndisp bounds the search unless --ndisp is given")
    p.add_argument("--range", nargs=2, type=float, metavar=("VMIN", "VMAX"), default=None,
                   help="colour range of --png (default: the search range, else the finite min..max)")
    p.add_argument("--preset", choices=list(PRESETS), default="accurate",
                   help="starting settings: accurate (default) or fast (grey segmentation, 1.1-1.7x faster at "
                        "6 MP, less accurate; docs/MATCHER.md); -O options override it")
    p.add_argument("--option", "-O", action="append", default=[], metavar="NAME=VALUE",
                   help="matcher option (repeatable), e.g. -O sampled_rows=480; names: segstereo.matching.option_names()")
    p.set_defaults(func=run)


def _parse_options(items: list[str]) -> dict:
    from ..matching import _registry_defaults  # name -> default (for the value's type)

    defaults = _registry_defaults()
    out = {}
    for item in items:
        if "=" not in item:
            raise ValueError(f"-O expects NAME=VALUE, got {item!r}")
        name, value = item.split("=", 1)
        if name not in defaults:
            raise ValueError(f"unknown matcher option {name!r}; allowed: {', '.join(option_names())}")
        out[name] = parse_option_value(name, defaults[name], value)
    return out


def run(args: argparse.Namespace) -> int:
    options = _parse_options(args.option)
    ndisp = args.ndisp
    if ndisp is None and args.calib:
        ndisp = float(_io.read_calib(args.calib)["ndisp"])
    left = _io.read_image(args.left)
    right = _io.read_image(args.right)
    t0 = time.perf_counter()
    options.setdefault("preset", args.preset)
    res = match(left, right, ndisp=ndisp, min_disparity=args.min_disparity, **options)
    seconds = time.perf_counter() - t0
    _io.write_pfm(args.output, res.disparity)
    if args.png:
        if args.range:
            vmin, vmax = args.range
        elif ndisp is not None:
            vmin, vmax = args.min_disparity, args.min_disparity + ndisp
        else:
            finite = res.disparity[np.isfinite(res.disparity)]
            vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
        if not (math.isfinite(vmin) and math.isfinite(vmax) and vmax > vmin):
            raise ValueError(f"--range must be finite with VMAX > VMIN, got {vmin} {vmax}")
        _io.write_image(args.png, viz.colorize_disparity(res.disparity, vmin, vmax))
    h, w = res.disparity.shape
    valid = 100.0 * float(np.isfinite(res.disparity).mean())
    stages = ", ".join(f"{k} {v:.1f}" for k, v in res.timings.items() if k != "total" and v > 0.05)
    print(f"segstereo match ({options['preset']}): {w}x{h}, {valid:.1f}% valid, {seconds:.3f} s ({stages} ms); "
          f"{res.stats['left_segments']} segments, {res.stats['left_groups']} groups, "
          f"{res.stats['reliable']} matched; wrote {args.output}" + (f" and {args.png}" if args.png else ""))
    return 0
