// The segmenter rules written for clarity over a whole image: the test
// oracle. Nothing here replays the streaming logic: runs are found row by
// row, linked with a plain union-find over all runs, and everything else
// (emission order, ids, descriptors, edge samples, adjacency) is derived from
// the final partition.
#include "segstereo/segmenter_reference.hpp"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <utility>

#include "segment_edges.hpp"

namespace segstereo {

namespace {

int Sample(const ImageView& image, int x, int y, int c) {
  if (image.type == PixelType::kU8) return image.row<std::uint8_t>(y)[x * image.channels + c];
  return image.row<std::uint16_t>(y)[x * image.channels + c];
}

struct Run {
  int y = 0, x0 = 0, x1 = 0;  // pixels x0 .. x1-1 of row y
  std::int64_t sum[kMaxChannels] = {};
  std::int64_t sum_sq[kMaxChannels] = {};
  std::int64_t n() const { return x1 - x0; }
};

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int Find(int x) {
    while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)];
    return x;
  }
  void Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
};

}  // namespace

Image<std::uint16_t> FilterImageReference(const ImageView& image, bool colour, int smoothing) {
  CheckInputImage(image, "FilterImageReference: image");
  if (smoothing < 0 || smoothing > 2)
    throw InvalidArgument("FilterImageReference: smoothing must be 0, 1 or 2, got " + std::to_string(smoothing));
  const int w = image.width, h = image.height;
  const int out_c = (colour && image.channels >= 3) ? 3 : 1;
  Image<std::uint16_t> reduced(w, h, out_c);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (image.channels == 1) {
        reduced.at(x, y) = static_cast<std::uint16_t>(Sample(image, x, y, 0));
      } else if (out_c == 1) {
        const int grey = (Sample(image, x, y, 0) + 2 * Sample(image, x, y, 1) + Sample(image, x, y, 2) + 2) >> 2;
        reduced.at(x, y) = static_cast<std::uint16_t>(grey);
      } else {
        for (int c = 0; c < 3; ++c) reduced.at(x, y, c) = static_cast<std::uint16_t>(Sample(image, x, y, c));
      }
    }
  if (smoothing == 0) return reduced;
  const int r = smoothing;
  const std::int64_t w3[3] = {1, 2, 1};
  const std::int64_t w5[5] = {1, 4, 6, 4, 1};
  const std::int64_t* wt = r == 1 ? w3 : w5;
  const int shift = 4 * r;  // sum of the 2-D weights is 2^(4r)
  Image<std::uint16_t> out(w, h, out_c);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < out_c; ++c) {
        std::int64_t acc = 0;
        for (int i = -r; i <= r; ++i)
          for (int j = -r; j <= r; ++j)
            acc += wt[i + r] * wt[j + r] * reduced.at(std::clamp(x + j, 0, w - 1), std::clamp(y + i, 0, h - 1), c);
        out.at(x, y, c) = static_cast<std::uint16_t>((acc + (std::int64_t{1} << (shift - 1))) >> shift);
      }
  return out;
}

