// Metric names and units, material wave speed, metric storage.
#include <cassert>
#include <cmath>

#include "core/quality/metrics.h"

namespace mw::quality {

const MetricInfo& metric_info(Metric m) {
  static constexpr MetricInfo kInfo[kMetricCount] = {
      {"area", "length^2", false},
      {"min_edge_length", "length", false},
      {"aspect_ratio", "", true},
      {"verdict_aspect_ratio", "", true},
      {"min_angle", "deg", false},
      {"max_angle", "deg", true},
      {"warpage", "deg", true},
      {"verdict_warpage", "", false},
      {"skew", "deg", true},
      {"verdict_skew", "", true},
      {"taper", "", true},
      {"jacobian", "", false},
      {"scaled_jacobian", "", false},
      {"characteristic_length", "length", false},
      {"time_step", "s", false},
      {"triangle_neighbours", "count", true},
      {"inconsistent_edges", "count", true},
      {"midside_offset", "", true},
  };
  assert(static_cast<int>(m) < kMetricCount);
  return kInfo[static_cast<int>(m)];
}

double wave_speed(const Material& m) {
  assert(m.youngs_modulus > 0 && m.density > 0 && m.poisson_ratio >= 0 && m.poisson_ratio < 1);
  return std::sqrt(m.youngs_modulus / (m.density * (1.0 - m.poisson_ratio * m.poisson_ratio)));
}

void MetricArrays::resize(std::size_t shells) {
  for (auto& v : values) v.assign(shells, 0.0);
  shape.assign(shells, 0);
}

MetricSpans MetricArrays::spans() {
  MetricSpans s;
  for (int k = 0; k < kMetricCount; ++k) s.values[k] = values[k];
  s.shape = shape;
  return s;
}

void FloatMetricArrays::resize(std::size_t shells) {
  for (auto& v : values) v.assign(shells, 0.0f);
  shape.assign(shells, 0);
}

FloatMetricSpans FloatMetricArrays::spans() {
  FloatMetricSpans s;
  for (int k = 0; k < kMetricCount; ++k) s.values[k] = values[k];
  s.shape = shape;
  return s;
}

ShellGeometry shell_geometry(const Model& model) {
  return ShellGeometry{model.nodes.x, model.nodes.y, model.nodes.z, model.shells.nodes, model.shells.part};
}

ShellGeometry shell_geometry(const Model& model, NodePositions positions) {
  if (positions.empty()) return shell_geometry(model);
  assert(positions.x.size() == model.nodes.size() && positions.y.size() == model.nodes.size() &&
         positions.z.size() == model.nodes.size());
  return ShellGeometry{positions.x, positions.y, positions.z, model.shells.nodes, model.shells.part};
}

}  // namespace mw::quality
