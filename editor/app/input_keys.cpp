// The key names of the input-replay format (input.h), apart from input.cpp so that the replay's
// parser and its headless tests need GLFW's key codes only, not GLFW or ImGui.
#include "editor/app/input.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <string>
#include <string_view>

namespace mw::editor {
namespace {

struct NamedKey {
  std::string_view name;
  int key;
};
constexpr NamedKey kNamedKeys[] = {
    {"escape", GLFW_KEY_ESCAPE}, {"enter", GLFW_KEY_ENTER},       {"tab", GLFW_KEY_TAB},
    {"backspace", GLFW_KEY_BACKSPACE}, {"delete", GLFW_KEY_DELETE}, {"space", GLFW_KEY_SPACE},
    {"left", GLFW_KEY_LEFT},     {"right", GLFW_KEY_RIGHT},       {"up", GLFW_KEY_UP},
    {"down", GLFW_KEY_DOWN},     {"home", GLFW_KEY_HOME},         {"end", GLFW_KEY_END},
    {"pageup", GLFW_KEY_PAGE_UP}, {"pagedown", GLFW_KEY_PAGE_DOWN}, {"insert", GLFW_KEY_INSERT},
    {"minus", GLFW_KEY_MINUS},   {"equal", GLFW_KEY_EQUAL},
};

}  // namespace

const char* button_name(int button) {
  switch (button) {
    case kLeft: return "left";
    case kRight: return "right";
    case kMiddle: return "middle";
    default: return nullptr;
  }
}

int key_from_name(const std::string& name) {
  if (name.size() == 1 && name[0] >= 'a' && name[0] <= 'z') return GLFW_KEY_A + (name[0] - 'a');
  if (name.size() == 1 && name[0] >= '0' && name[0] <= '9') return GLFW_KEY_0 + (name[0] - '0');
  if (name.size() >= 2 && name.size() <= 3 && name[0] == 'f' && name.find_first_not_of("0123456789", 1) == std::string::npos) {
    const int n = std::stoi(name.substr(1));
    if (n >= 1 && n <= 12) return GLFW_KEY_F1 + (n - 1);
  }
  for (const NamedKey& k : kNamedKeys)
    if (k.name == name) return k.key;
  return -1;
}

std::string key_name(int key) {
  if (key >= GLFW_KEY_A && key <= GLFW_KEY_Z) return std::string(1, char('a' + (key - GLFW_KEY_A)));
  if (key >= GLFW_KEY_0 && key <= GLFW_KEY_9) return std::string(1, char('0' + (key - GLFW_KEY_0)));
  if (key >= GLFW_KEY_F1 && key <= GLFW_KEY_F12) return "f" + std::to_string(key - GLFW_KEY_F1 + 1);
  for (const NamedKey& k : kNamedKeys)
    if (k.key == key) return std::string(k.name);
  return {};
}

}  // namespace mw::editor
