// The part tree's rows and visibility (part_tree.h).
#include "editor/app/part_tree.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "engine/renderer.h"

namespace mw::editor {

std::vector<PartRow> part_rows(const Model& m) {
  const std::size_t np = m.parts.size();
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::vector<PartRow> rows(np);
  // The shells' own corner thicknesses, per part (used where the part's section gives none).
  std::vector<double> lo(np, std::numeric_limits<double>::infinity()), hi(np, -std::numeric_limits<double>::infinity());
  const bool own = m.shells.thickness.size() == m.shells.size();
  for (std::size_t s = 0; s < m.shells.size(); ++s) {
    const std::uint32_t p = s < m.shells.part.size() ? m.shells.part[s] : kNoIndex;
    if (p >= np || (m.shells.flags[s] & kShellDeleted)) continue;
    ++rows[p].shells;
    if (!own) continue;
    const int corners = m.shells.nodes[s][3] == m.shells.nodes[s][2] ? 3 : 4;
    for (int k = 0; k < corners; ++k) {
      const double t = m.shells.thickness[s][std::size_t(k)];
      if (std::isfinite(t)) lo[p] = std::min(lo[p], t), hi[p] = std::max(hi[p], t);
    }
  }
  for (std::uint32_t p = 0; p < np; ++p) {
    const Part& part = m.parts[p];
    PartRow& r = rows[p];
    r.index = p;
    r.label = part.label;
    r.title = part.title;
    if (std::isfinite(part.thickness)) r.thickness = r.thickness_max = part.thickness;
    else if (lo[p] <= hi[p]) r.thickness = lo[p], r.thickness_max = hi[p];
    else r.thickness = r.thickness_max = kNaN;
    r.material = part.material;
    if (part.material_index < m.materials.name.size()) r.material_name = m.materials.name[part.material_index];
    r.color = engine::part_color(p);
  }
  return rows;
}

std::string thickness_text(const PartRow& r) {
  if (!std::isfinite(r.thickness)) return "-";
  char buf[64];
  if (r.thickness_max > r.thickness) std::snprintf(buf, sizeof buf, "%.4g - %.4g", r.thickness, r.thickness_max);
  else std::snprintf(buf, sizeof buf, "%.4g", r.thickness);
  return buf;
}

void PartVisibility::reset(std::size_t parts) {
  if (mask_.size() == parts) return;
  mask_.assign(parts, 1);
  ++generation_;
}

std::size_t PartVisibility::shown_count() const {
  return std::size_t(std::count_if(mask_.begin(), mask_.end(), [](std::uint8_t b) { return b != 0; }));
}

void PartVisibility::set_shown(std::uint32_t part, bool on) {
  if (part >= mask_.size() || (mask_[part] != 0) == on) return;
  mask_[part] = on ? 1 : 0;
  ++generation_;
}

void PartVisibility::isolate(std::uint32_t part) {
  if (part >= mask_.size()) return;
  std::vector<std::uint8_t> want(mask_.size(), 0);
  want[part] = 1;
  if (want == mask_) return;
  mask_ = std::move(want);
  ++generation_;
}

void PartVisibility::show_all() {
  if (all_shown()) return;
  std::fill(mask_.begin(), mask_.end(), 1);
  ++generation_;
}

bool apply_part_request(PartVisibility& v, const PartRequest& r) {
  const std::uint64_t before = v.generation();
  if (r.kind != PartRequest::Kind::kShowAll && r.part >= v.mask().size()) return false;
  switch (r.kind) {
    case PartRequest::Kind::kShow: v.set_shown(r.part, true); break;
    case PartRequest::Kind::kHide: v.set_shown(r.part, false); break;
    case PartRequest::Kind::kIsolate: v.isolate(r.part); break;
    case PartRequest::Kind::kShowAll: v.show_all(); break;
  }
  return v.generation() != before;
}

std::optional<std::uint32_t> part_by_label(const Model& m, Label label) {
  for (std::uint32_t p = 0; p < m.parts.size(); ++p)
    if (m.parts[p].label == label) return p;
  return std::nullopt;
}

}  // namespace mw::editor
