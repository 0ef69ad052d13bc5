// Input replay: the parser, the player's frame-by-frame schedule, the recorder and the frame
// log. See replay.h and docs/editor-replay.md.
#include "editor/app/replay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace mw::editor {
namespace {

struct Token {
  std::string text;
  bool quoted = false;
};

std::string where(const std::string& file, int line) { return file + ":" + std::to_string(line) + ": "; }

// Splits a line into tokens: whitespace-separated words, "quoted strings" (\" and \\ escapes)
// as one token, and "#" outside quotes starts a comment.
Result<std::vector<Token>> tokenize(std::string_view line, const std::string& at) {
  std::vector<Token> out;
  std::size_t i = 0;
  while (i < line.size()) {
    const char c = line[i];
    if (c == ' ' || c == '\t' || c == '\r') { ++i; continue; }
    if (c == '#') break;
    Token t;
    if (c == '"') {
      t.quoted = true;
      ++i;
      bool closed = false;
      while (i < line.size()) {
        const char d = line[i++];
        if (d == '"') { closed = true; break; }
        if (d == '\\') {
          if (i >= line.size()) break;
          const char e = line[i++];
          if (e == 'n') t.text.push_back('\n');
          else if (e == 't') t.text.push_back('\t');
          else if (e == '"' || e == '\\') t.text.push_back(e);
          else return make_error(ErrorCode::kParse, at + "unknown escape \\" + std::string(1, e) + " in a quoted string");
          continue;
        }
        t.text.push_back(d);
      }
      if (!closed) return make_error(ErrorCode::kParse, at + "unterminated quoted string");
    } else {
      while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r' && line[i] != '#') {
        if (line[i] == '"') return make_error(ErrorCode::kParse, at + "a quote inside a word (quote the whole argument)");
        t.text.push_back(line[i++]);
      }
    }
    out.push_back(std::move(t));
  }
  return out;
}

