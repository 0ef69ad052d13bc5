// The generator's driver: plans the layout, fills the model's arrays in parallel chunks and
// applies the noise. Every node and shell is computed from its index alone, so the result
// does not depend on how TBB splits the work.
#include "core/generate/generate.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cstring>
#include <limits>

#include "core/generate/layout.h"

namespace mw::generate {

namespace {

using detail::Instance;
using detail::Layout;
using detail::Param;
using detail::Shape;
using detail::Vec3;

struct PresetName {
  Preset preset;
  const char* name;
};
constexpr PresetName kPresetNames[] = {
    {Preset::kSample, "sample"},     {Preset::kRail, "rail"},         {Preset::kPillar, "pillar"},
    {Preset::kOverlap, "overlap"},   {Preset::kAssembly, "assembly"}, {Preset::kPlate, "plate"},
    {Preset::kCylinder, "cylinder"}, {Preset::kSphere, "sphere"},
};

// Work is cut into chunks of this many nodes or shells: big enough to amortise scheduling,
// small enough to balance two cores on a single large part.
constexpr std::size_t kChunk = 16384;

struct Chunk {
  std::uint32_t instance;
  std::uint32_t begin, end;  // local index range in the instance's shape
};

std::vector<Chunk> make_chunks(const Layout& layout, bool elements) {
  std::vector<Chunk> chunks;
  for (std::size_t i = 0; i < layout.instances.size(); ++i) {
    const Shape& s = *layout.shapes[layout.instances[i].shape];
    const std::uint32_t n = elements ? s.element_count() : s.node_count();
    for (std::uint32_t b = 0; b < n; b += static_cast<std::uint32_t>(std::min<std::size_t>(kChunk, n - b)))
      chunks.push_back({static_cast<std::uint32_t>(i), b,
                        static_cast<std::uint32_t>(std::min<std::size_t>(n, b + kChunk))});
  }
  return chunks;
}

template <class F>
void for_each_chunk(const std::vector<Chunk>& chunks, F&& f) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks.size(), 1),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t c = r.begin(); c != r.end(); ++c) f(chunks[c]);
                    });
}

