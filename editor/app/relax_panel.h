// The relaxation panel (issue #16): crease angle, full or hierarchical (seed: the picked node or
// the worst element), restricted to the document's node selection, iteration limit; a progress
// bar and cancel while the worker relaxes; afterwards the displacement and distance-to-original
// colour maps with their range.
//
// The panel only requests (RelaxPanel::take_requests); the editor starts the job on the worker
// (editor/app/worker.h) with relax_setup's parameters and the frame loop applies the finished
// edit through the document. relax_setup is the logic without ImGui: what a relaxation with the
// panel's settings is, so tests compare it with edit::relax_edit called directly.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/base/index.h"
#include "core/base/result.h"
#include "core/edit/document.h"
#include "core/relax/relax.h"
#include "editor/app/item_probe.h"
#include "editor/app/worker.h"

namespace mw::editor {

struct RelaxSettings {
  double crease_angle_deg = features::FeatureParams{}.crease_angle_deg;  // degrees
  relax::Method method = relax::Method::kFull;
  bool selection_only = false;  // only the document's selected nodes move
  int max_iterations = relax::RelaxParams{}.max_iterations;
};

// What relax gets for `settings` on `doc`: the document's feature parameters with the crease
// angle, rigid parts and bodies held (core/model/rigid.h, as `meshwright relax` and the editor's
// R did), the node selection when selection_only, the hierarchical seed (`picked` when given,
// else kNoIndex: relax's worst element among the movable nodes), the iteration limit.
// params.movable points into `movable` (empty: every node). Errors (kInvalidArgument): an empty
// selection with selection_only, a crease angle outside 0..180, an iteration limit below 1, a
// picked node outside the model or not movable.
struct RelaxSetup {
  relax::RelaxParams params;
  std::vector<std::uint8_t> movable;
  std::size_t rigid_locked = 0;  // nodes rigid parts or bodies hold
  std::size_t selected = 0;      // selected nodes (selection_only)
  std::string label;             // "relaxation" or "hierarchical relaxation (seed node 123)"
};
Result<RelaxSetup> relax_setup(edit::Document& doc, const RelaxSettings& settings, std::optional<NodeIndex> picked);

// A colour map after a relaxation, per node (deck length unit).
enum class RelaxMap : std::uint8_t {
  kNone,
  kDisplacement,  // how far each node moved in the relaxation
  kDistance,      // distance from each node to the surface before the relaxation
};

struct RelaxRequest {
  enum class Kind : std::uint8_t { kStart, kCancel, kShowMap } kind = Kind::kStart;
  RelaxMap map = RelaxMap::kNone;  // kShowMap
};

// The colour maps' data, kept by the editor after a relaxation.
struct RelaxMaps {
  std::uint64_t before_state = 0, after_state = 0;  // history states around the relaxation
  std::vector<float> displacement;                   // per node
  std::vector<float> distance;                       // per node; empty until the distance job ran
  float max_displacement = 0, max_distance = 0;
  bool distance_pending = false;
};

class RelaxPanel {
 public:
  RelaxSettings settings;
  std::optional<NodeIndex> picked;  // the editor's last picked node (the hierarchical seed)
  RelaxMap shown = RelaxMap::kNone;
  float range[2] = {0, 1};  // the map's colour range (deck length unit)
  ItemProbe* probe = nullptr;
  bool scroll_into_view = false;  // the next draw scrolls the side panel to this section (show-panel:relax)

  // The panel's section. `job`: the worker's progress when it runs a job (any job: the start
  // button is off meanwhile, the cancel button cancels it); `maps`: the last relaxation's
  // colour maps, if any; `unit`: the deck's length unit name.
  void draw(const std::optional<JobProgress>& job, const RelaxMaps* maps, const char* unit);
  std::vector<RelaxRequest> take_requests() { return std::exchange(requests_, {}); }
  void request(RelaxRequest r) { requests_.push_back(r); }

 private:
  std::vector<RelaxRequest> requests_;
};

// The per-node displacement of the relaxation from the moved nodes' old and new positions
// (the step's MoveNodes), zero elsewhere; node_count entries.
std::vector<float> displacement_map(const edit::Edit& step, std::size_t node_count, float* max_value);

// A job computing each node's distance to the surface of `before` (a model copy at the positions
// before the relaxation) from `after_x/y/z` (every node's position now), searched within the
// node's displacement plus a small slack: the outcome's result holds a std::vector<float>.
Worker::Function distance_job(Model before, std::vector<double> after_x, std::vector<double> after_y,
                              std::vector<double> after_z, std::vector<float> displacement);

}  // namespace mw::editor
