// Scopes -> Model. Node and element labels are per scope (the flat model and each *PART);
// each *INSTANCE places a copy of its part's scope. With one mesh source (the usual flat deck
// or single-instance assembly) labels are used as written; with several, source k adds
// k * 10^d to its labels (10^d above every label of the deck) and a note says so.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/io/abaqus/abaqus_internal.h"
#include "core/io/abaqus/abaqus_transform.h"
#include "core/io/text_fields.h"
#include "core/model/labels.h"

namespace mw::io::abaqus {

namespace {

constexpr std::size_t kMaxDetails = 10;

struct Source {
  std::uint32_t scope = 0;
  int instance = -1;  // index into ReadState::instances; -1: the scope itself
  Label offset = 0;
  std::uint32_t cs = kNoIndex;
};

// Per-scope results, computed once however many instances share the scope.
struct Resolved {
  bool done = false;
  std::vector<std::array<std::uint32_t, 4>> shell_nodes;  // scope-local node indices
  std::vector<std::array<std::uint32_t, 4>> shell_mid;
  std::vector<std::uint32_t> other_nodes;
  std::vector<std::uint32_t> shell_part;  // model part index, kNoIndex = no section
};

std::string where(const std::vector<SourceFile>& files, std::uint64_t packed) {
  const CardRef c{packed};
  if (c.file() >= files.size()) return "?";
  const LineColumn lc = line_column_at(files[c.file()].text, c.offset());
  return files[c.file()].path.string() + ":" + std::to_string(lc.line);
}

Error card_error(ErrorCode code, std::string msg, const std::vector<SourceFile>& files, std::uint64_t packed,
                 std::string keyword) {
  const CardRef c{packed};
  const SourceFile& f = files[c.file()];
  const LineColumn lc = line_column_at(f.text, c.offset());
  return make_error(code, std::move(msg), f.path.string(), lc.line, lc.column, std::move(keyword));
}

std::string scope_label(const Scope& sc) { return sc.name.empty() ? "" : " in part " + quote_excerpt(sc.name); }

class Builder {
 public:
  Builder(ReadState& st, std::vector<SourceFile>& files, const ReadOptions& opt)
      : st_(st), files_(files), opt_(opt), resolved_(st.scopes.size()) {}

  Result<Deck> run() {
    Deck deck;
    collect_sources();
    if (Status s = make_parts(deck.model); !s) return s.take_error();
    for (const Source& src : sources_)
      if (Status s = resolve(src.scope); !s) return s.take_error();
    if (Status s = place(deck); !s) return s.take_error();
    add_unsectioned_part(deck.model);
    add_rigid_bodies(deck.model);
    deck.source.format = DeckFormat::kAbaqus;
    deck.source.files = std::move(files_);
    deck.warnings = resolve_warnings(deck.source.files, st_.warnings);
    for (Diagnostic& n : notes_) deck.warnings.push_back(std::move(n));
    return deck;
  }

 private:
  void warn(std::uint32_t file, std::uint64_t offset, std::string keyword, std::string msg) {
    st_.warnings.push_back({file, offset, std::move(keyword), std::move(msg)});
  }

