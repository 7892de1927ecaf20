// Curves as certified splines (the contract and the derivation: trace/curve_spline.hpp).
#include "zonotrace/trace/curve_spline.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "certify/interval_net.hpp"
#include "zonotrace/arith/interval.hpp"
#include "zonotrace/trace/march.hpp"
#include "zonotrace/trace/newton.hpp"
#include "zonotrace/trace/pair_eval.hpp"

namespace zonotrace::trace {
namespace {

using I = Interval;
template <std::size_t D>
using IV = std::array<I, D>;
// A polynomial of degree N on x ∈ [0,1] in Bernstein form, D interval components per coefficient.
template <std::size_t N, std::size_t D>
using Bez = std::array<IV<D>, N + 1>;

// ---- Bernstein polynomials in interval arithmetic --------------------------------------------
// The blossom β(x_1..x_N) (de Casteljau with a different parameter per level): β(x,..,x) is the
// value at x, and the coefficients of the polynomial restricted to [l, r] are
// β(l,..,l, r,..,r) (k times r for coefficient k). For dyadic l, r, x in [0,1] (all we use) x and
// 1 − x are exact doubles, so every step is an outward-rounded convex combination.
template <std::size_t N, std::size_t D>
IV<D> blossom(Bez<N, D> b, const std::array<double, N>& x) {
  for (std::size_t lvl = 0; lvl < N; ++lvl) {
    const I t(x[lvl]), s = I(1.0) - I(x[lvl]);
    for (std::size_t k = 0; k + lvl < N; ++k)
      for (std::size_t d = 0; d < D; ++d) b[k][d] = s * b[k][d] + t * b[k + 1][d];
  }
  return b[0];
}

template <std::size_t N, std::size_t D>
IV<D> valueAt(const Bez<N, D>& b, double x) {
  std::array<double, N> xs;
  xs.fill(x);
  return blossom<N, D>(b, xs);
}

// Encloses the polynomial's range over [l, r]: hull of the restricted Bernstein coefficients
// (the convex hull property of the Bernstein basis).
template <std::size_t N, std::size_t D>
IV<D> rangeOver(const Bez<N, D>& b, double l, double r) {
  IV<D> out;
  for (std::size_t k = 0; k <= N; ++k) {
    std::array<double, N> xs;
    for (std::size_t m = 0; m < N; ++m) xs[m] = m < k ? r : l;
    const IV<D> c = blossom<N, D>(b, xs);
    for (std::size_t d = 0; d < D; ++d) out[d] = k == 0 ? c[d] : hull(out[d], c[d]);
  }
  return out;
}

// The derivative d/dx: N (b_{k+1} − b_k), degree N − 1.
template <std::size_t N, std::size_t D>
Bez<N - 1, D> derivative(const Bez<N, D>& b) {
  Bez<N - 1, D> d;
  for (std::size_t k = 0; k < N; ++k)
    for (std::size_t c = 0; c < D; ++c) d[k][c] = I(static_cast<double>(N)) * (b[k + 1][c] - b[k][c]);
  return d;
}

// The Hermite data of one segment as Bernstein cubics in x = (τ − τ0)/h: b0 = f0,
// b1 = f0 + h f0'/3, b2 = f1 − h f1'/3, b3 = f1 (exactly the Hermite form of
// intersection_result.hpp), enclosed in intervals, with `origin` subtracted.
template <std::size_t D>
Bez<3, D> hermiteBez(const std::array<double, D>& f0, const std::array<double, D>& d0, const std::array<double, D>& f1,
                     const std::array<double, D>& d1, const I& h, const std::array<double, D>& origin) {
  Bez<3, D> b;
  const I third = h / I(3.0);
  for (std::size_t c = 0; c < D; ++c) {
    const I p0 = I(f0[c]) - I(origin[c]), p1 = I(f1[c]) - I(origin[c]);
    b[0][c] = p0;
    b[1][c] = p0 + third * I(d0[c]);
    b[2][c] = p1 - third * I(d1[c]);
    b[3][c] = p1;
  }
  return b;
}

// Upper bound of the Euclidean norm of an interval vector.
template <std::size_t D>
double normUp(const IV<D>& v) {
  I s(0.0);
  for (const I& x : v) s += sqr(x);
  return sqrt(s).hi();
}
template <std::size_t D>
double normDown(const IV<D>& v) {
  I s(0.0);
  for (const I& x : v) s += sqr(I(x.mig()));
  return sqrt(s).lo();
}

bool insideUnit(const I& x) { return x.lo() >= 0.0 && x.hi() <= 1.0; }

// One segment's polynomials (3D relative to the origin, and one parameter plane).
struct SegmentPolys {
  Bez<3, 3> C;
  Bez<2, 3> dC;
  Bez<1, 3> ddC;
  Bez<3, 2> a;
  Bez<2, 2> da;
  Bez<1, 2> dda;
};

struct SurfaceOutcome {
  bool proven = false;
  double bound = 0;
  int used = 0;
  std::string why;
};

// Restricts a polynomial in Bernstein form on [0,1] (n+1 coefficients c[0], c[stride], ...) to
// [t0, t1] ⊆ [0,1], in place: de Casteljau at t1 keeping the left part, then at t0/t1 of it
// keeping the right part, every step an outward-rounded convex combination (the weights as
// intervals: t0/t1 is not a double in general).
void restrict1(IV<4>* c, int n, std::size_t stride, double t0, double t1) {
  if (n == 0 || (t0 == 0.0 && t1 == 1.0)) return;
  const auto at = [&](int i) -> IV<4>& { return c[static_cast<std::size_t>(i) * stride]; };
  const I a(t1), b = I(1.0) - I(t1);
  for (int k = 1; k <= n; ++k)
    for (int i = n; i >= k; --i)
      for (std::size_t d = 0; d < 4; ++d) at(i)[d] = b * at(i - 1)[d] + a * at(i)[d];
  if (t0 == 0.0) return;
  const I s = t1 > 0 ? I(t0) / I(t1) : I(0.0), s1 = I(1.0) - s;
  for (int k = 1; k <= n; ++k)
    for (int i = 0; i <= n - k; ++i)
      for (std::size_t d = 0; d < 4; ++d) at(i)[d] = s1 * at(i)[d] + s * at(i + 1)[d];
}

// Bounds of the third partials of the homogeneous patch H = (w·(S − o), w), per coordinate:
// M[c] ≥ max |H_uuu|, |H_uuv|, |H_uvv|, |H_vvv| over a box ⊆ [0,1]².
struct ThirdBounds {
  std::array<std::array<double, 4>, 4> M{};
};

// Each third partial is a polynomial whose Bernstein coefficients on [0,1]² are the net's scaled
// differences, e.g. H_uuv = p(p−1)q Σ Δ²_uΔ_v H_ij B_i^{p−2}(u) B_j^{q−1}(v), so the largest
// |coefficient| bounds it (the basis is nonnegative and sums to 1); restricted to a box (de
// Casteljau per row and column) the coefficients bound it there, usually much more tightly.
// The differences of the untranslated (wP, w) are kept per patch; a translation by −o only
// changes them linearly (Δ(w(P − o)) = Δ(wP) − o Δw), after the restriction.
class ThirdNets {
 public:
  explicit ThirdNets(const BezierPatch& P) : p_(P.degreeU()), q_(P.degreeV()) {
    std::vector<IV<4>> H(static_cast<std::size_t>((p_ + 1) * (q_ + 1)));
    for (int i = 0; i <= p_; ++i)
      for (int j = 0; j <= q_; ++j) {
        const I w(P.weight(i, j));
        const Vec3& X = P.point(i, j);
        H[at(i, j)] = {w * I(X[0]), w * I(X[1]), w * I(X[2]), w};
      }
    const int orders[4][2] = {{3, 0}, {2, 1}, {1, 2}, {0, 3}};  // uuu, uuv, uvv, vvv
    for (std::size_t kind = 0; kind < 4; ++kind) {
      Kind& k = kinds_[kind];
      const int du = orders[kind][0], dv = orders[kind][1];
      if (du > p_ || dv > q_) continue;  // the partial vanishes
      k.D = H;
      k.nu = p_ + 1;
      k.nv = q_ + 1;
      for (int s = 0; s < du; ++s, --k.nu)
        for (int i = 0; i + 1 < k.nu; ++i)
          for (int j = 0; j < k.nv; ++j)
            for (std::size_t c = 0; c < 4; ++c) k.D[at(i, j)][c] = k.D[at(i + 1, j)][c] - k.D[at(i, j)][c];
      for (int s = 0; s < dv; ++s, --k.nv)
        for (int i = 0; i < k.nu; ++i)
          for (int j = 0; j + 1 < k.nv; ++j)
            for (std::size_t c = 0; c < 4; ++c) k.D[at(i, j)][c] = k.D[at(i, j + 1)][c] - k.D[at(i, j)][c];
      k.f = 1;  // p(p−1)..(p−du+1) · q(q−1)..(q−dv+1): exact small integers
      for (int s = 0; s < du; ++s) k.f *= p_ - s;
      for (int s = 0; s < dv; ++s) k.f *= q_ - s;
    }
  }

