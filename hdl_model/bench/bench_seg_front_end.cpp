// Verilator testbench of rtl/seg_front_end.v: the RTL and the C++ model's
// front end (input FIFO, filter with smoothing 0, beat FIFO, run detector,
// raw run FIFO, transition absorber, run FIFO, at the same depths) run in
// lockstep under random valid gaps on the input and random back-pressure on
// the output. Every cycle both must accept the same input beat and emit the
// same run record; the frames must end on the same cycle. Then the RTL's run
// stream goes through the model's linker and closer, and the segments must
// equal LineSegmenter's. Exit code 0 = pass.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "bench_util.hpp"
#include "segstereo/hdl/channel.hpp"
#include "segstereo/hdl/descriptor_writer.hpp"
#include "segstereo/hdl/line_filter_stage.hpp"
#include "segstereo/hdl/options.hpp"
#include "segstereo/hdl/run_detector.hpp"
#include "segstereo/hdl/run_linker.hpp"
#include "segstereo/hdl/segment_closer.hpp"
#include "segstereo/hdl/transition_absorber.hpp"
#include "segstereo/io.hpp"
#include "segstereo/segmenter.hpp"
#include VTOP_HEADER

using namespace segstereo;
using hdl::Channel;
using hdl::PixelBeat;
using hdl::RunRecord;

