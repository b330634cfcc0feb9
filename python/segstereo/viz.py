"""Pictures of disparity maps."""

from __future__ import annotations

import numpy as np

from ._args import _real_arg

__all__ = ["colorize_disparity", "to_rgb8", "to_grey8", "error_map", "label_colours", "label_overlay",
           "picture_factor", "shrink_picture", "ERROR_COLOURS"]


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
    vmin = _real_arg("colorize_disparity: vmin", vmin, finite=False)
    vmax = _real_arg("colorize_disparity: vmax", vmax, finite=False)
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


# --------------------------------------------------------------------------- report pictures

#: Colours of :func:`error_map` (RGB).
ERROR_COLOURS = {
    "bad": (230, 25, 25),       # valid prediction, error above the threshold
    "invalid": (40, 90, 255),   # no prediction (+inf) where the pixel is evaluated
}


def to_rgb8(image: np.ndarray) -> np.ndarray:
    """An input image (uint8/uint16, grey or RGB(A)) as RGB uint8 for a picture.

    uint16 is scaled by 255 / max (one factor for the whole image), so 12-bit
    data in 16-bit containers is not nearly black.
    """
    if not isinstance(image, np.ndarray) or image.ndim not in (2, 3):
        raise TypeError("to_rgb8: expected an (H, W) or (H, W, C) numpy array")
    if image.dtype == np.uint16:
        top = int(image.max()) or 1
        image = np.clip(np.rint(image.astype(np.float64) * (255.0 / top)), 0, 255).astype(np.uint8)
    elif image.dtype != np.uint8:
        raise TypeError(f"to_rgb8: dtype {image.dtype} is not supported; allowed: uint8, uint16")
    if image.ndim == 2:
        return np.repeat(image[:, :, None], 3, axis=2)
    if image.shape[2] == 1:
        return np.repeat(image, 3, axis=2)
    if image.shape[2] in (3, 4):
        return np.ascontiguousarray(image[:, :, :3])
    raise TypeError(f"to_rgb8: {image.shape[2]} channels is not supported; allowed: 1, 3 or 4")


def to_grey8(image: np.ndarray) -> np.ndarray:
    """Luma (Rec. 601) of :func:`to_rgb8`'s picture, uint8 (H, W)."""
    rgb = to_rgb8(image).astype(np.float32)
    return np.clip(np.rint(rgb @ np.array([0.299, 0.587, 0.114], np.float32)), 0, 255).astype(np.uint8)