Result<std::u32string> from_utf8(const std::string& s, const std::string& at) {
  std::u32string out;
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const int n = c < 0x80 ? 0 : (c >> 5) == 6 ? 1 : (c >> 4) == 14 ? 2 : (c >> 3) == 30 ? 3 : -1;
    if (n < 0 || i + std::size_t(n) >= s.size()) return make_error(ErrorCode::kParse, at + "text is not valid UTF-8");
    char32_t cp = n == 0 ? c : n == 1 ? (c & 0x1F) : n == 2 ? (c & 0x0F) : (c & 0x07);
    for (int k = 1; k <= n; ++k) {
      const unsigned char d = static_cast<unsigned char>(s[i + std::size_t(k)]);
      if ((d >> 6) != 2) return make_error(ErrorCode::kParse, at + "text is not valid UTF-8");
      cp = (cp << 6) | (d & 0x3F);
    }
    const char32_t least[] = {0, 0x80, 0x800, 0x10000};
    if (cp < least[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
      return make_error(ErrorCode::kParse, at + "text is not valid UTF-8");
    out.push_back(cp);
    i += std::size_t(n) + 1;
  }
  return out;
}

// Reads tokens of one line in order, with errors that name the line.
class Reader {
 public:
  Reader(std::vector<Token> t, std::string at) : tokens_(std::move(t)), at_(std::move(at)) {}
  bool done() const { return i_ >= tokens_.size(); }
  const std::string& peek() const { static const std::string none; return done() ? none : tokens_[i_].text; }
  bool peek_quoted() const { return !done() && tokens_[i_].quoted; }
  std::string take() { return done() ? std::string() : tokens_[i_++].text; }
  Error error(const std::string& what) const { return make_error(ErrorCode::kParse, at_ + what); }
  const std::string& at() const { return at_; }

  Result<double> number(const char* what, double lo, double hi) {
    if (done()) return error(std::string("missing ") + what);
    const std::string s = take();
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
      return error(std::string(what) + " is not a number: '" + s + "'");
    if (v < lo || v > hi) return error(std::string(what) + " " + s + " is out of range [" + fmt(lo) + ", " + fmt(hi) + "]");
    return v;
  }
  bool is_number() const {
    if (done() || tokens_[i_].quoted) return false;
    const std::string& s = tokens_[i_].text;
    char* end = nullptr;
    (void)std::strtod(s.c_str(), &end);
    return !s.empty() && end == s.c_str() + s.size();
  }
  Status finish() const {
    if (!done()) return error("unexpected '" + tokens_[i_].text + "' at the end of the line");
    return ok_status();
  }

 private:
  static std::string fmt(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
  }
  std::vector<Token> tokens_;
  std::size_t i_ = 0;
  std::string at_;
};

Result<int> parse_button(Reader& r) {
  const std::string b = r.take();
  if (b == "left") return int(kLeft);
  if (b == "right") return int(kRight);
  if (b == "middle") return int(kMiddle);
  return r.error("unknown mouse button '" + b + "' (left, right, middle)");
}

// "ctrl+shift+z", "alt+f4", "code:290"; with `key` false only modifiers (or "none").
Result<std::pair<int, int>> parse_combo(Reader& r, bool key) {
  if (r.done()) return r.error(key ? "missing key" : "missing modifiers (shift, ctrl, alt joined by +, or none)");
  const std::string s = r.take();
  if (!key && s == "none") return std::pair<int, int>{-1, 0};
  int mods = 0;
  std::size_t b = 0;
  while (true) {
    const std::size_t e = s.find('+', b);
    std::string part = s.substr(b, e == std::string::npos ? std::string::npos : e - b);
    std::transform(part.begin(), part.end(), part.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    const bool last = e == std::string::npos;
    const int m = part == "shift" ? kModShift : part == "ctrl" || part == "control" ? kModCtrl : part == "alt" ? kModAlt : 0;
    if (m != 0 && (!last || !key)) {
      mods |= m;
    } else if (last && key) {
      int k = -1;
      if (part.starts_with("code:") && part.size() > 5 && part.size() <= 8 &&
          part.find_first_not_of("0123456789", 5) == std::string::npos) {
        k = std::stoi(part.substr(5));
        if (k < 32 || k > 348) k = -1;  // GLFW's printable .. GLFW_KEY_LAST
      } else {
        k = key_from_name(part);
      }
      if (k < 0) return r.error("unknown key '" + part + "' (a-z, 0-9, f1-f12, escape, enter, tab, backspace, delete, "
                                "space, arrows left/right/up/down, home, end, pageup, pagedown, insert, minus, equal, code:N)");
      return std::pair<int, int>{k, mods};
    } else {
      return r.error("unknown modifier '" + part + "' (shift, ctrl, alt)");
    }
    if (last) break;
    b = e + 1;
  }
  return std::pair<int, int>{-1, mods};
}

Result<ReplayPosition> parse_position(Reader& r) {
  ReplayPosition p;
  if (r.done()) return r.error("missing position (X Y, view X Y, node LABEL [DX DY], arrow [F], disk, widget \"NAME\")");
  auto offset = [&]() -> Status {
    if (!r.is_number()) return ok_status();
    Result<double> dx = r.number("x offset", -kMaxCoordinate, kMaxCoordinate);
    if (!dx) return dx.take_error();
    Result<double> dy = r.number("y offset", -kMaxCoordinate, kMaxCoordinate);
    if (!dy) return dy.take_error();
    p.x = *dx, p.y = *dy;
    return ok_status();
  };
  if (r.is_number() || r.peek() == "view") {
    if (!r.is_number()) p.kind = ReplayPosition::Kind::kView, r.take();
    Result<double> x = r.number("x", -kMaxCoordinate, kMaxCoordinate);
    if (!x) return x.take_error();
    Result<double> y = r.number("y", -kMaxCoordinate, kMaxCoordinate);
    if (!y) return y.take_error();
    p.x = *x, p.y = *y;
    return p;
  }
  const std::string kind = r.take();
  if (kind == "node") {
    p.kind = ReplayPosition::Kind::kNode;
    const std::string label = r.take();
    if (label.empty() || label.size() > 18 || label.find_first_not_of("0123456789") != std::string::npos)
      return r.error("node wants a node label (digits), got '" + label + "'");
    p.node = std::stoll(label);
    if (Status s = offset(); !s) return s.take_error();
    return p;
  }
  if (kind == "arrow") {
    p.kind = ReplayPosition::Kind::kArrow;
    if (r.is_number()) {
      Result<double> f = r.number("arrow fraction", 0.0, 1.0);
      if (!f) return f.take_error();
      p.fraction = *f;
    }
    return p;
  }
  if (kind == "disk") {
    p.kind = ReplayPosition::Kind::kDisk;
    return p;
  }
  if (kind == "widget") {
    p.kind = ReplayPosition::Kind::kWidget;
    if (r.done() || !r.peek_quoted()) return r.error("widget wants its name in quotes: widget \"relax on release\"");
    p.name = r.take();
    if (p.name.empty() || p.name.size() > 200) return r.error("a widget name is 1 to 200 characters");
    if (Status s = offset(); !s) return s.take_error();
    return p;
  }
  return r.error("unknown position '" + kind + "' (X Y, view X Y, node LABEL [DX DY], arrow [F], disk, widget \"NAME\")");
}

}  // namespace

std::string to_utf8(const std::u32string& s) {
  std::string out;
  for (char32_t c : s) {
    if (c < 0x80) out.push_back(char(c));
    else if (c < 0x800) out.push_back(char(0xC0 | (c >> 6))), out.push_back(char(0x80 | (c & 0x3F)));
    else if (c < 0x10000)
      out.push_back(char(0xE0 | (c >> 12))), out.push_back(char(0x80 | ((c >> 6) & 0x3F))), out.push_back(char(0x80 | (c & 0x3F)));
    else
      out.push_back(char(0xF0 | (c >> 18))), out.push_back(char(0x80 | ((c >> 12) & 0x3F))),
          out.push_back(char(0x80 | ((c >> 6) & 0x3F))), out.push_back(char(0x80 | (c & 0x3F)));
  }
  return out;
}

Result<ReplayScript> parse_replay(std::string_view text, const std::string& file) {
  ReplayScript s;
  s.file = file;
  if (text.size() > kMaxReplayBytes)
    return make_error(ErrorCode::kParse, file + ": the replay is larger than " + std::to_string(kMaxReplayBytes >> 20) + " MiB");
  if (text.find('\0') != std::string_view::npos) return make_error(ErrorCode::kParse, file + ": a NUL byte (not a text file)");
  double last_ms = -1;
  std::int64_t last_frame = -1;
  int line_no = 0;
  for (std::size_t b = 0; b < text.size();) {
    const std::size_t e = std::min(text.find('\n', b), text.size());
    const std::string_view raw = text.substr(b, e - b);
    b = e + 1;
    ++line_no;
    const std::string at = where(file, line_no);
    if (raw.size() > kMaxLineBytes)
      return make_error(ErrorCode::kParse, at + "line longer than " + std::to_string(kMaxLineBytes) + " bytes");
    Result<std::vector<Token>> tokens = tokenize(raw, at);
    if (!tokens) return tokens.take_error();
    if (tokens->empty()) continue;
    Reader r(std::move(*tokens), at);
    ReplayEvent ev;
    ev.line = line_no;
    ev.when = ReplayEvent::When::kAfter;
    ev.frame = 1;
    // WHEN: 120ms, f12, +N; omitted = +1 (the next frame).
    const std::string& w = r.peek();
    if (!r.peek_quoted() && w.size() > 2 && w.ends_with("ms")) {
      const std::string num = r.take().substr(0, w.size() - 2);
      char* end = nullptr;
      const double ms = std::strtod(num.c_str(), &end);
      if (num.empty() || end != num.c_str() + num.size() || !std::isfinite(ms) || ms < 0 || ms > kMaxTimeMs)
        return r.error("bad timestamp '" + num + "ms' (milliseconds since the start, 0 to 1e9)");
      if (ms < last_ms) return r.error("timestamp " + num + "ms is earlier than the line before (" + std::to_string(last_ms) + "ms)");
      last_ms = ms;
      ev.when = ReplayEvent::When::kMs, ev.ms = ms;
    } else if (!r.peek_quoted() && w.size() > 1 && (w[0] == 'f' || w[0] == '+') &&
               w.find_first_not_of("0123456789", 1) == std::string::npos) {
      const std::string t = r.take();
      if (t.size() > 10) return r.error("frame number '" + t + "' is too large");
      const std::int64_t n = std::stoll(t.substr(1));
      if (n > kMaxFrame) return r.error("frame number '" + t + "' is too large");
      if (t[0] == 'f') {
        if (n < last_frame) return r.error("frame " + t + " is earlier than the line before (f" + std::to_string(last_frame) + ")");
        last_frame = n;
        ev.when = ReplayEvent::When::kFrame;
      }
      ev.frame = n;
    }
    if (r.done()) return r.error("a time but no event");
    const std::string verb = r.take();
    auto push = [&](ReplayEvent pushed) -> Status {
      if (s.events.size() >= kMaxEvents)
        return r.error("more than " + std::to_string(kMaxEvents) + " events (drag steps count one each)");
      s.events.push_back(std::move(pushed));
      return ok_status();
    };
    // Events that follow the line's first one in the same or the next frames.
    auto then = [&](ReplayEvent later, std::int64_t frames) {
      later.when = ReplayEvent::When::kAfter, later.frame = frames;
      return later;
    };
    using K = ReplayEvent::Kind;
    Status st = ok_status();
    if (verb == "move") {
      Result<ReplayPosition> p = parse_position(r);
      if (!p) return p.take_error();
      ev.kind = K::kMove, ev.pos = std::move(*p);
      st = push(ev);
    } else if (verb == "press" || verb == "release" || verb == "click") {
      Result<int> btn = parse_button(r);
      if (!btn) return btn.take_error();
      std::optional<ReplayPosition> pos;
      if (!r.done()) {
        Result<ReplayPosition> p = parse_position(r);
        if (!p) return p.take_error();
        pos = std::move(*p);
      }
      if (verb == "click" && !pos) return r.error("click wants a position: click left node 2988");
      ReplayEvent press = ev;
      press.button = *btn;
      press.kind = verb == "release" ? K::kRelease : K::kPress;
      if (pos) {
        ReplayEvent move = ev;
        move.kind = K::kMove, move.pos = *pos;
        st = push(move);
        press = then(press, 0);
      }
      if (st) st = push(press);
      if (st && verb == "click") {
        ReplayEvent rel = then(press, 1);
        rel.kind = K::kRelease;
        st = push(rel);
      }
    } else if (verb == "drag") {
      Result<int> btn = parse_button(r);
      if (!btn) return btn.take_error();
      Result<ReplayPosition> from = parse_position(r);
      if (!from) return from.take_error();
      ReplayDrag d;
      d.from = std::move(*from);
      const std::string how = r.take();
      if (how == "to") {
        Result<ReplayPosition> to = parse_position(r);
        if (!to) return to.take_error();
        d.to = std::move(*to);
      } else if (how == "by") {
        Result<double> dx = r.number("drag dx", -kMaxCoordinate, kMaxCoordinate);
        if (!dx) return dx.take_error();
        Result<double> dy = r.number("drag dy", -kMaxCoordinate, kMaxCoordinate);
        if (!dy) return dy.take_error();
        d.by = true, d.to.x = *dx, d.to.y = *dy;
      } else {
        return r.error("drag wants 'to POSITION' or 'by DX DY' after its start, got '" + how + "'");
      }
      std::size_t steps = 10;
      if (r.peek() == "steps") {
        r.take();
        Result<double> n = r.number("steps", 1, double(kMaxDragSteps));
        if (!n) return n.take_error();
        if (*n != std::floor(*n)) return r.error("steps is a whole number");
        steps = std::size_t(*n);
      }
      const std::size_t id = s.drags.size();
      s.drags.push_back(std::move(d));
      ReplayEvent move = ev;
      move.kind = K::kMove;
      move.pos.kind = ReplayPosition::Kind::kLerp, move.pos.drag = id, move.pos.fraction = 0;
      st = push(move);
      ReplayEvent press = then(ev, 0);
      press.kind = K::kPress, press.button = *btn;
      if (st) st = push(press);
      for (std::size_t k = 1; k <= steps && st; ++k) {
        ReplayEvent m = then(move, 1);
        m.pos.fraction = double(k) / double(steps);
        st = push(m);
      }
      ReplayEvent rel = then(press, 1);
      rel.kind = K::kRelease;
      if (st) st = push(rel);
    } else if (verb == "key") {
      Result<std::pair<int, int>> k = parse_combo(r, true);
      if (!k) return k.take_error();
      ev.kind = K::kKey, ev.key = k->first, ev.mods = k->second;
      st = push(ev);
    } else if (verb == "mods") {
      Result<std::pair<int, int>> k = parse_combo(r, false);
      if (!k) return k.take_error();
      ev.kind = K::kMods, ev.mods = k->second;
      st = push(ev);
    } else if (verb == "wheel") {
      Result<double> n = r.number("wheel notches", -1000, 1000);
      if (!n) return n.take_error();
      ev.kind = K::kWheel, ev.wheel = *n;
      st = push(ev);
    } else if (verb == "text") {
      if (r.done() || !r.peek_quoted()) return r.error("text wants a quoted string: text \"part 3\"");
      Result<std::u32string> t = from_utf8(r.take(), at);
      if (!t) return t.take_error();
      ev.kind = K::kText, ev.text = std::move(*t);
      st = push(ev);
    } else if (verb == "screenshot") {
      if (r.done()) return r.error("screenshot wants a PNG path");
      ev.kind = K::kScreenshot, ev.arg = r.take();
      if (ev.arg.empty()) return r.error("screenshot wants a PNG path");
      st = push(ev);
    } else if (verb == "wait-idle") {
      ev.kind = K::kWaitIdle;
      if (!r.done()) {
        Result<double> t = r.number("wait-idle timeout (seconds)", 0, kMaxIdleTimeoutS);
        if (!t) return t.take_error();
        ev.timeout_s = *t;
      }
      st = push(ev);
    } else if (verb == "quit") {
      ev.kind = K::kQuit;
      st = push(ev);
    } else if (verb == "action") {
      if (r.done()) return r.error("action wants a step (as --actions takes them, one per line): action relax");
      ev.kind = K::kAction, ev.arg = r.take();
      if (ev.arg.empty()) return r.error("action wants a step");
      st = push(ev);
    } else {
      return r.error("unknown event '" + verb + "' (move, press, release, click, drag, key, mods, wheel, text, screenshot, "
                     "wait-idle, quit, action)");
    }
    if (!st) return st.take_error();
    if (Status f = r.finish(); !f) return f.take_error();
  }
  return s;
}

Result<ReplayScript> load_replay(const std::string& path) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(st)) return make_error(ErrorCode::kIo, path + ": no such replay file");
  if (!std::filesystem::is_regular_file(st)) return make_error(ErrorCode::kIo, path + ": not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kIo, path + ": cannot be read");
  // Read at most one byte more than allowed: a file that grows meanwhile is still bounded.
  std::string text(kMaxReplayBytes + 1, '\0');
  in.read(text.data(), std::streamsize(text.size()));
  text.resize(std::size_t(in.gcount()));
  if (in.bad()) return make_error(ErrorCode::kIo, path + ": read error");
  return parse_replay(text, path);
}

