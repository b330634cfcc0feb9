// Micro-benchmarks of the streaming segmenter: time per pixel on synthetic
// procedural images (0.3 .. 25 MP, generated here) and on real Middlebury
// images (Q, H, 2x-upscaled H ~ 6 MP, and ~25 MP by upscaling), grey without
// and with smoothing, colour, and the matcher's options ("matcher": colour,
// T_run 8, T_step 4, T_link 3, spans, no edge samples, no sums of squares; "matcher_k2": 2 edge
// samples). Results and commands: docs/SEGMENTER.md.
//
//   build/bench/benchmarks/bench_segmenter --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true [--data /work/shared/data]
//
// Counters: s/px (per pixel, median over repetitions), segments, seg/MP.
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "segstereo/segmenter.hpp"
#include "segstereo/stereo_matcher.hpp"

namespace {

using segstereo::LineSegmenter;
using segstereo::PixelType;
using segstereo::Segment;
using segstereo::SegmenterOptions;

std::uint32_t Hash(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  std::uint64_t h = (std::uint64_t{a} * 0x9E3779B97F4A7C15ull) ^ (std::uint64_t{b} << 21) ^ c;
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ull;
  h ^= h >> 33;
  return static_cast<std::uint32_t>(h);
}

// A procedural "scene": jittered-grid Voronoi cells of ~60 px (at 1 MP;
// cells scale with the image like objects do), each with a base colour, a
// gentle gradient and a texture amplitude from flat to strong, plus sensor
// noise of +-2. RGB uint8.
cv::Mat Procedural(int w, int h) {
  cv::Mat m(h, w, CV_8UC3);
  const double cell = 60.0 * std::sqrt(static_cast<double>(w) * h / 1e6);
  const int gx = static_cast<int>(w / cell) + 2, gy = static_cast<int>(h / cell) + 2;
  struct Cell { float cx, cy, r, g, b, dx, dy, tex; };
  std::vector<Cell> cells(static_cast<std::size_t>(gx) * gy);
  for (int j = 0; j < gy; ++j)
    for (int i = 0; i < gx; ++i) {
      const std::uint32_t s = Hash(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j), 1);
      Cell& c = cells[static_cast<std::size_t>(j) * gx + i];
      c.cx = static_cast<float>((i + (s & 255) / 256.0) * cell);
      c.cy = static_cast<float>((j + ((s >> 8) & 255) / 256.0) * cell);
      c.r = static_cast<float>(Hash(s, 1, 2) % 200 + 20);
      c.g = static_cast<float>(Hash(s, 2, 3) % 200 + 20);
      c.b = static_cast<float>(Hash(s, 3, 4) % 200 + 20);
      c.dx = static_cast<float>((static_cast<int>(Hash(s, 4, 5) % 41) - 20) / (2.0 * cell));
      c.dy = static_cast<float>((static_cast<int>(Hash(s, 5, 6) % 41) - 20) / (2.0 * cell));
      c.tex = static_cast<float>(Hash(s, 6, 7) % 4 == 0 ? 0.0 : (Hash(s, 7, 8) % 25));
    }
  for (int y = 0; y < h; ++y) {
    std::uint8_t* row = m.ptr<std::uint8_t>(y);
    const int cj = static_cast<int>(y / cell);
    const float fy = static_cast<float>(y);
    for (int x = 0; x < w; ++x) {
      const float fx = static_cast<float>(x);
      const int ci = static_cast<int>(x / cell);
      const Cell* best = nullptr;
      float bd = 1e30f;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int ii = ci + di, jj = cj + dj;
          if (ii < 0 || jj < 0 || ii >= gx || jj >= gy) continue;
          const Cell& c = cells[static_cast<std::size_t>(jj) * gx + ii];
          const float d = (c.cx - fx) * (c.cx - fx) + (c.cy - fy) * (c.cy - fy);
          if (d < bd) {
            bd = d;
            best = &c;
          }
        }
      const float shade = best->dx * (fx - best->cx) + best->dy * (fy - best->cy);
      // Texture: a coarse 4x4-pixel value noise (objects have texture, not just pixel noise).
      const float tex = best->tex * (static_cast<float>(Hash(static_cast<std::uint32_t>(x / 4), static_cast<std::uint32_t>(y / 4), 9) % 256) / 255.f - 0.5f);
      const float noise = static_cast<float>(Hash(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y), 3) % 5) - 2.f;
      const float base[3] = {best->r, best->g, best->b};
      for (int c = 0; c < 3; ++c)
        row[3 * x + c] = static_cast<std::uint8_t>(std::clamp(base[c] + shade + tex + noise, 0.f, 255.f));
    }
  }
  return m;
}

std::string g_data = [] {
  const char* e = std::getenv("SEGSTEREO_DATA");
  return std::string(e ? e : "../shared/data");
}();

