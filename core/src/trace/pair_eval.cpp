#include "zonotrace/trace/pair_eval.hpp"

#include <algorithm>
#include <cmath>

namespace zonotrace::trace {

PairEval evaluatePair(const BezierPatch& A, const BezierPatch& B, const Param4& q) {
  return pairEvalOf(A.evaluateWithDerivatives(q[0], q[1]), B.evaluateWithDerivatives(q[2], q[3]));
}

PairEval pairEvalOf(const SurfacePoint& a, const SurfacePoint& b) {
  PairEval e;
  e.a = a;
  e.b = b;
  e.F = e.a.position - e.b.position;
  e.nA = normalized(cross(e.a.du, e.a.dv));
  e.nB = normalized(cross(e.b.du, e.b.dv));
  const Vec3 c = cross(e.nA, e.nB);
  e.sigma = norm(c);
  e.tangent = e.sigma > 0 ? (1.0 / e.sigma) * c : Vec3{0, 0, 0};
  return e;
}

std::array<double, 2> parameterVelocity(const SurfacePoint& sp, const Vec3& d) {
  const double g11 = dot(sp.du, sp.du), g12 = dot(sp.du, sp.dv), g22 = dot(sp.dv, sp.dv);
  const double r1 = dot(sp.du, d), r2 = dot(sp.dv, d);
  // Regularise: a collapsed edge makes the metric singular (S_u = 0 at a pole).
  const double mu = 1e-14 * std::max({g11, g22, 1e-300});
  const double a = g11 + mu, c = g22 + mu;
  const double det = a * c - g12 * g12;
  if (!(std::fabs(det) > 0)) return {0, 0};
  return {(c * r1 - g12 * r2) / det, (a * r2 - g12 * r1) / det};
}

Param4 pairVelocity(const PairEval& e, const Vec3& d) {
  const auto va = parameterVelocity(e.a, d), vb = parameterVelocity(e.b, d);
  return {va[0], va[1], vb[0], vb[1]};
}

bool solveDense(int n, double* M, double* r, double pivotFloor) {
  for (int k = 0; k < n; ++k) {
    int piv = k;
    for (int i = k + 1; i < n; ++i)
      if (std::fabs(M[i * n + k]) > std::fabs(M[piv * n + k])) piv = i;
    if (!(std::fabs(M[piv * n + k]) > pivotFloor)) return false;
    if (piv != k) {
      for (int j = 0; j < n; ++j) std::swap(M[k * n + j], M[piv * n + j]);
      std::swap(r[k], r[piv]);
    }
    for (int i = k + 1; i < n; ++i) {
      const double f = M[i * n + k] / M[k * n + k];
      if (f == 0) continue;
      for (int j = k; j < n; ++j) M[i * n + j] -= f * M[k * n + j];
      r[i] -= f * r[k];
    }
  }
  for (int k = n - 1; k >= 0; --k) {
    double s = r[k];
    for (int j = k + 1; j < n; ++j) s -= M[k * n + j] * r[j];
    r[k] = s / M[k * n + k];
  }
  return true;
}

void dampedLeastSquares(int m, int n, const double* J, const double* r, double relMu, double* x) {
  if (m < n) {
    // Underdetermined: x = Jᵀ (J Jᵀ + mu I)⁻¹ r, the (damped) minimum-norm solution.
    double N[64] = {}, y[8] = {};
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < m; ++j) {
        double s = 0;
        for (int k = 0; k < n; ++k) s += J[i * n + k] * J[j * n + k];
        N[i * m + j] = s;
      }
      y[i] = r[i];
    }
    double dmax = 0;
    for (int i = 0; i < m; ++i) dmax = std::max(dmax, N[i * m + i]);
    const double mu = std::max(relMu * dmax, 1e-300);
    for (int i = 0; i < m; ++i) N[i * m + i] += mu;
    if (!solveDense(m, N, y)) {
      for (int i = 0; i < n; ++i) x[i] = 0;
      return;
    }
    for (int k = 0; k < n; ++k) {
      double s = 0;
      for (int i = 0; i < m; ++i) s += J[i * n + k] * y[i];
      x[k] = s;
    }
    return;
  }
  double N[16] = {}, g[4] = {};
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      double s = 0;
      for (int k = 0; k < m; ++k) s += J[k * n + i] * J[k * n + j];
      N[i * n + j] = s;
    }
    double s = 0;
    for (int k = 0; k < m; ++k) s += J[k * n + i] * r[k];
    g[i] = s;
  }
  double dmax = 0;
  for (int i = 0; i < n; ++i) dmax = std::max(dmax, N[i * n + i]);
  const double mu = std::max(relMu * dmax, 1e-300);
  for (int i = 0; i < n; ++i) N[i * n + i] += mu;
  if (!solveDense(n, N, g)) {
    for (int i = 0; i < n; ++i) x[i] = 0;
    return;
  }
  for (int i = 0; i < n; ++i) x[i] = g[i];
}

}  // namespace zonotrace::trace
