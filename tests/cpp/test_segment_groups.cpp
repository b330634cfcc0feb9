#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>

#include "segment_builder.hpp"
#include "segstereo/errors.hpp"
#include "segstereo/segment_groups.hpp"
#include "segstereo/segmenter.hpp"

namespace segstereo {
namespace {

using testing::Rect;

// Oracle: the grouping rule written with explicit member sets, no union-find.
std::vector<int> GroupsReference(const std::vector<Segment>& segs, std::int64_t min_area) {
  const std::size_t n = segs.size();
  std::vector<std::set<int>> nb(n);
  for (const Segment& s : segs)
    for (int j : s.earlier_neighbours) {
      nb[static_cast<std::size_t>(s.id)].insert(j);
      nb[static_cast<std::size_t>(j)].insert(s.id);
    }
  std::vector<int> group(n);  // group = smallest member id
  for (std::size_t i = 0; i < n; ++i) group[i] = static_cast<int>(i);
  auto members = [&](int g) {
    std::vector<int> m;
    for (std::size_t i = 0; i < n; ++i)
      if (group[i] == g) m.push_back(static_cast<int>(i));
    return m;
  };
  auto stats = [&](int g, std::int64_t* area, std::array<double, 3>* mean) {
    *area = 0;
    std::array<double, 3> sum{0, 0, 0};
    for (int m : members(g)) {
      *area += segs[static_cast<std::size_t>(m)].area;
      for (int c = 0; c < 3; ++c) sum[static_cast<std::size_t>(c)] += static_cast<double>(segs[static_cast<std::size_t>(m)].sum[static_cast<std::size_t>(c)]);
    }
    for (int c = 0; c < 3; ++c) (*mean)[static_cast<std::size_t>(c)] = sum[static_cast<std::size_t>(c)] / static_cast<double>(*area);
  };
  for (int pass = 0; pass < 16; ++pass) {
    std::set<int> gs(group.begin(), group.end());
    std::map<int, int> host;
    for (int g : gs) {
      std::int64_t ag;
      std::array<double, 3> mg;
      stats(g, &ag, &mg);
      if (ag >= min_area) continue;
      std::set<int> ngroups;
      for (int m : members(g))
        for (int j : nb[static_cast<std::size_t>(m)])
          if (group[static_cast<std::size_t>(j)] != g) ngroups.insert(group[static_cast<std::size_t>(j)]);
      int best = -1;
      double bd = 0;
      std::int64_t ba = 0;
      for (int h : ngroups) {
        std::int64_t ah;
        std::array<double, 3> mh;
        stats(h, &ah, &mh);
        double d = 0;
        for (int c = 0; c < segs[0].channels; ++c) d += std::abs(mg[static_cast<std::size_t>(c)] - mh[static_cast<std::size_t>(c)]);
        if (best < 0 || d < bd || (d == bd && (ah > ba || (ah == ba && h < best)))) {
          best = h;
          bd = d;
          ba = ah;
        }
      }
      if (best >= 0) host[g] = best;
    }
    if (host.empty()) break;
    // Apply all links of the pass at once: connected components of g -> host.
    std::map<int, int> root;
    std::function<int(int)> find = [&](int g) {
      auto it = root.find(g);
      if (it == root.end() || it->second == g) return g;
      return it->second = find(it->second);
    };
    for (auto [g, h] : host) {
      const int a = find(g), b = find(h);
      if (a != b) root[std::max(a, b)] = std::min(a, b);
    }
    bool changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      const int r = find(group[i]);
      if (r != group[i]) changed = true;
      group[i] = r;
    }
    if (!changed) break;
  }
  return group;
}

// Random tilings of a small image into rectangles, adjacency from shared borders.
std::vector<Segment> RandomTiling(unsigned seed) {
  std::mt19937 rng(seed);
  const int cols = 6 + static_cast<int>(seed % 5), rows = 4 + static_cast<int>(seed % 3);
  std::uniform_int_distribution<int> ug(0, 255), us(1, 6);
  std::vector<Segment> segs;
  std::vector<int> w(static_cast<std::size_t>(cols)), h(static_cast<std::size_t>(rows));
  for (int& v : w) v = us(rng);
  for (int& v : h) v = us(rng);
  int y = 0;
  for (int r = 0; r < rows; ++r) {
    int x = 0;
    for (int c = 0; c < cols; ++c) {
      const double g = ug(rng);
      Segment s = Rect(static_cast<std::int32_t>(segs.size()), x, x + w[static_cast<std::size_t>(c)], y,
                       y + h[static_cast<std::size_t>(r)] - 1, {g, g * 0.5, 255 - g});
      if (c > 0) s.earlier_neighbours.push_back(s.id - 1);
      if (r > 0) s.earlier_neighbours.push_back(s.id - cols);
      std::sort(s.earlier_neighbours.begin(), s.earlier_neighbours.end());
      segs.push_back(s);
      x += w[static_cast<std::size_t>(c)];
    }
    y += h[static_cast<std::size_t>(r)];
  }
  return segs;
}

void CheckGroupsAgainstMembers(const std::vector<Segment>& segs, const SegmentGroups& g, std::int64_t min_area) {
  ASSERT_EQ(g.group_of.size(), segs.size());
  ASSERT_EQ(g.member_begin.size(), g.groups.size() + 1);
  std::vector<int> large(g.groups.size(), 0);
  std::vector<std::int64_t> area(g.groups.size(), 0);
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const int gi = g.group_of[i];
    ASSERT_GE(gi, 0);
    ASSERT_LT(gi, static_cast<int>(g.groups.size()));
    area[static_cast<std::size_t>(gi)] += segs[i].area;
    large[static_cast<std::size_t>(gi)] += segs[i].area >= min_area;
  }
  for (std::size_t k = 0; k < g.groups.size(); ++k) {
    EXPECT_LE(large[k], 1) << "group " << k << " holds two large segments";
    EXPECT_EQ(g.groups[k].area, area[k]);
    EXPECT_EQ(g.groups[k].id, static_cast<int>(k));
    for (int j = g.member_begin[k]; j < g.member_begin[k + 1]; ++j)
      EXPECT_EQ(g.group_of[static_cast<std::size_t>(g.members[static_cast<std::size_t>(j)])], static_cast<int>(k));
  }
  // Group adjacency = member adjacency across groups.
  std::set<std::pair<int, int>> want, got;
  for (const Segment& s : segs)
    for (int j : s.earlier_neighbours) {
      int a = g.group_of[static_cast<std::size_t>(s.id)], b = g.group_of[static_cast<std::size_t>(j)];
      if (a != b) want.insert({std::min(a, b), std::max(a, b)});
    }
  for (const Segment& gs : g.groups)
    for (int j : gs.earlier_neighbours) {
      EXPECT_LT(j, gs.id);
      got.insert({j, gs.id});
    }
  EXPECT_EQ(got, want);
}

