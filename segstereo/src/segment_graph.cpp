#include "segstereo/segment_graph.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <string>
#include <tuple>

#include "segstereo/errors.hpp"

namespace segstereo {

void SegmentGraphOptions::Check() const {
  if (!(step_cost >= 0)) throw InvalidArgument("SegmentGraphOptions.step_cost must be >= 0");
  if (!(colour_weight >= 0)) throw InvalidArgument("SegmentGraphOptions.colour_weight must be >= 0");
  if (step_cost == 0 && colour_weight == 0)
    throw InvalidArgument("SegmentGraphOptions: step_cost and colour_weight cannot both be 0");
  if (!(intensity_scale > 0)) throw InvalidArgument("SegmentGraphOptions.intensity_scale must be > 0");
  if (!(max_fill_cost > 0)) throw InvalidArgument("SegmentGraphOptions.max_fill_cost must be > 0");
  if (!(background_bias >= 0)) throw InvalidArgument("SegmentGraphOptions.background_bias must be >= 0");
}

namespace {

double EdgeWeight(const Segment& a, const Segment& b, const SegmentGraphOptions& o) {
  const int channels = std::min(a.channels, b.channels);
  double diff = 0;
  for (int c = 0; c < channels; ++c) diff += std::abs(a.mean(c) - b.mean(c));
  return o.step_cost + o.colour_weight * diff / (channels * o.intensity_scale);
}

void CheckSegments(const std::vector<Segment>& segments) {
  const auto n = static_cast<std::int32_t>(segments.size());
  for (std::int32_t i = 0; i < n; ++i) {
    if (segments[static_cast<std::size_t>(i)].id != i)
      throw InvalidArgument("SegmentGraph: segments must be indexed by id (segment " + std::to_string(i) +
                            " has id " + std::to_string(segments[static_cast<std::size_t>(i)].id) + ")");
    for (std::int32_t nb : segments[static_cast<std::size_t>(i)].earlier_neighbours)
      if (nb < 0 || nb >= i)
        throw InvalidArgument("SegmentGraph: segment " + std::to_string(i) + " lists neighbour " +
                              std::to_string(nb) + ", which did not close before it");
  }
}

// Seed of a source in the multi-source search: the background preference,
// constant per source (its plane at its own centroid), so the search stays a
// plain shortest-path problem with initial potentials.
double SourceSeed(const Plane& p, const Segment& s, const SegmentGraphOptions& o) {
  return o.background_bias > 0 ? o.background_bias * std::max(0.0, p(s.cx(), s.cy())) : 0.0;
}

void CheckFillInputs(const std::vector<Segment>& segments, const std::vector<Plane>& planes,
                     const std::vector<bool>& reliable) {
  if (planes.size() != segments.size() || reliable.size() != segments.size())
    throw InvalidArgument("FillPlanes: planes (" + std::to_string(planes.size()) + ") and reliable (" +
                          std::to_string(reliable.size()) + ") must have one entry per segment (" +
                          std::to_string(segments.size()) + ")");
}

}  // namespace

namespace {

SegmentGraph::Graph BuildGraph(const std::vector<Segment>& segments, const SegmentGraphOptions& options) {
  options.Check();
  CheckSegments(segments);
  // Both directions of every adjacency, sorted by (source, target), duplicates dropped.
  struct Arc {
    std::size_t u, v;
    double w;
  };
  std::vector<Arc> arcs;
  for (const Segment& s : segments)
    for (std::int32_t nb : s.earlier_neighbours) {
      const double w = EdgeWeight(s, segments[static_cast<std::size_t>(nb)], options);
      arcs.push_back({static_cast<std::size_t>(s.id), static_cast<std::size_t>(nb), w});
      arcs.push_back({static_cast<std::size_t>(nb), static_cast<std::size_t>(s.id), w});
    }
  std::sort(arcs.begin(), arcs.end(), [](const Arc& a, const Arc& b) { return a.u != b.u ? a.u < b.u : a.v < b.v; });
  arcs.erase(std::unique(arcs.begin(), arcs.end(), [](const Arc& a, const Arc& b) { return a.u == b.u && a.v == b.v; }),
             arcs.end());
  std::vector<std::pair<std::size_t, std::size_t>> ends;
  std::vector<SegmentGraph::EdgeProperties> props;
  ends.reserve(arcs.size());
  props.reserve(arcs.size());
  for (const Arc& a : arcs) {
    ends.emplace_back(a.u, a.v);
    props.push_back({a.w});
  }
  return SegmentGraph::Graph(boost::edges_are_sorted, ends.begin(), ends.end(), props.begin(), segments.size());
}

}  // namespace

SegmentGraph::SegmentGraph(const std::vector<Segment>& segments, const SegmentGraphOptions& options)
    : graph_(BuildGraph(segments, options)) {}

std::vector<std::int32_t> SegmentGraph::Neighbours(std::int32_t v) const {
  std::vector<std::int32_t> out;
  ForEachNeighbour(v, [&](std::int32_t u, double) { out.push_back(u); });
  return out;
}

double SegmentGraph::Weight(std::int32_t u, std::int32_t v) const {
  double w = std::numeric_limits<double>::infinity();
  ForEachNeighbour(u, [&](std::int32_t t, double wt) {
    if (t == v) w = wt;
  });
  return w;
}

// Dijkstra with (key, source id) labels so that equal-key ties resolve to the
// lower source id whatever the visiting order; key = source seed + path cost.
// Boost's dijkstra_shortest_paths compares plain distances only, so the queue
// is written out here over Boost's adjacency structure.
FillResult FillPlanes(const SegmentGraph& graph, const std::vector<Segment>& segments,
                      const std::vector<Plane>& planes, const std::vector<bool>& reliable,
                      const SegmentGraphOptions& options) {
  options.Check();
  CheckFillInputs(segments, planes, reliable);
  if (graph.vertex_count() != static_cast<int>(segments.size()))
    throw InvalidArgument("FillPlanes: the graph has " + std::to_string(graph.vertex_count()) +
                          " vertices for " + std::to_string(segments.size()) + " segments");
  const std::size_t n = segments.size();
  const double inf = std::numeric_limits<double>::infinity();
  FillResult out;
  out.planes.assign(n, Plane{});
  out.source.assign(n, -1);
  out.cost.assign(n, inf);
  std::vector<double> key(n, inf);
  std::vector<bool> fixed(n, false);
  using Item = std::tuple<double, std::int32_t, std::int32_t>;  // key, source, vertex
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (std::size_t i = 0; i < n; ++i)
    if (reliable[i] && planes[i].valid) {
      fixed[i] = true;  // a reliable segment keeps its own plane
      key[i] = SourceSeed(planes[i], segments[i], options);
      out.cost[i] = 0;
      out.source[i] = static_cast<std::int32_t>(i);
      queue.emplace(key[i], static_cast<std::int32_t>(i), static_cast<std::int32_t>(i));
    }
  std::vector<bool> done(n, false);
  while (!queue.empty()) {
    auto [k, src, v] = queue.top();
    queue.pop();
    const std::size_t vi = static_cast<std::size_t>(v);
    if (done[vi] || k != key[vi] || src != out.source[vi]) continue;
    done[vi] = true;
    graph.ForEachNeighbour(v, [&, k = k, src = src](std::int32_t u, double w) {
      const std::size_t ui = static_cast<std::size_t>(u);
      if (done[ui] || fixed[ui]) return;
      const double nk = k + w;
      if (nk < key[ui] || (nk == key[ui] && src < out.source[ui])) {
        key[ui] = nk;
        out.cost[ui] = out.cost[vi] + w;
        out.source[ui] = src;
        queue.emplace(nk, src, u);
      }
    });
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (out.source[i] < 0) continue;
    if (out.cost[i] > options.max_fill_cost) {
      out.source[i] = -1;
      out.cost[i] = inf;
      continue;
    }
    out.planes[i] = planes[static_cast<std::size_t>(out.source[i])];
  }
  return out;
}

FillResult FillPlanesReference(const std::vector<Segment>& segments, const std::vector<Plane>& planes,
                               const std::vector<bool>& reliable, const SegmentGraphOptions& options) {
  options.Check();
  CheckSegments(segments);
  CheckFillInputs(segments, planes, reliable);
  const std::size_t n = segments.size();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::vector<double>> w(n, std::vector<double>(n, inf));
  for (const Segment& s : segments)
    for (std::int32_t nb : s.earlier_neighbours) {
      const double ew = EdgeWeight(s, segments[static_cast<std::size_t>(nb)], options);
      w[static_cast<std::size_t>(s.id)][static_cast<std::size_t>(nb)] = ew;
      w[static_cast<std::size_t>(nb)][static_cast<std::size_t>(s.id)] = ew;
    }
  FillResult out;
  out.planes.assign(n, Plane{});
  out.source.assign(n, -1);
  out.cost.assign(n, inf);
  std::vector<double> key(n, inf);
  std::vector<bool> fixed(n, false);
  for (std::size_t i = 0; i < n; ++i)
    if (reliable[i] && planes[i].valid) {
      fixed[i] = true;
      key[i] = SourceSeed(planes[i], segments[i], options);
      out.cost[i] = 0;
      out.source[i] = static_cast<std::int32_t>(i);
    }
  std::vector<bool> done(n, false);
  for (;;) {
    std::size_t best = n;
    for (std::size_t i = 0; i < n; ++i)
      if (!done[i] && out.source[i] >= 0 &&
          (best == n || key[i] < key[best] || (key[i] == key[best] && out.source[i] < out.source[best])))
        best = i;
    if (best == n) break;
    done[best] = true;
    for (std::size_t u = 0; u < n; ++u) {
      if (done[u] || fixed[u] || w[best][u] == inf) continue;
      const double nk = key[best] + w[best][u];
      if (nk < key[u] || (nk == key[u] && out.source[best] < out.source[u])) {
        key[u] = nk;
        out.cost[u] = out.cost[best] + w[best][u];
        out.source[u] = out.source[best];
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (out.source[i] < 0) continue;
    if (out.cost[i] > options.max_fill_cost) {
      out.source[i] = -1;
      out.cost[i] = inf;
      continue;
    }
    out.planes[i] = planes[static_cast<std::size_t>(out.source[i])];
  }
  return out;
}

}  // namespace segstereo
