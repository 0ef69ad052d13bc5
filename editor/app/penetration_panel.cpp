// The penetration panel's logic and its ImGui section. See penetration_panel.h.
#include "editor/app/penetration_panel.h"

#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "core/io/text_fields.h"
#include "core/topology/topology.h"
#include "editor/common/fields.h"

namespace mw::editor {

namespace {

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

std::string part_name(const Model& m, contact::PartIndex p) {
  if (p.value >= m.parts.size()) return "?";
  return std::to_string(m.parts[p.value].label) + " " + io::quote_excerpt(m.parts[p.value].title, 24);
}

}  // namespace

Result<contact::PenetrationOptions> penetration_options(const Model& model, const PenetrationSettings& s) {
  contact::PenetrationOptions o;
  if (!(s.min_depth >= 0) || !std::isfinite(s.min_depth))
    return make_error(ErrorCode::kInvalidArgument, "penetration: the minimum depth must be 0 or more");
  o.min_depth = s.min_depth;
  o.within_part = s.within_part;
  for (const auto& [box, text, out] : {std::tuple{"parts", &s.parts, &o.parts}, std::tuple{"against", &s.against, &o.against},
                                       std::tuple{"exclude", &s.exclude, &o.excluded}}) {
    if (text->empty()) continue;
    Result<std::vector<contact::PartIndex>> named = fields::parts_named(model, *text);
    if (!named) {
      Error e = named.error();
      e.message = std::string("penetration ") + box + " " + io::quote_excerpt(*text, 40) + ": " + e.message;
      return e;
    }
    *out = std::move(*named);
  }
  return o;
}

PenetrationList penetration_list(const Model& m, const contact::PenetrationReport& r, const char* unit,
                                 std::size_t worst_rows) {
  PenetrationList l;
  double deepest = 0;
  for (const contact::PartPairSummary& p : r.pairs) {
    PenetrationPairRow row{.part = p.part, .other_part = p.other_part,
                           .text = part_name(m, p.part) + " -> " + part_name(m, p.other_part),
                           .nodes = p.penetrating_nodes, .edges = p.edge_contacts, .perforations = p.perforations,
                           .max_depth = p.max_depth, .node = p.max_node};
    deepest = std::max(deepest, p.max_depth);
    l.pairs.push_back(std::move(row));
  }
  // Worst first: perforated nodes (the worse case), then by depth; ties by node index.
  std::vector<PenetrationNodeRow> rows;
  rows.reserve(r.nodes.size());
  for (const contact::NodePenetration& n : r.nodes) {
    const bool perforated = n.node.value < r.node_perforated.size() && r.node_perforated[n.node.value];
    const std::uint32_t s = n.shell.value;
    rows.push_back({.node = n.node,
                    .text = "node " + std::to_string(m.nodes.label[n.node.value]) + " (part " + part_name(m, n.node_part) +
                            ") into shell " + (s < m.shells.size() ? std::to_string(m.shells.label[s]) : "?") + " (part " +
                            part_name(m, n.shell_part) + ")",
                    .depth = n.depth,
                    .perforated = perforated});
  }
  const std::size_t keep = std::min(worst_rows, rows.size());
  std::partial_sort(rows.begin(), rows.begin() + std::ptrdiff_t(keep), rows.end(), [](const auto& a, const auto& b) {
    if (a.perforated != b.perforated) return a.perforated;
    if (a.depth != b.depth) return a.depth > b.depth;
    return a.node.value < b.node.value;
  });
  rows.resize(keep);
  l.worst = std::move(rows);
  std::size_t nodes = 0;
  for (float d : r.node_depth) nodes += d > 0;
  l.summary = std::to_string(nodes) + " nodes in " + std::to_string(r.pairs.size()) + " part pairs, deepest " +
              number(deepest) + " " + unit + ", " + std::to_string(r.edges.size()) + " edge contacts, " +
              std::to_string(r.perforations.size()) + " perforations";
  for (contact::PartIndex p : r.parts_without_thickness) l.parts_without_thickness.push_back(part_name(m, p));
  return l;
}

Worker::Function penetration_check_job(const Model& model, contact::PenetrationOptions options) {
  return [&model, options = std::move(options)](JobContext& ctx) {
    ctx.set_progress(0, "checking");
    JobOutcome o;
    Result<contact::PenetrationReport> r = contact::check_penetrations(model, options);
    if (!r) {
      o.state = JobOutcome::State::kFailed;
      o.message = r.error().to_string();
      return o;
    }
    if (ctx.cancelled()) {  // the check itself runs to its end; its result is dropped
      o.state = JobOutcome::State::kCancelled;
      o.message = "check cancelled";
      return o;
    }
    o.message = "checked " + std::to_string(r->checked_nodes) + " nodes";
    o.result = std::shared_ptr<const contact::PenetrationReport>(
        std::make_shared<contact::PenetrationReport>(std::move(*r)));
    return o;
  };
}

Result<contact::FixParams> penetration_fix_params(const Model& model, const PenetrationSettings& s) {
  Result<contact::PenetrationOptions> check = penetration_options(model, s);
  if (!check) return check.take_error();
  if (s.max_iterations < 1 || s.max_iterations > contact::kMaxFixIterations)
    return make_error(ErrorCode::kInvalidArgument, "penetration fix: the iteration limit must lie in 1.." +
                                                       std::to_string(contact::kMaxFixIterations));
  contact::FixParams p;
  p.check = std::move(*check);
  p.max_iterations = s.max_iterations;
  p.allow_worse = s.allow_worse;
  return p;
}

Worker::Function penetration_fix_job(edit::Document& doc, contact::FixParams params, quality::Criteria criteria) {
  const Topology& topo = doc.topology();  // refreshed here, on the UI thread: the job only reads it
  const edit::Document& reading = doc;
  return [&reading, &topo, params = std::move(params), criteria = std::move(criteria)](JobContext& ctx) mutable {
    params.criteria = &criteria;
    params.lock = {};
    params.unlock = {};
    const int limit = std::max(1, params.max_iterations);
    contact::FixControl control;
    control.progress = [&ctx, limit](int iteration, std::size_t remaining) {
      ctx.set_progress(double(iteration) / limit,
                       "iteration " + std::to_string(iteration) + ": " + std::to_string(remaining) + " left");
    };
    control.cancel = ctx.cancel_flag();
    JobOutcome o;
    Result<contact::FixResult> r = contact::fix_penetrations(reading.model(), topo, params, control);
    if (!r) {
      o.state = JobOutcome::State::kFailed;
      o.message = r.error().to_string();
      return o;
    }
    if (r->stats.stop == contact::FixStop::kCancelled || ctx.cancelled()) {
      o.state = JobOutcome::State::kCancelled;
      o.message = "fix cancelled: nothing changed";
      return o;
    }
    std::vector<NodeIndex> nodes(r->nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i) nodes[i] = NodeIndex(r->nodes[i]);
    if (!nodes.empty()) {
      Result<edit::Edit> e = edit::move_nodes_edit(reading, nodes, r->x, r->y, r->z, "fix penetrations");
      if (!e) {
        o.state = JobOutcome::State::kFailed;
        o.message = e.error().to_string();
        return o;
      }
      o.edit = std::move(*e);
    }
    o.message = "fixed";
    o.result = std::shared_ptr<const contact::FixResult>(std::make_shared<contact::FixResult>(std::move(*r)));
    return o;
  };
}

std::string fix_summary(const contact::FixResult& r, const char* unit) {
  const contact::FixStats& s = r.stats;
  std::string t = "fix: " + std::string(contact::fix_stop_name(s.stop)) + " after " + std::to_string(s.iterations) +
                  " iterations, " + std::to_string(s.nodes_moved) + " nodes moved (largest " + number(s.max_displacement) +
                  " " + unit + ")";
  if (r.remaining.empty()) return t + ", nothing left";
  t += ", " + std::to_string(r.remaining.size()) + " left:";
  for (int k = 0; k < contact::kRemainReasonCount; ++k)
    if (r.remaining_by_reason[std::size_t(k)] > 0)
      t += " " + std::to_string(r.remaining_by_reason[std::size_t(k)]) + " " +
           std::string(contact::remain_reason_name(contact::RemainReason(k)));
  return t;
}

void PenetrationPanel::draw(const std::optional<JobProgress>& job, const char* unit) {
  if (!ImGui::CollapsingHeader("Penetrations", ImGuiTreeNodeFlags_DefaultOpen)) return;
  // The text boxes edit the settings' expressions; empty boxes mean all (parts, against) and none.
  for (auto [label, buf, text] : {std::tuple{"parts##pen", parts_, &settings.parts},
                                  std::tuple{"against##pen", against_, &settings.against},
                                  std::tuple{"exclude##pen", exclude_, &settings.exclude}}) {
    if (*text != buf) std::snprintf(buf, 256, "%s", text->c_str());  // set from outside (actions)
    if (ImGui::InputTextWithHint(label, "all parts", buf, 256)) *text = buf;
    note_item(probe, label);
  }
  min_depth_ = float(settings.min_depth);
  if (ImGui::InputFloat("min depth##pen", &min_depth_, 0, 0, "%.3g")) settings.min_depth = std::max(0.0f, min_depth_);
  ImGui::Checkbox("within one part##pen", &settings.within_part);
  ImGui::InputInt("fix iterations##pen", &settings.max_iterations);
  settings.max_iterations = std::clamp(settings.max_iterations, 1, contact::kMaxFixIterations);
  ImGui::Checkbox("allow worse elements##pen", &settings.allow_worse);
  ImGui::BeginDisabled(job.has_value());
  if (ImGui::Button("check##pen")) request({.kind = PenetrationRequest::Kind::kCheck});
  note_item(probe, "check");
  ImGui::SameLine();
  if (ImGui::Button("fix##pen")) request({.kind = PenetrationRequest::Kind::kFix});
  note_item(probe, "fix");
  ImGui::EndDisabled();
  if (job) {
    ImGui::ProgressBar(float(job->fraction), ImVec2(-1, 0), job->text.c_str());
    if (ImGui::Button(job->cancelling ? "cancelling...##pen" : "cancel##pen")) request({.kind = PenetrationRequest::Kind::kCancel});
    note_item(probe, "cancel");
  }
  if (!list) return;
  if (ImGui::Checkbox("depth colour map##pen", &map_shown)) request({.kind = PenetrationRequest::Kind::kShowMap, .show = map_shown});
  note_item(probe, "map");
  ImGui::TextWrapped("%s%s", list->summary.c_str(), stale ? " (before the last edit: check again)" : "");
  for (const std::string& p : list->parts_without_thickness) ImGui::TextWrapped("not checked, no thickness: %s", p.c_str());
  if (!list->pairs.empty() && ImGui::TreeNodeEx("part pairs##pen", ImGuiTreeNodeFlags_DefaultOpen)) {
    for (std::size_t i = 0; i < list->pairs.size(); ++i) {
      const PenetrationPairRow& r = list->pairs[i];
      const std::string text = r.text + ": " + std::to_string(r.nodes) + " nodes, " + std::to_string(r.edges) + " edges, " +
                               std::to_string(r.perforations) + " perf., max " + number(r.max_depth) + " " + unit +
                               "##pair" + std::to_string(i);
      if (ImGui::Selectable(text.c_str())) request({.kind = PenetrationRequest::Kind::kFlyTo, .node = r.node});
      note_item(probe, ("pair " + std::to_string(i)).c_str());
    }
    ImGui::TreePop();
  }
  if (!list->worst.empty() && ImGui::TreeNodeEx("worst nodes##pen", ImGuiTreeNodeFlags_DefaultOpen)) {
    for (std::size_t i = 0; i < list->worst.size(); ++i) {
      const PenetrationNodeRow& r = list->worst[i];
      const std::string text = (r.perforated ? "PERFORATED " : "") + number(r.depth) + " " + unit + "  " + r.text +
                               "##worst" + std::to_string(i);
      if (ImGui::Selectable(text.c_str())) request({.kind = PenetrationRequest::Kind::kFlyTo, .node = r.node});
      note_item(probe, ("worst " + std::to_string(i)).c_str());
    }
    ImGui::TreePop();
  }
}

}  // namespace mw::editor
