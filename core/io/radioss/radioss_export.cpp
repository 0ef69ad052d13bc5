// A fresh OpenRadioss starter deck for a model from any format (conversion). It holds what the
// model holds: nodes, 3- and 4-node shells, their parts with a /PROP/SHELL for the thickness,
// and one /MAT/ELAST per material those parts name, with the source's E, nu and rho
// (core/io/export_materials.h). Loads, boundary conditions and contacts are the user's to add.
// Node and shell cards are formatted in blocks on TBB workers (core/io/export_format.h).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <map>

#include "core/io/export_format.h"
#include "core/io/export_materials.h"
#include "core/io/format_api.h"
#include "core/io/radioss/radioss_cards.h"
#include "core/io/text_fields.h"

namespace mw::io::radioss {

namespace {

constexpr Label kMaxId = 9'999'999'999;

// Labels to write: the model's where valid (positive), else numbered above the largest valid
// one; the first that does not fit 10 columns is an error.
Result<ExportLabels> labels_for(const std::vector<Label>& in, Label floor, const char* what) {
  const auto fresh = [&](std::size_t i) { return !(in[i] != kNoLabel && in[i] > 0); };
  Label mx = max_label(in.size(), floor, [&](std::size_t i) { return fresh(i) ? floor : in[i]; });
  ExportLabels out = ExportLabels::number(in, mx, fresh);
  const std::size_t wide = first_row(out.size(), [&](std::size_t i) { return out[i] > kMaxId; });
  if (wide < out.size())
    return make_error(ErrorCode::kUnsupported, std::string(what) + " label " + std::to_string(out[wide]) +
                                                   " does not fit the 10-column id field of Radioss");
  return out;
}

// A title on its own line: one line, at most `width` characters, never read as a keyword or
// a comment (a leading blank is trimmed again by the reader).
std::string title_line(std::string_view t, std::size_t width) {
  std::string s(t.substr(0, width));
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  if (!s.empty() && (s[0] == '/' || s[0] == '#' || s[0] == '$')) s.insert(s.begin(), ' ');
  return s;
}

void add_int_line(std::string& out, std::initializer_list<Label> values) {
  std::string line;
  std::size_t col = 0;
  for (Label v : values) {
    put_int(line, col, kIntWidth, v);
    col += kIntWidth;
  }
  out += line;
  out += '\n';
}


// A node or shell card built on the stack and appended once: put_int / put_real of
// radioss_cards.h (right-aligned fields, blanks up to each field's column) without resizing
// the block's text field by field.
class CardLine {
 public:
  void put_int(std::size_t col, std::size_t width, Label value) {
    if (size_ == col && width == kIntWidth && value >= 0 && value <= 9'999'999'999) {
      // The next 10-column field (ids and labels, most of the deck): digits written backwards
      // from its end two at a time, blanks before them, no copy.
      static constexpr char kPairs[] =
          "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
          "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
          "8081828384858687888990919293949596979899";
      std::memset(text_ + col, ' ', kIntWidth);
      char* end = text_ + col + kIntWidth;
      auto u = static_cast<std::uint64_t>(value);
      while (u >= 100) {
        end -= 2;
        std::memcpy(end, kPairs + 2 * (u % 100), 2);
        u /= 100;
      }
      if (u >= 10) {
        end -= 2;
        std::memcpy(end, kPairs + 2 * u, 2);
      } else {
        *--end = static_cast<char>('0' + u);
      }
      size_ = col + kIntWidth;
      return;
    }
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, value);
    const std::size_t n = static_cast<std::size_t>(r.ptr - buf);
    if (n > width) return;  // as put_int: a label too wide writes nothing
    put(col, width, buf, n);
  }
  void put_real(std::size_t col, double value) {
    char buf[kRealWidth];
    const std::size_t n = static_cast<std::size_t>(format_real_fit(value, static_cast<int>(kRealWidth), buf));
    put(col, kRealWidth, buf, n);
  }
  void append_to(std::string& out) {
    text_[size_++] = '\n';
    out.append(text_, size_);
  }