namespace {

constexpr int kP = BENCH_P, kIC = BENCH_IC, kColour = BENCH_COLOUR, kAbsorb = BENCH_ABSORB;
constexpr int kC = (kIC == 3 && kColour) ? 3 : 1;
const bench::Layout kL{kP, kC, 12, 12, 4};

struct Result {
  bool ok = true;
  std::int64_t cycles = 0, runs = 0, stalls = 0;
  std::vector<RunRecord> stream;
};

Result Run(const Image<std::uint8_t>& img, int t_run, int t_step, double p_valid, double p_ready, std::uint64_t seed,
           const std::string& what) {
  Result res;
  const std::vector<PixelBeat> beats = bench::Beats(img, kP);
  auto top = std::make_unique<VTOP>();
  top->t_run = static_cast<std::uint16_t>(t_run);
  top->t_step = static_cast<std::uint16_t>(t_step);
  top->rst = 1;
  top->in_valid = 0;
  top->out_ready = 0;
  for (int i = 0; i < 2; ++i) {
    top->clk = 0;
    top->eval();
    top->clk = 1;
    top->eval();
  }
  top->rst = 0;
  // The model's chain, as hdl_model/src/simulator.cpp wires it.
  Channel<PixelBeat> in_fifo("in", D_IN), beat_fifo("beat", D_BEAT);
  Channel<RunRecord> raw_fifo("raw", D_RAW), run_fifo("run", D_RUN);
  hdl::LineFilterStage filter(img.width(), img.height(), kIC, kColour != 0, 0, kP);
  hdl::RunDetector det(kC, t_run, t_step);
  hdl::TransitionAbsorber abs(kC, kAbsorb != 0);
  bench::Rng rng(seed);
  std::size_t next = 0;
  std::int64_t idle = 0, model_out = 0;
  for (std::int64_t t = 0; idle < 64; ++t) {
    const bool offer = next < beats.size() && rng.Chance(p_valid);
    const bool ready = rng.Chance(p_ready);
    // RTL: drive, settle, sample, clock.
    top->in_valid = offer;
    if (offer) bench::PackBeat(beats[next], kIC, kL, top->in_data);
    top->out_ready = ready;
    top->clk = 0;
    top->eval();
    const bool rtl_out = top->out_valid && ready;
    const RunRecord rtl_run = rtl_out ? bench::UnpackRun(top->out_data, kL) : RunRecord{};
    const bool rtl_in = offer && top->in_ready;
    top->clk = 1;
    top->eval();
    // Model: downstream first.
    bool m_out = false;
    RunRecord m_run;
    if (ready && run_fifo.CanPop()) {
      m_run = run_fifo.Pop();
      m_out = true;
    }
    abs.Tick(t, raw_fifo, run_fifo);
    det.Tick(t, beat_fifo, raw_fifo);
    filter.Tick(t, in_fifo, beat_fifo);
    const bool m_in = offer && in_fifo.CanPush();
    if (m_in) in_fifo.Push(beats[next]);
    if (rtl_in != m_in) {
      std::printf("FAIL %s: cycle %lld: input accepted by RTL %d, model %d\n", what.c_str(), static_cast<long long>(t),
                  rtl_in, m_in);
      res.ok = false;
      return res;
    }
    if (offer && !rtl_in) ++res.stalls;
    if (rtl_in) ++next;
    if (rtl_out != m_out || (rtl_out && !bench::SameRun(rtl_run, m_run, kC, kL.yb))) {
      std::printf("FAIL %s: cycle %lld: RTL %s, model %s\n", what.c_str(), static_cast<long long>(t),
                  rtl_out ? bench::Describe(rtl_run).c_str() : "-", m_out ? bench::Describe(m_run).c_str() : "-");
      res.ok = false;
      return res;
    }
    if (rtl_out) {
      res.stream.push_back(rtl_run);
      res.cycles = t + 1;
      ++res.runs;
      idle = 0;
    } else if (next == beats.size()) {
      ++idle;
    }
    model_out += m_out;
  }
  if (next != beats.size() || res.stream.empty() || !res.stream.back().last_in_frame) {
    std::printf("FAIL %s: the frame did not complete (%zu of %zu beats in)\n", what.c_str(), next, beats.size());
    res.ok = false;
  }
  return res;
}

// The RTL's runs through the model's linker and closer, against LineSegmenter.
bool CheckSegments(const Image<std::uint8_t>& img, const std::vector<RunRecord>& runs, int t_run, int t_step,
                   const std::string& what) {
  SegmenterOptions so = hdl::HardwareSegmenterOptions();
  so.smoothing = 0;
  so.colour = kColour != 0;
  so.absorb_transitions = kAbsorb != 0;
  so.run_threshold = t_run;
  so.step_threshold = t_step;
  const Segmentation sw = SegmentImage(img.view(), so);
  hdl::BackEndState st;
  hdl::LinkerConfig lc;
  lc.channels = kC;
  lc.t_link = so.link_threshold;
  lc.sampled.assign(static_cast<std::size_t>(img.height()), false);
  hdl::RunLinker linker(lc, st);
  hdl::SegmentCloser closer(img.height(), kC, so.min_segment_area, st);
  Channel<RunRecord> in("runs", 0);
  Channel<hdl::CapturedRow> dp("dp", 0);
  Channel<Segment> segs("segs", 0);
  hdl::DescriptorWriter writer(1, true);
  for (const RunRecord& r : runs) in.Push(r);
  for (std::int64_t t = 0; !(closer.finished() && segs.empty() && writer.Idle(t)); ++t) {
    writer.Tick(t, segs);
    closer.Tick(t, linker, segs);
    linker.Tick(t, in, dp, closer);
    if (t > 100000000) return false;
  }
  const std::vector<Segment>& hw = writer.segments();
  if (hw.size() != sw.segments.size()) {
    std::printf("FAIL %s: %zu segments from the RTL's runs, LineSegmenter %zu\n", what.c_str(), hw.size(),
                sw.segments.size());
    return false;
  }
  for (std::size_t i = 0; i < hw.size(); ++i) {
    const Segment &a = hw[i], &b = sw.segments[i];
    bool same = a.id == b.id && a.y0 == b.y0 && a.y1 == b.y1 && a.x_min == b.x_min && a.x_max == b.x_max &&
                a.area == b.area && a.sum_x == b.sum_x && a.sum_y == b.sum_y && a.run_count == b.run_count &&
                a.small == b.small;
    for (int c = 0; c < kC; ++c)
      same = same && a.sum[static_cast<std::size_t>(c)] == b.sum[static_cast<std::size_t>(c)] &&
             a.sum_sq[static_cast<std::size_t>(c)] == b.sum_sq[static_cast<std::size_t>(c)];
    if (!same) {
      std::printf("FAIL %s: segment %zu differs (area %lld vs %lld)\n", what.c_str(), i,
                  static_cast<long long>(a.area), static_cast<long long>(b.area));
      return false;
    }
  }
  return true;
}

Image<std::uint8_t> RealCrop() {
  const char* root = std::getenv("SEGSTEREO_DATA");
  if (!root) return {};
  try {
    const LoadedImage li = ReadImage(std::string(root) + "/middlebury2014_Q/Adirondack/im0.png");
    if (li.type != PixelType::kU8 || li.u8.channels() != 3) return {};
    const int h = 24, y0 = 200, w = li.u8.width();
    Image<std::uint8_t> out(w, h, kIC);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::uint8_t* p = &li.u8.at(x, y0 + y, 0);
        if (kIC == 3) {
          for (int k = 0; k < 3; ++k) out.at(x, y, k) = p[k];
        } else {
          out.at(x, y, 0) = static_cast<std::uint8_t>((p[0] + 2 * p[1] + p[2] + 2) >> 2);
        }
      }
    return out;
  } catch (const std::exception&) {
    return {};
  }
}

}  // namespace

