// Verilator testbench of rtl/seg_segmenter.v, the whole segmenter of one view
// in RTL (pixels in, descriptors out): against the C++ model's full chain
// (FIFOs, filter with smoothing 0, run detector, absorber, linker, closer,
// closed-segment FIFO, writer; overlap_end_of_row = false) under random valid
// gaps on the input. Every cycle both must accept the same beat and the
// writers must take the same descriptor; the descriptors must equal
// LineSegmenter's segments, and both must finish on the same cycle. Exit
// code 0 = pass.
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

constexpr int kP = BENCH_P, kIC = BENCH_IC, kColour = BENCH_COLOUR;
constexpr int kC = (kIC == 3 && kColour) ? 3 : 1, kAB = 20, kXB = 12, kYB = 12;
const bench::Layout kL{kP, kC, kXB, kYB, 4};

Segment Unpack(const decltype(VTOP::wr_data)& port) {
  Segment s;
  int o = 0;
  auto get = [&](int w) {
    const std::uint64_t v = bench::GetBits(port, o, w);
    o += w;
    return v;
  };
  s.id = static_cast<std::int32_t>(get(kAB));
  s.y0 = static_cast<std::int32_t>(get(kYB));
  s.y1 = static_cast<std::int32_t>(get(kYB));
  s.x_min = static_cast<std::int32_t>(get(kXB));
  s.x_max = static_cast<std::int32_t>(get(kXB));
  s.area = static_cast<std::int64_t>(get(kAB));
  for (int c = 0; c < kC; ++c) s.sum[static_cast<std::size_t>(c)] = static_cast<std::int64_t>(get(kAB + 8));
  for (int c = 0; c < kC; ++c) s.sum_sq[static_cast<std::size_t>(c)] = static_cast<std::int64_t>(get(kAB + 16));
  s.sum_x = static_cast<std::int64_t>(get(kAB + kXB));
  s.sum_y = static_cast<std::int64_t>(get(kAB + kYB));
  s.run_count = static_cast<std::int32_t>(get(kAB));
  s.small = get(1) != 0;
  return s;
}

bool Same(const Segment& a, const Segment& b) {
  bool same = a.id == b.id && a.y0 == b.y0 && a.y1 == b.y1 && a.x_min == b.x_min && a.x_max == b.x_max &&
              a.area == b.area && a.sum_x == b.sum_x && a.sum_y == b.sum_y && a.run_count == b.run_count &&
              a.small == b.small;
  for (int c = 0; c < kC; ++c)
    same = same && a.sum[static_cast<std::size_t>(c)] == b.sum[static_cast<std::size_t>(c)] &&
           a.sum_sq[static_cast<std::size_t>(c)] == b.sum_sq[static_cast<std::size_t>(c)];
  return same;
}

