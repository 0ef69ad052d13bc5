// The document (issue #14): a deck as loaded plus everything derived from it, and the one place
// where the model changes. Derived data (topology, feature edges, the original surface for
// projection, quality results) is refreshed on request from the model's version stamps,
// incrementally where the change allows (a position-only edit re-evaluates only the moved
// nodes' shells). Every change is an Edit (edit.h) applied through apply(), which validates it
// completely first, returns the inverse and records it in the history (unlimited undo/redo,
// bounded memory) and tells an attached observer (the crash-safe journal beside the deck).
//
// Selections are state in the model: the node selection is the kNodeSelected flag, the shell
// selection kShellSelected, locks kNodeLocked; named sets (name -> kind + sorted members) are
// held here. All of them change only through edits (SetNodeFlags, SetShellFlags, SetNamedSet),
// so they are undoable and journaled; the *_edit() helpers below build those edits. The lasso
// and the visible-only tool store their last result the same way, as the named node sets
// "lasso" and "visible" (lasso_set_edit, visible_set_edit), so the expression language reads
// them like any named set and undo takes them back with the selection they fed.
//
// Units: the deck's own throughout (positions, displacements).
//
// Single-threaded use (the editor's UI thread or a script); operations that read the document
// (relax, deform, selection tools) may run their kernels in parallel inside.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/result.h"
#include "core/edit/edit.h"
#include "core/edit/history.h"
#include "core/camera/camera.h"
#include "core/io/deck.h"
#include "core/io/deck_io.h"
#include "core/model/model.h"
#include "core/features/features.h"
#include "core/select/selection.h"
#include "core/select/sets.h"
#include "core/topology/topology.h"

namespace mw::quality {
struct Criteria;
struct UpdateStats;
class QualityEvaluator;
}  // namespace mw::quality

namespace mw::relax {
struct OriginalSurface;
}  // namespace mw::relax

namespace mw::select {
class VisibilityScene;
}  // namespace mw::select

namespace mw::edit {

// How an edit reached the model.
enum class ApplyKind : std::uint8_t {
  kApply,  // a new edit (apply(), apply_step())
  kUndo,   // undo(): the edit passed is the inverse of the step undone (what was applied)
  kRedo,   // redo(): the step again
};

// Hook for the journal (core/edit/journal.h) and anything else that must follow every change.
// Non-owning: the observer must outlive its attachment (set_observer(nullptr) detaches).
class DocumentObserver {
 public:
  virtual ~DocumentObserver() = default;
  // Called after `applied` changed the model and before apply/undo/redo return. An error
  // (e.g. the journal could not be synced) makes the document take the change back, so the
  // model, the history and the journal agree; the error is returned to the caller.
  virtual Status on_applied(const Edit& applied, ApplyKind kind) = 0;
  // Called after save() replaced `written` (all files renamed). An error is returned by save()
  // (the deck is written; e.g. the journal could not be cleared).
  virtual Status on_saved(const std::filesystem::path& written) = 0;
};

struct DocumentOptions {
  std::size_t history_bytes = kDefaultHistoryBytes;
  // Feature lines and corners of the document (drawing, selection, and relax_edit's projection).
  features::FeatureParams features = {};
  // Keep the original surface: features and surface are fitted from the positions as opened,
  // before the first edit moves a node, and again only after a topology change, so relaxing
  // after several edits still projects onto where CAD put the surface. Off: fitted on request
  // from the current positions (benchmarks of the edit path alone).
  bool keep_original_surface = true;
  // Bound of the moved-nodes log behind nodes_moved_since(): entries and indices kept.
  std::size_t moved_log_entries = 64;
  std::size_t moved_log_nodes = std::size_t{1} << 24;
};

// What apply_step() did besides the change.
struct ApplyReport {
  HistoryDrop dropped;  // oldest history steps dropped to stay within the cap
  std::string message;  // dropped.message(cap); empty when nothing was dropped: print it when not
};

// A named selection set: sorted unique node or shell indices.
struct NamedSelection {
  SetKind kind = SetKind::kNodes;
  std::vector<std::uint32_t> members;
};

class Document {
 public:
  // Takes a deck (read by io::read_deck, or built in code with an empty source). Node and shell
  // card lists shorter than the arrays are extended with CardRef{} (created in Meshwright).
  explicit Document(io::Deck deck, DocumentOptions options = {});
  ~Document();
  Document(Document&&) noexcept;
  Document& operator=(Document&&) noexcept;

