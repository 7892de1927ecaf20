#include "certify/interval_net.hpp"

#include <algorithm>
#include <cfenv>

namespace zonotrace::certify {
namespace {

double binomial(int n, int k) {
  double c = 1;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;  // exact: every partial product is an integer < 2^53
  return c;
}

// B_0^n(U) .. B_n^n(U) enclosed.
void bernstein(int n, const Interval& u, Interval* out) {
  const Interval one_minus = Interval(1.0) - u;
  for (int i = 0; i <= n; ++i) out[i] = Interval(binomial(n, i)) * pown(u, i) * pown(one_minus, n - i);
}

}  // namespace

IntervalNet::IntervalNet(const BezierPatch& patch) : IntervalNet(patch, Vec3{0, 0, 0}) {}

IntervalNet::IntervalNet(const BezierPatch& patch, const Vec3& origin) : p_(patch.degreeU()), q_(patch.degreeV()) {
  const auto at = [&](int i, int j) {
    const Vec3& P = patch.point(i, j);
    const Interval w(patch.weight(i, j));
    const auto rel = [&](std::size_t c) { return Interval(P[c]) - Interval(origin[c]); };
    return std::array<Interval, 4>{w * rel(0), w * rel(1), w * rel(2), w};
  };
  for (int i = 0; i <= p_; ++i)
    for (int j = 0; j <= q_; ++j) h_.push_back(at(i, j));
  const auto H = [&](int i, int j) -> const std::array<Interval, 4>& { return h_[static_cast<std::size_t>(i * (q_ + 1) + j)]; };
  for (int i = 0; i < p_; ++i)
    for (int j = 0; j <= q_; ++j) {
      std::array<Interval, 4> d;
      for (int c = 0; c < 4; ++c) d[static_cast<std::size_t>(c)] = Interval(p_) * (H(i + 1, j)[c] - H(i, j)[c]);
      du_.push_back(d);
    }
  for (int i = 0; i <= p_; ++i)
    for (int j = 0; j < q_; ++j) {
      std::array<Interval, 4> d;
      for (int c = 0; c < 4; ++c) d[static_cast<std::size_t>(c)] = Interval(q_) * (H(i, j + 1)[c] - H(i, j)[c]);
      dv_.push_back(d);
    }
  const auto Du = [&](int i, int j) -> const std::array<Interval, 4>& { return du_[static_cast<std::size_t>(i * (q_ + 1) + j)]; };
  const auto Dv = [&](int i, int j) -> const std::array<Interval, 4>& { return dv_[static_cast<std::size_t>(i * q_ + j)]; };
  for (int i = 0; i + 1 < p_; ++i)
    for (int j = 0; j <= q_; ++j) {
      std::array<Interval, 4> d;
      for (std::size_t c = 0; c < 4; ++c) d[c] = Interval(p_ - 1) * (Du(i + 1, j)[c] - Du(i, j)[c]);
      duu_.push_back(d);
    }
  for (int i = 0; i < p_; ++i)
    for (int j = 0; j < q_; ++j) {
      std::array<Interval, 4> d;
      for (std::size_t c = 0; c < 4; ++c) d[c] = Interval(q_) * (Du(i, j + 1)[c] - Du(i, j)[c]);
      duv_.push_back(d);
    }
  for (int i = 0; i <= p_; ++i)
    for (int j = 0; j + 1 < q_; ++j) {
      std::array<Interval, 4> d;
      for (std::size_t c = 0; c < 4; ++c) d[c] = Interval(q_ - 1) * (Dv(i, j + 1)[c] - Dv(i, j)[c]);
      dvv_.push_back(d);
    }
}

namespace {

// Fast path for U, V ⊆ [0,1] (every Bernstein value is ≥ 0): bounds in upward rounding, lower
// bounds by negation (down(x) = −up(−x)). This file is compiled with -frounding-math and
// -ffp-contract=off (core/CMakeLists.txt) so the compiler neither folds nor fuses across the
// rounding-mode switch.
struct UpwardRounding {
  int saved;
  UpwardRounding() : saved(std::fegetround()) { std::fesetround(FE_UPWARD); }
  ~UpwardRounding() { std::fesetround(saved); }
  UpwardRounding(const UpwardRounding&) = delete;
  UpwardRounding& operator=(const UpwardRounding&) = delete;
};
inline double mulDown(double a, double b) { return -((-a) * b); }
inline double addDown(double a, double b) { return -((-a) - b); }

struct Range {
  double lo, hi;
};

// B_i^n(U) for U = [a,b] ⊆ [0,1]: C(n,i) a^i (1−b)^(n−i) ≤ B ≤ C(n,i) b^i (1−a)^(n−i).
void bernsteinUnit(int n, double a, double b, Range* out) {
  const double ca = -((-1.0) + b);  // 1 − b rounded down
  const double cb = 1.0 - a;        // 1 − a rounded up
  for (int i = 0; i <= n; ++i) {
    double lo = binomial(n, i), hi = lo;
    for (int k = 0; k < i; ++k) {
      lo = mulDown(lo, a);
      hi = hi * b;
    }
    for (int k = i; k < n; ++k) {
      lo = mulDown(lo, ca < 0 ? 0.0 : ca);
      hi = hi * cb;
    }
    out[i] = {lo < 0 ? 0.0 : lo, hi};
  }
}

// Products and sums of ranges with any signs (upward rounding in effect).
inline Range mulR(const Range& x, const Range& y) {
  const double p[4] = {x.lo * y.lo, x.lo * y.hi, x.hi * y.lo, x.hi * y.hi};
  const double q[4] = {mulDown(x.lo, y.lo), mulDown(x.lo, y.hi), mulDown(x.hi, y.lo), mulDown(x.hi, y.hi)};
  return {std::min({q[0], q[1], q[2], q[3]}), std::max({p[0], p[1], p[2], p[3]})};
}

// B_i^n(U) for any U = [a,b]: C(n,i) · U^i · (1 − U)^(n−i) in range arithmetic.
void bernsteinAny(int n, double a, double b, Range* out) {
  const Range u{a, b}, w{-((-1.0) + b), 1.0 - a};
  for (int i = 0; i <= n; ++i) {
    Range r{binomial(n, i), binomial(n, i)};
    for (int k = 0; k < i; ++k) r = mulR(r, u);
    for (int k = i; k < n; ++k) r = mulR(r, w);
    out[i] = r;
  }
}

// acc += h · b with b ≥ 0.
inline void accumulateNonneg(Range& acc, const Interval& h, const Range& b) {
  const double lo = h.lo() >= 0 ? mulDown(h.lo(), b.lo) : mulDown(h.lo(), b.hi);
  const double hi = h.hi() >= 0 ? h.hi() * b.hi : h.hi() * b.lo;
  acc.lo = addDown(acc.lo, lo);
  acc.hi = acc.hi + hi;
}

}  // namespace

HomogeneousJet IntervalNet::evaluate(const Interval& u, const Interval& v) const { return evaluateImpl(u, v, true); }

std::array<Interval, 4> IntervalNet::value(const Interval& u, const Interval& v) const {
  return evaluateImpl(u, v, false).h;
}

HomogeneousJet IntervalNet::evaluateImpl(const Interval& u, const Interval& v, bool withDerivatives) const {
  if (u.isBounded() && v.isBounded() && !u.isEmpty() && !v.isEmpty()) {
    // Inside [0,1]² every Bernstein value is ≥ 0 (cheaper products); outside, general ranges.
    const bool unit = u.lo() >= 0 && u.hi() <= 1 && v.lo() >= 0 && v.hi() <= 1;
    Range bu[kMaxDegree + 1], bv[kMaxDegree + 1], bu1[kMaxDegree + 1], bv1[kMaxDegree + 1];
    Range h[4] = {}, hu[4] = {}, hv[4] = {};
    {
      UpwardRounding up;
      const auto basis = unit ? bernsteinUnit : bernsteinAny;
      basis(p_, u.lo(), u.hi(), bu);
      basis(q_, v.lo(), v.hi(), bv);
      if (withDerivatives) {
        basis(p_ - 1, u.lo(), u.hi(), bu1);
        basis(q_ - 1, v.lo(), v.hi(), bv1);
      }
      const auto prod = [unit](const Range& x, const Range& y) {
        return unit ? Range{mulDown(x.lo, y.lo), x.hi * y.hi} : mulR(x, y);
      };
      const auto accumulate = [unit](Range& acc, const Interval& hv_, const Range& b) {
        if (unit) {
          accumulateNonneg(acc, hv_, b);
          return;
        }
        const Range t = mulR({hv_.lo(), hv_.hi()}, b);
        acc.lo = addDown(acc.lo, t.lo);
        acc.hi = acc.hi + t.hi;
      };
      for (int i = 0; i <= p_; ++i)
        for (int j = 0; j <= q_; ++j) {
          const Range b = prod(bu[i], bv[j]);
          const auto& hij = h_[static_cast<std::size_t>(i * (q_ + 1) + j)];
          for (std::size_t c = 0; c < 4; ++c) accumulate(h[c], hij[c], b);
        }
      for (int i = 0; i < (withDerivatives ? p_ : 0); ++i)
        for (int j = 0; j <= q_; ++j) {
          const Range b = prod(bu1[i], bv[j]);
          const auto& d = du_[static_cast<std::size_t>(i * (q_ + 1) + j)];
          for (std::size_t c = 0; c < 4; ++c) accumulate(hu[c], d[c], b);
        }
      for (int i = 0; i <= (withDerivatives ? p_ : -1); ++i)
        for (int j = 0; j < q_; ++j) {
          const Range b = prod(bu[i], bv1[j]);
          const auto& d = dv_[static_cast<std::size_t>(i * q_ + j)];
          for (std::size_t c = 0; c < 4; ++c) accumulate(hv[c], d[c], b);
        }
    }
    HomogeneousJet jet;
    for (std::size_t c = 0; c < 4; ++c) {
      jet.h[c] = Interval(h[c].lo, h[c].hi);
      jet.hu[c] = Interval(hu[c].lo, hu[c].hi);
      jet.hv[c] = Interval(hv[c].lo, hv[c].hi);
    }
    return jet;
  }
  Interval bu[kMaxDegree + 1], bv[kMaxDegree + 1], bu1[kMaxDegree + 1], bv1[kMaxDegree + 1];
  bernstein(p_, u, bu);
  bernstein(q_, v, bv);
  if (withDerivatives) {
    bernstein(p_ - 1, u, bu1);
    bernstein(q_ - 1, v, bv1);
  }
  HomogeneousJet jet;
  for (int i = 0; i <= p_; ++i)
    for (int j = 0; j <= q_; ++j) {
      const Interval b = bu[i] * bv[j];
      const auto& hij = h_[static_cast<std::size_t>(i * (q_ + 1) + j)];
      for (std::size_t c = 0; c < 4; ++c) jet.h[c] += hij[c] * b;
    }
  if (!withDerivatives) return jet;
  for (int i = 0; i < p_; ++i)
    for (int j = 0; j <= q_; ++j) {
      const Interval b = bu1[i] * bv[j];
      const auto& d = du_[static_cast<std::size_t>(i * (q_ + 1) + j)];
      for (std::size_t c = 0; c < 4; ++c) jet.hu[c] += d[c] * b;
    }
  for (int i = 0; i <= p_; ++i)
    for (int j = 0; j < q_; ++j) {
      const Interval b = bu[i] * bv1[j];
      const auto& d = dv_[static_cast<std::size_t>(i * q_ + j)];
      for (std::size_t c = 0; c < 4; ++c) jet.hv[c] += d[c] * b;
    }
  return jet;
}

namespace {

// Σ_ij net_ij · B_i^m(U) · B_j^n(V) over an m × n-degree net stored row-major ((n+1) per row).
std::array<Interval, 4> sumNet(const std::vector<std::array<Interval, 4>>& net, int m, int n, const Interval* bu,
                               const Interval* bv) {
  std::array<Interval, 4> out{};
  if (m < 0 || n < 0) return out;
  for (int i = 0; i <= m; ++i)
    for (int j = 0; j <= n; ++j) {
      const Interval b = bu[i] * bv[j];
      const auto& x = net[static_cast<std::size_t>(i * (n + 1) + j)];
      for (std::size_t c = 0; c < 4; ++c) out[c] += x[c] * b;
    }
  return out;
}

}  // namespace

HomogeneousJet2 IntervalNet::evaluate2InUnit(const Interval& u, const Interval& v) const {
  if (!(u.lo() >= 0 && u.hi() <= 1 && v.lo() >= 0 && v.hi() <= 1)) return evaluate2(u, v);
  Range bu[kMaxDegree + 1], bv[kMaxDegree + 1], bu1[kMaxDegree + 1], bv1[kMaxDegree + 1], bu2[kMaxDegree + 1],
      bv2[kMaxDegree + 1];
  Range acc[6][4] = {};
  {
    UpwardRounding up;
    bernsteinUnit(p_, u.lo(), u.hi(), bu);
    bernsteinUnit(q_, v.lo(), v.hi(), bv);
    bernsteinUnit(p_ - 1, u.lo(), u.hi(), bu1);
    bernsteinUnit(q_ - 1, v.lo(), v.hi(), bv1);
    if (p_ >= 2) bernsteinUnit(p_ - 2, u.lo(), u.hi(), bu2);
    if (q_ >= 2) bernsteinUnit(q_ - 2, v.lo(), v.hi(), bv2);
    // Σ net_ij · B_i(U) B_j(V) over an (nu+1) × (nv+1) net (empty for a negative degree).
    const auto sum = [](Range* out, const std::vector<std::array<Interval, 4>>& net, int nu, int nv, const Range* b1,
                        const Range* b2) {
      if (nu < 0 || nv < 0) return;
      for (int i = 0; i <= nu; ++i)
        for (int j = 0; j <= nv; ++j) {
          const Range b{mulDown(b1[i].lo, b2[j].lo), b1[i].hi * b2[j].hi};
          const auto& h = net[static_cast<std::size_t>(i * (nv + 1) + j)];
          for (std::size_t c = 0; c < 4; ++c) accumulateNonneg(out[c], h[c], b);
        }
    };
    sum(acc[0], h_, p_, q_, bu, bv);
    sum(acc[1], du_, p_ - 1, q_, bu1, bv);
    sum(acc[2], dv_, p_, q_ - 1, bu, bv1);
    sum(acc[3], duu_, p_ - 2, q_, bu2, bv);
    sum(acc[4], duv_, p_ - 1, q_ - 1, bu1, bv1);
    sum(acc[5], dvv_, p_, q_ - 2, bu, bv2);
  }
  HomogeneousJet2 jet;
  std::array<Interval, 4>* parts[6] = {&jet.h, &jet.hu, &jet.hv, &jet.huu, &jet.huv, &jet.hvv};
  for (std::size_t k = 0; k < 6; ++k)
    for (std::size_t c = 0; c < 4; ++c) (*parts[k])[c] = Interval(acc[k][c].lo, acc[k][c].hi);
  return jet;
}

HomogeneousJet2 IntervalNet::evaluate2(const Interval& u, const Interval& v) const {
  // Plain interval Bernstein sums (B_i^n(U) = C(n,i) U^i (1−U)^(n−i)); used on small boxes only.
  Interval bu[kMaxDegree + 1], bv[kMaxDegree + 1], bu1[kMaxDegree + 1], bv1[kMaxDegree + 1], bu2[kMaxDegree + 1],
      bv2[kMaxDegree + 1];
  bernstein(p_, u, bu);
  bernstein(q_, v, bv);
  bernstein(p_ - 1, u, bu1);
  bernstein(q_ - 1, v, bv1);
  if (p_ >= 2) bernstein(p_ - 2, u, bu2);
  if (q_ >= 2) bernstein(q_ - 2, v, bv2);
  HomogeneousJet2 jet;
  jet.h = sumNet(h_, p_, q_, bu, bv);
  jet.hu = sumNet(du_, p_ - 1, q_, bu1, bv);
  jet.hv = sumNet(dv_, p_, q_ - 1, bu, bv1);
  jet.huu = sumNet(duu_, p_ - 2, q_, bu2, bv);
  jet.huv = sumNet(duv_, p_ - 1, q_ - 1, bu1, bv1);
  jet.hvv = sumNet(dvv_, p_, q_ - 2, bu, bv2);
  return jet;
}

namespace {

// Coefficients c[0..n] (stride `stride`) of a Bernstein polynomial on [0,1] replaced, in place,
// by enclosures of its coefficients on [a,b] (a < b, any reals): two de Casteljau cuts, the left
// part at t and the right part at t' (or the other way round when b = 0, so that no division
// by zero occurs). t' is an interval holding the exact ratio, so the result encloses the exact
// coefficients.
void cutTo(std::array<Interval, 4>* c, int n, int stride, double a, double b) {
  const auto at = [&](int i) -> std::array<Interval, 4>& { return c[static_cast<std::ptrdiff_t>(i) * stride]; };
  const auto left = [&](const Interval& t) {  // keep [0, t]: c_i ← the first point of level i
    const Interval s = Interval(1.0) - t;
    for (int k = 1; k <= n; ++k)
      for (int i = n; i >= k; --i)
        for (std::size_t x = 0; x < 4; ++x) at(i)[x] = s * at(i - 1)[x] + t * at(i)[x];
  };
  const auto right = [&](const Interval& t) {  // keep [t, 1]: c_i ← the last point of level n − i
    const Interval s = Interval(1.0) - t;
    for (int k = 1; k <= n; ++k)
      for (int i = 0; i <= n - k; ++i)
        for (std::size_t x = 0; x < 4; ++x) at(i)[x] = s * at(i)[x] + t * at(i + 1)[x];
  };
  if (b != 0) {
    left(Interval(b));                       // [0, b]
    right(Interval(a) / Interval(b));        // its [a/b, 1] = [a, b]
  } else {
    right(Interval(a));                      // [a, 1]
    left(-Interval(a) / (Interval(1.0) - Interval(a)));  // its [0, (0 − a)/(1 − a)] = [a, 0]
  }
}

// The same for 0 ≤ a < b ≤ 1 (every de Casteljau weight in [0,1]): ranges in upward rounding,
// lower bounds by negation, as in evaluate's fast path — the general interval products of cutTo
// cost several times more.
void cutToUnit(std::array<Interval, 4>* c, int n, int stride, double a, double b) {
  const auto at = [&](int i) -> std::array<Interval, 4>& { return c[static_cast<std::ptrdiff_t>(i) * stride]; };
  Range r[kMaxDegree + 1][4];
  for (int i = 0; i <= n; ++i)
    for (std::size_t x = 0; x < 4; ++x) r[i][x] = {at(i)[x].lo(), at(i)[x].hi()};
  {
    UpwardRounding up;
    // w·x for a weight w ∈ [wl, wh] ⊂ [0, 1] and a range x of any sign.
    const auto scale = [](const Range& x, double wl, double wh) {
      return Range{x.lo >= 0 ? mulDown(x.lo, wl) : mulDown(x.lo, wh), x.hi >= 0 ? x.hi * wh : x.hi * wl};
    };
    const auto mix = [&](const Range& p, double sl, double sh, const Range& q, double tl, double th) {
      const Range x = scale(p, sl, sh), y = scale(q, tl, th);
      return Range{addDown(x.lo, y.lo), x.hi + y.hi};
    };
    // Left part [0, b]: t = b exactly, s = 1 − b enclosed.
    const double tb = b, sbl = -(b - 1.0), sbh = 1.0 - b;
    for (int k = 1; k <= n; ++k)
      for (int i = n; i >= k; --i)
        for (std::size_t x = 0; x < 4; ++x) r[i][x] = mix(r[i - 1][x], sbl, sbh, r[i][x], tb, tb);
    // Right part [a/b, 1] of it: t = a/b and s = 1 − t enclosed.
    const double tl = -((-a) / b), th = a / b;
    const double sl = -(th - 1.0), sh = 1.0 - tl;
    for (int k = 1; k <= n; ++k)
      for (int i = 0; i <= n - k; ++i)
        for (std::size_t x = 0; x < 4; ++x) r[i][x] = mix(r[i][x], sl < 0 ? 0.0 : sl, sh, r[i + 1][x], tl < 0 ? 0.0 : tl, th);
  }
  for (int i = 0; i <= n; ++i)
    for (std::size_t x = 0; x < 4; ++x) at(i)[x] = Interval(r[i][x].lo, r[i][x].hi);
}

void hullInto(std::array<Interval, 4>& acc, const std::array<Interval, 4>& x, bool first) {
  for (std::size_t c = 0; c < 4; ++c) acc[c] = first ? x[c] : hull(acc[c], x[c]);
}

}  // namespace

HomogeneousJet2 IntervalNet::enclose2(double u0, double u1, double v0, double v1) const {
  std::vector<std::array<Interval, 4>> n = h_;
  const int stride = q_ + 1;
  const bool unitU = u0 >= 0 && u1 <= 1 && u0 < u1, unitV = v0 >= 0 && v1 <= 1 && v0 < v1;
  for (int j = 0; j <= q_; ++j) (unitU ? cutToUnit : cutTo)(&n[static_cast<std::size_t>(j)], p_, stride, u0, u1);
  for (int i = 0; i <= p_; ++i) (unitV ? cutToUnit : cutTo)(&n[static_cast<std::size_t>(i * stride)], q_, 1, v0, v1);
  const auto N = [&](int i, int j) -> const std::array<Interval, 4>& { return n[static_cast<std::size_t>(i * stride + j)]; };
  const Interval wu = Interval(u1) - Interval(u0), wv = Interval(v1) - Interval(v0);
  HomogeneousJet2 jet;
  bool f0 = true, fu = true, fv = true, fuu = true, fuv = true, fvv = true;
  for (int i = 0; i <= p_; ++i)
    for (int j = 0; j <= q_; ++j) {
      hullInto(jet.h, N(i, j), f0);
      f0 = false;
      std::array<Interval, 4> d;
      if (i < p_) {
        for (std::size_t c = 0; c < 4; ++c) d[c] = Interval(p_) * (N(i + 1, j)[c] - N(i, j)[c]);
        hullInto(jet.hu, d, fu);
        fu = false;
      }
      if (j < q_) {
        for (std::size_t c = 0; c < 4; ++c) d[c] = Interval(q_) * (N(i, j + 1)[c] - N(i, j)[c]);
        hullInto(jet.hv, d, fv);
        fv = false;
      }
      if (i + 1 < p_) {
        for (std::size_t c = 0; c < 4; ++c)
          d[c] = Interval(p_ * (p_ - 1)) * (N(i + 2, j)[c] - Interval(2.0) * N(i + 1, j)[c] + N(i, j)[c]);
        hullInto(jet.huu, d, fuu);
        fuu = false;
      }
      if (i < p_ && j < q_) {
        for (std::size_t c = 0; c < 4; ++c)
          d[c] = Interval(p_ * q_) * (N(i + 1, j + 1)[c] - N(i + 1, j)[c] - N(i, j + 1)[c] + N(i, j)[c]);
        hullInto(jet.huv, d, fuv);
        fuv = false;
      }
      if (j + 1 < q_) {
        for (std::size_t c = 0; c < 4; ++c)
          d[c] = Interval(q_ * (q_ - 1)) * (N(i, j + 2)[c] - Interval(2.0) * N(i, j + 1)[c] + N(i, j)[c]);
        hullInto(jet.hvv, d, fvv);
        fvv = false;
      }
    }
  for (std::size_t c = 0; c < 4; ++c) {
    jet.hu[c] /= wu;
    jet.hv[c] /= wv;
    jet.huu[c] /= sqr(wu);
    jet.huv[c] /= wu * wv;
    jet.hvv[c] /= sqr(wv);
  }
  return jet;
}

Interval IntervalNet::weight(const Interval& u, const Interval& v) const {
  Interval bu[kMaxDegree + 1], bv[kMaxDegree + 1];
  bernstein(p_, u, bu);
  bernstein(q_, v, bv);
  Interval w;
  for (int i = 0; i <= p_; ++i)
    for (int j = 0; j <= q_; ++j) w += h_[static_cast<std::size_t>(i * (q_ + 1) + j)][3] * (bu[i] * bv[j]);
  return w;
}

HomogeneousJet2 jetOver(const IntervalNet& net, const Interval& u, const Interval& v) {
  HomogeneousJet2 sums = net.evaluate2(u, v);
  if (!(u.lo() < u.hi() && v.lo() < v.hi())) return sums;
  const HomogeneousJet2 cut = net.enclose2(u.lo(), u.hi(), v.lo(), v.hi());
  const auto meet = [](std::array<Interval, 4>& a, const std::array<Interval, 4>& b) {
    for (std::size_t c = 0; c < 4; ++c) {
      const Interval both = intersect(a[c], b[c]);
      a[c] = both.isEmpty() ? b[c] : both;
    }
  };
  meet(sums.h, cut.h);
  meet(sums.hu, cut.hu);
  meet(sums.hv, cut.hv);
  meet(sums.huu, cut.huu);
  meet(sums.huv, cut.huv);
  meet(sums.hvv, cut.hvv);
  return sums;
}

}  // namespace zonotrace::certify
