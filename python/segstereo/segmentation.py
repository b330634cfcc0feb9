"""Line-wise segmentation (stage 1): ``segment``, ``segment_overlay``, ``LineSegmenter``.

The C++ segmenter (``segstereo/include/segstereo/segmenter.hpp``) does the
work; this module turns its descriptor table into a :class:`Segmentation`
with numpy arrays and adds pictures. The rules are in ``docs/SEGMENTER.md``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core
from ._args import _bool_arg, _int_arg

__all__ = ["Segmentation", "LineSegmenter", "segment", "segment_overlay", "segmenter_options"]


_BOOL_FIELDS = ("colour", "absorb_transitions", "neighbours", "keep_spans", "second_moments")


def segmenter_options(**options: Any) -> "_core.SegmenterOptions":
    """A ``SegmenterOptions`` with the given fields set by name.

    Unknown names and values of the wrong type raise TypeError; values out of
    range raise ValueError (naming the field).
    """
    opt = _core.SegmenterOptions()
    known = _core.SegmenterOptions.fields
    for name, value in options.items():
        if name not in known:
            raise TypeError(f"unknown segmenter option {name!r}; known options: {', '.join(known)}")
        if name in _BOOL_FIELDS:
            if not isinstance(value, (bool, np.bool_)):
                raise TypeError(f"segmenter option {name!r} must be a bool, got {type(value).__name__}")
            value = bool(value)
        else:
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
                raise TypeError(f"segmenter option {name!r} must be an int, got {type(value).__name__}")
            value = int(value)
            limit = 2**63 if name == "min_segment_area" else 2**31
            if not -limit <= value < limit:
                raise ValueError(f"SegmenterOptions.{name} {value} is out of range")
        setattr(opt, name, value)
    opt.check()
    return opt


class Segmentation:
    """Segments of one image: the descriptor table as numpy arrays.

    Per segment (index i == id): ``y0, y1, x_min, x_max`` (inclusive), ``area``,
    ``sum``/``sum_sq`` (N x C int64, after smoothing, input units), ``mean`` and
    ``var`` (N x C float64), ``cx, cy`` (centroid), ``run_count``, ``small``,
    ``sample_stride``. Edge samples in CSR form: segment i's samples are
    ``edge_offsets[i]:edge_offsets[i+1]`` of ``edge_y, edge_x_left,
    edge_x_right, edge_left, edge_right``. ``earlier_neighbours`` likewise with
    ``neighbour_offsets`` (each adjacency reported once, by the later id);
    :meth:`adjacency` gives the symmetric pairs. ``labels`` is the int32
    label image (H x W) when it was asked for. With ``second_moments=False``
    ``sum_sq`` is 0 and ``var`` NaN.
    """

    def __init__(self, table: dict, labels: np.ndarray | None, width: int, height: int, channels: int,
                 stats: dict, second_moments: bool = True):
        self.width = width
        self.height = height
        self.channels = channels
        self.labels = labels
        self.stats = stats
        for key, value in table.items():
            setattr(self, key, value)
        area = self.area.astype(np.float64)
        safe = np.maximum(area, 1.0)
        self.mean = self.sum / safe[:, None]
        self.var = self.sum_sq / safe[:, None] - self.mean**2 if second_moments else np.full_like(self.mean, np.nan)
        self.cx = self.sum_x / safe
        self.cy = self.sum_y / safe

    def __len__(self) -> int:
        return int(self.id.shape[0])

    def __repr__(self) -> str:
        return f"Segmentation({len(self)} segments, {self.width}x{self.height}, {self.channels} channel(s))"

    def neighbours_of(self, i: int) -> np.ndarray:
        """Ids of the segments adjacent to segment i that closed before it."""
        return self.earlier_neighbours[self.neighbour_offsets[i]:self.neighbour_offsets[i + 1]]

    def edges_of(self, i: int) -> dict:
        """Segment i's boundary samples as a dict of arrays (y, x_left, x_right, left, right)."""
        a, b = self.edge_offsets[i], self.edge_offsets[i + 1]
        return {"y": self.edge_y[a:b], "x_left": self.edge_x_left[a:b], "x_right": self.edge_x_right[a:b],
                "left": self.edge_left[a:b], "right": self.edge_right[a:b]}

    def adjacency(self) -> np.ndarray:
        """All adjacent pairs (a, b) with a < b, as an (E, 2) int32 array sorted by (a, b)."""
        later = np.repeat(self.id, np.diff(self.neighbour_offsets))
        pairs = np.stack([self.earlier_neighbours, later], axis=1).astype(np.int32)
        if len(pairs):
            pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
        return pairs.reshape(-1, 2)


def _from_core(out: dict, second_moments: bool = True) -> Segmentation:
    return Segmentation(out["table"], out.get("labels"), out["width"], out["height"], out["channels"],
                        out["stats"], second_moments)


