#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "segstereo/errors.hpp"
#include "segstereo/plane_selector.hpp"
#include "segstereo/segment_groups.hpp"
#include "segstereo/segmenter.hpp"
#include "segstereo/span_table.hpp"
#include "segstereo/synth.hpp"

namespace segstereo {
namespace {

struct Fixture {
  SynthScene scene;
  Segmentation seg;
  SegmentGroups groups;
  std::vector<Plane> truth;  // least-squares plane of the gt over each group
};

Fixture Make(unsigned seed) {
  Fixture f;
  SynthOptions so;
  so.width = 320;
  so.height = 240;
  so.seed = seed;
  so.num_objects = 5;
  f.scene = RenderSynthScene(so);
  SegmenterOptions sg;
  sg.colour = true;
  sg.keep_spans = true;
  f.seg = SegmentImage(f.scene.left.view(), sg);
  f.groups = GroupSmallSegments(f.seg.segments, 40);
  // Truth per group: the least-squares plane through its gt.
  const std::size_t n = f.groups.groups.size();
  std::vector<std::vector<DisparityPoint>> pts(n);
  for (const Segment& s : f.seg.segments)
    for (const Span& sp : s.spans)
      for (int x = sp.x0; x < sp.x1; ++x)
        pts[static_cast<std::size_t>(f.groups.group_of[static_cast<std::size_t>(s.id)])].push_back(
            {static_cast<double>(x), static_cast<double>(sp.y), f.scene.gt.at(x, sp.y), 1.0});
  f.truth.resize(n);
  for (std::size_t g = 0; g < n; ++g) {
    f.truth[g] = FitPlaneLeastSquaresReference(pts[g]);
    if (!f.truth[g].valid) {  // fewer than 3 pixels
      f.truth[g].valid = true;
      f.truth[g].a = f.truth[g].b = 0;
      f.truth[g].c = pts[g].front().d;
    }
  }
  return f;
}

// The truth with every `every`-th unit's offset moved by `offset` px and
// marked unreliable: planes for the selector to correct.
struct Start {
  std::vector<Plane> planes;
  std::vector<bool> reliable;
};
Start Perturbed(const Fixture& f, std::size_t every, double offset) {
  Start st{f.truth, std::vector<bool>(f.truth.size(), true)};
  for (std::size_t g = 0; g < st.planes.size(); g += every) {
    st.planes[g].c += offset;
    st.reliable[g] = false;
  }
  return st;
}

// Bit-identical planes.
void ExpectSamePlanes(const std::vector<Plane>& got, const std::vector<Plane>& want, const std::string& context) {
  ASSERT_EQ(got.size(), want.size()) << context;
  for (std::size_t g = 0; g < want.size(); ++g) {
    ASSERT_EQ(got[g].valid, want[g].valid) << context << " unit " << g;
    if (!want[g].valid) continue;
    ASSERT_EQ(got[g].a, want[g].a) << context << " unit " << g;
    ASSERT_EQ(got[g].b, want[g].b) << context << " unit " << g;
    ASSERT_EQ(got[g].c, want[g].c) << context << " unit " << g;
  }
}

TEST(PlaneSelector, WrongPlanesTakeTheirNeighboursRightOnes) {
  Fixture f = Make(3);
  const std::size_t n = f.groups.groups.size();
  SegmentGraph graph(f.groups.groups, SegmentGraphOptions{});
  std::vector<Plane> planes = f.truth;
  std::vector<bool> reliable(n, true);
  int corrupted = 0;
  for (std::size_t g = 0; g < n; g += 4) {
    planes[g].c += 6.0;  // a plane from across a depth edge
    reliable[g] = false;
    ++corrupted;
  }
  PlaneSelectorOptions o;
  o.refine_area = -1;  // selection only
  PlaneSelectorStats st;
  SelectPlanes(f.scene.left.view(), f.scene.right.view(), f.seg.segments, &f.groups, graph, reliable, o, &planes, &st);
  int fixed = 0, kept = 0, good = 0;
  for (std::size_t g = 0; g < n; ++g) {
    const Segment& u = f.groups.groups[g];
    const bool ok = std::abs(planes[g](u.cx(), u.cy()) - f.truth[g](u.cx(), u.cy())) < 1.5;
    if (g % 4 == 0) fixed += ok;
    else {
      ++good;
      kept += ok;
    }
  }
  EXPECT_GT(fixed, corrupted * 6 / 10) << fixed << " of " << corrupted;
  EXPECT_GE(kept, good * 85 / 100);
  EXPECT_GT(st.changed, 0);
  EXPECT_GT(st.evaluations, static_cast<std::int64_t>(n));
}

TEST(PlaneSelector, LocalSearchCorrectsAnOffset) {
  Fixture f = Make(5);
  const std::size_t n = f.groups.groups.size();
  SegmentGraph graph(f.groups.groups, SegmentGraphOptions{});
  std::vector<Plane> planes = f.truth;
  for (Plane& p : planes) p.c += 1.75;
  std::vector<bool> reliable(n, false);
  PlaneSelectorOptions o;
  o.refine_area = 0;
  o.passes = 1;
  SelectPlanes(f.scene.left.view(), f.scene.right.view(), f.seg.segments, &f.groups, graph, reliable, o, &planes);
  int close = 0, big = 0;
  for (std::size_t g = 0; g < n; ++g) {
    if (f.groups.groups[g].area < 200) continue;
    ++big;
    const Segment& u = f.groups.groups[g];
    close += std::abs(planes[g](u.cx(), u.cy()) - f.truth[g](u.cx(), u.cy())) < 0.75;
  }
  EXPECT_GT(close, big * 7 / 10) << close << " of " << big;
}

TEST(PlaneSelector, PassesZeroChangesNothingAndBadInputThrows) {
  Fixture f = Make(1);
  const std::size_t n = f.groups.groups.size();
  SegmentGraph graph(f.groups.groups, SegmentGraphOptions{});
  std::vector<Plane> planes = f.truth;
  for (Plane& p : planes) p.c += 3;
  std::vector<bool> reliable(n, false);
  PlaneSelectorOptions o;
  o.passes = 0;
  std::vector<Plane> before = planes;
  SelectPlanes(f.scene.left.view(), f.scene.right.view(), f.seg.segments, &f.groups, graph, reliable, o, &planes);
  for (std::size_t g = 0; g < n; ++g) EXPECT_EQ(planes[g].c, before[g].c);
  std::vector<bool> short_reliable(n - 1, false);
  EXPECT_THROW(SelectPlanes(f.scene.left.view(), f.scene.right.view(), f.seg.segments, &f.groups, graph,
                            short_reliable, PlaneSelectorOptions{}, &planes),
               InvalidArgument);
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    std::vector<Plane> odd = f.truth;
    odd[n / 2].b = bad;  // marked valid: an error, not arbitrary disparities
    odd[n / 2].valid = true;
    EXPECT_THROW(SelectPlanes(f.scene.left.view(), f.scene.right.view(), f.seg.segments, &f.groups, graph, reliable,
                              PlaneSelectorOptions{}, &odd),
                 InvalidArgument);
    odd[n / 2].valid = false;  // an invalid plane's coefficients are not read
    EXPECT_NO_THROW(SelectPlanes(f.scene.left.view(), f.scene.right.view(), f.seg.segments, &f.groups, graph,
                                 reliable, PlaneSelectorOptions{}, &odd));
  }
  // More threads than kMaxThreads: refused (8 census bands per thread must stay an int).
  for (int threads : {kMaxThreads + 1, std::numeric_limits<int>::max()})
    EXPECT_THROW(SelectPlanes(f.scene.left.view(), f.scene.right.view(), f.seg.segments, &f.groups, graph, reliable,
                              PlaneSelectorOptions{}, &planes, nullptr, threads),
                 InvalidArgument);
  o = PlaneSelectorOptions{};
  o.pattern = "dense7x7";  // 48 comparisons do not fit the 32-bit cost words
  EXPECT_THROW(o.Check(), InvalidArgument);
  o = PlaneSelectorOptions{};
  o.keep_ratio = 0;
  EXPECT_THROW(o.Check(), InvalidArgument);
  o = PlaneSelectorOptions{};
  o.refine_step = 5000;  // beyond the 32-bit fixed-point range of a move
  EXPECT_THROW(o.Check(), InvalidArgument);
}

// The wavefront schedule (in parallel or not, with the cached and pruned
// local search) gives exactly the plain one-at-a-time sweep's planes (which
// reads every cost from the images and evaluates every move), for any
// thread count, with fewer cost evaluations.
TEST(PlaneSelector, WavefrontsEqualThePlainSweepForAnyThreadCount) {
  for (unsigned seed : {2u, 7u}) {
    Fixture f = Make(seed);
    const std::size_t n = f.groups.groups.size();
    SegmentGraph graph(f.groups.groups, SegmentGraphOptions{});
    auto [start, reliable] = Perturbed(f, 3, 5.0);
    for (std::size_t g = 1; g < n; g += 7) start[g].valid = false;  // to be filled by neighbours
    PlaneSelectorOptions o;
    o.passes = 3;
    o.wavefronts = false;
    std::vector<Plane> ref = start;
    PlaneSelectorStats ref_st;
    SelectPlanes(f.scene.left.view(), f.scene.right.view(), f.seg.segments, &f.groups, graph, reliable, o, &ref,
                 &ref_st, 1);
    ASSERT_GT(ref_st.changed, 0);
    o.wavefronts = true;
    for (int threads : {1, 2, 3, 5}) {
      std::vector<Plane> got = start;
      PlaneSelectorStats st;
      SelectPlanes(f.scene.left.view(), f.scene.right.view(), f.seg.segments, &f.groups, graph, reliable, o, &got,
                   &st, threads);
      EXPECT_LT(st.evaluations, ref_st.evaluations) << threads;  // moves with a known outcome are skipped
      EXPECT_EQ(st.changed, ref_st.changed) << threads;
      ExpectSamePlanes(got, ref, "seed " + std::to_string(seed) + " threads " + std::to_string(threads));
    }
  }
}

// A unit with more than 2^16 samples: the fast path's 32-bit lane sums
// could overflow for a few million (a term is up to 32 << 8), so such a unit
// is costed one sample at a time, and it still gives the plain sweep's
// planes.
TEST(PlaneSelector, UnitsOfManySamplesEqualThePlainSweep) {
  SynthOptions so;
  so.width = 480;
  so.height = 360;
  so.seed = 3;
  so.num_objects = 2;
  const SynthScene scene = RenderSynthScene(so);
  SegmenterOptions sg;
  sg.keep_spans = true;
  const Segmentation seg = SegmentImage(scene.left.view(), sg);
  // Every segment small: they join until the groups are as large as they get.
  const SegmentGroups groups = GroupSmallSegments(seg.segments, std::int64_t{1} << 30);
  std::int64_t largest = 0;
  for (const Segment& g : groups.groups) largest = std::max(largest, g.area);
  ASSERT_GT(largest, 70000);  // more than 2^16 samples with sample_area 1
  const std::size_t n = groups.groups.size();
  SegmentGraph graph(groups.groups, SegmentGraphOptions{});
  std::vector<Plane> start(n);
  for (Plane& p : start) {
    p.valid = true;
    p.c = 20;  // a fronto-parallel guess for every unit
  }
  std::vector<bool> reliable(n, false);
  PlaneSelectorOptions o;
  o.passes = 1;
  o.sample_area = 1;
  o.max_samples = 1 << 20;
  o.wavefronts = false;
  std::vector<Plane> ref = start;
  SelectPlanes(scene.left.view(), scene.right.view(), seg.segments, &groups, graph, reliable, o, &ref);
  o.wavefronts = true;
  std::vector<Plane> got = start;
  SelectPlanes(scene.left.view(), scene.right.view(), seg.segments, &groups, graph, reliable, o, &got);
  ExpectSamePlanes(got, ref, "many samples");
}

// The span-table overload (the matcher's, once the Segments are freed) gives
// the Segment overload's planes; a table without a group's spans throws.
TEST(PlaneSelector, SpanTableGivesTheSegmentsPlanes) {
  Fixture f = Make(4);
  SegmentGraph graph(f.groups.groups, SegmentGraphOptions{});
  const auto [start, reliable] = Perturbed(f, 2, -4.0);
  PlaneSelectorOptions o;
  std::vector<Plane> a = start, b = start;
  PlaneSelectorStats sa, sb;
  SelectPlanes(f.scene.left.view(), f.scene.right.view(), f.seg.segments, &f.groups, graph, reliable, o, &a, &sa, 2);
  const SpanTable table = MakeSpanTable(f.seg.segments);
  SelectPlanes(f.scene.left.view(), f.scene.right.view(), table, f.groups, graph, reliable, o, &b, &sb, 2);
  ASSERT_GT(sa.changed, 0);
  EXPECT_EQ(sa.evaluations, sb.evaluations);
  ExpectSamePlanes(b, a, "span table");
  SpanTable outside = table;  // a span below the image
  outside.spans.back().y = f.scene.left.height();
  EXPECT_THROW(SelectPlanes(f.scene.left.view(), f.scene.right.view(), outside, f.groups, graph, reliable, o, &b),
               InvalidArgument);
  SpanTable empty = table;
  empty.spans.clear();
  for (auto& off : empty.offset) off = 0;
  EXPECT_THROW(SelectPlanes(f.scene.left.view(), f.scene.right.view(), empty, f.groups, graph, reliable, o, &b),
               InvalidArgument);
}

// A right census handed in (computed ahead in part, in whole, or not at all)
// gives the planes of the selector's own; one of another view or pattern
// throws.
TEST(PlaneSelector, RightCensusHandedInGivesTheSamePlanes) {
  Fixture f = Make(9);
  SegmentGraph graph(f.groups.groups, SegmentGraphOptions{});
  const auto [start, reliable] = Perturbed(f, 2, 3.0);
  const SpanTable table = MakeSpanTable(f.seg.segments);
  PlaneSelectorOptions o;
  const ImageView lv = f.scene.left.view(), rv = f.scene.right.view();
  std::vector<Plane> ref = start;
  PlaneSelectorStats ref_st;
  SelectPlanes(lv, rv, table, f.groups, graph, reliable, o, &ref, &ref_st, 2);
  ASSERT_GT(ref_st.changed, 0);
  for (int ahead : {0, 3, 16}) {
    for (int threads : {1, 2}) {
      CensusImage32 census(rv, NamedCensus(o.pattern), 16);
      for (int k = 0; k < ahead; ++k) census.ComputeNext();
      std::vector<Plane> got = start;
      PlaneSelectorStats st;
      SelectPlanes(lv, rv, table, f.groups, graph, reliable, o, &got, &st, threads, &census);
      EXPECT_TRUE(census.complete());
      EXPECT_EQ(st.evaluations, ref_st.evaluations);
      ExpectSamePlanes(got, ref, "ahead " + std::to_string(ahead) + " threads " + std::to_string(threads));
    }
  }
  std::vector<Plane> got = start;
  CensusImage32 of_left(lv, NamedCensus(o.pattern), 4);
  EXPECT_THROW(SelectPlanes(lv, rv, table, f.groups, graph, reliable, o, &got, nullptr, 1, &of_left), InvalidArgument);
  CensusImage32 other_pattern(rv, NamedCensus("sparse9x7"), 4);
  EXPECT_THROW(SelectPlanes(lv, rv, table, f.groups, graph, reliable, o, &got, nullptr, 1, &other_pattern),
               InvalidArgument);
}

// A unit whose start plane is wrong and that no neighbour can correct (all
// of them carry the same wrong offset) takes its own fit when it is given
// one and it is not reliable; a reliable unit, or options.own_fits = false,
// leaves the own fits unread. The wavefronts still give the plain sweep's
// planes with own fits, and a wrong-sized or non-finite own_fits throws.
TEST(PlaneSelector, UnreliableUnitsTryTheirOwnFit) {
  Fixture f = Make(6);
  const std::size_t n = f.groups.groups.size();
  SegmentGraph graph(f.groups.groups, SegmentGraphOptions{});
  const SpanTable table = MakeSpanTable(f.seg.segments);
  const ImageView lv = f.scene.left.view(), rv = f.scene.right.view();
  std::vector<Plane> start = f.truth;
  for (Plane& p : start) p.c += 12.0;  // beyond the local search's reach (steps 2, 1, 0.5, 0.25)
  const std::vector<Plane> fits = f.truth;
  PlaneSelectorOptions o;
  o.refine_area = -1;  // candidates only: what is chosen is exactly a candidate
  auto close_units = [&](const std::vector<Plane>& planes) {
    int close = 0;
    for (std::size_t g = 0; g < n; ++g) {
      const Segment& u = f.groups.groups[g];
      close += u.area >= 200 && std::abs(planes[g](u.cx(), u.cy()) - f.truth[g](u.cx(), u.cy())) < 0.5;
    }
    return close;
  };
  int big = 0;
  for (const Segment& u : f.groups.groups) big += u.area >= 200;
  ASSERT_GT(big, 5);

  const std::vector<bool> unreliable(n, false), reliable(n, true);
  std::vector<Plane> with = start, without = start, trusted = start, trusted_without = start;
  SelectPlanes(lv, rv, table, f.groups, graph, unreliable, o, &with, nullptr, 1, nullptr, &fits);
  SelectPlanes(lv, rv, table, f.groups, graph, unreliable, o, &without, nullptr, 1, nullptr, nullptr);
  SelectPlanes(lv, rv, table, f.groups, graph, reliable, o, &trusted, nullptr, 1, nullptr, &fits);
  SelectPlanes(lv, rv, table, f.groups, graph, reliable, o, &trusted_without, nullptr, 1, nullptr, nullptr);
  EXPECT_GT(close_units(with), big * 8 / 10) << close_units(with) << " of " << big;
  // (A neighbour's wrong plane can pass close to a unit's truth at its centre by chance: a few.)
  EXPECT_LT(close_units(without), big / 4) << close_units(without) << " of " << big;
  ExpectSamePlanes(trusted, trusted_without, "reliable units do not read their own fits");
  PlaneSelectorOptions off = o;
  off.own_fits = false;
  std::vector<Plane> ignored = start;
  SelectPlanes(lv, rv, table, f.groups, graph, unreliable, off, &ignored, nullptr, 1, nullptr, &fits);
  ExpectSamePlanes(ignored, without, "own_fits = false");

  // Wavefronts with the local search on, against the plain sweep.
  PlaneSelectorOptions full;
  full.passes = 3;
  full.wavefronts = false;
  std::vector<Plane> ref = start;
  SelectPlanes(lv, rv, table, f.groups, graph, unreliable, full, &ref, nullptr, 1, nullptr, &fits);
  full.wavefronts = true;
  for (int threads : {1, 2, 3}) {
    std::vector<Plane> got = start;
    SelectPlanes(lv, rv, table, f.groups, graph, unreliable, full, &got, nullptr, threads, nullptr, &fits);
    ExpectSamePlanes(got, ref, "own fits, threads " + std::to_string(threads));
  }

  std::vector<Plane> short_fits(n - 1), odd = fits;
  odd[n / 2].valid = true;
  odd[n / 2].c = std::nan("");
  std::vector<Plane> planes = start;
  EXPECT_THROW(SelectPlanes(lv, rv, table, f.groups, graph, unreliable, o, &planes, nullptr, 1, nullptr, &short_fits),
               InvalidArgument);
  EXPECT_THROW(SelectPlanes(lv, rv, table, f.groups, graph, unreliable, o, &planes, nullptr, 1, nullptr, &odd),
               InvalidArgument);
}

}  // namespace
}  // namespace segstereo
