// Shared boundary curves of two patches: detection by projection, verification at samples,
// polyline by chord subdivision.
#include "zonotrace/trace/shared_boundary.hpp"

#include <algorithm>
#include <cmath>

#include "zonotrace/trace/march.hpp"
#include "zonotrace/trace/pair_eval.hpp"

namespace zonotrace::trace {
namespace {

// Boundary k of a patch: 0 u=0, 1 u=1 (x runs along v); 2 v=0, 3 v=1 (x runs along u).
Point2 boundaryParams(int k, double x) { return k < 2 ? Point2{double(k), x} : Point2{x, double(k - 2)}; }

struct Boundary {
  const BezierPatch& P;
  int k;
  Vec3 at(double x) const {
    const Point2 p = boundaryParams(k, x);
    return P.evaluate(p[0], p[1]);
  }
  SurfacePoint withDerivatives(double x) const {
    const Point2 p = boundaryParams(k, x);
    return P.evaluateWithDerivatives(p[0], p[1]);
  }
  Vec3 tangent(const SurfacePoint& sp) const { return k < 2 ? sp.dv : sp.du; }
  /// Control points of the boundary row/column, m = 0..count() (the rational curve lies in their convex hull).
  int count() const { return k < 2 ? P.degreeV() : P.degreeU(); }
  const Vec3& controlPoint(int m) const {
    const int p = P.degreeU(), q = P.degreeV();
    return k == 0 ? P.point(0, m) : k == 1 ? P.point(p, m) : k == 2 ? P.point(m, 0) : P.point(m, q);
  }
  void hull(Vec3& lo, Vec3& hi) const {
    lo = {INFINITY, INFINITY, INFINITY};
    hi = {-INFINITY, -INFINITY, -INFINITY};
    for (int m = 0; m <= count(); ++m)
      for (std::size_t d = 0; d < 3; ++d) lo[d] = std::min(lo[d], controlPoint(m)[d]), hi[d] = std::max(hi[d], controlPoint(m)[d]);
  }
  double polygonLength() const {
    double L = 0;
    for (int m = 0; m < count(); ++m) L += norm(controlPoint(m + 1) - controlPoint(m));
    return L;
  }
};

/// Closest point of the boundary curve to X: from `guess` (or a 65-sample scan if guess < 0),
/// Gauss–Newton on |C(y) − X|², clamped to [0,1]. Returns y; `dist` receives |C(y) − X|.
double project(const Boundary& C, const Vec3& X, double guess, double& dist) {
  double y = guess;
  if (y < 0) {
    double best = INFINITY;
    for (int i = 0; i <= 64; ++i) {
      const double d = norm(C.at(i / 64.0) - X);
      if (d < best) best = d, y = i / 64.0;
    }
  }
  for (int it = 0; it < 30; ++it) {
    const SurfacePoint sp = C.withDerivatives(y);
    const Vec3 t = C.tangent(sp);
    const double tt = dot(t, t);
    if (!(tt > 0)) break;
    const double step = dot(sp.position - X, t) / tt;
    const double ny = std::clamp(y - step, 0.0, 1.0);
    if (std::abs(ny - y) < 1e-15) {
      y = ny;
      break;
    }
    y = ny;
  }
  dist = norm(C.at(y) - X);
  return y;
}

double sinAngle(const SurfacePoint& a, const SurfacePoint& b) {
  const Vec3 na = cross(a.du, a.dv), nb = cross(b.du, b.dv);
  const double la = norm(na), lb = norm(nb);
  if (!(la > 0) || !(lb > 0)) return 0;
  return norm(cross(na, nb)) / (la * lb);
}

void chordSplit(const Boundary& C, double x0, const Vec3& p0, double x1, const Vec3& p1, double tol, int depth,
                std::vector<double>& xs) {
  bool flat = depth >= 30;
  if (!flat && x1 - x0 <= kMaxParamStep) {
    flat = true;
    const Vec3 e = p1 - p0;
    const double ee = dot(e, e);
    for (double f : {0.25, 0.5, 0.75}) {
      const Vec3 r = C.at(x0 + f * (x1 - x0)) - p0;
      const double t = ee > 0 ? std::clamp(dot(r, e) / ee, 0.0, 1.0) : 0.0;
      if (norm(r - t * e) > tol / 4) {
        flat = false;
        break;
      }
    }
  }
  if (flat) {
    xs.push_back(x1);
    return;
  }
  const double xm = 0.5 * (x0 + x1);
  const Vec3 pm = C.at(xm);
  chordSplit(C, x0, p0, xm, pm, tol, depth + 1, xs);
  chordSplit(C, xm, pm, x1, p1, tol, depth + 1, xs);
}

Param4 join(int ka, double x, int kb, double y) {
  const Point2 a = boundaryParams(ka, x), b = boundaryParams(kb, y);
  return {a[0], a[1], b[0], b[1]};
}

}  // namespace

std::vector<TracedCurve> sharedBoundaryCurves(const BezierPatch& A, const BezierPatch& B, double tol) {
  std::vector<TracedCurve> out;
  const double near = tol / 10;
  for (int ka = 0; ka < 4; ++ka) {
    const Boundary Ca{A, ka};
    if (Ca.polygonLength() < 10 * tol) continue;  // a collapsed boundary (pole)
    Vec3 alo, ahi;
    Ca.hull(alo, ahi);
    for (int kb = 0; kb < 4; ++kb) {
      const Boundary Cb{B, kb};
      if (Cb.polygonLength() < 10 * tol) continue;
      Vec3 blo, bhi;
      Cb.hull(blo, bhi);
      bool apart = false;
      for (std::size_t d = 0; d < 3; ++d) apart = apart || alo[d] > bhi[d] + near || blo[d] > ahi[d] + near;
      if (apart) continue;
      // End points of either curve lying on the other: (x, y, which boundary ends the stretch there).
      struct End {
        double x, y;
        std::string label;
      };
      std::vector<End> ends;
      for (double x : {0.0, 1.0}) {
        double d = 0;
        const double y = project(Cb, Ca.at(x), -1, d);
        if (d <= near) ends.push_back({x, y, edgeLabel(ka < 2 ? 1 : 0, x)});
      }
      for (double y : {0.0, 1.0}) {
        double d = 0;
        const double x = project(Ca, Cb.at(y), -1, d);
        if (d <= near) ends.push_back({x, y, edgeLabel(kb < 2 ? 3 : 2, y)});
      }
      if (ends.size() < 2) continue;
      const auto lo = std::min_element(ends.begin(), ends.end(), [](const End& a, const End& b) { return a.x < b.x; });
      const auto hi = std::max_element(ends.begin(), ends.end(), [](const End& a, const End& b) { return a.x < b.x; });
      const End e0 = *lo, e1 = *hi;
      if (!(e1.x > e0.x) || norm(Ca.at(e1.x) - Ca.at(e0.x)) < 10 * tol) continue;
      // Verify along the stretch; y must run monotonically from e0.y to e1.y.
      bool ok = true, tangential = true;
      const double dir = e1.y >= e0.y ? 1 : -1;
      double prevY = e0.y;
      for (int i = 0; i <= 32 && ok; ++i) {
        const double x = e0.x + (e1.x - e0.x) * i / 32.0;
        double d = 0;
        const double y = project(Cb, Ca.at(x), e0.y + (e1.y - e0.y) * i / 32.0, d);
        ok = d <= near && dir * (y - prevY) >= -1e-12;
        prevY = y;
        const Point2 pa = boundaryParams(ka, x), pb = boundaryParams(kb, y);
        tangential = tangential && sinAngle(A.evaluateWithDerivatives(pa[0], pa[1]), B.evaluateWithDerivatives(pb[0], pb[1])) < 1e-3;
      }
      if (!ok) continue;
      std::vector<double> xs{e0.x};
      chordSplit(Ca, e0.x, Ca.at(e0.x), e1.x, Ca.at(e1.x), tol, 0, xs);
      TracedCurve c;
      c.tangential = tangential;
      double y = e0.y;
      for (std::size_t i = 0; i < xs.size() && ok; ++i) {
        double d = 0;
        if (i == 0) y = e0.y;
        else if (i + 1 == xs.size()) y = e1.y;
        else y = project(Cb, Ca.at(xs[i]), y, d);
        ok = d <= near;
        c.q.push_back(join(ka, xs[i], kb, y));
      }
      if (!ok) continue;
      c.ends = {e0.label, e1.label};
      out.push_back(std::move(c));
    }
  }
  return out;
}

}  // namespace zonotrace::trace
