#include "core/io/nastran/nastran_resolve.h"

#include <cmath>
#include <utility>

namespace mw::io::nastran {

namespace {

std::string card_name_at(const std::vector<SourceFile>& files, const CardSpan& span) {
  char buf[16];
  return std::string(card_name_of(line_at(files[span.file].view(), span.begin).text, buf));
}

Error card_error(ErrorCode code, std::string message, const std::vector<SourceFile>& files,
                 const CardSpan& span) {
  return make_error(code, std::move(message), files[span.file].path.string(), static_cast<int>(span.line), 1,
                    card_name_at(files, span));
}

enum class State : std::uint8_t { kTodo, kOnStack, kDone };

class Resolver {
 public:
  Resolver(const std::vector<ParsedBlock::Coord>& coords, const RawGrids& grids,
           const std::vector<SourceFile>& files, std::span<const CardSpan> cards,
           std::vector<CoordinateSystem>& systems, const LabelMap& cid_map)
      : coords_(coords),
        grids_(grids),
        files_(files),
        cards_(cards),
        systems_(systems),
        cid_map_(cid_map),
        state_(coords.size(), State::kTodo) {}

  Status run() {
    for (std::size_t i = 0; i < coords_.size(); ++i) {
      if (state_[i] != State::kTodo) continue;
      Status s = resolve_from(static_cast<std::uint32_t>(i));
      if (!s) return s;
    }
    return ok_status();
  }

 private:
  const CardSpan& span(std::uint32_t i) const { return cards_[coords_[i].card]; }

  // System index `i` depends on: RID (CORD2x) or the CP systems of its grids (CORD1x).
  // Appends them to `deps`; kNoIndex stands for basic.
  Status dependencies(std::uint32_t i, std::vector<std::uint32_t>& deps) const {
    const ParsedBlock::Coord& c = coords_[i];
    deps.clear();
    if (!c.by_grids) {
      if (c.rid == 0) return ok_status();
      const std::uint32_t d = cid_map_.find(c.rid);
      if (d == kNoIndex)
        return card_error(ErrorCode::kReference,
                          "coordinate system " + std::to_string(c.cid) + " is defined relative to system " +
                              std::to_string(c.rid) + " (RID), which no CORDxx card defines",
                          files_, span(i));
      deps.push_back(d);
      return ok_status();
    }
    for (Label g : c.g) {
      const std::uint32_t n = grids_.map->find(g);
      if (n == kNoIndex)
        return card_error(ErrorCode::kReference,
                          "coordinate system " + std::to_string(c.cid) + " is defined by GRID " +
                              std::to_string(g) + ", which is not defined",
                          files_, span(i));
      const Label cp = grids_.cp[n];
      if (cp == 0) continue;
      const std::uint32_t d = cid_map_.find(cp);
      if (d == kNoIndex)
        return card_error(ErrorCode::kReference,
                          "GRID " + std::to_string(g) + " (defining system " + std::to_string(c.cid) +
                              ") is given in system " + std::to_string(cp) + ", which no CORDxx card defines",
                          files_, span(i));
      deps.push_back(d);
    }
    return ok_status();
  }

  Vec3 grid_basic(Label g) const {
    const std::uint32_t n = grids_.map->find(g);
    const Label cp = grids_.cp[n];
    const Vec3 x{grids_.x[n], grids_.y[n], grids_.z[n]};
    return cp == 0 ? x : to_basic(systems_[cid_map_.find(cp)], x);
  }

