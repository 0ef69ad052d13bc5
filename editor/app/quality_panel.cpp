// The quality panel's logic and its ImGui section. See quality_panel.h.
#include "editor/app/quality_panel.h"

#include <imgui.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "core/io/input_files.h"
#include "core/quality/report.h"

namespace mw::editor {

using quality::Criterion;
using quality::Metric;

Result<quality::Criteria> preset_for_deck(std::string_view name, double length_factor) {
  std::optional<quality::Criteria> p = quality::preset_criteria(name);
  if (!p)
    return make_error(ErrorCode::kInvalidArgument,
                      "unknown criteria preset '" + std::string(name) + "' (crash, crash-openradioss)");
  if (length_factor > 0 && length_factor != 1.0) quality::scale_lengths(*p, length_factor);
  return std::move(*p);
}

Result<quality::Criteria> criteria_from_file(const std::string& path) {
  // A regular file only: a FIFO would block the UI thread's read forever.
  Result<io::OpenedFile> f = io::open_regular_file(path);
  if (!f) return f.take_error();
  ::close(f->fd);
  return quality::load_criteria(path);
}

namespace {

// Criteria that test a flag or a count rather than a value the user would type.
bool takes_value(Criterion c) { return c != Criterion::kDegenerate && c != Criterion::kOrientation; }

double absolute(const quality::CriteriaSet& s, const quality::Threshold& t, double v) {
  return t.relative_to_target ? v * s.target_size : v;
}

}  // namespace

Status set_threshold(quality::Criteria& criteria, Criterion c, Level level, double value) {
  const char* key = quality::criterion_info(c).key;
  if (!takes_value(c)) return make_error(ErrorCode::kInvalidArgument, std::string("the criterion ") + key + " has no threshold to set");
  if (std::isinf(value))
    return make_error(ErrorCode::kInvalidArgument, std::string("threshold of ") + key + ": not a finite number");
  quality::Threshold& t = criteria.defaults[c];
  const double warning = level == Level::kWarning ? value : t.warning;
  const double failure = level == Level::kFailure ? value : t.failure;
  // As parse_criteria refuses it in a file: a warning level beyond the failure level.
  const bool higher = quality::higher_is_worse(c);
  if (std::isfinite(warning) && std::isfinite(failure) && (higher ? warning > failure : warning < failure)) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s: the warning threshold %g would be worse than the failure threshold %g (%s values are worse)",
                  key, warning, failure, higher ? "higher" : "lower");
    return make_error(ErrorCode::kInvalidArgument, buf);
  }
  t.warning = warning;
  t.failure = failure;
  t.enabled = true;
  return ok_status();
}

Status set_threshold_text(quality::Criteria& criteria, std::string_view text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos)
    return make_error(ErrorCode::kInvalidArgument, "threshold '" + std::string(text) + "': expected NAME=VALUE");
  std::string_view name = text.substr(0, eq);
  const std::string value(text.substr(eq + 1));
  Level level = Level::kFailure;
  if (name.ends_with(".warning")) level = Level::kWarning, name.remove_suffix(8);
  else if (name.ends_with(".failure")) name.remove_suffix(8);
  const std::optional<Criterion> c = quality::find_criterion(name);
  if (!c)
    return make_error(ErrorCode::kInvalidArgument,
                      "threshold '" + std::string(text) + "': no criterion named '" + std::string(name) +
                          "' (criteria-file keys such as warpage, aspect, min_angle_quad)");
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || end != value.c_str() + value.size())
    return make_error(ErrorCode::kInvalidArgument, "threshold '" + std::string(text) + "': '" + value + "' is not a number");
  return set_threshold(criteria, *c, level, v);
}

std::vector<Metric> judged_metrics(const quality::Criteria& criteria) {
  std::vector<Metric> out;
  for (int k = 0; k < quality::kCriterionCount; ++k) {
    const Criterion c = Criterion(k);
    const Metric m = quality::criterion_info(c).metric;
    if (!criteria.defaults[c].enabled || m == Metric::kCount || !takes_value(c)) continue;
    if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
  }
  return out;
}

