// Nastran bulk data reader: scan (nastran_scan) -> parse blocks of cards, in parallel when
// asked (nastran_parse) -> merge in card order and resolve labels, properties and coordinate
// systems (here). The merge never depends on how blocks were scheduled, so the model is the
// same for any thread count.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <span>
#include <utility>
#include <unordered_map>

#include "core/base/fresh_storage.h"
#include "core/io/format_api.h"
#include "core/io/nastran/nastran_parse.h"
#include "core/io/nastran/nastran_resolve.h"
#include "core/io/nastran/nastran_scan.h"
#include "core/io/text_fields.h"
#include "core/model/labels.h"

namespace mw::io::nastran {

namespace {

constexpr std::size_t kBlockCards = 2048;
constexpr std::size_t kMaxFiles = std::size_t{1} << 16;  // file indices CardRef can hold
constexpr std::size_t kMaxUndefinedPropertyWarnings = 10;
constexpr std::size_t kMaxLabelsInError = 20;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <class F>
void for_each_index(std::size_t n, bool parallel, F&& f) {
  if (parallel && n > 4096) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i < r.end(); ++i) f(i);
                      });
  } else {
    for (std::size_t i = 0; i < n; ++i) f(i);
  }
}

std::string_view ltrim_dollar(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size() && (s[i] == '$' || s[i] == ' ' || s[i] == '\t')) ++i;
  return s.substr(i);
}

// Property name from the comment a pre-processor writes just above the card: HyperMesh
// `$HMNAME PROP  6"name"`, Femap `$ Femap ... Property 3 : name`, Patran `$ ... region : name`.
std::string property_title(std::string_view text, std::uint64_t begin) {
  std::uint64_t end = begin;  // start of the line below the one looked at
  for (int n = 0; n < 3 && end > 0; ++n) {
    const std::uint64_t stop = end - 1;  // the '\n' ending the line above
    const std::size_t nl = stop == 0 ? std::string_view::npos : text.rfind('\n', stop - 1);
    const std::uint64_t start = nl == std::string_view::npos ? 0 : nl + 1;
    std::string_view line = text.substr(start, stop - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty() || line[0] != '$') break;
    if (istarts_with(line, "$HMNAME PROP")) {
      const std::size_t q1 = line.find('"');
      const std::size_t q2 = q1 == std::string_view::npos ? q1 : line.find('"', q1 + 1);
      if (q2 != std::string_view::npos) return std::string(line.substr(q1 + 1, q2 - q1 - 1));
    }
    const std::string_view body = ltrim_dollar(line);
    const std::size_t colon = body.find(" : ");
    if (colon != std::string_view::npos &&
        (body.find("Property") != std::string_view::npos || body.find("region") != std::string_view::npos))
      return std::string(trim(body.substr(colon + 3)));
    end = start;
  }
  return {};
}

template <class... V>
void release(V&... v) {
  ((v = std::decay_t<decltype(v)>{}), ...);
}

// The rows of GRID and shell cards that are not the model's own arrays: kept until the
// labels are resolved.
struct MeshTemp {
  std::vector<Label> node_cp;                   // CP as read (kNoLabel: blank)
  std::vector<Label> shell_pid;                 // PID
  std::vector<std::uint8_t> shell_tflag;        // TFLAG == 1
};

class Assembler {
 public:
  Assembler(Deck& deck, std::span<const CardSpan> cards, std::vector<ParsedBlock>& blocks, MeshTemp& temp,
            bool parallel)
      : deck_(deck), files_(deck.source.files), cards_(cards), blocks_(blocks), temp_(temp), parallel_(parallel) {}

  Status run() {
    Status s = nodes();
    if (!s) return s;
    s = coordinates();
    if (!s) return s;
    s = properties();
    if (!s) return s;
    s = shells();
    if (!s) return s;
    s = others();
    if (!s) return s;
    return element_ids();
  }

