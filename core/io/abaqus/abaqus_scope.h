// What the Abaqus reader collects before it builds the model: one Scope per mesh namespace
// (the flat model or assembly level, and each *PART), the sets and sections defined in it,
// and the *INSTANCE list. Internal to core/io/abaqus.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/io/abaqus/abaqus_records.h"

namespace mw::io::abaqus {

// A set member list: explicit labels are ranges of one; GENERATE lines are (first, last, step).
// Ranges stay unexpanded until they are matched against the labels that exist, so a huge
// range costs nothing.
struct SetRange {
  Label first = 0, last = 0, step = 1;
};

struct LabelSet {
  std::string name;  // as first written
  std::vector<SetRange> ranges;
};

struct ShellSection {
  std::string elset;        // as written
  std::string elset_key;    // normalized
  std::string material;     // as written; empty if none
  double thickness = 0;     // NaN when not given as a number
  bool composite = false;
  int data_lines = 0;
  std::uint32_t file = 0;
  std::uint64_t offset = 0;  // keyword line, for messages
  std::string keyword;
  std::uint32_t scope = 0;
};

// The shells of one scope, labels unresolved.
struct ScopeShells {
  std::vector<Label> label;
  std::vector<std::array<Label, 4>> corners;
  std::vector<std::array<Label, 4>> midside;  // empty, or one per shell (kNoLabel = none)
  std::vector<ShellType> type;
  std::vector<std::uint64_t> card;            // CardRef::packed
  std::size_t size() const { return label.size(); }
};

struct ScopeOthers {
  std::vector<Label> label;
  std::vector<std::uint16_t> kind;  // index into ReadState::kind_names
  std::vector<std::uint32_t> node_begin{0};
  std::vector<Label> nodes;
  std::vector<std::uint64_t> card;
  std::size_t size() const { return label.size(); }
};

struct Scope {
  std::string name;  // part name; empty for the model / assembly level
  NodeRows nodes;    // offsets hold CardRef::packed values
  ScopeShells shells;
  ScopeOthers others;
  std::unordered_map<std::string, std::uint32_t> elset_index;  // normalized name -> elsets
  std::vector<LabelSet> elsets;
  std::unordered_map<std::string, std::uint32_t> nset_index;
  std::vector<LabelSet> nsets;
  std::uint32_t instance_count = 0;
};

// A placed copy of a part: rotation and translation as *INSTANCE data lines give them.
struct Instance {
  std::string name;
  std::string part;  // as written
  std::uint32_t scope = 0;
  double translation[3] = {0, 0, 0};
  bool has_rotation = false;
  double axis_a[3] = {0, 0, 0}, axis_b[3] = {0, 0, 0};
  double angle_deg = 0;
  std::uint32_t file = 0;
  std::uint64_t offset = 0;
};

struct ReadState {
  std::vector<Scope> scopes;  // scopes[0]: model / assembly level
  std::unordered_map<std::string, std::uint32_t> part_scope;  // normalized part name -> scope
  std::vector<Instance> instances;
  std::vector<ShellSection> sections;
  std::vector<std::string> materials;  // *MATERIAL names in order (as written)
  std::unordered_map<std::string, std::uint32_t> material_index;
  // *DENSITY and isotropic *ELASTIC of each material (first data line), as written; NaN = not
  // given. May be shorter than `materials` (the rest unknown).
  struct MaterialValues {
    double density = std::numeric_limits<double>::quiet_NaN();
    double youngs_modulus = std::numeric_limits<double>::quiet_NaN();
    double poisson_ratio = std::numeric_limits<double>::quiet_NaN();
    std::string keyword;  // the *MATERIAL line as written ("*MATERIAL, NAME=steel")
  };
  std::vector<MaterialValues> material_values;
  std::vector<std::string> kind_names;  // other element types
  // *RIGID BODY definitions: the sets whose nodes move as one body (normalized names; empty =
  // not given), resolved against the placed model (abaqus_assemble.cpp).
  struct RigidBodyDef {
    std::string elset, pin_nset, tie_nset;
    Label ref_node = 0;  // REF NODE=, 0 = none
    std::uint32_t scope = 0;
    std::uint32_t file = 0;
    std::uint64_t offset = 0;  // keyword line
    std::string keyword;       // as written
  };
  std::vector<RigidBodyDef> rigid_bodies;
  std::vector<PendingWarning> warnings;
  bool any_second_order = false;
  // Work budget for set member ranges (a set that names itself doubles at every line).
  std::size_t set_range_budget = 0;
};

}  // namespace mw::io::abaqus
