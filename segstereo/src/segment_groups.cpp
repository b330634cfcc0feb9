#include "segstereo/segment_groups.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "segstereo/errors.hpp"
#include "segstereo/page_allocator.hpp"

namespace segstereo {

namespace {

std::int32_t Find(std::vector<std::int32_t>& parent, std::int32_t x) {
  while (parent[static_cast<std::size_t>(x)] != x) {
    parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    x = parent[static_cast<std::size_t>(x)];
  }
  return x;
}

// A merge keeps the smaller root, and path halving only points nodes lower,
// so parent[i] <= i: one ascending sweep points every node at its root.
void Flatten(std::vector<std::int32_t>& parent) {
  for (std::size_t i = 0; i < parent.size(); ++i)
    parent[i] = parent[static_cast<std::size_t>(parent[i])];
}

using Edges = std::vector<std::pair<std::int32_t, std::int32_t>>;
// The per-segment working arrays (a few MB each at 6 MP): mapped blocks
// (page_allocator.hpp), returned to the system when the grouping ends
// instead of staying in the calling thread's malloc arena.
template <class T>
using PageVector = std::vector<T, PageAllocator<T>>;

// What an offer reads of either side, in one half cache line (the passes
// are bound by these random reads).
struct GroupState {
  double mean[kMaxChannels] = {0, 0, 0};
  std::int64_t area = 0;
};
struct Offer {
  double best = 0;
  std::int32_t host = -1;
};

// The passes of GroupRoots over `channels` colour channels (C: the number, or
// -1 for any other; a fixed count unrolls the distance).
template <int C>
void GroupPasses(PageVector<GroupState>& gs, PageVector<std::array<double, kMaxChannels>>& sum, int channels,
                 Edges& edges, std::int64_t min_area, std::vector<std::int32_t>& parent, BlockPool* pool) {
  const std::size_t n = gs.size();
  GroupState* const g = gs.data();
  const int nc = C >= 0 ? C : channels;
  auto refresh = [&](std::size_t r) {
    for (int c = 0; c < kMaxChannels; ++c)
      g[r].mean[c] = sum[r][static_cast<std::size_t>(c)] / static_cast<double>(std::max<std::int64_t>(1, g[r].area));
  };
  PageVector<Offer> offers(n, Offer{}, PageAllocator<Offer>(pool));
  Offer* const off = offers.data();
  std::vector<std::int32_t> merged;
  for (int pass = 0; pass < 16 && !edges.empty(); ++pass) {
    std::fill(offers.begin(), offers.end(), Offer{});
    bool any = false;
    // Each small group's host is the minimum over its edges of (distance,
    // larger area, lower id): the order of the offers does not matter.
    auto offer = [&](std::int32_t r, std::int32_t h) {
      const GroupState& a = g[r];
      if (a.area >= min_area) return;
      const GroupState& b = g[h];
      double d = 0;
      for (int c = 0; c < nc; ++c) d += std::abs(a.mean[c] - b.mean[c]);
      Offer& o = off[r];
      const std::int32_t cur = o.host;
      if (cur < 0 || d < o.best ||
          (d == o.best && (b.area > g[cur].area || (b.area == g[cur].area && h < cur)))) {
        o.host = h;
        o.best = d;
      }
    };
    for (const auto& [a, b] : edges) {
      offer(a, b);
      offer(b, a);
    }
    for (std::size_t r = 0; r < n; ++r) {
      if (off[r].host < 0) continue;
      const std::int32_t a = Find(parent, static_cast<std::int32_t>(r)), b = Find(parent, off[r].host);
      if (a == b) continue;
      const std::int32_t keep = std::min(a, b), drop = std::max(a, b);
      parent[static_cast<std::size_t>(drop)] = keep;
      g[keep].area += g[drop].area;
      for (int c = 0; c < kMaxChannels; ++c)
        sum[static_cast<std::size_t>(keep)][static_cast<std::size_t>(c)] += sum[static_cast<std::size_t>(drop)][static_cast<std::size_t>(c)];
      merged.push_back(keep);
      any = true;
    }
    if (!any) break;
    Flatten(parent);
    for (std::int32_t r : merged) refresh(static_cast<std::size_t>(parent[static_cast<std::size_t>(r)]));
    merged.clear();
    // Edges renamed to their groups; those inside a group dropped, and
    // those between two large groups: only small groups make offers, and a
    // group's area never shrinks, so such an edge could never matter again.
    const std::int32_t* const p = parent.data();
    std::size_t w = 0;
    for (const auto& e : edges) {
      const std::int32_t a = p[e.first], b = p[e.second];
      if (a != b && (g[a].area < min_area || g[b].area < min_area)) edges[w++] = {a, b};
    }
    edges.resize(w);
  }
  Flatten(parent);
}

// The grouping passes over `segments` (indexable records with area, sum and
// channels: SegmentSummary, Segment or SegmentDescriptor); returns each
// segment's root. `edges` (adjacent pairs) is consumed.
template <class Seq>
std::vector<std::int32_t> GroupRoots(const Seq& segments, Edges& edges, std::int64_t min_area, BlockPool* pool) {
  const std::size_t n = segments.size();
  // Passes: every group still below min_area links to its host, the
  // neighbouring group closest in mean colour (ties: larger area, then lower
  // id). A group links out at most once per pass and large groups never do,
  // so a group ends with at most one large segment. Each pass at least halves
  // the small groups that have a neighbour; a few passes leave only isolated ones.
  std::vector<std::int32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  PageVector<GroupState> gs(n, GroupState{}, PageAllocator<GroupState>(pool));
  PageVector<std::array<double, kMaxChannels>> sum(n, std::array<double, kMaxChannels>{},
                                                   PageAllocator<std::array<double, kMaxChannels>>(pool));
  int channels = 1;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& sg = segments[i];
    gs[i].area = sg.area;
    for (std::size_t c = 0; c < kMaxChannels; ++c) sum[i][c] = static_cast<double>(sg.sum[c]);
    const int ch = static_cast<int>(sg.channels);
    channels = i == 0 ? ch : std::min(channels, ch);
    for (int c = 0; c < kMaxChannels; ++c)
      gs[i].mean[c] = sum[i][static_cast<std::size_t>(c)] / static_cast<double>(std::max<std::int64_t>(1, gs[i].area));
  }
  // Adjacency between current groups (duplicates are harmless: they repeat
  // an offer); after every pass edges are renamed to their groups.
  if (channels == 3) GroupPasses<3>(gs, sum, channels, edges, min_area, parent, pool);
  else if (channels == 1) GroupPasses<1>(gs, sum, channels, edges, min_area, parent, pool);
  else GroupPasses<-1>(gs, sum, std::min(channels, kMaxChannels), edges, min_area, parent, pool);
  return parent;
}

// The segments as an array of records: Segment, SegmentDescriptor or
// SegmentSummary (the same field names).
template <class Rec>
struct Records {
  const Rec* data;
  std::size_t count;
  std::size_t size() const { return count; }
  const Rec& operator[](std::size_t i) const { return data[i]; }
};

}  // namespace

