// Python bindings of the cycle-level hardware model (hdl_model/): options,
// presets, the simulation, the analytic estimate, the workload measured by
// the software matcher, and the block-RAM mapping. Reports cross into Python
// as plain dicts; python/segstereo/hw.py wraps them.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "numpy_convert.hpp"
#include "segstereo/errors.hpp"
#include "segstereo/hdl/analytic.hpp"
#include "segstereo/hdl/memory.hpp"
#include "segstereo/hdl/options.hpp"
#include "segstereo/hdl/presets.hpp"
#include "segstereo/hdl/simulator.hpp"
#include "segstereo/hdl/workload.hpp"

namespace py = pybind11;

namespace segstereo::py_bind {

namespace {

using hdl::FrameWorkload;
using hdl::HwOptions;
using hdl::HwReport;

// Field names of HwOptions in declaration order (python/segstereo/hw.py
// builds its keyword index from it).
const std::vector<std::string>& OptionFields() {
  static const std::vector<std::string> f = {
      "preset", "clock_hz", "ppc", "partial_beats", "hblank", "vblank", "sensor_fps", "segmenter",
      "min_segment_fraction", "input_fifo_depth", "beat_fifo_depth", "raw_run_fifo_depth", "run_fifo_depth",
      "segment_fifo_depth", "dp_row_queue_depth", "merge_cycles", "overlap_end_of_row", "label_slots",
      "max_runs_per_row", "axi_bits", "sampled_rows", "candidates", "max_skip", "min_run_fraction", "slack",
      "min_disparity", "max_disparity", "census", "dp_engine", "dp_cells_per_clock", "dp_row_overhead",
      "cpu_clock_hz", "cpu_cores", "cpu_parallel_efficiency", "cpu_cycles_per_cell", "cpu_cycles_per_edge",
      "cpu_cycles_per_run", "cpu_cycles_per_segment", "cpu_cycles_per_unit", "cpu_cycles_per_point",
      "cpu_cycles_per_graph_edge", "cpu_cycles_per_selection", "cpu_cycles_per_frame", "paint_output",
      "paint_row_overhead", "bram36_available", "lutram_max_bits", "lutram_max_depth", "keep_segments",
      "max_cycles"};
  return f;
}

template <class T>
py::array_t<T> Array(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// The integer descriptor fields of a segment stream, one array per field.
py::dict SegmentArrays(const std::vector<Segment>& segs, int channels) {
  const std::size_t n = segs.size();
  std::vector<std::int32_t> id(n), y0(n), y1(n), x_min(n), x_max(n), run_count(n);
  std::vector<std::int64_t> area(n), sum_x(n), sum_y(n);
  std::vector<std::uint8_t> small(n);
  py::array_t<std::int64_t> sum({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(channels)});
  py::array_t<std::int64_t> sum_sq({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(channels)});
  auto su = sum.mutable_unchecked<2>();
  auto sq = sum_sq.mutable_unchecked<2>();
  for (std::size_t i = 0; i < n; ++i) {
    const Segment& s = segs[i];
    id[i] = s.id;
    y0[i] = s.y0;
    y1[i] = s.y1;
    x_min[i] = s.x_min;
    x_max[i] = s.x_max;
    run_count[i] = s.run_count;
    area[i] = s.area;
    sum_x[i] = s.sum_x;
    sum_y[i] = s.sum_y;
    small[i] = s.small ? 1 : 0;
    for (int c = 0; c < channels; ++c) {
      su(static_cast<py::ssize_t>(i), c) = s.sum[static_cast<std::size_t>(c)];
      sq(static_cast<py::ssize_t>(i), c) = s.sum_sq[static_cast<std::size_t>(c)];
    }
  }
  py::dict d;
  d["id"] = Array(id);
  d["y0"] = Array(y0);
  d["y1"] = Array(y1);
  d["x_min"] = Array(x_min);
  d["x_max"] = Array(x_max);
  d["area"] = Array(area);
  d["sum"] = sum;
  d["sum_sq"] = sum_sq;
  d["sum_x"] = Array(sum_x);
  d["sum_y"] = Array(sum_y);
  d["run_count"] = Array(run_count);
  d["small"] = Array(small).attr("astype")("bool");
  return d;
}

py::dict WorkloadDict(const FrameWorkload& w) {
  py::dict d;
  d["source"] = w.source;
  d["dp_cells"] = w.dp_cells;
  d["runs"] = w.runs;
  d["segments"] = w.segments;
  d["units"] = w.units;
  d["plane_points"] = w.plane_points;
  d["graph_edges"] = w.graph_edges;
  d["selection_evaluations"] = w.selection_evaluations;
  return d;
}

FrameWorkload WorkloadFrom(const py::dict& d) {
  static const char* known[] = {"source", "dp_cells", "runs", "segments", "units", "plane_points", "graph_edges",
                                "selection_evaluations"};
  for (const auto& kv : d) {
    const std::string k = py::str(kv.first);
    if (std::find_if(std::begin(known), std::end(known), [&](const char* n) { return k == n; }) == std::end(known))
      throw TypeMismatch("workload: unknown key '" + k +
                         "'; allowed: source, dp_cells, runs, segments, units, plane_points, graph_edges, "
                         "selection_evaluations");
  }
  FrameWorkload w;
  w.source = "given";
  if (d.contains("source")) w.source = py::str(d["source"]);
  auto num = [&](const char* k, auto& field) {
    if (!d.contains(k)) return;
    const double v = py::cast<double>(d[k]);
    if (!(v >= 0)) throw InvalidArgument(std::string("workload.") + k + " must be >= 0");
    field = static_cast<std::remove_reference_t<decltype(field)>>(v);
  };
  num("dp_cells", w.dp_cells);
  num("runs", w.runs);
  num("segments", w.segments);
  num("units", w.units);
  num("plane_points", w.plane_points);
  num("graph_edges", w.graph_edges);
  num("selection_evaluations", w.selection_evaluations);
  return w;
}

py::dict ViewDict(const hdl::ViewStats& v) {
  py::dict d;
  d["raw_runs"] = v.raw_runs;
  d["runs"] = v.runs;
  d["pairs"] = v.pairs;
  d["merges"] = v.merges;
  d["find_hops"] = v.find_hops;
  d["segments"] = v.segments;
  d["matchable"] = v.matchable;
  d["peak_runs_per_row"] = v.peak_runs_per_row;
  d["peak_live_labels"] = v.peak_live_labels;
  d["label_slots_used"] = v.label_slots_used;
  d["peak_closes_per_row"] = v.peak_closes_per_row;
  d["closes_at_end"] = v.closes_at_end;
  return d;
}

py::dict ReportDict(HwReport&& r) {
  py::dict d;
  d["mode"] = r.mode;
  d["preset"] = r.preset;
  d["width"] = r.width;
  d["height"] = r.height;
  d["ppc"] = r.ppc;
  d["in_channels"] = r.in_channels;
  d["work_channels"] = r.work_channels;
  d["sample_bits"] = r.sample_bits;
  d["clock_hz"] = r.clock_hz;
  d["dp_engine"] = r.dp_engine;
  d["beats_per_row"] = r.beats_per_row;
  d["line_cycles"] = r.line_cycles;
  d["sensor_frame_cycles"] = r.sensor_frame_cycles;
  d["sensor_fps"] = r.sensor_fps;
  d["input_rate_ok"] = r.input_rate_ok;
  d["cycles_per_frame"] = r.cycles_per_frame;
  d["fps"] = r.fps;
  d["keeps_up"] = r.keeps_up;
  d["limiting_stage"] = r.limiting_stage;
  d["last_pixel_cycle"] = r.last_pixel_cycle;
  d["front_end_done_cycle"] = r.front_end_done_cycle;
  d["dp_done_cycle"] = r.dp_done_cycle;
  d["matched_cycle"] = r.matched_cycle;
  d["output_done_cycle"] = r.output_done_cycle;
  d["latency_cycles"] = r.latency_cycles;
  d["latency_lines"] = r.latency_lines;
  d["latency_us"] = r.latency_us;
  d["output_latency_cycles"] = r.output_latency_cycles;
  d["output_latency_us"] = r.output_latency_us;
  py::list stages, fifos, buffers;
  py::dict stall;
  for (const hdl::StageReport& s : r.stages) {
    py::dict e;
    e["name"] = s.name;
    e["clock"] = s.clock;
    e["busy_cycles"] = s.busy_cycles;
    e["stall_cycles"] = s.stall_cycles;
    e["hazard_cycles"] = s.hazard_cycles;
    e["first_active"] = s.first_active;
    e["last_active"] = s.last_active;
    e["period_cycles"] = s.period_cycles;
    stages.append(e);
    stall[py::str(s.name)] = s.stall_cycles + s.hazard_cycles;
  }
  py::dict fifo_hw, fifo_req;
  for (const hdl::FifoReport& f : r.fifos) {
    py::dict e;
    e["name"] = f.name;
    e["depth"] = f.depth;
    e["width_bits"] = f.width_bits;
    e["high_water"] = f.high_water;
    e["required_depth"] = f.required_depth;
    e["stall_cycles"] = f.stall_cycles;
    fifos.append(e);
    fifo_hw[py::str(f.name)] = f.high_water;
    fifo_req[py::str(f.name)] = f.required_depth;
  }
  py::dict memory_bits;
  for (const hdl::BufferReport& b : r.buffers) {
    py::dict e;
    e["name"] = b.name;
    e["stage"] = b.stage;
    e["instances"] = b.instances;
    e["width_bits"] = b.width_bits;
    e["depth"] = b.depth;
    e["true_dual_port"] = b.true_dual_port;
    e["bits"] = b.bits;
    e["lutram"] = b.lutram;
    e["bram18"] = b.bram18;
    e["bram36"] = b.bram36;
    e["bram18_units"] = b.bram18_units;
    e["peak_used"] = b.peak_used;
    e["formula"] = b.formula;
    buffers.append(e);
    memory_bits[py::str(b.name)] = b.bits;
  }
  d["stages"] = stages;
  d["stall_cycles"] = stall;
  d["fifos"] = fifos;
  d["fifo_high_water"] = fifo_hw;
  d["fifo_required_depth"] = fifo_req;
  d["buffers"] = buffers;
  d["memory_bits"] = memory_bits;
  d["on_chip_bits"] = r.on_chip_bits;
  d["bram18_units"] = r.bram18_units;
  d["bram36"] = r.bram36;
  d["bram36_available"] = r.bram36_available;
  d["fits"] = r.fits;
  d["left"] = ViewDict(r.left);
  d["right"] = ViewDict(r.right);
  d["sampled_rows"] = r.sampled_rows;
  d["dp_model_cells"] = r.dp_model_cells;
  d["dp_left_edges"] = r.dp_left_edges;
  d["dp_right_edges"] = r.dp_right_edges;
  d["dp_cells"] = r.dp_cells;
  d["workload"] = WorkloadDict(r.workload);
  d["cpu_cycles"] = r.cpu_cycles;
  d["cpu_busy_s"] = r.cpu_busy_s;
  d["ddr_bytes_per_frame"] = r.ddr_bytes_per_frame;
  d["simulated_cycles"] = r.simulated_cycles;
  d["ticked_cycles"] = r.ticked_cycles;
  d["warnings"] = r.warnings;
  if (!r.left_segments.empty() || !r.right_segments.empty()) {
    d["left_segments"] = SegmentArrays(r.left_segments, r.work_channels);
    d["right_segments"] = SegmentArrays(r.right_segments, r.work_channels);
  }
  return d;
}

hdl::SceneStats SceneFrom(const py::dict& d) {
  hdl::SceneStats s;
  for (const auto& kv : d) {
    const std::string k = py::str(kv.first);
    const double v = py::cast<double>(kv.second);
    if (k == "raw_runs_per_row") s.raw_runs_per_row = v;
    else if (k == "runs_per_row") s.runs_per_row = v;
    else if (k == "pairs_per_run") s.pairs_per_run = v;
    else if (k == "merges_per_row") s.merges_per_row = v;
    else if (k == "hops_per_run") s.hops_per_run = v;
    else if (k == "segments") s.segments = v;
    else if (k == "matchable") s.matchable = v;
    else if (k == "dp_left_edges_per_row") s.dp_left_edges_per_row = v;
    else if (k == "dp_cells_per_row") s.dp_cells_per_row = v;
    else if (k == "closes_at_end") s.closes_at_end = v;
    else if (k == "texture_run_density") s.texture_run_density = v;
    else
      throw TypeMismatch("scene: unknown statistic '" + k +
                         "'; allowed: raw_runs_per_row, runs_per_row, pairs_per_run, merges_per_row, hops_per_run, "
                         "segments, matchable, dp_left_edges_per_row, dp_cells_per_row, closes_at_end, "
                         "texture_run_density");
  }
  return s;
}

py::dict SceneDict(const hdl::SceneStats& s) {
  py::dict d;
  d["raw_runs_per_row"] = s.raw_runs_per_row;
  d["runs_per_row"] = s.runs_per_row;
  d["pairs_per_run"] = s.pairs_per_run;
  d["merges_per_row"] = s.merges_per_row;
  d["hops_per_run"] = s.hops_per_run;
  d["segments"] = s.segments;
  d["matchable"] = s.matchable;
  d["dp_left_edges_per_row"] = s.dp_left_edges_per_row;
  d["dp_cells_per_row"] = s.dp_cells_per_row;
  d["closes_at_end"] = s.closes_at_end;
  d["texture_run_density"] = s.texture_run_density;
  return d;
}

}  // namespace

void BindHw(py::module_& m) {
  py::class_<HwOptions> o(m, "HwOptions", "Options of the hardware model (hdl_model/include/segstereo/hdl/options.hpp).");
  o.def(py::init<>())
      .def_readwrite("preset", &HwOptions::preset)
      .def_readwrite("clock_hz", &HwOptions::clock_hz)
      .def_readwrite("ppc", &HwOptions::ppc)
      .def_readwrite("partial_beats", &HwOptions::partial_beats)
      .def_readwrite("hblank", &HwOptions::hblank)
      .def_readwrite("vblank", &HwOptions::vblank)
      .def_readwrite("sensor_fps", &HwOptions::sensor_fps)
      .def_readwrite("segmenter", &HwOptions::segmenter)
      .def_readwrite("min_segment_fraction", &HwOptions::min_segment_fraction)
      .def_readwrite("input_fifo_depth", &HwOptions::input_fifo_depth)
      .def_readwrite("beat_fifo_depth", &HwOptions::beat_fifo_depth)
      .def_readwrite("raw_run_fifo_depth", &HwOptions::raw_run_fifo_depth)
      .def_readwrite("run_fifo_depth", &HwOptions::run_fifo_depth)
      .def_readwrite("segment_fifo_depth", &HwOptions::segment_fifo_depth)
      .def_readwrite("dp_row_queue_depth", &HwOptions::dp_row_queue_depth)
      .def_readwrite("merge_cycles", &HwOptions::merge_cycles)
      .def_readwrite("overlap_end_of_row", &HwOptions::overlap_end_of_row)
      .def_readwrite("label_slots", &HwOptions::label_slots)
      .def_readwrite("max_runs_per_row", &HwOptions::max_runs_per_row)
      .def_readwrite("axi_bits", &HwOptions::axi_bits)
      .def_readwrite("sampled_rows", &HwOptions::sampled_rows)
      .def_readwrite("candidates", &HwOptions::candidates)
      .def_readwrite("max_skip", &HwOptions::max_skip)
      .def_readwrite("min_run_fraction", &HwOptions::min_run_fraction)
      .def_readwrite("slack", &HwOptions::slack)
      .def_readwrite("min_disparity", &HwOptions::min_disparity)
      .def_readwrite("max_disparity", &HwOptions::max_disparity)
      .def_readwrite("census", &HwOptions::census)
      .def_property(
          "dp_engine", [](const HwOptions& h) { return std::string(hdl::DpEngineName(h.dp_engine)); },
          [](HwOptions& h, const std::string& v) { h.dp_engine = hdl::ParseDpEngine(v); })
      .def_readwrite("dp_cells_per_clock", &HwOptions::dp_cells_per_clock)
      .def_readwrite("dp_row_overhead", &HwOptions::dp_row_overhead)
      .def_readwrite("cpu_clock_hz", &HwOptions::cpu_clock_hz)
      .def_readwrite("cpu_cores", &HwOptions::cpu_cores)
      .def_readwrite("cpu_parallel_efficiency", &HwOptions::cpu_parallel_efficiency)
      .def_readwrite("cpu_cycles_per_cell", &HwOptions::cpu_cycles_per_cell)
      .def_readwrite("cpu_cycles_per_edge", &HwOptions::cpu_cycles_per_edge)
      .def_readwrite("cpu_cycles_per_run", &HwOptions::cpu_cycles_per_run)
      .def_readwrite("cpu_cycles_per_segment", &HwOptions::cpu_cycles_per_segment)
      .def_readwrite("cpu_cycles_per_unit", &HwOptions::cpu_cycles_per_unit)
      .def_readwrite("cpu_cycles_per_point", &HwOptions::cpu_cycles_per_point)
      .def_readwrite("cpu_cycles_per_graph_edge", &HwOptions::cpu_cycles_per_graph_edge)
      .def_readwrite("cpu_cycles_per_selection", &HwOptions::cpu_cycles_per_selection)
      .def_readwrite("cpu_cycles_per_frame", &HwOptions::cpu_cycles_per_frame)
      .def_readwrite("paint_output", &HwOptions::paint_output)
      .def_readwrite("paint_row_overhead", &HwOptions::paint_row_overhead)
      .def_readwrite("bram36_available", &HwOptions::bram36_available)
      .def_readwrite("lutram_max_bits", &HwOptions::lutram_max_bits)
      .def_readwrite("lutram_max_depth", &HwOptions::lutram_max_depth)
      .def_readwrite("keep_segments", &HwOptions::keep_segments)
      .def_readwrite("max_cycles", &HwOptions::max_cycles)
      .def("check", &HwOptions::Check, "Raises ValueError naming the first field out of range.")
      .def_property_readonly_static("fields", [](py::object) { return OptionFields(); });

  m.def("hw_preset_names", &hdl::PresetNames, "Names of the hardware presets.");
  m.def(
      "hw_preset",
      [](const std::string& name) {
        const hdl::HwPreset p = hdl::Preset(name);
        py::dict d;
        d["name"] = p.name;
        d["description"] = p.description;
        d["clock_min_hz"] = p.clock_min_hz;
        d["clock_max_hz"] = p.clock_max_hz;
        d["ppc_max"] = p.ppc_max;
        d["options"] = p.options;
        return d;
      },
      py::arg("name"), "A preset: {'name', 'description', 'clock_min_hz', 'clock_max_hz', 'ppc_max', 'options'}.");
  m.def("hw_hardware_segmenter_options", &hdl::HardwareSegmenterOptions,
        "The segmenter settings of the hardware (the matcher's, without adjacency lists and spans).");
  m.def(
      "hw_measure_workload",
      [](const py::object& left, const py::object& right, const HwOptions& options) {
        auto [l, r] = ToInputPair(left, right, "left", "right");
        FrameWorkload w;
        {
          py::gil_scoped_release release;
          w = hdl::MeasureWorkload(l.view, r.view, options);
        }
        return WorkloadDict(w);
      },
      py::arg("left"), py::arg("right"), py::arg("options"),
      "The correspondence workload of the software matcher on this pair (runs StereoMatcher).");
  m.def(
      "hw_simulate",
      [](const py::object& left, const py::object& right, const HwOptions& options, const py::object& workload) {
        auto [l, r] = ToInputPair(left, right, "left", "right");
        FrameWorkload w;
        const bool given = !workload.is_none();
        if (given) w = WorkloadFrom(py::cast<py::dict>(workload));
        HwReport rep;
        {
          py::gil_scoped_release release;
          rep = hdl::Simulate(l.view, r.view, options, given ? &w : nullptr);
        }
        return ReportDict(std::move(rep));
      },
      py::arg("left"), py::arg("right"), py::arg("options"), py::arg("workload") = py::none(),
      "Cycle-level simulation of the pipeline on a stereo pair; returns the report as a dict.");
  m.def(
      "hw_estimate",
      [](int width, int height, int channels, int sample_bits, const HwOptions& options, const py::dict& scene,
         const py::object& workload) {
        FrameWorkload w;
        const bool given = !workload.is_none();
        if (given) w = WorkloadFrom(py::cast<py::dict>(workload));
        return ReportDict(hdl::Estimate(width, height, channels, sample_bits, options, SceneFrom(scene),
                                        given ? &w : nullptr));
      },
      py::arg("width"), py::arg("height"), py::arg("channels"), py::arg("sample_bits"), py::arg("options"),
      py::arg("scene") = py::dict(), py::arg("workload") = py::none(),
      "Analytic estimate of the report (no simulation).");
  m.def(
      "hw_scene_stats",
      [](int width, int height, const HwOptions& options, const py::dict& given) {
        return SceneDict(hdl::CompleteSceneStats(SceneFrom(given), options, width, height));
      },
      py::arg("width"), py::arg("height"), py::arg("options"), py::arg("given") = py::dict(),
      "The scene statistics the estimate uses (given ones completed with the defaults).");
  m.def(
      "hw_map_to_bram",
      [](std::int64_t width_bits, std::int64_t depth, bool true_dual_port) {
        const hdl::BramMapping b = hdl::MapToBram(width_bits, depth, true_dual_port);
        return py::make_tuple(b.bram18, b.bram36);
      },
      py::arg("width_bits"), py::arg("depth"), py::arg("true_dual_port") = false,
      "(RAMB18 blocks, RAMB36 blocks) for a memory of depth words of width_bits bits.");
}

}  // namespace segstereo::py_bind
