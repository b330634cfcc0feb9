// The streaming line-wise segmenter. See docs/SEGMENTER.md for the rules and
// segmenter_reference.cpp for the same rules written plainly.
//
// State: two run tables (previous and current row, at most `width` runs each)
// and a table of label slots. A slot is a provisional segment: a union-find
// node plus the descriptor accumulators. Slots are recycled through a free
// list when a segment closes or when a merged-away label is no longer
// referenced (end of the row that merged it), so the table never exceeds
// 2 * width slots.
//
// Adjacency between live segments is kept in symmetric per-slot lists of
// handles (slot, generation). A slot's generation is bumped whenever it is
// freed, so stale handles are recognised without searching. Handles to a
// label merged away in this row are rewritten to the survivor at the end of
// the row (only the lists of the merged labels' neighbours: "dirty" slots).
// When a segment closes, its id is pushed into the earlier-neighbour lists of
// its live neighbours; its own list holds the ids of those closed before it.
#include "segstereo/segmenter.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__SSE4_1__)
#include <smmintrin.h>
#endif

#include "segment_edges.hpp"
#include "segstereo/errors.hpp"
#include "segstereo/line_filter.hpp"

#if defined(__GNUC__) || defined(__clang__)
#define SEGSTEREO_UNLIKELY(x) __builtin_expect(!!(x), 0)
#else
#define SEGSTEREO_UNLIKELY(x) (x)
#endif

namespace segstereo {

namespace {

constexpr int kMaxWidth = 1 << 23;  // keeps S_r * n_q and T * n_r * n_q inside int64 for uint16
constexpr std::int32_t kClosed = std::numeric_limits<std::int32_t>::min();
constexpr std::int32_t kClosing = kClosed + 1;  // end of row: on the list of segments to close
constexpr std::uint64_t kNoHandle = ~std::uint64_t{0};
constexpr std::uint32_t kMinAdjacencyLimit = 16;
// Slots and the emitted segment keep span / id buffers of at most this many
// entries for reuse; larger ones leave with the segment (memory O(width)).
constexpr std::size_t kKeptCapacity = 64;

std::string Field(const char* name, const std::string& what) {
  return std::string("SegmenterOptions.") + name + " " + what;
}

// A label slot is two cache-line pairs: a Node (what Link, the samples and
// the closing pass touch) and Lists (what the adjacency recording and the
// closing of neighbours touch), in parallel arrays.
//
// Node: the union-find node and the descriptor accumulators, 128 bytes.
struct alignas(128) Node {
  // Line 0: touched for every run.
  std::int32_t parent = 0;
  std::int32_t last_row = kClosed;  // last row with a run; kClosed when free
  std::int32_t y0 = 0;
  std::int32_t x_min = 0;
  std::int32_t x_max = 0;
  std::int32_t run_count = 0;
  std::int32_t stride_log2 = 0;  // edge samples at rows y % (1 << stride_log2) == 0
  bool merged = false;           // merged away in this row; freed at its end
  bool dirty = false;            // adjacency list needs rewriting at the end of the row
  bool spans_unsorted = false;   // spans were concatenated by a merge
  bool earlier_unsorted = false; // earlier ids were concatenated by a merge (may also repeat)
  std::int64_t area = 0;
  std::int64_t sum_x = 0;
  std::int64_t sum_y = 0;
  std::int64_t sum[kMaxChannels] = {};  // line 1 from sum[1]
  std::int64_t sum_sq[kMaxChannels] = {};
  std::int64_t stamp = 0;        // creation order within the frame: merges keep the older label
  std::int32_t right_run = 0;    // end of row: the run that ends the segment's sample row
  std::int32_t sample_row = -1;  // end of row: the row of the sample being made (its first run seen)
};
static_assert(sizeof(Node) == 128, "two cache lines");

// Handles of adjacent live labels (may repeat until compacted). Invariant:
// size <= limit < cap, so an insertion writes first and then keeps the entry
// or not without a branch; reaching the limit compacts or grows the list
// (rare). Sizes are 32-bit so that the 64-bit handle stores cannot alias
// them (the compiler would reload them otherwise).
struct AdjList {
  std::unique_ptr<std::uint64_t[]> buf{new std::uint64_t[kMinAdjacencyLimit + 1]};
  std::uint32_t size = 0;
  std::uint32_t limit = kMinAdjacencyLimit;
  std::uint32_t cap = kMinAdjacencyLimit + 1;  // entries in buf
  const std::uint64_t* begin() const { return buf.get(); }
  const std::uint64_t* end() const { return buf.get() + size; }
  void clear() { size = 0; }
  void Reserve(std::uint32_t n) {  // room for n entries and the spare one
    if (n >= limit) limit = n;
    if (cap <= limit) {
      const std::uint32_t c = 2 * limit + 1;
      std::unique_ptr<std::uint64_t[]> b(new std::uint64_t[c]);
      std::copy(begin(), end(), b.get());
      buf.swap(b);
      cap = c;
    }
  }
  void Append(AdjList& other) {  // moves other's entries here
    if (other.size > size) {
      buf.swap(other.buf);
      std::swap(size, other.size);
      std::swap(limit, other.limit);
      std::swap(cap, other.cap);
    }
    Reserve(size + other.size);
    std::copy(other.begin(), other.end(), buf.get() + size);
    size += other.size;
    other.size = 0;
  }
};

// Ids of adjacent segments that closed already: increasing (they arrive as
// neighbours close) unless a merge concatenated two lists. Storage entry 0 is
// a sentinel (-1, never an id), so "same as the last id" needs no emptiness
// test, and there is always a spare entry, so an append writes first and then
// keeps the entry or not without a branch.
struct IdList {
  static constexpr std::uint32_t kInitial = 8;
  std::unique_ptr<std::int32_t[]> buf{NewBuffer(kInitial)};
  std::uint32_t size = 0;
  std::uint32_t cap = kInitial;  // entries in buf, the sentinel included
  static std::int32_t* NewBuffer(std::uint32_t n) {
    std::int32_t* b = new std::int32_t[n];
    b[0] = -1;
    return b;
  }
  std::int32_t* data() { return buf.get() + 1; }
  const std::int32_t* begin() const { return buf.get() + 1; }
  const std::int32_t* end() const { return buf.get() + 1 + size; }
  void clear() { size = 0; }
  void Reserve(std::size_t n) {  // room for n entries, the spare one and the sentinel
    if (cap < n + 2) {
      const std::uint32_t c = static_cast<std::uint32_t>(std::max<std::size_t>(2 * cap, n + 2));
      std::unique_ptr<std::int32_t[]> b(NewBuffer(c));
      std::copy(begin(), end(), b.get() + 1);
      buf.swap(b);
      cap = c;
    }
  }
  // Appends id unless it is the last entry.
  void PushUnlessLast(std::int32_t id) {
    if (size + 2 >= cap) Reserve(size + 1);
    std::int32_t* const d = data();
    d[size] = id;
    size += static_cast<std::uint32_t>(d[static_cast<std::ptrdiff_t>(size) - 1] != id);
  }
  void Append(IdList& other) {  // moves other's entries here
    if (other.size > size) {
      buf.swap(other.buf);
      std::swap(size, other.size);
      std::swap(cap, other.cap);
    }
    Reserve(static_cast<std::size_t>(size) + other.size);
    std::copy(other.begin(), other.end(), data() + size);
    size += other.size;
    other.size = 0;
  }
  void SortUnique() {
    std::int32_t* const d = data();
    std::sort(d, d + size);
    size = static_cast<std::uint32_t>(std::unique(d, d + size) - d);
  }
  void Trim(std::size_t keep) {  // drops a large buffer (memory O(width))
    if (cap > keep) {
      buf.reset(NewBuffer(kInitial));
      cap = kInitial;
      size = 0;
    }
  }
};

// Lists: the slot's generation, the adjacency cache and the variable-size
// lists, 128 bytes. Line 0 is all an adjacency event needs of a slot.
struct alignas(128) Lists {
  std::uint32_t gen = 1;  // bumped when the slot is freed: handles (slot, gen) to it go stale
  std::uint32_t cache_next = 0;
  // Recently added adjacency partners: an event with one of them is already
  // in both lists, so it is skipped without touching the lists.
  std::uint64_t cache[4] = {kNoHandle, kNoHandle, kNoHandle, kNoHandle};
  AdjList adj;
  // Line 1.
  IdList earlier;  // ids of adjacent segments already closed
  std::vector<EdgeSample> edges;
  std::vector<Span> spans;
};
static_assert(sizeof(Lists) == 128, "two cache lines");

// Runs of one row. Run i covers [bounds[i], bounds[i+1]); its channel sums
// and sums of squares are interleaved per run (Moments<C>(i): C sums, then C
// sums of squares), so that the run detector, which stores them at every
// pixel, needs one base pointer instead of 2C (with 2C the colour loop ran
// out of registers and spilled its loop state).
struct RowRuns {
  int count = 0;
  std::vector<std::int32_t> bounds;
  std::vector<std::int32_t> label;
  std::vector<std::int32_t> first_prev;  // Link: the first run of the previous row it overlaps
  std::vector<std::int64_t> moments;

