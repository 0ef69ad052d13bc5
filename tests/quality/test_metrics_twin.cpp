// The batch kernel against its scalar twin on random shells (quads, warped quads, triangles,
// degenerate and inverted shells), with TBB on one thread and on two; the fast inverse
// trigonometric functions against libm.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <random>

#include <tbb/global_control.h>

#include "core/quality/detail/fast_angles.h"
#include "core/quality/metrics.h"
#include "tests/quality/quality_test_support.h"

using namespace mw;
using namespace mw::quality;

namespace {

// Random shells: perturbed unit squares and triangles, some warped, some degenerate.
Model random_model(std::size_t n, std::uint32_t seed) {
  Model m;
  m.parts.push_back(Part{1, "a", 1.0, kNoLabel, kNoLabel});
  m.parts.push_back(Part{2, "b", 1.0, kNoLabel, kNoLabel});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> kind(0, 19);
  const double base[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (std::size_t e = 0; e < n; ++e) {
    const int k = kind(rng);
    const double scale = std::pow(10.0, 2 * u(rng));  // sizes from 0.01 to 100
    const double noise = k < 10 ? 0.2 : 0.45;
    const double warp = k % 3 == 0 ? 0.4 : 0.0;
    std::array<std::uint32_t, 4> idx{};
    for (int c = 0; c < 4; ++c)
      idx[c] = m.nodes.add(static_cast<Label>(m.nodes.size() + 1), scale * (base[c][0] + noise * u(rng)) + 100,
                           scale * (base[c][1] + noise * u(rng)) - 50, scale * warp * u(rng));
    if (k == 17) idx[2] = idx[1];                                 // zero-length edge
    if (k == 18) m.nodes.z[idx[3]] = m.nodes.z[idx[0]], m.nodes.x[idx[3]] = m.nodes.x[idx[0]],
                 m.nodes.y[idx[3]] = m.nodes.y[idx[0]];           // coincident nodes
    const bool tri = k >= 15 && k != 17 && k != 18;
    if (tri) idx[3] = idx[2];
    m.shells.add(static_cast<Label>(e + 1), static_cast<std::uint32_t>(e % 3), idx, tri ? ShellType::kTria3 : ShellType::kQuad4);
  }
  return m;
}

MetricArrays run_batch(const Model& m, const MetricOptions& o, int threads) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  MetricArrays a;
  a.resize(m.shells.size());
  compute_metrics(shell_geometry(m), o, a.spans());
  return a;
}

void compare_to_twin(const Model& m, const MetricOptions& o) {
  MetricArrays batch = run_batch(m, o, 2);
  MetricArrays twin;
  twin.resize(m.shells.size());
  compute_metrics_scalar(shell_geometry(m), o, twin.spans());
  std::size_t mismatches = 0;
  for (std::size_t e = 0; e < m.shells.size(); ++e) {
    for (int k = 0; k < kGeometricMetricCount; ++k) {
      const double a = batch.values[k][e], b = twin.values[k][e];
      REQUIRE(std::isfinite(a));
      if (!mw::test::close(a, b, mw::test::kTwinRelTol, mw::test::kTwinAbsTol) && mismatches++ < 10)
        FAIL_CHECK("shell " << e << " " << metric_info(static_cast<Metric>(k)).key << ": batch " << a << ", twin " << b);
    }
    // The warpage diagonal may differ only where both splits bend equally (within rounding).
    const std::uint8_t diff = batch.shape[e] ^ twin.shape[e];
    if ((diff & ~kShapeWarpDiagonal13) != 0 && mismatches++ < 10) FAIL_CHECK("shell " << e << " shape bits differ");
  }
  CHECK(mismatches == 0);
}

}  // namespace

TEST_CASE("the batch kernel agrees with the scalar twin on random shells") {
  const Model m = random_model(20000, 7);
  compare_to_twin(m, MetricOptions{});
}

TEST_CASE("the batch kernel agrees with the scalar twin with Gauss-point Jacobians, diagonal lengths and part speeds") {
  const Model m = random_model(5000, 11);
  const std::vector<double> speeds = {5.0e6, 3.0e6};
  MetricOptions o;
  o.jacobian_sampling = JacobianSampling::kGaussPoints;
  o.time_step_length = TimeStepLength::kLongestDiagonal;
  o.wave_speed = 1.0e6;
  o.part_wave_speed = speeds;  // part index 2 is out of range: it uses wave_speed
  compare_to_twin(m, o);
}

