// meshwright-editor: the windowed editor (GLFW + Vulkan + Dear ImGui). The scene is drawn by the
// engine's Renderer into offscreen targets exactly as `meshwright render` draws headless; the
// window blits them and draws the ImGui panels on top. Two synchronized views show the
// reference deck and the edited one side by side (the paper's multi-view mode).
//
// The edited deck is an edit::Document (core/edit/document.h): it owns the model and its derived
// data (topology, features, incremental quality), and every change is an Edit applied through it,
// so relaxing is one undo step, journaled beside the deck (core/edit/journal.h). After an edit
// the views upload only the moved nodes' positions (Renderer::update_moved with
// Document::nodes_moved_since) and the glyphs of the incrementally updated quality.
//
//   meshwright-editor DECK [--reference DECK] [--recover ask|yes|no] [--actions LIST]
//                          [--screenshot PNG [--frames N]]
//
// Mouse: left drag orbit, right or middle drag pan, wheel zoom, left click pick (element and
// nearest node). Keys: F fit, 1-4 views (iso, front, top, side), P perspective/orthographic,
// G glyphs, E edges, R relax the model once (the `meshwright relax` defaults), Ctrl+Z undo,
// Ctrl+Y or Ctrl+Shift+Z redo, C compare, Ctrl+S save.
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
#include <CLI/CLI.hpp>
#define GLFW_INCLUDE_NONE
#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/edit/document.h"
#include "core/edit/history.h"
#include "core/edit/journal.h"
#include "core/edit/relax_operation.h"
#include "core/io/deck_io.h"
#include "core/io/output_files.h"
#include "core/model/compare.h"
#include "core/model/rigid.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/quality/metrics.h"
#include "core/relax/relax.h"
#include "core/topology/topology.h"
#include "core/camera/camera.h"
#include "editor/app/history_compare.h"
#include "engine/context.h"
#include "engine/legend.h"
#include "engine/pick.h"
#include "engine/renderer.h"
#include "engine/swapchain.h"
#include "engine/target.h"
#include "editor/common/png_write.h"


namespace mw::editor {
namespace {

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
};

// What to do with a journal found beside the deck at open (--recover).
enum class RecoverChoice { kAsk, kYes, kNo };

enum class FieldChoice { kPart, kQuality, kMetric, kDisplacement, kStateDisplacement };

struct UiState {
  FieldChoice field = FieldChoice::kPart;
  int metric = static_cast<int>(quality::Metric::kWarpage);
  int color_map = 0;
  float range[2] = {0, 1};
  bool auto_range = true;
  bool glyphs = true, edges = true, features = true, dual = false, perspective = true;
  bool lod = true;  // level of detail where shells are a few pixels (engine/lod.h)
  std::string pick_text = "click an element to pick it";
  std::string status;
};

void check_vk(VkResult r) {
  if (r != VK_SUCCESS) std::fprintf(stderr, "ImGui Vulkan backend: VkResult %d\n", int(r));
}

std::optional<Shown> load(const std::string& path) {
  Result<edit::Document> d = edit::Document::open(path);
  if (!d) {
    std::cerr << d.error().to_string() << "\n";
    return std::nullopt;
  }
  const Diagnostics& warnings = d->deck().warnings;
  for (std::size_t i = 0; i < warnings.size() && i < 50; ++i) std::cerr << warnings[i].to_string() << "\n";
  return std::optional<Shown>(std::in_place, path, std::move(*d));
}

class Editor {
 public:
  struct Options {
    std::string deck, reference, screenshot;
    int frames = 3;
    RecoverChoice recover = RecoverChoice::kAsk;
    // Steps run one per frame before the screenshot (tests, reports): relax, undo, redo.
    std::vector<std::string> actions;
  };
  int run(const Options& o);
  ~Editor();

