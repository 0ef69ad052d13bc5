// The deck's length unit: where the deck states it (LS-DYNA *CONTROL_UNITS, Radioss /BEGIN), where
// it does not (Nastran, Abaqus, LS-DYNA without *CONTROL_UNITS) inferred from the shell edge
// lengths, or given by the user (--unit). Meshwright never rescales coordinates; the unit only
// scales the length thresholds of the quality criteria (target size, minimum edge length), which
// the presets state in millimetres.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace mw {

enum class LengthUnit : std::uint8_t { kMillimetre, kCentimetre, kMetre, kInch, kFoot };
enum class UnitSource : std::uint8_t {
  kNone,      // not known yet (no shells to infer from): treated as mm, the crash default
  kStated,    // the deck says so
  kInferred,  // from the median shell edge length (infer_length_unit)
  kUser,      // --unit
};

struct DeckUnits {
  LengthUnit length = LengthUnit::kMillimetre;
  UnitSource source = UnitSource::kNone;
  // Where it came from, for messages: "*CONTROL_UNITS (car.k:12)", "median shell edge 0.0124".
  std::string where;
};

// Millimetres in one unit (25.4 for the inch).
double mm_per_unit(LengthUnit u);
// "mm", "cm", "m", "in", "ft".
const char* unit_name(LengthUnit u);
// "stated", "inferred", "user", "default".
const char* unit_source_name(UnitSource s);
// A unit as decks and users spell it, case-insensitive: mm, cm, m, in, inch, ft, foot,
// millimeter/millimetre, centimeter, meter/metre; nullopt otherwise.
std::optional<LengthUnit> parse_length_unit(std::string_view text);

class Model;

// The median length of the shells' corner edges (deck length unit), from at most `max_shells`
// shells taken evenly over the deck (deleted shells skipped); 0 when the model has no shell.
// A 1e6-shell model costs well under a millisecond with the default sample.
double median_shell_edge(const Model& model, std::size_t max_shells = 1u << 13);

// The unit a deck that does not state one is most likely in, from its median shell edge length
// L. Structural shell meshes (car bodies, dummies, aircraft and ship panels) are meshed at
// element sizes between about kMinPlausibleEdgeMm and kMaxPlausibleEdgeMm: the first unit in the
// order mm, m, in, cm for which L lands in that band wins (mm first: the crash default; m before
// in and cm: SI decks are far more common than imperial and CGS ones; in and cm, a factor 2.54
// apart, cannot be told apart by size, so cm is only chosen when stated). When no unit lands in
// the band, the nearest one on a log scale (mm for very coarse meshes, m for very fine ones).
// Returns source kInferred, or kNone with mm when the model has no shell.
inline constexpr double kMinPlausibleEdgeMm = 2.0;
inline constexpr double kMaxPlausibleEdgeMm = 500.0;
DeckUnits infer_length_unit(const Model& model);

// The unit to use: `user` when given (source kUser), else the deck's stated unit, else the
// inferred one.
DeckUnits resolve_length_unit(const Model& model, std::optional<LengthUnit> user);

}  // namespace mw
