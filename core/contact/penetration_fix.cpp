// The automatic fix of penetrations and perforations (penetration_fix.h): requests from the
// check, the fall-off through the deformation weights on geodesic distances, and the quality
// guard on the incremental evaluator.
#include "core/contact/penetration_fix.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <numeric>
#include <string>
#include <utility>

#include "core/deform/weights.h"
#include "core/geodesic/geodesic.h"
#include "core/model/rigid.h"
#include "core/quality/evaluator.h"

namespace mw::contact {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

Vec3 position(const Model& m, std::uint32_t i) { return {m.nodes.x[i], m.nodes.y[i], m.nodes.z[i]}; }

bool live(const Model& m, std::uint32_t s) { return (m.shells.flags[s] & kShellDeleted) == 0; }

int corner_count(const Model& m, std::uint32_t s) { return m.shells.is_triangle(s) ? 3 : 4; }

// Unit normal of shell s at the model's positions (quads: the diagonals' cross product, the
// normal LS-DYNA and the check use); zero for a degenerate shell.
Vec3 shell_normal(const Model& m, std::uint32_t s) {
  const auto& q = m.shells.nodes[s];
  if (m.shells.is_triangle(s)) return normalized(cross(position(m, q[1]) - position(m, q[0]), position(m, q[2]) - position(m, q[0])));
  return normalized(cross(position(m, q[2]) - position(m, q[0]), position(m, q[3]) - position(m, q[1])));
}

// Whether a corner of shell s at `now`'s positions turns against the shell's normal in
// `input` (the criteria miss a flipped shell: its metrics are its mirror's). The same test as
// relax's acceptance guard.
bool folded(const Model& input, const Model& now, std::uint32_t s) {
  const auto& q = input.shells.nodes[s];
  const int n = corner_count(input, s);
  const Vec3 ref = n == 3 ? cross(position(input, q[1]) - position(input, q[0]), position(input, q[2]) - position(input, q[0]))
                          : cross(position(input, q[2]) - position(input, q[0]), position(input, q[3]) - position(input, q[1]));
  for (int c = 0; c < n; ++c) {
    const Vec3 p = position(now, q[c]);
    if (dot(cross(position(now, q[(c + 1) % n]) - p, position(now, q[(c + n - 1) % n]) - p), ref) <= 0) return true;
  }
  return false;
}

// The pushes of one iteration: per node the largest asked for.
class Pushes {
 public:
  explicit Pushes(std::size_t node_count) : slot_(node_count, kNoIndex) {}
  void add(std::uint32_t node, const Vec3& d) {
    const double n2 = norm2(d);
    if (!(n2 > 0) || !std::isfinite(n2)) return;
    std::uint32_t& k = slot_[node];
    if (k == kNoIndex) {
      k = static_cast<std::uint32_t>(nodes_.size());
      nodes_.push_back(node);
      push_.push_back(d);
    } else if (n2 > norm2(push_[k])) {
      push_[k] = d;
    }
  }
  void clear() {
    for (std::uint32_t n : nodes_) slot_[n] = kNoIndex;
    nodes_.clear();
    push_.clear();
  }
  std::span<const std::uint32_t> nodes() const { return nodes_; }
  std::span<const Vec3> push() const { return push_; }
  // The push of `node`, or nullptr.
  const Vec3* find(std::uint32_t node) const { return slot_[node] == kNoIndex ? nullptr : &push_[slot_[node]]; }

 private:
  std::vector<std::uint32_t> slot_;
  std::vector<std::uint32_t> nodes_;
  std::vector<Vec3> push_;
};

// The nodes of one side of a request: a node, an edge or a shell's corners.
struct Side {
  std::array<std::uint32_t, 4> nodes{};
  int count = 0;
  std::span<const std::uint32_t> span() const { return {nodes.data(), static_cast<std::size_t>(count)}; }
};

Side node_side(NodeIndex n) { return {{n.value, 0, 0, 0}, 1}; }
Side edge_side(const std::array<NodeIndex, 2>& e) { return {{e[0].value, e[1].value, 0, 0}, 2}; }
Side shell_side(const Model& m, ShellIndex s) {
  Side side;
  const auto& q = m.shells.nodes[s.value];
  side.count = corner_count(m, s.value);
  for (int k = 0; k < side.count; ++k) side.nodes[k] = q[k];
  return side;
}

class Fixer {
 public:
  Fixer(const Model& input, const Topology& topo, const FixParams& params, const quality::Criteria& criteria)
      : input_(input), topo_(topo), p_(params), criteria_(criteria), work_(input), pushes_(input.nodes.size()),
        local_(input.nodes.size(), kNoIndex), guard_pulled_(input.nodes.size(), 0), touched_(input.nodes.size(), 0),
        pushed_ever_(input.nodes.size(), 0) {}