def error_map(disp: np.ndarray, gt: np.ndarray, mask: "np.ndarray | None", base: np.ndarray,
              threshold: float = 2.0, error_scale: float = 1.0) -> np.ndarray:
    """RGB uint8 picture of where a disparity map is wrong.

    Evaluated pixels (finite ``gt``, inside the bool ``mask`` when given, as in
    docs/METRICS.md): a valid prediction whose error ``|disp - gt| *
    error_scale`` exceeds ``threshold`` is red, an invalid (non-finite)
    prediction blue (``ERROR_COLOURS``), a good one light grey with the
    picture ``base`` (uint8 (H, W) grey) showing through. Pixels that are not
    evaluated are dark grey (``base`` dimmed), so they are told apart from
    both. ``error_scale`` is 1/scale for full-resolution units.
    """
    for name, a in (("disp", disp), ("gt", gt), ("base", base)):
        if not isinstance(a, np.ndarray) or a.ndim != 2:
            raise TypeError(f"error_map: {name} must be a 2-D (H, W) array")
    if disp.shape != gt.shape or base.shape != gt.shape or (mask is not None and mask.shape != gt.shape):
        raise ValueError(f"error_map: sizes differ: disp {disp.shape}, gt {gt.shape}, base {base.shape}"
                         + (f", mask {mask.shape}" if mask is not None else ""))
    if not (np.isfinite(threshold) and threshold >= 0):
        raise ValueError(f"error_map: threshold must be a finite number >= 0, got {threshold}")
    evaluated = np.isfinite(gt)
    if mask is not None:
        evaluated &= mask.astype(bool)
    valid = np.isfinite(disp)
    with np.errstate(invalid="ignore"):
        err = np.abs(disp.astype(np.float64) - gt.astype(np.float64)) * float(error_scale)
    bad = evaluated & valid & (err > threshold)
    invalid = evaluated & ~valid
    g = base.astype(np.uint16)
    good_grey = (150 + (g * 105) // 255).astype(np.uint8)  # 150..255: light, texture visible
    dim_grey = ((g * 80) // 255).astype(np.uint8)          # 0..80: clearly "not counted"
    out = np.repeat(np.where(evaluated, good_grey, dim_grey)[:, :, None], 3, axis=2)
    out[bad] = ERROR_COLOURS["bad"]
    out[invalid] = ERROR_COLOURS["invalid"]
    return out


def label_colours(labels: np.ndarray) -> np.ndarray:
    """A fixed pseudo-random RGB uint8 colour per label value (the same label -> the same colour, any image)."""
    h = labels.astype(np.uint32) * np.uint32(2654435761)  # Knuth's multiplicative hash spreads neighbours apart
    h ^= h >> np.uint32(15)
    rgb = np.stack([(h >> np.uint32(s)) & np.uint32(255) for s in (0, 8, 16)], axis=-1).astype(np.uint8)
    return (rgb // 2 + 100).astype(np.uint8)  # mid-bright colours: boundaries (black) stay visible


def label_overlay(image: np.ndarray, labels: np.ndarray, alpha: float = 0.55) -> np.ndarray:
    """RGB uint8 picture of segment labels over ``image``: a colour per label, boundaries in black.

    ``labels``: integer (H, W); negative labels (unassigned pixels) are not
    tinted. A boundary pixel is one whose label differs from its right or
    lower neighbour.
    """
    if not isinstance(labels, np.ndarray) or labels.ndim != 2 or not np.issubdtype(labels.dtype, np.integer):
        raise TypeError("label_overlay: labels must be an integer (H, W) array")
    rgb = to_rgb8(image)
    if rgb.shape[:2] != labels.shape:
        raise ValueError(f"label_overlay: labels {labels.shape} and image {rgb.shape[:2]} differ in size")
    if not 0.0 <= alpha <= 1.0:
        raise ValueError(f"label_overlay: alpha must be in [0, 1], got {alpha}")
    tint = label_colours(labels).astype(np.float32)
    out = rgb.astype(np.float32)
    assigned = labels >= 0
    out[assigned] = (1.0 - alpha) * out[assigned] + alpha * tint[assigned]
    edge = np.zeros(labels.shape, bool)
    edge[:, :-1] |= labels[:, :-1] != labels[:, 1:]
    edge[:-1, :] |= labels[:-1, :] != labels[1:, :]
    out[edge] = 0.0
    return np.clip(np.rint(out), 0, 255).astype(np.uint8)


def picture_factor(width: int, height: int, max_pixels: int) -> int:
    """The integer downscale factor f >= 1 that brings a picture to at most ``max_pixels`` (f = ceil(sqrt(wh/max)))."""
    if max_pixels < 1:
        raise ValueError(f"picture_factor: max_pixels must be >= 1, got {max_pixels}")
    f = max(1, int(np.ceil(np.sqrt(width * height / float(max_pixels)))))
    while (width // f) * (height // f) > max_pixels:  # guard against sqrt rounding
        f += 1
    return f


def shrink_picture(picture: np.ndarray, factor: int) -> np.ndarray:
    """Mean of each factor x factor block (uint8, (H, W) or (H, W, C)); output (H // f, W // f[, C]).

    Plain numpy (no OpenCV thread pool): pictures are made inside forked
    worker processes.
    """
    if factor == 1:
        return picture
    h, w = picture.shape[0] // factor, picture.shape[1] // factor
    if h == 0 or w == 0:
        raise ValueError(f"shrink_picture: a {picture.shape[:2]} picture is smaller than one {factor}x{factor} block")
    p = picture[: h * factor, : w * factor].astype(np.uint32)
    p = p.reshape(h, factor, w, factor, *picture.shape[2:]).sum(axis=(1, 3))
    return ((p + factor * factor // 2) // (factor * factor)).astype(np.uint8)
