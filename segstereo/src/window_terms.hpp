// The plane selection's local-search cost kernel (plane_selector.cpp): the
// interpolated census terms of samples whose disparity falls inside their
// cached Hamming window. An AVX2 version, chosen at run time (the library
// is built for x86-64-v2, SSE4.1), takes 8 samples at a time with one
// gather of the windows' byte pairs; the SSE4.1 loop in plane_selector.cpp
// takes 4, and WindowTermsReference is the plain definition both are
// tested against. All give the same integers.
#pragma once

#include <cstddef>
#include <cstdint>

namespace segstereo {
namespace detail {

// Window layout: kWindowSpan Hamming distances per sample (-1: outside the
// right view), entry j at integer disparity base - kWindowHalf + j.
constexpr int kWindowHalf = 4;
constexpr int kWindowSpan = 2 * kWindowHalf + 2;
constexpr int kWindowFracBits = 8;  // fixed-point disparities, 1/256 px
// The AVX2 gather reads 4 bytes at a byte pair: the window buffer needs
// this many bytes after its last sample's.
constexpr std::size_t kWindowPad = 16;

struct WindowTermsIn {
  const std::int32_t* d;     // current fixed-point disparity per sample
  const std::int32_t* base;  // the window's integer disparity per sample
  const std::int32_t* t;     // per-sample offset (null: tc for every sample)
  std::int32_t tc;
  std::int32_t sign;         // +1 or -1: the move is sign * offset
  const std::int8_t* h;      // the windows, kWindowSpan per sample
  std::int32_t dmin, dmax;   // fixed-point clamp of the disparity
};

struct WindowTermsOut {
  std::int64_t sum = 0;  // terms in 1/256 distance units
  std::int64_t out = 0;  // samples whose window entries are -1 (outside the right view)
  std::size_t done = 0;  // samples [k0, done) were summed
};

// Samples [k0, m) in groups of 8, stopping before the first group with a
// sample whose disparity leaves its window (the caller costs that group
// another way); done is where it stopped. Call only when HasAvx2().
WindowTermsOut WindowTermsAvx2(const WindowTermsIn& in, std::size_t k0, std::size_t m);
// Whether this CPU runs WindowTermsAvx2 (cpuid; false where it is not built).
bool HasAvx2();

// The definition, one sample at a time, with the same stopping rule (in
// groups of 8): the tests' oracle.
WindowTermsOut WindowTermsReference(const WindowTermsIn& in, std::size_t k0, std::size_t m);

}  // namespace detail
}  // namespace segstereo
