// PageAllocator / PageArray / BlockPool (page_allocator.hpp): the storage of
// images, of the plane selector's census image and of the grouping's arrays,
// and the blocks a matcher keeps between calls.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <fstream>
#include <limits>
#include <memory>
#include <new>
#include <sstream>
#include <set>
#include <string>
#include <thread>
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

TEST(BlockPool, AGivenBackBlockServesTheNextRequestThatFitsIt) {
  BlockPool pool;
  void* a = pool.Take(8 * kMiB);
  static_cast<char*>(a)[0] = 1;
  EXPECT_EQ(pool.kept_blocks(), 0u);
  pool.Give(a, 8 * kMiB);
  EXPECT_EQ(pool.kept_blocks(), 1u);
  EXPECT_EQ(pool.kept_bytes(), 8 * kMiB);
  // The same size, and a smaller one above half of it: the kept block.
  void* b = pool.Take(8 * kMiB);
  EXPECT_EQ(b, a);
  EXPECT_EQ(pool.kept_blocks(), 0u);
  pool.Give(b, 8 * kMiB);
  void* c = pool.Take(5 * kMiB);
  EXPECT_EQ(c, a);
  pool.Give(c, 5 * kMiB);  // given back with the size asked for: the pool keeps the mapped 8 MiB
  EXPECT_EQ(pool.kept_bytes(), 8 * kMiB);
  // Half or less of it, or more than it: a block of its own.
  void* d = pool.Take(4 * kMiB);
  void* e = pool.Take(9 * kMiB);
  EXPECT_NE(d, a);
  EXPECT_NE(e, a);
  EXPECT_EQ(pool.kept_blocks(), 1u);
  EXPECT_EQ(pool.reused(), 2u);
  pool.Give(d, 4 * kMiB);
  pool.Give(e, 9 * kMiB);
  EXPECT_EQ(pool.kept_blocks(), 3u);
  // The smallest that fits is taken.
  EXPECT_EQ(pool.Take(7 * kMiB), a);
  EXPECT_EQ(pool.Take(3 * kMiB), d);
  pool.Give(a, 7 * kMiB);
  pool.Give(d, 3 * kMiB);
  pool.Clear();
  EXPECT_EQ(pool.kept_blocks(), 0u);
  EXPECT_EQ(pool.kept_bytes(), 0u);
  pool.Give(nullptr, 8 * kMiB);  // nothing
  EXPECT_EQ(pool.kept_blocks(), 0u);
}

TEST(BlockPool, SmallRequestsAreNotKept) {
  BlockPool pool;
  void* p = pool.Take(kMiB);
  static_cast<char*>(p)[kMiB - 1] = 1;
  pool.Give(p, kMiB);
  EXPECT_EQ(pool.kept_blocks(), 0u);
}

TEST(BlockPool, KeepsAtMostItsBlockCountDroppingTheOldest) {
  BlockPool pool(2);
  void* a = pool.Take(2 * kMiB);
  void* b = pool.Take(3 * kMiB);
  void* c = pool.Take(4 * kMiB);
  pool.Give(b, 3 * kMiB);
  pool.Give(c, 4 * kMiB);
  pool.Give(a, 2 * kMiB);  // the third: the one given back first (b) is unmapped
  EXPECT_EQ(pool.kept_blocks(), 2u);
  EXPECT_EQ(pool.kept_bytes(), 6 * kMiB);
  EXPECT_EQ(pool.Take(2 * kMiB), a);
  EXPECT_EQ(pool.Take(4 * kMiB), c);
  pool.Give(a, 2 * kMiB);
  pool.Give(c, 4 * kMiB);
  BlockPool none(0);
  none.Give(none.Take(2 * kMiB), 2 * kMiB);
  EXPECT_EQ(none.kept_blocks(), 0u);
}