TEST(SegmentGroups, EqualsTheReferenceOnRandomTilings) {
  for (unsigned seed = 0; seed < 25; ++seed) {
    auto segs = RandomTiling(seed);
    const std::int64_t min_area = 2 + seed % 12;
    SegmentGroups g = GroupSmallSegments(segs, min_area);
    CheckGroupsAgainstMembers(segs, g, min_area);
    EXPECT_EQ(GroupSmallSegments(segs, min_area, /*describe=*/false).group_of, g.group_of);
    std::vector<int> ref = GroupsReference(segs, min_area);
    // Same partition (group ids differ: compare "same group" relations).
    for (std::size_t i = 0; i < segs.size(); ++i)
      for (std::size_t j = i + 1; j < segs.size(); ++j)
        ASSERT_EQ(g.group_of[i] == g.group_of[j], ref[i] == ref[j]) << "seed " << seed << " " << i << "," << j;
  }
}

TEST(SegmentGroups, SmallJoinsTheMostSimilarNeighbour) {
  // 1 (small, grey 100) between 0 (grey 10) and 2 (grey 95): joins 2.
  std::vector<Segment> segs{Rect(0, 0, 10, 0, 9, {10, 10, 10}), Rect(1, 10, 11, 0, 1, {100, 100, 100}),
                            Rect(2, 11, 21, 0, 9, {95, 95, 95})};
  segs[1].earlier_neighbours = {0};
  segs[2].earlier_neighbours = {1};
  SegmentGroups g = GroupSmallSegments(segs, 5);
  EXPECT_EQ(g.groups.size(), 2u);
  EXPECT_EQ(g.group_of[1], g.group_of[2]);
  EXPECT_NE(g.group_of[0], g.group_of[1]);
  EXPECT_EQ(g.groups[static_cast<std::size_t>(g.group_of[2])].area, 102);
}

TEST(SegmentGroups, ZeroThresholdKeepsEverySegmentAlone) {
  auto segs = RandomTiling(3);
  SegmentGroups g = GroupSmallSegments(segs, 0);
  ASSERT_EQ(g.groups.size(), segs.size());
  for (std::size_t i = 0; i < segs.size(); ++i) {
    EXPECT_EQ(g.group_of[i], static_cast<int>(i));
    EXPECT_EQ(g.groups[i].sum, segs[i].sum);
    EXPECT_EQ(g.groups[i].earlier_neighbours, segs[i].earlier_neighbours);
  }
}

// The colour segmentation of a w x h image of blocks (bw x bh pixels,
// `levels` grey levels `step` apart) with uniform noise below `noise`.
Segmentation BlockSegmentation(int w, int h, int bw, int bh, int levels, int step, int noise, unsigned seed) {
  Image<std::uint8_t> img(w, h, 3);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, 255);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        img.at(x, y, c) = static_cast<std::uint8_t>(((x / bw + y / bh) % levels) * step + u(rng) % noise);
  SegmenterOptions so;
  so.colour = true;
  return SegmentImage(img.view(), so);
}

// The (earlier, later) pairs a streamed view collects as segments close, in
// reverse order (any order is allowed).
std::vector<std::pair<std::int32_t, std::int32_t>> StreamedAdjacency(const Segmentation& seg) {
  std::vector<std::pair<std::int32_t, std::int32_t>> adjacency;
  for (const Segment& s : seg.segments)
    for (std::int32_t nb : s.earlier_neighbours) adjacency.emplace_back(nb, s.id);
  std::reverse(adjacency.begin(), adjacency.end());
  return adjacency;
}

