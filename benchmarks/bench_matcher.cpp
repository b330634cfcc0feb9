// Micro-benchmarks of the matcher's stages on synthetic scenes (fixed seed):
// the whole StereoMatcher at several sizes (per-stage times as counters), the
// scanline edge DP on the sampled rows, and the plane selection.
//
//   build/bench/benchmarks/bench_matcher --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>

#include "segstereo/scanline_matcher.hpp"
#include "segstereo/segment_groups.hpp"
#include "segstereo/segmenter.hpp"
#include "segstereo/stereo_matcher.hpp"
#include "segstereo/synth.hpp"

namespace segstereo {
namespace {

SynthScene Scene(int w, int h) {
  SynthOptions so;
  so.width = w;
  so.height = h;
  so.seed = 1;
  return RenderSynthScene(so);
}

void BM_StereoMatcher(benchmark::State& state) {
  const SynthScene s = Scene(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  MatcherOptions o;
  o.max_disparity = s.ndisp;
  o.threads = static_cast<int>(state.range(2));
  StereoMatcher matcher(o);
  MatchTimings sum;
  for (auto _ : state) {
    MatchResult r = matcher.Compute(s.left.view(), s.right.view());
    benchmark::DoNotOptimize(r.disparity.data());
    sum.segmentation += r.timings.segmentation;
    sum.grouping += r.timings.grouping;
    sum.matching += r.timings.matching;
    sum.selection += r.timings.selection;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["segmentation_ms"] = sum.segmentation / n;
  state.counters["grouping_ms"] = sum.grouping / n;
  state.counters["matching_ms"] = sum.matching / n;
  state.counters["selection_ms"] = sum.selection / n;
  state.counters["ns_per_pixel"] = benchmark::Counter(
      static_cast<double>(state.range(0) * state.range(1)), benchmark::Counter::kIsIterationInvariantRate |
                                                               benchmark::Counter::kInvert);
}
BENCHMARK(BM_StereoMatcher)
    ->Args({720, 480, 1})
    ->Args({1440, 960, 1})
    ->Args({3000, 2000, 1})
    ->Args({3000, 2000, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The edge DP alone, on the sampled rows of a segmented pair.
void BM_MatchScanlines(benchmark::State& state) {
  const SynthScene s = Scene(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const SegmenterOptions so = [] {
    SegmenterOptions o = MatcherSegmenterOptions();
    o.keep_spans = true;
    return o;
  }();
  const Segmentation l = SegmentImage(s.left.view(), so), r = SegmentImage(s.right.view(), so);
  const int stride = std::max(1, s.left.height() / 240);
  const auto lrows = ExtractSampledRows(l.segments, s.left.view(), stride, 0, 1.0);
  const auto rrows = ExtractSampledRows(r.segments, s.right.view(), stride, 0, 1.0);
  ScanlineOptions o;
  o.max_disparity = s.ndisp;
  ScanlineStats st;
  for (auto _ : state) benchmark::DoNotOptimize(MatchScanlines(lrows, rrows, o, &st));
  state.counters["cells"] = static_cast<double>(st.cells);
  state.counters["ns_per_cell"] = benchmark::Counter(static_cast<double>(st.cells),
                                                     benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}
BENCHMARK(BM_MatchScanlines)->Args({720, 480})->Args({3000, 2000})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace segstereo
