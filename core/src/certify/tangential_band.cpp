// Second-order band around a tangential curve (see tangential_band.hpp for the derivation).
#include "zonotrace/certify/tangential_band.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "certify/interval_net.hpp"

namespace zonotrace::certify {
namespace {

using I = Interval;
using V3 = std::array<I, 3>;
constexpr double kEps = std::numeric_limits<double>::epsilon();

I dotF(const Vec3& e, const V3& v) { return I(e[0]) * v[0] + I(e[1]) * v[1] + I(e[2]) * v[2]; }

Vec3 midOf(const V3& v) { return {v[0].mid(), v[1].mid(), v[2].mid()}; }

double norm3(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

Vec3 cross3(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// S and its first partials of a patch over a box from the homogeneous jet (w > 0 checked).
bool cartesian(const HomogeneousJet2& j, V3& s, V3& su, V3& sv) {
  const I w = j.h[3];
  if (!(w.lo() > 0)) return false;
  const I w2 = sqr(w);
  for (std::size_t c = 0; c < 3; ++c) {
    s[c] = j.h[c] / w;
    su[c] = (j.hu[c] * w - j.h[c] * j.hu[3]) / w2;
    sv[c] = (j.hv[c] * w - j.h[c] * j.hv[3]) / w2;
  }
  return true;
}

}  // namespace

// A band proven with one patch's parameters as x (the other's follow, y ≈ y* + D·Δx).
struct BandState {
  // The patch carrying the band's parameters and the other, both translated by −origin (a point
  // near the band: translation leaves F̃ unchanged and makes its enclosures tight, interval_net.hpp).
  std::shared_ptr<const IntervalNet> xNet, yNet;
  const IntervalNet* x = nullptr;
  const IntervalNet* y = nullptr;
  Vec3 origin{};
  bool xIsA = true;
  std::array<double, 4> base{};   // (x, y) order
  double lo[4]{}, hi[4]{};        // the 4D box the band was proven over ((x, y) order)
  double D[2][2]{};               // the split Δy = D·Δx + z ...
  Interval z[2];                  // ... and z's proven range
  double hullLo[4]{}, hullHi[4]{};  // Q, the hull of the box and the base point ...
  Interval H[3][4][4];            // ... and F̃'s Hessians over it (valid over any box inside Q)
  double p1[2]{}, p2[2]{};
  double alphaLo = 0, betaMag = 0, gammaMag = 0, rho = 0, aMag = 0;
  V3 l1{}, l2{};  // DS_A·p1, DS_A·p2 over the region holding the band

  // Upper bound of A(|b|) (header), capped by the pair's own extent across.
  double across(double bMag) const {
    const I bb(bMag);
    const I num = I(betaMag) * bb + sqrt(sqr(I(betaMag) * bb) + I(alphaLo) * (I(gammaMag) * sqr(bb) + I(rho)));
    return std::min((num / I(alphaLo)).hi(), aMag);
  }
};

namespace {
// The jets both orientations share: at the base point and over the hull of box and base point.
struct PairJets {
  HomogeneousJet2 pointX, pointY, hullX, hullY;
};
// The jets of x's and y's nets at q and over the hull of the box [lo, hi] and q (both 4D, in
// the order x, y).
PairJets jetsAround(const IntervalNet& x, const IntervalNet& y, const double lo[4], const double hi[4],
                    const std::array<double, 4>& q) {
  const auto hullOf = [&](int k) { return I(std::min(lo[k], q[static_cast<std::size_t>(k)]), std::max(hi[k], q[static_cast<std::size_t>(k)])); };
  return {x.evaluate2(I(q[0]), I(q[1])), y.evaluate2(I(q[2]), I(q[3])), jetOver(x, hullOf(0), hullOf(1)),
          jetOver(y, hullOf(2), hullOf(3))};
}
using NetPtr = std::shared_ptr<const IntervalNet>;
TangentialBand prepareOriented(BandState& m, const NetPtr& netX, const NetPtr& netY, const Vec3& origin, bool xIsA,
                               const PairJets& jets, const double lo[4], const double hi[4],
                               const std::array<double, 4>& q, const BandState* parent = nullptr);
}  // namespace

struct TangentialBandCertifier::Impl {
  BezierPatch a, b;
  Impl(const BezierPatch& A, const BezierPatch& B) : a(A), b(B) {}
};

TangentialBandCertifier::TangentialBandCertifier(const BezierPatch& a, const BezierPatch& b)
    : impl_(std::make_unique<Impl>(a, b)) {}
TangentialBandCertifier::~TangentialBandCertifier() = default;

// Either patch may carry x: the cubic terms of the bound carry the following patch's normal
// curvature (C = Dᵀ·n·S_y'' for polynomial patches), so a plane following makes them vanish.
// Both are tried; the thinner band is kept.
TangentialBand TangentialBandCertifier::prepare(const BoxPair& pair, const std::array<double, 4>& q,
                                                double goodEnough) const {
  const Impl& im = *impl_;
  const double loAB[4] = {pair.a.u0, pair.a.v0, pair.b.u0, pair.b.v0}, hiAB[4] = {pair.a.u1, pair.a.v1, pair.b.u1, pair.b.v1};
  const double loBA[4] = {pair.b.u0, pair.b.v0, pair.a.u0, pair.a.v0}, hiBA[4] = {pair.b.u1, pair.b.v1, pair.a.u1, pair.a.v1};
  for (double x : q)
    if (!std::isfinite(x)) {
      TangentialBand none;
      none.why = "base point not finite";
      return none;
    }
  Vec3 origin = im.a.evaluate(q[0], q[1]);  // any origin is sound; one near the band is tight
  for (double x : origin)
    if (!std::isfinite(x)) origin = {0, 0, 0};
  const NetPtr na = std::make_shared<const IntervalNet>(im.a, origin), nb = std::make_shared<const IntervalNet>(im.b, origin);
  PairJets ab = jetsAround(*na, *nb, loAB, hiAB, q);
  auto sa = std::make_shared<BandState>(), sb = std::make_shared<BandState>();
  TangentialBand ba = prepareOriented(*sa, na, nb, origin, true, ab, loAB, hiAB, q);
  ba.state = sa;
  if (ba.valid && (ba.empty || ba.halfWidth3D <= goodEnough)) return ba;
  std::swap(ab.pointX, ab.pointY);
  std::swap(ab.hullX, ab.hullY);
  TangentialBand bb = prepareOriented(*sb, nb, na, origin, false, ab, loBA, hiBA, {q[2], q[3], q[0], q[1]});
  bb.state = sb;
  if (bb.valid && bb.empty) return bb;
  if (!ba.valid && !bb.valid) ba.alphaSpread = std::min(ba.alphaSpread, bb.alphaSpread);
  return bb.valid && (!ba.valid || bb.halfWidth3D < ba.halfWidth3D) ? bb : ba;
}

namespace {

TangentialBand prepareOriented(BandState& m, const NetPtr& netX, const NetPtr& netY, const Vec3& origin, bool xIsA,
                               const PairJets& jets, const double lo[4], const double hi[4],
                               const std::array<double, 4>& q, const BandState* parent) {
  TangentialBand band;
  m.xNet = netX;
  m.yNet = netY;
  m.x = netX.get();
  m.y = netY.get();
  m.origin = origin;
  m.xIsA = xIsA;
  for (int k = 0; k < 4; ++k) m.lo[k] = lo[k], m.hi[k] = hi[k];
  const auto fail = [&](const char* why) {
    band.valid = false;
    band.why = why;
    return band;
  };
  I delta[4];
  for (int k = 0; k < 4; ++k) delta[k] = I(lo[k], hi[k]) - I(q[static_cast<std::size_t>(k)]);  // Δ over the pair (solutions lie in it)

  // Value and Jacobian of F̃ at q* (point intervals: only rounding).
  const HomogeneousJet2& pa = jets.pointX;
  const HomogeneousJet2& pb = jets.pointY;
  V3 f0, ju, jv, js, jt;
  for (std::size_t c = 0; c < 3; ++c) {
    f0[c] = pa.h[c] * pb.h[3] - pb.h[c] * pa.h[3];
    ju[c] = pa.hu[c] * pb.h[3] - pb.h[c] * pa.hu[3];
    jv[c] = pa.hv[c] * pb.h[3] - pb.h[c] * pa.hv[3];
    js[c] = pa.h[c] * pb.hu[3] - pb.hu[c] * pa.h[3];
    jt[c] = pa.h[c] * pb.hv[3] - pb.hv[c] * pa.h[3];
  }

  // Hessians of the three components of F̃ over the hull Q (indices u, v, s, t).
  const HomogeneousJet2& ja = jets.hullX;
  const HomogeneousJet2& jb = jets.hullY;
  const std::array<Interval, 4>* dA[2] = {&ja.hu, &ja.hv};
  const std::array<Interval, 4>* dB[2] = {&jb.hu, &jb.hv};
  const std::array<Interval, 4>* ddA[2][2] = {{&ja.huu, &ja.huv}, {&ja.huv, &ja.hvv}};
  const std::array<Interval, 4>* ddB[2][2] = {{&jb.huu, &jb.huv}, {&jb.huv, &jb.hvv}};
  I H[3][4][4];
  for (std::size_t c = 0; c < 3; ++c) {
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        H[c][i][j] = (*ddA[i][j])[c] * jb.h[3] - jb.h[c] * (*ddA[i][j])[3];
        H[c][2 + i][2 + j] = ja.h[c] * (*ddB[i][j])[3] - (*ddB[i][j])[c] * ja.h[3];
        H[c][i][2 + j] = (*dA[i])[c] * (*dB[j])[3] - (*dB[j])[c] * (*dA[i])[3];
        H[c][2 + j][i] = H[c][i][2 + j];
      }
  }
  // A parent band's Hessians hold over this hull too when it lies inside the parent's: the
  // intersection of the two enclosures is one. (On a box much smaller than the parent's, the cut
  // net's rounding, amplified by 1/width², makes the fresh enclosure the wider of the two.)
  bool inside = parent != nullptr;
  for (int k = 0; k < 4; ++k) {
    m.hullLo[k] = std::min(lo[k], q[static_cast<std::size_t>(k)]);
    m.hullHi[k] = std::max(hi[k], q[static_cast<std::size_t>(k)]);
    if (parent != nullptr) inside = inside && m.hullLo[k] >= parent->hullLo[k] && m.hullHi[k] <= parent->hullHi[k];
  }
  for (std::size_t c = 0; c < 3; ++c)
    for (int k = 0; k < 4; ++k)
      for (int l = 0; l < 4; ++l) {
        if (inside) {
          const I both = intersect(H[c][k][l], parent->H[c][k][l]);
          if (!both.isEmpty()) H[c][k][l] = both;
        }
        m.H[c][k][l] = H[c][k][l];
      }

  // Frame: n ⟂ B's tangent columns at q*, E ⟂ n.
  Vec3 n = cross3(midOf(js), midOf(jt));
  const double nn = norm3(n);
  if (!(nn > 0) || !std::isfinite(nn)) return fail("no normal at the base point");
  for (double& x : n) x /= nn;
  const Vec3 helper = std::fabs(n[0]) < 0.6 ? Vec3{1, 0, 0} : (std::fabs(n[1]) < 0.6 ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
  Vec3 e1 = cross3(n, helper);
  const double ne1 = norm3(e1);
  for (double& x : e1) x /= ne1;
  const Vec3 e2 = cross3(n, e1);
  const Vec3 E[2] = {e1, e2};

  // (1) tangential rows.
  I G[2][2], JxE[2][2];
  for (int i = 0; i < 2; ++i) {
    G[i][0] = dotF(E[i], js);
    G[i][1] = dotF(E[i], jt);
    JxE[i][0] = dotF(E[i], ju);
    JxE[i][1] = dotF(E[i], jv);
  }
  const double g00 = G[0][0].mid(), g01 = G[0][1].mid(), g10 = G[1][0].mid(), g11 = G[1][1].mid();
  const double gdet = g00 * g11 - g01 * g10;
  if (!(std::fabs(gdet) > 0) || !std::isfinite(gdet)) return fail("B's tangent map singular");
  const double gi[2][2] = {{g11 / gdet, -g01 / gdet}, {-g10 / gdet, g00 / gdet}};
  double D[2][2];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) m.D[i][j] = D[i][j] = -(gi[i][0] * JxE[0][j].mid() + gi[i][1] * JxE[1][j].mid());
  I R1[2][2];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) R1[i][j] = JxE[i][j] + G[i][0] * I(D[0][j]) + G[i][1] * I(D[1][j]);
  const I det = G[0][0] * G[1][1] - G[0][1] * G[1][0];
  if (det.lo() <= 0 && det.hi() >= 0) return fail("B's tangent map not proven regular");
  const I Ginv[2][2] = {{G[1][1] / det, -G[0][1] / det}, {-G[1][0] / det, G[0][0] / det}};

  I dhd[3];
  for (std::size_t c = 0; c < 3; ++c) {
    I s;
    for (int k = 0; k < 4; ++k) {
      s += sqr(delta[k]) * H[c][k][k];
      for (int l = k + 1; l < 4; ++l) s += I(2.0) * delta[k] * delta[l] * H[c][k][l];
    }
    dhd[c] = s;
  }
  const V3 dhdv{dhd[0], dhd[1], dhd[2]};
  I t[2];
  for (int i = 0; i < 2; ++i)
    t[i] = dotF(E[i], f0) + R1[i][0] * delta[0] + R1[i][1] * delta[1] + I(0.5) * dotF(E[i], dhdv);
  I z[2];
  for (int i = 0; i < 2; ++i) {
    const I fromRows = -(Ginv[i][0] * t[0] + Ginv[i][1] * t[1]);
    const I fromBox = delta[2 + i] - (I(D[i][0]) * delta[0] + I(D[i][1]) * delta[1]);
    m.z[i] = z[i] = intersect(fromRows, fromBox);
    if (z[i].isEmpty()) {
      band.valid = true;
      band.empty = true;
      return band;
    }
  }

  // (2) normal row.
  I Hn[4][4];
  for (int k = 0; k < 4; ++k)
    for (int l = 0; l < 4; ++l) Hn[k][l] = I(n[0]) * H[0][k][l] + I(n[1]) * H[1][k][l] + I(n[2]) * H[2][k][l];
  const double K[4][2] = {{1, 0}, {0, 1}, {D[0][0], D[0][1]}, {D[1][0], D[1][1]}};
  I HK[4][2], M[2][2], C[2][2];
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 2; ++j) {
      I s;
      for (int l = 0; l < 4; ++l) s += Hn[k][l] * I(K[l][j]);
      HK[k][j] = s;
    }
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      I s, c;
      for (int k = 0; k < 4; ++k) {
        s += I(K[k][i]) * HK[k][j];
        c += I(K[k][i]) * Hn[k][2 + j];
      }
      M[i][j] = s;
      C[i][j] = c;
    }
  const I cv[2] = {dotF(n, js), dotF(n, jt)};
  const I r[2] = {dotF(n, ju) + I(D[0][0]) * cv[0] + I(D[1][0]) * cv[1], dotF(n, jv) + I(D[0][1]) * cv[0] + I(D[1][1]) * cv[1]};
  I rhs = I(-2.0) * (dotF(n, f0) + r[0] * delta[0] + r[1] * delta[1] + cv[0] * z[0] + cv[1] * z[1]);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) rhs -= I(2.0) * delta[i] * C[i][j] * z[j] + z[i] * Hn[2 + i][2 + j] * z[j];
  m.rho = rhs.mag();
  if (!std::isfinite(m.rho)) return fail("normal row unbounded");

  // Eigenframe of mid(M): p1 across the curve (|λ| large), p2 along it.
  const double m00 = M[0][0].mid(), m01 = 0.5 * (M[0][1].mid() + M[1][0].mid()), m11 = M[1][1].mid();
  const double th = 0.5 * std::atan2(2 * m01, m00 - m11);
  const double ce = std::cos(th), se = std::sin(th);
  const double le = m00 * ce * ce + 2 * m01 * ce * se + m11 * se * se;
  const double lf = m00 * se * se - 2 * m01 * ce * se + m11 * ce * ce;
  if (std::fabs(le) >= std::fabs(lf)) {
    m.p1[0] = ce, m.p1[1] = se, m.p2[0] = -se, m.p2[1] = ce;
  } else {
    m.p1[0] = -se, m.p1[1] = ce, m.p2[0] = ce, m.p2[1] = se;
  }
  const I pdet = I(m.p1[0]) * I(m.p2[1]) - I(m.p2[0]) * I(m.p1[1]);
  if (pdet.lo() <= 0 && pdet.hi() >= 0) return fail("eigenframe degenerate");
  const I aRange = (I(m.p2[1]) * delta[0] - I(m.p2[0]) * delta[1]) / pdet;
  I bRange = (I(m.p1[0]) * delta[1] - I(m.p1[1]) * delta[0]) / pdet;
  const auto quad = [&](const double* x, const double* y) {
    I s;
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) s += I(x[i]) * M[i][j] * I(y[j]);
    return s;
  };
  const I alpha = quad(m.p1, m.p1), beta = intersect(quad(m.p1, m.p2), quad(m.p2, m.p1)), gamma = quad(m.p2, m.p2);
  if (alpha.lo() <= 0 && alpha.hi() >= 0) {
    band.alphaSpread = alpha.rad() / std::fabs(alpha.mid());
    return fail("curvature across the curve not proven nonzero");
  }
  m.alphaLo = alpha.mig();
  m.betaMag = beta.isEmpty() ? quad(m.p1, m.p2).mag() : beta.mag();
  m.gammaMag = gamma.mag();
  m.aMag = aRange.mag();
  m.base = q;
  // Where M is definite (an isolated touching point: the relative curvature is nonzero along
  // the curve's direction too), the quadratic form also bounds b: with α, γ of one sign and
  // |β| ≤ β̄, |α a² + 2βab + γb²| ≥ α̲a² − 2β̄|a||b| + γ̲b² ≥ (γ̲ − β̄²/α̲) b² (the minimum over
  // |a|), so |b| ≤ √(ρ / (γ̲ − β̄²/α̲)) and the band is a disc of radius ~√(ρ/λ) around x*.
  if (!(gamma.lo() <= 0 && gamma.hi() >= 0) && (gamma.lo() > 0) == (alpha.lo() > 0)) {
    const I den = I(gamma.mig()) - sqr(I(m.betaMag)) / I(m.alphaLo);
    if (den.lo() > 0) {
      const double bMax = sqrt(I(m.rho) / I(den.lo())).hi();
      bRange = intersect(bRange, I(-bMax, bMax));
      if (bRange.isEmpty()) {
        band.valid = true;
        band.empty = true;
        return band;
      }
    }
  }
  double aMax = m.across(bRange.mag());
  if (!std::isfinite(aMax)) return fail("band unbounded");
  // The band's part inside the box bounds b: Δx = a p1 + b p2 ∈ the x box − x*, and Δy =
  // D·Δx + z = (D p1) a + (D p2) b + z ∈ the y box − y*, with |a| ≤ aMax. (The box's own extent
  // along p2 is larger where the curve leaves it obliquely, e.g. through the domain's edge.)
  for (int i = 0; i < 2; ++i) {
    if (m.p2[i] == 0) continue;
    const I fromX = (delta[i] - I(m.p1[i]) * I(-aMax, aMax)) / I(m.p2[i]);
    bRange = intersect(bRange, fromX);
    if (bRange.isEmpty()) {
      band.valid = true;
      band.empty = true;
      return band;
    }
  }
  for (int i = 0; i < 2; ++i) {
    const I dp1 = I(D[i][0]) * I(m.p1[0]) + I(D[i][1]) * I(m.p1[1]);
    const I dp2 = I(D[i][0]) * I(m.p2[0]) + I(D[i][1]) * I(m.p2[1]);
    if (dp2.lo() <= 0 && dp2.hi() >= 0) continue;
    const I fromB = (delta[2 + i] - z[i] - dp1 * I(-aMax, aMax)) / dp2;
    bRange = intersect(bRange, fromB);
    if (bRange.isEmpty()) {
      band.valid = true;
      band.empty = true;
      return band;
    }
  }
  aMax = m.across(bRange.mag());

  // DS_A along p1 and p2 over a box holding the band and A's box (the mean-value form of piece()).
  I region[2];
  for (int i = 0; i < 2; ++i) {
    const I x = I(q[static_cast<std::size_t>(i)]) + I(-aMax, aMax) * I(m.p1[i]) + bRange * I(m.p2[i]);
    region[i] = hull(x, I(lo[i], hi[i]));
  }
  V3 s, su, sv;
  if (!cartesian(jetOver(*netX, region[0], region[1]), s, su, sv)) return fail("weight of A not proven positive");
  Vec3 l1mag{};
  for (std::size_t c = 0; c < 3; ++c) {
    m.l1[c] = su[c] * I(m.p1[0]) + sv[c] * I(m.p1[1]);
    m.l2[c] = su[c] * I(m.p2[0]) + sv[c] * I(m.p2[1]);
    l1mag[c] = m.l1[c].mag();
  }
  band.valid = true;
  band.alpha = m.alphaLo;
  band.beta = m.betaMag;
  band.gamma = m.gammaMag;
  band.rho = m.rho;
  band.bLo = bRange.lo();
  band.bHi = bRange.hi();
  band.halfWidth3D = aMax * norm3(l1mag) * (1 + 4 * kEps);
  return band;
}

}  // namespace

