#pragma once
// Shared vocabulary of the tracer: a point of the 4D parameter space (u,v,s,t), both
// patches evaluated there, and the small dense linear algebra the Newton solvers need.
//
// Conventions
// - Param4 q = {u, v, s, t}: (u,v) in patch A's domain, (s,t) in patch B's, both [0,1]².
// - F(q) = S_A(u,v) − S_B(s,t) ∈ R³; the intersection is F = 0 (a curve in R⁴ generically).
// - nA, nB are unit normals S_u×S_v/|S_u×S_v| (zero where a patch is degenerate);
//   sigma = |nA × nB| = sin(angle between the surfaces); tangent = (nA × nB)/sigma.
#include <array>
#include <cmath>

#include "zonotrace/patch/bezier_patch.hpp"

namespace zonotrace::trace {

using Param4 = std::array<double, 4>;

inline Vec3 operator+(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 operator-(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 operator*(double s, const Vec3& a) { return {s * a[0], s * a[1], s * a[2]}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalized(const Vec3& a) {
  const double n = norm(a);
  return n > 0 ? (1.0 / n) * a : Vec3{0, 0, 0};
}
inline Param4 lerp(const Param4& a, const Param4& b, double w) {
  return {a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2]), a[3] + w * (b[3] - a[3])};
}
inline double maxAbsDiff(const Param4& a, const Param4& b) {
  double m = 0;
  for (int i = 0; i < 4; ++i) m = std::fmax(m, std::fabs(a[i] - b[i]));
  return m;
}
inline Param4 clampToDomain(Param4 q) {
  for (double& x : q) x = std::fmin(1.0, std::fmax(0.0, x));
  return q;
}

/// Both patches with first derivatives at q, and the derived quantities above.
struct PairEval {
  SurfacePoint a, b;
  Vec3 F{};        ///< S_A − S_B
  Vec3 nA{}, nB{};  ///< unit normals (zero if degenerate)
  double sigma = 0;  ///< |nA × nB|
  Vec3 tangent{};    ///< unit nA × nB, zero if sigma == 0
  Vec3 midpoint() const { return 0.5 * (a.position + b.position); }
  double residual() const { return norm(F); }
};
PairEval evaluatePair(const BezierPatch& A, const BezierPatch& B, const Param4& q);
/// The same from both patches' values and first derivatives already evaluated at q.
PairEval pairEvalOf(const SurfacePoint& a, const SurfacePoint& b);

/// Parameter velocity (du,dv) of a surface for a 3D direction d lying (approximately) in its
/// tangent plane: least squares [S_u S_v]·x = d, regularised where the patch degenerates.
std::array<double, 2> parameterVelocity(const SurfacePoint& sp, const Vec3& d);
/// The 4D velocity (du,dv,ds,dt) of a 3D direction on both surfaces.
Param4 pairVelocity(const PairEval& e, const Vec3& d);

/// Solves the n×n system M x = r (n ≤ 8) by Gaussian elimination with partial pivoting.
/// Returns false when a pivot is below `pivotFloor` (singular to working precision).
bool solveDense(int n, double* M, double* r, double pivotFloor = 0.0);

/// Damped least squares (Levenberg): x minimising |J x − r|² + mu |x|² for J of m×n (row-major,
/// m ≤ 8, n ≤ 4); with tiny mu this is the minimum-norm solution when J has full row rank
/// (m < n) and the least-squares solution when m ≥ n. mu is relative to the largest diagonal of JᵀJ.
void dampedLeastSquares(int m, int n, const double* J, const double* r, double relMu, double* x);

}  // namespace zonotrace::trace
