"""Run stereo methods on scenes, score them and measure them: the engine behind ``segstereo eval``.

:func:`run_evaluation` evaluates a list of scene directories with every
method of an :class:`EvalConfig`, in parallel worker processes (one scene per
task), and returns one row (a plain dict, see :func:`evaluate_scene_dir`) per
scene and method, always in the order scenes x methods whatever the number of
jobs. Methods run one at a time inside a worker and single-threaded (a method
that declares a ``threads`` option gets ``threads=1`` unless the options say
otherwise), so parallel scenes do not fight over cores more than the job count
says; times measured with several jobs still share the machine, so
timing-grade numbers need ``jobs=1``.

Workers are forked where the platform can (Linux): methods registered at run
time, e.g. by a test or a script, exist in the workers too.
"""

from __future__ import annotations

import dataclasses
import math
import multiprocessing
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, TextIO

from . import methods as _methods
from . import profiling
from ._args import _int_arg
from .scenes import load_scene

__all__ = ["EvalConfig", "evaluate_scene_dir", "run_evaluation", "summarise", "ratios_vs", "ProgressBar", "default_jobs",
           "RATIO_KEYS"]


@dataclasses.dataclass(frozen=True)
class EvalConfig:
    methods: Sequence[str]                                # registered method names, in table order
    options: Mapping[str, Mapping[str, Any]] = dataclasses.field(default_factory=dict)  # per method
    ndisp: Optional[int] = None                           # override every scene's ndisp
    full_resolution_units: bool = False                   # docs/METRICS.md
    figures_dir: Optional[str] = None                     # report directory: write per-scene figures below it
    bad_threshold: float = 2.0                            # error-map threshold [px, in the metrics' units]
    figure_max_pixels: int = 2_000_000                    # larger pictures are block-averaged down
    single_thread: bool = True                            # pass threads=1 to methods that declare it


def default_jobs() -> int:
    """os.cpu_count() (1 when unknown)."""
    return os.cpu_count() or 1


def _method_options(config: EvalConfig, name: str) -> Dict[str, Any]:
    given = dict(config.options.get(name, {}))
    declared = _methods.method_info(name).options
    if config.single_thread and "threads" in declared:
        given.setdefault("threads", 1)
    if config.figures_dir is not None and "keep_labels" in declared:
        given.setdefault("keep_labels", True)  # the report draws the segment overlay from them
    return given


def evaluate_scene_dir(scene_dir: "str | os.PathLike[str]", config: EvalConfig) -> List[Dict[str, Any]]:
    """Load one scene, run every method on it and return one row per method.

    Row keys: scene, dataset, path, method, width, height, megapixels, ndisp,
    scale, full_resolution_units, options (as given), seconds (wall), cpu_seconds,
    peak_mb (peak RSS increase during the call), rss_before_mb, peak_method,
    timings (stage -> ms, or None), stats (or None), has_labels, metrics (every
    docs/METRICS.md key, or None without ground truth), and with
    ``config.figures_dir`` figures (name -> path relative to it) and
    figure_range ([vmin, vmax] of the disparity pictures).
    """
    scene = load_scene(scene_dir)
    if config.ndisp is not None:
        scene = dataclasses.replace(scene, ndisp=_int_arg("EvalConfig.ndisp", config.ndisp))
    rows: List[Dict[str, Any]] = []
    results = {}
    for name in config.methods:
        options = _method_options(config, name)
        m = profiling.measure(_methods.run_method, name, scene, options)
        result = m.value
        metrics = (scene.score(result.disparity, full_resolution_units=config.full_resolution_units).as_dict()
                   if scene.has_ground_truth else None)
        rows.append(dict(
            scene=scene.name, dataset=scene.dataset, path=str(scene.path), method=name,
            width=int(scene.left.shape[1]), height=int(scene.left.shape[0]), megapixels=scene.megapixels,
            ndisp=int(scene.ndisp), scale=float(scene.scale), full_resolution_units=bool(config.full_resolution_units),
            options={k: v for k, v in options.items()}, seconds=m.seconds, cpu_seconds=m.cpu_seconds,
            peak_mb=m.peak_increase_mb, rss_before_mb=m.rss_before_mb, peak_method=m.peak_method,
            timings=result.timings, stats=result.stats, has_labels=result.labels is not None, metrics=metrics))
        if config.figures_dir is not None:
            results[name] = result  # the figures need every method's maps
        # Drop this call's references so a large map is freed before the next method is measured.
        del m, result
    if config.figures_dir is not None:
        from .report import scene_figures  # matplotlib is only needed for reports

        shared, per_method, vrange = scene_figures(scene, results, Path(config.figures_dir), config)
        for row in rows:
            figs = dict(shared)
            figs.update(per_method.get(row["method"], {}))
            row["figures"] = figs
            row["figure_range"] = list(vrange)
    return rows


