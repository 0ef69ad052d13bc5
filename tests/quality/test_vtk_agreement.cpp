// Agreement with VTK's vtkMeshQuality (Verdict) where Meshwright's metric and Verdict's coincide:
// the mesh is written as a legacy VTK file, tests/quality/vtk_quality.py computes Verdict's
// measures with python3-vtk9, and every valid element is compared to 1e-9 relative. Fails when
// Python or VTK is missing (CI installs python3-vtk9). Real decks join once their readers land.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>

#include "core/io/deck_io.h"
#include "core/quality/metrics.h"
#include "tests/quality/quality_test_support.h"
#include "tests/support/test_paths.h"

using namespace mw;
using namespace mw::quality;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

void write_vtk(const Model& m, const std::vector<std::uint32_t>& shells, const std::filesystem::path& path) {
  std::ofstream out(path);
  out.precision(17);
  out << "# vtk DataFile Version 3.0\nmeshwright quality cross-check\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  out << "POINTS " << m.nodes.size() << " double\n";
  for (std::size_t i = 0; i < m.nodes.size(); ++i) out << m.nodes.x[i] << ' ' << m.nodes.y[i] << ' ' << m.nodes.z[i] << '\n';
  std::size_t ints = 0;
  for (std::uint32_t s : shells) ints += m.shells.is_triangle(s) ? 4 : 5;
  out << "CELLS " << shells.size() << ' ' << ints << '\n';
  for (std::uint32_t s : shells) {
    const auto& n = m.shells.nodes[s];
    if (m.shells.is_triangle(s)) out << "3 " << n[0] << ' ' << n[1] << ' ' << n[2] << '\n';
    else out << "4 " << n[0] << ' ' << n[1] << ' ' << n[2] << ' ' << n[3] << '\n';
  }
  out << "CELL_TYPES " << shells.size() << '\n';
  for (std::uint32_t s : shells) out << (m.shells.is_triangle(s) ? 5 : 9) << '\n';
}

// Runs the VTK script; returns rows of name -> value per cell (empty map for no value).
std::vector<std::map<std::string, double>> run_vtk(const std::filesystem::path& mesh, const std::filesystem::path& csv) {
  const std::string python = MW_VTK_PYTHON;
  REQUIRE_MESSAGE(!python.empty(), "no Python 3 with VTK was found at configure time: install python3-vtk9");
  const std::string cmd = "\"" + python + "\" \"" MW_VTK_SCRIPT "\" \"" + mesh.string() + "\" \"" + csv.string() + "\" 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::string output;
  char buf[512];
  while (fgets(buf, sizeof buf, pipe)) output += buf;
  const int status = pclose(pipe);
  REQUIRE_MESSAGE(status == 0, "vtk_quality.py failed (python3-vtk9 missing?): " << output);
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    std::string item;
    while (std::getline(ss, item, ',')) names.push_back(item);
  }
  std::vector<std::map<std::string, double>> rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string item;
    std::map<std::string, double> row;
    for (std::size_t k = 0; std::getline(ss, item, ','); ++k)
      if (k >= 2 && !item.empty() && k < names.size()) row[names[k]] = std::stod(item);
    rows.push_back(std::move(row));
  }
  return rows;
}

struct Comparison {
  std::size_t compared = 0;
  std::size_t failures = 0;
  double worst_rel = 0.0;
};

// `scale`: the metric's natural scale (see kVtkRelTol).
void compare(Comparison& c, const char* what, std::uint32_t shell, double ours, double vtk, double scale = 1.0) {
  ++c.compared;
  const double rel = std::fabs(ours - vtk) / std::max({std::fabs(ours), std::fabs(vtk), scale});
  c.worst_rel = std::max(c.worst_rel, rel);
  if (!(rel <= mw::test::kVtkRelTol) && c.failures++ < 10)
    FAIL_CHECK(std::string(what) << " of shell " << shell << ": Meshwright " << ours << ", VTK " << vtk);
}

