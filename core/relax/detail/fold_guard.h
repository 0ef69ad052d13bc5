// Fold safety of a relaxation step (fold_guard.cpp), internal to core/relax: the kernel's node
// sweep (step_kernel.cpp) records each step, then verify_folds checks them against every node's
// new position and takes back those that would fold a shell.
#pragma once

#include <cstdint>
#include <span>

#include "core/relax/detail/springs.h"

namespace mw::relax {

// Fold safety over a whole step, after every visited node wrote its next position: full
// checks where the guard's bound does not prove a step safe, then steps taken back until no
// check fails. Returns the number taken back; full_checks gets the number of full checks.
// Deterministic for any thread count; `parallel` false is the scalar twin's serial form.
std::uint64_t verify_folds(const SpringSystem& sys, Buffers& b, const StepParams& p, std::span<const std::uint32_t> list,
                           bool parallel, std::uint64_t& full_checks);

// The plain sweep: every active node moves (no list, no resting nodes), which the node sweep
// and the guard pass handle by blocks and without per-node tests.
inline bool plain_sweep(const Buffers& b, std::span<const std::uint32_t> list) { return list.empty() && b.rest.empty(); }

// Node k takes no step this iteration: its next position is its current one.
void stay(const SpringSystem& sys, Buffers& b, std::uint32_t k);

}  // namespace mw::relax