 private:
  void put(std::size_t col, std::size_t width, const char* s, std::size_t n) {
    if (size_ == col && width == kRealWidth && n <= kRealWidth) {  // the next field, 20 columns
      std::memset(text_ + col, ' ', kRealWidth);
      copy_short(text_ + col + width - n, s, n);
      size_ = col + width;
      return;
    }
    if (size_ == col && width == kIntWidth && n <= kIntWidth) {  // the next field, 10 columns
      std::memset(text_ + col, ' ', kIntWidth);
      copy_short(text_ + col + width - n, s, n);
      size_ = col + width;
      return;
    }
    if (size_ < col + width) {
      std::memset(text_ + size_, ' ', col + width - size_);
      size_ = col + width;
    }
    std::memset(text_ + col, ' ', width - n);
    std::memcpy(text_ + col + width - n, s, n);
  }
  char text_[128];  // the widest card: 10 + 3 x 20 columns (nodes), 6 x 10 + 20 (shells)
  std::size_t size_ = 0;
};

}  // namespace

Result<std::string> export_text(const Model& model, const ExportOptions& options, WriteReport& report,
                                TextStream* stream) {
  const Nodes& nd = model.nodes;
  const Shells& sh = model.shells;
  Result<ExportLabels> node_labels = labels_for(nd.label, 0, "node");
  if (!node_labels) return node_labels.take_error();
  Label other_max = 0;
  for (Label l : model.others.label)
    if (l != kNoLabel) other_max = std::max(other_max, l);
  Result<ExportLabels> shell_labels = labels_for(sh.label, other_max, "shell");
  if (!shell_labels) return shell_labels.take_error();
  std::vector<Label> part_in(model.parts.size());
  for (std::size_t p = 0; p < model.parts.size(); ++p) part_in[p] = model.parts[p].label;
  Result<ExportLabels> part_labels = labels_for(part_in, 0, "part");
  if (!part_labels) return part_labels.take_error();

  // The first live shell without a valid part or naming a node beyond the arrays is an error.
  const auto live = [&](std::size_t e) { return !(sh.flags[e] & kShellDeleted); };
  const auto bad_nodes = [&](std::size_t e) {
    return std::any_of(sh.nodes[e].begin(), sh.nodes[e].end(), [&](std::uint32_t n) { return n >= nd.size(); });
  };
  const std::size_t bad = first_row(sh.size(), [&](std::size_t e) {
    return live(e) && (sh.part[e] >= model.parts.size() || bad_nodes(e));
  });
  if (bad < sh.size())
    return make_error(ErrorCode::kInvalidArgument,
                      "shell " + std::to_string((*shell_labels)[bad]) +
                          (sh.part[bad] >= model.parts.size() ? " has no valid part"
                                                              : " names a node index beyond the node arrays"));
  // Which parts hold shells, and which only other elements (those are not exported).
  const std::vector<std::uint8_t> has_shells = parts_with_shells(model);
  std::vector<std::uint8_t> has_others(model.parts.size(), 0);
  struct ShellCounts {
    std::size_t second_order = 0, offsets = 0, averaged_thickness = 0;
  };
  const ShellCounts counts = reduce_rows(
      sh.size(), ShellCounts{},
      [&](std::size_t e0, std::size_t e1, ShellCounts c) {
        for (std::size_t e = e0; e < e1; ++e) {
          if (!live(e)) continue;
          if (is_second_order(sh.type[e])) ++c.second_order;
          if (e < sh.offset.size() && std::isfinite(sh.offset[e])) ++c.offsets;
          if (e < sh.thickness.size()) {
            const auto& t = sh.thickness[e];
            const int corners = sh.is_triangle(e) ? 3 : 4;
            for (int k = 1; k < corners; ++k)
              if (!(t[static_cast<std::size_t>(k)] == t[0]) &&
                  !(std::isnan(t[static_cast<std::size_t>(k)]) && std::isnan(t[0]))) {
                ++c.averaged_thickness;
                break;
              }
          }
        }
        return c;
      },
      [](ShellCounts a, const ShellCounts& b) {
        a.second_order += b.second_order;
        a.offsets += b.offsets;
        a.averaged_thickness += b.averaged_thickness;
        return a;
      });
  const std::size_t second_order = counts.second_order, offsets = counts.offsets,
                    averaged_thickness = counts.averaged_thickness;
  for (std::uint32_t p : model.others.part)
    if (p < model.parts.size()) has_others[p] = 1;
  // Parts holding only other elements are not written (export_deck names them).
  std::vector<std::uint8_t> exported(model.parts.size(), 0);
  for (std::size_t p = 0; p < model.parts.size(); ++p) exported[p] = has_shells[p] || !has_others[p];
  const ExportMaterialPlan plan = plan_export_materials(model, exported, false, "Radioss", true, report.warnings);

  // Property ids: the part's section where all parts sharing it have the same thickness.
  Label max_prop = 0, max_mat = 0;
  for (const Part& p : model.parts) {
    if (p.section != kNoLabel && p.section > 0 && p.section <= kMaxId)
      max_prop = std::max(max_prop, p.section);
    if (p.material != kNoLabel && p.material > 0 && p.material <= kMaxId)
      max_mat = std::max(max_mat, p.material);
  }
  std::map<Label, double> section_thick;
  std::map<Label, bool> section_ok;
  for (std::size_t p = 0; p < model.parts.size(); ++p) {
    const Part& pt = model.parts[p];
    if (!exported[p] || pt.section == kNoLabel || pt.section <= 0 || pt.section > kMaxId) continue;
    auto [it, fresh] = section_thick.emplace(pt.section, pt.thickness);
    const bool same =
        fresh || it->second == pt.thickness || (std::isnan(it->second) && std::isnan(pt.thickness));
    section_ok[pt.section] = (fresh || section_ok[pt.section]) && same;
  }
  std::vector<Label> prop_of(model.parts.size(), 0), mat_of(model.parts.size(), 0);
  std::size_t no_thickness = 0;
  // Radioss mat_IDs are positive: a material id that is not gets a fresh one above the rest.
  std::vector<Label> mat_id(plan.materials.size());
  for (std::size_t i = 0; i < plan.materials.size(); ++i) {
    const Label id = plan.materials[i].id;
    mat_id[i] = id > 0 && id <= kMaxId ? id : ++max_mat;
    max_mat = std::max(max_mat, mat_id[i]);
  }
  for (std::size_t p = 0; p < model.parts.size(); ++p) {
    if (!exported[p]) continue;
    const Part& pt = model.parts[p];
    const bool reuse = pt.section != kNoLabel && section_ok.count(pt.section) && section_ok[pt.section];
    prop_of[p] = reuse ? pt.section : ++max_prop;
    mat_of[p] = mat_id[plan.of_part[p]];
    if (!std::isfinite(pt.thickness)) ++no_thickness;
  }
  if (max_prop > kMaxId || max_mat > kMaxId)
    return make_error(ErrorCode::kUnsupported, "property or material ids exceed 10 digits");

  std::string out;
  if (stream == nullptr) reserve_text(out, nd.size() * 72 + sh.size() * 64 + model.parts.size() * 600 + 2048);
  out += "#RADIOSS STARTER\n";
  out += "# Written by Meshwright: nodes, shells, parts and their shell thickness only.\n";
  out += "# Units: the coordinates and thicknesses are the model's own numbers. /BEGIN declares them as\n";
  out += "# mm with mass in Mg (tonne) and time in s, the consistent crash system of most decks; if the\n";
  out += "# model used other units, change the two unit lines (the numbers are never rescaled).\n";
  out += "# Materials: the source's elastic constants (E, nu, rho) as /MAT/ELAST in the same numbers;\n";
  out += "# the export's warnings name each material not carried or carried only in part. Before\n";
  out += "# running, add boundary conditions, loads, contacts, the element formulations you want and an\n";
  out += "# engine file.\n";
  out += "/BEGIN\n";
  out += title_line(options.title, 80) + "\n";
  add_int_line(out, {2022, 0});
  out += "                  Mg                  mm                   s\n";
  out += "                  Mg                  mm                   s\n";

  out += "/NODE\n";
  const std::size_t nonfinite = first_row(nd.size(), [&](std::size_t i) {
    return !std::isfinite(nd.x[i]) || !std::isfinite(nd.y[i]) || !std::isfinite(nd.z[i]);
  });
  if (nonfinite < nd.size())
    return make_error(ErrorCode::kInvalidArgument,
                      "node " + std::to_string((*node_labels)[nonfinite]) + " has a non-finite coordinate");
  // Each card is formatted in place at the end of its block's text (columns from `base`).
  append_in_blocks(out, nd.size(), 72, [&](std::string& text, std::size_t i) {
    CardLine line;
    line.put_int(0, kIntWidth, (*node_labels)[i]);
    line.put_real(kNodeCoordColumn, nd.x[i]);
    line.put_real(kNodeCoordColumn + kRealWidth, nd.y[i]);
    line.put_real(kNodeCoordColumn + 2 * kRealWidth, nd.z[i]);
    line.append_to(text);
  }, !options.reference_formatting, stream);

  // Shells grouped per part, quads before triangles, in model order (a counting sort).
  const GroupedItems by_part = group_items(sh.size(), model.parts.size() * 2, [&](std::size_t e) {
    return live(e) ? std::size_t{sh.part[e]} * 2 + (sh.is_triangle(e) ? 1 : 0) : kSkipItem;
  });
  const std::vector<std::size_t>& bucket_begin = by_part.begin;

  // Each part's cards, then its shells: one group per part and element kind, so the shell
  // cards of all parts are formatted in blocks together (parts hold a few thousand each).
  std::map<Label, bool> prop_written, mat_written;
  std::vector<TextGroup> groups;
  std::vector<std::size_t> group_first;  // first shell of each group in `order`
  std::vector<std::uint8_t> group_tria;
  for (std::size_t p = 0; p < model.parts.size(); ++p) {
    if (!exported[p]) continue;
    const Part& pt = model.parts[p];
    const Label pl = (*part_labels)[p];
    std::string head;
    head += "/PART/" + std::to_string(pl) + "\n";
    head += title_line(pt.title, 100) + "\n";
    head += "#  prop_ID    mat_ID\n";
    add_int_line(head, {prop_of[p], mat_of[p]});
    if (!prop_written[prop_of[p]]) {
      prop_written[prop_of[p]] = true;
      head += "/PROP/SHELL/" + std::to_string(prop_of[p]) + "\n";
      head += title_line(pt.title.empty() ? "shell property" : pt.title, 100) + "\n";
      head += "#   Ishell    Ismstr     Ish3n    Idrill\n";
      add_int_line(head, {0, 0, 0, 0});
      head +=
          "#                 hm                  hf                  hr                  dm                  "
          "dn\n";
      head += "\n";  // a blank card: the defaults
      head += "#        N   Istrain               Thick\n";
      std::string line;
      put_int(line, 0, kIntWidth, 5);
      put_int(line, kIntWidth, kIntWidth, 0);
      if (std::isfinite(pt.thickness)) put_real(line, 2 * kIntWidth, pt.thickness);
      head += line + "\n";
    }
    if (!mat_written[mat_of[p]]) {
      mat_written[mat_of[p]] = true;
      // The source's values in its own units (the /BEGIN lines above declare them).
      const ExportMaterial& m = plan.materials[plan.of_part[p]];
      head += "/MAT/ELAST/" + std::to_string(mat_of[p]) + "\n";
      std::string title = m.title.empty() ? "material " + std::to_string(m.id) : m.title;
      if (m.carry == MaterialCarry::kNotCarried) title = "UNDEFINED " + title + ": no elastic constants in the source model";
      if (m.carry == MaterialCarry::kElasticOnly) title = "ELASTIC PART of " + title + " (" + m.keyword + ")";
      head += title_line(title, 100) + "\n";
      head += "#              RHO_I\n";
      std::string line;
      if (std::isfinite(m.density)) put_real(line, 0, m.density);
      head += line + "\n";
      head += "#                  E                  nu\n";
      line.clear();
      if (std::isfinite(m.youngs_modulus)) put_real(line, 0, m.youngs_modulus);
      if (std::isfinite(m.poisson_ratio)) put_real(line, kRealWidth, m.poisson_ratio);
      head += line + "\n";
    }
    bool any = false;
    for (int tria = 0; tria < 2; ++tria) {
      const std::size_t key = p * 2 + static_cast<std::size_t>(tria);
      if (bucket_begin[key] == bucket_begin[key + 1]) continue;
      head += (tria ? "/SH3N/" : "/SHELL/") + std::to_string(pl) + "\n";
      groups.push_back({std::move(head), bucket_begin[key + 1] - bucket_begin[key]});
      group_first.push_back(bucket_begin[key]);
      group_tria.push_back(static_cast<std::uint8_t>(tria));
      head.clear();
      any = true;
    }
    if (!any) {  // a part without shells: its cards alone
      groups.push_back({std::move(head), 0});
      group_first.push_back(0);
      group_tria.push_back(0);
    }
  }
  append_groups_in_blocks(out, groups, 64, [&](std::string& text, std::size_t g, std::size_t j) {
    const bool tria = group_tria[g] != 0;
    const std::size_t e = by_part.at(group_first[g] + j);
    CardLine line;
    line.put_int(0, kIntWidth, (*shell_labels)[e]);
    for (int k = 0; k < (tria ? 3 : 4); ++k)
      line.put_int(kIntWidth * static_cast<std::size_t>(k + 1), kIntWidth,
                   (*node_labels)[sh.nodes[e][static_cast<std::size_t>(k)]]);
    if (!sh.thickness.empty()) {
      double sum = 0;
      int n = 0;
      for (int k = 0; k < (tria ? 3 : 4); ++k)
        if (std::isfinite(sh.thickness[e][static_cast<std::size_t>(k)])) {
          sum += sh.thickness[e][static_cast<std::size_t>(k)];
          ++n;
        }
      // Radioss has one thickness per shell: the mean of the corner thicknesses.
      if (n > 0) line.put_real(kShellThickColumn, sum / n);
    }
    line.append_to(text);
  }, !options.reference_formatting, stream);
  if (!options.trailer.empty()) {
    out += options.trailer;
    if (out.back() != '\n') out += '\n';
  }
  out += "/END\n";

  auto warn = [&](std::string msg) {
    report.warnings.push_back(Diagnostic{Severity::kWarning, {}, 0, 0, "", std::move(msg)});
  };
  if (model.others.size() > 0)
    warn(std::to_string(model.others.size()) +
         " other elements (solids, beams, springs, rigid bodies ...) are not exported, nor the parts holding "
         "only them");
  if (second_order > 0)
    warn(std::to_string(second_order) + " second-order shells are written with their corner nodes only");
  if (no_thickness > 0)
    warn(std::to_string(no_thickness) + " parts have no thickness; their /PROP/SHELL Thick is left blank");
  if (offsets > 0) warn(std::to_string(offsets) + " shells have a mid-surface offset; it is not exported");
  if (averaged_thickness > 0)
    warn(std::to_string(averaged_thickness) +
         " shells have corner thicknesses that differ; Radioss has one per shell, written as their mean");
  return out;
}

}  // namespace mw::io::radioss
