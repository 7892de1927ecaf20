#include "zonotrace/patch/bezier_patch.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace zonotrace {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon() / 2;  // unit roundoff u = 2^-53
// Coordinates are limited so that products of a few of them cannot overflow.
constexpr double kMaxAbsInput = 1e100;

// Homogeneous control point (w x, w y, w z, w).
using H4 = std::array<double, 4>;

// All Bernstein basis values B_i^n(t), i = 0..n, by the triangular recurrence
// B_i^k = (1-t) B_i^{k-1} + t B_{i-1}^{k-1}: only convex combinations of non-negative
// numbers for t in [0,1], hence stable (each value has relative error <= ~2n u).
// One level of it, in place: level k-1 (values 0..k-1) becomes level k (values 0..k).
void bernsteinStep(int k, double t, double s, double* level) {
  double prev = 0.0;
  for (int i = 0; i < k; ++i) {
    const double cur = level[i];
    level[i] = s * cur + prev;
    prev = t * cur;
  }
  level[k] = prev;
}

void bernsteinBasis(int n, double t, double* out) {
  out[0] = 1.0;
  const double s = 1.0 - t;
  for (int k = 1; k <= n; ++k) bernsteinStep(k, t, s, out);
}

// Basis values and derivatives up to `order` (0..2): d[r][i] = d^r/dt^r B_i^n(t).
// Runs the recurrence once: B^{n-2}, B^{n-1}, B^n are its last levels, and
// d/dt B_i^n = n (B_{i-1}^{n-1} - B_i^{n-1}), d²/dt² B_i^n = n(n-1) (B_{i-2}^{n-2} - 2 B_{i-1}^{n-2} + B_i^{n-2}).
void bernsteinWithDerivatives(int n, double t, int order, double (*d)[kMaxDegree + 1]) {
  double level[kMaxDegree + 1];
  const double s = 1.0 - t;
  const auto step = [&](int k) { bernsteinStep(k, t, s, level); };
  level[0] = 1.0;
  const int first = std::max(0, n - order);  // the lowest level a derivative needs
  for (int k = 1; k <= first; ++k) step(k);
  if (order >= 2) {
    for (int i = 0; i <= n; ++i) d[2][i] = 0.0;
    if (n >= 2) {
      // level holds B^{n-2}
      for (int i = 0; i <= n; ++i) {
        const double a = i >= 2 ? level[i - 2] : 0.0;
        const double b = (i >= 1 && i - 1 <= n - 2) ? level[i - 1] : 0.0;
        const double c = i <= n - 2 ? level[i] : 0.0;
        d[2][i] = n * (n - 1) * (a - 2 * b + c);
      }
      step(n - 1);
    }  // n == 1: level already holds B^0 = B^{n-1}
  }
  if (order >= 1) {
    for (int i = 0; i <= n; ++i) d[1][i] = 0.0;
    if (n >= 1) {
      // level holds B^{n-1}
      for (int i = 0; i <= n; ++i) {
        const double left = i >= 1 ? level[i - 1] : 0.0;
        const double right = i <= n - 1 ? level[i] : 0.0;
        d[1][i] = n * (left - right);
      }
      step(n);
    }
  }
  for (int i = 0; i <= n; ++i) d[0][i] = level[i];
}

inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 scale(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }

}  // namespace

