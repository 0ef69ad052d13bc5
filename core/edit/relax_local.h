// Relaxation after release (issue #15): the hierarchical relaxation of a region (what a
// deformation moved) plus a margin of element rings, as an operation on the document, in time
// proportional to the region rather than to the model; and folding it into the step before (the
// deformation), so deform + relax is one undo step.
//
// Why a local model: relax() runs feature detection, surface fitting, the spring system, the
// quality polish and the acceptance guard over whole-model arrays (a 1e6-element model costs
// about a second before the first spring step, whatever the movable set). relax_local_edit
// copies the shells around the region into a small model and relaxes that instead. The copy
// keeps every shell of every node within two element rings of the movable nodes (and the
// nodes of those shells, fixed), in the model's order, so whatever relax() computes for a
// movable node and its neighbours (feature bits, the "in line" rule, node kinds, patches,
// spring rows, fans, the worst-element seed, the guard's criteria) sees exactly the shells it
// would see in the whole model: the result equals relax() over the whole model with `movable`
// = region + margin, bit for bit (tests/edit/test_relax_local.cpp), except for two part-wide
// judgements that look at the shells of the copy only (RelaxParams::relax_coarse_parts' "part
// too coarse" and guard_ignores_part_wide_failures' "most shells of the part fail").
//
// The surface: by default features and surface patches are found and fitted from the current
// positions (those after the deformation), not the document's surface as opened: after a
// deformation the intended shape is the deformed one, and projecting onto the surface as opened
// would press the crimp flat again. LocalSurface::kOriginal takes the document's instead.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/base/index.h"
#include "core/base/result.h"
#include "core/edit/document.h"
#include "core/edit/edit.h"
#include "core/relax/relax.h"

