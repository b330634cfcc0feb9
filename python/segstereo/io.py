"""File I/O: PFM, KITTI disparity PNG, images, calibration (wrappers of the C++ core).

Every reader raises ``FileNotFoundError`` for a missing file and ``ValueError``
naming the file and the problem for malformed contents. Paths may be ``str`` or
``os.PathLike``. Disparity maps are float32 with ``+inf`` for unknown/invalid.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from typing import Any, Dict

import numpy as np

from . import _core
from ._args import _real_arg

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


# --------------------------------------------------------------------------- JSON files


def _json_safe(x: Any) -> Any:
    """``x`` with non-finite floats as None (strict JSON has no NaN or Infinity),
    numpy scalars and arrays as Python numbers and lists, tuples as lists."""
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_safe(v) for v in x]
    if isinstance(x, np.ndarray):
        return _json_safe(x.tolist())
    if isinstance(x, np.bool_):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, (float, np.floating)):
        x = float(x)
        return x if math.isfinite(x) else None
    return x


def _write_text_atomic(path: "str | os.PathLike[str]", text: str) -> None:
    """Write ``text`` to a temporary file beside ``path`` and rename it over
    ``path``: a failure leaves the old file as it was (the temporary removed)."""
    path = os.path.realpath(os.fspath(path))  # through a symbolic link, as open(path, "w") would write
    directory = os.path.dirname(path)
    fd, tmp = tempfile.mkstemp(dir=directory, prefix="." + os.path.basename(path) + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        try:  # keep the old file's mode, else what open() would have given (mkstemp makes 0600)
            mode = os.stat(path).st_mode & 0o7777
        except FileNotFoundError:
            mode = 0o666 & ~_umask()
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def _umask() -> int:
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _write_json_atomic(path: "str | os.PathLike[str]", obj: Any, indent: int = 2) -> None:
    """``obj`` as strict JSON (non-finite floats as null), written atomically."""
    # Serialised in full before the file is touched: an unserialisable value fails here.
    _write_text_atomic(path, json.dumps(_json_safe(obj), indent=indent, allow_nan=False) + "\n")


def _check_writable_file(what: str, path: "str | os.PathLike[str]") -> None:
    """Fail now (before long work) if ``path`` cannot be written: its directory
    is missing or not writable, or ``path`` is a directory."""
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    if os.path.isdir(path):
        raise IsADirectoryError(f"{what}: '{path}' is a directory")
    if not os.path.isdir(directory):
        raise FileNotFoundError(f"{what}: the directory of '{path}' ('{directory}') does not exist")
    try:  # what the atomic write will do: a file in that directory
        with tempfile.TemporaryFile(dir=directory):
            pass
    except OSError as e:
        raise PermissionError(f"{what}: cannot write into '{directory}': {e.strerror or e}") from None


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
    # Types here; the values (finite, > 0) are checked by the C++ side.
    return _core.disparity_to_depth(disparity, _real_arg("disparity_to_depth: baseline", baseline, finite=False),
                                    _real_arg("disparity_to_depth: focal", focal, finite=False),
                                    _real_arg("disparity_to_depth: doffs", doffs, finite=False))