// splitmix64 (Steele, Lea, Flood 2014): a stateless hash of (seed, node), so each node's
// noise is fixed by its global index whatever the thread count.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
double unit(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

void fill_model(const Layout& layout, Generated& g) {
  Model& m = g.model;
  m.nodes.x.resize(layout.nodes);
  m.nodes.y.resize(layout.nodes);
  m.nodes.z.resize(layout.nodes);
  m.nodes.label.resize(layout.nodes);
  m.nodes.flags.assign(layout.nodes, 0);
  g.node_role.resize(layout.nodes);
  m.shells.nodes.resize(layout.elements);
  m.shells.label.resize(layout.elements);
  m.shells.part.resize(layout.elements);
  m.shells.type.resize(layout.elements);
  m.shells.flags.assign(layout.elements, 0);
  m.parts.resize(layout.instances.size());
  for (std::size_t i = 0; i < layout.instances.size(); ++i) {
    Part& p = m.parts[i];
    p.label = static_cast<Label>(i + 1);
    p.title = layout.instances[i].title;
    p.thickness = layout.instances[i].thickness;
    p.section = p.label;
    p.material = 1;  // one steel for the whole model
    p.material_index = 0;
  }
  // That steel, linear elastic in tonne, mm, s (MPa): what exports write as the material.
  const std::uint32_t steel = m.materials.add(1, "*MAT_ELASTIC", "steel");
  m.materials.density[steel] = 7.85e-9;
  m.materials.youngs_modulus[steel] = 210000.0;
  m.materials.poisson_ratio[steel] = 0.3;
  for_each_chunk(make_chunks(layout, false), [&](const Chunk& c) {
    const Instance& inst = layout.instances[c.instance];
    const Shape& s = *layout.shapes[inst.shape];
    for (std::uint32_t k = c.begin; k < c.end; ++k) {
      const std::size_t n = inst.node_base + k;
      const Vec3 p = s.node_position(k) + inst.offset;
      m.nodes.x[n] = p.x;
      m.nodes.y[n] = p.y;
      m.nodes.z[n] = p.z;
      m.nodes.label[n] = static_cast<Label>(n + 1);
      g.node_role[n] = s.node_role(k);
    }
  });
  for_each_chunk(make_chunks(layout, true), [&](const Chunk& c) {
    const Instance& inst = layout.instances[c.instance];
    const Shape& s = *layout.shapes[inst.shape];
    const auto base = static_cast<std::uint32_t>(inst.node_base);
    for (std::uint32_t e = c.begin; e < c.end; ++e) {
      const std::size_t n = inst.element_base + e;
      const detail::Quad q = s.element(e);
      m.shells.nodes[n] = {q[0] + base, q[1] + base, q[2] + base, q[3] + base};
      m.shells.label[n] = static_cast<Label>(n + 1);
      m.shells.part[n] = c.instance;
      m.shells.type[n] = q[3] == q[2] ? ShellType::kTria3 : ShellType::kQuad4;
    }
  });
}

// Shortest clean edge at each node of the instance's shape (noise scale), from the model's
// positions of that instance. Minimum is order-independent, so the atomics keep it exact.
std::vector<float> shortest_edges(const Layout& layout, std::uint32_t instance, const Model& m) {
  const Instance& inst = layout.instances[instance];
  const Shape& s = *layout.shapes[inst.shape];
  std::vector<std::atomic<std::uint32_t>> bits(s.node_count());
  const std::uint32_t inf = std::bit_cast<std::uint32_t>(std::numeric_limits<float>::infinity());
  for (auto& b : bits) b.store(inf, std::memory_order_relaxed);
  // Non-negative floats order like their bit patterns.
  const auto lower = [&](std::uint32_t node, float len) {
    const std::uint32_t v = std::bit_cast<std::uint32_t>(len);
    std::uint32_t cur = bits[node].load(std::memory_order_relaxed);
    while (v < cur && !bits[node].compare_exchange_weak(cur, v, std::memory_order_relaxed)) {
    }
  };
  std::vector<Chunk> chunks;
  for (std::uint32_t b = 0; b < s.element_count(); b += static_cast<std::uint32_t>(kChunk))
    chunks.push_back(
        {instance, b, static_cast<std::uint32_t>(std::min<std::size_t>(s.element_count(), b + kChunk))});
  for_each_chunk(chunks, [&](const Chunk& c) {
    for (std::uint32_t e = c.begin; e < c.end; ++e) {
      const std::array<std::uint32_t, 4>& q = m.shells.nodes[inst.element_base + e];
      for (int k = 0; k < 4; ++k) {
        const std::uint32_t a = q[k], b = q[(k + 1) % 4];
        if (a == b) continue;  // a triangle's repeated corner
        const double len =
            std::hypot(m.nodes.x[a] - m.nodes.x[b], m.nodes.y[a] - m.nodes.y[b], m.nodes.z[a] - m.nodes.z[b]);
        lower(a - static_cast<std::uint32_t>(inst.node_base), static_cast<float>(len));
        lower(b - static_cast<std::uint32_t>(inst.node_base), static_cast<float>(len));
      }
    }
  });
  std::vector<float> out(bits.size());
  for (std::size_t k = 0; k < bits.size(); ++k)
    out[k] = std::bit_cast<float>(bits[k].load(std::memory_order_relaxed));
  return out;
}

// Moves one node along its surface by a random vector in a disc of radius noise * scale *
// factor, and optionally along the normal. The tangent displacement is mapped back to
// parameters through the surface Jacobian (central differences), so the node stays on the
// exact surface. The random draw depends on `key` only, so a smaller factor shortens the same
// move.
Vec3 perturbed(const Shape& s, std::uint32_t k, double scale, double factor, std::uint64_t key,
               const Options& o) {
  const Param p = s.node_param(k);
  const auto per_mm = s.param_per_mm();
  const double eps = 1e-3 * scale;
  const double du = eps * per_mm[0], dv = eps * per_mm[1];
  const Vec3 pu = (0.5 / du) * (s.position({p.u + du, p.v, p.piece}) - s.position({p.u - du, p.v, p.piece}));
  const Vec3 pv = (0.5 / dv) * (s.position({p.u, p.v + dv, p.piece}) - s.position({p.u, p.v - dv, p.piece}));
  Vec3 n = cross(pu, pv);
  n = (1.0 / norm(n)) * n;
  const Vec3 e1 = (1.0 / norm(pu)) * pu, e2 = cross(n, e1);
  const std::uint64_t r1 = mix(key), r2 = mix(r1), r3 = mix(r2);
  const double radius = factor * o.noise * scale * std::sqrt(unit(r1)), angle = 2 * detail::kPi * unit(r2);
  const Vec3 d = (radius * std::cos(angle)) * e1 + (radius * std::sin(angle)) * e2;
  // Least squares [pu pv] x = d; exact, as d lies in their span.
  const double a = dot(pu, pu), b = dot(pu, pv), c = dot(pv, pv);
  const double ra = dot(pu, d), rb = dot(pv, d), det = a * c - b * b;
  const Param q{p.u + (c * ra - b * rb) / det, p.v + (a * rb - b * ra) / det, p.piece};
  Vec3 out = s.position(q);
  if (o.normal_noise > 0) out = out + (factor * o.normal_noise * scale * (2 * unit(r3) - 1)) * n;
  return out;
}

// A noisy shell stays valid when every corner keeps at least this fraction of its clean area,
// measured along the clean normal (so neither a concave corner nor a flip passes).
constexpr double kMinCornerAreaRatio = 0.1;
// Noise of a node on an invalid shell is halved this many times, then dropped.
constexpr std::uint8_t kMaxHalvings = 4;

// True when every corner of the noisy shell keeps kMinCornerAreaRatio of its clean area along
// the clean normal. Positions are global; n is 3 for a triangle.
bool still_valid(const Vec3 (&clean)[4], const Vec3 (&now)[4], int n) {
  Vec3 normal{};
  // Relative to a corner: copies sit metres from the origin.
  for (int k = 1; k + 1 < n; ++k) normal = normal + cross(clean[k] - clean[0], clean[k + 1] - clean[0]);
  for (int k = 0; k < n; ++k) {
    const int prev = (k + n - 1) % n, next = (k + 1) % n;
    const double before = dot(cross(clean[next] - clean[k], clean[prev] - clean[k]), normal);
    const double after = dot(cross(now[next] - now[k], now[prev] - now[k]), normal);
    if (!(after >= kMinCornerAreaRatio * before)) return false;
  }
  return true;
}

template <class F>
void for_range(std::size_t n, F&& f) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t k = r.begin(); k != r.end(); ++k) f(k);
                    });
}

