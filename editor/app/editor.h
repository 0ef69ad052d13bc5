// meshwright-editor: the windowed editor (GLFW + Vulkan + Dear ImGui). The scene is drawn by the
// engine's Renderer into offscreen targets exactly as `meshwright render` draws headless; the
// window blits them and draws the ImGui panels on top. Two synchronized views show any two
// states side by side (the paper's multi-view mode): the reference deck, the start, a step of
// the history, the current state.
//
// Where it lives: this header (the state: documents, views, UI choices); editor_main.cpp (the
// frame loop, uploads to the views' renderers, main); editor_panel.cpp (the ImGui panel, dialogs,
// mouse and keys); editor_actions.cpp (what the panel, the keys and --actions request: undo/redo,
// history and compare, save, the journal at open); editor_jobs.cpp (the worker's jobs and the
// relaxation panel's requests); history_compare.h (the history panel's and compare view's logic
// without ImGui, tested headless); worker.h, relax_panel.h (tested with ImGui's null backend,
// tests/editor); editor_shell.cpp (status bar, open dialog, recent files, the unsaved question,
// the session script, the two views' states; their logic in session_script.h, recent_files.h,
// views.h, tested headless).
//
// The edited deck is an edit::Document (core/edit/document.h): it owns the model and its derived
// data (topology, features, incremental quality), and every change is an Edit applied through it,
// so relaxing is one undo step, journaled beside the deck (core/edit/journal.h). After an edit
// the views upload only the moved nodes' positions (Renderer::update_moved with
// Document::nodes_moved_since) and the glyphs of the incrementally updated quality.
//
//   meshwright-editor DECK [--reference DECK] [--recover ask|yes|no] [--actions LIST]
//                          [--screenshot PNG [--frames N]] [--replay FILE] [--record FILE]
//                          [--frame-log FILE]
//
// Input (editor/app/input.h): every frame's mouse and keys are one InputFrame, input_, filled
// from GLFW or from an input replay (--replay, docs/editor-replay.md; editor_replay.cpp), which
// ImGui sees too; handle_input, deform_input, the selection and rotation tools read input_ only.
// --record writes the user's events as a replay, --frame-log the per-frame times and marks
// (bench/editor/replay_perf.sh). A replay's "action STEP" lines run --actions steps; with a
// replay, --screenshot is taken at its quit. replay-dump-selection:PATH (an --actions step)
// writes the selected nodes' labels, one a line, for tests that recompute an edit headless.
//
// --actions (one per frame, for tests and reports; run_action): relax, undo, redo, compare,
// compare-with:K, goto:K, glyphs, field:state-displacement, save, save-as:PATH, confirm-save,
// cancel-save; the manipulator: lock:NODE, drag-normal:D, drag-slide:X/Y/Z, release, cancel,
// move-normal:D, relax-on-release:on|off; the rotation: rotate-axis:N1/N2 (through two nodes,
// labels), rotate-axis:N/normal|x|y|z or N/DX/DY/DZ (a node and a direction), rotate-drag:DEG
// (pressed on the ring and dragged, previewed; then release or cancel), rotate-exact:DEG; the
// relaxation panel: relax-panel:..., relax-start, relax-cancel, wait-idle, relax-map:... (below);
// the selection and the part tree: select-*, part-* (see Selection below);
// the shell: open:PATH (the unsaved question first when there are unsaved steps), quit (the
// same; without unsaved steps the editor ends at once, before any screenshot),
// leave-answer:save|discard|cancel (the question's buttons; discard deletes the steps' journal),
// save-script:PATH (the session's steps as a `meshwright edit` script; refused, naming them,
// when steps have no script operation), save-script-partial:PATH (written without those),
// view-state:LEFT/RIGHT (two views; each current, start, reference or a history row K).
//
// Mouse: left drag orbit, right or middle drag pan, wheel zoom, left click pick (element and
// nearest node; the manipulator is placed on that node). Keys: F fit, 1-4 views (iso, front,
// top, side), P perspective/orthographic, G glyphs, E edges, R relax (the relaxation panel's
// settings; defaults as `meshwright relax`), Ctrl+Z undo, Ctrl+Y or Ctrl+Shift+Z redo, C compare, Ctrl+S
// save, Esc cancels the manipulator's drag and a lasso or box in progress, L lasso tool, B box
// tool, Delete deletes the selection's shells (see Selection below), Ctrl+O open (the open
// dialog), Ctrl+Q quit (the window's close button likewise: with unsaved steps, asked first:
// save, discard, cancel).
//
// The shell (editor_shell.cpp): the status bar below the side panel (nodes, shells, selected
// nodes, frame time, the running operation: the worker's job and its progress, or the drag);
// the File section: open (a path entry with the folder's listing; decks by their extension),
// recent files ($XDG_CONFIG_HOME/meshwright/recent, bounded; --screenshot runs leave it alone),
// "save steps as script" (session_script.h: each tool records the script operations of the
// steps it makes; a step nobody recorded, e.g. recovered from a journal, is named in the dialog
// and the script is only written without it when asked), quit. Two views: each view's state
// chosen from the reference, the history (start, step k) or current, labelled over the view,
// one camera fitted to a half's aspect ratio over both states; glyphs only on the current
// state; edits wait while the right view shows another state.
//
// The manipulator (paper, Fig. 3; editor/app/deform_tool.h for its logic, editor_deform.cpp for
// its panel, mouse handling and drawing): an arrow along the node's normal and a disk in its
// tangent plane; dragging one previews the deformation of the selection (or, with nothing
// selected, the nodes within the panel's radius) every frame, with the preview's glyphs; the
// release is one undo step, the local relaxation folded into it when "relax on release" is on.
// The panel and the mouse queue DeformRequests; the frame loop carries them out.
//
// The rotation tool (paper, Fig. 4(b); the deformation panel's "rotate"): "pick the axis" takes
// the next click's node as the axis' first node and, for "second node", the next one as its
// second; otherwise the axis runs along the first node's normal, x, y, z or a typed direction.
// A ring is drawn around the axis; dragging on it describes an arc whose angle (degrees, right-
// handed about the axis, shown beside the ring) turns the region (selection or radius, as for
// the manipulator) with the panel's weights, free ends followed fully when "free ends" is on;
// previewed like the arrow drag, released as one undo step (relax folded in), Esc cancels;
// "rotate by [deg]" turns by an exact angle.
//
// Selection (editor/app/selection_tool.h for the logic, editor_select.cpp for the panel, mouse
// and drawing): the tool mode keys L (lasso) and B (box) switch a left drag from orbit to
// drawing a lasso (a polyline over the view, closed automatically) or a box; the same key again,
// or "orbit" in the panel, goes back. Shift at the release adds, Ctrl subtracts, both
// intersect; Esc cancels a lasso or box in progress. "feature" in the panel makes a click
// select the feature region of the clicked shell at the panel's crease angle. The expression
// box (selection.h's language) applies on Enter, Up / Down walk its history, and the count of
// what it names follows the typing (a parse error shown inline). Clear, invert, grow and
// shrink (by element rings); node or element mode; "visible only" takes only nodes not hidden
// behind the surface. Delete deletes the selected shells (element mode) or the shells whose
// nodes are all selected (node mode): kShellDeleted, an edit like any other. Every change is
// one selection edit through the document (undo, redo, journal); the selected nodes (element
// mode: the selected shells' nodes) are drawn as octahedra, see-through where hidden.
// The part tree (editor/app/part_tree.h): one row per part (label, title, live shells,
// thickness in the deck unit, material, colour); its checkbox shows or hides the part, a
// double-click isolates it. Hidden parts are not drawn (Renderer::set_part_visibility) and the
// lasso and box skip their nodes; visibility is a view state, not an edit.
//
// --actions steps of the selection (view pixels of the edited view, x right, y down; a step
// runs at once, as the mouse would have done it):
//   select-expr:EXPR          the expression box (no ',' inside: --actions splits on it; use
//                             "or" or "|" instead)
//   select-lasso:X/Y;X/Y;...  a lasso pressed at the first point, dragged through the others
//   select-box:X/Y;X/Y        a box from corner to corner
//   select-feature:SHELL/ANGLE  the feature region of the shell labelled SHELL (ANGLE degrees;
//                             without /ANGLE the panel's)
//   select-with:none|shift|ctrl|shift+ctrl  the modifiers the following select steps are
//                             released with (replace, add, subtract, intersect)
//   select-mode:nodes|elements, select-visible-only:on|off
//   select-clear, select-invert, select-grow[:N], select-shrink[:N], select-delete
//   part-show:LABEL, part-hide:LABEL, part-isolate:LABEL, part-show-all
//   select-report             prints the selection's size and the last undo step (tests, replays)
//
// Saving goes through Document::save (lossless, atomic; the journal restarts only after the
// rename). Replacing the deck that was read, or any existing file with "Save as", is asked
// first (a confirmation dialog); "Save as" writes the deck's own format to another path, which
// becomes the document's.
//
// History and compare (editor/app/history_compare.h): the panel lists the undo/redo steps;
// clicking one undoes or redoes to it through the document. The compare toggle (C) shows the
// chosen earlier (or redo) state instead of the current one without changing the document: the
// renderer rewrites only the nodes that differ (Renderer::show_positions) and goes back the same
// way. While comparing, edits (relax, undo, redo, going to a step) are refused with a message:
// they would change a state the view does not show. The "displacement (vs chosen state)" field
// colours each node by its distance between the chosen state and the current one.
//
// Long operations run on the worker (editor/app/worker.h; editor_jobs.cpp): a job computes an
// edit from the document off the UI thread with progress and cancel, and the frame loop applies
// it through the document once it finished (poll_worker), so a cancelled job leaves the model
// bit for bit. While a job reads the document every edit is refused with a message naming it.
// The relaxation panel (editor/app/relax_panel.h): crease angle, full or hierarchical (seed: the
// picked node, else the worst element), the selected nodes only, iteration limit, progress and
// cancel; afterwards the colour maps "displacement by the relaxation" and "distance to the
// surface before it" (computed on the worker) with a range and a legend. --actions steps:
//   relax                           start with the panel's settings, wait, apply (one step)
//   relax-start, relax-cancel       start on the worker and return at once; cancel the job
//   wait-idle                       wait for every job (and follow-ups) and apply it
//   jobs-hold:on|off                keep a finished job unapplied, as if it still ran (scripts that
//                                   cancel or try edits meanwhile, whatever the machine's speed)
//   relax-panel:full|hierarchical   the method; relax-panel:selection:on|off (selected nodes only)
//   relax-panel:iterations:N, relax-panel:crease:DEG
//   relax-map:displacement|distance|none   the colour map after a relaxation
// The penetration panel (editor/app/penetration_panel.h; editor_penetration.cpp): parts, against
// and exclude as selection expressions, minimum depth; check and fix on the worker with progress
// and cancel (the fix one undo step, the list then from the fix's own check of its result); the
// list per part pair and worst node, a click flies the view there; the depth map
// (FieldChoice::kPenetration, perforations striped). --actions steps:
//   pen-parts:EXPR, pen-against:EXPR   the boxes
//   pen-check, pen-fix                 start on the worker (wait-idle waits and applies)
//   pen-fly:K                          fly to worst-node row K;  pen-map:off
//
// Fields (editor/common/fields.h, shared with `meshwright render`: values, unit, default range,
// title): part, quality, a metric, thickness (undefined grey where unknown), displacement (vs
// the reference deck or the chosen state), distance (to the reference deck's surface, else to
// the deck as opened), distance between parts (issue 17: the nodes of the "from parts" box's
// parts coloured by their signed distance to the surface of the "to parts" box's, along the
// target's normal, coolwarm, in the deck unit; flanges read best with a range of a few mm).
// --actions field:thickness, field:distance, field:part-distance:FROM;TO (selection
// expressions naming whole parts) choose them; field-range:LO/HI sets a fixed colour range.
//
// The quality panel (editor/app/quality_panel.h; editor_quality.cpp): the criteria (preset or
// criteria file), editable thresholds of the default set (a change re-evaluates), failed and
// warned shells per criterion, a histogram per judged metric with its thresholds marked, the
// worst elements (a click fits the view to the shell's neighbourhood, keeping its direction,
// and picks it: pick text and hierarchical seed), glyphs on/off. --actions steps:
//   quality-preset:crash|crash-openradioss, quality-file:PATH
//   quality-threshold:NAME=VALUE    NAME a criteria-file key, optionally .warning or .failure
//                                   (default), e.g. quality-threshold:warpage.warning=8
//   fly-worst:K                     fly to the K-th worst element (1 = the worst)
//   quality-glyphs:on|off
//   show-panel:quality|relax        scroll the side panel to that section (screenshots)
#pragma once

