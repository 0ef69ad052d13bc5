#include "core/model/units.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/model/model.h"

namespace mw {

double mm_per_unit(LengthUnit u) {
  switch (u) {
    case LengthUnit::kMillimetre: return 1.0;
    case LengthUnit::kCentimetre: return 10.0;
    case LengthUnit::kMetre: return 1000.0;
    case LengthUnit::kInch: return 25.4;
    case LengthUnit::kFoot: return 304.8;
  }
  return 1.0;
}

const char* unit_name(LengthUnit u) {
  switch (u) {
    case LengthUnit::kMillimetre: return "mm";
    case LengthUnit::kCentimetre: return "cm";
    case LengthUnit::kMetre: return "m";
    case LengthUnit::kInch: return "in";
    case LengthUnit::kFoot: return "ft";
  }
  return "mm";
}

const char* unit_source_name(UnitSource s) {
  switch (s) {
    case UnitSource::kNone: return "default";
    case UnitSource::kStated: return "stated";
    case UnitSource::kInferred: return "inferred";
    case UnitSource::kUser: return "user";
  }
  return "default";
}

std::optional<LengthUnit> parse_length_unit(std::string_view text) {
  std::string t;
  for (char c : text)
    if (!std::isspace(static_cast<unsigned char>(c))) t += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (t == "mm" || t == "millimeter" || t == "millimetre") return LengthUnit::kMillimetre;
  if (t == "cm" || t == "centimeter" || t == "centimetre") return LengthUnit::kCentimetre;
  if (t == "m" || t == "meter" || t == "metre") return LengthUnit::kMetre;
  if (t == "in" || t == "inch") return LengthUnit::kInch;
  if (t == "ft" || t == "foot" || t == "feet") return LengthUnit::kFoot;
  return std::nullopt;
}

double median_shell_edge(const Model& model, std::size_t max_shells) {
  const Shells& shells = model.shells;
  const Nodes& nodes = model.nodes;
  const std::size_t n = shells.size();
  if (n == 0 || max_shells == 0) return 0.0;
  // An even stride over the deck order: parts are usually contiguous, so every part is sampled.
  const std::size_t stride = std::max<std::size_t>(1, n / max_shells);
  std::vector<double> lengths;
  lengths.reserve(4 * std::min(n, max_shells + 1));
  for (std::size_t s = 0; s < n; s += stride) {
    if (shells.flags[s] & kShellDeleted) continue;
    const auto& q = shells.nodes[s];
    const int corners = shells.is_triangle(s) ? 3 : 4;
    for (int k = 0; k < corners; ++k) {
      const std::uint32_t a = q[k], b = q[(k + 1) % corners];
      if (a >= nodes.size() || b >= nodes.size()) continue;
      const double dx = nodes.x[a] - nodes.x[b], dy = nodes.y[a] - nodes.y[b], dz = nodes.z[a] - nodes.z[b];
      const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
      if (std::isfinite(len) && len > 0.0) lengths.push_back(len);
    }
  }
  if (lengths.empty()) return 0.0;
  auto mid = lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2);
  std::nth_element(lengths.begin(), mid, lengths.end());
  return *mid;
}

DeckUnits infer_length_unit(const Model& model) {
  const double edge = median_shell_edge(model);
  if (!(edge > 0.0)) return DeckUnits{};
  constexpr LengthUnit kOrder[] = {LengthUnit::kMillimetre, LengthUnit::kMetre, LengthUnit::kInch,
                                   LengthUnit::kCentimetre};
  LengthUnit chosen = LengthUnit::kMillimetre;
  bool in_band = false;
  double nearest = HUGE_VAL;
  for (LengthUnit u : kOrder) {
    const double mm = edge * mm_per_unit(u);
    if (mm >= kMinPlausibleEdgeMm && mm <= kMaxPlausibleEdgeMm) {
      chosen = u;
      in_band = true;
      break;
    }
    // Log distance to the band: how many decades too fine or too coarse.
    const double off = mm < kMinPlausibleEdgeMm ? std::log10(kMinPlausibleEdgeMm / mm) : std::log10(mm / kMaxPlausibleEdgeMm);
    if (off < nearest) {
      nearest = off;
      chosen = u;
    }
  }
  char where[96];
  std::snprintf(where, sizeof where, "median shell edge %.4g%s", edge, in_band ? "" : ", outside every unit's usual range");
  return DeckUnits{chosen, UnitSource::kInferred, where};
}

DeckUnits resolve_length_unit(const Model& model, std::optional<LengthUnit> user) {
  if (user) return DeckUnits{*user, UnitSource::kUser, "--unit"};
  if (model.units.source == UnitSource::kStated) return model.units;
  return infer_length_unit(model);
}

}  // namespace mw