TEST(BlockPool, ContainersAndArraysTakeFromItAndGiveBack) {
  BlockPool pool;
  const std::size_t n = 3 * kMiB / sizeof(std::uint32_t);
  const std::uint32_t* first = nullptr;
  {
    std::vector<std::uint32_t, PageAllocator<std::uint32_t>> v(n, 7u, PageAllocator<std::uint32_t>(&pool));
    first = v.data();
    EXPECT_EQ(v[n - 1], 7u);
  }
  EXPECT_EQ(pool.kept_blocks(), 1u);
  {
    PageArray<std::uint32_t> a(n, &pool);
    EXPECT_EQ(a.get(), first);
    PageArray<std::uint32_t> moved = std::move(a);  // gives back once, from the new owner
    EXPECT_EQ(a.get(), nullptr);
    EXPECT_EQ(pool.kept_blocks(), 0u);
  }
  EXPECT_EQ(pool.kept_blocks(), 1u);
  // Allocators of different pools differ (containers must not mix their blocks).
  BlockPool other;
  EXPECT_TRUE(PageAllocator<int>(&pool) == PageAllocator<char>(&pool));
  EXPECT_FALSE(PageAllocator<int>(&pool) == PageAllocator<int>(&other));
  EXPECT_FALSE(PageAllocator<int>(&pool) == PageAllocator<int>());
}

TEST(BlockPool, AnImageHoldingThePoolGivesItsBlockBackWhenFreedLater) {
  auto pool = std::make_shared<BlockPool>();
  std::weak_ptr<BlockPool> watch = pool;
  Image<float> img{PageAllocator<float>(pool)};
  img.Reset(1024, 1024, 1, 2.0f);  // 4 MiB: from the pool
  const float* block = img.data();
  Image<float> moved = std::move(img);  // the allocator goes along with the block
  EXPECT_EQ(moved.data(), block);
  moved.Reset(1000, 1000, 1, 3.0f);  // smaller: the same storage
  EXPECT_EQ(moved.data(), block);
  EXPECT_EQ(moved.at(999, 999), 3.0f);
  pool.reset();  // the image keeps the pool alive
  ASSERT_FALSE(watch.expired());
  EXPECT_EQ(watch.lock()->kept_blocks(), 0u);
  {
    Image<float> gone = std::move(moved);
  }  // freed: its block went back to the pool, which then went away with it
  EXPECT_TRUE(watch.expired());
  // And while the pool lives, the block is kept for the next request.
  auto p2 = std::make_shared<BlockPool>();
  const float* b2 = nullptr;
  {
    Image<float> a{PageAllocator<float>(p2)};
    a.Reset(1024, 1024);
    b2 = a.data();
  }
  EXPECT_EQ(p2->kept_blocks(), 1u);
  EXPECT_EQ(p2->Take(4 * kMiB), b2);
  p2->Give(const_cast<float*>(b2), 4 * kMiB);
}

TEST(BlockPool, ThreadsNeverShareABlock) {
  // Each thread takes a block, writes its mark over it, checks it and gives
  // it back, many times: a block handed to two threads at once shows up as
  // a foreign mark.
  BlockPool pool;
  std::vector<std::thread> workers;
  std::vector<int> errors(4, 0);
  for (int t = 0; t < 4; ++t)
    workers.emplace_back([&, t] {
      for (int k = 0; k < 50; ++k) {
        const std::size_t bytes = (2 + static_cast<std::size_t>((k + t) % 3)) * kMiB;
        auto* p = static_cast<std::uint8_t*>(pool.Take(bytes));
        for (std::size_t i = 0; i < bytes; i += 4096) p[i] = static_cast<std::uint8_t>(t + 1);
        std::this_thread::sleep_for(std::chrono::microseconds(200));  // hold it while the others run
        for (std::size_t i = 0; i < bytes; i += 4096)
          if (p[i] != static_cast<std::uint8_t>(t + 1)) ++errors[static_cast<std::size_t>(t)];
        pool.Give(p, bytes);
      }
    });
  for (auto& w : workers) w.join();
  for (int e : errors) EXPECT_EQ(e, 0);
  EXPECT_GT(pool.reused(), 0u);
  EXPECT_LE(pool.kept_blocks(), 16u);
}

#if defined(__linux__)
TEST(BlockPool, KeptBlocksStayResidentUntilCleared) {
  const std::size_t before = ResidentBytes();
  BlockPool pool;
  {
    PageArray<std::uint8_t> a(64 * kMiB, &pool);
    for (std::size_t i = 0; i < a.size(); i += 4096) a.get()[i] = 1;
  }
  EXPECT_GE(ResidentBytes(), before + 60 * kMiB);  // kept: the next frame's pages are already there
  pool.Clear();
  EXPECT_LT(ResidentBytes(), before + 8 * kMiB);
}
#endif

}  // namespace
}  // namespace segstereo