  Result<FixResult> run(const FixControl& control) {
    const Clock::time_point t0 = Clock::now();
    FixResult out;
    FixStats& st = out.stats;
    hold(st);
    thickness_ = shell_thicknesses(input_);
    quality_.evaluate(work_, topo_, criteria_);
    base_fail_.resize(input_.shells.size());
    for (std::size_t s = 0; s < base_fail_.size(); ++s)
      base_fail_[s] = quality_.status()[s] == quality::ElementStatus::kFailure ? 1 : 0;
    st.failed_before = quality_.total().failed, st.warned_before = quality_.total().warned;
    st.margin = p_.margin >= 0 ? p_.margin : 0.0;

    PenetrationReport best_report;
    for (int iteration = 0;; ++iteration) {
      const Clock::time_point tc = Clock::now();
      Result<PenetrationReport> checked = check_penetrations(work_, p_.check);
      st.check_seconds += seconds_since(tc);
      if (!checked) return checked.take_error();
      PenetrationReport report = std::move(*checked);
      if (iteration == 0) out.before = report;
      const std::size_t left = report.nodes.size() + report.edges.size() + report.perforations.size();
      if (control.progress) control.progress(iteration, left);
      // The best state so far (the input counts): what the fix falls back to (before
      // this iteration pushes).
      if (iteration == 0 || better(report, best_report)) {
        best_x_ = work_.nodes.x, best_y_ = work_.nodes.y, best_z_ = work_.nodes.z;
        best_report = report;
      }
      bool stop = false;
      if (left == 0) st.stop = FixStop::kClean, stop = true;
      else if (control.cancel && control.cancel->load()) st.stop = FixStop::kCancelled, stop = true;
      else if (iteration >= p_.max_iterations) st.stop = FixStop::kIterationLimit, stop = true;
      if (!stop) {
        const bool perforations = !report.perforations.empty();
        pushes_.clear();
        if (perforations) request_perforations(report, st);
        else request_penetrations(report, st);
        std::size_t moved = 0;
        if (!pushes_.nodes().empty()) {
          Status s = push(st, moved);
          if (!s) return s.error();
        }
        if (moved == 0) {
          st.stop = FixStop::kNoProgress;
          stop = true;
        } else {
          ++st.iterations;
          st.perforation_iterations += perforations ? 1 : 0;
        }
      }
      if (stop) {
        if (st.stop != FixStop::kCancelled && better(best_report, report)) {
          keep_best();
          st.stop = FixStop::kKeptBest;
          out.after = std::move(best_report);
        } else {
          out.after = std::move(report);
        }
        break;
      }
    }
    finish(out);
    st.seconds = seconds_since(t0);
    return out;
  }

 private:
  // Fewer perforations, or as many and fewer penetrations and edge contacts.
  static bool better(const PenetrationReport& a, const PenetrationReport& b) {
    const std::size_t ea = a.nodes.size() + a.edges.size(), eb = b.nodes.size() + b.edges.size();
    return a.perforations.size() < b.perforations.size() || (a.perforations.size() == b.perforations.size() && ea < eb);
  }

  // Puts work_ back to the best state's positions and brings the quality evaluation along.
  void keep_best() {
    std::vector<std::uint32_t> changed;
    for (std::size_t i = 0; i < work_.nodes.size(); ++i)
      if (work_.nodes.x[i] != best_x_[i] || work_.nodes.y[i] != best_y_[i] || work_.nodes.z[i] != best_z_[i]) {
        work_.nodes.x[i] = best_x_[i], work_.nodes.y[i] = best_y_[i], work_.nodes.z[i] = best_z_[i];
        changed.push_back(static_cast<std::uint32_t>(i));
      }
    if (!changed.empty()) quality_.update(work_, topo_, changed);
  }

