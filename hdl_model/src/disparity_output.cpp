#include "segstereo/hdl/disparity_output.hpp"

#include <algorithm>

#include "segstereo/errors.hpp"

namespace segstereo::hdl {

DisparityOutput::DisparityOutput(int width, int height, int ppc, int row_overhead,
                                 const std::vector<std::int32_t>* run_ends,
                                 const std::vector<std::int64_t>* row_offsets)
    : width_(width), height_(height), ppc_(ppc), overhead_(row_overhead), ends_(run_ends), offsets_(row_offsets) {
  if (!run_ends || !row_offsets) throw InvalidArgument("DisparityOutput: no run map");
  beats_per_row_ = (width + ppc - 1) / ppc;
}

void DisparityOutput::Start(std::int64_t t) {
  // The run map is complete once the frame's front end is done.
  if (static_cast<int>(offsets_->size()) != height_ + 1)
    throw InvalidArgument("DisparityOutput: the run map must have height + 1 row offsets");
  start_ = t;
}

void DisparityOutput::Tick(std::int64_t t) {
  if (!started(t) || done()) return;
  counters.Busy(t);
  if (overhead_left_ > 0) {
    --overhead_left_;
    return;
  }
  const std::int64_t row_begin = (*offsets_)[static_cast<std::size_t>(y_)];
  const std::int64_t row_runs = (*offsets_)[static_cast<std::size_t>(y_) + 1] - row_begin;
  if (emitted_ < beats_per_row_) {
    const std::int32_t beat_end = std::min(width_, (emitted_ + 1) * ppc_);
    if (covered_ >= beat_end) {
      ++emitted_;
      ++beats_out_;
      last_beat_ = t;
    }
  }
  if (fetched_ < row_runs) covered_ = (*ends_)[static_cast<std::size_t>(row_begin + fetched_++)];
  if (emitted_ == beats_per_row_) {
    ++y_;
    fetched_ = 0;
    covered_ = 0;
    emitted_ = 0;
    overhead_left_ = overhead_;
  }
}

}  // namespace segstereo::hdl
