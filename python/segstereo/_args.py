"""Argument checks shared by the package's Python wrappers (private).

int(x) / float(x) / bool(x) on user input would truncate 40.9, take "no" as
True, or fail without naming the argument; these take numpy scalars, refuse
bools where a number is meant, and name the argument in TypeError / ValueError.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np


def _int_arg(what: str, value: Any, minimum: "int | None" = 1, maximum: "int | None" = 2**31 - 1) -> int:
    """``value`` as an int (int or numpy integer, not bool) in [minimum, maximum]
    (None: no bound); TypeError / ValueError naming ``what`` (e.g. "resize_scene: width")."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{what} must be an integer, got {type(value).__name__} {value!r}")
    value = int(value)
    if minimum is not None and value < minimum:
        raise ValueError(f"{what} must be at least {minimum}, got {value}")
    if maximum is not None and value > maximum:
        raise ValueError(f"{what} must be at most {maximum}, got {value}")
    return value


def _real_arg(what: str, value: Any, finite: bool = True) -> float:
    """``value`` as a float (any real number, numpy scalars included, not bool);
    TypeError for other types, ValueError when ``finite`` and it is not finite."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{what} must be a real number, got {type(value).__name__} {value!r}")
    try:
        out = float(value)
    except OverflowError:
        out = math.inf if value > 0 else -math.inf
    if finite and not math.isfinite(out):
        raise ValueError(f"{what} must be finite, got {value!r}")
    return out


def _bool_arg(what: str, value: Any) -> bool:
    """``value`` as a bool (bool or numpy bool); TypeError otherwise ("no" is not False)."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{what} must be a bool (True or False), got {type(value).__name__} {value!r}")
    return bool(value)
