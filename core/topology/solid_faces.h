// What the deck's non-shell elements (Model::others) look like on screen: solids as their
// boundary faces, beams/bars/springs/dampers as line segments, masses as points; rigid links
// (RBE2, RBE3, /RBODY ...) are not drawn. Derived display data only: nothing here enters the
// shell metrics (quality, check, relax), which read Model::shells alone.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "core/model/model.h"

namespace mw {

// How one kind of other element is drawn. The four solid shapes name their corner layout
// (mid-side nodes of 10/13/15/20-node solids follow the corners in every format and are ignored).
enum class OtherClass : std::uint8_t {
  kUnknown,        // a kind name this table does not know: not drawn
  kSolidHexa,      // 8 corners (LS-DYNA *ELEMENT_SOLID, BRICK, CHEXA, C3D8R, C3D20, thick shells)
  kSolidPenta,     // 6 corners: triangle 1-2-3, triangle 4-5-6 (CPENTA, PENTA6, C3D6, C3D15)
  kSolidTetra,     // 4 corners (CTETRA, TETRA4, TETRA10, C3D4, C3D10)
  kSolidPyramid,   // 5 corners: base 1-2-3-4, apex 5 (CPYRAM, C3D5, C3D13)
  kLine,           // 2-node segment; further nodes orient the section and are ignored
  kLineQuadratic,  // 3 nodes end, middle, end (Abaqus B22, B32, T3D3): two segments
  kPoint,          // one point per node (masses, inertias, SPH particles, grounded springs)
  kRigid,          // rigid links and bodies: deliberately not drawn
  kPlanar,         // 2D continuum elements (plane stress/strain, axisymmetric): not drawn
};

// The class of an element kind name as the readers store it (OtherElements::kind_names:
// "ELEMENT_SOLID", "BRICK", "CHEXA", "C3D8R", "CBAR", "SPRING", "CONM2", "RBE2" ...), case
// insensitive. Unknown names give kUnknown.
OtherClass classify_other_kind(std::string_view kind_name);
bool is_solid_class(OtherClass c);

// Display geometry of Model::others. Node indices are into Model::nodes; part indices into
// Model::parts or kNoIndex (Nastran and Abaqus others carry no part).
struct OtherGeometry {
  // Boundary faces of the solids: four corners, a triangle repeating its third (n[3] == n[2],
  // as Shells does); corners in the element's own face order (orientation is not normalised).
  std::vector<std::array<std::uint32_t, 4>> face_nodes;
  std::vector<std::uint32_t> face_part;
  std::vector<std::uint32_t> face_element;  // index into Model::others
  std::vector<std::array<std::uint32_t, 2>> line_nodes;
  std::vector<std::uint32_t> line_part;
  std::vector<std::uint32_t> line_element;
  std::vector<std::uint32_t> point_node;
  std::vector<std::uint32_t> point_part;
  std::vector<std::uint32_t> point_element;

  // What the elements were taken as (counts of Model::others entries).
  std::size_t solids = 0, lines = 0, points = 0;
  std::size_t rigid = 0;         // rigid links, not drawn
  std::size_t not_drawn = 0;     // planar, unknown kinds, or too few distinct nodes for their class
  std::size_t solid_faces = 0;   // faces of all solids before removing the shared (interior) ones
};

// Classifies every other element and extracts the boundary faces of the solids: a face whose
// corner set (sorted node indices) belongs to exactly one solid is on the boundary; one shared
// by two solids is interior and dropped. Degenerate hexahedra (LS-DYNA's repeated nodes:
// N1 N2 N3 N4 N4 N4 N4 N4 is a tetrahedron, N1 .. N4 N5 N5 N6 N6 a pentahedron) lose their
// collapsed faces; four distinct corners are a tetrahedron. Parallel (TBB) over the solids and
// the face sort: O(f log f) for f faces, about 6 per solid. Output order is deterministic
// (faces by element, then face number). Thread-safe for a model that does not change.
OtherGeometry extract_other_geometry(const Model& model);

}  // namespace mw