 private:
  const CardSpan& span(std::uint32_t card) const { return cards_[card]; }
  // The card of GRID row `row` (kind 1) or shell row `row` (kind 2), for messages: its block's
  // cards counted (rows are in card order; a block holds kBlockCards cards).
  std::uint32_t card_of_row(int kind, std::size_t row) const {
    const auto first = [&](const ParsedBlock& b) { return kind == 1 ? b.node_first : b.shell_first; };
    std::size_t b = static_cast<std::size_t>(
        std::upper_bound(blocks_.begin(), blocks_.end(), row,
                         [&](std::size_t r, const ParsedBlock& x) { return r < first(x); }) -
        blocks_.begin());
    b = b == 0 ? 0 : b - 1;
    std::size_t k = first(blocks_[b]);
    for (std::size_t i = b * kBlockCards; i < cards_.size(); ++i)
      if (mesh_row_kind(cards_[i].code) == kind && k++ == row) return static_cast<std::uint32_t>(i);
    return 0;  // not reached: every row has its card
  }
  std::uint32_t node_card(std::size_t i) const { return card_of_row(1, i); }
  // Corner labels of shell row `e` while sh.nodes still holds labels (MeshRows::shell_nodes).
  std::array<Label, 4> corner_labels(std::size_t e) const {
    const std::array<std::uint32_t, 4>& c = deck_.model.shells.nodes[e];
    if (c[0] != kWideCorner) return {Label{c[0]}, Label{c[1]}, Label{c[2]}, Label{c[3]}};
    for (const ParsedBlock* b : wide_blocks_) {
      const auto& w = b->wide_corners;
      auto it = std::lower_bound(w.begin(), w.end(), e, [](const auto& x, std::size_t row) { return x.first < row; });
      if (it != w.end() && it->first == e) return it->second;
    }
    return {kNoLabel, kNoLabel, kNoLabel, kNoLabel};  // not reached: a wide row is listed
  }
  std::uint32_t shell_card(std::size_t e) const { return card_of_row(2, e); }
  std::string card_name(std::uint32_t card) const {
    char buf[16];
    return std::string(card_name_of(line_at(files_[span(card).file].view(), span(card).begin).text, buf));
  }
  Error card_error(ErrorCode code, std::string message, std::uint32_t card) const {
    return make_error(code, std::move(message), files_[span(card).file].path.string(),
                      static_cast<int>(span(card).line), 1, card_name(card));
  }
  Error duplicate_error(const std::string& what, Label label, std::uint32_t first_card,
                        std::uint32_t later_card) const {
    Error e = card_error(ErrorCode::kDuplicate, what + " " + std::to_string(label) + " is defined twice",
                         later_card);
    e.details.push_back("first: " + card_name(first_card) + " at " + card_location(files_, span(first_card)));
    e.details.push_back("again: " + card_name(later_card) + " at " + card_location(files_, span(later_card)));
    return e;
  }

  Status nodes() {
    Nodes& nd = deck_.model.nodes;
    const std::size_t n = nd.label.size();
    // GRDSET gives the CP of grids that leave it blank.
    Label default_cp = 0;
    for (const ParsedBlock& b : blocks_)
      if (!b.grdset_cp.empty() && !grdset_seen_) {
        default_cp = b.grdset_cp.front().first;
        grdset_seen_ = true;
      }
    for (Label& cp : temp_.node_cp)
      if (cp == kNoLabel) cp = default_cp;
    node_map_.build(nd.label);
    if (!node_map_.duplicates().empty()) {
      const auto [label, later] = node_map_.duplicates().front();
      return duplicate_error("GRID", label, node_card(node_map_.find(label)), node_card(later));
    }
    assign_fresh(nd.flags, n, std::uint8_t{0});
    return ok_status();
  }