 private:
  Status make_views(std::uint32_t w, std::uint32_t h);
  // Brings the view's renderer up to date with its document (see View).
  Status upload(View& v);
  void field_of(View& v, std::vector<float>& values, engine::FieldLocation& loc);
  void draw_panel();
  void handle_input();
  void pick(double px, double py);
  engine::DrawOptions draw_options() const;
  void relax_once();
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
  bool dirty_field_ = true;
  ViewPreset preset_ = ViewPreset::kIso;  // the last view preset chosen (refit when the views split)
  double press_x_ = 0, press_y_ = 0, last_x_ = 0, last_y_ = 0;
  bool dragging_ = false, moved_ = false;
};

Status Editor::make_views(std::uint32_t w, std::uint32_t h) {
  const int nviews = ui_.dual && ref_ ? 2 : 1;
  const std::uint32_t vw = std::max<std::uint32_t>(16, (w > kPanelWidth ? w - kPanelWidth : 16) / nviews);
  for (int i = 0; i < 2; ++i) {
    View& v = views_[i];
    if (i >= nviews) {
      v.target.reset();
      continue;
    }
    v.shown = nviews == 2 && i == 0 ? &*ref_ : &*doc_;
    v.x = kPanelWidth + i * int(vw);
    if (!v.target || v.target->width() != vw || v.target->height() != h) {
      auto t = engine::OffscreenTarget::create(*ctx_, scene_pass_, vw, std::max<std::uint32_t>(h, 16));
      if (!t) return t.take_error();
      v.target = std::move(*t);
    }
    if (!v.renderer) {
      auto r = engine::Renderer::create(*ctx_, scene_pass_);
      if (!r) return r.take_error();
      v.renderer = std::move(*r);
    }
    if (Status s = upload(v); !s) return s;
  }
  return ok_status();
}

void Editor::field_of(View& v, std::vector<float>& values, engine::FieldLocation& loc) {
  Shown& d = *v.shown;
  const Model& m = d.model();
  values.clear();
  loc = engine::FieldLocation::kNone;
  if (ui_.field == FieldChoice::kQuality) {
    loc = engine::FieldLocation::kShell;
    for (auto s : d.quality().status()) values.push_back(float(s));
  } else if (ui_.field == FieldChoice::kMetric) {
    loc = engine::FieldLocation::kShell;
    const quality::FloatMetricArrays& metrics = d.quality().metrics();
    for (std::size_t e = 0; e < m.shells.size(); ++e) values.push_back(float(metrics.value(quality::Metric(ui_.metric), e)));
  } else if (ui_.field == FieldChoice::kDisplacement && ref_) {
    loc = engine::FieldLocation::kNode;
    for (double moved : displacement_by_label(m, ref_->model()).value) values.push_back(float(moved));
  } else if (ui_.field == FieldChoice::kStateDisplacement) {
    loc = engine::FieldLocation::kNode;
    values.assign(m.nodes.size(), 0.0f);  // the reference view: its deck has no such history
    if (&d != &*doc_) return;
    Result<const StateCompare*> c = compare_.comparison(d.doc);
    if (!c) {
      ui_.status = "displacement field: " + c.error().to_string();
      return;
    }
    for (std::size_t i = 0; i < values.size() && i < (*c)->distance.size(); ++i) values[i] = float((*c)->distance[i]);
  }
}

Status Editor::upload(View& v) {
  Shown& d = *v.shown;
  const Model& m = d.model();
  const Versions now = d.doc.versions();
  const Topology& topo = d.doc.topology();
  if (v.uploaded != &d || now.topology != v.topology) {
    if (Status s = v.renderer->update(m, topo, d.doc.features().edge_bits); !s) return s;
  } else if (now.positions != v.positions) {
    // A position-only edit (relax, undo, redo): only the moved nodes' positions.
    const std::optional<std::vector<std::uint32_t>> moved = d.doc.nodes_moved_since(v.positions);
    if (moved) {
      if (auto r = v.renderer->update_moved(m, topo, *moved); !r) return r.take_error();
    } else if (Status s = v.renderer->update(m, topo, d.doc.features().edge_bits); !s) {
      return s;
    }
  }
  // Compare: the chosen state's positions where they differ, or the model's again.
  if (&d == &*doc_) {
    if (Status s = show_in_renderer(*v.renderer, compare_.shown(d.doc), v.compare_shown); !s) return s;
  }
  // The glyphs follow the quality results, updated over the moved nodes' shells only.
  const quality::QualityEvaluator& q = d.quality();
  if (v.uploaded != &d || now.topology != v.topology || q.positions_version() != v.quality) {
    if (Status s = v.renderer->set_quality(q.failed(), q.warned(), q.metrics().shape); !s) return s;
    v.quality = q.positions_version();
  }
  v.uploaded = &d;
  v.positions = now.positions;
  v.topology = now.topology;
  std::vector<float> values;
  engine::FieldLocation loc;
  field_of(v, values, loc);
  if (loc != engine::FieldLocation::kNone) {
    if (ui_.auto_range && &v == &views_[0]) {
      const engine::ValueRange r = engine::finite_range(values);
      ui_.range[0] = r.lo, ui_.range[1] = r.hi;
      if (ui_.field == FieldChoice::kQuality) ui_.range[0] = 0, ui_.range[1] = 2;
      if (ui_.field == FieldChoice::kStateDisplacement) {  // from zero, over the edited deck's values
        Result<const StateCompare*> c = compare_.comparison(doc_->doc);
        ui_.range[0] = 0;
        ui_.range[1] = c && (*c)->max_distance > 0 ? float((*c)->max_distance) : 1.0f;
      }
    }
    if (Status s = v.renderer->set_field(values); !s) return s;
    const engine::ColorMap maps[] = {engine::ColorMap::kRainbow, engine::ColorMap::kViridis,
                                     engine::ColorMap::kCoolWarm, engine::ColorMap::kGray};
    const engine::ColorMap map = ui_.field == FieldChoice::kQuality ? engine::ColorMap::kTraffic : maps[ui_.color_map];
    if (Status s = v.renderer->set_color_map(map); !s) return s;
  }
  return ok_status();
}

engine::DrawOptions Editor::draw_options() const {
  engine::DrawOptions opt;
  // The glyphs judge the current state: not drawn over another state's positions.
  opt.glyphs = ui_.glyphs && !compare_.active();
  opt.edges = ui_.edges;
  opt.features = ui_.features;
  if (!ui_.lod) opt.lod_pixels = 0;
  opt.background = {0.93f, 0.94f, 0.96f, 1.0f};
  if (ui_.field != FieldChoice::kPart) {
    opt.field.location = engine::FieldLocation::kShell;
    if (ui_.field == FieldChoice::kDisplacement || ui_.field == FieldChoice::kStateDisplacement)
      opt.field.location = engine::FieldLocation::kNode;
    opt.field.range_min = ui_.range[0];
    opt.field.range_max = ui_.range[1];
    if (ui_.field == FieldChoice::kMetric)
      opt.field.low_is_worse = !quality::metric_info(quality::Metric(ui_.metric)).higher_is_worse;
  }
  return opt;
}

double Editor::view_aspect(int fb_w, int fb_h) const {
  const int nviews = ui_.dual && ref_ ? 2 : 1;
  const double w = std::max(16, (fb_w > kPanelWidth ? fb_w - kPanelWidth : 16) / nviews);
  return w / std::max(fb_h, 16);
}

Camera Editor::fit_view(ViewPreset preset) const {
  int fw = 1, fh = 1;
  if (window_) glfwGetFramebufferSize(window_, &fw, &fh);
  BoundingBox box = doc_->model().bounding_box();
  if (ui_.dual && ref_) {
    const BoundingBox r = ref_->model().bounding_box();
    for (int a = 0; a < 3 && !r.empty; ++a) {
      box.min[a] = box.empty ? r.min[a] : std::min(box.min[a], r.min[a]);
      box.max[a] = box.empty ? r.max[a] : std::max(box.max[a], r.max[a]);
    }
    box.empty = box.empty && r.empty;
  }
  return fit_camera(box, preset, view_aspect(fw, fh), ui_.perspective);
}

void Editor::draw_view_labels() const {
  if (!(ui_.dual && ref_) || !window_) return;
  int fw = 0, fh = 0, ww = 0, wh = 0;
  glfwGetFramebufferSize(window_, &fw, &fh);
  glfwGetWindowSize(window_, &ww, &wh);
  const double to_window = fw > 0 ? double(ww) / fw : 1.0;  // ImGui draws in window coordinates
  const int vw = std::max(16, (fw > kPanelWidth ? fw - kPanelWidth : 16) / 2);
  ImDrawList* dl = ImGui::GetForegroundDrawList();
  const char* labels[2] = {"reference", "edited"};
  const std::string files[2] = {std::filesystem::path(ref_->path).filename().string(),
                                std::filesystem::path(doc_->path).filename().string()};
  for (int i = 0; i < 2; ++i) {
    const std::string text = std::string(labels[i]) + "   " + files[i];
    const ImVec2 at(float((kPanelWidth + i * vw) * to_window + 10), 8.0f);
    const ImVec2 size = ImGui::CalcTextSize(text.c_str());
    dl->AddRectFilled(ImVec2(at.x - 6, at.y - 3), ImVec2(at.x + size.x + 6, at.y + size.y + 3), IM_COL32(255, 255, 255, 220), 4.0f);
    dl->AddText(at, IM_COL32(20, 20, 30, 255), text.c_str());
    // The seam between the two views.
    if (i == 1) {
      const float x = float((kPanelWidth + vw) * to_window);
      dl->AddLine(ImVec2(x, 0), ImVec2(x, float(fh * to_window)), IM_COL32(90, 90, 100, 255), 2.0f);
    }
  }
}

void Editor::pick(double px, double py) {
  for (View& v : views_) {
    if (!v.target) continue;
    const double lx = px - v.x;
    if (lx < 0 || lx >= v.target->width() || py < 0 || py >= v.target->height()) continue;
    const engine::DrawOptions opt = draw_options();
    if (v.renderer->lod_level(camera_, v.target->width(), v.target->height(), opt) > 0) {
      // The level of detail's IDs are approximate: draw the shells under the cursor exactly.
      if (Status s = v.renderer->draw_exact(v.target->view(), camera_, opt, std::uint32_t(lx), std::uint32_t(py), 1, 1); !s) {
        ui_.pick_text = s.error().to_string();
        return;
      }
    }
    auto id = v.target->read_ids(std::uint32_t(lx), std::uint32_t(py), 1, 1);
    if (!id) { ui_.pick_text = id.error().to_string(); return; }
    const std::uint32_t e = engine::element_from_id((*id)[0]);
    if (e == kNoIndex) { ui_.pick_text = "nothing under the cursor"; return; }
    const Model& m = v.shown->model();
    const std::uint32_t n = engine::nearest_node(m, camera_, int(v.target->width()), int(v.target->height()), e, lx, py);
    const auto& q = v.shown->quality();
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "shell %lld (part %lld)\nnearest node %lld\nwarpage %.2f deg, aspect %.2f\nmin/max angle %.1f / %.1f deg\n"
                  "jacobian %.3f, min edge %.3f\nstatus: %s",
                  (long long)m.shells.label[e], (long long)(m.shells.part[e] < m.parts.size() ? m.parts[m.shells.part[e]].label : 0),
                  (long long)(n != kNoIndex ? m.nodes.label[n] : 0), q.metrics().value(quality::Metric::kWarpage, e),
                  q.metrics().value(quality::Metric::kAspectRatio, e), q.metrics().value(quality::Metric::kMinAngle, e),
                  q.metrics().value(quality::Metric::kMaxAngle, e), q.metrics().value(quality::Metric::kJacobian, e),
                  q.metrics().value(quality::Metric::kMinEdgeLength, e),
                  q.status()[e] == quality::ElementStatus::kFailure   ? "failure"
                  : q.status()[e] == quality::ElementStatus::kWarning ? "warning"
                                                                      : "ok");
    ui_.pick_text = buf;
    if (compare_.active() && v.shown == &*doc_) ui_.pick_text += "\n(metrics of the current state, not the compared one)";
    return;
  }
}

