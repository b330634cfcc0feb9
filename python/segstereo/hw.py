"""segstereo.hw: the cycle-level hardware model (hdl_model/, docs/HARDWARE.md) from Python.

    import segstereo.hw as hw
    report = hw.simulate(left, right, preset="zu9eg", ppc=4, clock=200e6)      # numpy images
    report = hw.estimate(width=4096, height=3000, preset="z7020", ppc=2, clock=150e6)
    print(hw.format_report(report))

Both return the report as a dict: ``fps``, ``cycles_per_frame``, ``latency_cycles``,
``latency_lines``, ``latency_us``, ``bram36``, ``limiting_stage``, ``keeps_up``,
``memory_bits`` (per buffer), ``fifo_high_water`` and ``fifo_required_depth``
(per FIFO), ``stall_cycles`` (per stage: back-pressure plus structural waits),
and the full tables ``stages``, ``fifos``, ``buffers``. Options go by name:
every field of HwOptions (``hw.option_names()``) and the segmenter's fields
(``smoothing=2``, ``run_threshold=10``, ...); clocks are in Hz.
"""

from __future__ import annotations

import time
from typing import Any, Dict, Iterable, List, Optional, Sequence

import numpy as np

from . import _core
from ._args import _int_arg

__all__ = [
    "SEGMENT_WORK_OFF",
    "STANDARD_FORMATS",
    "estimate",
    "format_report",
    "make_options",
    "measure_workload",
    "option_names",
    "preset",
    "preset_names",
    "scene_stats",
    "simulate",
    "standard_table",
    "table_markdown",
]


# Overrides that take the processor's segment-level work off the frame
# (what the fabric alone sustains, e.g. if that work moved to the fabric or
# to another processor); the DP stays where dp_engine puts it.
SEGMENT_WORK_OFF = {
    "cpu_cycles_per_run": 0.0, "cpu_cycles_per_segment": 0.0, "cpu_cycles_per_unit": 0.0,
    "cpu_cycles_per_point": 0.0, "cpu_cycles_per_graph_edge": 0.0, "cpu_cycles_per_selection": 0.0,
    "cpu_cycles_per_frame": 0.0,
}


def _require() -> None:
    if not hasattr(_core, "hw_simulate"):
        raise RuntimeError("segstereo was built without the hardware model (SEGSTEREO_BUILD_HDL=OFF)")


def preset_names() -> List[str]:
    """Names of the device presets (``z7020``, ``zu9eg``)."""
    _require()
    return list(_core.hw_preset_names())


def preset(name: str) -> Dict[str, Any]:
    """A preset: name, description, clock range (Hz), the most pixels per clock, and its HwOptions."""
    _require()
    return dict(_core.hw_preset(name))


def _hw_fields() -> List[str]:
    return [f for f in _core.HwOptions.fields if f != "segmenter"]


def option_names() -> List[str]:
    """Every keyword option: HwOptions fields and the segmenter's fields."""
    _require()
    return sorted(set(_hw_fields()) | set(_core.SegmenterOptions.fields))


def make_options(preset: Optional[str] = "zu9eg", ppc: Optional[int] = None, clock: Optional[float] = None,
                 **overrides: Any) -> "_core.HwOptions":
    """HwOptions from a preset (None: the plain defaults) with overrides by name.

    Unknown names raise TypeError, values out of range ValueError (naming the field).
    """
    _require()
    opts = _core.hw_preset(preset)["options"] if preset is not None else _core.HwOptions()
    if ppc is not None:
        overrides["ppc"] = ppc
    if clock is not None:
        overrides["clock_hz"] = clock
    hw_fields = set(_hw_fields())
    seg_fields = set(_core.SegmenterOptions.fields)
    seg = opts.segmenter
    for name, value in overrides.items():
        if name in hw_fields:
            target = opts
        elif name in seg_fields:
            target = seg
        else:
            raise TypeError(f"unknown hardware-model option {name!r}; allowed: {', '.join(option_names())}")
        if isinstance(value, (np.integer, np.floating, np.bool_)):
            value = value.item()
        try:
            setattr(target, name, value)
        except TypeError as e:
            raise TypeError(f"option {name!r}: {e}") from None
    opts.segmenter = seg  # pybind returns a copy of the nested struct
    opts.check()
    return opts


