// The editor's input layer (issue #16): one InputFrame per frame says what the mouse and the
// keyboard did, filled either from GLFW (GlfwInput: the user's real events) or from an input
// replay (editor/app/replay.h), so that a replayed event drives exactly the code a user's mouse
// does. Everything that reacts to the mouse or keys (handle_input, deform_input, the tools of
// select and rotate) reads Editor::input_ and never calls glfwGetMouseButton / glfwGetKey /
// glfwGetCursorPos or ImGui::IsKeyPressed itself. ImGui sees the same events: from GLFW through
// its backend's callbacks, from a replay through feed_imgui (ImGui 1.86's io fields).
//
//   const InputFrame& in = input_;
//   in.x, in.y                      cursor, window pixels (GLFW cursor coordinates, what ImGui
//                                   uses; multiply by framebuffer / window size for the views)
//   in.held(kLeft)                  the button is down this frame (or went down and up within it)
//   in.pressed[kLeft], released[]   it went down / up this frame
//   in.shift, in.ctrl, in.alt       modifiers held this frame
//   in.wheel                        vertical wheel notches this frame (positive: away from the user)
//   in.key_pressed(GLFW_KEY_S)      the key went down this frame (no auto-repeat); its modifiers
//                                   in in.keys[i].mods, the held ones above
//   in.text                         Unicode code points typed this frame
//   in.moved()                      the cursor moved since the last frame
//
// Still ask ImGui whether it wants the mouse or keyboard (io.WantCaptureMouse /
// WantCaptureKeyboard): those are ImGui's own answers to these same events.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

struct GLFWwindow;

namespace mw::editor {

enum MouseButton : int { kLeft = 0, kRight = 1, kMiddle = 2 };
constexpr int kMouseButtons = 3;

// GLFW's modifier bits (GLFW_MOD_SHIFT, _CONTROL, _ALT), so that this header needs no GLFW.
constexpr int kModShift = 0x1, kModCtrl = 0x2, kModAlt = 0x4;

struct KeyPress {
  int key = 0;   // a GLFW key code (GLFW_KEY_A, GLFW_KEY_ESCAPE, ...)
  int mods = 0;  // kModShift | kModCtrl | kModAlt held with it
};

struct InputFrame {
  double x = 0, y = 0;                   // cursor, window pixels
  double prev_x = 0, prev_y = 0;         // the cursor at the previous frame
  std::array<bool, kMouseButtons> down{};      // held at the end of the frame
  std::array<bool, kMouseButtons> pressed{};   // went down during the frame
  std::array<bool, kMouseButtons> released{};  // went up during the frame
  bool shift = false, ctrl = false, alt = false;
  double wheel = 0;
  std::vector<KeyPress> keys;   // pressed this frame, in order
  std::u32string text;          // typed this frame
  bool replayed = false;        // from an input replay (the user's real mouse is ignored then)

  // Down now, or pressed and released within the frame (a click shorter than a frame counts as
  // held for this one frame, as ImGui's GLFW backend does).
  bool held(MouseButton b) const { return down[b] || pressed[b]; }
  bool key_pressed(int key) const {
    for (const KeyPress& k : keys)
      if (k.key == key) return true;
    return false;
  }
  bool moved() const { return x != prev_x || y != prev_y; }
};

// The user's events from a GLFW window: callbacks collect what happens between two polls
// (presses, releases, keys, wheel, text), poll() turns them into the frame's InputFrame. Attach
// before ImGui_ImplGlfw_InitForVulkan(window, true): ImGui's callbacks chain to these, so both
// see every event. Uses the window's user pointer.
class GlfwInput {
 public:
  void attach(GLFWwindow* window);
  // After glfwPollEvents: the events since the last poll and the state now.
  InputFrame poll();

 private:
  static void on_button(GLFWwindow* w, int button, int action, int mods);
  static void on_key(GLFWwindow* w, int key, int scancode, int action, int mods);
  static void on_scroll(GLFWwindow* w, double dx, double dy);
  static void on_char(GLFWwindow* w, unsigned int c);

  GLFWwindow* window_ = nullptr;
  InputFrame pending_;  // the presses, keys, wheel and text since the last poll
  double last_x_ = 0, last_y_ = 0;
};

// Gives ImGui a replayed frame (after ImGui_ImplGlfw_NewFrame, which set io from the real
// window, and before ImGui::NewFrame): the cursor, the buttons (a press shown as held for its
// frame), the wheel, the modifiers, the keys (down for the frame they are pressed in) and the
// typed text. Keys pressed in the previous replayed frame are released first.
void feed_imgui(const InputFrame& f);

// Widgets a replay can click by name (`click left widget "relax on release"`): call
// note_widget("relax on release") right after the ImGui item. find_widget gives its rectangle as
// last drawn (window pixels), and whether it was visible (not scrolled away or clipped).
struct WidgetRect {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool visible = false;
  int frame = -1;  // ImGui's frame count when it was noted
};
void note_widget(const char* name);
const WidgetRect* find_widget(const std::string& name);
// The next note_widget(name) of a widget out of view scrolls its window to it (ImGui's
// SetScrollHereY), as a user would before clicking it.
void scroll_to_widget(const std::string& name);

// "left", "right", "middle"; nullptr for another index.
const char* button_name(int button);
// A GLFW key by the name the replay format uses ("a".."z", "0".."9", "f1".."f12", "escape",
// "enter", "tab", "backspace", "delete", "space", "left", "right", "up", "down", "home", "end",
// "pageup", "pagedown", "insert", "minus", "equal"); -1 when unknown. key_name is the inverse
// (empty for a key the format cannot name).
int key_from_name(const std::string& name);
std::string key_name(int key);

}  // namespace mw::editor
