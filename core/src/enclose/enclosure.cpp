// ia box, zonotope fit and the disjointness tests. Proofs in enclosure.hpp.
#include "zonotrace/enclose/enclosure.hpp"

#include <algorithm>
#include <cmath>

#include "enclose/rounding.hpp"

namespace zonotrace {

using detail::kTiny;
using detail::kUnitRoundoff;
using detail::roundDown;
using detail::roundUp;

double AxisBox::diameter() const {
  double s = 0;
  for (int c = 0; c < 3; ++c) {
    const double d = hi[static_cast<std::size_t>(c)] - lo[static_cast<std::size_t>(c)];
    s += d * d;
  }
  return std::sqrt(s);
}

AxisBox Zonotope3::box() const {
  AxisBox b;
  for (std::size_t c = 0; c < 3; ++c) {
    double s = radius[c];
    for (int k = 0; k < count; ++k) s += std::fabs(gen[static_cast<std::size_t>(k)][c]);
    s = roundUp(s * (1.0 + 2.0 * (count + 2) * kUnitRoundoff));
    b.lo[c] = roundDown(center[c] - s);
    b.hi[c] = roundUp(center[c] + s);
  }
  return b;
}

AxisBox controlPointBox(const BezierPatch& piece) {
  AxisBox b;
  const auto& pts = piece.points();
  b.lo = pts[0];
  b.hi = pts[0];
  for (const Vec3& P : pts)
    for (std::size_t c = 0; c < 3; ++c) {
      b.lo[c] = std::min(b.lo[c], P[c]);
      b.hi[c] = std::max(b.hi[c], P[c]);
    }
  const double e = piece.subdivisionErrorBound();
  for (std::size_t c = 0; c < 3; ++c) {
    b.lo[c] = roundDown(b.lo[c] - e);
    b.hi[c] = roundUp(b.hi[c] + e);
  }
  return b;
}

namespace {

// Discrete orthogonal polynomials of degree 0..2 on the grid a_i = 2i/n - 1, i = 0..n.
struct GridBasis {
  int order = 0;                          // highest degree present (<= min(n, 2))
  double phi[3][kMaxDegree + 1] = {};     // phi[k][i]
  double norm2[3] = {};                   // Σ_i phi[k][i]^2
};

void makeBasis(int n, int maxOrder, GridBasis& g) {
  g.order = std::min(n, maxOrder);
  double mean2 = 0;
  for (int i = 0; i <= n; ++i) {
    const double a = 2.0 * i / n - 1.0;
    g.phi[0][i] = 1.0;
    g.phi[1][i] = a;
    mean2 += a * a;
  }
  mean2 /= (n + 1);
  for (int i = 0; i <= n; ++i) g.phi[2][i] = g.phi[1][i] * g.phi[1][i] - mean2;
  for (int k = 0; k < 3; ++k) {
    double s = 0;
    for (int i = 0; i <= n; ++i) s += g.phi[k][i] * g.phi[k][i];
    g.norm2[k] = s;
  }
}

}  // namespace

Zonotope3 fitZonotope(const BezierPatch& piece, const ZonotopeFitOptions& options) {
  const int p = piece.degreeU(), q = piece.degreeV();
  const int maxOrder = std::clamp(options.maxOrder, 1, 2);
  GridBasis bu, bv;
  makeBasis(p, maxOrder, bu);
  makeBasis(q, maxOrder, bv);

  // Terms (k,l), (0,0) is the centre, in order of total degree, u before v: the first two
  // generators are the u and v terms (the tangent parallelogram), which zonotopesDisjoint and
  // normalThickness rely on.
  struct Term { int k, l; };
  Term terms[kMaxZonotopeGenerators];
  int T = 0;
  for (int total = 1; total <= bu.order + bv.order; ++total)
    for (int l = 0; l <= bv.order; ++l) {
      const int k = total - l;
      if (k < 0 || k > bu.order) continue;
      if (k + l > options.maxTotalDegree) continue;
      if (maxOrder == 1 && k == 1 && l == 1 && !options.bilinearOnlyAtOrder1) continue;
      if (T < kMaxZonotopeGenerators) terms[T++] = {k, l};
    }

  // Least squares by orthogonality: d_kl = Σ_ij Q_ij phi_k(a_i) psi_l(b_j) / (N_k M_l).
  Vec3 rowSum[3][kMaxDegree + 1] = {};  // rowSum[k][j] = Σ_i phi_k(a_i) Q_ij
  for (int i = 0; i <= p; ++i)
    for (int j = 0; j <= q; ++j) {
      const Vec3& Q = piece.point(i, j);
      for (int k = 0; k <= bu.order; ++k)
        for (std::size_t c = 0; c < 3; ++c) rowSum[k][j][c] += bu.phi[k][i] * Q[c];
    }
  auto coefficient = [&](int k, int l) {
    Vec3 d{};
    for (int j = 0; j <= q; ++j)
      for (std::size_t c = 0; c < 3; ++c) d[c] += bv.phi[l][j] * rowSum[k][j][c];
    const double s = 1.0 / (bu.norm2[k] * bv.norm2[l]);
    for (std::size_t c = 0; c < 3; ++c) d[c] *= s;
    return d;
  };
  const Vec3 c0 = coefficient(0, 0);
  Vec3 d[kMaxZonotopeGenerators];
  double lo[kMaxZonotopeGenerators], hi[kMaxZonotopeGenerators];
  for (int t = 0; t < T; ++t) {
    d[t] = coefficient(terms[t].k, terms[t].l);
    lo[t] = hi[t] = bu.phi[terms[t].k][0] * bv.phi[terms[t].l][0];
  }
  // Residuals r_ij = Q_ij - (c0 + Σ d_t F_t(i,j)), F_t the double products (same expression
  // as in the range computation), and the ranges of F_t over the grid.
  Vec3 rmax{}, qmax{};
  for (int i = 0; i <= p; ++i)
    for (int j = 0; j <= q; ++j) {
      const Vec3& Q = piece.point(i, j);
      Vec3 fit = c0;
      for (int t = 0; t < T; ++t) {
        const double F = bu.phi[terms[t].k][i] * bv.phi[terms[t].l][j];
        lo[t] = std::min(lo[t], F);
        hi[t] = std::max(hi[t], F);
        for (std::size_t c = 0; c < 3; ++c) fit[c] += d[t][c] * F;
      }
      for (std::size_t c = 0; c < 3; ++c) {
        rmax[c] = std::max(rmax[c], std::fabs(Q[c] - fit[c]));
        qmax[c] = std::max(qmax[c], std::fabs(Q[c]));
      }
    }
  Zonotope3 z;
  Vec3 S = qmax;  // S_c = max|Q_c| + |c0_c| + Σ |d_t,c| max|F_t|
  z.center = c0;
  for (std::size_t c = 0; c < 3; ++c) S[c] += std::fabs(c0[c]);
  double gnorm[kMaxZonotopeGenerators];
  double gmax = 0;
  for (int t = 0; t < T; ++t) {
    const double m = 0.5 * (lo[t] + hi[t]);
    const double h = std::max(hi[t] - m, m - lo[t]) * (1.0 + 4.0 * kUnitRoundoff);
    const double fabsMax = std::max(std::fabs(lo[t]), std::fabs(hi[t]));
    gnorm[t] = 0;
    for (std::size_t c = 0; c < 3; ++c) {
      S[c] += std::fabs(d[t][c]) * fabsMax;
      z.center[c] += d[t][c] * m;
      z.gen[static_cast<std::size_t>(t)][c] = d[t][c] * h;
      gnorm[t] += std::fabs(z.gen[static_cast<std::size_t>(t)][c]);
    }
    gmax = std::max(gmax, gnorm[t]);
  }
  const double err = piece.subdivisionErrorBound();
  const double rel = (4.0 * T + 16.0) * kUnitRoundoff;
  for (std::size_t c = 0; c < 3; ++c) z.radius[c] = rmax[c] + err + rel * S[c];
  // Fold small generators into the axis radius (g ε ⊂ [-|g|, |g|] per coordinate).
  int kept = 0;
  for (int t = 0; t < T; ++t) {
    const std::size_t ts = static_cast<std::size_t>(t);
    if (gnorm[t] == 0.0) continue;
    if (gnorm[t] < options.foldRatio * gmax) {
      for (std::size_t c = 0; c < 3; ++c) z.radius[c] += std::fabs(z.gen[ts][c]);
      continue;
    }
    z.gen[static_cast<std::size_t>(kept++)] = z.gen[ts];
  }
  z.count = kept;
  for (std::size_t c = 0; c < 3; ++c) z.radius[c] = roundUp(z.radius[c] * (1.0 + 8.0 * kUnitRoundoff));
  return z;
}

Zonotope3 boxAsZonotope(const AxisBox& box) {
  Zonotope3 z;
  for (std::size_t c = 0; c < 3; ++c) {
    z.center[c] = 0.5 * box.lo[c] + 0.5 * box.hi[c];
    z.radius[c] = roundUp(std::max(box.hi[c] - z.center[c], z.center[c] - box.lo[c]));
  }
  return z;
}

Enclosure enclose(const BezierPatch& piece, BounderKind kind, const ZonotopeFitOptions& options) {
  Enclosure e;
  e.kind = kind;
  switch (kind) {
    case BounderKind::IA:
      e.box = controlPointBox(piece);
      break;
    case BounderKind::AABox:
      e.box = aaBox(piece);
      break;
    case BounderKind::Zonotope: {
      e.zono = fitZonotope(piece, options);
      const AxisBox zb = e.zono.box();
      e.box = controlPointBox(piece);
      for (std::size_t c = 0; c < 3; ++c) {
        e.box.lo[c] = std::max(e.box.lo[c], zb.lo[c]);
        e.box.hi[c] = std::min(e.box.hi[c], zb.hi[c]);
      }
      break;
    }
  }
  return e;
}

bool boxesDisjoint(const AxisBox& a, const AxisBox& b) {
  for (std::size_t c = 0; c < 3; ++c)
    if (a.lo[c] > b.hi[c] || b.lo[c] > a.hi[c]) return true;
  return false;
}

namespace {

constexpr int kMaxDiffGenerators = 2 * kMaxZonotopeGenerators + 3;

inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline double absDot(const Vec3& a, const Vec3& b) {
  return std::fabs(a[0]) * b[0] + std::fabs(a[1]) * b[1] + std::fabs(a[2]) * b[2];
}

// The difference zonotope c_A - c_B + [G_A, G_B, diag(rA + rB)] (signs of generators do not
// matter for the support function), with the rounding-scale vector M.
struct Difference {
  Vec3 d{};
  Vec3 g[kMaxDiffGenerators];
  int K = 0;
  Vec3 M{};
  double marginFactor = 0;
};

inline void makeDifference(const Zonotope3& a, const Zonotope3& b, Difference& D) {
  for (std::size_t c = 0; c < 3; ++c) {
    D.d[c] = a.center[c] - b.center[c];
    D.M[c] = std::fabs(a.center[c]) + std::fabs(b.center[c]) + a.radius[c] + b.radius[c];
  }
  int K = 0;
  for (int k = 0; k < a.count; ++k) D.g[K++] = a.gen[static_cast<std::size_t>(k)];
  for (int k = 0; k < b.count; ++k) D.g[K++] = b.gen[static_cast<std::size_t>(k)];
  for (int k = 0; k < K; ++k)
    for (std::size_t c = 0; c < 3; ++c) D.M[c] += std::fabs(D.g[k][c]);
  for (std::size_t c = 0; c < 3; ++c) {
    Vec3 e{};
    e[c] = a.radius[c] + b.radius[c];
    D.g[K++] = e;
  }
  D.K = K;
  D.marginFactor = (2.0 * K + 16.0) * kUnitRoundoff;
}

// True if n separates: |n·d| > Σ|n·g_k| + margin.
inline bool separates(const Difference& D, const Vec3& n) {
  const double lhs = std::fabs(dot(n, D.d)) - D.marginFactor * absDot(n, D.M);
  if (!(lhs > 0)) return false;
  double rhs = 0;
  for (int k = 0; k < D.K; ++k) {
    rhs += std::fabs(dot(n, D.g[k]));
    if (rhs >= lhs) return false;
  }
  return true;
}

}  // namespace

namespace {

// A point of Z_A ∩ Z_B, if the minimum-norm solution x of Σ_k x_k g_k = c_A − c_B over all the
// difference's generators (axis ones included) has every |x_k| < 1: then
//   p = c_A − Σ_{k in A} x_k g_k − Σ_c x_c rA_c e_c = c_B + Σ_{k in B} x_k g_k + Σ_c x_c rB_c e_c
// lies in both. Only used to skip separating-axis tests that cannot succeed (no bound depends on
// it: a wrong skip would only keep a pair), so plain double arithmetic is enough.
bool commonPoint(const Zonotope3& a, const Difference& D, Vec3& p) {
  double m[3][3] = {};
  for (int k = 0; k < D.K; ++k)
    for (std::size_t i = 0; i < 3; ++i)
      for (std::size_t j = 0; j < 3; ++j) m[i][j] += D.g[k][i] * D.g[k][j];
  const double c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1], c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2],
               c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
  const double det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
  if (!(std::fabs(det) > 0) || !std::isfinite(det)) return false;
  // y = M⁻¹ d (M symmetric: the cofactor matrix is symmetric too).
  const double inv[3][3] = {{c00, c01, c02},
                            {c01, m[0][0] * m[2][2] - m[0][2] * m[2][0], m[0][1] * m[2][0] - m[0][0] * m[2][1]},
                            {c02, m[0][1] * m[2][0] - m[0][0] * m[2][1], m[0][0] * m[1][1] - m[0][1] * m[1][0]}};
  Vec3 y{};
  for (std::size_t i = 0; i < 3; ++i) y[i] = (inv[i][0] * D.d[0] + inv[i][1] * D.d[1] + inv[i][2] * D.d[2]) / det;
  constexpr double kInside = 1 - 1e-6;  // comfortably inside, so rounding cannot matter
  p = a.center;
  Vec3 r = D.d, scale{};  // residual d − Σ x_k g_k: an ill-conditioned solve is not trusted
  for (int k = 0; k < D.K; ++k) {
    const double x = dot(D.g[k], y);
    if (!(std::fabs(x) < kInside)) return false;
    for (std::size_t c = 0; c < 3; ++c) {
      r[c] -= x * D.g[k][c];
      scale[c] += std::fabs(x * D.g[k][c]);
    }
    if (k < a.count) {
      for (std::size_t c = 0; c < 3; ++c) p[c] -= x * D.g[k][c];
    } else if (k >= D.K - 3) {
      const auto c = static_cast<std::size_t>(k - (D.K - 3));
      p[c] -= x * a.radius[c];
    }
  }
  for (std::size_t c = 0; c < 3; ++c)
    if (!(std::fabs(r[c]) <= 1e-12 * (std::fabs(D.d[c]) + scale[c]))) return false;
  return true;
}

