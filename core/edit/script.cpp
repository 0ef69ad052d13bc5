// Edit scripts: parsing and checking (script.h). nlohmann-json parses the text; its exceptions
// are caught here and never leave this file. Positions: nlohmann's DOM keeps none, so a small
// scanner records the byte offset of each operation and of each of its keys, and errors found
// after parsing still name a line and column.
#include "core/edit/script.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "core/base/json_locator.h"
#include "core/io/deck.h"
#include "core/io/file_io.h"
#include "core/io/input_files.h"
#include "core/io/text_fields.h"
#include "core/quality/criteria.h"
#include "core/select/selection.h"

#include <unistd.h>

namespace mw::edit {
namespace {

using Json = nlohmann::json;

constexpr const char* kOperationNames[] = {"select", "grow",        "shrink", "invert",           "set",
                                           "lock",   "unlock",      "relax",  "deform",           "relax-local",
                                           "undo",   "redo",        "fix_penetrations"};
constexpr const char* kPlannedNames[] = {"repair"};

// Thrown by the parse callback (nesting, duplicate keys) and caught in parse_json below.
struct ShapeError {
  std::string message;
};

// Errors name the line and column of "operations[i]" and "operations[i].key": the first three
// levels of the text (script, operations, an operation's fields) are located.
constexpr int kLocatedDepth = 3;

// A JSON value as a short excerpt for messages ("got ...").
std::string excerpt(const Json& v) {
  std::string s = v.dump(-1, ' ', false, Json::error_handler_t::replace);
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

const char* type_name(const Json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  return "an object";
}

std::string join(std::span<const char* const> names) {
  std::string s;
  for (const char* n : names) s += std::string(s.empty() ? "" : ", ") + n;
  return s;
}

// Edit distance of two short words (field-name suggestions).
std::size_t distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// The nearest of `names` to a misspelt `word` ("move-cap" -> "move_cap"), or empty.
std::string suggestion(const std::string& word, std::span<const char* const> names) {
  std::string w = word;
  std::replace(w.begin(), w.end(), '-', '_');
  std::transform(w.begin(), w.end(), w.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  std::string best;
  std::size_t best_d = 3;
  for (const char* n : names) {
    const std::size_t d = distance(w, n);
    if (d < best_d) best_d = d, best = n;
  }
  return best;
}

// Words the selection language gives a meaning: a set may not take one as its name.
bool reserved_name(std::string_view name) {
  static constexpr const char* kReserved[] = {"all",   "none",    "selected", "selected_shells", "locked",
                                              "lasso", "visible", "node",     "shell",           "element",
                                              "part",  "except",  "or",       "and",             "not"};
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  for (const char* r : kReserved)
    if (lower == r) return true;
  return lower.rfind("feature:", 0) == 0;
}

// Reads the fields of one operation, each check naming the operation and the field.
class Fields {
 public:
  Fields(const Json& obj, const ScriptStep& step, const std::string& path, const std::string& file, std::string_view text,
         const JsonLocator& locator)
      : obj_(obj), step_(step), path_(path), file_(file), text_(text), locator_(locator) {}

  std::optional<Error>& error() { return error_; }
  bool ok() const { return !error_; }
  bool has(const char* key) const { return obj_.contains(key); }

  // Fails unless every key is one of `allowed` (or "op", "comment").
  void only(std::initializer_list<const char*> allowed) {
    std::vector<const char*> names(allowed);
    for (auto it = obj_.begin(); it != obj_.end() && ok(); ++it) {
      if (it.key() == "op" || it.key() == "comment") continue;
      if (std::find_if(names.begin(), names.end(), [&](const char* n) { return it.key() == n; }) != names.end()) continue;
      const std::string near = suggestion(it.key(), names);
      fail(it.key(), "unknown field" + (near.empty() ? std::string() : " (did you mean \"" + near + "\"?)") +
                         "; the fields of " + step_.name + " are " + (names.empty() ? "none" : join(names)));
    }
  }

  void fail(const std::string& key, const std::string& message) {
    if (error_) return;
    std::size_t at = locator_.offset(key.empty() ? path_ : path_ + "." + key);
    if (at == std::string_view::npos) at = locator_.offset(path_);
    int line = 0, column = 0;
    if (at != std::string_view::npos) {
      const io::LineColumn lc = io::line_column_at(text_, at);
      line = lc.line, column = lc.column;
    }
    error_ = make_error(ErrorCode::kParse,
                        step_name(step_) + ": " + (key.empty() ? std::string() : "field \"" + key + "\": ") + message,
                        file_, line, column);
  }

  void boolean(const char* key, bool& out) {
    if (!ok() || !has(key)) return;
    const Json& v = obj_[key];
    if (!v.is_boolean()) return fail(key, std::string("expected true or false, got ") + excerpt(v));
    out = v.get<bool>();
  }

  void number(const char* key, double& out, double lo, double hi, bool lo_open = false) {
    if (!ok() || !has(key)) return;
    const Json& v = obj_[key];
    if (!v.is_number()) return fail(key, std::string("expected a number, got ") + type_name(v) + " " + excerpt(v));
    const double d = v.get<double>();
    if (!std::isfinite(d) || d < lo || d > hi || (lo_open && d == lo))
      return fail(key, "expected a number " + range_text(lo, hi, lo_open) + ", got " + excerpt(v));
    out = d;
  }

  void whole(const char* key, int& out, std::int64_t lo, std::int64_t hi) {
    std::int64_t v64 = out;
    whole64(key, v64, lo, hi);
    if (ok()) out = static_cast<int>(v64);
  }

  void whole64(const char* key, std::int64_t& out, std::int64_t lo, std::int64_t hi) {
    if (!ok() || !has(key)) return;
    const Json& v = obj_[key];
    const std::string range = "from " + std::to_string(lo) + " to " + std::to_string(hi);
    if (!v.is_number_integer()) return fail(key, "expected a whole number " + range + ", got " + type_name(v) + " " + excerpt(v));
    // nlohmann reads every non-negative whole number as unsigned: compare without a signed cast.
    const bool outside = v.is_number_unsigned()
                             ? v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi) ||
                                   (lo > 0 && v.get<std::uint64_t>() < static_cast<std::uint64_t>(lo))
                             : v.get<std::int64_t>() < lo || v.get<std::int64_t>() > hi;
    if (outside)
      return fail(key, "expected a whole number " + range + ", got " + excerpt(v));
    out = v.get<std::int64_t>();
  }

  void text(const char* key, std::string& out, bool required, std::size_t max_bytes = std::size_t{1} << 20) {
    if (!ok()) return;
    if (!has(key)) {
      if (required) fail(key, "missing (a string is required)");
      return;
    }
    const Json& v = obj_[key];
    if (!v.is_string()) return fail(key, std::string("expected a string, got ") + type_name(v) + " " + excerpt(v));
    const std::string& s = v.get_ref<const std::string&>();
    if (s.empty()) return fail(key, "must not be empty");
    if (s.size() > max_bytes) return fail(key, "longer than " + std::to_string(max_bytes) + " bytes");
    out = s;
  }

  // A string that must be one of `names`; returns its index or -1 (absent or failed).
  int choice(const char* key, std::span<const char* const> names) {
    if (!ok() || !has(key)) return -1;
    const Json& v = obj_[key];
    if (v.is_string())
      for (std::size_t i = 0; i < names.size(); ++i)
        if (v.get_ref<const std::string&>() == names[i]) return static_cast<int>(i);
    fail(key, "expected one of " + join(names) + ", got " + excerpt(v));
    return -1;
  }

  // A selection expression: checked for syntax now (the column is the expression's own).
  void expression(const char* key, std::string& out, bool required) {
    text(key, out, required);
    if (!ok() || out.empty()) return;
    if (Result<select::Expression> e = select::parse(out); !e) {
      // The message names the column within the expression ("... (column 13)").
      const Error& pe = e.error();
      fail(key, pe.message.find("column") == std::string::npos && pe.column > 0
                    ? pe.message + " (column " + std::to_string(pe.column) + ")"
                    : pe.message);
    }
  }

  const Json& operator[](const char* key) const { return obj_[key]; }

 private:
  static std::string range_text(double lo, double hi, bool lo_open) {
    auto fmt = [](double v) {
      std::string s = std::to_string(v);
      if (s.find('.') != std::string::npos) {
        while (s.back() == '0') s.pop_back();
        if (s.back() == '.') s.pop_back();
      }
      return s;
    };
    if (hi == std::numeric_limits<double>::max()) return lo_open ? "above " + fmt(lo) : "of at least " + fmt(lo);
    return std::string("from ") + fmt(lo) + (lo_open ? " (excluded)" : "") + " to " + fmt(hi);
  }

  const Json& obj_;
  const ScriptStep& step_;
  std::string path_, file_;
  std::string_view text_;
  const JsonLocator& locator_;
  std::optional<Error> error_;
};

constexpr const char* kModes[] = {"replace", "add", "subtract", "intersect"};
constexpr const char* kTargets[] = {"nodes", "shells"};
constexpr const char* kViews[] = {"iso", "front", "top", "side"};
constexpr const char* kSetActions[] = {"store", "delete"};

void read_target(Fields& f, SelectTarget& target) {
  const int t = f.choice("target", kTargets);
  if (t >= 0) target = SelectTarget(t);
}

void read_view(Fields& f, ScriptView& view) {
  const int v = f.choice("view", kViews);
  if (v >= 0) view.view = parse_view_preset(kViews[v]);
  if (f.ok() && f.has("size")) {
    std::string size;
    f.text("size", size, false, 64);
    std::string why;
    if (f.ok() && !parse_image_size(size, view.width, view.height, why)) f.fail("size", why + ", got \"" + size + "\"");
  }
  f.boolean("ortho", view.ortho);
}

void read_select(Fields& f, SelectOp& op) {
  f.only({"expr", "lasso", "feature_region", "visible_only", "view", "size", "ortho", "mode", "target"});
  const int sources = int(f.has("expr")) + int(f.has("lasso")) + int(f.has("feature_region"));
  if (f.ok() && sources != 1)
    f.fail("", sources == 0 ? "needs one of the fields \"expr\", \"lasso\" or \"feature_region\""
                            : "takes only one of the fields \"expr\", \"lasso\" and \"feature_region\"");
  f.boolean("visible_only", op.visible_only);
  if (f.has("expr")) {
    op.source = SelectOp::Source::kExpression;
    f.expression("expr", op.expression, true);
  } else if (f.has("lasso") && f.ok()) {
    op.source = SelectOp::Source::kLasso;
    const Json& l = f["lasso"];
    if (!l.is_array()) return f.fail("lasso", std::string("expected an array of [x, y] pixel points, got ") + type_name(l));
    if (l.size() < 3) return f.fail("lasso", "expected at least 3 points, got " + std::to_string(l.size()));
    if (l.size() > kMaxLassoPoints)
      return f.fail("lasso", "at most " + std::to_string(kMaxLassoPoints) + " points, got " + std::to_string(l.size()));
    op.lasso.reserve(l.size());
    for (std::size_t i = 0; i < l.size(); ++i) {
      const Json& p = l[i];
      if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number() ||
          !std::isfinite(p[0].get<double>()) || !std::isfinite(p[1].get<double>()))
        return f.fail("lasso", "point " + std::to_string(i + 1) + ": expected [x, y] with two finite numbers (pixels), got " +
                                   excerpt(p));
      op.lasso.push_back({p[0].get<double>(), p[1].get<double>()});
    }
  } else if (f.has("feature_region") && f.ok()) {
    op.source = SelectOp::Source::kFeatureRegion;
    const Json& r = f["feature_region"];
    if (!r.is_object())
      return f.fail("feature_region", std::string("expected an object {\"shell\": LABEL, \"angle\": DEG}, got ") + type_name(r));
    for (auto it = r.begin(); it != r.end(); ++it)
      if (it.key() != "shell" && it.key() != "angle")
        return f.fail("feature_region", "unknown field \"" + it.key() + "\" (the fields are shell, angle)");
    if (!r.contains("shell")) return f.fail("feature_region", "field \"shell\" missing (the label of the shell to start from)");
    const Json& s = r["shell"];
    if (!s.is_number_integer() || s.get<std::int64_t>() <= 0 ||
        (s.is_number_unsigned() && s.get<std::uint64_t>() > std::uint64_t(std::numeric_limits<Label>::max())))
      return f.fail("feature_region", "field \"shell\": expected a shell label (a positive whole number), got " + excerpt(s));
    op.region_shell = static_cast<Label>(s.get<std::int64_t>());
    if (r.contains("angle")) {
      const Json& a = r["angle"];
      if (!a.is_number() || !std::isfinite(a.get<double>()) || a.get<double>() < 0 || a.get<double>() > 180)
        return f.fail("feature_region", "field \"angle\": expected degrees from 0 to 180, got " + excerpt(a));
      op.region_angle_deg = a.get<double>();
    }
  }
  const bool camera = op.source == SelectOp::Source::kLasso || op.visible_only;
  for (const char* key : {"view", "size", "ortho"})
    if (f.ok() && f.has(key) && !camera) f.fail(key, "only with \"lasso\" or \"visible_only\": true (it names the camera)");
  read_view(f, op.view);
  const int m = f.choice("mode", kModes);
  if (m >= 0) op.mode = SelectCombine(m);
  read_target(f, op.target);
}

// The relax settings (every field of a relax operation but "select"); the caller checks the
// field names.
void read_relax_settings(Fields& f, RelaxOp& op) {
  f.expression("unlock", op.unlock, false);
  f.text("preset", op.preset, false, 64);
  if (f.ok() && !op.preset.empty() && !quality::preset_criteria(op.preset))
    f.fail("preset", "expected one of crash, crash-openradioss, got \"" + op.preset + "\"");
  f.number("target_size", op.target_size, 0.0, std::numeric_limits<double>::max(), true);
  f.number("crease", op.crease, 0.0, 180.0);
  f.number("corner", op.corner, 0.0, 180.0);
  f.boolean("hierarchical", op.hierarchical);
  if (f.has("seed")) {
    std::int64_t seed = 0;
    f.whole64("seed", seed, 1, std::numeric_limits<Label>::max());
    if (f.ok()) op.seed = static_cast<Label>(seed), op.hierarchical = true;
  }
  f.whole("max_iter", op.max_iter, 0, std::numeric_limits<int>::max());
  f.number("tol", op.tol, 0.0, std::numeric_limits<double>::max(), true);
  f.number("move_cap", op.move_cap, 0.0, 1e6);
  f.number("polish_cap", op.polish_cap, 1.0, 100.0);
  f.boolean("no_part_borders", op.no_part_borders);
  f.boolean("paper_rest_length", op.paper_rest_length);
  f.boolean("no_polish", op.no_polish);
  f.boolean("no_guard", op.no_guard);
  f.boolean("allow_new_failures", op.allow_new_failures);
  f.boolean("ignore_part_wide_failures", op.ignore_part_wide_failures);
  f.boolean("relax_coarse_parts", op.relax_coarse_parts);
}

void read_relax(Fields& f, RelaxOp& op) {
  f.only({"select", "unlock", "preset", "target_size", "crease", "corner", "hierarchical", "seed", "max_iter", "tol",
          "move_cap", "polish_cap", "no_part_borders", "paper_rest_length", "no_polish", "no_guard", "allow_new_failures",
          "ignore_part_wide_failures", "relax_coarse_parts"});
  f.expression("select", op.select, false);
  read_relax_settings(f, op);
}

constexpr const char* kLocalSurfaces[] = {"current", "original"};

void read_relax_local(Fields& f, RelaxLocalOp& op) {
  f.only({"region", "margin", "merge", "surface", "max_move", "unlock", "preset", "target_size", "crease", "corner", "hierarchical", "seed",
          "max_iter", "tol", "move_cap", "polish_cap", "no_part_borders", "paper_rest_length", "no_polish", "no_guard",
          "allow_new_failures", "ignore_part_wide_failures", "relax_coarse_parts"});
  f.expression("region", op.region, false);
  f.whole("margin", op.margin, 0, kMaxRings);
  f.boolean("merge", op.merge);
  f.number("max_move", op.max_move, 0.0, 1e12);
  if (const int surface = f.choice("surface", kLocalSurfaces); surface >= 0) op.original_surface = surface == 1;
  op.relax.hierarchical = true;  // the paper's interactive method unless "hierarchical": false
  read_relax_settings(f, op.relax);
}

constexpr const char* kMotions[] = {"translate", "normal", "slide", "rotate"};
constexpr const char* kBases[] = {"constant", "linear", "smoothstep", "cosine", "gaussian"};

// A field [x, y, z] of three finite numbers; `nonzero` rejects the zero vector (a direction).
void read_vector(Fields& f, const char* key, std::array<double, 3>& out, bool nonzero) {
  if (!f.ok() || !f.has(key)) return;
  const Json& v = f[key];
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number() ||
      !std::isfinite(v[0].get<double>()) || !std::isfinite(v[1].get<double>()) || !std::isfinite(v[2].get<double>()))
    return f.fail(key, "expected [x, y, z] with three finite numbers (deck length unit), got " + excerpt(v));
  out = {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
  if (nonzero && out[0] == 0 && out[1] == 0 && out[2] == 0) f.fail(key, "a direction must not be [0, 0, 0]");
  // A drag as bounded as "distance" (1e300 wrote a deck of 1e299 coordinates and a null displacement).
  if (!nonzero && (std::abs(out[0]) > 1e12 || std::abs(out[1]) > 1e12 || std::abs(out[2]) > 1e12))
    f.fail(key, "expected components from -1e12 to 1e12 (deck length unit), got " + excerpt(v));
}

void read_deform(Fields& f, DeformOp& op) {
  f.only({"motion", "grab", "vector", "distance", "axis", "angle", "select", "unlock", "basis", "plateau", "sigma",
          "damping", "free_ends", "one_direction"});
  if (f.ok() && !f.has("motion")) f.fail("motion", "missing (one of translate, normal, slide, rotate)");
  const int m = f.choice("motion", kMotions);
  if (m >= 0) op.motion = kMotions[m];
  if (f.has("grab")) {
    std::int64_t grab = 0;
    f.whole64("grab", grab, 1, std::numeric_limits<Label>::max());
    if (f.ok()) op.grab = static_cast<Label>(grab);
  }
  if (f.ok() && op.motion != "rotate" && !op.grab) f.fail("grab", "missing (the label of the node grabbed)");
  // Each motion's own fields, and only those.
  auto needs = [&](const char* key, bool wanted) {
    if (!f.ok()) return;
    if (wanted && !f.has(key)) f.fail(key, "missing (" + op.motion + " needs it)");
    else if (!wanted && f.has(key)) f.fail(key, "not a field of motion " + op.motion);
  };
  needs("vector", op.motion == "translate" || op.motion == "slide");
  needs("distance", op.motion == "normal");
  needs("axis", op.motion == "rotate");
  needs("angle", op.motion == "rotate");
  read_vector(f, "vector", op.vector, false);
  f.number("distance", op.distance, -1e12, 1e12);
  if (f.ok() && f.has("axis")) {
    const Json& a = f["axis"];
    if (!a.is_object() || !a.contains("point") || !a.contains("direction") || a.size() != 2)
      return f.fail("axis", "expected {\"point\": [x, y, z], \"direction\": [x, y, z]}, got " + excerpt(a));
    for (const char* key : {"point", "direction"}) {
      const Json& v = a[key];
      if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number() ||
          !std::isfinite(v[0].get<double>()) || !std::isfinite(v[1].get<double>()) || !std::isfinite(v[2].get<double>()))
        return f.fail("axis", std::string("field \"") + key + "\": expected [x, y, z] with three finite numbers, got " +
                                  excerpt(v));
      std::array<double, 3>& out = std::string(key) == "point" ? op.axis_point : op.axis_direction;
      out = {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
    }
    if (op.axis_direction[0] == 0 && op.axis_direction[1] == 0 && op.axis_direction[2] == 0)
      return f.fail("axis", "field \"direction\": a direction must not be [0, 0, 0]");
  }
  f.number("angle", op.angle, -36000.0, 36000.0);
  f.expression("select", op.select, false);
  f.expression("unlock", op.unlock, false);
  const int b = f.choice("basis", kBases);
  if (b >= 0) op.basis = kBases[b];
  f.number("plateau", op.plateau, 0.0, 0.999);
  f.number("sigma", op.sigma, 0.0, 10.0, true);
  f.number("damping", op.damping, 0.0, 1e12);
  f.boolean("free_ends", op.free_ends);
  if (f.has("one_direction")) {
    std::array<double, 3> d{};
    read_vector(f, "one_direction", d, true);
    if (f.ok()) op.one_direction = d;
  }
}

void read_fix_penetrations(Fields& f, FixPenetrationsOp& op) {
  f.only({"parts", "against", "exclude", "lock", "unlock", "min_depth", "margin", "fraction", "falloff", "max_iterations",
          "allow_worse", "within_part", "edge_to_edge"});
  f.expression("parts", op.parts, false);
  f.expression("against", op.against, false);
  f.expression("exclude", op.exclude, false);
  f.expression("lock", op.lock, false);
  f.expression("unlock", op.unlock, false);
  f.number("min_depth", op.min_depth, 0.0, 1e12);
  f.number("margin", op.margin, 0.0, 1e12);
  f.number("fraction", op.fraction, 0.0, 1.0, true);
  f.number("falloff", op.falloff, 0.0, 1e12);
  f.whole("max_iterations", op.max_iterations, 0, 10000);
  f.boolean("allow_worse", op.allow_worse);
  f.boolean("within_part", op.within_part);
  f.boolean("edge_to_edge", op.edge_to_edge);
}

std::optional<Operation> read_operation(Fields& f, const std::string& name) {
  if (name == "fix_penetrations") {
    FixPenetrationsOp op;
    read_fix_penetrations(f, op);
    return op;
  }
  if (name == "deform") {
    DeformOp op;
    read_deform(f, op);
    return op;
  }
  if (name == "select") {
    SelectOp op;
    read_select(f, op);
    return op;
  }
  if (name == "grow" || name == "shrink") {
    GrowOp op;
    op.shrink = name == "shrink";
    f.only({"rings", "target"});
    f.whole("rings", op.rings, 1, kMaxRings);
    read_target(f, op.target);
    return op;
  }
  if (name == "invert") {
    InvertOp op;
    f.only({"target"});
    read_target(f, op.target);
    return op;
  }
  if (name == "set") {
    SetOp op;
    f.only({"name", "action", "target"});
    f.text("name", op.name, true, kMaxSetNameLength);
    if (f.ok()) {
      const bool word = std::isalpha(static_cast<unsigned char>(op.name[0])) &&
                        std::all_of(op.name.begin(), op.name.end(), [](unsigned char c) {
                          return std::isalnum(c) || c == '_' || c == '.';
                        });
      if (!word)
        f.fail("name", "expected a word of letters, digits, \"_\" and \".\" starting with a letter (an expression names "
                       "the set by it), got \"" + op.name + "\"");
      else if (reserved_name(op.name))
        f.fail("name", "\"" + op.name + "\" means something else in selection expressions; choose another name");
    }
    const int a = f.choice("action", kSetActions);
    if (a >= 0) op.remove = a == 1;
    read_target(f, op.target);
    return op;
  }
  if (name == "lock" || name == "unlock") {
    LockOp op;
    op.lock = name == "lock";
    f.only({"expr"});
    f.expression("expr", op.expression, false);
    return op;
  }
  if (name == "relax") {
    RelaxOp op;
    read_relax(f, op);
    return op;
  }
  if (name == "relax-local") {
    RelaxLocalOp op;
    read_relax_local(f, op);
    return op;
  }
  if (name == "undo" || name == "redo") {
    UndoOp op;
    op.redo = name == "redo";
    f.only({"steps"});
    f.whole("steps", op.steps, 1, kMaxUndoSteps);
    return op;
  }
  return std::nullopt;
}

Error located(const std::string& file, std::string_view text, std::size_t at, std::string message) {
  int line = 0, column = 0;
  if (at != std::string_view::npos) {
    const io::LineColumn lc = io::line_column_at(text, at);
    line = lc.line, column = lc.column;
  }
  return make_error(ErrorCode::kParse, std::move(message), file, line, column);
}

// The text as JSON, with nesting bounded and duplicate keys rejected.
Result<Json> parse_json(std::string_view text, const std::string& file) {
  std::vector<std::set<std::string>> keys;  // one per open object (arrays hold an empty one)
  auto callback = [&](int depth, Json::parse_event_t event, Json& parsed) {
    switch (event) {
      case Json::parse_event_t::object_start:
      case Json::parse_event_t::array_start:
        if (depth >= kMaxScriptDepth)
          throw ShapeError{"nested deeper than " + std::to_string(kMaxScriptDepth) + " levels"};
        keys.emplace_back();
        break;
      case Json::parse_event_t::object_end:
      case Json::parse_event_t::array_end:
        if (!keys.empty()) keys.pop_back();
        break;
      case Json::parse_event_t::key:
        if (!keys.empty() && !keys.back().insert(parsed.get<std::string>()).second)
          throw ShapeError{"the key \"" + parsed.get<std::string>() + "\" appears twice in one object"};
        break;
      case Json::parse_event_t::value:
        break;
    }
    return true;
  };
  try {
    return Json::parse(text.begin(), text.end(), callback);
  } catch (const Json::parse_error& e) {
    // nlohmann's byte is 1-based and points at the character that stopped it.
    const std::size_t at = std::min<std::size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
    std::string what = e.what();
    const std::size_t colon = what.rfind(": ");
    if (colon != std::string::npos) what = what.substr(colon + 2);
    return located(file, text, at, "not valid JSON: " + what);
  } catch (const Json::out_of_range& e) {  // 406: a number beyond double's range ("1e999")
    std::string what = e.what();
    const std::size_t close = what.find("] ");
    return make_error(ErrorCode::kParse, "not valid JSON: " + (close == std::string::npos ? what : what.substr(close + 2)), file);
  } catch (const ShapeError& e) {
    return make_error(ErrorCode::kParse, e.message, file);
  } catch (const std::exception& e) {  // out of memory on a huge text, a bad UTF-8 key
    return make_error(ErrorCode::kParse, std::string("cannot read the script: ") + e.what(), file);
  }
}

}  // namespace

std::span<const char* const> operation_names() { return kOperationNames; }
std::span<const char* const> planned_operation_names() { return kPlannedNames; }

std::string step_name(const ScriptStep& step) {
  return "operation " + std::to_string(step.index) + (step.name.empty() ? std::string() : " (" + step.name + ")");
}

Result<Script> parse_script(std::string_view text, const std::string& file) {
  if (text.size() > kMaxScriptBytes)
    return make_error(ErrorCode::kParse, "a script is at most " + std::to_string(kMaxScriptBytes >> 20) + " MiB", file);
  Result<Json> parsed = parse_json(text, file);
  if (!parsed) return parsed.error();
  const Json& root = *parsed;
  const JsonLocator locator(text, kLocatedDepth);
  auto at = [&](const std::string& path) { return locator.offset(path); };
  try {
    if (!root.is_object())
      return located(file, text, 0, std::string("expected a JSON object {\"operations\": [...]} at the top level, got ") +
                                        type_name(root));
    Script script;
    script.file = file;
    for (auto it = root.begin(); it != root.end(); ++it) {
      static constexpr const char* kTop[] = {"version", "preset", "unit", "target_size", "operations", "comment"};
      if (std::find_if(std::begin(kTop), std::end(kTop), [&](const char* k) { return it.key() == k; }) == std::end(kTop)) {
        const std::string near = suggestion(it.key(), kTop);
        return located(file, text, at(it.key()),
                       "unknown top-level field \"" + it.key() + "\"" +
                           (near.empty() ? std::string() : " (did you mean \"" + near + "\"?)") +
                           "; the fields are version, preset, unit, target_size, operations, comment");
      }
    }
    if (root.contains("version") && (!root["version"].is_number_integer() || root["version"].get<std::int64_t>() != 1))
      return located(file, text, at("version"), "field \"version\": this meshwright reads version 1, got " + excerpt(root["version"]));
    if (root.contains("preset")) {
      const Json& p = root["preset"];
      if (!p.is_string() || !quality::preset_criteria(p.get<std::string>()))
        return located(file, text, at("preset"), "field \"preset\": expected one of crash, crash-openradioss, got " + excerpt(p));
      script.preset = p.get<std::string>();
    }
    if (root.contains("unit")) {
      const Json& u = root["unit"];
      script.unit = u.is_string() ? parse_length_unit(u.get<std::string>()) : std::nullopt;
      if (!script.unit)
        return located(file, text, at("unit"), "field \"unit\": expected one of mm, cm, m, in, ft, got " + excerpt(u));
    }
    if (root.contains("target_size")) {
      const Json& t = root["target_size"];
      if (!t.is_number() || !std::isfinite(t.get<double>()) || !(t.get<double>() > 0))
        return located(file, text, at("target_size"),
                       "field \"target_size\": expected a positive number (deck length unit), got " + excerpt(t));
      script.target_size = t.get<double>();
    }
    if (!root.contains("operations"))
      return located(file, text, 0, "field \"operations\" missing: a script is {\"operations\": [ {\"op\": ...}, ... ]}");
    const Json& ops = root["operations"];
    if (!ops.is_array())
      return located(file, text, at("operations"), std::string("field \"operations\": expected an array, got ") + type_name(ops));
    if (ops.size() > kMaxOperations)
      return located(file, text, at("operations"),
                     "field \"operations\": at most " + std::to_string(kMaxOperations) + " operations, got " +
                         std::to_string(ops.size()));
    script.steps.reserve(ops.size());
    for (std::size_t i = 0; i < ops.size(); ++i) {
      const std::string path = "operations[" + std::to_string(i) + "]";
      ScriptStep step;
      step.index = static_cast<int>(i + 1);
      if (const std::size_t off = at(path); off != std::string_view::npos) step.line = io::line_column_at(text, off).line;
      const Json& o = ops[i];
      Fields f(o, step, path, file, text, locator);
      if (!o.is_object()) {
        f.fail("", std::string("expected an object {\"op\": NAME, ...}, got ") + type_name(o) + " " + excerpt(o));
        return *f.error();
      }
      if (!o.contains("op")) {
        f.fail("op", "missing (the operation's name: " + join(kOperationNames) + ")");
        return *f.error();
      }
      if (!o["op"].is_string()) {
        f.fail("op", std::string("expected a string (") + join(kOperationNames) + "), got " + excerpt(o["op"]));
        return *f.error();
      }
      step.name = o["op"].get<std::string>();
      if (step.name.size() > 64) step.name = step.name.substr(0, 61) + "...";
      if (std::find(std::begin(kPlannedNames), std::end(kPlannedNames), step.name) != std::end(kPlannedNames)) {
        f.fail("op", "\"" + step.name + "\" is not yet available in this meshwright (planned; docs/edit-scripts.md)");
        return *f.error();
      }
      std::optional<Operation> op = read_operation(f, step.name);
      if (!op && f.ok()) {
        const std::string near = suggestion(step.name, kOperationNames);
        f.fail("op", "unknown operation \"" + step.name + "\"" +
                         (near.empty() ? std::string() : " (did you mean \"" + near + "\"?)") + "; the operations are " +
                         join(kOperationNames));
      }
      if (!f.ok()) return *f.error();
      step.op = std::move(*op);
      script.steps.push_back(std::move(step));
    }
    return script;
  } catch (const std::exception& e) {  // a std::bad_alloc, or a string that is not UTF-8 in a message
    return make_error(ErrorCode::kParse, std::string("cannot read the script: ") + e.what(), file);
  }
}

Result<Script> load_script(const std::filesystem::path& path) {
  Result<io::OpenedFile> f = io::open_regular_file(path);
  if (!f) return f.error();
  const std::uint64_t size = f->size;
  ::close(f->fd);
  if (size > kMaxScriptBytes)
    return make_error(ErrorCode::kIo, "a script is at most " + std::to_string(kMaxScriptBytes >> 20) + " MiB, this one is " +
                                          std::to_string(size >> 20) + " MiB", path.string());
  Result<std::string> text = io::read_file(path);
  if (!text) return text.error();
  return parse_script(*text, path.string());
}

Status validate_script(const Script& script, const Model& model) {
  auto has_label = [](std::span<const Label> labels, Label l) {
    return std::find(labels.begin(), labels.end(), l) != labels.end();
  };
  for (const ScriptStep& step : script.steps) {
    auto error = [&](const std::string& field, const std::string& what) {
      return make_error(ErrorCode::kReference, step_name(step) + ": field \"" + field + "\": " + what, script.file, step.line);
    };
    if (const auto* r = std::get_if<RelaxOp>(&step.op); r && r->seed && !has_label(model.nodes.label, *r->seed))
      return error("seed", "node " + std::to_string(*r->seed) + " is not in the deck");
    if (const auto* r = std::get_if<RelaxLocalOp>(&step.op); r && r->relax.seed && !has_label(model.nodes.label, *r->relax.seed))
      return error("seed", "node " + std::to_string(*r->relax.seed) + " is not in the deck");
    if (const auto* d = std::get_if<DeformOp>(&step.op); d && d->grab && !has_label(model.nodes.label, *d->grab))
      return error("grab", "node " + std::to_string(*d->grab) + " is not in the deck");
    if (const auto* s = std::get_if<SelectOp>(&step.op);
        s && s->source == SelectOp::Source::kFeatureRegion && !has_label(model.shells.label, s->region_shell))
      return error("feature_region", "shell " + std::to_string(s->region_shell) + " is not in the deck");
  }
  return ok_status();
}

}  // namespace mw::edit
