// A fresh LS-DYNA keyword deck for a model from any format: *PART + *SECTION_SHELL per part
// with shells (thickness from the part), a *MAT_ELASTIC per material those parts name (the
// source's E, nu, rho: core/io/export_materials.h), *NODE, *ELEMENT_SHELL (the _THICKNESS /
// _OFFSET variants when shells carry their own), standard fixed columns unless labels need the
// long format.
#include <algorithm>
#include <cmath>
#include <map>

#include "core/io/export_format.h"
#include "core/io/export_materials.h"
#include "core/io/format_api.h"
#include "core/io/lsdyna/lsdyna_format.h"
#include "core/io/text_fields.h"

namespace mw::io::lsdyna {

namespace {

// A title card: one line, and never read as a comment or keyword.
std::string card_text(std::string_view s, std::size_t max_len) {
  std::string t;
  for (char c : s) t += (c == '\n' || c == '\r' || c == '\t') ? ' ' : c;
  if (t.size() > max_len) t.resize(max_len);
  if (!t.empty() && (t[0] == '$' || t[0] == '*')) t.insert(0, " ");
  return t;
}

Label max_of(Label a, Label b) { return b == kNoLabel ? a : std::max(a, b); }

// Ten-column field holding `v`; free format (exact) where ten columns would round it.
std::string section_thickness_card(double t) {
  std::string fixed;
  const std::string one = real_text(t, 10);
  double back = 0;
  if (parse_real(one, back) && back == t) {
    for (int k = 0; k < 4; ++k) append_right(fixed, one, 10);
    return fixed;
  }
  const std::string exact = real_text_exact(t);
  return exact + "," + exact + "," + exact + "," + exact;
}

// "*MAT_ELASTIC" cards of one material: the 10-column card when every value reads back
// exactly from 10 columns, else the free (comma) format with the exact texts.
std::string elastic_material_cards(const ExportMaterial& m, Label mid) {
  std::string out;
  if (m.carry == MaterialCarry::kNotCarried)
    out += "$ material " + std::to_string(m.id) + ": no elastic constants in the source model, define before a run\n";
  else if (m.carry == MaterialCarry::kElasticOnly)
    out += "$ material " + std::to_string(m.id) + ": elastic part only of " + card_text(m.keyword, 80) + "\n";
  const bool titled = !m.title.empty();
  out += titled ? "*MAT_ELASTIC_TITLE\n" + card_text(m.title, 80) + "\n" : std::string("*MAT_ELASTIC\n");
  out += "$#     mid        ro         e        pr\n";
  const double values[3] = {m.density, m.youngs_modulus, m.poisson_ratio};
  bool fixed = label_fits(mid, 10);
  std::string texts[3];
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(values[k])) continue;
    texts[k] = real_text(values[k], 10);
    double back = 0;
    fixed = fixed && parse_real(texts[k], back) && back == values[k];
  }
  if (fixed) {
    append_right(out, label_text(mid), 10);
    for (const std::string& t : texts) append_right(out, t, 10);
  } else {
    out += label_text(mid);
    for (int k = 0; k < 3; ++k) out += "," + (std::isfinite(values[k]) ? real_text_exact(values[k]) : std::string());
  }
  out += "\n";
  return out;
}

}  // namespace

