// Criteria files (JSON): parsing with errors that say where (file:line:column, JSON path) and
// what is wrong, and writing criteria back as a file. nlohmann-json parses the text; its
// exceptions are caught here and never leave this file.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "core/base/json_locator.h"
#include "core/base/json_text.h"
#include "core/io/deck.h"
#include "core/quality/criteria.h"

namespace mw::quality {
namespace {

using Json = nlohmann::json;

// Levels of a criteria file whose keys and elements errors can point at (deeper than any
// criteria file goes).
constexpr int kLocatedDepth = 64;

class Parser {
 public:
  Parser(std::string_view text, std::string file) : text_(text), file_(std::move(file)), locator_(text, kLocatedDepth) {}

  // "file:line:column: path: message" with the JSON path of the value at fault (none for the
  // top-level value, located at its first character). No keyword: it printed as a second
  // "criteria: " before paths that mostly start with "criteria." themselves.
  Error error(const std::string& path, const std::string& message, std::vector<std::string> details = {}) const {
    int line = 0, column = 0;
    const std::size_t at = path.empty() ? std::min(text_.find_first_not_of(" \t\r\n"), text_.size()) : locator_.offset(path);
    if (at != std::string_view::npos) {
      const io::LineColumn lc = io::line_column_at(text_, at);
      line = lc.line;
      column = lc.column;
    }
    Error e = make_error(ErrorCode::kParse, path.empty() ? message : path + ": " + message, file_, line, column);
    e.details = std::move(details);
    return e;
  }

  std::optional<Error> check_keys(const Json& obj, const std::string& path, std::initializer_list<const char*> allowed) const {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      bool known = it.key() == "comment";
      for (const char* a : allowed) known = known || it.key() == a;
      if (!known) {
        std::string valid;
        for (const char* a : allowed) valid += std::string(valid.empty() ? "" : ", ") + a;
        return error(join(path, it.key()), "unknown key '" + it.key() + "'", {"valid keys here: " + valid});
      }
    }
    return std::nullopt;
  }

  static std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

  std::optional<Error> number(const Json& obj, const std::string& path, const char* key, double& out, bool allow_null) const {
    if (!obj.contains(key)) return std::nullopt;
    const Json& v = obj[key];
    if (allow_null && v.is_null()) {
      out = kNoThreshold;
      return std::nullopt;
    }
    if (!v.is_number()) return error(join(path, key), std::string("expected a number") + (allow_null ? " or null" : ""));
    out = v.get<double>();
    if (!std::isfinite(out)) return error(join(path, key), "expected a finite number");
    return std::nullopt;
  }

