// A fresh Nastran bulk data deck from a model (conversion from another format): GRID in large
// field (16 significant characters), shell cards of the model's types, one PSHELL per part
// with shells and one MAT1 per material those parts name (E, NU, RHO as the source deck has
// them, core/io/export_materials.h), then ENDDATA. Node and shell cards are formatted in
// blocks on TBB workers (core/io/export_format.h); the plain card builder is the reference.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <set>

#include "core/io/export_format.h"
#include "core/io/export_materials.h"
#include "core/io/format_api.h"
#include "core/io/nastran/nastran_format.h"
#include "core/io/nastran/nastran_parse.h"
#include "core/io/nastran/nastran_shell_fields.h"
#include "core/io/text_fields.h"

namespace mw::io::nastran {

namespace {

Label next_above(Label current_max) { return current_max < 0 ? 1 : current_max + 1; }

// Writes `n` bytes right-aligned in `width` columns at p (n <= width); returns the end. The
// cards below are built on the stack and appended once.
char* put_right(char* p, const char* text, std::size_t n, std::size_t width) {
  if (n <= width && width <= 16) {  // blanks over 16 columns, the text at the field's end
    std::memset(p, ' ', 16);
    copy_short(p + width - n, text, n);
    return p + width;
  }
  if (n < width) {
    std::memset(p, ' ', width - n);
    p += width - n;
  }
  std::memcpy(p, text, n);
  return p + n;
}

char* put_int_right(char* p, Label v, std::size_t width) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return put_right(p, buf, static_cast<std::size_t>(r.ptr - buf), width);
}

char* put_real_right16(char* p, double v) {
  char buf[32];
  const int n = format_real_fit(v, 16, buf, false);
  for (int k = 0; k < n; ++k)
    if (buf[k] == 'e') buf[k] = 'E';  // as format_real writes large fields
  return put_right(p, buf, static_cast<std::size_t>(n), 16);
}

// The GRID card build_card("GRID", {id, "", x, y, z}, kLarge, eol) writes, without its
// temporaries: "GRID*", id, a blank CP, x, y on the first line, z on the continuation.
void append_grid_large(std::string& out, Label id, double x, double y, double z, std::string_view eol) {
  char line[128];
  std::memcpy(line, "GRID*   ", 8);
  char* p = put_int_right(line + 8, id, 16);
  std::memset(p, ' ', 16);
  p = put_real_right16(p + 16, x);
  p = put_real_right16(p, y);
  out.append(line, static_cast<std::size_t>(p - line));
  out += eol;
  std::memcpy(line, "*       ", 8);
  p = put_real_right16(line + 8, z);
  out.append(line, static_cast<std::size_t>(p - line));
  out += eol;
}

// A small-field CQUAD4 / CTRIA3 of ids, pid and corners only, as build_card writes it
// (blank trailing fields dropped).
void append_plain_shell_small(std::string& out, bool tri, Label eid, Label pid, const std::array<Label, 4>& c,
                              std::string_view eol) {
  char line[160];
  std::memcpy(line, tri ? "CTRIA3  " : "CQUAD4  ", 8);
  char* p = put_int_right(line + 8, eid, 8);
  p = put_int_right(p, pid, 8);
  for (int k = 0; k < (tri ? 3 : 4); ++k) p = put_int_right(p, c[static_cast<std::size_t>(k)], 8);
  out.append(line, static_cast<std::size_t>(p - line));
  out += eol;
}

}  // namespace

