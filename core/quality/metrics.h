// Element quality metrics of shell elements (quads and triangles), one value per shell per
// metric in structure-of-arrays output. Definitions, sources and where they agree with Verdict
// (VTK's vtkMeshQuality) are in docs/quality-metrics.md; the comments below name each briefly.
//
// Units: angles in degrees, lengths and areas in the model's length unit (crash decks: mm), the
// time step in seconds when the wave speed is in length unit per second. Triangles are shells
// whose nodes[3] == nodes[2] (the LS-DYNA degenerate-quad convention).
//
// Degenerate shells (a zero-length edge, coincident or collinear nodes: lengths below
// kDegenerateRelTol of the longest edge, area below kDegenerateRelTol of its square) get
// kShapeDegenerate and defined fallback values (docs, "Degenerate elements"); no metric is ever
// NaN or infinite for finite coordinates.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/model/model.h"
#include "core/quality/quality_flags.h"

namespace mw::quality {

enum class Metric : std::uint8_t {
  // Computed from node positions by the metric kernel.
  kArea = 0,              // shell area (projected on the mean plane for warped quads)
  kMinEdgeLength,         // shortest edge
  kAspectRatio,           // longest / shortest edge (crash convention = Verdict edge ratio)
  kVerdictAspectRatio,    // Verdict aspect_ratio (quad and triangle definitions)
  kMinAngle,              // smallest interior angle (degrees)
  kMaxAngle,              // largest interior angle (degrees; > 180 at a reflex corner)
  kWarpage,               // HyperMesh warpage angle (degrees), 0 for triangles
  kVerdictWarpage,        // Verdict quad warpage (cube of the cosine), 1 for triangles
  kSkew,                  // HyperMesh skew angle (degrees)
  kVerdictSkew,           // Verdict quad skew, 0 for triangles
  kTaper,                 // Verdict quad taper, 0 for triangles
  kJacobian,              // min / max Jacobian determinant (corners or Gauss points), 1 for triangles
  kScaledJacobian,        // Verdict scaled Jacobian
  kCharacteristicLength,  // LS-DYNA shell characteristic length
  kTimeStep,              // characteristic length / wave speed
  // Computed from the topology (triangle clusters, orientation); node moves leave them unchanged.
  kTriangleNeighbours,    // triangles only: triangles sharing an edge with it
  kInconsistentEdges,     // edges along which the neighbour's normal is flipped
  // Computed from the mid-side nodes of second-order shells (midside_metric.h); 0 for the others.
  kMidsideOffset,         // worst mid-side node offset from its edge's midpoint / edge length
  kCount,
};
inline constexpr int kMetricCount = static_cast<int>(Metric::kCount);
inline constexpr int kGeometricMetricCount = static_cast<int>(Metric::kTriangleNeighbours);

struct MetricInfo {
  const char* key;   // snake_case name used in criteria files, CSV headers and JSON
  const char* unit;  // "deg", "length", "length^2", "s", "" (dimensionless), "count"
  bool higher_is_worse;
};
const MetricInfo& metric_info(Metric m);

// Verdict's stand-in for infinity (VERDICT_DBL_MAX), used where a ratio's denominator vanishes.
inline constexpr double kHuge = 1e30;
// Verdict's "worst warpage" value for a quad with a vanishing corner normal (VERDICT_DBL_MIN).
inline constexpr double kTiny = 1e-30;
// Lengths below this fraction of the longest edge (areas below it times the longest edge
// squared) make a shell degenerate.
inline constexpr double kDegenerateRelTol = 1e-10;

// Characteristic length for the explicit time step (LS-DYNA *CONTROL_TIMESTEP ISDO).
enum class TimeStepLength : std::uint8_t {
  kLongestEdge,      // ISDO = 0, LS-DYNA's default: L = (1 + beta) A / longest edge
  kLongestDiagonal,  // ISDO = 1 for quads: L = A / longest diagonal (triangles as ISDO = 0)
};

// Where the isoparametric Jacobian determinant of a quad is sampled for kJacobian.
enum class JacobianSampling : std::uint8_t {
  kCorners,      // the four corner nodes (xi, eta = +-1): the stricter HyperMesh option
  kGaussPoints,  // the 2 x 2 Gauss points (xi, eta = +-1/sqrt(3))
};

// Linear elastic material for the shell wave speed. Defaults: steel in mm, tonne, s.
struct Material {
  double youngs_modulus = 210000.0;  // E, MPa = t / (mm s^2)
  double density = 7.85e-9;          // rho, t / mm^3
  double poisson_ratio = 0.3;        // nu
};

// Plane-stress wave speed c = sqrt(E / (rho (1 - nu^2))) (length unit / s). Preconditions:
// E > 0, rho > 0, 0 <= nu < 1.
double wave_speed(const Material& m);

struct MetricOptions {
  TimeStepLength time_step_length = TimeStepLength::kLongestEdge;
  JacobianSampling jacobian_sampling = JacobianSampling::kCorners;
  double wave_speed = 0.0;  // length unit / s; 0 = wave_speed(Material{})
  // Wave speed per part index (size Model::parts.size()); empty = `wave_speed` for every shell.
  // Shells whose part index is out of range use `wave_speed`.
  std::span<const double> part_wave_speed;
};

// The inputs the kernel reads: node coordinates and shell connectivity (flat arrays).
struct ShellGeometry {
  std::span<const double> x, y, z;                   // per node
  std::span<const std::array<std::uint32_t, 4>> nodes;  // per shell
  std::span<const std::uint32_t> part;               // per shell; may be empty
};
ShellGeometry shell_geometry(const Model& model);

// Node positions judged in place of Model::nodes (one entry per node each, deck length unit):
// candidate positions are evaluated without a copy of the model. Empty = the model's.
struct NodePositions {
  std::span<const double> x, y, z;
  bool empty() const { return x.empty(); }
};
ShellGeometry shell_geometry(const Model& model, NodePositions positions);

// Caller-sized outputs: every span has one entry per shell of the geometry.
struct MetricSpans {
  std::array<std::span<double>, kMetricCount> values;
  std::span<std::uint8_t> shape;  // kShape* bits
};

// Owning storage for MetricSpans.
struct MetricArrays {
  std::array<std::vector<double>, kMetricCount> values;
  std::vector<std::uint8_t> shape;

