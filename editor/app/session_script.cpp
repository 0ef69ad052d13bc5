// The session's steps as an edit script. See session_script.h.
#include "editor/app/session_script.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <system_error>
#include <variant>

#include "core/deform/weights.h"
#include "core/edit/history.h"
#include "core/edit/journal.h"
#include "core/edit/relax_operation.h"
#include "core/edit/script.h"
#include "core/io/output_files.h"
#include "core/model/rigid.h"

namespace mw::editor {
namespace {

using nlohmann::json;

json vec(const Vec3& v) { return json::array({v.x, v.y, v.z}); }

// The document's feature settings as relax's fields (crease, corner, no_part_borders).
void feature_fields(const edit::Document& doc, json& op) {
  const features::FeatureParams& f = doc.feature_params();
  op["crease"] = f.crease_angle_deg;
  op["corner"] = f.corner_angle_deg;
  if (!f.part_borders) op["no_part_borders"] = true;
}

// For a step whose changes are node flags only (selection, lock bits; named sets left aside:
// they do not change the model's nodes or shells), the ops giving the same flags: the
// selection after it by labels, the locks it added and removed. Empty when the step changes
// anything else, or a label cannot be written.
std::vector<std::string> flag_ops(const Model& model, const edit::Edit& e, std::span<const std::uint8_t> flags_after) {
  bool selection = false;
  std::vector<std::uint8_t> locked(model.nodes.size(), 0), unlocked(model.nodes.size(), 0);
  bool any_lock = false, any_unlock = false;
  for (const edit::Change& c : e.changes) {
    if (std::holds_alternative<edit::SetNamedSet>(c)) continue;
    const auto* f = std::get_if<edit::SetNodeFlags>(&c);
    if (!f) return {};
    for (std::size_t i = 0; i < f->nodes.size(); ++i) {
      const std::uint8_t changed = f->old_flags[i] ^ f->new_flags[i];
      if (changed & ~std::uint8_t(kNodeSelected | kNodeLocked)) return {};
      selection = selection || (changed & kNodeSelected);
      if (changed & kNodeLocked) {
        const std::uint32_t n = f->nodes[i].value;
        if (n >= model.nodes.size()) return {};
        if (f->new_flags[i] & kNodeLocked) locked[n] = 1, any_lock = true;
        else unlocked[n] = 1, any_unlock = true;
      }
    }
  }
  std::vector<std::string> ops;
  if (selection) {
    std::vector<std::uint8_t> mask(flags_after.size());
    for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = (flags_after[i] & kNodeSelected) ? 1 : 0;
    const std::optional<std::string> expr = node_label_expression(model, mask);
    if (!expr) return {};
    ops.push_back(select_op_json(*expr));
  }
  for (int pass = 0; pass < 2; ++pass) {
    if (!(pass == 0 ? any_lock : any_unlock)) continue;
    const std::optional<std::string> expr = node_label_expression(model, pass == 0 ? locked : unlocked);
    if (!expr) return {};
    json op;
    op["op"] = pass == 0 ? "lock" : "unlock";
    op["expr"] = *expr;
    ops.push_back(op.dump());
  }
  return ops;
}

}  // namespace

void SessionRecorder::start(const edit::Document& doc) {
  start_state_ = doc.history().current_state();
  started_ = true;
  ops_.clear();
}

void SessionRecorder::record(const edit::Document& doc, std::vector<std::string> ops) {
  if (!doc.can_undo()) return;
  refusals_.erase(doc.history().undo_step().id);
  ops_[doc.history().undo_step().id] = std::move(ops);
}

void SessionRecorder::refuse(const edit::Document& doc, std::string reason) {
  if (!doc.can_undo()) return;
  ops_.erase(doc.history().undo_step().id);
  refusals_[doc.history().undo_step().id] = std::move(reason);
}

const std::string* SessionRecorder::refusal_of(std::uint64_t step_id) const {
  const auto it = refusals_.find(step_id);
  return it == refusals_.end() ? nullptr : &it->second;
}

const std::vector<std::string>* SessionRecorder::ops_of(std::uint64_t step_id) const {
  const auto it = ops_.find(step_id);
  return it == ops_.end() ? nullptr : &it->second;
}

SessionExport session_script(const edit::Document& doc, const SessionRecorder& recorder) {
  SessionExport out;
  const edit::History& h = doc.history();
  // From the recorder's start (normally the deck as opened) to the current state.
  std::size_t first = 0;
  if (const std::optional<std::size_t> pos = h.state_position(recorder.start_state())) {
    first = *pos;
  } else {
    out.missing.push_back("the steps before the oldest kept one (dropped from the history): the script starts later "
                          "than the deck as opened");
  }
  // Steps nobody recorded that only change node selection or lock flags map to select / lock
  // ops from the flags after them: walking back from the current flags through the steps'
  // old flags gives each step's result (O(nodes) per such step).
  const Model& model = doc.model();
  std::vector<std::vector<std::string>> derived(h.cursor());
  {
    std::vector<std::uint8_t> flags = model.nodes.flags;
    for (std::size_t k = h.cursor(); k-- > first;) {
      const edit::HistoryStep& step = h.steps()[k];
      if (!recorder.ops_of(step.id) && !recorder.refusal_of(step.id)) derived[k] = flag_ops(model, step.edit, flags);
      for (auto c = step.edit.changes.rbegin(); c != step.edit.changes.rend(); ++c)
        if (const auto* f = std::get_if<edit::SetNodeFlags>(&*c))
          for (std::size_t i = 0; i < f->nodes.size(); ++i)
            if (f->nodes[i].value < flags.size()) flags[f->nodes[i].value] = f->old_flags[i];
    }
  }
  json ops = json::array();
  for (std::size_t k = first; k < h.cursor(); ++k) {
    const edit::HistoryStep& step = h.steps()[k];
    const std::vector<std::string>* recorded = recorder.ops_of(step.id);
    if (!recorded && !derived[k].empty()) recorded = &derived[k];
    if (!recorded) {
      const std::string* why = recorder.refusal_of(step.id);
      out.missing.push_back("step " + std::to_string(k + 1) + " (" + step.edit.description +
                            "): " + (why ? *why : std::string("no script operation for this kind of step")));
      continue;
    }
    for (const std::string& text : *recorded) ops.push_back(json::parse(text));
    out.operations += recorded->size();
    ++out.steps;
  }
  // One operation a line: the file reads (and diffs) as the list of steps it is.
  const std::vector<io::SourceFile>& files = doc.deck().source.files;
  const std::string comment = "meshwright-editor session: " + std::to_string(out.steps) + " steps of " +
                              (files.empty() ? std::string("the model") : files.front().path.filename().string()) +
                              " (replay on the deck as opened)";
  out.text = "{\n  \"version\": 1,\n  \"preset\": \"crash\",\n  \"comment\": " + json(comment).dump() +
             ",\n  \"operations\": [";
  for (std::size_t i = 0; i < ops.size(); ++i) out.text += (i ? ",\n    " : "\n    ") + ops[i].dump();
  out.text += ops.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return out;
}

Status write_session_script(const edit::Document& doc, const std::filesystem::path& path, const std::string& text) {
  if (path.empty()) return make_error(ErrorCode::kInvalidArgument, "session script: no file name given");
  const std::optional<io::FileId> target = io::file_id(path);
  io::WritePolicy policy;
  for (const io::SourceFile& f : doc.deck().source.files) {
    if (const std::optional<io::FileId> id = io::file_id(f.path)) policy.inputs.push_back(*id);
    const std::filesystem::path journal = edit::journal_path_for(f.path);
    if (path.lexically_normal() == journal.lexically_normal() || (target && target == io::file_id(journal)))
      return make_error(ErrorCode::kInvalidArgument, "session script: " + path.string() + " is the document's journal");
  }
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    return make_error(ErrorCode::kInvalidArgument, "session script: " + path.string() + " is a directory");
  return io::write_output_file(path, text, policy);
}

std::optional<std::string> node_label_expression(const Model& model, std::span<const std::uint8_t> mask) {
  std::vector<Label> labels;
  for (std::size_t i = 0; i < mask.size() && i < model.nodes.size(); ++i)
    if (mask[i]) labels.push_back(model.nodes.label[i]);
  if (labels.empty()) return "none";
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  if (labels.front() <= 0) return std::nullopt;  // "-5" would read as a range
  std::string out;
  for (std::size_t b = 0; b < labels.size();) {
    std::size_t e = b;
    while (e + 1 < labels.size() && labels[e + 1] == labels[e] + 1) ++e;
    if (!out.empty()) out += ", ";
    out += std::to_string(labels[b]);
    if (e > b) out += "-" + std::to_string(labels[e]);
    b = e + 1;
  }
  return out;
}

std::vector<std::string> release_ops(const edit::Document& doc, const ReleaseReport& r) {
  if (!r.recipe.applied) return {};
  const DeformRecipe& c = r.recipe;
  const Model& m = doc.model();
  json op;
  op["op"] = "deform";
  const std::optional<std::string> region = node_label_expression(m, c.region);
  if (!region) return {};  // no expression names it: the step is reported as not scriptable
  op["select"] = *region;
  op["motion"] = std::string(deform::motion_name(c.motion.kind));
  if (c.grab && c.grab->value < m.nodes.size()) op["grab"] = m.nodes.label[c.grab->value];
  switch (c.motion.kind) {
    case deform::MotionKind::kTranslate:
    case deform::MotionKind::kSlide: op["vector"] = vec(c.motion.vector); break;
    case deform::MotionKind::kNormal: op["distance"] = c.motion.distance; break;
    case deform::MotionKind::kRotate:
      op["axis"] = {{"point", vec(c.motion.axis_point)}, {"direction", vec(c.motion.axis_direction)}};
      op["angle"] = c.motion.angle_deg;
      break;
  }
  const deform::WeightParams& w = c.panel.weights;
  op["basis"] = std::string(deform::basis_name(w.basis));
  op["plateau"] = w.plateau;
  op["sigma"] = w.sigma;
  op["damping"] = w.damping_width;
  op["free_ends"] = c.panel.free_ends;
  if (c.panel.one_directional) op["one_direction"] = vec(c.panel.direction);
  std::vector<std::string> ops = {op.dump()};
  if (r.relaxed) {
    json relax;
    relax["op"] = "relax-local";
    relax["merge"] = true;
    relax["margin"] = c.panel.relax_margin;
    feature_fields(doc, relax);
    ops.push_back(relax.dump());
  }
  return ops;
}

std::optional<std::string> relax_op_json(const edit::Document& doc, const relax::RelaxParams& params, bool selection_only,
                                         std::string* why) {
  // What relax's fields cannot say is refused rather than written differently.
  const relax::RelaxParams defaults = edit::relax_params(edit::RelaxOp{});
  auto refuse = [&](const char* what) -> std::optional<std::string> {
    if (why) *why = what;
    return std::nullopt;
  };
  if (params.features.in_line_turn_deg != defaults.features.in_line_turn_deg) return refuse("an in-line angle relax has no field for");
  if (!params.project) return refuse("relaxation without projection (no relax field)");
  if (params.rest_length != defaults.rest_length || params.polish != defaults.polish || params.guard != defaults.guard ||
      params.tolerance != defaults.tolerance || params.move_cap != defaults.move_cap ||
      params.polish_cap != defaults.polish_cap || params.move_cap_length != defaults.move_cap_length ||
      params.guard_holds_passing != defaults.guard_holds_passing ||
      params.guard_ignores_part_wide_failures != defaults.guard_ignores_part_wide_failures ||
      params.relax_coarse_parts != defaults.relax_coarse_parts)
    return refuse("relaxation settings other than relax's defaults");
  json op;
  op["op"] = "relax";
  op["select"] = selection_only ? "selected" : "all";
  op["crease"] = params.features.crease_angle_deg;
  op["corner"] = params.features.corner_angle_deg;
  if (!params.features.part_borders) op["no_part_borders"] = true;
  if (params.method == relax::Method::kHierarchical) op["hierarchical"] = true;
  if (params.seed != kNoIndex && params.seed < doc.model().nodes.size()) op["seed"] = doc.model().nodes.label[params.seed];
  op["max_iter"] = params.max_iterations;
  return op.dump();
}

std::string select_op_json(const std::string& expression, const std::string& mode, const std::string& target) {
  json op;
  op["op"] = "select";
  op["expr"] = expression;
  if (mode != "replace") op["mode"] = mode;
  if (target != "nodes") op["target"] = target;
  return op.dump();
}

}  // namespace mw::editor