  // Held nodes: locked flags, the caller's lock, rigid parts and bodies unless unlocked.
  void hold(FixStats& st) {
    const std::size_t n = input_.nodes.size();
    held_ = rigid_nodes(input_, rigid_parts(input_));
    for (std::size_t i = 0; i < n; ++i) {
      if (!p_.unlock.empty() && p_.unlock[i]) held_[i] = 0;
      st.rigid_held += held_[i] != 0;
      if ((input_.nodes.flags[i] & kNodeLocked) || (!p_.lock.empty() && p_.lock[i])) held_[i] = 1;
      st.held_nodes += held_[i] != 0;
    }
  }

  bool movable(const Side& side) const {
    for (std::uint32_t n : side.span())
      if (held_[n]) return false;
    return true;
  }

  double margin_for(double contact, FixStats& st) const {
    if (p_.margin >= 0) return p_.margin;
    const double m = kDefaultMarginShare * contact;
    st.margin = std::max(st.margin, m);
    return m;
  }

  // Side `a` moves along u, side `b` against it, `delta` apart in all: the movable side takes
  // it all, or each half when both may move. False when neither may.
  bool request(const Side& a, const Side& b, const Vec3& u, double delta) {
    const bool ma = movable(a), mb = movable(b);
    if (!ma && !mb) return false;
    const double da = ma && mb ? 0.5 * delta : ma ? delta : 0.0;
    const double db = delta - da;
    if (ma)
      for (std::uint32_t n : a.span()) pushes_.add(n, u * da);
    if (mb)
      for (std::uint32_t n : b.span()) pushes_.add(n, u * -db);
    return true;
  }

  double node_thickness(std::uint32_t n) const {
    const double t = n < thickness_.node.size() ? thickness_.node[n] : std::numeric_limits<double>::quiet_NaN();
    return std::isfinite(t) ? t : 0.0;
  }
  double shell_thickness(std::uint32_t s) const {
    const double t = s < thickness_.shell.size() ? thickness_.shell[s] : std::numeric_limits<double>::quiet_NaN();
    return std::isfinite(t) ? t : 0.0;
  }

  bool node_in_part(std::uint32_t n, PartIndex part) const {
    for (std::uint32_t s : topo_.node_shells.row(n))
      if (live(work_, s) && work_.shells.part[s] == part.value) return true;
    return false;
  }

  // +1 / -1: the side of the plane (c, normal) most of `part`'s nodes within kSideRings edge
  // rings of the edge lie on, counting only nodes in no perforated region; 0 undecided.
  int local_side(const std::array<NodeIndex, 2>& edge, PartIndex part, const Vec3& c, const Vec3& normal,
                 const PenetrationReport& report) {
    std::vector<std::uint32_t> ring = {edge[0].value, edge[1].value}, next, seen = ring;
    for (std::uint32_t n : ring) local_[n] = 0;
    long votes = 0;
    for (int r = 0; r < kSideRings && !ring.empty(); ++r) {
      next.clear();
      for (std::uint32_t u : ring)
        for (std::uint32_t v : topo_.node_edge_neighbours.row(u)) {
          if (local_[v] != kNoIndex || !node_in_part(v, part)) continue;
          local_[v] = 0;
          seen.push_back(v);
          next.push_back(v);
          if (v < report.node_perforated.size() && report.node_perforated[v]) continue;
          const double d = dot(position(work_, v) - c, normal);
          votes += d > 0 ? 1 : d < 0 ? -1 : 0;
        }
      std::swap(ring, next);
    }
    for (std::uint32_t n : seen) local_[n] = kNoIndex;
    return votes > 0 ? 1 : votes < 0 ? -1 : 0;
  }