// Compares every valid shell (not degenerate, no reflex corner, positive Jacobian) of `m`.
Comparison check_against_vtk(const Model& m, const std::string& name) {
  MetricArrays a;
  a.resize(m.shells.size());
  compute_metrics(shell_geometry(m), MetricOptions{}, a.spans());
  std::vector<std::uint32_t> valid;
  for (std::uint32_t s = 0; s < m.shells.size(); ++s) {
    if (a.shape[s] & kShapeDegenerate) continue;
    if (!(a.value(Metric::kJacobian, s) > 0.0) || !(a.value(Metric::kScaledJacobian, s) > 0.0)) continue;
    if (a.value(Metric::kMaxAngle, s) >= 180.0) continue;
    valid.push_back(s);
  }
  const auto dir = mw::test::output_dir("vtk_" + name);
  write_vtk(m, valid, dir / "mesh.vtk");
  const auto rows = run_vtk(dir / "mesh.vtk", dir / "verdict.csv");
  REQUIRE(rows.size() == valid.size());
  Comparison c;
  for (std::size_t i = 0; i < valid.size(); ++i) {
    const std::uint32_t s = valid[i];
    const auto& v = rows[i];
    auto ours = [&](Metric k) { return a.value(k, s); };
    compare(c, "edge ratio", s, ours(Metric::kAspectRatio), v.at("edge_ratio"));
    compare(c, "aspect ratio", s, ours(Metric::kVerdictAspectRatio), v.at("aspect_ratio"));
    compare(c, "min angle", s, ours(Metric::kMinAngle), v.at("min_angle"));
    compare(c, "max angle", s, ours(Metric::kMaxAngle), v.at("max_angle"));
    compare(c, "scaled jacobian", s, ours(Metric::kScaledJacobian), v.at("scaled_jacobian"));
    compare(c, "area", s, ours(Metric::kArea), v.at("area"), 0.0);
    if (m.shells.is_triangle(s)) continue;
    compare(c, "warpage", s, ours(Metric::kVerdictWarpage), v.at("warpage"));
    compare(c, "skew", s, ours(Metric::kVerdictSkew), v.at("skew"));
    compare(c, "taper", s, ours(Metric::kTaper), v.at("taper"));
    // The HyperMesh angles are functions of Verdict's values: skew = asin(Verdict skew); warpage
    // = acos(cbrt(Verdict warpage)), compared above 1 degree (acos loses digits near 1).
    compare(c, "skew angle", s, ours(Metric::kSkew), std::asin(v.at("skew")) * kDeg);
    if (ours(Metric::kWarpage) > 1.0)
      compare(c, "warpage angle", s, ours(Metric::kWarpage), std::acos(std::cbrt(v.at("warpage"))) * kDeg);
  }
  MESSAGE(name << ": " << valid.size() << " valid shells, " << c.compared << " values compared with VTK, worst relative difference "
               << c.worst_rel);
  CHECK(c.failures == 0);
  return c;
}

}  // namespace

TEST_CASE("generated quads and triangles agree with VTK's vtkMeshQuality") {
  // A wavy noisy grid with a triangle band, and random single shells of many shapes and sizes.
  Model grid = mw::test::grid_model(80, 60, 5.0, 2, 11, 21, 0.2, 4.0);
  const Comparison c = check_against_vtk(grid, "grid");
  CHECK(c.compared > 40000);

  Model shapes;
  shapes.parts.push_back(Part{1, "shapes", 1.0, kNoLabel, kNoLabel});
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  const double base[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (int e = 0; e < 4000; ++e) {
    const double scale = std::pow(10.0, 1.5 * u(rng));
    const double stretch = 1 + 3 * std::fabs(u(rng));
    std::array<std::uint32_t, 4> n{};
    for (int k = 0; k < 4; ++k)
      n[k] = shapes.nodes.add(static_cast<Label>(shapes.nodes.size() + 1), scale * stretch * (base[k][0] + 0.3 * u(rng)) + 1000,
                              scale * (base[k][1] + 0.3 * u(rng)), scale * 0.3 * u(rng));
    if (e % 4 == 0) n[3] = n[2];
    shapes.shells.add(e + 1, 0, n, e % 4 == 0 ? ShellType::kTria3 : ShellType::kQuad4);
  }
  check_against_vtk(shapes, "shapes");
}

TEST_CASE("real decks agree with VTK's vtkMeshQuality") {
  // Every main deck of ../shared/models/SOURCES.md (include files are read through their decks).
  const char* decks[] = {
      "lsdyna/car6_crash.k", "lsdyna/car6_crash_v3.k", "lsdyna/bracket.k", "lsdyna/wheel.k",
      "lsdyna/EXP_SC_JOINT_SCREW.key", "lsdyna/belted_dummy.k", "lsdyna/airbag_deploy.k", "lsdyna/fe-rig_mesh2.k",
      "lsdyna/501_RIG_BAR_roof_crush_platen5.key", "lsdyna/input.k",
      "radioss/Bumper_Beam_AP_meshed_0000.rad", "radioss/BOXBEAM_0000.rad", "radioss/TRITUBV4_0000.rad",
      "radioss/CRA2AV4_0000.rad", "radioss/example_h305_sled_0000.rad", "radioss/Hybrid_III_05TH_0000.rad",
      "radioss/SEAT_ADYREL_0000.rad",
      "nastran/bwb_saero.bdf", "nastran/W1000BOstat.dat", "nastran/dummy_wing_metallic.bdf",
      "nastran/dummy_wing_metallic_af3efda.bdf", "nastran/blade_2dv.bdf", "nastran/aero2728.nas", "nastran/fuselage.bdf",
      "nastran/battery_pack.bdf", "nastran/wingbox-L2-Order2.bdf",
      "abaqus/shell4.inp", "abaqus/edgeload.inp"};
  for (const char* rel : decks) {
    const auto path = mw::test::model_path(rel);
    if (!std::filesystem::exists(path)) {
      MESSAGE("skipped " << std::string(rel) << ": not in ../shared/models");
      continue;
    }
    Result<io::Deck> deck = io::read_deck(path);
    if (!deck && deck.error().code == ErrorCode::kUnsupported) {
      MESSAGE("skipped " << std::string(rel) << ": its reader is not in this branch yet (" << deck.error().message << ")");
      continue;
    }
    REQUIRE_MESSAGE(deck.ok(), (deck.ok() ? "" : deck.error().to_string()));
    std::string name = rel;
    for (char& ch : name)
      if (ch == '/' || ch == '.') ch = '_';
    check_against_vtk(deck->model, name);
  }
}
