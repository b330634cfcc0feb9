// What travels on the model's channels: pixel beats (the input stream and
// the filter's work stream) and run records, plus per-stage activity
// counters. Field widths in hardware are computed by memory.hpp.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

namespace segstereo::hdl {

constexpr int kMaxPpc = 8;
constexpr int kMaxStreamChannels = 3;  // alpha is dropped at the interface
constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();

// One beat of ppc pixels (AXI4-Stream style: TLAST = last_in_row, and the
// frame end is flagged too; a partial last beat carries fewer pixels).
struct PixelBeat {
  std::int32_t y = 0;      // row
  std::int32_t beat = 0;   // beat index within the row
  std::int32_t x0 = 0;     // first pixel = beat * ppc
  std::int32_t count = 0;  // valid pixels: ppc, or width % ppc in a partial last beat
  bool last_in_row = false;
  bool last_in_frame = false;
  // count x channels interleaved samples (input channels on the input
  // stream, work channels after the filter).
  std::array<std::uint16_t, kMaxPpc * kMaxStreamChannels> v{};
};

// A run [x0, x1) of row y with its integer sums; first/last are its first
// and last pixel (the transition absorber's 3-pixel window).
struct RunRecord {
  std::int32_t y = 0;
  std::int32_t x0 = 0;
  std::int32_t x1 = 0;
  std::array<std::int64_t, kMaxStreamChannels> sum{};
  std::array<std::int64_t, kMaxStreamChannels> sum_sq{};
  std::array<std::uint16_t, kMaxStreamChannels> first{};
  std::array<std::uint16_t, kMaxStreamChannels> last{};
  bool last_in_row = false;
  bool last_in_frame = false;
};

// Activity of one stage over a frame. busy: cycles it did work; stall:
// cycles it had work but its output was full (back-pressure: the cause is
// downstream); hazard: cycles it waited on a structural hazard of its own
// (a run-table bank or label resolution still in use). first/last: the
// first and last active cycle.
struct StageCounters {
  std::int64_t busy = 0;
  std::int64_t stall = 0;
  std::int64_t hazard = 0;
  std::int64_t first_active = -1;
  std::int64_t last_active = -1;
  void Busy(std::int64_t t) {
    ++busy;
    Touch(t);
  }
  void Stall(std::int64_t t) {
    ++stall;
    Touch(t);
  }
  void Hazard(std::int64_t t) {
    ++hazard;
    Touch(t);
  }
  void Touch(std::int64_t t) {
    if (first_active < 0) first_active = t;
    last_active = t;
  }
  std::int64_t span() const { return first_active < 0 ? 0 : last_active - first_active + 1; }
};

}  // namespace segstereo::hdl