class ProgressBar:
    """``label  12/60 [#####     ] 20%  0:12 elapsed, ~0:48 left`` on ``stream`` (stderr), only on a terminal.

    Redrawn in place with a carriage return; :meth:`clear` erases it before
    other output goes to the same terminal. Silent (draws nothing at all)
    when the stream is not a tty, e.g. in CI logs, pipes and tests.
    """

    def __init__(self, total: int, label: str = "", stream: Optional[TextIO] = None,
                 enabled: Optional[bool] = None, width: int = 30) -> None:
        self.total, self.label, self.width = max(0, int(total)), label, width
        self.stream = stream if stream is not None else sys.stderr
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = bool(isatty and isatty()) if enabled is None else bool(enabled)
        self.done = 0
        self._t0 = time.monotonic()
        self._shown = False

    def update(self, n: int = 1) -> None:
        self.done = min(self.total, self.done + n)
        self.draw()

    def draw(self) -> None:
        if not self.enabled or self.total == 0:
            return
        frac = self.done / self.total
        fill = int(round(frac * self.width))
        elapsed = time.monotonic() - self._t0
        left = f", ~{_hms(elapsed / frac - elapsed)} left" if 0 < self.done < self.total else ""
        text = (f"{self.label} {self.done}/{self.total} [{'#' * fill}{' ' * (self.width - fill)}] "
                f"{100 * frac:3.0f}%  {_hms(elapsed)} elapsed{left}")
        self.stream.write("\r\033[K" + text)
        self.stream.flush()
        self._shown = True

    def clear(self) -> None:
        if self.enabled and self._shown:
            self.stream.write("\r\033[K")
            self.stream.flush()
            self._shown = False

    def close(self) -> None:
        self.clear()


def _hms(seconds: float) -> str:
    s = int(max(0.0, seconds) + 0.5)
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


def _pool_context():
    # fork: workers inherit the registry (methods registered at run time) and
    # start without re-importing anything.
    if "fork" in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context()


def run_evaluation(scene_dirs: Sequence["str | os.PathLike[str]"], config: EvalConfig, jobs: Optional[int] = None,
                   on_rows: Optional[Callable[[List[Dict[str, Any]]], None]] = None,
                   progress: Optional[ProgressBar] = None) -> List[Dict[str, Any]]:
    """Evaluate every scene directory with every method; rows in scene order x method order.

    ``jobs`` worker processes (default :func:`default_jobs`, at most one per
    scene; 1 runs in this process). ``on_rows(rows)`` is called with each
    scene's rows in scene order as soon as they and all earlier scenes are
    done. An error in any scene (ValueError etc.) stops the run and is raised.
    """
    for name in config.methods:
        _methods.method_info(name)  # unknown names fail before any work starts
    if config.ndisp is not None:
        _int_arg("EvalConfig.ndisp", config.ndisp)  # so does an ndisp of 40.9
    dirs = [Path(d) for d in scene_dirs]
    jobs = default_jobs() if jobs is None else _int_arg("run_evaluation: jobs", jobs, minimum=1, maximum=None)
    jobs = min(jobs, max(1, len(dirs)))
    rows: List[Dict[str, Any]] = []

    def emit(scene_rows: List[Dict[str, Any]]) -> None:
        rows.extend(scene_rows)
        if on_rows is not None:
            on_rows(scene_rows)

    if jobs == 1:
        for d in dirs:
            scene_rows = evaluate_scene_dir(d, config)
            if progress is not None:
                progress.update()
            emit(scene_rows)
        return rows

    with ProcessPoolExecutor(max_workers=jobs, mp_context=_pool_context()) as pool:
        futures = {pool.submit(evaluate_scene_dir, d, config): i for i, d in enumerate(dirs)}
        finished: Dict[int, List[Dict[str, Any]]] = {}
        next_index = 0
        try:
            for fut in as_completed(futures):
                finished[futures[fut]] = fut.result()
                if progress is not None:
                    progress.update()
                while next_index in finished:
                    emit(finished.pop(next_index))
                    next_index += 1
        except BaseException:
            for fut in futures:
                fut.cancel()
            raise
    return rows