Result<std::string> export_text(const Model& model, const ExportOptions& options, WriteReport& report,
                                TextStream* stream) {
  const std::string eol = "\n";
  std::string out;
  if (stream == nullptr) reserve_text(out, model.nodes.size() * 100 + model.shells.size() * 64 + model.parts.size() * 160 + 4096);
  out += "$ " + options.title + eol;
  out += "BEGIN BULK" + eol;

  // Labels for entities made in Meshwright (kNoLabel): above the largest in use.
  // (The maxima start at 0, so each fresh label is the one before plus one.)
  const std::vector<Label>& own_node = model.nodes.label;
  Label mx = max_label(own_node.size(), 0, [&](std::size_t i) { return own_node[i]; });
  const ExportLabels node_label =
      ExportLabels::number(own_node, mx, [&](std::size_t i) { return own_node[i] == kNoLabel; });
  std::vector<Label> part_label(model.parts.size());
  mx = 0;
  for (const Part& p : model.parts) mx = std::max(mx, p.label);
  for (std::size_t i = 0; i < model.parts.size(); ++i)
    part_label[i] = model.parts[i].label == kNoLabel ? (mx = next_above(mx)) : model.parts[i].label;
  const std::vector<Label>& own_shell = model.shells.label;
  Label max_shell = max_label(own_shell.size(), 0, [&](std::size_t e) { return own_shell[e]; });

  const std::size_t nonfinite = first_row(model.nodes.size(), [&](std::size_t i) {
    return !std::isfinite(model.nodes.x[i]) || !std::isfinite(model.nodes.y[i]) || !std::isfinite(model.nodes.z[i]);
  });
  if (nonfinite < model.nodes.size()) {
    const std::size_t i = nonfinite;
    const double p[3] = {model.nodes.x[i], model.nodes.y[i], model.nodes.z[i]};
    return make_error(ErrorCode::kInvalidArgument,
                      "node " + std::to_string(node_label[i]) + " has a coordinate that is not a finite number (" +
                          non_finite_axes(p) + ")");
  }
  if (options.reference_formatting) {
    for (std::size_t i = 0; i < model.nodes.size(); ++i)
      out += build_card("GRID",
                        {std::to_string(node_label[i]), "", format_real(model.nodes.x[i], 16),
                         format_real(model.nodes.y[i], 16), format_real(model.nodes.z[i], 16)},
                        FieldFormat::kLarge, eol);
  } else {
    append_in_blocks(out, model.nodes.size(), 96, [&](std::string& text, std::size_t i) {
      append_grid_large(text, node_label[i], model.nodes.x[i], model.nodes.y[i], model.nodes.z[i], eol);
    }, true, stream);
  }

  // Shells: labels and checks first (in order), then the cards in blocks.
  const Shells& sh = model.shells;
  const auto live = [&](std::size_t e) { return !(sh.flags[e] & kShellDeleted); };
  const ExportLabels eid =
      ExportLabels::number(own_shell, max_shell, [&](std::size_t e) { return live(e) && own_shell[e] == kNoLabel; });
  const std::size_t bad = first_row(sh.size(), [&](std::size_t e) {
    return live(e) && (sh.part[e] >= model.parts.size() ||
                       std::any_of(sh.nodes[e].begin(), sh.nodes[e].end(),
                                   [&](std::uint32_t n) { return n >= model.nodes.size(); }));
  });
  if (bad < sh.size()) {
    if (sh.part[bad] >= model.parts.size())
      return make_error(ErrorCode::kInvalidArgument, "shell " + std::to_string(sh.label[bad]) + " has no part");
    return make_error(ErrorCode::kInvalidArgument,
                      "shell " + std::to_string(eid[bad]) + " names a node that does not exist");
  }
  const auto shell_values = [&](std::size_t e) {
    ShellValues v;
    v.type = sh.type[e];
    v.eid = eid[e];
    v.pid = part_label[sh.part[e]];
    for (int j = 0; j < 4; ++j) v.corners[j] = node_label[sh.nodes[e][j]];
    if (e < sh.midside.size())
      for (int j = 0; j < 4; ++j) {
        const std::uint32_t n = sh.midside[e][j];
        v.mid[j] = n < model.nodes.size() ? node_label[n] : 0;
      }
    if (e < sh.offset.size()) v.zoffs = sh.offset[e];
    if (e < sh.thickness.size()) v.t = sh.thickness[e];
    return v;
  };
  const auto reference_card = [&](std::string& text, std::size_t e) {
    const ShellValues v = shell_values(e);
    const FieldFormat f = fits_small_field(v) ? FieldFormat::kSmall : FieldFormat::kLarge;
    const ShellType type = fitting_shell_type(v);
    text += build_card(shell_card_name(type), shell_fields(v, type, f), f, eol);
  };
  if (options.reference_formatting) {
    for (std::size_t e = 0; e < sh.size(); ++e)
      if (!(sh.flags[e] & kShellDeleted)) reference_card(out, e);
  } else {
    append_in_blocks(out, sh.size(), 64, [&](std::string& text, std::size_t e) {
      if (sh.flags[e] & kShellDeleted) return;
      const ShellValues v = shell_values(e);
      const ShellType type = fitting_shell_type(v);
      // The common card (first order, no offset, no corner thickness) without temporaries.
      const bool plain = (type == ShellType::kQuad4 || type == ShellType::kTria3) && std::isnan(v.zoffs) &&
                         std::isnan(v.t[0]) && std::isnan(v.t[1]) && std::isnan(v.t[2]) && std::isnan(v.t[3]) &&
                         fits_small_field(v);
      if (plain) append_plain_shell_small(text, type == ShellType::kTria3, v.eid, v.pid, v.corners, eol);
      else reference_card(text, e);
    }, true, stream);
  }

  // A PSHELL per part (as before, parts of other elements too), each naming a MAT1 written
  // below: the source's E, NU, RHO as read (its units), or the MID alone where the model holds
  // no elastic constants.
  const std::vector<std::uint8_t> written(model.parts.size(), 1);
  const ExportMaterialPlan plan = plan_export_materials(model, written, false, "Nastran", false, report.warnings);
  std::size_t no_thickness = 0;
  for (std::size_t i = 0; i < model.parts.size(); ++i) {
    if (!written[i]) continue;
    const Part& p = model.parts[i];
    if (!std::isfinite(p.thickness)) ++no_thickness;
    out += build_card("PSHELL",
                      {std::to_string(part_label[i]), std::to_string(plan.materials[plan.of_part[i]].id),
                       std::isfinite(p.thickness) ? format_real(p.thickness, 16) : std::string()},
                      FieldFormat::kLarge, eol);
  }
  for (const ExportMaterial& m : plan.materials) {
    const auto real = [](double v) { return std::isfinite(v) ? format_real(v, 8) : std::string(); };
    const auto exact = [](double v) {
      double back = 0;
      return !std::isfinite(v) || (parse_real(format_real(v, 8), back, true) && back == v);
    };
    const bool small = exact(m.youngs_modulus) && exact(m.poisson_ratio) && exact(m.density) &&
                       m.id >= 0 && m.id <= 99999999;
    if (m.carry == MaterialCarry::kNotCarried)
      out += "$ material " + std::to_string(m.id) + ": no elastic constants in the source model, define before a run" + eol;
    else if (m.carry == MaterialCarry::kElasticOnly)
      out += "$ material " + std::to_string(m.id) + ": elastic part only of " + m.keyword + eol;
    if (small)
      out += build_card("MAT1", {std::to_string(m.id), real(m.youngs_modulus), "", real(m.poisson_ratio), real(m.density)},
                        FieldFormat::kSmall, eol);
    else
      out += build_card("MAT1",
                        {std::to_string(m.id), std::isfinite(m.youngs_modulus) ? format_real(m.youngs_modulus, 16) : "", "",
                         std::isfinite(m.poisson_ratio) ? format_real(m.poisson_ratio, 16) : "",
                         std::isfinite(m.density) ? format_real(m.density, 16) : ""},
                        FieldFormat::kLarge, eol);
  }
  if (no_thickness > 0)
    report.warnings.push_back({Severity::kWarning, {}, 0, 0, "PSHELL",
                               std::to_string(no_thickness) + " part(s) have no known thickness; their PSHELL T is blank"});

  if (model.others.size() > 0)
    report.warnings.push_back(
        Diagnostic{Severity::kWarning,
                   {},
                   0,
                   0,
                   {},
                   std::to_string(model.others.size()) +
                       " elements other than shells (beams, springs, rigid elements, solids, "
                       "masses ...) are not exported"});
  if (!options.trailer.empty()) {
    out += options.trailer;
    if (out.back() != '\n') out += eol;
  }
  out += "ENDDATA" + eol;
  return out;
}

}  // namespace mw::io::nastran