MetricHistogram metric_histogram(const Model& model, const quality::QualityEvaluator& evaluator,
                                 const quality::Criteria& criteria, Metric metric, int bins) {
  MetricHistogram h;
  h.metric = metric;
  bins = std::max(bins, 1);
  // The element types the metric is judged on (warpage: quads only; its 0 on triangles would
  // pile up in the first bin); every type when no criterion tests it.
  std::uint8_t types = 0;
  for (int k = 0; k < quality::kCriterionCount; ++k) {
    const Criterion c = Criterion(k);
    const quality::Threshold& t = criteria.defaults[c];
    if (!t.enabled || quality::criterion_info(c).metric != metric) continue;
    types |= t.elements;
    for (const bool failure : {false, true}) {
      const double v = failure ? t.failure : t.warning;
      if (std::isfinite(v)) h.marks.push_back({absolute(criteria.defaults, t, v), failure, c});
    }
  }
  if (types == 0) types = quality::kAllShells;
  std::vector<float> values;
  const Shells& s = model.shells;
  const std::vector<float>& all = evaluator.metrics().values[static_cast<int>(metric)];
  values.reserve(s.size());
  for (std::size_t e = 0; e < s.size() && e < all.size(); ++e) {
    if (s.flags[e] & kShellDeleted) continue;
    if (!(types & (s.is_triangle(e) ? quality::kTrias : quality::kQuads))) continue;
    if (std::isfinite(all[e])) values.push_back(all[e]);
  }
  h.counts.assign(std::size_t(bins), 0.0f);
  h.shells = values.size();
  if (values.empty()) return h;
  const auto [lo_it, hi_it] = std::minmax_element(values.begin(), values.end());
  double lo = *lo_it;
  h.max_value = *hi_it;
  std::vector<float> sorted = values;
  const std::size_t q = std::min(sorted.size() - 1, std::size_t(double(sorted.size() - 1) * 0.995));
  std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(q), sorted.end());
  double hi = sorted[q];
  for (const MetricHistogram::Mark& mk : h.marks) lo = std::min(lo, mk.value), hi = std::max(hi, mk.value * 1.05);
  if (!(hi > lo)) hi = lo + 1.0;
  h.lo = lo, h.hi = hi;
  const double scale = bins / (hi - lo);
  for (float v : values) {
    const int b = std::clamp(int((double(v) - lo) * scale), 0, bins - 1);
    h.counts[std::size_t(b)] += 1.0f;
  }
  return h;
}

std::vector<ShellIndex> worst_shells(const Model& model, const quality::QualityEvaluator& evaluator, std::size_t count) {
  const quality::CheckReport r = quality::make_report(model, evaluator, "", {}, count);
  std::vector<ShellIndex> out;
  for (std::uint32_t e : r.worst) out.push_back(ShellIndex(e));
  return out;
}

std::string describe_shell(const Model& model, const quality::QualityEvaluator& evaluator, ShellIndex shell) {
  const std::uint32_t e = shell.value;
  if (e >= model.shells.size()) return "no such shell";
  const std::uint32_t part = model.shells.part[e];
  std::string out = "shell " + std::to_string(model.shells.label[e]) + " (part " +
                    std::to_string(part < model.parts.size() ? model.parts[part].label : 0) + ")";
  for (const bool failed : {true, false}) {
    const std::uint32_t mask = (failed ? evaluator.failed() : evaluator.warned())[e];
    if (mask == 0) continue;
    out += failed ? ": failed " : "; warned ";
    bool first = true;
    for (int k = 0; k < quality::kCriterionCount; ++k) {
      if (!(mask & quality::criterion_bit(Criterion(k)))) continue;
      out += (first ? "" : ", ") + std::string(quality::criterion_info(Criterion(k)).key);
      first = false;
    }
  }
  return out;
}

std::vector<std::array<double, 3>> shell_neighbourhood(const Model& model, const Topology& topology, ShellIndex shell) {
  std::vector<std::array<double, 3>> pts;
  const std::uint32_t e = shell.value;
  if (e >= model.shells.size()) return pts;
  std::vector<std::uint32_t> shells{e};
  for (int ring = 0; ring < 2; ++ring) {  // two rings: the shell among its surroundings
    const std::size_t end = shells.size();
    for (std::size_t k = 0; k < end; ++k) {
      for (std::uint32_t n : model.shells.nodes[shells[k]]) {
        if (n >= topology.node_shells.rows()) continue;
        for (std::uint32_t s : topology.node_shells.row(n)) shells.push_back(s);
      }
    }
    std::sort(shells.begin(), shells.end());
    shells.erase(std::unique(shells.begin(), shells.end()), shells.end());
  }
  for (std::uint32_t s : shells)
    for (std::uint32_t n : model.shells.nodes[s])
      if (n < model.nodes.size()) pts.push_back({model.nodes.x[n], model.nodes.y[n], model.nodes.z[n]});
  return pts;
}