def measure_workload(left: np.ndarray, right: np.ndarray, preset: Optional[str] = "zu9eg", **overrides: Any) -> Dict:
    """The software matcher's correspondence workload on this pair (runs segstereo's matcher)."""
    return dict(_core.hw_measure_workload(left, right, make_options(preset, **overrides)))


def simulate(left: np.ndarray, right: np.ndarray, preset: Optional[str] = "zu9eg", ppc: Optional[int] = None,
             clock: Optional[float] = None, workload: Any = "model", **overrides: Any) -> Dict[str, Any]:
    """Cycle-level simulation of the pipeline on a stereo pair (uint8/uint16 arrays, same shape; float in [0, 1] as uint16).

    workload: "model" (the model's own estimate of the correspondence work),
    "matcher" (run the software matcher on the pair for the exact counts; slower)
    or a dict of counts (keys as the report's ``workload``). The GIL is released
    while simulating. ``wall_seconds`` and ``simulated_cycles_per_second`` tell
    the simulation speed.
    """
    opts = make_options(preset, ppc, clock, **overrides)
    t0 = time.perf_counter()
    if isinstance(workload, str):
        if workload == "model":
            w = None
        elif workload == "matcher":
            w = dict(_core.hw_measure_workload(left, right, opts))
        else:
            raise ValueError(f"workload must be 'model', 'matcher' or a dict of counts, got {workload!r}")
    elif isinstance(workload, dict) or workload is None:
        w = workload
    else:
        raise TypeError(f"workload must be 'model', 'matcher' or a dict, got {type(workload).__name__}")
    t1 = time.perf_counter()
    report = dict(_core.hw_simulate(left, right, opts, w))
    t2 = time.perf_counter()
    report["wall_seconds"] = t2 - t1
    report["workload_seconds"] = t1 - t0
    report["simulated_cycles_per_second"] = report["ticked_cycles"] / max(t2 - t1, 1e-9)
    return report


_SCENE_KEYS = ("raw_runs_per_row", "runs_per_row", "pairs_per_run", "merges_per_row", "hops_per_run", "segments",
               "matchable", "dp_left_edges_per_row", "dp_cells_per_row", "closes_at_end", "texture_run_density")


def scene_stats(report: Dict[str, Any]) -> Dict[str, float]:
    """Scene statistics (the estimate's inputs) measured by a simulation report, left view."""
    h = float(report["height"])
    left = report["left"]
    runs = max(left["runs"], 1)
    s = {
        "raw_runs_per_row": left["raw_runs"] / h,
        "runs_per_row": left["runs"] / h,
        "pairs_per_run": left["pairs"] / runs,
        "merges_per_row": left["merges"] / h,
        "hops_per_run": left["find_hops"] / runs,
        "segments": float(left["segments"]),
        "matchable": float(left["matchable"]),
    }
    if report["sampled_rows"] > 0:
        s["dp_left_edges_per_row"] = report["dp_left_edges"] / report["sampled_rows"]
        s["dp_cells_per_row"] = report["dp_model_cells"] / report["sampled_rows"]
    s["closes_at_end"] = float(left["closes_at_end"])
    return s


