#include "segstereo/hdl/correspondence_engine.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace segstereo::hdl {

namespace {

struct ModelRun {
  std::int32_t x0, x1;
  double colour[3];
};

// The runs of a captured row after the matcher's short-run absorption
// (stereo_matcher.cpp AbsorbShortRuns, without the group merge).
std::vector<ModelRun> Runs(const CapturedRow& row, const DpModel& m) {
  std::vector<ModelRun> runs;
  runs.reserve(row.x1.size());
  std::int32_t x0 = 0;
  for (std::size_t k = 0; k < row.x1.size(); ++k) {
    ModelRun r{x0, row.x1[k], {0, 0, 0}};
    const double n = (r.x1 - r.x0) * m.intensity_scale;
    for (int c = 0; c < 3; ++c)
      r.colour[c] = static_cast<double>(row.sum[k][static_cast<std::size_t>(m.channels == 3 ? c : 0)]) / n;
    runs.push_back(r);
    x0 = r.x1;
  }
  if (m.min_run_length <= 1) return runs;
  auto dist = [](const ModelRun& a, const ModelRun& b) {
    return std::abs(a.colour[0] - b.colour[0]) + std::abs(a.colour[1] - b.colour[1]) +
           std::abs(a.colour[2] - b.colour[2]);
  };
  std::size_t w = 0;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const ModelRun r = runs[k];
    const bool short_run = r.x1 - r.x0 < m.min_run_length;
    const bool has_prev = w > 0, has_next = k + 1 < runs.size();
    if (short_run && has_prev && (!has_next || dist(r, runs[w - 1]) <= dist(r, runs[k + 1]))) {
      runs[w - 1].x1 = r.x1;
    } else if (short_run && has_next) {
      runs[k + 1].x0 = r.x0;
    } else {
      runs[w++] = r;
    }
  }
  runs.resize(w);
  return runs;
}

}  // namespace

DpRowCost ModelRowCost(const CapturedRow& left, const CapturedRow& right, const DpModel& m) {
  const std::vector<ModelRun> lr = Runs(left, m), rr = Runs(right, m);
  DpRowCost c;
  c.left_edges = lr.empty() ? 0 : static_cast<std::int64_t>(lr.size()) - 1;
  c.right_edges = rr.empty() ? 0 : static_cast<std::int64_t>(rr.size()) - 1;
  if (c.left_edges == 0 || c.right_edges == 0) return c;
  std::vector<double> rpos(static_cast<std::size_t>(c.right_edges));
  for (std::size_t j = 0; j < rpos.size(); ++j) rpos[j] = rr[j].x1 - 0.5;
  for (std::int64_t i = 0; i < c.left_edges; ++i) {
    const double pos = lr[static_cast<std::size_t>(i)].x1 - 0.5;
    const double hi = pos - (m.min_disparity - m.slack), lo = pos - (m.max_disparity + m.slack);
    const std::int64_t j1 = static_cast<std::int64_t>(std::upper_bound(rpos.begin(), rpos.end(), hi) - rpos.begin()) - 1;
    std::int64_t j0 = std::max<std::int64_t>(0, j1 - m.candidates + 1);
    while (j0 <= j1 && rpos[static_cast<std::size_t>(j0)] < lo) ++j0;
    c.cells += std::max<std::int64_t>(0, j1 - j0 + 1);
  }
  return c;
}

void Processor::Submit(std::int64_t t, double cpu_cycles, Kind kind) {
  cpu_cycles_ += cpu_cycles;
  const auto fabric = static_cast<std::int64_t>(std::ceil(cpu_cycles * ratio_));
  queue_.push_back(Job{std::max<std::int64_t>(1, fabric), kind});
  counters.Touch(t);
}

std::int64_t Processor::NextEvent(std::int64_t t) const {
  if (t <= busy_until_) return busy_until_ + 1;
  return queue_.empty() ? kNever : t + 1;
}

void Processor::Tick(std::int64_t t) {
  if (t <= busy_until_) return;
  if (running_) {  // the job that ended at busy_until_
    running_ = false;
    ++done_[running_kind_];
    last_done_[running_kind_] = busy_until_;
    if (running_kind_ == kFrame) frame_done_ = busy_until_;
  }
  if (queue_.empty()) return;
  const Job j = queue_.front();
  queue_.pop_front();
  busy_until_ = t + j.cycles - 1;
  running_ = true;
  running_kind_ = j.kind;
  counters.busy += j.cycles;
  counters.Touch(t);
  counters.Touch(busy_until_);
}

void DpUnit::Tick(std::int64_t t, Channel<CapturedRow>& left, Channel<CapturedRow>& right, Processor& cpu) {
  if (t <= busy_until_ || !left.CanPop() || !right.CanPop()) return;
  const CapturedRow l = left.Pop(), r = right.Pop();
  const DpRowCost c = ModelRowCost(l, r, cfg_.model);
  total_.cells += c.cells;
  total_.left_edges += c.left_edges;
  total_.right_edges += c.right_edges;
  peak_edges_ = std::max(peak_edges_, static_cast<int>(std::max(c.left_edges, c.right_edges)));
  const double cells = static_cast<double>(c.cells) * cfg_.cell_scale;
  scaled_cells_ += cells;
  ++rows_;
  if (cfg_.fabric) {
    const std::int64_t cycles = static_cast<std::int64_t>(std::ceil(cells / cfg_.cells_per_clock)) + c.left_edges +
                                cfg_.row_overhead;
    busy_until_ = t + std::max<std::int64_t>(1, cycles) - 1;
    counters.busy += busy_until_ - t + 1;
    counters.Touch(t);
    counters.Touch(busy_until_);
  } else {
    cpu.Submit(t, cells * cfg_.cpu_cycles_per_cell +
                      static_cast<double>(c.left_edges + c.right_edges) * cfg_.cpu_cycles_per_edge,
               Processor::kDpRow);
    counters.Busy(t);
  }
}

}  // namespace segstereo::hdl