  Status coordinates() {
    std::vector<ParsedBlock::Coord> coords;
    for (const ParsedBlock& b : blocks_) coords.insert(coords.end(), b.coords.begin(), b.coords.end());
    Nodes& nd = deck_.model.nodes;
    const std::vector<Label>& cp = temp_.node_cp;
    RawGrids grids{cp.data(), nd.x.data(), nd.y.data(), nd.z.data(), &node_map_};
    LabelMap cid_map;
    Status s =
        resolve_coordinate_systems(coords, grids, files_, cards_, deck_.source.coordinate_systems, cid_map);
    if (!s) return s;
    const std::size_t n = nd.label.size();
    bool any_local = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (cp[i] == 0) continue;
      any_local = true;
      if (cid_map.find(cp[i]) == kNoIndex)
        return card_error(ErrorCode::kReference,
                          "GRID " + std::to_string(nd.label[i]) + " is given in coordinate system " +
                              std::to_string(cp[i]) + " (CP), which no CORDxx card defines",
                          node_card(i));
    }
    if (!any_local) return ok_status();  // the rows hold basic coordinates already
    deck_.source.node_cs.assign(n, kNoIndex);
    const std::vector<CoordinateSystem>& systems = deck_.source.coordinate_systems;
    for_each_index(n, parallel_, [&](std::size_t i) {
      if (cp[i] == 0) return;
      const std::uint32_t c = cid_map.find(cp[i]);
      deck_.source.node_cs[i] = c;
      const Vec3 p = to_basic(systems[c], Vec3{nd.x[i], nd.y[i], nd.z[i]});
      nd.x[i] = p[0];
      nd.y[i] = p[1];
      nd.z[i] = p[2];
    });
    // Finite fields can still leave the range of a double through a local system (radius
    // 1e300 in a rotated system); the card is at fault, not a later export of the node.
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(nd.x[i]) || !std::isfinite(nd.y[i]) || !std::isfinite(nd.z[i]))
        return card_error(ErrorCode::kParse,
                          "GRID " + std::to_string(nd.label[i]) + " given in coordinate system " +
                              std::to_string(cp[i]) + " lies beyond the range of a double in basic",
                          node_card(i));
    return ok_status();
  }

  Status properties() {
    std::vector<Part>& parts = deck_.model.parts;
    for (const ParsedBlock& b : blocks_) {
      for (const ParsedBlock::Property& p : b.properties) {
        auto [it, fresh] = part_of_pid_.emplace(p.pid, static_cast<std::uint32_t>(parts.size()));
        if (!fresh) return duplicate_error("property", p.pid, part_card_[it->second], p.card);
        Part part;
        part.label = p.pid;
        part.section = p.pid;
        part.material = p.mid;
        part.thickness = p.thickness;
        part.title = property_title(files_[span(p.card).file].view(), span(p.card).begin);
        parts.push_back(std::move(part));
        part_card_.push_back(p.card);
      }
    }
    return ok_status();
  }

  // Part index of a shell property id; an undefined property gets a part (thickness unknown).
  // `shell`: the row of the shell naming it.
  std::uint32_t part_for(Label pid, std::size_t shell) {
    if (pid == last_pid_) return last_part_;
    auto it = part_of_pid_.find(pid);
    std::uint32_t idx = 0;
    if (it != part_of_pid_.end()) {
      idx = it->second;
    } else {
      idx = static_cast<std::uint32_t>(deck_.model.parts.size());
      Part part;
      part.label = pid;
      deck_.model.parts.push_back(part);
      part_of_pid_.emplace(pid, idx);
      part_card_.push_back(0);  // read only for properties' duplicates, found before shells
      undefined_.push_back({pid, shell});
    }
    last_pid_ = pid;
    last_part_ = idx;
    return idx;
  }

  Status shells() {
    bool any_t = false, any_z = false, any_mid = false;
    for (const ParsedBlock& b : blocks_) {
      any_t = any_t || b.any_t;
      any_z = any_z || b.any_zoffs;
      any_mid = any_mid || b.any_mid;
    }
    Shells& sh = deck_.model.shells;
    const std::size_t n = sh.label.size();
    for (const ParsedBlock& b : blocks_)
      if (!b.wide_corners.empty()) wide_blocks_.push_back(&b);
    std::vector<std::array<Label, 4>> mid_labels;
    if (any_mid) mid_labels.reserve(n);
    if (any_t) sh.thickness.reserve(n);
    if (any_z) sh.offset.reserve(n);
    resize_fresh(sh.part, n);
    for (std::size_t e = 0; e < n; ++e) sh.part[e] = part_for(temp_.shell_pid[e], e);
    // A block without mid-side grids, corner thicknesses or offsets has no rows of them.
    for (ParsedBlock& b : blocks_) {
      const std::size_t bn = b.shells;
      if (any_mid) {
        if (b.any_mid) mid_labels.insert(mid_labels.end(), b.shell_mid.begin(), b.shell_mid.end());
        else mid_labels.insert(mid_labels.end(), bn, std::array<Label, 4>{0, 0, 0, 0});
      }
      if (any_t) {
        if (b.any_t) sh.thickness.insert(sh.thickness.end(), b.shell_t.begin(), b.shell_t.end());
        else sh.thickness.insert(sh.thickness.end(), bn, std::array<double, 4>{kNaN, kNaN, kNaN, kNaN});
      }
      if (any_z) {
        if (b.any_zoffs) sh.offset.insert(sh.offset.end(), b.shell_zoffs.begin(), b.shell_zoffs.end());
        else sh.offset.insert(sh.offset.end(), bn, kNaN);
      }
      release(b.shell_mid, b.shell_t, b.shell_zoffs);
    }
    release(temp_.shell_pid);
    assign_fresh(sh.flags, n, std::uint8_t{0});
    if (any_mid) sh.midside.resize(n);
    // sh.nodes holds the corner labels (MeshRows): each row becomes indices once all four
    // corners (and mid-side grids) are found; the first row that names an undefined grid
    // keeps its labels for the error.
    std::atomic<std::size_t> first_missing{n};
    for_each_index(n, parallel_, [&](std::size_t e) {
      const std::array<Label, 4> lab = corner_labels(e);
      std::array<std::uint32_t, 4> idx;
      bool found = true;
      for (int j = 0; j < 4; ++j) {
        idx[j] = node_map_.find(lab[j]);
        found = found && (idx[j] != kNoIndex || (j == 3 && lab[3] == lab[2]));
      }
      if (any_mid)
        for (int j = 0; j < 4; ++j) {
          sh.midside[e][j] = mid_labels[e][j] == 0 ? kNoIndex : node_map_.find(mid_labels[e][j]);
          found = found && (mid_labels[e][j] == 0 || sh.midside[e][j] != kNoIndex);
        }
      if (found) {
        sh.nodes[e] = idx;
        return;
      }
      std::size_t seen = first_missing.load(std::memory_order_relaxed);
      while (e < seen && !first_missing.compare_exchange_weak(seen, e, std::memory_order_relaxed)) {
      }
    });
    // A shell naming an undefined grid: the first such card, with all of its missing labels.
    if (const std::size_t e = first_missing.load(); e < n) {
      const std::array<Label, 4> lab = corner_labels(e);
      std::vector<Label> missing;
      for (int j = 0; j < 4; ++j) {
        if (node_map_.find(lab[j]) == kNoIndex && (j < 3 || lab[3] != lab[2])) missing.push_back(lab[j]);
        if (any_mid && mid_labels[e][j] != 0 && sh.midside[e][j] == kNoIndex) missing.push_back(mid_labels[e][j]);
      }
      return missing_grids_error(sh.label[e], missing, shell_card(e));
    }
    release(wide_blocks_);
    // TFLAG = 1: corner thicknesses are fractions of the property thickness.
    std::size_t relative_unknown = kNoIndex;  // the first such shell, for the warning's place
    if (any_t) {
      for (std::size_t e = 0; e < n; ++e) {
        if (!temp_.shell_tflag[e]) continue;
        const double t = deck_.model.parts[sh.part[e]].thickness;
        for (double& c : sh.thickness[e]) c = std::isnan(t) ? kNaN : c * t;
        if (std::isnan(t) && relative_unknown == kNoIndex) relative_unknown = e;
      }
    }
    if (relative_unknown != kNoIndex) {
      const CardSpan& at = span(shell_card(relative_unknown));
      deck_.warnings.push_back(
          Diagnostic{Severity::kWarning, files_[at.file].path.string(), static_cast<int>(at.line), 1, "TFLAG",
                     "relative corner thicknesses (TFLAG=1) on a property without thickness "
                     "are left unknown"});
    }
    undefined_property_warnings();
    return ok_status();
  }

  Error missing_grids_error(Label element, const std::vector<Label>& missing, std::uint32_t card) const {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < kMaxLabelsInError; ++i)
      list += (i ? ", " : "") + std::to_string(missing[i]);
    Error e =
        card_error(ErrorCode::kReference,
                   "element " + std::to_string(element) + " names GRIDs that are not defined: " + list, card);
    for (std::size_t i = 0; i < missing.size() && i < kMaxLabelsInError; ++i)
      e.details.push_back("missing GRID " + std::to_string(missing[i]));
    return e;
  }

  void undefined_property_warnings() {
    for (std::size_t i = 0; i < undefined_.size() && i < kMaxUndefinedPropertyWarnings; ++i) {
      const Label pid = undefined_[i].first;
      const std::uint32_t card = shell_card(undefined_[i].second);
      deck_.warnings.push_back(
          Diagnostic{Severity::kWarning, files_[span(card).file].path.string(),
                     static_cast<int>(span(card).line), 1, card_name(card),
                     "property " + std::to_string(pid) +
                         " is not defined (no PSHELL/PCOMP); its part has no thickness"});
    }
    if (undefined_.size() > kMaxUndefinedPropertyWarnings)
      deck_.warnings.push_back(Diagnostic{Severity::kWarning,
                                          files_[0].path.string(),
                                          0,
                                          0,
                                          {},
                                          std::to_string(undefined_.size() - kMaxUndefinedPropertyWarnings) +
                                              " more properties named by shells are not defined"});
  }

  Status others() {
    OtherElements& o = deck_.model.others;
    std::vector<std::uint32_t> idx;
    for (const ParsedBlock& b : blocks_) {
      for (std::size_t i = 0; i < b.other_label.size(); ++i) {
        idx.clear();
        std::vector<Label> missing;
        for (std::uint32_t j = b.other_begin[i]; j < b.other_begin[i + 1]; ++j) {
          const std::uint32_t n = node_map_.find(b.other_nodes[j]);
          if (n == kNoIndex) missing.push_back(b.other_nodes[j]);
          idx.push_back(n);
        }
        if (!missing.empty()) return missing_grids_error(b.other_label[i], missing, b.other_card[i]);
        o.add(b.other_label[i], o.kind_index(std::string(b.other_kind[i])), kNoIndex, idx);
        other_group_.push_back(b.other_group[i]);
        other_card_.push_back(b.other_card[i]);
      }
    }
    return ok_status();
  }

  // Element ids are unique among elements (shells, beams, springs, solids), among masses and
  // among rigid elements.
  Status element_ids() {
    const std::vector<Label>& shell_labels = deck_.model.shells.label;
    const std::size_t ns = shell_labels.size();
    for (IdGroup g : {IdGroup::kElement, IdGroup::kMass, IdGroup::kRigid}) {
      // Element ids: the shells' labels, then the other elements' (copied only when there are any).
      const bool with_shells = g == IdGroup::kElement;
      std::vector<Label> labels;
      std::vector<std::uint32_t> cards;  // of the other elements, after the shells
      for (std::size_t i = 0; i < other_group_.size(); ++i) {
        if (other_group_[i] != g) continue;
        labels.push_back(deck_.model.others.label[i]);
        cards.push_back(other_card_[i]);
      }
      if (with_shells && !labels.empty()) labels.insert(labels.begin(), shell_labels.begin(), shell_labels.end());
      const std::size_t shells = with_shells ? ns : 0;
      const auto card = [&](std::size_t i) { return i < shells ? shell_card(i) : cards[i - shells]; };
      LabelMap m;
      m.build(with_shells && labels.empty() ? std::span<const Label>(shell_labels) : std::span<const Label>(labels));
      if (!m.duplicates().empty()) {
        const auto [label, later] = m.duplicates().front();
        return duplicate_error("element", label, card(m.find(label)), card(later));
      }
    }
    return ok_status();
  }

  Deck& deck_;
  const std::vector<SourceFile>& files_;
  std::span<const CardSpan> cards_;
  std::vector<ParsedBlock>& blocks_;
  MeshTemp& temp_;
  bool parallel_;
  bool grdset_seen_ = false;
  std::vector<std::uint32_t> other_card_, part_card_;
  std::vector<IdGroup> other_group_;
  LabelMap node_map_;
  std::vector<const ParsedBlock*> wide_blocks_;  // blocks with wide_corners
  std::unordered_map<Label, std::uint32_t> part_of_pid_;
  std::vector<std::pair<Label, std::size_t>> undefined_;  // (PID, first shell row naming it)
  Label last_pid_ = kNoLabel;
  std::uint32_t last_part_ = 0;
};

}  // namespace

