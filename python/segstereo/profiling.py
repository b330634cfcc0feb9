"""Wall time, CPU time and peak memory of one call; the machine a number was taken on.

Peak memory is the increase of the process's peak resident set size during
the call: Linux's ``VmHWM`` (``/proc/self/status``) after the call minus
``VmRSS`` before it, with the peak first reset to the current RSS by writing
``5`` to ``/proc/self/clear_refs`` (and the C heap's free memory handed back
to the OS with glibc's ``malloc_trim``). So one process can measure call after
call, and what earlier calls allocated and freed does not count. Where the
reset is not possible (not Linux, or /proc is read-only) the process-lifetime
peak is used instead (``peak_method = "lifetime"``), which is exact only in a
fresh process.
"""

from __future__ import annotations

import dataclasses
import functools
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable, Dict, Optional

__all__ = ["Measurement", "measure", "rss_mb", "peak_rss_mb", "reset_peak", "machine_info", "git_commit"]

_STATUS = "/proc/self/status"


def _status_kb(key: str) -> Optional[int]:
    try:
        with open(_STATUS) as f:
            for line in f:
                if line.startswith(key + ":"):
                    return int(line.split()[1])  # "VmRSS:   1234 kB"
    except (OSError, ValueError, IndexError):
        return None
    return None


def rss_mb() -> Optional[float]:
    """Current resident set size [MB], or None where /proc is unavailable."""
    kb = _status_kb("VmRSS")
    return None if kb is None else kb / 1024.0


def peak_rss_mb() -> float:
    """Peak resident set size [MB] since the last :func:`reset_peak` (VmHWM), else since the process started."""
    kb = _status_kb("VmHWM")
    if kb is not None:
        return kb / 1024.0
    maxrss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # kB on Linux, bytes on macOS
    return maxrss / (1024.0 * 1024.0) if sys.platform == "darwin" else maxrss / 1024.0


def reset_peak() -> bool:
    """Reset the peak RSS to the current RSS (Linux clear_refs "5"); False when not possible."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


@dataclasses.dataclass
class Measurement:
    value: Any                 # what the call returned
    seconds: float             # wall time
    cpu_seconds: float         # CPU time of the process (all threads) during the call
    rss_before_mb: Optional[float]
    peak_increase_mb: Optional[float]  # peak RSS during the call minus RSS before it (>= 0)
    peak_method: str           # "clear_refs" (exact) or "lifetime" (exact only in a fresh process)


@functools.lru_cache(maxsize=1)
def _malloc_trim() -> Optional[Callable[[int], int]]:
    """glibc's malloc_trim, or None where there is no such call (looked up once)."""
    try:
        import ctypes

        return ctypes.CDLL("libc.so.6").malloc_trim
    except (OSError, AttributeError):
        return None


def _trim_heap() -> None:
    """Return the C heap's free memory to the OS (glibc malloc_trim), where there is such a call.

    Otherwise memory freed before the call stays resident, the call reuses
    it, and its peak increase looks smaller than what it needs on its own.
    """
    trim = _malloc_trim()
    if trim is not None:
        trim(0)


def measure(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Measurement:
    """Call ``fn(*args, **kwargs)`` and measure its wall time, CPU time and peak memory increase."""
    _trim_heap()
    exact = reset_peak()
    before = rss_mb()
    c0, t0 = time.process_time(), time.perf_counter()
    value = fn(*args, **kwargs)
    seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
    peak = peak_rss_mb()
    increase = None if before is None else max(0.0, peak - before)
    return Measurement(value=value, seconds=seconds, cpu_seconds=cpu, rss_before_mb=before,
                       peak_increase_mb=increase, peak_method="clear_refs" if exact else "lifetime")


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def _ram_gb() -> Optional[float]:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemTotal:"):
                    return int(line.split()[1]) / (1024.0 * 1024.0)
    except (OSError, ValueError):
        pass
    return None


def machine_info() -> Dict[str, Any]:
    """CPU model, logical cores, RAM [GB], OS and Python version of this machine."""
    return {"cpu": _cpu_model(), "nproc": os.cpu_count(), "ram_gb": _ram_gb(),
            "os": f"{platform.system()} {platform.release()}", "python": platform.python_version()}


def git_commit(path: "str | os.PathLike[str]") -> Optional[str]:
    """``<sha>`` (``<sha>-dirty`` with uncommitted changes) of the git work tree holding ``path``, else None."""
    p = Path(path)
    cwd = p if p.is_dir() else p.parent
    try:
        sha = subprocess.run(["git", "rev-parse", "HEAD"], cwd=cwd, capture_output=True, text=True, timeout=10)
        if sha.returncode != 0:
            return None
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=cwd,
                               capture_output=True, text=True, timeout=30)
        return sha.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return None