bool Run(const Image<std::uint8_t>& img, double p_valid, std::uint64_t seed, const std::string& what,
         std::int64_t* cycles_out, std::int64_t* segments_out) {
  SegmenterOptions so = hdl::HardwareSegmenterOptions();
  so.smoothing = 0;
  so.colour = kColour != 0;
  const std::vector<PixelBeat> beats = bench::Beats(img, kP);
  auto top = std::make_unique<VTOP>();
  top->t_run = static_cast<std::uint16_t>(so.run_threshold);
  top->t_step = static_cast<std::uint16_t>(so.step_threshold);
  top->t_link = static_cast<std::uint16_t>(so.link_threshold);
  top->min_area = static_cast<std::uint32_t>(so.min_segment_area);
  top->rst = 1;
  top->in_valid = 0;
  for (int i = 0; i < 2; ++i) {
    top->clk = 0;
    top->eval();
    top->clk = 1;
    top->eval();
  }
  top->rst = 0;
  // The model's chain (hdl_model/src/simulator.cpp, one view).
  Channel<PixelBeat> in_fifo("in", D_IN), beat_fifo("beat", D_BEAT);
  Channel<RunRecord> raw_fifo("raw", D_RAW), run_fifo("run", D_RUN);
  hdl::LineFilterStage filter(img.width(), img.height(), kIC, kColour != 0, 0, kP);
  hdl::RunDetector det(kC, so.run_threshold, so.step_threshold);
  hdl::TransitionAbsorber abs(kC, true);
  hdl::BackEndState st;
  hdl::LinkerConfig lc;
  lc.channels = kC;
  lc.t_link = so.link_threshold;
  lc.merge_cycles = 1;
  lc.overlap_end_of_row = false;
  lc.sampled.assign(static_cast<std::size_t>(img.height()), false);
  hdl::RunLinker linker(lc, st);
  hdl::SegmentCloser closer(img.height(), kC, so.min_segment_area, st);
  Channel<hdl::CapturedRow> dp("dp", 0);
  Channel<Segment> segs("segs", D_SEG);
  hdl::DescriptorWriter writer(BENCH_DB, true);
  bench::Rng rng(seed);
  std::size_t next = 0;
  std::vector<Segment> rtl_segments;
  std::int64_t t = 0, last_write = -1;
  for (; !(closer.finished() && segs.empty() && writer.Idle(t)); ++t) {
    if (t > 20000000) {
      std::printf("FAIL %s: no end\n", what.c_str());
      return false;
    }
    const bool offer = next < beats.size() && rng.Chance(p_valid);
    top->in_valid = offer;
    if (offer) bench::PackBeat(beats[next], kIC, kL, top->in_data);
    top->clk = 0;
    top->eval();
    const bool r_in = offer && top->in_ready;
    const bool r_wr = top->wr_valid;
    const Segment r_seg = r_wr ? Unpack(top->wr_data) : Segment{};
    const bool r_err = top->error;
    top->clk = 1;
    top->eval();
    const std::int64_t before = writer.written();
    writer.Tick(t, segs);
    closer.Tick(t, linker, segs);
    linker.Tick(t, run_fifo, dp, closer);
    abs.Tick(t, raw_fifo, run_fifo);
    det.Tick(t, beat_fifo, raw_fifo);
    filter.Tick(t, in_fifo, beat_fifo);
    const bool m_in = offer && in_fifo.CanPush();
    if (m_in) in_fifo.Push(beats[next]);
    const bool m_wr = writer.written() > before;
    if (r_err || r_in != m_in || r_wr != m_wr || (r_wr && !Same(r_seg, writer.segments().back()))) {
      std::printf("FAIL %s: cycle %lld: input RTL %d model %d, write RTL %d model %d%s\n", what.c_str(),
                  static_cast<long long>(t), r_in, m_in, r_wr, m_wr, r_err ? " (pointer error)" : "");
      return false;
    }
    if (r_in) ++next;
    if (r_wr) {
      rtl_segments.push_back(r_seg);
      last_write = t;
    }
  }
  const std::vector<Segment> sw = SegmentImage(img.view(), so).segments;
  if (rtl_segments.size() != sw.size()) {
    std::printf("FAIL %s: %zu segments from the RTL, LineSegmenter %zu\n", what.c_str(), rtl_segments.size(),
                sw.size());
    return false;
  }
  for (std::size_t i = 0; i < sw.size(); ++i)
    if (!Same(rtl_segments[i], sw[i])) {
      std::printf("FAIL %s: segment %zu differs from LineSegmenter's\n", what.c_str(), i);
      return false;
    }
  *cycles_out += last_write + 1;
  *segments_out += static_cast<std::int64_t>(rtl_segments.size());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Verilated::commandArgs(argc, argv);
  std::vector<std::pair<std::string, Image<std::uint8_t>>> pictures;
  for (int kind : {0, 1, 2, 3, 4, 5})
    for (const auto& s : {std::pair<int, int>{61, 23}, {128, 9}, {3, 5}})
      pictures.emplace_back("kind " + std::to_string(kind) + " " + std::to_string(s.first) + "x" +
                                std::to_string(s.second),
                            bench::Picture(s.first, s.second, kIC, kind, static_cast<std::uint64_t>(kind * 5 + s.first)));
  if (const char* root = std::getenv("SEGSTEREO_DATA")) {
    try {
      const LoadedImage li = ReadImage(std::string(root) + "/middlebury2014_Q/Motorcycle/im0.png");
      const int w = 128, h = 40, x0 = 200, y0 = 150;
      Image<std::uint8_t> crop(w, h, kIC);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const std::uint8_t* p = &li.u8.at(x0 + x, y0 + y, 0);
          if (kIC == 3) for (int k = 0; k < 3; ++k) crop.at(x, y, k) = p[k];
          else crop.at(x, y, 0) = static_cast<std::uint8_t>((p[0] + 2 * p[1] + p[2] + 2) >> 2);
        }
      pictures.emplace_back("Motorcycle Q 128x40 crop", std::move(crop));
    } catch (const std::exception&) {
    }
  }
  int failures = 0, cases = 0;
  std::int64_t cycles = 0, segments = 0;
  for (const auto& [name, img] : pictures)
    for (const double p : {1.0, 0.7, 0.3}) {
      ++cases;
      if (!Run(img, p, static_cast<std::uint64_t>(cases), name + ", valid " + std::to_string(p), &cycles, &segments))
        ++failures;
    }
  std::printf("seg_segmenter P=%d IC=%d colour=%d depths %d/%d/%d/%d/%d writer %d: %d cases, %lld cycles, %lld "
              "segments, identical cycle by cycle to the model; = LineSegmenter: %s\n",
              kP, kIC, kColour, D_IN, D_BEAT, D_RAW, D_RUN, D_SEG, BENCH_DB, cases, static_cast<long long>(cycles),
              static_cast<long long>(segments), failures ? "NO" : "yes");
  std::printf("%s\n", failures ? "FAILED" : "PASSED");
  return failures ? 1 : 0;
}
