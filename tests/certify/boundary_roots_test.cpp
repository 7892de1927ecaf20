// The certified boundary crossings (certify/) against independent truth:
//  - IntervalNet encloses the homogeneous patch and its partial derivatives, checked against
//    long-double de Casteljau at random points of random boxes (inside [0,1]² and straddling it);
//  - BoundaryRootFinder finds exactly the crossings of a box pair's boundary by the intersection
//    of two planes written as Bézier patches (the 4D intersection is a straight line, so the
//    crossings of any box are computed exactly by slab clipping), at natural and elevated degree.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "certify/interval_net.hpp"
#include "zonotrace/certify/boundary_roots.hpp"
#include "zonotrace/patch/case_file.hpp"

namespace zonotrace {
namespace {

using LD = long double;

// B_0^n(t) .. B_n^n(t) in long double, any real t (products, no pow of a negative base); none
// for n < 0.
void bernsteinLD(int n, LD t, std::vector<LD>& b) {
  b.assign(static_cast<std::size_t>(std::max(n, 0) + 1), 0);
  if (n < 0) return;
  for (int i = 0; i <= n; ++i) {
    LD c = 1;
    for (int k = 1; k <= i; ++k) c = c * (n - i + k) / k;
    LD x = c;
    for (int k = 0; k < i; ++k) x *= t;
    for (int k = i; k < n; ++k) x *= 1 - t;
    b[static_cast<std::size_t>(i)] = x;
  }
}

// Homogeneous value and partials in long double by de Casteljau on the net and its hodographs.
void referenceJet(const BezierPatch& P, LD u, LD v, LD h[4], LD hu[4], LD hv[4]) {
  const int p = P.degreeU(), q = P.degreeV();
  const auto bern = bernsteinLD;
  std::vector<LD> bu, bv, bu1, bv1;
  bern(p, u, bu);
  bern(q, v, bv);
  bern(p - 1, u, bu1);
  bern(q - 1, v, bv1);
  auto H = [&](int i, int j, int c) -> LD {
    const LD w = P.weight(i, j);
    return c == 3 ? w : w * static_cast<LD>(P.point(i, j)[static_cast<std::size_t>(c)]);
  };
  for (int c = 0; c < 4; ++c) {
    h[c] = hu[c] = hv[c] = 0;
    for (int i = 0; i <= p; ++i)
      for (int j = 0; j <= q; ++j) h[c] += H(i, j, c) * bu[static_cast<std::size_t>(i)] * bv[static_cast<std::size_t>(j)];
    for (int i = 0; i < p; ++i)
      for (int j = 0; j <= q; ++j)
        hu[c] += p * (H(i + 1, j, c) - H(i, j, c)) * bu1[static_cast<std::size_t>(i)] * bv[static_cast<std::size_t>(j)];
    for (int i = 0; i <= p; ++i)
      for (int j = 0; j < q; ++j)
        hv[c] += q * (H(i, j + 1, c) - H(i, j, c)) * bu[static_cast<std::size_t>(i)] * bv1[static_cast<std::size_t>(j)];
  }
}

BezierPatch randomPatch(std::mt19937_64& rng, bool rational) {
  std::uniform_int_distribution<int> deg(1, 6);
  std::uniform_real_distribution<double> x(-3, 3), w(0.3, 3);
  const int p = deg(rng), q = deg(rng);
  std::vector<Vec3> pts;
  std::vector<double> ws;
  for (int i = 0; i < (p + 1) * (q + 1); ++i) {
    pts.push_back({x(rng), x(rng), x(rng)});
    if (rational) ws.push_back(w(rng));
  }
  return BezierPatch(p, q, pts, ws);
}

bool contains(const Interval& x, LD v) {
  // The reference is long double; allow its own rounding (relative 1e-17 of the magnitude).
  const LD slack = 1e-17L * (std::fabs(v) + 1);
  return static_cast<LD>(x.lo()) <= v + slack && v - slack <= static_cast<LD>(x.hi());
}

TEST(IntervalNet, EnclosesValueAndDerivativesOverRandomBoxes) {
  std::mt19937_64 rng(20261214);
  std::uniform_real_distribution<double> t(0, 1), wlog(-12, 0);
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const BezierPatch P = randomPatch(rng, trial % 2 == 1);
    const certify::IntervalNet net(P);
    for (int box = 0; box < 10; ++box) {
      // A box of width 10^[-12,0]; every fourth one straddles the domain edge (general path).
      const double wu = std::pow(10.0, wlog(rng)), wv = std::pow(10.0, wlog(rng));
      double u0 = t(rng) * (1 - wu), v0 = t(rng) * (1 - wv);
      if (box % 4 == 3) u0 -= 0.5 * wu;
      const Interval U(u0, u0 + wu), V(v0, v0 + wv);
      const certify::HomogeneousJet jet = net.evaluate(U, V);
      for (int s = 0; s < 8; ++s) {
        // Points of the (double) boxes themselves, ends included.
        const LD fu = s == 0 ? 0 : s == 1 ? 1 : t(rng), fv = s == 2 ? 0 : s == 3 ? 1 : t(rng);
        const LD u = std::min<LD>(U.hi(), U.lo() + (static_cast<LD>(U.hi()) - U.lo()) * fu);
        const LD v = std::min<LD>(V.hi(), V.lo() + (static_cast<LD>(V.hi()) - V.lo()) * fv);
        LD h[4], hu[4], hv[4];
        referenceJet(P, u, v, h, hu, hv);
        for (std::size_t c = 0; c < 4; ++c) {
          ASSERT_TRUE(contains(jet.h[c], h[c])) << "value c=" << c << " trial " << trial;
          ASSERT_TRUE(contains(jet.hu[c], hu[c])) << "du c=" << c << " trial " << trial;
          ASSERT_TRUE(contains(jet.hv[c], hv[c])) << "dv c=" << c << " trial " << trial << " box " << box << " U=[" << U.lo()
                                                  << "," << U.hi() << "] V=[" << V.lo() << "," << V.hi() << "] got [" << jet.hv[c].lo()
                                                  << "," << jet.hv[c].hi() << "] ref " << static_cast<double>(hv[c]) << " deg "
                                                  << P.degreeU() << "," << P.degreeV();
        }
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 300 * 10 * 8);
}

// Second partials in long double (differences of the net, Bernstein sums); any real (u, v).
void referenceSecond(const BezierPatch& P, LD u, LD v, LD huu[4], LD huv[4], LD hvv[4]) {
  const int p = P.degreeU(), q = P.degreeV();
  const auto bern = bernsteinLD;
  std::vector<LD> bu, bv, bu1, bv1, bu2, bv2;
  bern(p, u, bu);
  bern(q, v, bv);
  bern(p - 1, u, bu1);
  bern(q - 1, v, bv1);
  bern(p - 2, u, bu2);
  bern(q - 2, v, bv2);
  auto H = [&](int i, int j, int c) -> LD {
    const LD w = P.weight(i, j);
    return c == 3 ? w : w * static_cast<LD>(P.point(i, j)[static_cast<std::size_t>(c)]);
  };
  for (int c = 0; c < 4; ++c) {
    huu[c] = huv[c] = hvv[c] = 0;
    for (int i = 0; i + 2 <= p; ++i)
      for (int j = 0; j <= q; ++j)
        huu[c] += LD(p) * (p - 1) * (H(i + 2, j, c) - 2 * H(i + 1, j, c) + H(i, j, c)) * bu2[static_cast<std::size_t>(i)] *
                  bv[static_cast<std::size_t>(j)];
    for (int i = 0; i < p; ++i)
      for (int j = 0; j < q; ++j)
        huv[c] += LD(p) * q * (H(i + 1, j + 1, c) - H(i + 1, j, c) - H(i, j + 1, c) + H(i, j, c)) *
                  bu1[static_cast<std::size_t>(i)] * bv1[static_cast<std::size_t>(j)];
    for (int i = 0; i <= p; ++i)
      for (int j = 0; j + 2 <= q; ++j)
        hvv[c] += LD(q) * (q - 1) * (H(i, j + 2, c) - 2 * H(i, j + 1, c) + H(i, j, c)) * bu[static_cast<std::size_t>(i)] *
                  bv2[static_cast<std::size_t>(j)];
  }
}

// enclose2 (the net cut to the box, hull of its differences) and evaluate2 (Bernstein sums) hold
// the value and the first and second partials at every point of random boxes: widths 1e-12–1,
// inside [0,1]², straddling its edges, wholly outside it, and ending at 0 (the cut's other order).
TEST(IntervalNet, SecondOrderJetsEncloseOverRandomBoxes) {
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> t(0, 1), wlog(-12, 0);
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const BezierPatch P = randomPatch(rng, trial % 2 == 1);
    const certify::IntervalNet net(P);
    for (int box = 0; box < 10; ++box) {
      const double wu = std::pow(10.0, wlog(rng)), wv = std::pow(10.0, wlog(rng));
      double u0 = t(rng) * (1 - wu), v0 = t(rng) * (1 - wv);
      if (box % 5 == 1) u0 -= 0.5 * wu;  // straddles u = 0
      if (box % 5 == 2) u0 = -wu;        // ends at u = 0
      if (box % 5 == 3) v0 = 1 + 0.1 * t(rng);  // outside in v
      const double u1 = box % 5 == 2 ? 0.0 : u0 + wu, v1 = v0 + wv;
      if (!(u0 < u1) || !(v0 < v1)) continue;
      const certify::HomogeneousJet2 cut = net.enclose2(u0, u1, v0, v1);
      const certify::HomogeneousJet2 sums = net.evaluate2(Interval(u0, u1), Interval(v0, v1));
      for (int s = 0; s < 6; ++s) {
        const LD fu = s == 0 ? 0 : s == 1 ? 1 : t(rng), fv = s == 2 ? 0 : s == 3 ? 1 : t(rng);
        const LD u = std::min<LD>(u1, u0 + (static_cast<LD>(u1) - u0) * fu);
        const LD v = std::min<LD>(v1, v0 + (static_cast<LD>(v1) - v0) * fv);
        LD h[4], hu[4], hv[4], huu[4], huv[4], hvv[4];
        referenceJet(P, u, v, h, hu, hv);
        referenceSecond(P, u, v, huu, huv, hvv);
        for (const certify::HomogeneousJet2* j : {&cut, &sums}) {
          const char* which = j == &cut ? "enclose2" : "evaluate2";
          for (std::size_t c = 0; c < 4; ++c) {
            ASSERT_TRUE(contains(j->h[c], h[c])) << which << " value c=" << c << " trial " << trial << " box " << box;
            ASSERT_TRUE(contains(j->hu[c], hu[c])) << which << " du c=" << c << " trial " << trial << " box " << box;
            ASSERT_TRUE(contains(j->hv[c], hv[c])) << which << " dv c=" << c << " trial " << trial << " box " << box;
            ASSERT_TRUE(contains(j->huu[c], huu[c])) << which << " duu c=" << c << " trial " << trial << " box " << box;
            ASSERT_TRUE(contains(j->huv[c], huv[c])) << which << " duv c=" << c << " trial " << trial << " box " << box;
            ASSERT_TRUE(contains(j->hvv[c], hvv[c])) << which << " dvv c=" << c << " trial " << trial << " box " << box;
          }
        }
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 300 * 10 * 6 * 9 / 10);
}

// Plane A: (u,v) -> (u, v, 0); plane B: (s,t) -> (s, t, t - alpha - beta s) written at degree
// (1+eu, 1+ev) by exact elevation (affine maps: control points at the equally spaced values).
BezierPatch affinePatch(int p, int q, const std::function<Vec3(double, double)>& f) {
  std::vector<Vec3> pts;
  for (int i = 0; i <= p; ++i)
    for (int j = 0; j <= q; ++j) pts.push_back(f(static_cast<double>(i) / p, static_cast<double>(j) / q));
  return BezierPatch(p, q, pts);
}

TEST(BoundaryRoots, CrossingsOfTwoPlanesMatchTheExactLine) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> t(0, 1), slope(-2, 2);
  int withRoots = 0, total = 0;
  for (int trial = 0; trial < 1200; ++trial) {
    const double alpha = t(rng) * 0.8 - 0.2, beta = slope(rng);
    const int da = 1 + trial % 3, db = 1 + (trial / 3) % 3;
    const BezierPatch A = affinePatch(da, da, [](double u, double v) { return Vec3{u, v, 0}; });
    const BezierPatch B = affinePatch(db, db, [&](double s, double tt) { return Vec3{s, tt, tt - alpha - beta * s}; });
    // The intersection: u = s, v = t = alpha + beta s, s in [0,1] (a segment of a 4D line).
    BoxPair L;
    auto box = [&](double& a0, double& a1) {
      const double w = 0.02 + 0.5 * t(rng);
      a0 = t(rng) * (1 - w);
      a1 = a0 + w;
    };
    box(L.a.u0, L.a.u1);
    box(L.a.v0, L.a.v1);
    box(L.b.u0, L.b.u1);
    box(L.b.v0, L.b.v1);
    if (trial % 2 == 0) {  // B's box near A's, so that the line crosses most boxes
      const double d = 0.2 * (t(rng) - 0.5);
      L.b = L.a;
      L.b.u0 = std::clamp(L.b.u0 + d * L.a.widthU(), 0.0, 1.0);
      L.b.v1 = std::clamp(L.b.v1 - d * L.a.widthV(), L.b.v0 + 1e-3, 1.0);
    }
    // Exact crossings: the line s -> (s, alpha+beta s, s, alpha+beta s) clipped to the box.
    double s0 = std::max(L.a.u0, L.b.u0), s1 = std::min(L.a.u1, L.b.u1);
    const double vlo = std::max(L.a.v0, L.b.v0), vhi = std::min(L.a.v1, L.b.v1);
    if (vlo > vhi) {
      s1 = s0 - 1;  // v = t cannot hold in the box
    } else if (beta != 0) {
      double a = (vlo - alpha) / beta, b = (vhi - alpha) / beta;
      if (a > b) std::swap(a, b);
      s0 = std::max(s0, a);
      s1 = std::min(s1, b);
    } else if (alpha < vlo || alpha > vhi) {
      s1 = s0 - 1;
    }
    const std::size_t expected = s1 > s0 + 1e-9 ? 2 : (s1 < s0 - 1e-9 ? 0 : 99);
    if (expected == 99) continue;  // touching within 1e-9: not a clean test instance
    certify::BoundaryRootFinder finder(A, B);
    const certify::BoundaryRootResult r = finder.find(L, {});
    ++total;
    ASSERT_TRUE(r.certified) << r.why << " trial " << trial;
    ASSERT_EQ(r.roots.size(), expected) << "trial " << trial << " alpha " << alpha << " beta " << beta << " s in [" << s0 << ","
                                        << s1 << "] box a=[" << L.a.u0 << "," << L.a.u1 << "]x[" << L.a.v0 << "," << L.a.v1
                                        << "] b=[" << L.b.u0 << "," << L.b.u1 << "]x[" << L.b.v0 << "," << L.b.v1 << "] deg " << da
                                        << "," << db;
    for (const auto& root : r.roots) {
      const auto m = root.mid();
      // On the line within the root box width (plus a few ulps).
      const double s = m[0];
      EXPECT_NEAR(m[2], s, 1e-12);
      EXPECT_NEAR(m[1], alpha + beta * s, 1e-12);
      EXPECT_NEAR(m[3], alpha + beta * s, 1e-12);
      EXPECT_TRUE(std::fabs(s - s0) < 1e-12 || std::fabs(s - s1) < 1e-12) << "s=" << s << " in [" << s0 << "," << s1 << "]";
    }
    if (expected) ++withRoots;
  }
  EXPECT_GT(withRoots, 100);
  EXPECT_GT(total, 900);
}

TEST(BoundaryRoots, WorkBudgetEndsUncertified) {
  const BezierPatch A = affinePatch(3, 3, [](double u, double v) { return Vec3{u, v, 0}; });
  const BezierPatch B = affinePatch(3, 3, [](double s, double t) { return Vec3{s, t, t - 0.3 - 0.4 * s}; });
  certify::BoundaryRootOptions o;
  o.workBudget = 1;
  const certify::BoundaryRootResult r = certify::BoundaryRootFinder(A, B).find(BoxPair{}, o);
  EXPECT_FALSE(r.certified);
  EXPECT_FALSE(r.why.empty());
  o.workBudget = 100000;
  const certify::BoundaryRootResult ok = certify::BoundaryRootFinder(A, B).find(BoxPair{}, o);
  EXPECT_TRUE(ok.certified) << ok.why;
  EXPECT_EQ(ok.roots.size(), 2u);
}

}  // namespace
}  // namespace zonotrace

// A face whose Jacobian at the midpoint is singular (two surfaces crossing at 1e-3 rad: the
// midpoint inverse does not exist) gets no Krawczyk contraction, and must keep its roots: the
// contraction once replaced such a face by a point and excluded it, so a pair of the
// near-tangent case (its B patch split at a knot) came out `complete` with no curve. The curve
// of the whole case (an independent check: the engine's answer on the unsplit pair, which the
// case file's truth confirms) crosses B's s = 0.464129 knot twice inside the pair.
TEST(BoundaryRoots, SingularMidpointJacobianKeepsTheFaceRoots) {
  const zonotrace::IntersectionCase c =
      zonotrace::readCaseFile(std::string(ZT_CASES_DIR) + "/near-tangent-small-angle.json");
  const zonotrace::ParamBox ba{0, 0.839947, 0, 1}, bb{0.464129, 1, 0.0909806, 1};
  const zonotrace::BezierPatch a = c.a.subPatch(ba), b = c.b.subPatch(bb);
  const zonotrace::certify::BoundaryRootFinder finder(a, b);
  zonotrace::certify::BoundaryRootOptions o;
  o.workBudget = 100000;
  const auto r = finder.find(zonotrace::BoxPair{}, o);
  ASSERT_TRUE(r.certified) << r.why;
  int onKnotFace = 0;
  for (const auto& root : r.roots) onKnotFace += root.face == 4;
  EXPECT_EQ(onKnotFace, 2);
  // The crossings, in the whole case's parameters (u, t): (0.4337, 0.2472) and (0.4337, 0.7928).
  for (const auto& root : r.roots) {
    if (root.face != 4) continue;
    EXPECT_NEAR(root.mid()[0] * ba.widthU(), 0.4337, 2e-3);
  }
}