  // *RIGID BODY: the nodes of its ELSET's elements, its PIN NSET and TIE NSET and its REF NODE
  // become one Model::rigid_bodies entry. Read where the sets and the mesh share labels: a flat
  // model, or a *RIGID BODY inside a *PART placed once without renumbering. One in an assembly
  // (sets naming instance members) warns that its nodes are not locked.
  void add_rigid_bodies(Model& m) {
    if (st_.rigid_bodies.empty()) return;
    LabelMap nodes, shells, others;
    nodes.build(m.nodes.label);
    shells.build(m.shells.label);
    others.build(m.others.label);
    std::vector<std::uint32_t> body;
    // Hostile decks: all rigid bodies together look at most this many labels, a multiple of the
    // model's size; beyond it the remaining sets are not read (and warned).
    const std::size_t budget = 16 * (m.nodes.size() + m.shells.size() + m.others.size()) + (1u << 20);
    std::size_t spent = 0;
    for (const ReadState::RigidBodyDef& rb : st_.rigid_bodies) {
      bool placed_as_written = false;
      for (const Source& src : sources_) placed_as_written = placed_as_written || (src.scope == rb.scope && src.offset == 0);
      if (!placed_as_written || rb.scope >= st_.scopes.size() || (rb.scope == 0 && !st_.instances.empty())) {
        warn(rb.file, rb.offset, rb.keyword, "a rigid body of an assembly is not read: its nodes are not locked");
        continue;
      }
      const Scope& sc = st_.scopes[rb.scope];
      body.clear();
      // Members of a set that exist, by label, expanded only over the labels the model has.
      // A range longer than the model is matched by one pass over the model's labels, so a
      // hostile GENERATE range costs no more than the mesh.
      auto members = [&](const std::unordered_map<std::string, std::uint32_t>& index, const std::vector<LabelSet>& sets,
                         const std::string& key, const std::vector<Label>& labels, const LabelMap& map, auto&& add) {
        if (key.empty()) return true;
        const auto it = index.find(key);
        if (it == index.end()) return false;
        for (const SetRange& rg : sets[it->second].ranges) {
          if (rg.first < 1 || rg.last < rg.first || rg.step < 1) continue;
          const auto span = static_cast<unsigned long long>(rg.last - rg.first) / static_cast<unsigned long long>(rg.step);
          spent += std::min<std::size_t>(span, labels.size()) + 1;
          if (spent > budget) return false;
          if (span >= labels.size()) {
            for (std::uint32_t i = 0; i < labels.size(); ++i)
              if (labels[i] >= rg.first && labels[i] <= rg.last && (labels[i] - rg.first) % rg.step == 0) add(i);
            continue;
          }
          for (unsigned long long k = 0; k <= span; ++k)
            if (const std::uint32_t i = map.find(rg.first + static_cast<Label>(k) * rg.step); i != kNoIndex) add(i);
        }
        return true;
      };
      auto add_node = [&](std::uint32_t n) { body.push_back(n); };
      auto add_shell = [&](std::uint32_t e) {
        for (std::uint32_t n : m.shells.nodes[e]) body.push_back(n);
        if (e < m.shells.midside.size())
          for (std::uint32_t n : m.shells.midside[e])
            if (n != kNoIndex) body.push_back(n);
      };
      auto add_other = [&](std::uint32_t o) {
        for (std::uint32_t k = m.others.node_begin[o]; k < m.others.node_begin[o + 1]; ++k) body.push_back(m.others.nodes[k]);
      };
      std::string missing;
      if (!members(sc.elset_index, sc.elsets, rb.elset, m.shells.label, shells, add_shell) ||
          !members(sc.elset_index, sc.elsets, rb.elset, m.others.label, others, add_other))
        missing = spent > budget ? "the rigid bodies' sets" : "element set " + quote_excerpt(rb.elset);
      for (const std::string* nset : {&rb.pin_nset, &rb.tie_nset})
        if (!members(sc.nset_index, sc.nsets, *nset, m.nodes.label, nodes, add_node))
          missing = spent > budget ? "the rigid bodies' sets" : "node set " + quote_excerpt(*nset);
      if (rb.ref_node > 0)
        if (const std::uint32_t n = nodes.find(rb.ref_node); n != kNoIndex) body.push_back(n);
      if (!missing.empty())
        warn(rb.file, rb.offset, rb.keyword,
             missing + (spent > budget ? " hold more members than the model has many times over" : " is not defined") +
                 "; its nodes are not locked");
      std::sort(body.begin(), body.end());
      body.erase(std::unique(body.begin(), body.end()), body.end());
      std::string name = "*RIGID BODY";
      if (!rb.elset.empty()) name += " ELSET=" + rb.elset;
      if (!rb.pin_nset.empty()) name += " PIN NSET=" + rb.pin_nset;
      if (!rb.tie_nset.empty()) name += " TIE NSET=" + rb.tie_nset;
      m.rigid_bodies.add(std::move(name), body);
    }
  }

  static bool has_mesh(const Scope& sc) { return sc.nodes.size() + sc.shells.size() + sc.others.size() > 0; }

