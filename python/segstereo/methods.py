"""Stereo methods by name: ``name -> callable(scene) -> float32 disparity (+inf invalid)``.

The CLI (``segstereo eval --method NAME``) and the benchmarks look methods up
here, so a new matcher plugs in with one ``register_method`` call::

    from segstereo.methods import register_method
    register_method("segstereo", lambda scene: match(scene.left, scene.right, scene.ndisp))

``--method both`` means ``segstereo`` and ``sgbm``; ``--method a,b`` lists several.
"""

from __future__ import annotations

import importlib
from typing import Callable, Dict, List

import numpy as np

__all__ = ["register_method", "get_method", "available_methods", "resolve_methods", "MethodFn"]

MethodFn = Callable[["object"], np.ndarray]  # (Scene) -> disparity

_REGISTRY: Dict[str, MethodFn] = {}

# Modules that call register_method when imported, loaded on first lookup (so
# that importing segstereo stays cheap and free of import cycles); the matcher
# adds its module here (e.g. "segstereo.matcher").
_PROVIDERS: List[str] = []

# Shorthands for several methods.
_ALIASES: Dict[str, List[str]] = {"both": ["segstereo", "sgbm"]}


def register_method(name: str, fn: MethodFn, *, replace: bool = False) -> MethodFn:
    """Register ``fn(scene) -> disparity`` under ``name``; ValueError if taken (unless ``replace``)."""
    if not isinstance(name, str) or not name or "," in name or name in _ALIASES:
        raise ValueError(f"register_method: invalid method name {name!r}")
    if not callable(fn):
        raise TypeError(f"register_method: {name!r}: expected a callable, got {type(fn).__name__}")
    if name in _REGISTRY and not replace and _REGISTRY[name] is not fn:
        raise ValueError(f"register_method: a method named {name!r} is already registered")
    _REGISTRY[name] = fn
    return fn


def _load_providers() -> None:
    for module in _PROVIDERS:
        importlib.import_module(module)


def available_methods() -> List[str]:
    """Registered method names, sorted."""
    _load_providers()
    return sorted(_REGISTRY)


def get_method(name: str) -> MethodFn:
    """The callable registered as ``name``; ValueError naming the registered ones otherwise."""
    _load_providers()
    if name not in _REGISTRY:
        raise ValueError(f"unknown method {name!r}; available: {', '.join(sorted(_REGISTRY)) or 'none'}"
                         + (" (segstereo itself is not registered yet)" if name == "segstereo" else ""))
    return _REGISTRY[name]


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


def _sgbm(scene) -> np.ndarray:
    from .baselines import sgbm

    return sgbm(scene.left, scene.right, int(scene.ndisp))


register_method("sgbm", _sgbm)
