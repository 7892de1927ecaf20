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


NormalCone ballCone(const BezierPatch& P) {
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

// ---- The pairwise cone ----------------------------------------------------------------------
// With the hodograph nets, S_u ∝ D_u = Σ_a β_a U_a and S_v ∝ D_v = Σ_b β'_b V_b with Bernstein
// products β ≥ 0: for a polynomial piece U_a = p ΔX (the u-hodograph net) and V_b = q ΔX; for a
// rational one, U are the Bernstein coefficients of w X_u − w_u X (degree (2p−1, 2q), see
// generators), likewise V. Then D_u × D_v = Σ β_a β'_b (U_a × V_b) is a
// nonnegative combination of the pairwise crosses, and every normal of the piece lies in their
// convex cone. That cone is as wide as the normal's true turning over the piece (a planar piece
// gives width 0), where the ball bound of D_u and D_v separately is wider by about 4/sin(angle
// between S_u and S_v). It costs |U|·|V| crosses, so it is used up to kMaxPairwise.
//
// Rounding (u = 2^-53): each vector is formed in double from the stored net; its distance to the
// vector of the exact net is at most eU = (net error terms) + 8u·(magnitudes of its terms). Each
// cross c = fl(U × V) is within e_c = 4u|U||V| + eU|V| + |U|eV + eU·eV of the exact one (the
// bounds are evaluated in double and scaled by 1 + 16u). For the axis a (any vector: the sum of
// the unit crosses) the true angle to c's exact value is at most θ + δ, cos θ = a·c/(|a||c|)
// lowered by 16u for its rounding, sin δ = e_c/|c| raised by 8u. The cone's cos is the smallest cos(θ + δ),
// lowered by 8u; sinHalfAngle = √(1 − cos²) raised by 4u.
constexpr std::size_t kMaxPairwise = 2048;
constexpr double kU = std::numeric_limits<double>::epsilon() / 2;

struct ErrVec {
  Vec3 v{};
  double err = 0;  // Euclidean distance to the exact net's vector, upper bound
};

double normD(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }


// The Bernstein coefficients of D_u (dir 0) or D_v (dir 1), with error bounds. Polynomial piece:
// the hodograph net n·ΔX. Rational piece: D_u = w X_u − w_u X is a polynomial of degree
// (2p−1, 2q) whose coefficient k is Σ_{a+c=k} ω_ac (w_c ΔX_a − Δw_a X_c), ω_ac = the Bernstein
// product weights C(m,a)C(n,c)/C(m+n,k) per direction (they sum to 1: Vandermonde), so each
// coefficient's error is at most the largest term error plus the rounding of the weights and sums.
std::vector<ErrVec> generators(const BezierPatch& P, int dir, double eX, double eW) {
  const int p = P.degreeU(), q = P.degreeV();
  const int n = dir == 0 ? p : q;
  const double s3 = 1.7320508075688774;
  const auto X = [&](int i, int j) {
    const Vec3& Q = P.point(i, j);
    const double w = P.weight(i, j);
    return P.isRational() ? Vec3{w * Q[0], w * Q[1], w * Q[2]} : Q;
  };
  // hodograph net (degree hp × hq)
  const int hp = dir == 0 ? p - 1 : p, hq = dir == 0 ? q : q - 1;
  std::vector<Vec3> dX;
  std::vector<double> dW, edX;
  for (int i = 0; i <= hp; ++i)
    for (int j = 0; j <= hq; ++j) {
      const int i1 = dir == 0 ? i + 1 : i, j1 = dir == 0 ? j : j + 1;
      const Vec3 x0 = X(i, j), x1 = X(i1, j1);
      const Vec3 d{n * (x1[0] - x0[0]), n * (x1[1] - x0[1]), n * (x1[2] - x0[2])};
      dX.push_back(d);
      dW.push_back(n * (P.weight(i1, j1) - P.weight(i, j)));
      // Rounding of the difference and the factor n; for a rational net also of X = w·Q itself.
      const double formX = P.isRational() ? 2 * n * kU * (normD(x0) + normD(x1)) : 0.0;
      edX.push_back(8 * kU * normD(d) + 2 * s3 * n * eX + formX);
    }
  std::vector<ErrVec> out;
  if (!P.isRational()) {
    for (std::size_t k = 0; k < dX.size(); ++k) out.push_back({dX[k], edX[k] * (1 + 16 * kU)});
    return out;
  }
  const int K1 = hp + p, K2 = hq + q;
  // Pascal's triangle up to the product degree (exact in double for degree ≤ 48 < 2^53 range).
  const int maxN = std::max(K1, K2);
  std::vector<std::vector<double>> C(static_cast<std::size_t>(maxN + 1));
  for (int m = 0; m <= maxN; ++m) {
    C[static_cast<std::size_t>(m)].assign(static_cast<std::size_t>(m + 1), 1.0);
    for (int k = 1; k < m; ++k)
      C[static_cast<std::size_t>(m)][static_cast<std::size_t>(k)] =
          C[static_cast<std::size_t>(m - 1)][static_cast<std::size_t>(k - 1)] + C[static_cast<std::size_t>(m - 1)][static_cast<std::size_t>(k)];
  }
  const auto binomial = [&](int m, int k) { return C[static_cast<std::size_t>(m)][static_cast<std::size_t>(k)]; };
  std::vector<Vec3> net;  // X = w·Q once
  for (int i = 0; i <= p; ++i)
    for (int j = 0; j <= q; ++j) net.push_back(X(i, j));
  for (int k1 = 0; k1 <= K1; ++k1)
    for (int k2 = 0; k2 <= K2; ++k2) {
      Vec3 sum{0, 0, 0};
      double maxErr = 0, mag = 0;
      for (int a1 = std::max(0, k1 - p); a1 <= std::min(hp, k1); ++a1)
        for (int a2 = std::max(0, k2 - q); a2 <= std::min(hq, k2); ++a2) {
          const int c1 = k1 - a1, c2 = k2 - a2;
          const double om = binomial(hp, a1) * binomial(p, c1) / binomial(K1, k1) * binomial(hq, a2) * binomial(q, c2) /
                            binomial(K2, k2);
          const std::size_t ai = static_cast<std::size_t>(a1 * (hq + 1) + a2);
          const double w = P.weight(c1, c2);
          const Vec3& xc = net[static_cast<std::size_t>(c1 * (q + 1) + c2)];
          const double nxc = normD(xc), ndX = normD(dX[ai]);
          for (std::size_t c = 0; c < 3; ++c) sum[c] += om * (w * dX[ai][c] - dW[ai] * xc[c]);
          const double err = eW * (ndX + edX[ai]) + std::fabs(w) * edX[ai] + 2 * n * eW * (nxc + s3 * eX) +
                             std::fabs(dW[ai]) * (s3 * eX + 2 * kU * nxc) + 8 * kU * (std::fabs(w) * ndX + std::fabs(dW[ai]) * nxc);
          maxErr = std::max(maxErr, err);
          mag += om * (std::fabs(w) * ndX + std::fabs(dW[ai]) * nxc);
        }
      // Weights and the sum rounded: at most (terms + 8)·u relative to the magnitude sum (terms ≤ 625).
      out.push_back({sum, (maxErr + 640 * kU * mag) * (1 + 16 * kU)});
    }
  return out;
}

NormalCone pairwiseCone(const BezierPatch& P) {
  NormalCone cone;  // invalid
  const int p = P.degreeU(), q = P.degreeV();
  const bool rational = P.isRational();
  const std::size_t nu = rational ? static_cast<std::size_t>(2 * p * (2 * q + 1)) : static_cast<std::size_t>(p * (q + 1));
  const std::size_t nv = rational ? static_cast<std::size_t>((2 * p + 1) * 2 * q) : static_cast<std::size_t>((p + 1) * q);
  if (nu * nv > kMaxPairwise) return cone;
  const double eX = P.isRational() ? P.homogeneousErrorBound() : P.subdivisionErrorBound();
  const double eW = P.weightErrorBound();
  const std::vector<ErrVec> U = generators(P, 0, eX, eW), V = generators(P, 1, eX, eW);
  struct Cross {
    Vec3 c;
    double n, e;
  };
  std::vector<Cross> cs;
  cs.reserve(nu * nv);
  Vec3 axis{0, 0, 0};
  for (const ErrVec& a : U) {
    const double na = normD(a.v);
    for (const ErrVec& b : V) {
      const Vec3 c{a.v[1] * b.v[2] - a.v[2] * b.v[1], a.v[2] * b.v[0] - a.v[0] * b.v[2], a.v[0] * b.v[1] - a.v[1] * b.v[0]};
      const double nb = normD(b.v), nc = normD(c);
      const double e = (4 * kU * na * nb + a.err * nb + na * b.err + a.err * b.err) * (1 + 16 * kU);
      if (!(nc > e) || !std::isfinite(nc)) return cone;  // a cross whose direction is not known
      cs.push_back({c, nc, e});
      for (std::size_t k = 0; k < 3; ++k) axis[k] += c[k] / nc;
    }
  }
  const double nAxis = normD(axis);
  if (!(nAxis > 0) || !std::isfinite(nAxis)) return cone;
  double cosMin = 1;
  for (const Cross& x : cs) {
    // cos θ of the computed vectors: the dot (≤ 3u·|a||c|), the two norms and the quotient round.
    const double cosT = (axis[0] * x.c[0] + axis[1] * x.c[1] + axis[2] * x.c[2]) / (nAxis * x.n) - 16 * kU;
    if (!(cosT > 0)) return cone;
    const double sinT = std::sqrt(std::max(0.0, 1 - cosT * cosT)) + 4 * kU;
    const double sinD = std::min(1.0, x.e / x.n * (1 + 8 * kU)), cosD = std::sqrt(std::max(0.0, 1 - sinD * sinD)) - 4 * kU;
    cosMin = std::min(cosMin, cosT * cosD - sinT * sinD - 8 * kU);
    if (!(cosMin > 0)) return cone;
  }
  cone.axis = axis;
  cone.sinHalfAngle = std::min(1.0, std::sqrt(std::max(0.0, 1 - cosMin * cosMin)) * (1 + 4 * kU) + 4 * kU);
  cone.valid = cone.sinHalfAngle < 1;
  return cone;
}

}  // namespace

NormalCone narrower(const NormalCone& a, const NormalCone& b) {
  if (b.valid && (!a.valid || b.sinHalfAngle < a.sinHalfAngle)) return b;
  return a;
}

NormalCone normalCone(const BezierPatch& P, ConeMethod method) {
  switch (method) {
    case ConeMethod::Ball: return ballCone(P);
    case ConeMethod::Pairwise: return pairwiseCone(P);
    case ConeMethod::Narrowest: break;
  }
  return narrower(ballCone(P), pairwiseCone(P));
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