TEST_CASE("the batch kernel gives the same bits on one thread and on two") {
  const Model m = random_model(50000, 3);
  const MetricArrays one = run_batch(m, MetricOptions{}, 1);
  const MetricArrays two = run_batch(m, MetricOptions{}, 2);
  for (int k = 0; k < kGeometricMetricCount; ++k)
    CHECK(std::memcmp(one.values[k].data(), two.values[k].data(), one.values[k].size() * sizeof(double)) == 0);
  CHECK(one.shape == two.shape);
}

TEST_CASE("metrics of a shell list equal those of the full pass") {
  const Model m = random_model(3000, 5);
  const MetricArrays full = run_batch(m, MetricOptions{}, 2);
  MetricArrays part;
  part.resize(m.shells.size());
  std::vector<std::uint32_t> list;
  for (std::uint32_t e = 0; e < m.shells.size(); e += 7) list.push_back(e);
  compute_metrics(shell_geometry(m), list, MetricOptions{}, part.spans());
  for (std::uint32_t e : list)
    for (int k = 0; k < kGeometricMetricCount; ++k) CHECK(part.values[k][e] == full.values[k][e]);
  CHECK(part.values[0][1] == 0.0);  // shells not listed are left alone
  // Runs of consecutive shells, in order and permuted, take the block path and the scatter path.
  MetricArrays runs;
  runs.resize(m.shells.size());
  std::vector<std::uint32_t> run_list;
  for (std::uint32_t e = 640; e < 640 + 128; ++e) run_list.push_back(e);
  for (std::uint32_t e = 1000 + 63; e + 1 > 1000; --e) run_list.push_back(e);  // a reversed run
  compute_metrics(shell_geometry(m), run_list, MetricOptions{}, runs.spans());
  for (std::uint32_t e : run_list)
    for (int k = 0; k < kGeometricMetricCount; ++k) CHECK(runs.values[k][e] == full.values[k][e]);
}

TEST_CASE("fast acos and asin agree with libm to a few ulp") {
  double worst = 0;
  for (int i = -200000; i <= 200000; ++i) {
    const double c = i / 200000.0;
    const double ref = std::acos(c);
    worst = std::max(worst, std::fabs(detail::fast_acos(c) - ref) / std::max(ref, 1e-300));
    if (c >= 0) {
      const double ra = std::asin(c);
      if (ra > 0) worst = std::max(worst, std::fabs(detail::fast_asin_positive(c) - ra) / ra);
    }
  }
  CHECK(worst < 1e-15);
  CHECK(detail::fast_acos(1.0) == 0.0);
  CHECK(detail::fast_acos(2.0) == 0.0);  // clamped
  CHECK(detail::fast_asin_positive(0.0) == 0.0);
  // angle_from_cos_sin stays accurate for tiny angles where the cosine is 1 in double.
  const double tiny = 1e-9;
  CHECK(mw::test::close(detail::angle_from_cos_sin(std::cos(tiny), std::sin(tiny)), tiny, 1e-14, 0));
}