  /// Over [0,1]² (box = nullptr) or over a box {u0, u1, v0, v1} ⊆ [0,1]²: then the largest
  /// over the cells of a 2^kLevel grid that it meets (each cell's restricted nets are computed
  /// once and reused by every segment there; the whole patch's where it meets many cells).
  ThirdBounds bounds(const Vec3& o, const std::array<double, 4>* box) const {
    if (!box) return combine(kinds_, o, ThirdBounds{});
    constexpr int n = 1 << kLevel;
    const auto cell = [](double x) { return std::clamp(static_cast<int>(std::floor(x * n)), 0, n - 1); };
    const int i0 = cell((*box)[0]), i1 = cell((*box)[1]), j0 = cell((*box)[2]), j1 = cell((*box)[3]);
    if ((i1 - i0 + 1) * (j1 - j0 + 1) > 16) return combine(kinds_, o, ThirdBounds{});
    ThirdBounds out;
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j) {
        auto& c = cells_[static_cast<std::size_t>(i * n + j)];
        if (!c) {
          c = std::make_unique<std::array<Kind, 4>>(kinds_);
          const double u0 = static_cast<double>(i) / n, u1 = static_cast<double>(i + 1) / n;  // exact
          const double v0 = static_cast<double>(j) / n, v1 = static_cast<double>(j + 1) / n;
          for (Kind& k : *c) {
            if (k.D.empty()) continue;
            for (int jj = 0; jj < k.nv; ++jj) restrict1(&k.D[at(0, jj)], k.nu - 1, static_cast<std::size_t>(q_ + 1), u0, u1);
            for (int ii = 0; ii < k.nu; ++ii) restrict1(&k.D[at(ii, 0)], k.nv - 1, 1, v0, v1);
          }
        }
        out = combine(*c, o, out);
      }
    return out;
  }