TEST(SegmentGroups, OnARealSegmentation) {
  Segmentation seg = BlockSegmentation(97, 61, 13, 9, 3, 80, 24, 4);
  SegmentGroups g = GroupSmallSegments(seg.segments, 40);
  CheckGroupsAgainstMembers(seg.segments, g, 40);
  EXPECT_LT(g.groups.size(), seg.segments.size());
  std::vector<int> ref = GroupsReference(seg.segments, 40);
  for (std::size_t i = 0; i < seg.segments.size(); ++i)
    for (std::size_t j = i + 1; j < seg.segments.size(); ++j)
      ASSERT_EQ(g.group_of[i] == g.group_of[j], ref[i] == ref[j]);
}

// Descriptors without vectors plus the adjacency collected as segments close
// (the matcher's streamed views) give the same groups, descriptors and group
// adjacency.
TEST(SegmentGroups, DescriptorsAndAdjacencyGiveTheSameGroups) {
  Segmentation seg = BlockSegmentation(83, 57, 11, 7, 4, 60, 20, 8);
  const SegmentGroups a = GroupSmallSegments(seg.segments, 30);
  auto adjacency = StreamedAdjacency(seg);
  std::vector<SegmentDescriptor> bare;
  for (const Segment& s : seg.segments) bare.push_back(DescriptorOf(s));
  adjacency.push_back(adjacency.front());  // duplicates allowed
  const SegmentGroups b = GroupSmallSegments(bare, adjacency, 30);
  ASSERT_EQ(a.group_of, b.group_of);
  ASSERT_EQ(a.members, b.members);
  ASSERT_EQ(a.groups.size(), b.groups.size());
  for (std::size_t g = 0; g < a.groups.size(); ++g) {
    EXPECT_EQ(a.groups[g].area, b.groups[g].area);
    EXPECT_EQ(a.groups[g].sum, b.groups[g].sum);
    EXPECT_EQ(a.groups[g].x_min, b.groups[g].x_min);
    EXPECT_EQ(a.groups[g].y1, b.groups[g].y1);
    EXPECT_EQ(a.groups[g].earlier_neighbours, b.groups[g].earlier_neighbours);
  }
  auto bad = adjacency;
  bad.push_back({3, 3});  // not (earlier, later)
  EXPECT_THROW(GroupSmallSegments(bare, bad, 30), InvalidArgument);
  bad.back() = {0, static_cast<std::int32_t>(bare.size())};  // outside
  EXPECT_THROW(GroupSmallSegments(bare, bad, 30), InvalidArgument);
  EXPECT_THROW(GroupSmallSegments(nullptr, 3, {}, 30), InvalidArgument);  // no records for a count
  EXPECT_TRUE(GroupSmallSegments(nullptr, 0, {}, 30).group_of.empty());
}

// The streamed right view's grouping: summaries and adjacency give
// GroupSmallSegments' group ids.
TEST(SegmentGroups, MembershipFromSummariesEqualsTheGroups) {
  Segmentation seg = BlockSegmentation(91, 61, 13, 5, 5, 45, 25, 12);
  const auto adjacency = StreamedAdjacency(seg);
  std::vector<SegmentSummary> summaries;
  for (const Segment& s : seg.segments) summaries.push_back(Summarise(s));
  for (std::int64_t min_area : {0, 5, 30, 400}) {
    const std::vector<std::int32_t> want = GroupSmallSegments(seg.segments, min_area, false).group_of;
    ASSERT_GT(std::set<std::int32_t>(want.begin(), want.end()).size(), min_area < 400 ? 1u : 0u);
    EXPECT_EQ(GroupMembership(summaries, adjacency, min_area), want) << min_area;
    EXPECT_EQ(GroupMembership(summaries.data(), summaries.size(), adjacency, min_area), want) << min_area;
  }
  EXPECT_THROW(GroupMembership(summaries, adjacency, -1), InvalidArgument);
  auto bad = adjacency;
  bad.push_back({0, static_cast<std::int32_t>(summaries.size())});  // outside
  EXPECT_THROW(GroupMembership(summaries, bad, 30), InvalidArgument);
  EXPECT_THROW(GroupMembership(nullptr, 3, {}, 30), InvalidArgument);  // no records for a count
  EXPECT_TRUE(GroupMembership(nullptr, 0, {}, 30).empty());
}

TEST(SegmentGroups, BadInputs) {
  std::vector<Segment> segs{Rect(1, 0, 2, 0, 0, {1, 1, 1})};
  EXPECT_THROW(GroupSmallSegments(segs, 4), InvalidArgument);
  std::vector<Segment> ok{Rect(0, 0, 2, 0, 0, {1, 1, 1})};
  EXPECT_THROW(GroupSmallSegments(ok, -1), InvalidArgument);
  ok[0].earlier_neighbours = {0};
  EXPECT_THROW(GroupSmallSegments(ok, 4), InvalidArgument);
}

}  // namespace
}  // namespace segstereo