  std::optional<Error> threshold(const Json& obj, const std::string& path, Criterion c, Threshold& t) const {
    if (!obj.is_object()) return error(path, "expected an object with \"warning\", \"failure\", \"elements\", \"enabled\"");
    const bool relative_allowed = c == Criterion::kMinEdgeLength;
    if (c == Criterion::kDegenerate) {
      if (auto e = check_keys(obj, path, {"enabled"})) return e;
    } else if (relative_allowed) {
      if (auto e = check_keys(obj, path, {"enabled", "elements", "warning", "failure", "warning_factor", "failure_factor"})) return e;
    } else {
      if (auto e = check_keys(obj, path, {"enabled", "elements", "warning", "failure"})) return e;
    }
    t.enabled = true;
    if (obj.contains("enabled")) {
      if (!obj["enabled"].is_boolean()) return error(join(path, "enabled"), "expected true or false");
      t.enabled = obj["enabled"].get<bool>();
    }
    if (obj.contains("elements")) {
      const Json& v = obj["elements"];
      std::uint8_t mask = 0;
      auto add = [&](const Json& item, const std::string& at) -> std::optional<Error> {
        const std::string s = item.is_string() ? item.get<std::string>() : std::string();
        if (s == "quad") mask |= kQuads;
        else if (s == "tria") mask |= kTrias;
        else if (s == "all") mask |= kAllShells;
        else return error(at, "expected \"quad\", \"tria\" or \"all\"");
        return std::nullopt;
      };
      if (v.is_array()) {
        for (std::size_t i = 0; i < v.size(); ++i)
          if (auto e = add(v[i], join(path, "elements") + "[" + std::to_string(i) + "]")) return e;
      } else if (auto e = add(v, join(path, "elements"))) {
        return e;
      }
      if (mask == 0) return error(join(path, "elements"), "names no element type");
      t.elements = mask;
    }
    const bool has_abs = obj.contains("warning") || obj.contains("failure");
    const bool has_rel = obj.contains("warning_factor") || obj.contains("failure_factor");
    if (has_abs && has_rel) return error(path, "give either warning/failure or warning_factor/failure_factor, not both");
    if (has_rel) {
      if (!t.relative_to_target) t.warning = t.failure = kNoThreshold;
      t.relative_to_target = true;
      if (auto e = number(obj, path, "warning_factor", t.warning, true)) return e;
      if (auto e = number(obj, path, "failure_factor", t.failure, true)) return e;
    } else if (has_abs) {
      if (t.relative_to_target) t.warning = t.failure = kNoThreshold;
      t.relative_to_target = false;
      if (auto e = number(obj, path, "warning", t.warning, true)) return e;
      if (auto e = number(obj, path, "failure", t.failure, true)) return e;
    }
    if (!std::isnan(t.warning) && !std::isnan(t.failure)) {
      const bool higher = higher_is_worse(c);
      if (higher ? t.warning > t.failure : t.warning < t.failure) {
        std::ostringstream m;
        m << "the warning threshold " << t.warning << " is worse than the failure threshold " << t.failure << " ("
          << (higher ? "higher" : "lower") << " values are worse for " << criterion_info(c).key << ")";
        return error(path, m.str());
      }
    }
    return std::nullopt;
  }

  std::optional<Error> criteria_set(const Json& obj, const std::string& path, CriteriaSet& s, bool part) const {
    if (part) {
      if (auto e = check_keys(obj, path, {"labels", "target_size", "material", "criteria", "triangle_share"})) return e;
    }
    if (auto e = number(obj, path, "target_size", s.target_size, false)) return e;
    if (!(s.target_size > 0.0)) return error(join(path, "target_size"), "must be positive");
    if (part) s.material_override = obj.contains("material");
    if (obj.contains("material")) {
      const std::string mp = join(path, "material");
      const Json& m = obj["material"];
      if (!m.is_object()) return error(mp, "expected an object");
      if (auto e = check_keys(m, mp, {"youngs_modulus", "density", "poisson_ratio"})) return e;
      if (auto e = number(m, mp, "youngs_modulus", s.material.youngs_modulus, false)) return e;
      if (auto e = number(m, mp, "density", s.material.density, false)) return e;
      if (auto e = number(m, mp, "poisson_ratio", s.material.poisson_ratio, false)) return e;
      if (!(s.material.youngs_modulus > 0)) return error(join(mp, "youngs_modulus"), "must be positive");
      if (!(s.material.density > 0)) return error(join(mp, "density"), "must be positive");
      if (!(s.material.poisson_ratio >= 0 && s.material.poisson_ratio < 0.5))
        return error(join(mp, "poisson_ratio"), "must lie in [0, 0.5)");
    }
    if (obj.contains("triangle_share")) {
      const std::string tp = join(path, "triangle_share");
      const Json& t = obj["triangle_share"];
      if (!t.is_object()) return error(tp, "expected an object");
      if (auto e = check_keys(t, tp, {"enabled", "warning", "failure"})) return e;
      s.triangle_share.enabled = true;
      if (t.contains("enabled")) {
        if (!t["enabled"].is_boolean()) return error(join(tp, "enabled"), "expected true or false");
        s.triangle_share.enabled = t["enabled"].get<bool>();
      }
      if (auto e = number(t, tp, "warning", s.triangle_share.warning, true)) return e;
      if (auto e = number(t, tp, "failure", s.triangle_share.failure, true)) return e;
      for (double v : {s.triangle_share.warning, s.triangle_share.failure})
        if (!std::isnan(v) && !(v >= 0 && v <= 1)) return error(tp, "shares are fractions between 0 and 1 (0.10 = 10 %)");
    }
    if (obj.contains("criteria")) {
      const std::string cp = join(path, "criteria");
      const Json& c = obj["criteria"];
      if (!c.is_object()) return error(cp, "expected an object of criteria");
      for (auto it = c.begin(); it != c.end(); ++it) {
        const auto crit = find_criterion(it.key());
        if (!crit) {
          std::string valid;
          for (int k = 0; k < kCriterionCount; ++k)
            valid += std::string(k ? ", " : "") + criterion_info(static_cast<Criterion>(k)).key;
          return error(join(cp, it.key()), "unknown criterion '" + it.key() + "'", {"valid criteria: " + valid});
        }
        if (auto e = threshold(it.value(), join(cp, it.key()), *crit, s[*crit])) return e;
      }
    }
    return std::nullopt;
  }

