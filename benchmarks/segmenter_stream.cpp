// Streaming run of the segmenter for memory and throughput measurements;
// prints one JSON object. Driven by benchmarks/segmenter_report.py (one
// process per run, so that the peak RSS belongs to that run alone).
//
//   segmenter_stream synthetic <width> <height> [options]
//       rows are generated on the fly (a procedural textured scene, one row
//       buffer): no frame is ever in memory, so the peak RSS is the
//       segmenter's own state plus the process baseline.
//   segmenter_stream image <path> [--scale f] [options]
//       the image (cv::imread, optionally cv::resize INTER_LINEAR) is pushed
//       row by row; the frame is in memory (reported separately).
// options: --grey (reduce colour to grey before the segmenter, as a grey
// camera would deliver), --smoothing s, --run/--step/--link T,
// --no-absorb, --reps n (time: median of n frames).
#include <sys/resource.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "segstereo/segmenter.hpp"

namespace {

std::uint32_t Hash(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  std::uint64_t h = (std::uint64_t{a} * 0x9E3779B97F4A7C15ull) ^ (std::uint64_t{b} << 21) ^ c;
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ull;
  h ^= h >> 33;
  return static_cast<std::uint32_t>(h);
}

// Row y of a procedural scene: horizontal bands of ~64 rows, each split into
// cells of varying width with their own colour, shading and texture, so
// segments keep opening and closing down the frame (state stays bounded only
// if closed segments really are released). RGB uint8.
void SyntheticRow(int w, int y, std::uint8_t* row) {
  const int band = y / 64;
  int x = 0;
  std::uint32_t cell = 0;
  while (x < w) {
    const std::uint32_t s = Hash(static_cast<std::uint32_t>(band), cell, 1);
    const int cw = 20 + static_cast<int>(s % 200);
    const int base[3] = {static_cast<int>(Hash(s, 1, 0) % 200) + 20, static_cast<int>(Hash(s, 2, 0) % 200) + 20,
                         static_cast<int>(Hash(s, 3, 0) % 200) + 20};
    const int tex = (s >> 8) % 3 == 0 ? 0 : static_cast<int>((s >> 12) % 20);
    const int end = std::min(w, x + cw);
    for (; x < end; ++x) {
      const int shade = (y % 64) / 4;
      const int t = tex ? static_cast<int>(Hash(static_cast<std::uint32_t>(x / 3), static_cast<std::uint32_t>(y / 3), 7) %
                                           static_cast<std::uint32_t>(tex + 1))
                        : 0;
      const int noise = static_cast<int>(Hash(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y), 9) % 5) - 2;
      for (int c = 0; c < 3; ++c) row[3 * x + c] = static_cast<std::uint8_t>(std::clamp(base[c] + shade + t + noise, 0, 255));
    }
    ++cell;
  }
}

long PeakRssKb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;  // kilobytes on Linux
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s synthetic <width> <height> [options] | image <path> [--scale f] [options]\n",
                 argv[0]);
    return 2;
  }
  const std::string mode = argv[1];
  segstereo::SegmenterOptions opt;
  bool grey = false;
  double scale = 1.0;
  int reps = 1;
  int first_opt = mode == "synthetic" ? 4 : 3;
  for (int i = first_opt; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--grey") grey = true;
    else if (a == "--smoothing") opt.smoothing = std::atoi(next());
    else if (a == "--run") opt.run_threshold = std::atoi(next());
    else if (a == "--step") opt.step_threshold = std::atoi(next());
    else if (a == "--link") opt.link_threshold = std::atoi(next());
    else if (a == "--no-absorb") opt.absorb_transitions = false;
    else if (a == "--scale") scale = std::atof(next());
    else if (a == "--reps") reps = std::max(1, std::atoi(next()));
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  opt.colour = !grey;
  try {
    int w = 0, h = 0;
    cv::Mat image;
    if (mode == "synthetic") {
      w = std::atoi(argv[2]);
      h = std::atoi(argv[3]);
    } else if (mode == "image") {
      image = cv::imread(argv[2], cv::IMREAD_COLOR);
      if (image.empty()) {
        std::fprintf(stderr, "cannot read %s\n", argv[2]);
        return 1;
      }
      cv::cvtColor(image, image, cv::COLOR_BGR2RGB);
      if (scale != 1.0) cv::resize(image, image, cv::Size(), scale, scale, cv::INTER_LINEAR);
      if (grey) cv::cvtColor(image, image, cv::COLOR_RGB2GRAY);
      w = image.cols;
      h = image.rows;
    } else {
      std::fprintf(stderr, "mode must be synthetic or image\n");
      return 2;
    }
    const long rss_before = PeakRssKb();
    const int channels = mode == "image" ? image.channels() : (grey ? 1 : 3);
    segstereo::LineSegmenter seg(w, channels, segstereo::PixelType::kU8, opt);
    std::int64_t segments = 0, small = 0, small_area = 0;
    seg.SetCallback([&](segstereo::Segment&& s) {
      ++segments;
      if (s.small) {
        ++small;
        small_area += s.area;
      }
    });
    std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * 3), row(static_cast<std::size_t>(w) * 3);
    std::vector<double> times;
    for (int r = 0; r < reps; ++r) {
      seg.Reset();
      segments = small = small_area = 0;
      const auto t0 = std::chrono::steady_clock::now();
      for (int y = 0; y < h; ++y) {
        if (mode == "image") {
          seg.PushRow(image.ptr<std::uint8_t>(y));
        } else {
          SyntheticRow(w, y, rgb.data());
          if (grey)
            for (int x = 0; x < w; ++x)
              row[static_cast<std::size_t>(x)] = static_cast<std::uint8_t>(
                  (rgb[3 * static_cast<std::size_t>(x)] + 2 * rgb[3 * static_cast<std::size_t>(x) + 1] +
                   rgb[3 * static_cast<std::size_t>(x) + 2] + 2) >> 2);
          seg.PushRow(grey ? row.data() : rgb.data());
        }
      }
      seg.Finish();
      times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(times.begin(), times.end());
    const double px = static_cast<double>(w) * h;
    const auto& st = seg.stats();
    std::printf(
        "{\"mode\": \"%s\", \"width\": %d, \"height\": %d, \"channels\": %d, \"colour\": %s, \"smoothing\": %d, "
        "\"megapixels\": %.4f, \"segments\": %lld, \"segments_per_mp\": %.1f, \"small_segments\": %lld, "
        "\"small_area_fraction\": %.4f, \"runs\": %lld, \"peak_live_segments\": %d, \"label_table_size\": %d, "
        "\"state_bytes\": %zu, \"frame_bytes\": %zu, \"peak_rss_kb\": %ld, \"rss_before_segmenter_kb\": %ld, "
        "\"median_ns_per_px\": %.3f, \"reps\": %d}\n",
        mode.c_str(), w, h, channels, opt.colour && channels >= 3 ? "true" : "false", opt.smoothing, px / 1e6,
        static_cast<long long>(segments), static_cast<double>(segments) / (px / 1e6), static_cast<long long>(small),
        static_cast<double>(small_area) / px, static_cast<long long>(st.runs), st.peak_live_segments,
        st.label_table_size, st.state_bytes, image.empty() ? std::size_t{0} : image.total() * image.elemSize(),
        PeakRssKb(), rss_before, times[times.size() / 2] / px * 1e9, reps);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
