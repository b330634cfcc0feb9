"""segstereo: segment-based stereo matching for high-resolution, low-latency depth.

Conventions (see README): disparity is float32 with the left image as the
reference (x_right = x_left - d); invalid is +inf. Images are numpy arrays
(H, W) or (H, W, C), uint8 or uint16, C in {1, 3, 4}, RGB channel order.
"""

from . import _core  # noqa: F401  (fails loudly if the extension is missing)
from .segmentation import LineSegmenter, Segmentation, segment, segment_overlay, segmenter_options  # noqa: F401

__version__ = "0.1.0"
