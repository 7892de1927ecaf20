#include "zonotrace/trace/singular.hpp"

#include <algorithm>
#include <cmath>

#include "zonotrace/enclose/enclosure.hpp"

namespace zonotrace::trace {
namespace {

// Height Hessian (in the e1,e2 frame) of a surface at a point, w.r.t. normal n.
// Returns false where the parametrisation is degenerate (J singular).
bool heightHessian(const SurfaceJet& j, const Vec3& n, const Vec3& e1, const Vec3& e2, double H[3]) {
  const double J11 = dot(e1, j.du), J12 = dot(e1, j.dv), J21 = dot(e2, j.du), J22 = dot(e2, j.dv);
  const double det = J11 * J22 - J12 * J21;
  if (!(std::fabs(det) > 1e-14 * (norm(j.du) * norm(j.dv) + 1e-300))) return false;
  // Jinv = [J22 -J12; -J21 J11]/det
  const double a = J22 / det, b = -J12 / det, c = -J21 / det, d = J11 / det;
  const double L = dot(j.duu, n), M = dot(j.duv, n), N = dot(j.dvv, n);
  // H = Jinvᵀ II Jinv, with Jinv = [a b; c d]
  const double t11 = L * a + M * c, t12 = L * b + M * d;  // (II Jinv) first row
  const double t21 = M * a + N * c, t22 = M * b + N * d;  // second row
  H[0] = a * t11 + c * t21;  // (1,1)
  H[1] = a * t12 + c * t22;  // (1,2)
  H[2] = b * t12 + d * t22;  // (2,2)
  return true;
}

}  // namespace

TangencyInfo classifyTangency(const BezierPatch& A, const BezierPatch& B, const Param4& q) {
  const SurfaceJet ja = A.evaluateJet(q[0], q[1]);
  const SurfaceJet jb = B.evaluateJet(q[2], q[3]);
  Vec3 n = normalized(cross(ja.du, ja.dv));
  if (norm(n) == 0) n = normalized(cross(jb.du, jb.dv));
  const Vec3 helper = std::fabs(n[0]) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 e1 = normalized(cross(n, helper));
  const Vec3 e2 = cross(n, e1);
  double HA[3], HB[3];
  TangencyInfo info;
  if (!heightHessian(ja, n, e1, e2, HA) || !heightHessian(jb, n, e1, e2, HB)) {
    info.kind = TangencyKind::Isolated;  // degenerate parametrisation: no curve direction known
    return info;
  }
  const double D11 = HA[0] - HB[0], D12 = HA[1] - HB[1], D22 = HA[2] - HB[2];
  // Curvature differences are measured against the larger of the surfaces' own curvatures and the
  // patches' scale 1/L (L: the larger control-net diameter): two planes have Hessians of rounding
  // size, against which alone every coplanar point would pass for a touching point.
  const double L = std::max(controlPointBox(A).diameter(), controlPointBox(B).diameter());
  const double scale = std::max({std::fabs(HA[0]), std::fabs(HA[1]), std::fabs(HA[2]), std::fabs(HB[0]),
                                 std::fabs(HB[1]), std::fabs(HB[2]), L > 0 ? 1 / L : 0.0, 1e-300});
  const double mean = 0.5 * (D11 + D22), rad = std::hypot(0.5 * (D11 - D22), D12);
  double l1 = mean + rad, l2 = mean - rad;
  if (std::fabs(l1) < std::fabs(l2)) std::swap(l1, l2);
  info.lambdaMax = l1;
  info.lambdaMin = l2;
  if (std::fabs(l1) <= 1e-9 * scale) {
    info.kind = TangencyKind::Coincident;
  } else if (std::fabs(l2) <= 1e-6 * std::fabs(l1)) {
    info.kind = TangencyKind::Curve;
    // eigenvector of l2: (D12, l2 − D11) or (l2 − D22, D12)
    double x = D12, y = l2 - D11;
    if (std::hypot(x, y) < std::hypot(l2 - D22, D12)) {
      x = l2 - D22;
      y = D12;
    }
    if (std::hypot(x, y) == 0) {
      x = std::fabs(D11) < std::fabs(D22) ? 1 : 0;
      y = 1 - x;
    }
    info.curveDirection = normalized(x * e1 + y * e2);
  } else {
    info.kind = l1 * l2 > 0 ? TangencyKind::Isolated : TangencyKind::Branch;
  }
  return info;
}

bool locateSingularPoint(const BezierPatch& A, const BezierPatch& B, const Param4& q0, double tol, Param4& out) {
  NewtonProblem p;
  p.kind = SystemKind::Tangency;
  p.maxIterations = 60;
  const NewtonResult r = solveNewton(A, B, q0, p);
  if (!(r.residualF <= 1e-3 * tol)) return false;
  const SurfacePoint b = B.evaluateWithDerivatives(r.q[2], r.q[3]);
  const double scale = std::max(norm(b.du), norm(b.dv));
  if (!(tangencyResidual(A, B, r.q) <= 1e-7 * scale)) return false;
  out = r.q;
  return true;
}

const SingularRegistry::Entry& SingularRegistry::snap(const Param4& q, TangencyKind kind, double radius) {
  for (const auto& e : entries_)
    if (maxAbsDiff(e.q, q) <= radius) return e;
  entries_.push_back({q, kind});
  return entries_.back();
}

}  // namespace zonotrace::trace
