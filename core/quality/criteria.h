// Quality criteria: per criterion a warning and a failure threshold and the element types it
// applies to; per-part overrides; the built-in `crash` preset (HyperMesh's default 2D criteria
// for crash meshes, sources in docs/quality-metrics.md); JSON criteria files.
//
// A value violates a level when it is strictly worse than the threshold: above it for metrics
// where higher is worse (warpage 15.0 passes a 15 degree failure limit, 15.01 fails), below it
// otherwise. A missing threshold (NaN) means no such level.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/diagnostics.h"
#include "core/base/result.h"
#include "core/model/model.h"
#include "core/quality/metrics.h"
#include "core/quality/quality_flags.h"

namespace mw::quality {

// Element types a criterion applies to (bit set).
inline constexpr std::uint8_t kQuads = 1u << 0;
inline constexpr std::uint8_t kTrias = 1u << 1;
inline constexpr std::uint8_t kAllShells = kQuads | kTrias;

inline constexpr double kNoThreshold = std::numeric_limits<double>::quiet_NaN();

struct CriterionInfo {
  const char* key;               // criteria-file key, e.g. "min_angle_quad"
  Metric metric;                 // the metric it tests (kCount for kDegenerate: the shape bit)
  std::uint8_t default_elements;  // element types when the file does not say
  const char* label;             // short column title, e.g. "min angle (quad)"
};
const CriterionInfo& criterion_info(Criterion c);
std::optional<Criterion> find_criterion(std::string_view key);
// Whether a larger value of the criterion's metric is worse.
bool higher_is_worse(Criterion c);

struct Threshold {
  bool enabled = false;
  std::uint8_t elements = kAllShells;
  double warning = kNoThreshold;
  double failure = kNoThreshold;
  // warning / failure are factors of the target size (minimum edge length), not absolute values.
  bool relative_to_target = false;
};

// Share of triangles among the shells of a part (fractions, 0.10 = 10 %).
struct TriangleShareRule {
  bool enabled = true;
  double warning = 0.10;
  double failure = 0.15;
};

struct CriteriaSet {
  std::array<Threshold, kCriterionCount> thresholds{};
  TriangleShareRule triangle_share;
  double target_size = 5.0;  // model length unit (mm in crash decks)
  // Fallback for the time step: used for parts whose deck material is missing or incomplete.
  Material material;
  // Part overrides only: the criteria file's part entry names a "material". It then wins over
  // the deck's material for those parts (the user asked for it); see TimeStepMaterial.
  bool material_override = false;

  Threshold& operator[](Criterion c) { return thresholds[static_cast<int>(c)]; }
  const Threshold& operator[](Criterion c) const { return thresholds[static_cast<int>(c)]; }
};

// Criteria for the parts with these deck labels (replacing the defaults for them).
struct PartCriteria {
  std::vector<Label> part_labels;
  CriteriaSet set;
};

struct Criteria {
  std::string name;  // preset name or criteria file path
  CriteriaSet defaults;
  std::vector<PartCriteria> parts;  // a part listed twice takes the later entry
  TimeStepLength time_step_length = TimeStepLength::kLongestEdge;
  JacobianSampling jacobian_sampling = JacobianSampling::kCorners;
};

// Every criterion disabled except kDegenerate (a failure), thresholds unset, element types the
// criteria's defaults: where a criteria file without "base" starts.
CriteriaSet empty_criteria_set();

// The built-in presets: "crash" (HyperMesh crash defaults) and "crash-openradioss" (the same with
// OpenRadioss's guidance of at most 5 % triangles per part). Target size in the model length unit.
std::optional<Criteria> preset_criteria(std::string_view name, double target_size = 5.0);
Criteria crash_preset(double target_size = 5.0);

// Parses a criteria file's text (format in docs/quality-metrics.md, "Criteria files"). Errors name
// the file, line and column and the JSON path of the offending key ("criteria.warpage.failure").
Result<Criteria> parse_criteria(std::string_view json_text, const std::string& file_name);
// Reads and parses a criteria file.
Result<Criteria> load_criteria(const std::filesystem::path& path);
// The criteria as a criteria file (parse_criteria reads it back to the same criteria).
std::string criteria_to_json(const Criteria& criteria);

// Sets the target size of the defaults and of every part override (the --target-size option).
void set_target_size(Criteria& criteria, double target_size);

// Multiplies every length threshold by `factor` (> 0): the target size of the defaults and of
// every part override (the minimum edge length follows as its factor) and absolute minimum edge
// lengths. The presets state lengths in mm; a deck in metres takes factor 1 / mm_per_unit = 0.001
// (core/model/units.h). Angles, ratios and the time step are unit-free here and stay as they are.
void scale_lengths(Criteria& criteria, double factor);

// One criterion resolved for one part: absolute thresholds, applicability as flags.
struct ResolvedThreshold {
  bool enabled = false;
  bool quads = false, trias = false;
  bool higher_is_worse = true;
  Metric metric = Metric::kCount;
  double warning = kNoThreshold, failure = kNoThreshold;
};

// Where a part's time-step material came from. Precedence, first that applies:
// a part override naming a material (kCriteriaPart); the deck's own material for the part when
// it has E > 0, rho > 0, 0 <= nu < 0.5 (kDeck); the criteria set's material (kCriteria: the
// file's or preset's default, or a part override's inherited one).
enum class TimeStepMaterial : std::uint8_t { kDeck, kCriteriaPart, kCriteria };
const char* time_step_material_name(TimeStepMaterial m);  // "deck", "criteria part", "criteria"

struct ResolvedCriteria {
  std::array<ResolvedThreshold, kCriterionCount> thresholds{};
  TriangleShareRule triangle_share;
  double wave_speed = 0.0;  // from the material named by material_source, length unit / s
  TimeStepMaterial material_source = TimeStepMaterial::kCriteria;
  double target_size = 5.0;
};

// Resolves the criteria for every part index of `model` plus one trailing entry for shells whose
// part index is out of range (size parts.size() + 1). The wave speed follows TimeStepMaterial's
// precedence, with the deck material from Part::material_index into Model::materials. Part labels that name no part of the model
// are reported in `warnings` (may be null).
std::vector<ResolvedCriteria> resolve_criteria(const Criteria& criteria, const Model& model, Diagnostics* warnings);

}  // namespace mw::quality