// The part b ∈ [b0, b1] of a band lies in x* + [−A, A]·p1 + [b0, b1]·p2 (A = A(max |b|)), and the
// other patch's parameters in y* + D·Δx + z there: a 4D box (cut to the band's own), over which a
// new band is proven around a base point on the curve there. Its frame follows the curve's local
// direction and its Hessians are taken over the small box only, so where the curve bends in the
// parameter plane (γ̄ grows with the curvature times the box's extent across) the sub-band is
// thinner than its parent's part by about (parent length / part length)^1.5.
namespace {
bool partBox(const BandState& m, double b0, double b1, double lo[4], double hi[4]) {
  const double ak = m.across(std::max(std::fabs(b0), std::fabs(b1)));
  const I aI(-ak, ak), bI(b0, b1);
  for (int i = 0; i < 2; ++i) {
    const std::size_t si = static_cast<std::size_t>(i);
    const I x = intersect(I(m.base[si]) + aI * I(m.p1[i]) + bI * I(m.p2[i]), I(m.lo[i], m.hi[i]));
    const I dp1 = I(m.D[i][0]) * I(m.p1[0]) + I(m.D[i][1]) * I(m.p1[1]);
    const I dp2 = I(m.D[i][0]) * I(m.p2[0]) + I(m.D[i][1]) * I(m.p2[1]);
    const I y = intersect(I(m.base[si + 2]) + dp1 * aI + dp2 * bI + m.z[i], I(m.lo[i + 2], m.hi[i + 2]));
    if (x.isEmpty() || y.isEmpty()) return false;
    lo[i] = x.lo(), hi[i] = x.hi(), lo[i + 2] = y.lo(), hi[i + 2] = y.hi();
  }
  return true;
}
}  // namespace

