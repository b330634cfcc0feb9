"""``segstereo match``: dense disparity of one rectified pair.

    segstereo match im0.png im1.png -o disp.pfm --png disp.png --ndisp 256
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np

from .. import io as _io
from .. import viz
from ..matching import PRESETS, make_options, match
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
                   help="Middlebury calib.txt: its ndisp bounds the search unless --ndisp is given; its width and "
                        "height must be the images' size")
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
        if name in _BOUND_FLAGS:
            raise ValueError(f"-O {name}: set the search range with {_BOUND_FLAGS[name]}")
        if name not in defaults:
            raise ValueError(f"unknown matcher option {name!r}; allowed: {', '.join(sorted(defaults))}")
        out[name] = parse_option_value(name, defaults[name], value)
    return out


# Matcher options that -O does not take: their own flags set them.
_BOUND_FLAGS = {"max_disparity": "--ndisp (or --calib)", "min_disparity": "--min-disparity"}

# Extensions write_image takes for an RGB picture.
_PICTURE_EXTENSIONS = (".png", ".ppm")


def _same_file(a: str, b: str) -> bool:
    """Whether paths a and b name the same file (links and hard links too)."""
    try:
        return os.path.samefile(a, b)
    except OSError:  # one does not exist (yet): compare the resolved paths
        return os.path.normcase(os.path.realpath(a)) == os.path.normcase(os.path.realpath(b))


def _check_paths(args: argparse.Namespace) -> None:
    """Output paths that would destroy an input or each other, before any work."""
    outputs = [("-o", args.output)] + ([("--png", args.png)] if args.png else [])
    for flag, path in outputs:
        inputs = [("LEFT", args.left), ("RIGHT", args.right)] + ([("--calib", args.calib)] if args.calib else [])
        for what, src in inputs:
            if _same_file(path, src):
                raise ValueError(f"{flag} '{path}' is the same file as the {what} input '{src}'; it would be "
                                 f"overwritten")
    if args.png and _same_file(args.output, args.png):
        raise ValueError(f"-o and --png name the same file '{args.output}'; give two different paths")


def run(args: argparse.Namespace) -> int:
    options = _parse_options(args.option)
    # Everything that can be checked without the images, before reading them
    # and long before any output file is replaced.
    if args.png:
        ext = os.path.splitext(args.png)[1].lower()
        if ext not in _PICTURE_EXTENSIONS:
            raise ValueError(f"--png '{args.png}': extension '{ext}' is not supported for the colour picture; "
                             f"allowed: {', '.join(_PICTURE_EXTENSIONS)}")
    if args.range:
        vmin, vmax = args.range
        if not (math.isfinite(vmin) and math.isfinite(vmax) and vmax > vmin):
            raise ValueError(f"--range must be finite with VMAX > VMIN, got {vmin:g} {vmax:g}")
    _check_paths(args)
    ndisp = args.ndisp
    calib = _io.read_calib(args.calib) if args.calib else None
    if ndisp is None and calib is not None:
        ndisp = float(calib["ndisp"])
    options.setdefault("preset", args.preset)
    make_options(ndisp=ndisp, min_disparity=args.min_disparity, **options)  # bad values fail before the reads
    left = _io.read_image(args.left)
    right = _io.read_image(args.right)
    if calib is not None:
        h, w = left.shape[:2]
        if (calib["width"], calib["height"]) != (w, h):
            # Its ndisp is for its own resolution: wrong for these images.
            raise ValueError(f"--calib '{args.calib}' is for {calib['width']}x{calib['height']} images but "
                             f"LEFT '{args.left}' is {w}x{h}")
    t0 = time.perf_counter()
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
        if not vmax > vmin:  # a constant map, or an ndisp below float resolution: a range that holds it
            vmax = vmin + max(1.0, abs(vmin) * 1e-6)
        _io.write_image(args.png, viz.colorize_disparity(res.disparity, vmin, vmax))
    h, w = res.disparity.shape
    valid = 100.0 * float(np.isfinite(res.disparity).mean())
    stages = ", ".join(f"{k} {v:.1f}" for k, v in res.timings.items() if k != "total" and v > 0.05)
    print(f"segstereo match ({options['preset']}): {w}x{h}, {valid:.1f}% valid, {seconds:.3f} s ({stages} ms); "
          f"{res.stats['left_segments']} segments, {res.stats['left_groups']} groups, "
          f"{res.stats['reliable']} matched; wrote {args.output}" + (f" and {args.png}" if args.png else ""))
    return 0
