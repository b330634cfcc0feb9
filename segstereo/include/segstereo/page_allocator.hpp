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
// kernel zeroes (malloc would hand back pages it already had; 6 % of a 6 MP
// match). A BlockPool (below) keeps freed blocks for the next frame instead.
// Smaller blocks, and other systems, use operator new. Contents are
// unspecified until written (std::vector value-initialises as usual).
#pragma once

#include <cstddef>
#include <memory>
#include <mutex>
#include <new>
#include <type_traits>
#include <vector>

namespace segstereo {
namespace detail {

constexpr std::size_t kPageBlockBytes = std::size_t{2} << 20;  // and larger: mapped
// bytes >= kPageBlockBytes: a 2 MiB-aligned mapping (throws std::bad_alloc).
void* AllocatePages(std::size_t bytes);
void FreePages(void* p, std::size_t bytes);

}  // namespace detail

// Mapped blocks kept between frames: a block given back stays mapped (its
// pages resident, already zeroed and faulted in) and serves a later request
// of at most its size and more than half of it, so a matcher called frame
// after frame stops paying the kernel for fresh pages (docs/MATCHER.md).
// Owned by whoever calls repeatedly (a StereoMatcher with keep_buffers); it
// holds at most `max_blocks` blocks (beyond that the one given back longest
// ago is unmapped: a block that is not needed again ages out). Requests
// below kPageBlockBytes go to operator new as usual. Thread-safe. A block
// must go back to the pool it came from while that pool exists (a
// PageAllocator holding the pool by shared_ptr sees to that).
class BlockPool {
 public:
  explicit BlockPool(std::size_t max_blocks = 8) : max_blocks_(max_blocks) {}
  BlockPool(const BlockPool&) = delete;
  BlockPool& operator=(const BlockPool&) = delete;
  ~BlockPool() { Clear(); }

  // At least `bytes` bytes (policy above); throws std::bad_alloc.
  void* Take(std::size_t bytes);
  // p must come from Take(bytes) of this pool (or be null).
  void Give(void* p, std::size_t bytes) noexcept;
  // Unmaps the kept blocks (blocks out stay valid).
  void Clear() noexcept;
  std::size_t kept_blocks() const;
  std::size_t kept_bytes() const;  // mapped bytes of the kept blocks
  std::size_t reused() const;      // Takes served by a kept block, since construction

 private:
  struct Block {
    void* p;
    std::size_t len;  // mapped length (>= the bytes asked for)
  };
  mutable std::mutex mu_;
  std::size_t max_blocks_;
  std::vector<Block> kept_;  // given back, free; oldest first
  std::vector<Block> out_;   // taken from a kept block: Give needs its mapped length
  std::size_t reused_ = 0;
};

namespace detail {

// The policy above, from `pool` when there is one (PageAllocator, PageArray).
inline void* AllocateBlock(std::size_t bytes, BlockPool* pool) {
  if (pool) return pool->Take(bytes);
  return bytes >= kPageBlockBytes ? AllocatePages(bytes) : ::operator new(bytes);
}
inline void FreeBlock(void* p, std::size_t bytes, BlockPool* pool) noexcept {
  if (pool) pool->Give(p, bytes);
  else if (!p) return;
  else if (bytes >= kPageBlockBytes) FreePages(p, bytes);
  else ::operator delete(p);
}

}  // namespace detail

// A std allocator with the policy above (Image<T>'s storage). With a pool,
// large blocks come from and go back to it. Given a shared_ptr it keeps the
// pool alive (an image handed to the caller can outlive the matcher whose
// pool it came from); given a raw pointer the caller guarantees that the
// pool outlives the container (working buffers of one call).
template <class T>
struct PageAllocator {
  using value_type = T;
  using propagate_on_container_move_assignment = std::true_type;
  using propagate_on_container_swap = std::true_type;
  PageAllocator() = default;
  explicit PageAllocator(std::shared_ptr<BlockPool> pool) noexcept : pool_(std::move(pool)) {}
  // Not owning (the aliasing constructor with no owner).
  explicit PageAllocator(BlockPool* pool) noexcept : pool_(std::shared_ptr<void>(), pool) {}
  template <class U>
  PageAllocator(const PageAllocator<U>& o) noexcept : pool_(o.shared_pool()) {}
  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_alloc();
    return static_cast<T*>(detail::AllocateBlock(n * sizeof(T), pool_.get()));
  }
  void deallocate(T* p, std::size_t n) noexcept { detail::FreeBlock(p, n * sizeof(T), pool_.get()); }
  BlockPool* pool() const noexcept { return pool_.get(); }
  const std::shared_ptr<BlockPool>& shared_pool() const noexcept { return pool_; }
  template <class U>
  bool operator==(const PageAllocator<U>& o) const noexcept { return pool() == o.pool(); }
  template <class U>
  bool operator!=(const PageAllocator<U>& o) const noexcept { return pool() != o.pool(); }

 private:
  std::shared_ptr<BlockPool> pool_;
};

// An uninitialised array of trivial T with the same policy, for buffers
// whose every element is written before it is read (the first touch then
// happens where they are written, e.g. in parallel tasks). With a pool: as
// for PageAllocator.
template <class T>
class PageArray {
 public:
  PageArray() = default;
  explicit PageArray(std::size_t n, BlockPool* pool = nullptr) : n_(n), pool_(pool) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_alloc();
    p_ = static_cast<T*>(detail::AllocateBlock(n * sizeof(T), pool));
  }
  PageArray(const PageArray&) = delete;
  PageArray& operator=(const PageArray&) = delete;
  PageArray(PageArray&& o) noexcept : p_(o.p_), n_(o.n_), pool_(o.pool_) {
    o.p_ = nullptr;
    o.n_ = 0;
  }
  PageArray& operator=(PageArray&& o) noexcept {
    if (this != &o) {
      Free();
      p_ = o.p_;
      n_ = o.n_;
      pool_ = o.pool_;
      o.p_ = nullptr;
      o.n_ = 0;
    }
    return *this;
  }
  ~PageArray() { Free(); }
  T* get() const { return p_; }
  std::size_t size() const { return n_; }

 private:
  void Free() noexcept { detail::FreeBlock(p_, n_ * sizeof(T), pool_); }
  T* p_ = nullptr;
  std::size_t n_ = 0;
  BlockPool* pool_ = nullptr;
};

}  // namespace segstereo