  void resize(std::size_t shells);
  std::size_t size() const { return shape.size(); }
  MetricSpans spans();
  double value(Metric m, std::size_t shell) const { return values[static_cast<int>(m)][shell]; }
};

// The same metrics stored as float: what QualityEvaluator keeps per shell, half the memory a full
// pass writes (the bound on its speed, see docs/quality-metrics.md). Common quads are computed in
// float arithmetic from edges formed in double and rounded once (metric_kernel_float.cpp):
// within 2e-6 relative, or 2e-5 absolute for angles (degrees) and dimensionless values, of the
// double result (tests/quality/test_metrics_twin.cpp; measured worst 3.5e-7 / 3.7e-6); every other
// shell is computed in double and rounded once. Full-precision values (the VTK cross-checks, the
// metrics CSV) come from the double overloads.
struct FloatMetricSpans {
  std::array<std::span<float>, kMetricCount> values;
  std::span<std::uint8_t> shape;  // kShape* bits
};

struct FloatMetricArrays {
  std::array<std::vector<float>, kMetricCount> values;
  std::vector<std::uint8_t> shape;

  void resize(std::size_t shells);
  std::size_t size() const { return shape.size(); }
  FloatMetricSpans spans();
  float value(Metric m, std::size_t shell) const { return values[static_cast<int>(m)][shell]; }
};

// One shell's geometric metrics (the first kGeometricMetricCount metrics) and shape bits.
struct ElementMetrics {
  std::array<double, kGeometricMetricCount> values{};
  std::uint8_t shape = 0;
  double operator[](Metric m) const { return values[static_cast<int>(m)]; }
};

// The reference definition of every geometric metric for one shell with corners p[0..3]
// (p[3] ignored when `triangle`), written for clarity with the standard library's functions.
// `wave_speed` in length unit / s (> 0). Thread-safe.
ElementMetrics compute_element_metrics(const std::array<std::array<double, 3>, 4>& p, bool triangle,
                                       const MetricOptions& options, double wave_speed);

// Geometric metrics of every shell (TBB-parallel, vectorised over blocks of shells). Writes the
// first kGeometricMetricCount value spans and `shape`; the topology metrics are left untouched.
// Results do not depend on the thread count. Spans must be sized to geometry.nodes.size().
void compute_metrics(const ShellGeometry& geometry, const MetricOptions& options, const MetricSpans& out);

// Same for the listed shells only: writes entry shells[i] of every output span (indices must be
// unique and < geometry.nodes.size()). TBB-parallel for long lists.
void compute_metrics(const ShellGeometry& geometry, std::span<const std::uint32_t> shells,
                     const MetricOptions& options, const MetricSpans& out);

// Float storage variants of the two above (float lanes for common quads, see FloatMetricArrays).
void compute_metrics(const ShellGeometry& geometry, const MetricOptions& options, const FloatMetricSpans& out);
void compute_metrics(const ShellGeometry& geometry, std::span<const std::uint32_t> shells, const MetricOptions& options,
                     const FloatMetricSpans& out);

// The plain scalar twin of compute_metrics: one thread, compute_element_metrics per shell.
void compute_metrics_scalar(const ShellGeometry& geometry, const MetricOptions& options, const MetricSpans& out);

}  // namespace mw::quality
