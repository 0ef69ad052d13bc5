// The quality panel (issue #16): the criteria (a preset or a criteria file, core/quality
// criteria JSON), their thresholds editable (a change re-evaluates), per criterion the shells
// failed and warned, a histogram per metric over the shells' values with the thresholds
// marked, the worst elements (a click flies the camera there and picks the shell), glyphs on
// and off.
//
// The panel only requests (QualityPanel::take_requests): new criteria (the editor gives them to
// the document, whose quality() re-evaluates), a shell to fly to, the glyphs. The functions
// below are its logic without ImGui, for tests: the edits of a criteria set, the histograms and
// the worst list as the panel shows them.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/base/index.h"
#include "core/base/result.h"
#include "core/model/model.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/topology/topology.h"
#include "editor/app/item_probe.h"

namespace mw::editor {

// "crash" or "crash-openradioss" with its lengths (stated in mm) multiplied by length_factor
// (1 / mm per deck unit, as the editor opens a deck). kInvalidArgument for another name.
Result<quality::Criteria> preset_for_deck(std::string_view name, double length_factor);
// A criteria file (format in docs/quality-metrics.md), read as `meshwright check --criteria`
// reads it: a regular file only, lengths as the file states them (the deck's unit).
Result<quality::Criteria> criteria_from_file(const std::string& path);

enum class Level : std::uint8_t { kWarning, kFailure };

// Sets the default set's threshold of `c` at `level` to `value` (the criterion's own unit; a
// criterion relative to the target size takes the factor) and enables the criterion. Part
// overrides keep their own. A NaN value (quality::kNoThreshold) unsets that level. kInvalidArgument
// for an infinite value, for a warning level worse
// than the failure level (as a criteria file's is refused), and for kDegenerate and
// kOrientation, which test a flag and take no value.
Status set_threshold(quality::Criteria& criteria, quality::Criterion c, Level level, double value);
// "warpage=12", "warpage.warning=8", "min_edge_length.failure=0.5" (criterion keys of the
// criteria files; without a level the failure threshold): set_threshold. Errors name the part
// that is wrong.
Status set_threshold_text(quality::Criteria& criteria, std::string_view name_equals_value);

// The histogram of one metric over the live shells whose value is finite.
struct MetricHistogram {
  quality::Metric metric = quality::Metric::kWarpage;
  std::vector<float> counts;  // per bin
  double lo = 0, hi = 1;      // the bins' range; values beyond it count in the first / last bin
  std::size_t shells = 0;     // values counted
  double max_value = 0;       // the largest value (may lie beyond hi: outliers are clipped)
  // Thresholds of the default set's enabled criteria on this metric (absolute values).
  struct Mark {
    double value = 0;
    bool failure = false;
    quality::Criterion criterion = quality::Criterion::kWarpage;
  };
  std::vector<Mark> marks;
};
// `bins` >= 1. The range: from the smallest value to the 99.5th percentile, widened to show
// every threshold (a few huge aspect ratios would leave one full bin and many empty ones).
MetricHistogram metric_histogram(const Model& model, const quality::QualityEvaluator& evaluator,
                                 const quality::Criteria& criteria, quality::Metric metric, int bins = 40);
// The metrics the default set's enabled criteria test, in criterion order, each once.
std::vector<quality::Metric> judged_metrics(const quality::Criteria& criteria);

// The worst `count` shells as `meshwright check` lists them (quality::make_report).
std::vector<ShellIndex> worst_shells(const Model& model, const quality::QualityEvaluator& evaluator, std::size_t count);
// "shell 123 (part 4): failed warpage, skew; warned aspect" for the list and the pick text.
std::string describe_shell(const Model& model, const quality::QualityEvaluator& evaluator, ShellIndex shell);
// Where to fly for a shell: the positions of the nodes of the shells within two rings of it
// (sharing a node with it, or with those), so the camera frames the shell among its neighbours.
std::vector<std::array<double, 3>> shell_neighbourhood(const Model& model, const Topology& topology, ShellIndex shell);

struct QualityRequest {
  enum class Kind : std::uint8_t { kCriteria, kFlyTo, kGlyphs } kind = Kind::kCriteria;
  quality::Criteria criteria;  // kCriteria: the new criteria for the document
  ShellIndex shell{};          // kFlyTo
  bool on = true;              // kGlyphs
};

class QualityPanel {
 public:
  ItemProbe* probe = nullptr;
  int worst_count = 20;
  bool scroll_into_view = false;  // the next draw scrolls the side panel to this section (show-panel:quality)

  // The panel's section for the document's model and its evaluation under `criteria` (the
  // document's), `length_factor` for presets (see preset_for_deck), `glyphs` as drawn.
  void draw(const Model& model, const quality::QualityEvaluator& evaluator, const quality::Criteria& criteria,
            double length_factor, bool glyphs);
  std::vector<QualityRequest> take_requests() { return std::exchange(requests_, {}); }
  const std::string& message() const { return message_; }  // the last error (a file that did not load)

 private:
  // The histograms and the worst list are recomputed when the evaluation changed.
  struct Key {
    const quality::QualityEvaluator* evaluator = nullptr;
    std::uint64_t positions = 0;
    std::string criteria;  // as JSON
    bool operator==(const Key&) const = default;
  };
  void refresh(const Model& model, const quality::QualityEvaluator& evaluator, const quality::Criteria& criteria);

  std::vector<QualityRequest> requests_;
  std::string message_;
  char file_[1024] = {};
  Key key_;
  std::vector<MetricHistogram> histograms_;
  std::vector<ShellIndex> worst_;
  std::vector<std::string> worst_text_;
};

}  // namespace mw::editor
