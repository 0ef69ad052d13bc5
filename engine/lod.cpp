#include "engine/lod.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cmath>
#include <limits>

namespace mw::engine {

namespace {

constexpr std::uint32_t kEmpty = std::numeric_limits<std::uint32_t>::max();
constexpr float kFeatureWeight = 64.0f;

std::uint64_t mix64(std::uint64_t k) {  // splitmix64 finaliser: spreads grid keys over the table
  k ^= k >> 30;
  k *= 0xbf58476d1ce4e5b9ULL;
  k ^= k >> 27;
  k *= 0x94d049bb133111ebULL;
  return k ^ (k >> 31);
}

// Open-addressing table from a 64-bit key to a dense id (0, 1, 2, ... in first-seen order).
class DenseIds {
 public:
  explicit DenseIds(std::size_t expected) {
    const std::size_t cap = std::bit_ceil(std::max<std::size_t>(16, expected * 2));
    keys_.assign(cap, 0);
    ids_.assign(cap, kEmpty);
    mask_ = cap - 1;
  }
  // The id of `key`, a new one if unseen; `is_new` says which.
  std::uint32_t insert(std::uint64_t key, bool& is_new) {
    for (std::size_t i = mix64(key) & mask_;; i = (i + 1) & mask_) {
      if (ids_[i] == kEmpty) {
        keys_[i] = key;
        ids_[i] = next_++;
        is_new = true;
        return ids_[i];
      }
      if (keys_[i] == key) {
        is_new = false;
        return ids_[i];
      }
    }
  }
  std::uint32_t size() const { return next_; }

 private:
  std::vector<std::uint64_t> keys_;
  std::vector<std::uint32_t> ids_;
  std::size_t mask_ = 0;
  std::uint32_t next_ = 0;
};

// Set of cluster triangles, identified by their sorted corner triple (orientation ignored: the
// fill is two-sided).
class TriangleSet {
 public:
  explicit TriangleSet(std::size_t expected) {
    const std::size_t cap = std::bit_ceil(std::max<std::size_t>(16, expected * 2));
    slots_.assign(cap, kEmpty);
    mask_ = cap - 1;
  }
  // True if (a, b, c) was not in the set; `tris` holds the triangles added so far (3 each).
  bool insert(std::array<std::uint32_t, 3> t, const std::vector<std::uint32_t>& tris, std::uint32_t index) {
    std::sort(t.begin(), t.end());
    const std::uint64_t h = mix64((std::uint64_t(t[0]) << 32 | t[1]) ^ mix64(t[2]));
    for (std::size_t i = h & mask_;; i = (i + 1) & mask_) {
      const std::uint32_t s = slots_[i];
      if (s == kEmpty) {
        slots_[i] = index;
        return true;
      }
      std::array<std::uint32_t, 3> o{tris[3 * s], tris[3 * s + 1], tris[3 * s + 2]};
      std::sort(o.begin(), o.end());
      if (o == t) return false;
    }
  }