std::array<double, 4> TangentialBandCertifier::pieceStart(const TangentialBand& band, double b0, double b1) const {
  const BandState& m = *band.state;
  const double bm = 0.5 * (b0 + b1);
  std::array<double, 4> xy{};
  for (int i = 0; i < 2; ++i) {
    const std::size_t si = static_cast<std::size_t>(i);
    xy[si] = m.base[si] + bm * m.p2[i];
    xy[si + 2] = m.base[si + 2] + bm * (m.D[i][0] * m.p2[0] + m.D[i][1] * m.p2[1]);
  }
  if (m.xIsA) return xy;
  return {xy[2], xy[3], xy[0], xy[1]};
}

TangentialBand TangentialBandCertifier::refine(const TangentialBand& band, double b0, double b1,
                                               const std::array<double, 4>& baseAB) const {
  const BandState& m = *band.state;
  TangentialBand sub;
  double lo[4], hi[4];
  if (!partBox(m, b0, b1, lo, hi)) {
    sub.valid = sub.empty = true;
    return sub;
  }
  std::array<double, 4> q = m.xIsA ? baseAB : std::array<double, 4>{baseAB[2], baseAB[3], baseAB[0], baseAB[1]};
  for (double x : q)
    if (!std::isfinite(x)) {
      sub.why = "base point not finite";
      return sub;
    }

  const PairJets jets = jetsAround(*m.x, *m.y, lo, hi, q);
  auto st = std::make_shared<BandState>();
  sub = prepareOriented(*st, m.xNet, m.yNet, m.origin, m.xIsA, jets, lo, hi, q, &m);
  sub.state = st;
  return sub;
}

