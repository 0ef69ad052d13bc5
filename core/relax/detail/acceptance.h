// After the springs: the quality polish and the acceptance guard (docs/relaxation.md,
// "Quality polish" and "Acceptance guard"), both judged by the quality module's `crash` preset.
// Internal to core/relax (relax.cpp calls it once per run).
#pragma once

#include <cstddef>

#include "core/model/model.h"
#include "core/relax/defaults.h"
#include "core/relax/detail/springs.h"
#include "core/relax/surface.h"
#include "core/quality/criteria.h"
#include "core/topology/topology.h"

namespace mw::relax {

struct AcceptanceParams {
  bool polish = true;
  bool guard = true;
  bool project = true;  // RelaxParams::project: moved nodes go back onto the surface or curve
  double polish_cap = kDefaultPolishCap;  // RelaxParams::polish_cap: the polish's cap, times Buffers::cap
  double cap_length = 0.0;  // RelaxParams::move_cap_length: the polish's cap from the input position at most this (0: off)
  bool ignore_part_wide_failures = false;  // RelaxParams::guard_ignores_part_wide_failures
  bool hold_passing = true;                // RelaxParams::guard_holds_passing
  const quality::Criteria* criteria = nullptr;  // null: the `crash` preset
};

struct AcceptanceStats {
  std::size_t polished_nodes = 0;  // nodes the polish moved
  std::size_t pulled_back = 0;     // nodes the guard pulled back toward their input position
  std::size_t failures_left = 0;   // shells failing that passed in the input (0 unless the guard gave up)
  double polish_seconds = 0;       // wall time of the polishes (with the scans that pick their shells)
  bool second_polish_undone = false;  // the polish after the guard was taken back (the evaluator saw a new failure)
};

// Reads the input positions from `model` and the relaxed ones from b.x/y/z, and writes the
// accepted positions back into both buffers (and the hosts). The guard pulls back toward the
// input positions (the model's, not the surface's origins, which may be older: a document
// keeps the surface as opened). Candidates are judged in place from the buffers (the
// evaluator's NodePositions overloads), never on a copy of the model. The polish works only on shells
// with a node the relaxation moved (a local edit stays local). Cost: two evaluations of every
// shell (TBB inside the evaluator, O(N) per call), then the polish on the few nodes
// concerned (its separate patches in parallel); deterministic.
AcceptanceStats accept(const Model& model, const Topology& topo, const SpringSystem& sys, const OriginalSurface& os, Buffers& b,
                       const AcceptanceParams& p);

}  // namespace mw::relax