bool insideBox(const Vec3& p, const AxisBox& b) {
  for (std::size_t c = 0; c < 3; ++c)
    if (!(p[c] >= b.lo[c] && p[c] <= b.hi[c])) return false;
  return true;
}

enum class Separation { Disjoint, Overlapping, Unknown };

// Zonotope against zonotope: the cheap axes (coordinates, the two tangent-plane normals), then a
// common point (`common`, when one is found: Overlapping), then all pairs of generators.
Separation separation(const Zonotope3& a, const Zonotope3& b, Vec3* common) {
  Difference D;
  makeDifference(a, b, D);
  // 1. coordinate axes (the boxes)
  for (std::size_t c = 0; c < 3; ++c) {
    Vec3 n{};
    n[c] = 1.0;
    if (separates(D, n)) return Separation::Disjoint;
  }
  // 2. the tangent-plane normals of the two pieces (first two generators = u and v terms)
  const int na = a.count, nb = b.count;
  if (na >= 2 && separates(D, cross(D.g[0], D.g[1]))) return Separation::Disjoint;
  if (nb >= 2 && separates(D, cross(D.g[na], D.g[na + 1]))) return Separation::Disjoint;
  // 3. a common point: no axis separates
  if (common != nullptr && commonPoint(a, D, *common)) return Separation::Overlapping;
  // 4. all pairs of generators (facet normals of the difference zonotope)
  for (int i = 0; i < D.K; ++i)
    for (int j = i + 1; j < D.K; ++j) {
      if ((i == 0 && j == 1 && na >= 2) || (i == na && j == na + 1 && nb >= 2)) continue;
      if (separates(D, cross(D.g[i], D.g[j]))) return Separation::Disjoint;
    }
  return Separation::Unknown;
}

}  // namespace