#define GLFW_INCLUDE_NONE
#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/camera/camera.h"
#include "core/edit/document.h"
#include "core/edit/journal.h"
#include "core/model/units.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "editor/app/deform_tool.h"
#include "editor/app/editor_select.h"
#include "editor/app/editor_shell.h"
#include "editor/app/history_compare.h"
#include "editor/app/input.h"
#include "editor/app/quality_panel.h"
#include "editor/app/relax_panel.h"
#include "editor/app/worker.h"
#include "editor/app/penetration_panel.h"
#include "editor/common/fields.h"
#include "editor/app/replay.h"
#include "engine/context.h"
#include "engine/renderer.h"
#include "engine/swapchain.h"
#include "engine/target.h"

namespace mw::editor {

constexpr int kPanelWidth = 330;  // pixels of the ImGui side panel; the views get the rest

// One deck shown in a view: its document (model, derived data, undo history) and the criteria
// its quality is judged by.
struct Shown {
  std::string path;
  edit::Document doc;
  quality::Criteria criteria = quality::crash_preset();
  DeckUnits units;  // the deck's length unit, as the commands resolve it (core/model/units.h)

  explicit Shown(std::string p, edit::Document d) : path(std::move(p)), doc(std::move(d)) {
    // The crash preset's lengths are in mm: scaled to the deck's unit, as check and relax do.
    units = resolve_length_unit(doc.model(), std::nullopt);
    quality::scale_lengths(criteria, 1.0 / mm_per_unit(units.length));
  }
  const Model& model() const { return doc.model(); }
  // Up to date with the model: a full evaluation at first, then only the moved nodes' shells.
  const quality::QualityEvaluator& quality() { return doc.quality(criteria); }
};

struct View {
  std::unique_ptr<engine::OffscreenTarget> target;
  std::unique_ptr<engine::Renderer> renderer;
  Shown* shown = nullptr;
  int x = 0;  // left edge in the window, pixels
  // What the renderer holds: the document's versions at the last upload, and the quality
  // results' positions version behind its glyphs (0 = nothing uploaded yet).
  const Shown* uploaded = nullptr;
  std::uint64_t positions = 0, topology = 0, quality = 0;
  // The history state the renderer shows in place of the model's positions (compare), if any.
  std::optional<std::uint64_t> compare_shown;
  // The manipulator's drag preview: its positions drawn (Renderer::show_positions) and its
  // glyphs given, as of preview generation `preview` (0 = none shown).
  std::uint64_t preview = 0;
  bool preview_glyphs = false;
};

// What the deformation panel, the input code and --actions ask of the manipulator; the frame
// loop carries them out through the document (Editor::apply_deform_requests).
struct DeformRequest {
  enum class Kind { kLock, kUnlock, kPress, kDrag, kRelease, kCancel, kExact, kSetAxis, kClearAxis } kind = Kind::kCancel;
  NodeIndex node = {};           // kLock
  Handle handle = Handle::kNone; // kPress, kExact
  Vec3 amount{};                 // kDrag, kExact: along the arrow amount.x, on the disk the vector (deck unit), on the arc amount.x degrees
  AxisSpec axis = {};            // kSetAxis
};

// What to do with a journal found beside the deck at open (--recover).
enum class RecoverChoice { kAsk, kYes, kNo };

// The field menu; the values, unit, range and title come from editor/common/fields.h.
enum class FieldChoice { kPart, kQuality, kMetric, kThickness, kDisplacement, kStateDisplacement, kDistance, kRelaxMap,
                         kPenetration, kPartDistance };

struct UiState {
  FieldChoice field = FieldChoice::kPart;
  int metric = static_cast<int>(quality::Metric::kWarpage);
  int color_map = 0;
  float range[2] = {0, 1};
  bool auto_range = true;
  // The part-distance field (issue 17): the nodes of `distance_from`'s parts coloured by their
  // signed distance to the surface of `distance_to`'s (selection expressions naming whole parts).
  char distance_from[256] = "all", distance_to[256] = "all";
  bool glyphs = true, edges = true, features = true, dual = false, perspective = true;
  bool lod = true;  // level of detail where shells are a few pixels (engine/lod.h)
  std::string pick_text = "click an element to pick it";
  std::string status;
};

class Editor {
 public:
  struct Options {
    std::string deck, reference, screenshot;
    int frames = 3;
    RecoverChoice recover = RecoverChoice::kAsk;
    // Steps run one per frame before the screenshot (tests, reports): relax, undo, redo.
    std::vector<std::string> actions;
    // The input replay to play, the file to record the user's events to, the frame-time log
    // (editor_replay.cpp, docs/editor-replay.md). With a replay, --screenshot is taken at its quit.
    std::string replay, record, frame_log;
  };
  int run(const Options& o);
  ~Editor();

