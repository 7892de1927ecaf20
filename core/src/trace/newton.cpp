#include "zonotrace/trace/newton.hpp"

#include <algorithm>
#include <cmath>

namespace zonotrace::trace {
namespace {

constexpr int kMaxRows = 8;

bool hasTangencyRows(SystemKind k) { return k == SystemKind::Tangency || k == SystemKind::TangencyOnPlane; }
bool hasPlaneRow(SystemKind k) { return k == SystemKind::OnPlane || k == SystemKind::TangencyOnPlane; }

// Both patches at one iterate: positions always; first derivatives when `withDerivatives`
// (the Jacobian, and the tangency rows, need them; the F and plane rows of a line-search trial
// need positions only, a value-only evaluation).
struct Iterate {
  SurfacePoint a, b;
  bool withDerivatives = false;
};

Iterate evaluateAt(const BezierPatch& A, const BezierPatch& B, const Param4& q, bool withDerivatives) {
  Iterate it;
  it.withDerivatives = withDerivatives;
  if (withDerivatives) {
    it.a = A.evaluateWithDerivatives(q[0], q[1]);
    it.b = B.evaluateWithDerivatives(q[2], q[3]);
  } else {
    it.a.position = A.evaluate(q[0], q[1]);
    it.b.position = B.evaluate(q[2], q[3]);
  }
  return it;
}

// Residual rows of the system at an evaluated iterate; returns the row count.
int residual(const Iterate& it, const NewtonProblem& p, double* R) {
  const SurfacePoint& a = it.a;
  const SurfacePoint& b = it.b;
  int m = 0;
  for (int c = 0; c < 3; ++c) R[m++] = a.position[static_cast<std::size_t>(c)] - b.position[static_cast<std::size_t>(c)];
  if (hasTangencyRows(p.kind)) {
    const Vec3 n = normalized(cross(a.du, a.dv));
    R[m++] = dot(n, b.du);
    R[m++] = dot(n, b.dv);
  }
  if (hasPlaneRow(p.kind)) {
    const Vec3 mid = 0.5 * (a.position + b.position);
    R[m++] = dot(p.planeNormal, mid - p.planePoint);
  }
  return m;
}

// Jacobian of the rows at q, from the iterate's first derivatives; the tangency rows
// nA·S_Bs, nA·S_Bt (nA = N/|N|, N = S_Au × S_Av) from both patches' second derivatives:
//   ∂nA/∂u = (I − nA nAᵀ)(S_Auu × S_Av + S_Au × S_Auv)/|N|,  ∂nA/∂v likewise with (S_Auv, S_Avv),
//   ∂/∂u (nA·S_Bs) = ∂nA/∂u · S_Bs,  ∂/∂s (nA·S_Bs) = nA·S_Bss,  ∂/∂t (nA·S_Bs) = nA·S_Bst, ...
void jacobian(const BezierPatch& A, const BezierPatch& B, const Param4& q, const Iterate& it,
              const NewtonProblem& p, double* J) {
  const SurfacePoint& a = it.a;
  const SurfacePoint& b = it.b;
  const Vec3 cols[4] = {a.du, a.dv, -1.0 * b.du, -1.0 * b.dv};
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 4; ++k) J[c * 4 + k] = cols[k][static_cast<std::size_t>(c)];
  int row = 3;
  if (hasTangencyRows(p.kind)) {
    const SurfaceJet ja = A.evaluateJet(q[0], q[1]);
    const SurfaceJet jb = B.evaluateJet(q[2], q[3]);
    const Vec3 N = cross(ja.du, ja.dv);
    const double len = norm(N);
    const Vec3 n = len > 0 ? (1.0 / len) * N : Vec3{0, 0, 0};
    auto dNormal = [&](const Vec3& dN) {  // derivative of N/|N| for a derivative dN of N
      if (!(len > 0)) return Vec3{0, 0, 0};
      return (1.0 / len) * (dN - dot(n, dN) * n);
    };
    const Vec3 nu = dNormal(cross(ja.duu, ja.dv) + cross(ja.du, ja.duv));
    const Vec3 nv = dNormal(cross(ja.duv, ja.dv) + cross(ja.du, ja.dvv));
    const double rowS[4] = {dot(nu, jb.du), dot(nv, jb.du), dot(n, jb.duu), dot(n, jb.duv)};
    const double rowT[4] = {dot(nu, jb.dv), dot(nv, jb.dv), dot(n, jb.duv), dot(n, jb.dvv)};
    for (int k = 0; k < 4; ++k) {
      J[3 * 4 + k] = rowS[k];
      J[4 * 4 + k] = rowT[k];
    }
    row = 5;
  }
  if (hasPlaneRow(p.kind)) {
    const Vec3& N = p.planeNormal;
    J[row * 4 + 0] = 0.5 * dot(N, a.du);
    J[row * 4 + 1] = 0.5 * dot(N, a.dv);
    J[row * 4 + 2] = 0.5 * dot(N, b.du);  // the plane row holds (S_A + S_B)/2: + for B
    J[row * 4 + 3] = 0.5 * dot(N, b.dv);
  }
}

double norm(const double* R, int m) {
  double s = 0;
  for (int i = 0; i < m; ++i) s += R[i] * R[i];
  return std::sqrt(s);
}

}  // namespace

