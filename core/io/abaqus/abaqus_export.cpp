// Fresh Abaqus / CalculiX deck from any model (format conversion): *HEADING, all nodes, shells
// as S4 / S3 per part (ELSET = part), one *SHELL SECTION per part, then the caller's trailer.
#include "core/io/abaqus/abaqus_export.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#include "core/io/abaqus/abaqus_syntax.h"
#include "core/io/export_format.h"
#include "core/io/export_materials.h"
#include "core/io/format_api.h"
#include "core/io/text_fields.h"
#include "core/model/labels.h"

namespace mw::io::abaqus {

namespace {


constexpr std::size_t kMaxNameLength = 80;  // Abaqus limit for names
constexpr double kDefaultThickness = 1.0;

std::string upper_key(std::string_view s) {
  std::string k(s);
  for (char& c : k)
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  return k;
}

// Letters, digits and underscores, starting with a letter: valid everywhere unquoted.
std::string sanitize_name(std::string_view title, Label label, std::size_t index) {
  std::string s;
  for (char c : title) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
    s.push_back(ok ? c : '_');
  }
  while (!s.empty() && s.back() == '_') s.pop_back();
  if (s.empty() || s.find_first_not_of('_') == std::string::npos)
    s = "PART" + std::to_string(label != kNoLabel && label > 0 ? label : static_cast<Label>(index + 1));
  if (!((s[0] >= 'A' && s[0] <= 'Z') || (s[0] >= 'a' && s[0] <= 'z'))) s = "P_" + s;
  if (s.size() > kMaxNameLength - 6) s.resize(kMaxNameLength - 6);
  return s;
}

std::string unique_name(std::string base, std::set<std::string>& used) {
  std::string name = base;
  for (int k = 2; used.count(upper_key(name)); ++k) name = base + "_" + std::to_string(k);
  used.insert(upper_key(name));
  return name;
}

bool valid_label(Label l) { return l >= 1 && l <= std::numeric_limits<std::int32_t>::max(); }

// Node and element lines built on the stack and appended once: the bytes of append_int and
// append_real (abaqus_syntax.h) with ", " between them.
char* put_int(char* p, Label v) { return std::to_chars(p, p + 24, v).ptr; }

char* put_real(char* p, double v) {
  if (v == 0.0) {  // also turns -0 into 0
    *p = '0';
    return p + 1;
  }
  char buf[64];
  std::size_t n = static_cast<std::size_t>(to_chars_shortest(v, buf));
  if (n > static_cast<std::size_t>(kMaxRealChars))  // too wide for CalculiX: the most significant digits that fit
    n = static_cast<std::size_t>(format_real_fit(v, kMaxRealChars, buf));
  std::memcpy(p, buf, n);
  return p + n;
}

void append_node_line(std::string& out, Label label, double x, double y, double z) {
  char line[24 + 3 * (2 + 64) + 1];
  char* p = put_int(line, label);
  for (double v : {x, y, z}) {
    p[0] = ',';
    p[1] = ' ';
    p = put_real(p + 2, v);
  }
  *p++ = '\n';
  out.append(line, static_cast<std::size_t>(p - line));
}

void append_element_line(std::string& out, Label label, const Label* nodes, int count) {
  char line[5 * (2 + 24) + 1];
  char* p = put_int(line, label);
  for (int k = 0; k < count; ++k) {
    p[0] = ',';
    p[1] = ' ';
    p = put_int(p + 2, nodes[k]);
  }
  *p++ = '\n';
  out.append(line, static_cast<std::size_t>(p - line));
}

}  // namespace

std::string export_material_name(const Part& part) {
  return part.material == kNoLabel ? std::string(kUnnamedMaterial) : abaqus_material_name(part.material);
}

namespace {

// The materials of the parts the export writes (parts with live shells, plus the shells
// naming no part): what export_text writes and export_material_names reports.
ExportMaterialPlan plan_materials(const Model& model, Diagnostics& warnings) {
  const Shells& sh = model.shells;
  const bool orphan = first_row(sh.size(), [&](std::size_t e) {
                        return !(sh.flags[e] & kShellDeleted) && sh.part[e] >= model.parts.size();
                      }) < sh.size();
  return plan_export_materials(model, parts_with_shells(model), orphan, "Abaqus", false, warnings);
}

std::string material_name(const ExportMaterialPlan& plan, std::uint32_t i) {
  return i == plan.unnamed ? std::string(kUnnamedMaterial) : abaqus_material_name(plan.materials[i].id);
}

// A comment line: no line breaks inside.
std::string comment_text(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '\r', ' ');
  return s;
}