bool Editor::editing_blocked() {
  if (compare_.active()) {
    // Refused rather than leaving compare: the edit would start from a state the view does not show.
    ui_.status = "comparing with " + state_label(compare_.chosen(doc_->doc)) +
                 ": press C (or untick compare) to return to the current state before editing";
    return true;
  }
  if (!asking_recovery_) return false;
  ui_.status = "answer the journal question first";
  return true;
}

std::string Editor::state_label(std::uint64_t state) const {
  const edit::History& h = doc_->doc.history();
  const std::optional<std::size_t> pos = h.state_position(state);
  if (!pos) return "a state no longer kept";
  if (*pos == 0) return "the start";
  return "step " + std::to_string(*pos) + " (" + h.steps()[*pos - 1].edit.description + ")";
}

void Editor::toggle_compare() {
  edit::Document& d = doc_->doc;
  if (Status s = compare_.set_active(d, !compare_.active()); !s) {
    ui_.status = "compare: " + s.error().to_string();
    return;
  }
  if (compare_.active()) {
    Result<const StateCompare*> c = compare_.comparison(d);
    ui_.status = "comparing: showing " + state_label(compare_.chosen(d)) + ", " +
                 std::to_string(c ? (*c)->differing.size() : 0) + " nodes where they were" +
                 " (C shows the current state again; edits are refused meanwhile)";
  } else {
    ui_.status = "showing the current state";
  }
  dirty_field_ = true;
}

void Editor::choose_compare_state(std::uint64_t state) {
  if (Status s = compare_.choose(doc_->doc, state); !s) {
    ui_.status = "compare: " + s.error().to_string();
    return;
  }
  ui_.status = "compare with " + state_label(state) + (compare_.active() ? " (shown)" : " (C shows it)");
  dirty_field_ = true;
}

void Editor::go_to_step(std::uint64_t state) {
  if (editing_blocked()) return;
  const std::string what = state_label(state);
  std::size_t steps = 0;
  const Status s = go_to_state(doc_->doc, state, &steps);
  ui_.status = s ? "went to " + what + " (" + std::to_string(steps) + " steps undone or redone)" : s.error().to_string();
  dirty_field_ = true;
}

void Editor::request_save(const std::string& target_in) {
  if (asking_recovery_) { ui_.status = "answer the journal question first"; return; }
  const std::string target = target_in.empty() ? doc_->path : target_in;
  // The document writes its own format losslessly; another extension would be misleading.
  if (const std::optional<io::DeckFormat> f = io::format_from_extension(target);
      f && *f != doc_->doc.deck().source.format) {
    ui_.status = std::string("not saved: ") + target + " names a " + io::format_name(*f) + " deck, this one is " +
                 io::format_name(doc_->doc.deck().source.format) + " (use `meshwright convert` afterwards)";
    return;
  }
  std::error_code ec;
  if (std::filesystem::exists(target, ec)) {
    pending_save_ = target;
    const std::optional<io::FileId> t = io::file_id(target), read = io::file_id(doc_->path);
    ui_.status = "replace " + target + (t && t == read ? " (this document's deck)" : "") + "? waiting for the confirmation";
    return;
  }
  save_now(target);
}

void Editor::save_now(std::string target) {
  pending_save_.reset();
  io::WritePolicy policy;
  // Only the deck itself is replaced in place, and only after the user said so; an include or
  // another file read stays refused by write_deck.
  const std::optional<io::FileId> t = io::file_id(target), read = io::file_id(doc_->path);
  policy.in_place = t && t == read;
  Result<io::WriteReport> written = doc_->doc.save(target, policy);
  if (!written) {
    ui_.status = "not saved: " + written.error().to_string();
    return;
  }
  doc_->path = target;
  ui_.status = "saved " + target + (compare_.active() ? " (the current state, not the compared one)" : "");
  for (const Diagnostic& w : written->warnings) ui_.status += "\n" + w.to_string();
}