  void collect_sources() {
    if (has_mesh(st_.scopes[0])) sources_.push_back({0, -1, 0, kNoIndex});
    for (std::size_t i = 0; i < st_.instances.size(); ++i)
      sources_.push_back({st_.instances[i].scope, static_cast<int>(i), 0, kNoIndex});
    for (std::uint32_t s = 1; s < st_.scopes.size(); ++s) {
      if (st_.scopes[s].instance_count > 0 || !has_mesh(st_.scopes[s])) continue;
      notes_.push_back({Severity::kWarning, files_[0].path.string(), 0, 0, "*PART",
                        "part '" + st_.scopes[s].name + "' has no *INSTANCE; its mesh is read where it is defined"});
      sources_.push_back({s, -1, 0, kNoIndex});
    }
    if (sources_.size() < 2) return;
    Label max_label = 0;
    for (const Source& src : sources_) {
      const Scope& sc = st_.scopes[src.scope];
      for (const auto* v : {&sc.nodes.label, &sc.shells.label, &sc.others.label})
        if (!v->empty()) max_label = std::max(max_label, *std::max_element(v->begin(), v->end()));
    }
    Label stride = 10;
    while (stride <= max_label) stride *= 10;
    constexpr std::size_t kMaxNotes = 20;
    for (std::size_t k = 0; k < sources_.size(); ++k) {
      Source& src = sources_[k];
      src.offset = static_cast<Label>(k) * stride;
      if (k == kMaxNotes) {
        notes_.push_back({Severity::kNote, files_[0].path.string(), 0, 0, "*INSTANCE",
                          "... mesh source k of " + std::to_string(sources_.size()) + " adds k * " +
                              std::to_string(stride) + " to its labels"});
      }
      if (k >= kMaxNotes) continue;
      const std::string what = src.instance >= 0
                                   ? "instance '" + st_.instances[static_cast<std::size_t>(src.instance)].name + "' of part '" +
                                         st_.scopes[src.scope].name + "'"
                                   : (src.scope == 0 ? std::string("model-level mesh") : "part '" + st_.scopes[src.scope].name + "'");
      notes_.push_back({Severity::kNote, files_[0].path.string(), 0, 0, "*INSTANCE",
                        what + ": node and element labels + " + std::to_string(src.offset)});
    }
  }

  Status make_parts(Model& model) {
    for (std::size_t s = 0; s < st_.sections.size(); ++s) {
      const ShellSection& sec = st_.sections[s];
      Part p;
      p.label = static_cast<Label>(s + 1);
      p.section = p.label;
      p.title = sec.elset;
      p.thickness = sec.thickness;
      if (!sec.material.empty()) {
        const std::string key = normalize_name(sec.material);
        auto it = st_.material_index.find(key);
        if (it == st_.material_index.end()) {
          warn(sec.file, sec.offset, sec.keyword, "material " + quote_excerpt(sec.material) + " is not defined by a *MATERIAL");
          st_.materials.push_back(sec.material);
          it = st_.material_index.emplace(key, static_cast<std::uint32_t>(st_.materials.size() - 1)).first;
        }
        // Materials are numbered in the order the deck defines them (Part keeps no name).
        p.material = static_cast<Label>(it->second + 1);
        p.material_index = it->second;
      }
      model.parts.push_back(std::move(p));
    }
    // Every material named or defined, in the same order (Model::materials[i] is material i + 1).
    st_.material_values.resize(st_.materials.size());
    for (std::size_t i = 0; i < st_.materials.size(); ++i) {
      const ReadState::MaterialValues& v = st_.material_values[i];
      const std::uint32_t m = model.materials.add(kNoLabel, v.keyword.empty() ? "*MATERIAL" : v.keyword, st_.materials[i]);
      model.materials.density[m] = v.density;
      model.materials.youngs_modulus[m] = v.youngs_modulus;
      model.materials.poisson_ratio[m] = v.poisson_ratio;
    }
    return ok_status();
  }

  template <class Cards>
  Status check_duplicates(const LabelMap& map, Cards&& card_of, const char* what, const char* keyword,
                          const Scope& sc) {
    if (map.duplicates().empty()) return ok_status();
    std::uint32_t later = kNoIndex;
    Label lbl = 0;
    for (const auto& [l, i] : map.duplicates())
      if (i < later) {
        later = i;
        lbl = l;
      }
    const std::uint32_t first = map.find(lbl);
    Error e = card_error(ErrorCode::kDuplicate,
                         std::string(what) + " " + std::to_string(lbl) + " is defined twice" + scope_label(sc),
                         files_, card_of(later), keyword);
    e.details.push_back("first definition: " + where(files_, card_of(first)));
    e.details.push_back("second definition: " + where(files_, card_of(later)));
    if (map.duplicates().size() > 1)
      e.details.push_back(std::to_string(map.duplicates().size()) + " duplicate labels in all");
    return e;
  }

