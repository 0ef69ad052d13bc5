#include "core/io/nastran/nastran_parse.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include "core/io/text_fields.h"

namespace mw::io::nastran {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kMaxSolidNodes = 20;  // CHEXA with all mid-side nodes

// Which node fields an "other" element card has.
enum class NodeRule : std::uint8_t {
  kFields,   // the listed fields (blank or 0: none, e.g. a grounded spring end)
  kBarLike,  // the listed fields plus an orientation grid G0 in field 6 when it is an integer
  kRbe1,     // (grid, component) pairs, "UM" starts the dependent pairs
  kRbe2,     // GN in field 3, then every integer from field 5 until ALPHA
  kRbe3,     // REFGRID, then weight / component / grids groups and "UM" pairs
  kSolid,    // every integer from field 4 on
};

struct OtherSpec {
  std::string_view name;
  NodeRule rule;
  IdGroup group;
  std::array<std::int8_t, 3> grids;  // data field indices, -1 = unused
};

constexpr OtherSpec kOtherSpecs[] = {
    {"CBAR", NodeRule::kBarLike, IdGroup::kElement, {2, 3, -1}},
    {"CBEAM", NodeRule::kBarLike, IdGroup::kElement, {2, 3, -1}},
    {"CBUSH", NodeRule::kBarLike, IdGroup::kElement, {2, 3, -1}},
    {"CGAP", NodeRule::kBarLike, IdGroup::kElement, {2, 3, -1}},
    {"CBUSH1D", NodeRule::kFields, IdGroup::kElement, {2, 3, -1}},
    {"CROD", NodeRule::kFields, IdGroup::kElement, {2, 3, -1}},
    {"CTUBE", NodeRule::kFields, IdGroup::kElement, {2, 3, -1}},
    {"CONROD", NodeRule::kFields, IdGroup::kElement, {1, 2, -1}},
    {"CVISC", NodeRule::kFields, IdGroup::kElement, {2, 3, -1}},
    {"CELAS1", NodeRule::kFields, IdGroup::kElement, {2, 4, -1}},
    {"CELAS2", NodeRule::kFields, IdGroup::kElement, {2, 4, -1}},
    {"CELAS3", NodeRule::kFields, IdGroup::kElement, {-1, -1, -1}},  // scalar points, no grids
    {"CELAS4", NodeRule::kFields, IdGroup::kElement, {-1, -1, -1}},
    {"CDAMP1", NodeRule::kFields, IdGroup::kElement, {2, 4, -1}},
    {"CDAMP2", NodeRule::kFields, IdGroup::kElement, {2, 4, -1}},
    {"CDAMP3", NodeRule::kFields, IdGroup::kElement, {-1, -1, -1}},
    {"CDAMP4", NodeRule::kFields, IdGroup::kElement, {-1, -1, -1}},
    {"CMASS1", NodeRule::kFields, IdGroup::kMass, {2, 4, -1}},
    {"CMASS2", NodeRule::kFields, IdGroup::kMass, {2, 4, -1}},
    {"CMASS3", NodeRule::kFields, IdGroup::kMass, {-1, -1, -1}},
    {"CMASS4", NodeRule::kFields, IdGroup::kMass, {-1, -1, -1}},
    {"CONM1", NodeRule::kFields, IdGroup::kMass, {1, -1, -1}},
    {"CONM2", NodeRule::kFields, IdGroup::kMass, {1, -1, -1}},
    {"RBAR", NodeRule::kFields, IdGroup::kRigid, {1, 2, -1}},
    {"RBAR1", NodeRule::kFields, IdGroup::kRigid, {1, 2, -1}},
    {"RROD", NodeRule::kFields, IdGroup::kRigid, {1, 2, -1}},
    {"RTRPLT", NodeRule::kFields, IdGroup::kRigid, {1, 2, 3}},
    {"RBE1", NodeRule::kRbe1, IdGroup::kRigid, {-1, -1, -1}},
    {"RBE2", NodeRule::kRbe2, IdGroup::kRigid, {-1, -1, -1}},
    {"RBE3", NodeRule::kRbe3, IdGroup::kRigid, {-1, -1, -1}},
    {"CHEXA", NodeRule::kSolid, IdGroup::kElement, {-1, -1, -1}},
    {"CPENTA", NodeRule::kSolid, IdGroup::kElement, {-1, -1, -1}},
    {"CTETRA", NodeRule::kSolid, IdGroup::kElement, {-1, -1, -1}},
    {"CPYRAM", NodeRule::kSolid, IdGroup::kElement, {-1, -1, -1}},
};

constexpr ShellLayout kShellLayouts[] = {
    {"CQUAD4", ShellType::kQuad4, 4, -1, 0, 6, 7, 10, 11},
    {"CQUADR", ShellType::kQuadR, 4, -1, 0, 6, 7, 10, 11},
    {"CTRIA3", ShellType::kTria3, 3, -1, 0, 5, 6, 10, 11},
    {"CTRIAR", ShellType::kTriaR, 3, -1, 0, 5, 6, 10, 11},
    {"CQUAD8", ShellType::kQuad8, 4, 6, 4, 14, 15, 16, 10},
    {"CTRIA6", ShellType::kTria6, 3, 5, 3, 8, 9, 13, 10},
    // Shear panel: counted with the quads; it has no thickness fields of its own (PSHEAR).
    {"CSHEAR", ShellType::kQuad4, 4, -1, 0, -1, -1, -1, -1},
};

enum class CardKind : std::uint8_t {
  kGrid,
  kGrdset,
  kShell,
  kPshell,
  kPcomp,
  kPcompg,
  kPshear,
  kCord2,
  kCord1,
  kMat1,
  kOther
};

struct CardInfo {
  std::string_view name;
  CardKind kind;
  CoordinateSystem::Kind cs = CoordinateSystem::Kind::kRectangular;
  const ShellLayout* shell = nullptr;
  const OtherSpec* other = nullptr;
};

std::vector<CardInfo> make_card_table() {
  using K = CoordinateSystem::Kind;
  std::vector<CardInfo> t = {
      {"GRID", CardKind::kGrid},
      {"GRDSET", CardKind::kGrdset},
      {"PSHELL", CardKind::kPshell},
      {"PCOMP", CardKind::kPcomp},
      {"PCOMPG", CardKind::kPcompg},
      {"PSHEAR", CardKind::kPshear},
      {"MAT1", CardKind::kMat1},
      {"CORD2R", CardKind::kCord2, K::kRectangular},
      {"CORD2C", CardKind::kCord2, K::kCylindrical},
      {"CORD2S", CardKind::kCord2, K::kSpherical},
      {"CORD1R", CardKind::kCord1, K::kRectangular},
      {"CORD1C", CardKind::kCord1, K::kCylindrical},
      {"CORD1S", CardKind::kCord1, K::kSpherical},
  };
  for (const ShellLayout& s : kShellLayouts) t.push_back({s.name, CardKind::kShell, K::kRectangular, &s});
  for (const OtherSpec& o : kOtherSpecs)
    t.push_back({o.name, CardKind::kOther, K::kRectangular, nullptr, &o});
  std::sort(t.begin(), t.end(), [](const CardInfo& a, const CardInfo& b) { return a.name < b.name; });
  return t;
}

const std::vector<CardInfo>& card_table() {
  static const std::vector<CardInfo> table = make_card_table();
  return table;
}

// parse_int / parse_real for field values the lexer already trimmed (the common case skips
// the second trim; odd forms go to the general parsers).
bool int_of(std::string_view v, Label& out) {
  bool neg = false;
  if (!v.empty() && (v[0] == '+' || v[0] == '-')) {
    neg = v[0] == '-';
    v.remove_prefix(1);
  }
  if (v.empty() || v.size() > 18) {  // 18 digits cannot overflow 64 bits; longer: general path
    if (v.empty()) return false;
    const auto r = std::from_chars(v.data(), v.data() + v.size(), out);
    if (r.ec != std::errc() || r.ptr != v.data() + v.size()) return false;
    if (neg) out = -out;
    return true;
  }
  std::int64_t x = 0;
  for (char c : v) {
    const unsigned d = static_cast<unsigned>(c) - '0';
    if (d > 9) return false;
    x = x * 10 + static_cast<std::int64_t>(d);
  }
  out = neg ? -x : x;
  return true;
}

// "'1e400' is out of range", "'abc' is not a number": the field quoted and why it was refused
// (reals may have Nastran's implicit exponent, 1.5+3).
std::string number_message(std::string_view field, bool integer) {
  return quote_excerpt(field) + " " + std::string(number_problem(field, integer, !integer));
}

bool real_of(std::string_view v, double& out) {
  std::string_view s = v;
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  if (!s.empty() && s[0] != '+') {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    if (r.ec == std::errc() && r.ptr == s.data() + s.size()) return true;
  }
  return parse_real(v, out, true);
}

// Reads typed fields of one card and records the first error in the block. Over QuickFields
// (the fast lexer) nothing is recorded: fail() only returns false, and the card is read again
// over lex_card's fields, which reports the error.
template <class Card>
class FieldReader {
 public:
  FieldReader(const std::vector<SourceFile>& files, const CardSpan& span, const Card& card, ParsedBlock& out,
              std::uint32_t index)
      : files_(files), span_(span), card_(card), out_(out), index_(index) {}