  void Allocate(int width, int channels) {
    const std::size_t w = static_cast<std::size_t>(width);
    bounds.assign(w + 1, 0);
    label.assign(w, 0);
    first_prev.assign(w, 0);
    moments.assign(w * 2 * static_cast<std::size_t>(channels), 0);
  }
  template <int C>
  std::int64_t* Moments(std::size_t i) {
    return moments.data() + i * 2 * C;
  }
  template <int C>
  const std::int64_t* Moments(std::size_t i) const {
    return moments.data() + i * 2 * C;
  }
  std::size_t bytes() const {
    return (bounds.capacity() + label.capacity() + first_prev.capacity()) * sizeof(std::int32_t) +
           moments.capacity() * sizeof(std::int64_t);
  }
};

// Cuts one work row into runs. A pixel continues the run (n pixels, sums S_c)
// iff for every channel |p*n - S| <= T_run*n and |p - q| <= T_step (q = the
// previous pixel).
//
// The step test depends on pixel data only and runs first, in a vectorisable
// pass. Then two paths, with identical results:
//  - Blocks of kBlock pixels that provably all continue the run are taken at
//    once. Sufficient condition (per channel): every step in the block
//    passes, and the block's values and the run's mean lie in one interval
//    of width T_run: hi - lo <= T_run and hi - T_run <= mean <= lo + T_run
//    (lo, hi: the block's extremes). Each later mean is a weighted average of
//    the old mean and block values, so it stays in the interval too, and
//    every pixel is within T_run of the mean when it is tested. In flat and
//    gently shaded regions (most of a typical image) this passes for most
//    blocks and costs a few instructions a pixel.
//  - Otherwise pixels are decided one at a time, branch-free: the current
//    run's end and sums are stored at every pixel and the run index advances
//    when a pixel starts a new run, so textured rows cost no mispredictions.
//    |e| <= t is tested as (uint64)(e + t) <= 2t.
// step_ok: width + kBlock bytes of scratch.
constexpr int kBlock = 8;

// Extremes and sums of one channel over a block of kBlock pixels.
struct BlockStats {
  std::int64_t lo, hi, sum, sq;
};

template <int C>
inline BlockStats ScalarBlock(const std::uint16_t* row, int x, int c) {
  const std::uint16_t* v = row + static_cast<std::size_t>(x) * C + c;
  BlockStats b{v[0], v[0], 0, 0};
  for (int k = 0; k < kBlock; ++k) {
    const std::int64_t e = v[k * C];
    b.lo = std::min(b.lo, e);
    b.hi = std::max(b.hi, e);
    b.sum += e;
    b.sq += e * e;
  }
  return b;
}

// Grey values below 2^14 (every 8-bit input): 16-bit SIMD lanes, and 8
// squares sum within int32. SSE2 is part of x86-64; elsewhere the scalar loop.
inline BlockStats SmallGreyBlock(const std::uint16_t* row, int x) {
#if defined(__SSE2__)
  const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x));
  __m128i mn = _mm_min_epi16(a, _mm_shuffle_epi32(a, 0x4E));  // halves swapped
  __m128i mx = _mm_max_epi16(a, _mm_shuffle_epi32(a, 0x4E));
  mn = _mm_min_epi16(mn, _mm_shuffle_epi32(mn, 0xB1));  // 32-bit pairs swapped
  mx = _mm_max_epi16(mx, _mm_shuffle_epi32(mx, 0xB1));
  mn = _mm_min_epi16(mn, _mm_shufflelo_epi16(mn, 0xB1));  // 16-bit pairs swapped
  mx = _mm_max_epi16(mx, _mm_shufflelo_epi16(mx, 0xB1));
  __m128i sum = _mm_madd_epi16(a, _mm_set1_epi16(1));  // 4 pair sums
  __m128i sq = _mm_madd_epi16(a, a);                   // 4 pair sums of squares
  sum = _mm_add_epi32(sum, _mm_shuffle_epi32(sum, 0x4E));
  sq = _mm_add_epi32(sq, _mm_shuffle_epi32(sq, 0x4E));
  sum = _mm_add_epi32(sum, _mm_shuffle_epi32(sum, 0xB1));
  sq = _mm_add_epi32(sq, _mm_shuffle_epi32(sq, 0xB1));
  return BlockStats{_mm_cvtsi128_si32(mn) & 0xffff, _mm_cvtsi128_si32(mx) & 0xffff, _mm_cvtsi128_si32(sum),
                    _mm_cvtsi128_si32(sq)};
#else
  return ScalarBlock<1>(row, x, 0);
#endif
}

// The three channels of an RGB block of 8-bit input (work values below 2^14):
// the 24 interleaved values deinterleaved by byte shuffles, extremes by
// PHMINPOSUW, sums (and, with kSq, sums of squares: 8 x (2^14)^2 < 2^31) by
// pair-wise multiply-adds. The scalar block spilled most of its 72 values.
template <bool kSq>
inline void SmallColourBlock(const std::uint16_t* row, int x, BlockStats out[3]) {
#if defined(__SSE4_1__)
  const std::uint16_t* v = row + static_cast<std::size_t>(x) * 3;
  const __m128i a0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(v));       // values 0..7
  const __m128i a1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(v + 8));   // 8..15
  const __m128i a2 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(v + 16));  // 16..23
  // Channel c holds values 3k + c: lanes of a0, a1, a2 in turn (-1: zero).
  const __m128i ch[3] = {
      _mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(a0, _mm_setr_epi8(0, 1, 6, 7, 12, 13, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1)),
                                _mm_shuffle_epi8(a1, _mm_setr_epi8(-1, -1, -1, -1, -1, -1, 2, 3, 8, 9, 14, 15, -1, -1, -1, -1))),
                   _mm_shuffle_epi8(a2, _mm_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 4, 5, 10, 11))),
      _mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(a0, _mm_setr_epi8(2, 3, 8, 9, 14, 15, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1)),
                                _mm_shuffle_epi8(a1, _mm_setr_epi8(-1, -1, -1, -1, -1, -1, 4, 5, 10, 11, -1, -1, -1, -1, -1, -1))),
                   _mm_shuffle_epi8(a2, _mm_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 0, 1, 6, 7, 12, 13))),
      _mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(a0, _mm_setr_epi8(4, 5, 10, 11, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1)),
                                _mm_shuffle_epi8(a1, _mm_setr_epi8(-1, -1, -1, -1, 0, 1, 6, 7, 12, 13, -1, -1, -1, -1, -1, -1))),
                   _mm_shuffle_epi8(a2, _mm_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 2, 3, 8, 9, 14, 15)))};
  const __m128i ones = _mm_set1_epi16(1), all = _mm_set1_epi16(-1);
  // [sum R, sum G, sum B, 0] from the pair sums of each channel.
  const __m128i zero = _mm_setzero_si128();
  const __m128i sums = _mm_hadd_epi32(_mm_hadd_epi32(_mm_madd_epi16(ch[0], ones), _mm_madd_epi16(ch[1], ones)),
                                      _mm_hadd_epi32(_mm_madd_epi16(ch[2], ones), zero));
  __m128i sq = zero;
  if constexpr (kSq)
    sq = _mm_hadd_epi32(_mm_hadd_epi32(_mm_madd_epi16(ch[0], ch[0]), _mm_madd_epi16(ch[1], ch[1])),
                        _mm_hadd_epi32(_mm_madd_epi16(ch[2], ch[2]), zero));
  alignas(16) std::int32_t s4[4], q4[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(s4), sums);
  _mm_store_si128(reinterpret_cast<__m128i*>(q4), sq);
  for (int c = 0; c < 3; ++c) {
    out[c].lo = _mm_cvtsi128_si32(_mm_minpos_epu16(ch[c])) & 0xffff;
    out[c].hi = 0xffff - (_mm_cvtsi128_si32(_mm_minpos_epu16(_mm_xor_si128(ch[c], all))) & 0xffff);
    out[c].sum = s4[c];
    out[c].sq = q4[c];
  }
#else
  for (int c = 0; c < 3; ++c) out[c] = ScalarBlock<3>(row, x, c);
#endif
}