bool zonotopesDisjoint(const Zonotope3& a, const Zonotope3& b) {
  Vec3 p;
  return separation(a, b, &p) == Separation::Disjoint;
}

double normalThickness(const Enclosure& e, double fallback) {
  if (e.kind != BounderKind::Zonotope || e.zono.count < 2) return fallback;
  const Zonotope3& z = e.zono;
  const Vec3 n = cross(z.gen[0], z.gen[1]);
  const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (!(len > 0)) return fallback;
  double t = 0;
  for (int k = 2; k < z.count; ++k) {
    const Vec3& g = z.gen[static_cast<std::size_t>(k)];
    t += std::fabs(n[0] * g[0] + n[1] * g[1] + n[2] * g[2]);
  }
  for (std::size_t c = 0; c < 3; ++c) t += std::fabs(n[c]) * z.radius[c];
  return t / len;
}

bool provablyDisjoint(const Enclosure& a, const Enclosure& b) {
  if (boxesDisjoint(a.box, b.box)) return true;
  if (a.kind != BounderKind::Zonotope || b.kind != BounderKind::Zonotope) return false;
  Vec3 p;
  const Separation zz = separation(a.zono, b.zono, &p);
  if (zz == Separation::Disjoint) return true;
  // A common point of both zonotopes and both boxes: no test below can succeed.
  if (zz == Separation::Overlapping && insideBox(p, a.box) && insideBox(p, b.box)) return false;
  // box ∩ zonotope: the piece lies in both, so either against the other's is also a proof.
  if (zonotopesDisjoint(boxAsZonotope(a.box), b.zono)) return true;
  if (zonotopesDisjoint(a.zono, boxAsZonotope(b.box))) return true;
  return false;
}

}  // namespace zonotrace
