// Nastran bulk data reader: scan (nastran_scan) -> parse blocks of cards, in parallel when
// asked (nastran_parse) -> merge in card order and resolve labels, properties and coordinate
// systems (here). The merge never depends on how blocks were scheduled, so the model is the
// same for any thread count.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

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

class Assembler {
 public:
  Assembler(Deck& deck, const std::vector<CardSpan>& cards, std::vector<ParsedBlock>& blocks, bool parallel)
      : deck_(deck), files_(deck.source.files), cards_(cards), blocks_(blocks), parallel_(parallel) {}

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
  CardRef ref(std::uint32_t card) const { return CardRef::make(cards_[card].file, cards_[card].begin); }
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
    std::size_t n = 0;
    for (const ParsedBlock& b : blocks_) n += b.node_label.size();
    Nodes& nd = deck_.model.nodes;
    nd.label.reserve(n);
    raw_cp_.reserve(n);
    raw_xyz_.reserve(n);
    node_card_.reserve(n);
    // Each block's rows are released once merged, so the rows are never held twice.
    for (ParsedBlock& b : blocks_) {
      nd.label.insert(nd.label.end(), b.node_label.begin(), b.node_label.end());
      raw_cp_.insert(raw_cp_.end(), b.node_cp.begin(), b.node_cp.end());
      raw_xyz_.insert(raw_xyz_.end(), b.node_xyz.begin(), b.node_xyz.end());
      node_card_.insert(node_card_.end(), b.node_card.begin(), b.node_card.end());
      release(b.node_label, b.node_cp, b.node_xyz, b.node_card);
    }
    // GRDSET gives the CP of grids that leave it blank.
    Label default_cp = 0;
    for (const ParsedBlock& b : blocks_)
      if (!b.grdset_cp.empty() && !grdset_seen_) {
        default_cp = b.grdset_cp.front().first;
        grdset_seen_ = true;
      }
    for (Label& cp : raw_cp_)
      if (cp == kNoLabel) cp = default_cp;
    node_map_.build(nd.label);
    if (!node_map_.duplicates().empty()) {
      const auto [label, later] = node_map_.duplicates().front();
      return duplicate_error("GRID", label, node_card_[node_map_.find(label)], node_card_[later]);
    }
    nd.flags.assign(n, 0);
    deck_.source.node_cards.resize(n);
    for (std::size_t i = 0; i < n; ++i) deck_.source.node_cards[i] = ref(node_card_[i]);
    return ok_status();
  }

  Status coordinates() {
    std::vector<ParsedBlock::Coord> coords;
    for (const ParsedBlock& b : blocks_) coords.insert(coords.end(), b.coords.begin(), b.coords.end());
    RawGrids grids{&raw_cp_, &raw_xyz_, &node_map_};
    LabelMap cid_map;
    Status s =
        resolve_coordinate_systems(coords, grids, files_, cards_, deck_.source.coordinate_systems, cid_map);
    if (!s) return s;
    const std::size_t n = raw_xyz_.size();
    Nodes& nd = deck_.model.nodes;
    nd.x.resize(n);
    nd.y.resize(n);
    nd.z.resize(n);
    bool any_local = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (raw_cp_[i] == 0) continue;
      any_local = true;
      if (cid_map.find(raw_cp_[i]) == kNoIndex)
        return card_error(ErrorCode::kReference,
                          "GRID " + std::to_string(nd.label[i]) + " is given in coordinate system " +
                              std::to_string(raw_cp_[i]) + " (CP), which no CORDxx card defines",
                          node_card_[i]);
    }
    if (any_local) deck_.source.node_cs.assign(n, kNoIndex);
    const std::vector<CoordinateSystem>& systems = deck_.source.coordinate_systems;
    for_each_index(n, parallel_, [&](std::size_t i) {
      Vec3 p = raw_xyz_[i];
      if (raw_cp_[i] != 0) {
        const std::uint32_t c = cid_map.find(raw_cp_[i]);
        deck_.source.node_cs[i] = c;
        p = to_basic(systems[c], p);
      }
      nd.x[i] = p[0];
      nd.y[i] = p[1];
      nd.z[i] = p[2];
    });
    // Finite fields can still leave the range of a double through a local system (radius
    // 1e300 in a rotated system); the card is at fault, not a later export of the node.
    if (any_local)
      for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(nd.x[i]) || !std::isfinite(nd.y[i]) || !std::isfinite(nd.z[i]))
          return card_error(ErrorCode::kParse,
                            "GRID " + std::to_string(nd.label[i]) + " given in coordinate system " +
                                std::to_string(raw_cp_[i]) + " lies beyond the range of a double in basic",
                            node_card_[i]);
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
  std::uint32_t part_for(Label pid, std::uint32_t card) {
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
      part_card_.push_back(card);
      undefined_.push_back({pid, card});
    }
    last_pid_ = pid;
    last_part_ = idx;
    return idx;
  }

  Status shells() {
    std::size_t n = 0;
    bool any_t = false, any_z = false, any_mid = false;
    for (const ParsedBlock& b : blocks_) {
      n += b.shell_label.size();
      any_t = any_t || b.any_t;
      any_z = any_z || b.any_zoffs;
      any_mid = any_mid || b.any_mid;
    }
    Shells& sh = deck_.model.shells;
    sh.label.reserve(n);
    sh.type.reserve(n);
    shell_card_.reserve(n);
    std::vector<std::array<Label, 4>> corner_labels, mid_labels;
    corner_labels.reserve(n);
    if (any_mid) mid_labels.reserve(n);
    if (any_t) sh.thickness.reserve(n);
    if (any_z) sh.offset.reserve(n);
    std::vector<std::uint8_t> tflag;
    sh.part.reserve(n);
    for (ParsedBlock& b : blocks_) {
      for (std::size_t i = 0; i < b.shell_pid.size(); ++i) sh.part.push_back(part_for(b.shell_pid[i], b.shell_card[i]));
      sh.label.insert(sh.label.end(), b.shell_label.begin(), b.shell_label.end());
      sh.type.insert(sh.type.end(), b.shell_type.begin(), b.shell_type.end());
      shell_card_.insert(shell_card_.end(), b.shell_card.begin(), b.shell_card.end());
      corner_labels.insert(corner_labels.end(), b.shell_nodes.begin(), b.shell_nodes.end());
      // A block without mid-side grids, corner thicknesses or offsets has no rows of them.
      const std::size_t bn = b.shell_label.size();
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
      tflag.insert(tflag.end(), b.shell_tflag.begin(), b.shell_tflag.end());
      release(b.shell_label, b.shell_pid, b.shell_nodes, b.shell_mid, b.shell_type, b.shell_t, b.shell_zoffs,
              b.shell_tflag, b.shell_card);
    }
    sh.flags.assign(n, 0);
    sh.nodes.resize(n);
    if (any_mid) sh.midside.resize(n);
    for_each_index(n, parallel_, [&](std::size_t e) {
      for (int j = 0; j < 4; ++j) sh.nodes[e][j] = node_map_.find(corner_labels[e][j]);
      if (any_mid)
        for (int j = 0; j < 4; ++j)
          sh.midside[e][j] = mid_labels[e][j] == 0 ? kNoIndex : node_map_.find(mid_labels[e][j]);
    });
    // A shell naming an undefined grid: the first such card, with all of its missing labels.
    for (std::size_t e = 0; e < n; ++e) {
      std::vector<Label> missing;
      for (int j = 0; j < 4; ++j) {
        if (sh.nodes[e][j] == kNoIndex && (j < 3 || corner_labels[e][3] != corner_labels[e][2]))
          missing.push_back(corner_labels[e][j]);
        if (any_mid && mid_labels[e][j] != 0 && sh.midside[e][j] == kNoIndex)
          missing.push_back(mid_labels[e][j]);
      }
      if (!missing.empty()) return missing_grids_error(sh.label[e], missing, shell_card_[e]);
    }
    // TFLAG = 1: corner thicknesses are fractions of the property thickness.
    std::size_t relative_unknown = kNoIndex;  // the first such shell, for the warning's place
    if (any_t) {
      for (std::size_t e = 0; e < n; ++e) {
        if (!tflag[e]) continue;
        const double t = deck_.model.parts[sh.part[e]].thickness;
        for (double& c : sh.thickness[e]) c = std::isnan(t) ? kNaN : c * t;
        if (std::isnan(t) && relative_unknown == kNoIndex) relative_unknown = e;
      }
    }
    if (relative_unknown != kNoIndex) {
      const CardSpan& at = span(shell_card_[relative_unknown]);
      deck_.warnings.push_back(
          Diagnostic{Severity::kWarning, files_[at.file].path.string(), static_cast<int>(at.line), 1, "TFLAG",
                     "relative corner thicknesses (TFLAG=1) on a property without thickness "
                     "are left unknown"});
    }
    deck_.source.shell_cards.resize(n);
    for (std::size_t e = 0; e < n; ++e) deck_.source.shell_cards[e] = ref(shell_card_[e]);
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
      const auto [pid, card] = undefined_[i];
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
    for (IdGroup g : {IdGroup::kElement, IdGroup::kMass, IdGroup::kRigid}) {
      std::vector<Label> labels;
      std::vector<std::uint32_t> cards;
      if (g == IdGroup::kElement) {
        labels = deck_.model.shells.label;
        cards = shell_card_;
      }
      for (std::size_t i = 0; i < other_group_.size(); ++i) {
        if (other_group_[i] != g) continue;
        labels.push_back(deck_.model.others.label[i]);
        cards.push_back(other_card_[i]);
      }
      LabelMap m;
      m.build(labels);
      if (!m.duplicates().empty()) {
        const auto [label, later] = m.duplicates().front();
        return duplicate_error("element", label, cards[m.find(label)], cards[later]);
      }
    }
    return ok_status();
  }

  Deck& deck_;
  const std::vector<SourceFile>& files_;
  const std::vector<CardSpan>& cards_;
  std::vector<ParsedBlock>& blocks_;
  bool parallel_;
  bool grdset_seen_ = false;
  std::vector<Label> raw_cp_;
  std::vector<Vec3> raw_xyz_;
  std::vector<std::uint32_t> node_card_, shell_card_, other_card_, part_card_;
  std::vector<IdGroup> other_group_;
  LabelMap node_map_;
  std::unordered_map<Label, std::uint32_t> part_of_pid_;
  std::vector<std::pair<Label, std::uint32_t>> undefined_;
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

  std::vector<CardSpan> cards;
  Status s = scan_deck(deck.source.files, options, cards, deck.warnings, card_code);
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

  const std::size_t nb = (cards.size() + kBlockCards - 1) / kBlockCards;
  std::vector<ParsedBlock> blocks(nb);
  auto parse_block = [&](std::size_t b) {
    parse_cards(deck.source.files, cards, b * kBlockCards, std::min(cards.size(), (b + 1) * kBlockCards),
                blocks[b]);
  };
  if (options.parallel && nb > 1) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nb, 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t b = r.begin(); b < r.end(); ++b) parse_block(b);
                      });
  } else {
    for (std::size_t b = 0; b < nb; ++b) parse_block(b);
  }
  for (ParsedBlock& b : blocks)
    if (b.error) return std::move(*b.error);
  for (ParsedBlock& b : blocks)
    deck.warnings.insert(deck.warnings.end(), b.warnings.begin(), b.warnings.end());

  Assembler a(deck, cards, blocks, options.parallel);
  s = a.run();
  if (!s) return s.take_error();
  add_materials(blocks, deck.model);
  link_part_materials(deck.model);
  // A mapped main file: hash what was read and check it did not change meanwhile; its pages
  // go back to the page cache.
  for (const SourceFile& f : deck.source.files)
    if (f.mapping)
      if (Status st = f.mapping->seal(); !st) return st.take_error();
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
