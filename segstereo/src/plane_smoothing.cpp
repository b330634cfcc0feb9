#include "segstereo/plane_smoothing.hpp"

#include <cmath>
#include <string>

#include "segstereo/errors.hpp"

namespace segstereo {

void PlaneSmoothingOptions::Check() const {
  if (passes < 0) throw InvalidArgument("PlaneSmoothingOptions.passes must be >= 0");
  if (!(agreement > 0)) throw InvalidArgument("PlaneSmoothingOptions.agreement must be > 0");
  if (!(neighbour_weight > 0 && neighbour_weight <= 1))
    throw InvalidArgument("PlaneSmoothingOptions.neighbour_weight must be in (0, 1]");
}

void SmoothPlanes(const std::vector<Segment>& units, const SegmentGraph& graph, const SegmentPlanes& support,
                  const PlaneSmoothingOptions& o, const PlaneFitOptions& po, std::vector<Plane>* planes) {
  o.Check();
  po.Check();
  const std::size_t n = units.size();
  if (planes->size() != n || support.point_begin.size() != n + 1 ||
      static_cast<std::size_t>(graph.vertex_count()) != n)
    throw InvalidArgument("SmoothPlanes: units, graph, support and planes must have one entry per unit");
  std::vector<DisparityPoint> pts;
  for (int pass = 0; pass < o.passes; ++pass) {
    const std::vector<Plane> prev = *planes;  // Jacobi: every unit sees the same previous planes
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t b = support.point_begin[i], e = support.point_begin[i + 1];
      if (b == e || !prev[i].valid) continue;
      pts.assign(support.point_data.begin() + static_cast<std::ptrdiff_t>(b),
                 support.point_data.begin() + static_cast<std::ptrdiff_t>(e));
      const double xi = units[i].cx(), yi = units[i].cy();
      bool any = false;
      graph.ForEachNeighbour(static_cast<std::int32_t>(i), [&](std::int32_t nb, double) {
        const std::size_t j = static_cast<std::size_t>(nb);
        const Plane& q = prev[j];
        if (!q.valid || support.point_begin[j] == support.point_begin[j + 1]) return;
        const double xj = units[j].cx(), yj = units[j].cy();
        if (std::abs(prev[i](xi, yi) - q(xi, yi)) > o.agreement || std::abs(prev[i](xj, yj) - q(xj, yj)) > o.agreement)
          return;
        for (std::size_t k = support.point_begin[j]; k < support.point_begin[j + 1]; ++k) {
          DisparityPoint p = support.point_data[k];
          p.weight *= o.neighbour_weight;
          pts.push_back(p);
        }
        any = true;
      });
      if (!any) continue;
      const Plane fit = FitPlane(pts, po, &prev[i]);
      if (fit.valid) (*planes)[i] = fit;
    }
  }
}

}  // namespace segstereo
