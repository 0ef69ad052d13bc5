// meshwright-editor: the frame loop (swapchain, ImGui frame, the views' renderers brought up to
// date from the documents' version stamps), and main. See editor.h.
#include "editor/app/editor.h"

#include <CLI/CLI.hpp>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/model/compare.h"
#include "editor/common/png_write.h"

namespace mw::editor {
namespace {

void check_vk(VkResult r) {
  if (r != VK_SUCCESS) std::fprintf(stderr, "ImGui Vulkan backend: VkResult %d\n", int(r));
}

}  // namespace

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

Status Editor::make_views(std::uint32_t w, std::uint32_t h) {
  const int nviews = ui_.dual ? 2 : 1;
  const std::uint32_t vw = std::max<std::uint32_t>(16, (w > kPanelWidth ? w - kPanelWidth : 16) / nviews);
  for (int i = 0; i < 2; ++i) {
    View& v = views_[i];
    if (i >= nviews) {
      v.target.reset();
      continue;
    }
    v.shown = view_shown(i, nviews);  // the state each view shows: editor_shell.cpp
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

fields::ScalarField Editor::field_of(View& v) {
  Shown& d = *v.shown;
  const Model& m = d.model();
  switch (ui_.field) {
    case FieldChoice::kPart: break;
    case FieldChoice::kQuality: return fields::quality_field(d.quality(), d.criteria.name);
    case FieldChoice::kMetric: return fields::metric_field(d.quality(), quality::Metric(ui_.metric), d.units);
    case FieldChoice::kThickness: return fields::thickness_field(m, d.units);
    case FieldChoice::kDisplacement:
      if (ref_) return fields::displacement_field(m, ref_->model(), d.units);
      break;
    case FieldChoice::kStateDisplacement: {
      if (&d != &*doc_) return fields::displacement_field(m.nodes.size(), {}, d.units);  // the reference has no history
      Result<const StateCompare*> c = compare_.comparison(d.doc);
      if (c) return fields::displacement_field(m.nodes.size(), (*c)->distance, d.units);
      ui_.status = "displacement field: " + c.error().to_string();
      return fields::displacement_field(m.nodes.size(), {}, d.units);
    }
    case FieldChoice::kDistance: {
      // To the reference deck when there is one, else to the deck as opened (the history's base).
      Result<fields::ScalarField> f = ref_ ? fields::distance_field(m, ref_->model(), d.units)
                                           : fields::distance_field(d.doc, d.doc.history().base_state(), "opened deck", d.units);
      if (f) return std::move(*f);
      ui_.status = "distance field: " + f.error().to_string();
      break;
    }
    case FieldChoice::kPenetration: return penetration_field_of(d);
    case FieldChoice::kPartDistance: {
      Result<std::vector<contact::PartIndex>> from = fields::parts_named(m, ui_.distance_from);
      Result<std::vector<contact::PartIndex>> to = fields::parts_named(m, ui_.distance_to);
      if (!from || !to) {
        ui_.status = std::string("part distance: ") + (from ? "to" : "from") + " \"" +
                     (from ? ui_.distance_to : ui_.distance_from) + "\" " + (from ? to : from).error().to_string();
        break;
      }
      Result<fields::ScalarField> f = fields::part_distance_field(m, *from, *to, ui_.distance_to, d.units);
      if (f) return std::move(*f);
      ui_.status = "part distance: " + f.error().to_string();
      break;
    }
    case FieldChoice::kRelaxMap: {
      // Computed on the worker after a relaxation (editor_jobs.cpp); ranged by the relax panel.
      fields::ScalarField f;
      f.kind = relax_panel_.shown == RelaxMap::kDistance ? fields::FieldKind::kDistance : fields::FieldKind::kDisplacement;
      f.location = engine::FieldLocation::kNode;
      relax_map_values(d, f.values);
      f.title = relax_map_title();
      f.lo = relax_panel_.range[0], f.hi = relax_panel_.range[1];
      return f;
    }
  }
  return {};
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
  // Compare, or the view's chosen history state: its positions where they differ, or the
  // model's again. (Not in the edited view during the manipulator's drag: the preview is the
  // override there.)
  if (&d == &*doc_ && (&v != &edited_view() || !tool_.has_preview())) {
    if (Status s = show_in_renderer(*v.renderer, view_override(v), v.compare_shown); !s) return s;
  }
  // The glyphs follow the quality results, updated over the moved nodes' shells only.
  const quality::QualityEvaluator& q = d.quality();
  if (v.uploaded != &d || now.topology != v.topology || q.positions_version() != v.quality || v.preview_glyphs) {
    if (Status s = v.renderer->set_quality(q.failed(), q.warned(), q.metrics().shape); !s) return s;
    v.quality = q.positions_version();
    v.preview_glyphs = false;
  }
  if (v.preview != 0 && tool_.has_preview()) v.preview = ~std::uint64_t(0);  // sync_preview shows it again
  v.uploaded = &d;
  v.positions = now.positions;
  v.topology = now.topology;
  fields::ScalarField f = field_of(v);
  if (f.location != engine::FieldLocation::kNone) {
    if (ui_.auto_range && &d == &*doc_) ui_.range[0] = f.lo, ui_.range[1] = f.hi;  // the edited deck's values
    const engine::ColorMap maps[] = {engine::ColorMap::kRainbow, engine::ColorMap::kViridis,
                                     engine::ColorMap::kCoolWarm, engine::ColorMap::kGray};
    fields::prepare_display(f, {.map = f.map_fixed ? std::nullopt : std::optional(maps[ui_.color_map])});
    if (&d == &*doc_) field_shown_ = fields::field_display(f), field_legend_ = fields::field_legend(f);
    if (Status s = v.renderer->set_field(f.values); !s) return s;
    if (Status s = v.renderer->set_color_map(f.map); !s) return s;
  } else if (&d == &*doc_) {
    field_shown_ = {};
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
    opt.field = field_shown_;
    opt.field.range_min = ui_.field == FieldChoice::kRelaxMap ? relax_panel_.range[0] : ui_.range[0];
    opt.field.range_max = ui_.field == FieldChoice::kRelaxMap ? relax_panel_.range[1] : ui_.range[1];
  }
  return opt;
}

double Editor::view_aspect(int fb_w, int fb_h) const {
  const int nviews = ui_.dual ? 2 : 1;
  const double w = std::max(16, (fb_w > kPanelWidth ? fb_w - kPanelWidth : 16) / nviews);
  return w / std::max(fb_h, 16);
}

Camera Editor::fit_view(ViewPreset preset) const {
  int fw = 1, fh = 1;
  if (window_) glfwGetFramebufferSize(window_, &fw, &fh);
  BoundingBox box = doc_->model().bounding_box();
  extend_depth_box(box);  // with two views, the states both show (the reference, a history state)
  return fit_camera(box, preset, view_aspect(fw, fh), ui_.perspective);
}

Editor::~Editor() {
  worker_.cancel();  // the job reads the documents destroyed after this
  worker_.wait();
  if (doc_) doc_->doc.set_observer(nullptr);
}

int Editor::run(const Options& o) {
  const std::string& deck = o.deck;
  const std::string& screenshot = o.screenshot;
  // With a replay, the replay decides when to quit (and --screenshot is taken then).
  const int frames = o.replay.empty() ? o.frames : std::numeric_limits<int>::max();
  if (Status s = start_replay(o); !s) { std::cerr << "error: " << s.error().to_string() << "\n"; return 2; }
  if (!o.replay.empty()) screenshot_at_quit_ = screenshot;
  doc_ = load(deck);
  if (!doc_) return 2;
  if (!o.reference.empty()) {
    ref_ = load(o.reference);
    if (!ref_) return 2;
    ui_.dual = true;
  }
  shell_.remember_recent = o.screenshot.empty();  // tests and reports leave the recent list alone
  after_open();  // before the journal's recovery: recovered steps are steps of the session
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
  glfw_input_.attach(window_);  // before ImGui's backend, whose callbacks chain to these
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
  for (int frame = 0; !quit_requested(); ++frame) {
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
    begin_input_frame();  // the frame's mouse and keys, ImGui's too
    ImGui::NewFrame();
    const bool was_dual = ui_.dual;
    draw_panel();
    draw_status_bar();
    draw_shell_dialogs();
    draw_recovery_question();
    draw_save_question();
    handle_input();
    if (std::size_t(frame) < o.actions.size() && !run_action(o.actions[std::size_t(frame)])) {
      std::cerr << "error: unknown action '" << o.actions[std::size_t(frame)]
                << "' (relax, undo, redo, compare, compare-with:K, goto:K, glyphs, field:state-displacement, save, "
                   "save-as:PATH, confirm-save, cancel-save, lock:NODE, drag-normal:D, drag-slide:X/Y/Z, release, "
                   "cancel, move-normal:D, relax-on-release:on|off, rotate-axis:N1/N2 or N/normal|x|y|z or N/DX/DY/DZ, "
                   "rotate-drag:DEG, rotate-exact:DEG, relax-panel:full|hierarchical, relax-panel:selection:on|off, "
                   "relax-panel:iterations:N, relax-panel:crease:DEG, relax-start, relax-cancel, wait-idle, "
                   "relax-map:displacement|distance|none, quality-*, fly-worst:K, show-panel:*, jobs-hold:on|off, select-*, part-*, open:PATH, quit, leave-answer:save|discard|cancel, "
                   "save-script:PATH, save-script-partial:PATH, view-state:LEFT/RIGHT: see editor.h)\n";
      rc = 2;
      break;
    }
    poll_worker();            // a finished job's edit, through the document, once per frame
    if (!run_replay_steps()) { rc = 2; break; }  // the replay's "action" lines
    apply_deform_requests();  // the manipulator's, through the document, once per frame
    apply_select_requests();  // the selection tools' and the part tree's
    if (was_dual != ui_.dual) camera_ = fit_view(preset_);  // the views' aspect ratio changed
    draw_view_labels();
    draw_field_legend();
    draw_manipulator();
    draw_selection_overlay();
    ImGui::Render();
    if (dirty_field_ || was_dual != ui_.dual) {
      if (Status s = make_views(swapchain_->width(), swapchain_->height()); !s) { std::cerr << s.error().to_string() << "\n"; rc = 2; break; }
      dirty_field_ = false;
    }
    if (Status s = sync_selection(); !s) { std::cerr << s.error().to_string() << "\n"; rc = 2; break; }
    if (Status s = sync_preview(edited_view()); !s) { std::cerr << s.error().to_string() << "\n"; rc = 2; break; }
    BoundingBox depth_box = doc_->model().bounding_box();
    if (const StateCompare* c = compare_.shown(doc_->doc); c && !c->box.empty) {  // the compared state may reach further
      for (int a = 0; a < 3; ++a) {
        depth_box.min[a] = depth_box.empty ? c->box.min[a] : std::min(depth_box.min[a], c->box.min[a]);
        depth_box.max[a] = depth_box.empty ? c->box.max[a] : std::max(depth_box.max[a], c->box.max[a]);
      }
      depth_box.empty = false;
    }
    extend_depth_box(depth_box);
    fit_depth(camera_, depth_box);
    const engine::DrawOptions opt = draw_options();
    // The screenshot waits for the actions, each on its own frame.
    const bool shoot_once = !screenshot.empty() && frame + 1 >= std::max<int>(frames, int(o.actions.size()) + 1);
    const bool shoot = shoot_once || replay_wants_shot();
    std::vector<std::uint8_t> shot;
    auto ok = swapchain_->frame(
        [&](const engine::Swapchain::FrameContext& f) {
          for (View& v : views_) {
            if (!v.target) continue;
            v.renderer->record(f.cmd, v.target->view(), camera_, view_draw_options(v, opt));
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
    if (!end_replay_frame(*ok, shot, rc)) break;  // the replay's screenshots, quit, frame log
    if (shoot_once && *ok) {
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
  finish_replay();  // --record and --frame-log written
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
                 "save-as:PATH, confirm-save, cancel-save (the answer to the replace question); the manipulator: "
                 "lock:NODE (placed on the node labelled NODE), drag-normal:D / drag-slide:X/Y/Z (pressed and dragged, "
                 "previewed), release, cancel (Esc), move-normal:D (exact), relax-on-release:on|off; the rotation: "
                 "rotate-axis:N1/N2 (two node labels) or N/normal|x|y|z or N/DX/DY/DZ, rotate-drag:DEG (previewed), "
                 "rotate-exact:DEG; the relaxation panel (editor.h): relax-panel:full|hierarchical, relax-panel:selection:on|off, "
                 "relax-panel:iterations:N, relax-panel:crease:DEG, relax-start, relax-cancel, wait-idle, "
                 "relax-map:displacement|distance|none; the selection (editor.h): select-expr:EXPR, select-lasso:X/Y;X/Y;..., "
                 "select-box:X/Y;X/Y, select-feature:SHELL/ANGLE, select-with:none|shift|ctrl|shift+ctrl, "
                 "select-mode:nodes|elements, select-visible-only:on|off, select-clear, select-invert, select-grow[:N], "
                 "select-shrink[:N], select-delete; the part tree: part-show:LABEL, part-hide:LABEL, part-isolate:LABEL, "
                 "part-show-all; the quality panel: quality-preset:NAME, quality-file:PATH, quality-threshold:NAME=VALUE, "
                 "fly-worst:K, quality-glyphs:on|off, show-panel:quality|relax");
  app.add_option("--replay", o.replay, "Play an input replay (mouse and key events; docs/editor-replay.md)")
      ->check(CLI::ExistingFile);
  app.add_option("--record", o.record, "Record the session's mouse and key events as a replay, written at exit");
  app.add_option("--frame-log", o.frame_log, "Write a frame-time log at exit (per frame: start and duration in ms, events)");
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