std::vector<std::int32_t> GroupMembership(const SegmentSummary* summaries, std::size_t count,
                                          std::vector<std::pair<std::int32_t, std::int32_t>> adjacency,
                                          std::int64_t min_area, BlockPool* pool) {
  if (min_area < 0) throw InvalidArgument("GroupMembership: min_area must be >= 0");
  if (count > 0 && summaries == nullptr) throw InvalidArgument("GroupMembership: no segments given for a count > 0");
  if (count > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw InvalidArgument("GroupMembership: more segments than int32 ids");
  const Records<SegmentSummary> segments{summaries, count};
  const auto n = static_cast<std::int32_t>(count);
  for (const auto& [a, b] : adjacency)
    if (a < 0 || b < 0 || a >= n || b >= n)
      throw InvalidArgument("GroupMembership: adjacency (" + std::to_string(a) + ", " + std::to_string(b) +
                            ") names a segment outside 0.." + std::to_string(n - 1));
  std::vector<std::int32_t> group = GroupRoots(segments, adjacency, min_area, pool);
  // Roots are the smallest members, so a group's id is fixed at its root,
  // before any other member: renumber in place.
  std::int32_t groups = 0;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const std::size_t r = static_cast<std::size_t>(group[i]);
    group[i] = r == i ? groups++ : group[r];
  }
  return group;
}

