"""Pictures of disparity maps."""

from __future__ import annotations

import numpy as np

__all__ = ["colorize_disparity"]


def colorize_disparity(disp: np.ndarray, vmin: float, vmax: float, cmap: str = "turbo") -> np.ndarray:
    """RGB uint8 (H, W, 3) picture of a disparity map over the fixed range [vmin, vmax].

    Values are clipped to the range and mapped linearly onto 256 colours of the
    matplotlib colormap ``cmap`` (vmin -> first colour, vmax -> last); invalid
    (non-finite) pixels are black. A fixed range (e.g. calib.txt's vmin/vmax)
    makes pictures of different methods comparable.
    """
    if not isinstance(disp, np.ndarray) or disp.ndim != 2:
        raise TypeError("colorize_disparity: expected a 2-D (H, W) numpy array, got "
                        + (f"shape {disp.shape}" if isinstance(disp, np.ndarray) else type(disp).__name__))
    if not np.issubdtype(disp.dtype, np.floating):
        raise TypeError(f"colorize_disparity: dtype {disp.dtype} is not supported; allowed: float32 or float64")
    vmin, vmax = float(vmin), float(vmax)
    if not (np.isfinite(vmin) and np.isfinite(vmax) and vmax > vmin):
        raise ValueError(f"colorize_disparity: need finite vmin < vmax, got vmin={vmin}, vmax={vmax}")
    import matplotlib  # imported here: importing segstereo should not pull in matplotlib

    try:
        colormap = matplotlib.colormaps[cmap]
    except KeyError:
        raise ValueError(f"colorize_disparity: unknown colormap {cmap!r}") from None
    lut = (np.asarray(colormap(np.linspace(0.0, 1.0, 256)))[:, :3] * 255.0 + 0.5).astype(np.uint8)
    valid = np.isfinite(disp)
    t = np.clip((np.where(valid, disp, vmin).astype(np.float64) - vmin) / (vmax - vmin), 0.0, 1.0)
    out = lut[np.rint(t * 255.0).astype(np.intp)]
    out[~valid] = 0
    return out
