// The shell model: structure-of-arrays nodes, shell elements, parts and the deck's other
// elements. Units are the deck's own (crash decks: mm, tonne, s); Meshwright never rescales.
//
// Indices are dense 32-bit positions in these arrays; deck labels appear only at the I/O
// boundary and in what the user sees (see labels.h for label -> index maps).
// Every mutation must bump the matching version stamp (touch_*), so derived data
// (topology, normals, quality, GPU buffers, ray scenes) knows when to refresh.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "core/model/units.h"

namespace mw {

using Label = std::int64_t;  // deck label (node id, element id, part id); 10 digits need 64 bits
inline constexpr std::uint32_t kNoIndex = std::numeric_limits<std::uint32_t>::max();
inline constexpr Label kNoLabel = std::numeric_limits<Label>::min();

// Node flag bits.
enum NodeFlag : std::uint8_t {
  kNodeSelected = 1u << 0,
  kNodeLocked = 1u << 1,  // never moved by editing or relaxation
};

// Shell flag bits.
enum ShellFlag : std::uint8_t {
  kShellDeleted = 1u << 0,  // removed by an edit; skipped by writers and topology
  kShellSelected = 1u << 1,
};

struct Nodes {
  std::vector<double> x, y, z;  // position in the model's basic system, deck length unit
  std::vector<Label> label;
  std::vector<std::uint8_t> flags;

  std::size_t size() const { return label.size(); }
  void reserve(std::size_t n);
  // Appends one node and returns its index.
  std::uint32_t add(Label lbl, double px, double py, double pz);
};

// Element formulation as written in the deck, kept so writers emit the same card.
enum class ShellType : std::uint8_t {
  kQuad4,  // LS-DYNA 4-node shell, CQUAD4, S4, /SHELL
  kTria3,  // triangle (LS-DYNA degenerate quad, CTRIA3, S3, /SH3N)
  kQuadR,  // CQUADR, S4R
  kTriaR,  // CTRIAR, S3R
  kQuad8,  // CQUAD8, S8R / S8: corners kept in `nodes`, mid-side nodes in `midside`
  kTria6,  // CTRIA6, S6
};

bool is_triangle_type(ShellType t);
bool is_second_order(ShellType t);

struct Shells {
  // Four node indices per shell; a triangle repeats its third node (n[3] == n[2]).
  std::vector<std::array<std::uint32_t, 4>> nodes;
  std::vector<Label> label;
  std::vector<std::uint32_t> part;  // index into Model::parts
  std::vector<ShellType> type;
  std::vector<std::uint8_t> flags;
  // Optional per-element data; each is empty when no shell of the deck has it.
  std::vector<std::array<double, 4>> thickness;  // corner thickness; NaN = from the part
  std::vector<double> offset;                    // mid-surface offset; NaN = none
  std::vector<std::array<std::uint32_t, 4>> midside;  // second-order mid-side nodes; kNoIndex = none

  std::size_t size() const { return label.size(); }
  bool is_triangle(std::size_t e) const { return nodes[e][3] == nodes[e][2]; }
  void reserve(std::size_t n);
  // Appends one shell (pass n3 == n2 for a triangle) and returns its index.
  std::uint32_t add(Label lbl, std::uint32_t part_index, std::array<std::uint32_t, 4> n,
                    ShellType t);
};

struct Part {
  Label label = kNoLabel;
  std::string title;
  double thickness = std::numeric_limits<double>::quiet_NaN();  // from section/property; NaN = unknown
  Label section = kNoLabel;   // *SECTION_SHELL secid / PSHELL pid / /PROP id
  Label material = kNoLabel;  // material id, if the deck names one
  std::uint32_t material_index = kNoIndex;  // index into Model::materials; kNoIndex = none read
};

// The deck's material definitions that Meshwright reads (for the explicit time step): one
// entry per *MAT_... / MAT1 / /MAT/LAWn / *MATERIAL, in deck order. Units are the deck's own,
// never converted (crash decks in mm, tonne, s: density t/mm^3, modulus MPa). A value the
// card does not give, or that Meshwright does not read for that material type, is NaN.
// The cards themselves stay verbatim in the deck text; this table is read-only metadata.
struct Materials {
  std::vector<Label> label;            // material id; kNoLabel for Abaqus (named) materials
  std::vector<std::string> name;       // title or Abaqus NAME= (may be empty)
  std::vector<std::string> keyword;    // as written: "*MAT_PIECEWISE_LINEAR_PLASTICITY", "MAT1", "/MAT/LAW2"
  std::vector<double> density;         // rho, deck mass unit / length unit^3
  std::vector<double> youngs_modulus;  // E, deck stress unit
  std::vector<double> poisson_ratio;   // nu

