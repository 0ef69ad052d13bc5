// The penetration panel (issues #16, #17): which parts are checked against which (selection
// expressions), a minimum depth; "check" runs core/contact's check on the worker and lists the
// result per part pair and per worst node (a click flies the view there), with the depth
// colour map (editor/common/fields.h penetration_field: perforated regions striped); "fix"
// runs core/contact/penetration_fix on the worker with progress and cancel, and its result
// lands as one undo step through the document.
//
// The panel only requests (PenetrationPanel::take_requests); the editor starts the jobs
// (editor_penetration.cpp). The logic without ImGui (penetration_options, penetration_list,
// the two jobs) is what tests/editor/test_penetration_panel.cpp drives.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/base/index.h"
#include "core/base/result.h"
#include "core/contact/penetration.h"
#include "core/contact/penetration_fix.h"
#include "core/edit/document.h"
#include "core/quality/criteria.h"
#include "editor/app/item_probe.h"
#include "editor/app/worker.h"

namespace mw::editor {

struct PenetrationSettings {
  std::string parts, against, exclude;  // selection expressions (whole parts); empty: all, all, none
  double min_depth = 0;                 // deck length unit: the check's filter and the fix's tolerance
  bool within_part = false;             // also between non-neighbouring shells of one part
  int max_iterations = 10;              // of the fix
  bool allow_worse = false;             // the fix may make passing shells fail (folds still held back)
};

// The check's options for `settings` on `model`: the expressions resolved to parts
// (fields::parts_named). Errors name the box ("against: ...") and what is wrong.
Result<contact::PenetrationOptions> penetration_options(const Model& model, const PenetrationSettings& settings);

// One row per part pair: "1 hat rail -> 2 closing plate", counts and the deepest, where to fly.
struct PenetrationPairRow {
  contact::PartIndex part, other_part;
  std::string text;
  std::size_t nodes = 0, edges = 0, perforations = 0;
  double max_depth = 0;  // deck length unit
  NodeIndex node;        // the deepest node (an edge contact: its edge's first node)
};
// One row per penetrating node, deepest first (perforated nodes first of all).
struct PenetrationNodeRow {
  NodeIndex node;
  std::string text;  // "node 1234 (part 1) into shell 567 (part 2)"
  double depth = 0;
  bool perforated = false;
};
struct PenetrationList {
  std::vector<PenetrationPairRow> pairs;
  std::vector<PenetrationNodeRow> worst;  // at most `worst_rows`
  std::string summary;                    // "1840 nodes in 2 part pairs, deepest 0.2 mm, 0 perforations"
  std::vector<std::string> parts_without_thickness;  // "3 dummy" ...: reported, not checked
};
PenetrationList penetration_list(const Model& model, const contact::PenetrationReport& report, const char* unit,
                                 std::size_t worst_rows = 20);

// The check as a job over `model` (which must not change while it runs: the document's,
// with edits refused meanwhile). The outcome's result holds a
// std::shared_ptr<const contact::PenetrationReport>; no edit.
Worker::Function penetration_check_job(const Model& model, contact::PenetrationOptions options);

// The fix as a job on `doc` (its topology prepared here, on the calling UI thread; the job
// reads the model only): contact::fix_penetrations with `params` (params.criteria ignored:
// `criteria` is copied into the job; lock/unlock spans must be empty), progress per iteration,
// cancel between iterations. kDone: the outcome's edit moves the nodes ("fix penetrations",
// one undo step) and its result holds a std::shared_ptr<const contact::FixResult>; a cancelled
// fix is kCancelled with no edit (the model stays bit for bit).
Worker::Function penetration_fix_job(edit::Document& doc, contact::FixParams params, quality::Criteria criteria);

// The fix's parameters for `settings`: the check's options, min_depth as the tolerance, the
// iteration limit and allow_worse; the other FixParams at their defaults.
Result<contact::FixParams> penetration_fix_params(const Model& model, const PenetrationSettings& settings);

// "fix: clean after 2 iterations, 964 nodes moved (largest 0.24 mm), nothing left" or what remains and why.
std::string fix_summary(const contact::FixResult& r, const char* unit);

struct PenetrationRequest {
  enum class Kind : std::uint8_t { kCheck, kFix, kCancel, kFlyTo, kShowMap } kind = Kind::kCheck;
  NodeIndex node = {};  // kFlyTo
  bool show = true;     // kShowMap: the depth colour map on or off
};

class PenetrationPanel {
 public:
  PenetrationSettings settings;
  std::optional<PenetrationList> list;  // the last check's, shown until the next
  bool stale = false;                   // the model changed since that check
  bool map_shown = false;
  ItemProbe* probe = nullptr;

  // The panel's section. `job`: the worker's progress when it runs a job (check and fix are off
  // meanwhile, cancel cancels it); `unit`: the deck's length unit name.
  void draw(const std::optional<JobProgress>& job, const char* unit);
  std::vector<PenetrationRequest> take_requests() { return std::exchange(requests_, {}); }
  void request(PenetrationRequest r) { requests_.push_back(r); }

 private:
  std::vector<PenetrationRequest> requests_;
  char parts_[256] = {}, against_[256] = {}, exclude_[256] = {};  // the text boxes
  float min_depth_ = 0;
};

}  // namespace mw::editor