  void request_perforations(const PenetrationReport& report, FixStats& st) {
    // The majority of a part against another: the side its penetrating nodes outside the
    // perforated regions lie on, by the penetrated shell's normal.
    std::map<std::pair<std::uint32_t, std::uint32_t>, long> majority;
    for (const NodePenetration& np : report.nodes) {
      if (np.node.value < report.node_perforated.size() && report.node_perforated[np.node.value]) continue;
      const double d = dot(np.push, shell_normal(work_, np.shell.value));
      majority[{np.node_part.value, np.shell_part.value}] += d > 0 ? 1 : d < 0 ? -1 : 0;
    }
    for (const Perforation& pf : report.perforations) {
      const Vec3 normal = shell_normal(work_, pf.shell.value);
      if (norm2(normal) == 0) continue;
      const double sa = dot(position(work_, pf.edge[0].value) - pf.point, normal);
      const double sb = dot(position(work_, pf.edge[1].value) - pf.point, normal);
      int side = local_side(pf.edge, pf.edge_part, pf.point, normal, report);
      if (side == 0) {
        const auto it = majority.find({pf.edge_part.value, pf.shell_part.value});
        if (it != majority.end()) side = it->second > 0 ? 1 : it->second < 0 ? -1 : 0;
      }
      if (side == 0) side = std::abs(sa) >= std::abs(sb) ? (sa > 0 ? 1 : -1) : (sb > 0 ? 1 : -1);
      for (int k = 0; k < 2; ++k) {
        const double s = k == 0 ? sa : sb;
        if ((s > 0 ? 1 : -1) == side && s != 0) continue;  // on its side already
        const std::uint32_t w = pf.edge[k].value;
        const double contact = 0.5 * (node_thickness(w) + shell_thickness(pf.shell.value));
        const double delta = std::abs(s) + contact + margin_for(contact, st);
        request(node_side(pf.edge[k]), shell_side(work_, pf.shell), normal * double(side), delta);
      }
    }
  }

  void request_penetrations(const PenetrationReport& report, FixStats& st) {
    for (const NodePenetration& np : report.nodes) {
      const double contact = np.depth + np.distance;
      const double delta = p_.fraction * np.depth + margin_for(contact, st);
      request(node_side(np.node), shell_side(work_, np.shell), np.push, delta);
    }
    for (const EdgeContact& ec : report.edges) {
      Vec3 u = normalized(ec.point - ec.other_point);
      if (norm2(u) == 0) {
        // Edges that touch: apart along the first shell's normal.
        u = shell_normal(work_, ec.shell.value);
        if (norm2(u) == 0) continue;
      }
      const double contact = ec.depth + ec.distance;
      const double delta = p_.fraction * ec.depth + margin_for(contact, st);
      request(edge_side(ec.edge), edge_side(ec.other_edge), u, delta);
    }
  }

  // The fall-off radius: kFalloffEdges mean edges around the pushed nodes, at least
  // kFalloffPerPush times the largest push; or the caller's.
  double falloff_radius() const {
    double longest = 0.0, sum = 0.0;
    std::size_t edges = 0;
    for (std::size_t k = 0; k < pushes_.nodes().size(); ++k) {
      const std::uint32_t n = pushes_.nodes()[k];
      longest = std::max(longest, norm(pushes_.push()[k]));
      for (std::uint32_t v : topo_.node_edge_neighbours.row(n)) sum += norm(position(work_, v) - position(work_, n)), ++edges;
    }
    if (p_.falloff > 0) return p_.falloff;
    const double mean_edge = edges ? sum / double(edges) : 0.0;
    return std::max(kFalloffEdges * mean_edge, kFalloffPerPush * longest);
  }