// kSmall: every work value is below 2^14 (8-bit input), which allows SIMD for grey and colour.
// kSq: accumulate sums of squares (SegmenterOptions::second_moments); without
// them the per-pixel loop stores C values a pixel instead of 2C.
template <int C, bool kSmall, bool kSq>
int DetectRuns(const std::uint16_t* row, int width, std::int64_t t_run, std::int64_t t_step, std::uint8_t* step_ok,
               RowRuns& out) {
  // p(c, x): channel c of pixel x of the interleaved work row.
  const auto p = [row](int c, int x) -> std::int64_t { return row[static_cast<std::size_t>(x) * C + c]; };
  {
    // Written so that the compiler vectorises it.
    const std::uint32_t two_t_step = static_cast<std::uint32_t>(2 * t_step);
    const std::uint32_t ts = static_cast<std::uint32_t>(t_step);
    step_ok[0] = 0;
    const std::uint16_t* r = row;
    if constexpr (kSmall) {
      // 8-bit input: |p - q| <= 255 and T_step <= 255, so the wrap-around
      // test is exact in 16 bits (8 lanes per SSE register).
      const std::uint16_t ts16 = static_cast<std::uint16_t>(ts), two16 = static_cast<std::uint16_t>(two_t_step);
      int x = 1;
#if defined(__SSE4_1__)
      if constexpr (C == 3) {
        // The compiler does not vectorise the stride-3 loop below well (7
        // instructions a pixel). Here 8 pixels' 24 values are tested at
        // once, then each pixel's three flags are gathered by byte shuffles
        // (value 3k + c is channel c of pixel k) and ANDed. Same flags.
        const __m128i vts = _mm_set1_epi16(static_cast<short>(ts16)), vtwo = _mm_set1_epi16(static_cast<short>(two16));
        const __m128i one = _mm_set1_epi8(1);
        for (; x + kBlock <= width; x += kBlock) {
          const std::uint16_t* v = r + static_cast<std::size_t>(x) * 3;
          __m128i g[3];
          for (int k = 0; k < 3; ++k) {
            const __m128i cur = _mm_loadu_si128(reinterpret_cast<const __m128i*>(v + 8 * k));
            const __m128i prv = _mm_loadu_si128(reinterpret_cast<const __m128i*>(v + 8 * k - 3));
            const __m128i d = _mm_add_epi16(_mm_sub_epi16(cur, prv), vts);
            g[k] = _mm_cmpeq_epi16(_mm_min_epu16(d, vtwo), d);  // d <= 2 T_step, unsigned
          }
          const __m128i b01 = _mm_packs_epi16(g[0], g[1]);  // values 0..15: 0 or -1 bytes
          const __m128i b2 = _mm_packs_epi16(g[2], g[2]);   // values 16..23 in bytes 0..7
          const __m128i c0 = _mm_or_si128(_mm_shuffle_epi8(b01, _mm_setr_epi8(0, 3, 6, 9, 12, 15, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1)),
                                          _mm_shuffle_epi8(b2, _mm_setr_epi8(-1, -1, -1, -1, -1, -1, 2, 5, -1, -1, -1, -1, -1, -1, -1, -1)));
          const __m128i c1 = _mm_or_si128(_mm_shuffle_epi8(b01, _mm_setr_epi8(1, 4, 7, 10, 13, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1)),
                                          _mm_shuffle_epi8(b2, _mm_setr_epi8(-1, -1, -1, -1, -1, 0, 3, 6, -1, -1, -1, -1, -1, -1, -1, -1)));
          const __m128i c2 = _mm_or_si128(_mm_shuffle_epi8(b01, _mm_setr_epi8(2, 5, 8, 11, 14, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1)),
                                          _mm_shuffle_epi8(b2, _mm_setr_epi8(-1, -1, -1, -1, -1, 1, 4, 7, -1, -1, -1, -1, -1, -1, -1, -1)));
          _mm_storel_epi64(reinterpret_cast<__m128i*>(step_ok + x),
                           _mm_and_si128(_mm_and_si128(_mm_and_si128(c0, c1), c2), one));
        }
      }
#endif
      for (; x < width; ++x) {
        std::uint8_t ok = 1;
        for (int c = 0; c < C; ++c) {
          const std::uint16_t d = static_cast<std::uint16_t>(r[x * C + c] - r[(x - 1) * C + c] + ts16);
          ok &= static_cast<std::uint8_t>(d <= two16);
        }
        step_ok[x] = ok;
      }
    } else {
      for (int x = 1; x < width; ++x) {
        std::uint32_t ok = 1;
        for (int c = 0; c < C; ++c) {
          const std::uint32_t d = static_cast<std::uint32_t>(r[x * C + c]) - r[(x - 1) * C + c] + ts;
          ok &= static_cast<std::uint32_t>(d <= two_t_step);
        }
        step_ok[x] = static_cast<std::uint8_t>(ok);
      }
    }
  }
  std::int32_t* bounds = out.bounds.data();
  std::int64_t* const mom = out.moments.data();  // run i: mom[2Ci + c] sums, mom[2Ci + C + c] squares
  std::int64_t s[C], q[C];
  for (int c = 0; c < C; ++c) {
    s[c] = p(c, 0);
    q[c] = s[c] * s[c];
  }
  std::int64_t n = 1;
  std::int64_t tn = t_run;  // T_run * n
  std::int64_t idx = 0;
  bounds[0] = 0;
  constexpr std::uint64_t kAllSteps = 0x0101010101010101ull;
  static_assert(kBlock == 8, "the step word below holds 8 flags");
  int x = 1;
  while (x < width) {
    if (x + kBlock <= width) {
      std::uint64_t steps;
      std::memcpy(&steps, step_ok + x, sizeof(steps));
      if (steps == kAllSteps) {
        unsigned ok = 1;
        std::int64_t bs[C], bq[C];
        BlockStats colour[3];
        if constexpr (C == 3 && kSmall) SmallColourBlock<kSq>(row, x, colour);
        for (int c = 0; c < C; ++c) {
          const BlockStats b = C == 3 && kSmall ? colour[c]
                               : C == 1 && kSmall ? SmallGreyBlock(row, x) : ScalarBlock<C>(row, x, c);
          bs[c] = b.sum;
          bq[c] = b.sq;
          // hi - lo <= T, and the mean S/n within [hi - T, lo + T].
          ok &= static_cast<unsigned>((b.hi - b.lo <= t_run) & (b.hi * n - s[c] <= tn) & (s[c] - b.lo * n <= tn));
        }
        if (ok) {
          for (int c = 0; c < C; ++c) {
            s[c] += bs[c];
            if constexpr (kSq) q[c] += bq[c];
          }
          n += kBlock;
          tn += kBlock * t_run;
          x += kBlock;
          continue;
        }
      }
    }
    const int end = std::min(width, x + kBlock);
    for (; x < end; ++x) {
      std::int64_t v[C];
      unsigned ok = step_ok[x];
      for (int c = 0; c < C; ++c) {
        v[c] = p(c, x);
        ok &= static_cast<unsigned>(static_cast<std::uint64_t>(v[c] * n - s[c] + tn) <=
                                    static_cast<std::uint64_t>(2 * tn));
      }
      bounds[idx + 1] = x;
      for (int c = 0; c < C; ++c) {
        mom[idx * 2 * C + c] = s[c];
        if constexpr (kSq) mom[idx * 2 * C + C + c] = q[c];
      }
      idx += 1 - static_cast<std::int64_t>(ok);
      const std::int64_t keep = -static_cast<std::int64_t>(ok);  // all ones: continue; 0: restart
      n = (n & keep) + 1;
      tn = (tn & keep) + t_run;
      for (int c = 0; c < C; ++c) {
        s[c] = (s[c] & keep) + v[c];
        if constexpr (kSq) q[c] = (q[c] & keep) + v[c] * v[c];
      }
    }
  }
  bounds[idx + 1] = width;
  for (int c = 0; c < C; ++c) {
    mom[idx * 2 * C + c] = s[c];
    if constexpr (kSq) mom[idx * 2 * C + C + c] = q[c];  // else the squares stay 0 (Allocate)
  }
  return static_cast<int>(idx + 1);
}

// Transition pixels: a run of one pixel whose value lies between its two
// neighbouring pixels (every channel: min(l, r) <= p <= max(l, r)) is the
// blurred edge between two regions; it joins the run of the closer neighbour
// pixel (L1 distance over channels; a tie goes left). Decided on the runs as
// detected, so chains are exact: consecutive runs i, i+1 are joined when i
// goes right or i+1 goes left. Noise spikes and one-pixel-wide lines are not
// between their neighbours and stay. Compacts the run table in place.
// kSq: the runs carry sums of squares (second_moments); without them the
// squares are all 0 and stay 0, so only the sums are merged.
template <int C, bool kSq>
int AbsorbTransitions(const std::uint16_t* row, int count, RowRuns& runs) {
  if (count < 3) return count;
  std::int32_t* b = runs.bounds.data();
  // join[i]: run i joins run i+1 (kept in the label array, unused until linking).
  std::int32_t* join = runs.label.data();
  // Branch-free: single-pixel runs are common in texture and unpredictable.
  // Runs 1 .. count-2 have both neighbour pixels inside the row.
  join[0] = 0;
  for (int i = 1; i + 1 < count; ++i) {
    const std::int32_t x = b[i];
    const std::uint16_t* p = row + static_cast<std::size_t>(x) * C;
    std::uint32_t between = static_cast<std::uint32_t>(b[i + 1] - x == 1);
    std::int32_t dl = 0, dr = 0;
    for (int c = 0; c < C; ++c) {
      const std::int32_t v = p[c], l = p[c - C], r = p[c + C];
      // min(l, r) <= v <= max(l, r), without the branches std::min/max compile to here.
      between &= static_cast<std::uint32_t>(static_cast<std::int64_t>(v - l) * (v - r) <= 0);
      dl += std::abs(v - l);
      dr += std::abs(v - r);
    }
    const std::uint32_t left = static_cast<std::uint32_t>(dl <= dr);
    join[i - 1] |= static_cast<std::int32_t>(between & left);
    join[i] = static_cast<std::int32_t>(between & (left ^ 1u));
  }
  join[count - 1] = 0;
  // Compact: run i either continues output run out-1 (join[i-1]) or starts run out.
  int out = 0;
  for (int i = 0; i < count; ++i) {
    const std::int32_t cont = i > 0 ? join[i - 1] : 0;
    const int target = out - cont;
    const std::int64_t keep = -static_cast<std::int64_t>(cont);
    b[target + 1] = b[i + 1];
    std::int64_t* const mi = runs.Moments<C>(static_cast<std::size_t>(i));
    std::int64_t* const mt = runs.Moments<C>(static_cast<std::size_t>(target));
    for (int c = 0; c < (kSq ? 2 * C : C); ++c) {
      const std::int64_t v = mi[c];  // read before target may overwrite it (target <= i)
      mt[c] = (mt[c] & keep) + v;
    }
    out = target + 1;
  }
  return out;
}

