#include "segstereo/hdl/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "segstereo/hdl/correspondence_engine.hpp"
#include "segstereo/scanline_matcher.hpp"
#include "segstereo/hdl/descriptor_writer.hpp"
#include "segstereo/hdl/disparity_output.hpp"
#include "segstereo/hdl/label_table.hpp"
#include "segstereo/hdl/line_filter_stage.hpp"
#include "segstereo/hdl/pixel_source.hpp"
#include "segstereo/hdl/presets.hpp"
#include "segstereo/hdl/run_detector.hpp"
#include "segstereo/hdl/run_linker.hpp"
#include "segstereo/hdl/segment_closer.hpp"
#include "segstereo/hdl/transition_absorber.hpp"

namespace segstereo::hdl {

LineTiming ComputeLineTiming(const HwOptions& o, int width, int height) {
  LineTiming lt;
  lt.beats_per_row = (width + o.ppc - 1) / o.ppc;
  if (o.sensor_fps > 0) {
    const double per_line = o.clock_hz / (o.sensor_fps * (height + o.vblank));
    lt.line_cycles = static_cast<std::int64_t>(std::floor(per_line));
    if (lt.line_cycles < lt.beats_per_row) {
      lt.input_rate_ok = false;  // the sensor delivers pixels faster than ppc per clock can take
      lt.line_cycles = lt.beats_per_row;
    }
  } else {
    lt.line_cycles = lt.beats_per_row + o.hblank;
  }
  lt.frame_cycles = lt.line_cycles * (height + o.vblank);
  return lt;
}

std::vector<bool> SampledRows(int height, int sampled_rows) {
  std::vector<bool> s(static_cast<std::size_t>(height), false);
  for (std::int32_t y : SampledRowPositions(height, sampled_rows)) s[static_cast<std::size_t>(y)] = true;  // StereoMatcher's rows
  return s;
}

std::int64_t MatcherMinArea(const HwOptions& o, int width, int height) {
  const double area = static_cast<double>(width) * static_cast<double>(height);
  return std::max<std::int64_t>(o.segmenter.min_segment_area,
                                static_cast<std::int64_t>(std::ceil(o.min_segment_fraction * area)));
}

namespace {

struct Params {
  int width = 0, height = 0, ppc = 1, in_channels = 3, work_channels = 3;
  std::int64_t line_cycles = 0;
  std::int64_t t_run = 0, t_step = 0, t_link = 0, min_area = 0;
  int descriptor_beats = 1;
  std::vector<bool> sampled;
};

std::int64_t ScaleThreshold(int t, int input_max) { return (static_cast<std::int64_t>(t) * input_max + 127) / 255; }

int Depth(int configured, bool unbounded) { return unbounded ? 0 : configured; }

// One view's front end and back end.
struct ViewPipeline {
  PixelSource src;
  Channel<PixelBeat> in_fifo;
  LineFilterStage filter;
  Channel<PixelBeat> beat_fifo;
  RunDetector det;
  Channel<RunRecord> raw_fifo;
  TransitionAbsorber abs;
  Channel<RunRecord> run_fifo;
  BackEndState st;
  RunLinker linker;
  SegmentCloser closer;
  Channel<Segment> seg_fifo;
  DescriptorWriter writer;
  Channel<CapturedRow> dp_queue;

  ViewPipeline(const ImageView& image, const HwOptions& o, const Params& p, bool unbounded, bool run_map,
               const std::string& view)
      : src(image, p.ppc, p.line_cycles),
        in_fifo("input FIFO (" + view + ")", Depth(o.input_fifo_depth, unbounded)),
        filter(p.width, p.height, src.channels(), o.segmenter.colour, o.segmenter.smoothing, p.ppc),
        beat_fifo("beat FIFO (" + view + ")", Depth(o.beat_fifo_depth, unbounded)),
        det(filter.work_channels(), p.t_run, p.t_step),
        raw_fifo("raw run FIFO (" + view + ")", Depth(o.raw_run_fifo_depth, unbounded)),
        abs(filter.work_channels(), o.segmenter.absorb_transitions),
        run_fifo("run FIFO (" + view + ")", Depth(o.run_fifo_depth, unbounded)),
        linker(LinkerConfig{filter.work_channels(), p.t_link, o.segmenter.connectivity == 8 ? 1 : 0, o.merge_cycles,
                            o.overlap_end_of_row, p.sampled, run_map},
               st),
        closer(p.height, filter.work_channels(), p.min_area, st),
        seg_fifo("closed-segment FIFO (" + view + ")", Depth(o.segment_fifo_depth, unbounded)),
        writer(p.descriptor_beats, o.keep_segments),
        dp_queue("DP row queue (" + view + ")", Depth(o.dp_row_queue_depth, unbounded)) {}

