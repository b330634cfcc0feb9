// Block-RAM mapping and the memory plan, by hand.
#include <gtest/gtest.h>

#include <string>

#include "hw_test_util.hpp"
#include "segstereo/hdl/analytic.hpp"
#include "segstereo/hdl/memory.hpp"

namespace segstereo {
namespace {

TEST(HwMemory, BramAspectRatios) {
  using hdl::MapToBram;
  auto eq = [](hdl::BramMapping m, int b18, int b36) { return m.bram18 == b18 && m.bram36 == b36; };
  EXPECT_TRUE(eq(MapToBram(1, 16384, false), 1, 1));    // RAMB18 16K x 1, RAMB36 32K x 1
  EXPECT_TRUE(eq(MapToBram(1, 32768, false), 2, 1));
  EXPECT_TRUE(eq(MapToBram(9, 2048, false), 1, 1));     // 2K x 9 / 4K x 9
  EXPECT_TRUE(eq(MapToBram(9, 2049, false), 2, 1));
  EXPECT_TRUE(eq(MapToBram(18, 1024, false), 1, 1));    // 1K x 18 / 2K x 18
  EXPECT_TRUE(eq(MapToBram(36, 512, false), 1, 1));     // 512 x 36 (simple dual port)
  EXPECT_TRUE(eq(MapToBram(36, 512, true), 2, 1));      // true dual port: 1K x 18 twice / 1K x 36
  EXPECT_TRUE(eq(MapToBram(72, 512, false), 2, 1));     // RAMB36 512 x 72
  EXPECT_TRUE(eq(MapToBram(72, 512, true), 4, 2));      // true dual port: 1K x 36 twice
  EXPECT_TRUE(eq(MapToBram(309, 1436, true), 35, 18));  // 2K x 9: 35 wide / 2K x 18: 18 wide
  EXPECT_TRUE(eq(MapToBram(100, 100, false), 3, 2));    // 512 x 36 x 3 / 512 x 72 x 2
  EXPECT_TRUE(eq(MapToBram(0, 100, false), 0, 0));
}

TEST(HwMemory, BitsFor) {
  EXPECT_EQ(hdl::BitsFor(0), 1);
  EXPECT_EQ(hdl::BitsFor(1), 1);
  EXPECT_EQ(hdl::BitsFor(2), 2);
  EXPECT_EQ(hdl::BitsFor(255), 8);
  EXPECT_EQ(hdl::BitsFor(256), 9);
  EXPECT_EQ(hdl::BitsFor(4161600), 22);
  EXPECT_EQ(hdl::BitsFor(1099511627775.0), 40);
  EXPECT_EQ(hdl::BitsFor(1099511627776.0), 41);
}

// A 16x4 grey 8-bit frame at 1 pixel per clock, the default depths: every
// width by hand (docs/HARDWARE.md gives the formulas).
TEST(HwMemory, PlanForASmallFrameByHand) {
  hdl::HwOptions o;
  o.ppc = 1;
  o.segmenter.smoothing = 0;
  const hdl::FrameFormat f{16, 4, 1, 1, 8};
  const hdl::FieldWidths w = hdl::ComputeFieldWidths(o, f);
  EXPECT_EQ(w.x, 5);       // 0..16
  EXPECT_EQ(w.y, 2);       // 0..3
  EXPECT_EQ(w.label, 5);   // 32 slots (2 x width)
  EXPECT_EQ(w.run_sum, 12);     // 16 x 255
  EXPECT_EQ(w.run_sum_sq, 20);  // 16 x 255^2
  EXPECT_EQ(w.seg_sum, 14);     // 64 x 255
  EXPECT_EQ(w.seg_sum_sq, 22);  // 64 x 255^2
  EXPECT_EQ(w.input_beat, 10);  // 8 bits + 2 flags
  EXPECT_EQ(w.run, 2 * 5 + 12 + 20 + 2);
  EXPECT_EQ(w.raw_run, w.run + 16);
  EXPECT_EQ(w.run_table, 5 + 12 + 5);
  EXPECT_EQ(w.union_find, 5 + 6 + 2 + 1);
  EXPECT_EQ(w.accumulators, 2 + 2 * 5 + 7 + 7 + 10 + 8 + 14 + 22);
  EXPECT_EQ(w.descriptor, 89);
  const std::vector<hdl::BufferReport> plan = hdl::PlanMemory(o, f);
  auto find = [&](const std::string& n) -> const hdl::BufferReport& {
    for (const auto& b : plan)
      if (b.name == n) return b;
    throw std::runtime_error("no buffer " + n);
  };
  const hdl::BufferReport& in = find("input FIFO");
  EXPECT_EQ(in.instances, 2);
  EXPECT_EQ(in.depth, 512);
  EXPECT_EQ(in.bits, 2 * 512 * 10);
  EXPECT_FALSE(in.lutram);
  EXPECT_EQ(in.bram18, 2);  // 512 x 36 each
  EXPECT_EQ(in.bram36, 2);
  EXPECT_EQ(in.bram18_units, 2);
  const hdl::BufferReport& rt = find("run tables");
  EXPECT_EQ(rt.instances, 6);  // 3 banks per view
  EXPECT_EQ(rt.depth, 16);
  EXPECT_TRUE(rt.lutram);      // 16 deep
  EXPECT_EQ(find("label table (union-find)").depth, 32);
  EXPECT_EQ(find("descriptor accumulators").width_bits, w.accumulators);
  for (const auto& b : plan) EXPECT_NE(b.name, "smoothing line buffers");  // smoothing 0: none
  const hdl::MemoryTotals t = hdl::SumMemory(plan);
  EXPECT_EQ(t.bram18_units, 2);
  EXPECT_EQ(t.bram36, 1);
  std::int64_t bits = 0;
  for (const auto& b : plan) bits += b.bits;
  EXPECT_EQ(t.bits, bits);
  // Smoothing 2 at 4 pixels per clock: 4 line buffers per view of ceil(16/4) x 32 bits.
  o.ppc = 4;
  o.segmenter.smoothing = 2;
  const std::vector<hdl::BufferReport> plan2 = hdl::PlanMemory(o, f);
  bool found = false;
  for (const auto& b : plan2)
    if (b.name == "smoothing line buffers") {
      found = true;
      EXPECT_EQ(b.instances, 8);
      EXPECT_EQ(b.depth, 4);
      EXPECT_EQ(b.width_bits, 32);
    }
  EXPECT_TRUE(found);
}

// The memory does not depend on the picture: the simulation and the
// estimate report the same buffers; without overlap there are 2 banks.
TEST(HwMemory, SimulationAndEstimateAgreeOnEveryBuffer) {
  const Image<std::uint8_t> img = hwtest::Noise(300, 20, 3, 9);
  for (const bool overlap : {true, false}) {
    hdl::HwOptions o;
    o.overlap_end_of_row = overlap;
    o.label_slots = 700;
    const hdl::HwReport s = hdl::Simulate(img.view(), img.view(), o);
    const hdl::HwReport e = hdl::Estimate(300, 20, 3, 8, o);
    ASSERT_EQ(s.buffers.size(), e.buffers.size());
    for (std::size_t i = 0; i < s.buffers.size(); ++i) {
      EXPECT_EQ(s.buffers[i].name, e.buffers[i].name);
      EXPECT_EQ(s.buffers[i].bits, e.buffers[i].bits) << s.buffers[i].name;
      EXPECT_EQ(s.buffers[i].bram18_units, e.buffers[i].bram18_units) << s.buffers[i].name;
      if (s.buffers[i].name == "run tables") {
        EXPECT_EQ(s.buffers[i].instances, overlap ? 6 : 4);
      }
      if (s.buffers[i].name == "label table (union-find)") {
        EXPECT_EQ(s.buffers[i].depth, 700);
      }
    }
    EXPECT_EQ(s.bram36, e.bram36);
  }
}

}  // namespace
}  // namespace segstereo