template <class V>
void AppendInto(V& dst, V& src) {
  if (src.size() > dst.size()) dst.swap(src);
  dst.insert(dst.end(), src.begin(), src.end());
  src.clear();
}

// Records that roots a and b touch (nothing if a == b): appends each to the
// other's list unless b is in a's cache of recent partners (then the pair is
// in both lists already). Branch-free: whether a pair is new is about even in
// textured regions. Returns true when a list reached its limit (the caller
// compacts it, rarely). A free function over raw arrays keeps the callers'
// loops in registers.
inline bool AddAdjacency(Lists* ls, std::int32_t a, std::int32_t b) {
  Lists& la = ls[a];
  Lists& lb = ls[b];
  const std::uint64_t hb = (static_cast<std::uint64_t>(lb.gen) << 32) | static_cast<std::uint32_t>(b);
  const std::uint64_t ha = (static_cast<std::uint64_t>(la.gen) << 32) | static_cast<std::uint32_t>(a);
  const bool known =
      (a == b) | (la.cache[0] == hb) | (la.cache[1] == hb) | (la.cache[2] == hb) | (la.cache[3] == hb);
  const std::uint32_t add = 1u - static_cast<std::uint32_t>(known);
  const std::uint64_t mask = 0 - static_cast<std::uint64_t>(add);
  const std::uint32_t sa = la.adj.size, sb = lb.adj.size;
  la.adj.buf[sa] = hb;  // a == b: the same list and entry, not kept
  lb.adj.buf[sb] = ha;
  la.adj.size = sa + add;
  lb.adj.size = sb + add;
  std::uint64_t& ca = la.cache[la.cache_next & 3u];
  ca = (ca & ~mask) | (hb & mask);
  la.cache_next += add;
  std::uint64_t& cb = lb.cache[lb.cache_next & 3u];
  cb = (cb & ~mask) | (ha & mask);
  lb.cache_next += add;
  return (la.adj.size >= la.adj.limit) | (lb.adj.size >= lb.adj.limit);
}

}  // namespace


void SegmenterOptions::Check() const {
  if (smoothing < 0 || smoothing > 2)
    throw InvalidArgument(Field("smoothing", "must be 0, 1 or 2, got " + std::to_string(smoothing)));
  if (run_threshold < 0 || run_threshold > 255)
    throw InvalidArgument(Field("run_threshold", "must be in 0..255, got " + std::to_string(run_threshold)));
  if (step_threshold < 0 || step_threshold > 255)
    throw InvalidArgument(Field("step_threshold", "must be in 0..255, got " + std::to_string(step_threshold)));
  if (link_threshold < 0 || link_threshold > 255)
    throw InvalidArgument(Field("link_threshold", "must be in 0..255, got " + std::to_string(link_threshold)));
  if (connectivity != 4 && connectivity != 8)
    throw InvalidArgument(Field("connectivity", "must be 4 or 8, got " + std::to_string(connectivity)));
  if (edge_samples != 0 && (edge_samples < 2 || edge_samples > (1 << 20)))
    throw InvalidArgument(Field("edge_samples", "must be 0 (no edge samples) or in 2..1048576, got " +
                                                    std::to_string(edge_samples)));
  if (min_segment_area < 0)
    throw InvalidArgument(Field("min_segment_area", "must be >= 0, got " + std::to_string(min_segment_area)));
  if (input_max < 0 || input_max > 65535)
    throw InvalidArgument(Field("input_max", "must be 0 (the type's maximum) or 1..65535, got " +
                                                 std::to_string(input_max)));
}

struct LineSegmenter::Impl {
  SegmenterOptions opt;
  int width;
  int in_channels;
  PixelType type;
  int declared_height;
  LineFilter filter;
  int channels;  // segment channels: 1 or 3
  std::int64_t t_run = 0, t_step = 0, t_link = 0;
  int ext = 0;    // 1 for 8-connectivity: a run reaches one pixel further on both sides
  int two_k = 0;  // at most this many edge samples
  bool edges_on = true;  // edge_samples > 0
  bool keep_spans = false;

  SegmentCallback callback;
  std::vector<Segment> queue;
  Segment emit;  // the segment being emitted (Close), reused
  IdList earlier_sink;  // Close: pushes for neighbours that are gone
  bool finished = false;
  int rows_pushed = 0;

  RowRuns cur, prev;
  std::vector<Node> nodes;
  std::vector<Lists> lists;  // parallel to nodes
  std::vector<std::int32_t> free_slots;
  std::vector<std::int32_t> merged_slots;  // merged away in this row
  std::vector<std::int32_t> dirty_slots;   // adjacency lists to rewrite at the end of the row
  std::vector<std::int32_t> unlinked;      // this row's overlapping, not linked runs: (i, k) pairs
  std::vector<std::int32_t> events;        // end of row: adjacency pairs to record
  std::vector<std::int32_t> closing;       // end of row: segments to close, in order
  int unlinked_count = 0;
  std::vector<EdgeSample> edge_scratch;
  std::vector<std::int32_t> sampled;  // end of row: (root, leftmost run) of the segments sampled in this row
  // End of row: sub-pixel boundaries before run k (k = 0 .. count), computed
  // once each (a boundary between two sampled segments is the right edge of
  // one and the left edge of the other); valid where boundary_stamp == row_serial.
  std::vector<float> boundary;
  std::vector<std::uint32_t> boundary_stamp;
  std::vector<std::int32_t> boundary_needed;
  std::uint32_t row_serial = 0;  // rows segmented by this object (never reset)
  std::vector<std::uint8_t> step_ok;  // DetectRuns scratch
  std::int64_t next_stamp = 0;
  std::int32_t next_id = 0;
  std::int32_t live = 0;
  SegmenterStats stats;

  Impl(int width_, int channels_, PixelType type_, const SegmenterOptions& options, int height)
      : opt(options), width(width_), in_channels(channels_), type(type_), declared_height(height),
        // Validate first (comma operator) so that errors name the segmenter's arguments, not the filter's.
        filter((Validate(width_, channels_, type_, options, height), width_), channels_, type_, options.colour,
               options.smoothing) {
    channels = filter.channels();
    const int input_max = opt.input_max ? opt.input_max : (type == PixelType::kU8 ? 255 : 65535);
    t_run = detail::ScaleThreshold(opt.run_threshold, input_max);
    t_step = detail::ScaleThreshold(opt.step_threshold, input_max);
    t_link = detail::ScaleThreshold(opt.link_threshold, input_max);
    ext = opt.connectivity == 8 ? 1 : 0;
    two_k = 2 * opt.edge_samples;
    edges_on = opt.edge_samples > 0;
    keep_spans = opt.keep_spans;
    cur.Allocate(width, channels);
    prev.Allocate(width, channels);
    // Overlapping pairs per row: at most m + pm - 1 sharing a column, plus
    // 2 per run for the diagonal ones of 8-connectivity: <= 4 width pairs.
    unlinked.assign(8 * static_cast<std::size_t>(width) + 2, 0);
    if (opt.neighbours) events.assign(2 * (5 * static_cast<std::size_t>(width) + 1), 0);  // (m - 1) + unlinked pairs
    closing.assign(static_cast<std::size_t>(width), 0);
    if (edges_on) {
      boundary.assign(static_cast<std::size_t>(width) + 1, 0.f);
      boundary_stamp.assign(static_cast<std::size_t>(width) + 1, 0);
      boundary_needed.reserve(static_cast<std::size_t>(width) + 1);
      sampled.reserve(2 * static_cast<std::size_t>(width));
    }
    step_ok.assign(static_cast<std::size_t>(width) + kBlock, 0);
  }

  static void Validate(int w, int c, PixelType t, const SegmenterOptions& options, int height) {
    options.Check();
    if (w <= 0 || w > kMaxWidth)
      throw InvalidArgument("LineSegmenter: width must be in 1.." + std::to_string(kMaxWidth) + ", got " +
                            std::to_string(w));
    if (height < 0) throw InvalidArgument("LineSegmenter: height must be >= 0 (0 = unknown), got " + std::to_string(height));
    if (c != 1 && c != 3 && c != 4)
      throw TypeMismatch("LineSegmenter: " + std::to_string(c) +
                         " channels is not supported; allowed: 1 (grey), 3 (RGB) or 4 (alpha dropped)");
    if (t != PixelType::kU8 && t != PixelType::kU16)
      throw TypeMismatch(std::string("LineSegmenter: pixel type ") + PixelTypeName(t) +
                         " is not supported; allowed: uint8 or uint16");
    if (t == PixelType::kU8 && options.input_max > 255)
      throw InvalidArgument(Field("input_max", "must be at most 255 for uint8 input, got " +
                                                   std::to_string(options.input_max)));
  }