int main(int argc, char** argv) {
  Verilated::commandArgs(argc, argv);
  struct Pattern {
    double valid, ready;
  };
  const Pattern patterns[] = {{1.0, 1.0}, {0.6, 0.9}, {0.9, 0.3}, {0.35, 0.5}};
  std::vector<std::pair<std::string, Image<std::uint8_t>>> pictures;
  const int sizes[][2] = {{97, 23}, {8, 5}, {1, 3}, {33, 1}};
  for (int kind = 0; kind < 4; ++kind)
    for (const auto& s : sizes)
      pictures.emplace_back("kind " + std::to_string(kind) + " " + std::to_string(s[0]) + "x" + std::to_string(s[1]),
                            bench::Picture(s[0], s[1], kIC, kind, static_cast<std::uint64_t>(kind * 31 + s[0])));
  Image<std::uint8_t> real = RealCrop();
  if (!real.empty()) pictures.emplace_back("Adirondack Q rows 200-223", std::move(real));
  else std::printf("note: no SEGSTEREO_DATA Middlebury image; synthetic pictures only\n");
  int failures = 0, runs = 0;
  std::int64_t cycles = 0, records = 0, stalls = 0;
  for (const auto& [name, img] : pictures) {
    for (const auto& th : {std::pair<int, int>{12, 6}, {20, 30}}) {
      for (std::size_t k = 0; k < std::size(patterns); ++k) {
        const std::string what = name + ", T " + std::to_string(th.first) + "/" + std::to_string(th.second) +
                                 ", valid " + std::to_string(patterns[k].valid) + " ready " +
                                 std::to_string(patterns[k].ready);
        const Result r = Run(img, th.first, th.second, patterns[k].valid, patterns[k].ready, k * 7 + 1, what);
        ++runs;
        if (!r.ok) {
          ++failures;
          continue;
        }
        cycles += r.cycles;
        records += r.runs;
        stalls += r.stalls;
        if (k == 0 && !CheckSegments(img, r.stream, th.first, th.second, what)) ++failures;
      }
    }
  }
  std::printf("seg_front_end P=%d IC=%d colour=%d absorb=%d depths %d/%d/%d/%d: %d runs, %lld cycles, %lld run "
              "records, %lld input stall cycles, identical cycle by cycle; segments = LineSegmenter: %s\n",
              kP, kIC, kColour, kAbsorb, D_IN, D_BEAT, D_RAW, D_RUN, runs, static_cast<long long>(cycles),
              static_cast<long long>(records), static_cast<long long>(stalls), failures ? "NO" : "yes");
  std::printf("%s\n", failures ? "FAILED" : "PASSED");
  return failures ? 1 : 0;
}