def estimate(width: int, height: int, preset: Optional[str] = "zu9eg", ppc: Optional[int] = None,
             clock: Optional[float] = None, channels: int = 3, dtype: Any = "uint8", scene: Any = None,
             workload: Optional[Dict] = None, **overrides: Any) -> Dict[str, Any]:
    """Analytic estimate (no simulation) for a width x height frame.

    scene: scene statistics (dict with keys of ``scene_stats``; missing ones
    take the defaults fitted to real scenes) or a simulation report (its
    measured statistics). workload: counts as in ``simulate`` (default: estimated).
    """
    opts = make_options(preset, ppc, clock, **overrides)
    bits = {"uint8": 8, "uint16": 16}.get(np.dtype(dtype).name)
    if bits is None:
        raise TypeError(f"dtype must be uint8 or uint16, got {np.dtype(dtype).name}")
    if scene is None:
        stats: Dict[str, float] = {}
    elif isinstance(scene, dict) and "mode" in scene and "left" in scene:
        stats = scene_stats(scene)
    elif isinstance(scene, dict):
        unknown = set(scene) - set(_SCENE_KEYS)
        if unknown:
            raise TypeError(f"unknown scene statistic(s) {sorted(unknown)}; allowed: {', '.join(_SCENE_KEYS)}")
        stats = {k: float(v) for k, v in scene.items()}
    else:
        raise TypeError("scene must be a dict of statistics or a simulation report")
    # Integers only (int(2.5) would quietly give 2); the values are checked by the model.
    size = [_int_arg(f"estimate: {name}", v, minimum=None) for name, v in
            (("width", width), ("height", height), ("channels", channels))]
    return dict(_core.hw_estimate(*size, bits, opts, stats, workload))


# ---------------------------------------------------------------------------------------------- formatting


def _n(v: float) -> str:
    return f"{v:,.0f}"


def format_report(r: Dict[str, Any]) -> str:
    """A readable multi-line report."""
    mhz = r["clock_hz"] / 1e6
    ch = {1: "grey", 3: "RGB"}.get(r["in_channels"], "?")
    head = (f"segstereo hw: {r['mode']}, preset {r['preset'] or 'custom'}, {r['width']}x{r['height']} {ch} "
            f"{r['sample_bits']}-bit, {r['ppc']} pixel(s)/clock at {mhz:g} MHz, DP in {r['dp_engine']}")
    keeps = "yes" if r["keeps_up"] else f"NO (limited by {r['limiting_stage']})"
    L = [head,
         f"  throughput: {r['fps']:.2f} fps ({_n(r['cycles_per_frame'])} cycles/frame); sensor "
         f"{r['sensor_fps']:.2f} fps ({_n(r['sensor_frame_cycles'])} cycles/frame, line {_n(r['line_cycles'])} "
         f"cycles); keeps up: {keeps}",
         f"  latency: {r['latency_us']:,.1f} us = {_n(r['latency_cycles'])} cycles = {r['latency_lines']:,.1f} lines "
         f"from the last pixel to the last segment matched"
         + (f"; {r['output_latency_us']:,.1f} us to the last disparity pixel out" if r["output_latency_cycles"] else ""),
         f"  memory: {r['bram36']} BRAM36 of {r['bram36_available']} ({'fits' if r['fits'] else 'does NOT fit'}), "
         f"{r['on_chip_bits'] / 1e6:.2f} Mbit on chip; DDR {r['ddr_bytes_per_frame'] / 1e6:.2f} MB written per frame",
         ""]
    L.append("  stages (cycles per frame; period = busy + hazard, the bound on the frame period):")
    L.append(f"    {'stage':34s} {'busy':>12s} {'stall':>10s} {'hazard':>10s} {'period':>12s}")
    for s in r["stages"]:
        mark = "  <- limits" if s["name"] == r["limiting_stage"] and not r["keeps_up"] else ""
        L.append(f"    {s['name']:34s} {_n(s['busy_cycles']):>12s} {_n(s['stall_cycles']):>10s} "
                 f"{_n(s['hazard_cycles']):>10s} {_n(s['period_cycles']):>12s}{mark}")
    if r["fifos"]:
        L += ["", "  FIFOs (entries): depth, high water, depth that never stalls, producer stall cycles:"]
        for f in r["fifos"]:
            L.append(f"    {f['name']:34s} {f['depth']:>7d} {f['high_water']:>8d} {f['required_depth']:>8d} "
                     f"{_n(f['stall_cycles']):>10s}")
    L += ["", "  on-chip buffers: instances x depth x width bits = bits; RAMB18 / RAMB36 (or LUTRAM); peak used:"]
    for b in r["buffers"]:
        where = "LUTRAM" if b["lutram"] else f"{b['bram18']:>4d} / {b['bram36']:>4d}"
        peak = "" if b["peak_used"] < 0 else f"  peak {b['peak_used']}"
        L.append(f"    {b['name']:28s} {b['instances']:>2d} x {b['depth']:>7d} x {b['width_bits']:>4d} = "
                 f"{_n(b['bits']):>11s}  {where:>11s}{peak}")
    w = r["workload"]
    L += ["", f"  correspondence ({w['source']} workload): {_n(r['sampled_rows'])} sampled rows, "
              f"{_n(r['dp_cells'])} DP cells, {_n(w['units'])} units, {_n(w['plane_points'])} plane points, "
              f"{_n(w['graph_edges'])} graph edges, {_n(w['selection_evaluations'])} plane-selection evaluations; "
              f"processor {r['cpu_busy_s'] * 1e3:,.2f} ms/frame"]
    left = r["left"]
    L.append(f"  left view: {_n(left['raw_runs'])} runs ({_n(left['runs'])} after absorption), "
             f"{_n(left['segments'])} segments, {_n(left['merges'])} merges, peak {left['peak_runs_per_row']} "
             f"runs/row, peak {left['peak_live_labels']} live labels")
    if "wall_seconds" in r:
        L.append(f"  simulated {_n(r['ticked_cycles'])} cycles in {r['wall_seconds']:.2f} s "
                 f"({r['simulated_cycles_per_second'] / 1e6:.1f} M cycles/s)")
    for wmsg in r["warnings"]:
        L.append(f"  warning: {wmsg}")
    return "\n".join(L)