 private:
  struct Kind {
    std::vector<IV<4>> D;  // the difference net (nu × nv used, row stride q + 1)
    int nu = 0, nv = 0;
    double f = 0;
  };
  static constexpr int kLevel = 4;
  std::size_t at(int i, int j) const { return static_cast<std::size_t>(i * (q_ + 1) + j); }
  // The bounds of the nets translated by −o, maxed into `acc`.
  ThirdBounds combine(const std::array<Kind, 4>& kinds, const Vec3& o, ThirdBounds acc) const {
    for (std::size_t kind = 0; kind < 4; ++kind) {
      const Kind& k = kinds[kind];
      if (k.D.empty()) continue;
      std::array<double, 4> m{};
      for (int i = 0; i < k.nu; ++i)
        for (int j = 0; j < k.nv; ++j) {
          const IV<4>& d = k.D[at(i, j)];
          for (std::size_t c = 0; c < 3; ++c) m[c] = std::max(m[c], (d[c] - I(o[c]) * d[3]).mag());
          m[3] = std::max(m[3], d[3].mag());
        }
      for (std::size_t c = 0; c < 4; ++c) acc.M[c][kind] = std::max(acc.M[c][kind], (I(k.f) * I(m[c])).hi());
    }
    return acc;
  }
  int p_, q_;
  std::array<Kind, 4> kinds_{};
  mutable std::vector<std::unique_ptr<std::array<Kind, 4>>> cells_ =
      std::vector<std::unique_ptr<std::array<Kind, 4>>>(static_cast<std::size_t>(1 << (2 * kLevel)));
};

/// A patch with what its certificates reuse.
struct PatchCert {
  const BezierPatch& patch;
  ThirdNets third;
  explicit PatchCert(const BezierPatch& P) : patch(P), third(P) {}
};

// Polynomials in the local variable δ = x − x_c, power basis, interval coefficients, degree ≤ 9.
using Poly = std::array<I, 10>;

Poly polyMul(const Poly& a, const Poly& b, int da, int db) {
  Poly r{};
  for (int i = 0; i <= da; ++i)
    for (int j = 0; j <= db && i + j < 10; ++j)
      r[static_cast<std::size_t>(i + j)] += a[static_cast<std::size_t>(i)] * b[static_cast<std::size_t>(j)];
  return r;
}

// Upper bound of max |p(δ)| over |δ| ≤ r: Σ |p_k| r^k (r ≥ 0).
double polyMag(const Poly& p, double r) {
  I s(0.0), rk(1.0);
  const I R(r);
  for (const I& c : p) {
    s += I(c.mag()) * rk;
    rk *= R;
  }
  return s.hi();
}

// The certificate of curve_spline.hpp for one surface: |C(x) − S(a(x))| ≤ tol and a(x) ∈ [0,1]²
// for every x ∈ [0,1], by bisection of [0,1]; on a sub-interval T = x_c ± r:
//  * c = a(x_c) (enclosed), Δa(δ) = a(x_c + δ) − c = a' δ + a'' δ²/2 + a''' δ³/6 (exact: a is a
//    cubic), the homogeneous jets of H = (X̃, w) at c to second order (point Bernstein sums);
//  * Taylor with Lagrange remainder along the segment c → a(x), inside the box holding a(T),
//    which must lie in [0,1]² (convex, so the third-partial bounds M hold along it):
//      H_k(a(x)) = Q_k(δ) + R_k,  Q_k = H_k + ∇H_k·Δa + ½ ∇²H_k[Δa, Δa],
//      |R_k| ≤ ⅙ (M_uuu|Δu|³ + 3M_uuv|Δu|²|Δv| + 3M_uvv|Δu||Δv|² + M_vvv|Δv|³);
//  * G(δ) = C̃(δ)·Q_w(δ) − Q_X(δ) is a polynomial of degree 9 in δ whose coefficients enclose
//    the true Taylor coefficients of C̃·w(a) − X̃(a) at x_c (the curvature terms of C and of S∘a
//    cancel inside each coefficient, up to rounding), so
//      |g| ≤ [max_± |G_0 ± r G_1| + |Σ_{k≥2} G_k δ^k| + |C̃|·ρ_w + |ρ_X|] / (min Q_w − ρ_w)
//    (the linear part is convex in δ, the rest bounded termwise).
// The only overestimate is the remainder, ∝ M·(r|a'|)³: sub-intervals of about (tol/M)^⅓ / |a'|,
// one or a few per segment where the surfaces' third derivatives are moderate.
SurfaceOutcome certifySurface(const certify::IntervalNet& net, bool rational, const ThirdBounds& tb,
                              const SegmentPolys& P, double tol, int maxSub) {
  SurfaceOutcome out;
  constexpr double kMinWidth = 0x1p-30;  // a sub-interval this narrow that fails is a failure
  std::vector<std::array<double, 2>> stack{{0.0, 1.0}};
  const I half(0.5), sixth = I(1.0) / I(6.0), three(3.0), two(2.0);
  const IV<3> dddC = derivative<1, 3>(P.ddC)[0];
  const IV<2> ddda = derivative<1, 2>(P.dda)[0];
  while (!stack.empty()) {
    const auto [l, r] = stack.back();
    stack.pop_back();
    if (out.used >= maxSub) {
      out.why = "sub-interval limit reached";
      return out;
    }
    ++out.used;
    const double xc = 0.5 * (l + r), rad = 0.5 * (r - l);  // exact: dyadic
    const IV<2> ac = valueAt<3, 2>(P.a, xc);
    if (ac[0].lo() > 1 || ac[0].hi() < 0 || ac[1].lo() > 1 || ac[1].hi() < 0) {
      out.why = "parameter spline leaves [0,1]^2";
      return out;
    }
    const IV<2> box = rangeOver<3, 2>(P.a, l, r);
    bool ok = insideUnit(box[0]) && insideUnit(box[1]);
    double bound = 0;
    if (ok) {
      // Δa(δ) and C̃(δ) in the power basis of δ.
      const IV<2> d1 = valueAt<2, 2>(P.da, xc), d2 = valueAt<1, 2>(P.dda, xc);
      Poly du{}, dv{};
      du[1] = d1[0], du[2] = half * d2[0], du[3] = sixth * ddda[0];
      dv[1] = d1[1], dv[2] = half * d2[1], dv[3] = sixth * ddda[1];
      const IV<3> c0 = valueAt<3, 3>(P.C, xc), c1 = valueAt<2, 3>(P.dC, xc), c2 = valueAt<1, 3>(P.ddC, xc);
      std::array<Poly, 3> C{};
      for (std::size_t k = 0; k < 3; ++k) C[k] = {c0[k], c1[k], half * c2[k], sixth * dddC[k]};
      const Poly uu = polyMul(du, du, 3, 3), uv = polyMul(du, dv, 3, 3), vv = polyMul(dv, dv, 3, 3);
      const certify::HomogeneousJet2 j = net.evaluate2InUnit(ac[0], ac[1]);
      // Q_k = H_k + ∇H_k·Δa + ½∇²H_k[Δa,Δa]: Δa has degrees 1..3, its products 2..6. For a
      // polynomial patch w ≡ 1 exactly (Q_w = 1, its remainder 0).
      std::array<Poly, 4> Q{};
      const std::size_t comps = rational ? 4 : 3;
      for (std::size_t k = 0; k < comps; ++k) {
        Q[k][0] = j.h[k];
        for (std::size_t e = 1; e <= 3; ++e) Q[k][e] = j.hu[k] * du[e] + j.hv[k] * dv[e];
        for (std::size_t e = 2; e <= 6; ++e)
          Q[k][e] += half * (j.huu[k] * uu[e] + two * j.huv[k] * uv[e] + j.hvv[k] * vv[e]);
      }
      if (!rational) Q[3][0] = I(1.0);
      // The third-order remainders.
      const I au(polyMag(du, rad)), av(polyMag(dv, rad));
      std::array<double, 4> rho{};
      for (std::size_t k = 0; k < 4; ++k) {
        const auto& M = tb.M[k];
        rho[k] = (sixth * (I(M[0]) * pown(au, 3) + three * I(M[1]) * sqr(au) * av + three * I(M[2]) * au * sqr(av) +
                           I(M[3]) * pown(av, 3)))
                     .hi();
      }
      // The weight's lower bound over T: Q_w(0) − Σ_{k≥1} |Q_w,k| r^k − ρ_w.
      Poly qwTail = Q[3];
      qwTail[0] = I(0.0);
      const double wlo = (I(Q[3][0].lo()) - I(polyMag(qwTail, rad)) - I(rho[3])).lo();
      ok = wlo > 0;
      if (ok) {
        IV<3> g0, plus, minus, tail, cmag;
        const I R(rad);
        for (std::size_t k = 0; k < 3; ++k) {
          Poly G = rational ? polyMul(C[k], Q[3], 3, 6) : C[k];
          for (std::size_t e = 0; e < 7; ++e) G[e] -= Q[k][e];
          g0[k] = G[0];
          plus[k] = G[0] + R * G[1];
          minus[k] = G[0] - R * G[1];
          G[0] = G[1] = I(0.0);
          tail[k] = I(polyMag(G, rad));
          cmag[k] = I(polyMag(C[k], rad));
        }
        // Early failure: g at the centre provably above the tolerance.
        if ((I(normDown(g0)) / I(Q[3][0].hi())).lo() > tol) {
          out.why = "deviation above the tolerance";
          return out;
        }
        const I rhoX = sqrt(sqr(I(rho[0])) + sqr(I(rho[1])) + sqr(I(rho[2])));
        const I E = I(std::max(normUp(plus), normUp(minus))) + I(normUp(tail)) + I(normUp(cmag)) * I(rho[3]) + rhoX;
        bound = (E / I(wlo)).hi();
        ok = bound <= tol;
      }
    }
    if (ok) {
      out.bound = std::max(out.bound, bound);
      continue;
    }
    if (r - l <= kMinWidth) {
      out.why = "not proven on a sub-interval of width 2^-30";
      return out;
    }
    stack.push_back({xc, r});
    stack.push_back({l, xc});
  }
  out.proven = true;
  return out;
}

// ---- knots ---------------------------------------------------------------------------------
struct Knot {
  double tau = 0;
  Vec3 p{}, dp{};
  Point2 a{}, da{}, b{}, db{};
  long long vertex = -1;
};

SegmentCertificate certifyKnots(const PatchCert& A, const PatchCert& B, const Knot& k0, const Knot& k1, double tol,
                                int maxSub) {
  SegmentCertificate out;
  const I h = I(k1.tau) - I(k0.tau);
  const Vec3 o = k0.p;  // the nets and C translated by −o: tight enclosures near the segment
  SegmentPolys base;
  base.C = hermiteBez<3>(k0.p, k0.dp, k1.p, k1.dp, h, o);
  base.dC = derivative<3, 3>(base.C);
  base.ddC = derivative<2, 3>(base.dC);
  const auto withParams = [&](const Point2& f0, const Point2& d0, const Point2& f1, const Point2& d1) {
    SegmentPolys p = base;
    p.a = hermiteBez<2>(f0, d0, f1, d1, h, Point2{0, 0});
    p.da = derivative<3, 2>(p.a);
    p.dda = derivative<2, 2>(p.da);
    return p;
  };
  const certify::IntervalNet netA(A.patch, o), netB(B.patch, o);
  // The third-partial bounds over the segment's parameter box (clamped to [0,1]²: every
  // sub-interval's box lies in both), from the cached grid cells it meets.
  const auto run = [&](const PatchCert& P, const certify::IntervalNet& net, const SegmentPolys& sp) {
    const IV<2> box = rangeOver<3, 2>(sp.a, 0.0, 1.0);
    const auto lo = [](const I& x) { return std::clamp(x.lo(), 0.0, 1.0); };
    const auto hi = [](const I& x) { return std::clamp(x.hi(), 0.0, 1.0); };
    const std::array<double, 4> b{lo(box[0]), hi(box[0]), lo(box[1]), hi(box[1])};
    return certifySurface(net, P.patch.isRational(), P.third.bounds(o, &b), sp, tol, maxSub);
  };
  const SegmentPolys pa = withParams(k0.a, k0.da, k1.a, k1.da), pb = withParams(k0.b, k0.db, k1.b, k1.db);
  const SurfaceOutcome sa = run(A, netA, pa);
  out.subintervals = out.subintervalsA = sa.used;
  if (!sa.proven) {
    out.why = "A: " + sa.why;
    return out;
  }
  const SurfaceOutcome sb = run(B, netB, pb);
  out.subintervalsB = sb.used;
  out.subintervals += sb.used;
  if (!sb.proven) {
    out.why = "B: " + sb.why;
    return out;
  }
  out.proven = true;
  out.boundA = sa.bound;
  out.boundB = sb.bound;
  return out;
}

// Double-precision point on the Hermite segment (the sampled estimate of the greedy choice).
template <std::size_t D>
std::array<double, D> hermite(const std::array<double, D>& f0, const std::array<double, D>& d0,
                              const std::array<double, D>& f1, const std::array<double, D>& d1, double h, double x) {
  const double x2 = x * x, x3 = x2 * x;
  const double h00 = 2 * x3 - 3 * x2 + 1, h10 = x3 - 2 * x2 + x, h01 = -2 * x3 + 3 * x2, h11 = x3 - x2;
  std::array<double, D> r{};
  for (std::size_t c = 0; c < D; ++c) r[c] = h00 * f0[c] + h10 * h * d0[c] + h01 * f1[c] + h11 * h * d1[c];
  return r;
}

bool inUnit(const Point2& p) { return p[0] >= 0 && p[0] <= 1 && p[1] >= 0 && p[1] <= 1; }

// Derivative at τ[j] of the parabola through three (τ, f) points (j = 0, 1 or 2; distinct τ).
template <std::size_t D>
std::array<double, D> parabolaDerivative(const std::array<double, 3>& t, const std::array<std::array<double, D>, 3>& f,
                                         std::size_t j) {
  // Lagrange basis derivatives L_m'(t_j).
  std::array<double, 3> w{};
  for (std::size_t m = 0; m < 3; ++m) {
    const std::size_t a = (m + 1) % 3, b = (m + 2) % 3;
    const double den = (t[m] - t[a]) * (t[m] - t[b]);
    // L_m(t) = (t − t_a)(t − t_b)/den, L_m'(t) = (2t − t_a − t_b)/den
    w[m] = (2 * t[j] - t[a] - t[b]) / den;
  }
  std::array<double, D> r{};
  for (std::size_t c = 0; c < D; ++c) r[c] = w[0] * f[0][c] + w[1] * f[1][c] + w[2] * f[2][c];
  return r;
}

// A point of the curve with its parameters: a vertex or an inserted knot, before derivatives.
struct CurvePoint {
  double tau = 0;
  Vec3 p{};
  Point2 a{}, b{};
};

class SplineBuilder {
 public:
  SplineBuilder(const PatchCert& A, const PatchCert& B, const IntersectionCurve& c, double tol,
                const SplineOptions& o)
      : A_(A.patch), B_(B.patch), pa_(A), pb_(B), c_(c), tol_(tol), opt_(o) {
    const std::size_t n = c.points.size();
    for (std::size_t k = 0; k < n; ++k) seq_.push_back(k);
    if (c.closed && n >= 2) seq_.push_back(0);
    double t = 0;
    for (std::size_t k = 0; k < seq_.size(); ++k) {
      if (k > 0) t += norm(c.points[seq_[k]] - c.points[seq_[k - 1]]);
      CurvePoint cp;
      cp.tau = t;
      cp.p = c.points[seq_[k]];
      // Parameters off [0,1] by rounding are clamped (the certificate proves the spline inside).
      cp.a = {std::clamp(c.uvA[seq_[k]][0], 0.0, 1.0), std::clamp(c.uvA[seq_[k]][1], 0.0, 1.0)};
      cp.b = {std::clamp(c.stB[seq_[k]][0], 0.0, 1.0), std::clamp(c.stB[seq_[k]][1], 0.0, 1.0)};
      pts_.push_back(cp);
    }
    knot_.resize(pts_.size());
    approachCollapsedEdges();
    // Candidate knots: positions more than kSame from the previous candidate and from the end
    // (a vertex repeated up to rounding, e.g. a march's last step onto a domain edge, is the
    // same point for the spline: a knot there would have a segment of zero length).
    const std::size_t last = pts_.size() - 1;
    cand_.push_back(0);
    for (std::size_t k = 1; k < last; ++k)
      if (pts_[k].tau - pts_[cand_.back()].tau > same() && pts_[last].tau - pts_[k].tau > same()) cand_.push_back(k);
    if (last > 0) cand_.push_back(last);
  }

