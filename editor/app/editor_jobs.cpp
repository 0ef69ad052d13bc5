// The editor's long operations and the relaxation panel's side of the frame loop: jobs started
// on the worker (editor/app/worker.h), their outcome applied through the document once per
// frame, the relaxation's colour maps, and the --actions steps of the relaxation panel. See
// editor.h and relax_panel.h.
#include "editor/app/editor.h"

#include <imgui.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <string>
#include <variant>

namespace mw::editor {

bool Editor::job_blocks_editing() {
  const std::optional<JobProgress> p = worker_.progress();
  if (!p || !worker_.blocks_edits()) return false;
  ui_.status = p->name + " is running (" + std::to_string(int(p->fraction * 100)) +
               " %): wait for it to finish or cancel it";
  return true;
}

void Editor::start_relax(bool wait) {
  if (editing_blocked()) return;
  edit::Document& d = doc_->doc;
  Result<RelaxSetup> setup = relax_setup(d, relax_panel_.settings, relax_panel_.picked);
  if (!setup) {
    ui_.status = setup.error().to_string();
    return;
  }
  if (worker_.busy() && !worker_.blocks_edits()) {
    // A follow-up of the last relaxation (its distance map) would be stale now: dropped.
    worker_.cancel();
    worker_.wait();
    poll_worker();
  }
  // Judged by the document's criteria (the crash preset scaled to the deck's unit, or what the
  // quality panel chose), as `meshwright relax` judges by its scaled preset: relax's own default
  // is the preset in mm, wrong for a deck in metres or inches.
  setup->params.criteria = &doc_->criteria;
  const std::size_t rigid_locked = setup->rigid_locked;
  const std::uint64_t before = d.history().current_state();
  // The session script's relax op (editor_shell.cpp): known now, recorded once the step is applied.
  // (nullopt for settings no relax field states: the step is then named as not scriptable.)
  std::optional<std::string> script_op = relax_op_json(d, setup->params, relax_panel_.settings.selection_only);
  const bool judged_alike = script_judges_alike(setup->params.criteria);
  auto finished = [this, rigid_locked, before, script_op, judged_alike](JobOutcome& o) {
    if (o.state == JobOutcome::State::kCancelled) {
      ui_.status = o.message.empty() ? "relaxation cancelled: the model is unchanged" : o.message;
      return;
    }
    if (o.state == JobOutcome::State::kFailed || !o.apply_error.empty()) {
      ui_.status = o.state == JobOutcome::State::kFailed ? o.message : "not applied: " + o.apply_error;
      return;
    }
    const relax::RelaxStats* stats = std::any_cast<relax::RelaxStats>(&o.result);
    edit::Document& doc = doc_->doc;
    const std::size_t moved = o.applied ? edit::moved_nodes(doc.history().undo_step().edit).size() : 0;
    ui_.status = "relaxed: " + std::to_string(moved) + " nodes moved, " +
                 std::to_string(stats ? stats->iterations : 0) + " iterations, " +
                 std::to_string(stats ? stats->inversions_prevented : 0) + " folding steps refused" +
                 (rigid_locked > 0 ? ", " + std::to_string(rigid_locked) + " nodes of rigid parts locked" : "") +
                 (o.applied ? " (Ctrl+Z undoes)" : "");
    if (const std::size_t nl = o.message.find('\n'); nl != std::string::npos) ui_.status += o.message.substr(nl);
    dirty_field_ = true;
    if (!o.applied) return;
    if (script_op && judged_alike) record_step({*script_op}, nullptr);
    else session_.refuse(doc, script_op ? "the relaxation judged with criteria a script cannot name" : "relaxation settings no relax field states");
    // The colour maps of this relaxation: its displacement now, the distances on the worker.
    RelaxMaps maps;
    maps.before_state = before;
    maps.after_state = doc.history().current_state();
    const edit::Edit& step = doc.history().undo_step().edit;
    maps.displacement = displacement_map(step, doc.model().nodes.size(), &maps.max_displacement);
    Model old = doc.model();
    for (const edit::Change& c : step.changes) {
      if (const auto* mv = std::get_if<edit::MoveNodes>(&c)) {
        for (std::size_t k = 0; k < mv->nodes.size(); ++k) {
          const std::uint32_t n = mv->nodes[k].value;
          old.nodes.x[n] = mv->old_x[k], old.nodes.y[n] = mv->old_y[k], old.nodes.z[n] = mv->old_z[k];
        }
      }
    }
    const Nodes& now = doc.model().nodes;
    maps.distance_pending = worker_.start(
        "distance to the surface before the relaxation",
        distance_job(std::move(old), now.x, now.y, now.z, maps.displacement),
        [this, after = maps.after_state](JobOutcome& dist) {
          if (!relax_maps_ || relax_maps_->after_state != after) return;  // another relaxation since
          relax_maps_->distance_pending = false;
          if (auto* v = std::any_cast<std::vector<float>>(&dist.result)) {
            relax_maps_->distance = std::move(*v);
            relax_maps_->max_distance = 0;
            for (float x : relax_maps_->distance) relax_maps_->max_distance = std::max(relax_maps_->max_distance, x);
            if (relax_panel_.shown == RelaxMap::kDistance) show_relax_map(RelaxMap::kDistance);
          }
        },
        /*reads_document=*/false);
    relax_maps_ = std::move(maps);
    if (relax_panel_.shown != RelaxMap::kNone) show_relax_map(relax_panel_.shown);
  };
  if (!worker_.start(setup->label, relax_job(d, setup->params), finished)) {
    ui_.status = "another operation is running: wait for it or cancel it";
    return;
  }
  ui_.status = setup->label + " started (the worker; cancel in the relaxation panel)";
  if (wait) {
    worker_.wait();
    poll_worker();
  }
}

void Editor::poll_worker() {
  if (doc_ && !hold_jobs_) worker_.poll(&doc_->doc);
}

void Editor::show_relax_map(RelaxMap map) {
  relax_panel_.shown = map;
  if (map == RelaxMap::kNone || !relax_maps_) {
    if (ui_.field == FieldChoice::kRelaxMap) ui_.field = FieldChoice::kPart;
    relax_panel_.shown = RelaxMap::kNone;
  } else {
    ui_.field = FieldChoice::kRelaxMap;
    const float top = map == RelaxMap::kDistance ? relax_maps_->max_distance : relax_maps_->max_displacement;
    relax_panel_.range[0] = 0, relax_panel_.range[1] = top > 0 ? top : 1.0f;
  }
  dirty_field_ = true;
}

void Editor::relax_map_values(const Shown& shown, std::vector<float>& values) const {
  values.assign(shown.model().nodes.size(), 0.0f);
  // The map belongs to the state right after the relaxation; elsewhere (undone, other edits) zero.
  if (&shown != &*doc_ || !relax_maps_ || doc_->doc.history().current_state() != relax_maps_->after_state) return;
  const std::vector<float>& v =
      relax_panel_.shown == RelaxMap::kDistance ? relax_maps_->distance : relax_maps_->displacement;
  std::copy_n(v.begin(), std::min(v.size(), values.size()), values.begin());
}

std::string Editor::relax_map_title() const {
  const std::string unit = std::string(" [") + unit_name(doc_->units.length) + "]";
  if (relax_panel_.shown == RelaxMap::kDistance) return "distance to the surface before the relaxation" + unit;
  return "displacement by the relaxation" + unit;
}

void Editor::draw_relax_panel() {
  const std::optional<JobProgress> job = worker_.progress();
  relax_panel_.draw(job, relax_maps_ ? &*relax_maps_ : nullptr, unit_name(doc_->units.length));
  for (const RelaxRequest& r : relax_panel_.take_requests()) {
    if (r.kind == RelaxRequest::Kind::kStart) start_relax(false);
    else if (r.kind == RelaxRequest::Kind::kCancel) worker_.cancel();
    else show_relax_map(r.map);
  }
}

bool Editor::run_relax_action(const std::string& action) {
  if (action == "relax-panel:full" || action == "relax-panel:hierarchical") {
    relax_panel_.settings.method = action.ends_with("full") ? relax::Method::kFull : relax::Method::kHierarchical;
    ui_.status = "relaxation method: " + action.substr(12);
  } else if (action == "relax-panel:selection:on" || action == "relax-panel:selection:off") {
    relax_panel_.settings.selection_only = action.ends_with(":on");
    ui_.status = std::string("relax the selected nodes only: ") + (relax_panel_.settings.selection_only ? "on" : "off");
  } else if (action.starts_with("relax-panel:iterations:") || action.starts_with("relax-panel:crease:")) {
    const std::string v = action.substr(action.rfind(':') + 1);
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (v.empty() || end != v.c_str() + v.size() || !(x >= 0 && x <= 1e9)) {
      ui_.status = "bad number in " + action;
    } else if (action.starts_with("relax-panel:iterations:")) {
      relax_panel_.settings.max_iterations = std::max(1, int(x));
      ui_.status = "iteration limit " + std::to_string(relax_panel_.settings.max_iterations);
    } else {
      relax_panel_.settings.crease_angle_deg = x;
      ui_.status = "crease angle " + v + " deg";
    }
  } else if (action == "relax-start") {
    start_relax(false);
  } else if (action == "relax-cancel") {
    const std::optional<JobProgress> p = worker_.progress();
    ui_.status = p ? "cancelling " + p->name : "no operation to cancel";
    worker_.cancel();
  } else if (action == "jobs-hold:on" || action == "jobs-hold:off") {
    // Scripts only: a finished job is kept unapplied, as if still running, so that a script can
    // cancel it or try edits meanwhile whatever the machine's speed.
    hold_jobs_ = action.ends_with(":on");
    ui_.status = hold_jobs_ ? "finished jobs are held (not applied)" : "finished jobs are applied";
  } else if (action == "wait-idle") {
    // Every job to its end, the follow-ups (the distance map after a relaxation) included.
    hold_jobs_ = false;
    for (int k = 0; k < 8 && worker_.busy(); ++k) {
      worker_.wait();
      poll_worker();
    }
  } else if (action == "relax-map:displacement" || action == "relax-map:distance" || action == "relax-map:none") {
    const RelaxMap m = action.ends_with("displacement") ? RelaxMap::kDisplacement
                       : action.ends_with("distance")   ? RelaxMap::kDistance
                                                        : RelaxMap::kNone;
    if (m != RelaxMap::kNone && !relax_maps_) ui_.status = "no relaxation to show yet";
    else show_relax_map(m), ui_.status = m == RelaxMap::kNone ? "relaxation map off" : relax_map_title();
  } else {
    return false;
  }
  return true;
}

}  // namespace mw::editor