  // ---- labels ----

  std::uint64_t Handle(std::int32_t slot) const {
    return (static_cast<std::uint64_t>(lists[static_cast<std::size_t>(slot)].gen) << 32) |
           static_cast<std::uint32_t>(slot);
  }
  // The slot a handle names, or -1 if that label has been freed since.
  std::int32_t Resolve(std::uint64_t h) const {
    const std::int32_t slot = static_cast<std::int32_t>(h & 0xffffffffu);
    return lists[static_cast<std::size_t>(slot)].gen == static_cast<std::uint32_t>(h >> 32) ? slot : -1;
  }
  Node& N(std::int32_t slot) { return nodes[static_cast<std::size_t>(slot)]; }
  Lists& L(std::int32_t slot) { return lists[static_cast<std::size_t>(slot)]; }

  std::int32_t Find(std::int32_t x) {
    while (N(x).parent != x) {
      const std::int32_t grand = N(N(x).parent).parent;
      N(x).parent = grand;  // path halving
      x = grand;
    }
    return x;
  }

  void FreeSlot(std::int32_t slot) {
    Node& s = N(slot);
    s.last_row = kClosed;
    s.merged = false;
    Lists& l = L(slot);
    ++l.gen;  // invalidates every handle to it
    l.adj.clear();
    l.earlier.clear();
    l.edges.clear();
    l.spans.clear();
    l.earlier.Trim(kKeptCapacity);  // a merged-away slot may hold a large buffer
    Trim(l.spans);
    free_slots.push_back(slot);
    --live;
  }

  // Keeps only the samples at rows that are multiples of the new stride.
  static void Decimate(std::vector<EdgeSample>& edges, int stride_log2) {
    const std::int32_t mask = (std::int32_t{1} << stride_log2) - 1;
    edges.erase(std::remove_if(edges.begin(), edges.end(), [mask](const EdgeSample& e) { return (e.y & mask) != 0; }),
                edges.end());
  }

  // The segment reached row y and needs a larger stride for its edge samples.
  void GrowStride(std::int32_t slot, int y) {
    Node& s = N(slot);
    int k = s.stride_log2;
    while (detail::SampleRowCount(s.y0, y, k) > two_k) ++k;
    if (k != s.stride_log2) {
      s.stride_log2 = k;
      Decimate(L(slot).edges, k);
    }
  }

  template <int C>
  void Attach(std::int32_t slot, int i, int y) {
    Node& s = N(slot);
    // The stride check runs for every run (a segment's first run in the row
    // is not predictable, the stride growing is rare).
    s.last_row = y;
    if (edges_on && detail::SampleRowCount(s.y0, y, s.stride_log2) > two_k) GrowStride(slot, y);
    const std::int32_t x0 = cur.bounds[static_cast<std::size_t>(i)];
    const std::int32_t x1 = cur.bounds[static_cast<std::size_t>(i) + 1];
    const std::int64_t n = x1 - x0;
    s.area += n;
    const std::int64_t* m = cur.Moments<C>(static_cast<std::size_t>(i));
    for (int c = 0; c < C; ++c) {
      s.sum[c] += m[c];
      s.sum_sq[c] += m[C + c];
    }
    s.sum_x += n * (x0 + x1 - 1) / 2;  // x0 + ... + x1-1 (n * (2 x0 + n - 1) is even)
    s.sum_y += n * y;
    s.x_min = std::min(s.x_min, x0);
    s.x_max = std::max(s.x_max, x1 - 1);
    ++s.run_count;
    if (keep_spans) L(slot).spans.push_back(Span{y, x0, x1});
  }

  // Merges two live roots; the older label survives. Returns the survivor.
  std::int32_t Merge(std::int32_t a, std::int32_t b) {
    const std::int32_t keep = N(a).stamp < N(b).stamp ? a : b;
    const std::int32_t gone = keep == a ? b : a;
    Node& s = N(keep);
    Node& g = N(gone);
    Lists& sl = L(keep);
    Lists& gl = L(gone);
    s.area += g.area;
    s.sum_x += g.sum_x;
    s.sum_y += g.sum_y;
    for (int c = 0; c < kMaxChannels; ++c) {
      s.sum[c] += g.sum[c];
      s.sum_sq[c] += g.sum_sq[c];
    }
    s.x_min = std::min(s.x_min, g.x_min);
    s.x_max = std::max(s.x_max, g.x_max);
    s.run_count += g.run_count;
    // Edge samples: the merged range needs a stride at least as large as
    // either's; both lists hold every multiple of their own stride, so after
    // decimation to the common stride they cover the same rows where they overlap.
    const std::int32_t y0 = std::min(s.y0, g.y0);
    const std::int32_t last = std::max(s.last_row, g.last_row);
    if (edges_on) {
      int k = std::max(s.stride_log2, g.stride_log2);
      while (detail::SampleRowCount(y0, last, k) > two_k) ++k;
      if (k != s.stride_log2) Decimate(sl.edges, k);
      if (k != g.stride_log2) Decimate(gl.edges, k);
      MergeEdges(sl.edges, gl.edges);
      s.stride_log2 = k;
    }
    s.y0 = y0;
    s.last_row = last;
    if (gl.earlier.size > 0) {
      sl.earlier.Append(gl.earlier);
      s.earlier_unsorted = true;
    }
    if (keep_spans) {
      AppendInto(sl.spans, gl.spans);
      s.spans_unsorted = true;
    }
    // The gone label's neighbours hold handles to it: rewrite their lists
    // (and the survivor's) at the end of the row.
    for (const std::uint64_t h : gl.adj) {
      const std::int32_t w = Resolve(h);
      if (w >= 0) MarkDirty(w);
    }
    MarkDirty(keep);
    sl.adj.Append(gl.adj);
    g.parent = keep;
    g.merged = true;
    merged_slots.push_back(gone);
    ++stats.merges;
    return keep;
  }

  void MarkDirty(std::int32_t slot) {
    if (!N(slot).dirty) {
      N(slot).dirty = true;
      dirty_slots.push_back(slot);
    }
  }

  // Merges the sorted sample lists b into a (same rows combine: leftmost and
  // rightmost pixel, each with its sub-pixel boundary).
  void MergeEdges(std::vector<EdgeSample>& a, std::vector<EdgeSample>& b) {
    if (b.empty()) return;
    if (a.empty()) {
      a.swap(b);
      return;
    }
    edge_scratch.clear();
    std::size_t i = 0, j = 0;
    while (i < a.size() || j < b.size()) {
      if (j == b.size() || (i < a.size() && a[i].y < b[j].y)) {
        edge_scratch.push_back(a[i++]);
      } else if (i == a.size() || b[j].y < a[i].y) {
        edge_scratch.push_back(b[j++]);
      } else {
        EdgeSample e = a[i++];
        const EdgeSample& o = b[j++];
        if (o.x_left < e.x_left) {
          e.x_left = o.x_left;
          e.left = o.left;
        }
        if (o.x_right > e.x_right) {
          e.x_right = o.x_right;
          e.right = o.right;
        }
        edge_scratch.push_back(e);
      }
    }
    a.swap(edge_scratch);
    b.clear();
  }

  void AdjacencyFull(std::int32_t a, std::int32_t b) {
    if (L(a).adj.size >= L(a).adj.limit) Compact(a);
    if (L(b).adj.size >= L(b).adj.limit) Compact(b);
  }

  // Rewrites a root's adjacency list: drops freed labels and itself, maps
  // merged labels to their root, sorts and removes repeats.
  void Compact(std::int32_t a) {
    AdjList& v = L(a).adj;
    std::uint64_t* h = v.buf.get();
    std::uint32_t out = 0;
    for (std::uint32_t i = 0; i < v.size; ++i) {
      const std::int32_t slot = Resolve(h[i]);
      if (slot < 0) continue;
      const std::int32_t r = Find(slot);
      if (r == a) continue;
      h[out++] = Handle(r);
    }
    std::sort(h, h + out);
    v.size = static_cast<std::uint32_t>(std::unique(h, h + out) - h);
    v.limit = std::max<std::uint32_t>(kMinAdjacencyLimit, 2 * v.size);
    v.Reserve(v.limit);
    stats.peak_adjacency_entries = std::max(stats.peak_adjacency_entries, static_cast<std::int64_t>(v.size));
  }

  // ---- rows ----

  template <int C>
  bool LinkOk(int i, int k) const {
    const std::int64_t nr = cur.bounds[static_cast<std::size_t>(i) + 1] - cur.bounds[static_cast<std::size_t>(i)];
    const std::int64_t nq = prev.bounds[static_cast<std::size_t>(k) + 1] - prev.bounds[static_cast<std::size_t>(k)];
    const std::int64_t lim = t_link * nr * nq;
    unsigned ok = 1;
    for (int c = 0; c < C; ++c) {
      const std::int64_t d = cur.Moments<C>(static_cast<std::size_t>(i))[c] * nq -
                             prev.Moments<C>(static_cast<std::size_t>(k))[c] * nr;
      ok &= static_cast<unsigned>(static_cast<std::uint64_t>(d + lim) <= static_cast<std::uint64_t>(2 * lim));
    }
    return ok != 0;
  }