  // Spreads the pushes over their neighbourhood (see the header), guards the quality and moves
  // `work_`. `moved`: nodes whose position changed.
  Status push(FixStats& st, std::size_t& moved) {
    const double radius = falloff_radius();
    st.falloff = radius;
    const std::span<const std::uint32_t> pushed = pushes_.nodes();
    for (std::uint32_t n : pushed) pushed_ever_[n] = 1;

    // The region: nodes within `radius` of the pushed node they were reached from, through the
    // mesh; held nodes are taken in (the border) but not grown from.
    std::vector<std::uint32_t> region(pushed.begin(), pushed.end());
    std::vector<std::uint32_t> root(pushed.begin(), pushed.end());
    for (std::size_t k = 0; k < region.size(); ++k) local_[region[k]] = static_cast<std::uint32_t>(k);
    for (std::size_t k = 0; k < region.size(); ++k) {
      const std::uint32_t u = region[k];
      if (held_[u]) continue;
      const Vec3 origin = position(work_, root[k]);
      for (std::uint32_t v : topo_.node_edge_neighbours.row(u)) {
        if (local_[v] != kNoIndex || norm(position(work_, v) - origin) > radius) continue;
        local_[v] = static_cast<std::uint32_t>(region.size());
        region.push_back(v);
        root.push_back(root[k]);
      }
    }
    std::vector<std::uint8_t> mask(work_.nodes.size(), 0);
    for (std::uint32_t n : region) mask[n] = 1, local_[n] = kNoIndex;

    Result<geodesic::RegionDistance> rd = geodesic::RegionDistance::build(work_, topo_, mask);
    if (!rd) return rd.error();
    const std::span<const NodeIndex> nodes = rd->nodes();
    std::vector<NodeIndex> sources, held;
    for (std::uint32_t n : pushed)
      if (rd->local_index(NodeIndex(n)) != kNoIndex) sources.push_back(NodeIndex(n));
    for (NodeIndex n : nodes)
      if (held_[n.value]) held.push_back(n);
    std::vector<double> d_origin(nodes.size(), kInf), d_held(nodes.size(), kInf);
    if (!sources.empty()) {
      Result<std::vector<double>> d = rd->distances(sources);
      if (!d) return d.error();
      d_origin = std::move(*d);
    }
    if (!held.empty()) {
      Result<std::vector<double>> d = rd->distances(held);
      if (!d) return d.error();
      d_held = std::move(*d);
    }

    // The push of the nearest pushed node, carried outward in order of d_origin.
    std::vector<std::uint32_t> order(nodes.size());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return d_origin[a] < d_origin[b]; });
    std::vector<Vec3> carried(nodes.size());
    std::vector<std::uint8_t> has(nodes.size(), 0);
    for (std::uint32_t l : order) {
      const std::uint32_t n = nodes[l].value;
      if (const Vec3* own = pushes_.find(n)) {
        carried[l] = *own, has[l] = 1;
        continue;
      }
      if (!std::isfinite(d_origin[l])) continue;
      Vec3 sum;
      int count = 0;
      for (std::uint32_t v : topo_.node_edge_neighbours.row(n)) {
        const std::uint32_t lv = rd->local_index(NodeIndex(v));
        if (lv == kNoIndex || !has[lv] || !(d_origin[lv] < d_origin[l])) continue;
        sum += carried[lv], ++count;
      }
      if (count) carried[l] = sum * (1.0 / count), has[l] = 1;
    }