SegmentSummary Summarise(const Segment& s) {
  SegmentSummary out;
  out.area = s.area;
  out.sum = s.sum;
  out.channels = s.channels;
  return out;
}

namespace {

// The grouping of `segments` (their vectors are not read) with adjacent
// pairs `edges` (earlier, later).
template <class Rec>
SegmentGroups GroupFromEdges(Records<Rec> segments, Edges edges, std::int64_t min_area, bool describe,
                             BlockPool* pool) {
  const std::size_t n = segments.size();
  // The group adjacency below needs the edges after GroupRoots consumed them.
  Edges member_edges;
  if (describe) member_edges = edges;
  const std::vector<std::int32_t> root = GroupRoots(segments, edges, min_area, pool);
  SegmentGroups g;
  g.group_of.assign(n, -1);
  // Roots are the smallest members: a group's id is fixed at its root.
  std::int32_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t r = static_cast<std::size_t>(root[i]);
    g.group_of[i] = r == i ? count++ : g.group_of[r];
  }
  if (!describe) return g;
  const std::size_t ng = static_cast<std::size_t>(count);
  g.groups.resize(ng);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t gi = static_cast<std::size_t>(g.group_of[i]);
    Segment& gs = g.groups[gi];
    const Rec& s = segments[i];
    if (static_cast<std::size_t>(root[i]) == i) {  // the first member
      gs.id = static_cast<std::int32_t>(gi);
      gs.y0 = std::numeric_limits<std::int32_t>::max();
      gs.y1 = std::numeric_limits<std::int32_t>::min();
      gs.x_min = std::numeric_limits<std::int32_t>::max();
      gs.x_max = std::numeric_limits<std::int32_t>::min();
      gs.channels = s.channels;
    }
    gs.y0 = std::min(gs.y0, s.y0);
    gs.y1 = std::max(gs.y1, s.y1);
    gs.x_min = std::min(gs.x_min, s.x_min);
    gs.x_max = std::max(gs.x_max, s.x_max);
    gs.area += s.area;
    for (int c = 0; c < kMaxChannels; ++c) {
      gs.sum[static_cast<std::size_t>(c)] += s.sum[static_cast<std::size_t>(c)];
      gs.sum_sq[static_cast<std::size_t>(c)] += s.sum_sq[static_cast<std::size_t>(c)];
    }
    gs.sum_x += s.sum_x;
    gs.sum_y += s.sum_y;
    gs.run_count += s.run_count;
  }
  for (Segment& gs : g.groups) gs.small = gs.area < min_area;
  // Members (CSR, id order) and group adjacency (neighbour groups with smaller id).
  g.member_begin.assign(ng + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++g.member_begin[static_cast<std::size_t>(g.group_of[i]) + 1];
  std::partial_sum(g.member_begin.begin(), g.member_begin.end(), g.member_begin.begin());
  g.members.resize(n);
  std::vector<std::int32_t> pos(g.member_begin.begin(), g.member_begin.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    g.members[static_cast<std::size_t>(pos[static_cast<std::size_t>(g.group_of[i])]++)] = static_cast<std::int32_t>(i);
  // Group adjacency from the member edges, bucketed by the later group
  // (counting sort), each bucket sorted and deduplicated: one allocation per
  // group instead of a vector grown per group.
  std::size_t w = 0;
  std::vector<std::int32_t> begin(ng + 1, 0);
  for (const auto& e : member_edges) {
    std::int32_t a = g.group_of[static_cast<std::size_t>(e.second)], b = g.group_of[static_cast<std::size_t>(e.first)];
    if (a == b) continue;
    if (a < b) std::swap(a, b);
    member_edges[w++] = {a, b};
    ++begin[static_cast<std::size_t>(a) + 1];
  }
  member_edges.resize(w);
  std::partial_sum(begin.begin(), begin.end(), begin.begin());
  std::vector<std::int32_t> nbs(w);
  pos.assign(begin.begin(), begin.end() - 1);
  for (const auto& [a, b] : member_edges) nbs[static_cast<std::size_t>(pos[static_cast<std::size_t>(a)]++)] = b;
  for (std::size_t k = 0; k < ng; ++k) {
    std::int32_t* const b0 = nbs.data() + begin[k];
    std::int32_t* const b1 = nbs.data() + begin[k + 1];
    std::sort(b0, b1);
    g.groups[k].earlier_neighbours.assign(b0, std::unique(b0, b1));
  }
  return g;
}

}  // namespace