  bool blank(std::size_t k) const { return card_.field(k).empty(); }
  std::string_view text(std::size_t k) const { return card_.field(k); }

  // Required positive integer (an id or a grid label).
  bool id(std::size_t k, const char* what, Label& v) {
    if (blank(k)) return fail(k, describe_field(k, what) + " is blank; the card may be truncated");
    if (!int_of(card_.field(k), v)) return not_a_number(k, what, true);
    if (v <= 0)
      return fail(k, describe_field(k, what) + " must be a positive integer, not " + std::to_string(v));
    return true;
  }
  // Optional integer, `dflt` when blank.
  bool int_or(std::size_t k, const char* what, Label dflt, Label& v) {
    if (blank(k)) {
      v = dflt;
      return true;
    }
    if (!int_of(card_.field(k), v)) return not_a_number(k, what, true);
    return true;
  }
  // Optional non-negative grid label; blank or 0 means none (0).
  bool grid_or_none(std::size_t k, const char* what, Label& v) {
    if (!int_or(k, what, 0, v)) return false;
    if (v < 0) return fail(k, describe_field(k, what) + " must not be negative");
    return true;
  }
  bool real_or(std::size_t k, const char* what, double dflt, double& v) {
    if (blank(k)) {
      v = dflt;
      return true;
    }
    if (!real_of(card_.field(k), v) || !std::isfinite(v)) return not_a_number(k, what, false);
    return true;
  }