    // Equation (1) on the geodesic ball: d_border = min(radius - d_origin, d_held).
    deform::WeightParams wp;
    wp.basis = deform::Basis::kSmoothstep;
    field_nodes_.clear();
    field_step_.clear();
    for (std::size_t l = 0; l < nodes.size(); ++l) {
      const std::uint32_t n = nodes[l].value;
      if (held_[n] || !has[l]) continue;
      const bool own = pushes_.find(n) != nullptr;
      const double d_border = std::min(radius - d_origin[l], d_held[l]);
      const double w = own ? 1.0 : deform::final_weight(wp, deform::raw_weight(d_origin[l], std::max(d_border, 0.0)),
                                                        std::max(d_border, 0.0));
      if (!(w > 0)) continue;
      field_nodes_.push_back(n);
      field_step_.push_back(carried[l] * w);
    }
    // Pushed nodes outside every region shell (a fall-off shorter than their edges) still move.
    for (std::size_t k = 0; k < pushed.size(); ++k)
      if (rd->local_index(NodeIndex(pushed[k])) == kNoIndex && !held_[pushed[k]]) {
        field_nodes_.push_back(pushed[k]);
        field_step_.push_back(pushes_.push()[k]);
      }
    midside_follow();
    return guard_and_move(st, moved);
  }

  // Mid-side nodes of second-order shells that nothing pushed move with their edge's corners.
  void midside_follow() {
    const Shells& sh = work_.shells;
    if (sh.midside.size() != sh.size()) return;
    for (std::size_t k = 0; k < field_nodes_.size(); ++k) local_[field_nodes_[k]] = static_cast<std::uint32_t>(k);
    const std::size_t corners_in_field = field_nodes_.size();
    for (std::size_t k = 0; k < corners_in_field; ++k)
      for (std::uint32_t s : topo_.node_shells.row(field_nodes_[k])) {
        if (!live(work_, s)) continue;
        const int c = corner_count(work_, s);
        for (int e = 0; e < c; ++e) {
          const std::uint32_t m = sh.midside[s][e];
          if (m >= work_.nodes.size() || held_[m] || pushes_.find(m) || local_[m] != kNoIndex) continue;
          const std::uint32_t a = sh.nodes[s][e], b = sh.nodes[s][(e + 1) % c];
          Vec3 step;
          if (local_[a] != kNoIndex && local_[a] < corners_in_field) step += field_step_[local_[a]];
          if (local_[b] != kNoIndex && local_[b] < corners_in_field) step += field_step_[local_[b]];
          local_[m] = static_cast<std::uint32_t>(field_nodes_.size());
          field_nodes_.push_back(m);
          field_step_.push_back(step * 0.5);
        }
      }
    for (std::uint32_t n : field_nodes_) local_[n] = kNoIndex;
  }

  // Moves the field's nodes, then while a shell that passed in the input fails (criteria,
  // unless allow_worse) or any shell folds, halves the moves of its nodes, at last takes them
  // back. Each round raises some node's level, and a shell whose nodes are all back is the
  // shell as this iteration found it, which passed: it ends.
  Status guard_and_move(FixStats& st, std::size_t& moved) {
    const std::size_t f = field_nodes_.size();
    std::vector<Vec3> start(f);
    std::vector<int> level(f, 0);
    for (std::size_t k = 0; k < f; ++k) {
      const std::uint32_t n = field_nodes_[k];
      start[k] = position(work_, n);
      local_[n] = static_cast<std::uint32_t>(k);
    }
    auto place = [&](std::size_t k) {
      const double scale = level[k] == 0 ? 1.0 : level[k] <= kGuardHalvings ? std::ldexp(1.0, -level[k]) : 0.0;
      const Vec3 p = start[k] + field_step_[k] * scale;
      const std::uint32_t n = field_nodes_[k];
      work_.nodes.x[n] = scale == 0.0 ? start[k].x : p.x;
      work_.nodes.y[n] = scale == 0.0 ? start[k].y : p.y;
      work_.nodes.z[n] = scale == 0.0 ? start[k].z : p.z;
    };
    for (std::size_t k = 0; k < f; ++k) place(k);
    std::vector<std::uint32_t> changed(field_nodes_.begin(), field_nodes_.end());
    std::vector<std::uint8_t> seen(work_.shells.size(), 0);
    std::vector<std::uint32_t> bad, seen_list;
    const bool has_mid = work_.shells.midside.size() == work_.shells.size();
    for (int round = 0; !changed.empty(); ++round) {
      quality_.update(work_, topo_, changed);
      bad.clear();
      for (std::uint32_t n : changed)
        for (std::uint32_t s : topo_.node_shells.row(n)) {
          if (seen[s] || !live(work_, s)) continue;
          seen[s] = 1, seen_list.push_back(s);
          const bool fails = !p_.allow_worse && !base_fail_[s] && quality_.status()[s] == quality::ElementStatus::kFailure;
          if (fails || (folded(input_, work_, s) && !folded(input_, input_, s))) bad.push_back(s);
        }
      for (std::uint32_t s : seen_list) seen[s] = 0;
      seen_list.clear();
      changed.clear();
      for (std::uint32_t s : bad) {
        const auto& q = work_.shells.nodes[s];
        const int c = corner_count(work_, s);
        for (int e = 0; e < 2 * c; ++e) {
          const std::uint32_t n = e < c ? q[e] : has_mid ? work_.shells.midside[s][e - c] : kNoIndex;
          if (n >= work_.nodes.size() || local_[n] == kNoIndex) continue;
          const std::uint32_t k = local_[n];
          if (level[k] > kGuardHalvings) continue;
          ++level[k];
          place(k);
          guard_pulled_[n] = 1;
          changed.push_back(n);
        }
      }
      std::sort(changed.begin(), changed.end());
      changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
    }
    moved = 0;
    for (std::size_t k = 0; k < f; ++k) {
      const std::uint32_t n = field_nodes_[k];
      local_[n] = kNoIndex;
      if (work_.nodes.x[n] != start[k].x || work_.nodes.y[n] != start[k].y || work_.nodes.z[n] != start[k].z) {
        ++moved;
        touched_[n] = 1;
      }
    }
    (void)st;
    return ok_status();
  }

  RemainReason reason(const Side& a, const Side& b) const {
    if (!movable(a) && !movable(b)) return RemainReason::kLockedBothSides;
    for (const Side* side : {&a, &b})
      for (std::uint32_t n : side->span())
        if (guard_pulled_[n]) return RemainReason::kWouldFail;
    return RemainReason::kIterationLimit;
  }

  void finish(FixResult& out) {
    FixStats& st = out.stats;
    const PenetrationReport& after = out.after;
    for (const Perforation& pf : after.perforations)
      out.remaining.push_back({RemainKind::kPerforation, pf.edge[0], pf.edge[1], pf.shell, pf.edge_part, pf.shell_part, 0.0,
                               reason(edge_side(pf.edge), shell_side(work_, pf.shell))});
    for (const NodePenetration& np : after.nodes)
      out.remaining.push_back({RemainKind::kNode, np.node, NodeIndex{}, np.shell, np.node_part, np.shell_part, np.depth,
                               reason(node_side(np.node), shell_side(work_, np.shell))});
    for (const EdgeContact& ec : after.edges)
      out.remaining.push_back({RemainKind::kEdge, ec.edge[0], ec.edge[1], ec.other_shell, ec.part, ec.other_part, ec.depth,
                               reason(edge_side(ec.edge), edge_side(ec.other_edge))});
    for (const RemainingItem& r : out.remaining) ++out.remaining_by_reason[static_cast<std::size_t>(r.reason)];

    double max2 = 0.0;
    for (std::size_t i = 0; i < work_.nodes.size(); ++i) {
      st.pushed_nodes += pushed_ever_[i];
      st.guard_pulled_back += guard_pulled_[i];
      if (!touched_[i]) continue;
      const Vec3 d = position(work_, static_cast<std::uint32_t>(i)) - position(input_, static_cast<std::uint32_t>(i));
      if (std::memcmp(&work_.nodes.x[i], &input_.nodes.x[i], sizeof(double)) == 0 &&
          std::memcmp(&work_.nodes.y[i], &input_.nodes.y[i], sizeof(double)) == 0 &&
          std::memcmp(&work_.nodes.z[i], &input_.nodes.z[i], sizeof(double)) == 0)
        continue;
      out.nodes.push_back(static_cast<std::uint32_t>(i));
      out.x.push_back(work_.nodes.x[i]), out.y.push_back(work_.nodes.y[i]), out.z.push_back(work_.nodes.z[i]);
      max2 = std::max(max2, norm2(d));
    }
    st.nodes_moved = out.nodes.size();
    st.max_displacement = std::sqrt(max2);
    st.failed_after = quality_.total().failed, st.warned_after = quality_.total().warned;
    for (std::size_t s = 0; s < base_fail_.size(); ++s)
      st.newly_failing += live(work_, static_cast<std::uint32_t>(s)) && !base_fail_[s] &&
                          quality_.status()[s] == quality::ElementStatus::kFailure;
  }

  const Model& input_;
  const Topology& topo_;
  const FixParams& p_;
  const quality::Criteria& criteria_;
  Model work_;  // the positions being fixed
  Pushes pushes_;
  Thicknesses thickness_;
  quality::QualityEvaluator quality_;
  std::vector<std::uint8_t> base_fail_;  // per shell: fails in the input
  std::vector<std::uint8_t> held_;       // per node: never moves
  std::vector<std::uint32_t> local_;     // per node scratch index, kNoIndex between uses
  std::vector<std::uint8_t> guard_pulled_, touched_, pushed_ever_;  // per node
  std::vector<std::uint32_t> field_nodes_;
  std::vector<Vec3> field_step_;
  std::vector<double> best_x_, best_y_, best_z_;  // positions of the best check so far
};

}  // namespace

