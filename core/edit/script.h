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
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/base/result.h"
#include "core/edit/deform_operation.h"
#include "core/edit/document.h"
#include "core/quality/criteria.h"
#include "core/relax/relax.h"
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
  double crease = features::FeatureParams{}.crease_angle_deg;
  double corner = features::FeatureParams{}.corner_angle_deg;
  bool hierarchical = false;
  std::optional<Label> seed;  // node label; implies hierarchical
  int max_iter = relax::RelaxParams{}.max_iterations;
  double tol = relax::RelaxParams{}.tolerance;  // deck length unit
  double move_cap = relax::RelaxParams{}.move_cap;
  double polish_cap = relax::RelaxParams{}.polish_cap;
  bool no_part_borders = false, paper_rest_length = false, no_polish = false, no_guard = false;
  bool allow_new_failures = false, ignore_part_wide_failures = false, relax_coarse_parts = false;
};

// relax-local: relaxation after release (relax_local_edit, core/edit/relax_local.h): the nodes
// of `region` (the selection language; empty: the nodes of the shells whose shape the previous
// operation changed, deformed_region) and
// `margin` element rings around them, nothing else; the relax settings by relax's names
// (`select` excepted: the region takes its place), hierarchical unless "hierarchical": false.
// `merge`: folded into the previous operation's step (deform + relax, one undo step).
struct RelaxLocalOp {
  RelaxOp relax;
  std::string region;
  int margin = 2;
  bool merge = false;
  bool original_surface = false;  // "surface": "original": the document's surface as opened (default "current")
  // "max_move" (deck length unit): no node's relaxation move goes further (0: no bound beyond
  // move_cap's). Not given (< 0): kDeformMoveFactor times the largest displacement of the
  // previous operation, when it moved nodes; else no bound.
  double max_move = -1.0;
};

// deform: a weighted deformation of the selection (docs/edit-scripts.md, core/edit/
// deform_operation.h): the grab node, the motion, the weights' parameters.
struct DeformOp {
  std::string select, unlock;        // empty: the current node selection / no rigid part unlocked
  std::string motion = "translate";  // translate, normal, slide, rotate
  std::optional<Label> grab;         // node label; required except for rotate
  std::array<double, 3> vector{0, 0, 0};  // translate, slide (deck length unit)
  double distance = 0.0;                  // normal (deck length unit)
  std::array<double, 3> axis_point{0, 0, 0}, axis_direction{0, 0, 0};  // rotate
  double angle = 0.0;                     // rotate, degrees
  std::string basis = "linear";
  double plateau = 0.0, sigma = 0.4, damping = 0.0;  // damping: width in the deck length unit
  bool free_ends = true;
  std::optional<std::array<double, 3>> one_direction;
};

// fix_penetrations: the automatic removal of penetrations and perforations (core/contact/
// penetration_fix.h), as `meshwright penetration --fix` does, by the same settings. Parts by
// the selection language (the parts all of whose nodes an expression names); empty = all.
struct FixPenetrationsOp {
  std::string parts, against, exclude;  // whose nodes / whose shells / never checked
  std::string lock, unlock;             // held nodes besides the locked and rigid ones / rigid nodes that may move
  double min_depth = 0.0;               // the tolerance (deck length unit)
  double margin = -1.0;                 // clearance (deck length unit); < 0: 2 % of the contact distance
  double fraction = 1.0;                // share of the depth removed per iteration, (0, 1]
  double falloff = 0.0;                 // fall-off radius (deck length unit); 0: 3 mean edges
  int max_iterations = 10;
  bool allow_worse = false;             // let shells that passed fail (folds are still held back)
  bool within_part = false, edge_to_edge = true;
};

// undo / redo: `steps` steps of the document's history.
struct UndoOp {
  int steps = 1;
  bool redo = false;
};

using Operation =
    std::variant<SelectOp, GrowOp, InvertOp, SetOp, LockOp, RelaxOp, DeformOp, RelaxLocalOp, FixPenetrationsOp, UndoOp>;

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
// (parsed as names, rejected as "not yet available": "repair").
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

// The camera of a script's lasso or visible-only step: the one `meshwright render --view V
// --size WxH [--ortho] --no-legend` draws `model` with (frame_points over framing_points, or
// frame_default_view without a view), at the model's current positions.
Camera script_camera(const ScriptView& view, const Model& model);

// The criteria a script judges with: preset `name` with its mm lengths scaled to the deck's
// length unit, or with `target_size` (deck unit) when positive (what `relax` and `check` do).
// nullopt for an unknown preset.
std::optional<quality::Criteria> script_criteria(std::string_view name, double target_size, const DeckUnits& units);

// The relaxation parameters of a relax step (or of `meshwright relax`'s flags, which fill the
// same struct): everything but `movable`, `seed` (an index) and `criteria`.
relax::RelaxParams relax_params(const RelaxOp& op);

// --- Running -------------------------------------------------------------------------------

struct QualityCounts {
  std::size_t failed = 0, warned = 0;  // shells failing a criterion / warned and not failing
};

// What a fix_penetrations step found and left (counts of the check before and after).
struct PenetrationFixSummary {
  std::size_t nodes_before = 0, edges_before = 0, perforations_before = 0;
  std::size_t nodes_after = 0, edges_after = 0, perforations_after = 0;
  double max_depth_before = 0.0, max_depth_after = 0.0;  // deck length unit
  int iterations = 0;
  std::string stop;  // "clean", "no progress", "iteration limit"
  std::size_t locked_both_sides = 0, would_fail = 0, iteration_limit = 0;  // what is left, by reason
  std::size_t guard_pulled_back = 0, newly_failing = 0;
};

// What one step did, for the report.
struct StepReport {
  int index = 0;
  std::string op;
  int line = 0;
  bool changed = false;            // the document changed (a history step was taken or moved over)
  std::size_t source_nodes = 0;    // select: nodes (or shells, target shells) the source gave
  std::size_t selected_nodes = 0, selected_shells = 0, locked_nodes = 0;  // after the step
  std::size_t named_sets = 0;
  std::size_t nodes_moved = 0;     // nodes whose positions the step changed
  double max_displacement = 0.0;   // largest distance one of them moved (deck length unit)
  bool moved = false;              // nodes_moved > 0: quality_before/after are set
  QualityCounts quality_before, quality_after;
  std::optional<relax::RelaxStats> relax;
  std::size_t region_nodes = 0, margin_nodes = 0;  // relax-local: the region, and region + margin
  bool merged = false;                              // relax-local with merge: folded into the step before
  std::optional<DeformReport> deform;  // a deform step: what its drag did (deform_operation.h)
  std::optional<PenetrationFixSummary> penetration;  // a fix_penetrations step
  std::vector<std::string> notes;  // history drops, nodes held because they are locked, ...
};

struct ScriptRun {
  QualityCounts quality_before, quality_after;  // before the first step, after the last
  std::vector<StepReport> steps;
  bool new_failures_allowed = false;  // a relax step said allow_new_failures, or a fix_penetrations step allow_worse
};

// Runs every step of `script` on `doc` through the document's edits (the editor's path), judging
// quality with `criteria`. Precondition: validate_script(script, doc.model()) passed. Stops at
// the first step that fails and returns its error ("operation N (op): ..."); the document then
// holds the steps before it (the caller writes nothing). `on_step`, when given, is called after
// each step (progress).
Result<ScriptRun> run_script(Document& doc, const Script& script, const quality::Criteria& criteria,
                             const std::function<void(const StepReport&)>& on_step = {});

}  // namespace mw::edit
