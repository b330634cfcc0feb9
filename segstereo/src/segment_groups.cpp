#include "segstereo/segment_groups.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "segstereo/errors.hpp"

namespace segstereo {

namespace {

std::int32_t Find(std::vector<std::int32_t>& parent, std::int32_t x) {
  while (parent[static_cast<std::size_t>(x)] != x) {
    parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    x = parent[static_cast<std::size_t>(x)];
  }
  return x;
}

// The grouping passes on what they need of the segments; returns each
// segment's union-find root. `edges` (adjacent pairs) is consumed.
std::vector<std::int32_t> GroupRoots(const std::vector<SegmentSummary>& segments,
                                     std::vector<std::pair<std::int32_t, std::int32_t>> edges, std::int64_t min_area) {
  const std::size_t n = segments.size();
  // Passes: every group still below min_area links to its host, the
  // neighbouring group closest in mean colour (ties: larger area, then lower
  // id). A group links out at most once per pass and large groups never do,
  // so a group ends with at most one large segment. Each pass at least halves
  // the small groups that have a neighbour; a few passes leave only isolated ones.
  std::vector<std::int32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  struct Acc {
    std::int64_t area = 0;
    double sum[kMaxChannels] = {0, 0, 0};
  };
  std::vector<Acc> acc(n);
  int channels = n ? segments[0].channels : 1;
  for (std::size_t i = 0; i < n; ++i) {
    acc[i].area = segments[i].area;
    for (int c = 0; c < kMaxChannels; ++c) acc[i].sum[c] = static_cast<double>(segments[i].sum[static_cast<std::size_t>(c)]);
    channels = std::min(channels, segments[i].channels);
  }
  // Mean colour per group, refreshed for merged groups after each pass.
  std::vector<std::array<double, kMaxChannels>> mean(n);
  auto refresh = [&](std::size_t r) {
    for (int c = 0; c < kMaxChannels; ++c)
      mean[r][static_cast<std::size_t>(c)] = acc[r].sum[c] / static_cast<double>(std::max<std::int64_t>(1, acc[r].area));
  };
  for (std::size_t i = 0; i < n; ++i) refresh(i);
  auto dist = [&](std::size_t a, std::size_t b) {
    double d = 0;
    for (int c = 0; c < channels; ++c) d += std::abs(mean[a][static_cast<std::size_t>(c)] - mean[b][static_cast<std::size_t>(c)]);
    return d;
  };
  // Adjacency between current groups (duplicates are harmless: they repeat
  // an offer); after every pass edges are renamed to their groups and those
  // inside a group dropped, so later passes only see what is left. An edge
  // between two large groups is dropped too: only small groups make offers,
  // and a group's area never shrinks, so it could never matter again (after
  // a few passes nearly every edge left is one; keeping them made the
  // passes' cost mostly dead edges).
  const auto live = [&](std::int32_t a, std::int32_t b) {
    return acc[static_cast<std::size_t>(a)].area < min_area || acc[static_cast<std::size_t>(b)].area < min_area;
  };
  std::vector<std::int32_t> host(n, -1);
  std::vector<double> best(n, 0.0);
  std::vector<std::int32_t> merged;
  for (int pass = 0; pass < 16 && !edges.empty(); ++pass) {
    std::fill(host.begin(), host.end(), -1);
    bool any = false;
    auto offer = [&](std::int32_t r, std::int32_t h) {
      const std::size_t ri = static_cast<std::size_t>(r), hi = static_cast<std::size_t>(h);
      if (acc[ri].area >= min_area) return;
      const double d = dist(ri, hi);
      const std::int32_t cur = host[ri];
      if (cur < 0 || d < best[ri] ||
          (d == best[ri] && (acc[hi].area > acc[static_cast<std::size_t>(cur)].area ||
                             (acc[hi].area == acc[static_cast<std::size_t>(cur)].area && h < cur)))) {
        host[ri] = h;
        best[ri] = d;
      }
    };
    for (const auto& [a, b] : edges) {
      offer(a, b);
      offer(b, a);
    }
    for (std::size_t r = 0; r < n; ++r) {
      if (host[r] < 0) continue;
      const std::int32_t a = Find(parent, static_cast<std::int32_t>(r)), b = Find(parent, host[r]);
      if (a == b) continue;
      const std::int32_t keep = std::min(a, b), drop = std::max(a, b);
      parent[static_cast<std::size_t>(drop)] = keep;
      acc[static_cast<std::size_t>(keep)].area += acc[static_cast<std::size_t>(drop)].area;
      for (int c = 0; c < kMaxChannels; ++c) acc[static_cast<std::size_t>(keep)].sum[c] += acc[static_cast<std::size_t>(drop)].sum[c];
      merged.push_back(keep);
      any = true;
    }
    if (!any) break;
    for (std::int32_t r : merged) refresh(static_cast<std::size_t>(Find(parent, r)));
    merged.clear();
    std::size_t w = 0;
    for (const auto& e : edges) {
      const std::int32_t a = Find(parent, e.first), b = Find(parent, e.second);
      if (a != b && live(a, b)) edges[w++] = {a, b};
    }
    edges.resize(w);
  }
  for (std::size_t i = 0; i < n; ++i) parent[i] = Find(parent, static_cast<std::int32_t>(i));
  return parent;
}

}  // namespace

std::vector<std::int32_t> GroupMembership(const std::vector<SegmentSummary>& segments,
                                          std::vector<std::pair<std::int32_t, std::int32_t>> adjacency,
                                          std::int64_t min_area) {
  if (min_area < 0) throw InvalidArgument("GroupMembership: min_area must be >= 0");
  const auto n = static_cast<std::int32_t>(segments.size());
  for (const auto& [a, b] : adjacency)
    if (a < 0 || b < 0 || a >= n || b >= n)
      throw InvalidArgument("GroupMembership: adjacency (" + std::to_string(a) + ", " + std::to_string(b) +
                            ") names a segment outside 0.." + std::to_string(n - 1));
  const std::vector<std::int32_t> root = GroupRoots(segments, std::move(adjacency), min_area);
  std::vector<std::int32_t> group(segments.size()), index(segments.size(), -1);
  std::int32_t count = 0;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const std::size_t r = static_cast<std::size_t>(root[i]);
    if (index[r] < 0) index[r] = count++;
    group[i] = index[r];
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

SegmentGroups GroupSmallSegments(const std::vector<Segment>& segments, std::int64_t min_area, bool describe) {
  if (min_area < 0) throw InvalidArgument("GroupSmallSegments: min_area must be >= 0");
  const std::size_t n = segments.size();
  std::vector<SegmentSummary> summaries(n);
  std::vector<std::pair<std::int32_t, std::int32_t>> edges;
  for (std::size_t i = 0; i < n; ++i) {
    if (segments[i].id != static_cast<std::int32_t>(i))
      throw InvalidArgument("GroupSmallSegments: segments must be indexed by id");
    for (std::int32_t nb : segments[i].earlier_neighbours) {
      if (nb < 0 || nb >= static_cast<std::int32_t>(i))
        throw InvalidArgument("GroupSmallSegments: segment " + std::to_string(i) + " lists neighbour " +
                              std::to_string(nb) + ", which did not close before it");
      edges.emplace_back(nb, segments[i].id);
    }
    summaries[i] = Summarise(segments[i]);
  }
  std::vector<std::int32_t> parent = GroupRoots(summaries, std::move(edges), min_area);
  SegmentGroups g;
  g.group_of.assign(n, -1);
  std::vector<std::int32_t> root_group(n, -1);
  if (!describe) {
    std::int32_t count = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t r = static_cast<std::size_t>(Find(parent, static_cast<std::int32_t>(i)));
      if (root_group[r] < 0) root_group[r] = count++;
      g.group_of[i] = root_group[r];
    }
    return g;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t r = Find(parent, static_cast<std::int32_t>(i));
    if (root_group[static_cast<std::size_t>(r)] < 0) {
      root_group[static_cast<std::size_t>(r)] = static_cast<std::int32_t>(g.groups.size());
      Segment gs;
      gs.id = static_cast<std::int32_t>(g.groups.size());
      gs.y0 = std::numeric_limits<std::int32_t>::max();
      gs.y1 = std::numeric_limits<std::int32_t>::min();
      gs.x_min = std::numeric_limits<std::int32_t>::max();
      gs.x_max = std::numeric_limits<std::int32_t>::min();
      gs.channels = segments[i].channels;
      g.groups.push_back(gs);
    }
    const std::int32_t gi = root_group[static_cast<std::size_t>(r)];
    g.group_of[i] = gi;
    Segment& gs = g.groups[static_cast<std::size_t>(gi)];
    const Segment& s = segments[i];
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
  const std::size_t ng = g.groups.size();
  for (Segment& gs : g.groups) gs.small = gs.area < min_area;
  // Members (CSR, id order) and group adjacency (neighbour groups with smaller id).
  g.member_begin.assign(ng + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++g.member_begin[static_cast<std::size_t>(g.group_of[i]) + 1];
  std::partial_sum(g.member_begin.begin(), g.member_begin.end(), g.member_begin.begin());
  g.members.resize(n);
  std::vector<std::int32_t> pos(g.member_begin.begin(), g.member_begin.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    g.members[static_cast<std::size_t>(pos[static_cast<std::size_t>(g.group_of[i])]++)] = static_cast<std::int32_t>(i);
  for (const Segment& s : segments)
    for (std::int32_t nb : s.earlier_neighbours) {
      std::int32_t a = g.group_of[static_cast<std::size_t>(s.id)], b = g.group_of[static_cast<std::size_t>(nb)];
      if (a == b) continue;
      if (a < b) std::swap(a, b);
      g.groups[static_cast<std::size_t>(a)].earlier_neighbours.push_back(b);
    }
  for (Segment& gs : g.groups) {
    auto& v = gs.earlier_neighbours;
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  return g;
}

}  // namespace segstereo
