// The editor's selection tools without ImGui (issue #16, "Selection tools"), so that a headless
// test drives them: the lasso and box drawn with the mouse, the modifier rules, the expression
// box's history and live count, and what each request becomes: one selection Edit applied
// through the Document (core/edit/document.h), so undo, redo and the journal cover it.
//
// The ImGui side (editor_select.cpp) only draws the panel and the lasso outline and turns mouse
// and keys into SelectRequests; the frame loop applies them once per frame
// (Editor::apply_select_requests), as DeformRequests are for the manipulator.
//
// Rules:
// - Modifiers at the release of a lasso or box (or at a feature click): none = replace,
//   Shift = add, Ctrl = subtract, Shift+Ctrl = intersect.
// - Node mode selects nodes (kNodeSelected); element mode selects shells (kShellSelected): a
//   lasso, box or expression takes the live shells whose nodes are all inside, a feature click
//   the region's shells.
// - A lasso or box takes only nodes of shown parts (the part tree's hidden parts are not
//   selected through the view); with "visible only", only nodes not hidden behind the surface
//   (Document::visible_nodes: Embree rays, or the renderer's exact ID image when given; with
//   parts hidden, rays and IDs of a scene of the shown parts only, so hidden parts hide nothing). The
//   lasso's result is also kept as the named set "lasso" (the last visible-only result as
//   "visible"), so expressions can say "lasso except part 3"; both in the same undo step.
// - Grow and shrink go by element rings (select::grow / shrink through the document's edits).
// - Delete: the edit layer removes a shell by setting kShellDeleted (edit.h, SetShellFlags), so
//   Delete deletes the selected live shells (element mode), or in node mode the live shells
//   whose nodes are all selected; undo restores them.
// Coordinates: pixels of the view the lasso was drawn in (x right, y down, as lasso.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "core/base/index.h"
#include "core/base/result.h"
#include "core/camera/camera.h"
#include "core/edit/document.h"

namespace mw::editor {

enum class SelectTarget : std::uint8_t { kNodes, kElements };
// What a left drag or click in the view does: orbit (and pick), draw a lasso, draw a box, or
// select the feature region of the clicked shell.
enum class DragTool : std::uint8_t { kOrbit, kLasso, kBox, kFeature };

// Shift adds, Ctrl subtracts, both intersect, neither replaces.
edit::SelectMode select_mode_from_modifiers(bool shift, bool ctrl);
const char* select_mode_name(edit::SelectMode mode);  // "replace", "add", "subtract", "intersect"

struct SelectRequest {
  enum class Kind : std::uint8_t { kExpression, kLasso, kBox, kFeature, kClear, kInvert, kGrow, kShrink, kDeleteElements };
  Kind kind = Kind::kClear;
  edit::SelectMode mode = edit::SelectMode::kReplace;  // kExpression, kLasso, kBox, kFeature
  std::string expression = {};                         // kExpression (selection.h)
  std::vector<glm::dvec2> polygon = {};                // kLasso, kBox: view pixels, closed automatically
  ShellIndex seed{};                                   // kFeature: the clicked shell
  double crease_deg = 30;                              // kFeature: crease angle, degrees
  int rings = 1;                                       // kGrow, kShrink
};

// Where requests are applied: the mode, and the view the lasso and box were drawn in.
struct SelectContext {
  SelectTarget target = SelectTarget::kNodes;
  bool visible_only = false;
  Camera camera;
  int width = 1, height = 1;                   // the view, pixels
  std::span<const std::uint8_t> part_visible;  // one byte per part, 0 = hidden (part tree); empty = all shown
  std::span<const std::uint32_t> ids;          // optional: the view's exact ID image, for visible only
};

// The edit `r` makes on `doc` in `c` (one undo step; Edit::empty() when nothing would change),
// or the error to show (a bad expression: kParse / kReference naming the column; a lasso point
// out of range; a seed out of range). Reads the document only (the topology may be refreshed).
Result<edit::Edit> selection_edit(edit::Document& doc, const SelectRequest& r, const SelectContext& c);

// The nodes a lasso or box of `polygon` takes in `c` (one byte per node, 1 = in), before the
// mode combines them with the selection: what selection_edit uses, for tests and the status.
Result<std::vector<std::uint8_t>> polygon_nodes(edit::Document& doc, std::span<const glm::dvec2> polygon,
                                                const SelectContext& c);

// The rectangle spanned by two corners, as a polygon (4 points, clockwise on screen).
std::vector<glm::dvec2> box_polygon(glm::dvec2 a, glm::dvec2 b);

// The lasso and the box under the mouse: press, moves, release. The lasso keeps a point when
// the mouse moved kMinStep pixels from the last one kept, at most kMaxPoints (then it stops
// growing; the last point follows the mouse), and is closed automatically.
class SelectionTool {
 public:
  static constexpr std::size_t kMaxPoints = 4096;
  static constexpr double kMinStep = 2.0;     // pixels between kept lasso points
  static constexpr double kMinExtent = 3.0;   // a box or lasso smaller than this (pixels) is a click

  DragTool tool = DragTool::kOrbit;

  // Whether a lasso or box is being drawn.
  bool active() const { return active_; }
  // Starts a lasso or box at `p` (the tool is kLasso or kBox; otherwise nothing happens and
  // false is returned: the press is the caller's, orbit or click).
  bool press(glm::dvec2 p);
  void move(glm::dvec2 p);
  // Ends the drag at `p`: the request, with the mode of the modifiers held now; nullopt when
  // nothing was drawn or it stayed within kMinExtent (a click: nothing is selected).
  std::optional<SelectRequest> release(glm::dvec2 p, bool shift, bool ctrl);
  // Esc: the drawing is dropped, nothing is requested.
  void cancel();
  // What to draw over the view while dragging (view pixels): the lasso's points so far, or the
  // box's four corners. Drawn as a closed polyline: the tool closes it at release too.
  std::vector<glm::dvec2> outline() const;

 private:
  bool active_ = false;
  DragTool drawing_ = DragTool::kOrbit;
  std::vector<glm::dvec2> points_;  // lasso; the box keeps its two corners
  glm::dvec2 lo_{0}, hi_{0};         // extent of what was drawn
};

// The expression box's history: the expressions run, oldest first, without repeats in a row;
// Up walks to older ones, Down back to newer and finally to the text that was being typed.
class ExpressionHistory {
 public:
  static constexpr std::size_t kMaxEntries = 200;
  void push(std::string text);
  // Up: the older entry to show, given the text in the box now (kept to come back to); nullopt
  // at the oldest. Down: the newer one, or the text typed before Up; nullopt when not browsing.
  std::optional<std::string> older(std::string_view current);
  std::optional<std::string> newer();
  const std::vector<std::string>& entries() const { return entries_; }

 private:
  std::vector<std::string> entries_;
  std::size_t cursor_ = 0;  // entries_.size() = not browsing
  std::string typed_;
};

// The live count under the expression box: the nodes (and, in element mode, the shells whose
// nodes are all in) the text names now, or the parse / evaluation error to show inline.
struct LiveCount {
  bool ok = false;
  std::size_t nodes = 0, shells = 0;
  std::string error;  // when !ok: "column 7: ..." as select::parse / evaluate say it
};
LiveCount count_expression(edit::Document& doc, std::string_view text, SelectTarget target);

// The --actions steps of the selection (editor.h): "x1/y1;x2/y2;..." -> points (view pixels);
// nullopt for a malformed or non-finite number, or fewer than `min_points` points.
std::optional<std::vector<glm::dvec2>> parse_pixel_points(std::string_view text, std::size_t min_points);

}  // namespace mw::editor