NewtonResult solveNewton(const BezierPatch& A, const BezierPatch& B, const Param4& q0, const NewtonProblem& p) {
  Param4 q = q0;
  for (int k = 0; k < 4; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (!p.fixed[i]) q[i] = std::clamp(q[i], p.lo[i], p.hi[i]);
  }
  // Trials need derivatives only when the rows do (tangency); otherwise positions suffice and
  // the derivatives are evaluated once per accepted iterate that goes on iterating.
  const bool trialDerivatives = hasTangencyRows(p.kind);
  Iterate cur = evaluateAt(A, B, q, true);
  double R[kMaxRows];
  int m = residual(cur, p, R);
  double rn = norm(R, m);
  NewtonResult out;
  int it = 0;
  for (; it < p.maxIterations && rn > p.target; ++it) {
    if (!cur.withDerivatives) cur = evaluateAt(A, B, q, true);
    double J[kMaxRows * 4];
    jacobian(A, B, q, cur, p, J);
    std::array<bool, 4> active = p.fixed;
    double d[4] = {0, 0, 0, 0};
    for (int pass = 0; pass < 3; ++pass) {
      int idx[4], nf = 0;
      for (int k = 0; k < 4; ++k)
        if (!active[static_cast<std::size_t>(k)]) idx[nf++] = k;
      if (nf == 0) break;
      double Jf[kMaxRows * 4], rhs[kMaxRows], x[4];
      for (int r = 0; r < m; ++r) {
        for (int c = 0; c < nf; ++c) Jf[r * nf + c] = J[r * 4 + idx[c]];
        rhs[r] = -R[r];
      }
      dampedLeastSquares(m, nf, Jf, rhs, 1e-13, x);
      for (int k = 0; k < 4; ++k) d[k] = 0;
      for (int c = 0; c < nf; ++c) d[idx[c]] = x[c];
      bool changed = false;  // freeze coordinates on a bound that the step pushes outward
      for (int k = 0; k < 4; ++k) {
        const auto i = static_cast<std::size_t>(k);
        if (active[i]) continue;
        if ((q[i] <= p.lo[i] && d[k] < 0) || (q[i] >= p.hi[i] && d[k] > 0)) {
          active[i] = true;
          changed = true;
        }
      }
      if (!changed) break;
    }
    // Trust region in parameter space: a Newton step longer than 0.25 is not trusted.
    double dmax = 0;
    for (double x : d) dmax = std::max(dmax, std::fabs(x));
    double lambda = dmax > 0.25 ? 0.25 / dmax : 1.0;
    if (dmax < 1e-16) break;
    bool improved = false;
    for (int ls = 0; ls < 12; ++ls, lambda *= 0.5) {
      Param4 qn = q;
      for (int k = 0; k < 4; ++k) {
        const auto i = static_cast<std::size_t>(k);
        if (!p.fixed[i]) qn[i] = std::clamp(q[i] + lambda * d[k], p.lo[i], p.hi[i]);
      }
      const Iterate trial = evaluateAt(A, B, qn, trialDerivatives);
      double Rn[kMaxRows];
      residual(trial, p, Rn);
      const double nn = norm(Rn, m);
      if (nn < rn) {
        q = qn;
        cur = trial;
        std::copy(Rn, Rn + m, R);
        improved = rn - nn > 1e-3 * rn || dmax * lambda > 1e-15;
        rn = nn;
        break;
      }
    }
    if (!improved) break;
  }
  out.q = q;
  out.iterations = it;
  out.residualR = rn;
  out.residualF = norm(R, 3);
  out.pointA = cur.a.position;
  out.pointB = cur.b.position;
  return out;
}

NewtonResult refineSeed(const BezierPatch& A, const BezierPatch& B, const Param4& q0) {
  NewtonProblem p;
  p.kind = SystemKind::Intersection;
  p.maxIterations = 80;
  return solveNewton(A, B, q0, p);
}

NewtonResult solveOnPlane(const BezierPatch& A, const BezierPatch& B, const Param4& q0, const Vec3& p0, const Vec3& n,
                          double overshoot, double target) {
  NewtonProblem p;
  p.kind = SystemKind::OnPlane;
  p.planePoint = p0;
  p.planeNormal = n;
  p.lo = {-overshoot, -overshoot, -overshoot, -overshoot};
  p.hi = {1 + overshoot, 1 + overshoot, 1 + overshoot, 1 + overshoot};
  p.maxIterations = 12;
  p.target = target;
  return solveNewton(A, B, q0, p);
}

NewtonResult solveFixed(const BezierPatch& A, const BezierPatch& B, Param4 q0, int index, double value, double target,
                        SystemKind kind) {
  NewtonProblem p;
  p.kind = kind;
  p.fixed[static_cast<std::size_t>(index)] = true;
  q0[static_cast<std::size_t>(index)] = value;
  p.maxIterations = 40;
  p.target = target;
  return solveNewton(A, B, q0, p);
}

double tangencyResidual(const BezierPatch& A, const BezierPatch& B, const Param4& q) {
  NewtonProblem p;
  p.kind = SystemKind::Tangency;
  double R[kMaxRows];
  residual(evaluateAt(A, B, q, true), p, R);
  return std::hypot(R[3], R[4]);
}

}  // namespace zonotrace::trace