// Noise on one part. The shells of a part use only its own nodes, so parts are independent
// and the scratch arrays are part-sized. Returns the number of nodes whose move was shortened.
std::size_t noise_instance(const Layout& layout, std::uint32_t i, const std::vector<float>& scale,
                           const Options& o, Generated& g) {
  Model& m = g.model;
  const Instance& inst = layout.instances[i];
  const Shape& s = *layout.shapes[inst.shape];
  const std::size_t nodes = s.node_count(), base = inst.node_base;
  const auto clean = [&](std::size_t k) {
    return Vec3{m.nodes.x[base + k], m.nodes.y[base + k], m.nodes.z[base + k]};
  };
  const auto movable = [&](std::size_t k) {
    const NodeRole role = g.node_role[base + k];
    return role == NodeRole::kInterior || (role == NodeRole::kCrease && !o.keep_features);
  };
  const std::uint64_t seed_key = mix(o.seed ^ 0x6d6573687772ull);
  std::vector<Vec3> moved(nodes);
  std::vector<std::uint8_t> halvings(nodes, 0), redo(nodes, 1), dirty(nodes, 0);
  // Random moves first; then, as long as a shell is no longer valid, shorten the moves of its
  // nodes. Validity depends on positions only, so the outcome is independent of threading.
  for (int pass = 0;; ++pass) {
    for_range(nodes, [&](std::size_t k) {
      dirty[k] = redo[k];
      if (!redo[k]) return;
      redo[k] = 0;
      const double factor = halvings[k] > kMaxHalvings ? 0.0 : std::ldexp(1.0, -halvings[k]);
      const auto n = static_cast<std::uint32_t>(k);
      moved[k] = movable(k) && factor > 0
                     ? perturbed(s, n, scale[k], factor, seed_key ^ mix(base + k), o) + inst.offset
                     : clean(k);
    });
    std::atomic<bool> any{false};
    for_range(s.element_count(), [&](std::size_t e) {
      const auto& q = m.shells.nodes[inst.element_base + e];
      const std::size_t local[4] = {q[0] - base, q[1] - base, q[2] - base, q[3] - base};
      if (!(dirty[local[0]] | dirty[local[1]] | dirty[local[2]] | dirty[local[3]])) return;
      Vec3 before[4], now[4];
      for (int k = 0; k < 4; ++k) {
        before[k] = clean(local[k]);
        now[k] = moved[local[k]];
      }
      if (still_valid(before, now, q[3] == q[2] ? 3 : 4)) return;
      any.store(true, std::memory_order_relaxed);
      // Several shells may flag one node: every writer stores the same 1.
      for (std::size_t k : local)
        if (movable(k)) std::atomic_ref<std::uint8_t>(redo[k]).store(1, std::memory_order_relaxed);
    });
    if (!any.load()) break;
    // After the halvings a flagged node goes back to its clean place; a shell whose nodes
    // are all clean is valid, so this ends.
    for (std::size_t k = 0; k < nodes; ++k)
      if (redo[k]) halvings[k] = pass >= kMaxHalvings ? kMaxHalvings + 1 : halvings[k] + 1;
  }
  for_range(nodes, [&](std::size_t k) {
    m.nodes.x[base + k] = moved[k].x;
    m.nodes.y[base + k] = moved[k].y;
    m.nodes.z[base + k] = moved[k].z;
  });
  return static_cast<std::size_t>(
      std::count_if(halvings.begin(), halvings.end(), [](std::uint8_t h) { return h > 0; }));
}

