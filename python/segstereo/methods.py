"""Stereo methods by name: ``name -> callable(scene, **options)``.

The CLI (``segstereo eval --method NAME``), the reports and the benchmarks look
methods up here, so a new matcher plugs in with one ``register_method`` call::

    from segstereo.methods import register_method
    register_method("mine", lambda scene: my_match(scene.left, scene.right, scene.ndisp))

A method returns either

- a float32 (H, W) disparity array (+inf invalid), or
- a richer result: a :class:`MethodResult`, a dict with the key ``"disparity"``
  and optionally ``"timings"``, ``"labels"``, ``"stats"``, or any object with a
  ``disparity`` attribute and optionally those attributes (e.g. the result of
  ``segstereo.match``). ``timings``: stage name -> milliseconds (reported per
  stage in the tables); ``labels``: integer (H, W) segment labels of the left
  view (drawn as the segment overlay figure); ``stats``: a dict of numbers or
  strings (kept in results.json).

:func:`run_method` calls a method and normalises what it returns into a
:class:`MethodResult`. A method may declare its options (name -> default) when
it is registered; :func:`run_method` then rejects options it did not declare
and converts option strings from the command line to the default's type. By
convention a method that can use several threads declares a ``threads``
option; ``segstereo eval`` passes ``threads=1`` to it unless told otherwise
(it runs scenes in parallel processes instead).

``--method both`` means ``segstereo`` and ``sgbm``; ``--method a,b`` lists several.
"""

from __future__ import annotations

import dataclasses
import importlib
import math
import numbers
from typing import Any, Callable, Dict, List, Mapping, Optional

import numpy as np

__all__ = ["register_method", "get_method", "method_info", "available_methods", "resolve_methods", "run_method",
           "as_result", "parse_option_value", "MethodFn", "MethodInfo", "MethodResult"]

MethodFn = Callable[..., Any]  # (Scene, **options) -> disparity or a result (see the module docstring)


@dataclasses.dataclass(frozen=True)
class MethodInfo:
    """A registered method: its callable, its declared options and a one-line description."""

    name: str
    fn: MethodFn
    options: Mapping[str, Any]  # option name -> default; empty = the method takes no options
    description: str = ""


@dataclasses.dataclass
class MethodResult:
    """What a method produced for one scene, normalised by :func:`as_result`."""

    disparity: np.ndarray                      # float32 (H, W), +inf invalid
    timings: Optional[Dict[str, float]] = None  # stage -> milliseconds, in the method's order
    labels: Optional[np.ndarray] = None        # int32 (H, W) segment labels of the left view
    stats: Optional[Dict[str, Any]] = None      # anything else worth keeping (numbers, strings)


_REGISTRY: Dict[str, MethodInfo] = {}

# Modules that call register_method when imported, loaded on first lookup (so
# that importing segstereo stays cheap and free of import cycles). A provider
# that is not installed (yet) is skipped; an error inside one is raised.
_PROVIDERS: List[str] = ["segstereo.matching"]

# Shorthands for several methods.
_ALIASES: Dict[str, List[str]] = {"both": ["segstereo", "sgbm"]}

_RESULT_KEYS = ("disparity", "timings", "labels", "stats")


def register_method(name: str, fn: MethodFn, *, replace: bool = False, options: Optional[Mapping[str, Any]] = None,
                    description: str = "") -> MethodFn:
    """Register ``fn(scene, **options)`` under ``name``; ValueError if taken (unless ``replace``).

    ``options`` declares the keyword options ``fn`` accepts, with their
    defaults (used to check and convert options given on the command line;
    ``fn`` keeps its own defaults, only options the user gives are passed).
    """
    if not isinstance(name, str) or not name or "," in name or "=" in name or name in _ALIASES:
        raise ValueError(f"register_method: invalid method name {name!r}")
    if not callable(fn):
        raise TypeError(f"register_method: {name!r}: expected a callable, got {type(fn).__name__}")
    if name in _REGISTRY and not replace and _REGISTRY[name].fn is not fn:
        raise ValueError(f"register_method: a method named {name!r} is already registered")
    declared = dict(options or {})
    for key in declared:
        if not isinstance(key, str) or not key.isidentifier():
            raise ValueError(f"register_method: {name!r}: option names must be identifiers, got {key!r}")
    _REGISTRY[name] = MethodInfo(name=name, fn=fn, options=declared, description=str(description))
    return fn