  bool fail(std::size_t k, std::string message) {
    if constexpr (!std::is_same_v<Card, LexedCard>) {
      (void)k;
      (void)message;
      return false;
    } else if (!out_.error) {
      out_.error = field_error(ErrorCode::kParse, card_, span_, files_[span_.file].path.string(), k,
                               std::move(message));
      out_.error_card = index_;
    }
    return false;
  }

  void warn(std::string message) {
    out_.warnings.push_back(Diagnostic{Severity::kWarning, files_[span_.file].path.string(),
                                       static_cast<int>(span_.line), 1, std::string(card_.name()),
                                       std::move(message)});
  }

 private:
  bool not_a_number(std::size_t k, const char* what, bool integer) {
    return fail(k, describe_field(k, what) + ": " + number_message(text(k), integer));
  }

  const std::vector<SourceFile>& files_;
  const CardSpan& span_;
  const Card& card_;
  ParsedBlock& out_;
  std::uint32_t index_;
};
using CardReader = FieldReader<LexedCard>;

template <class Reader>
bool parse_grid(Reader& r, const CardSpan& span, const MeshRows& rows, ParsedBlock& out) {
  Label id = 0, cp = 0, cd = 0;
  Vec3 x{};
  if (!r.id(0, "ID", id)) return false;
  if (r.blank(1)) {
    cp = kNoLabel;
  } else if (!r.int_or(1, "CP", 0, cp)) {
    return false;
  }
  if (cp != kNoLabel && cp < 0) return r.fail(1, describe_field(1, "CP") + " must not be negative");
  if (!r.real_or(2, "X1", 0.0, x[0]) || !r.real_or(3, "X2", 0.0, x[1]) || !r.real_or(4, "X3", 0.0, x[2]))
    return false;
  if (!r.int_or(5, "CD", 0, cd)) return false;
  const std::size_t i = out.node_first + out.nodes++;
  rows.node_label[i] = id;
  rows.node_x[i] = x[0];
  rows.node_y[i] = x[1];
  rows.node_z[i] = x[2];
  rows.node_cp[i] = cp;
  rows.node_card[i] = CardRef::make(span.file, span.begin);
  return true;
}

template <class Reader>
bool parse_shell(Reader& r, const ShellLayout& layout, const CardSpan& span, const MeshRows& rows,
                 ParsedBlock& out) {
  Label eid = 0, pid = 0;
  if (!r.id(0, "EID", eid)) return false;
  if (!r.int_or(1, "PID", eid, pid)) return false;
  if (pid <= 0) return r.fail(1, describe_field(1, "PID") + " must be a positive integer");
  static constexpr const char* kG[] = {"G1", "G2", "G3", "G4", "G5", "G6", "G7", "G8"};
  std::array<Label, 4> n{};
  for (int i = 0; i < layout.corners; ++i)
    if (!r.id(2 + static_cast<std::size_t>(i), kG[i], n[static_cast<std::size_t>(i)])) return false;
  if (layout.corners == 3) n[3] = n[2];
  std::array<Label, 4> mid{0, 0, 0, 0};
  for (int i = 0; i < layout.mid_count; ++i)
    if (!r.grid_or_none(static_cast<std::size_t>(layout.mid_first) + static_cast<std::size_t>(i),
                        kG[layout.corners + i], mid[static_cast<std::size_t>(i)]))
      return false;
  double zoffs = kNaN;
  Label tflag = 0;
  std::array<double, 4> t{kNaN, kNaN, kNaN, kNaN};
  if (layout.zoffs >= 0 && !r.real_or(static_cast<std::size_t>(layout.zoffs), "ZOFFS", kNaN, zoffs))
    return false;
  if (layout.tflag >= 0 && !r.int_or(static_cast<std::size_t>(layout.tflag), "TFLAG", 0, tflag)) return false;
  static constexpr const char* kT[] = {"T1", "T2", "T3", "T4"};
  if (layout.t_first >= 0)
    for (int i = 0; i < layout.corners; ++i)
      if (!r.real_or(static_cast<std::size_t>(layout.t_first) + static_cast<std::size_t>(i), kT[i], kNaN,
                     t[static_cast<std::size_t>(i)]))
        return false;
  if (layout.corners == 3) t[3] = t[2];
  // Corner thicknesses, offsets and mid-side grids are rare: their rows start once a shell of
  // the block has one, the shells before it filled with blanks (64 bytes a shell otherwise).
  const std::size_t before = out.shells;
  if (!out.any_t && (!std::isnan(t[0]) || !std::isnan(t[1]) || !std::isnan(t[2]) || !std::isnan(t[3]))) {
    out.shell_t.assign(before, {kNaN, kNaN, kNaN, kNaN});
    out.any_t = true;
  }
  if (!out.any_zoffs && !std::isnan(zoffs)) {
    out.shell_zoffs.assign(before, kNaN);
    out.any_zoffs = true;
  }
  if (!out.any_mid && (mid[0] != 0 || mid[1] != 0 || mid[2] != 0 || mid[3] != 0)) {
    out.shell_mid.assign(before, {0, 0, 0, 0});
    out.any_mid = true;
  }
  const std::size_t i = out.shell_first + out.shells++;
  rows.shell_label[i] = eid;
  rows.shell_pid[i] = pid;
  if (n[0] < kWideCorner && n[1] < kWideCorner && n[2] < kWideCorner && n[3] < kWideCorner) {
    rows.shell_nodes[i] = {static_cast<std::uint32_t>(n[0]), static_cast<std::uint32_t>(n[1]),
                           static_cast<std::uint32_t>(n[2]), static_cast<std::uint32_t>(n[3])};
  } else {
    rows.shell_nodes[i] = {kWideCorner, kWideCorner, kWideCorner, kWideCorner};
    out.wide_corners.emplace_back(i, n);
  }
  rows.shell_type[i] = layout.type;
  rows.shell_tflag[i] = static_cast<std::uint8_t>(tflag == 1 ? 1 : 0);
  rows.shell_card[i] = CardRef::make(span.file, span.begin);
  if (out.any_mid) out.shell_mid.push_back(mid);
  if (out.any_t) out.shell_t.push_back(t);
  if (out.any_zoffs) out.shell_zoffs.push_back(zoffs);
  return true;
}

bool is_integer_text(std::string_view t, Label& v) { return int_of(t, v); }

bool parse_other(CardReader& r, const LexedCard& card, const OtherSpec& spec, ParsedBlock& out,
                 std::uint32_t index) {
  Label eid = 0;
  if (!r.id(0, "EID", eid)) return false;
  const std::size_t first = out.other_nodes.size();
  auto add = [&](Label g) { out.other_nodes.push_back(g); };
  const std::size_t nf = card.fields.size();
  switch (spec.rule) {
    case NodeRule::kFields:
    case NodeRule::kBarLike: {
      static constexpr const char* kNames[] = {"G1", "G2", "G3"};
      for (std::size_t i = 0; i < spec.grids.size(); ++i) {
        if (spec.grids[i] < 0) continue;
        Label g = 0;
        if (!r.grid_or_none(static_cast<std::size_t>(spec.grids[i]), kNames[i], g)) return false;
        if (g > 0) add(g);
      }
      Label g0 = 0;
      if (spec.rule == NodeRule::kBarLike && is_integer_text(r.text(4), g0) && g0 > 0) add(g0);
      break;
    }
    case NodeRule::kRbe2: {
      Label gn = 0;
      if (!r.id(1, "GN", gn)) return false;
      add(gn);
      for (std::size_t k = 3; k < nf; ++k) {
        if (r.blank(k)) continue;
        Label g = 0;
        if (!is_integer_text(r.text(k), g)) break;  // ALPHA / TREF follow the grids
        if (g <= 0) return r.fail(k, describe_field(k, "GM") + " must be a positive grid id");
        add(g);
      }
      break;
    }
    case NodeRule::kRbe3: {
      Label ref = 0;
      if (!r.id(2, "REFGRID", ref)) return false;
      add(ref);
      bool um = false, expect_component = false, um_grid = true;
      for (std::size_t k = 4; k < nf; ++k) {
        if (r.blank(k)) continue;
        const std::string_view t = r.text(k);
        if (iequals(t, "UM")) {
          um = true;
          um_grid = true;
          continue;
        }
        if (iequals(t, "ALPHA") || iequals(t, "TREF") || iequals(t, "SCALE")) break;
        Label g = 0;
        if (um) {
          if (um_grid) {
            if (!is_integer_text(t, g) || g <= 0)
              return r.fail(k, describe_field(k, "GM") + " is not a grid id");
            add(g);
          }
          um_grid = !um_grid;
          continue;
        }
        if (expect_component) {
          expect_component = false;
          continue;
        }
        if (is_integer_text(t, g)) {
          if (g <= 0) return r.fail(k, describe_field(k, "G") + " must be a positive grid id");
          add(g);
          continue;
        }
        double w = 0;
        if (!parse_real(t, w, true))
          return r.fail(k, describe_field(k, "WT") + ": " + number_message(t, false) + " (a weight)");
        expect_component = true;
      }
      break;
    }
    case NodeRule::kRbe1: {
      bool expect_grid = true;
      for (std::size_t k = 1; k < nf; ++k) {
        if (r.blank(k)) continue;
        const std::string_view t = r.text(k);
        if (iequals(t, "UM")) {
          expect_grid = true;
          continue;
        }
        Label g = 0;
        if (expect_grid) {
          if (!is_integer_text(t, g)) break;  // ALPHA
          if (g <= 0) return r.fail(k, describe_field(k, "G") + " must be a positive grid id");
          add(g);
        }
        expect_grid = !expect_grid;
      }
      break;
    }
    case NodeRule::kSolid: {
      for (std::size_t k = 2; k < nf && out.other_nodes.size() - first < kMaxSolidNodes; ++k) {
        if (r.blank(k)) continue;
        Label g = 0;
        if (!is_integer_text(r.text(k), g) || g <= 0)
          return r.fail(k, describe_field(k, "G") + ": " + quote_excerpt(r.text(k)) + " is not a grid id");
        add(g);
      }
      break;
    }
  }
  out.other_label.push_back(eid);
  out.other_kind.push_back(spec.name);
  out.other_group.push_back(spec.group);
  out.other_begin.push_back(static_cast<std::uint32_t>(out.other_nodes.size()));
  out.other_card.push_back(index);
  return true;
}

bool parse_pshell(CardReader& r, bool shear, ParsedBlock& out, std::uint32_t index) {
  ParsedBlock::Property p;
  p.card = index;
  if (!r.id(0, "PID", p.pid)) return false;
  Label mid = 0;
  if (!r.int_or(1, shear ? "MID" : "MID1", kNoLabel, mid)) return false;
  p.mid = mid;
  if (!r.real_or(2, "T", kNaN, p.thickness)) return false;
  out.properties.push_back(p);
  return true;
}

// MAT1 (MID E G NU RHO ...): read for the explicit time step only, so a bad field is a warning
// (at the field's line and column) and the value unknown, never an error.
void parse_mat1(CardReader& r, const LexedCard& card, const CardSpan& span, const std::string& file,
                ParsedBlock& out) {
  auto warn_at = [&](std::size_t k, const std::string& message) {
    const Error e = field_error(ErrorCode::kParse, card, span, file, k, message);
    out.warnings.push_back(Diagnostic{Severity::kWarning, e.file, e.line, e.column, "MAT1", e.message});
  };
  Label mid = 0;
  if (r.blank(0) || !int_of(r.text(0), mid) || mid <= 0) {
    warn_at(0, describe_field(0, "MID") + ": " + quote_excerpt(r.text(0)) +
                   " is not a positive integer; this MAT1 is not read");
    return;
  }
  ParsedBlock::Mat1 m;
  m.mid = mid;
  const char* names[] = {"E", "G", "NU", "RHO"};
  double* values[] = {&m.e, &m.g, &m.nu, &m.rho};
  for (std::size_t k = 1; k <= 4; ++k) {
    double& v = *values[k - 1];
    v = kNaN;
    if (r.blank(k)) continue;
    if (!real_of(r.text(k), v) || !std::isfinite(v)) {
      v = kNaN;
      warn_at(k, describe_field(k, names[k - 1]) + ": " + number_message(r.text(k), false) + "; MAT1 " +
                     std::to_string(mid) + " has no " + names[k - 1] + " (its parts use the criteria file's material)");
    }
  }
  out.materials.push_back(m);
}

// PCOMP / PCOMPG: the laminate thickness is the sum of the plies (blank ply values repeat the
// ply before), doubled for LAM = SYM; other laminate options leave it unknown.
bool parse_pcomp(CardReader& r, const LexedCard& card, bool global, ParsedBlock& out, std::uint32_t index) {
  ParsedBlock::Property p;
  p.card = index;
  if (!r.id(0, "PID", p.pid)) return false;
  const std::string_view lam = r.text(7);
  const std::size_t stride = global ? 8 : 4;
  const std::size_t off = global ? 1 : 0;  // PCOMPG: GPLYID precedes MID
  double sum = 0, t_prev = kNaN;
  Label mid_prev = kNoLabel;
  bool ok = true;
  std::size_t plies = 0;
  for (std::size_t k = 8; k < card.fields.size(); k += stride) {
    bool any = false;
    for (std::size_t j = 0; j < (global ? 5u : 4u); ++j) any = any || !r.blank(k + j);
    if (!any) continue;
    Label mid = 0;
    double t = 0;
    if (!r.int_or(k + off, "MID", mid_prev, mid)) return false;
    if (!r.real_or(k + off + 1, "T", t_prev, t)) return false;
    if (plies == 0) p.mid = mid;
    if (std::isnan(t)) ok = false;
    sum += t;
    t_prev = t;
    mid_prev = mid;
    ++plies;
  }
  if (plies == 0) ok = false;
  if (iequals(lam, "SYM")) {
    sum *= 2;
  } else if (!lam.empty() && !iequals(lam, "MEM") && !iequals(lam, "BEND") && !iequals(lam, "SMEAR")) {
    ok = false;
    r.warn("laminate option " + quote_excerpt(lam) + " is not summed; the thickness of property " +
           std::to_string(p.pid) + " is unknown");
  }
  p.thickness = ok ? sum : kNaN;
  out.properties.push_back(p);
  return true;
}

bool parse_cord(CardReader& r, const CardInfo& info, ParsedBlock& out, std::uint32_t index) {
  ParsedBlock::Coord c;
  c.kind = info.cs;
  c.card = index;
  if (info.kind == CardKind::kCord2) {
    if (!r.id(0, "CID", c.cid)) return false;
    if (!r.int_or(1, "RID", 0, c.rid)) return false;
    if (c.rid < 0) return r.fail(1, describe_field(1, "RID") + " must not be negative");
    static constexpr const char* kNames[] = {"A1", "A2", "A3", "B1", "B2", "B3", "C1", "C2", "C3"};
    double* v[9] = {&c.a[0], &c.a[1], &c.a[2], &c.b[0], &c.b[1], &c.b[2], &c.c[0], &c.c[1], &c.c[2]};
    for (std::size_t i = 0; i < 9; ++i)
      if (!r.real_or(2 + i, kNames[i], 0.0, *v[i])) return false;
    out.coords.push_back(c);
    return true;
  }
  // CORD1x: one or two systems per card, each from three grids.
  static constexpr const char* kG[] = {"G1", "G2", "G3"};
  for (std::size_t base : {std::size_t{0}, std::size_t{4}}) {
    if (base == 4 && r.blank(4)) break;
    ParsedBlock::Coord s = c;
    s.by_grids = true;
    if (!r.id(base, "CID", s.cid)) return false;
    for (std::size_t i = 0; i < 3; ++i)
      if (!r.id(base + 1 + i, kG[i], s.g[i])) return false;
    out.coords.push_back(s);
  }
  return true;
}

}  // namespace

