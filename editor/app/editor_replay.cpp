// The editor's input layer at work (issue #16): each frame's InputFrame from GLFW or from the
// input replay (--replay FILE), replayed positions resolved through the camera, the replay's
// actions, screenshots and quit, the recording of the user's events (--record FILE) and the
// frame-time log (--frame-log FILE). The format: docs/editor-replay.md; the logic without a
// window: replay.h. See editor.h.
#include <imgui.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <string>

#include "core/io/file_io.h"
#include "core/io/output_files.h"
#include "editor/app/editor.h"
#include "editor/common/png_write.h"

namespace mw::editor {
namespace {

// The process's start, as near as static initialisation gets: the frame log's time origin, so
// that "load to first frame" counts reading the deck and opening the window.
const std::chrono::steady_clock::time_point g_process_start = std::chrono::steady_clock::now();

// The process's CPU time (user + system, every thread), ms.
double cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return (double(u.ru_utime.tv_sec) + double(u.ru_stime.tv_sec)) * 1e3 +
         (double(u.ru_utime.tv_usec) + double(u.ru_stime.tv_usec)) * 1e-3;
}

double ms_since_start() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - g_process_start).count();
}

Error position_error(const std::string& what) { return make_error(ErrorCode::kInvalidArgument, what); }

}  // namespace

// A job runs, or its result (or a follow-up) still waits to be applied: wait-idle waits.
bool Editor::worker_busy() const { return worker_.busy(); }

Status Editor::start_replay(const Options& o) {
  replay_path_ = o.replay;
  if (!o.replay.empty()) {
    Result<ReplayScript> s = load_replay(o.replay);
    if (!s) return s.take_error();
    std::cout << "replay: " << s->events.size() << " events from " << o.replay << "\n";
    replay_.player.emplace(std::move(*s));
  }
  if (!o.record.empty()) replay_.recorder.emplace(), replay_.record_path = o.record;
  if (!o.frame_log.empty()) replay_.log.emplace(), replay_.log_path = o.frame_log;
  return ok_status();
}

Result<ReplayPlayer::Resolved> Editor::replay_position(const ReplayPosition& p) {
  using K = ReplayPosition::Kind;
  using R = ReplayPlayer::Resolved;
  if (p.kind == K::kWindow) return R{glm::dvec2(p.x, p.y), {}};
  if (p.kind == K::kWidget) {
    // Drawn in the last frame and visible; else waited for (a dialog opening, the panel
    // scrolled to it as a user would).
    const WidgetRect* r = find_widget(p.name);
    if (!r || r->frame + 1 < ImGui::GetFrameCount())
      return R{std::nullopt, "no widget \"" + p.name + "\" is drawn (or it is not noted for replays)"};
    if (!r->visible) {
      scroll_to_widget(p.name);
      return R{std::nullopt, "widget \"" + p.name + "\" stays out of view"};
    }
    return R{glm::dvec2(0.5 * (r->x0 + r->x1) + p.x, 0.5 * (r->y0 + r->y1) + p.y), {}};
  }
  View& v = edited_view();
  if (!v.target || !window_) return position_error("no view is drawn yet");
  int fw = 0, fh = 0, ww = 0, wh = 0;
  glfwGetFramebufferSize(window_, &fw, &fh);
  glfwGetWindowSize(window_, &ww, &wh);
  const double to_window = fw > 0 ? double(ww) / fw : 1.0;
  const int w = int(v.target->width()), h = int(v.target->height());
  auto window_of = [&](glm::dvec2 view_px) { return glm::dvec2((view_px.x + v.x) * to_window, view_px.y * to_window); };
  if (p.kind == K::kView) return R{glm::dvec2(v.x * to_window + p.x, p.y), {}};
  if (p.kind == K::kNode) {
    const Model& m = doc_->model();
    std::size_t i = 0;
    while (i < m.nodes.size() && m.nodes.label[i] != Label(p.node)) ++i;
    if (i == m.nodes.size()) return position_error("no node labelled " + std::to_string(p.node));
    const glm::dvec3 at(m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]);
    if (camera_.perspective && glm::dot(at - camera_.eye(), camera_.forward) <= camera_.near_plane)
      return position_error("node " + std::to_string(p.node) + " is behind the camera");
    return R{window_of(project_to_pixel(camera_, at, w, h)) + glm::dvec2(p.x, p.y), {}};
  }
  // The manipulator's handles, as deform_input hit-tests them.
  std::optional<ManipulatorFrame> f = tool_.frame(doc_->doc);
  if (!f) return position_error("no manipulator is placed (click a node first)");
  fit_to_screen(*f, camera_, h);
  const ScreenManipulator s = project_manipulator(*f, camera_, w, h);
  if (!s.visible) return position_error("the manipulator is behind the camera");
  if (p.kind == K::kArrow) return R{window_of(s.origin + (s.tip - s.origin) * p.fraction), {}};
  // The disk: the point of the rim farthest from the arrow's line, 60 % of the way out, where
  // hit_test says disk.
  const glm::dvec2 axis = s.tip - s.origin;
  const double len = std::max(1e-9, std::sqrt(glm::dot(axis, axis)));
  double best = -1;
  glm::dvec2 at{};
  for (const glm::dvec2& rim : s.disk) {
    const glm::dvec2 q = s.origin + (rim - s.origin) * 0.6;
    const double off = std::abs((q - s.origin).x * axis.y - (q - s.origin).y * axis.x) / len;
    if (off > best && hit_test(s, q) == Handle::kDisk) best = off, at = q;
  }
  if (best < 0) return position_error("the manipulator's disk is edge-on: no point of it can be grabbed");
  return R{window_of(at), {}};
}