Result<ReplayFrame> ReplayPlayer::next(std::int64_t frame, bool busy, double now_s, const Resolve& resolve) {
  ReplayFrame out;
  InputFrame& in = out.input;
  in.replayed = true;
  in.prev_x = x_, in.prev_y = y_;
  int key_mods = 0;
  std::vector<int> keys_now;
  auto finish = [&]() {
    in.x = x_, in.y = y_;
    in.down = down_;
    const int m = mods_ | key_mods;
    in.shift = (m & kModShift) != 0, in.ctrl = (m & kModCtrl) != 0, in.alt = (m & kModAlt) != 0;
    keys_last_frame_ = std::move(keys_now);
    keys_frame_ = frame;
  };
  if (waiting_) {
    if (frame > wait_frame_ && !busy) {
      waiting_ = false;
    } else {
      if (now_s - wait_since_ > wait_timeout_) {
        char b[64];
        std::snprintf(b, sizeof b, "%g", wait_timeout_);
        return make_error(ErrorCode::kInvalidArgument,
                          where(script_.file, wait_line_) + "wait-idle: the operation still runs after " + b + " s");
      }
      finish();
      return out;
    }
  }
  bool any = false, action = false;
  std::array<bool, kMouseButtons> changed{};
  auto pressed_before = [&](int k) {
    return keys_frame_ == frame - 1 && std::find(keys_last_frame_.begin(), keys_last_frame_.end(), k) != keys_last_frame_.end();
  };
  using K = ReplayEvent::Kind;
  using W = ReplayEvent::When;
  while (next_ < script_.events.size()) {
    const ReplayEvent& e = script_.events[next_];
    const bool due = e.when == W::kFrame ? frame >= e.frame
                     : e.when == W::kAfter ? frame >= last_frame_ + e.frame
                                           : frame > last_frame_ || (e.ms == last_ms_ && frame == last_frame_);
    if (!due) break;
    // Per-frame separation: what would hide an earlier event of this frame waits for the next.
    bool conflict = false;
    switch (e.kind) {
      case K::kMove: conflict = any; break;
      case K::kPress:
      case K::kRelease: conflict = changed[std::size_t(e.button)]; break;
      case K::kKey:
        conflict = std::find(keys_now.begin(), keys_now.end(), e.key) != keys_now.end() || pressed_before(e.key);
        break;
      case K::kAction: conflict = action; break;
      default: break;
    }
    if (conflict) break;
    const std::string at = where(script_.file, e.line);
    switch (e.kind) {
      case K::kMove: {
        // A position not resolvable yet leaves the event (and all after it) for the next frame.
        auto get = [&](const ReplayPosition& q, const char* what) -> Result<std::optional<glm::dvec2>> {
          Result<Resolved> r = resolve(q);
          if (!r) return make_error(ErrorCode::kInvalidArgument, at + what + r.error().message);
          if (r->at) return r->at;
          if (++position_waits_ > kMaxWaitFrames)
            return make_error(ErrorCode::kInvalidArgument,
                              at + what + r->why + " (waited " + std::to_string(kMaxWaitFrames) + " frames)");
          return std::optional<glm::dvec2>();
        };
        glm::dvec2 p;
        if (e.pos.kind == ReplayPosition::Kind::kLerp) {
          if (e.pos.drag >= drag_paths_.size()) drag_paths_.resize(script_.drags.size());
          auto& path = drag_paths_[e.pos.drag];
          if (!path) {
            const ReplayDrag& d = script_.drags[e.pos.drag];
            Result<std::optional<glm::dvec2>> a = get(d.from, "drag start: ");
            if (!a) return a.take_error();
            if (!*a) { finish(); return out; }
            glm::dvec2 b = **a + glm::dvec2(d.to.x, d.to.y);
            if (!d.by) {
              Result<std::optional<glm::dvec2>> t = get(d.to, "drag end: ");
              if (!t) return t.take_error();
              if (!*t) { finish(); return out; }
              b = **t;
            }
            path = std::pair{**a, b};
          }
          p = path->first + (path->second - path->first) * e.pos.fraction;
        } else {
          Result<std::optional<glm::dvec2>> r = get(e.pos, "");
          if (!r) return r.take_error();
          if (!*r) { finish(); return out; }
          p = **r;
        }
        position_waits_ = 0;
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || std::abs(p.x) > kMaxCoordinate || std::abs(p.y) > kMaxCoordinate)
          return make_error(ErrorCode::kInvalidArgument, at + "the position is off any screen (behind the camera?)");
        x_ = p.x, y_ = p.y;
        break;
      }
      case K::kPress:
        down_[std::size_t(e.button)] = true, in.pressed[std::size_t(e.button)] = true;
        changed[std::size_t(e.button)] = true;
        break;
      case K::kRelease:
        down_[std::size_t(e.button)] = false, in.released[std::size_t(e.button)] = true;
        changed[std::size_t(e.button)] = true;
        break;
      case K::kKey:
        in.keys.push_back({e.key, e.mods | mods_});
        key_mods |= e.mods;
        keys_now.push_back(e.key);
        break;
      case K::kMods: mods_ = e.mods; break;
      case K::kWheel: in.wheel += e.wheel; break;
      case K::kText: in.text += e.text; break;
      case K::kScreenshot: out.screenshots.push_back(e.arg); break;
      case K::kWaitIdle:
        waiting_ = true, wait_since_ = now_s, wait_timeout_ = e.timeout_s, wait_line_ = e.line, wait_frame_ = frame;
        break;
      case K::kQuit: out.quit = true; break;
      case K::kAction: out.actions.push_back(e.arg), action = true; break;
    }
    any = true;
    last_frame_ = frame;
    if (e.when == W::kMs) last_ms_ = e.ms;
    out.lines.push_back(e.line);
    ++next_;
    // A screenshot shows the frame as it stands; what follows goes to later frames.
    if (e.kind == K::kScreenshot || e.kind == K::kWaitIdle || e.kind == K::kQuit) break;
  }
  finish();
  return out;
}