  // A new segment that starts with run i of row y.
  template <int C>
  std::int32_t StartSegment(int i, int y) {
    std::int32_t slot;
    if (!free_slots.empty()) {
      slot = free_slots.back();
      free_slots.pop_back();
    } else {
      slot = static_cast<std::int32_t>(nodes.size());
      nodes.emplace_back();
      lists.emplace_back();
    }
    Node& s = N(slot);
    const std::int32_t x0 = cur.bounds[static_cast<std::size_t>(i)];
    const std::int32_t x1 = cur.bounds[static_cast<std::size_t>(i) + 1];
    const std::int64_t n = x1 - x0;
    s.parent = slot;
    s.stamp = next_stamp++;
    s.y0 = y;
    s.last_row = y;
    s.x_min = x0;
    s.x_max = x1 - 1;
    s.run_count = 1;
    s.stride_log2 = 0;
    s.area = n;
    s.sum_x = n * (x0 + x1 - 1) / 2;
    s.sum_y = n * y;
    const std::int64_t* m = cur.Moments<C>(static_cast<std::size_t>(i));
    for (int c = 0; c < C; ++c) {
      s.sum[c] = m[c];
      s.sum_sq[c] = m[C + c];
    }
    s.merged = s.dirty = s.spans_unsorted = s.earlier_unsorted = false;
    s.sample_row = -1;
    Lists& l = L(slot);
    for (auto& e : l.cache) e = kNoHandle;
    l.cache_next = 0;
    l.adj.limit = kMinAdjacencyLimit;
    if (keep_spans) l.spans.push_back(Span{y, x0, x1});
    ++live;
    stats.peak_live_segments = std::max(stats.peak_live_segments, live);
    return slot;
  }

  // 4-connectivity (and a previous row): the overlapping pairs (i, k) of the
  // two rows in one walk without data-dependent branches. The runs of a row
  // partition it, so the pair after (i, k) is (i+1, k), (i, k+1) or
  // (i+1, k+1) as run i ends before, after or with run k; the walk visits the
  // pairs in the order of Link's loops. Each run's root so far is kept in
  // clabel; the segments are started or continued after the walk (a merge
  // during the walk may make a run's root a merged-away label: Find).
  template <int C>
  void Link4(int y) {
    const int m = cur.count;
    const std::int32_t* const cb = cur.bounds.data();
    const std::int32_t* const pb = prev.bounds.data();
    const std::int32_t* const plabel = prev.label.data();
    std::int32_t* const clabel = cur.label.data();
    std::int32_t* const cfirst = cur.first_prev.data();
    std::int32_t* const unl = unlinked.data();  // (i, k) pairs
    int nu = 0;
    int i = 0, k = 0;
    std::int32_t root = -1;  // of run i so far
    std::int32_t first = 0;  // the first run of the previous row that run i overlaps
    std::int32_t new_run = -1;  // all ones at the first pair of run i
    while (i < m) {  // the last pair (m-1, pm-1) advances both
      const bool ok = LinkOk<C>(i, k);
      const std::int32_t r = Find(plabel[k]);
      unl[2 * nu] = i;
      unl[2 * nu + 1] = k;
      nu += ok ? 0 : 1;
      const std::int32_t sel = -static_cast<std::int32_t>(ok & (root < 0));  // all ones or 0
      root = (r & sel) | (root & ~sel);
      if (SEGSTEREO_UNLIKELY(static_cast<int>(ok) & static_cast<int>(r != root))) root = Merge(root, r);
      first = (k & new_run) | (first & ~new_run);
      clabel[i] = root;
      cfirst[i] = first;
      const std::int32_t a = cb[i + 1], b = pb[k + 1];
      const std::int32_t adv_i = -static_cast<std::int32_t>(a <= b);
      i -= adv_i;
      k += static_cast<int>(b <= a);
      root |= adv_i;  // -1 for the next run
      new_run = adv_i;
    }
    unlinked_count = nu;
    for (i = 0; i < m; ++i) {
      std::int32_t rt = clabel[i];
      if (rt < 0) {
        rt = StartSegment<C>(i, y);
      } else {
        rt = Find(rt);
        Attach<C>(rt, i, y);
      }
      clabel[i] = rt;
    }
  }

  template <int C>
  void Link(int y) {
    if (ext == 0 && prev.count > 0) {
      Link4<C>(y);
      return;
    }
    // Scalars the loop needs are copied to locals: stores into slots (int32
    // and int64 fields) could otherwise alias members and force reloads.
    const int m = cur.count;
    const int pm = prev.count;
    const std::int32_t ext_ = ext;
    const std::int32_t* const cb = cur.bounds.data();
    const std::int32_t* const pb = prev.bounds.data();
    const std::int32_t* const plabel = prev.label.data();
    std::int32_t* const clabel = cur.label.data();
    std::int32_t* const cfirst = cur.first_prev.data();
    std::int32_t* const unl = unlinked.data();  // (i, k) pairs
    int nu = 0;
    int j = 0;
    for (int i = 0; i < m; ++i) {
      const std::int32_t lo = cb[i] - ext_;  // overlap iff q.x1 > lo and q.x0 < hi
      const std::int32_t hi = cb[i + 1] + ext_;
      std::int32_t root = -1;
      if (pm > 0) {
        while (pb[j + 1] <= lo) ++j;
        cfirst[i] = j;
        for (int k = j; k < pm && pb[k] < hi; ++k) {
          // Linked or not is data-dependent: select, do not branch (a
          // merge, the rare case, branches).
          const bool ok = LinkOk<C>(i, k);
          const std::int32_t r = Find(plabel[k]);
          unl[2 * nu] = i;
          unl[2 * nu + 1] = k;
          nu += ok ? 0 : 1;
          const std::int32_t first = -static_cast<std::int32_t>(ok & (root < 0));  // all ones or 0
          root = (r & first) | (root & ~first);
          if (SEGSTEREO_UNLIKELY(static_cast<int>(ok) & static_cast<int>(r != root))) root = Merge(root, r);
        }
      }
      if (root < 0) root = StartSegment<C>(i, y);
      else Attach<C>(root, i, y);
      clabel[i] = root;
    }
    unlinked_count = nu;
  }

  template <int C>
  static std::int64_t GreyAt(const std::uint16_t* row, int x) {
    const std::uint16_t* p = row + static_cast<std::size_t>(x) * C;
    if constexpr (C == 1) return p[0];
    else return std::int64_t{p[0]} + 2 * std::int64_t{p[1]} + p[2];
  }
  template <int C>
  std::int64_t GreySum(const RowRuns& r, int i) const {
    const std::size_t u = static_cast<std::size_t>(i);
    const std::int64_t* m = r.Moments<C>(u);
    if constexpr (C == 1) return m[0];
    else return m[0] + 2 * m[1] + m[2];
  }
  // Sub-pixel boundary at the start of run i (between runs i-1 and i).
  template <int C>
  float BoundaryBefore(const std::uint16_t* row, int i) const {
    const std::int32_t x = cur.bounds[static_cast<std::size_t>(i)];
    if (i == 0) return static_cast<float>(x) - 0.5f;
    const std::int32_t xa = cur.bounds[static_cast<std::size_t>(i) - 1];
    const std::int32_t xb = cur.bounds[static_cast<std::size_t>(i) + 1];
    return detail::SubPixelEdge(x, GreyAt<C>(row, x - 1), GreyAt<C>(row, x), GreySum<C>(cur, i - 1), x - xa,
                                GreySum<C>(cur, i), xb - x);
  }

  // Resolves this row's labels to their roots and adds this row's edge
  // samples. Done at the end of the row, after its merges, so a sample is
  // made once per segment and row from the final roots; runs come in x
  // order, so the first run of a segment is its leftmost.
  template <int C>
  void SampleEdges(int y, const std::uint16_t* row) {
    const int m = cur.count;
    std::int32_t* const clabel = cur.label.data();
    const std::int32_t* const b = cur.bounds.data();
    sampled.clear();
    for (int i = 0; i < m; ++i) {
      const std::int32_t r = Find(clabel[i]);
      clabel[i] = r;
      Node& n = N(r);
      if ((y & ((std::int32_t{1} << n.stride_log2) - 1)) != 0) continue;
      if (n.sample_row != y) {
        n.sample_row = y;
        sampled.push_back(r);
        sampled.push_back(i);
      }
      n.right_run = i;
    }
    if (sampled.empty()) return;
    // The boundaries the samples need, each computed once, in one loop of
    // independent divisions.
    const std::uint32_t serial = ++row_serial == 0 ? ++row_serial : row_serial;  // 0 marks nothing
    std::uint32_t* const stamp = boundary_stamp.data();
    boundary_needed.clear();
    const auto need = [&](int k) {
      if (stamp[k] != serial) {
        stamp[k] = serial;
        boundary_needed.push_back(k);
      }
    };
    for (std::size_t u = 0; u < sampled.size(); u += 2) {
      need(sampled[u + 1]);
      need(N(sampled[u]).right_run + 1);
    }
    float* const bnd = boundary.data();
    for (const std::int32_t k : boundary_needed)
      bnd[k] = k == m ? static_cast<float>(width) - 0.5f : BoundaryBefore<C>(row, k);
    for (std::size_t u = 0; u < sampled.size(); u += 2) {
      const std::int32_t r = sampled[u], left = sampled[u + 1], right = N(r).right_run;
      EdgeSample& e = L(r).edges.emplace_back();  // field by field: a temporary would be stored and reloaded
      e.y = y;
      e.x_left = b[left];
      e.x_right = b[right + 1] - 1;
      e.left = bnd[left];
      e.right = bnd[right + 1];
    }
  }

