// Micro-benchmark of the SGBM baseline wrapper (segstereo::RunSgbm: conversion,
// left padding, one-thread OpenCV StereoSGBM, fixed-point to float32) on
// synthetic scenes, with ndisp growing with the width as in real rigs.
#include <benchmark/benchmark.h>

#include "segstereo/sgbm.hpp"
#include "segstereo/synth.hpp"

namespace segstereo {
namespace {

void BM_Sgbm(benchmark::State& state) {
  SynthOptions so;
  so.width = static_cast<int>(state.range(0));
  so.height = static_cast<int>(state.range(1));
  so.seed = 1;
  const SynthScene scene = RenderSynthScene(so);
  SgbmOptions o;
  o.ndisp = scene.ndisp;
  for (auto _ : state) {
    DisparityImage d = RunSgbm(scene.left.view(), scene.right.view(), o);
    benchmark::DoNotOptimize(d.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(so.width) * so.height);
  state.counters["MP"] = so.width * so.height / 1e6;
  state.counters["ndisp"] = scene.ndisp;
}

BENCHMARK(BM_Sgbm)->Args({320, 240})->Args({741, 497})->Args({1482, 994})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace segstereo
