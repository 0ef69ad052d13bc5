// The scalar fields that `meshwright render` and the editor colour a model by (issue #16: one
// module for both): what each value is, where it lives (per node or per shell), its unit, the
// default range, the colour map it is shown through and its legend title, all decided here so
// the picture and the window say the same thing.
//
// The values come from core data only (quality results, thickness, a reference model, the
// history); what they are shown with (colour map, FieldDisplay, Legend) is the engine's, which
// is why this lives beside the two callers in editor/common and not in core.
//
// Values are float, in the deck's own units (lengths in its length unit, angles in degrees);
// NaN marks a value that is not defined (a shell of a part without thickness): prepare_display
// turns those into the renderer's "undefined" grey and counts them for the legend.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/result.h"
#include "core/contact/penetration.h"
#include "core/edit/document.h"
#include "core/model/model.h"
#include "core/model/units.h"
#include "core/quality/evaluator.h"
#include "core/quality/metrics.h"
#include "engine/colormap.h"
#include "engine/legend.h"
#include "engine/renderer.h"

namespace mw::fields {

enum class FieldKind {
  kPart,          // part colours: no scalar field
  kQuality,       // per shell: 0 passed, 1 warning, 2 failed (the criteria's verdict)
  kMetric,        // per shell: one quality metric (FieldName::metric), in its own unit
  kThickness,     // per shell: mean corner thickness, else the part's; NaN when neither is known
  kDisplacement,  // per node: distance moved against a reference (deck by label, or a history state)
  kDistance,      // per node: distance to a reference surface (Embree closest point)
  kPartDistance,  // per node of some parts: signed distance to the surface of others (issue 17)
  kPenetration,   // per node: thickness-aware penetration depth; perforated regions marked
};

struct FieldName {
  FieldKind kind = FieldKind::kPart;
  quality::Metric metric = quality::Metric::kWarpage;  // kMetric only
};

// "part", "quality", "thickness", "displacement", "distance", "part-distance", "penetration" or a
// metric key ("warpage", ...).
std::optional<FieldName> parse_field_name(std::string_view name);
// The accepted names for an error message: "part, quality, thickness, distance, displacement or
// a metric (warpage, ...)".
std::string field_names_help();
// Whether the field compares with a reference model (displacement, distance).
bool needs_reference(FieldKind kind);
// Whether quality criteria are needed (quality, metrics).
bool needs_quality(FieldKind kind);
// Where the field's values live: per node (displacement, distance), per shell, or none (part).
engine::FieldLocation location_of(FieldKind kind);

// A field ready to be shown: its values and everything its legend and colour map say.
struct ScalarField {
  FieldKind kind = FieldKind::kPart;
  engine::FieldLocation location = engine::FieldLocation::kNone;  // kNone: part colours
  std::vector<float> values;     // one per node or per shell of the model; NaN = undefined
  std::string title;             // legend title with the unit, e.g. "thickness [mm, inferred]"
  std::string unit;              // the unit as shown in the title (" [mm]"); empty when none
  engine::ColorMap map = engine::ColorMap::kRainbow;
  bool map_fixed = false;        // the map is part of the meaning (quality's traffic colours)
  float lo = 0, hi = 1;          // the default range: the values' finite range, or the field's own
  float threshold = -std::numeric_limits<float>::infinity();  // below: not coloured
  bool low_is_worse = false;     // a far view (level of detail) shows the smallest values
  // Values of kPerforatedValue are drawn in the alerting pattern (FieldDisplay::alert_marked),
  // with this legend row and count (penetration: the perforated nodes).
  bool alert_marked = false;
  std::string alert_label = {};
  std::size_t alert_count = 0;
  // Discrete rows under the title (quality's three states with counts) instead of a bar.
  std::vector<engine::LegendEntry> classes;
  std::string undefined_label = "undefined";  // the legend row of NaN values
  std::size_t undefined = 0;                  // NaN values, counted by prepare_display
  std::vector<std::string> warnings;          // e.g. nodes without a label in the reference
  std::string summary;                        // one line on what was found (penetration), or empty
};

// The value a perforated node gets in the penetration field: drawn in the alerting pattern
// (at least MW_ALERT_MIN_VALUE, 1e29, whatever the range; so large that across a shell from a
// marked node nearly every pixel stays above that), and ignored by the default range
// (engine::finite_range skips values of 1e29 and more).
inline constexpr float kPerforatedValue = 1e38f;
// An undefined value of a node field after prepare_display (a shell field's is
// engine::kUndefinedFieldValue): small enough that interpolating it across a shell stays finite.
inline constexpr float kUndefinedNodeValue = -1e30f;

// A length field's unit as the legend shows it: " [mm]", " [mm, inferred]" when only inferred
// from the element sizes, " [model length]" when nothing says which. `power` e.g. "^2".
std::string length_label(const DeckUnits& units, const char* power = "");

// --- The fields. Each fills values, location, unit, title, map and the default range.
// The quality verdict of `q` (criteria named `criteria_name` in the title).
ScalarField quality_field(const quality::QualityEvaluator& q, const std::string& criteria_name);
// One metric of `q`'s evaluation, per shell, in the metric's unit.
ScalarField metric_field(const quality::QualityEvaluator& q, quality::Metric metric, const DeckUnits& units);
// Per shell: the mean of its four corner thicknesses where the deck gives them (Shells::thickness),
// else its part's (Part::thickness); NaN when neither is known ("no thickness").
ScalarField thickness_field(const Model& model, const DeckUnits& units);
// Per node: how far it is from the node with the same label in `reference` (0 and a warning for
// labels the reference lacks).
ScalarField displacement_field(const Model& model, const Model& reference, const DeckUnits& units);
// Per node: a displacement already measured (e.g. between two history states; `distance` may be
// shorter than the node count: the rest 0), over [0, largest] by default.
ScalarField displacement_field(std::size_t nodes, std::span<const double> distance, const DeckUnits& units);
// Per node: the exact distance to the shells of `reference` (relax::SurfaceDistance).
// kInternal when Embree cannot start.
Result<ScalarField> distance_field(const Model& model, const Model& reference, const DeckUnits& units);
// The same against the document's own shells at history state `state` (e.g. the history's
// base: the deck as opened), titled "distance to <state_name>". Errors of positions_at.
Result<ScalarField> distance_field(const edit::Document& doc, std::uint64_t state, const std::string& state_name,
                                   const DeckUnits& units);

// Per node of `from`'s shells: the signed distance to the surface of `to`'s shells (positive
// on the side the closest shell's normal points to; contact::part_distance), searched within
// the model's bounding-box diagonal; NaN elsewhere ("not measured"). Shown through the
// diverging coolwarm map over a range symmetric about 0 (the largest |distance|), so the
// sides read apart; set a tighter range for flanges (a few mm). `to_name` names the target in
// the title ("part 2"). Errors of part_distance (a part out of range, Embree).
Result<ScalarField> part_distance_field(const Model& model, std::span<const contact::PartIndex> from,
                                        std::span<const contact::PartIndex> to, const std::string& to_name,
                                        const DeckUnits& units);
// Per node: the penetration depth of `report` (contact::check_penetrations; 0 where none,
// which is drawn plain), perforated nodes as kPerforatedValue in the alerting pattern, nodes
// only of parts without thickness undefined ("no thickness, not checked"). Range 0 .. the
// deepest penetration; the summary line counts nodes, perforations and the deepest.
ScalarField penetration_field(const Model& model, const contact::PenetrationReport& report, const DeckUnits& units);
// The check and the field in one (errors of check_penetrations).
Result<ScalarField> penetration_field(const Model& model, const contact::PenetrationOptions& options,
                                      const DeckUnits& units);

// Parts named by a selection expression (core/select/selection.h): the parts with live shells
// every node of which the expression selects ("part 3", "part \"RAIL\"", "all"), ascending.
// Errors: the expression's (parse, unknown label), or kReference when it names no whole part.
Result<std::vector<contact::PartIndex>> parts_named(const Model& model, std::string_view expression);

// Everything a field can be computed from; pointers the field needs must be set (asserted).
struct FieldInputs {
  const Model* model = nullptr;
  const quality::QualityEvaluator* quality = nullptr;  // quality, metrics
  std::string criteria_name = {};                      // quality
  const Model* reference = nullptr;                    // displacement, distance
  DeckUnits units = {};
  std::vector<contact::PartIndex> from_parts = {}, to_parts = {};  // part-distance
  std::string to_name = {};                                        // part-distance: the target as the user named it
  contact::PenetrationOptions penetration = {};                    // penetration
};
// The field `name` of `in.model`; kPart gives a field with location kNone.
Result<ScalarField> compute_field(const FieldName& name, const FieldInputs& in);

// What the user changed about the display (render's --range, --paper-range, --threshold,
// --colormap; the editor's range and map choice).
struct DisplayChoice {
  std::optional<std::pair<float, float>> range = std::nullopt;  // instead of the default range
  bool paper_range = false;  // distance only: the paper's 0.05 .. 1, below 0.05 not coloured (section 4.2)
  std::optional<float> threshold = std::nullopt;
  std::optional<engine::ColorMap> map = std::nullopt;  // callers leave it out where map_fixed, or not (render: --colormap)
};
// Applies `choice` to `f`, then marks NaN values as the renderer's undefined value (below
// every threshold; engine::mark_undefined) and counts them in f.undefined. Call once, before
// Renderer::set_field.
void prepare_display(ScalarField& f, const DisplayChoice& choice = {});

// The renderer's display settings for `f` (location, range, threshold, low_is_worse).
engine::FieldDisplay field_display(const ScalarField& f);
// The legend of `f` (after prepare_display): a colour bar with ticks, or its classes; the
// undefined values' row with their count. The caller adds keys (parts, glyphs, edges).
engine::Legend field_legend(const ScalarField& f);

}  // namespace mw::fields