void QualityPanel::refresh(const Model& model, const quality::QualityEvaluator& evaluator, const quality::Criteria& criteria) {
  Key key{&evaluator, evaluator.positions_version(), quality::criteria_to_json(criteria)};
  if (key == key_ && !histograms_.empty()) return;
  key_ = std::move(key);
  histograms_.clear();
  for (Metric m : judged_metrics(criteria)) histograms_.push_back(metric_histogram(model, evaluator, criteria, m));
  worst_ = worst_shells(model, evaluator, std::size_t(std::max(worst_count, 0)));
  worst_text_.clear();
  for (ShellIndex s : worst_) worst_text_.push_back(describe_shell(model, evaluator, s));
}

void QualityPanel::draw(const Model& model, const quality::QualityEvaluator& evaluator, const quality::Criteria& criteria,
                        double length_factor, bool glyphs) {
  if (std::exchange(scroll_into_view, false)) ImGui::SetScrollHereY(0.0f);
  if (!ImGui::CollapsingHeader("Quality", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ImGui::PushID("quality panel");
  refresh(model, evaluator, criteria);
  // Criteria: a preset or a file.
  ImGui::TextWrapped("criteria: %s", criteria.name.c_str());
  const char* presets[] = {"crash", "crash-openradioss"};
  for (int k = 0; k < 2; ++k) {
    if (k) ImGui::SameLine();
    if (ImGui::Button(presets[k])) {
      Result<quality::Criteria> c = preset_for_deck(presets[k], length_factor);
      if (c) requests_.push_back({.kind = QualityRequest::Kind::kCriteria, .criteria = std::move(*c)});
    }
    note_item(probe, presets[k]);
  }
  ImGui::SetNextItemWidth(200);
  ImGui::InputTextWithHint("##criteria file", "criteria file (JSON)", file_, sizeof file_);
  ImGui::SameLine();
  ImGui::BeginDisabled(file_[0] == 0);
  if (ImGui::Button("load")) {
    Result<quality::Criteria> c = criteria_from_file(file_);
    if (c) requests_.push_back({.kind = QualityRequest::Kind::kCriteria, .criteria = std::move(*c)}), message_.clear();
    else message_ = c.error().to_string();
  }
  note_item(probe, "load");
  ImGui::EndDisabled();
  if (!message_.empty()) ImGui::TextWrapped("%s", message_.c_str());
  bool g = glyphs;
  if (ImGui::Checkbox("glyphs of failed and warned shells", &g)) requests_.push_back({.kind = QualityRequest::Kind::kGlyphs, .criteria = {}, .on = g});
  note_item(probe, "glyphs");

  // Per criterion: the thresholds (editable; Enter re-evaluates) and the shells failing and warned.
  const quality::PartSummary& total = evaluator.total();
  ImGui::Text("%u shells failed, %u warned", unsigned(total.failed), unsigned(total.warned));
  if (ImGui::BeginTable("criteria", 5, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit | ImGuiTableFlags_BordersInnerV)) {
    ImGui::TableSetupColumn("criterion");
    ImGui::TableSetupColumn("warning");
    ImGui::TableSetupColumn("failure");
    ImGui::TableSetupColumn("fail");
    ImGui::TableSetupColumn("warn");
    ImGui::TableHeadersRow();
    for (int k = 0; k < quality::kCriterionCount; ++k) {
      const Criterion c = Criterion(k);
      const quality::Threshold& t = criteria.defaults[c];
      if (!t.enabled) continue;
      const char* key = quality::criterion_info(c).key;
      ImGui::PushID(k);
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(key);
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip("%s%s", quality::criterion_info(c).label, t.relative_to_target ? " (factor of the target size)" : "");
      for (const Level level : {Level::kWarning, Level::kFailure}) {
        ImGui::TableNextColumn();
        const double v = level == Level::kWarning ? t.warning : t.failure;
        if (!takes_value(c)) {
          ImGui::TextDisabled("-");
          continue;
        }
        // Text rather than InputDouble: an unset level shows empty (not "nan"), and emptying
        // the field unsets it. Enter applies (and re-evaluates), not every keystroke.
        char text[32] = {};
        if (std::isfinite(v)) std::snprintf(text, sizeof text, "%.4g", v);
        ImGui::SetNextItemWidth(48);
        const std::string id = std::string("##") + (level == Level::kWarning ? "w" : "f");
        if (ImGui::InputTextWithHint(id.c_str(), "-", text, sizeof text,
                                     ImGuiInputTextFlags_EnterReturnsTrue | ImGuiInputTextFlags_AutoSelectAll |
                                         ImGuiInputTextFlags_CharsScientific)) {
          char* end = nullptr;
          const double typed = text[0] == 0 ? quality::kNoThreshold : std::strtod(text, &end);
          quality::Criteria edited = criteria;
          Status st = text[0] != 0 && end != text + std::strlen(text)
                          ? make_error(ErrorCode::kInvalidArgument, std::string(key) + ": '" + text + "' is not a number")
                          : set_threshold(edited, c, level, typed);
          if (!st) message_ = st.error().to_string();
          else requests_.push_back({.kind = QualityRequest::Kind::kCriteria, .criteria = std::move(edited)}), message_.clear();
        }
        note_item(probe, (std::string(key) + (level == Level::kWarning ? ".warning" : ".failure")).c_str());
      }
      ImGui::TableNextColumn();
      ImGui::Text("%u", unsigned(total.criteria[std::size_t(k)].failures));
      ImGui::TableNextColumn();
      ImGui::Text("%u", unsigned(total.criteria[std::size_t(k)].warnings));
      ImGui::PopID();
    }
    ImGui::EndTable();
  }

  // A histogram per judged metric, thresholds marked (warning orange, failure red).
  if (ImGui::TreeNodeEx("histograms", ImGuiTreeNodeFlags_DefaultOpen)) {
    for (const MetricHistogram& h : histograms_) {
      const quality::MetricInfo& info = quality::metric_info(h.metric);
      char overlay[96];
      std::snprintf(overlay, sizeof overlay, "%s %.3g..%.3g%s", info.key, h.lo, h.hi, h.max_value > h.hi ? "+" : "");
      ImGui::PlotHistogram(("##" + std::string(info.key)).c_str(), h.counts.data(), int(h.counts.size()), 0, overlay, 0.0f,
                           FLT_MAX, ImVec2(ImGui::GetContentRegionAvail().x, 48));
      note_item(probe, info.key);
      const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
      ImDrawList* dl = ImGui::GetWindowDrawList();
      for (const MetricHistogram::Mark& m : h.marks) {
        const float x = a.x + float((m.value - h.lo) / (h.hi - h.lo)) * (b.x - a.x);
        dl->AddLine(ImVec2(x, a.y), ImVec2(x, b.y), m.failure ? IM_COL32(220, 30, 30, 255) : IM_COL32(240, 150, 20, 255), 2.0f);
      }
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip("%s over %zu shells (%s); lines: warning (orange) and failure (red) thresholds", info.key,
                          h.shells, info.unit);
    }
    ImGui::TreePop();
  }

  // The worst elements: a click flies there and picks the shell.
  ImGui::Text("worst elements (%zu)", worst_.size());
  ImGui::BeginChild("worst", ImVec2(0, std::min(160.0f, ImGui::GetTextLineHeightWithSpacing() * float(worst_.size() + 1))), true,
                    ImGuiWindowFlags_HorizontalScrollbar);
  for (std::size_t i = 0; i < worst_.size(); ++i) {
    ImGui::PushID(int(i));
    if (ImGui::Selectable(worst_text_[i].c_str()))
      requests_.push_back({.kind = QualityRequest::Kind::kFlyTo, .criteria = {}, .shell = worst_[i]});
    note_item(probe, ("worst " + std::to_string(i + 1)).c_str());
    ImGui::PopID();
  }
  ImGui::EndChild();
  ImGui::PopID();
}

}  // namespace mw::editor