  template <int C>
  void EndOfRow(int y, const std::uint16_t* row) {
    const int m = cur.count;
    std::int32_t* clabel = cur.label.data();
    // 1. Resolve this row's labels (the next row links against roots) and
    //    add this row's edge samples.
    if (edges_on) {
      SampleEdges<C>(y, row);
    } else {
      for (int i = 0; i < m; ++i) clabel[i] = Find(clabel[i]);
    }
    // 2. This row's adjacency, from final roots: horizontally consecutive
    //    runs, and overlapping runs of the previous row that did not link.
    //    Most pairs were adjacent in the previous row already and are then
    //    in both lists (recorded at the end of that row; a merge since then
    //    carries the lists over and the dirty pass renames the entries): a
    //    pair of labels that were consecutive runs there is known. That test
    //    reads only the run tables; the other pairs are recorded in the slots.
    if (opt.neighbours) {
      Node* const nd = nodes.data();
      Lists* const ls = lists.data();
      const int pm = prev.count;
      const std::int32_t* const pl = prev.label.data();
      const std::int32_t* const fk = cur.first_prev.data();
      std::int32_t* const ev = events.data();  // (a, b) pairs to record; b may be a label merged in this row
      int ne = 0;
      // Was label a next to run k (label pl[k]) in the previous row, on its left (or right)?
      const auto left_of = [pl](std::int32_t a, int k) -> unsigned {
        return static_cast<unsigned>(k > 0) & static_cast<unsigned>(pl[k > 0 ? k - 1 : 0] == a);
      };
      const auto right_of = [pl, pm](std::int32_t a, int k) -> unsigned {
        return static_cast<unsigned>(k + 1 < pm) & static_cast<unsigned>(pl[k + 1 < pm ? k + 1 : k] == a);
      };
      for (int i = 1; i < m; ++i) {
        const std::int32_t a = clabel[i - 1], b = clabel[i];
        unsigned known = static_cast<unsigned>(a == b);
        if (pm > 0) {
          const int k = fk[i];  // the previous row's run at the boundary: a|b on its left or right side
          known |= (left_of(a, k) & static_cast<unsigned>(pl[k] == b)) |
                   (static_cast<unsigned>(pl[k] == a) & right_of(b, k));
        }
        ev[2 * ne] = a;
        ev[2 * ne + 1] = b;
        ne += static_cast<int>(known ^ 1u);
      }
      const std::int32_t* const unl = unlinked.data();
      const int nu = unlinked_count;
      for (int u = 0; u < nu; ++u) {
        const int k = unl[2 * u + 1];
        const std::int32_t a = clabel[unl[2 * u]], b = pl[k];
        ev[2 * ne] = a;
        ev[2 * ne + 1] = b;
        ne += static_cast<int>((left_of(a, k) | right_of(a, k)) ^ 1u);
      }
      for (int e = 0; e < ne; ++e) {
        const std::int32_t a = ev[2 * e];
        std::int32_t b = ev[2 * e + 1];
        while (nd[b].parent != b) b = nd[b].parent;  // merged in this row (no compression: rare)
        if (AddAdjacency(ls, a, b)) AdjacencyFull(a, b);
      }
    }
    // 3. Rewrite the adjacency lists that name labels merged in this row.
    if (!dirty_slots.empty()) {
      std::size_t roots = 0;
      for (const std::int32_t d : dirty_slots) N(d).dirty = false;
      for (const std::int32_t d : dirty_slots) {
        const std::int32_t r = Find(d);
        if (!N(r).dirty) {
          N(r).dirty = true;
          dirty_slots[roots++] = r;
        }
      }
      dirty_slots.resize(roots);
      for (const std::int32_t r : dirty_slots) {
        Compact(r);
        N(r).dirty = false;
      }
      dirty_slots.clear();
    }
    // 4. Close the segments of the previous row that this row did not
    //    continue, in the order of their leftmost run in that row. Gathered
    //    first without a branch (continued or not is a coin toss in texture);
    //    a gathered segment is marked so that its later runs skip it.
    {
      const int pm = prev.count;
      const std::int32_t* const pl = prev.label.data();
      std::int32_t* const cl = closing.data();
      int nc = 0;
      for (int k = 0; k < pm; ++k) {
        const std::int32_t r = Find(pl[k]);
        Node& n = N(r);
        const bool close = n.last_row == y - 1;
        cl[nc] = r;
        nc += static_cast<int>(close);
        n.last_row = close ? kClosing : n.last_row;
      }
      for (int u = 0; u < nc; ++u) Close(cl[u], y - 1);
    }
    // 5. Labels merged away in this row are referenced by nothing now.
    for (const std::int32_t g : merged_slots) FreeSlot(g);
    merged_slots.clear();
  }

  // The segment handed to the callback is a member: a callback that only
  // reads it (or moves out some vectors) leaves the other vectors' buffers
  // here, and the next segment reuses them (no allocation per segment). A
  // callback that moves it away leaves empty vectors, and the next segment
  // allocates its vectors with their exact sizes.
  void Close(std::int32_t slot, std::int32_t y1) {
    Node& s = N(slot);
    Lists& l = L(slot);
    Segment& seg = emit;
    seg.id = next_id++;
    seg.y0 = s.y0;
    seg.y1 = y1;
    seg.x_min = s.x_min;
    seg.x_max = s.x_max;
    seg.area = s.area;
    seg.channels = channels;
    for (int c = 0; c < kMaxChannels; ++c) {  // every field: a callback may have changed the last one
      seg.sum[static_cast<std::size_t>(c)] = c < channels ? s.sum[c] : 0;
      seg.sum_sq[static_cast<std::size_t>(c)] = c < channels ? s.sum_sq[c] : 0;
    }
    seg.sum_x = s.sum_x;
    seg.sum_y = s.sum_y;
    seg.run_count = s.run_count;
    seg.small = s.area < opt.min_segment_area;
    seg.sample_stride = edges_on ? std::int32_t{1} << s.stride_log2 : 0;
    seg.edges.assign(l.edges.begin(), l.edges.end());  // copy: the slot keeps its capacity
    // Every live neighbour learns this id; the list entries are roots (the
    // dirty pass of this row rewrote any that named merged labels).
    // The adjacency list may name a neighbour more than once (it is compacted
    // only when it grows), but those pushes of this id follow each other in
    // the neighbour's list: comparing with its last entry removes them.
    // Branch-free (live or stale is a coin toss): a stale handle's push goes
    // to a scratch list.
    {
      Lists* const ls = lists.data();
      const std::int32_t id = seg.id;
      for (const std::uint64_t h : l.adj) {
        const std::int32_t w = static_cast<std::int32_t>(h & 0xffffffffu);
        const bool alive = (ls[w].gen == static_cast<std::uint32_t>(h >> 32)) & (w != slot);
        IdList& e = alive ? ls[w].earlier : earlier_sink;
        e.PushUnlessLast(id);
      }
      earlier_sink.clear();
    }
    // Ids arrive in increasing order (they are pushed as neighbours close),
    // without repeats; only a merge concatenates two lists.
    if (s.earlier_unsorted) l.earlier.SortUnique();
    seg.earlier_neighbours.assign(l.earlier.begin(), l.earlier.end());
    if (keep_spans) {
      if (s.spans_unsorted)
        std::sort(l.spans.begin(), l.spans.end(),
                  [](const Span& a, const Span& b) { return a.y != b.y ? a.y < b.y : a.x0 < b.x0; });
      if (l.spans.capacity() <= kKeptCapacity) {
        seg.spans.assign(l.spans.begin(), l.spans.end());  // copy: the slot keeps its (small) buffer
      } else {
        seg.spans.swap(l.spans);  // a large list goes out as it is; the slot gets the old small buffer
      }
    } else {
      seg.spans.clear();
    }
    FreeSlot(slot);
    ++stats.segments;
    if (callback) {
      callback(std::move(seg));
      // Buffers kept for the next segment stay small (memory O(width)).
      Trim(seg.edges);
      Trim(seg.earlier_neighbours);
      Trim(seg.spans);
    } else {
      queue.push_back(std::move(seg));
    }
  }

  template <class V>
  static void Trim(V& v) {
    if (v.capacity() > kKeptCapacity) V().swap(v);
  }

  template <int C>
  void SegmentRow(int y) {
    const std::uint16_t* row = filter.Row();
    const bool u8 = type == PixelType::kU8;
    std::uint8_t* ok = step_ok.data();
    if (opt.second_moments)
      cur.count = u8 ? DetectRuns<C, true, true>(row, width, t_run, t_step, ok, cur)
                     : DetectRuns<C, false, true>(row, width, t_run, t_step, ok, cur);
    else
      cur.count = u8 ? DetectRuns<C, true, false>(row, width, t_run, t_step, ok, cur)
                     : DetectRuns<C, false, false>(row, width, t_run, t_step, ok, cur);
    if (opt.absorb_transitions)
      cur.count = opt.second_moments ? AbsorbTransitions<C, true>(row, cur.count, cur)
                                     : AbsorbTransitions<C, false>(row, cur.count, cur);
    stats.runs += cur.count;
    stats.peak_runs_per_row = std::max(stats.peak_runs_per_row, cur.count);
    Link<C>(y);
    EndOfRow<C>(y, row);
    std::swap(cur, prev);
    ++stats.rows;
  }