  Result<Criteria> parse() const {
    Json root;
    try {
      root = Json::parse(text_.begin(), text_.end());
    } catch (const Json::parse_error& e) {
      // nlohmann's byte is 1-based and points at the character that stopped it.
      const std::size_t at = e.byte > 0 ? e.byte - 1 : 0;
      const io::LineColumn lc = io::line_column_at(text_, std::min<std::size_t>(at, text_.size()));
      std::string what = e.what();
      const std::size_t colon = what.rfind(": ");
      if (colon != std::string::npos) what = what.substr(colon + 2);
      return make_error(ErrorCode::kParse, "not valid JSON: " + what, file_, lc.line, lc.column);
    }
    if (!root.is_object()) return error("", "expected a JSON object at the top level of the criteria file");
    if (auto e = check_keys(root, "", {"base", "name", "target_size", "material", "criteria", "triangle_share", "parts",
                                       "time_step_length", "jacobian_at"}))
      return *e;
    Criteria c;
    c.name = file_;
    c.defaults = empty_criteria_set();
    if (root.contains("base")) {
      const Json& b = root["base"];
      const auto preset = b.is_string() ? preset_criteria(b.get<std::string>()) : std::nullopt;
      if (!preset) return error("base", "unknown preset (crash, crash-openradioss)");
      c.defaults = preset->defaults;
    }
    if (root.contains("name")) {
      if (!root["name"].is_string()) return error("name", "expected a string");
      c.name = root["name"].get<std::string>();
    }
    if (root.contains("time_step_length")) {
      const Json& v = root["time_step_length"];
      const std::string s = v.is_string() ? v.get<std::string>() : "";
      if (s == "longest_edge") c.time_step_length = TimeStepLength::kLongestEdge;
      else if (s == "longest_diagonal") c.time_step_length = TimeStepLength::kLongestDiagonal;
      else return error("time_step_length", "expected \"longest_edge\" (LS-DYNA ISDO=0) or \"longest_diagonal\" (ISDO=1)");
    }
    if (root.contains("jacobian_at")) {
      const Json& v = root["jacobian_at"];
      const std::string s = v.is_string() ? v.get<std::string>() : "";
      if (s == "corners") c.jacobian_sampling = JacobianSampling::kCorners;
      else if (s == "gauss_points") c.jacobian_sampling = JacobianSampling::kGaussPoints;
      else return error("jacobian_at", "expected \"corners\" or \"gauss_points\"");
    }
    if (auto e = criteria_set(root, "", c.defaults, false)) return *e;
    if (root.contains("parts")) {
      const Json& parts = root["parts"];
      if (!parts.is_array()) return error("parts", "expected an array of part overrides");
      for (std::size_t i = 0; i < parts.size(); ++i) {
        const std::string pp = "parts[" + std::to_string(i) + "]";
        const Json& p = parts[i];
        if (!p.is_object()) return error(pp, "expected an object with \"labels\" and overrides");
        PartCriteria pc;
        pc.set = c.defaults;
        if (!p.contains("labels") || !p["labels"].is_array() || p["labels"].empty())
          return error(p.contains("labels") ? pp + ".labels" : pp, "expected \"labels\": a non-empty array of part labels");
        for (std::size_t k = 0; k < p["labels"].size(); ++k) {
          const Json& l = p["labels"][k];
          if (!l.is_number_integer()) return error(pp + ".labels[" + std::to_string(k) + "]", "expected an integer part label");
          pc.part_labels.push_back(l.get<Label>());
        }
        if (auto e = criteria_set(p, pp, pc.set, true)) return *e;
        c.parts.push_back(std::move(pc));
      }
    }
    return c;
  }

