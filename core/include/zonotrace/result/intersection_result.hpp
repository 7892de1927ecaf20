#pragma once
// IntersectionResult — the one result type shared by the CLI, the writers and the server.
// Mirrors the result format of tests/cases/FORMAT.md. Units: 3D points in model units;
// uv_a in A's parameter plane [0,1]², st_b in B's. points[k], uvA[k], stB[k] are the same
// vertex: S_A(uvA[k]) and S_B(stB[k]) lie within `tolerance` of points[k].
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace zonotrace {

using Point3 = std::array<double, 3>;
using Point2 = std::array<double, 2>;

/// A curve as a C¹ piecewise cubic Hermite spline over one common parameter τ (cumulative chord
/// length of the polyline, model units), the same spline in 3D, in A's (u,v) and in B's (s,t).
/// Knot i carries the value and the derivative d/dτ of each of the three. On the segment
/// [τ_i, τ_{i+1}], h = τ_{i+1} − τ_i, x = (τ − τ_i)/h, each of them is
///   f(τ) = (2x³−3x²+1) f_i + (x³−2x²+x) h f'_i + (−2x³+3x²) f_{i+1} + (x³−x²) h f'_{i+1}.
/// A certified spline (trace/curve_spline.hpp): for every τ in [τ_0, τ_n], a(τ), b(τ) lie in
/// [0,1]² and |C(τ) − S_A(a(τ))| ≤ bound, |C(τ) − S_B(b(τ))| ≤ bound, bound ≤ the tolerance.
struct CurveSpline {
  std::vector<double> tau;               ///< knots, strictly increasing, tau[0] = 0
  std::vector<Point3> points, tangents;  ///< C(τ_i), C'(τ_i)
  std::vector<Point2> uvA, uvATangents;  ///< a(τ_i), a'(τ_i)
  std::vector<Point2> stB, stBTangents;  ///< b(τ_i), b'(τ_i)
  /// The polyline vertex knot i sits on (its index in the curve's points), or -1 for a knot
  /// inserted between two vertices (projected onto the curve). A closed curve's last knot is
  /// its vertex 0 again (τ_n = the loop's chord length), so the spline closes C¹.
  std::vector<long long> vertex;
  double bound = 0;  ///< the largest proven deviation over the segments (model units)
  bool empty() const { return tau.empty(); }
  std::size_t segments() const { return tau.empty() ? 0 : tau.size() - 1; }
};

/// One point of a spline: C(τ), a(τ), b(τ).
struct SplinePoint {
  Point3 point{};
  Point2 uvA{}, stB{};
};
/// Evaluates the spline at τ (clamped to [τ_0, τ_n]); the spline must not be empty.
SplinePoint evaluateSpline(const CurveSpline& s, double tau);
/// perSegment ≥ 1 points per segment at x = k/perSegment, k = 0..perSegment−1, then the last
/// knot: perSegment·segments + 1 points (for a closed curve the last equals the first).
std::vector<SplinePoint> sampleSpline(const CurveSpline& s, int perSegment);

struct IntersectionCurve {
  bool closed = false;          ///< closed loop; the first vertex is not repeated at the end
  bool tangential = false;      ///< the surfaces touch (are tangent) along this curve
  std::vector<Point3> points;
  std::vector<Point2> uvA;
  std::vector<Point2> stB;
  std::vector<std::string> ends;  ///< for open curves: "a:u=0", "b:t=1", "branch", ...; empty when closed
  /// The curve as a certified spline (empty when splines were not asked for or not proven).
  CurveSpline spline;
  /// Why this curve has no spline although splines were asked for (certification failed within
  /// its limits, time limit, ...); empty otherwise. A spline is never written unproven.
  std::string splineError;
};

struct IsolatedPoint {
  Point3 point{};
  Point2 uvA{};
  Point2 stB{};
};

/// A region where the two surfaces coincide: its boundary polygon in each parameter plane.
struct OverlapRegion {
  std::vector<Point2> uvA;
  std::vector<Point2> stB;
};

/// A parameter-box pair the search or the tracer could not decide (reported with status incomplete).
struct UnresolvedPair {
  std::array<double, 4> a{};  ///< u0,u1,v0,v1
  std::array<double, 4> b{};  ///< s0,s1,t0,t1
  std::string reason;
};

struct ResultStats {
  std::uint64_t boxPairsTested = 0;
  std::uint64_t boxPairsPruned = 0;
  std::uint64_t leaves = 0;
  double seconds = 0.0;        ///< the whole request, splines included
  double splineSeconds = 0.0;  ///< of which building and certifying the splines
  std::uint64_t splineSegments = 0;  ///< segments over all curves' splines
};

enum class ResultStatus { Complete, Incomplete };

struct IntersectionResult {
  ResultStatus status = ResultStatus::Complete;
  std::string statusReason;  ///< why incomplete (budget, deadline, cancelled, undecided singular region)
  double tolerance = 1e-6;
  std::vector<IntersectionCurve> curves;
  std::vector<IsolatedPoint> isolatedPoints;
  std::vector<OverlapRegion> overlaps;
  std::vector<UnresolvedPair> unresolved;
  ResultStats stats;
};

const char* toString(ResultStatus status);
/// The JSON form of FORMAT.md (keys: status, curves, isolated_points, overlaps, stats, ...).
nlohmann::json toJson(const IntersectionResult& result);
IntersectionResult resultFromJson(const nlohmann::json& j);

}  // namespace zonotrace