Segmentation SegmentImageReference(const ImageView& image, const SegmenterOptions& options) {
  options.Check();
  CheckInputImage(image, "SegmentImageReference: image");
  if (image.type == PixelType::kU8 && options.input_max > 255)
    throw InvalidArgument("SegmenterOptions.input_max must be at most 255 for uint8 input");
  const Image<std::uint16_t> work = FilterImageReference(image, options.colour, options.smoothing);
  const int w = work.width(), h = work.height(), nc = work.channels();
  const std::int64_t input_max = options.input_max ? options.input_max : (image.type == PixelType::kU8 ? 255 : 65535);
  const auto scale = [&](int t) { return (t * input_max + 127) / 255; };
  const std::int64_t t_run = scale(options.run_threshold);
  const std::int64_t t_step = scale(options.step_threshold);
  const std::int64_t t_link = scale(options.link_threshold);

  // 1. Runs, row by row: x continues the run iff every channel is within
  //    T_run of the run mean (|p n - S| <= T_run n) and within T_step of x-1.
  std::vector<Run> runs;
  std::vector<std::size_t> row_begin(static_cast<std::size_t>(h) + 1);
  for (int y = 0; y < h; ++y) {
    row_begin[static_cast<std::size_t>(y)] = runs.size();
    Run run;
    run.y = y;
    for (int x = 0; x < w; ++x) {
      bool continues = x > 0;
      for (int c = 0; c < nc && continues; ++c) {
        const std::int64_t p = work.at(x, y, c);
        const std::int64_t q = work.at(x - 1, y, c);
        if (std::llabs(p * run.n() - run.sum[c]) > t_run * run.n()) continues = false;
        if (std::llabs(p - q) > t_step) continues = false;
      }
      if (!continues) {
        if (x > 0) runs.push_back(run);
        run = Run();
        run.y = y;
        run.x0 = x;
        run.x1 = x;
      }
      run.x1 = x + 1;
      for (int c = 0; c < nc; ++c) {
        const std::int64_t p = work.at(x, y, c);
        run.sum[c] += p;
        if (options.second_moments) run.sum_sq[c] += p * p;
      }
    }
    runs.push_back(run);
  }
  row_begin[static_cast<std::size_t>(h)] = runs.size();

  // 1b. Transition pixels: a run of one pixel, not at the row ends, whose
  //     value is between its neighbours' in every channel joins the run of
  //     the closer neighbour (L1 over channels, ties left). Decided on the
  //     runs of step 1; runs tied together form one run.
  if (options.absorb_transitions) {
    std::vector<Run> joined;
    std::vector<std::size_t> begin(static_cast<std::size_t>(h) + 1);
    for (int y = 0; y < h; ++y) {
      const std::size_t a = row_begin[static_cast<std::size_t>(y)], b = row_begin[static_cast<std::size_t>(y) + 1];
      const std::size_t m = b - a;
      std::vector<bool> join_next(m, false);  // run k joins run k+1
      for (std::size_t k = 1; k + 1 < m; ++k) {
        const Run& r = runs[a + k];
        if (r.n() != 1) continue;
        const int x = r.x0;
        bool between = true;
        std::int64_t dl = 0, dr = 0;
        for (int c = 0; c < nc; ++c) {
          const std::int64_t v = work.at(x, y, c), l = work.at(x - 1, y, c), rr = work.at(x + 1, y, c);
          if (v < std::min(l, rr) || v > std::max(l, rr)) between = false;
          dl += std::llabs(v - l);
          dr += std::llabs(v - rr);
        }
        if (!between) continue;
        if (dl <= dr) join_next[k - 1] = true;
        else join_next[k] = true;
      }
      begin[static_cast<std::size_t>(y)] = joined.size();
      for (std::size_t k = 0; k < m; ++k) {
        const Run& r = runs[a + k];
        if (k > 0 && join_next[k - 1]) {
          Run& last = joined.back();
          last.x1 = r.x1;
          for (int c = 0; c < nc; ++c) {
            last.sum[c] += r.sum[c];
            last.sum_sq[c] += r.sum_sq[c];
          }
        } else {
          joined.push_back(r);
        }
      }
    }
    begin[static_cast<std::size_t>(h)] = joined.size();
    runs.swap(joined);
    row_begin.swap(begin);
  }

  // 2. Links between overlapping runs of consecutive rows with close means.
  const int ext = options.connectivity == 8 ? 1 : 0;
  const auto overlap = [ext](const Run& r, const Run& q) {
    return std::max(r.x0 - ext, q.x0) < std::min(r.x1 + ext, q.x1);
  };
  UnionFind uf(runs.size());
  for (int y = 1; y < h; ++y)
    for (std::size_t i = row_begin[static_cast<std::size_t>(y)]; i < row_begin[static_cast<std::size_t>(y) + 1]; ++i)
      for (std::size_t k = row_begin[static_cast<std::size_t>(y) - 1]; k < row_begin[static_cast<std::size_t>(y)]; ++k) {
        const Run& r = runs[i];
        const Run& q = runs[k];
        if (!overlap(r, q)) continue;
        bool link = true;
        for (int c = 0; c < nc; ++c)
          if (std::llabs(r.sum[c] * q.n() - q.sum[c] * r.n()) > t_link * r.n() * q.n()) link = false;
        if (link) uf.Union(static_cast<int>(i), static_cast<int>(k));
      }

  // 3. Segments = components. Emission order: by last row, then by the x of
  //    the leftmost run in that last row.
  std::map<int, std::vector<std::size_t>> members;  // root -> runs, in raster order
  for (std::size_t i = 0; i < runs.size(); ++i) members[uf.Find(static_cast<int>(i))].push_back(i);
  struct Key {
    int y1, x;
    int root;
  };
  std::vector<Key> order;
  for (const auto& [root, list] : members) {
    int y1 = -1, x = 0;
    for (const std::size_t i : list)
      if (runs[i].y > y1 || (runs[i].y == y1 && runs[i].x0 < x)) {
        y1 = runs[i].y;
        x = runs[i].x0;
      }
    order.push_back({y1, x, root});
  }
  std::sort(order.begin(), order.end(), [](const Key& a, const Key& b) { return a.y1 != b.y1 ? a.y1 < b.y1 : a.x < b.x; });
  std::map<int, int> id_of_root;
  for (std::size_t id = 0; id < order.size(); ++id) id_of_root[order[id].root] = static_cast<int>(id);

  Segmentation out;
  out.width = w;
  out.height = h;
  out.channels = nc;
  out.labels = LabelImage(w, h, 1, -1);
  std::vector<int> run_id(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    run_id[i] = id_of_root[uf.Find(static_cast<int>(i))];
    for (int x = runs[i].x0; x < runs[i].x1; ++x) out.labels.at(x, runs[i].y) = run_id[i];
  }

  // The run of row y that covers pixel x.
  const auto run_at = [&](int x, int y) -> const Run& {
    for (std::size_t i = row_begin[static_cast<std::size_t>(y)]; i < row_begin[static_cast<std::size_t>(y) + 1]; ++i)
      if (runs[i].x0 <= x && x < runs[i].x1) return runs[i];
    throw InvalidArgument("SegmentImageReference: no run covers a pixel (bug)");
  };
  const auto grey_at = [&](int x, int y) -> std::int64_t {
    return nc == 1 ? work.at(x, y) : work.at(x, y, 0) + 2 * work.at(x, y, 1) + work.at(x, y, 2);
  };
  const auto grey_sum = [&](const Run& r) -> std::int64_t {
    return nc == 1 ? r.sum[0] : r.sum[0] + 2 * r.sum[1] + r.sum[2];
  };
  const auto boundary = [&](int x, int y) {  // between pixels x-1 and x of row y
    const Run& a = run_at(x - 1, y);
    const Run& b = run_at(x, y);
    return detail::SubPixelEdge(x, grey_at(x - 1, y), grey_at(x, y), grey_sum(a), a.n(), grey_sum(b), b.n());
  };

  // 4. Descriptors from each segment's runs.
  out.segments.resize(order.size());
  for (std::size_t id = 0; id < order.size(); ++id) {
    Segment& s = out.segments[id];
    const std::vector<std::size_t>& list = members[order[id].root];
    s.id = static_cast<std::int32_t>(id);
    s.channels = nc;
    s.y0 = runs[list.front()].y;
    s.y1 = order[id].y1;
    s.x_min = w;
    s.x_max = -1;
    for (const std::size_t i : list) {
      const Run& r = runs[i];
      s.x_min = std::min(s.x_min, r.x0);
      s.x_max = std::max(s.x_max, r.x1 - 1);
      s.area += r.n();
      for (int c = 0; c < nc; ++c) {
        s.sum[static_cast<std::size_t>(c)] += r.sum[c];
        s.sum_sq[static_cast<std::size_t>(c)] += r.sum_sq[c];
      }
      for (int x = r.x0; x < r.x1; ++x) {
        s.sum_x += x;
        s.sum_y += r.y;
      }
      ++s.run_count;
      if (options.keep_spans) s.spans.push_back(Span{r.y, r.x0, r.x1});
    }
    s.small = s.area < options.min_segment_area;
    // Edge samples: rows y % s == 0 in [y0, y1], s the smallest power of two
    // giving at most 2K such rows; none (stride 0) for K = 0.
    if (options.edge_samples == 0) {
      s.sample_stride = 0;
      continue;
    }
    int stride = 1;
    const auto count = [&](int st) {
      int c = 0;
      for (int y = s.y0; y <= s.y1; ++y) c += (y % st == 0);
      return c;
    };
    while (count(stride) > 2 * options.edge_samples) stride *= 2;
    s.sample_stride = stride;
    for (int y = s.y0; y <= s.y1; ++y) {
      if (y % stride != 0) continue;
      EdgeSample e;
      e.y = y;
      e.x_left = w;
      e.x_right = -1;
      for (const std::size_t i : list)
        if (runs[i].y == y) {
          e.x_left = std::min(e.x_left, runs[i].x0);
          e.x_right = std::max(e.x_right, runs[i].x1 - 1);
        }
      e.left = e.x_left == 0 ? -0.5f : boundary(e.x_left, y);
      e.right = e.x_right == w - 1 ? static_cast<float>(w) - 0.5f : boundary(e.x_right + 1, y);
      s.edges.push_back(e);
    }
  }

  // 5. Adjacency from the label image: pixels that touch (horizontally in a
  //    row; vertically, or diagonally under 8-connectivity, between rows) with
  //    different labels. Each pair is reported by the later id.
  std::set<std::pair<int, int>> pairs;  // (later, earlier)
  const auto touch = [&](int a, int b) {
    if (a != b) pairs.insert({std::max(a, b), std::min(a, b)});
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int a = out.labels.at(x, y);
      if (x > 0) touch(a, out.labels.at(x - 1, y));
      if (y > 0)
        for (int dx = -ext; dx <= ext; ++dx)
          if (x + dx >= 0 && x + dx < w) touch(a, out.labels.at(x + dx, y - 1));
    }
  if (options.neighbours)
    for (const auto& [later, earlier] : pairs)
      out.segments[static_cast<std::size_t>(later)].earlier_neighbours.push_back(earlier);  // set order: sorted
  return out;
}

}  // namespace segstereo
