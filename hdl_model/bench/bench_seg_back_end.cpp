// Verilator testbench of rtl/seg_back_end.v (linker, label table, closer,
// closed-segment FIFO, descriptor writer): the RTL, behind a one-entry input
// FIFO, and the C++ model's RunLinker / SegmentCloser / DescriptorWriter
// (overlap_end_of_row = false) take the same run stream with the same random
// valid gaps. Every cycle both must accept the same run and the writers must
// take the same descriptor (every field). The descriptors must equal
// LineSegmenter's segments. Exit code 0 = pass.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "bench_util.hpp"
#include "segstereo/hdl/channel.hpp"
#include "segstereo/hdl/descriptor_writer.hpp"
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
using hdl::RunRecord;

namespace {

constexpr int kC = BENCH_C, kAB = 20, kXB = 12, kYB = 12;
const bench::Layout kL{1, kC, kXB, kYB, 4};

// The descriptor layout of seg_back_end.v.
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
  s.channels = kC;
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

std::string Describe(const Segment& s) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "id %d rows %d-%d x %d-%d area %lld runs %d", s.id, s.y0, s.y1, s.x_min, s.x_max,
                static_cast<long long>(s.area), s.run_count);
  return buf;
}

SegmenterOptions Options() {
  SegmenterOptions so = hdl::HardwareSegmenterOptions();
  so.smoothing = 0;
  so.colour = kC == 3;
  return so;
}

// The runs the model's front end makes (absorption on).
std::vector<RunRecord> Runs(const Image<std::uint8_t>& img, const SegmenterOptions& so) {
  Channel<hdl::PixelBeat> beats("b", 0);
  Channel<RunRecord> raw("r", 0), runs("o", 0);
  for (const hdl::PixelBeat& b : bench::Beats(img, 1)) beats.Push(b);
  hdl::RunDetector det(kC, so.run_threshold, so.step_threshold);
  hdl::TransitionAbsorber abs(kC, so.absorb_transitions);
  for (std::int64_t t = 0; beats.CanPop() || raw.CanPop() || !det.Idle() || !abs.Idle(); ++t) {
    abs.Tick(t, raw, runs);
    det.Tick(t, beats, raw);
  }
  std::vector<RunRecord> out;
  while (runs.CanPop()) out.push_back(runs.Pop());
  return out;
}