std::string_view fix_stop_name(FixStop s) {
  switch (s) {
    case FixStop::kClean: return "clean";
    case FixStop::kNoProgress: return "no progress";
    case FixStop::kIterationLimit: return "iteration limit";
    case FixStop::kCancelled: return "cancelled";
    case FixStop::kKeptBest: return "kept the best state";
  }
  return "clean";
}

std::string_view remain_reason_name(RemainReason r) {
  switch (r) {
    case RemainReason::kLockedBothSides: return "locked on both sides";
    case RemainReason::kWouldFail: return "would make elements fail";
    case RemainReason::kIterationLimit: return "iteration limit";
  }
  return "iteration limit";
}

std::string_view remain_reason_key(RemainReason r) {
  switch (r) {
    case RemainReason::kLockedBothSides: return "locked_both_sides";
    case RemainReason::kWouldFail: return "would_fail";
    case RemainReason::kIterationLimit: return "iteration_limit";
  }
  return "iteration_limit";
}

Result<FixResult> fix_penetrations(const Model& model, const Topology& topo, const FixParams& params,
                                   const FixControl& control) {
  auto bad = [](const std::string& what) { return make_error(ErrorCode::kInvalidArgument, "fix penetrations: " + what); };
  if (!(params.fraction > 0.0 && params.fraction <= 1.0)) return bad("fraction must lie in (0, 1]");
  if (!std::isfinite(params.margin)) return bad("the margin must be a finite length");
  if (!std::isfinite(params.falloff) || params.falloff < 0.0) return bad("the fall-off radius must be a finite length >= 0");
  if (params.max_iterations < 0 || params.max_iterations > kMaxFixIterations)
    return bad("max_iterations must lie in 0.." + std::to_string(kMaxFixIterations));
  if (!std::isfinite(params.check.min_depth) || params.check.min_depth < 0) return bad("min_depth must be a finite length >= 0");
  const std::size_t n = model.nodes.size();
  if (!params.lock.empty() && params.lock.size() != n)
    return bad("the lock mask has " + std::to_string(params.lock.size()) + " entries for " + std::to_string(n) + " nodes");
  if (!params.unlock.empty() && params.unlock.size() != n)
    return bad("the unlock mask has " + std::to_string(params.unlock.size()) + " entries for " + std::to_string(n) + " nodes");
  if (topo.node_shells.rows() != n || topo.shell_edges.size() != model.shells.size())
    return bad("the topology was not built from this model");
  std::optional<quality::Criteria> preset;
  if (!params.criteria) preset = quality::preset_criteria("crash");
  const quality::Criteria& criteria = params.criteria ? *params.criteria : *preset;
  Fixer fixer(model, topo, params, criteria);
  return fixer.run(control);
}