BandPiece TangentialBandCertifier::piece(const TangentialBand& band, double b0, double b1) const {
  const BandState& m = *band.state;
  const double bm = 0.5 * (b0 + b1);
  const double hb = std::max((I(b1) - I(bm)).hi(), (I(bm) - I(b0)).hi());
  const double ak = m.across(std::max(std::fabs(b0), std::fabs(b1)));
  I c[2];
  for (int i = 0; i < 2; ++i) c[i] = I(m.base[static_cast<std::size_t>(i)]) + I(bm) * I(m.p2[i]);
  V3 s, su, sv;
  BandPiece p;
  // C is a box of a few ulps: the Bernstein sums are as tight as a cut net there, and cheaper.
  const HomogeneousJet jc = m.x->evaluate(c[0], c[1]);
  if (!cartesian(HomogeneousJet2{jc.h, jc.hu, jc.hv, {}, {}, {}}, s, su, sv)) {
    const double inf = std::numeric_limits<double>::infinity();
    p.radius = {inf, inf, inf};
    return p;
  }
  for (std::size_t k = 0; k < 3; ++k) {
    const I world = s[k] + I(m.origin[k]);  // the nets are translated by −origin
    p.centre[k] = world.mid();
    const double m1 = m.l1[k].mid(), m2 = m.l2[k].mid();
    p.g1[k] = ak * m1;
    p.g2[k] = hb * m2;
    p.radius[k] = (I(world.rad()) + I(ak) * I(m.l1[k].rad()) + I(hb) * I(m.l2[k].rad())).hi() +
                  2 * kEps * (std::fabs(p.g1[k]) + std::fabs(p.g2[k]));
  }
  return p;
}

}  // namespace zonotrace::certify
