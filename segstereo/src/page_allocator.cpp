#include "segstereo/page_allocator.hpp"

#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace segstereo::detail {

namespace {
constexpr std::size_t kSmallPage = 4096;
std::size_t RoundUp(std::size_t v, std::size_t to) { return (v + to - 1) / to * to; }
}  // namespace

void* AllocatePages(std::size_t bytes) {
#if defined(__linux__)
  if (bytes > static_cast<std::size_t>(-1) / 2) throw std::bad_alloc();
  // The length stays a multiple of 4 KiB, not of 2 MiB: a last, partial
  // 2 MiB range gets small pages rather than a huge page half of which is
  // never used.
  const std::size_t len = RoundUp(bytes, kSmallPage);
  const std::size_t slack = kPageBlockBytes - kSmallPage;
  void* raw = mmap(nullptr, len + slack, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const std::uintptr_t r = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t a = RoundUp(r, kPageBlockBytes);
  if (a > r) munmap(raw, a - r);  // trim to the aligned range
  const std::uintptr_t end = a + len, raw_end = r + len + slack;
  if (raw_end > end) munmap(reinterpret_cast<void*>(end), raw_end - end);
#if defined(MADV_HUGEPAGE)
  madvise(reinterpret_cast<void*>(a), len, MADV_HUGEPAGE);  // a hint; failure is harmless
#endif
  return reinterpret_cast<void*>(a);
#else
  return ::operator new(bytes);
#endif
}

void FreePages(void* p, std::size_t bytes) {
#if defined(__linux__)
  munmap(p, RoundUp(bytes, kSmallPage));
#else
  ::operator delete(p);
#endif
}

}  // namespace segstereo::detail