 private:
  std::vector<std::uint32_t> slots_;
  std::size_t mask_ = 0;
};

// Clusters `m` points (xyz float, 3 per point) on a grid of cell `cell` anchored at `lo`:
// returns the cluster of each point; `clusters` gets the count.
std::vector<std::uint32_t> grid_cluster(std::span<const float> xyz, std::size_t m, const std::array<double, 3>& lo,
                                        double cell, std::uint32_t& clusters) {
  DenseIds ids(m);
  std::vector<std::uint32_t> out(m);
  constexpr std::uint64_t kAxis = (1u << 21) - 1;
  for (std::size_t i = 0; i < m; ++i) {
    std::uint64_t key = 0;
    for (int a = 0; a < 3; ++a) {
      const double q = std::floor((double(xyz[3 * i + a]) - lo[a]) / cell);
      const std::uint64_t c = !(q > 0) ? 0 : q >= double(kAxis) ? kAxis : std::uint64_t(q);  // NaN: cell 0
      key |= c << (21 * a);
    }
    bool is_new = false;
    out[i] = ids.insert(key, is_new);
  }
  clusters = ids.size();
  return out;
}

double median_edge(std::span<const float> p, std::span<const std::uint32_t> fill) {
  const std::size_t ns = fill.size() / 6;
  const std::size_t step = std::max<std::size_t>(1, ns / 65536);
  std::vector<double> len;
  len.reserve(ns / step + 1);
  for (std::size_t e = 0; e < ns; e += step) {
    const std::uint32_t a = fill[6 * e], b = fill[6 * e + 1];
    if (a == b) continue;  // deleted shell
    const double dx = p[3 * a] - p[3 * b], dy = p[3 * a + 1] - p[3 * b + 1], dz = p[3 * a + 2] - p[3 * b + 2];
    const double l = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (l > 0 && std::isfinite(l)) len.push_back(l);
  }
  if (len.empty()) return 0;
  std::nth_element(len.begin(), len.begin() + std::ptrdiff_t(len.size() / 2), len.end());
  return len[len.size() / 2];
}

// Maps `tris` / `features` of the level below through `map` into `level`, dropping the ones
// whose corners merged and the duplicates.
void map_elements(const std::vector<std::uint32_t>& tris, const std::vector<std::uint32_t>& tri_shell,
                  const std::vector<std::uint32_t>& features, std::span<const std::uint32_t> map, LodLevel& level) {
  TriangleSet set(tri_shell.size());
  for (std::size_t t = 0; t < tri_shell.size(); ++t) {
    const std::array<std::uint32_t, 3> c{map[tris[3 * t]], map[tris[3 * t + 1]], map[tris[3 * t + 2]]};
    if (c[0] == c[1] || c[1] == c[2] || c[0] == c[2]) continue;
    if (!set.insert(c, level.tris, level.triangles())) continue;
    level.tris.insert(level.tris.end(), c.begin(), c.end());
    level.tri_shell.push_back(tri_shell[t]);
  }
  DenseIds seen(features.size() / 4);
  for (std::size_t f = 0; f + 3 < features.size(); f += 4) {
    std::uint32_t a = map[features[f]], b = map[features[f + 1]];
    if (a == b) continue;
    if (a > b) std::swap(a, b);
    bool is_new = false;
    seen.insert(std::uint64_t(a) << 32 | b, is_new);
    if (!is_new) continue;
    const std::uint32_t v[4] = {a, b, features[f + 2], 0};
    level.features.insert(level.features.end(), v, v + 4);
  }
}

}  // namespace

ShellLod ShellLod::build(std::span<const float> positions, std::span<const std::uint32_t> fill_index,
                         std::span<const std::uint32_t> features, std::uint32_t min_clusters) {
  ShellLod lod;
  const std::size_t nn = positions.size() / 3;
  lod.base_edge_ = median_edge(positions, fill_index);
  if (nn == 0 || !(lod.base_edge_ > 0)) return lod;
  std::array<double, 3> lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::infinity()};
  for (std::size_t i = 0; i < nn; ++i)
    for (int a = 0; a < 3; ++a)
      if (std::isfinite(positions[3 * i + a])) lo[a] = std::min(lo[a], double(positions[3 * i + a]));
  for (double& v : lo)
    if (!std::isfinite(v)) v = 0;

  // Level 0's "triangles" are the shells' own, over node indices.
  std::vector<std::uint32_t> tris, tri_shell;
  const std::size_t ns = fill_index.size() / 6;
  tris.reserve(ns * 6);
  tri_shell.reserve(ns * 2);
  for (std::size_t e = 0; e < ns; ++e)
    for (int h = 0; h < 2; ++h) {
      const std::uint32_t* t = fill_index.data() + 6 * e + 3 * h;
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
      tris.insert(tris.end(), t, t + 3);
      tri_shell.push_back(std::uint32_t(e));
    }
  std::vector<std::uint32_t> feats(features.begin(), features.end());
  std::vector<float> below(positions.begin(), positions.end());  // positions of the level below
  std::size_t below_count = nn;
  // Nodes on emphasised edges (borders, creases, free edges) pull their cluster's mean: the
  // outlines stay straight where the cells are coarse.
  // Nodes of no live shell (solids, beams, masses, deleted shells) and non-finite ones weigh
  // nothing: they must not pull the surface.
  lod.weight_.assign(nn, 0.0f);
  for (std::size_t e = 0; e < ns; ++e)
    for (int j = 0; j < 6; ++j) {
      const std::uint32_t n = fill_index[6 * e + std::size_t(j)];
      if (n < nn && fill_index[6 * e] != fill_index[6 * e + 1]) lod.weight_[n] = 1.0f;
    }
  for (std::size_t f = 0; f + 1 < features.size(); f += 4)
    for (int j = 0; j < 2; ++j)
      if (features[f + j] < nn && lod.weight_[features[f + j]] > 0) lod.weight_[features[f + j]] = kFeatureWeight;
  for (std::size_t n = 0; n < nn; ++n)
    if (!(std::isfinite(positions[3 * n]) && std::isfinite(positions[3 * n + 1]) && std::isfinite(positions[3 * n + 2])))
      lod.weight_[n] = 0.0f;
  // Cells grow by sqrt(2) a level (about half the triangles), so a level can be chosen close
  // to the wanted size on screen.
  double cell = 2 * lod.base_edge_;
  for (int k = 1; k <= int(kMaxLevels); ++k, cell *= std::sqrt(2.0)) {
    LodLevel level;
    level.cell_size = cell;
    std::uint32_t clusters = 0;
    level.from_below = grid_cluster(below, below_count, lo, cell, clusters);
    if (k > 1 && (clusters < min_clusters || double(clusters) > 0.85 * double(below_count))) break;
    map_elements(tris, tri_shell, feats, level.from_below, level);
    tris = level.tris;
    tri_shell = level.tri_shell;
    feats = level.features;
    lod.levels_.push_back(std::move(level));
    // Counts and sums for the next level's clustering (mean positions).
    lod.accumulate_level(lod.levels_.size() - 1, positions);
    const LodLevel& top = lod.levels_.back();
    below.assign(std::size_t(top.clusters()) * 3, 0.0f);
    for (std::uint32_t c = 0; c < top.clusters(); ++c) lod.mean(k, c, &below[3 * c]);
    below_count = top.clusters();
    if (clusters < min_clusters) break;
  }
  return lod;
}