# ---------------------------------------------------------------------------------------------- the standard table

# name, width, height, sensor frames/s, vertical blanking lines (CEA-861 for the video formats).
STANDARD_FORMATS = (
    ("1080p60", 1920, 1080, 60.0, 45),
    ("4K30", 3840, 2160, 30.0, 90),
    ("12MP30", 4000, 3000, 30.0, 30),
)


def standard_table(mode: str = "analytic", presets: Sequence[str] = ("z7020", "zu9eg"),
                   formats: Iterable = STANDARD_FORMATS, seed: int = 1, workload: Any = "model",
                   log=None, **overrides: Any) -> List[Dict[str, Any]]:
    """The standard configurations at each preset's default clock and pixels per clock.

    mode "analytic": the estimate with the default scene statistics; "simulate":
    the simulation on a synthetic scene of each size (segstereo.synth.scene, seed).
    """
    if mode not in ("analytic", "simulate"):
        raise ValueError(f"mode must be 'analytic' or 'simulate', got {mode!r}")
    rows = []
    for name, w, h, fps, vblank in formats:
        pair = None
        if mode == "simulate":
            from . import synth

            if log:
                log(f"hw table: rendering a synthetic {w}x{h} scene")
            s = synth.scene(w, h, seed=seed)
            pair = (s.left, s.right)
        for p in presets:
            kw = dict(overrides, sensor_fps=fps, vblank=vblank)
            if pair is None:
                r = estimate(w, h, preset=p, **kw)
            else:
                if log:
                    log(f"hw table: simulating {name} on {p}")
                r = simulate(pair[0], pair[1], preset=p, workload=workload, **kw)
            rows.append({"format": name, "width": w, "height": h, "sensor_fps": fps, "preset": p, "report": r})
    return rows


def table_markdown(rows: List[Dict[str, Any]]) -> str:
    """The standard table as Markdown."""
    head = ("| format | preset | ppc | clock [MHz] | fps (sensor) | fps reached | latency [us] | latency [lines] | "
            "BRAM36 (of) | limiting stage | keeps up? |")
    L = [head, "|" + "|".join(" --- " for _ in range(head.count("|") - 1)) + "|"]
    for row in rows:
        r = row["report"]
        limiting = r["limiting_stage"] if not r["keeps_up"] else "- (sensor)"
        L.append(f"| {row['format']} ({r['width']}x{r['height']}) | {row['preset']} | {r['ppc']} | "
                 f"{r['clock_hz'] / 1e6:g} | {row['sensor_fps']:g} | {r['fps']:.1f} | {r['latency_us']:,.0f} | "
                 f"{r['latency_lines']:,.0f} | {r['bram36']} ({r['bram36_available']}) | {limiting} | "
                 f"{'yes' if r['keeps_up'] else 'no'} |")
    return "\n".join(L)