  void Tick(std::int64_t t) {
    writer.Tick(t, seg_fifo);
    closer.Tick(t, linker, seg_fifo);
    linker.Tick(t, run_fifo, dp_queue, closer);
    abs.Tick(t, raw_fifo, run_fifo);
    det.Tick(t, beat_fifo, raw_fifo);
    filter.Tick(t, in_fifo, beat_fifo);
    src.Tick(t, in_fifo);
  }
  bool Done(std::int64_t t) const { return closer.finished() && seg_fifo.empty() && writer.Idle(t); }
  // Nothing can happen before NextEvent() unless new input arrives.
  // (A busy linker or writer is timed: NextEvent() knows when it acts.)
  bool Quiet() const {
    return in_fifo.empty() && beat_fifo.empty() && raw_fifo.empty() && run_fifo.empty() && seg_fifo.empty() &&
           filter.Idle() && det.Idle() && abs.Idle() && !closer.active() && !closer.CanStart(linker);
  }
  std::int64_t NextEvent(std::int64_t t) const {
    std::int64_t n = src.NextDue();
    if (!linker.Idle(t)) n = std::min(n, linker.NextEvent(t));
    if (!writer.Idle(t)) n = std::min(n, writer.NextEvent(t));
    return std::max(n, t + 1);
  }
};

struct PassResult {
  std::int64_t cycles = 0, ticked = 0;
  std::int64_t last_pixel = 0, overflow = 0;
  std::int64_t fe_done = 0, dp_done = 0, matched = 0, output_done = -1;
  std::vector<StageReport> stages;
  std::vector<FifoReport> fifos;
  ViewStats left, right;
  DpRowCost dp_model;
  double dp_cells = 0;
  int dp_peak_edges = 0;
  FrameWorkload workload;
  double cpu_cycles = 0;
  std::int64_t descriptor_bits_total = 0;
  std::vector<Segment> left_segments, right_segments;
};

ViewStats Stats(const ViewPipeline& v) {
  ViewStats s;
  s.raw_runs = v.det.runs();
  s.runs = v.linker.runs();
  s.pairs = v.linker.pairs();
  s.merges = v.st.merges;
  s.find_hops = v.st.find_hops;
  s.segments = v.closer.segments();
  s.peak_runs_per_row = v.st.peak_runs_per_row;
  s.peak_live_labels = v.st.labels.peak_live();
  s.label_slots_used = v.st.labels.slots_used();
  s.peak_closes_per_row = v.closer.peak_closes_per_row();
  s.closes_at_end = v.closer.closes_at_end();
  return s;
}

StageReport Stage(const std::string& name, const StageCounters& c, const char* clock = "fabric") {
  StageReport r;
  r.name = name;
  r.clock = clock;
  r.busy_cycles = c.busy;
  r.stall_cycles = c.stall;
  r.hazard_cycles = c.hazard;
  r.first_active = c.first_active;
  r.last_active = c.last_active;
  r.period_cycles = c.busy + c.hazard;
  return r;
}

template <class T>
FifoReport Fifo(const Channel<T>& ch, std::int64_t width_bits) {
  FifoReport f;
  f.name = ch.name();
  f.depth = ch.depth();
  f.width_bits = width_bits;
  f.high_water = ch.high_water();
  f.stall_cycles = ch.stall_cycles();
  return f;
}

PassResult RunPass(const ImageView& left, const ImageView& right, const HwOptions& o, const Params& p,
                   const FieldWidths& fw, bool unbounded, double cell_scale, const FrameWorkload* given,
                   std::int64_t max_cycles) {
  ViewPipeline L(left, o, p, unbounded, o.paint_output, "left");
  ViewPipeline R(right, o, p, unbounded, false, "right");
  DpEngineConfig dc;
  dc.fabric = o.dp_engine == DpEngine::kFabric;
  dc.cells_per_clock = o.dp_cells_per_clock;
  dc.row_overhead = o.dp_row_overhead;
  dc.cpu_cycles_per_cell = o.cpu_cycles_per_cell;
  dc.cpu_cycles_per_edge = o.cpu_cycles_per_edge;
  dc.cell_scale = cell_scale;
  dc.model.width = p.width;
  dc.model.channels = p.work_channels;
  const int input_max = o.segmenter.input_max > 0 ? o.segmenter.input_max : (left.type == PixelType::kU8 ? 255 : 65535);
  dc.model.intensity_scale = input_max / 255.0;
  dc.model.candidates = o.candidates;
  dc.model.min_disparity = o.min_disparity;
  dc.model.max_disparity = o.max_disparity;
  dc.model.slack = o.slack;
  dc.model.min_run_length = MinRunLength(o.min_run_fraction, p.width);
  DpUnit dp(dc);
  Processor cpu(o.clock_hz / (o.cpu_clock_hz * (1 + (o.cpu_cores - 1) * o.cpu_parallel_efficiency)));
  DisparityOutput painter(p.width, p.height, p.ppc, o.paint_row_overhead, &L.linker.run_ends(),
                          &L.linker.row_offsets());
  const std::int64_t n_sampled = std::count(p.sampled.begin(), p.sampled.end(), true);

  PassResult res;
  bool fe_done = false, job_submitted = false, painter_started = false;
  std::int64_t t = 0;
  for (;;) {
    if (!job_submitted && t > max_cycles)  // after that, the rest is a finite job and the painter
      throw InvalidArgument("hdl::Simulate: the frame did not finish within HwOptions.max_cycles = " +
                            std::to_string(max_cycles) + " cycles (a deadlock, or raise max_cycles)");
    ++res.ticked;
    painter.Tick(t);
    cpu.Tick(t);
    dp.Tick(t, L.dp_queue, R.dp_queue, cpu);
    L.Tick(t);
    R.Tick(t);
    if (!fe_done && L.Done(t) && R.Done(t)) {
      fe_done = true;
      res.fe_done = std::max(L.writer.last_write_cycle(), R.writer.last_write_cycle());
    }
    const bool dp_dispatched = dp.rows_dispatched() == n_sampled;
    if (fe_done && !job_submitted && dp_dispatched && (!dc.fabric || dp.Idle(t))) {
      FrameWorkload w;
      if (given) {
        w = *given;
        if (w.runs == 0) w.runs = L.linker.runs();
        if (w.segments == 0) w.segments = L.closer.segments() + R.closer.segments();
      } else {
        w = EstimateWorkload(L.linker.runs(), L.closer.segments() + R.closer.segments(),
                             L.closer.segments() - L.closer.small_segments(), dp.total().left_edges);
        w.dp_cells = dp.scaled_cells();
      }
      res.workload = w;
      const double job = SegmentWorkCycles(w, o);
      res.cpu_cycles = job;
      cpu.Submit(t, job, Processor::kFrame);
      job_submitted = true;
      if (dc.fabric) res.dp_done = dp.counters.last_active;
    }
    if (job_submitted && !painter_started && cpu.frame_done_cycle() >= 0) {
      res.matched = cpu.frame_done_cycle();
      if (!dc.fabric) res.dp_done = cpu.last_done(Processor::kDpRow);
      painter_started = true;
      if (o.paint_output) painter.Start(t + 1);
    }
    if (painter_started && (!o.paint_output || painter.done())) break;
    // Skip stretches in which nothing can change (blanking, the processor's job).
    std::int64_t next = t + 1;
    const bool dp_can_pop = L.dp_queue.CanPop() && R.dp_queue.CanPop() && dp.Idle(t);
    if (!dp_can_pop && L.Quiet() && R.Quiet() && !(painter.started(t) && !painter.done())) {
      next = std::min(L.NextEvent(t), R.NextEvent(t));
      if (!dp.Idle(t)) next = std::min(next, dp.NextEvent(t));
      next = std::min(next, cpu.NextEvent(t));
      if (painter_started && o.paint_output && !painter.started(t)) next = std::min(next, t + 1);
      next = std::max(next, t + 1);
      if (next == kNever) next = t + 1;
    }
    t = next;
  }
  if (!dc.fabric) res.cpu_cycles = cpu.cpu_cycles();  // the DP rows' jobs and the frame's
  res.cycles = t + 1;
  res.output_done = o.paint_output ? painter.last_beat_cycle() : -1;
  res.last_pixel = std::max(L.src.last_beat_cycle(), R.src.last_beat_cycle());
  const LineTiming lt = ComputeLineTiming(o, p.width, p.height);
  res.overflow = L.src.overflow_cycles() + R.src.overflow_cycles();

  StageReport sensor = Stage("pixel input (sensor)", L.src.counters);
  sensor.stall_cycles = res.overflow;
  sensor.period_cycles = lt.frame_cycles;  // its demand; overflow is the symptom of a slower stage
  res.stages.push_back(sensor);
  for (ViewPipeline* v : {&L, &R}) {
    const std::string name = v == &L ? " (left)" : " (right)";
    res.stages.push_back(Stage("filter" + name, v->filter.counters));
    res.stages.push_back(Stage("run detector" + name, v->det.counters));
    res.stages.push_back(Stage("transition absorber" + name, v->abs.counters));
    res.stages.push_back(Stage("linker" + name, v->linker.counters));
    res.stages.push_back(Stage("end-of-row closer" + name, v->closer.counters));
    res.stages.push_back(Stage("descriptor writer" + name, v->writer.counters));
  }
  if (dc.fabric) res.stages.push_back(Stage("DP engine (fabric)", dp.counters));
  res.stages.push_back(Stage("processor", cpu.counters, "processor"));
  if (o.paint_output) res.stages.push_back(Stage("disparity output", painter.counters));
  for (ViewPipeline* v : {&L, &R}) {
    res.fifos.push_back(Fifo(v->in_fifo, fw.input_beat));
    res.fifos.push_back(Fifo(v->beat_fifo, fw.work_beat));
    res.fifos.push_back(Fifo(v->raw_fifo, fw.raw_run));
    res.fifos.push_back(Fifo(v->run_fifo, fw.run));
    res.fifos.push_back(Fifo(v->seg_fifo, fw.descriptor));
    res.fifos.push_back(Fifo(v->dp_queue, fw.dp_row_entry));
  }
  res.left = Stats(L);
  res.right = Stats(R);
  res.left.matchable = L.closer.segments() - L.closer.small_segments();
  res.right.matchable = R.closer.segments() - R.closer.small_segments();
  res.dp_model = dp.total();
  res.dp_cells = dp.scaled_cells();
  res.dp_peak_edges = dp.peak_left_edges();
  if (o.keep_segments) {
    res.left_segments = std::move(L.writer.segments());
    res.right_segments = std::move(R.writer.segments());
  }
  return res;
}

}  // namespace

HwReport Simulate(const ImageView& left, const ImageView& right, const HwOptions& o, const FrameWorkload* workload) {
  o.Check();
  CheckInputImage(left, "hdl::Simulate: left");
  CheckInputImage(right, "hdl::Simulate: right");
  CheckSameShape(left, right, "left", "right");
  if (left.type != PixelType::kU8 && left.type != PixelType::kU16)
    throw TypeMismatch(std::string("hdl::Simulate: pixel type ") + PixelTypeName(left.type) +
                       " is not supported; allowed: uint8 or uint16");
  if (left.channels != 1 && left.channels != 3 && left.channels != 4)
    throw TypeMismatch("hdl::Simulate: " + std::to_string(left.channels) + " channels; allowed: 1, 3 or 4");
  if (left.type == PixelType::kU8 && o.segmenter.input_max > 255)
    throw InvalidArgument("HwOptions.segmenter.input_max must be at most 255 for uint8 input, got " +
                          std::to_string(o.segmenter.input_max));
  CheckFrame(o, left.width, left.height);

  Params p;
  p.width = left.width;
  p.height = left.height;
  p.ppc = o.ppc;
  p.in_channels = left.channels == 1 ? 1 : 3;
  p.work_channels = p.in_channels == 3 && o.segmenter.colour ? 3 : 1;
  const LineTiming lt = ComputeLineTiming(o, p.width, p.height);
  p.line_cycles = lt.line_cycles;
  const int input_max = o.segmenter.input_max > 0 ? o.segmenter.input_max : (left.type == PixelType::kU8 ? 255 : 65535);
  p.t_run = ScaleThreshold(o.segmenter.run_threshold, input_max);
  p.t_step = ScaleThreshold(o.segmenter.step_threshold, input_max);
  p.t_link = ScaleThreshold(o.segmenter.link_threshold, input_max);
  p.min_area = MatcherMinArea(o, p.width, p.height);
  p.sampled = SampledRows(p.height, o.sampled_rows);
  FrameFormat ff;
  ff.width = p.width;
  ff.height = p.height;
  ff.in_channels = p.in_channels;
  ff.work_channels = p.work_channels;
  ff.sample_bits = left.type == PixelType::kU8 ? 8 : 16;
  const FieldWidths fw = ComputeFieldWidths(o, ff);
  p.descriptor_beats = (fw.descriptor + o.axi_bits - 1) / o.axi_bits;
  const std::int64_t max_cycles = o.max_cycles > 0 ? o.max_cycles : 50 * lt.frame_cycles + 10000000;

  // Pass 1: unbounded FIFOs (required depths, the model's cell count).
  HwOptions o1 = o;
  o1.keep_segments = false;
  const PassResult sizing = RunPass(left, right, o1, p, fw, true, 1.0, workload, max_cycles);
  // The model counts cells on runs the matcher would still group: without a
  // workload its counts are scaled by the measured ratio.
  double scale = DefaultWorkloadRatios().cells_per_model_cell;
  if (workload && workload->dp_cells > 0 && sizing.dp_model.cells > 0)
    scale = workload->dp_cells / static_cast<double>(sizing.dp_model.cells);
  PassResult res = RunPass(left, right, o, p, fw, false, scale, workload, max_cycles);

  HwReport r;
  r.preset = o.preset;
  r.width = p.width;
  r.height = p.height;
  r.ppc = o.ppc;
  r.in_channels = p.in_channels;
  r.work_channels = p.work_channels;
  r.sample_bits = ff.sample_bits;
  r.clock_hz = o.clock_hz;
  r.dp_engine = DpEngineName(o.dp_engine);
  r.beats_per_row = lt.beats_per_row;
  r.line_cycles = lt.line_cycles;
  r.sensor_frame_cycles = lt.frame_cycles;
  r.sensor_fps = o.clock_hz / static_cast<double>(lt.frame_cycles);
  r.input_rate_ok = lt.input_rate_ok;
  r.stages = res.stages;
  r.fifos = res.fifos;
  for (std::size_t i = 0; i < r.fifos.size(); ++i) r.fifos[i].required_depth = sizing.fifos[i].high_water;
  // Throughput: the slowest stage; the sensor wins ties (then nothing limits but the input).
  r.cycles_per_frame = lt.frame_cycles;
  r.limiting_stage = "pixel input (sensor)";
  for (const StageReport& s : r.stages)
    if (s.period_cycles > r.cycles_per_frame) {
      r.cycles_per_frame = s.period_cycles;
      r.limiting_stage = s.name;
    }
  r.fps = o.clock_hz / static_cast<double>(r.cycles_per_frame);
  r.keeps_up = lt.input_rate_ok && res.overflow == 0 && r.cycles_per_frame == lt.frame_cycles;
  // The input itself is too slow when the sensor's pixels come faster than
  // ppc per clock (then the sensor's period above is the fastest line the
  // input takes, and it is the limit unless another stage is slower still).
  if (!lt.input_rate_ok && r.cycles_per_frame == lt.frame_cycles)
    r.limiting_stage = "pixel input (ppc x clock below the sensor's pixel rate)";
  else if (res.overflow > 0 && r.cycles_per_frame == lt.frame_cycles)
    r.limiting_stage = "input FIFO depth (bursts overflow it; the required depth is in the FIFO table)";
  r.last_pixel_cycle = res.last_pixel;
  r.front_end_done_cycle = res.fe_done;
  r.dp_done_cycle = res.dp_done;
  r.matched_cycle = res.matched;
  r.output_done_cycle = res.output_done;
  r.latency_cycles = res.matched - res.last_pixel;
  r.latency_lines = static_cast<double>(r.latency_cycles) / static_cast<double>(lt.line_cycles);
  r.latency_us = static_cast<double>(r.latency_cycles) / o.clock_hz * 1e6;
  if (o.paint_output) {
    r.output_latency_cycles = res.output_done - res.last_pixel;
    r.output_latency_us = static_cast<double>(r.output_latency_cycles) / o.clock_hz * 1e6;
  }
  // Memory: the configured buffers, with the observed use.
  r.buffers = PlanMemory(o, ff);
  for (BufferReport& b : r.buffers) {
    if (b.name == "label table (union-find)" || b.name == "descriptor accumulators" || b.name == "free list")
      b.peak_used = std::max(res.left.peak_live_labels, res.right.peak_live_labels);
    else if (b.name == "run tables")
      b.peak_used = std::max(res.left.peak_runs_per_row, res.right.peak_runs_per_row);
    else if (b.name == "DP traceback" || b.name == "DP edge buffers")
      b.peak_used = res.dp_peak_edges;
    else
      for (const FifoReport& f : r.fifos)
        if (f.name.rfind(b.name, 0) == 0) b.peak_used = std::max(b.peak_used, f.high_water);
  }
  const MemoryTotals mt = SumMemory(r.buffers);
  r.on_chip_bits = mt.bits;
  r.bram18_units = mt.bram18_units;
  r.bram36 = mt.bram36;
  r.bram36_available = o.bram36_available;
  r.left = res.left;
  r.right = res.right;
  r.sampled_rows = std::count(p.sampled.begin(), p.sampled.end(), true);
  r.dp_model_cells = res.dp_model.cells;
  r.dp_left_edges = res.dp_model.left_edges;
  r.dp_right_edges = res.dp_model.right_edges;
  r.dp_cells = res.dp_cells;
  r.workload = res.workload;
  r.cpu_cycles = res.cpu_cycles;
  r.cpu_busy_s = res.cpu_cycles / o.cpu_clock_hz;
  const std::int64_t run_map_bits = static_cast<std::int64_t>(fw.x + fw.id);
  r.ddr_bytes_per_frame = ((res.left.segments + res.right.segments) * fw.descriptor + res.left.runs * run_map_bits + 7) / 8;
  r.simulated_cycles = sizing.cycles + res.cycles;
  r.ticked_cycles = sizing.ticked + res.ticked;
  // Warnings and fit.
  const int slots = LabelSlots(o, p.width), runs = RunTableDepth(o, p.width);
  const int peak_labels = std::max(res.left.peak_live_labels, res.right.peak_live_labels);
  const int peak_runs = std::max(res.left.peak_runs_per_row, res.right.peak_runs_per_row);
  r.fits = r.bram36 <= o.bram36_available && peak_labels <= slots && peak_runs <= runs;
  if (!o.preset.empty()) {
    const std::vector<std::string> pw = PresetWarnings(Preset(o.preset), o);
    r.warnings.insert(r.warnings.end(), pw.begin(), pw.end());
  }
  if (!lt.input_rate_ok)
    r.warnings.push_back("the sensor's pixel rate (" + std::to_string(o.sensor_fps) +
                         " fps) exceeds ppc x clock: the input alone cannot keep up; simulated at the fastest line");
  if (res.overflow > 0)
    r.warnings.push_back("the input FIFO overflowed for " + std::to_string(res.overflow) +
                         " cycles (a real sensor loses those pixels): raise input_fifo_depth or the throughput");
  if (peak_labels > slots)
    r.warnings.push_back("label table: " + std::to_string(peak_labels) + " live labels at the peak, only " +
                         std::to_string(slots) + " slots (label_slots)");
  if (peak_runs > runs)
    r.warnings.push_back("run tables: " + std::to_string(peak_runs) + " runs in a row, depth only " +
                         std::to_string(runs) + " (max_runs_per_row)");
  if (r.bram36 > o.bram36_available)
    r.warnings.push_back("block RAM: " + std::to_string(r.bram36) + " BRAM36 needed, " +
                         std::to_string(o.bram36_available) + " available");
  r.left_segments = std::move(res.left_segments);
  r.right_segments = std::move(res.right_segments);
  return r;
}

}  // namespace segstereo::hdl