Result<std::string> export_text(const Model& model, const ExportOptions& options, WriteReport& report,
                                TextStream* stream) {
  if (Status st = check_model_arrays(model); !st) return st.take_error();
  const std::string_view eol = "\n";
  std::string out;
  if (stream == nullptr) reserve_text(out, model.nodes.size() * 64 + model.shells.size() * 56 + model.parts.size() * 400 + 4096);
  out += "$# LS-DYNA keyword deck written by Meshwright\n*KEYWORD\n*TITLE\n";
  out += card_text(options.title, 80);
  out += eol;

  // Labels: the model's own, new ones above the maximum where an entity has none (kNoLabel is
  // below every label, so a plain max passes over it).
  Label max_part = 0;
  for (const Part& p : model.parts) max_part = max_of(max_part, p.label);
  const std::vector<Label>& own_node = model.nodes.label;
  const std::vector<Label>& own_shell = model.shells.label;
  Label max_node = max_label(own_node.size(), 0, [&](std::size_t i) { return own_node[i]; });
  Label max_shell = max_label(own_shell.size(), 0, [&](std::size_t e) { return own_shell[e]; });
  // Every part is written (as before: a part of only other elements keeps its *PART), and
  // with it its material.
  const std::vector<std::uint8_t> written(model.parts.size(), 1);
  const ExportMaterialPlan plan = plan_export_materials(model, written, false, "LS-DYNA", true, report.warnings);
  std::vector<Label> part_label(model.parts.size());
  for (std::size_t p = 0; p < model.parts.size(); ++p)
    part_label[p] = model.parts[p].label == kNoLabel ? ++max_part : model.parts[p].label;
  const ExportLabels node_label =
      ExportLabels::number(own_node, max_node, [&](std::size_t i) { return own_node[i] == kNoLabel; });

  // Sections: the part's own section id when every part sharing it has the same
  // thickness, otherwise a fresh id; parts of unknown thickness get none.
  Label max_section = max_part;
  for (const Part& p : model.parts) max_section = max_of(max_section, p.section);
  std::map<Label, double> sections;  // secid -> thickness, written in id order
  std::vector<Label> part_section(model.parts.size(), 0);
  std::size_t no_thickness = 0;
  for (std::size_t p = 0; p < model.parts.size(); ++p) {
    if (!written[p]) continue;
    const double t = model.parts[p].thickness;
    if (!std::isfinite(t)) {
      ++no_thickness;
      continue;
    }
    Label s = model.parts[p].section != kNoLabel && model.parts[p].section > 0 ? model.parts[p].section : part_label[p];
    auto it = sections.find(s);
    if (it != sections.end() && it->second != t) s = ++max_section;
    sections[s] = t;
    part_section[p] = s;
  }
  for (std::size_t p = 0; p < model.parts.size(); ++p) {
    if (!written[p]) continue;
    const Part& part = model.parts[p];
    const Label mid = plan.materials[plan.of_part[p]].id;
    const CardFormat fmt = label_fits(part_label[p], 10) && label_fits(part_section[p], 10) && label_fits(mid, 10)
                               ? CardFormat::kStandard
                               : CardFormat::kLong;
    const int w = fmt == CardFormat::kLong ? 20 : 10;
    out += "*PART";
    out += format_suffix(fmt, CardFormat::kStandard);
    out += eol;
    out += "$# title";
    out += eol;
    out += card_text(part.title, 80);
    out += eol;
    out += "$#     pid     secid       mid";
    out += eol;
    append_right(out, label_text(part_label[p]), w);
    append_right(out, label_text(part_section[p]), w);
    append_right(out, label_text(mid), w);
    out += eol;
  }
  for (const ExportMaterial& m : plan.materials) out += elastic_material_cards(m, m.id);
  for (const auto& [secid, t] : sections) {
    const bool wide = !label_fits(secid, 10);
    out += wide ? "*SECTION_SHELL +" : "*SECTION_SHELL";
    out += eol;
    out += "$#   secid    elform      shrf       nip";
    out += eol;
    const int w = wide ? 20 : 10;
    append_right(out, label_text(secid), w);
    append_right(out, "2", w);
    append_right(out, "1.0", w);
    append_right(out, "2", w);
    out += eol;
    out += "$#      t1        t2        t3        t4";
    out += eol;
    out += section_thickness_card(t);
    out += eol;
  }
  if (no_thickness > 0)
    report.warnings.push_back({Severity::kWarning, {}, 0, 0, "*SECTION_SHELL",
                               std::to_string(no_thickness) + " parts have no known thickness; they are written without a section"});

  // Nodes.
  const CardFormat node_fmt =
      first_row(node_label.size(), [&](std::size_t i) { return !label_fits(node_label[i], 8); }) < node_label.size()
          ? CardFormat::kLong
          : CardFormat::kStandard;
  if (!model.nodes.label.empty()) {
    out += "*NODE";
    out += format_suffix(node_fmt, CardFormat::kStandard);
    out += eol;
    out += node_comment(node_fmt, eol);
    const Nodes& nd = model.nodes;
    const std::size_t nonfinite = count_rows(nd.size(), [&](std::size_t i) {
      return !std::isfinite(nd.x[i]) || !std::isfinite(nd.y[i]) || !std::isfinite(nd.z[i]);
    });
    append_in_blocks(out, nd.size(), 64, [&](std::string& text, std::size_t i) {
      append_node_card(text, node_label[i], nd.x[i], nd.y[i], nd.z[i], node_fmt, eol);
    }, !options.reference_formatting, stream);
    if (nonfinite > 0)
      report.warnings.push_back({Severity::kWarning, {}, 0, 0, "*NODE",
                                 std::to_string(nonfinite) + " nodes have unknown coordinates, written as 0"});
  }

  // Shells.
  const Shells& sh = model.shells;
  // Live shells without a label are numbered above the largest (deleted ones are not written).
  const ExportLabels eid = ExportLabels::number(
      own_shell, max_shell, [&](std::size_t e) { return !(sh.flags[e] & kShellDeleted) && own_shell[e] == kNoLabel; });
  struct ShellScan {
    std::size_t live = 0, second_order = 0;
    bool thick = false, off = false, fits = true;
  };
  const ShellScan scan = reduce_rows(
      sh.size(), ShellScan{},
      [&](std::size_t e0, std::size_t e1, ShellScan s) {
        for (std::size_t e = e0; e < e1; ++e) {
          if (sh.flags[e] & kShellDeleted) continue;
          ++s.live;
          if (!sh.thickness.empty())
            for (double t : sh.thickness[e]) s.thick = s.thick || std::isfinite(t);
          if (!sh.offset.empty()) s.off = s.off || std::isfinite(sh.offset[e]);
          if (!sh.midside.empty() && std::any_of(sh.midside[e].begin(), sh.midside[e].end(),
                                                 [](std::uint32_t n) { return n != kNoIndex; }))
            ++s.second_order;
          const std::uint32_t p = sh.part[e];
          bool fits = label_fits(eid[e], 8) && (p >= part_label.size() || label_fits(part_label[p], 8));
          for (std::uint32_t n : sh.nodes[e]) fits = fits && label_fits(node_label[n], 8);
          s.fits = s.fits && fits;
        }
        return s;
      },
      [](ShellScan a, const ShellScan& b) {
        a.live += b.live;
        a.second_order += b.second_order;
        a.thick = a.thick || b.thick;
        a.off = a.off || b.off;
        a.fits = a.fits && b.fits;
        return a;
      });
  const bool thick = scan.thick, off = scan.off;
  const std::size_t live = scan.live, second_order = scan.second_order;
  const CardFormat shell_fmt = scan.fits ? CardFormat::kStandard : CardFormat::kLong;
  if (live > 0) {
    out += "*ELEMENT_SHELL";
    if (thick) out += "_THICKNESS";
    if (off) out += "_OFFSET";
    out += format_suffix(shell_fmt, CardFormat::kStandard);
    out += eol;
    out += shell_comment(shell_fmt, eol);
    append_in_blocks(out, sh.size(), 56, [&](std::string& text, std::size_t e) {
      if (sh.flags[e] & kShellDeleted) return;
      const auto& n = sh.nodes[e];
      const std::uint32_t p = sh.part[e];
      const Label pid = p < part_label.size() ? part_label[p] : 0;
      append_shell_card(text, eid[e], pid,
                        {node_label[n[0]], node_label[n[1]], node_label[n[2]], node_label[n[3]]}, nullptr,
                        shell_fmt, eol);
      if (thick) append_real_card(text, sh.thickness[e], shell_fmt, eol);
      if (off) {
        const double o = sh.offset[e];
        append_real_card(text, std::span<const double>(&o, 1), shell_fmt, eol);
      }
    }, !options.reference_formatting, stream);
  }
  if (second_order > 0)
    report.warnings.push_back({Severity::kWarning, {}, 0, 0, "*ELEMENT_SHELL",
                               "mid-side nodes of " + std::to_string(second_order) +
                                   " second-order shells are dropped; they are written with their corners"});
  if (model.others.size() > 0)
    report.warnings.push_back({Severity::kWarning, {}, 0, 0, {},
                               std::to_string(model.others.size()) +
                                   " elements other than shells (solids, beams, springs, masses ...) are not exported"});

  if (!options.trailer.empty()) {
    out += options.trailer;
    if (out.back() != '\n') out += eol;
  }
  out += "*END";
  out += eol;
  return out;
}

}  // namespace mw::io::lsdyna