  // Builds into `out`; returns false with `why` set when the curve cannot be certified.
  bool build(CurveSpline& out, std::string& why) {
    const std::size_t last = pts_.size() - 1;
    if (pts_.size() == 1 || !(pts_[last].tau > same())) {  // a point: one knot, no segment
      Knot k = knotAt(0);
      k.dp = {0, 0, 0};
      k.da = k.db = {0, 0};
      // The constant "segment" k..k (h = 0) proves the point itself (its clamped parameters).
      const SegmentCertificate sc = certifyKnots(pa_, pb_, k, k, tol_, opt_.maxSubintervals);
      work_ += static_cast<std::size_t>(sc.subintervals);
      if (!sc.proven) {
        why = "the single knot is not within the tolerance (" + sc.why + ")";
        return false;
      }
      push(out, k);
      out.bound = std::max(sc.boundA, sc.boundB);
      return true;
    }
    push(out, knotAt(0));
    // Greedy over the candidate knots (indices into cand_).
    const std::size_t lastC = cand_.size() - 1;
    std::size_t i = 0;
    while (i < lastC) {
      if (expired()) {
        why = opt_.cancel && opt_.cancel->isCancelled() ? "not built: cancelled" : "not built: time limit";
        return false;
      }
      std::size_t j = chooseEnd(i);
      for (;;) {
        const Knot& k0 = knotAt(cand_[i]);
        const Knot& k1 = knotAt(cand_[j]);
        const SegmentCertificate sc = certifyKnots(pa_, pb_, k0, k1, tol_, opt_.maxSubintervals);
        work_ += static_cast<std::size_t>(sc.subintervals);
        if (sc.proven) {
          bound_ = std::max({bound_, sc.boundA, sc.boundB});
          push(out, k1);
          break;
        }
        if (j == i + 1) {  // one chord: interior knots
          std::vector<Knot> inner;
          if (!insert(k0, k1, 1, inner, why, sc.why)) {
            why = "segment from vertex " + std::to_string(k0.vertex) + " to " + std::to_string(k1.vertex) +
                  " not certified with " + std::to_string(opt_.maxInsertionDepth) + " levels of interior knots (" + why + ")";
            return false;
          }
          for (const Knot& k : inner) push(out, k);
          break;
        }
        j = i + (j - i) / 2;  // halve toward i, keeping at least one chord
      }
      i = j;
    }
    out.bound = bound_;
    return true;
  }