// Upper-case names of the materials the caller's trailer defines (*MATERIAL, NAME=...): the
// export leaves those to it instead of writing them twice.
std::set<std::string> trailer_materials(std::string_view trailer) {
  std::set<std::string> names;
  std::size_t at = 0;
  while (at < trailer.size()) {
    const std::size_t end = std::min(trailer.find('\n', at), trailer.size());
    std::string line = upper_key(trailer.substr(at, end - at));
    line.erase(std::remove(line.begin(), line.end(), ' '), line.end());
    const std::size_t name = line.find("NAME=");
    if (line.rfind("*MATERIAL", 0) == 0 && name != std::string::npos) {
      const std::size_t stop = line.find_first_of(",\r", name + 5);
      names.insert(line.substr(name + 5, stop == std::string::npos ? std::string::npos : stop - name - 5));
    }
    at = end + 1;
  }
  return names;
}

}  // namespace

std::vector<std::string> export_material_names(const Model& model) {
  Diagnostics ignored;
  const ExportMaterialPlan plan = plan_materials(model, ignored);
  std::vector<std::string> names;
  for (std::uint32_t i = 0; i < plan.materials.size(); ++i)
    if (plan.materials[i].carry == MaterialCarry::kNotCarried) names.push_back(material_name(plan, i));
  return names;
}

std::vector<std::string> export_elset_names(const Model& model) {
  const std::vector<std::uint8_t> live = parts_with_shells(model);
  std::set<std::string> used{kAllNodesSet, kAllShellsSet, "MW_UNASSIGNED"};
  std::vector<std::string> names(model.parts.size());
  for (std::size_t p = 0; p < model.parts.size(); ++p)
    if (live[p]) names[p] = unique_name(sanitize_name(model.parts[p].title, model.parts[p].label, p), used);
  return names;
}

