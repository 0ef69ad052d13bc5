// Mid-side node offset of second-order shells (see midside_metric.h).
#include "core/quality/midside_metric.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cassert>
#include <cmath>

#include "core/quality/metrics.h"

namespace mw::quality {

bool has_midside_nodes(const Model& model, std::size_t e) {
  if (e >= model.shells.midside.size()) return false;
  for (std::uint32_t m : model.shells.midside[e])
    if (m != kNoIndex) return true;
  return false;
}

bool has_midside_nodes(const Model& model) {
  for (std::size_t e = 0; e < model.shells.midside.size(); ++e)
    if (has_midside_nodes(model, e)) return true;
  return false;
}

namespace {

double edge_offset(const Model& model, NodePositions p, std::size_t e, int j) {
  if (e >= model.shells.midside.size()) return 0.0;
  const std::uint32_t m = model.shells.midside[e][static_cast<std::size_t>(j)];
  const int corners = model.shells.is_triangle(e) ? 3 : 4;
  if (m == kNoIndex || j >= corners || m >= model.nodes.size()) return 0.0;
  const auto& q = model.shells.nodes[e];
  const std::uint32_t a = q[static_cast<std::size_t>(j)], b = q[static_cast<std::size_t>((j + 1) % corners)];
  const double ex = p.x[b] - p.x[a], ey = p.y[b] - p.y[a], ez = p.z[b] - p.z[a];
  const double dx = p.x[m] - 0.5 * (p.x[a] + p.x[b]), dy = p.y[m] - 0.5 * (p.y[a] + p.y[b]),
               dz = p.z[m] - 0.5 * (p.z[a] + p.z[b]);
  const double length = std::sqrt(ex * ex + ey * ey + ez * ez), off = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (off == 0.0) return 0.0;
  return off < kHuge * length ? off / length : kHuge;
}

NodePositions model_positions(const Model& model, NodePositions p) {
  return p.empty() ? NodePositions{model.nodes.x, model.nodes.y, model.nodes.z} : p;
}

double shell_offset(const Model& model, NodePositions p, std::size_t e) {
  double worst = 0.0;
  if (!has_midside_nodes(model, e)) return worst;
  for (int j = 0; j < 4; ++j) worst = std::max(worst, edge_offset(model, p, e, j));
  return worst;
}

}  // namespace

double midside_edge_offset(const Model& model, std::size_t e, int j) { return edge_offset(model, model_positions(model, {}), e, j); }

double midside_offset(const Model& model, std::size_t e) { return shell_offset(model, model_positions(model, {}), e); }

namespace {

template <class ShellAt>
void offsets_of(const Model& model, NodePositions p, std::size_t count, ShellAt shell_at, std::span<float> out) {
  auto one = [&](std::size_t k) {
    const std::size_t e = shell_at(k);
    out[e] = static_cast<float>(shell_offset(model, p, e));
  };
  if (count < 4096) {
    for (std::size_t k = 0; k < count; ++k) one(k);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t k = r.begin(); k != r.end(); ++k) one(k);
  });
}

}  // namespace

void compute_midside_offsets(const Model& model, std::span<float> out) { compute_midside_offsets(model, NodePositions{}, out); }

void compute_midside_offsets(const Model& model, std::span<const std::uint32_t> shells, std::span<float> out) {
  compute_midside_offsets(model, NodePositions{}, shells, out);
}

void compute_midside_offsets(const Model& model, NodePositions positions, std::span<float> out) {
  assert(out.size() == model.shells.size());
  if (model.shells.midside.empty()) {  // a first-order deck: nothing to measure
    std::fill(out.begin(), out.end(), 0.0f);
    return;
  }
  offsets_of(model, model_positions(model, positions), model.shells.size(), [](std::size_t k) { return k; }, out);
}

void compute_midside_offsets(const Model& model, NodePositions positions, std::span<const std::uint32_t> shells,
                             std::span<float> out) {
  assert(out.size() == model.shells.size());
  if (model.shells.midside.empty()) {
    for (std::uint32_t e : shells) out[e] = 0.0f;
    return;
  }
  offsets_of(model, model_positions(model, positions), shells.size(), [&](std::size_t k) { return std::size_t{shells[k]}; }, out);
}

MidsideShells midside_shells(const Model& model) {
  MidsideShells out;
  if (!has_midside_nodes(model)) return out;
  const std::size_t nodes = model.nodes.size();
  out.begin.assign(nodes + 1, 0);
  for (const auto& mid : model.shells.midside)
    for (std::uint32_t m : mid)
      if (m < nodes) ++out.begin[m + 1];
  for (std::size_t i = 0; i < nodes; ++i) out.begin[i + 1] += out.begin[i];
  out.shells.resize(out.begin[nodes]);
  std::vector<std::uint32_t> next(out.begin.begin(), out.begin.end() - 1);
  for (std::size_t e = 0; e < model.shells.midside.size(); ++e)
    for (std::uint32_t m : model.shells.midside[e])
      if (m < nodes) out.shells[next[m]++] = static_cast<std::uint32_t>(e);
  return out;
}

}  // namespace mw::quality