void ReplayRecorder::line(double ms, const std::string& event) {
  if (stopped_) return;
  if (events_ >= kMaxEvents || text_.size() > kMaxReplayBytes - 2 * kMaxLineBytes) {
    text_ += "# recording stopped here: the replay format's limit of events or bytes was reached\n";
    stopped_ = true;
    return;
  }
  char b[32];
  std::snprintf(b, sizeof b, "%.1fms ", ms);
  text_ += b + event + "\n";
  ++events_;
}

void ReplayRecorder::note(const std::string& comment) {
  if (!stopped_ && comment.size() < kMaxLineBytes - 2 && comment.find('\n') == std::string::npos) text_ += "# " + comment + "\n";
}

void ReplayRecorder::frame(const InputFrame& f, double ms) {
  const int mods = (f.shift ? kModShift : 0) | (f.ctrl ? kModCtrl : 0) | (f.alt ? kModAlt : 0);
  auto combo = [](int m) {
    std::string s;
    if (m & kModCtrl) s += "ctrl+";
    if (m & kModShift) s += "shift+";
    if (m & kModAlt) s += "alt+";
    return s;
  };
  bool buttons = false;
  for (int b = 0; b < kMouseButtons; ++b) buttons = buttons || f.pressed[std::size_t(b)] || f.released[std::size_t(b)];
  if (f.x != x_ || f.y != y_) {
    char b[96];
    std::snprintf(b, sizeof b, "move %.2f %.2f", f.x, f.y);
    line(ms, b);
    x_ = f.x, y_ = f.y;
  }
  if (mods != mods_) {
    const std::string s = combo(mods);
    line(ms, "mods " + (s.empty() ? std::string("none") : s.substr(0, s.size() - 1)));
    mods_ = mods;
  }
  (void)buttons;
  for (int b = 0; b < kMouseButtons; ++b) {
    const std::size_t i = std::size_t(b);
    const std::string name = button_name(b);
    // Both in one frame: a click (down, up) unless the button is down again at the end.
    if (f.pressed[i] && f.released[i] && f.down[i]) line(ms, "release " + name), line(ms, "press " + name);
    else if (f.pressed[i] && f.released[i]) line(ms, "press " + name), line(ms, "release " + name);
    else if (f.pressed[i]) line(ms, "press " + name);
    else if (f.released[i]) line(ms, "release " + name);
  }
  for (const KeyPress& k : f.keys) {
    if (k.key >= 340 && k.key <= 348) continue;  // the modifiers and menu keys themselves: "mods" says it
    std::string name = key_name(k.key);
    if (name.empty()) name = "code:" + std::to_string(k.key);
    line(ms, "key " + combo(k.mods) + name);
  }
  if (f.wheel != 0) {
    char b[48];
    std::snprintf(b, sizeof b, "wheel %.3g", std::clamp(f.wheel, -1000.0, 1000.0));
    line(ms, b);
  }
  if (!f.text.empty()) {
    std::string q = "text \"";
    for (char c : to_utf8(f.text)) {
      if (c == '"' || c == '\\') q += '\\', q += c;
      else if (c == '\n') q += "\\n";
      else if (c == '\t') q += "\\t";
      else if (static_cast<unsigned char>(c) >= 0x20 || c < 0) q += c;
    }
    line(ms, q + "\"");
  }
}

void FrameLog::frame(std::int64_t frame, double start_ms, double duration_ms, double cpu_ms,
                     const std::vector<std::string>& marks) {
  // A day of frames at 60 Hz is some 5e6 lines: beyond that only a count.
  if (++frames_ > 10'000'000) return;
  char b[128];
  std::snprintf(b, sizeof b, "frame %lld %.3f %.3f %.3f", static_cast<long long>(frame), start_ms, duration_ms, cpu_ms);
  text_ += b;
  for (const std::string& m : marks) text_ += " " + m;
  text_ += "\n";
}

void FrameLog::note(const std::string& comment) { text_ += "# " + comment + "\n"; }

}  // namespace mw::editor
