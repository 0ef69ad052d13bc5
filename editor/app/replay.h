// Input replay for the editor (issue #16; the format is documented in docs/editor-replay.md):
// a text file of mouse and key events that `meshwright-editor DECK --replay FILE` plays into the
// same InputFrame (editor/app/input.h) the user's mouse fills, so replayed events drive the same
// code; plus the recorder (--record FILE) that writes the user's real events in that format, and
// the frame-time log (--frame-log FILE). No GLFW, ImGui or Vulkan here: tests drive it headless.
//
//   Script s = parse_script(text, "session.replay")   errors name file:line
//   ReplayPlayer p(std::move(s));
//   each frame: Result<ReplayFrame> f = p.next(frame, busy, seconds_now, resolve);
//     f->input        the InputFrame (cursor, buttons, modifiers, keys, wheel, text)
//     f->actions      --actions steps to run this frame ("action NAME" lines)
//     f->screenshots  PNGs to write after this frame is drawn
//     f->quit         the editor ends after this frame
//
// Timing: the replay runs as fast as frames allow, keeping the file's order and its per-frame
// separation: events with the same timestamp share a frame unless one would hide another (a
// second move, a press after a release of the same button, a move after a press, a key pressed
// again), which then goes to the next frame; a new timestamp starts a new frame; "f N" waits for
// frame N; "+N" comes N frames after the previous event. Positions are resolved when their event
// is played, through the caller's `resolve` (the editor projects nodes through its camera then).
// Hostile input: the file is at most kMaxReplayBytes, kMaxEvents events, lines of kMaxLineBytes;
// every number is finite and bounded; wait-idle gives up after its timeout with an error.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>

#include "core/base/result.h"
#include "editor/app/input.h"

namespace mw::editor {

inline constexpr std::size_t kMaxReplayBytes = 16u << 20;
inline constexpr std::size_t kMaxEvents = 200'000;  // some 40 MB parsed; an hour of recorded moves
inline constexpr std::size_t kMaxLineBytes = 4096;
inline constexpr std::size_t kMaxDragSteps = 10'000;
inline constexpr double kMaxCoordinate = 1e6;    // pixels, either sign
inline constexpr double kMaxTimeMs = 1e9;        // about 11 days
inline constexpr std::int64_t kMaxFrame = 1'000'000'000;
inline constexpr double kDefaultIdleTimeoutS = 300;
inline constexpr double kMaxIdleTimeoutS = 3600;

// Where a mouse event happens, resolved to window pixels when it is played.
struct ReplayPosition {
  enum class Kind : std::uint8_t {
    kWindow,  // x, y: window pixels
    kView,    // x, y: pixels from the edited view's top-left corner
    kNode,    // the node labelled `node`, projected through the camera, plus (x, y) pixels
    kArrow,   // the manipulator's arrow, `fraction` of the way from its origin to its tip
    kDisk,    // a point inside the manipulator's disk, away from the arrow
    kWidget,  // the centre of the ImGui widget noted as `name` (note_widget), plus (x, y)
    kLerp,    // drag step: `fraction` of the way along drag `drag`'s resolved path
  } kind = Kind::kWindow;
  double x = 0, y = 0;
  std::int64_t node = 0;
  double fraction = 0.75;
  std::string name;
  std::size_t drag = 0;
};

struct ReplayEvent {
  enum class Kind : std::uint8_t { kMove, kPress, kRelease, kKey, kMods, kWheel, kText, kScreenshot, kWaitIdle, kQuit, kAction };
  enum class When : std::uint8_t { kMs, kFrame, kAfter };
  Kind kind = Kind::kMove;
  When when = When::kAfter;
  double ms = 0;           // kMs: since the replay started
  std::int64_t frame = 0;  // kFrame: the frame number; kAfter: frames after the previous event
  int line = 0;            // in the file, for messages
  int button = kLeft;      // kPress, kRelease
  ReplayPosition pos;      // kMove
  int key = -1;            // kKey: a GLFW key code
  int mods = 0;            // kKey: with these; kMods: held from now on
  double wheel = 0;        // kWheel: notches
  std::u32string text;     // kText
  std::string arg;         // kScreenshot: the PNG path; kAction: the step
  double timeout_s = kDefaultIdleTimeoutS;  // kWaitIdle
};

// A drag's path (from "drag ... to|by ..."): both ends resolved when its first step plays.
struct ReplayDrag {
  ReplayPosition from, to;
  bool by = false;  // `to` is an offset (to.x, to.y) from `from`
};

struct ReplayScript {
  std::string file;
  std::vector<ReplayEvent> events;
  std::vector<ReplayDrag> drags;
};

// Parses a replay; errors (kParse) name "file:line: " and what is wrong.
Result<ReplayScript> parse_replay(std::string_view text, const std::string& file);
// Reads (at most kMaxReplayBytes, a regular file) and parses.
Result<ReplayScript> load_replay(const std::string& path);

struct ReplayFrame {
  InputFrame input;
  std::vector<std::string> actions;
  std::vector<std::string> screenshots;
  std::vector<int> lines;  // the file lines played this frame
  bool quit = false;
};

class ReplayPlayer {
 public:
  explicit ReplayPlayer(ReplayScript s) : script_(std::move(s)) {}
  // Window pixels for a position; an error (no such node, no manipulator) names what. `at`
  // empty: not yet (a dialog's widget before it is laid out, a widget being scrolled into
  // view): the event waits for the next frame, at most kMaxWaitFrames, then fails with `why`.
  struct Resolved {
    std::optional<glm::dvec2> at;
    std::string why;
  };
  using Resolve = std::function<Result<Resolved>(const ReplayPosition&)>;
  static constexpr int kMaxWaitFrames = 60;
  // The events played at `frame` (frames counted by the caller, increasing). `busy`: a worker
  // operation is running (wait-idle waits); `now_s`: a clock in seconds for wait-idle's timeout.
  // Errors name file:line.
  Result<ReplayFrame> next(std::int64_t frame, bool busy, double now_s, const Resolve& resolve);
  bool finished() const { return next_ >= script_.events.size() && !waiting_; }
  const ReplayScript& script() const { return script_; }