BezierPatch::BezierPatch(int degreeU, int degreeV, std::vector<Vec3> points, std::vector<double> weights,
                         const std::string& field)
    : p_(degreeU), q_(degreeV), pts_(std::move(points)), w_(std::move(weights)) {
  if (degreeU < 1 || degreeU > kMaxDegree || degreeV < 1 || degreeV > kMaxDegree)
    throw PatchError(field + ".degree: each degree must be in 1.." + std::to_string(kMaxDegree) + ", got [" +
                     std::to_string(degreeU) + "," + std::to_string(degreeV) + "]");
  const std::size_t expected = static_cast<std::size_t>(degreeU + 1) * static_cast<std::size_t>(degreeV + 1);
  if (pts_.size() != expected)
    throw PatchError(field + ".points: degree [" + std::to_string(degreeU) + "," + std::to_string(degreeV) +
                     "] needs " + std::to_string(expected) + " control points, got " + std::to_string(pts_.size()));
  for (std::size_t k = 0; k < pts_.size(); ++k)
    for (int c = 0; c < 3; ++c) {
      const double x = pts_[k][static_cast<std::size_t>(c)];
      if (!std::isfinite(x))
        throw PatchError(field + ".points[" + std::to_string(k) + "]: coordinate is not a finite number");
      if (std::fabs(x) > kMaxAbsInput)
        throw PatchError(field + ".points[" + std::to_string(k) + "]: coordinate magnitude exceeds 1e100");
    }
  if (!w_.empty()) {
    if (w_.size() != expected)
      throw PatchError(field + ".weights: needs " + std::to_string(expected) + " weights (one per point), got " +
                       std::to_string(w_.size()));
    for (std::size_t k = 0; k < w_.size(); ++k) {
      if (!std::isfinite(w_[k]))
        throw PatchError(field + ".weights[" + std::to_string(k) + "]: weight is not a finite number");
      if (!(w_[k] > 0.0))
        throw PatchError(field + ".weights[" + std::to_string(k) + "]: weight must be > 0, got " +
                         std::to_string(w_[k]));
      if (w_[k] > kMaxAbsInput || w_[k] < 1.0 / kMaxAbsInput)
        throw PatchError(field + ".weights[" + std::to_string(k) + "]: weight outside [1e-100, 1e100]");
    }
    // A patch whose weights are all equal is polynomial; keep it rational only when needed.
    if (std::all_of(w_.begin(), w_.end(), [&](double w) { return w == w_[0]; })) w_.clear();
  }
  buildHomogeneous();
}

void BezierPatch::buildHomogeneous() {
  hom_.resize(pts_.size());
  for (std::size_t k = 0; k < pts_.size(); ++k) {
    const double w = w_.empty() ? 1.0 : w_[k];
    hom_[k] = {w * pts_[k][0], w * pts_[k][1], w * pts_[k][2], w};
  }
}

double BezierPatch::maxAbsCoordinate() const {
  double m = 0.0;
  for (const auto& p : pts_)
    for (double x : p) m = std::max(m, std::fabs(x));
  return m;
}

// The three evaluators sum rows first: R^b_i = Σ_j d^b B_j(v) H_ij, then H^{(a,b)} = Σ_i d^a B_i(u) R^b_i,
// with H the homogeneous net (w·P, w); then the quotient rule for S = X / w.
SurfaceJet BezierPatch::evaluateJet(double u, double v) const {
  double bu[3][kMaxDegree + 1], bv[3][kMaxDegree + 1];
  bernsteinWithDerivatives(p_, u, 2, bu);
  bernsteinWithDerivatives(q_, v, 2, bv);
  H4 h[3][3] = {};
  const H4* row = hom_.data();
  for (int i = 0; i <= p_; ++i, row += q_ + 1) {
    H4 r[3] = {};
    for (int j = 0; j <= q_; ++j)
      for (int c = 0; c < 4; ++c) {
        r[0][c] += bv[0][j] * row[j][c];
        r[1][c] += bv[1][j] * row[j][c];
        r[2][c] += bv[2][j] * row[j][c];
      }
    for (int c = 0; c < 4; ++c) {
      h[0][0][c] += bu[0][i] * r[0][c];
      h[1][0][c] += bu[1][i] * r[0][c];
      h[2][0][c] += bu[2][i] * r[0][c];
      h[0][1][c] += bu[0][i] * r[1][c];
      h[1][1][c] += bu[1][i] * r[1][c];
      h[0][2][c] += bu[0][i] * r[2][c];
    }
  }
  auto xyz = [](const H4& x) { return Vec3{x[0], x[1], x[2]}; };
  SurfaceJet jet;
  const double w = h[0][0][3];
  const Vec3 S = scale(xyz(h[0][0]), 1.0 / w);
  jet.position = S;
  // Quotient rule for S = X / w:  S_a = (X_a - S w_a)/w,
  // S_ab = (X_ab - S_a w_b - S_b w_a - S w_ab)/w.
  const Vec3 Su = scale(sub(xyz(h[1][0]), scale(S, h[1][0][3])), 1.0 / w);
  const Vec3 Sv = scale(sub(xyz(h[0][1]), scale(S, h[0][1][3])), 1.0 / w);
  jet.du = Su;
  jet.dv = Sv;
  auto second = [&](const H4& Xab, const Vec3& Sa, double wb, const Vec3& Sb, double wa) {
    Vec3 r;
    for (int c = 0; c < 3; ++c) {
      const std::size_t k = static_cast<std::size_t>(c);
      r[k] = (Xab[k] - Sa[k] * wb - Sb[k] * wa - S[k] * Xab[3]) / w;
    }
    return r;
  };
  jet.duu = second(h[2][0], Su, h[1][0][3], Su, h[1][0][3]);
  jet.duv = second(h[1][1], Su, h[0][1][3], Sv, h[1][0][3]);
  jet.dvv = second(h[0][2], Sv, h[0][1][3], Sv, h[0][1][3]);
  return jet;
}