// Names of at most 8 characters packed into one integer: one comparison per probe.
static std::uint64_t name_key(std::string_view name) {
  std::uint64_t k = 0;
  for (char c : name) k = (k << 8) | static_cast<unsigned char>(c);
  return k;
}

// Open-addressing table of the packed names: every card of a deck is looked up once.
struct CodeTable {
  static constexpr std::size_t kSlots = 256;  // a power of two, well above the card count
  std::array<std::uint64_t, kSlots> key{};
  std::array<std::uint16_t, kSlots> code{};
  static std::size_t slot(std::uint64_t k) {
    return static_cast<std::size_t>((k * 0x9E3779B97F4A7C15ull) >> 56);
  }
};

std::uint16_t card_code(std::string_view name) {
  if (name.empty() || name.size() > 8) return 0;
  static const CodeTable table = [] {
    CodeTable t;
    const std::vector<CardInfo>& cards = card_table();
    for (std::size_t i = 0; i < cards.size(); ++i) {
      const std::uint64_t k = name_key(cards[i].name);
      std::size_t s = CodeTable::slot(k);
      while (t.code[s] != 0) s = (s + 1) % CodeTable::kSlots;
      t.key[s] = k;
      t.code[s] = static_cast<std::uint16_t>(i + 1);
    }
    return t;
  }();
  const std::uint64_t k = name_key(name);
  for (std::size_t s = CodeTable::slot(k);; s = (s + 1) % CodeTable::kSlots) {
    if (table.code[s] == 0) return 0;
    if (table.key[s] == k) return table.code[s];
  }
}