// Images, loaded or generated once.
const cv::Mat* GetImage(const std::string& name) {
  static std::map<std::string, std::unique_ptr<cv::Mat>> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second.get();
  cv::Mat m;
  if (name.rfind("synthetic_", 0) == 0) {
    const double mp = std::atof(name.c_str() + 10);
    const int w = static_cast<int>(std::round(std::sqrt(mp * 1e6 * 1.5))), h = static_cast<int>(std::round(w / 1.5));
    m = Procedural(w, h);
  } else {
    // "<scene>_<Q|H|2xH|25MP>"
    const auto us = name.rfind('_');
    const std::string scene = name.substr(0, us), size = name.substr(us + 1);
    const std::string dir = size == "Q" ? "middlebury2014_Q" : "middlebury2014_H";
    cv::Mat im = cv::imread(g_data + "/" + dir + "/" + scene + "/im0.png", cv::IMREAD_COLOR);
    if (!im.empty()) {
      cv::cvtColor(im, im, cv::COLOR_BGR2RGB);
      if (size == "2xH") cv::resize(im, im, cv::Size(), 2.0, 2.0, cv::INTER_LINEAR);
      if (size == "25MP") {
        const double f = std::sqrt(25e6 / (static_cast<double>(im.cols) * im.rows));
        cv::resize(im, im, cv::Size(), f, f, cv::INTER_LINEAR);
      }
      m = im;
    }
  }
  auto& slot = cache[name];
  slot = std::make_unique<cv::Mat>(m);
  return slot.get();
}

struct Mode {
  const char* name;
  bool colour;
  int smoothing;
  bool matcher = false;  // the matcher's options (MatcherSegmenterOptions, spans) with edge_samples:
  int edge_samples = 0;
};
// "matcher": as the matcher's scanline path (stereo_matcher.cpp: no edge
// samples); "matcher_k2": with the 2 it used before edge_samples = 0 existed.
const Mode kModes[] = {{"grey_s0", false, 0},          {"grey_s1", false, 1},
                       {"colour_s1", true, 1},         {"grey_s2", false, 2},
                       {"matcher", true, 1, true, 0},  {"matcher_k2", true, 1, true, 2}};

void BM_Segment(benchmark::State& state, std::string image, Mode mode) {
  const cv::Mat* src = GetImage(image);
  if (!src || src->empty()) {
    state.SkipWithError(("image not available: " + image + " (set SEGSTEREO_DATA or --data)").c_str());
    return;
  }
  // Grey modes get a grey input, as a grey camera would deliver.
  cv::Mat in = *src;
  if (!mode.colour) cv::cvtColor(*src, in, cv::COLOR_RGB2GRAY);
  SegmenterOptions opt;
  if (mode.matcher) {
    // As StereoMatcher segments a view on its scanline path (colour, T_run 8,
    // T_step 4, T_link 3, spans kept); the callback drops the segment, as the
    // streamed right view does once it has read it.
    opt = segstereo::MatcherSegmenterOptions();
    opt.keep_spans = true;
    opt.edge_samples = mode.edge_samples;
    opt.second_moments = false;  // the matcher never reads sum_sq
  }
  opt.colour = mode.colour;
  opt.smoothing = mode.smoothing;
  LineSegmenter seg(in.cols, in.channels(), PixelType::kU8, opt);
  std::int64_t segments = 0;
  seg.SetCallback([&segments](Segment&& s) { segments += s.area > 0; });
  for (auto _ : state) {
    segments = 0;
    seg.Reset();
    for (int y = 0; y < in.rows; ++y) seg.PushRow(in.ptr<std::uint8_t>(y));
    seg.Finish();
    benchmark::DoNotOptimize(segments);
  }
  const double px = static_cast<double>(in.cols) * in.rows;
  state.counters["s/px"] = benchmark::Counter(px, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["MP"] = px / 1e6;
  state.counters["segments"] = static_cast<double>(segments);
  state.counters["seg/MP"] = static_cast<double>(segments) / (px / 1e6);
  state.counters["px/run"] = px / static_cast<double>(seg.stats().runs);
  state.counters["peak_live"] = seg.stats().peak_live_segments;
  state.counters["state_MB"] = static_cast<double>(seg.stats().state_bytes) / 1e6;
}

}  // namespace

int main(int argc, char** argv) {
  // --data <root> overrides SEGSTEREO_DATA (removed before benchmark sees it).
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--data") == 0 && i + 1 < argc) {
      g_data = argv[++i];
      continue;
    }
    args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  const std::vector<std::string> images = {"synthetic_0.3", "synthetic_1", "synthetic_6", "synthetic_25",
                                           "Adirondack_Q", "Adirondack_H", "Adirondack_2xH", "Adirondack_25MP",
                                           "Motorcycle_Q", "Motorcycle_H", "Motorcycle_2xH"};
  for (const std::string& im : images)
    for (const Mode& m : kModes)
      benchmark::RegisterBenchmark(("Segment/" + im + "/" + m.name).c_str(), BM_Segment, im, m)
          ->Unit(benchmark::kMillisecond);  // CPU time: the machine is shared, wall time is noisy
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
