// Edit scripts (issue #14, docs/edit-scripts.md): a JSON list of operations that `meshwright edit`
// runs on a document, and that the editor can run too. This header is the script model: what
// each operation says, parsed and validated in full before anything runs (a malformed script
// changes nothing), so that an error names the operation's index (counted from 1) and the field:
//
//   ops.json:14:7: operation 3 (select): field "view": expected one of iso, front, top, side
//
// Parsing reads the text only (no deck needed): types, ranges, names of views, modes, presets
// and units, the syntax of every selection expression. What needs the deck (a seed or shell
// label the deck lacks, an expression naming nothing) is found by validate_script() before the
// first operation runs, or, when it depends on an earlier operation's result, when it runs.
//
// The script file is hostile input: at most kMaxScriptBytes, nesting at most kMaxScriptDepth,
// duplicate keys rejected (nlohmann would keep the last silently), at most kMaxOperations
// operations and kMaxLassoPoints points per lasso.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/base/result.h"
#include "core/camera/camera.h"
#include "core/camera/image_size.h"
#include "core/model/model.h"
#include "core/model/units.h"

namespace mw::edit {

inline constexpr std::uint64_t kMaxScriptBytes = std::uint64_t{64} << 20;
inline constexpr int kMaxScriptDepth = 32;
inline constexpr std::size_t kMaxOperations = 100000;
inline constexpr std::size_t kMaxLassoPoints = 100000;
inline constexpr int kMaxRings = 10000;
inline constexpr int kMaxUndoSteps = 1000000;
inline constexpr std::size_t kMaxSetNameLength = 64;

// How a new selection combines with the current one.
enum class SelectCombine : std::uint8_t { kReplace, kAdd, kSubtract, kIntersect };
// Which of the document's two selections an operation acts on.
enum class SelectTarget : std::uint8_t { kNodes, kShells };

// A camera as `meshwright render --view V --size WxH [--ortho] --no-legend` frames the model:
// no view = render's default view (iso, or a flat model from its normal). Pixels x right, y
// down, (0, 0) the top-left corner of the picture.
struct ScriptView {
  std::optional<ViewPreset> view;
  std::uint32_t width = 1024, height = 768;
  bool ortho = false;
};

// select: exactly one source (expr, lasso or feature_region), optionally only what is visible.
struct SelectOp {
  enum class Source : std::uint8_t { kExpression, kLasso, kFeatureRegion };
  Source source = Source::kExpression;
  std::string expression;                      // kExpression: the selection language (selection.h)
  std::vector<std::array<double, 2>> lasso;    // kLasso: polygon in pixels, closed automatically
  Label region_shell = 0;                      // kFeatureRegion: the shell clicked (deck label)
  double region_angle_deg = 15.0;              // kFeatureRegion: crease angle of the region's border
  bool visible_only = false;                   // keep only nodes not hidden behind the model
  ScriptView view;                             // lasso and visible_only
  SelectCombine mode = SelectCombine::kReplace;
  SelectTarget target = SelectTarget::kNodes;
};

// grow / shrink: the selection by element rings.
struct GrowOp {
  int rings = 1;
  bool shrink = false;
  SelectTarget target = SelectTarget::kNodes;
};

// invert: everything not selected is selected.
struct InvertOp {
  SelectTarget target = SelectTarget::kNodes;
};

// set: store the current selection as a named set (then usable in expressions by its name), or
// delete one.
struct SetOp {
  std::string name;
  bool remove = false;
  SelectTarget target = SelectTarget::kNodes;
};

// lock / unlock: nodes that no edit moves. Empty expression: the current node selection.
struct LockOp {
  bool lock = true;
  std::string expression;
};

// relax: the settings of `meshwright relax`, under the flags' names with "_" for "-"
// (--move-cap is "move_cap"). Movable: `select` when given, else the current node selection,
// else every node; never locked nodes, nor rigid parts' nodes unless `unlock` names them.
struct RelaxOp {
  std::string select, unlock;
  std::string preset;        // empty: the script's preset
  double target_size = 0.0;  // deck length unit; 0: the script's
  double crease = 15.0, corner = 45.0;
  bool hierarchical = false;
  std::optional<Label> seed;  // node label; implies hierarchical
  int max_iter = 1000;
  double tol = 1e-3;          // deck length unit
  double move_cap = 0.5, polish_cap = 1.2;
  bool no_part_borders = false, paper_rest_length = false, no_polish = false, no_guard = false;
  bool allow_new_failures = false, ignore_part_wide_failures = false, relax_coarse_parts = false;
};

// undo / redo: `steps` steps of the document's history.
struct UndoOp {
  int steps = 1;
  bool redo = false;
};

using Operation = std::variant<SelectOp, GrowOp, InvertOp, SetOp, LockOp, RelaxOp, UndoOp>;

struct ScriptStep {
  int index = 0;      // 1-based, as errors and the report count
  std::string name;   // the "op" as written: "select", "grow", "lock", ...
  int line = 0;       // where the operation starts in the script (0 unknown)
  Operation op;
};

struct Script {
  std::string file;             // for messages
  std::string preset = "crash"; // criteria the report counts quality with (and relax judges by)
  std::optional<LengthUnit> unit;  // the deck's length unit; nullopt: stated or inferred
  double target_size = 0.0;     // deck length unit; 0: the preset's 5 mm in the deck's unit
  std::vector<ScriptStep> steps;
};

// The operation names a script may use, in the order the docs list them, and those planned
// (parsed as names, rejected as "not yet available").
std::span<const char* const> operation_names();
std::span<const char* const> planned_operation_names();

// Parses and checks `text` (the script file's bytes; `file` names it in errors). Every error is
// kParse with the file, the line and column when known, and "operation N (op): field "f": ...".
// Never throws.
Result<Script> parse_script(std::string_view text, const std::string& file);

// Reads `path` (a regular file of at most kMaxScriptBytes) and parses it.
Result<Script> load_script(const std::filesystem::path& path);

// What the deck must have for the script to run: every relax seed and feature-region shell
// label names a node or a shell of `model`. Named in the same "operation N" form.
Status validate_script(const Script& script, const Model& model);

// "operation 3 (select)" of a step, the prefix of its messages.
std::string step_name(const ScriptStep& step);

}  // namespace mw::edit
