#include "core/topology/solid_faces.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cassert>
#include <cctype>
#include <string>

namespace mw {

namespace {

struct KindClass {
  std::string_view name;
  OtherClass cls;
};

// Every kind name the four readers put into Model::others (core/io/*: LS-DYNA keyword without
// '*', Radioss keyword without '/', Nastran card name, Abaqus TYPE=), with how it is drawn.
constexpr KindClass kKindTable[] = {
    // LS-DYNA
    {"ELEMENT_SOLID", OtherClass::kSolidHexa},
    {"ELEMENT_TSHELL", OtherClass::kSolidHexa},  // thick shell: an 8-node brick
    {"ELEMENT_BEAM", OtherClass::kLine},         // N3 orients the section
    {"ELEMENT_DISCRETE", OtherClass::kLine},
    {"ELEMENT_SEATBELT", OtherClass::kLine},     // N3, N4 only for 2D belts
    {"ELEMENT_MASS", OtherClass::kPoint},
    {"ELEMENT_INERTIA", OtherClass::kPoint},
    {"ELEMENT_SPH", OtherClass::kPoint},
    // OpenRadioss
    {"BRICK", OtherClass::kSolidHexa},  // nodes 5-8 blank for tetrahedral formulations
    {"TETRA4", OtherClass::kSolidTetra},
    {"TETRA10", OtherClass::kSolidTetra},
    {"PENTA6", OtherClass::kSolidPenta},
    {"BEAM", OtherClass::kLine},
    {"SPRING", OtherClass::kLine},  // nodes 3-6 of multi-node springs are not drawn
    {"RIVET", OtherClass::kLine},
    {"TRUSS", OtherClass::kLine},
    {"QUAD", OtherClass::kPlanar},
    {"TRIA", OtherClass::kPlanar},
    {"RBODY", OtherClass::kRigid},
    // Nastran (RBE2, RBE3 also Radioss)
    {"CHEXA", OtherClass::kSolidHexa},
    {"CPENTA", OtherClass::kSolidPenta},
    {"CTETRA", OtherClass::kSolidTetra},
    {"CPYRAM", OtherClass::kSolidPyramid},
    {"CBAR", OtherClass::kLine},  // G0 orientation grid ignored
    {"CBEAM", OtherClass::kLine},
    {"CBUSH", OtherClass::kLine},
    {"CGAP", OtherClass::kLine},
    {"CBUSH1D", OtherClass::kLine},
    {"CROD", OtherClass::kLine},
    {"CTUBE", OtherClass::kLine},
    {"CONROD", OtherClass::kLine},
    {"CVISC", OtherClass::kLine},
    {"CELAS1", OtherClass::kLine},  // one grid blank: grounded, drawn as a point
    {"CELAS2", OtherClass::kLine},
    {"CELAS3", OtherClass::kPoint},  // scalar points: no grid, nothing to draw
    {"CELAS4", OtherClass::kPoint},
    {"CDAMP1", OtherClass::kLine},
    {"CDAMP2", OtherClass::kLine},
    {"CDAMP3", OtherClass::kPoint},
    {"CDAMP4", OtherClass::kPoint},
    {"CMASS1", OtherClass::kPoint},
    {"CMASS2", OtherClass::kPoint},
    {"CMASS3", OtherClass::kPoint},
    {"CMASS4", OtherClass::kPoint},
    {"CONM1", OtherClass::kPoint},
    {"CONM2", OtherClass::kPoint},
    {"RBAR", OtherClass::kRigid},
    {"RBAR1", OtherClass::kRigid},
    {"RROD", OtherClass::kRigid},
    {"RTRPLT", OtherClass::kRigid},
    {"RBE1", OtherClass::kRigid},
    {"RBE2", OtherClass::kRigid},
    {"RBE3", OtherClass::kRigid},
    // Abaqus / CalculiX
    {"C3D4", OtherClass::kSolidTetra},
    {"C3D4H", OtherClass::kSolidTetra},
    {"C3D10", OtherClass::kSolidTetra},
    {"C3D10M", OtherClass::kSolidTetra},
    {"C3D10H", OtherClass::kSolidTetra},
    {"C3D5", OtherClass::kSolidPyramid},
    {"C3D13", OtherClass::kSolidPyramid},
    {"C3D6", OtherClass::kSolidPenta},
    {"C3D15", OtherClass::kSolidPenta},
    {"SC6R", OtherClass::kSolidPenta},
    {"C3D8", OtherClass::kSolidHexa},
    {"C3D8R", OtherClass::kSolidHexa},
    {"C3D8I", OtherClass::kSolidHexa},
    {"C3D8H", OtherClass::kSolidHexa},
    {"C3D8RH", OtherClass::kSolidHexa},
    {"C3D20", OtherClass::kSolidHexa},
    {"C3D20R", OtherClass::kSolidHexa},
    {"C3D20H", OtherClass::kSolidHexa},
    {"C3D20RH", OtherClass::kSolidHexa},
    {"SC8R", OtherClass::kSolidHexa},
    {"B31", OtherClass::kLine},
    {"B31H", OtherClass::kLine},
    {"B33", OtherClass::kLine},
    {"B21", OtherClass::kLine},
    {"B22", OtherClass::kLineQuadratic},
    {"B32", OtherClass::kLineQuadratic},
    {"T3D2", OtherClass::kLine},
    {"T3D3", OtherClass::kLineQuadratic},
    {"T2D2", OtherClass::kLine},
    {"SPRINGA", OtherClass::kLine},
    {"SPRING2", OtherClass::kLine},
    {"SPRING1", OtherClass::kPoint},  // to ground
    {"DASHPOTA", OtherClass::kLine},
    {"DASHPOT2", OtherClass::kLine},
    {"DASHPOT1", OtherClass::kPoint},
    {"CONN3D2", OtherClass::kLine},
    {"GAPUNI", OtherClass::kLine},
    {"MASS", OtherClass::kPoint},
    {"ROTARYI", OtherClass::kPoint},
    {"R3D3", OtherClass::kRigid},
    {"R3D4", OtherClass::kRigid},
    {"RB3D2", OtherClass::kRigid},
    {"CPS3", OtherClass::kPlanar},
    {"CPS4", OtherClass::kPlanar},
    {"CPS8", OtherClass::kPlanar},
    {"CPE3", OtherClass::kPlanar},
    {"CPE4", OtherClass::kPlanar},
    {"CPE8", OtherClass::kPlanar},
    {"CAX3", OtherClass::kPlanar},
    {"CAX4", OtherClass::kPlanar},
};

// Corner-face tables, 0-based, a triangle with -1 last. Hexa: bottom 0-1-2-3, top 4-5-6-7 (the
// node order of LS-DYNA, Radioss, Nastran and Abaqus alike); penta: triangles 0-1-2 and 3-4-5.
constexpr int kHexaFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
constexpr int kPentaFaces[5][4] = {{0, 2, 1, -1}, {3, 4, 5, -1}, {0, 1, 4, 3}, {1, 2, 5, 4}, {2, 0, 3, 5}};
constexpr int kTetraFaces[4][4] = {{0, 2, 1, -1}, {0, 1, 3, -1}, {1, 2, 3, -1}, {2, 0, 3, -1}};
constexpr int kPyramidFaces[5][4] = {{0, 3, 2, 1}, {0, 1, 4, -1}, {1, 2, 4, -1}, {2, 3, 4, -1}, {3, 0, 4, -1}};
constexpr int kMaxFaces = 6;

using Face = std::array<std::uint32_t, 4>;
constexpr Face kNoFace{kNoIndex, kNoIndex, kNoIndex, kNoIndex};

// Writes up to kMaxFaces faces of one solid into `out` (unused slots kNoFace); a face whose
// corners collapse to fewer than three distinct nodes is dropped, one with three is a triangle.
void solid_faces(OtherClass cls, std::span<const std::uint32_t> nodes, Face* out) {
  std::fill(out, out + kMaxFaces, kNoFace);
  std::size_t n = nodes.size();
  // A hexahedron kind with another node count: blanks dropped by the reader (Radioss tetrahedral
  // BRICK: 4), or LS-DYNA's 10-node tetrahedron in the two-card *ELEMENT_SOLID (corners first).
  if (cls == OtherClass::kSolidHexa && n != 8 && n != 20)
    cls = n == 4 || n == 10  ? OtherClass::kSolidTetra
          : n == 5 || n == 13 ? OtherClass::kSolidPyramid
          : n == 6 || n == 15 ? OtherClass::kSolidPenta
                              : cls;
  const std::size_t corners = cls == OtherClass::kSolidHexa ? 8 : cls == OtherClass::kSolidPenta ? 6
                              : cls == OtherClass::kSolidPyramid ? 5 : 4;
  if (n < corners) return;
  std::array<std::uint32_t, 8> c{};
  std::copy_n(nodes.begin(), corners, c.begin());
  // Distinct corners, in order of first appearance.
  std::array<std::uint32_t, 8> distinct{};
  std::size_t nd = 0;
  for (std::size_t i = 0; i < corners; ++i)
    if (std::find(distinct.begin(), distinct.begin() + nd, c[i]) == distinct.begin() + nd) distinct[nd++] = c[i];
  if (nd < 4) return;
  if (nd == 4 && corners > 4) {
    // LS-DYNA's tetrahedron as a hexahedron (N4 = N5 = ... = N8): its "bottom face" 1-2-3-4
    // holds all four corners, so the collapsed hexahedron faces would be wrong.
    std::copy_n(distinct.begin(), 4, c.begin());
    cls = OtherClass::kSolidTetra;
  }
  const int (*table)[4] = cls == OtherClass::kSolidHexa    ? kHexaFaces
                          : cls == OtherClass::kSolidPenta ? kPentaFaces
                          : cls == OtherClass::kSolidTetra ? kTetraFaces
                                                           : kPyramidFaces;
  const int faces = cls == OtherClass::kSolidHexa ? 6 : cls == OtherClass::kSolidTetra ? 4 : 5;
  int k = 0;
  for (int f = 0; f < faces; ++f) {
    std::array<std::uint32_t, 4> v{};
    int m = 0;
    for (int j = 0; j < 4 && table[f][j] >= 0; ++j) {
      const std::uint32_t node = c[std::size_t(table[f][j])];
      if (std::find(v.begin(), v.begin() + m, node) == v.begin() + m) v[std::size_t(m++)] = node;
    }
    if (m < 3) continue;
    if (m == 3) v[3] = v[2];
    out[k++] = v;
  }
}

// Sorted corner set of a face; a triangle's fourth entry is kNoIndex.
Face face_key(const Face& f) {
  Face k = f;
  if (k[3] == k[2]) k[3] = kNoIndex;
  std::sort(k.begin(), k.end());
  return k;
}

std::uint64_t key_hash(const Face& k) {
  std::uint64_t h = 0x9E3779B97F4A7C15ull;
  for (std::uint32_t v : k) {
    h ^= v;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 31;
  }
  return h;
}

}  // namespace

OtherClass classify_other_kind(std::string_view kind_name) {
  std::string upper(kind_name);
  for (char& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  for (const KindClass& k : kKindTable)
    if (k.name == upper) return k.cls;
  return OtherClass::kUnknown;
}

bool is_solid_class(OtherClass c) {
  return c == OtherClass::kSolidHexa || c == OtherClass::kSolidPenta || c == OtherClass::kSolidTetra ||
         c == OtherClass::kSolidPyramid;
}

OtherGeometry extract_other_geometry(const Model& model) {
  const OtherElements& o = model.others;
  OtherGeometry g;
  const std::size_t n = o.size();
  if (n == 0) return g;
  assert(o.node_begin.size() == n + 1 && o.kind.size() == n && o.part.size() == n);
  std::vector<OtherClass> kind_class(o.kind_names.size());
  for (std::size_t k = 0; k < kind_class.size(); ++k) kind_class[k] = classify_other_kind(o.kind_names[k]);
  auto nodes_of = [&](std::size_t e) {
    return std::span<const std::uint32_t>(o.nodes.data() + o.node_begin[e], o.node_begin[e + 1] - o.node_begin[e]);
  };

  std::vector<std::uint32_t> solids;
  for (std::size_t e = 0; e < n; ++e) {
    const OtherClass c = o.kind[e] < kind_class.size() ? kind_class[o.kind[e]] : OtherClass::kUnknown;
    const std::span<const std::uint32_t> nodes = nodes_of(e);
    const std::uint32_t part = o.part[e];
    const auto el = static_cast<std::uint32_t>(e);
    if (is_solid_class(c)) {
      solids.push_back(el);
    } else if ((c == OtherClass::kLine || c == OtherClass::kLineQuadratic) && nodes.size() >= 2 &&
               nodes[0] != nodes[1]) {
      const bool quadratic = c == OtherClass::kLineQuadratic && nodes.size() >= 3;
      for (std::size_t s = 0; s < (quadratic ? 2u : 1u); ++s) {
        g.line_nodes.push_back({nodes[s], nodes[s + 1]});
        g.line_part.push_back(part);
        g.line_element.push_back(el);
      }
      ++g.lines;
    } else if ((c == OtherClass::kLine || c == OtherClass::kLineQuadratic || c == OtherClass::kPoint) &&
               !nodes.empty()) {
      // A grounded spring (one node) is drawn where it is attached.
      const std::size_t count = c == OtherClass::kPoint ? nodes.size() : 1;
      for (std::size_t i = 0; i < count; ++i) {
        g.point_node.push_back(nodes[i]);
        g.point_part.push_back(part);
        g.point_element.push_back(el);
      }
      ++g.points;
    } else if (c == OtherClass::kRigid) {
      ++g.rigid;
    } else {
      ++g.not_drawn;
    }
  }

  // Every face of every solid in fixed slots, then the slots sorted by the hash of their corner
  // set: equal faces meet in one run, and a face alone in its corner set is a boundary face.
  const std::size_t ns = solids.size();
  std::vector<Face> slots(ns * kMaxFaces);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ns, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const std::uint32_t e = solids[i];
      solid_faces(kind_class[o.kind[e]], nodes_of(e), slots.data() + i * kMaxFaces);
    }
  });
  struct Entry {
    std::uint64_t hash;
    std::uint32_t slot;
    bool operator<(const Entry& b) const { return hash != b.hash ? hash < b.hash : slot < b.slot; }
  };
  std::vector<Entry> entries;
  entries.reserve(slots.size());
  for (std::size_t s = 0; s < slots.size(); ++s)
    if (slots[s][0] != kNoIndex) entries.push_back({0, static_cast<std::uint32_t>(s)});
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, entries.size(), 16384),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i)
                        entries[i].hash = key_hash(face_key(slots[entries[i].slot]));
                    });
  tbb::parallel_sort(entries.begin(), entries.end());
  g.solid_faces = entries.size();
  std::vector<std::uint8_t> boundary(slots.size(), 0);
  for (std::size_t i = 0; i < entries.size();) {
    std::size_t j = i + 1;
    while (j < entries.size() && entries[j].hash == entries[i].hash) ++j;
    // Within a run of equal hashes (almost always 1 or 2 faces) compare the corner sets themselves.
    for (std::size_t a = i; a < j; ++a) {
      const Face ka = face_key(slots[entries[a].slot]);
      bool shared = false;
      for (std::size_t b = i; b < j && !shared; ++b) shared = b != a && face_key(slots[entries[b].slot]) == ka;
      boundary[entries[a].slot] = shared ? 0 : 1;
    }
    i = j;
  }
  std::size_t drawn_solids = 0;
  for (std::size_t i = 0; i < ns; ++i) {
    const std::uint32_t e = solids[i];
    bool any_face = false;
    for (int f = 0; f < kMaxFaces; ++f) {
      const std::size_t s = i * kMaxFaces + std::size_t(f);
      any_face = any_face || slots[s][0] != kNoIndex;
      if (!boundary[s]) continue;
      g.face_nodes.push_back(slots[s]);
      g.face_part.push_back(o.part[e]);
      g.face_element.push_back(e);
    }
    drawn_solids += any_face;
  }
  g.solids = drawn_solids;
  g.not_drawn += ns - drawn_solids;
  return g;
}

}  // namespace mw
