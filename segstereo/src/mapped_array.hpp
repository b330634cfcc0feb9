// A growable array of trivially copyable records for buffers that grow
// while a frame is processed (one descriptor per segment as segments close).
// Its storage is mapped pages grown with mremap: no block is left behind as
// it grows (through malloc, the blocks a doubling vector left behind stayed
// in the heap once malloc's mmap threshold had risen, and the peak RSS of a
// 6 MP match rose by 6 MB), and pages already written are moved, not
// copied, so each page is faulted in once. Elsewhere (no mremap): malloc and
// realloc. With a BlockPool (a matcher that keeps its buffers) it starts in
// a block of the expected size taken from the pool (last frame's block,
// already resident) and gives its storage back at the end.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <new>
#include <type_traits>

#include "segstereo/page_allocator.hpp"

#if defined(__linux__)
#include <sys/mman.h>
#define SEGSTEREO_HAVE_MREMAP 1
#endif

namespace segstereo::detail {

template <class T>
class MappedArray {
  static_assert(std::is_trivially_copyable_v<T>, "records are moved as bytes");

 public:
  MappedArray() = default;
  // Room for `reserve` records from `pool` (when that is a pooled block,
  // kPageBlockBytes or more; else as without a pool); the storage goes back
  // to the pool when the array is destroyed. Growing beyond moves the
  // records into a fresh mapping.
  MappedArray(BlockPool* pool, std::size_t reserve) {
#if defined(SEGSTEREO_HAVE_MREMAP)
    pool_ = pool;
    if (pool && reserve <= static_cast<std::size_t>(-1) / sizeof(T) && reserve * sizeof(T) >= detail::kPageBlockBytes) {
      data_ = static_cast<T*>(pool->Take(reserve * sizeof(T)));
      capacity_ = reserve;
      pooled_ = true;
    }
#else
    (void)pool;
    (void)reserve;
#endif
  }
  MappedArray(const MappedArray&) = delete;
  MappedArray& operator=(const MappedArray&) = delete;
  ~MappedArray() { Release(); }

  void push_back(const T& v) {
    if (size_ == capacity_) Grow();
    std::memcpy(static_cast<void*>(data_ + size_), &v, sizeof(T));
    ++size_;
  }
  const T* data() const { return data_; }
  std::size_t size() const { return size_; }
  const T& operator[](std::size_t i) const { return data_[i]; }

 private:
  void Grow() {
    // 64 KiB first, then doubling.
    const std::size_t old_bytes = capacity_ * sizeof(T);
    std::size_t bytes = old_bytes ? 2 * old_bytes : (std::size_t{64} << 10);
    if (bytes / 2 < old_bytes) throw std::bad_alloc();
#if defined(SEGSTEREO_HAVE_MREMAP)
    if (pooled_) {  // a pool's block is not remapped: copy into a mapping of our own
      void* q = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (q == MAP_FAILED) throw std::bad_alloc();
      std::memcpy(q, static_cast<const void*>(data_), size_ * sizeof(T));
      pool_->Give(data_, old_bytes);
      pooled_ = false;
      data_ = static_cast<T*>(q);
      capacity_ = bytes / sizeof(T);
      return;
    }
    void* p = data_ ? mremap(data_, old_bytes, bytes, MREMAP_MAYMOVE)
                    : mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
#else
    void* p = std::realloc(data_, bytes);
    if (!p) throw std::bad_alloc();
#endif
    data_ = static_cast<T*>(p);
    capacity_ = bytes / sizeof(T);
  }
  void Release() {
    if (!data_) return;
#if defined(SEGSTEREO_HAVE_MREMAP)
    // A mapping of our own large enough for the pool goes there too (the
    // pool unmaps it with munmap, as here).
    if (pool_ && (pooled_ || capacity_ * sizeof(T) >= detail::kPageBlockBytes))
      pool_->Give(data_, capacity_ * sizeof(T));
    else
      munmap(data_, capacity_ * sizeof(T));
#else
    std::free(data_);
#endif
    data_ = nullptr;
  }

  T* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t capacity_ = 0;
  BlockPool* pool_ = nullptr;
  bool pooled_ = false;  // data_ came from pool_
};

}  // namespace segstereo::detail