  std::size_t work() const { return work_; }

 private:
  bool expired() const {
    if (opt_.cancel && opt_.cancel->isCancelled()) return true;
    return opt_.deadline != std::chrono::steady_clock::time_point::max() && std::chrono::steady_clock::now() > opt_.deadline;
  }

  static void push(CurveSpline& s, const Knot& k) {
    s.tau.push_back(k.tau);
    s.points.push_back(k.p);
    s.tangents.push_back(k.dp);
    s.uvA.push_back(k.a);
    s.uvATangents.push_back(k.da);
    s.stB.push_back(k.b);
    s.stBTangents.push_back(k.db);
    s.vertex.push_back(k.vertex);
  }

  // A point on a collapsed edge (a pole, an apex: one 3D point for every value of the edge's
  // free parameter) takes the free parameter of the nearest point off that edge, the direction
  // the curve arrives from (as the march does for its ends, march.hpp): else the parameter
  // spline would sweep along the edge while the curve leaves it, off the surface in between.
  void approachCollapsedEdges() {
    const std::size_t n = pts_.size();
    for (int which = 0; which < 2; ++which) {
      const BezierPatch& P = which == 0 ? A_ : B_;
      for (int dir = 0; dir < 2; ++dir)
        for (double bound : {0.0, 1.0}) {
          if (!edgeCollapsed(P, dir, bound, tol_)) continue;
          const auto param = [&](std::size_t k) -> Point2& { return which == 0 ? pts_[k].a : pts_[k].b; };
          // On the edge: within the march's snap distance of it (kEdgeSnap, march.hpp).
          const auto onEdge = [&](std::size_t k) {
            return std::fabs(param(k)[static_cast<std::size_t>(dir)] - bound) <= kEdgeSnap;
          };
          for (std::size_t k = 0; k < n; ++k) {
            if (!onEdge(k)) continue;
            const std::size_t free = 1 - static_cast<std::size_t>(dir);
            // The nearest point along the polyline off the edge (forward first, except at the end).
            std::optional<std::size_t> from;
            for (std::size_t d = 1; d < n && !from; ++d) {
              if (k + d < n && !onEdge(k + d))
                from = k + d;
              else if (k >= d && !onEdge(k - d))
                from = k - d;
            }
            if (from) param(k)[free] = param(*from)[free];
          }
        }
    }
  }

