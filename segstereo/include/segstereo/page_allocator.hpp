// Allocation of large working buffers (images, the plane selector's census
// image, the grouping's per-segment arrays).
//
// Blocks of 2 MiB and more are mapped on their own, aligned to 2 MiB, and
// marked for transparent huge pages (Linux, MADV_HUGEPAGE; the system's
// setting decides whether it takes effect). Why:
// - a fresh 6 MP float image is 23 MB; with 4 KiB pages its first touch
//   takes about 5800 page faults (8-12 ms here), with 2 MiB pages 12;
// - the plane selection reads the census image at random; with 2 MiB pages
//   those reads miss the TLB far less often;
// - the block goes back to the system when freed, instead of staying in
//   malloc's heap (which raised the peak RSS, docs/MATCHER.md).
// The price: a mapped block is new pages on every allocation, which the
// kernel zeroes (malloc would hand back pages it already had). Smaller
// blocks, and other systems, use operator new. Contents are unspecified
// until written (std::vector value-initialises as usual).
#pragma once

#include <cstddef>
#include <new>

namespace segstereo {
namespace detail {

constexpr std::size_t kPageBlockBytes = std::size_t{2} << 20;  // and larger: mapped
// bytes >= kPageBlockBytes: a 2 MiB-aligned mapping (throws std::bad_alloc).
void* AllocatePages(std::size_t bytes);
void FreePages(void* p, std::size_t bytes);

inline void* AllocateBlock(std::size_t bytes) {
  return bytes >= kPageBlockBytes ? AllocatePages(bytes) : ::operator new(bytes);
}
inline void FreeBlock(void* p, std::size_t bytes) {
  if (!p) return;
  if (bytes >= kPageBlockBytes) FreePages(p, bytes);
  else ::operator delete(p);
}

}  // namespace detail

// A stateless std allocator with the policy above (Image<T>'s storage).
template <class T>
struct PageAllocator {
  using value_type = T;
  PageAllocator() = default;
  template <class U>
  PageAllocator(const PageAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_alloc();
    return static_cast<T*>(detail::AllocateBlock(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept { detail::FreeBlock(p, n * sizeof(T)); }
  template <class U>
  bool operator==(const PageAllocator<U>&) const noexcept { return true; }
  template <class U>
  bool operator!=(const PageAllocator<U>&) const noexcept { return false; }
};

// An uninitialised array of trivial T with the same policy, for buffers
// whose every element is written before it is read (the first touch then
// happens where they are written, e.g. in parallel tasks).
template <class T>
class PageArray {
 public:
  PageArray() = default;
  explicit PageArray(std::size_t n) : n_(n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_alloc();
    p_ = static_cast<T*>(detail::AllocateBlock(n * sizeof(T)));
  }
  PageArray(const PageArray&) = delete;
  PageArray& operator=(const PageArray&) = delete;
  PageArray(PageArray&& o) noexcept : p_(o.p_), n_(o.n_) {
    o.p_ = nullptr;
    o.n_ = 0;
  }
  PageArray& operator=(PageArray&& o) noexcept {
    if (this != &o) {
      detail::FreeBlock(p_, n_ * sizeof(T));
      p_ = o.p_;
      n_ = o.n_;
      o.p_ = nullptr;
      o.n_ = 0;
    }
    return *this;
  }
  ~PageArray() { detail::FreeBlock(p_, n_ * sizeof(T)); }
  T* get() const { return p_; }
  std::size_t size() const { return n_; }

 private:
  T* p_ = nullptr;
  std::size_t n_ = 0;
};

}  // namespace segstereo