namespace {

// MAT1 cards into Model::materials, completing E, G, NU as MSC Nastran's MAT1 remarks do: one
// of the three blank is computed from E = 2 (1 + NU) G; E and NU both blank or G and NU both
// blank set the blank ones to 0. A blank RHO stays unknown (NaN; Nastran's default is 0).
void add_materials(const std::vector<ParsedBlock>& blocks, Model& model) {
  for (const ParsedBlock& b : blocks) {
    for (const ParsedBlock::Mat1& c : b.materials) {
      double e = c.e, g = c.g, nu = c.nu;
      const bool has_e = !std::isnan(e), has_g = !std::isnan(g), has_nu = !std::isnan(nu);
      if (has_e && has_g && !has_nu) nu = e / (2.0 * g) - 1.0;
      else if (!has_e && has_g && has_nu) e = 2.0 * (1.0 + nu) * g;
      else if (has_e && !has_g && !has_nu) nu = 0.0;
      const std::uint32_t m = model.materials.add(c.mid, "MAT1");
      model.materials.youngs_modulus[m] = e;
      model.materials.poisson_ratio[m] = nu;
      model.materials.density[m] = c.rho;
    }
  }
}

}  // namespace

namespace {

Result<Deck> read_source(SourceFile main, const ReadOptions& options) {
  const std::filesystem::path path = main.path;
  Deck deck;
  deck.source.format = DeckFormat::kNastran;
  deck.source.files.push_back(std::move(main));

  CardBuffer card_buffer;
  std::vector<HashedRange> hashed;  // of a mapped main file, hashed as it was scanned
  Status s = scan_deck(deck.source.files, options, card_buffer, deck.warnings, card_code, &hashed);
  const std::span<const CardSpan> cards = card_buffer.view();
  if (!s) return s.take_error();
  // CardRef keeps the file index in 16 bits: one more file would make node and shell cards
  // point into another file (errors naming the wrong file, edits written into it).
  if (deck.source.files.size() > kMaxFiles) {
    const SourceFile& f = deck.source.files[kMaxFiles];
    return make_error(ErrorCode::kUnsupported,
                      "more than " + std::to_string(kMaxFiles) + " files in one deck (counting repeated includes)",
                      deck.source.files[static_cast<std::size_t>(f.parent)].path.string(), f.include_line, 1,
                      "INCLUDE");
  }
  if (cards.size() >= std::numeric_limits<std::uint32_t>::max())
    return make_error(ErrorCode::kUnsupported, "more than 4e9 bulk data cards", path.string());

  // Blocks of kBlockCards cards: their GRID and shell cards counted, the rows sized, then
  // each block parses straight into its rows (the same rows for any thread count).
  const std::size_t nb = (cards.size() + kBlockCards - 1) / kBlockCards;
  std::vector<ParsedBlock> blocks(nb);
  const auto block_end = [&](std::size_t b) { return std::min(cards.size(), (b + 1) * kBlockCards); };
  const auto for_each_block = [&](std::size_t n, auto&& f) {
    if (options.parallel && n > 1) {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t b = r.begin(); b < r.end(); ++b) f(b);
      });
    } else {
      for (std::size_t b = 0; b < n; ++b) f(b);
    }
  };
  for_each_block(nb, [&](std::size_t b) {
    count_mesh_cards(cards, b * kBlockCards, block_end(b), blocks[b].nodes, blocks[b].shells);
  });
  std::size_t nodes = 0, shells = 0;
  for (ParsedBlock& b : blocks) {
    b.node_first = nodes;
    b.shell_first = shells;
    nodes += std::exchange(b.nodes, 0);
    shells += std::exchange(b.shells, 0);
  }
  Nodes& nd = deck.model.nodes;
  Shells& sh = deck.model.shells;
  MeshTemp temp;
  // Filling fresh arrays is a good part of the work: one array per task.
  for_each_block(12, [&](std::size_t k) {
    switch (k) {
      case 0: resize_fresh(nd.label, nodes); break;
      case 1: resize_fresh(nd.x, nodes); break;
      case 2: resize_fresh(nd.y, nodes); break;
      case 3: resize_fresh(nd.z, nodes); break;
      case 4: resize_fresh(temp.node_cp, nodes); break;
      case 5: resize_fresh(deck.source.node_cards, nodes); break;
      case 6: resize_fresh(sh.label, shells); break;
      case 7: resize_fresh(temp.shell_pid, shells); break;
      case 8: resize_fresh(sh.nodes, shells); break;  // corner labels first (MeshRows)
      case 9: resize_fresh(sh.type, shells); break;
      case 10: resize_fresh(temp.shell_tflag, shells); break;
      default: resize_fresh(deck.source.shell_cards, shells); break;
    }
  });
  const MeshRows rows{nd.label.data(),        nd.x.data(),          nd.y.data(),
                      nd.z.data(),            temp.node_cp.data(),  deck.source.node_cards.data(),
                      sh.label.data(),        temp.shell_pid.data(), sh.nodes.data(),
                      sh.type.data(),         temp.shell_tflag.data(), deck.source.shell_cards.data()};
  for_each_block(nb, [&](std::size_t b) {
    parse_cards(deck.source.files, cards, b * kBlockCards, block_end(b), rows, blocks[b]);
  });
  for (ParsedBlock& b : blocks)
    if (b.error) return std::move(*b.error);
  for (ParsedBlock& b : blocks)
    deck.warnings.insert(deck.warnings.end(), b.warnings.begin(), b.warnings.end());

  Assembler a(deck, cards, blocks, temp, options.parallel);
  s = a.run();
  if (!s) return s.take_error();
  add_materials(blocks, deck.model);
  link_part_materials(deck.model);
  // A mapped main file: hash what was read and check it did not change meanwhile; its pages
  // go back to the page cache.
  for (std::size_t k = 0; k < deck.source.files.size(); ++k)
    if (deck.source.files[k].mapping)
      if (Status st = deck.source.files[k].mapping->seal(k == 0 ? std::move(hashed) : std::vector<HashedRange>{}); !st)
        return st.take_error();
  return deck;
}

}  // namespace

Result<Deck> read(const std::filesystem::path& path, std::string text, const ReadOptions& options) {
  SourceFile main;
  main.path = path;
  main.text = std::move(text);
  return read_source(std::move(main), options);
}

Result<Deck> read_mapped(const std::filesystem::path& path, std::shared_ptr<MappedText> text,
                         const ReadOptions& options) {
  SourceFile main;
  main.path = path;
  main.mapping = std::move(text);
  return read_source(std::move(main), options);
}

}  // namespace mw::io::nastran
