// Curves as certified splines (the contract and the derivation: trace/curve_spline.hpp).
#include "zonotrace/trace/curve_spline.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <vector>

#include "certify/interval_net.hpp"
#include "zonotrace/arith/interval.hpp"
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

// The certificate of curve_spline.hpp for one surface: |C(x) − S(a(x))| ≤ tol and a(x) ∈ [0,1]²
// for every x ∈ [0,1], by bisection of [0,1] with the second-order Taylor form per sub-interval.
//
// Work: the point part (G, G' at the centre) is one Bernstein evaluation; the remainder needs
// the jets over a box (the net cut to the box, enclose2), about ten times as much. An enclosure
// of G'' (and the box's minimum weight) over an interval is also one over each sub-interval,
// so only the segment's whole interval computes its own: the sub-intervals reuse it (halving
// the radius quarters the remainder; a second enclosure per level would only halve its width,
// measured: 2× slower overall).
SurfaceOutcome certifySurface(const certify::IntervalNet& net, const SegmentPolys& P, double tol, int maxSub) {
  SurfaceOutcome out;
  constexpr double kMinWidth = 0x1p-30;  // a sub-interval this narrow that fails is a failure
  struct Item {
    double l, r;
    bool inherited = false;  // gdd and wlo hold over [l, r] (from an ancestor)
    IV<3> gdd{};
    double wlo = 0;
  };
  std::vector<Item> stack{{0.0, 1.0}};
  const I two(2.0), half(0.5);
  while (!stack.empty()) {
    Item it = stack.back();
    stack.pop_back();
    const double l = it.l, r = it.r;
    if (out.used >= maxSub) {
      out.why = "sub-interval limit reached";
      return out;
    }
    ++out.used;
    const double xc = 0.5 * (l + r), rad = 0.5 * (r - l);  // exact: dyadic
    // Point part at xc: G(xc) and G'(xc).
    const IV<2> ac = valueAt<3, 2>(P.a, xc), dac = valueAt<2, 2>(P.da, xc);
    if (ac[0].lo() > 1 || ac[0].hi() < 0 || ac[1].lo() > 1 || ac[1].hi() < 0) {
      out.why = "parameter spline leaves [0,1]^2";
      return out;
    }
    const IV<3> Cc = valueAt<3, 3>(P.C, xc), dCc = valueAt<2, 3>(P.dC, xc);
    const certify::HomogeneousJet jc1 = net.evaluate(ac[0], ac[1]);
    const I w = jc1.h[3], wdot = jc1.hu[3] * dac[0] + jc1.hv[3] * dac[1];
    IV<3> G, Gd;
    for (std::size_t k = 0; k < 3; ++k) {
      G[k] = Cc[k] * w - jc1.h[k];
      Gd[k] = dCc[k] * w + Cc[k] * wdot - (jc1.hu[k] * dac[0] + jc1.hv[k] * dac[1]);
    }
    if (w.lo() > 0 && (I(normDown(G)) / w).lo() > tol) {  // the spline is provably off here
      out.why = "deviation above the tolerance";
      return out;
    }
    const I R(rad);
    IV<3> plus, minus;
    for (std::size_t k = 0; k < 3; ++k) {
      plus[k] = G[k] + R * Gd[k];
      minus[k] = G[k] - R * Gd[k];
    }
    const I linear(std::max(normUp(plus), normUp(minus)));
    // |g| ≤ (linear + ½ r² |G''|) / min w over the box.
    const auto boundWith = [&](const IV<3>& gdd, double wlo) {
      return ((linear + half * sqr(R) * I(normUp(gdd))) / I(wlo)).hi();
    };
    double bound = std::numeric_limits<double>::infinity();
    if (it.inherited) bound = boundWith(it.gdd, it.wlo);
    if (!(bound <= tol) && !it.inherited) {
      // The sub-interval's own remainder: everything over the box holding a([l, r]).
      const IV<2> box = rangeOver<3, 2>(P.a, l, r);
      if (insideUnit(box[0]) && insideUnit(box[1])) {
        // The cut net's hulls (tight on the segment's box); Bernstein sums where it is flat.
        const certify::HomogeneousJet2 j = box[0].lo() < box[0].hi() && box[1].lo() < box[1].hi()
                                               ? net.enclose2(box[0].lo(), box[0].hi(), box[1].lo(), box[1].hi())
                                               : net.evaluate2(box[0], box[1]);
        const I W = j.h[3];
        if (W.lo() > 0) {
          const IV<3> Ct = rangeOver<3, 3>(P.C, l, r), dCt = rangeOver<2, 3>(P.dC, l, r), ddCt = rangeOver<1, 3>(P.ddC, l, r);
          const IV<2> dat = rangeOver<2, 2>(P.da, l, r), ddat = rangeOver<1, 2>(P.dda, l, r);
          const I u2 = sqr(dat[0]), uv = dat[0] * dat[1], v2 = sqr(dat[1]);
          // d/dx and d²/dx² of a homogeneous coordinate H along a(x): ∇H·a', ∇²H[a',a'] + ∇H·a''.
          const auto d1 = [&](std::size_t c) { return j.hu[c] * dat[0] + j.hv[c] * dat[1]; };
          const auto d2 = [&](std::size_t c) {
            return j.huu[c] * u2 + two * j.huv[c] * uv + j.hvv[c] * v2 + j.hu[c] * ddat[0] + j.hv[c] * ddat[1];
          };
          const I Wd = d1(3), Wdd = d2(3);
          IV<3> Gdd;
          for (std::size_t k = 0; k < 3; ++k) Gdd[k] = ddCt[k] * W + two * dCt[k] * Wd + Ct[k] * Wdd - d2(k);
          double wlo = W.lo();
          if (it.inherited) {  // both enclose G'' over [l, r]: keep the narrower of each
            for (std::size_t k = 0; k < 3; ++k) {
              const I both = intersect(Gdd[k], it.gdd[k]);
              if (!both.isEmpty()) Gdd[k] = both;
            }
            wlo = std::max(wlo, it.wlo);
          }
          it.inherited = true;
          it.gdd = Gdd;
          it.wlo = wlo;
          bound = boundWith(Gdd, wlo);
        }
      }
    }
    if (bound <= tol) {
      out.bound = std::max(out.bound, bound);
      continue;
    }
    if (r - l <= kMinWidth) {
      out.why = "not proven on a sub-interval of width 2^-30";
      return out;
    }
    // Where the remainder alone needs a radius r* (½ r*² |G''| ≤ tol/2), go straight to the
    // dyadic pieces of that size instead of bisecting level by level (whose point parts would
    // be evaluated only to fail).
    int pieces = 2;
    if (it.inherited) {
      const double g2 = normUp(it.gdd) / it.wlo;
      while (pieces < 64 && 0.5 * (0.5 * (r - l) / pieces) * (0.5 * (r - l) / pieces) * g2 > 0.5 * tol &&
             (r - l) / pieces > kMinWidth)
        pieces *= 2;
    }
    const double step = (r - l) / pieces;  // exact: a power of two times a dyadic width
    for (int k = pieces - 1; k >= 0; --k)
      stack.push_back({l + k * step, l + (k + 1) * step, it.inherited, it.gdd, it.wlo});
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

long long gCert = 0, gSub = 0, gLooks = 0;
SegmentCertificate certifyKnots(const BezierPatch& A, const BezierPatch& B, const Knot& k0, const Knot& k1, double tol,
                                int maxSub) {
  ++gCert;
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
  const certify::IntervalNet netA(A, o), netB(B, o);
  const SurfaceOutcome sa = certifySurface(netA, withParams(k0.a, k0.da, k1.a, k1.da), tol, maxSub);
  out.subintervals = out.subintervalsA = sa.used;
  gSub += sa.used;
  if (!sa.proven) {
    out.why = "A: " + sa.why;
    return out;
  }
  const SurfaceOutcome sb = certifySurface(netB, withParams(k0.b, k0.db, k1.b, k1.db), tol, maxSub);
  out.subintervalsB = sb.used;
  gSub += sb.used;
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
  SplineBuilder(const BezierPatch& A, const BezierPatch& B, const IntersectionCurve& c, double tol,
                const SplineOptions& o)
      : A_(A), B_(B), c_(c), tol_(tol), opt_(o) {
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
      const SegmentCertificate sc = certifyKnots(A_, B_, k, k, tol_, opt_.maxSubintervals);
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
        const SegmentCertificate sc = certifyKnots(A_, B_, k0, k1, tol_, opt_.maxSubintervals);
        work_ += static_cast<std::size_t>(sc.subintervals);
        if (sc.proven) {
          bound_ = std::max({bound_, sc.boundA, sc.boundB});
          push(out, k1);
          break;
        }
        if (j == i + 1) {  // one chord: interior knots
          std::vector<Knot> inner;
          if (!insert(k0, k1, 1, inner, why)) {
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

  // Points of the polyline closer than this along it are one point for the spline (a choice of
  // knots, not a bound: the certificate covers whatever the knots are).
  double same() const { return 1e-3 * tol_; }
  static double share() { static double v = std::getenv("ZT_SHARE") ? std::atof(std::getenv("ZT_SHARE")) : 0.5; return v; }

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
    ++gLooks;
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
  bool insert(const Knot& k0, const Knot& k1, int depth, std::vector<Knot>& out, std::string& why) {
    if (depth > opt_.maxInsertionDepth) {
      why = "interior knot limit";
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
      const SegmentCertificate sc = certifyKnots(A_, B_, *s0, *s1, tol_, opt_.maxSubintervals);
      work_ += static_cast<std::size_t>(sc.subintervals);
      if (sc.proven) {
        bound_ = std::max({bound_, sc.boundA, sc.boundB});
        out.push_back(*s1);
      } else if (!insert(*s0, *s1, depth + 1, out, why)) {
        return false;
      }
    }
    return true;
  }

  const BezierPatch& A_;
  const BezierPatch& B_;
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
  return certifyKnots(A, B, knot(i), knot(i + 1), tolerance, options.maxSubintervals);
}

std::size_t buildCurveSpline(const BezierPatch& A, const BezierPatch& B, IntersectionCurve& curve, double tolerance,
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

void buildSplines(const BezierPatch& A, const BezierPatch& B, IntersectionResult& result, const SplineOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  result.stats.splineSegments = 0;
  for (IntersectionCurve& c : result.curves) {
    buildCurveSpline(A, B, c, result.tolerance, options);
    result.stats.splineSegments += c.spline.segments();
  }
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.stats.splineSeconds = dt;
  if (std::getenv("ZT_DEBUG_SPLINE")) std::fprintf(stderr, "cert %lld sub %lld looks %lld\n", gCert, gSub, gLooks);
  result.stats.seconds += dt;
}

}  // namespace zonotrace::trace
