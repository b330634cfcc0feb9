"""Synthetic piecewise-planar stereo scenes with exact ground truth.

``scene(width, height, seed=0, **options)`` renders a rectified pair of a
slanted background plane and planar objects at different depths, with the
left-view disparity at every pixel centre, the non-occlusion mask, the
right-view ground truth and a made-up but self-consistent Middlebury
calibration. Both views are rendered by exact geometry (see docs/SYNTH.md);
the same options give bit-identical arrays on any machine and thread count.

Options (keyword arguments) are the fields of the C++ ``SynthOptions``
(``OPTIONS`` lists them with their defaults; ``help(segstereo._core.SynthOptions)``
gives units and ranges). An unknown option or a value out of range raises
ValueError naming it; a value of the wrong type raises TypeError naming it.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import os
from typing import Any

import numpy as np

from . import _core
from ._args import _bool_arg, _int_arg

# Focal length as a multiple of the width and the baseline of the made-up
# calibration. Disparities scale with the width, and so does f, so the depths
# Z = baseline * f / (d + doffs) of a scene are the same at every resolution:
# with the default range (0.01..0.1 of the width) about 1.9 m to 19 m.
FOCAL_PER_WIDTH = 1.2
BASELINE_MM = 160.0

_DEFAULTS = _core.SynthOptions()
# Every option with its default value.
OPTIONS: dict[str, Any] = {name: getattr(_DEFAULTS, name) for name in _core.SynthOptions.FIELDS}
MIN_SIZE: int = _core.SynthOptions.MIN_SIZE


@dataclasses.dataclass
class SynthScene:
    """A rendered scene. Arrays are (H, W) or (H, W, C), RGB order."""

    left: np.ndarray  # uint8 (H, W, 3) or (H, W) for channels=1
    right: np.ndarray  # uint8, same shape
    gt: np.ndarray  # float32 (H, W): left-view disparity at pixel centres, x_right = x_left - d
    mask: np.ndarray  # bool (H, W): True where the left pixel is visible in the right view
    ndisp: int  # every gt value is < ndisp
    calib: dict  # Middlebury calib.txt keys (cam0, cam1 as 3x3 float64 arrays)
    nonocc: np.ndarray  # uint8 (H, W): the mask as Middlebury's mask0nocc (255 visible, 128 occluded)
    gt_right: np.ndarray  # float32 (H, W): right-view disparity, x_left = x_right + d
    mask_right: np.ndarray  # bool (H, W): True where the right pixel is visible in the left view
    labels: np.ndarray  # int32 (H, W): surface index seen at each left pixel centre (0 = background)
    labels_right: np.ndarray  # int32 (H, W): the same for the right view
    surfaces: list  # per label: {"shape", "a", "b", "c" (d = a*x + b*y + c in left pixels), "texture"}
    options: dict  # every option used, defaults included

    @property
    def width(self) -> int:
        return int(self.gt.shape[1])

    @property
    def height(self) -> int:
        return int(self.gt.shape[0])


def make_options(width: int, height: int, seed: int = 0, **options: Any) -> _core.SynthOptions:
    """The checked C++ options for ``scene``'s arguments (raises as ``scene`` does)."""
    o = _core.SynthOptions()
    for name, value in (("width", width), ("height", height), ("seed", seed), *options.items()):
        if name not in OPTIONS:
            raise ValueError(f"unknown synth option {name!r}; allowed: {', '.join(OPTIONS)}")
        _set_option(o, name, value)
    o.check()  # ValueError "SynthOptions.<name>: ..." for values out of range
    return o


def _set_option(o: _core.SynthOptions, name: str, value: Any) -> None:
    default = OPTIONS[name]
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"synth option {name}: expected a number, got {type(value).__name__} {value!r}")
    if isinstance(default, int):
        if not isinstance(value, numbers.Integral):
            if not (isinstance(value, numbers.Real) and math.isfinite(value) and float(value).is_integer()):
                raise TypeError(f"synth option {name}: expected an integer, got {value!r}")
        value = int(value)
        # Values the C++ field cannot hold are out of range, not of the wrong type.
        lo, hi = (0, 2**64 - 1) if name == "seed" else (-(2**31), 2**31 - 1)
        if not lo <= value <= hi:
            raise ValueError(f"SynthOptions.{name}: {value} is out of range; allowed: [{lo}, {hi}]")
    else:
        value = float(value)
    setattr(o, name, value)