SegmentGroups GroupSmallSegments(const std::vector<Segment>& segments, std::int64_t min_area, bool describe) {
  if (min_area < 0) throw InvalidArgument("GroupSmallSegments: min_area must be >= 0");
  const std::size_t n = segments.size();
  // One sweep over the segments for the checks and the edges (the
  // segments are large and far from cache).
  Edges edges;
  edges.reserve(4 * n);  // about 2.7 per segment on Middlebury; grows if needed
  // Each neighbour list is a heap block of its own, a cache miss apiece:
  // fetch the lists a few segments ahead.
  constexpr std::size_t kAhead = 16;
  for (std::size_t i = 0; i < n; ++i) {
    const Segment& s = segments[i];
#if defined(__GNUC__) || defined(__clang__)
    if (i + kAhead < n) __builtin_prefetch(segments[i + kAhead].earlier_neighbours.data());
#endif
    if (s.id != static_cast<std::int32_t>(i))
      throw InvalidArgument("GroupSmallSegments: segments must be indexed by id");
    for (std::int32_t nb : s.earlier_neighbours) {
      if (nb < 0 || nb >= static_cast<std::int32_t>(i))
        throw InvalidArgument("GroupSmallSegments: segment " + std::to_string(i) + " lists neighbour " +
                              std::to_string(nb) + ", which did not close before it");
      edges.emplace_back(nb, s.id);
    }
  }
  return GroupFromEdges(Records<Segment>{segments.data(), segments.size()}, std::move(edges), min_area, describe,
                        nullptr);
}

SegmentGroups GroupSmallSegments(const SegmentDescriptor* segments, std::size_t count,
                                 std::vector<std::pair<std::int32_t, std::int32_t>> adjacency, std::int64_t min_area,
                                 bool describe, BlockPool* pool) {
  if (min_area < 0) throw InvalidArgument("GroupSmallSegments: min_area must be >= 0");
  if (count > 0 && segments == nullptr) throw InvalidArgument("GroupSmallSegments: no segments given for a count > 0");
  if (count > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw InvalidArgument("GroupSmallSegments: more segments than int32 ids");
  const std::int32_t n = static_cast<std::int32_t>(count);
  for (std::size_t i = 0; i < count; ++i)
    if (segments[i].id != static_cast<std::int32_t>(i))
      throw InvalidArgument("GroupSmallSegments: segments must be indexed by id");
  for (const auto& [a, b] : adjacency)
    if (a < 0 || b < 0 || a >= n || b >= n || a >= b)
      throw InvalidArgument("GroupSmallSegments: adjacency (" + std::to_string(a) + ", " + std::to_string(b) +
                            ") must name an earlier and a later segment of 0.." + std::to_string(n - 1));
  return GroupFromEdges(Records<SegmentDescriptor>{segments, count}, std::move(adjacency), min_area, describe, pool);
}

}  // namespace segstereo