const ShellLayout* shell_layout(std::string_view name) {
  for (const ShellLayout& s : kShellLayouts)
    if (s.name == name) return &s;
  return nullptr;
}

std::string_view shell_card_name(ShellType type) {
  switch (type) {
    case ShellType::kQuad4:
      return "CQUAD4";
    case ShellType::kTria3:
      return "CTRIA3";
    case ShellType::kQuadR:
      return "CQUADR";
    case ShellType::kTriaR:
      return "CTRIAR";
    case ShellType::kQuad8:
      return "CQUAD8";
    case ShellType::kTria6:
      return "CTRIA6";
  }
  return "CQUAD4";
}

Error field_error(ErrorCode code, const LexedCard& card, const CardSpan& span, const std::string& file,
                  std::size_t k, std::string message) {
  int line = static_cast<int>(span.line);
  int column = 1;
  if (k < card.fields.size() && card.fields[k].line != kNoLine) {
    const CardLine& cl = card.lines[card.fields[k].line];
    line = static_cast<int>(span.line + cl.line_in_card);
    column = static_cast<int>(card.fields[k].byte_column) + 1;
  } else if (!card.lines.empty()) {
    const CardLine& cl = card.lines.back();
    line = static_cast<int>(span.line + cl.line_in_card);
    column = static_cast<int>(cl.length) + 1;
  }
  return make_error(code, std::move(message), file, line, column, std::string(card.name()));
}

