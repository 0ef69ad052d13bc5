// `meshwright info DECK [--json] [--format NAME]`: what a deck holds (nodes, shells, parts,
// other elements, bounding box) and what its shell topology looks like (free edges and loops,
// non-manifold and orientation-inconsistent edges, connected pieces).
//
// Exit status: 0 when the deck loaded, 2 when it could not be read or the arguments are bad.
// info reports no status 1: every finding it prints (free edges, T-joints, flipped normals)
// is a property of real crash decks, not a failure; judging them is `check`'s job.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "editor/cli/cli_json.h"
#include "core/edit/document.h"
#include "core/topology/topology.h"
#include "editor/cli/cli_checks.h"
#include "editor/cli/cli_common.h"

namespace mw::cli {

namespace {

struct InfoOptions {
  std::string deck;
  std::string format;
  std::string json;  // --json target: "-" is stdout, empty is the text summary
};

struct PartRow {
  Label label = kNoLabel;  // kNoLabel: shells whose part index names no part
  std::string title;
  double thickness = std::numeric_limits<double>::quiet_NaN();
  std::size_t shells = 0;
  std::size_t others = 0;  // other elements (solids, beams, ...) of the part
};

struct IncludeRow {
  std::string name;  // as written in the including file
  std::string path;  // as opened
  std::string included_from;
  int line = 0;
};

// Everything `info` prints, gathered once so the text and JSON forms cannot disagree.
struct DeckSummary {
  std::string file, format;
  std::size_t nodes = 0, unused_nodes = 0;
  std::size_t shells = 0, quads = 0, trias = 0, second_order = 0, deleted_shells = 0;
  std::vector<PartRow> parts;
  std::size_t other_total = 0;
  std::vector<std::pair<std::string, std::size_t>> other_by_kind;
  BoundingBox bbox;
  std::size_t edges = 0, boundary_edges = 0, boundary_loops = 0, non_manifold_edges = 0;
  std::size_t inconsistent_edges = 0, pieces = 0;
  std::vector<IncludeRow> includes;
  Diagnostics warnings;
  double load_ms = 0, topology_ms = 0;
};

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void count_elements(const Model& m, DeckSummary& s) {
  s.nodes = m.nodes.size();
  std::vector<std::uint8_t> used(m.nodes.size(), 0);
  std::vector<std::size_t> per_part(m.parts.size() + 1, 0);  // last: no valid part
  for (std::size_t e = 0; e < m.shells.size(); ++e) {
    if (m.shells.flags[e] & kShellDeleted) {
      ++s.deleted_shells;
      continue;
    }
    ++s.shells;
    ++(m.shells.is_triangle(e) ? s.trias : s.quads);
    s.second_order += is_second_order(m.shells.type[e]);
    for (const std::uint32_t n : m.shells.nodes[e]) used[n] = 1;
    if (!m.shells.midside.empty())
      for (const std::uint32_t n : m.shells.midside[e])
        if (n != kNoIndex) used[n] = 1;
    const std::uint32_t p = m.shells.part[e];
    ++per_part[p < m.parts.size() ? p : m.parts.size()];
  }
  for (const std::uint32_t n : m.others.nodes)
    if (n < used.size()) used[n] = 1;
  for (const std::uint8_t u : used) s.unused_nodes += !u;

  std::vector<std::size_t> others_per_part(m.parts.size() + 1, 0);
  for (const std::uint32_t p : m.others.part) ++others_per_part[p < m.parts.size() ? p : m.parts.size()];
  for (std::size_t p = 0; p < m.parts.size(); ++p)
    s.parts.push_back(
        {m.parts[p].label, m.parts[p].title, m.parts[p].thickness, per_part[p], others_per_part[p]});
  // Shells whose part index names no part: one row, so the table still adds up.
  if (per_part.back() > 0) s.parts.push_back({kNoLabel, "(no part)", std::nan(""), per_part.back(), 0});

  s.other_total = m.others.size();
  std::vector<std::size_t> per_kind(m.others.kind_names.size(), 0);
  for (const std::uint16_t k : m.others.kind) ++per_kind[k];
  for (std::size_t k = 0; k < per_kind.size(); ++k)
    if (per_kind[k] > 0) s.other_by_kind.emplace_back(m.others.kind_names[k], per_kind[k]);
  s.bbox = m.bounding_box();
}

DeckSummary summarize(const std::string& file, edit::Document& doc, double load_ms) {
  const io::Deck& deck = doc.deck();
  DeckSummary s;
  s.file = file;
  s.format = io::format_name(deck.source.format);
  s.load_ms = load_ms;
  count_elements(deck.model, s);

  const auto t0 = std::chrono::steady_clock::now();
  const Topology& topo = doc.topology();
  s.topology_ms = ms_since(t0);
  s.edges = topo.edge_count();
  s.boundary_edges = topo.boundary_edges.size();
  s.non_manifold_edges = topo.non_manifold_edges.size();
  s.inconsistent_edges = topo.inconsistent_edges.size();
  s.boundary_loops = count_boundary_loops(topo, deck.model.nodes.size());
  s.pieces = count_shell_components(deck.model, topo);

  const std::vector<io::SourceFile>& files = deck.source.files;
  for (std::size_t i = 1; i < files.size(); ++i) {
    const io::SourceFile& f = files[i];
    const bool has_parent = f.parent >= 0 && static_cast<std::size_t>(f.parent) < files.size();
    s.includes.push_back(
        {f.include_name, f.path.string(),
         has_parent ? files[static_cast<std::size_t>(f.parent)].path.string() : std::string(),
         f.include_line});
  }
  s.warnings = deck.warnings;
  return s;
}

std::string label_text(Label l) { return l == kNoLabel ? "-" : std::to_string(l); }

// %g keeps thicknesses and coordinates short without hiding digits that matter (6 significant).
std::string number_text(double v) {
  if (std::isnan(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void print_text(const DeckSummary& s, std::ostream& out) {
  out << "file                " << s.file << "\n";
  out << "format              " << s.format << "\n";
  out << "nodes               " << s.nodes << " (" << s.unused_nodes << " used by no element)\n";
  out << "shells              " << s.shells << ": " << s.quads << " quads, " << s.trias << " triangles";
  if (s.second_order > 0) out << " (" << s.second_order << " second-order, counted by corners)";
  if (s.deleted_shells > 0) out << "; " << s.deleted_shells << " deleted";
  out << "\n";

  out << "parts               " << s.parts.size() << "\n";
  if (!s.parts.empty()) {
    char line[160];
    std::snprintf(line, sizeof line, "  %12s %12s %10s %10s  %s\n", "label", "thickness", "shells", "others",
                  "title");
    out << line;
    for (const PartRow& p : s.parts) {
      std::snprintf(line, sizeof line, "  %12s %12s %10zu %10zu  ", label_text(p.label).c_str(),
                    number_text(p.thickness).c_str(), p.shells, p.others);
      out << line << p.title << "\n";
    }
  }

  out << "other elements      " << s.other_total;
  for (std::size_t i = 0; i < s.other_by_kind.size(); ++i)
    out << (i == 0 ? ": " : ", ") << s.other_by_kind[i].second << " " << s.other_by_kind[i].first;
  out << "\n";

  if (s.bbox.empty) {
    out << "bounding box        empty\n";
  } else {
    out << "bounding box        (deck length unit)\n";
    const char* names[3] = {"min ", "max ", "size"};
    for (int r = 0; r < 3; ++r) {
      out << "  " << names[r];
      for (int k = 0; k < 3; ++k) {
        const double v = r == 0 ? s.bbox.min[k] : r == 1 ? s.bbox.max[k] : s.bbox.max[k] - s.bbox.min[k];
        char cell[32];
        std::snprintf(cell, sizeof cell, " %14s", number_text(v).c_str());
        out << cell;
      }
      out << "\n";
    }
  }

  out << "edges               " << s.edges << "\n";
  out << "boundary edges      " << s.boundary_edges << " in " << s.boundary_loops << " loops\n";
  out << "non-manifold edges  " << s.non_manifold_edges << "\n";
  out << "inconsistent edges  " << s.inconsistent_edges << " (neighbour shells with flipped normals)\n";
  out << "connected pieces    " << s.pieces << "\n";
  out << "includes            " << s.includes.size() << "\n";
  for (const IncludeRow& inc : s.includes)
    out << "  " << inc.path << " (from " << inc.included_from << ":" << inc.line << ")\n";
  out << "warnings            " << s.warnings.size() << (s.warnings.empty() ? "" : " (listed on stderr)")
      << "\n";
  char times[96];
  std::snprintf(times, sizeof times, "time                load %.1f ms, topology %.1f ms\n", s.load_ms,
                s.topology_ms);
  out << times;
}

nlohmann::ordered_json number_or_null(double v) {
  return std::isnan(v) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(v);
}

nlohmann::ordered_json to_json(const DeckSummary& s) {
  using Json = nlohmann::ordered_json;
  Json j;
  j["file"] = s.file;
  j["format"] = s.format;
  j["nodes"] = s.nodes;
  j["unused_nodes"] = s.unused_nodes;
  j["shells"] = s.shells;
  j["quads"] = s.quads;
  j["trias"] = s.trias;
  j["second_order"] = s.second_order;
  j["deleted_shells"] = s.deleted_shells;
  j["parts"] = Json::array();
  for (const PartRow& p : s.parts)
    j["parts"].push_back({{"label", p.label == kNoLabel ? Json(nullptr) : Json(p.label)},
                          {"title", p.title},
                          {"thickness", number_or_null(p.thickness)},
                          {"shells", p.shells},
                          {"other_elements", p.others}});
  Json by_kind = Json::object();
  for (const auto& [name, count] : s.other_by_kind) by_kind[name] = count;
  j["other_elements"] = {{"total", s.other_total}, {"by_kind", by_kind}};
  j["bbox"] = s.bbox.empty ? Json(nullptr) : Json{{"min", s.bbox.min}, {"max", s.bbox.max}};
  j["length_unit"] = "deck length unit";
  j["edges"] = s.edges;
  j["boundary_edges"] = s.boundary_edges;
  j["boundary_loops"] = s.boundary_loops;
  j["non_manifold_edges"] = s.non_manifold_edges;
  j["inconsistent_edges"] = s.inconsistent_edges;
  j["pieces"] = s.pieces;
  j["includes"] = Json::array();
  for (const IncludeRow& inc : s.includes)
    j["includes"].push_back(
        {{"name", inc.name}, {"path", inc.path}, {"included_from", inc.included_from}, {"line", inc.line}});
  j["warnings"] = Json::array();
  for (const Diagnostic& w : s.warnings)
    j["warnings"].push_back({{"file", w.file},
                             {"line", w.line},
                             {"column", w.column},
                             {"keyword", w.keyword},
                             {"message", w.message},
                             {"text", w.to_string()}});
  j["time_ms"] = {{"load", s.load_ms}, {"topology", s.topology_ms}};
  return j;
}

int run_info(const InfoOptions& opt) {
  reserve_stdout_for_json(opt.json);
  const auto t0 = std::chrono::steady_clock::now();
  std::optional<edit::Document> doc = open_document(opt.deck, opt.format);
  if (!doc) return kExitBadInput;
  const DeckSummary s = summarize(opt.deck, *doc, ms_since(t0));
  print_warnings(s.warnings);
  // Deck titles are often Latin-1, not UTF-8: emit_json replaces what JSON cannot carry.
  if (!opt.json.empty() && !emit_json(opt.json, to_json(s), output_policy({&doc->deck()}))) return kExitBadInput;
  print_text(s, std::cout);
  return kExitOk;
}

}  // namespace

Command add_info_command(CLI::App& root) {
  auto opt = std::make_shared<InfoOptions>();
  Command c;
  c.app = root.add_subcommand("info",
                              "Summarise a deck: counts, parts, bounding box, free and non-manifold edges");
  c.app->add_option("deck", opt->deck, "Deck file (main file; includes are followed)")->required()->check(non_empty());
  add_json_option(c.app, opt->json, "the summary");
  c.app->add_option("--format", opt->format,
                    "Deck format when the extension does not tell: lsdyna, radioss, nastran, abaqus")
      ->check(non_empty());
  add_input_options(c.app);
  add_output_options(c.app);  // for --json=PATH
  c.run = [opt] { return run_info(*opt); };
  return c;
}

}  // namespace mw::cli