 private:
  std::string_view text_;
  std::string file_;
  JsonLocator locator_;
};

nlohmann::ordered_json number_or_null(double v) { return std::isnan(v) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(v); }

// `defaults`: null for the top-level set; for a part override, the file's defaults. A part names a
// material only when it chose one (material_override) or its material differs from the defaults
// (which then reads back as an override).
nlohmann::ordered_json set_to_json(const CriteriaSet& s, const CriteriaSet* defaults) {
  nlohmann::ordered_json j;
  j["target_size"] = s.target_size;
  const Material& dm = defaults ? defaults->material : s.material;
  const bool own_material = s.material.youngs_modulus != dm.youngs_modulus || s.material.density != dm.density ||
                            s.material.poisson_ratio != dm.poisson_ratio;
  if (!defaults || s.material_override || own_material)
    j["material"] = {{"youngs_modulus", s.material.youngs_modulus},
                     {"density", s.material.density},
                     {"poisson_ratio", s.material.poisson_ratio}};
  j["triangle_share"] = {{"enabled", s.triangle_share.enabled},
                         {"warning", number_or_null(s.triangle_share.warning)},
                         {"failure", number_or_null(s.triangle_share.failure)}};
  nlohmann::ordered_json crit = nlohmann::ordered_json::object();
  for (int k = 0; k < kCriterionCount; ++k) {
    const Criterion c = static_cast<Criterion>(k);
    const Threshold& t = s.thresholds[k];
    nlohmann::ordered_json o;
    o["enabled"] = t.enabled;
    if (c != Criterion::kDegenerate) {
      nlohmann::ordered_json el = nlohmann::ordered_json::array();
      if (t.elements & kQuads) el.push_back("quad");
      if (t.elements & kTrias) el.push_back("tria");
      o["elements"] = el;
      o[t.relative_to_target ? "warning_factor" : "warning"] = number_or_null(t.warning);
      o[t.relative_to_target ? "failure_factor" : "failure"] = number_or_null(t.failure);
    }
    crit[criterion_info(c).key] = o;
  }
  j["criteria"] = crit;
  return j;
}

}  // namespace

Result<Criteria> parse_criteria(std::string_view json_text, const std::string& file_name) {
  return Parser(json_text, file_name).parse();
}

Result<Criteria> load_criteria(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kIo, "cannot open the criteria file", path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_criteria(ss.str(), path.string());
}

std::string criteria_to_json(const Criteria& c) {
  nlohmann::ordered_json j;
  j["name"] = c.name;
  j["time_step_length"] = c.time_step_length == TimeStepLength::kLongestEdge ? "longest_edge" : "longest_diagonal";
  j["jacobian_at"] = c.jacobian_sampling == JacobianSampling::kCorners ? "corners" : "gauss_points";
  const nlohmann::ordered_json defaults = set_to_json(c.defaults, nullptr);
  for (auto it = defaults.begin(); it != defaults.end(); ++it) j[it.key()] = it.value();
  nlohmann::ordered_json parts = nlohmann::ordered_json::array();
  for (const PartCriteria& p : c.parts) {
    nlohmann::ordered_json pj;
    pj["labels"] = p.part_labels;
    const nlohmann::ordered_json set = set_to_json(p.set, &c.defaults);
    for (auto it = set.begin(); it != set.end(); ++it) pj[it.key()] = it.value();
    parts.push_back(pj);
  }
  j["parts"] = parts;
  return json_text(j) + "\n";
}

}  // namespace mw::quality
