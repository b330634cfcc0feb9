// Python bindings of the matcher stages and StereoMatcher (segstereo.match).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "numpy_convert.hpp"
#include "segstereo/refiner.hpp"
#include "segstereo/stereo_matcher.hpp"

namespace segstereo::py_bind {

namespace py = pybind11;

namespace {

py::dict TimingsDict(const MatchTimings& t) {
  py::dict d;
  d["segmentation"] = t.segmentation;
  d["grouping"] = t.grouping;
  d["matching"] = t.matching;
  d["graph"] = t.graph;
  d["selection"] = t.selection;
  d["painting"] = t.painting;
  d["refinement"] = t.refinement;
  d["lr_check"] = t.lr_check;
  d["total"] = t.total;
  return d;
}

py::dict StatsDict(const MatcherStats& s) {
  py::dict d;
  d["left_segments"] = s.left_segments;
  d["right_segments"] = s.right_segments;
  d["left_groups"] = s.left_groups;
  d["matchable"] = s.matchable;
  d["matched"] = s.matched;
  d["reliable"] = s.reliable;
  d["filled"] = s.filled;
  d["unfilled"] = s.unfilled;
  d["pairs_evaluated"] = s.pairs_evaluated;
  d["min_segment_area"] = s.min_segment_area;
  d["refined_pixels"] = s.refined_pixels;
  d["sampled_rows"] = s.sampled_rows;
  d["left_edges"] = s.left_edges;
  d["right_edges"] = s.right_edges;
  d["plane_points"] = s.plane_points;
  d["graph_edges"] = s.graph_edges;
  d["selection_evaluations"] = s.selection_evaluations;
  return d;
}

// The result as the dict segstereo.MatchResult is built from (moves the images out).
py::dict ResultDict(MatchResult& res) {
  py::dict out;
  out["timings"] = TimingsDict(res.timings);
  out["stats"] = StatsDict(res.stats);
  out["disparity"] = ToNumpy(std::move(res.disparity));
  out["confidence"] = res.confidence.empty() ? py::object(py::none()) : py::object(ToNumpy(std::move(res.confidence)));
  {
    const std::size_t n = res.planes.size();
    py::array_t<std::int32_t> group(n), source(n), right(n);
    py::array_t<bool> reliable(n);
    py::array_t<double> plane({static_cast<py::ssize_t>(n), py::ssize_t{3}});
    for (std::size_t i = 0; i < n; ++i) {
      group.mutable_at(i) = res.group[i];
      source.mutable_at(i) = res.plane_source[i];
      reliable.mutable_at(i) = res.reliable[i] != 0;
      right.mutable_at(i) = i < res.matches.size() ? res.matches[i].right : -1;
      const Plane& p = res.planes[i];
      plane.mutable_at(i, 0) = p.valid ? p.a : NAN;
      plane.mutable_at(i, 1) = p.valid ? p.b : NAN;
      plane.mutable_at(i, 2) = p.valid ? p.c : NAN;
    }
    py::dict seg;
    seg["group"] = group;
    seg["reliable"] = reliable;
    seg["plane_source"] = source;
    seg["plane"] = plane;
    seg["right"] = right;
    out["segments"] = seg;
  }
  out["right_labels"] = res.right_labels.empty() ? py::object(py::none()) : py::object(ToNumpy(std::move(res.right_labels)));
  out["labels"] = res.labels.empty() ? py::object(py::none()) : py::object(ToNumpy(std::move(res.labels)));
  return out;
}

}  // namespace

void BindMatch(py::module_& m) {
  py::class_<SegmentMatcherOptions>(m, "SegmentMatcherOptions", "Segment-space correspondence options (segment_matcher.hpp).")
      .def(py::init<>())
      .def_readwrite("candidates", &SegmentMatcherOptions::candidates)
      .def_readwrite("disparity_slack", &SegmentMatcherOptions::disparity_slack)
      .def_readwrite("min_row_overlap", &SegmentMatcherOptions::min_row_overlap)
      .def_readwrite("max_height_ratio", &SegmentMatcherOptions::max_height_ratio)
      .def_readwrite("max_area_ratio", &SegmentMatcherOptions::max_area_ratio)
      .def_readwrite("max_colour_diff", &SegmentMatcherOptions::max_colour_diff)
      .def_readwrite("edge_tolerance", &SegmentMatcherOptions::edge_tolerance)
      .def_readwrite("occlusion_penalty", &SegmentMatcherOptions::occlusion_penalty)
      .def_readwrite("slant_allowance", &SegmentMatcherOptions::slant_allowance)
      .def_readwrite("w_vertical", &SegmentMatcherOptions::w_vertical)
      .def_readwrite("w_colour", &SegmentMatcherOptions::w_colour)
      .def_readwrite("w_area", &SegmentMatcherOptions::w_area)
      .def_readwrite("uniqueness", &SegmentMatcherOptions::uniqueness)
      .def_readwrite("bands", &SegmentMatcherOptions::bands)
      .def("check", &SegmentMatcherOptions::Check);
  py::class_<PlaneFitOptions>(m, "PlaneFitOptions", "Robust plane fit options (plane_fit.hpp).")
      .def(py::init<>())
      .def_readwrite("inlier_threshold", &PlaneFitOptions::inlier_threshold)
      .def_readwrite("iterations", &PlaneFitOptions::iterations)
      .def_readwrite("min_points_slanted", &PlaneFitOptions::min_points_slanted)
      .def_readwrite("min_extent_x", &PlaneFitOptions::min_extent_x)
      .def_readwrite("min_extent_y", &PlaneFitOptions::min_extent_y)
      .def_readwrite("max_slope", &PlaneFitOptions::max_slope)
      .def("check", &PlaneFitOptions::Check);
  py::class_<SegmentGraphOptions>(m, "SegmentGraphOptions", "Segment graph fill options (segment_graph.hpp).")
      .def(py::init<>())
      .def_readwrite("step_cost", &SegmentGraphOptions::step_cost)
      .def_readwrite("colour_weight", &SegmentGraphOptions::colour_weight)
      .def_readwrite("max_fill_cost", &SegmentGraphOptions::max_fill_cost)
      .def_readwrite("background_bias", &SegmentGraphOptions::background_bias)
      .def("check", &SegmentGraphOptions::Check);
  py::class_<PlaneSelectorOptions>(m, "PlaneSelectorOptions", "Plane selection on the segment graph (plane_selector.hpp).")
      .def(py::init<>())
      .def_readwrite("select_samples", &PlaneSelectorOptions::samples)
      .def_readwrite("sample_area", &PlaneSelectorOptions::sample_area)
      .def_readwrite("max_samples", &PlaneSelectorOptions::max_samples)
      .def_readwrite("select_passes", &PlaneSelectorOptions::passes)
      .def_readwrite("select_pattern", &PlaneSelectorOptions::pattern)
      .def_readwrite("keep_ratio", &PlaneSelectorOptions::keep_ratio)
      .def_readwrite("outside_cost", &PlaneSelectorOptions::outside_cost)
      .def_readwrite("refine_area", &PlaneSelectorOptions::refine_area)
      .def_readwrite("refine_step", &PlaneSelectorOptions::refine_step)
      .def_readwrite("refine_min_step", &PlaneSelectorOptions::refine_min_step)
      .def_readwrite("refine_margin", &PlaneSelectorOptions::refine_margin)
      .def_readwrite("wavefronts", &PlaneSelectorOptions::wavefronts)
      .def("check", &PlaneSelectorOptions::Check);
  py::class_<PlaneSmoothingOptions>(m, "PlaneSmoothingOptions", "Plane smoothing on the segment graph (plane_smoothing.hpp).")
      .def(py::init<>())
      .def_readwrite("smooth_passes", &PlaneSmoothingOptions::passes)
      .def_readwrite("agreement", &PlaneSmoothingOptions::agreement)
      .def_readwrite("neighbour_weight", &PlaneSmoothingOptions::neighbour_weight)
      .def("check", &PlaneSmoothingOptions::Check);
  py::class_<RefinerOptions>(m, "RefinerOptions", "Census refinement options (refiner.hpp).")
      .def(py::init<>())
      .def_readwrite("radius", &RefinerOptions::radius)
      .def_readwrite("pattern", &RefinerOptions::pattern)
      .def_readwrite("window", &RefinerOptions::window)
      .def_readwrite("min_margin", &RefinerOptions::min_margin)
      .def_readwrite("subpixel", &RefinerOptions::subpixel)
      .def("check", &RefinerOptions::Check);
  py::class_<ScanlineOptions>(m, "ScanlineOptions", "Scanline edge matching options (scanline_matcher.hpp).")
      .def(py::init<>())
      .def_readwrite("edge_candidates", &ScanlineOptions::candidates)
      .def_readwrite("colour_tolerance", &ScanlineOptions::colour_tolerance)
      .def_readwrite("gap_cost", &ScanlineOptions::gap_cost)
      .def_readwrite("w_smooth", &ScanlineOptions::w_smooth)
      .def_readwrite("smooth_tolerance", &ScanlineOptions::smooth_tolerance)
      .def_readwrite("max_skip", &ScanlineOptions::max_skip)
      .def_readwrite("w_census", &ScanlineOptions::w_census)
      .def_readwrite("census_saturation", &ScanlineOptions::census_saturation)
      .def_readwrite("slack", &ScanlineOptions::slack)
      .def("check", &ScanlineOptions::Check);
  py::class_<SegmentPlaneOptions>(m, "SegmentPlaneOptions", "Per-segment planes from edge matches (segment_planes.hpp).")
      .def(py::init<>())
      .def_readwrite("consistency", &SegmentPlaneOptions::consistency)
      .def_readwrite("run_slant_allowance", &SegmentPlaneOptions::slant_allowance)
      .def_readwrite("single_weight", &SegmentPlaneOptions::single_weight)
      .def_readwrite("contrast_scale", &SegmentPlaneOptions::contrast_scale)
      .def_readwrite("min_inliers", &SegmentPlaneOptions::min_inliers)
      .def_readwrite("min_inlier_ratio", &SegmentPlaneOptions::min_inlier_ratio)
      .def("check", &SegmentPlaneOptions::Check);
  py::enum_<MatcherOptions::Correspondence>(m, "Correspondence")
      .value("scanline", MatcherOptions::Correspondence::kScanline)
      .value("descriptor", MatcherOptions::Correspondence::kDescriptor);
  py::class_<MatcherOptions>(m, "MatcherOptions", "StereoMatcher options (stereo_matcher.hpp).")
      .def(py::init<>())
      .def_readwrite("correspondence", &MatcherOptions::correspondence)
      .def_readwrite("scanline", &MatcherOptions::scanline)
      .def_readwrite("segment_planes", &MatcherOptions::segment_planes)
      .def_readwrite("sampled_rows", &MatcherOptions::sampled_rows)
      .def_readwrite("normalise_colours", &MatcherOptions::normalise_colours)
      .def_readwrite("group_small", &MatcherOptions::group_small)
      .def_readwrite("min_run_fraction", &MatcherOptions::min_run_fraction)
      .def_readwrite("min_disparity", &MatcherOptions::min_disparity)
      .def_readwrite("max_disparity", &MatcherOptions::max_disparity)
      .def_readwrite("segmenter", &MatcherOptions::segmenter)
      .def_readwrite("matching", &MatcherOptions::matching)
      .def_readwrite("plane", &MatcherOptions::plane)
      .def_readwrite("graph", &MatcherOptions::graph)
      .def_readwrite("selection", &MatcherOptions::selection)
      .def_readwrite("smoothing", &MatcherOptions::smoothing)
      .def_readwrite("refine", &MatcherOptions::refine)
      .def_readwrite("refinement", &MatcherOptions::refinement)
      .def_readwrite("min_segment_fraction", &MatcherOptions::min_segment_fraction)
      .def_readwrite("max_match_cost", &MatcherOptions::max_match_cost)
      .def_readwrite("require_unique", &MatcherOptions::require_unique)
      .def_readwrite("require_mutual", &MatcherOptions::require_mutual)
      .def_readwrite("min_plane_inliers", &MatcherOptions::min_plane_inliers)
      .def_readwrite("lr_check", &MatcherOptions::lr_check)
      .def_readwrite("lr_tolerance", &MatcherOptions::lr_tolerance)
      .def_readwrite("threads", &MatcherOptions::threads)
      .def_readwrite("keep_labels", &MatcherOptions::keep_labels)
      .def_readwrite("keep_confidence", &MatcherOptions::keep_confidence)
      .def("check", &MatcherOptions::Check);
  m.def(
      "preset_options", [](const std::string& name) { return PresetMatcherOptions(ParseMatcherPreset(name)); },
      py::arg("name"), "MatcherOptions of a named preset, 'accurate' or 'fast' (stereo_matcher.hpp).");

  m.def(
      "refine_disparity",
      [](const py::handle& left, const py::handle& right, const py::handle& coarse, const RefinerOptions& options) {
        ArrayImage l = ToInputImage(left, "left");
        ArrayImage r = ToInputImage(right, "right");
        ArrayImage c = ToImageView(coarse, "coarse", true);
        if (c.view.type != PixelType::kF32 || c.view.channels != 1)
          throw TypeMismatch("coarse: expected a float32 (H, W) array");
        DisparityImage cd = CopyToImage<float>(c.view);
        RefinerStats st;
        DisparityImage out;
        {
          py::gil_scoped_release release;
          out = RefineDisparity(l.view, r.view, cd, options, &st);
        }
        py::dict stats;
        stats["pixels"] = st.pixels;
        stats["refined"] = st.refined;
        stats["at_edge"] = st.at_edge;
        stats["ambiguous"] = st.ambiguous;
        stats["outside"] = st.outside;
        return py::make_tuple(ToNumpy(std::move(out)), stats);
      },
      py::arg("left"), py::arg("right"), py::arg("coarse"), py::arg("options") = RefinerOptions{},
      "Census refinement of a coarse disparity around its values (refiner.hpp). Returns (disparity, stats).");
  m.def(
      "_match",
      [](const py::handle& left, const py::handle& right, const MatcherOptions& options) {
        ArrayImage l = ToInputImage(left, "left");
        ArrayImage r = ToInputImage(right, "right");
        MatchResult res;
        {
          py::gil_scoped_release release;
          StereoMatcher matcher(options);
          res = matcher.Compute(l.view, r.view);
        }
        return ResultDict(res);
      },
      py::arg("left"), py::arg("right"), py::arg("options"),
      "Runs StereoMatcher; returns a dict (disparity, confidence, labels, timings, stats). Use segstereo.match.");
  py::class_<StereoMatcher>(m, "_Matcher",
                            "StereoMatcher that keeps its working buffers between calls. Use segstereo.Matcher.")
      .def(py::init<const MatcherOptions&, bool>(), py::arg("options"), py::arg("keep_buffers") = true)
      .def_property_readonly("keeps_buffers", &StereoMatcher::keeps_buffers)
      .def_property_readonly("options", &StereoMatcher::options)
      .def(
          "compute",
          [](const StereoMatcher& matcher, const py::handle& left, const py::handle& right) {
            ArrayImage l = ToInputImage(left, "left");
            ArrayImage r = ToInputImage(right, "right");
            MatchResult res;
            {
              py::gil_scoped_release release;
              res = matcher.Compute(l.view, r.view);
            }
            return ResultDict(res);
          },
          py::arg("left"), py::arg("right"), "As _match, with this matcher's options and kept buffers.")
      .def_property_readonly("kept_bytes", &StereoMatcher::kept_bytes, "bytes of working buffers kept now")
      .def("release_buffers", &StereoMatcher::ReleaseBuffers, "returns the kept buffers to the system");
}

}  // namespace segstereo::py_bind
