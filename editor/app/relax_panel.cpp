// The relaxation panel's logic and its ImGui section. See relax_panel.h.
#include "editor/app/relax_panel.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <variant>

#include "core/base/vec3.h"
#include "core/model/rigid.h"
#include "core/relax/distance.h"

namespace mw::editor {

Result<RelaxSetup> relax_setup(edit::Document& doc, const RelaxSettings& s, std::optional<NodeIndex> picked) {
  const Model& m = doc.model();
  if (!(s.crease_angle_deg >= 0 && s.crease_angle_deg <= 180))
    return make_error(ErrorCode::kInvalidArgument, "relaxation: the crease angle must lie in 0..180 degrees");
  if (s.max_iterations < 1)
    return make_error(ErrorCode::kInvalidArgument, "relaxation: the iteration limit must be at least 1");
  RelaxSetup out;
  out.params.features = doc.feature_params();
  out.params.features.crease_angle_deg = s.crease_angle_deg;
  out.params.method = s.method;
  out.params.max_iterations = s.max_iterations;
  out.movable = nodes_outside_rigid(m, &out.rigid_locked);
  if (s.selection_only) {
    const std::vector<std::uint8_t> selected = doc.node_selection();
    for (std::size_t i = 0; i < out.movable.size(); ++i) {
      out.selected += selected[i] ? 1 : 0;
      out.movable[i] = out.movable[i] && selected[i];
    }
    if (out.selected == 0)
      return make_error(ErrorCode::kInvalidArgument, "relaxation: nothing is selected (untick \"selected nodes only\")");
  }
  out.label = s.method == relax::Method::kHierarchical ? "hierarchical relaxation" : "relaxation";
  if (s.method == relax::Method::kHierarchical && picked) {
    const std::uint32_t n = picked->value;
    if (n >= m.nodes.size())
      return make_error(ErrorCode::kInvalidArgument, "relaxation: the picked node is not in the model");
    if (!out.movable[n])
      return make_error(ErrorCode::kInvalidArgument, "relaxation: the picked node " + std::to_string(m.nodes.label[n]) +
                                                         " may not move (rigid, or not selected)");
    out.params.seed = n;
    out.label += " (seed node " + std::to_string(m.nodes.label[n]) + ")";
  } else if (s.method == relax::Method::kHierarchical) {
    out.label += " (seed: the worst element)";
  }
  // Everything movable: relax's own default (no mask), as the editor's R always did.
  if (std::all_of(out.movable.begin(), out.movable.end(), [](std::uint8_t b) { return b != 0; })) out.movable.clear();
  out.params.movable = out.movable;
  return out;
}

std::vector<float> displacement_map(const edit::Edit& step, std::size_t node_count, float* max_value) {
  std::vector<float> d(node_count, 0.0f);
  float top = 0;
  for (const edit::Change& c : step.changes) {
    const auto* mv = std::get_if<edit::MoveNodes>(&c);
    if (!mv) continue;
    for (std::size_t k = 0; k < mv->nodes.size(); ++k) {
      const std::uint32_t n = mv->nodes[k].value;
      if (n >= node_count) continue;
      const double dx = mv->new_x[k] - mv->old_x[k], dy = mv->new_y[k] - mv->old_y[k], dz = mv->new_z[k] - mv->old_z[k];
      d[n] = float(std::sqrt(dx * dx + dy * dy + dz * dz));
      top = std::max(top, d[n]);
    }
  }
  if (max_value) *max_value = top;
  return d;
}

Worker::Function distance_job(Model before, std::vector<double> ax, std::vector<double> ay, std::vector<double> az,
                              std::vector<float> displacement) {
  auto shared = std::make_shared<Model>(std::move(before));
  return [shared, ax = std::move(ax), ay = std::move(ay), az = std::move(az),
          displacement = std::move(displacement)](JobContext& ctx) {
    JobOutcome o;
    ctx.set_progress(0.1, "distance to the surface before the relaxation");
    Result<relax::SurfaceDistance> surface = relax::SurfaceDistance::build(*shared);
    if (!surface) {
      o.state = JobOutcome::State::kFailed;
      o.message = surface.error().to_string();
      return o;
    }
    // Only moved nodes can be off the surface they lay on; a node's distance is at most its move.
    std::vector<std::uint32_t> moved;
    for (std::size_t i = 0; i < displacement.size(); ++i)
      if (displacement[i] > 0) moved.push_back(std::uint32_t(i));
    std::vector<Vec3> points(moved.size());
    std::vector<double> radius(moved.size()), dist(moved.size());
    for (std::size_t k = 0; k < moved.size(); ++k) {
      const std::uint32_t n = moved[k];
      points[k] = Vec3{ax[n], ay[n], az[n]};
      radius[k] = double(displacement[n]) * 1.001 + 1e-9;
    }
    if (ctx.cancelled()) {
      o.state = JobOutcome::State::kCancelled;
      return o;
    }
    ctx.set_progress(0.5, "distance of " + std::to_string(moved.size()) + " moved nodes");
    surface->distances(points, radius, dist);
    std::vector<float> out(displacement.size(), 0.0f);
    for (std::size_t k = 0; k < moved.size(); ++k) out[moved[k]] = float(dist[k]);
    o.result = std::move(out);
    o.message = "distance to the surface before the relaxation computed";
    return o;
  };
}

void RelaxPanel::draw(const std::optional<JobProgress>& job, const RelaxMaps* maps, const char* unit) {
  if (std::exchange(scroll_into_view, false)) ImGui::SetScrollHereY(0.0f);
  if (!ImGui::CollapsingHeader("Relaxation", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ImGui::PushID("relax panel");
  int method = settings.method == relax::Method::kHierarchical ? 1 : 0;
  ImGui::RadioButton("full", &method, 0);
  note_item(probe, "full");
  ImGui::SameLine();
  ImGui::RadioButton("hierarchical", &method, 1);
  note_item(probe, "hierarchical");
  settings.method = method == 1 ? relax::Method::kHierarchical : relax::Method::kFull;
  if (settings.method == relax::Method::kHierarchical) {
    if (picked) ImGui::TextDisabled("seed: the picked node (index %u)", unsigned(picked->value));
    else ImGui::TextDisabled("seed: the worst element (pick a node to choose)");
  }
  float crease = float(settings.crease_angle_deg);
  ImGui::SetNextItemWidth(120);
  if (ImGui::DragFloat("crease angle [deg]", &crease, 0.5f, 0.0f, 180.0f, "%.1f")) settings.crease_angle_deg = crease;
  note_item(probe, "crease angle");
  ImGui::SetNextItemWidth(120);
  ImGui::InputInt("iteration limit", &settings.max_iterations, 100, 1000);
  note_item(probe, "iteration limit");
  settings.max_iterations = std::max(1, settings.max_iterations);
  ImGui::Checkbox("selected nodes only", &settings.selection_only);
  note_item(probe, "selected nodes only");
  ImGui::BeginDisabled(job.has_value());
  if (ImGui::Button("relax (R)")) requests_.push_back({.kind = RelaxRequest::Kind::kStart});
  note_item(probe, "start");
  ImGui::EndDisabled();
  if (job) {
    ImGui::SameLine();
    ImGui::BeginDisabled(job->cancelling);
    if (ImGui::Button(job->cancelling ? "cancelling..." : "cancel")) requests_.push_back({.kind = RelaxRequest::Kind::kCancel});
    note_item(probe, "cancel");
    ImGui::EndDisabled();
    ImGui::ProgressBar(float(job->fraction), ImVec2(-1, 0));
    ImGui::TextWrapped("%s: %s (%.1f s)", job->name.c_str(), job->text.c_str(), job->seconds);
  }
  if (maps) {
    const char* names[] = {"none", "displacement by the relaxation", "distance to the surface before it"};
    int k = int(shown);
    ImGui::SetNextItemWidth(200);
    if (ImGui::Combo("colour map", &k, names, 3)) requests_.push_back({.kind = RelaxRequest::Kind::kShowMap, .map = RelaxMap(k)});
    note_item(probe, "colour map");
    if (shown == RelaxMap::kDistance && maps->distance.empty())
      ImGui::TextDisabled(maps->distance_pending ? "computing the distances..." : "distances not available");
    if (shown != RelaxMap::kNone) {
      const float top = shown == RelaxMap::kDistance ? maps->max_distance : maps->max_displacement;
      const float hi = std::max(top, 1e-9f);
      ImGui::SetNextItemWidth(200);
      ImGui::SliderFloat2("range", range, 0.0f, hi, "%.4g");
      note_item(probe, "range");
      if (range[1] < range[0]) std::swap(range[0], range[1]);
      ImGui::TextDisabled("largest %.4g %s", double(top), unit);
    }
  }
  ImGui::PopID();
}

}  // namespace mw::editor