  // Points of the polyline closer than this along it are one point for the spline (a choice of
  // knots, not a bound: the certificate covers whatever the knots are).
  double same() const { return 1e-3 * tol_; }
  // The greedy's sampled target: half the tolerance, the other half left for what the samples
  // miss and the certificate's remainder (measured: 1/4 and 1/8 gave more segments, no less time).
  static constexpr double share() { return 0.5; }

  // Neighbours with distinct τ for the three-point rule (wrapping around a closed curve).
  std::optional<CurvePoint> neighbour(std::size_t k, int dir) const {
    const std::size_t n = pts_.size();
    const bool closed = c_.closed && n >= 3;
    const double total = pts_.back().tau;
    long long m = static_cast<long long>(k);
    double shift = 0;
    for (std::size_t steps = 0; steps < n; ++steps) {
      m += dir;
      if (m < 0 || m >= static_cast<long long>(n)) {
        if (!closed) return std::nullopt;
        // Position 0 and n−1 are the same vertex: step over it.
        if (m < 0) {
          m = static_cast<long long>(n) - 2;
          shift = -total;
        } else {
          m = 1;
          shift = total;
        }
      }
      CurvePoint cp = pts_[static_cast<std::size_t>(m)];
      cp.tau += shift;
      if (std::fabs(cp.tau - pts_[k].tau) > same()) return cp;
    }
    return std::nullopt;
  }

