// Property tests of the three bounders, the zonotope disjointness test and the normal cones.
// Ground truth: a long-double rational Bernstein evaluator written here (not BezierPatch).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "zonotrace/enclose/bounder.hpp"
#include "zonotrace/enclose/enclosure.hpp"
#include "zonotrace/enclose/normal_cone.hpp"

namespace zonotrace {
namespace {

using LD = long double;

struct LDPatch {
  int p, q;
  std::vector<std::array<LD, 3>> P;
  std::vector<LD> W;
  static LD binom(int n, int k) {
    LD r = 1;
    for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
    return r;
  }
  static void basis(int n, LD t, LD* b, LD* db) {
    for (int i = 0; i <= n; ++i) b[i] = binom(n, i) * std::pow(t, i) * std::pow(1 - t, n - i);
    for (int i = 0; i <= n; ++i) {
      LD lo = 0, hi = 0;
      if (i >= 1) lo = binom(n - 1, i - 1) * std::pow(t, i - 1) * std::pow(1 - t, n - i);
      if (i <= n - 1) hi = binom(n - 1, i) * std::pow(t, i) * std::pow(1 - t, n - 1 - i);
      db[i] = n * (lo - hi);
    }
  }
  // S, S_u, S_v
  void eval(LD u, LD v, std::array<LD, 3>& S, std::array<LD, 3>& Su, std::array<LD, 3>& Sv) const {
    LD bu[16], dbu[16], bv[16], dbv[16];
    basis(p, u, bu, dbu);
    basis(q, v, bv, dbv);
    std::array<LD, 4> X{}, Xu{}, Xv{};
    for (int i = 0; i <= p; ++i)
      for (int j = 0; j <= q; ++j) {
        const std::size_t k = static_cast<std::size_t>(i * (q + 1) + j);
        const LD w = W[k];
        const std::array<LD, 4> h{w * P[k][0], w * P[k][1], w * P[k][2], w};
        for (int c = 0; c < 4; ++c) {
          X[c] += bu[i] * bv[j] * h[c];
          Xu[c] += dbu[i] * bv[j] * h[c];
          Xv[c] += bu[i] * dbv[j] * h[c];
        }
      }
    for (int c = 0; c < 3; ++c) {
      S[c] = X[c] / X[3];
      Su[c] = (Xu[c] - S[c] * Xu[3]) / X[3];
      Sv[c] = (Xv[c] - S[c] * Xv[3]) / X[3];
    }
  }
};

struct RandomPatch {
  BezierPatch patch;
  LDPatch ld;
};

RandomPatch randomPatch(std::mt19937_64& rng, bool rational) {
  std::uniform_int_distribution<int> deg(1, 12);
  std::uniform_real_distribution<double> coord(-1, 1), wdist(0.2, 5.0);
  const int p = deg(rng), q = deg(rng);
  std::vector<Vec3> pts;
  std::vector<double> w;
  const double scale = std::pow(10.0, std::uniform_real_distribution<double>(-2, 2)(rng));
  for (int i = 0; i <= p; ++i)
    for (int j = 0; j <= q; ++j) {
      // a smooth-ish surface plus noise, so both smooth and wild nets occur
      const double x = 2.0 * i / p - 1, y = 2.0 * j / q - 1;
      pts.push_back({scale * (x + 0.3 * coord(rng)), scale * (y + 0.3 * coord(rng)), scale * (x * y + coord(rng))});
      w.push_back(rational ? wdist(rng) : 1.0);
    }
  RandomPatch r{BezierPatch(p, q, pts, rational ? w : std::vector<double>{}), {p, q, {}, {}}};
  for (std::size_t k = 0; k < pts.size(); ++k) {
    r.ld.P.push_back({pts[k][0], pts[k][1], pts[k][2]});
    r.ld.W.push_back(w[k]);
  }
  return r;
}

ParamBox randomBox(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0, 1);
  std::uniform_int_distribution<int> kind(0, 2);
  ParamBox b;
  const int k = kind(rng);
  if (k == 0) return b;  // whole domain
  if (k == 1) {          // dyadic, as in the search
    const int level = std::uniform_int_distribution<int>(1, 10)(rng);
    const double w = std::ldexp(1.0, -level);
    const int nu = std::uniform_int_distribution<int>(0, (1 << level) - 1)(rng);
    const int nv = std::uniform_int_distribution<int>(0, (1 << level) - 1)(rng);
    return {nu * w, (nu + 1) * w, nv * w, (nv + 1) * w};
  }
  double a = U(rng), c = U(rng), d = U(rng), e = U(rng);
  return {std::min(a, c), std::max(a, c) + 1e-6, std::min(d, e), std::max(d, e) + 1e-6};
}

bool inBox(const AxisBox& b, const Vec3& x, const Vec3& r) {
  for (std::size_t c = 0; c < 3; ++c)
    if (x[c] + r[c] < b.lo[c] || x[c] - r[c] > b.hi[c]) return false;
  return true;
}

TEST(Bounder, Names) {
  for (BounderKind k : {BounderKind::IA, BounderKind::AABox, BounderKind::Zonotope})
    EXPECT_EQ(bounderFromString(toString(k)), k);
  EXPECT_THROW(bounderFromString("box"), std::invalid_argument);
}

// Random patches (degree 1..12, rational or not, weights in [0.2,5]) and random boxes:
// points of the exact sub-patch (long double evaluation of the original patch) lie in every
// enclosure; for zonotopes, the box of the point is not reported disjoint from Z.
TEST(Enclosure, RandomPatchesContainSurfacePoints) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> U(0, 1);
  int checked = 0;
  for (int trial = 0; trial < 240; ++trial) {
    const RandomPatch rp = randomPatch(rng, trial % 2 == 1);
    for (int b = 0; b < 3; ++b) {
      const ParamBox box = randomBox(rng);
      const BezierPatch piece = rp.patch.subPatch(box);
      const Enclosure ia = enclose(piece, BounderKind::IA);
      const Enclosure zo = enclose(piece, BounderKind::Zonotope);
      const bool doAA = trial % 4 < 2 || piece.degreeU() * piece.degreeV() <= 36;
      const Enclosure aa = doAA ? enclose(piece, BounderKind::AABox) : ia;
      for (int k = 0; k < 60; ++k) {
        // include the box corners and edges
        LD s = U(rng), t = U(rng);
        if (k < 4) s = k & 1, t = k >> 1;
        if (k >= 4 && k < 8) s = (k & 1) ? 0 : 1;
        const LD u = box.u0 + s * (LD(box.u1) - box.u0), v = box.v0 + t * (LD(box.v1) - box.v0);
        std::array<LD, 3> S, Su, Sv;
        rp.ld.eval(u, v, S, Su, Sv);
        const Vec3 x{double(S[0]), double(S[1]), double(S[2])};
        Vec3 r;
        for (std::size_t c = 0; c < 3; ++c) r[c] = double(std::fabs(S[c] - LD(x[c]))) * 2 + 1e-300;
        ASSERT_TRUE(inBox(ia.box, x, r)) << "ia trial " << trial;
        ASSERT_TRUE(inBox(aa.box, x, r)) << "aa trial " << trial;
        ASSERT_TRUE(inBox(zo.box, x, r)) << "zonotope box trial " << trial;
        ASSERT_TRUE(inBox(zo.zono.box(), x, r)) << "zonotope trial " << trial;
        Zonotope3 pt;
        pt.center = x;
        pt.radius = r;
        ASSERT_FALSE(zonotopesDisjoint(pt, zo.zono)) << "zonotope trial " << trial << " k " << k;
        Enclosure pe;
        pe.kind = BounderKind::Zonotope;
        pe.zono = pt;
        pe.box = pt.box();
        ASSERT_FALSE(provablyDisjoint(pe, zo));
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 40000);
}

// The zonotope is much tighter than the box on a smooth small piece.
TEST(Enclosure, ZonotopeTighterThanBoxOnSmoothPiece) {
  std::vector<Vec3> pts;
  for (int i = 0; i <= 3; ++i)
    for (int j = 0; j <= 3; ++j) {
      const double x = i / 3.0, y = j / 3.0;
      pts.push_back({x + y, x - y, 0.3 * x * x + 0.2 * y * y * y});
    }
  const BezierPatch P(3, 3, pts);
  const BezierPatch piece = P.subPatch({0.5, 0.5 + 1.0 / 32, 0.25, 0.25 + 1.0 / 32});
  const Zonotope3 z = fitZonotope(piece);
  const double r = std::max({z.radius[0], z.radius[1], z.radius[2]});
  EXPECT_LT(r, 1e-5);
  EXPECT_GE(z.count, 2);
}

// Pairs constructed to share a point are never reported disjoint; shifted apart along a
// separating normal they are.
TEST(Disjointness, SharedPointNeverDisjoint) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> N(0, 1);
  std::uniform_real_distribution<double> E(-1, 1);
  int disjointSeen = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    Zonotope3 a, b;
    a.count = trial % (kMaxZonotopeGenerators + 1);
    b.count = (trial / 3) % (kMaxZonotopeGenerators + 1);
    const double s = std::pow(10.0, E(rng) * 3);
    for (int k = 0; k < a.count; ++k) a.gen[k] = {s * N(rng), s * N(rng), s * N(rng)};
    for (int k = 0; k < b.count; ++k) b.gen[k] = {s * N(rng), s * N(rng), s * N(rng)};
    a.radius = {s * std::fabs(N(rng)) * 1e-3, s * std::fabs(N(rng)) * 1e-3, s * std::fabs(N(rng)) * 1e-3};
    b.radius = a.radius;
    a.center = {s * N(rng) * 3, s * N(rng) * 3, s * N(rng) * 3};
    // a common point: a.c + Ga ea + diag(ra) ha = b.c + Gb eb + diag(rb) hb, with |e| <= 1
    Vec3 x = a.center;
    for (int k = 0; k < a.count; ++k) {
      const double e = trial % 5 == 0 ? (E(rng) > 0 ? 1 : -1) : E(rng);
      for (std::size_t c = 0; c < 3; ++c) x[c] += a.gen[k][c] * e;
    }
    b.center = x;
    for (int k = 0; k < b.count; ++k) {
      const double e = trial % 7 == 0 ? (E(rng) > 0 ? 1 : -1) : E(rng);
      for (std::size_t c = 0; c < 3; ++c) b.center[c] -= b.gen[k][c] * e;
    }
    // b.center was rounded: widen b's radius by the rounding
    for (std::size_t c = 0; c < 3; ++c) b.radius[c] += 1e-13 * s * 30;
    ASSERT_FALSE(zonotopesDisjoint(a, b)) << trial;
    ASSERT_FALSE(zonotopesDisjoint(b, a)) << trial;
    // far apart: disjoint
    Zonotope3 c = b;
    double extent = 0;
    for (int k = 0; k < b.count; ++k) extent += std::fabs(b.gen[k][0]);
    for (int k = 0; k < a.count; ++k) extent += std::fabs(a.gen[k][0]);
    c.center[0] += 2 * extent + 10 * s + std::fabs(a.center[0] - b.center[0]) * 2;
    if (zonotopesDisjoint(a, c)) ++disjointSeen;
  }
  EXPECT_EQ(disjointSeen, 20000);
}