namespace mw::edit {

// The surface and feature lines relax-local keeps nodes on.
enum class LocalSurface : std::uint8_t {
  kCurrent,   // found and fitted from the current positions (after a deformation: its shape)
  kOriginal,  // the document's, from the positions as opened (Document::features(),
              // original_surface()): relaxing noise back onto where CAD put the surface
};

struct LocalRelaxStats {
  relax::RelaxStats relax;           // relax()'s statistics on the local model (over several pieces: counts summed,
                                     // iterations and moves the largest, converged when every piece did, seed the
                                     // first piece's); seed and max_move_ratio_node are model node indices
  std::size_t region_nodes = 0;      // nodes of the region given
  std::size_t pieces = 0;            // hierarchical runs: one per piece of region + margin the springs couple
  std::size_t movable_nodes = 0;     // region + margin (before locks, corners and fixed kinds)
  std::size_t local_nodes = 0;       // nodes of the local model (movable ones and the fixed ones around them)
  std::size_t local_shells = 0;      // shells of the local model
  double extract_seconds = 0;        // rings and the local model's copy
  double topology_seconds = 0;       // topology of the local model
  double relax_seconds = 0;          // relax() on the local model (features, surface, springs, polish, guard)
  double seconds = 0;                // the whole call, the edit built
};

// Relaxes the nodes of `region` (model node indices, any order, duplicates allowed; or a mask,
// one byte per node) and every node within `margin_rings` element rings of it (nodes sharing a
// shell with a node of the ring inside), and nothing else. `params` as for relax_edit (method,
// tolerance, caps, polish, guard, criteria); the default there is the full method: pass
// Method::kHierarchical for the paper's interactive relaxation, whose seed is params.seed (a
// model node index of the region or margin) or, when kNoIndex, relax()'s rule over the movable
// nodes: a node of the worst shell touching them (crash-preset status, then failed criteria,
// then shape), which after a deformation lies where it distorted the mesh most.
// The seed's rings grow only through nodes that moved, so one seed never reaches a piece of the
// region that shares no shell with it (two parts that share no node, say): without params.seed,
// every such piece of region + margin is relaxed on its own, seeded at its own worst shell (the
// pieces' springs do not touch, so the order does not matter). With a seed: one run.
// params.movable, when not empty (one byte per model node), further restricts the movable
// nodes (rigid parts, say); locked nodes never move. Returns a MoveNodes edit (old = current
// positions, deck length unit) of the nodes that moved, all within region + margin; the model
// is not changed. Cost: proportional to the region and margin (plus a byte and a 4-byte index
// per model node, and a pass over the model's other-element nodes when
// features.fix_other_element_nodes). `surface` kOriginal: the document's features and surface
// mapped onto the copy (the result then equals relax_edit's with movable = region + margin, bit
// for bit); params.features must equal Document::feature_params(). Errors: kInvalidArgument for
// an index or mask outside the model, a negative margin, an empty region, other feature
// settings than the document's with kOriginal, relax()'s errors (a seed that cannot move).
Result<Edit> relax_local_edit(Document& doc, std::span<const NodeIndex> region, int margin_rings,
                              const relax::RelaxParams& params, LocalRelaxStats* stats = nullptr,
                              const relax::RelaxControl& control = {}, LocalSurface surface = LocalSurface::kCurrent);
Result<Edit> relax_local_edit(Document& doc, std::span<const std::uint8_t> region_mask, int margin_rings,
                              const relax::RelaxParams& params, LocalRelaxStats* stats = nullptr,
                              const relax::RelaxControl& control = {}, LocalSurface surface = LocalSurface::kCurrent);

// Folds `e` into the document's last applied step, so the history holds one step that does
// both (deform + relax): the last step is undone, then one edit applied whose changes are the
// step's followed by e's, a MoveNodes of e merged into the step's last MoveNodes (old = before
// the step, new = after e). `e` must have been built on the document as it is (after the
// step). The journal sees an undo and an apply, so recovery replays to the same bits. The
// description becomes "STEP + E". Errors: kInvalidArgument when there is no step to undo or
// `e` does not apply after it (the document is then as before). An empty `e` changes nothing.
Result<ApplyReport> fold_into_last_step(Document& doc, Edit e);

// Nodes the last applied step moved (ascending), for "the region the deformation moved";
// empty when there is no step to undo.
std::vector<NodeIndex> nodes_moved_by_last_step(const Document& doc);

// What a deformation distorted, for relax-local's default region: a relaxation after a push
// should smooth what the push changed in shape, not every node it moved (a rigidly moved part,
// or the plateau of a weighted push, has nothing to smooth).
//
// Shape tolerance: a shell's shape changed when one of its edges changed length by more than
// kShapeTolerance times the shell's longest edge before, or one of its corner angles by more
// than kShapeTolerance radians. 1e-6 is far above the rounding of a rigid motion (about 1e-13
// relative on crash decks) and far below any deformation worth relaxing.
constexpr double kShapeTolerance = 1e-6;
// relax-local after a deformation bounds every node's relaxation move by this factor times
// the deformation's largest displacement (RelaxParams::move_cap_length).
constexpr double kDeformMoveFactor = 1.0;

struct DeformedRegion {
  std::vector<NodeIndex> nodes;  // corner and mid-side nodes of the distorted shells, ascending
  std::size_t shells = 0;        // shells whose shape changed
  std::size_t moved = 0;         // nodes that moved (distinct)
  double max_displacement = 0;   // the largest distance a node moved (deck length unit)
};

// The shells of the document's model touching the nodes `moved` (model node indices, any order;
// their positions before the change in before_x/y/z, parallel; a node listed twice keeps its
// first entry) whose shape differs between those positions and the current ones, by the
// tolerance above (or `tolerance`). Indices outside the model are skipped.
DeformedRegion deformed_region(Document& doc, std::span<const NodeIndex> moved, std::span<const double> before_x,
                               std::span<const double> before_y, std::span<const double> before_z,
                               double tolerance = kShapeTolerance);
// The same for the document's last applied step (its moves' old sides; empty when there is no
// step to undo): the editor's relax on release.
DeformedRegion deformed_region_of_last_step(Document& doc, double tolerance = kShapeTolerance);

}  // namespace mw::edit