  Status compute(std::uint32_t i) {
    const ParsedBlock::Coord& c = coords_[i];
    CoordinateSystem& cs = systems_[i];
    cs.label = c.cid;
    cs.kind = c.kind;
    Vec3 a = c.a, b = c.b, p = c.c;
    if (c.by_grids) {
      a = grid_basic(c.g[0]);
      b = grid_basic(c.g[1]);
      p = grid_basic(c.g[2]);
    } else if (c.rid != 0) {
      const CoordinateSystem& ref = systems_[cid_map_.find(c.rid)];
      a = to_basic(ref, a);
      b = to_basic(ref, b);
      p = to_basic(ref, p);
    }
    bool finite = std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]);
    for (const Vec3& q : {b, p}) finite = finite && std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]);
    if (!finite)
      return card_error(ErrorCode::kParse,
                        "coordinate system " + std::to_string(c.cid) +
                            ": its points lie beyond the range of a double in basic",
                        files_, span(i));
    if (!set_axes_from_points(cs, a, b, p))
      return card_error(ErrorCode::kParse,
                        "coordinate system " + std::to_string(c.cid) +
                            ": its three points coincide or lie on one line, so they define no axes",
                        files_, span(i));
    return ok_status();
  }

  // Depth-first in dependency order with an explicit stack (reference chains in a hostile deck
  // can be as long as the deck).
  Status resolve_from(std::uint32_t start) {
    std::vector<std::uint32_t> stack{start};
    std::vector<std::uint32_t> deps;
    state_[start] = State::kOnStack;
    while (!stack.empty()) {
      const std::uint32_t i = stack.back();
      Status s = dependencies(i, deps);
      if (!s) return s;
      bool pushed = false;
      for (std::uint32_t d : deps) {
        if (state_[d] == State::kDone) continue;
        if (state_[d] == State::kOnStack) return cycle_error(stack, d);
        state_[d] = State::kOnStack;
        stack.push_back(d);
        pushed = true;
        break;
      }
      if (pushed) continue;
      s = compute(i);
      if (!s) return s;
      state_[i] = State::kDone;
      stack.pop_back();
    }
    return ok_status();
  }

  Error cycle_error(const std::vector<std::uint32_t>& stack, std::uint32_t again) const {
    std::size_t from = 0;
    while (from < stack.size() && stack[from] != again) ++from;
    std::string chain;
    Error e = card_error(ErrorCode::kParse, "", files_, span(again));
    for (std::size_t k = from; k < stack.size(); ++k) {
      chain += std::to_string(coords_[stack[k]].cid) + " -> ";
      e.details.push_back("system " + std::to_string(coords_[stack[k]].cid) + " at " +
                          card_location(files_, span(stack[k])));
    }
    chain += std::to_string(coords_[again].cid);
    e.message = "coordinate systems reference each other in a cycle: " + chain;
    return e;
  }

  const std::vector<ParsedBlock::Coord>& coords_;
  const RawGrids& grids_;
  const std::vector<SourceFile>& files_;
  std::span<const CardSpan> cards_;
  std::vector<CoordinateSystem>& systems_;
  const LabelMap& cid_map_;
  std::vector<State> state_;
};

}  // namespace

std::string card_location(const std::vector<SourceFile>& files, const CardSpan& span) {
  return files[span.file].path.string() + ":" + std::to_string(span.line);
}

Status resolve_coordinate_systems(const std::vector<ParsedBlock::Coord>& coords, const RawGrids& grids,
                                  const std::vector<SourceFile>& files, std::span<const CardSpan> cards,
                                  std::vector<CoordinateSystem>& systems, LabelMap& cid_map) {
  std::vector<Label> cids(coords.size());
  for (std::size_t i = 0; i < coords.size(); ++i) cids[i] = coords[i].cid;
  cid_map.build(cids);
  if (!cid_map.duplicates().empty()) {
    const auto [cid, later] = cid_map.duplicates().front();
    const std::uint32_t first = cid_map.find(cid);
    Error e =
        card_error(ErrorCode::kDuplicate, "coordinate system " + std::to_string(cid) + " is defined twice",
                   files, cards[coords[later].card]);
    e.details.push_back("first at " + card_location(files, cards[coords[first].card]));
    e.details.push_back("again at " + card_location(files, cards[coords[later].card]));
    return e;
  }
  systems.assign(coords.size(), CoordinateSystem{});
  Resolver r(coords, grids, files, cards, systems, cid_map);
  return r.run();
}

}  // namespace mw::io::nastran
