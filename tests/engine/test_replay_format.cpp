// The editor's input-replay format without a window (editor/app/replay.h, docs/editor-replay.md):
// parsing and its file:line errors on hostile input, the frame-by-frame schedule (order,
// per-frame separation, frame numbers, wait-idle, positions that are not ready yet), and the
// recorder's output replaying to the same frames.
#include <doctest/doctest.h>

#include <GLFW/glfw3.h>

#include <string>
#include <vector>

#include "editor/app/replay.h"

namespace mw::editor {
namespace {

ReplayScript parsed(const std::string& text) {
  Result<ReplayScript> s = parse_replay(text, "t.replay");
  REQUIRE_MESSAGE(s.ok(), (s.ok() ? std::string() : s.error().message));
  return std::move(*s);
}

std::string error_of(const std::string& text) {
  Result<ReplayScript> s = parse_replay(text, "t.replay");
  REQUIRE_MESSAGE(!s.ok(), text);
  return s.error().message;
}

// Window positions as given; "node N" at (N, N); widgets never ready.
Result<ReplayPlayer::Resolved> resolve(const ReplayPosition& p) {
  using K = ReplayPosition::Kind;
  if (p.kind == K::kNode) return ReplayPlayer::Resolved{glm::dvec2(double(p.node) + p.x, double(p.node) + p.y), {}};
  if (p.kind == K::kWidget) return ReplayPlayer::Resolved{std::nullopt, "widget not drawn"};
  if (p.kind == K::kArrow) return make_error(ErrorCode::kInvalidArgument, "no manipulator is placed");
  return ReplayPlayer::Resolved{glm::dvec2(p.x, p.y), {}};
}

// Plays frames 0.. until the script is done (or `limit` frames), never busy.
std::vector<ReplayFrame> play(const std::string& text, int limit = 1000) {
  ReplayPlayer p(parsed(text));
  std::vector<ReplayFrame> frames;
  for (int f = 0; f < limit && !p.finished(); ++f) {
    Result<ReplayFrame> r = p.next(f, false, 0.0, resolve);
    REQUIRE_MESSAGE(r.ok(), (r.ok() ? std::string() : r.error().message));
    frames.push_back(std::move(*r));
  }
  return frames;
}

}  // namespace

TEST_CASE("replay format: events, times and expansions") {
  const ReplayScript s = parsed(
      "# a comment\n"
      "\n"
      "0ms move 10 20   # trailing comment\n"
      "f5 click left node 7 1 -1\n"
      "+2 drag right view 1 2 by 30 0 steps 3\n"
      "key ctrl+shift+z\n"
      "mods shift\n"
      "wheel -2.5\n"
      "text \"a\\\"b \xc3\xa9\"\n"
      "screenshot \"out dir/a.png\"\n"
      "wait-idle 5\n"
      "action \"select-expr:part 1, 2\"\n"
      "quit\n");
  using K = ReplayEvent::Kind;
  // move; click = move, press, release; drag 3 steps = move, press, 3 moves, release; 8 more.
  REQUIRE(s.events.size() == 1 + 3 + 6 + 8);
  CHECK(s.events[0].when == ReplayEvent::When::kMs);
  CHECK(s.events[1].when == ReplayEvent::When::kFrame);
  CHECK(s.events[1].frame == 5);
  CHECK(s.events[1].pos.kind == ReplayPosition::Kind::kNode);
  CHECK(s.events[1].pos.node == 7);
  CHECK(s.events[2].kind == K::kPress);
  CHECK(s.events[3].kind == K::kRelease);
  CHECK(s.events[3].frame == 1);
  CHECK(s.events[4].pos.kind == ReplayPosition::Kind::kLerp);
  CHECK(s.events[8].pos.fraction == 1.0);
  CHECK(s.events[9].kind == K::kRelease);
  CHECK(s.events[9].button == kRight);
  CHECK(s.events[10].key == GLFW_KEY_Z);
  CHECK(s.events[10].mods == (kModCtrl | kModShift));
  CHECK(s.events[11].mods == kModShift);
  CHECK(s.events[12].wheel == -2.5);
  CHECK(s.events[13].text == U"a\"b \u00e9");
  CHECK(s.events[14].arg == "out dir/a.png");
  CHECK(s.events[15].timeout_s == 5);
  CHECK(s.events[16].arg == "select-expr:part 1, 2");
  CHECK(s.events[17].kind == K::kQuit);
  CHECK(s.events[17].line == 13);
  REQUIRE(s.drags.size() == 1);
  CHECK(s.drags[0].by);
}

TEST_CASE("replay format: hostile input is refused with file:line and the reason") {
  CHECK(error_of("move 1 2\nfly 3\n").starts_with("t.replay:2: unknown event 'fly'"));
  CHECK(error_of("move 1\n").find("t.replay:1: missing y") == 0);
  CHECK(error_of("move 1 nan\n").find("not a number") != std::string::npos);
  CHECK(error_of("move 1 1e9\n").find("out of range") != std::string::npos);
  CHECK(error_of("move 1 2 3\n").find("unexpected '3'") != std::string::npos);
  CHECK(error_of("10ms move 1 2\n5ms move 1 2\n").starts_with("t.replay:2: timestamp 5ms is earlier"));
  CHECK(error_of("f9 quit\nf3 quit\n").starts_with("t.replay:2: frame f3 is earlier"));
  CHECK(error_of("f99999999999 quit\n").find("too large") != std::string::npos);
  CHECK(error_of("press thumb\n").find("unknown mouse button 'thumb'") != std::string::npos);
  CHECK(error_of("key ctrl+\n").find("unknown key ''") != std::string::npos);
  CHECK(error_of("key hyper+a\n").find("unknown modifier 'hyper'") != std::string::npos);
  CHECK(error_of("key code:9999\n").find("unknown key") != std::string::npos);
  CHECK(error_of("text \"abc\n").find("unterminated") != std::string::npos);
  CHECK(error_of("text \"\xff\"\n").find("not valid UTF-8") != std::string::npos);
  CHECK(error_of("text \"\xc3\"\n").find("not valid UTF-8") != std::string::npos);
  CHECK(error_of("text \"\xed\xa0\x80\"\n").find("not valid UTF-8") != std::string::npos);  // a surrogate
  CHECK(error_of("text abc\n").find("quoted string") != std::string::npos);
  CHECK(error_of("click left\n").find("click wants a position") != std::string::npos);
  CHECK(error_of("drag left 1 2 over 3 4\n").find("'to POSITION' or 'by DX DY'") != std::string::npos);
  CHECK(error_of("drag left 1 2 by 3 4 steps 0\n").find("out of range") != std::string::npos);
  CHECK(error_of("drag left 1 2 by 3 4 steps 2.5\n").find("whole number") != std::string::npos);
  CHECK(error_of("move node 12x\n").find("node label") != std::string::npos);
  CHECK(error_of("move widget save\n").find("in quotes") != std::string::npos);
  CHECK(error_of("wait-idle 1e9\n").find("out of range") != std::string::npos);
  CHECK(error_of("f3\n").find("a time but no event") != std::string::npos);
  CHECK(error_of("move 1 2\n" + std::string(kMaxLineBytes + 1, ' ') + "\n").starts_with("t.replay:2: line longer"));
  CHECK(error_of(std::string("move 1 2\0", 9)).find("NUL") != std::string::npos);
  // More than kMaxEvents (drag steps count): refused before memory grows further.
  std::string many;
  for (int i = 0; i < 21; ++i) many += "drag left 0 0 by 1 1 steps 10000\n";
  CHECK(error_of(many).find("more than 200000 events") != std::string::npos);
  CHECK(!load_replay("/nonexistent/x.replay").ok());
  CHECK(load_replay("/").error().message.find("not a regular file") != std::string::npos);
}

TEST_CASE("replay schedule: order and per-frame separation") {
  // Same timestamp: a move and a press share a frame; the release waits for the next; a move
  // after the press goes to a frame of its own; a new timestamp starts a new frame.
  const std::vector<ReplayFrame> f = play(
      "100ms move 5 6\n100ms press left\n100ms release left\n100ms move 7 8\n"
          "200ms move 9 9\n200ms move 10 10\n200ms key r\n300ms key r\n300ms key r\n");
  REQUIRE(f.size() == 9);
  CHECK(f[0].input.x == 5);
  CHECK(f[0].input.pressed[kLeft]);
  CHECK(f[0].input.down[kLeft]);
  CHECK(f[0].input.held(kLeft));
  CHECK(!f[0].input.released[kLeft]);
  CHECK(f[1].input.released[kLeft]);
  CHECK(!f[1].input.down[kLeft]);
  CHECK(f[1].input.x == 5);  // the release where the press was
  CHECK(f[2].input.x == 7);  // a move after the press: a frame of its own
  CHECK(f[3].input.x == 9);  // a new timestamp: a new frame
  CHECK(f[4].input.x == 10); // a second move: the next frame, with the key of the same time
  CHECK(f[4].input.key_pressed(GLFW_KEY_R));
  // "key r" again on the next frame waits one frame (ImGui must see the key go up).
  CHECK(f[5].input.keys.empty());
  CHECK(f[6].input.key_pressed(GLFW_KEY_R));
  CHECK(f[7].input.keys.empty());
  CHECK(f[8].input.key_pressed(GLFW_KEY_R));
}

TEST_CASE("replay schedule: frame numbers, relative frames, drags, screenshots and quit") {
  const std::vector<ReplayFrame> f = play(
      "f3 move 1 1\n+2 drag left 0 0 by 10 -20 steps 2\nscreenshot a.png\nmods ctrl\nkey z\n+0 key s\nf4 quit\n");
  REQUIRE(f.size() == 12);
  CHECK(f[2].lines.empty());
  CHECK(f[3].input.x == 1);
  CHECK(f[5].input.x == 0);  // drag start, pressed
  CHECK(f[5].input.pressed[kLeft]);
  CHECK(f[6].input.x == 5);
  CHECK(f[6].input.y == -10);
  CHECK(f[6].input.down[kLeft]);
  CHECK(f[7].input.x == 10);
  CHECK(f[8].input.released[kLeft]);
  CHECK(f[9].screenshots == std::vector<std::string>{"a.png"});
  CHECK(f[10].input.ctrl);  // mods ctrl, then key z in the next frame
  CHECK(f[10].input.keys.empty());
  CHECK(f[11].input.key_pressed(GLFW_KEY_Z));
  CHECK(f[11].input.key_pressed(GLFW_KEY_S));
  CHECK(f[11].input.keys[0].mods == kModCtrl);
  CHECK(f[11].quit);  // f4 has passed: as soon as possible, in order
}

TEST_CASE("replay schedule: wait-idle waits while busy and gives up after its timeout") {
  ReplayPlayer p(parsed("key r\nwait-idle 2\nkey z\n"));
  auto next = [&](int frame, bool busy, double t) {
    Result<ReplayFrame> r = p.next(frame, busy, t, resolve);
    REQUIRE(r.ok());
    return std::move(*r);
  };
  CHECK(next(0, false, 0).input.key_pressed(GLFW_KEY_R));
  CHECK(next(1, true, 0).input.keys.empty());  // wait-idle itself
  CHECK(next(2, true, 1).input.keys.empty());
  CHECK(next(3, false, 1.5).input.key_pressed(GLFW_KEY_Z));
  CHECK(p.finished());

  ReplayPlayer q(parsed("wait-idle 2\nquit\n"));
  REQUIRE(q.next(0, true, 10, resolve).ok());
  REQUIRE(q.next(1, true, 11, resolve).ok());
  Result<ReplayFrame> late = q.next(2, true, 12.5, resolve);
  REQUIRE(!late.ok());
  CHECK(late.error().message == "t.replay:1: wait-idle: the operation still runs after 2 s");
}

TEST_CASE("replay schedule: a position that is not ready waits, then fails naming the line") {
  ReplayPlayer p(parsed("move 1 1\nclick left widget \"save\"\n"));
  Result<ReplayFrame> first = p.next(0, false, 0, resolve);
  REQUIRE(first.ok());
  std::string error;
  for (int f = 1; f < 200 && error.empty(); ++f) {
    Result<ReplayFrame> r = p.next(f, false, 0, resolve);
    if (!r.ok()) error = r.error().message;
    else CHECK(!r->input.pressed[kLeft]);  // the press waits with its move
  }
  CHECK(error == "t.replay:2: widget not drawn (waited 60 frames)");
  ReplayPlayer a(parsed("click left arrow\n"));
  Result<ReplayFrame> r = a.next(0, false, 0, resolve);
  REQUIRE(!r.ok());
  CHECK(r.error().message == "t.replay:1: no manipulator is placed");
}

TEST_CASE("replay recorder: what it writes replays to the same frames") {
  std::vector<InputFrame> live(5);
  live[0].x = 100, live[0].y = 50;
  live[1].x = 100, live[1].y = 50, live[1].pressed[kLeft] = true, live[1].down[kLeft] = true;
  live[2].x = 130.5, live[2].y = 40.25, live[2].down[kLeft] = true, live[2].shift = true;
  live[3].x = 130.5, live[3].y = 40.25, live[3].released[kLeft] = true, live[3].keys = {{GLFW_KEY_Z, kModCtrl}},
  live[3].ctrl = true, live[3].wheel = 2;
  live[4].x = 130.5, live[4].y = 40.25, live[4].text = U"x\"\u00e9";
  ReplayRecorder rec;
  for (std::size_t i = 0; i < live.size(); ++i) rec.frame(live[i], 16.0 * double(i));
  const std::vector<ReplayFrame> f = play(rec.text());
  REQUIRE(f.size() == live.size());
  for (std::size_t i = 0; i < live.size(); ++i) {
    CAPTURE(i);
    CHECK(f[i].input.x == live[i].x);
    CHECK(f[i].input.y == live[i].y);
    CHECK(f[i].input.pressed == live[i].pressed);
    CHECK(f[i].input.released == live[i].released);
    CHECK(f[i].input.down == live[i].down);
    CHECK(f[i].input.shift == live[i].shift);
    CHECK(f[i].input.ctrl == live[i].ctrl);
    CHECK(f[i].input.wheel == live[i].wheel);
    CHECK(f[i].input.text == live[i].text);
    REQUIRE(f[i].input.keys.size() == live[i].keys.size());
  }
  CHECK(f[3].input.keys[0].key == GLFW_KEY_Z);
  CHECK(f[3].input.keys[0].mods == kModCtrl);
}

}  // namespace mw::editor