SurfacePoint BezierPatch::evaluateWithDerivatives(double u, double v) const {
  double bu[2][kMaxDegree + 1], bv[2][kMaxDegree + 1];
  bernsteinWithDerivatives(p_, u, 1, bu);
  bernsteinWithDerivatives(q_, v, 1, bv);
  H4 h00{}, h10{}, h01{};
  const H4* row = hom_.data();
  for (int i = 0; i <= p_; ++i, row += q_ + 1) {
    H4 r0{}, r1{};
    for (int j = 0; j <= q_; ++j)
      for (int c = 0; c < 4; ++c) {
        r0[c] += bv[0][j] * row[j][c];
        r1[c] += bv[1][j] * row[j][c];
      }
    for (int c = 0; c < 4; ++c) {
      h00[c] += bu[0][i] * r0[c];
      h10[c] += bu[1][i] * r0[c];
      h01[c] += bu[0][i] * r1[c];
    }
  }
  SurfacePoint sp;
  const double w = h00[3];
  sp.position = {h00[0] / w, h00[1] / w, h00[2] / w};
  for (int c = 0; c < 3; ++c) {
    const std::size_t k = static_cast<std::size_t>(c);
    sp.du[k] = (h10[k] - sp.position[k] * h10[3]) / w;
    sp.dv[k] = (h01[k] - sp.position[k] * h01[3]) / w;
  }
  return sp;
}

Vec3 BezierPatch::evaluate(double u, double v) const {
  double bu[kMaxDegree + 1], bv[kMaxDegree + 1];
  bernsteinBasis(p_, u, bu);
  bernsteinBasis(q_, v, bv);
  H4 h{};
  const H4* row = hom_.data();
  for (int i = 0; i <= p_; ++i, row += q_ + 1) {
    H4 r{};
    for (int j = 0; j <= q_; ++j)
      for (int c = 0; c < 4; ++c) r[c] += bv[j] * row[j][c];
    for (int c = 0; c < 4; ++c) h[c] += bu[i] * r[c];
  }
  return {h[0] / h[3], h[1] / h[3], h[2] / h[3]};
}

Vec3 BezierPatch::normal(double u, double v) const {
  const SurfacePoint sp = evaluateWithDerivatives(u, v);
  Vec3 n{sp.du[1] * sp.dv[2] - sp.du[2] * sp.dv[1], sp.du[2] * sp.dv[0] - sp.du[0] * sp.dv[2],
         sp.du[0] * sp.dv[1] - sp.du[1] * sp.dv[0]};
  const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (!(len > 0.0) || !std::isfinite(len)) return {0.0, 0.0, 0.0};
  return scale(n, 1.0 / len);
}

namespace {

// de Casteljau split of one homogeneous polygon of n+1 points at t, in place into left/right.
void splitPolygon(int n, double t, H4* poly, H4* left, H4* right) {
  const double s = 1.0 - t;
  left[0] = poly[0];
  right[n] = poly[n];
  for (int k = 1; k <= n; ++k) {
    for (int i = 0; i <= n - k; ++i)
      for (int c = 0; c < 4; ++c) poly[i][c] = s * poly[i][c] + t * poly[i + 1][c];
    left[k] = poly[0];
    right[n - k] = poly[n - k];
  }
}

}  // namespace

// Error bounds for one split, kept on the homogeneous net (X = w·P, w) so that they add up
// from split to split instead of compounding through the projection.
// Each de Casteljau level forms s*a + t*b (s = 1-t rounded: the split is then exact at the
// represented s,t, whose sum differs from 1 by <= u). Per level the new rounding is <= 3u |max
// coefficient| (two products, one sum) plus the (s+t-1) defect u|max|; n levels give <= 4 n u M
// on the homogeneous coefficients, on top of the inherited error (propagated with factor
// s+t <= 1+u). Forming X = w·P from the stored projected points adds u |X|, storing P = X/w
// another u |P|. The projected points then carry |X/w − X̃/w̃| <= (e_X + |P|_max e_w) /
// (w_min − e_w) + 2u |P|_max. A factor 1.01 absorbs the second-order terms of this first-order
// analysis.
struct SplitErrors {
  double homogeneous, weight, projected;
};
static SplitErrors splitErrorBound(int n, double inheritedH, double inheritedW, bool rational, double maxAbsPoint,
                                   double wMax, double wMin) {
  const double Mh = std::max(maxAbsPoint * wMax, wMax);
  const double eX = 1.01 * (inheritedH + (4.0 * n + 3.0) * kEps * Mh);
  if (!rational) return {eX, 0.0, eX};
  const double eW = 1.01 * (inheritedW + (4.0 * n + 2.0) * kEps * wMax);
  const double denom = wMin - eW;
  if (!(denom > 0)) return {eX, eW, std::numeric_limits<double>::infinity()};
  return {eX, eW, 1.01 * ((eX + maxAbsPoint * eW) / denom + 2.0 * kEps * maxAbsPoint)};
}