def _load_providers() -> None:
    for module in _PROVIDERS:
        try:
            importlib.import_module(module)  # importing it registers its methods
        except ModuleNotFoundError as e:
            if e.name is not None and (e.name == module or module.startswith(e.name + ".")):
                continue  # not installed on this branch/build: its methods are simply absent
            raise


def available_methods() -> List[str]:
    """Registered method names, sorted."""
    _load_providers()
    return sorted(_REGISTRY)


def method_info(name: str) -> MethodInfo:
    """The :class:`MethodInfo` registered as ``name``; ValueError naming the registered ones otherwise."""
    _load_providers()
    if name not in _REGISTRY:
        raise ValueError(f"unknown method {name!r}; available: {', '.join(sorted(_REGISTRY)) or 'none'}"
                         + (" (segstereo itself is not registered yet)" if name == "segstereo" else ""))
    return _REGISTRY[name]


def get_method(name: str) -> MethodFn:
    """The callable registered as ``name``; ValueError naming the registered ones otherwise."""
    return method_info(name).fn


def resolve_methods(spec: str) -> List[str]:
    """``"sgbm"``, ``"both"`` or ``"a,b"`` -> list of registered names (ValueError for unknown ones)."""
    names: List[str] = []
    for part in (p.strip() for p in spec.split(",")):
        if not part:
            continue
        for name in _ALIASES.get(part, [part]):
            get_method(name)  # raises for unknown names
            if name not in names:
                names.append(name)
    if not names:
        raise ValueError(f"no method given in {spec!r}")
    return names


def parse_option_value(name: str, default: Any, text: str) -> Any:
    """Convert a command-line option string to the type of the option's default.

    bool: true/false/1/0/yes/no/on/off; int; float; str as is; a default of
    None accepts an int, a float or else the string. ValueError naming the
    option for a string that does not convert.
    """
    low = text.strip().lower()
    try:
        if isinstance(default, bool):
            if low in ("1", "true", "yes", "on"):
                return True
            if low in ("0", "false", "no", "off"):
                return False
            raise ValueError
        if isinstance(default, numbers.Integral):
            return int(low, 0)
        if isinstance(default, numbers.Real):
            return float(low)
    except ValueError:
        raise ValueError(f"option {name}: cannot read {text!r} as {type(default).__name__}") from None
    if default is None:
        for conv in (int, float):
            try:
                return conv(low)
            except ValueError:
                pass
    return text


def run_method(name: str, scene, options: Optional[Mapping[str, Any]] = None) -> MethodResult:
    """Run the method ``name`` on ``scene`` with ``options`` and return its :class:`MethodResult`.

    Options must be ones the method declared (ValueError naming the allowed
    ones otherwise); string values are converted with :func:`parse_option_value`.
    """
    info = method_info(name)
    given = dict(options or {})
    unknown = sorted(set(given) - set(info.options))
    if unknown:
        allowed = ", ".join(sorted(info.options)) or "none"
        raise ValueError(f"method {name!r} has no option {', '.join(map(repr, unknown))}; allowed: {allowed}")
    for key, value in list(given.items()):
        if isinstance(value, str):
            given[key] = parse_option_value(key, info.options[key], value)
    return as_result(info.fn(scene, **given), method=name, shape=tuple(scene.left.shape[:2]))


