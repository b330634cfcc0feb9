// Verilator testbenches of single modules against their C++ model, in
// lockstep under random valid gaps and random back-pressure:
//   BENCH_FIFO:     rtl/seg_fifo.v        against hdl::Channel (random pushes and pops)
//   BENCH_DETECTOR: rtl/seg_run_detector.v against hdl::RunDetector (wrapped in FIFOs)
//   BENCH_ABSORBER: rtl/seg_absorber.v    against hdl::TransitionAbsorber (wrapped in FIFOs)
// Each cycle both sides must accept the same input and emit the same item.
// Exit code 0 = pass.
#include <cstdio>
#include <memory>
#include <string>

#include "bench_util.hpp"
#include "segstereo/hdl/channel.hpp"
#include "segstereo/hdl/run_detector.hpp"
#include "segstereo/hdl/transition_absorber.hpp"
#include VTOP_HEADER

using namespace segstereo;
using hdl::Channel;
using hdl::PixelBeat;
using hdl::RunRecord;

namespace {

template <class Top>
void Clock(Top& top) {
  top.clk = 1;
  top.eval();
}

template <class Top>
void Reset(Top& top) {
  top.rst = 1;
  top.in_valid = 0;
  top.out_ready = 0;
  for (int i = 0; i < 2; ++i) {
    top.clk = 0;
    top.eval();
    top.clk = 1;
    top.eval();
  }
  top.rst = 0;
}

#if defined(BENCH_FIFO)
int RunBench() {
  int failures = 0;
  std::int64_t transfers = 0;
  for (const auto& pr : {std::pair<double, double>{0.5, 0.5}, {0.9, 0.3}, {0.3, 0.9}, {1.0, 1.0}}) {
    auto top = std::make_unique<VTOP>();
    Reset(*top);
    Channel<std::uint32_t> model("m", BENCH_DEPTH);
    bench::Rng rng(static_cast<std::uint64_t>(pr.first * 100 + pr.second * 10));
    std::uint32_t next = 0;
    for (int t = 0; t < 20000; ++t) {
      const bool offer = rng.Chance(pr.first), ready = rng.Chance(pr.second);
      top->in_valid = offer;
      top->in_data = next;
      top->out_ready = ready;
      top->clk = 0;
      top->eval();
      const bool r_out = top->out_valid && ready;
      const std::uint32_t r_data = top->out_data;
      const bool r_in = offer && top->in_ready;
      const std::uint32_t r_count = top->count_o;
      Clock(*top);
      bool m_out = false;
      std::uint32_t m_data = 0;
      if (ready && model.CanPop()) {
        m_data = model.Pop();
        m_out = true;
      }
      const bool m_in = offer && model.CanPush();
      if (m_in) model.Push(next);
      if (r_in != m_in || r_out != m_out || (r_out && r_data != m_data) ||
          r_count != static_cast<std::uint32_t>(model.size()) - (m_in ? 1u : 0u) + (m_out ? 1u : 0u)) {
        std::printf("FAIL seg_fifo depth %d cycle %d: in %d/%d out %d/%d data %u/%u\n", BENCH_DEPTH, t, r_in, m_in,
                    r_out, m_out, r_data, m_data);
        ++failures;
        break;
      }
      if (r_in) ++next;
      transfers += r_out;
    }
  }
  std::printf("seg_fifo depth %d: %lld transfers identical to hdl::Channel\n", BENCH_DEPTH,
              static_cast<long long>(transfers));
  return failures;
}
#else
constexpr int kC = BENCH_C;
#if defined(BENCH_DETECTOR)
constexpr int kP = BENCH_P;
#else
constexpr int kP = 1;
#endif
const bench::Layout kL{kP, kC, 12, 12, 4};

// The inputs: work beats (detector) or the runs the model's detector makes (absorber).
#if defined(BENCH_DETECTOR)
using Item = PixelBeat;
std::vector<Item> Inputs(const Image<std::uint8_t>& img) { return bench::Beats(img, kP); }
#else
using Item = RunRecord;
std::vector<Item> Inputs(const Image<std::uint8_t>& img) {
  Channel<PixelBeat> beats("b", 0);
  Channel<RunRecord> runs("r", 0);
  for (const PixelBeat& b : bench::Beats(img, 1)) beats.Push(b);
  hdl::RunDetector det(kC, 12, 6);
  for (std::int64_t t = 0; beats.CanPop() || !det.Idle(); ++t) det.Tick(t, beats, runs);
  std::vector<Item> out;
  while (runs.CanPop()) out.push_back(runs.Pop());
  return out;
}
#endif

int RunBench() {
  int failures = 0;
  std::int64_t items = 0, cycles = 0;
  for (int kind = 0; kind < 4; ++kind) {
    for (const auto& size : {std::pair<int, int>{61, 9}, {7, 3}, {1, 2}}) {
      const Image<std::uint8_t> img = bench::Picture(size.first, size.second, kC, kind, kind * 13 + size.first);
      const std::vector<Item> in = Inputs(img);
      for (const auto& pr : {std::pair<double, double>{1.0, 1.0}, {0.5, 0.7}, {0.9, 0.3}}) {
        auto top = std::make_unique<VTOP>();
#if defined(BENCH_DETECTOR)
        top->t_run = 12;
        top->t_step = 6;
        hdl::RunDetector model(kC, 12, 6);
#else
        hdl::TransitionAbsorber model(kC, BENCH_ENABLE != 0);
#endif
        Reset(*top);
        Channel<Item> m_in("in", 1);
        Channel<RunRecord> m_out("out", 2);
        bench::Rng rng(static_cast<std::uint64_t>(kind * 1000 + size.first * 10) + static_cast<std::uint64_t>(pr.second * 7));
        std::size_t next = 0;
        int idle = 0;
        for (std::int64_t t = 0; idle < 32; ++t) {
          const bool offer = next < in.size() && rng.Chance(pr.first), ready = rng.Chance(pr.second);
          top->in_valid = offer;
#if defined(BENCH_DETECTOR)
          if (offer) bench::PackBeat(in[next], kC, kL, top->in_data);
#else
          if (offer) bench::PackRun(in[next], kL, top->in_data);
#endif
          top->out_ready = ready;
          top->clk = 0;
          top->eval();
          const bool r_out = top->out_valid && ready;
          const RunRecord r_run = r_out ? bench::UnpackRun(top->out_data, kL) : RunRecord{};
          const bool r_in = offer && top->in_ready;
          Clock(*top);
          bool o = false;
          RunRecord m_run;
          if (ready && m_out.CanPop()) {
            m_run = m_out.Pop();
            o = true;
          }
          model.Tick(t, m_in, m_out);
          const bool i = offer && m_in.CanPush();
          if (i) m_in.Push(in[next]);
          if (r_in != i || r_out != o || (r_out && !bench::SameRun(r_run, m_run, kC, kL.yb))) {
            std::printf("FAIL %s kind %d %dx%d cycle %lld: in %d/%d, RTL %s, model %s\n", BENCH_NAME, kind,
                        size.first, size.second, static_cast<long long>(t), r_in, i,
                        r_out ? bench::Describe(r_run).c_str() : "-", o ? bench::Describe(m_run).c_str() : "-");
            ++failures;
            break;
          }
          if (r_in) ++next;
          if (r_out) {
            ++items;
            idle = 0;
          } else if (next == in.size()) {
            ++idle;
          }
          cycles = std::max<std::int64_t>(cycles, t);
        }
        if (next != in.size()) {
          std::printf("FAIL %s: input not consumed\n", BENCH_NAME);
          ++failures;
        }
      }
    }
  }
  std::printf("%s: %lld records identical to the C++ model cycle by cycle\n", BENCH_NAME, static_cast<long long>(items));
  return failures;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  Verilated::commandArgs(argc, argv);
  const int failures = RunBench();
  std::printf("%s\n", failures ? "FAILED" : "PASSED");
  return failures ? 1 : 0;
}