Result<edit::Edit> fix_penetrations_edit(edit::Document& doc, const FixParams& params, FixResult* result,
                                         const FixControl& control) {
  const Topology& topo = doc.topology();
  Result<FixResult> r = fix_penetrations(doc.model(), topo, params, control);
  if (!r) return r.take_error();
  std::vector<NodeIndex> nodes;
  nodes.reserve(r->nodes.size());
  for (std::uint32_t i : r->nodes) nodes.push_back(NodeIndex(i));
  Result<edit::Edit> e = edit::move_nodes_edit(doc, nodes, r->x, r->y, r->z, "fix penetrations");
  if (result) *result = std::move(*r);
  return e;
}

std::vector<PartIndex> parts_of_nodes(const Model& model, std::span<const std::uint8_t> node_mask) {
  std::vector<PartIndex> out;
  if (node_mask.size() != model.nodes.size()) return out;
  const std::size_t parts = model.parts.size();
  std::vector<std::uint8_t> has(parts, 0), outside(parts, 0);
  const Shells& sh = model.shells;
  const bool has_mid = sh.midside.size() == sh.size();
  for (std::size_t s = 0; s < sh.size(); ++s) {
    if (!live(model, static_cast<std::uint32_t>(s)) || sh.part[s] >= parts) continue;
    has[sh.part[s]] = 1;
    const int c = corner_count(model, static_cast<std::uint32_t>(s));
    bool all = true;
    for (int k = 0; k < c; ++k) all = all && node_mask[sh.nodes[s][k]] != 0;
    if (has_mid)
      for (int k = 0; k < c; ++k)
        if (const std::uint32_t m = sh.midside[s][k]; m < node_mask.size()) all = all && node_mask[m] != 0;
    if (!all) outside[sh.part[s]] = 1;
  }
  for (std::size_t p = 0; p < parts; ++p)
    if (has[p] && !outside[p]) out.push_back(PartIndex(static_cast<std::uint32_t>(p)));
  return out;
}

}  // namespace mw::contact
