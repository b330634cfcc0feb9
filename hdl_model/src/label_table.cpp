#include "segstereo/hdl/label_table.hpp"

#include <algorithm>

namespace segstereo::hdl {

std::int32_t LabelTable::Allocate() {
  std::int32_t slot;
  if (!free_.empty()) {
    slot = free_.back();
    free_.pop_back();
  } else {
    slot = static_cast<std::int32_t>(e_.size());
    e_.emplace_back();
  }
  ++live_;
  peak_live_ = std::max(peak_live_, live_);
  return slot;
}

void LabelTable::Free(std::int32_t slot) {
  LabelEntry& e = (*this)[slot];
  e.last_row = kClosedRow;
  e.merged = false;
  free_.push_back(slot);
  --live_;
}

std::int32_t LabelTable::Find(std::int32_t x, std::int64_t* hops) const {
  while ((*this)[x].parent != x) {
    x = (*this)[x].parent;
    ++*hops;
  }
  return x;
}

std::int32_t LabelTable::Merge(std::int32_t a, std::int32_t b) {
  const std::int32_t keep = (*this)[a].stamp < (*this)[b].stamp ? a : b;
  const std::int32_t gone = keep == a ? b : a;
  LabelEntry& s = (*this)[keep];
  LabelEntry& g = (*this)[gone];
  s.area += g.area;
  s.sum_x += g.sum_x;
  s.sum_y += g.sum_y;
  for (std::size_t c = 0; c < kMaxStreamChannels; ++c) {
    s.sum[c] += g.sum[c];
    s.sum_sq[c] += g.sum_sq[c];
  }
  s.x_min = std::min(s.x_min, g.x_min);
  s.x_max = std::max(s.x_max, g.x_max);
  s.run_count += g.run_count;
  s.y0 = std::min(s.y0, g.y0);
  s.last_row = std::max(s.last_row, g.last_row);
  g.parent = keep;
  g.merged = true;
  return keep;
}

}  // namespace segstereo::hdl
