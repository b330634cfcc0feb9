// Deterministic fork-join helpers (internal). Work is split into fixed
// pieces whose results do not depend on the thread count; exceptions thrown
// by any piece reach the caller.
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace segstereo::detail {

// Runs a() and b(), on two threads when `parallel`.
template <class A, class B>
void RunPair(bool parallel, A&& a, B&& b) {
  if (!parallel) {
    a();
    b();
    return;
  }
  std::exception_ptr err;
  std::thread th([&] {
    try {
      b();
    } catch (...) {
      err = std::current_exception();
    }
  });
  try {
    a();
  } catch (...) {
    th.join();
    throw;
  }
  th.join();
  if (err) std::rethrow_exception(err);
}

// Calls fn(begin, end, piece) over [0, n) split into `threads` contiguous pieces.
template <class F>
void ParallelFor(int threads, std::size_t n, F&& fn) {
  const std::size_t pieces = std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(threads), n));
  if (pieces == 1) {
    fn(std::size_t{0}, n, std::size_t{0});
    return;
  }
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(pieces);
  const std::size_t chunk = (n + pieces - 1) / pieces;
  for (std::size_t p = 1; p < pieces; ++p)
    pool.emplace_back([&, p] {
      try {
        fn(std::min(n, p * chunk), std::min(n, (p + 1) * chunk), p);
      } catch (...) {
        errors[p] = std::current_exception();
      }
    });
  try {
    fn(std::size_t{0}, std::min(n, chunk), std::size_t{0});
  } catch (...) {
    errors[0] = std::current_exception();
  }
  for (auto& t : pool) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace segstereo::detail
