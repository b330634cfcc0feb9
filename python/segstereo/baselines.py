"""Baseline matchers to compare against: OpenCV StereoSGBM (single thread)."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core
from ._args import _bool_arg

__all__ = ["sgbm", "sgbm_opencv", "SGBM_OPTIONS", "SGBM_MODES"]

#: Accepted ``mode`` strings -> OpenCV StereoSGBM modes.
SGBM_MODES = {
    "sgbm": _core.SgbmMode.SGBM,
    "hh": _core.SgbmMode.HH,
    "sgbm_3way": _core.SgbmMode.SGBM_3WAY,
    "3way": _core.SgbmMode.SGBM_3WAY,
    "hh4": _core.SgbmMode.HH4,
}

#: Options of :func:`sgbm` besides ndisp and min_disparity, with their defaults.
SGBM_OPTIONS = {
    name: getattr(_core.SgbmOptions(), name)
    for name in ("block_size", "p1", "p2", "uniqueness_ratio", "disp12_max_diff", "speckle_window_size",
                 "speckle_range", "pre_filter_cap", "mode", "pad_left")
}


def _options(ndisp: Any, min_disparity: Any, options: dict) -> Any:
    opts = _core.SgbmOptions()
    for name, value in (("ndisp", ndisp), ("min_disparity", min_disparity)):
        _set_int(opts, name, value)
    for name, value in options.items():
        if name not in SGBM_OPTIONS:
            raise TypeError(f"sgbm: unknown option {name!r}; allowed: {', '.join(SGBM_OPTIONS)}")
        if name == "mode":
            if isinstance(value, str):
                if value.lower() not in SGBM_MODES:
                    raise ValueError(f"sgbm: mode {value!r} is not supported; allowed: {', '.join(SGBM_MODES)}")
                value = SGBM_MODES[value.lower()]
            elif not isinstance(value, _core.SgbmMode):
                raise TypeError(f"sgbm: mode must be a string ({', '.join(SGBM_MODES)}), got {value!r}")
            opts.mode = value
        elif name == "pad_left":
            opts.pad_left = _bool_arg("sgbm: pad_left", value)  # bool("no") would be True
        else:
            _set_int(opts, name, value)
    return opts


def sgbm(left: np.ndarray, right: np.ndarray, ndisp: int, min_disparity: int = 0, **options: Any) -> np.ndarray:
    """OpenCV StereoSGBM on one thread: float32 (H, W) left-view disparity, +inf invalid.

    ``left``/``right``: uint8 or uint16, (H, W) or (H, W, 3|4), same shape
    (float in [0, 1]: as uint16, round(v * 65535)).
    ``ndisp`` disparities are searched from ``min_disparity`` (rounded up to a
    multiple of 16 for OpenCV). ``options`` (defaults in ``SGBM_OPTIONS``; see
    sgbm.hpp): block_size (5), p1/p2 (0 = 8*cn*bs^2 / 32*cn*bs^2),
    uniqueness_ratio (10), disp12_max_diff (1), speckle_window_size (100),
    speckle_range (2), pre_filter_cap (63), mode ("sgbm", "hh", "sgbm_3way",
    "hh4"), pad_left (True: pad the images so that the leftmost
    min_disparity + ndisp columns, which OpenCV never matches, get disparities).
    """
    return _core.run_sgbm(left, right, _options(ndisp, min_disparity, options))


def sgbm_opencv(left: np.ndarray, right: np.ndarray, ndisp: int, min_disparity: int = 0,
                **options: Any) -> np.ndarray:
    """OpenCV StereoSGBM as a user calls it: OpenCV's own int16 output (disparity * 16).

    What :func:`sgbm` adds to OpenCV's call (8-bit copies of the images, the
    left padding, the float32 conversion) costs about as much memory as SGBM
    itself at 6 MP; this call has none of it, so its time and peak memory are
    OpenCV's own (benchmarks/speed_vs_sgbm.py measures against it). The images
    are passed without a copy: uint8, (H, W) or (H, W, 3), rows in memory
    order. No padding (``pad_left`` may only be False): the leftmost
    ``min_disparity + ndisp`` columns (ndisp rounded up to 16) never match.
    No match is ``(min_disparity - 1) * 16``. Options as :func:`sgbm`'s.
    """
    options = dict(options)
    if _bool_arg("sgbm_opencv: pad_left", options.pop("pad_left", False)):
        raise ValueError("sgbm_opencv: pad_left=True is not supported (this call passes the images as they are); "
                         "use sgbm")
    opts = _options(ndisp, min_disparity, options)
    opts.pad_left = False
    return _core.run_opencv_sgbm(left, right, opts)


def _set_int(opts: Any, name: str, value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"sgbm: {name} must be an integer, got {value!r}")
    if not -(2**31) <= int(value) < 2**31:
        raise ValueError(f"sgbm: {name} = {value} is out of range")
    setattr(opts, name, int(value))