def as_result(value: Any, *, method: str = "method", shape: Optional[tuple] = None) -> MethodResult:
    """Normalise what a method returned (array, dict, object, MethodResult) into a checked MethodResult.

    Raises TypeError for a disparity that is not a float32 2-D array, labels
    that are not integers, or timings that are not numbers; ValueError for
    sizes that differ from ``shape`` (the left image's) or unknown dict keys.
    """
    where = f"method {method!r}"
    if isinstance(value, MethodResult):
        parts = {k: getattr(value, k) for k in _RESULT_KEYS}
    elif isinstance(value, np.ndarray):
        parts = {"disparity": value, "timings": None, "labels": None, "stats": None}
    elif isinstance(value, Mapping):
        extra = sorted(set(value) - set(_RESULT_KEYS))
        if extra or "disparity" not in value:
            raise ValueError(f"{where}: a result dict needs 'disparity' and may have {', '.join(_RESULT_KEYS[1:])}; "
                             f"got keys {sorted(map(str, value))}")
        parts = {k: value.get(k) for k in _RESULT_KEYS}
    elif hasattr(value, "disparity"):
        parts = {k: getattr(value, k, None) for k in _RESULT_KEYS}
    else:
        raise TypeError(f"{where} returned {type(value).__name__}; expected a float32 disparity array or a result "
                        f"with a 'disparity' (dict key or attribute)")

    disp = parts["disparity"]
    if not isinstance(disp, np.ndarray) or disp.ndim != 2 or disp.dtype != np.float32:
        got = f"{disp.dtype} array of shape {disp.shape}" if isinstance(disp, np.ndarray) else type(disp).__name__
        raise TypeError(f"{where}: disparity must be a float32 (H, W) array, got {got}")
    if shape is not None and disp.shape != tuple(shape):
        raise ValueError(f"{where}: disparity has shape {disp.shape}, expected {tuple(shape)} (the left image's)")

    labels = parts["labels"]
    if labels is not None and not (isinstance(labels, np.ndarray) and labels.size == 0):
        if not isinstance(labels, np.ndarray) or labels.ndim != 2 or not np.issubdtype(labels.dtype, np.integer):
            got = f"{labels.dtype} array of shape {labels.shape}" if isinstance(labels, np.ndarray) \
                else type(labels).__name__
            raise TypeError(f"{where}: labels must be an integer (H, W) array, got {got}")
        if labels.shape != disp.shape:
            raise ValueError(f"{where}: labels have shape {labels.shape} but the disparity {disp.shape}")
        if labels.dtype != np.int32:
            if labels.size and (labels.min() < np.iinfo(np.int32).min or labels.max() > np.iinfo(np.int32).max):
                raise ValueError(f"{where}: labels do not fit in int32")
            labels = labels.astype(np.int32)
    else:
        labels = None

    timings = parts["timings"]
    if timings is not None:
        if not isinstance(timings, Mapping):
            raise TypeError(f"{where}: timings must be a dict stage -> milliseconds, got {type(timings).__name__}")
        checked: Dict[str, float] = {}
        for stage, ms in timings.items():
            if isinstance(ms, bool) or not isinstance(ms, numbers.Real) or not math.isfinite(float(ms)):
                raise TypeError(f"{where}: timings[{stage!r}] must be a finite number of milliseconds, got {ms!r}")
            checked[str(stage)] = float(ms)
        timings = checked or None

    stats = parts["stats"]
    if stats is not None:
        if not isinstance(stats, Mapping):
            raise TypeError(f"{where}: stats must be a dict, got {type(stats).__name__}")
        stats = {str(k): _plain(v) for k, v in stats.items()} or None
    return MethodResult(disparity=disp, timings=timings, labels=labels, stats=stats)


def _plain(v: Any) -> Any:
    """A JSON-friendly copy of a stats value (numpy scalars -> Python, others -> str)."""
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, numbers.Integral):
        return int(v)
    if isinstance(v, numbers.Real):
        return float(v)
    if isinstance(v, str) or v is None:
        return v
    if isinstance(v, Mapping):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return str(v)


def _sgbm(scene, **options) -> np.ndarray:
    from .baselines import sgbm

    return sgbm(scene.left, scene.right, int(scene.ndisp), **options)


def _sgbm_options() -> Dict[str, Any]:
    from .baselines import SGBM_OPTIONS

    # The mode default is an enum; declare it by its name so that strings convert.
    return {k: ("sgbm" if k == "mode" else v) for k, v in SGBM_OPTIONS.items()}


register_method("sgbm", _sgbm, options=_sgbm_options(),
                description="OpenCV StereoSGBM on one thread (segstereo.baselines.sgbm)")
