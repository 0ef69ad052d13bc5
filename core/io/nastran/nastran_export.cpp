// A fresh Nastran bulk data deck from a model (conversion from another format): GRID in large
// field (16 significant characters), shell cards of the model's types, one PSHELL per part
// and a MAT1 for every material the parts name (placeholder steel values, since the model
// holds no material data), then ENDDATA.
#include <algorithm>
#include <cmath>
#include <set>

#include "core/io/format_api.h"
#include "core/io/nastran/nastran_format.h"
#include "core/io/nastran/nastran_parse.h"
#include "core/io/nastran/nastran_shell_fields.h"
#include "core/io/text_fields.h"

namespace mw::io::nastran {

namespace {


// Placeholder linear-elastic steel in the tonne-mm-s system crash decks use.
constexpr const char* kPlaceholderE = "210000.";
constexpr const char* kPlaceholderNu = ".3";
constexpr const char* kPlaceholderRho = "7.85-9";

Label next_above(Label current_max) { return current_max < 0 ? 1 : current_max + 1; }

}  // namespace

Result<std::string> export_text(const Model& model, const ExportOptions& options, WriteReport& report) {
  const std::string eol = "\n";
  std::string out;
  out.reserve(model.nodes.size() * 90 + model.shells.size() * 60 + 256);
  out += "$ " + options.title + eol;
  out += "BEGIN BULK" + eol;

  // Labels for entities made in Meshwright (kNoLabel): above the largest in use.
  std::vector<Label> node_label = model.nodes.label;
  Label mx = 0;
  for (Label l : node_label) mx = std::max(mx, l);
  for (Label& l : node_label)
    if (l == kNoLabel) l = mx = next_above(mx);
  std::vector<Label> part_label(model.parts.size());
  mx = 0;
  for (const Part& p : model.parts) mx = std::max(mx, p.label);
  for (std::size_t i = 0; i < model.parts.size(); ++i)
    part_label[i] = model.parts[i].label == kNoLabel ? (mx = next_above(mx)) : model.parts[i].label;
  Label max_shell = 0;
  for (Label l : model.shells.label) max_shell = std::max(max_shell, l);

  for (std::size_t i = 0; i < model.nodes.size(); ++i) {
    const double p[3] = {model.nodes.x[i], model.nodes.y[i], model.nodes.z[i]};
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      return make_error(ErrorCode::kInvalidArgument,
                        "node " + std::to_string(node_label[i]) + " has a coordinate that is not a finite number (" +
                            non_finite_axes(p) + ")");
    out += build_card("GRID",
                      {std::to_string(node_label[i]), "", format_real(p[0], 16), format_real(p[1], 16),
                       format_real(p[2], 16)},
                      FieldFormat::kLarge, eol);
  }

  for (std::size_t e = 0; e < model.shells.size(); ++e) {
    if (model.shells.flags[e] & kShellDeleted) continue;
    const std::uint32_t part = model.shells.part[e];
    if (part >= model.parts.size())
      return make_error(ErrorCode::kInvalidArgument,
                        "shell " + std::to_string(model.shells.label[e]) + " has no part");
    ShellValues v;
    v.type = model.shells.type[e];
    v.eid = model.shells.label[e] == kNoLabel ? (max_shell = next_above(max_shell)) : model.shells.label[e];
    v.pid = part_label[part];
    for (int j = 0; j < 4; ++j) {
      const std::uint32_t n = model.shells.nodes[e][j];
      if (n >= model.nodes.size())
        return make_error(ErrorCode::kInvalidArgument,
                          "shell " + std::to_string(v.eid) + " names a node that does not exist");
      v.corners[j] = node_label[n];
    }
    if (e < model.shells.midside.size())
      for (int j = 0; j < 4; ++j) {
        const std::uint32_t n = model.shells.midside[e][j];
        v.mid[j] = n < model.nodes.size() ? node_label[n] : 0;
      }
    if (e < model.shells.offset.size()) v.zoffs = model.shells.offset[e];
    if (e < model.shells.thickness.size()) v.t = model.shells.thickness[e];
    const FieldFormat f = fits_small_field(v) ? FieldFormat::kSmall : FieldFormat::kLarge;
    const ShellType type = fitting_shell_type(v);
    out += build_card(shell_card_name(type), shell_fields(v, type, f), f, eol);
  }

  // Every part gets a PSHELL; parts without a material share one placeholder MAT1.
  std::set<Label> materials;
  Label max_mat = 0;
  bool need_placeholder = false;
  for (const Part& p : model.parts) {
    if (p.material == kNoLabel) {
      need_placeholder = true;
    } else {
      materials.insert(p.material);
      max_mat = std::max(max_mat, p.material);
    }
  }
  const Label placeholder = next_above(max_mat);
  for (std::size_t i = 0; i < model.parts.size(); ++i) {
    const Part& p = model.parts[i];
    const Label mid = p.material == kNoLabel ? placeholder : p.material;
    out += build_card("PSHELL",
                      {std::to_string(part_label[i]), std::to_string(mid),
                       std::isfinite(p.thickness) ? format_real(p.thickness, 16) : std::string()},
                      FieldFormat::kLarge, eol);
  }
  if (need_placeholder) materials.insert(placeholder);
  for (Label m : materials)
    out += build_card("MAT1", {std::to_string(m), kPlaceholderE, "", kPlaceholderNu, kPlaceholderRho},
                      FieldFormat::kSmall, eol);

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
