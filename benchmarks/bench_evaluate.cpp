// Micro-benchmark of the evaluation kernel (segstereo::Evaluate): every
// Middlebury/KITTI metric in one pass, including the exact quantiles, which
// sort the valid errors and so dominate at large sizes.
#include <benchmark/benchmark.h>

#include <cmath>
#include <limits>
#include <random>

#include "segstereo/evaluate.hpp"

namespace segstereo {
namespace {

// A prediction = gt + noise with 5 % invalid pixels, 10 % masked out: the mix
// of a real evaluation (every branch of the kernel taken).
struct Inputs {
  DisparityImage disp, gt;
  Image<std::uint8_t> mask;
};

Inputs MakeInputs(int w, int h) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> d(0.0f, 200.0f);
  std::normal_distribution<float> noise(0.0f, 1.5f);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Inputs in{DisparityImage(w, h), DisparityImage(w, h), Image<std::uint8_t>(w, h)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float g = d(rng);
      in.gt.at(x, y) = g;
      in.disp.at(x, y) = u(rng) < 0.05f ? std::numeric_limits<float>::infinity() : g + noise(rng);
      in.mask.at(x, y) = u(rng) < 0.1f ? 128 : 255;
    }
  return in;
}

void BM_Evaluate(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const Inputs in = MakeInputs(w, h);
  EvalOptions o;
  for (auto _ : state) {
    EvalResult r = Evaluate(in.disp.view(), in.gt.view(), in.mask.view(), o);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(w) * h);
  state.counters["MP"] = w * h / 1e6;
}

// Middlebury 2014 Q, H and F sizes, and a 25 MP frame.
BENCHMARK(BM_Evaluate)->Args({741, 497})->Args({1482, 994})->Args({2964, 1988})->Args({6000, 4200})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace segstereo