std::size_t apply_noise(const Layout& layout, const Options& o, Generated& g) {
  // Copies share a shape, so the edge scale is computed once per shape (from clean positions).
  std::vector<std::vector<float>> scale(layout.shapes.size());
  for (std::uint32_t i = 0; i < layout.instances.size(); ++i) {
    auto& sc = scale[layout.instances[i].shape];
    if (sc.empty()) sc = shortest_edges(layout, i, g.model);
  }
  std::atomic<std::size_t> reduced{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, layout.instances.size(), 1),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) {
                        const auto inst = static_cast<std::uint32_t>(i);
                        reduced += noise_instance(layout, inst, scale[layout.instances[i].shape], o, g);
                      }
                    });
  return reduced.load();
}

}  // namespace

std::optional<Preset> parse_preset(std::string_view name) {
  for (const PresetName& p : kPresetNames)
    if (name == p.name) return p.preset;
  return std::nullopt;
}

const char* preset_name(Preset p) {
  for (const PresetName& n : kPresetNames)
    if (n.preset == p) return n.name;
  return "?";
}

const char* preset_names() { return "sample, rail, pillar, overlap, assembly, plate, cylinder, sphere"; }

Result<std::size_t> planned_element_count(const Options& options) {
  if (Status st = detail::validate_options(options); !st) return st.take_error();
  Result<Layout> layout = detail::plan_layout(options);
  if (!layout) return layout.take_error();
  return layout->elements;
}

Result<Generated> generate(const Options& options) {
  if (Status st = detail::validate_options(options); !st) return st.take_error();
  Result<Layout> planned = detail::plan_layout(options);
  if (!planned) return planned.take_error();
  const Layout& layout = *planned;
  if (layout.nodes >= kNoIndex)
    return make_error(ErrorCode::kInvalidArgument, "too many nodes for 32-bit indices");
  Generated g;
  g.surface = layout.surface;
  g.element_size = layout.element_size;
  g.copies = layout.copies;
  g.holes = layout.holes;
  g.penetration = layout.penetration;
  fill_model(layout, g);
  if (options.noise > 0 || options.normal_noise > 0) g.noise_reduced = apply_noise(layout, options, g);
  return g;
}

}  // namespace mw::generate