 private:
  Status make_views(std::uint32_t w, std::uint32_t h);
  // Brings the view's renderer up to date with its document (see View).
  Status upload(View& v);
  fields::ScalarField field_of(View& v);
  void draw_panel();
  void handle_input();
  void pick(double px, double py);
  engine::DrawOptions draw_options() const;
  // The worker (editor_jobs.cpp): a relaxation with the relaxation panel's settings started on
  // it (`wait`: until it finished and was applied, for --actions relax), the finished job's edit
  // applied once per frame, edits refused while a job reads the document.
  void start_relax(bool wait);
  void poll_worker();
  bool job_blocks_editing();
  // The relaxation panel's section, its colour maps (FieldChoice::kRelaxMap) and --actions steps.
  void draw_relax_panel();
  void show_relax_map(RelaxMap map);
  void relax_map_values(const Shown& shown, std::vector<float>& values) const;
  std::string relax_map_title() const;
  bool run_relax_action(const std::string& action);
  // The quality panel's section, its requests (editor_quality.cpp) and --actions steps.
  void draw_quality_panel();
  void set_criteria(quality::Criteria criteria);
  void fly_to_shell(ShellIndex shell);
  bool run_quality_action(const std::string& action);
  // The penetration panel (editor_penetration.cpp): check and fix on the worker, the depth map
  // of the last check (FieldChoice::kPenetration), a listed node flown to, --actions pen-*.
  void draw_penetration_panel();
  void start_penetration_check();
  void start_penetration_fix();
  void fly_to_node(NodeIndex node);
  fields::ScalarField penetration_field_of(const Shown& shown) const;
  bool run_penetration_action(const std::string& action);
  void undo();
  void redo();
  // The journal at open, after probe_: with `recover`, a recoverable journal is replayed and
  // appended to, one that cannot be applied (another deck's, corrupt) is replaced by a new one;
  // without, the first is discarded (a new journal) and the second kept (nothing journaled).
  void start_journal(bool recover);
  void draw_recovery_question();
  // Save (Ctrl+S, `target` empty: the deck's own path) and Save as: asks before replacing an
  // existing file (the deck read above all), else saves at once.
  void request_save(const std::string& target);
  void save_now(std::string target);  // by value: callers pass *pending_save_, which it resets
  void draw_save_question();
  bool editing_blocked();
  // The compare toggle (C), the compared state (the history panel's radio buttons) and a click
  // on a step of the history (undo or redo to it).
  void toggle_compare();
  void choose_compare_state(std::uint64_t state);
  void go_to_step(std::uint64_t state);
  // "start" or "step 3 (relax ...)" for a state of the edited deck's history.
  std::string state_label(std::uint64_t state) const;
  // The history section of the panel.
  void draw_history();
  // The colour bar of the state displacement field over the edited view (ImGui foreground).
  void draw_field_legend();
  // One of Options::actions; false for an unknown name.
  bool run_action(const std::string& action);
  // "quality: N shells failed, M warned" for the edited deck (stdout, for tests and reports).
  std::string quality_line();
  // Width / height of one view for a framebuffer of fb_w x fb_h: two views (reference | edited)
  // share the width beside the panel, so each fits the model to its own half.
  double view_aspect(int fb_w, int fb_h) const;
  // The camera of `preset` fitting the edited deck and, with two views, the reference too.
  Camera fit_view(ViewPreset preset) const;
  // "reference" and "edited" over the two views (ImGui foreground, window coordinates).
  void draw_view_labels() const;
  // The manipulator (editor_deform.cpp): the deformation panel's section, the mouse on the
  // widget (true when it took the mouse: no orbit), the requests applied once per frame, the
  // drag preview brought into the edited view's renderer, and the widget drawn over the view.
  void draw_deform_panel();
  bool deform_input(double x, double y, bool left, bool pressed_now);
  void apply_deform_requests();
  Status sync_preview(View& v);
  void draw_manipulator();
  View& edited_view() { return views_[1].target ? views_[1] : views_[0]; }
  // The rotation tool (editor_deform.cpp): its panel section, a picked node taken as an axis
  // node (true when it was), the ring drawn, and its --actions (rotate-...; false: not one).
  void draw_rotate_panel();
  bool rotate_pick(NodeIndex node);
  void draw_ring();
  bool run_rotate_action(const std::string& action);
  RotatePanel rotate_panel_;
  // The selection tools and the part tree (editor_select.cpp; logic in selection_tool.h and
  // part_tree.h): panel sections, the mouse on the lasso / box / feature click (true when it
  // took the mouse: no orbit), L / B / Esc / Delete, the requests applied once per frame, the
  // selection and shown parts brought into the renderers, the lasso outline, --actions' steps.
  void draw_select_panel();
  bool select_input(double x, double y, bool left, bool pressed_now);
  std::optional<ShellIndex> shell_under(double px, double py);
  void select_keys();
  void apply_select_requests();
  Status sync_selection();
  void draw_selection_overlay();
  bool run_select_action(const std::string& action);
  SelectUi select_;
  // The application shell (editor_shell.cpp): status bar, open dialog and recent files, the
  // unsaved-changes question, the session script, the two views' states; keys Ctrl+O, Ctrl+Q.
  void draw_status_bar();
  float status_bar_height() const;  // below the side panel (pixels, ImGui's)
  void draw_shell_panel();
  void draw_shell_dialogs();
  void shell_keys();
  bool run_shell_action(const std::string& action);
  // The frame loop's end condition: the window closed or Ctrl+Q, after the unsaved question.
  bool quit_requested();
  void request_leave(ShellState::Leave what, const std::string& open_path = {});
  // Replaces the edited document by the deck at `path` (the journal question asked as at start).
  void open_deck(const std::string& path);
  // Once a deck is open (at start or by open_deck): the session's start, the recent list.
  void after_open();
  // A step just applied by a tool: its script operations for the session script. `judged_by`:
  // the criteria its relaxation judged with (nullptr: relax's own default, the crash preset in
  // mm); a script judges with the crash preset in the deck's unit, so another one (a criteria
  // file, edited thresholds, a deck not in mm) makes the step one without an exact script op.
  void record_step(std::vector<std::string> ops, const quality::Criteria* judged_by);
  bool script_judges_alike(const quality::Criteria* judged_by) const;
  // The two views: the deck view i of n shows, what its renderer shows instead of the model's
  // positions, its draw options, its label; edits wait while the right view is not current.
  Shown* view_shown(int i, int nviews);
  const StateCompare* view_override(View& v);
  engine::DrawOptions view_draw_options(const View& v, engine::DrawOptions opt);
  std::string view_label(int i) const;
  bool views_block_editing();
  void extend_depth_box(BoundingBox& box) const;
  ShellState shell_;
  SessionRecorder session_;