Result<std::string> export_text(const Model& model, const ExportOptions& options, WriteReport& report,
                                TextStream* stream) {
  const Nodes& nodes = model.nodes;
  const Shells& shells = model.shells;
  auto warn = [&](std::string keyword, std::string msg) {
    report.warnings.push_back({Severity::kWarning, "", 0, 0, std::move(keyword), std::move(msg)});
  };
  // Labels: Meshwright-made entities (kNoLabel) get labels above the largest one (deleted
  // shells too, as they always did: the numbers of the others stay).
  Label max_node = max_label(nodes.size(), 0, [&](std::size_t i) { return nodes.label[i]; });
  const ExportLabels node_label =
      ExportLabels::number(nodes.label, max_node, [&](std::size_t i) { return nodes.label[i] == kNoLabel; });
  Label max_shell = max_label(shells.size(), 0, [&](std::size_t e) { return shells.label[e]; });
  for (Label l : model.others.label) max_shell = std::max(max_shell, l);
  const ExportLabels shell_label =
      ExportLabels::number(shells.label, max_shell, [&](std::size_t e) { return shells.label[e] == kNoLabel; });
  const std::size_t bad_node = first_row(nodes.size(), [&](std::size_t i) {
    return !valid_label(node_label[i]) || !std::isfinite(nodes.x[i]) || !std::isfinite(nodes.y[i]) ||
           !std::isfinite(nodes.z[i]);
  });
  if (bad_node < nodes.size()) {
    const std::size_t i = bad_node;
    if (!valid_label(node_label[i]))
      return make_error(ErrorCode::kUnsupported, "node label " + std::to_string(node_label[i]) +
                                                     " cannot be written: Abaqus labels are positive 32-bit integers");
    return make_error(ErrorCode::kInvalidArgument,
                      "node " + std::to_string(node_label[i]) + " has a coordinate that is not a finite number (" +
                          non_finite_axes(std::array<double, 3>{nodes.x[i], nodes.y[i], nodes.z[i]}.data()) + ")");
  }
  LabelMap map;
  map.build(node_label.span());
  if (!map.duplicates().empty())
    return make_error(ErrorCode::kDuplicate, "node label " + std::to_string(map.duplicates().front().first) +
                                                 " is used twice");
  const auto live = [&](std::size_t e) { return !(shells.flags[e] & kShellDeleted); };
  const std::size_t bad_shell = first_row(shells.size(), [&](std::size_t e) {
    return live(e) && (!valid_label(shell_label[e]) ||
                       std::any_of(shells.nodes[e].begin(), shells.nodes[e].end(),
                                   [&](std::uint32_t n) { return n >= nodes.size(); }));
  });
  if (bad_shell < shells.size()) {
    const std::size_t e = bad_shell;
    if (!valid_label(shell_label[e]))
      return make_error(ErrorCode::kUnsupported, "shell label " + std::to_string(shell_label[e]) +
                                                     " cannot be written: Abaqus labels are positive 32-bit integers");
    return make_error(ErrorCode::kInvalidArgument,
                      "shell " + std::to_string(shell_label[e]) + " names a node index beyond the nodes");
  }
  // The live shells' labels must differ: all of them as they are when none is deleted.
  std::vector<Label> live_labels;
  if (count_rows(shells.size(), [&](std::size_t e) { return !live(e); }) > 0) {
    for (std::size_t e = 0; e < shells.size(); ++e)
      if (live(e)) live_labels.push_back(shell_label[e]);
    map.build(live_labels);
  } else {
    map.build(shell_label.span());
  }
  if (!map.duplicates().empty())
    return make_error(ErrorCode::kDuplicate, "shell label " + std::to_string(map.duplicates().front().first) +
                                                 " is used twice");

  const std::vector<std::string> elset = export_elset_names(model);
  std::set<std::string> used{kAllNodesSet, kAllShellsSet};
  for (const std::string& n : elset)
    if (!n.empty()) used.insert(upper_key(n));
  const std::string orphan_set = unique_name("MW_UNASSIGNED", used);

  std::string out;
  if (stream == nullptr) reserve_text(out, nodes.size() * 64 + shells.size() * 48 + options.trailer.size() + 1024);
  std::string title = options.title;
  std::replace(title.begin(), title.end(), '\n', ' ');
  std::replace(title.begin(), title.end(), '\r', ' ');
  while (!title.empty() && title.front() == '*') title.erase(title.begin());  // not a keyword line
  out += "*HEADING\n" + title + "\n** Written by Meshwright\n";
  out += std::string("*NODE, NSET=") + kAllNodesSet + "\n";
  append_in_blocks(out, nodes.size(), 64, [&](std::string& text, std::size_t i) {
    append_node_line(text, node_label[i], nodes.x[i], nodes.y[i], nodes.z[i]);
  }, !options.reference_formatting, stream);

  // Shells grouped by part, quads then triangles (a counting sort; key 2 g + 1: triangles).
  const std::size_t groups = model.parts.size() + 1;  // last: shells naming no part
  const GroupedItems by_group = group_items(shells.size(), 2 * groups, [&](std::size_t e) {
    if (!live(e)) return kSkipItem;
    const std::size_t g = shells.part[e] < model.parts.size() ? shells.part[e] : model.parts.size();
    return 2 * g + (shells.is_triangle(e) ? 1 : 0);
  });
  const auto group_size = [&](std::size_t g) { return by_group.begin[2 * g + 2] - by_group.begin[2 * g]; };
  struct ShellCounts {
    std::size_t midside_dropped = 0, own_thickness = 0, offsets = 0;
  };
  const ShellCounts counts = reduce_rows(
      shells.size(), ShellCounts{},
      [&](std::size_t e0, std::size_t e1, ShellCounts c) {
        for (std::size_t e = e0; e < e1; ++e) {
          if (!live(e)) continue;
          if (is_second_order(shells.type[e])) ++c.midside_dropped;
          if (!shells.thickness.empty() && e < shells.thickness.size() && !std::isnan(shells.thickness[e][0]))
            ++c.own_thickness;
          if (e < shells.offset.size() && std::isfinite(shells.offset[e])) ++c.offsets;
        }
        return c;
      },
      [](ShellCounts a, const ShellCounts& b) {
        a.midside_dropped += b.midside_dropped;
        a.own_thickness += b.own_thickness;
        a.offsets += b.offsets;
        return a;
      });
  const std::size_t midside_dropped = counts.midside_dropped, own_thickness = counts.own_thickness,
                    offsets = counts.offsets;
  // One text group per element set and kind, so the lines of all parts format in blocks
  // together (a part holds a few thousand shells).
  std::vector<std::string> written_sets;
  std::vector<TextGroup> element_groups;
  std::vector<std::size_t> group_start;  // the group's first position in by_group
  std::vector<int> group_corners;
  for (std::size_t g = 0; g < groups; ++g) {
    const std::string& name = g < model.parts.size() ? elset[g] : orphan_set;
    for (int tri = 0; tri < 2; ++tri) {
      const std::size_t key = 2 * g + static_cast<std::size_t>(tri);
      const std::size_t count = by_group.begin[key + 1] - by_group.begin[key];
      if (count == 0) continue;
      element_groups.push_back({std::string("*ELEMENT, TYPE=") + (tri ? "S3" : "S4") + ", ELSET=" + name + "\n", count});
      group_start.push_back(by_group.begin[key]);
      group_corners.push_back(tri ? 3 : 4);
    }
    if (group_size(g) > 0) written_sets.push_back(name);
  }
  append_groups_in_blocks(out, element_groups, 48, [&](std::string& text, std::size_t g, std::size_t j) {
    const std::size_t e = by_group.at(group_start[g] + j);
    Label corners[4];
    for (int k = 0; k < 4; ++k) corners[k] = node_label[shells.nodes[e][static_cast<std::size_t>(k)]];
    append_element_line(text, shell_label[e], corners, group_corners[g]);
  }, !options.reference_formatting, stream);
  if (!written_sets.empty()) {
    out += std::string("*ELSET, ELSET=") + kAllShellsSet + "\n";
    for (std::size_t i = 0; i < written_sets.size(); ++i)
      out += written_sets[i] + ((i + 1) % 8 == 0 || i + 1 == written_sets.size() ? ",\n" : ", ");
  }
  std::vector<std::string> no_thickness;
  for (std::size_t g = 0; g < groups; ++g) {
    if (group_size(g) == 0) continue;
    const Part* p = g < model.parts.size() ? &model.parts[g] : nullptr;
    double t = p ? p->thickness : std::numeric_limits<double>::quiet_NaN();
    if (!std::isfinite(t) || t <= 0) {
      no_thickness.push_back(g < model.parts.size() ? elset[g] : orphan_set);
      t = kDefaultThickness;
    }
    out += "*SHELL SECTION, ELSET=" + (p ? elset[g] : orphan_set) +
           ", MATERIAL=" + (p ? export_material_name(*p) : std::string(kUnnamedMaterial)) + "\n" + shortest_real(t) + "\n";
  }
  // Every MATERIAL= above is defined here: the source's elastic constants as read (its units),
  // or, where the model holds none, the name alone (warned: to be defined before a run).
  Diagnostics material_warnings;
  const ExportMaterialPlan plan = plan_materials(model, material_warnings);
  const std::set<std::string> in_trailer = trailer_materials(options.trailer);
  for (std::uint32_t i = 0; i < plan.materials.size(); ++i) {
    const ExportMaterial& m = plan.materials[i];
    if (in_trailer.count(upper_key(material_name(plan, i)))) continue;  // the trailer defines it
    out += "*MATERIAL, NAME=" + material_name(plan, i) + "\n";
    if (!m.keyword.empty() || !m.title.empty())
      out += comment_text("** from " + m.keyword + (m.title.empty() ? "" : " " + m.title)) + "\n";
    if (m.carry == MaterialCarry::kNotCarried) {
      out += "** no elastic constants in the source model: define this material before a run\n";
      continue;
    }
    if (m.carry == MaterialCarry::kElasticOnly) out += "** elastic part only: the rest of the source model is dropped\n";
    out += "*ELASTIC\n" + shortest_real(m.youngs_modulus) + ", " + shortest_real(m.poisson_ratio) + "\n";
    if (std::isfinite(m.density)) out += "*DENSITY\n" + shortest_real(m.density) + "\n";
  }
  // A material without values that the trailer defines is complete: no warning for it.
  std::vector<std::uint8_t> completed(material_warnings.size(), 0);
  for (std::uint32_t i = 0; i < plan.materials.size(); ++i)
    if (plan.materials[i].warning < completed.size() && plan.materials[i].carry == MaterialCarry::kNotCarried &&
        in_trailer.count(upper_key(material_name(plan, i))))
      completed[plan.materials[i].warning] = 1;
  for (std::size_t k = 0; k < material_warnings.size(); ++k)
    if (!completed[k]) report.warnings.push_back(std::move(material_warnings[k]));
  if (!no_thickness.empty()) {
    std::string list;
    for (std::size_t i = 0; i < no_thickness.size() && i < 10; ++i) list += (i ? ", " : "") + no_thickness[i];
    if (no_thickness.size() > 10) list += ", ...";
    warn("*SHELL SECTION", std::to_string(no_thickness.size()) + " part(s) have no known thickness; written as " +
                               shortest_real(kDefaultThickness) + ": " + list);
  }
  if (group_size(groups - 1) > 0)
    warn("*ELEMENT", std::to_string(group_size(groups - 1)) +
                         " shell(s) name no part; written to element set " + orphan_set);
  if (midside_dropped > 0)
    warn("*ELEMENT", std::to_string(midside_dropped) +
                         " second-order shell(s) written as S4 / S3: their mid-side nodes are dropped");
  if (own_thickness > 0)
    warn("*SHELL SECTION", std::to_string(own_thickness) +
                               " shell(s) have their own thickness; the exported deck uses the part thickness");
  if (offsets > 0)
    warn("*SHELL SECTION", std::to_string(offsets) + " shell(s) have a mid-surface offset; it is not exported");
  if (model.others.size() > 0)
    warn("*ELEMENT", std::to_string(model.others.size()) +
                         " non-shell element(s) (solids, beams, springs, ...) are not exported");
  if (!options.trailer.empty()) {
    out += options.trailer;
    if (out.back() != '\n') out += '\n';
  }
  return out;
}

}  // namespace mw::io::abaqus