void Editor::begin_input_frame() {
  replay_.frame_start_ms = ms_since_start();
  replay_.frame_start_cpu_ms = cpu_ms();
  InputFrame live = glfw_input_.poll();
  replay_.actions.clear(), replay_.screenshots.clear(), replay_.lines.clear(), replay_.marks.clear();
  if (replay_.player && !replay_.player->finished()) {
    const std::int64_t frame = ImGui::GetFrameCount();
    Result<ReplayFrame> f = replay_.player->next(frame, worker_busy(), replay_.frame_start_ms / 1000.0,
                                                 [this](const ReplayPosition& p) { return replay_position(p); });
    if (!f) {
      std::cerr << "error: " << f.error().message << "\n";
      replay_.quit = true, replay_failed_ = true;
      input_ = InputFrame{};
      input_.replayed = true;
      feed_imgui(input_);
      return;
    }
    input_ = std::move(f->input);
    replay_.actions = std::move(f->actions);
    replay_.screenshots = std::move(f->screenshots);
    replay_.lines = std::move(f->lines);
    replay_.quit = replay_.quit || f->quit;
    if (replay_.player->finished() && !replay_.quit) std::cout << "replay: finished; the mouse is yours\n";
  } else if (replay_.player) {
    // After the replay the user's mouse takes over, from where the replay left the cursor.
    input_ = std::move(live);
  } else {
    input_ = std::move(live);
  }
  if (input_.replayed) feed_imgui(input_);
  if (replay_.recorder) {
    if (replay_.record_start_ms < 0) replay_.record_start_ms = replay_.frame_start_ms;
    replay_.recorder->frame(input_, replay_.frame_start_ms - replay_.record_start_ms);
  }
}

bool Editor::run_replay_steps() {
  for (const std::string& a : replay_.actions) {
    replay_.marks.push_back("action:" + a);
    if (!run_action(a)) {
      std::cerr << "error: " << replay_.player->script().file << ": unknown action '" << a << "' (see --actions)\n";
      replay_failed_ = true;
      return false;
    }
  }
  return true;
}

void Editor::replay_dump_selection(const std::string& path) {
  const Model& m = doc_->model();
  const std::vector<std::uint8_t> selected = doc_->doc.node_selection();
  std::string text;
  std::size_t n = 0;
  for (std::size_t i = 0; i < selected.size() && i < m.nodes.size(); ++i)
    if (selected[i]) text += std::to_string(m.nodes.label[i]) + "\n", ++n;
  if (Status s = io::write_file_atomically(path, text); !s) ui_.status = "selection not written: " + s.error().to_string();
  else ui_.status = std::to_string(n) + " selected node labels -> " + path;
}

bool Editor::replay_wants_shot() const { return !replay_.screenshots.empty() || (replay_.quit && !screenshot_at_quit_.empty()); }

