// Normal cones by ball arithmetic with every bound rounded outward (arith/interval.hpp): the
// proof is in normal_cone.hpp; here each quantity that enters it is an Interval or a ball whose
// radius is an upper bound computed in outward-rounded arithmetic, so no widening constant is
// needed.
#include "zonotrace/enclose/normal_cone.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "zonotrace/arith/interval.hpp"
#include "zonotrace/arith/rounding.hpp"

namespace zonotrace {
namespace {

using IVec = std::array<Interval, 3>;

struct Ball {
  Vec3 c{};
  double r = 0;  // upper bound
};
struct Range {
  double c = 0, r = 0;
};

Interval normI(const IVec& v) { return sqrt(sqr(v[0]) + sqr(v[1]) + sqr(v[2])); }
IVec toI(const Vec3& v) { return {Interval(v[0]), Interval(v[1]), Interval(v[2])}; }
IVec crossI(const IVec& a, const IVec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double up(const Interval& x) { return x.hi(); }

// Ball (centre: the box centre of the enclosures) holding the given interval vectors, plus an
// absolute error `absErr` of every vector's exact value.
Ball ballOf(const std::vector<IVec>& xs, double absErr) {
  Vec3 lo{}, hi{};
  for (std::size_t c = 0; c < 3; ++c) {
    lo[c] = std::numeric_limits<double>::infinity();
    hi[c] = -lo[c];
  }
  for (const IVec& x : xs)
    for (std::size_t c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], x[c].lo());
      hi[c] = std::max(hi[c], x[c].hi());
    }
  Ball b;
  for (std::size_t c = 0; c < 3; ++c) b.c[c] = 0.5 * (lo[c] + hi[c]);
  // |x − c|² ≤ Σ m_c², m_c = max(x_c.hi − c_c, c_c − x_c.lo) rounded up; every step below rounds
  // up (rounding.hpp), so r2 bounds the largest squared distance and √r2 (rounded up) the radius.
  double r2 = 0;
  for (const IVec& x : xs) {
    double s = 0;
    for (std::size_t c = 0; c < 3; ++c) {
      const double m = std::max(rounding::subUp(x[c].hi(), b.c[c]), rounding::subUp(b.c[c], x[c].lo()));
      s = rounding::addUp(s, rounding::mulUp(m, m));
    }
    r2 = std::max(r2, s);
  }
  b.r = rounding::addUp(rounding::sqrtUp(r2), absErr);
  return b;
}

template <class F>
Range rangeOf(int n, F&& at, double absErr) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int k = 0; k < n; ++k) {
    const Interval x = at(k);
    lo = std::min(lo, x.lo());
    hi = std::max(hi, x.hi());
  }
  Range r;
  r.c = 0.5 * (lo + hi);
  r.r = up(Interval(std::max(hi - r.c, r.c - lo)) * Interval(1.0 + 2 * std::numeric_limits<double>::epsilon()) +
           Interval(absErr));
  return r;
}

// Ball of w·Xd − wd·X from balls/ranges of its factors.
Ball combine(const Range& w, const Ball& Xd, const Range& wd, const Ball& X) {
  IVec c;
  for (std::size_t k = 0; k < 3; ++k) c[k] = Interval(w.c) * Interval(Xd.c[k]) - Interval(wd.c) * Interval(X.c[k]);
  Ball out;
  double centreErr = 0;
  for (std::size_t k = 0; k < 3; ++k) {
    out.c[k] = c[k].mid();
    centreErr = std::max(centreErr, std::max(c[k].hi() - out.c[k], out.c[k] - c[k].lo()));
  }
  const Interval nXd = normI(toI(Xd.c)), nX = normI(toI(X.c));
  const Interval r = Interval(std::fabs(w.c)) * Interval(Xd.r) + Interval(w.r) * (nXd + Interval(Xd.r)) +
                     Interval(std::fabs(wd.c)) * Interval(X.r) + Interval(wd.r) * (nX + Interval(X.r)) +
                     Interval(std::sqrt(3.0)) * Interval(centreErr) * Interval(1.0 + 1e-15);
  out.r = up(r);
  return out;
}

}  // namespace