def make_calib(width: int, height: int, ndisp: int, gt: np.ndarray | None = None) -> dict:
    """Middlebury calibration of a synthetic scene (focal FOCAL_PER_WIDTH * width,
    principal point at the image centre, baseline BASELINE_MM, doffs 0)."""
    width, height = _int_arg("make_calib: width", width), _int_arg("make_calib: height", height)
    ndisp = _int_arg("make_calib: ndisp", ndisp)
    f = FOCAL_PER_WIDTH * width
    cx, cy = (width - 1) / 2.0, (height - 1) / 2.0  # pixel centres are at integers
    cam = np.array([[f, 0.0, cx], [0.0, f, cy], [0.0, 0.0, 1.0]])
    # gt is finite everywhere (see SynthScene.gt); Middlebury's vmin/vmax are
    # tight integer bounds on it.
    vmin = int(math.floor(float(gt.min()))) if gt is not None else 0
    vmax = int(math.ceil(float(gt.max()))) if gt is not None else int(ndisp)
    return {
        "cam0": cam,
        "cam1": cam.copy(),
        "doffs": 0.0,  # cx1 - cx0: both principal points coincide
        "baseline": BASELINE_MM,
        "width": int(width),
        "height": int(height),
        "ndisp": int(ndisp),
        "isint": 0,
        "vmin": vmin,
        "vmax": vmax,
        "dyavg": 0.0,  # perfectly rectified
        "dymax": 0.0,
    }


def scene(width: int, height: int, seed: int = 0, **options: Any) -> SynthScene:
    """Renders a synthetic scene of width x height pixels (each >= MIN_SIZE)."""
    o = make_options(width, height, seed, **options)
    d = _core._synth_render(o)
    used = {name: getattr(o, name) for name in OPTIONS}
    return SynthScene(
        left=d["left"],
        right=d["right"],
        gt=d["gt"],
        mask=d["nonocc"] == 255,
        ndisp=int(d["ndisp"]),
        calib=make_calib(o.width, o.height, d["ndisp"], d["gt"]),
        nonocc=d["nonocc"],
        gt_right=d["gt_right"],
        mask_right=d["nonocc_right"] == 255,
        labels=d["labels"],
        labels_right=d["labels_right"],
        surfaces=list(d["surfaces"]),
        options=used,
    )


# ---------------------------------------------------------------- writing

# File names of the Middlebury 2014 layout.
MIDDLEBURY_FILES = ("im0.png", "im1.png", "disp0GT.pfm", "mask0nocc.png", "calib.txt")
# The right view's ground truth (right_gt=True).
RIGHT_GT_FILES = ("disp1GT.pfm", "mask1nocc.png")


def _refuse_existing(directory: str | os.PathLike, right_gt: bool) -> None:
    """FileExistsError if ``directory`` holds any file write_middlebury would write."""
    names = MIDDLEBURY_FILES + (RIGHT_GT_FILES if right_gt else ())
    there = [name for name in names if os.path.lexists(os.path.join(os.fspath(directory), name))]
    if there:
        raise FileExistsError(f"write_middlebury: '{os.fspath(directory)}' already holds {', '.join(there)}; "
                              f"refusing to overwrite them (overwrite=True; on the command line --force)")


def write_middlebury(s: SynthScene, directory: str | os.PathLike, right_gt: bool = False,
                     overwrite: bool = False) -> list[str]:
    """Writes a scene in the Middlebury 2014 layout: im0.png, im1.png,
    disp0GT.pfm, mask0nocc.png (255 visible, 128 occluded), calib.txt; with
    right_gt also disp1GT.pfm and mask1nocc.png. Returns the paths written.

    The directory is created if missing. If any of those files is there
    already (a real scene, say), FileExistsError names them and nothing is
    written, unless ``overwrite=True``."""
    from .io import write_calib, write_image, write_pfm

    right_gt = _bool_arg("write_middlebury: right_gt", right_gt)
    overwrite = _bool_arg("write_middlebury: overwrite", overwrite)
    if not overwrite:
        _refuse_existing(directory, right_gt)
    os.makedirs(directory, exist_ok=True)
    p = {name: os.path.join(os.fspath(directory), name) for name in MIDDLEBURY_FILES}
    write_image(p["im0.png"], s.left)
    write_image(p["im1.png"], s.right)
    write_pfm(p["disp0GT.pfm"], s.gt)
    write_image(p["mask0nocc.png"], s.nonocc)
    write_calib(p["calib.txt"], s.calib)
    written = [p[name] for name in MIDDLEBURY_FILES]
    if right_gt:
        extra = {name: os.path.join(os.fspath(directory), name) for name in RIGHT_GT_FILES}
        write_pfm(extra["disp1GT.pfm"], s.gt_right)
        write_image(extra["mask1nocc.png"], np.where(s.mask_right, 255, 128).astype(np.uint8))
        written += list(extra.values())
    return written
