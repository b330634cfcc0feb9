// detail::MappedArray: the growable record array the streamed left view keeps
// its segment descriptors in (mapped pages grown in place).
#include <gtest/gtest.h>

#include <cstdint>

#include "mapped_array.hpp"
#include "segstereo/segment.hpp"

namespace segstereo {
namespace {

TEST(MappedArray, KeepsEveryRecordThroughManyGrowths) {
  detail::MappedArray<SegmentDescriptor> a;
  EXPECT_EQ(a.size(), 0u);
  EXPECT_EQ(a.data(), nullptr);
  const std::size_t n = 300000;  // 112-byte records: 64 KiB .. 64 MiB, ten growths
  for (std::size_t i = 0; i < n; ++i) {
    SegmentDescriptor d;
    d.id = static_cast<std::int32_t>(i);
    d.area = static_cast<std::int64_t>(i) * 3 + 1;
    d.sum[2] = -static_cast<std::int64_t>(i);
    d.small = i % 3 == 0;
    a.push_back(d);
  }
  ASSERT_EQ(a.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(a[i].id, static_cast<std::int32_t>(i));
    ASSERT_EQ(a[i].area, static_cast<std::int64_t>(i) * 3 + 1);
    ASSERT_EQ(a[i].sum[2], -static_cast<std::int64_t>(i));
    ASSERT_EQ(a[i].small, i % 3 == 0);
    ASSERT_EQ(&a[i], a.data() + i);
  }
}

TEST(MappedArray, SmallAndEmptyArrays) {
  detail::MappedArray<std::int32_t> a;
  a.push_back(7);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0], 7);
  detail::MappedArray<std::int32_t> empty;  // destroyed without storage
  EXPECT_EQ(empty.size(), 0u);
}

TEST(MappedArray, WithAPoolStartsInItsBlockAndGivesItsStorageBack) {
  constexpr std::size_t kMiB = std::size_t{1} << 20;
  BlockPool pool;
  void* kept = pool.Take(4 * kMiB);
  pool.Give(kept, 4 * kMiB);
  const std::size_t fit = 4 * kMiB / sizeof(std::int64_t);
  {
    detail::MappedArray<std::int64_t> a(&pool, fit);  // last frame's block
    EXPECT_EQ(pool.kept_blocks(), 0u);
    for (std::size_t i = 0; i < fit; ++i) a.push_back(static_cast<std::int64_t>(i) * 7);
    EXPECT_EQ(static_cast<const void*>(a.data()), kept);
    // One more than fits: the records move to a mapping of its own, the block goes back.
    a.push_back(-1);
    EXPECT_NE(static_cast<const void*>(a.data()), kept);
    EXPECT_EQ(pool.kept_blocks(), 1u);
    ASSERT_EQ(a.size(), fit + 1);
    for (std::size_t i = 0; i < fit; ++i) ASSERT_EQ(a[i], static_cast<std::int64_t>(i) * 7);
    EXPECT_EQ(a[fit], -1);
  }
  // Its own 8 MiB mapping went to the pool as well, and serves the next request of that size.
  EXPECT_EQ(pool.kept_blocks(), 2u);
  EXPECT_EQ(pool.kept_bytes(), 12 * kMiB);
  {
    detail::MappedArray<std::int64_t> b(&pool, 7 * kMiB / sizeof(std::int64_t));
    b.push_back(5);
    EXPECT_EQ(pool.kept_blocks(), 1u);
    EXPECT_EQ(b[0], 5);
  }
  // A small reservation takes nothing from the pool, and its small mapping is not kept.
  {
    detail::MappedArray<std::int64_t> c(&pool, 10);
    c.push_back(1);
    EXPECT_EQ(pool.kept_blocks(), 2u);
  }
  EXPECT_EQ(pool.kept_blocks(), 2u);
}

}  // namespace
}  // namespace segstereo