NormalCone normalCone(const BezierPatch& P) {
  const int p = P.degreeU(), q = P.degreeV();
  const int rowLen = q + 1;
  // Errors of the exact net (the restriction of the input patch) against the stored one, on the
  // homogeneous coefficients X = w·P and on the weights. Forming w·P from the stored values
  // rounds too: the Interval products below cover that.
  const double eX = P.isRational() ? P.homogeneousErrorBound() : P.subdivisionErrorBound();
  const double eW = P.weightErrorBound();
  // The homogeneous net X = w·P once (exact for a polynomial patch, w = 1).
  std::vector<IVec> net(static_cast<std::size_t>((p + 1) * rowLen));
  for (int i = 0; i <= p; ++i)
    for (int j = 0; j <= q; ++j) {
      const Vec3& Q = P.point(i, j);
      IVec& x = net[static_cast<std::size_t>(i * rowLen + j)];
      if (P.isRational()) {
        const Interval w(P.weight(i, j));
        x = IVec{w * Interval(Q[0]), w * Interval(Q[1]), w * Interval(Q[2])};
      } else {
        x = toI(Q);
      }
    }
  const auto X = [&](int i, int j) -> const IVec& { return net[static_cast<std::size_t>(i * rowLen + j)]; };
  auto diff = [](const IVec& a, const IVec& b, int s) {
    return IVec{Interval(s) * (a[0] - b[0]), Interval(s) * (a[1] - b[1]), Interval(s) * (a[2] - b[2])};
  };
  // Each coordinate of a net vector is off by ≤ eX, so the vector by ≤ √3·eX (rounded up).
  const double vecX = up(Interval(std::sqrt(3.0)) * Interval(1.0 + 1e-15) * Interval(eX));
  std::vector<IVec> dus, dvs;
  dus.reserve(static_cast<std::size_t>(p * rowLen));
  dvs.reserve(static_cast<std::size_t>((p + 1) * q));
  for (int i = 0; i < p; ++i)
    for (int j = 0; j <= q; ++j) dus.push_back(diff(X(i + 1, j), X(i, j), p));
  for (int i = 0; i <= p; ++i)
    for (int j = 0; j < q; ++j) dvs.push_back(diff(X(i, j + 1), X(i, j), q));
  const Ball Xu = ballOf(dus, up(Interval(2.0 * p) * Interval(vecX)));
  const Ball Xv = ballOf(dvs, up(Interval(2.0 * q) * Interval(vecX)));
  Ball Du = Xu, Dv = Xv;
  if (P.isRational()) {
    const Ball Xb = ballOf(net, vecX);
    const auto W = [&](int i, int j) { return Interval(P.weight(i, j)); };
    const Range w = rangeOf((p + 1) * rowLen, [&](int k) { return W(k / rowLen, k % rowLen); }, eW);
    const Range wu = rangeOf(
        p * rowLen, [&](int k) { return Interval(p) * (W(k / rowLen + 1, k % rowLen) - W(k / rowLen, k % rowLen)); },
        up(Interval(2.0 * p) * Interval(eW)));
    const Range wv = rangeOf(
        (p + 1) * q, [&](int k) { return Interval(q) * (W(k / q, k % q + 1) - W(k / q, k % q)); },
        up(Interval(2.0 * q) * Interval(eW)));
    Du = combine(w, Xu, wu, Xb);
    Dv = combine(w, Xv, wv, Xb);
  }
  NormalCone cone;
  const IVec axisI = crossI(toI(Du.c), toI(Dv.c));
  for (std::size_t k = 0; k < 3; ++k) cone.axis[k] = axisI[k].mid();
  double axisErr = 0;
  for (std::size_t k = 0; k < 3; ++k) axisErr = std::max(axisErr, std::max(axisI[k].hi() - cone.axis[k], cone.axis[k] - axisI[k].lo()));
  // |Du × Dv − c_u × c_v| ≤ r_u |c_v| + |c_u| r_v + r_u r_v, plus the rounding of the axis.
  const Interval rho = Interval(Du.r) * normI(toI(Dv.c)) + normI(toI(Du.c)) * Interval(Dv.r) + Interval(Du.r) * Interval(Dv.r) +
                       Interval(std::sqrt(3.0)) * Interval(1.0 + 1e-15) * Interval(axisErr);
  const Interval n0 = normI(toI(cone.axis));
  if (!(n0.lo() > 0) || !std::isfinite(n0.hi()) || !(rho.hi() < n0.lo())) return cone;
  cone.sinHalfAngle = up(rho / Interval(n0.lo()));
  cone.valid = cone.sinHalfAngle < 1;
  return cone;
}

bool conesSeparated(const NormalCone& a, const NormalCone& b) {
  if (!a.valid || !b.valid) return false;
  // Angle between the axes as lines: a lower bound from outward-rounded |a×b| and |a·b|; the cone
  // half-angles as upper bounds. libm's atan2 and asin are taken to be within 2 ulps.
  const IVec ai = toI(a.axis), bi = toI(b.axis);
  const Interval na = normI(ai), nb = normI(bi);
  const Interval sinG = normI(crossI(ai, bi)) / (na * nb);
  const Interval cosG = abs(ai[0] * bi[0] + ai[1] * bi[1] + ai[2] * bi[2]) / (na * nb);
  constexpr double kLibm = 4 * std::numeric_limits<double>::epsilon();
  const double gammaLo = std::atan2(std::max(0.0, sinG.lo()), std::min(1.0, cosG.hi())) * (1 - kLibm);
  const double alpha = std::asin(std::min(1.0, a.sinHalfAngle)) * (1 + kLibm);
  const double beta = std::asin(std::min(1.0, b.sinHalfAngle)) * (1 + kLibm);
  return gammaLo > up(Interval(alpha) + Interval(beta));
}

}  // namespace zonotrace