  std::size_t size() const { return keyword.size(); }
  // Appends one material (values NaN) and returns its index.
  std::uint32_t add(Label lbl, std::string kw, std::string nm = {});
  // The first material with this label, or kNoIndex.
  std::uint32_t find(Label lbl) const;
  // Whether material i has E > 0, rho > 0 and 0 <= nu < 0.5 (enough for a wave speed).
  bool elastic_complete(std::size_t i) const;
};

// Every element that is not a shell (solids, beams, springs, rigid bodies, masses ...):
// kept so that its nodes count as used and so exporters can report what they dropped.
struct OtherElements {
  std::vector<Label> label;
  std::vector<std::uint16_t> kind;        // index into kind_names
  std::vector<std::uint32_t> part;        // part index or kNoIndex
  std::vector<std::uint32_t> node_begin;  // CSR offsets into `nodes`, size() + 1 entries
  std::vector<std::uint32_t> nodes;       // node indices
  std::vector<std::string> kind_names;    // e.g. "ELEMENT_SOLID", "CBAR", "RBE2"

  std::size_t size() const { return label.size(); }
  std::uint16_t kind_index(const std::string& name);  // finds or adds a kind name
  std::uint32_t add(Label lbl, std::uint16_t kind_idx, std::uint32_t part_index,
                    std::span<const std::uint32_t> node_indices);
};

// Rigid bodies a deck defines over node sets (Radioss /RBODY, Abaqus *RIGID BODY): the solver
// moves their nodes as one body, so edits lock them (core/model/rigid.h).
struct RigidBodies {
  std::vector<std::string> name;             // as the deck names it: "/RBODY 15000000 \"NECK\""
  std::vector<std::uint32_t> node_begin{0};  // CSR offsets into `nodes`, size() + 1 entries
  std::vector<std::uint32_t> nodes;          // node indices (main node included)

  std::size_t size() const { return name.size(); }
  void add(std::string body_name, std::span<const std::uint32_t> node_indices) {
    name.push_back(std::move(body_name));
    nodes.insert(nodes.end(), node_indices.begin(), node_indices.end());
    node_begin.push_back(static_cast<std::uint32_t>(nodes.size()));
  }
};

// Sets Part::material_index from Part::material (the first material with that label) for every
// part; parts without a label or whose label names no material get kNoIndex.
class Model;
void link_part_materials(Model& model);

// What changed since a derived cache was built. Each counter only grows.
struct Versions {
  std::uint64_t positions = 1;
  std::uint64_t topology = 1;
  std::uint64_t selection = 1;
};

struct BoundingBox {
  std::array<double, 3> min{0, 0, 0}, max{0, 0, 0};
  bool empty = true;
};

class Model {
 public:
  Nodes nodes;
  Shells shells;
  std::vector<Part> parts;
  OtherElements others;
  Materials materials;
  // Length unit as the deck states it (kStated) or not known (kNone: see units.h to infer it).
  DeckUnits units;
  RigidBodies rigid_bodies;

  const Versions& versions() const { return versions_; }
  void touch_positions() { ++versions_.positions; }
  void touch_topology() { ++versions_.topology; ++versions_.positions; }
  void touch_selection() { ++versions_.selection; }

  std::size_t quad_count() const;
  std::size_t triangle_count() const;
  // Bounding box of the nodes used by shells and other elements (all nodes if none is used).
  BoundingBox bounding_box() const;
  // Finds the part with this label, or kNoIndex.
  std::uint32_t find_part(Label part_label) const;
  // Memory owned by the arrays, in bytes (capacity, not size).
  std::size_t memory_bytes() const;

 private:
  Versions versions_;
};

}  // namespace mw