namespace {

// Worst error of float results against the double ones, per metric: relative where the metric
// has a unit (lengths, areas, the time step: no cancellation), relative or against the metric's
// scale (1 degree, 1) for angles, ratios and cosines.
void check_float_results(const Model& m, const MetricOptions& o) {
  const MetricArrays exact = run_batch(m, o, 2);
  FloatMetricArrays stored;
  stored.resize(m.shells.size());
  compute_metrics(shell_geometry(m), o, stored.spans());
  std::size_t failures = 0;
  double worst_rel = 0, worst_abs = 0, worst_dim = 0;
  std::string worst_rel_key = "-";
  for (int k = 0; k < kGeometricMetricCount; ++k) {
    const Metric metric = static_cast<Metric>(k);
    const bool dimensional = metric == Metric::kArea || metric == Metric::kMinEdgeLength ||
                             metric == Metric::kCharacteristicLength || metric == Metric::kTimeStep;
    for (std::size_t e = 0; e < m.shells.size(); ++e) {
      const double a = stored.values[k][e], b = exact.values[k][e];
      const double scale = std::max(std::fabs(a), std::fabs(b));
      const double diff = std::fabs(a - b);
      const bool ok = diff <= mw::test::kFloatRelTol * scale || (!dimensional && diff <= mw::test::kFloatAbsTol);
      const double rel = scale > 0 && (dimensional || scale >= 1) ? diff / scale : 0.0;
      if (rel > worst_rel) worst_rel = rel, worst_rel_key = metric_info(metric).key;
      if (dimensional && rel > worst_dim) worst_dim = rel;
      if (!dimensional && scale < 1) worst_abs = std::max(worst_abs, diff);
      if (!ok && failures++ < 10)
        FAIL_CHECK("shell " << e << " " << std::string(metric_info(metric).key) << ": float " << a << ", double " << b);
    }
  }
  MESSAGE("float results: worst relative difference " << worst_rel << " (" << worst_rel_key
                                                     << "), worst absolute below scale 1: " << worst_abs
                                                     << ", worst relative of lengths, areas, time steps: " << worst_dim);
  CHECK(failures == 0);
  // Shape bits agree; the warpage diagonal may differ only where both splits bend equally.
  std::size_t shape_diffs = 0;
  for (std::size_t e = 0; e < m.shells.size(); ++e)
    if (((stored.shape[e] ^ exact.shape[e]) & ~kShapeWarpDiagonal13) != 0) ++shape_diffs;
  CHECK(shape_diffs == 0);
}

}  // namespace

TEST_CASE("float results are within the float tolerance of the double results") {
  check_float_results(random_model(20000, 13), MetricOptions{});
  MetricOptions o;
  o.jacobian_sampling = JacobianSampling::kGaussPoints;
  o.time_step_length = TimeStepLength::kLongestDiagonal;
  check_float_results(random_model(5000, 17), o);
  // A crash-like grid far from the origin (metres of coordinates in mm, 5 mm shells).
  Model grid = mw::test::grid_model(120, 80, 5.0, 2, 0, 23, 0.12, 20.0);
  for (double& x : grid.nodes.x) x += 2500.0;
  for (double& y : grid.nodes.y) y -= 1200.0;
  check_float_results(grid, MetricOptions{});
  // Shells beyond the float lanes' size range (2^+-40 length units) take the double kernel.
  for (const double f : {1e14, 1e-14}) {
    Model scaled = random_model(2000, 29);
    for (double& x : scaled.nodes.x) x *= f;
    for (double& y : scaled.nodes.y) y *= f;
    for (double& z : scaled.nodes.z) z *= f;
    check_float_results(scaled, MetricOptions{});
  }
}

TEST_CASE("float results of a shell list equal those of the full pass") {
  const Model m = random_model(4000, 13);
  FloatMetricArrays stored;
  stored.resize(m.shells.size());
  compute_metrics(shell_geometry(m), MetricOptions{}, stored.spans());
  FloatMetricArrays listed;
  listed.resize(m.shells.size());
  std::vector<std::uint32_t> list;
  for (std::uint32_t e = 0; e < m.shells.size(); e += 3) list.push_back(e);
  compute_metrics(shell_geometry(m), list, MetricOptions{}, listed.spans());
  // Rows of 101 shells 250 apart, as a drag lists them (blocks of 64 holding parts of two rows),
  // and one more shell (a last block of 7 lanes).
  std::vector<std::uint32_t> rows;
  for (std::uint32_t row = 1; row < 15; ++row)
    for (std::uint32_t e = row * 250 + 1; e < row * 250 + 102; ++e) rows.push_back(e);
  rows.push_back(3998);
  compute_metrics(shell_geometry(m), rows, MetricOptions{}, listed.spans());
  list.insert(list.end(), rows.begin(), rows.end());
  std::size_t mismatches = 0;
  for (std::uint32_t e : list) {
    for (int k = 0; k < kGeometricMetricCount; ++k)
      if (listed.values[k][e] != stored.values[k][e]) ++mismatches;
    if (listed.shape[e] != stored.shape[e]) ++mismatches;
  }
  CHECK(mismatches == 0);
}
