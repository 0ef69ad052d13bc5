// The editor's input layer: GLFW's events into InputFrames, replayed frames into ImGui, and the
// key names of the replay format. See input.h.
#include "editor/app/input.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <map>
#include <string>
#include <string_view>

namespace mw::editor {
namespace {

GlfwInput* input_of(GLFWwindow* w) { return static_cast<GlfwInput*>(glfwGetWindowUserPointer(w)); }

int mods_of(int glfw_mods) {
  return (glfw_mods & GLFW_MOD_SHIFT ? kModShift : 0) | (glfw_mods & GLFW_MOD_CONTROL ? kModCtrl : 0) |
         (glfw_mods & GLFW_MOD_ALT ? kModAlt : 0);
}

// The keys ImGui's 1.86 GLFW backend tracks in io.KeysDown (its key codes are GLFW's).
constexpr int kImguiKeys = 512;
// Keys a replayed frame put down, released at the next replayed frame.
std::vector<int> g_replayed_down;
// The noted widgets by name (bounded: names are the code's literals).
std::map<std::string, WidgetRect, std::less<>> g_widgets;
std::string g_scroll_to;

}  // namespace

void GlfwInput::attach(GLFWwindow* window) {
  window_ = window;
  glfwSetWindowUserPointer(window, this);
  glfwSetMouseButtonCallback(window, on_button);
  glfwSetKeyCallback(window, on_key);
  glfwSetScrollCallback(window, on_scroll);
  glfwSetCharCallback(window, on_char);
  glfwGetCursorPos(window, &last_x_, &last_y_);
}

void GlfwInput::on_button(GLFWwindow* w, int button, int action, int) {
  GlfwInput* in = input_of(w);
  if (!in || button < 0 || button >= kMouseButtons) return;
  if (action == GLFW_PRESS) in->pending_.pressed[std::size_t(button)] = true;
  if (action == GLFW_RELEASE) in->pending_.released[std::size_t(button)] = true;
}

void GlfwInput::on_key(GLFWwindow* w, int key, int, int action, int mods) {
  GlfwInput* in = input_of(w);
  // Auto-repeat is not a press: the editor's keys toggle once per press.
  if (!in || action != GLFW_PRESS || key == GLFW_KEY_UNKNOWN) return;
  if (in->pending_.keys.size() < 256) in->pending_.keys.push_back({key, mods_of(mods)});
}

void GlfwInput::on_scroll(GLFWwindow* w, double, double dy) {
  if (GlfwInput* in = input_of(w)) in->pending_.wheel += dy;
}

void GlfwInput::on_char(GLFWwindow* w, unsigned int c) {
  GlfwInput* in = input_of(w);
  if (in && in->pending_.text.size() < 256) in->pending_.text.push_back(char32_t(c));
}

InputFrame GlfwInput::poll() {
  InputFrame f = std::move(pending_);
  pending_ = {};
  f.prev_x = last_x_, f.prev_y = last_y_;
  glfwGetCursorPos(window_, &f.x, &f.y);
  last_x_ = f.x, last_y_ = f.y;
  for (int b = 0; b < kMouseButtons; ++b) f.down[std::size_t(b)] = glfwGetMouseButton(window_, b) == GLFW_PRESS;
  auto key = [&](int k) { return glfwGetKey(window_, k) == GLFW_PRESS; };
  f.shift = key(GLFW_KEY_LEFT_SHIFT) || key(GLFW_KEY_RIGHT_SHIFT);
  f.ctrl = key(GLFW_KEY_LEFT_CONTROL) || key(GLFW_KEY_RIGHT_CONTROL);
  f.alt = key(GLFW_KEY_LEFT_ALT) || key(GLFW_KEY_RIGHT_ALT);
  return f;
}

void feed_imgui(const InputFrame& f) {
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = ImVec2(float(f.x), float(f.y));
  for (int b = 0; b < kMouseButtons; ++b) io.MouseDown[b] = f.held(MouseButton(b));
  for (int b = kMouseButtons; b < int(IM_ARRAYSIZE(io.MouseDown)); ++b) io.MouseDown[b] = false;
  io.MouseWheel = float(f.wheel);
  io.MouseWheelH = 0;
  io.KeyCtrl = f.ctrl, io.KeyShift = f.shift, io.KeyAlt = f.alt, io.KeySuper = false;
  for (int k : g_replayed_down) io.KeysDown[k] = false;
  g_replayed_down.clear();
  for (const KeyPress& k : f.keys) {
    if (k.key < 0 || k.key >= kImguiKeys) continue;
    io.KeysDown[k.key] = true;
    g_replayed_down.push_back(k.key);
  }
  for (char32_t c : f.text) io.AddInputCharacter(unsigned(c));
}

void note_widget(const char* name) {
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  // Visible means wholly inside the window's clipping rectangle: a half-hidden button could
  // take the click on its hidden half.
  const ImVec2 c0 = ImGui::GetWindowDrawList()->GetClipRectMin(), c1 = ImGui::GetWindowDrawList()->GetClipRectMax();
  const bool visible = ImGui::IsItemVisible() && a.x >= c0.x && a.y >= c0.y && b.x <= c1.x && b.y <= c1.y;
  g_widgets[name] = {a.x, a.y, b.x, b.y, visible, ImGui::GetFrameCount()};
  if (!visible && g_scroll_to == name) {
    ImGui::SetScrollHereY(0.5f);
    g_scroll_to.clear();
  }
}

void scroll_to_widget(const std::string& name) { g_scroll_to = name; }

const WidgetRect* find_widget(const std::string& name) {
  const auto it = g_widgets.find(name);
  return it == g_widgets.end() ? nullptr : &it->second;
}

}  // namespace mw::editor
