// Mid-side node offset of second-order shells (CQUAD8 / CTRIA6, Abaqus S8R / S6): how far each
// mid-side node lies from the midpoint of the straight edge between its two corners, divided by
// that edge's length, the worst over the shell's edges (dimensionless; 0.1 = a tenth of the edge).
// This is the measure crash pre-processors report (HyperMesh, ANSA: offset of the mid-side node
// from the edge midpoint, normalised by the edge length). It is taken from the midpoint, not from
// the straight line: a node sliding along its edge distorts the element as badly as one bending
// away from it (at a quarter of the edge the Jacobian vanishes at the corner, the quarter-point
// singularity), and only the distance from the midpoint sees both. docs/quality-metrics.md.
//
// Corners are Shells::nodes, mid-side nodes Shells::midside, where midside[e][j] lies on the edge
// from corner j to corner j + 1 (cyclic; three edges for a triangle) and kNoIndex marks none.
// Shells without mid-side nodes have offset 0 and are not judged by the criterion.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/model/model.h"
#include "core/quality/metrics.h"

namespace mw::quality {

// Whether shell e has at least one mid-side node.
bool has_midside_nodes(const Model& model, std::size_t e);
// Whether any shell of the model has one (then checks report the mid-side offset).
bool has_midside_nodes(const Model& model);

// Offset of the mid-side node on edge j of shell e from the edge's midpoint over its length;
// 0 when the edge has no mid-side node. A zero-length edge gives 0 when the mid-side node sits on
// it and kHuge (metrics.h) otherwise, never NaN or infinity for finite coordinates.
double midside_edge_offset(const Model& model, std::size_t e, int j);
// The worst edge of shell e (0 without mid-side nodes), in double.
double midside_offset(const Model& model, std::size_t e);

// midside_offset of every shell into out (sized to the shell count), as float. TBB-parallel.
void compute_midside_offsets(const Model& model, std::span<float> out);
// Same for the listed shells only: writes out[shells[i]].
void compute_midside_offsets(const Model& model, std::span<const std::uint32_t> shells, std::span<float> out);
// Both with the node positions taken from `positions` (empty: the model's).
void compute_midside_offsets(const Model& model, NodePositions positions, std::span<float> out);
void compute_midside_offsets(const Model& model, NodePositions positions, std::span<const std::uint32_t> shells,
                             std::span<float> out);

// Mid-side node -> shells that use it, CSR (begin has node count + 1 entries; both empty when the
// model has no mid-side nodes): the shells to re-evaluate when a mid-side node alone moves.
struct MidsideShells {
  std::vector<std::uint32_t> begin, shells;
  bool empty() const { return begin.empty(); }
};
MidsideShells midside_shells(const Model& model);

}  // namespace mw::quality