  // Reads a deck (core/io/deck_io.h: format from the extension or the text when not given).
  static Result<Document> open(const std::filesystem::path& path, std::optional<io::DeckFormat> format = {},
                               const io::ReadOptions& read = {}, DocumentOptions options = {});

  const io::Deck& deck() const;
  const Model& model() const;
  const Versions& versions() const { return model().versions(); }
  const DocumentOptions& options() const;
  // The path the deck was opened from or last saved to; empty for a deck built in code.
  const std::filesystem::path& path() const;

  // --- Derived data, rebuilt or updated when stale (compares the model's Versions with the
  // stamp each was built from). References stay valid until the next call that refreshes them.
  const Topology& topology();
  // Full evaluation the first time, after a topology change or with other criteria; after
  // position-only edits QualityEvaluator::update over the moved nodes (nodes_moved_since).
  const quality::QualityEvaluator& quality(const quality::Criteria& criteria);
  // How the last quality() call brought the results up to date (shells re-evaluated, full or not;
  // shells = 0 and full = false when they were current).
  quality::UpdateStats last_quality_update() const;
  // Warnings of the last full evaluation (part labels in the criteria that the model lacks).
  const Diagnostics& quality_warnings() const;
  // Features and the original surface (DocumentOptions::keep_original_surface): fitted from the
  // positions as opened (or as after the last topology change). Every surface node gets a
  // patch. Without keep_original_surface: from the current positions, refitted after moves.
  const features::Features& features();
  const relax::OriginalSurface& original_surface();
  const features::FeatureParams& feature_params() const;
  // The model's position version the surface was fitted at.
  std::uint64_t surface_positions_version() const;

  // --- Edits
  // Applies `e` as one undo step: validated first (indices in range, sizes parallel, old values
  // equal to the current ones bit for bit, appends at the end, removals only of entities
  // created in Meshwright and only from the end, named-set names and members valid); on an
  // error (kInvalidArgument naming the change and field) nothing changes. Clears the redo
  // list, bumps the versions it touched and returns the inverse.
  Result<Edit> apply(const Edit& e);
  // The same without building the inverse (no copy of the edit); reports dropped history.
  Result<ApplyReport> apply_step(Edit e);
  // What the last apply/apply_step dropped from the history.
  const ApplyReport& last_report() const;
  bool can_undo() const;
  bool can_redo() const;
  Status undo();  // kInvalidArgument when there is nothing to undo
  Status redo();
  const History& history() const;
  HistoryDrop set_history_limit(std::size_t bytes);
  // Positions of an earlier (or redo) state without changing the document; see history.h.
  Result<StatePositions> positions_at(std::uint64_t state) const;
  // Per node distance between two states (deck length unit), nodes below the smaller count.
  Result<std::vector<double>> displacement(std::uint64_t from_state, std::uint64_t to_state) const;
  // Whether the model differs from the state last opened or saved (by history state).
  bool modified() const;

  // Nodes whose positions changed since the model's position version was `since`, ascending;
  // nullopt when that is unknown (older than the log keeps, or the topology changed since):
  // do a full refresh. An empty vector when `since` is the current version.
  std::optional<std::vector<std::uint32_t>> nodes_moved_since(std::uint64_t since) const;

  // --- Selections
  std::vector<std::uint8_t> node_selection() const;   // one byte per node: kNodeSelected
  std::vector<std::uint8_t> shell_selection() const;  // one byte per shell: kShellSelected
  std::vector<std::uint8_t> locked_nodes() const;     // one byte per node: kNodeLocked
  const NamedSelection* named_set(std::string_view name) const;  // nullptr when there is none
  const std::map<std::string, NamedSelection, std::less<>>& named_sets() const;
  // What the expression language's registered names mean in this document: every named set
  // as a node mask (a shell set: the nodes of its live shells; "lasso" and "visible" are named
  // sets too, see lasso_set_edit), and a resolver for "feature:N" = the nodes of the feature
  // region grown from the live shell labelled N with feature_params() on the current
  // topology (select::resolve_feature_region_name; kReference when no live shell has label N).
  // Names nobody provides stay a kReference error of the evaluation. The spans and the
  // resolver stay valid until the next change of the document (the resolver refreshes the
  // topology when called); evaluate on the thread that owns the document.
  select::Sources sources();