  DeformTool tool_;
  DeformPanel deform_panel_;
  std::vector<DeformRequest> deform_requests_;
  bool pick_locks_manipulator_ = true;
  Handle hover_ = Handle::kNone;
  double tool_press_x_ = 0, tool_press_y_ = 0;  // pixels of the edited view where the drag started
  bool tool_mouse_ = false;                     // the left button went down on a handle and is held
  std::uint64_t preview_generation_ = 0;        // bumped at each drag step
  float exact_distance_ = 1.0f, exact_slide_[3] = {1, 0, 0};
  std::string deform_text_ = "click a node (P picks) to place the manipulator";

  // This frame's mouse and keys (editor/app/input.h): read them here, never from GLFW directly.
  InputFrame input_;
  GlfwInput glfw_input_;
  // Fills input_ for the frame (after ImGui_ImplGlfw_NewFrame, before ImGui::NewFrame): from
  // GLFW, or the replay's events due (given to ImGui too); records them with --record.
  void begin_input_frame();
  // The replay (editor_replay.cpp): read at start (errors name file:line), its positions
  // resolved through the camera, its "action" lines run after the input (false: an unknown
  // one), its screenshots and quit after the frame is drawn (false: leave the loop), and the
  // recording and frame log written at exit.
  Status start_replay(const Options& o);
  Result<ReplayPlayer::Resolved> replay_position(const ReplayPosition& p);
  bool run_replay_steps();
  // --actions replay-dump-selection:PATH: the selected nodes' labels, one a line (index order),
  // written atomically: what a test needs to recompute an edit of a lasso's selection headless.
  void replay_dump_selection(const std::string& path);
  bool replay_wants_shot() const;
  bool end_replay_frame(bool drawn, const std::vector<std::uint8_t>& shot, int& rc);
  void finish_replay();
  // A worker operation runs or is queued (the replay's wait-idle waits for false).
  bool worker_busy() const;
  ReplayRun replay_;
  std::string replay_path_;  // the --replay file: an input, never an output
  bool replay_failed_ = false;
  std::string screenshot_at_quit_;  // --screenshot with a replay

