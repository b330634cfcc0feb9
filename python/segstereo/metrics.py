"""Disparity metrics (Middlebury v3 and KITTI); exact definitions in docs/METRICS.md."""

from __future__ import annotations

from typing import Optional

import numpy as np

from . import _core
from ._args import _bool_arg, _real_arg

__all__ = ["evaluate", "EvalResult", "METRIC_KEYS", "metric_label", "downsample_disparity"]

EvalResult = _core.EvalResult

#: Keys of ``EvalResult.as_dict()`` (also its attribute names), in table order.
METRIC_KEYS = tuple(EvalResult.keys())


def metric_label(key: str) -> str:
    """The Middlebury/KITTI column label of a metric key (``"bad2_0"`` -> ``"bad2.0"``, ``"a90"`` -> ``"A90"``)."""
    return EvalResult.label(key)


def evaluate(
    disp: np.ndarray,
    gt: np.ndarray,
    mask: Optional[np.ndarray] = None,
    *,
    scale: float = 1.0,
    full_resolution_units: bool = False,
) -> EvalResult:
    """Score a float32 (H, W) disparity against float32 ground truth (+inf = unknown).

    Evaluated pixels: finite ``gt``, and inside ``mask`` when given (uint8: 255 =
    evaluate, as in Middlebury's mask0nocc.png; or bool: True = evaluate).
    numpy masked arrays raise TypeError (give their mask as ``mask``). A
    non-finite prediction is invalid and counts as bad for every bad-t and D1.

    ``scale`` is the result's resolution relative to full resolution (0.25 for
    quarter size); with ``full_resolution_units=True`` every absolute error is
    multiplied by ``1/scale`` before thresholding and before avgerr/rms/A50..A99
    (Middlebury's web-table units). Without it ``scale`` has no effect.

    The result has attributes and ``as_dict()`` keys ``bad0_5 bad1_0 bad2_0
    bad4_0 invalid density avgerr rms a50 a90 a95 a99 d1 n n_valid``;
    ``result["bad2.0"]`` style labels work too.
    """
    # Python-side checks of what the binding would take silently: a masked array's
    # mask, full_resolution_units="no" as True, a scale given as text.
    _reject_masked_arrays("evaluate", disp=disp, gt=gt, mask=mask)
    return _core.evaluate(disp, gt, mask, scale=_real_arg("evaluate: scale", scale, finite=False),
                          full_resolution_units=_bool_arg("evaluate: full_resolution_units", full_resolution_units))


# How to say with plain arrays what a masked array's mask means, per argument.
_MASKED_HINTS = {
    "disp": "mark invalid pixels +inf: disp.filled(np.inf)",
    "gt": "give gt.filled(np.inf) and the pixels to evaluate as mask=~np.ma.getmaskarray(gt)",
    "mask": "give a plain bool mask (True = evaluate), e.g. mask.filled(False)",
}


def _reject_masked_arrays(func: str, **arrays) -> None:
    """TypeError for numpy masked arrays: the binding reads their data and would
    ignore their mask, so the masked pixels would silently be evaluated."""
    for name, value in arrays.items():
        if isinstance(value, np.ma.MaskedArray):
            raise TypeError(f"{func}: {name} is a numpy masked array, whose mask would be ignored; pass the mask "
                            f"explicitly: {_MASKED_HINTS.get(name, 'a plain array')}")


def downsample_disparity(disp: np.ndarray, factor: int = 2) -> np.ndarray:
    """Block-downsample a disparity map by an integer factor, keeping its pixel units.

    The output is (H // factor, W // factor) (a trailing partial row/column is
    dropped). Each output pixel is the mean (in float64, then cast to float32)
    of the finite values of its factor x factor block when at least half of the
    block (ceil(factor^2 / 2) values; 2 of 4 for factor 2) is finite, else +inf.
    Disparities are *not* rescaled: multiply by ``1 / factor`` to express them
    in the smaller image's pixels.
    """
    if not isinstance(disp, np.ndarray):
        raise TypeError(f"downsample_disparity: expected a numpy array, got {type(disp).__name__}")
    _reject_masked_arrays("downsample_disparity", disp=disp)
    if disp.ndim != 2:
        raise TypeError(f"downsample_disparity: expected a 2-D (H, W) array, got shape {disp.shape}")
    if disp.dtype.kind == "f" and disp.dtype.itemsize == 4 and not disp.dtype.isnative:
        raise TypeError(f"downsample_disparity: float32 of non-native byte order ({disp.dtype.str}) is not "
                        f"supported; convert it with disp.astype(np.float32)")
    if disp.dtype != np.float32:
        raise TypeError(f"downsample_disparity: dtype {disp.dtype} is not supported; allowed: float32")
    if isinstance(factor, bool) or not isinstance(factor, (int, np.integer)) or factor < 1:
        raise ValueError(f"downsample_disparity: factor must be an integer >= 1, got {factor!r}")
    factor = int(factor)
    h, w = disp.shape[0] // factor, disp.shape[1] // factor
    if h == 0 or w == 0:
        raise ValueError(f"downsample_disparity: a {disp.shape} map is smaller than one {factor}x{factor} block")
    blocks = disp[: h * factor, : w * factor].astype(np.float64).reshape(h, factor, w, factor)
    finite = np.isfinite(blocks)
    count = finite.sum(axis=(1, 3))
    total = np.where(finite, blocks, 0.0).sum(axis=(1, 3))
    need = (factor * factor + 1) // 2
    out = np.full((h, w), np.inf, dtype=np.float64)
    ok = count >= need
    out[ok] = total[ok] / count[ok]
    return out.astype(np.float32)