 private:
  ReplayScript script_;
  std::size_t next_ = 0;
  std::int64_t last_frame_ = -1;  // the frame of the previous event
  double last_ms_ = -1;
  bool waiting_ = false;  // wait-idle in progress
  double wait_since_ = 0, wait_timeout_ = 0;
  int wait_line_ = 0;
  std::int64_t wait_frame_ = 0;
  double x_ = 0, y_ = 0;  // the cursor, persistent
  std::array<bool, kMouseButtons> down_{};
  int mods_ = 0;
  std::vector<int> keys_last_frame_;
  std::int64_t keys_frame_ = -1;
  std::vector<std::optional<std::pair<glm::dvec2, glm::dvec2>>> drag_paths_;
  int position_waits_ = 0;  // frames the next event has waited for its position
};

// Writes the user's events (InputFrames from GLFW) as a replay: one line per event, stamped with
// the ms since recording started. Bounded: after kMaxEvents events it stops, saying so in the file.
class ReplayRecorder {
 public:
  void frame(const InputFrame& f, double ms);
  void note(const std::string& comment);  // a "# ..." line
  const std::string& text() const { return text_; }

 private:
  void line(double ms, const std::string& event);
  std::string text_ = "# meshwright-editor input replay (recorded; docs/editor-replay.md)\n";
  std::size_t events_ = 0;
  bool stopped_ = false;
  int mods_ = 0;
  double x_ = -1e300, y_ = -1e300;
};

// The --frame-log: one line per frame, "frame F start_ms duration_ms cpu_ms [marks]", start
// since the process started, cpu_ms the process's CPU time in the frame (all threads, lavapipe's
// too: what the frame costs whatever else the machine runs), marks naming what happened in the
// frame (events played, the drag preview, the model updated). Kept in memory, written at exit.
class FrameLog {
 public:
  void frame(std::int64_t frame, double start_ms, double duration_ms, double cpu_ms, const std::vector<std::string>& marks);
  void note(const std::string& comment);
  const std::string& text() const { return text_; }

 private:
  std::string text_ = "# meshwright-editor frame log: frame start_ms duration_ms cpu_ms marks (docs/editor-replay.md)\n";
  std::size_t frames_ = 0;
};

// The editor's replay, recording and frame log for one run (editor_replay.cpp).
struct ReplayRun {
  std::optional<ReplayPlayer> player;
  std::optional<ReplayRecorder> recorder;
  std::optional<FrameLog> log;
  std::string record_path, log_path;
  std::vector<std::string> actions, screenshots;  // this frame's, from the player
  std::vector<int> lines;                         // this frame's played lines
  bool quit = false;
  double frame_start_ms = 0, frame_start_cpu_ms = 0, record_start_ms = -1;
  std::string last_status, last_tool_text;        // printed when they change
  std::uint64_t model_positions = 0, model_topology = 0;
  bool had_preview = false;
  std::string preview_motion;                     // the drag's motion as last previewed
  std::vector<std::string> marks;                 // this frame's, for the frame log
};

// UTF-8 for code points (the recorder's text lines, messages).
std::string to_utf8(const std::u32string& s);

}  // namespace mw::editor