  // Resolves node labels of one scope to scope-local indices in parallel; reports the first
  // element (in input order) that names a missing node, with its missing labels.
  Status resolve(std::uint32_t s) {
    Resolved& r = resolved_[s];
    if (r.done) return ok_status();
    r.done = true;
    const Scope& sc = st_.scopes[s];
    LabelMap nodes;
    nodes.build(sc.nodes.label);
    if (Status st = check_duplicates(nodes, [&](std::uint32_t i) { return sc.nodes.offset[i]; },
                                     "node", "*NODE", sc);
        !st)
      return st;
    {
      std::vector<Label> all(sc.shells.label);
      all.insert(all.end(), sc.others.label.begin(), sc.others.label.end());
      LabelMap elems;
      elems.build(all);
      const std::size_t ns = sc.shells.size();
      auto card = [&](std::uint32_t i) { return i < ns ? sc.shells.card[i] : sc.others.card[i - ns]; };
      if (Status st = check_duplicates(elems, card, "element", "*ELEMENT", sc); !st) return st;
    }
    const std::size_t n = sc.shells.size();
    r.shell_nodes.resize(n);
    const bool mid = !sc.shells.midside.empty();
    if (mid) r.shell_mid.resize(n);
    std::vector<std::uint8_t> missing(n, 0);
    auto body = [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        for (int k = 0; k < 4; ++k) {
          const std::uint32_t idx = nodes.find(sc.shells.corners[i][static_cast<std::size_t>(k)]);
          r.shell_nodes[i][static_cast<std::size_t>(k)] = idx;
          if (idx == kNoIndex) missing[i] = 1;
        }
        if (!mid) continue;
        for (int k = 0; k < 4; ++k) {
          const Label l = sc.shells.midside[i][static_cast<std::size_t>(k)];
          const std::uint32_t idx = l == kNoLabel ? kNoIndex : nodes.find(l);
          r.shell_mid[i][static_cast<std::size_t>(k)] = idx;
          if (l != kNoLabel && idx == kNoIndex) missing[i] = 1;
        }
      }
    };
    if (opt_.parallel && n > 65536)
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16384),
                        [&](const tbb::blocked_range<std::size_t>& br) { body(br.begin(), br.end()); });
    else
      body(0, n);
    std::vector<std::pair<std::uint64_t, std::vector<Label>>> bad;  // card, missing labels
    std::size_t bad_count = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!missing[i]) continue;
      if (++bad_count > kMaxDetails + 1) continue;
      std::vector<Label> labels;
      for (Label l : sc.shells.corners[i])
        if (nodes.find(l) == kNoIndex && std::find(labels.begin(), labels.end(), l) == labels.end()) labels.push_back(l);
      if (mid)
        for (Label l : sc.shells.midside[i])
          if (l != kNoLabel && nodes.find(l) == kNoIndex) labels.push_back(l);
      bad.emplace_back(sc.shells.card[i], std::move(labels));
    }
    r.other_nodes.resize(sc.others.nodes.size());
    for (std::size_t i = 0; i < sc.others.size(); ++i) {
      std::vector<Label> labels;
      for (std::uint32_t k = sc.others.node_begin[i]; k < sc.others.node_begin[i + 1]; ++k) {
        r.other_nodes[k] = nodes.find(sc.others.nodes[k]);
        if (r.other_nodes[k] == kNoIndex) labels.push_back(sc.others.nodes[k]);
      }
      if (labels.empty()) continue;
      if (++bad_count <= kMaxDetails + 1) bad.emplace_back(sc.others.card[i], std::move(labels));
    }
    if (!bad.empty()) {
      std::sort(bad.begin(), bad.end(), [](const auto& a, const auto& b) {
        return CardRef{a.first}.file() != CardRef{b.first}.file() ? CardRef{a.first}.file() < CardRef{b.first}.file()
                                                                  : a.first < b.first;
      });
      auto list = [](const std::vector<Label>& v) {
        std::string text;
        for (Label l : v) text += (text.empty() ? "" : ", ") + std::to_string(l);
        return text;
      };
      const auto& [card0, labels0] = bad.front();
      Error e = card_error(ErrorCode::kReference,
                           "element refers to undefined node" + std::string(labels0.size() > 1 ? "s " : " ") +
                               list(labels0) + scope_label(sc),
                           files_, card0, "*ELEMENT");
      e.details.push_back("missing node labels: " + list(labels0));
      for (std::size_t k = 1; k < bad.size() && k <= kMaxDetails; ++k)
        e.details.push_back(where(files_, bad[k].first) + ": missing nodes " + list(bad[k].second));
      e.details.push_back(std::to_string(bad_count) + " element(s) in all refer to undefined nodes");
      return e;
    }
    assign_sections(s, r);
    return ok_status();
  }

  // Each shell goes to the part of the first *SHELL SECTION whose element set holds it.
  void assign_sections(std::uint32_t s, Resolved& r) {
    const Scope& sc = st_.scopes[s];
    r.shell_part.assign(sc.shells.size(), kNoIndex);
    std::vector<std::pair<Label, std::uint32_t>> sorted(sc.shells.size());
    for (std::size_t i = 0; i < sc.shells.size(); ++i) sorted[i] = {sc.shells.label[i], static_cast<std::uint32_t>(i)};
    if (!std::is_sorted(sorted.begin(), sorted.end())) std::sort(sorted.begin(), sorted.end());
    std::size_t conflicts = 0;
    for (std::size_t p = 0; p < st_.sections.size(); ++p) {
      const ShellSection& sec = st_.sections[p];
      if (sec.scope != s) continue;
      auto it = sc.elset_index.find(sec.elset_key);
      if (it == sc.elset_index.end()) {
        warn(sec.file, sec.offset, sec.keyword, "element set " + quote_excerpt(sec.elset) + " is not defined; the section covers nothing");
        continue;
      }
      for (const SetRange& rg : sc.elsets[it->second].ranges) {
        auto e = std::lower_bound(sorted.begin(), sorted.end(), std::pair<Label, std::uint32_t>{rg.first, 0});
        for (; e != sorted.end() && e->first <= rg.last; ++e) {
          if (rg.step > 1 && (e->first - rg.first) % rg.step != 0) continue;
          std::uint32_t& part = r.shell_part[e->second];
          if (part == kNoIndex)
            part = static_cast<std::uint32_t>(p);
          else if (part != p)
            ++conflicts;
        }
      }
    }
    if (conflicts > 0 && !st_.sections.empty())
      notes_.push_back({Severity::kWarning, files_[0].path.string(), 0, 0, "*SHELL SECTION",
                        std::to_string(conflicts) + " shell(s)" + scope_label(sc) +
                            " are in more than one shell section; the first one is used"});
  }

  Status place(Deck& deck) {
    Model& m = deck.model;
    DeckSource& ds = deck.source;
    std::size_t total_nodes = 0, total_shells = 0, total_others = 0;
    for (const Source& src : sources_) {
      const Scope& sc = st_.scopes[src.scope];
      total_nodes += sc.nodes.size();
      total_shells += sc.shells.size();
      total_others += sc.others.size();
    }
    std::uint64_t bytes = 0;
    for (const SourceFile& f : files_) bytes += f.text.size();
    // Instances multiply the mesh; hostile input must not turn a small file into a huge model.
    if (total_nodes + total_shells + total_others > (std::size_t{2} << 20) + 16 * bytes)
      return make_error(ErrorCode::kUnsupported,
                        "the instances would create " + std::to_string(total_nodes) + " nodes and " +
                            std::to_string(total_shells + total_others) + " elements, far more than the input holds",
                        files_[0].path.string());
    for (Source& src : sources_) {
      if (src.instance < 0) continue;
      const Instance& in = st_.instances[static_cast<std::size_t>(src.instance)];
      const bool moved = in.translation[0] != 0 || in.translation[1] != 0 || in.translation[2] != 0 || in.has_rotation;
      if (!moved) continue;
      Result<CoordinateSystem> cs = instance_system(in.translation, in.has_rotation, in.axis_a, in.axis_b, in.angle_deg);
      if (!cs) {
        Error e = cs.take_error();
        const LineColumn lc = line_column_at(files_[in.file].text, in.offset);
        e.file = files_[in.file].path.string();
        e.line = lc.line;
        e.keyword = "*INSTANCE";
        return e;
      }
      cs->label = static_cast<Label>(src.instance + 1);
      src.cs = static_cast<std::uint32_t>(ds.coordinate_systems.size());
      ds.coordinate_systems.push_back(*cs);
    }
    const bool any_cs = !ds.coordinate_systems.empty();
    const bool mid = st_.any_second_order;
    if (sources_.size() == 1 && !any_cs && sources_[0].offset == 0) {
      place_single(deck, sources_[0].scope);
      return ok_status();
    }
    m.nodes.reserve(total_nodes);
    m.shells.reserve(total_shells);
    ds.node_cards.reserve(total_nodes);
    ds.shell_cards.reserve(total_shells);
    if (any_cs) ds.node_cs.reserve(total_nodes);
    if (mid) m.shells.midside.reserve(total_shells);
    for (const Source& src : sources_) {
      const Scope& sc = st_.scopes[src.scope];
      const Resolved& r = resolved_[src.scope];
      const auto base = static_cast<std::uint32_t>(m.nodes.size());
      const CoordinateSystem* cs = src.cs == kNoIndex ? nullptr : &ds.coordinate_systems[src.cs];
      for (std::size_t i = 0; i < sc.nodes.size(); ++i) {
        std::array<double, 3> p{sc.nodes.x[i], sc.nodes.y[i], sc.nodes.z[i]};
        if (cs) p = to_basic(*cs, p);
        // Finite coordinates moved by a finite instance can still overflow (1e308 + 1e308):
        // the node's line is at fault, not a later export of it.
        if (cs && !(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])))
          return card_error(ErrorCode::kParse,
                            "node " + std::to_string(sc.nodes.label[i]) +
                                ": placed by its instance it lies beyond the range of a double",
                            files_, sc.nodes.offset[i], "*NODE");
        m.nodes.x.push_back(p[0]);
        m.nodes.y.push_back(p[1]);
        m.nodes.z.push_back(p[2]);
      }
      for (Label l : sc.nodes.label) m.nodes.label.push_back(l + src.offset);
      m.nodes.flags.resize(m.nodes.flags.size() + sc.nodes.size(), 0);
      for (std::uint64_t c : sc.nodes.offset) ds.node_cards.push_back(CardRef{c});
      if (any_cs) ds.node_cs.insert(ds.node_cs.end(), sc.nodes.size(), src.cs);
      for (std::size_t i = 0; i < sc.shells.size(); ++i) {
        std::array<std::uint32_t, 4> n = r.shell_nodes[i];
        for (std::uint32_t& k : n) k += base;
        m.shells.nodes.push_back(n);
        if (mid) {
          std::array<std::uint32_t, 4> q{kNoIndex, kNoIndex, kNoIndex, kNoIndex};
          if (!r.shell_mid.empty())
            for (std::size_t k = 0; k < 4; ++k)
              if (r.shell_mid[i][k] != kNoIndex) q[k] = r.shell_mid[i][k] + base;
          m.shells.midside.push_back(q);
        }
      }
      for (Label l : sc.shells.label) m.shells.label.push_back(l + src.offset);
      m.shells.part.insert(m.shells.part.end(), r.shell_part.begin(), r.shell_part.end());
      m.shells.type.insert(m.shells.type.end(), sc.shells.type.begin(), sc.shells.type.end());
      m.shells.flags.resize(m.shells.flags.size() + sc.shells.size(), 0);
      for (std::uint64_t c : sc.shells.card) ds.shell_cards.push_back(CardRef{c});
      std::vector<std::uint32_t> nn;
      for (std::size_t i = 0; i < sc.others.size(); ++i) {
        nn.clear();
        for (std::uint32_t k = sc.others.node_begin[i]; k < sc.others.node_begin[i + 1]; ++k)
          nn.push_back(r.other_nodes[k] + base);
        const std::uint16_t kind = model_kind(m, sc.others.kind[i]);
        m.others.add(sc.others.label[i] + src.offset, kind, kNoIndex, nn);
      }
    }
    return ok_status();
  }

  // The usual case, one mesh source placed as written: the arrays move into the model.
  void place_single(Deck& deck, std::uint32_t s) {
    Model& m = deck.model;
    DeckSource& ds = deck.source;
    Scope& sc = st_.scopes[s];
    Resolved& r = resolved_[s];
    const std::size_t nn = sc.nodes.size(), ns = sc.shells.size();
    m.nodes.label = std::move(sc.nodes.label);
    m.nodes.x = std::move(sc.nodes.x);
    m.nodes.y = std::move(sc.nodes.y);
    m.nodes.z = std::move(sc.nodes.z);
    m.nodes.flags.assign(nn, 0);
    ds.node_cards.resize(nn);
    for (std::size_t i = 0; i < nn; ++i) ds.node_cards[i] = CardRef{sc.nodes.offset[i]};
    m.shells.nodes = std::move(r.shell_nodes);
    m.shells.label = std::move(sc.shells.label);
    m.shells.part = std::move(r.shell_part);
    m.shells.type = std::move(sc.shells.type);
    m.shells.flags.assign(ns, 0);
    if (st_.any_second_order) {
      if (r.shell_mid.empty()) r.shell_mid.assign(ns, {kNoIndex, kNoIndex, kNoIndex, kNoIndex});
      m.shells.midside = std::move(r.shell_mid);
    }
    ds.shell_cards.resize(ns);
    for (std::size_t i = 0; i < ns; ++i) ds.shell_cards[i] = CardRef{sc.shells.card[i]};
    std::vector<std::uint32_t> nodes;
    for (std::size_t i = 0; i < sc.others.size(); ++i) {
      nodes.assign(r.other_nodes.begin() + sc.others.node_begin[i], r.other_nodes.begin() + sc.others.node_begin[i + 1]);
      m.others.add(sc.others.label[i], model_kind(m, sc.others.kind[i]), kNoIndex, nodes);
    }
  }

  // Model kind index of a reader kind index (kind_index() searches names linearly).
  std::uint16_t model_kind(Model& m, std::uint16_t k) {
    if (kind_map_.size() < st_.kind_names.size()) kind_map_.resize(st_.kind_names.size(), 0xffff);
    if (kind_map_[k] == 0xffff) kind_map_[k] = m.others.kind_index(st_.kind_names[k]);
    return kind_map_[k];
  }

  void add_unsectioned_part(Model& m) {
    std::size_t n = 0;
    for (std::uint32_t& p : m.shells.part)
      if (p == kNoIndex) {
        p = static_cast<std::uint32_t>(m.parts.size());
        ++n;
      }
    if (n == 0) return;
    Part p;
    p.label = static_cast<Label>(m.parts.size() + 1);
    p.title = kUnsectionedTitle;
    m.parts.push_back(p);
    notes_.push_back({Severity::kWarning, files_[0].path.string(), 0, 0, "*SHELL SECTION",
                      std::to_string(n) + " shell(s) are in no *SHELL SECTION; they form part " +
                          std::to_string(p.label) + " '" + kUnsectionedTitle + "' without thickness"});
  }

  ReadState& st_;
  std::vector<SourceFile>& files_;
  const ReadOptions& opt_;
  std::vector<Resolved> resolved_;
  std::vector<Source> sources_;
  Diagnostics notes_;
  std::vector<std::uint16_t> kind_map_;
};

}  // namespace

