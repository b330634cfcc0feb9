"""segstereo.viz.colorize_disparity."""

from __future__ import annotations

import numpy as np
import pytest

from segstereo.viz import colorize_disparity


def test_fixed_range_invalid_black_and_clipping():
    d = np.array([[0, 10, 20, np.inf], [-5, 25, np.nan, 15]], np.float32)
    rgb = colorize_disparity(d, 0, 20)
    assert rgb.shape == (2, 4, 3) and rgb.dtype == np.uint8
    assert (rgb[0, 3] == 0).all() and (rgb[1, 2] == 0).all()  # invalid -> black
    assert np.array_equal(rgb[1, 0], rgb[0, 0])                # clipped to vmin
    assert np.array_equal(rgb[1, 1], rgb[0, 2])                # clipped to vmax
    assert not np.array_equal(rgb[0, 0], rgb[0, 2])
    # The range is fixed, not taken from the data: another map with the same value gets the same colour.
    assert np.array_equal(colorize_disparity(np.full((1, 1), 10, np.float32), 0, 20)[0, 0], rgb[0, 1])
    assert not np.array_equal(colorize_disparity(np.full((1, 1), 10, np.float32), 0, 40)[0, 0], rgb[0, 1])


def test_errors():
    with pytest.raises(ValueError, match="vmin < vmax"):
        colorize_disparity(np.zeros((2, 2), np.float32), 5, 5)
    with pytest.raises(TypeError):
        colorize_disparity(np.zeros((2, 2, 3), np.float32), 0, 1)
    with pytest.raises(TypeError):
        colorize_disparity(np.zeros((2, 2), np.uint8), 0, 1)
    with pytest.raises(ValueError, match="colormap"):
        colorize_disparity(np.zeros((2, 2), np.float32), 0, 1, cmap="no-such-map")