// Asked before a save replaces an existing file.
void Editor::draw_save_question() {
  if (!pending_save_) return;
  ImGui::OpenPopup("Replace file?");
  ImGui::SetNextWindowPos(ImGui::GetMainViewport()->GetCenter(), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  if (!ImGui::BeginPopupModal("Replace file?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  const std::optional<io::FileId> t = io::file_id(*pending_save_), read = io::file_id(doc_->path);
  ImGui::Text("%s exists%s.", pending_save_->c_str(), t && t == read ? " (this document's deck)" : "");
  ImGui::TextUnformatted("Replace it with the current state?");
  if (ImGui::Button("Replace")) save_now(*pending_save_);
  ImGui::SameLine();
  if (ImGui::Button("Cancel")) pending_save_.reset(), ui_.status = "not saved";
  if (!pending_save_) ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
}

void Editor::draw_history() {
  const edit::Document& d = doc_->doc;
  const edit::History& h = d.history();
  // The rows change only with the history (steps, cursor, the oldest kept state).
  const std::array<std::uint64_t, 4> key{h.current_state(), h.base_state(), h.steps().size(),
                                         h.steps().empty() ? 0 : h.steps().back().id};
  if (rows_.empty() || key != rows_key_) rows_ = history_rows(d), rows_key_ = key;
  if (!ImGui::CollapsingHeader("History and compare", ImGuiTreeNodeFlags_DefaultOpen)) return;
  bool on = compare_.active();
  if (ImGui::Checkbox("compare with the chosen state (C)", &on)) toggle_compare();
  ImGui::TextDisabled("circle: compare with; click: undo/redo to");
  const float line = ImGui::GetFrameHeightWithSpacing();
  ImGui::BeginChild("history", ImVec2(0, std::min(200.0f, line * float(rows_.size() + 1) + 12)), true);
  const float count_x = ImGui::GetContentRegionAvail().x - 64;  // the "nodes moved" column
  ImGui::TextDisabled("step");
  ImGui::SameLine(count_x);
  ImGui::TextDisabled("moved");
  const std::uint64_t chosen = compare_.chosen(d);
  std::optional<std::uint64_t> choose, go;
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    const HistoryRow& r = rows_[i];
    ImGui::PushID(int(i));
    ImGui::BeginDisabled(!r.comparable);
    if (ImGui::RadioButton("##compare", r.state == chosen)) choose = r.state;
    ImGui::EndDisabled();
    if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
      ImGui::SetTooltip(r.comparable ? "compare with this state" : "a mesh change lies between: cannot be compared");
    ImGui::SameLine();
    // The current state marked (">" and highlighted), redo steps greyed.
    const std::string label = (r.current ? "> " : "  ") +
                              (r.position == 0 ? std::string("start") : std::to_string(r.position) + ". " + r.description);
    if (r.undone) ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
    const float w = std::max(40.0f, count_x - ImGui::GetCursorPosX() - 4);
    if (ImGui::Selectable(label.c_str(), r.current, 0, ImVec2(w, 0)) && !r.current) go = r.state;
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("%s\n%zu nodes moved%s", label.c_str() + 2, r.nodes_moved,
                        r.current ? " (the current state)" : r.undone ? "; click: redo to here" : "; click: undo to here");
    ImGui::SameLine(count_x);
    if (r.position > 0) ImGui::Text("%zu", r.nodes_moved);
    else ImGui::TextUnformatted("");
    if (r.undone) ImGui::PopStyleColor();
    ImGui::PopID();
  }
  ImGui::EndChild();
  if (choose) choose_compare_state(*choose);
  if (go) go_to_step(*go);
}

void Editor::draw_field_legend() {
  if (ui_.field != FieldChoice::kStateDisplacement || !window_) return;
  const View& edited = views_[1].target ? views_[1] : views_[0];
  if (!edited.target) return;
  int fw = 0, fh = 0, ww = 0, wh = 0;
  glfwGetFramebufferSize(window_, &fw, &fh);
  glfwGetWindowSize(window_, &ww, &wh);
  const float to_window = fw > 0 ? float(ww) / float(fw) : 1.0f;  // ImGui draws in window coordinates
  const engine::ColorMap maps[] = {engine::ColorMap::kRainbow, engine::ColorMap::kViridis, engine::ColorMap::kCoolWarm,
                                   engine::ColorMap::kGray};
  const engine::ColorMap map = maps[ui_.color_map];
  const float lo = ui_.range[0], hi = ui_.range[1];
  ImDrawList* dl = ImGui::GetForegroundDrawList();
  const std::string title = "displacement from " + state_label(compare_.chosen(doc_->doc)) + " [" +
                            unit_name(doc_->units.length) + "]";
  const float right = float(edited.x + int(edited.target->width())) * to_window - 16;
  const float bar_w = 18, bar_h = std::min(240.0f, float(edited.target->height()) * to_window * 0.45f);
  const ImVec2 size = ImGui::CalcTextSize(title.c_str());
  const float x0 = right - std::max(size.x, bar_w + 70), y0 = 44;
  dl->AddRectFilled(ImVec2(x0 - 8, y0 - 6), ImVec2(right + 8, y0 + size.y + bar_h + 20), IM_COL32(255, 255, 255, 225), 4.0f);
  dl->AddText(ImVec2(x0, y0), IM_COL32(20, 20, 30, 255), title.c_str());
  const float by = y0 + size.y + 8;
  constexpr int kSteps = 64;  // the bar top (hi) to bottom (lo), as the shader samples the map
  for (int k = 0; k < kSteps; ++k) {
    const double v = hi - (hi - lo) * (k + 0.5) / kSteps;
    const std::array<std::uint8_t, 4> c = engine::map_color(map, v, lo, hi);
    dl->AddRectFilled(ImVec2(x0, by + bar_h * float(k) / kSteps), ImVec2(x0 + bar_w, by + bar_h * float(k + 1) / kSteps),
                      IM_COL32(c[0], c[1], c[2], 255));
  }
  dl->AddRect(ImVec2(x0, by), ImVec2(x0 + bar_w, by + bar_h), IM_COL32(60, 60, 70, 255));
  constexpr int kTicks = 5;
  for (int k = 0; k < kTicks; ++k) {
    const float y = by + bar_h * float(k) / (kTicks - 1);
    const std::string text = engine::legend_label(hi - (double(hi) - lo) * k / (kTicks - 1));
    dl->AddLine(ImVec2(x0 + bar_w, y), ImVec2(x0 + bar_w + 5, y), IM_COL32(60, 60, 70, 255));
    dl->AddText(ImVec2(x0 + bar_w + 8, y - size.y * 0.5f), IM_COL32(20, 20, 30, 255), text.c_str());
  }
}

void Editor::relax_once() {
  if (editing_blocked()) return;
  edit::Document& d = doc_->doc;
  // Rigid parts and bodies keep their shape, as in `meshwright relax` (core/model/rigid.h);
  // locked nodes (kNodeLocked) are kept by relax itself.
  std::size_t rigid_locked = 0;
  const std::vector<std::uint8_t> movable = nodes_outside_rigid(d.model(), &rigid_locked);
  relax::RelaxParams params;
  params.features = d.feature_params();  // project onto the document's features and original surface
  if (rigid_locked > 0) params.movable = movable;
  relax::RelaxStats stats;
  Result<edit::Edit> e = edit::relax_edit(d, params, {}, &stats);
  if (!e) { ui_.status = e.error().to_string(); return; }
  const std::size_t moved = edit::moved_nodes(*e).size();
  Result<edit::ApplyReport> applied = d.apply_step(std::move(*e));
  if (!applied) { ui_.status = applied.error().to_string(); return; }
  ui_.status = "relaxed: " + std::to_string(moved) + " nodes moved, " + std::to_string(stats.iterations) + " iterations, " +
               std::to_string(stats.inversions_prevented) + " folding steps refused" +
               (rigid_locked > 0 ? ", " + std::to_string(rigid_locked) + " nodes of rigid parts locked" : "") +
               " (Ctrl+Z undoes)";
  if (!applied->message.empty()) ui_.status += "\n" + applied->message;
  dirty_field_ = true;
}

void Editor::undo() {
  if (editing_blocked()) return;
  edit::Document& d = doc_->doc;
  if (!d.can_undo()) { ui_.status = "nothing to undo"; return; }
  const std::string what = d.history().undo_step().edit.description;
  if (Status s = d.undo(); !s) { ui_.status = s.error().to_string(); return; }
  ui_.status = "undone: " + what;
  dirty_field_ = true;
}

void Editor::redo() {
  if (editing_blocked()) return;
  edit::Document& d = doc_->doc;
  if (!d.can_redo()) { ui_.status = "nothing to redo"; return; }
  const std::string what = d.history().redo_step().edit.description;
  if (Status s = d.redo(); !s) { ui_.status = s.error().to_string(); return; }
  ui_.status = "redone: " + what;
  dirty_field_ = true;
}

bool Editor::run_action(const std::string& action) {
  // goto:K and compare-with:K name a row of the history panel (0 = start, K = after step K).
  auto row_state = [&](std::string_view prefix) -> std::optional<std::uint64_t> {
    const std::string k = action.substr(prefix.size());
    if (k.empty() || k.size() > 9 || k.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
    const std::vector<HistoryRow> rows = history_rows(doc_->doc);
    const std::size_t pos = std::stoul(k);
    if (pos >= rows.size()) return std::nullopt;
    return rows[pos].state;
  };
  if (action == "relax") relax_once();
  else if (action == "undo") undo();
  else if (action == "redo") redo();
  else if (action == "compare") toggle_compare();
  else if (action == "save") request_save("");
  else if (action.starts_with("save-as:") && action.size() > 8) request_save(action.substr(8));
  else if (action == "confirm-save" || action == "cancel-save") {
    if (!pending_save_) ui_.status = "no save is waiting for a confirmation";
    else if (action == "confirm-save") save_now(*pending_save_);
    else pending_save_.reset(), ui_.status = "not saved";
  }
  else if (action == "glyphs") ui_.glyphs = !ui_.glyphs, ui_.status = ui_.glyphs ? "glyphs on" : "glyphs off";
  else if (action == "field:state-displacement") {
    ui_.field = FieldChoice::kStateDisplacement;
    dirty_field_ = true;
    ui_.status = "field: displacement from " + state_label(compare_.chosen(doc_->doc));
  } else if (action.starts_with("goto:") || action.starts_with("compare-with:")) {
    const bool go = action.starts_with("goto:");
    const std::optional<std::uint64_t> state = row_state(go ? "goto:" : "compare-with:");
    if (!state) ui_.status = "no such history row: " + action;
    else if (go) go_to_step(*state);
    else choose_compare_state(*state);
  } else {
    return false;
  }
  std::cout << action << ": " << ui_.status << "\n" << quality_line() << "\n";
  return true;
}

std::string Editor::quality_line() {
  const quality::PartSummary& total = doc_->quality().total();
  return "quality: " + std::to_string(total.failed) + " shells failed, " + std::to_string(total.warned) + " warned";
}

void Editor::start_journal(bool recover) {
  asking_recovery_ = false;
  edit::Document& d = doc_->doc;
  const std::filesystem::path path = probe_.journal.empty() ? edit::journal_path_for(doc_->path) : probe_.journal;
  // The default place is left to the journal, so that after "save as" it moves beside the new deck.
  const std::optional<std::filesystem::path> explicit_path =
      path == edit::journal_path_for(doc_->path) ? std::nullopt : std::optional<std::filesystem::path>(path);
  using State = edit::RecoveryProbe::State;
  if ((probe_.state == State::kMismatch || probe_.state == State::kUnreadable) && !recover) {
    // The user keeps the old file: edits are not journaled this session.
    ui_.status = "edits are not journaled (the journal " + path.string() + " was kept): " + probe_.message;
    return;
  }
  // Otherwise a journal that cannot be recovered is replaced, as the user agreed.
  Result<std::unique_ptr<edit::DocumentJournal>> journal = make_error(ErrorCode::kInternal, "no journal");
  if (recover && probe_.state == State::kRecoverable) {
    edit::JournalSummary replayed;
    journal = edit::DocumentJournal::recover(d, explicit_path, &replayed);
    if (!journal) {
      // The document may be partly replayed: open the deck again, as it is on disk, and keep
      // the journal file for another try.
      ui_.status = "recovery failed, the deck is shown as saved and edits are not journaled: " + journal.error().to_string();
      if (std::optional<Shown> fresh = load(doc_->path)) doc_.emplace(std::move(*fresh));
      for (View& v : views_) v.uploaded = nullptr;
      dirty_field_ = true;
      return;
    }
    ui_.status = "recovered " + std::to_string(probe_.steps) + " journaled steps from " + path.string() +
                 (replayed.torn_tail_dropped ? " (an incomplete last step was dropped)" : "");
    dirty_field_ = true;
  } else {
    if (probe_.state == State::kRecoverable) ui_.status = "the journal's " + std::to_string(probe_.steps) + " steps were discarded";
    journal = edit::DocumentJournal::start(d, explicit_path);
    if (!journal) {
      ui_.status += (ui_.status.empty() ? "" : "\n") + std::string("edits are not journaled: ") + journal.error().to_string();
      return;
    }
  }
  journal_ = std::move(*journal);
}

// Asked once at open when a journal lies beside the deck: recover its steps, or start afresh.
void Editor::draw_recovery_question() {
  if (!asking_recovery_) return;
  ImGui::OpenPopup("Journal found");
  ImGui::SetNextWindowPos(ImGui::GetMainViewport()->GetCenter(), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  if (!ImGui::BeginPopupModal("Journal found", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  const bool recoverable = probe_.state == edit::RecoveryProbe::State::kRecoverable;
  ImGui::TextUnformatted(probe_.message.c_str());
  if (recoverable) {
    ImGui::TextUnformatted("Recover the edits made after the deck was last saved?");
    if (ImGui::Button("Recover")) start_journal(true);
    ImGui::SameLine();
    if (ImGui::Button("Discard them")) start_journal(false);
  } else {
    ImGui::TextUnformatted("It cannot be applied to this deck.");
    if (ImGui::Button("Replace it with a new journal")) start_journal(true);
    ImGui::SameLine();
    if (ImGui::Button("Keep it; edit without a journal")) start_journal(false);
  }
  if (!asking_recovery_) ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
}

void Editor::draw_panel() {
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImVec2(float(kPanelWidth), ImGui::GetIO().DisplaySize.y));
  ImGui::Begin("Meshwright", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  const Model& m = doc_->model();
  ImGui::TextWrapped("%s", doc_->path.c_str());
  ImGui::Text("%zu nodes, %zu shells, %zu parts", m.nodes.size(), m.shells.size(), m.parts.size());
  const View& edited = views_[1].target ? views_[1] : views_[0];
  if (edited.renderer && m.others.size() > 0) {  // drawn, but never in the shell quality check
    const OtherGeometry& g = edited.renderer->others().geometry();
    ImGui::TextWrapped("%zu solids, %zu beams/springs, %zu masses drawn (not judged)", g.solids, g.lines, g.points);
  }
  const auto& total = doc_->quality().total();
  ImGui::TextWrapped("crash criteria (unit %s %s, target size %g): %u shells failed, %u warned",
                     unit_name(doc_->units.length), unit_source_name(doc_->units.source),
                     doc_->criteria.defaults.target_size, unsigned(total.failed), unsigned(total.warned));
  // What the reader noticed (missing sections, truncated files, unread keywords): kept in view,
  // not only on the terminal.
  const Diagnostics& warnings = doc_->doc.deck().warnings;
  if (!warnings.empty()) {
    const std::string title = "Reader warnings (" + std::to_string(warnings.size()) + ")";
    if (ImGui::CollapsingHeader(title.c_str())) {
      ImGui::BeginChild("warnings", ImVec2(0, 160), true, ImGuiWindowFlags_HorizontalScrollbar);
      for (std::size_t i = 0; i < warnings.size() && i < 500; ++i) ImGui::TextUnformatted(warnings[i].to_string().c_str());
      if (warnings.size() > 500) ImGui::Text("... and %zu more", warnings.size() - 500);
      ImGui::EndChild();
    }
  }
  ImGui::Separator();
  // The reference's displacement is offered only with a reference deck.
  std::vector<const char*> fields = {"part colours", "quality status", "quality metric"};
  std::vector<FieldChoice> choices = {FieldChoice::kPart, FieldChoice::kQuality, FieldChoice::kMetric};
  if (ref_) fields.push_back("displacement (vs reference)"), choices.push_back(FieldChoice::kDisplacement);
  fields.push_back("displacement (chosen state)"), choices.push_back(FieldChoice::kStateDisplacement);
  int f = int(std::find(choices.begin(), choices.end(), ui_.field) - choices.begin());
  if (ImGui::Combo("field", &f, fields.data(), int(fields.size()))) { ui_.field = choices[std::size_t(f)]; dirty_field_ = true; }
  if (ui_.field == FieldChoice::kMetric) {
    std::vector<const char*> names;
    for (int k = 0; k < quality::kMetricCount; ++k) names.push_back(quality::metric_info(quality::Metric(k)).key);
    if (ImGui::Combo("metric", &ui_.metric, names.data(), int(names.size()))) dirty_field_ = true;
  }
  if (ui_.field != FieldChoice::kPart && ui_.field != FieldChoice::kQuality) {
    const char* maps[] = {"rainbow", "viridis", "coolwarm", "gray"};
    if (ImGui::Combo("colour map", &ui_.color_map, maps, 4)) dirty_field_ = true;
    if (ImGui::Checkbox("auto range", &ui_.auto_range)) dirty_field_ = true;
    ImGui::InputFloat2("range", ui_.range);
  }
  ImGui::Separator();
  ImGui::Checkbox("quality glyphs (G)", &ui_.glyphs);
  ImGui::Checkbox("element edges (E)", &ui_.edges);
  ImGui::Checkbox("feature lines, free edges", &ui_.features);
  ImGui::Checkbox("level of detail in far views", &ui_.lod);
  if (ref_ && ImGui::Checkbox("two views: reference | edited", &ui_.dual)) dirty_field_ = true;
  if (ImGui::Checkbox("perspective (P)", &ui_.perspective)) camera_.perspective = ui_.perspective;
  if (ImGui::Button("iso")) camera_ = fit_view(preset_ = ViewPreset::kIso);
  ImGui::SameLine();
  if (ImGui::Button("front")) camera_ = fit_view(preset_ = ViewPreset::kFront);
  ImGui::SameLine();
  if (ImGui::Button("top")) camera_ = fit_view(preset_ = ViewPreset::kTop);
  ImGui::SameLine();
  if (ImGui::Button("side")) camera_ = fit_view(preset_ = ViewPreset::kSide);
  if (ImGui::Button("relax (R)")) relax_once();
  const edit::Document& d = doc_->doc;
  ImGui::BeginDisabled(!d.can_undo());
  if (ImGui::Button("undo (Ctrl+Z)")) undo();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!d.can_redo());
  if (ImGui::Button("redo (Ctrl+Y)")) redo();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::Text("%zu / %zu steps", d.history().undo_count(), d.history().undo_count() + d.history().redo_count());
  if (journal_) ImGui::TextWrapped("journal: %s", journal_->journal().path().filename().string().c_str());
  draw_history();
  ImGui::Separator();
  if (ImGui::Button("save (Ctrl+S)")) request_save("");
  ImGui::SameLine();
  ImGui::TextDisabled(d.modified() ? "unsaved changes" : "saved");
  ImGui::SetNextItemWidth(200);
  ImGui::InputTextWithHint("##saveas", "other path", save_as_, sizeof save_as_);
  ImGui::SameLine();
  ImGui::BeginDisabled(save_as_[0] == 0);
  if (ImGui::Button("save as")) request_save(save_as_);
  ImGui::EndDisabled();
  ImGui::Separator();
  ImGui::TextWrapped("%s", ui_.pick_text.c_str());
  if (!ui_.status.empty()) ImGui::TextWrapped("%s", ui_.status.c_str());
  ImGui::Separator();
  ImGui::TextWrapped("left drag orbit, right drag pan, wheel zoom, click pick; F fit, 1-4 views");
  ImGui::End();
}

void Editor::handle_input() {
  ImGuiIO& io = ImGui::GetIO();
  double x = 0, y = 0;
  glfwGetCursorPos(window_, &x, &y);
  int fw = 0, fh = 0, ww = 0, wh = 0;
  glfwGetFramebufferSize(window_, &fw, &fh);
  glfwGetWindowSize(window_, &ww, &wh);
  const double sx = ww > 0 ? double(fw) / ww : 1.0, sy = wh > 0 ? double(fh) / wh : 1.0;
  x *= sx, y *= sy;
  if (!io.WantCaptureMouse) {
    const bool left = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
    const bool right = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
                       glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
    if ((left || right) && !dragging_) {
      dragging_ = true, moved_ = false;
      press_x_ = last_x_ = x, press_y_ = last_y_ = y;
    } else if (dragging_ && (left || right)) {
      const double dx = x - last_x_, dy = y - last_y_;
      if (std::abs(x - press_x_) + std::abs(y - press_y_) > 3) moved_ = true;
      if (moved_ && left) orbit(camera_, -dx * 0.008, -dy * 0.008);
      if (moved_ && right) pan(camera_, dx, dy, fh);
      last_x_ = x, last_y_ = y;
    } else if (dragging_) {
      if (!moved_) pick(x, y);
      dragging_ = false;
    }
    if (io.MouseWheel != 0) zoom(camera_, std::pow(1.15, double(io.MouseWheel)));
  }
  if (!io.WantCaptureKeyboard) {
    if (ImGui::IsKeyPressed(GLFW_KEY_F, false)) camera_ = fit_view(preset_);
    if (ImGui::IsKeyPressed(GLFW_KEY_1, false)) camera_ = fit_view(preset_ = ViewPreset::kIso);
    if (ImGui::IsKeyPressed(GLFW_KEY_2, false)) camera_ = fit_view(preset_ = ViewPreset::kFront);
    if (ImGui::IsKeyPressed(GLFW_KEY_3, false)) camera_ = fit_view(preset_ = ViewPreset::kTop);
    if (ImGui::IsKeyPressed(GLFW_KEY_4, false)) camera_ = fit_view(preset_ = ViewPreset::kSide);
    if (ImGui::IsKeyPressed(GLFW_KEY_P, false)) camera_.perspective = ui_.perspective = !ui_.perspective;
    if (ImGui::IsKeyPressed(GLFW_KEY_G, false)) ui_.glyphs = !ui_.glyphs;
    if (ImGui::IsKeyPressed(GLFW_KEY_E, false)) ui_.edges = !ui_.edges;
    if (ImGui::IsKeyPressed(GLFW_KEY_C, false) && !io.KeyCtrl) toggle_compare();
    if (ImGui::IsKeyPressed(GLFW_KEY_R, false) && !io.KeyCtrl) relax_once();
    if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Z, false)) io.KeyShift ? redo() : undo();
    if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Y, false)) redo();
    if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_S, false)) request_save("");
  }
}