bool Editor::end_replay_frame(bool drawn, const std::vector<std::uint8_t>& shot, int& rc) {
  const double end_ms = ms_since_start();
  // What the frame did, for tests (stdout) and the frame log.
  const InputFrame& in = input_;
  std::vector<std::string>& marks = replay_.marks;
  if (ImGui::GetFrameCount() <= 1) marks.push_back("first");
  if (in.moved()) marks.push_back("move");
  for (int b = 0; b < kMouseButtons; ++b) {
    if (in.pressed[std::size_t(b)]) marks.push_back(std::string("press:") + button_name(b));
    if (in.released[std::size_t(b)]) marks.push_back(std::string("release:") + button_name(b));
  }
  for (const KeyPress& k : in.keys) marks.push_back("key:" + key_name(k.key));
  if (in.wheel != 0) marks.push_back("wheel");
  if (tool_.has_preview()) {
    marks.push_back("preview");
    char b[128];
    const deform::Motion& m = tool_.motion();
    if (m.kind == deform::MotionKind::kNormal) std::snprintf(b, sizeof b, "normal %.17g", m.distance);
    else std::snprintf(b, sizeof b, "slide %.17g %.17g %.17g", m.vector.x, m.vector.y, m.vector.z);
    replay_.preview_motion = b;
  } else if (replay_.had_preview) {
    std::cout << "replay: drag ended after the motion " << replay_.preview_motion << " (" << unit_name(doc_->units.length)
              << ")\n";
  }
  replay_.had_preview = tool_.has_preview();
  const Versions& v = doc_->doc.versions();
  if (v.positions != replay_.model_positions || v.topology != replay_.model_topology) {
    if (ImGui::GetFrameCount() > 1) marks.push_back("model");
    replay_.model_positions = v.positions, replay_.model_topology = v.topology;
  }
  if (replay_.player && !replay_.lines.empty()) {
    const std::string where = "replay line " + std::to_string(replay_.lines.back()) + ": ";
    if (ui_.status != replay_.last_status) std::cout << where << "status: " << ui_.status << "\n", replay_.last_status = ui_.status;
    if (deform_text_ != replay_.last_tool_text)
      std::cout << where << "manipulator: " << deform_text_ << "\n", replay_.last_tool_text = deform_text_;
  }
  // Screenshots of this frame, and at the quit the --screenshot one.
  std::vector<std::string> shots = replay_.screenshots;
  if (replay_.quit && !screenshot_at_quit_.empty()) shots.push_back(screenshot_at_quit_), screenshot_at_quit_.clear();
  for (const std::string& path : shots) {
    marks.push_back("screenshot");
    std::string error;
    if (!drawn) {
      std::cerr << "error: " << path << ": the frame was not drawn (the window changed size); no screenshot\n";
      rc = 2;
    } else if (!write_png_atomic(path, swapchain_->width(), swapchain_->height(), shot, error)) {
      std::cerr << "error: " << error << "\n";
      rc = 2;
    } else {
      std::cout << "screenshot " << swapchain_->width() << "x" << swapchain_->height() << " -> " << path << "\n";
    }
  }
  if (replay_.quit) marks.push_back("quit");
  if (replay_.log)
    replay_.log->frame(ImGui::GetFrameCount() - 1, replay_.frame_start_ms, end_ms - replay_.frame_start_ms,
                       cpu_ms() - replay_.frame_start_cpu_ms, marks);
  if (replay_failed_) rc = 2;
  return !replay_.quit;
}

void Editor::finish_replay() {
  // Through the output policy, never over a file this run read: `--frame-log rail.k` or
  // `--record` naming the deck, an include or the replay itself is refused, not replaced.
  io::WritePolicy policy;
  if (doc_)
    for (const io::SourceFile& f : doc_->doc.deck().source.files)
      if (const std::optional<io::FileId> id = io::file_id(f.path)) policy.inputs.push_back(*id);
  if (!replay_path_.empty())
    if (const std::optional<io::FileId> id = io::file_id(replay_path_)) policy.inputs.push_back(*id);
  auto write = [&policy](const std::string& path, const std::string& text, const char* what) {
    if (Status s = io::write_output_file(path, text, policy); !s) std::cerr << "error: " << what << ": " << s.error().to_string() << "\n";
    else std::cout << what << " -> " << path << "\n";
  };
  if (replay_.recorder) write(replay_.record_path, replay_.recorder->text(), "recording");
  if (replay_.log) write(replay_.log_path, replay_.log->text(), "frame log");
}

}  // namespace mw::editor
