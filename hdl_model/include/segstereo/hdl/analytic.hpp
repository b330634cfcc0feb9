// The analytic estimate: the report of the simulation computed from
// formulas, without running a frame, for fast sweeps over resolution,
// pixels per clock and clock. It uses the same micro-architecture (the
// modules' documented costs per beat, run, pair, row and segment), the same
// memory plan (exact: the buffers do not depend on the image content) and
// scene statistics: per-row run counts and per-frame segment counts, given
// or from defaults fitted to real scenes (docs/HARDWARE.md). Data-dependent
// bursts are not modelled: stages are loaded by their mean per-row work.
// The tests check it against the simulation on real pairs with the
// statistics the simulation measured.
#pragma once

#include "segstereo/hdl/options.hpp"
#include "segstereo/hdl/report.hpp"
#include "segstereo/hdl/workload.hpp"

namespace segstereo::hdl {

// Scene statistics of one view (0 = use the default law for this frame).
struct SceneStats {
  double raw_runs_per_row = 0;        // runs per row before transition absorption
  double runs_per_row = 0;            // after absorption (what the linker sees)
  double pairs_per_run = 0;           // overlapping previous-row runs examined per run
  double merges_per_row = 0;
  double hops_per_run = 0;            // parent links followed per run (linker and closer)
  double segments = 0;                // per view and frame
  double matchable = 0;               // segments of the left view with area >= the matcher's minimum
  double dp_left_edges_per_row = 0;   // edges of a sampled row (the model's count)
  double dp_cells_per_row = 0;        // DP cells of a sampled row pair (the model's count)
  double closes_at_end = 0;           // segments still open after the last row
  // Runs cluster in texture: where they do, a pixel starts a run with this
  // probability (the beat-level cost of the run detector and the painter).
  double texture_run_density = 0;
};

// The default statistics for a frame: laws in the width and the pixel count
// fitted to the Middlebury 2014 scenes at several sizes (docs/HARDWARE.md).
SceneStats DefaultSceneStats(const HwOptions& options, int width, int height);
// Fills the zero fields of `given` with the defaults.
SceneStats CompleteSceneStats(const SceneStats& given, const HwOptions& options, int width, int height);
// The statistics a simulation measured (left view), for estimates of the same scene at other settings.
SceneStats SceneStatsFromReport(const HwReport& report);

// in_channels: 1, 3 or 4 (alpha dropped); sample_bits 8 or 16. workload:
// priced segment-level work (nullptr: estimated from the statistics).
HwReport Estimate(int width, int height, int in_channels, int sample_bits, const HwOptions& options,
                  const SceneStats& scene = SceneStats{}, const FrameWorkload* workload = nullptr);

}  // namespace segstereo::hdl
