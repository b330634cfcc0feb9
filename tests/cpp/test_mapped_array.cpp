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

}  // namespace
}  // namespace segstereo
