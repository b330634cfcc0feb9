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

namespace segstereo {

void* BlockPool::Take(std::size_t bytes) {
  if (bytes < detail::kPageBlockBytes) return ::operator new(bytes);
  {
    std::lock_guard<std::mutex> lock(mu_);
    // The smallest kept block that fits, unless it is more than twice the
    // request (a census-sized block would sit under a small array).
    auto best = kept_.end();
    for (auto it = kept_.begin(); it != kept_.end(); ++it)
      if (it->len >= bytes && it->len / 2 < bytes && (best == kept_.end() || it->len < best->len)) best = it;
    if (best != kept_.end()) {
      out_.reserve(out_.size() + 1);  // may throw: before anything changed
      const Block b = *best;
      kept_.erase(best);
      out_.push_back(b);
      ++reused_;
      return b.p;
    }
  }
  return detail::AllocatePages(bytes);
}

void BlockPool::Give(void* p, std::size_t bytes) noexcept {
  if (!p) return;
  if (bytes < detail::kPageBlockBytes) {
    ::operator delete(p);
    return;
  }
  std::lock_guard<std::mutex> lock(mu_);
  std::size_t len = bytes;
  for (auto it = out_.begin(); it != out_.end(); ++it)
    if (it->p == p) {
      len = it->len;
      out_.erase(it);
      break;
    }
  try {
    kept_.push_back(Block{p, len});
  } catch (...) {  // no memory for the record: unmap instead
    detail::FreePages(p, len);
    return;
  }
  if (kept_.size() > max_blocks_) {  // the one given back longest ago
    detail::FreePages(kept_.front().p, kept_.front().len);
    kept_.erase(kept_.begin());
  }
}

void BlockPool::Clear() noexcept {
  std::lock_guard<std::mutex> lock(mu_);
  for (const Block& b : kept_) detail::FreePages(b.p, b.len);
  kept_.clear();
}

std::size_t BlockPool::kept_blocks() const {
  std::lock_guard<std::mutex> lock(mu_);
  return kept_.size();
}

std::size_t BlockPool::kept_bytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::size_t n = 0;
  for (const Block& b : kept_) n += b.len;
  return n;
}

std::size_t BlockPool::reused() const {
  std::lock_guard<std::mutex> lock(mu_);
  return reused_;
}

}  // namespace segstereo
