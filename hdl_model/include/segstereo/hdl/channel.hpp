// A valid/ready channel: a first-word-fall-through FIFO between two modules.
//
// Timing (the RTL's): every cycle the modules tick downstream first, so a
// consumer pops what was in the FIFO at the start of the cycle, and a
// producer ticking after it may push into the slot that pop freed (ready
// passes through, as a FIFO whose full flag accounts for a same-cycle read).
// What is pushed in cycle t is visible to the consumer in cycle t + 1. A
// depth-1 channel therefore sustains one item per cycle, with one cycle of
// latency, exactly like an output register with a pass-through ready.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "segstereo/errors.hpp"

namespace segstereo::hdl {

template <class T>
class Channel {
 public:
  // depth >= 1 entries, or 0 = unbounded (used to measure the depth that
  // never stalls).
  Channel(std::string name, int depth) : name_(std::move(name)), depth_(depth) {
    if (depth < 0) throw InvalidArgument("Channel " + name_ + ": depth must be >= 0 (0 = unbounded)");
    ring_.resize(static_cast<std::size_t>(depth > 0 ? depth : 64));
  }

  const std::string& name() const { return name_; }
  int depth() const { return depth_; }
  std::int64_t size() const { return size_; }
  bool empty() const { return size_ == 0; }

  // Producer side.
  bool CanPush() const { return depth_ == 0 || size_ < depth_; }
  void Push(T v) {
    if (!CanPush()) throw InvalidArgument("Channel " + name_ + ": push into a full FIFO (a model bug)");
    if (depth_ == 0 && size_ == static_cast<std::int64_t>(ring_.size())) Grow();
    ring_[Index(size_)] = std::move(v);
    ++size_;
    ++pushes_;
    high_water_ = std::max(high_water_, size_);
  }
  // A cycle in which the producer had an item but the FIFO was full.
  void NoteStall() { ++stall_cycles_; }

  // Consumer side.
  bool CanPop() const { return size_ > 0; }
  const T& Front() const { return ring_[head_]; }
  T Pop() {
    if (size_ == 0) throw InvalidArgument("Channel " + name_ + ": pop from an empty FIFO (a model bug)");
    T v = std::move(ring_[head_]);
    head_ = (head_ + 1) % ring_.size();
    --size_;
    return v;
  }

  std::int64_t high_water() const { return high_water_; }
  std::int64_t stall_cycles() const { return stall_cycles_; }
  std::int64_t pushes() const { return pushes_; }

 private:
  std::size_t Index(std::int64_t k) const { return (head_ + static_cast<std::size_t>(k)) % ring_.size(); }
  void Grow() {
    std::vector<T> bigger(ring_.size() * 2);
    for (std::int64_t k = 0; k < size_; ++k) bigger[static_cast<std::size_t>(k)] = std::move(ring_[Index(k)]);
    ring_.swap(bigger);
    head_ = 0;
  }

  std::string name_;
  int depth_;
  std::vector<T> ring_;
  std::size_t head_ = 0;
  std::int64_t size_ = 0;
  std::int64_t high_water_ = 0;
  std::int64_t stall_cycles_ = 0;
  std::int64_t pushes_ = 0;
};

}  // namespace segstereo::hdl
