"""File I/O: PFM, KITTI disparity PNG, images, calibration (wrappers of the C++ core).

Every reader raises ``FileNotFoundError`` for a missing file and ``ValueError``
naming the file and the problem for malformed contents. Paths may be ``str`` or
``os.PathLike``. Disparity maps are float32 with ``+inf`` for unknown/invalid.
"""

from __future__ import annotations

import os
from typing import Any, Dict

import numpy as np

from . import _core

__all__ = [
    "read_pfm",
    "write_pfm",
    "read_kitti_disparity",
    "write_kitti_disparity",
    "read_image",
    "write_image",
    "read_calib",
    "write_calib",
    "read_kitti_calib",
    "disparity_to_depth",
]



def read_pfm(path: "str | os.PathLike[str]") -> np.ndarray:
    """Read a PFM file: ``Pf`` -> float32 (H, W), ``PF`` -> float32 (H, W, 3).

    Row 0 is the top row (PFM stores rows bottom to top); both byte orders are
    read; +inf and NaN are kept bit for bit.
    """
    return _core.read_pfm(path)


def write_pfm(path: "str | os.PathLike[str]", array: np.ndarray) -> None:
    """Write a float32 (H, W) or (H, W, 3) array as PFM (little-endian, scale -1, rows bottom to top).

    Any memory layout is accepted (flipped or sliced views too).
    """
    _core.write_pfm(path, array)


def read_kitti_disparity(path: "str | os.PathLike[str]") -> np.ndarray:
    """Read a KITTI 16-bit disparity PNG: float32 ``value / 256``, value 0 -> +inf."""
    return _core.read_kitti_disparity(path)


def write_kitti_disparity(path: "str | os.PathLike[str]", disparity: np.ndarray) -> None:
    """Write float32 (H, W) disparity as a KITTI PNG (uint16 ``round(d * 256)``).

    +inf -> 0 (invalid). A finite d so small that it would round to 0
    (0 <= d < 1/512) is written as 1 (= 1/256 px) so it stays valid.
    Raises ValueError for negative values, NaN, -inf, or d >= 65535.5/256.
    """
    _core.write_kitti_disparity(path, disparity)


def read_image(path: "str | os.PathLike[str]", mode: str = "unchanged") -> np.ndarray:
    """Read an image as stored: uint8 or uint16, (H, W) grey or (H, W, 3) RGB.

    ``mode``: ``"unchanged"`` (as stored; alpha dropped; palette images give
    their palette colours as RGB), ``"grey"`` (1 channel; use it for masks:
    a black/white palette PNG reads as 0/255) or ``"colour"`` (3 channels RGB).
    """
    return _core.read_image(path, mode)


def write_image(path: "str | os.PathLike[str]", array: np.ndarray) -> None:
    """Write uint8/uint16 (H, W) grey or (H, W, 3|4) RGB(A) as .png, .ppm (RGB) or .pgm (grey).

    A bool array is written as a uint8 mask (True -> 255, False -> 0).
    """
    if isinstance(array, np.ndarray) and array.dtype == np.bool_:
        array = np.where(array, np.uint8(255), np.uint8(0))
    _core.write_image(path, array)


def read_calib(path: "str | os.PathLike[str]") -> Dict[str, Any]:
    """Read a Middlebury calib.txt into a dict.

    Keys: ``cam0``, ``cam1`` (3x3 float64 arrays), ``doffs`` [px],
    ``baseline`` [mm], ``width``, ``height``, ``ndisp`` (int); when present
    ``isint`` (int), ``vmin``, ``vmax``, ``dyavg``, ``dymax`` (float); any other
    key with its value as a string. Raises ValueError naming the file and key
    for a missing required key, an unparseable number or a malformed matrix.
    """
    return _core.read_calib(path)


def write_calib(path: "str | os.PathLike[str]", calib: Dict[str, Any]) -> None:
    """Write a dict shaped like :func:`read_calib`'s result as a Middlebury calib.txt.

    cam0/cam1 may be any 3x3 array-like; optional keys set to None are left out;
    unknown keys are written as ``key=str(value)``.
    """
    _core.write_calib(path, dict(calib))


def read_kitti_calib(path: "str | os.PathLike[str]") -> Dict[str, Any]:
    """Read a KITTI calib.txt (``P0: ...`` lines, 12 numbers each).

    Returns ``P0``..``P3`` (3x4 float64, those present; P0 and P1 required),
    ``focal`` [px] and ``cx``, ``cy`` of P0, ``baseline`` [m] between cameras 0
    and 1, and ``baseline_23`` [m] when P2 and P3 are present.
    """
    return _core.read_kitti_calib(path)


def disparity_to_depth(disparity: np.ndarray, baseline: float, focal: float, doffs: float = 0.0) -> np.ndarray:
    """Depth Z = baseline * focal / (d + doffs) in the baseline's unit (float32).

    +inf where d is invalid (non-finite) or d + doffs <= 0.
    """
    return _core.disparity_to_depth(disparity, float(baseline), float(focal), float(doffs))