def summarise(rows: Sequence[Mapping[str, Any]]) -> List[Dict[str, Any]]:
    """Unweighted means per (dataset, method) in first-seen order.

    Metrics over the scenes with ground truth (a NaN/None metric is left out
    rather than poisoning the mean); megapixels, seconds, cpu_seconds, peak_mb
    over every scene; timings per stage over the scenes that report the stage.
    """
    groups: Dict[tuple, List[Mapping[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["dataset"], r["method"]), []).append(r)
    means = []
    for (dataset, method), rs in groups.items():
        scored = [r for r in rs if r.get("metrics") is not None]
        metrics = None
        if scored:
            metrics = {}
            for k in scored[0]["metrics"]:
                metrics[k] = _mean(r["metrics"].get(k) for r in scored)
        stages: Dict[str, List[float]] = {}
        for r in rs:
            for stage, ms in (r.get("timings") or {}).items():
                stages.setdefault(stage, []).append(ms)
        means.append(dict(
            dataset=dataset, method=method, scenes=len(scored), runs=len(rs),
            megapixels=_mean(r["megapixels"] for r in rs), seconds=_mean(r["seconds"] for r in rs),
            cpu_seconds=_mean(r.get("cpu_seconds") for r in rs), peak_mb=_mean(r.get("peak_mb") for r in rs),
            timings={s: sum(v) / len(v) for s, v in stages.items()} or None, metrics=metrics))
    return means


def _mean(values) -> float:
    vals = [float(v) for v in values if v is not None and not (isinstance(v, float) and math.isnan(v))]
    return sum(vals) / len(vals) if vals else math.nan


#: Quantities compared with sgbm in :func:`ratios_vs`: (key in a means row or its metrics, label).
RATIO_KEYS = (("bad1_0", "bad1.0"), ("bad2_0", "bad2.0"), ("invalid", "invalid"), ("avgerr", "avgerr"),
              ("seconds", "time"), ("peak_mb", "peak memory"))


def ratios_vs(means: Sequence[Mapping[str, Any]], reference: str = "sgbm") -> List[Dict[str, Any]]:
    """Per dataset and method other than ``reference``: mean(method) / mean(reference) for RATIO_KEYS.

    A ratio of means (not a mean of per-scene ratios), NaN where the
    reference's mean is 0 or missing. Empty when ``reference`` did not run.
    """
    ref = {m["dataset"]: m for m in means if m["method"] == reference}
    out = []
    for m in means:
        if m["method"] == reference or m["dataset"] not in ref:
            continue
        r = ref[m["dataset"]]
        ratios = {}
        for key, _ in RATIO_KEYS:
            a, b = _get(m, key), _get(r, key)
            ratios[key] = a / b if (a is not None and b is not None and b != 0 and not math.isnan(a)
                                     and not math.isnan(b)) else math.nan
        out.append(dict(dataset=m["dataset"], method=m["method"], reference=reference, ratios=ratios))
    return out


def _get(mean_row: Mapping[str, Any], key: str) -> Optional[float]:
    if key in ("seconds", "peak_mb", "cpu_seconds", "megapixels"):
        return mean_row.get(key)
    return (mean_row.get("metrics") or {}).get(key)