static bool g_quick_lex = true;

void set_quick_lex(bool enabled) { g_quick_lex = enabled; }

int mesh_row_kind(std::uint16_t code) {
  const std::vector<CardInfo>& table = card_table();
  if (code == 0 || code > table.size()) return 0;
  const CardKind k = table[code - 1u].kind;
  return k == CardKind::kGrid ? 1 : k == CardKind::kShell ? 2 : 0;
}

void count_mesh_cards(std::span<const CardSpan> cards, std::size_t begin, std::size_t end, std::size_t& grids,
                      std::size_t& shells) {
  const std::vector<CardInfo>& table = card_table();
  grids = shells = 0;
  for (std::size_t i = begin; i < end; ++i) {
    const std::uint16_t c = cards[i].code;
    if (c == 0 || c > table.size()) continue;
    grids += table[c - 1u].kind == CardKind::kGrid;
    shells += table[c - 1u].kind == CardKind::kShell;
  }
}

void parse_cards(const std::vector<SourceFile>& files, std::span<const CardSpan> cards, std::size_t begin,
                 std::size_t end, const MeshRows& rows, ParsedBlock& out) {
  const std::vector<CardInfo>& table = card_table();
  LexedCard card;
  QuickFields quick;
  const bool try_quick = g_quick_lex;
  for (std::size_t i = begin; i < end && !out.error; ++i) {
    const CardSpan& span = cards[i];
    if (span.code == 0 || span.code > table.size()) continue;  // kept verbatim
    const CardInfo* info = &table[span.code - 1u];
    const std::string_view text = files[span.file].view();
    const auto index = static_cast<std::uint32_t>(i);
    // GRID and shells, nearly every card of a large deck: the fast lexer first; a card it
    // does not take or finds wrong is read again below and reports its error there.
    if (try_quick && (info->kind == CardKind::kGrid || info->kind == CardKind::kShell) &&
        quick_lex(text, span.begin, span.end(), quick)) {
      FieldReader<QuickFields> q(files, span, quick, out, index);
      if (info->kind == CardKind::kGrid ? parse_grid(q, span, rows, out)
                                        : parse_shell(q, *info->shell, span, rows, out))
        continue;
    }
    lex_card(text, span.begin, span.end(), card);
    CardReader r(files, span, card, out, index);
    switch (info->kind) {
      case CardKind::kGrid:
        parse_grid(r, span, rows, out);
        break;
      case CardKind::kShell:
        parse_shell(r, *info->shell, span, rows, out);
        break;
      case CardKind::kOther:
        parse_other(r, card, *info->other, out, index);
        break;
      case CardKind::kPshell:
        parse_pshell(r, false, out, index);
        break;
      case CardKind::kPshear:
        parse_pshell(r, true, out, index);
        break;
      case CardKind::kPcomp:
        parse_pcomp(r, card, false, out, index);
        break;
      case CardKind::kPcompg:
        parse_pcomp(r, card, true, out, index);
        break;
      case CardKind::kCord1:
      case CardKind::kCord2:
        parse_cord(r, *info, out, index);
        break;
      case CardKind::kMat1:
        parse_mat1(r, card, span, files[span.file].path.string(), out);
        break;
      case CardKind::kGrdset: {
        Label cp = 0;
        if (r.int_or(1, "CP", 0, cp)) out.grdset_cp.emplace_back(cp, index);
        break;
      }
    }
  }
}

}  // namespace mw::io::nastran