  // Derivatives at a curve point from the surfaces, or from its neighbours (the rule of
  // curve_spline.hpp). `dir` orients the surface tangent along the curve.
  Knot derivatives(const CurvePoint& cp, const Vec3& dir, const std::optional<CurvePoint>& before,
                   const std::optional<CurvePoint>& after) const {
    Knot k;
    k.tau = cp.tau;
    k.p = cp.p;
    k.a = cp.a;
    k.b = cp.b;
    const PairEval e = evaluatePair(A_, B_, Param4{cp.a[0], cp.a[1], cp.b[0], cp.b[1]});
    if (!c_.tangential && e.sigma >= kSplineMinSine) {
      k.dp = dot(e.tangent, dir) < 0 ? -1.0 * e.tangent : e.tangent;
      const Param4 v = pairVelocity(e, k.dp);
      k.da = {v[0], v[1]};
      k.db = {v[2], v[3]};
      return k;
    }
    // Three points (the two nearest on each side, or two on one side at an end).
    std::array<CurvePoint, 3> q;
    std::size_t j = 1;
    if (before && after) {
      q = {*before, cp, *after};
    } else if (after) {
      const std::optional<CurvePoint> far = farther(*after, +1);
      if (!far) return chordRule(k, cp, *after);
      q = {cp, *after, *far};
      j = 0;
    } else if (before) {
      const std::optional<CurvePoint> far = farther(*before, -1);
      if (!far) return chordRule(k, *before, cp);
      q = {*far, *before, cp};
      j = 2;
    } else {
      return k;
    }
    const std::array<double, 3> t{q[0].tau, q[1].tau, q[2].tau};
    k.dp = parabolaDerivative<3>(t, {q[0].p, q[1].p, q[2].p}, j);
    k.da = parabolaDerivative<2>(t, {q[0].a, q[1].a, q[2].a}, j);
    k.db = parabolaDerivative<2>(t, {q[0].b, q[1].b, q[2].b}, j);
    return k;
  }

  // A knot's parameter on a domain edge (0 or 1): the parameter spline must not leave [0,1]
  // on the sides where it has segments, so a derivative component pointing out there is zero
  // (on both sides: the curve runs along or touches the edge; after it only: it may enter, not
  // leave; before it only: it may arrive from inside). Least squares gives ~1e-17 instead of 0
  // along an edge, which would put the cubic a rounding outside.
  static void stayInside(Knot& k, bool before, bool after) {
    const std::array<std::pair<const Point2*, Point2*>, 2> params{{{&k.a, &k.da}, {&k.b, &k.db}}};
    for (const auto& [value, deriv] : params)
      for (std::size_t c = 0; c < 2; ++c) {
        const double x = (*value)[c];
        double& d = (*deriv)[c];
        const double out = x == 0.0 ? -d : x == 1.0 ? d : 0.0;  // > 0: pointing out as τ grows
        if (out > 0 && after) d = 0;
        if (out < 0 && before) d = 0;
      }
  }

  static Knot chordRule(Knot k, const CurvePoint& p0, const CurvePoint& p1) {
    const double h = p1.tau - p0.tau;
    for (std::size_t c = 0; c < 3; ++c) k.dp[c] = (p1.p[c] - p0.p[c]) / h;
    for (std::size_t c = 0; c < 2; ++c) {
      k.da[c] = (p1.a[c] - p0.a[c]) / h;
      k.db[c] = (p1.b[c] - p0.b[c]) / h;
    }
    return k;
  }

  // The polyline point beyond `cp` (a neighbour found by neighbour()) in direction dir.
  std::optional<CurvePoint> farther(const CurvePoint& cp, int dir) const {
    for (std::size_t m = 0; m < pts_.size(); ++m)
      if (pts_[m].tau == cp.tau && pts_[m].p == cp.p) return neighbour(m, dir);
    return std::nullopt;
  }

  const Knot& knotAt(std::size_t k) {
    if (!knot_[k]) {
      const std::size_t last = pts_.size() - 1;
      if (c_.closed && k == last && last > 0) {  // vertex 0 again: the same derivatives (C¹ closure)
        Knot kn = knotAt(0);
        kn.tau = pts_[k].tau;
        knot_[k] = kn;
      } else {
        const std::optional<CurvePoint> before = neighbour(k, -1), after = neighbour(k, +1);
        Vec3 dir = (after ? after->p : pts_[k].p) - (before ? before->p : pts_[k].p);
        Knot kn = derivatives(pts_[k], dir, before, after);
        kn.vertex = static_cast<long long>(seq_[k]);
        stayInside(kn, k > 0 || c_.closed, k < last || c_.closed);
        knot_[k] = kn;
      }
    }
    return *knot_[k];
  }

  // The sampled estimate: the Hermite segment between positions i and j evaluated at 7 points;
  // within tol/2 of both surfaces there (with the parameters inside [0,1]²).
  bool looksGood(std::size_t i, std::size_t j) {
    const Knot& k0 = knotAt(i);
    const Knot& k1 = knotAt(j);
    const double h = k1.tau - k0.tau;
    for (int s = 1; s < 8; ++s) {
      const double x = s / 8.0;
      const Vec3 C = hermite<3>(k0.p, k0.dp, k1.p, k1.dp, h, x);
      const Point2 a = hermite<2>(k0.a, k0.da, k1.a, k1.da, h, x), b = hermite<2>(k0.b, k0.db, k1.b, k1.db, h, x);
      if (!inUnit(a) || !inUnit(b)) return false;
      if (!(norm(C - A_.evaluate(a[0], a[1])) <= share() * tol_) || !(norm(C - B_.evaluate(b[0], b[1])) <= share() * tol_))
        return false;
    }
    return true;
  }

  // The greedy end: the farthest candidate whose segment looks good (doubling, then bisection).
  std::size_t chooseEnd(std::size_t i) {
    const std::size_t last = cand_.size() - 1;
    const auto good = [&](std::size_t j) { return looksGood(cand_[i], cand_[j]); };
    if (!good(i + 1)) return i + 1;
    std::size_t ok = i + 1, bad = last + 1;
    for (std::size_t step = 2; ok < last; step *= 2) {
      const std::size_t j = std::min(last, i + step);
      if (good(j)) {
        ok = j;
      } else {
        bad = j;
        break;
      }
    }
    while (bad - ok > 1) {
      const std::size_t j = ok + (bad - ok) / 2;
      if (good(j))
        ok = j;
      else
        bad = j;
    }
    return ok;
  }