  void SegmentReadyRow() {
    if (channels == 1) SegmentRow<1>(filter.row_index());
    else SegmentRow<3>(filter.row_index());
  }

  template <class T>
  void Push(const T* row) {
    if (finished)
      throw InvalidArgument("LineSegmenter::PushRow: the frame is finished; call Reset() before the next frame");
    if (row == nullptr) throw InvalidArgument("LineSegmenter::PushRow: row is null");
    if (declared_height > 0 && rows_pushed >= declared_height)
      throw InvalidArgument("LineSegmenter::PushRow: more rows than the declared height " +
                            std::to_string(declared_height));
    ++rows_pushed;
    if (filter.Push(row)) SegmentReadyRow();
  }

  void Finish() {
    if (finished) throw InvalidArgument("LineSegmenter::Finish: the frame is already finished; call Reset()");
    if (rows_pushed == 0) throw InvalidArgument("LineSegmenter::Finish: no rows were pushed (empty image)");
    if (declared_height > 0 && rows_pushed != declared_height)
      throw InvalidArgument("LineSegmenter::Finish: " + std::to_string(rows_pushed) +
                            " rows pushed, the declared height is " + std::to_string(declared_height));
    while (filter.Flush()) SegmentReadyRow();
    // The virtual row below the image continues nothing.
    for (int k = 0; k < prev.count; ++k) {
      const std::int32_t r = Find(prev.label[static_cast<std::size_t>(k)]);
      if (N(r).last_row != kClosed) Close(r, N(r).last_row);
    }
    prev.count = 0;
    finished = true;
  }

  void Reset() {
    filter.Reset();
    queue.clear();
    finished = false;
    rows_pushed = 0;
    cur.count = prev.count = 0;
    // Every slot back on the free list, lowest first, so that a reused
    // segmenter hands out the same slots as a new one.
    free_slots.clear();
    for (std::size_t i = nodes.size(); i-- > 0;) {
      Node& s = nodes[i];
      s.last_row = kClosed;
      s.merged = s.dirty = false;
      Lists& l = lists[i];
      ++l.gen;
      l.adj.clear();
      l.earlier.clear();
      l.edges.clear();
      l.spans.clear();
      free_slots.push_back(static_cast<std::int32_t>(i));
    }
    merged_slots.clear();
    dirty_slots.clear();
    next_stamp = 0;
    next_id = 0;
    live = 0;
    stats = SegmenterStats{};
  }

  std::size_t StateBytes() const {
    std::size_t b = filter.state_bytes() + cur.bytes() + prev.bytes() + step_ok.capacity() +
                    (unlinked.capacity() + events.capacity() + closing.capacity()) * sizeof(std::int32_t);
    b += nodes.capacity() * sizeof(Node) + free_slots.capacity() * sizeof(std::int32_t);
    b += lists.capacity() * sizeof(Lists);
    b += boundary.capacity() * sizeof(float) + boundary_stamp.capacity() * sizeof(std::uint32_t) +
         boundary_needed.capacity() * sizeof(std::int32_t) + sampled.capacity() * sizeof(std::int32_t);
    for (const Lists& l : lists)
      b += l.adj.cap * sizeof(std::uint64_t) + l.earlier.cap * sizeof(std::int32_t) +
           l.edges.capacity() * sizeof(EdgeSample) + l.spans.capacity() * sizeof(Span);
    b += emit.edges.capacity() * sizeof(EdgeSample) + emit.earlier_neighbours.capacity() * sizeof(std::int32_t) +
         emit.spans.capacity() * sizeof(Span);
    return b;
  }
};

LineSegmenter::LineSegmenter(int width, int channels, PixelType type, const SegmenterOptions& options, int height)
    : impl_(std::make_unique<Impl>(width, channels, type, options, height)) {}
LineSegmenter::~LineSegmenter() = default;
LineSegmenter::LineSegmenter(LineSegmenter&&) noexcept = default;
LineSegmenter& LineSegmenter::operator=(LineSegmenter&&) noexcept = default;

void LineSegmenter::SetCallback(SegmentCallback callback) { impl_->callback = std::move(callback); }

void LineSegmenter::PushRow(const std::uint8_t* row) {
  if (impl_->type != PixelType::kU8)
    throw TypeMismatch(std::string("LineSegmenter::PushRow: got a uint8 row, the segmenter was made for ") +
                       PixelTypeName(impl_->type));
  impl_->Push(row);
}

void LineSegmenter::PushRow(const std::uint16_t* row) {
  if (impl_->type != PixelType::kU16)
    throw TypeMismatch(std::string("LineSegmenter::PushRow: got a uint16 row, the segmenter was made for ") +
                       PixelTypeName(impl_->type));
  impl_->Push(row);
}

void LineSegmenter::PushRows(const ImageView& rows) {
  CheckInputImage(rows, "LineSegmenter::PushRows: rows");
  if (rows.width != impl_->width)
    throw InvalidArgument("LineSegmenter::PushRows: rows are " + std::to_string(rows.width) +
                          " pixels wide, the segmenter was made for width " + std::to_string(impl_->width));
  if (rows.channels != impl_->in_channels)
    throw TypeMismatch("LineSegmenter::PushRows: rows have " + std::to_string(rows.channels) +
                       " channels, the segmenter was made for " + std::to_string(impl_->in_channels));
  if (rows.type != impl_->type)
    throw TypeMismatch(std::string("LineSegmenter::PushRows: rows are ") + PixelTypeName(rows.type) +
                       ", the segmenter was made for " + PixelTypeName(impl_->type));
  for (int y = 0; y < rows.height; ++y) {
    if (rows.type == PixelType::kU8) impl_->Push(rows.row<std::uint8_t>(y));
    else impl_->Push(rows.row<std::uint16_t>(y));
  }
}

void LineSegmenter::Finish() { impl_->Finish(); }
void LineSegmenter::Reset() { impl_->Reset(); }

std::vector<Segment> LineSegmenter::TakeSegments() {
  std::vector<Segment> out;
  out.swap(impl_->queue);
  return out;
}

int LineSegmenter::width() const { return impl_->width; }
int LineSegmenter::channels() const { return impl_->in_channels; }
int LineSegmenter::segment_channels() const { return impl_->channels; }
PixelType LineSegmenter::type() const { return impl_->type; }
int LineSegmenter::rows_pushed() const { return impl_->rows_pushed; }
int LineSegmenter::delay() const { return impl_->opt.smoothing; }
bool LineSegmenter::finished() const { return impl_->finished; }
const SegmenterOptions& LineSegmenter::options() const { return impl_->opt; }
const SegmenterStats& LineSegmenter::stats() const {
  impl_->stats.label_table_size = static_cast<std::int32_t>(impl_->nodes.size());
  impl_->stats.state_bytes = impl_->StateBytes();
  return impl_->stats;
}

LabelImage PaintLabels(const std::vector<Segment>& segments, int width, int height) {
  if (width <= 0 || height <= 0)
    throw InvalidArgument("PaintLabels: size must be positive, got " + std::to_string(width) + "x" +
                          std::to_string(height));
  LabelImage labels(width, height, 1, -1);
  for (const Segment& s : segments) {
    if (s.area > 0 && s.spans.empty())
      throw InvalidArgument("PaintLabels: segment " + std::to_string(s.id) +
                            " has no spans (segment with SegmenterOptions.keep_spans = true)");
    for (const Span& sp : s.spans) {
      if (sp.y < 0 || sp.y >= height || sp.x0 < 0 || sp.x1 > width || sp.x0 > sp.x1)
        throw InvalidArgument("PaintLabels: span (y " + std::to_string(sp.y) + ", x " + std::to_string(sp.x0) +
                              ".." + std::to_string(sp.x1) + ") of segment " + std::to_string(s.id) +
                              " is outside the " + std::to_string(width) + "x" + std::to_string(height) + " image");
      std::fill(labels.row(sp.y) + sp.x0, labels.row(sp.y) + sp.x1, s.id);
    }
  }
  return labels;
}

Segmentation SegmentImage(const ImageView& image, const SegmenterOptions& options, bool with_labels) {
  CheckInputImage(image, "SegmentImage: image");
  SegmenterOptions opt = options;
  if (with_labels) opt.keep_spans = true;
  LineSegmenter seg(image.width, image.channels, image.type, opt, image.height);
  Segmentation out;
  out.width = image.width;
  out.height = image.height;
  out.channels = seg.segment_channels();
  seg.SetCallback([&out](Segment&& s) { out.segments.push_back(std::move(s)); });
  seg.PushRows(image);
  seg.Finish();
  out.stats = seg.stats();
  if (with_labels) {
    out.labels = PaintLabels(out.segments, image.width, image.height);
    if (!options.keep_spans)
      for (Segment& s : out.segments) s.spans = {};
  }
  return out;
}

}  // namespace segstereo