  // --- Visible-only selection (core/select/visibility.h)
  // The Embree scene of the live shells, built on the first call, refitted after position-only
  // edits over the nodes they moved (nodes_moved_since; all nodes when the log does not reach
  // back), rebuilt after a topology change. kInternal when Embree cannot build it. The pointer
  // stays valid until the next call of visibility_scene() or visible_nodes().
  Result<const select::VisibilityScene*> visibility_scene();
  // The visible nodes from `camera` in a width x height viewport (pixels): one byte per node,
  // 1 = visible. `candidates`: one byte per node (non-zero = test it); empty = the nodes live
  // shells use. `ids`: the renderer's exact ID image of this view (width * height entries,
  // shell index + 1, 0 = nothing); empty = rendered here by Embree primary rays (headless),
  // with the depth image too (select::visible_nodes' depth rule).
  // kInvalidArgument for a viewport outside 1..65536 pixels a side or over 2^26 pixels, or a
  // candidate mask or ID image of the wrong size.
  Result<std::vector<std::uint8_t>> visible_nodes(const Camera& camera, int width, int height,
                                                  std::span<const std::uint8_t> candidates = {},
                                                  std::span<const std::uint32_t> ids = {});

  // --- Saving
  // Writes the deck losslessly in its own format through io::write_deck (atomic, all files or
  // none; no file read is replaced unless policy.in_place). Then the observer's on_saved (the
  // journal is cleared only after the rename succeeded) and path() becomes `target`.
  Result<io::WriteReport> save(const std::filesystem::path& target, const io::WritePolicy& policy = {});

  void set_observer(DocumentObserver* observer);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// --- Edits that change selections (empty edits when nothing would change). Masks have one byte
// per node (shell); a mask of the wrong size is kInvalidArgument.
enum class SelectMode : std::uint8_t { kReplace, kAdd, kSubtract, kIntersect };

Result<Edit> select_nodes_edit(const Document& doc, std::span<const std::uint8_t> mask, SelectMode mode);
Result<Edit> select_shells_edit(const Document& doc, std::span<const std::uint8_t> mask, SelectMode mode);
// Inverts the node (shell) selection.
Edit invert_node_selection_edit(const Document& doc);
Edit invert_shell_selection_edit(const Document& doc);
// Sets (lock = true) or clears kNodeLocked on the nodes of `mask`.
Result<Edit> lock_nodes_edit(const Document& doc, std::span<const std::uint8_t> mask, bool lock);
// Creates or replaces a named set (members: any order, duplicates allowed; stored sorted
// unique). Names: see valid_set_name.
Result<Edit> set_named_set_edit(const Document& doc, std::string name, SetKind kind, std::span<const std::uint32_t> members);
Result<Edit> delete_named_set_edit(const Document& doc, std::string_view name);
// Moves nodes to new positions (spans parallel; deck length unit); nodes already there are left out.
Result<Edit> move_nodes_edit(const Document& doc, std::span<const NodeIndex> nodes, std::span<const double> x,
                             std::span<const double> y, std::span<const double> z, std::string description = "move nodes");

// The results of the selection tools as named node sets (replaced at each use, undoable):
// the nodes inside the last lasso, and the last visible-only result.
inline constexpr std::string_view kLassoSetName = "lasso";
inline constexpr std::string_view kVisibleSetName = "visible";
// Stores `mask` (one byte per node, non-zero = in) as the named node set "lasso" ("visible").
Result<Edit> lasso_set_edit(const Document& doc, std::span<const std::uint8_t> mask);
Result<Edit> visible_set_edit(const Document& doc, std::span<const std::uint8_t> mask);

// --- Set operations on the selections through the document (select/sets.h), as edits.
// Grows (shrinks) the node or shell selection by `rings` element rings (select::grow /
// shrink: rings <= 0 changes nothing). Needs the topology, hence the non-const document.
Edit grow_selection_edit(Document& doc, SetKind target, int rings);
Edit shrink_selection_edit(Document& doc, SetKind target, int rings);
// The shell selection from the node selection: the live shells whose nodes (corners and
// mid-side) are all / any selected, combined with the current shell selection by `mode`.
Edit shells_from_node_selection_edit(const Document& doc, select::ShellRule rule, SelectMode mode = SelectMode::kReplace);
// The node selection from the shell selection: all nodes of the selected live shells.
Edit nodes_from_shell_selection_edit(const Document& doc, SelectMode mode = SelectMode::kReplace);

// Whether `name` may name a set: at most 256 characters, a word the expression language reads
// as a name (a letter, then letters, digits, "_", ":" or "."; no keyword of the grammar such
// as "and" or "part": select::is_valid_set_name), not a built-in name (all, none, selected,
// selected_shells, locked) and not of the form "feature:N" (the resolver's). "lasso" and
// "visible" are allowed: they are where the tools keep their results.
bool valid_set_name(std::string_view name);

}  // namespace mw::edit