  GLFWwindow* window_ = nullptr;
  std::unique_ptr<engine::Context> ctx_;
  std::unique_ptr<engine::Swapchain> swapchain_;
  VkRenderPass scene_pass_ = VK_NULL_HANDLE;
  VkDescriptorPool imgui_pool_ = VK_NULL_HANDLE;
  std::optional<Shown> doc_, ref_;
  std::unique_ptr<edit::DocumentJournal> journal_;  // attached to doc_ while it exists
  CompareController compare_;                       // the edited deck's compare view
  std::vector<HistoryRow> rows_;                    // the history panel's rows, as of rows_key_
  std::array<std::uint64_t, 4> rows_key_{};
  std::optional<std::string> pending_save_;  // the target of a save waiting for the confirmation
  char save_as_[1024] = {};                  // the panel's "save as" path
  edit::RecoveryProbe probe_;
  bool asking_recovery_ = false;  // the question is open; no edits until it is answered
  View views_[2];
  Camera camera_;
  UiState ui_;
  PenetrationPanel penetration_panel_;
  std::shared_ptr<const contact::PenetrationReport> penetration_report_;  // the last check, at penetration_state_
  std::uint64_t penetration_state_ = 0;
  engine::FieldDisplay field_shown_;
  engine::Legend field_legend_;  // the edited deck's field legend (fields::field_legend), for draw_field_legend  // the edited deck's field as last uploaded (location, threshold)
  bool dirty_field_ = true;
  ViewPreset preset_ = ViewPreset::kIso;  // the last view preset chosen (refit when the views split)
  double press_x_ = 0, press_y_ = 0, last_x_ = 0, last_y_ = 0;
  bool dragging_ = false, moved_ = false;
  RelaxPanel relax_panel_;
  QualityPanel quality_panel_;
  std::optional<RelaxMaps> relax_maps_;  // the last relaxation's colour maps
  // Last: destroyed first, so a running job (cancelled and joined) never outlives the documents.
  bool hold_jobs_ = false;  // --actions jobs-hold:on: finished jobs wait unapplied (scripted cancels)
  Worker worker_;
};

// Opens a deck as a document (errors and the first reader warnings on stderr).
std::optional<Shown> load(const std::string& path);

}  // namespace mw::editor