std::uint32_t ShellLod::cluster_of(std::uint32_t n, int k) const {
  std::uint32_t c = n;
  for (int i = 0; i < k; ++i) c = levels_[std::size_t(i)].from_below[c];
  return c;
}

void ShellLod::accumulate_level(std::size_t k, std::span<const float> positions) {
  sums_.resize(levels_.size());
  weights_.resize(levels_.size());
  LodLevel& l = levels_[k];
  std::uint32_t clusters = 0;
  for (std::uint32_t c : l.from_below) clusters = std::max(clusters, c + 1);
  l.count.assign(clusters, 0);
  std::vector<double>& sum = sums_[k];
  std::vector<double>& wsum = weights_[k];
  sum.assign(std::size_t(clusters) * 3, 0.0);
  wsum.assign(clusters, 0.0);
  if (k == 0) {  // level 1 from the nodes
    const std::size_t nn = std::min(positions.size() / 3, l.from_below.size());
    for (std::size_t n = 0; n < nn; ++n) {
      const std::uint32_t c = l.from_below[n];
      const double w = n < weight_.size() ? weight_[n] : 1.0;
      ++l.count[c];
      if (!(w > 0)) continue;  // 0 * NaN would still poison the sum
      wsum[c] += w;
      for (int a = 0; a < 3; ++a) sum[3 * c + a] += w * positions[3 * n + a];
    }
    return;
  }
  const LodLevel& lower = levels_[k - 1];  // level k+1 from the clusters of level k
  for (std::size_t c = 0; c < l.from_below.size(); ++c) {
    const std::uint32_t p = l.from_below[c];
    l.count[p] += lower.count[c];
    wsum[p] += weights_[k - 1][c];
    for (int a = 0; a < 3; ++a) sum[3 * p + a] += sums_[k - 1][3 * c + a];
  }
}

void ShellLod::compute_positions(std::span<const float> positions) {
  for (std::size_t k = 0; k < levels_.size(); ++k) accumulate_level(k, positions);
}

void ShellLod::move_nodes(std::span<const std::uint32_t> nodes, std::span<const float> old_xyz,
                          std::span<const float> new_xyz, std::vector<std::vector<std::uint32_t>>& touched) {
  touched.resize(levels_.size());
  if (levels_.empty()) return;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i] >= levels_[0].from_below.size()) continue;
    const double w = nodes[i] < weight_.size() ? weight_[nodes[i]] : 1.0;
    if (!(w > 0)) continue;
    const double d[3] = {w * (double(new_xyz[3 * i]) - old_xyz[3 * i]), w * (double(new_xyz[3 * i + 1]) - old_xyz[3 * i + 1]),
                         w * (double(new_xyz[3 * i + 2]) - old_xyz[3 * i + 2])};
    std::uint32_t c = nodes[i];
    for (std::size_t k = 0; k < levels_.size(); ++k) {
      c = levels_[k].from_below[c];
      for (int a = 0; a < 3; ++a) sums_[k][3 * c + a] += d[a];
      touched[k].push_back(c);
    }
  }
}

void ShellLod::restore_sums(std::vector<std::vector<double>> sums) {
  assert(sums.size() == sums_.size());
  if (sums.size() == sums_.size()) sums_ = std::move(sums);
}

void ShellLod::mean(int k, std::uint32_t c, float* out) const {
  const std::size_t l = std::size_t(k - 1);
  const double w = weights_[l][c] > 0 ? weights_[l][c] : 1.0;
  for (int a = 0; a < 3; ++a) out[a] = static_cast<float>(sums_[l][3 * c + a] / w);
}

int ShellLod::choose_level(const Camera& camera, int w, int h, const glm::dvec3& lo, const glm::dvec3& hi,
                           double max_pixels) const {
  if (levels_.empty() || w <= 0 || h <= 0 || !(max_pixels > 0)) return 0;
  double pixels_per_unit = 0;
  if (camera.perspective) {
    // The scale where the model comes nearest the eye: finer than needed further away, never
    // coarser.
    const glm::dvec3 eye = camera.eye();
    double depth = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 8; ++i) {
      const glm::dvec3 q(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
      depth = std::min(depth, glm::dot(q - eye, camera.forward));
    }
    if (!std::isfinite(depth)) return 0;
    depth = std::max(depth, camera.near_plane);
    pixels_per_unit = double(h) / (2.0 * depth * std::tan(camera.fov_y * 0.5));
  } else {
    pixels_per_unit = double(h) / std::max(camera.ortho_height, 1e-30);
  }
  int best = 0;
  for (std::size_t k = 0; k < levels_.size(); ++k)
    if (levels_[k].cell_size * pixels_per_unit <= max_pixels) best = int(k) + 1;
  return best;
}

}  // namespace mw::engine
