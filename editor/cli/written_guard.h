// The acceptance guard on the deck as written, shared by `meshwright relax` and `meshwright
// edit`: coordinates rounded to the cards' field widths (8 columns in small-field Nastran) can
// fail a shell that the positions in memory passed, and `check` on the output must agree with
// what the command reports.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "core/base/result.h"
#include "core/edit/document.h"
#include "core/io/deck_io.h"
#include "core/quality/criteria.h"
#include "core/relax/relax.h"
#include "core/relax/report.h"

namespace mw::cli {

struct WrittenJudgement {
  relax::NewlyFailing newly;             // shells passing in `before` that fail as written (all listed when held)
  bool known = false;                    // the written deck could be read back (else a warning was printed)
  std::size_t restored = 0;              // nodes put back to their input positions
  relax::CriteriaCounts quality_after;   // of the written deck (when known)
};

// After `written` (the first write of `doc` to `output`): reads the deck back and judges it
// against `before` (the model as read, the document's topology `topo` built on it). With `hold`,
// while shells newly fail as written, every node of those shells goes back to its position in
// `before` (its card is then written unchanged), mid-side nodes of second-order shells follow
// their edges (relax::refresh_midside_nodes with `params`), the change is applied to `doc` as one
// more edit ("put back nodes the rounding failed") and the deck written again; at most 100
// rounds (each puts back at least one node, and a shell whose nodes are all back is its input
// shell). `result` holds the nodes moved against `before` and their positions (ascending) and
// loses the nodes put back. `fails_in_memory` (one byte per shell of `before`; empty: none):
// shells that already fail at the document's positions, newly failing for a reason other than
// rounding (an edit script's deformation), which are counted but not put back. Errors: of the
// edit or the write (the caller reports them; `written` then holds the last complete write).
Result<WrittenJudgement> judge_written(edit::Document& doc, const Model& before, const Topology& topo,
                                       relax::RelaxResult& result, const relax::RelaxParams& params,
                                       const quality::Criteria& criteria, const std::string& output,
                                       const io::WritePolicy& policy, bool hold, io::WriteReport& written,
                                       std::span<const std::uint8_t> fails_in_memory = {});

}  // namespace mw::cli
