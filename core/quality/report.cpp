// Text, JSON and CSV quality reports.
#include "core/quality/report.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "core/base/json_text.h"
#include "core/quality/midside_metric.h"

namespace mw::quality {
namespace {

bool selected(std::span<const std::uint32_t> parts, std::uint32_t bucket) {
  return parts.empty() || std::find(parts.begin(), parts.end(), bucket) != parts.end();
}

std::uint32_t bucket_of(const Model& model, std::uint32_t shell) {
  const std::uint32_t p = model.shells.part.empty() ? kNoIndex : model.shells.part[shell];
  return p < model.parts.size() ? p : static_cast<std::uint32_t>(model.parts.size());
}

// A stored (float) metric as the double with the float's shortest decimal form, so JSON shows
// 15.3 rather than 15.300000190734863.
double stored_number(double v) {
  if (!std::isfinite(v)) return v;
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, static_cast<float>(v));
  double d = v;
  std::from_chars(buf, res.ptr, d);
  return d;
}

std::string format_value(double v, Metric m) {
  if (std::isnan(v)) return "-";
  char buf[64];
  if (m == Metric::kTimeStep) std::snprintf(buf, sizeof buf, "%.3e", v);
  else if (std::fabs(v) >= 1e6) std::snprintf(buf, sizeof buf, "%.3g", v);
  else std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string part_name(const Model& model, std::uint32_t bucket) {
  if (bucket >= model.parts.size()) return "(no part)";
  const Part& p = model.parts[bucket];
  std::string s = "part " + std::to_string(p.label);
  if (!p.title.empty()) s += " \"" + p.title + "\"";
  return s;
}

Label shell_label(const Model& model, std::uint32_t shell) {
  return shell < model.shells.label.size() ? model.shells.label[shell] : kNoLabel;
}

// Largest relative excess of a failed shell over its failure thresholds (ranking only).
double excess(const Model& model, const QualityEvaluator& ev, std::uint32_t e) {
  const ResolvedCriteria& r = ev.resolved()[bucket_of(model, e)];
  double worst = 0.0;
  for (int k = 0; k < kCriterionCount; ++k) {
    if (!(ev.failed()[e] & (1u << k))) continue;
    const ResolvedThreshold& t = r.thresholds[k];
    if (t.metric == Metric::kCount) return 1e300;  // degenerate comes first
    const double v = ev.metrics().value(t.metric, e);
    const double scale = std::max(std::fabs(t.failure), 1e-30);
    worst = std::max(worst, std::min(1e300, std::fabs(v - t.failure) / scale));
  }
  return worst;
}

void criteria_rows(std::ostream& out, const PartSummary& s, const Model& model, const QualityEvaluator& ev,
                   std::span<const ResolvedCriteria> resolved, bool only_violated, const char* indent) {
  char line[256];
  for (int k = 0; k < kCriterionCount; ++k) {
    const Criterion c = static_cast<Criterion>(k);
    bool enabled = false;
    for (const ResolvedCriteria& r : resolved) enabled = enabled || r.thresholds[k].enabled;
    if (!enabled) continue;
    if (c == Criterion::kMidsideOffset && !has_midside_nodes(model)) continue;  // first-order decks: nothing to judge
    const CriterionSummary& cs = s.criteria[k];
    if (only_violated && cs.failures == 0 && cs.warnings == 0) continue;
    const CriterionInfo& info = criterion_info(c);
    std::string worst = "-", label = "-";
    if (cs.worst_shell != kNoIndex) {
      worst = format_value(cs.worst, info.metric);
      const char* unit = metric_info(info.metric).unit;
      if (std::string(unit) == "deg") worst += " deg";
      label = std::to_string(shell_label(model, cs.worst_shell));
    }
    const bool unchecked = (c == Criterion::kTriangleCluster || c == Criterion::kOrientation) && !ev.topology_checked();
    std::snprintf(line, sizeof line, "%s%-24s %9u %9u  %-14s %s%s\n", indent, info.label, cs.failures, cs.warnings, worst.c_str(),
                  label.c_str(), unchecked ? "  (not checked: no topology)" : "");
    out << line;
  }
}

}  // namespace

CheckReport make_report(const Model& model, const QualityEvaluator& ev, const std::string& criteria_name,
                        std::span<const std::uint32_t> part_indices, std::size_t worst_count) {
  CheckReport r;
  r.criteria_name = criteria_name;
  r.topology_checked = ev.topology_checked();
  r.target_size = ev.resolved().empty() ? 0.0 : ev.resolved().back().target_size;
  const auto parts = ev.parts();
  PartSummary& t = r.total;
  for (std::uint32_t b = 0; b < parts.size(); ++b) {
    if (!selected(part_indices, b)) continue;
    const PartSummary& p = parts[b];
    if (p.shells == 0 && b + 1 == parts.size()) continue;  // no shells without a part
    r.parts.push_back(p);
    accumulate(t, p);
    r.failed = r.failed || p.failed > 0 || p.share_status == ElementStatus::kFailure;
  }
  t.triangle_share = t.shells ? static_cast<double>(t.trias) / t.shells : 0.0;

  std::vector<std::uint32_t> candidates;
  for (std::uint32_t e = 0; e < model.shells.size(); ++e)
    if (ev.status()[e] != ElementStatus::kOk && selected(part_indices, bucket_of(model, e))) candidates.push_back(e);
  std::vector<double> ex(model.shells.size(), 0.0);
  for (std::uint32_t e : candidates) ex[e] = excess(model, ev, e);
  auto key_less = [&](std::uint32_t a, std::uint32_t b) {
    const auto sa = ev.status()[a], sb = ev.status()[b];
    if (sa != sb) return sa > sb;
    const int fa = std::popcount(ev.failed()[a]), fb = std::popcount(ev.failed()[b]);
    if (fa != fb) return fa > fb;
    const int wa = std::popcount(ev.warned()[a]), wb = std::popcount(ev.warned()[b]);
    if (wa != wb) return wa > wb;
    if (ex[a] != ex[b]) return ex[a] > ex[b];
    return a < b;
  };
  const std::size_t n = std::min(worst_count, candidates.size());
  std::partial_sort(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(n), candidates.end(), key_less);
  candidates.resize(n);
  r.worst = std::move(candidates);
  return r;
}

namespace {

// Parts of the report per time-step material source (TimeStepMaterial order).
std::array<std::uint32_t, 3> material_source_counts(const Model& model, const QualityEvaluator& ev, const CheckReport& r) {
  std::array<std::uint32_t, 3> n{};
  for (const PartSummary& p : r.parts) {
    const std::uint32_t bucket = p.part == kNoIndex ? static_cast<std::uint32_t>(model.parts.size()) : p.part;
    ++n[static_cast<std::size_t>(ev.resolved()[bucket].material_source)];
  }
  return n;
}

// "deck *MAT_ELASTIC 7, c = 5.06e+06" or "criteria, c = ...": where a part's time step came from.
std::string material_text(const Model& model, const ResolvedCriteria& rc, std::uint32_t bucket) {
  std::string s = time_step_material_name(rc.material_source);
  if (rc.material_source == TimeStepMaterial::kDeck) {
    const std::uint32_t m = model.parts[bucket].material_index;
    s += " " + model.materials.keyword[m];
    if (model.materials.label[m] != kNoLabel) s += " " + std::to_string(model.materials.label[m]);
    if (!model.materials.name[m].empty()) s += " \"" + model.materials.name[m] + "\"";
  }
  char c[64];
  std::snprintf(c, sizeof c, ", wave speed %.6g", rc.wave_speed);
  return s + c;
}

}  // namespace

void write_report_text(std::ostream& out, const Model& model, const QualityEvaluator& ev, const CheckReport& r) {
  char line[256];
  std::snprintf(line, sizeof line, "criteria: %s (target size %g)\n", r.criteria_name.c_str(), r.target_size);
  out << line;
  std::snprintf(line, sizeof line, "shells %u (quads %u, trias %u, %.1f %% trias): %u failed, %u warned\n", r.total.shells,
                r.total.quads, r.total.trias, 100.0 * r.total.triangle_share, r.total.failed, r.total.warned);
  out << line;
  if (!r.topology_checked) out << "triangle clusters and orientation not checked: the topology is not built\n";
  {
    const std::array<std::uint32_t, 3> n = material_source_counts(model, ev, r);
    std::snprintf(line, sizeof line,
                  "time-step material: %u parts from the deck, %u from the criteria (%u by a part override)\n", n[0],
                  n[1] + n[2], n[1]);
    out << line;
  }
  std::snprintf(line, sizeof line, "\n%-24s %9s %9s  %-14s %s\n", "criterion", "failures", "warnings", "worst", "element");
  out << line;
  criteria_rows(out, r.total, model, ev, ev.resolved(), false, "");

  out << "\nper part:\n";
  for (const PartSummary& p : r.parts) {
    const std::uint32_t bucket = p.part == kNoIndex ? static_cast<std::uint32_t>(model.parts.size()) : p.part;
    const TriangleShareRule& rule = ev.resolved()[bucket].triangle_share;
    const char* share = p.share_status == ElementStatus::kFailure ? " FAILS triangle share"
                        : p.share_status == ElementStatus::kWarning ? " warns triangle share" : "";
    std::snprintf(line, sizeof line, "%s: %u shells (%u trias, %.1f %%%s%s), %u failed, %u warned\n",
                  part_name(model, bucket).c_str(), p.shells, p.trias, 100.0 * p.triangle_share, share,
                  rule.enabled ? "" : ", share not checked", p.failed, p.warned);
    out << line;
    out << "  time-step material: " << material_text(model, ev.resolved()[bucket], bucket) << "\n";
    criteria_rows(out, p, model, ev, std::span<const ResolvedCriteria>(&ev.resolved()[bucket], 1), true, "  ");
  }

  if (!r.worst.empty()) {
    out << "\nworst " << r.worst.size() << " elements:\n";
    for (std::uint32_t e : r.worst) {
      const std::uint32_t bucket = bucket_of(model, e);
      const ResolvedCriteria& rc = ev.resolved()[bucket];
      std::string what;
      for (int pass = 0; pass < 2; ++pass) {
        const std::uint32_t mask = pass == 0 ? ev.failed()[e] : ev.warned()[e];
        for (int k = 0; k < kCriterionCount; ++k) {
          if (!(mask & (1u << k))) continue;
          const ResolvedThreshold& t = rc.thresholds[k];
          const CriterionInfo& info = criterion_info(static_cast<Criterion>(k));
          what += what.empty() ? "" : ", ";
          what += info.key;
          if (t.metric != Metric::kCount) {
            const double limit = pass == 0 ? t.failure : t.warning;
            what += " " + format_value(ev.metrics().value(t.metric, e), t.metric) + (t.higher_is_worse ? " > " : " < ") +
                    format_value(limit, t.metric);
          }
          if (pass == 1) what += " (warning)";
        }
      }
      std::snprintf(line, sizeof line, "  %-10lld %-8s %-4s %-8s ", static_cast<long long>(shell_label(model, e)),
                    bucket < model.parts.size() ? std::to_string(model.parts[bucket].label).c_str() : "-",
                    model.shells.is_triangle(e) ? "tria" : "quad",
                    ev.status()[e] == ElementStatus::kFailure ? "failure" : "warning");
      out << line << what << "\n";
    }
  }
}

std::string report_json(const Model& model, const QualityEvaluator& ev, const CheckReport& r) {
  using Json = nlohmann::ordered_json;
  // The mid-side offset appears only where there are mid-side nodes: a first-order deck's report
  // stays as it was.
  const bool second_order = has_midside_nodes(model);
  auto summary = [&](const PartSummary& p) {
    Json j;
    j["shells"] = p.shells;
    j["quads"] = p.quads;
    j["trias"] = p.trias;
    j["triangle_share"] = p.triangle_share;
    j["triangle_share_status"] = p.share_status == ElementStatus::kFailure ? "failure"
                                 : p.share_status == ElementStatus::kWarning ? "warning" : "ok";
    j["failed"] = p.failed;
    j["warned"] = p.warned;
    Json crit = Json::object();
    for (int k = 0; k < kCriterionCount; ++k) {
      if (k == static_cast<int>(Criterion::kMidsideOffset) && !second_order) continue;
      const CriterionSummary& c = p.criteria[k];
      Json cj;
      cj["failures"] = c.failures;
      cj["warnings"] = c.warnings;
      if (c.worst_shell != kNoIndex) {
        cj["worst"] = stored_number(c.worst);
        cj["worst_element"] = shell_label(model, c.worst_shell);
      } else {
        cj["worst"] = nullptr;
        cj["worst_element"] = nullptr;
      }
      crit[criterion_info(static_cast<Criterion>(k)).key] = cj;
    }
    j["criteria"] = crit;
    return j;
  };
  Json j;
  j["criteria"] = r.criteria_name;
  j["target_size"] = r.target_size;
  j["topology_checked"] = r.topology_checked;
  j["failed"] = r.failed;
  j["total"] = summary(r.total);
  {
    const std::array<std::uint32_t, 3> n = material_source_counts(model, ev, r);
    j["time_step_material"] = {{"deck", n[0]}, {"criteria_part", n[1]}, {"criteria", n[2]}};
  }
  Json parts = Json::array();
  for (const PartSummary& p : r.parts) {
    Json pj;
    if (p.part == kNoIndex) {
      pj["label"] = nullptr;
    } else {
      pj["label"] = model.parts[p.part].label;
      pj["title"] = model.parts[p.part].title;
    }
    const Json sj = summary(p);
    for (auto it = sj.begin(); it != sj.end(); ++it) pj[it.key()] = it.value();
    {
      const std::uint32_t bucket = p.part == kNoIndex ? static_cast<std::uint32_t>(model.parts.size()) : p.part;
      const ResolvedCriteria& rc = ev.resolved()[bucket];
      Json mj;
      mj["source"] = time_step_material_name(rc.material_source);
      mj["wave_speed"] = rc.wave_speed;
      if (rc.material_source == TimeStepMaterial::kDeck) {
        const std::uint32_t m = model.parts[bucket].material_index;
        mj["keyword"] = model.materials.keyword[m];
        mj["label"] = model.materials.label[m] != kNoLabel ? Json(model.materials.label[m]) : Json(nullptr);
        mj["name"] = model.materials.name[m];
        mj["density"] = model.materials.density[m];
        mj["youngs_modulus"] = model.materials.youngs_modulus[m];
        mj["poisson_ratio"] = model.materials.poisson_ratio[m];
      }
      pj["time_step_material"] = mj;
    }
    parts.push_back(pj);
  }
  j["parts"] = parts;
  Json worst = Json::array();
  for (std::uint32_t e : r.worst) {
    Json w;
    w["label"] = shell_label(model, e);
    const std::uint32_t b = bucket_of(model, e);
    w["part"] = b < model.parts.size() ? Json(model.parts[b].label) : Json(nullptr);
    w["type"] = model.shells.is_triangle(e) ? "tria" : "quad";
    w["status"] = ev.status()[e] == ElementStatus::kFailure ? "failure" : "warning";
    Json failed = Json::array(), warned = Json::array();
    for (int k = 0; k < kCriterionCount; ++k) {
      if (ev.failed()[e] & (1u << k)) failed.push_back(criterion_info(static_cast<Criterion>(k)).key);
      if (ev.warned()[e] & (1u << k)) warned.push_back(criterion_info(static_cast<Criterion>(k)).key);
    }
    w["failed"] = failed;
    w["warned"] = warned;
    Json values;
    for (int m = 0; m < kMetricCount; ++m) {
      if (m == static_cast<int>(Metric::kMidsideOffset) && !has_midside_nodes(model, e)) continue;
      values[metric_info(static_cast<Metric>(m)).key] = stored_number(ev.metrics().values[m][e]);
    }
    w["metrics"] = values;
    worst.push_back(w);
  }
  j["worst"] = worst;
  return json_text(j) + "\n";
}

void write_metrics_csv(std::ostream& out, const Model& model, const QualityEvaluator& ev,
                       std::span<const std::uint32_t> part_indices) {
  // The mid-side offset column only for decks with mid-side nodes (empty for first-order shells).
  const bool second_order = has_midside_nodes(model);
  auto listed = [&](int m) { return second_order || m != static_cast<int>(Metric::kMidsideOffset); };
  out << "label,type,part,status,failed,warned";
  for (int m = 0; m < kMetricCount; ++m)
    if (listed(m)) out << ',' << metric_info(static_cast<Metric>(m)).key;
  out << ",warp_diagonal,degenerate\n";
  std::string row;
  char num[32];
  auto append_number = [&](double v) {
    const auto res = std::to_chars(num, num + sizeof num, v, std::chars_format::general, 17);
    row.append(num, res.ptr);
  };
  auto append_mask = [&](std::uint32_t mask) {
    bool first = true;
    for (int k = 0; k < kCriterionCount; ++k) {
      if (!(mask & (1u << k))) continue;
      if (!first) row += '|';
      row += criterion_info(static_cast<Criterion>(k)).key;
      first = false;
    }
  };
  // The CSV is for checks against other tools: the geometric metrics at full (double) precision,
  // recomputed by the same kernel with the evaluator's options (the evaluator stores floats).
  MetricArrays exact;
  exact.resize(model.shells.size());
  compute_metrics(shell_geometry(model), ev.metric_options(), exact.spans());
  for (std::uint32_t e = 0; e < model.shells.size(); ++e) {
    const std::uint32_t b = bucket_of(model, e);
    if (!selected(part_indices, b)) continue;
    if (!model.shells.flags.empty() && (model.shells.flags[e] & kShellDeleted)) continue;
    row.clear();
    row += std::to_string(shell_label(model, e));
    row += model.shells.is_triangle(e) ? ",tria," : ",quad,";
    if (b < model.parts.size()) row += std::to_string(model.parts[b].label);
    const ElementStatus s = ev.status()[e];
    row += s == ElementStatus::kFailure ? ",failure," : s == ElementStatus::kWarning ? ",warning," : ",ok,";
    append_mask(ev.failed()[e]);
    row += ',';
    append_mask(ev.warned()[e]);
    for (int m = 0; m < kMetricCount; ++m) {
      if (!listed(m)) continue;
      row += ',';
      if (m == static_cast<int>(Metric::kMidsideOffset)) {
        if (has_midside_nodes(model, e)) append_number(midside_offset(model, e));  // full precision, as the kernel's
        continue;
      }
      append_number(m < kGeometricMetricCount ? exact.values[m][e] : static_cast<double>(ev.metrics().values[m][e]));
    }
    const std::uint8_t shape = ev.metrics().shape[e];
    row += model.shells.is_triangle(e) ? "," : ((shape & kShapeWarpDiagonal13) ? ",n2-n4" : ",n1-n3");
    row += (shape & kShapeDegenerate) ? ",1\n" : ",0\n";
    out << row;
  }
}

}  // namespace mw::quality