std::pair<BezierPatch, BezierPatch> BezierPatch::split(double t, bool alongU) const {
  BezierPatch L, R;
  L.p_ = R.p_ = p_;
  L.q_ = R.q_ = q_;
  const std::size_t n = pts_.size();
  L.pts_.resize(n);
  R.pts_.resize(n);
  const bool rational = isRational();
  if (rational) {
    L.w_.resize(n);
    R.w_.resize(n);
  }
  double wMin = 1.0, wMax = 1.0;
  if (rational) {
    wMin = *std::min_element(w_.begin(), w_.end());
    wMax = *std::max_element(w_.begin(), w_.end());
  }
  // Split every polygon running along the chosen direction: columns (fixed j) for u, rows for v.
  const int degree = alongU ? p_ : q_;
  const int lines = alongU ? q_ + 1 : p_ + 1;
  auto index = [&](int line, int k) {
    return static_cast<std::size_t>(alongU ? k * (q_ + 1) + line : line * (q_ + 1) + k);
  };
  H4 poly[kMaxDegree + 1], left[kMaxDegree + 1], right[kMaxDegree + 1];
  for (int line = 0; line < lines; ++line) {
    for (int k = 0; k <= degree; ++k) {
      const std::size_t idx = index(line, k);
      const Vec3& P = pts_[idx];
      const double w = rational ? w_[idx] : 1.0;
      poly[k] = {w * P[0], w * P[1], w * P[2], w};
    }
    splitPolygon(degree, t, poly, left, right);
    for (int k = 0; k <= degree; ++k) {
      const std::size_t idx = index(line, k);
      L.pts_[idx] = {left[k][0] / left[k][3], left[k][1] / left[k][3], left[k][2] / left[k][3]};
      R.pts_[idx] = {right[k][0] / right[k][3], right[k][1] / right[k][3], right[k][2] / right[k][3]};
      if (rational) {
        L.w_[idx] = left[k][3];
        R.w_[idx] = right[k][3];
      }
    }
  }
  const SplitErrors e = splitErrorBound(degree, errH_, errW_, rational, maxAbsCoordinate(), wMax, wMin);
  L.errH_ = R.errH_ = e.homogeneous;
  L.errW_ = R.errW_ = e.weight;
  L.err_ = R.err_ = e.projected;
  L.buildHomogeneous();
  R.buildHomogeneous();
  return {std::move(L), std::move(R)};
}

std::pair<BezierPatch, BezierPatch> BezierPatch::splitU(double t) const { return split(t, true); }
std::pair<BezierPatch, BezierPatch> BezierPatch::splitV(double t) const { return split(t, false); }

BezierPatch BezierPatch::subPatch(const ParamBox& box) const {
  // Restrict u to [u0,u1]: split at u1 (keep the left part, exactly over [0,u1]), then split
  // that at t ≈ u0/u1 (keep the right part, over [t·u1, u1]). t is rounded *down* (t·u1 ≤ u0
  // exactly, checked with an FMA residual), so the piece covers at least the box: sub-boxes
  // computed this way never leave a gap between neighbours, which every enclosure relies on.
  BezierPatch cur = *this;
  auto restrict = [](BezierPatch patch, double a, double b, bool alongU) {
    if (b < 1.0) patch = alongU ? patch.splitU(b).first : patch.splitV(b).first;
    if (a > 0.0) {
      double t = a / b;
      while (t > 0 && std::fma(t, b, -a) > 0) t = std::nextafter(t, 0.0);
      patch = alongU ? patch.splitU(t).second : patch.splitV(t).second;
    }
    return patch;
  };
  cur = restrict(std::move(cur), box.u0, box.u1, true);
  cur = restrict(std::move(cur), box.v0, box.v1, false);
  return cur;
}

}  // namespace zonotrace
