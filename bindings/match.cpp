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
  OptionsClass<SegmentMatcherOptions>(m, "SegmentMatcherOptions",
                                      "Segment-space correspondence options (segment_matcher.hpp).")
      .def(py::init<>())
      .field("candidates", &SegmentMatcherOptions::candidates)
      .field("disparity_slack", &SegmentMatcherOptions::disparity_slack)
      .field("min_row_overlap", &SegmentMatcherOptions::min_row_overlap)
      .field("max_height_ratio", &SegmentMatcherOptions::max_height_ratio)
      .field("max_area_ratio", &SegmentMatcherOptions::max_area_ratio)
      .field("max_colour_diff", &SegmentMatcherOptions::max_colour_diff)
      .field("edge_tolerance", &SegmentMatcherOptions::edge_tolerance)
      .field("occlusion_penalty", &SegmentMatcherOptions::occlusion_penalty)
      .field("slant_allowance", &SegmentMatcherOptions::slant_allowance)
      .field("w_vertical", &SegmentMatcherOptions::w_vertical)
      .field("w_colour", &SegmentMatcherOptions::w_colour)
      .field("w_area", &SegmentMatcherOptions::w_area)
      .field("uniqueness", &SegmentMatcherOptions::uniqueness)
      .field("bands", &SegmentMatcherOptions::bands)
      .def("check", &SegmentMatcherOptions::Check);
  OptionsClass<PlaneFitOptions>(m, "PlaneFitOptions", "Robust plane fit options (plane_fit.hpp).")
      .def(py::init<>())
      .field("inlier_threshold", &PlaneFitOptions::inlier_threshold)
      .field("iterations", &PlaneFitOptions::iterations)
      .field("min_points_slanted", &PlaneFitOptions::min_points_slanted)
      .field("min_extent_x", &PlaneFitOptions::min_extent_x)
      .field("min_extent_y", &PlaneFitOptions::min_extent_y)
      .field("max_slope", &PlaneFitOptions::max_slope)
      .def("check", &PlaneFitOptions::Check);
  OptionsClass<SegmentGraphOptions>(m, "SegmentGraphOptions", "Segment graph fill options (segment_graph.hpp).")
      .def(py::init<>())
      .field("step_cost", &SegmentGraphOptions::step_cost)
      .field("colour_weight", &SegmentGraphOptions::colour_weight)
      .field("max_fill_cost", &SegmentGraphOptions::max_fill_cost)
      .field("background_bias", &SegmentGraphOptions::background_bias)
      .def("check", &SegmentGraphOptions::Check);
  OptionsClass<PlaneSelectorOptions>(m, "PlaneSelectorOptions",
                                     "Plane selection on the segment graph (plane_selector.hpp).")
      .def(py::init<>())
      .field("select_samples", &PlaneSelectorOptions::samples)
      .field("sample_area", &PlaneSelectorOptions::sample_area)
      .field("max_samples", &PlaneSelectorOptions::max_samples)
      .field("select_passes", &PlaneSelectorOptions::passes)
      .field("select_pattern", &PlaneSelectorOptions::pattern)
      .field("keep_ratio", &PlaneSelectorOptions::keep_ratio)
      .field("outside_cost", &PlaneSelectorOptions::outside_cost)
      .field("refine_area", &PlaneSelectorOptions::refine_area)
      .field("refine_step", &PlaneSelectorOptions::refine_step)
      .field("refine_min_step", &PlaneSelectorOptions::refine_min_step)
      .field("refine_margin", &PlaneSelectorOptions::refine_margin)
      .field("wavefronts", &PlaneSelectorOptions::wavefronts)
      .field("own_fits", &PlaneSelectorOptions::own_fits)
      .def("check", &PlaneSelectorOptions::Check);
  OptionsClass<PlaneSmoothingOptions>(m, "PlaneSmoothingOptions",
                                      "Plane smoothing on the segment graph (plane_smoothing.hpp).")
      .def(py::init<>())
      .field("smooth_passes", &PlaneSmoothingOptions::passes)
      .field("agreement", &PlaneSmoothingOptions::agreement)
      .field("neighbour_weight", &PlaneSmoothingOptions::neighbour_weight)
      .def("check", &PlaneSmoothingOptions::Check);
  OptionsClass<RefinerOptions>(m, "RefinerOptions", "Census refinement options (refiner.hpp).")
      .def(py::init<>())
      .field("radius", &RefinerOptions::radius)
      .field("pattern", &RefinerOptions::pattern)
      .field("window", &RefinerOptions::window)
      .field("min_margin", &RefinerOptions::min_margin)
      .field("subpixel", &RefinerOptions::subpixel)
      .def("check", &RefinerOptions::Check);
  OptionsClass<ScanlineOptions>(m, "ScanlineOptions", "Scanline edge matching options (scanline_matcher.hpp).")
      .def(py::init<>())
      .field("edge_candidates", &ScanlineOptions::candidates)
      .field("colour_tolerance", &ScanlineOptions::colour_tolerance)
      .field("gap_cost", &ScanlineOptions::gap_cost)
      .field("w_smooth", &ScanlineOptions::w_smooth)
      .field("smooth_tolerance", &ScanlineOptions::smooth_tolerance)
      .field("max_skip", &ScanlineOptions::max_skip)
      .field("w_census", &ScanlineOptions::w_census)
      .field("census_saturation", &ScanlineOptions::census_saturation)
      .field("slack", &ScanlineOptions::slack)
      .def("check", &ScanlineOptions::Check);
  OptionsClass<SegmentPlaneOptions>(m, "SegmentPlaneOptions",
                                    "Per-segment planes from edge matches (segment_planes.hpp).")
      .def(py::init<>())
      .field("consistency", &SegmentPlaneOptions::consistency)
      .field("run_slant_allowance", &SegmentPlaneOptions::slant_allowance)
      .field("single_weight", &SegmentPlaneOptions::single_weight)
      .field("contrast_scale", &SegmentPlaneOptions::contrast_scale)
      .field("min_inliers", &SegmentPlaneOptions::min_inliers)
      .field("min_inlier_ratio", &SegmentPlaneOptions::min_inlier_ratio)
      .def("check", &SegmentPlaneOptions::Check);
  py::enum_<MatcherOptions::Correspondence>(m, "Correspondence")
      .value("scanline", MatcherOptions::Correspondence::kScanline)
      .value("descriptor", MatcherOptions::Correspondence::kDescriptor);
  OptionsClass<MatcherOptions>(m, "MatcherOptions", "StereoMatcher options (stereo_matcher.hpp).")
      .def(py::init<>())
      .field("correspondence", &MatcherOptions::correspondence)
      .field("scanline", &MatcherOptions::scanline)
      .field("segment_planes", &MatcherOptions::segment_planes)
      .field("sampled_rows", &MatcherOptions::sampled_rows)
      .field("normalise_colours", &MatcherOptions::normalise_colours)
      .field("group_small", &MatcherOptions::group_small)
      .field("min_run_fraction", &MatcherOptions::min_run_fraction)
      .field("min_disparity", &MatcherOptions::min_disparity)
      .field("max_disparity", &MatcherOptions::max_disparity)
      .field("segmenter", &MatcherOptions::segmenter)
      .field("matching", &MatcherOptions::matching)
      .field("plane", &MatcherOptions::plane)
      .field("graph", &MatcherOptions::graph)
      .field("selection", &MatcherOptions::selection)
      .field("smoothing", &MatcherOptions::smoothing)
      .field("refine", &MatcherOptions::refine)
      .field("refinement", &MatcherOptions::refinement)
      .field("min_segment_fraction", &MatcherOptions::min_segment_fraction)
      .field("max_match_cost", &MatcherOptions::max_match_cost)
      .field("require_unique", &MatcherOptions::require_unique)
      .field("require_mutual", &MatcherOptions::require_mutual)
      .field("min_plane_inliers", &MatcherOptions::min_plane_inliers)
      .field("lr_check", &MatcherOptions::lr_check)
      .field("lr_tolerance", &MatcherOptions::lr_tolerance)
      .field("threads", &MatcherOptions::threads)
      .field("keep_labels", &MatcherOptions::keep_labels)
      .field("keep_confidence", &MatcherOptions::keep_confidence)
      .field("trim_heap", &MatcherOptions::trim_heap)
      .field("census_ahead", &MatcherOptions::census_ahead)
      .def("check", &MatcherOptions::Check);
  m.def(
      "preset_options", [](const std::string& name) { return PresetMatcherOptions(ParseMatcherPreset(name)); },
      py::arg("name"), "MatcherOptions of a named preset, 'accurate' or 'fast' (stereo_matcher.hpp).");

  m.def(
      "refine_disparity",
      [](const py::handle& left, const py::handle& right, const py::handle& coarse, const RefinerOptions& options) {
        auto [l, r] = ToInputPair(left, right, "left", "right");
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
        auto [l, r] = ToInputPair(left, right, "left", "right");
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
            auto [l, r] = ToInputPair(left, right, "left", "right");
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