bool Run(const Image<std::uint8_t>& img, double p_valid, std::uint64_t seed, const std::string& what,
         std::int64_t* cycles_out, std::int64_t* segments_out) {
  const SegmenterOptions so = Options();
  const std::vector<RunRecord> runs = Runs(img, so);
  auto top = std::make_unique<VTOP>();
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
  hdl::BackEndState st;
  hdl::LinkerConfig lc;
  lc.channels = kC;
  lc.t_link = so.link_threshold;
  lc.merge_cycles = BENCH_MC;
  lc.overlap_end_of_row = false;
  lc.sampled.assign(static_cast<std::size_t>(img.height()), false);
  hdl::RunLinker linker(lc, st);
  hdl::SegmentCloser closer(img.height(), kC, so.min_segment_area, st);
  Channel<RunRecord> in("in", 1);
  Channel<hdl::CapturedRow> dp("dp", 0);
  Channel<Segment> segs("segs", BENCH_DSEG);
  hdl::DescriptorWriter writer(BENCH_DB, true);
  bench::Rng rng(seed);
  std::size_t next = 0, written = 0;
  std::vector<Segment> rtl_segments;
  std::int64_t t = 0;
  for (; !(closer.finished() && segs.empty() && writer.Idle(t)) || next < runs.size(); ++t) {
    if (t > 10000000) {
      std::printf("FAIL %s: no end\n", what.c_str());
      return false;
    }
    const bool offer = next < runs.size() && rng.Chance(p_valid);
    top->in_valid = offer;
    if (offer) bench::PackRun(runs[next], kL, top->in_data);
    top->clk = 0;
    top->eval();
    const bool r_in = offer && top->in_ready;
    const bool r_wr = top->wr_valid;
    const Segment r_seg = r_wr ? Unpack(top->wr_data) : Segment{};
    if (top->error) {
      std::printf("FAIL %s: cycle %lld: more than two pointer skips\n", what.c_str(), static_cast<long long>(t));
      return false;
    }
    top->clk = 1;
    top->eval();
    const std::int64_t before = writer.written();
    writer.Tick(t, segs);
    closer.Tick(t, linker, segs);
    linker.Tick(t, in, dp, closer);
    const bool m_in = offer && in.CanPush();
    if (m_in) in.Push(runs[next]);
    const bool m_wr = writer.written() > before;
    if (r_in != m_in) {
      std::printf("FAIL %s: cycle %lld: run %zu accepted by RTL %d, model %d\n", what.c_str(),
                  static_cast<long long>(t), next, r_in, m_in);
      return false;
    }
    if (r_in) ++next;
    if (r_wr != m_wr || (r_wr && !Same(r_seg, writer.segments().back()))) {
      std::printf("FAIL %s: cycle %lld: RTL writes %s, model %s\n", what.c_str(), static_cast<long long>(t),
                  r_wr ? Describe(r_seg).c_str() : "-", m_wr ? Describe(writer.segments().back()).c_str() : "-");
      return false;
    }
    if (r_wr) {
      rtl_segments.push_back(r_seg);
      ++written;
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
      std::printf("FAIL %s: segment %zu: RTL %s, LineSegmenter %s\n", what.c_str(), i,
                  Describe(rtl_segments[i]).c_str(), Describe(sw[i]).c_str());
      return false;
    }
  *cycles_out += t;
  *segments_out += static_cast<std::int64_t>(written);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Verilated::commandArgs(argc, argv);
  std::vector<std::pair<std::string, Image<std::uint8_t>>> pictures;
  for (int kind : {0, 1, 2, 3, 4, 5})
    for (const auto& s : {std::pair<int, int>{61, 23}, {97, 31}, {5, 4}, {1, 6}, {128, 2}})
      pictures.emplace_back("kind " + std::to_string(kind) + " " + std::to_string(s.first) + "x" +
                                std::to_string(s.second),
                            bench::Picture(s.first, s.second, kC, kind, static_cast<std::uint64_t>(kind * 17 + s.first)));
  if (const char* root = std::getenv("SEGSTEREO_DATA")) {
    try {
      const LoadedImage li = ReadImage(std::string(root) + "/middlebury2014_Q/Adirondack/im0.png");
      const int w = 128, h = 48, x0 = 300, y0 = 220;
      Image<std::uint8_t> crop(w, h, kC);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const std::uint8_t* p = &li.u8.at(x0 + x, y0 + y, 0);
          if (kC == 3) for (int k = 0; k < 3; ++k) crop.at(x, y, k) = p[k];
          else crop.at(x, y, 0) = static_cast<std::uint8_t>((p[0] + 2 * p[1] + p[2] + 2) >> 2);
        }
      pictures.emplace_back("Adirondack Q 128x48 crop", std::move(crop));
    } catch (const std::exception&) {
    }
  }
  int failures = 0, cases = 0;
  std::int64_t cycles = 0, segments = 0;
  for (const auto& [name, img] : pictures)
    for (const double p : {1.0, 0.6, 0.25}) {
      ++cases;
      if (!Run(img, p, static_cast<std::uint64_t>(cases), name + ", valid " + std::to_string(p), &cycles, &segments))
        ++failures;
    }
  std::printf("seg_back_end C=%d MC=%d D_SEG=%d DB=%d: %d cases, %lld cycles, %lld descriptors, identical cycle by "
              "cycle; = LineSegmenter: %s\n",
              kC, BENCH_MC, BENCH_DSEG, BENCH_DB, cases, static_cast<long long>(cycles),
              static_cast<long long>(segments), failures ? "NO" : "yes");
  std::printf("%s\n", failures ? "FAILED" : "PASSED");
  return failures ? 1 : 0;
}
