#include "core/model/rigid.h"

#include <cctype>

namespace mw {

namespace {

bool starts_with_nocase(const std::string& s, const char* prefix) {
  for (std::size_t i = 0; prefix[i]; ++i)
    if (i >= s.size() || std::toupper(static_cast<unsigned char>(s[i])) != prefix[i]) return false;
  return true;
}

bool equals_nocase(const std::string& s, const char* word) {
  std::size_t i = 0;
  for (; word[i]; ++i)
    if (i >= s.size() || std::toupper(static_cast<unsigned char>(s[i])) != word[i]) return false;
  return i == s.size();
}

std::string material_reason(const Model& model, std::uint32_t part) {
  const std::uint32_t m = model.parts[part].material_index;
  if (m == kNoIndex || m >= model.materials.size()) return {};
  const std::string& kw = model.materials.keyword[m];
  // LS-DYNA: *MAT_RIGID, *MAT_020 (and their _TITLE variants); *MAT_RIGID_DISCRETE too.
  // Radioss: /MAT/RIGID and its law number /MAT/LAW13 (not /MAT/LAW130).
  if (starts_with_nocase(kw, "*MAT_RIGID") || starts_with_nocase(kw, "*MAT_020") || equals_nocase(kw, "/MAT/RIGID") ||
      equals_nocase(kw, "/MAT/LAW13")) {
    const Label label = model.materials.label[m];
    return kw + (label != kNoLabel ? " (material " + std::to_string(label) + ")" : std::string());
  }
  return {};
}

// Per part: the rigid body holding every node of the part's shells, or kNoIndex (also for a
// part without shells: nothing of it would be relaxed).
std::vector<std::uint32_t> body_of_parts(const Model& model, const std::vector<std::uint32_t>& node_body) {
  constexpr std::uint32_t kNoShellYet = kNoIndex - 1;
  std::vector<std::uint32_t> body(model.parts.size(), kNoShellYet);
  for (std::size_t s = 0; s < model.shells.size(); ++s) {
    if (model.shells.flags[s] & kShellDeleted) continue;
    const std::uint32_t p = model.shells.part[s];
    if (p >= body.size() || body[p] == kNoIndex) continue;
    for (std::uint32_t n : model.shells.nodes[s]) {
      const std::uint32_t b = n < node_body.size() ? node_body[n] : kNoIndex;
      if (body[p] == kNoShellYet) body[p] = b;
      if (b != body[p]) body[p] = kNoIndex;
    }
  }
  for (std::uint32_t& b : body)
    if (b == kNoShellYet) b = kNoIndex;
  return body;
}

}  // namespace

std::vector<std::uint32_t> rigid_body_of_nodes(const Model& model) {
  std::vector<std::uint32_t> body(model.nodes.size(), kNoIndex);
  const RigidBodies& rb = model.rigid_bodies;
  for (std::uint32_t b = 0; b < rb.size(); ++b)
    for (std::uint32_t k = rb.node_begin[b]; k < rb.node_begin[b + 1]; ++k)
      if (rb.nodes[k] < body.size() && body[rb.nodes[k]] == kNoIndex) body[rb.nodes[k]] = b;
  return body;
}

std::string rigid_reason(const Model& model, std::uint32_t part) {
  if (part >= model.parts.size()) return {};
  if (std::string r = material_reason(model, part); !r.empty()) return r;
  if (model.rigid_bodies.size() == 0) return {};
  const std::uint32_t b = body_of_parts(model, rigid_body_of_nodes(model))[part];
  return b == kNoIndex ? std::string() : "in rigid body " + model.rigid_bodies.name[b];
}

std::vector<std::string> rigid_reasons(const Model& model) {
  std::vector<std::string> reasons(model.parts.size());
  for (std::uint32_t p = 0; p < model.parts.size(); ++p) reasons[p] = material_reason(model, p);
  if (model.rigid_bodies.size() == 0) return reasons;
  const std::vector<std::uint32_t> body = body_of_parts(model, rigid_body_of_nodes(model));
  for (std::uint32_t p = 0; p < model.parts.size(); ++p)
    if (reasons[p].empty() && body[p] != kNoIndex) reasons[p] = "in rigid body " + model.rigid_bodies.name[body[p]];
  return reasons;
}

std::vector<std::uint8_t> rigid_parts(const Model& model) {
  std::vector<std::uint8_t> mask(model.parts.size(), 0);
  for (std::uint32_t p = 0; p < model.parts.size(); ++p) mask[p] = !material_reason(model, p).empty();
  if (model.rigid_bodies.size() > 0) {
    const std::vector<std::uint32_t> body = body_of_parts(model, rigid_body_of_nodes(model));
    for (std::uint32_t p = 0; p < model.parts.size(); ++p) mask[p] = mask[p] || body[p] != kNoIndex;
  }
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
  // Every node of a rigid body, also those of parts it covers only in part (a deformable
  // flange tied to a rigid segment): the solver moves them with the body.
  for (std::uint32_t n : model.rigid_bodies.nodes)
    if (n < nodes.size()) nodes[n] = 1;
  return nodes;
}

std::vector<std::uint8_t> nodes_outside_rigid(const Model& model, std::size_t* locked_count) {
  std::vector<std::uint8_t> movable = rigid_nodes(model, rigid_parts(model));
  std::size_t locked = 0;
  for (std::uint8_t& m : movable) {
    locked += m;
    m = !m;
  }
  if (locked_count) *locked_count = locked;
  return movable;
}

}  // namespace mw