def segment(image: np.ndarray, *, labels: bool = True, **options: Any) -> Segmentation:
    """Segments an image line by line.

    ``image``: numpy uint8/uint16, (H, W) or (H, W, C) with C in {1, 3, 4}
    (RGB order, alpha dropped); any strides. A float image (values in [0, 1])
    is segmented as its uint16 copy round(v * 65535), so means are on that scale. ``options``: fields of
    ``SegmenterOptions`` by name (``colour``, ``smoothing``, ``run_threshold``,
    ``step_threshold``, ``link_threshold``, ``connectivity``, ``edge_samples``,
    ``absorb_transitions``, ``min_segment_area``, ``neighbours``, ``keep_spans``,
    ``second_moments``, ``input_max``). ``labels``: also
    return the int32 label image. The GIL is released while segmenting.
    """
    labels = _bool_arg("segment: labels", labels)
    opt = segmenter_options(**options)
    return _from_core(_core.segment_image(image, opt, labels), opt.second_moments)


class LineSegmenter:
    """The streaming segmenter: ``push_row`` rows in order, ``finish()``, then ``take()``.

    Segments are emitted (and can be taken) as soon as they close; ``take()``
    returns those not taken yet as a :class:`Segmentation` without labels.
    """

    def __init__(self, width: int, channels: int = 1, dtype: Any = np.uint8, height: int = 0, **options: Any):
        # Integers only (int(5.7) would quietly give 5); the values are checked by the C++ side.
        width = _int_arg("LineSegmenter: width", width, minimum=None)
        channels = _int_arg("LineSegmenter: channels", channels, minimum=None)
        height = _int_arg("LineSegmenter: height", height, minimum=None)
        self._opt = segmenter_options(**options)
        self._seg = _core.LineSegmenter(width, channels, str(np.dtype(dtype)), self._opt, height)
        self.width = width

    def push_row(self, row: np.ndarray) -> None:
        """One row: (W,) or (W, C)."""
        row = np.asarray(row)
        self._seg.push_rows(row[None])

    def push_rows(self, rows: np.ndarray) -> None:
        """Several rows: (N, W) or (N, W, C)."""
        self._seg.push_rows(rows)

    def finish(self) -> None:
        self._seg.finish()

    def reset(self) -> None:
        self._seg.reset()

    def take(self) -> Segmentation:
        table = self._seg.take()
        return Segmentation(table, None, self.width, self._seg.rows_pushed, self._seg.segment_channels,
                            self._seg.stats, self._opt.second_moments)

    @property
    def rows_pushed(self) -> int:
        return self._seg.rows_pushed

    @property
    def delay(self) -> int:
        return self._seg.delay

    @property
    def stats(self) -> dict:
        return self._seg.stats


def _random_colours(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.integers(40, 256, size=(n, 3), dtype=np.uint8)


def segment_overlay(image: np.ndarray, seg: Segmentation, mode: str = "mean", boundaries: bool = True,
                    boundary_colour: tuple[int, int, int] = (255, 0, 0)) -> np.ndarray:
    """An RGB uint8 picture of the segments, for docs and reports.

    ``mode``: ``"mean"`` paints each segment in its mean colour (grey for a grey
    segmentation), ``"random"`` in a random colour, ``"image"`` keeps the image
    (useful with ``boundaries``). ``boundaries``: draw pixels whose right or
    lower neighbour belongs to another segment in ``boundary_colour``. Needs
    ``seg.labels`` (``segment(..., labels=True)``).
    """
    if seg.labels is None:
        raise ValueError("segment_overlay needs the label image: call segment(image, labels=True)")
    labels = seg.labels
    image = np.asarray(image)
    if image.shape[:2] != labels.shape:
        raise ValueError(f"image shape {image.shape[:2]} does not match the labels {labels.shape}")
    if mode == "mean":
        scale = 255.0 / (65535.0 if image.dtype == np.uint16 else 255.0)
        mean = np.clip(seg.mean * scale + 0.5, 0, 255).astype(np.uint8)
        if mean.shape[1] == 1:
            mean = np.repeat(mean, 3, axis=1)
        out = mean[labels]
    elif mode == "random":
        out = _random_colours(len(seg))[labels]
    elif mode == "image":
        img = image if image.ndim == 3 else image[:, :, None]
        img = img[:, :, :3] if img.shape[2] >= 3 else np.repeat(img[:, :, :1], 3, axis=2)
        if img.dtype == np.uint16:
            img = (img >> 8).astype(np.uint8)
        out = np.ascontiguousarray(img, dtype=np.uint8)
    else:
        raise ValueError(f"segment_overlay: mode must be 'mean', 'random' or 'image', got {mode!r}")
    if boundaries:
        edge = np.zeros(labels.shape, dtype=bool)
        edge[:, :-1] |= labels[:, :-1] != labels[:, 1:]
        edge[:-1, :] |= labels[:-1, :] != labels[1:, :]
        out = out.copy()
        out[edge] = np.asarray(boundary_colour, dtype=np.uint8)
    return np.ascontiguousarray(out)
