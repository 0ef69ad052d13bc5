// Dear ImGui without a renderer or a window, for panel tests (the null backend of ImGui's
// examples, as a fixture): a context with a display size and a built font atlas; frames are
// NewFrame, the panel's drawing, Render, and nothing is drawn anywhere. Input is simulated
// through ImGuiIO (ImGui 1.86 as Debian ships it: io.MousePos / io.MouseDown, no event queue),
// so a click is what a user's click is: hover on one frame, press on the next, release on the
// third (a button reports its click on the release).
//
//   mw::test::ImGuiNull ui;                      // one per test; destroys the context after
//   ui.frame([&] { panel.draw(...); });          // one frame
//   ui.settle(draw);                             // a few: tables size their columns
//   ui.click(probe.find("start")->centre(), [&] { panel.draw(...); });
//
// ImGui hovers only within the display (window rectangles are clipped to it): make it as tall as
// the panel's window when its lower widgets are clicked. Link PkgConfig::IMGUI (libimgui-dev: pkg-config imgui); no backend sources are needed.
// Panels note their widgets' rectangles in an editor::ItemProbe (editor/app/item_probe.h).
#pragma once

#include <imgui.h>

#include <functional>

namespace mw::test {

class ImGuiNull {
 public:
  explicit ImGuiNull(float width = 1400, float height = 820) {
    IMGUI_CHECKVERSION();
    previous_ = ImGui::GetCurrentContext();
    context_ = ImGui::CreateContext();
    ImGui::SetCurrentContext(context_);  // CreateContext makes it current only when none is
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;  // no imgui.ini written by tests
    io.LogFilename = nullptr;
    io.DisplaySize = ImVec2(width, height);
    io.DeltaTime = 1.0f / 60.0f;
    unsigned char* pixels = nullptr;
    int w = 0, h = 0;
    io.Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);  // builds the atlas; no texture is uploaded
  }
  // Several may live at once (each frame makes its own current); the one current before comes back.
  ~ImGuiNull() {
    ImGui::DestroyContext(context_);
    ImGui::SetCurrentContext(previous_);
  }
  ImGuiNull(const ImGuiNull&) = delete;
  ImGuiNull& operator=(const ImGuiNull&) = delete;

  // One frame: NewFrame, draw(), Render.
  void frame(const std::function<void()>& draw) {
    ImGui::SetCurrentContext(context_);
    ImGui::NewFrame();
    draw();
    ImGui::Render();
  }
  // Tables and auto-sized widgets take their widths from the frames before: a few frames before
  // reading an item's rectangle (ItemProbe), so the click lands where the widget stays.
  void settle(const std::function<void()>& draw, int frames = 3) {
    for (int k = 0; k < frames; ++k) frame(draw);
  }
  // A frame with the mouse at `at` and the left button as given.
  void frame_with_mouse(ImVec2 at, bool left_down, const std::function<void()>& draw) {
    ImGui::SetCurrentContext(context_);
    ImGuiIO& io = ImGui::GetIO();
    io.MousePos = at;
    io.MouseDown[0] = left_down;
    frame(draw);
  }
  // A left click at `at` over three frames (hover, press, release), then one frame without it
  // (the mouse moved off, as after a real click), so what the click requested is seen once.
  void click(ImVec2 at, const std::function<void()>& draw) {
    frame_with_mouse(at, false, draw);
    frame_with_mouse(at, true, draw);
    frame_with_mouse(at, false, draw);
    frame_with_mouse(ImVec2(-1000, -1000), false, draw);
  }
  // Text typed into the focused field (after a click on it) and Enter pressed. A field that
  // selects all on activation is replaced by the text; "" leaves it as it is (press Backspace).
  void type(const char* text, const std::function<void()>& draw) {
    ImGui::SetCurrentContext(context_);
    ImGui::GetIO().AddInputCharactersUTF8(text);
    frame(draw);
    press(ImGuiKey_Enter, draw);
  }
  // One of ImGui's named keys (ImGuiKey_Enter, ImGuiKey_Backspace, ImGuiKey_Escape, ...) pressed
  // for a frame and released on the next. ImGui 1.86 reads them through io.KeyMap into
  // io.KeysDown; an unmapped key gets a slot of its own (kFirstKeySlot + key).
  void press(ImGuiKey_ key, const std::function<void()>& draw) {
    ImGui::SetCurrentContext(context_);
    ImGuiIO& io = ImGui::GetIO();
    if (io.KeyMap[key] < 0) io.KeyMap[key] = kFirstKeySlot + int(key);
    io.KeysDown[io.KeyMap[key]] = true;
    frame(draw);
    io.KeysDown[io.KeyMap[key]] = false;
    frame(draw);
  }

 private:
  static constexpr int kFirstKeySlot = 400;  // io.KeysDown has 512 slots; the editor's GLFW keys lie below 350
  ImGuiContext* context_ = nullptr;
  ImGuiContext* previous_ = nullptr;
};

}  // namespace mw::test
