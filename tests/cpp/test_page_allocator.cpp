// PageAllocator / PageArray (page_allocator.hpp): the storage of images and
// of the plane selector's census image.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <limits>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include "segstereo/image.hpp"
#include "segstereo/page_allocator.hpp"

namespace segstereo {
namespace {

constexpr std::size_t kMiB = std::size_t{1} << 20;

#if defined(__linux__)
// Resident bytes of this process (/proc/self/statm, second field, in pages).
std::size_t ResidentBytes() {
  std::ifstream f("/proc/self/statm");
  std::size_t size = 0, resident = 0;
  f >> size >> resident;
  return resident * 4096;
}

// The VmFlags line of the mapping that holds p (/proc/self/smaps).
std::string VmFlagsOf(const void* p) {
  std::ifstream f("/proc/self/smaps");
  std::string line;
  const std::uintptr_t a = reinterpret_cast<std::uintptr_t>(p);
  bool inside = false;
  while (std::getline(f, line)) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      inside = lo <= a && a < hi;
      continue;
    }
    if (inside && line.rfind("VmFlags:", 0) == 0) return line;
  }
  return "";
}
#endif

TEST(PageAllocator, SmallAndLargeBlocksHoldTheirValues) {
  for (std::size_t n : {std::size_t{1}, std::size_t{1000}, kMiB / 4 - 1, kMiB / 2, kMiB / 2 + 1, 3 * kMiB + 5}) {
    std::vector<std::uint32_t, PageAllocator<std::uint32_t>> v(n);
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(v[i], 0u) << n;  // value-initialised as usual
    for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint32_t>(i * 2654435761u);
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(v[i], static_cast<std::uint32_t>(i * 2654435761u)) << n;
  }
}

TEST(PageAllocator, LargeBlocksAreAlignedToTwoMebibytes) {
  PageAllocator<float> a;
  for (std::size_t bytes : {2 * kMiB, 2 * kMiB + 4, 23 * kMiB + 12345}) {
    float* p = a.allocate(bytes / sizeof(float));
#if defined(__linux__)
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % (2 * kMiB), 0u) << bytes;
#endif
    p[0] = 1.0f;
    p[bytes / sizeof(float) - 1] = 2.0f;  // the last element is inside the mapping
    EXPECT_EQ(p[0] + p[bytes / sizeof(float) - 1], 3.0f);
    a.deallocate(p, bytes / sizeof(float));
  }
}

TEST(PageAllocator, GrowingVectorKeepsItsElements) {
  std::vector<std::int64_t, PageAllocator<std::int64_t>> v;
  for (std::int64_t i = 0; i < 1000000; ++i) v.push_back(i * 7 - 3);  // 8 MB: crosses into mapped blocks
  for (std::int64_t i = 0; i < 1000000; ++i) ASSERT_EQ(v[static_cast<std::size_t>(i)], i * 7 - 3);
}

TEST(PageAllocator, AbsurdSizesThrowBadAlloc) {
  PageAllocator<double> a;
  EXPECT_THROW(a.allocate(std::numeric_limits<std::size_t>::max() / 4), std::bad_alloc);
  EXPECT_THROW(PageArray<std::uint32_t>(std::numeric_limits<std::size_t>::max() / 2), std::bad_alloc);
}

TEST(PageArray, WritableThroughoutAndEmptyByDefault) {
  PageArray<std::uint32_t> empty;
  EXPECT_EQ(empty.get(), nullptr);
  EXPECT_EQ(empty.size(), 0u);
  for (std::size_t n : {std::size_t{3}, 5 * kMiB + 7}) {
    PageArray<std::uint32_t> a(n);
    ASSERT_EQ(a.size(), n);
    for (std::size_t i = 0; i < n; ++i) a.get()[i] = static_cast<std::uint32_t>(n - i);
    std::uint64_t sum = 0;
    for (std::size_t i = 0; i < n; ++i) sum += a.get()[i];
    EXPECT_EQ(sum, static_cast<std::uint64_t>(n) * (n + 1) / 2);
  }
}

TEST(Image, LargeImagesUseThePageAllocator) {
  Image<float> img(3000, 2000, 1, 0.5f);  // 24 MB
  EXPECT_EQ(img.at(2999, 1999), 0.5f);
  img.at(1234, 987) = -1.0f;
  Image<float>::Storage v = img.Release();
  EXPECT_EQ(v.size(), 6000000u);
  EXPECT_EQ(v[987u * 3000u + 1234u], -1.0f);
#if defined(__linux__)
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % (2 * kMiB), 0u);
#endif
}

#if defined(__linux__)
TEST(PageAllocator, FreedLargeBlocksLeaveTheProcess) {
  // The reason for mapping them: a freed block does not stay in malloc's
  // heap (where it raised the peak RSS of later stages).
  const std::size_t before = ResidentBytes();
  {
    PageArray<std::uint8_t> a(64 * kMiB);
    for (std::size_t i = 0; i < a.size(); i += 4096) a.get()[i] = 1;
    EXPECT_GE(ResidentBytes(), before + 60 * kMiB);
  }
  EXPECT_LT(ResidentBytes(), before + 8 * kMiB);
}

TEST(PageAllocator, LargeBlocksAskForHugePages) {
  std::ifstream thp("/sys/kernel/mm/transparent_hugepage/enabled");
  if (!thp) GTEST_SKIP() << "no transparent huge pages in this kernel";
  PageArray<std::uint8_t> a(8 * kMiB);
  const std::string flags = VmFlagsOf(a.get());
  ASSERT_FALSE(flags.empty());
  EXPECT_NE(flags.find(" hg"), std::string::npos) << flags;
  PageArray<std::uint8_t> small(kMiB);  // below the threshold: malloc's, no advice
  EXPECT_EQ(VmFlagsOf(small.get()).find(" hg"), std::string::npos);
}
#endif

}  // namespace
}  // namespace segstereo