TEST(Disjointness, SlantedSlabsDisjointThoughBoxesOverlap) {
  // Two thin parallel slabs along the diagonal plane x+y+z = const, 0.01 apart.
  Zonotope3 a, b;
  a.count = b.count = 2;
  a.gen[0] = b.gen[0] = {1, -1, 0};
  a.gen[1] = b.gen[1] = {1, 1, -2};
  a.radius = b.radius = {1e-4, 1e-4, 1e-4};
  b.center = {0.01, 0.01, 0.01};
  EXPECT_FALSE(boxesDisjoint(a.box(), b.box()));
  EXPECT_TRUE(zonotopesDisjoint(a, b));
  b.center = {0.0001, 0.0001, 0.0001};
  EXPECT_FALSE(zonotopesDisjoint(a, b));
}

// Sampled normals of random polynomial and rational pieces lie inside the normal cone.
TEST(NormalCone, ContainsSampledNormals) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> U(0, 1);
  int valid = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const RandomPatch rp = randomPatch(rng, trial % 2 == 1);
    const int level = 2 + trial % 6;
    const double w = std::ldexp(1.0, -level);
    const double u0 = std::floor(U(rng) / w) * w, v0 = std::floor(U(rng) / w) * w;
    const ParamBox box{u0, u0 + w, v0, v0 + w};
    const NormalCone cone = normalCone(rp.patch.subPatch(box));
    if (!cone.valid) continue;
    ++valid;
    const LD half = std::asin(static_cast<LD>(cone.sinHalfAngle));
    for (int k = 0; k < 50; ++k) {
      const LD u = box.u0 + U(rng) * w, v = box.v0 + U(rng) * w;
      std::array<LD, 3> S, Su, Sv;
      rp.ld.eval(u, v, S, Su, Sv);
      const std::array<LD, 3> n{Su[1] * Sv[2] - Su[2] * Sv[1], Su[2] * Sv[0] - Su[0] * Sv[2], Su[0] * Sv[1] - Su[1] * Sv[0]};
      const LD dotp = n[0] * cone.axis[0] + n[1] * cone.axis[1] + n[2] * cone.axis[2];
      const LD nn = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      const LD na = std::sqrt(LD(cone.axis[0]) * cone.axis[0] + LD(cone.axis[1]) * cone.axis[1] + LD(cone.axis[2]) * cone.axis[2]);
      const LD angle = std::acos(std::min<LD>(1, dotp / (nn * na)));
      ASSERT_LE(angle, half + 1e-9L) << "trial " << trial;
    }
  }
  EXPECT_GT(valid, 30);
}

