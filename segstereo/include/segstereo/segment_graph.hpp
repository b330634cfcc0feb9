// The adjacency graph of one view's segments (Boost.Graph) and the fill
// stage: segments without a reliable plane take one from reliable segments
// reached over colour-weighted edges (multi-source shortest paths).
#pragma once

#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include <boost/graph/compressed_sparse_row_graph.hpp>

#include "segstereo/plane_fit.hpp"
#include "segstereo/segment.hpp"

namespace segstereo {

struct SegmentGraphOptions {
  // Edge weight = step_cost + colour_weight * mean |colour difference| per
  // channel (8-bit units). Both >= 0, not both 0.
  double step_cost = 2.0;
  double colour_weight = 1.0;
  // Units of the input per 8-bit level (1 for uint8, 257 for full-range uint16). > 0.
  double intensity_scale = 1.0;
  // Segments whose path cost to every reliable segment exceeds this stay
  // without a plane (+inf in the output). > 0; +inf fills everything reachable.
  double max_fill_cost = std::numeric_limits<double>::infinity();
  // Added per pixel of a source's disparity (its plane at its centroid) to
  // every path from it: > 0 prefers the farther surface, which is what an
  // unmatched segment next to a depth edge usually is (an occluded strip). >= 0.
  double background_bias = 0.0;

  void Check() const;
};

// Undirected adjacency graph: vertex i is segment id i, edge weights from
// colour similarity. Built from Segment::earlier_neighbours (each adjacency is
// reported once, by the later-closing segment) and symmetric by construction:
// a Boost compressed-sparse-row graph holding both directions of every
// adjacency (compact, and out-edges come sorted by neighbour id).
class SegmentGraph {
 public:
  struct EdgeProperties {
    double weight = 0;
  };
  using Graph = boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, EdgeProperties>;

  SegmentGraph(const std::vector<Segment>& segments, const SegmentGraphOptions& options);

  int vertex_count() const { return static_cast<int>(boost::num_vertices(graph_)); }
  int edge_count() const { return static_cast<int>(boost::num_edges(graph_) / 2); }  // undirected adjacencies
  // Sorted neighbour ids of segment v.
  std::vector<std::int32_t> Neighbours(std::int32_t v) const;
  // Calls f(neighbour id, edge weight) for each neighbour of v, in id order.
  template <class F>
  void ForEachNeighbour(std::int32_t v, F&& f) const {
    auto [e, end] = boost::out_edges(static_cast<std::size_t>(v), graph_);
    for (; e != end; ++e) f(static_cast<std::int32_t>(boost::target(*e, graph_)), graph_[*e].weight);
  }
  // Weight of edge (u, v); +inf when not adjacent.
  double Weight(std::int32_t u, std::int32_t v) const;
  const Graph& graph() const { return graph_; }

 private:
  Graph graph_;
};

struct FillResult {
  std::vector<Plane> planes;         // per segment; valid=false where nothing could fill
  std::vector<std::int32_t> source;  // reliable segment the plane came from (itself if reliable), -1 if none
  std::vector<double> cost;          // path cost (without the bias) to the source, 0 if reliable, +inf if none
};

// Multi-source Dijkstra from all reliable segments (reliable[i] and
// planes[i].valid), each seeded with its background bias; reliable segments
// keep their own plane. Ties are broken deterministically (lower source id).
FillResult FillPlanes(const SegmentGraph& graph, const std::vector<Segment>& segments,
                      const std::vector<Plane>& planes, const std::vector<bool>& reliable,
                      const SegmentGraphOptions& options);

// Oracle: the same fill by plain O(V^2) Dijkstra over an adjacency matrix
// built directly from the segments (small inputs only).
FillResult FillPlanesReference(const std::vector<Segment>& segments, const std::vector<Plane>& planes,
                               const std::vector<bool>& reliable, const SegmentGraphOptions& options);

}  // namespace segstereo