Editor::~Editor() {
  if (doc_) doc_->doc.set_observer(nullptr);
}

int Editor::run(const Options& o) {
  const std::string& deck = o.deck;
  const std::string& screenshot = o.screenshot;
  const int frames = o.frames;
  doc_ = load(deck);
  if (!doc_) return 2;
  if (!o.reference.empty()) {
    ref_ = load(o.reference);
    if (!ref_) return 2;
    ui_.dual = true;
  }
  if (!glfwInit()) {
    std::cerr << "error: cannot open a window (no display? run under xvfb-run, or use `meshwright render`)\n";
    return 2;
  }
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  window_ = glfwCreateWindow(1400, 820, ("Meshwright - " + deck).c_str(), nullptr, nullptr);
  if (!window_) {
    std::cerr << "error: cannot create the window\n";
    glfwTerminate();
    return 2;
  }
  engine::ContextOptions co;
  std::uint32_t next = 0;
  const char** exts = glfwGetRequiredInstanceExtensions(&next);
  co.instance_extensions.assign(exts, exts + next);
  co.make_surface = [this](VkInstance inst, VkSurfaceKHR* s) { return glfwCreateWindowSurface(inst, window_, nullptr, s); };
  auto ctx = engine::Context::create(co);
  if (!ctx) { std::cerr << ctx.error().to_string() << "\n"; return 2; }
  ctx_ = std::move(*ctx);
  int fw = 0, fh = 0;
  glfwGetFramebufferSize(window_, &fw, &fh);
  auto sc = engine::Swapchain::create(*ctx_, std::uint32_t(fw), std::uint32_t(fh));
  if (!sc) { std::cerr << sc.error().to_string() << "\n"; return 2; }
  swapchain_ = std::move(*sc);
  auto pass = engine::create_scene_render_pass(*ctx_);
  if (!pass) { std::cerr << pass.error().to_string() << "\n"; return 2; }
  scene_pass_ = *pass;

  // Dear ImGui with its GLFW and Vulkan backends (compiled from libimgui-dev's sources).
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini beside the user's files
  ImGui::StyleColorsLight();
  ImGui_ImplGlfw_InitForVulkan(window_, true);
  const VkDescriptorPoolSize pool_size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16};
  VkDescriptorPoolCreateInfo dp{};
  dp.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
  dp.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  dp.maxSets = 16;
  dp.poolSizeCount = 1;
  dp.pPoolSizes = &pool_size;
  vkCreateDescriptorPool(ctx_->device(), &dp, nullptr, &imgui_pool_);
  ImGui_ImplVulkan_InitInfo ii{};
  ii.Instance = ctx_->instance();
  ii.PhysicalDevice = ctx_->physical_device();
  ii.Device = ctx_->device();
  ii.QueueFamily = ctx_->queue_family();
  ii.Queue = ctx_->queue();
  ii.DescriptorPool = imgui_pool_;
  ii.MinImageCount = 2;
  ii.ImageCount = std::max(2u, swapchain_->image_count());
  ii.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  ii.CheckVkResultFn = check_vk;
  ImGui_ImplVulkan_Init(&ii, swapchain_->overlay_pass());
  (void)ctx_->submit_and_wait([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
  ImGui_ImplVulkan_DestroyFontUploadObjects();

  camera_ = fit_view(ViewPreset::kIso);  // for the half-width views when a reference is given
  // A journal beside the deck holds edits made after it was last saved (a crash, or closing
  // without saving): recovered only when the user says so. Asked after the camera is fitted, so
  // that it frames the deck as opened whether the answer comes from the dialog or --recover.
  probe_ = edit::probe_recovery(doc_->doc.deck());
  using State = edit::RecoveryProbe::State;
  if (probe_.state == State::kRecoverable || probe_.state == State::kMismatch || probe_.state == State::kUnreadable) {
    std::cout << "journal " << edit::recovery_state_name(probe_.state) << ": " << probe_.message << "\n";
    // start_journal(true): recover a recoverable journal, replace one that cannot be recovered.
    // --recover yes never replaces such a file (there is nothing to recover from it); no
    // discards either kind.
    const bool recoverable = probe_.state == State::kRecoverable;
    if (o.recover == RecoverChoice::kAsk) asking_recovery_ = true;
    else start_journal(recoverable ? o.recover == RecoverChoice::kYes : o.recover == RecoverChoice::kNo);
  } else {
    start_journal(false);
  }
  if (!ui_.status.empty()) std::cout << ui_.status << "\n";
  std::cout << "opened: " << quality_line() << "\n";
  int rc = 0;
  bool rebuild = true;
  for (int frame = 0; !glfwWindowShouldClose(window_); ++frame) {
    glfwPollEvents();
    glfwGetFramebufferSize(window_, &fw, &fh);
    if (fw == 0 || fh == 0) { glfwWaitEvents(); continue; }
    if (rebuild || std::uint32_t(fw) != swapchain_->width() || std::uint32_t(fh) != swapchain_->height()) {
      if (Status s = swapchain_->recreate(std::uint32_t(fw), std::uint32_t(fh)); !s) { std::cerr << s.error().to_string() << "\n"; rc = 2; break; }
      dirty_field_ = true;
      rebuild = false;
    }
    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    const bool was_dual = ui_.dual;
    draw_panel();
    draw_recovery_question();
    draw_save_question();
    handle_input();
    if (std::size_t(frame) < o.actions.size() && !run_action(o.actions[std::size_t(frame)])) {
      std::cerr << "error: unknown action '" << o.actions[std::size_t(frame)]
                << "' (relax, undo, redo, compare, compare-with:K, goto:K, glyphs, field:state-displacement, save, "
                   "save-as:PATH, confirm-save, cancel-save)\n";
      rc = 2;
      break;
    }
    if (was_dual != ui_.dual) camera_ = fit_view(preset_);  // the views' aspect ratio changed
    draw_view_labels();
    draw_field_legend();
    ImGui::Render();
    if (dirty_field_ || was_dual != ui_.dual) {
      if (Status s = make_views(swapchain_->width(), swapchain_->height()); !s) { std::cerr << s.error().to_string() << "\n"; rc = 2; break; }
      dirty_field_ = false;
    }
    BoundingBox depth_box = doc_->model().bounding_box();
    if (const StateCompare* c = compare_.shown(doc_->doc); c && !c->box.empty) {  // the compared state may reach further
      for (int a = 0; a < 3; ++a) {
        depth_box.min[a] = depth_box.empty ? c->box.min[a] : std::min(depth_box.min[a], c->box.min[a]);
        depth_box.max[a] = depth_box.empty ? c->box.max[a] : std::max(depth_box.max[a], c->box.max[a]);
      }
      depth_box.empty = false;
    }
    fit_depth(camera_, depth_box);
    const engine::DrawOptions opt = draw_options();
    // The screenshot waits for the actions, each on its own frame.
    const bool shoot = !screenshot.empty() && frame + 1 >= std::max<int>(frames, int(o.actions.size()) + 1);
    std::vector<std::uint8_t> shot;
    auto ok = swapchain_->frame(
        [&](const engine::Swapchain::FrameContext& f) {
          for (View& v : views_) {
            if (!v.target) continue;
            v.renderer->record(f.cmd, v.target->view(), camera_, opt);
            VkImageBlit blit{};
            blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
            blit.srcOffsets[1] = {int(v.target->width()), int(v.target->height()), 1};
            blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
            blit.dstOffsets[0] = {v.x, 0, 0};
            blit.dstOffsets[1] = {v.x + int(v.target->width()), int(v.target->height()), 1};
            vkCmdBlitImage(f.cmd, v.target->color_image(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, f.image,
                           VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_NEAREST);
          }
          VkRenderPassBeginInfo rb{};
          rb.sType = VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO;
          rb.renderPass = swapchain_->overlay_pass();
          rb.framebuffer = f.overlay_fb;
          rb.renderArea = {{0, 0}, {swapchain_->width(), swapchain_->height()}};
          vkCmdBeginRenderPass(f.cmd, &rb, VK_SUBPASS_CONTENTS_INLINE);
          ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), f.cmd);
          vkCmdEndRenderPass(f.cmd);
        },
        shoot ? &shot : nullptr);
    if (!ok) { std::cerr << ok.error().to_string() << "\n"; rc = 2; break; }
    if (!*ok) rebuild = true;
    if (shoot && *ok) {
      std::string error;
      if (!write_png_atomic(screenshot, swapchain_->width(), swapchain_->height(), shot, error)) {
        std::cerr << "error: " << error << "\n";
        rc = 2;
      } else {
        std::cout << "screenshot " << swapchain_->width() << "x" << swapchain_->height() << " -> " << screenshot << "\n";
      }
      break;
    }
  }
  vkDeviceWaitIdle(ctx_->device());
  ImGui_ImplVulkan_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  for (View& v : views_) v.renderer.reset(), v.target.reset();
  swapchain_.reset();
  if (imgui_pool_) vkDestroyDescriptorPool(ctx_->device(), imgui_pool_, nullptr);
  if (scene_pass_) vkDestroyRenderPass(ctx_->device(), scene_pass_, nullptr);
  ctx_.reset();
  glfwDestroyWindow(window_);
  glfwTerminate();
  return rc;
}

}  // namespace
}  // namespace mw::editor

