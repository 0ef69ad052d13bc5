#include "core/model/rigid.h"

#include <cctype>

namespace mw {

namespace {

bool starts_with_nocase(const std::string& s, const char* prefix) {
  for (std::size_t i = 0; prefix[i]; ++i)
    if (i >= s.size() || std::toupper(static_cast<unsigned char>(s[i])) != prefix[i]) return false;
  return true;
}

}  // namespace

std::string rigid_reason(const Model& model, std::uint32_t part) {
  if (part >= model.parts.size()) return {};
  const std::uint32_t m = model.parts[part].material_index;
  if (m == kNoIndex || m >= model.materials.size()) return {};
  const std::string& kw = model.materials.keyword[m];
  // LS-DYNA: *MAT_RIGID, *MAT_020 (and their _TITLE variants); *MAT_RIGID_DISCRETE too.
  if (starts_with_nocase(kw, "*MAT_RIGID") || starts_with_nocase(kw, "*MAT_020")) {
    const Label label = model.materials.label[m];
    return kw + (label != kNoLabel ? " (material " + std::to_string(label) + ")" : std::string());
  }
  return {};
}

std::vector<std::uint8_t> rigid_parts(const Model& model) {
  std::vector<std::uint8_t> mask(model.parts.size(), 0);
  for (std::uint32_t p = 0; p < model.parts.size(); ++p) mask[p] = !rigid_reason(model, p).empty();
  return mask;
}

std::vector<std::uint8_t> rigid_nodes(const Model& model, const std::vector<std::uint8_t>& rigid_part_mask) {
  std::vector<std::uint8_t> nodes(model.nodes.size(), 0);
  for (std::size_t s = 0; s < model.shells.size(); ++s) {
    if (model.shells.flags[s] & kShellDeleted) continue;
    const std::uint32_t p = model.shells.part[s];
    if (p >= rigid_part_mask.size() || !rigid_part_mask[p]) continue;
    for (std::uint32_t n : model.shells.nodes[s])
      if (n < nodes.size()) nodes[n] = 1;
    if (s < model.shells.midside.size())
      for (std::uint32_t n : model.shells.midside[s])
        if (n < nodes.size()) nodes[n] = 1;
  }
  return nodes;
}

}  // namespace mw
