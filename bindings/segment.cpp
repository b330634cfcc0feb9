// Python bindings of the segmenter (segment.hpp, segmenter.hpp): options,
// whole-image segmentation and the streaming LineSegmenter. Segments cross
// into Python as a table of numpy arrays (one entry per segment, variable
// length lists as CSR offsets + values); python/segstereo/segmentation.py
// wraps it.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "numpy_convert.hpp"
#include "segstereo/segmenter.hpp"

namespace py = pybind11;

namespace segstereo::py_bind {

namespace {

template <class T>
py::array_t<T> Vector1D(std::vector<T>&& v) {
  const py::ssize_t n = static_cast<py::ssize_t>(v.size());
  auto* owned = new std::vector<T>(std::move(v));
  py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>({n}, {static_cast<py::ssize_t>(sizeof(T))}, owned->data(), owner);
}

template <class T>
py::array_t<T> Vector2D(std::vector<T>&& v, py::ssize_t rows, py::ssize_t cols) {
  auto* owned = new std::vector<T>(std::move(v));
  py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>({rows, cols}, {static_cast<py::ssize_t>(sizeof(T)) * cols, static_cast<py::ssize_t>(sizeof(T))},
                        owned->data(), owner);
}

// The descriptor table: one numpy array per field.
py::dict SegmentTable(std::vector<Segment>&& segs, int channels, bool with_spans) {
  const std::size_t n = segs.size();
  const py::ssize_t c = channels;
  std::vector<std::int32_t> id(n), y0(n), y1(n), x_min(n), x_max(n), run_count(n), stride(n);
  std::vector<std::int64_t> area(n), sum_x(n), sum_y(n), sum(n * static_cast<std::size_t>(c)),
      sum_sq(n * static_cast<std::size_t>(c));
  std::vector<std::uint8_t> small(n);
  std::vector<std::int64_t> edge_off(n + 1, 0), nb_off(n + 1, 0), span_off(n + 1, 0);
  std::vector<std::int32_t> ey, exl, exr, nb, sy, sx0, sx1;
  std::vector<float> el, er;
  for (std::size_t i = 0; i < n; ++i) {
    const Segment& s = segs[i];
    id[i] = s.id;
    y0[i] = s.y0;
    y1[i] = s.y1;
    x_min[i] = s.x_min;
    x_max[i] = s.x_max;
    run_count[i] = s.run_count;
    stride[i] = s.sample_stride;
    area[i] = s.area;
    sum_x[i] = s.sum_x;
    sum_y[i] = s.sum_y;
    small[i] = s.small ? 1 : 0;
    for (py::ssize_t k = 0; k < c; ++k) {
      sum[i * static_cast<std::size_t>(c) + static_cast<std::size_t>(k)] = s.sum[static_cast<std::size_t>(k)];
      sum_sq[i * static_cast<std::size_t>(c) + static_cast<std::size_t>(k)] = s.sum_sq[static_cast<std::size_t>(k)];
    }
    for (const EdgeSample& e : s.edges) {
      ey.push_back(e.y);
      exl.push_back(e.x_left);
      exr.push_back(e.x_right);
      el.push_back(e.left);
      er.push_back(e.right);
    }
    edge_off[i + 1] = static_cast<std::int64_t>(ey.size());
    nb.insert(nb.end(), s.earlier_neighbours.begin(), s.earlier_neighbours.end());
    nb_off[i + 1] = static_cast<std::int64_t>(nb.size());
    if (with_spans)
      for (const Span& sp : s.spans) {
        sy.push_back(sp.y);
        sx0.push_back(sp.x0);
        sx1.push_back(sp.x1);
      }
    span_off[i + 1] = static_cast<std::int64_t>(sy.size());
  }
  segs.clear();
  py::dict t;
  t["id"] = Vector1D(std::move(id));
  t["y0"] = Vector1D(std::move(y0));
  t["y1"] = Vector1D(std::move(y1));
  t["x_min"] = Vector1D(std::move(x_min));
  t["x_max"] = Vector1D(std::move(x_max));
  t["area"] = Vector1D(std::move(area));
  t["sum"] = Vector2D(std::move(sum), static_cast<py::ssize_t>(n), c);
  t["sum_sq"] = Vector2D(std::move(sum_sq), static_cast<py::ssize_t>(n), c);
  t["sum_x"] = Vector1D(std::move(sum_x));
  t["sum_y"] = Vector1D(std::move(sum_y));
  t["run_count"] = Vector1D(std::move(run_count));
  t["small"] = Vector1D(std::move(small)).attr("astype")("bool");
  t["sample_stride"] = Vector1D(std::move(stride));
  t["edge_offsets"] = Vector1D(std::move(edge_off));
  t["edge_y"] = Vector1D(std::move(ey));
  t["edge_x_left"] = Vector1D(std::move(exl));
  t["edge_x_right"] = Vector1D(std::move(exr));
  t["edge_left"] = Vector1D(std::move(el));
  t["edge_right"] = Vector1D(std::move(er));
  t["neighbour_offsets"] = Vector1D(std::move(nb_off));
  t["earlier_neighbours"] = Vector1D(std::move(nb));
  if (with_spans) {
    t["span_offsets"] = Vector1D(std::move(span_off));
    t["span_y"] = Vector1D(std::move(sy));
    t["span_x0"] = Vector1D(std::move(sx0));
    t["span_x1"] = Vector1D(std::move(sx1));
  }
  return t;
}

py::dict StatsDict(const SegmenterStats& s) {
  py::dict d;
  d["rows"] = s.rows;
  d["runs"] = s.runs;
  d["segments"] = s.segments;
  d["merges"] = s.merges;
  d["peak_runs_per_row"] = s.peak_runs_per_row;
  d["peak_live_segments"] = s.peak_live_segments;
  d["label_table_size"] = s.label_table_size;
  d["peak_adjacency_entries"] = s.peak_adjacency_entries;
  d["state_bytes"] = s.state_bytes;
  return d;
}

PixelType DtypeName(const std::string& name) {
  if (name == "uint8") return PixelType::kU8;
  if (name == "uint16") return PixelType::kU16;
  throw TypeMismatch("LineSegmenter: dtype '" + name + "' is not supported; allowed: 'uint8' or 'uint16'");
}

}  // namespace

void BindSegment(py::module_& m) {
  OptionsClass<SegmenterOptions>(m, "SegmenterOptions",
                                 "Options of the line-wise segmenter (see segmenter.hpp and docs/SEGMENTER.md).")
      .def(py::init<>())
      .field("colour", &SegmenterOptions::colour)
      .field("smoothing", &SegmenterOptions::smoothing)
      .field("run_threshold", &SegmenterOptions::run_threshold)
      .field("step_threshold", &SegmenterOptions::step_threshold)
      .field("link_threshold", &SegmenterOptions::link_threshold)
      .field("absorb_transitions", &SegmenterOptions::absorb_transitions)
      .field("connectivity", &SegmenterOptions::connectivity)
      .field("edge_samples", &SegmenterOptions::edge_samples)
      .field("min_segment_area", &SegmenterOptions::min_segment_area)
      .field("neighbours", &SegmenterOptions::neighbours)
      .field("keep_spans", &SegmenterOptions::keep_spans)
      .field("second_moments", &SegmenterOptions::second_moments)
      .field("input_max", &SegmenterOptions::input_max)
      .def("check", &SegmenterOptions::Check, "Raises ValueError naming the first field out of range.")
      .def_property_readonly_static("fields", [](py::object) {
        return std::vector<std::string>{"colour",         "smoothing",          "run_threshold",
                                        "step_threshold", "link_threshold",     "absorb_transitions",
                                        "connectivity",   "edge_samples",       "min_segment_area",
                                        "neighbours",     "keep_spans",         "second_moments",
                                        "input_max"};
      });

  m.def(
      "segment_image",
      [](const py::object& image, const SegmenterOptions& options, bool with_labels) {
        ArrayImage in = ToInputImage(image, "image");
        Segmentation seg;
        {
          py::gil_scoped_release release;
          seg = SegmentImage(in.view, options, with_labels);
        }
        py::dict out;
        out["width"] = seg.width;
        out["height"] = seg.height;
        out["channels"] = seg.channels;
        out["stats"] = StatsDict(seg.stats);
        if (with_labels) out["labels"] = ToNumpy(std::move(seg.labels));
        out["table"] = SegmentTable(std::move(seg.segments), seg.channels, options.keep_spans);
        return out;
      },
      py::arg("image"), py::arg("options"), py::arg("with_labels") = true,
      "Segments a (H, W) or (H, W, C) uint8/uint16 array; returns {'table', 'labels', 'stats', ...}.");

  py::class_<LineSegmenter>(m, "LineSegmenter",
                            "Streaming segmenter: push rows one at a time; segments are emitted as they close.")
      .def(py::init([](int width, int channels, const std::string& dtype, const SegmenterOptions& options,
                       int height) { return LineSegmenter(width, channels, DtypeName(dtype), options, height); }),
           py::arg("width"), py::arg("channels"), py::arg("dtype"), py::arg("options"), py::arg("height") = 0)
      .def(
          "push_rows",
          [](LineSegmenter& self, const py::object& rows) {
            // (N, W) or (N, W, C); a 1-D array is one grey row.
            py::object arr = rows;
            if (py::isinstance<py::array>(rows) && py::reinterpret_borrow<py::array>(rows).ndim() == 1)
              arr = rows.attr("reshape")(1, -1);
            // Float rows become uint16 (ToInputImage): say so rather than
            // report uint16 rows to a segmenter made for uint8.
            if (py::isinstance<py::array>(arr) && py::reinterpret_borrow<py::array>(arr).dtype().kind() == 'f' &&
                self.type() != PixelType::kU16)
              throw TypeMismatch(std::string("rows: float rows are used as uint16 (round(v * 65535)); the segmenter "
                                             "was made for ") +
                                 PixelTypeName(self.type()) + ": make it with dtype uint16");
            ArrayImage in = ToInputImage(arr, "rows");
            py::gil_scoped_release release;
            self.PushRows(in.view);
          },
          py::arg("rows"), "Pushes rows: an (N, W) or (N, W, C) array (a 1-D array is one grey row).")
      .def(
          "finish", [](LineSegmenter& self) {
            py::gil_scoped_release release;
            self.Finish();
          },
          "Ends the frame: segments the delayed rows and closes every live segment.")
      .def("reset", &LineSegmenter::Reset, "Forgets the frame; ready for the next.")
      .def(
          "take",
          [](LineSegmenter& self) {
            return SegmentTable(self.TakeSegments(), self.segment_channels(), self.options().keep_spans);
          },
          "Emitted segments not taken yet, as a table of numpy arrays.")
      .def_property_readonly("width", &LineSegmenter::width)
      .def_property_readonly("channels", &LineSegmenter::channels)
      .def_property_readonly("segment_channels", &LineSegmenter::segment_channels)
      .def_property_readonly("rows_pushed", &LineSegmenter::rows_pushed)
      .def_property_readonly("delay", &LineSegmenter::delay)
      .def_property_readonly("finished", &LineSegmenter::finished)
      .def_property_readonly("stats", [](const LineSegmenter& self) { return StatsDict(self.stats()); });
}

}  // namespace segstereo::py_bind
