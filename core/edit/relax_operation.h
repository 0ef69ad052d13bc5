// Relaxation as an operation on the document (issue #14): reads the document and returns an
// Edit; applying it (Document::apply) is the caller's step, so the relaxation is one undo step,
// journaled and previewable like any other edit.
#pragma once

#include "core/base/result.h"
#include "core/edit/document.h"
#include "core/edit/edit.h"
#include "core/relax/relax.h"

namespace mw::edit {

// Relaxes the document's model with `params` (core/relax/relax.h) and returns a MoveNodes edit
// of every node relax moves, mid-side nodes of second-order shells included, old positions the
// current ones (deck length unit). The relaxation projects onto the document's features and
// original surface, fitted from the positions as opened (RelaxParams::features must equal
// Document::feature_params(), and DocumentOptions::keep_original_surface be on; otherwise relax
// finds and fits them from the current positions). The model is not changed; derived data
// (topology, features, surface) may be built. `stats` (may be null) receives relax's statistics.
// Errors: relax's (invalid parameters, a seed that cannot move).
Result<Edit> relax_edit(Document& doc, const relax::RelaxParams& params, const relax::RelaxControl& control = {},
                        relax::RelaxStats* stats = nullptr);

}  // namespace mw::edit
