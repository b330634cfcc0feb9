"""Shared fixtures: the stereo data root (skip when absent)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

_REPO = Path(__file__).resolve().parents[2]


def data_root() -> Path:
    """SEGSTEREO_DATA, else ../shared/data next to the repository."""
    return Path(os.environ.get("SEGSTEREO_DATA", _REPO.parent / "shared" / "data"))


def data_path(relative: str) -> Path:
    """A path inside the data root; skips the calling test when it does not exist."""
    p = data_root() / relative
    if not p.exists():
        pytest.skip(f"data absent: {p}")
    return p


@pytest.fixture
def data() -> Path:
    """The data root; skips the test when it is absent."""
    root = data_root()
    if not root.is_dir():
        pytest.skip(f"data root absent: {root}")
    return root