int main(int argc, char** argv) {
  CLI::App app{"meshwright-editor: edit finite-element shell meshes in a window"};
  mw::editor::Editor::Options o;
  std::string recover = "ask", actions;
  app.add_option("deck", o.deck, "Deck to open")->required();
  app.add_option("--reference", o.reference, "Deck to compare with (second view, displacement field)");
  app.add_option("--recover", recover, "A journal of unsaved edits beside the deck: ask, yes (recover them), no (discard them)")
      ->check(CLI::IsMember({"ask", "yes", "no"}))
      ->default_val("ask");
  app.add_option("--actions", actions,
                 "Comma-separated steps run one per frame before the screenshot: relax, undo, redo, compare (toggle), "
                 "compare-with:K, goto:K (history row K, 0 = start), glyphs (toggle), field:state-displacement, save, "
                 "save-as:PATH, confirm-save, cancel-save (the answer to the replace question)");
  app.add_option("--screenshot", o.screenshot, "Save the window as PNG after --frames frames and quit (tests, reports)");
  app.add_option("--frames", o.frames, "Frames before the screenshot (at least one more than the actions)")->default_val(3);
  CLI11_PARSE(app, argc, argv);
  o.recover = recover == "yes" ? mw::editor::RecoverChoice::kYes
              : recover == "no" ? mw::editor::RecoverChoice::kNo
                                : mw::editor::RecoverChoice::kAsk;
  for (std::size_t b = 0; b < actions.size();) {
    const std::size_t e = std::min(actions.find(',', b), actions.size());
    if (e > b) o.actions.push_back(actions.substr(b, e - b));
    b = e + 1;
  }
  mw::editor::Editor editor;
  return editor.run(o);
}