  // Interior knots between k0 and k1 (recursively halved): appends the knots after k0 up to
  // and including k1 to `out`.
  // `failed` is why the segment k0–k1 itself was not proven (reported at the limit).
  bool insert(const Knot& k0, const Knot& k1, int depth, std::vector<Knot>& out, std::string& why,
              const std::string& failed) {
    if (depth > opt_.maxInsertionDepth) {
      why = "interior knot limit; there: " + failed;
      return false;
    }
    const Vec3 chord = k1.p - k0.p;
    NewtonProblem pr;
    pr.kind = c_.tangential ? SystemKind::TangencyOnPlane : SystemKind::OnPlane;
    pr.planePoint = 0.5 * (k0.p + k1.p);
    pr.planeNormal = normalized(chord);
    pr.maxIterations = c_.tangential ? 30 : 12;
    pr.target = 1e-5 * tol_;
    const Param4 q0 = lerp(Param4{k0.a[0], k0.a[1], k0.b[0], k0.b[1]}, Param4{k1.a[0], k1.a[1], k1.b[0], k1.b[1]}, 0.5);
    const NewtonResult r = solveNewton(A_, B_, q0, pr);
    if (!(r.residualF <= 1e-2 * tol_)) {
      why = "interior knot not projected onto the curve";
      return false;
    }
    CurvePoint m;
    m.tau = k0.tau + 0.5 * (k1.tau - k0.tau);
    if (!(m.tau > k0.tau && m.tau < k1.tau)) {
      why = "knots too close";
      return false;
    }
    m.p = evaluatePair(A_, B_, r.q).midpoint();
    m.a = {r.q[0], r.q[1]};
    m.b = {r.q[2], r.q[3]};
    const CurvePoint c0{k0.tau, k0.p, k0.a, k0.b}, c1{k1.tau, k1.p, k1.a, k1.b};
    Knot km = derivatives(m, chord, c0, c1);
    stayInside(km, true, true);
    for (const auto& [s0, s1] : {std::pair<const Knot*, const Knot*>{&k0, &km}, {&km, &k1}}) {
      const SegmentCertificate sc = certifyKnots(pa_, pb_, *s0, *s1, tol_, opt_.maxSubintervals);
      work_ += static_cast<std::size_t>(sc.subintervals);
      if (sc.proven) {
        bound_ = std::max({bound_, sc.boundA, sc.boundB});
        out.push_back(*s1);
      } else if (!insert(*s0, *s1, depth + 1, out, why, sc.why)) {
        return false;
      }
    }
    return true;
  }

  const BezierPatch& A_;
  const BezierPatch& B_;
  const PatchCert& pa_;
  const PatchCert& pb_;
  const IntersectionCurve& c_;
  double tol_;
  const SplineOptions& opt_;
  std::vector<std::size_t> seq_;  // polyline vertex of each sequence position
  std::vector<CurvePoint> pts_;
  std::vector<std::optional<Knot>> knot_;
  std::vector<std::size_t> cand_;  // positions that may be knots (increasing)
  std::size_t work_ = 0;
  double bound_ = 0;
};

}  // namespace

SegmentCertificate certifySegment(const BezierPatch& A, const BezierPatch& B, const CurveSpline& s, std::size_t i,
                                  double tolerance, const SplineOptions& options) {
  if (i + 1 >= s.tau.size()) {
    SegmentCertificate sc;
    sc.why = "no such segment";
    return sc;
  }
  const auto knot = [&](std::size_t k) {
    Knot kn;
    kn.tau = s.tau[k];
    kn.p = s.points[k];
    kn.dp = s.tangents[k];
    kn.a = s.uvA[k];
    kn.da = s.uvATangents[k];
    kn.b = s.stB[k];
    kn.db = s.stBTangents[k];
    kn.vertex = s.vertex[k];
    return kn;
  };
  if (!(s.tau[i] < s.tau[i + 1])) {
    SegmentCertificate sc;
    sc.why = "knots do not increase";
    return sc;
  }
  return certifyKnots(PatchCert(A), PatchCert(B), knot(i), knot(i + 1), tolerance, options.maxSubintervals);
}

namespace {
std::size_t buildOne(const PatchCert& A, const PatchCert& B, IntersectionCurve& curve, double tolerance,
                     const SplineOptions& options) {
  curve.spline = {};
  curve.splineError.clear();
  if (curve.points.empty() || curve.uvA.size() != curve.points.size() || curve.stB.size() != curve.points.size()) {
    curve.splineError = "no vertices";
    return 0;
  }
  SplineBuilder b(A, B, curve, tolerance, options);
  CurveSpline s;
  std::string why;
  if (b.build(s, why))
    curve.spline = std::move(s);
  else
    curve.splineError = why;
  return b.work();
}
}  // namespace

std::size_t buildCurveSpline(const BezierPatch& A, const BezierPatch& B, IntersectionCurve& curve, double tolerance,
                             const SplineOptions& options) {
  return buildOne(PatchCert(A), PatchCert(B), curve, tolerance, options);
}

void buildSplines(const BezierPatch& A, const BezierPatch& B, IntersectionResult& result, const SplineOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  result.stats.splineSegments = 0;
  const PatchCert pa(A), pb(B);
  for (IntersectionCurve& c : result.curves) {
    buildOne(pa, pb, c, result.tolerance, options);
    result.stats.splineSegments += c.spline.segments();
  }
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.stats.splineSeconds = dt;
  result.stats.seconds += dt;
}

}  // namespace zonotrace::trace