Result<Deck> build_deck(ReadState& st, std::vector<SourceFile> files, const ReadOptions& options) {
  Builder b(st, files, options);
  return b.run();
}

Diagnostics resolve_warnings(const std::vector<SourceFile>& files, const std::vector<PendingWarning>& pending) {
  Diagnostics out;
  const std::size_t keep = std::min(pending.size(), kMaxWarnings);
  out.resize(keep);
  // Line numbers by one ascending sweep per file.
  std::vector<std::size_t> order(keep);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return pending[a].file != pending[b].file ? pending[a].file < pending[b].file : pending[a].offset < pending[b].offset;
  });
  std::optional<LineCounter> lines;
  std::uint32_t current = ~0u;
  for (std::size_t i : order) {
    const PendingWarning& w = pending[i];
    Diagnostic& d = out[i];
    d.severity = Severity::kWarning;
    d.keyword = w.keyword;
    d.message = w.message;
    if (w.file >= files.size()) continue;
    if (w.file != current) {
      lines.emplace(files[w.file].text);
      current = w.file;
    }
    d.file = files[w.file].path.string();
    d.line = lines->line_at(w.offset);
    d.column = lines->column_at(w.offset);
  }
  if (pending.size() > keep)
    out.push_back({Severity::kNote, files.empty() ? "" : files[0].path.string(), 0, 0, "",
                   std::to_string(pending.size() - keep) + " further warnings not shown"});
  return out;
}

}  // namespace mw::io::abaqus