// A rational re-parametrisation of a planar patch (weights λ^i μ^j, elevated) has one normal: the
// cone must be (nearly) a ray, as the pairwise cone of the Bernstein coefficients of w·X_u − w_u·X
// is; the ball bound of the two factors alone was 1e-2 wide or invalid on such nets.
TEST(NormalCone, RationalPlaneIsARay) {
  std::vector<Vec3> pts;
  std::vector<double> w;
  const double lam = 1.7, mu = 0.6;
  for (int i = 0; i <= 2; ++i)
    for (int j = 0; j <= 3; ++j) {
      const double x = i / 2.0, y = j / 3.0;
      pts.push_back({0.3 + x + 0.2 * y, -0.1 + 0.5 * x + y, 0.4 * x - 0.7 * y});  // a plane, skewed net
      w.push_back(std::pow(lam, i) * std::pow(mu, j));
    }
  const BezierPatch P(2, 3, pts, w, "rational plane");
  for (const ParamBox& b : {ParamBox{0, 1, 0, 1}, ParamBox{0.25, 0.5, 0.5, 0.75}}) {
    const NormalCone c = normalCone(P.subPatch(b));
    ASSERT_TRUE(c.valid);
    EXPECT_LT(c.sinHalfAngle, 1e-6);
  }
}

TEST(NormalCone, CrossingPlanesSeparatedTangentPlanesNot) {
  const BezierPatch A(1, 1, {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}});
  const BezierPatch B(1, 1, {{0, 0, -1}, {0, 1, -1}, {0.2, 0, 1}, {0.2, 1, 1}});
  EXPECT_TRUE(conesSeparated(normalCone(A), normalCone(B)));
  const BezierPatch C(1, 1, {{0, 0, 1e-3}, {0, 1, 1e-3}, {1, 0, 1e-3}, {1, 1, 1e-3}});
  EXPECT_FALSE(conesSeparated(normalCone(A), normalCone(C)));
}

}  // namespace
}  // namespace zonotrace
