// Self-check of the adversarial generator (tests/support/adversarial.hpp), independent of the
// engine: only the oracle (tests/support/oracle.hpp, long-double Bernstein sums + LM) is used.
//
// For a few seeds per family:
//   - determinism: the same (family, seed) gives bit-identical patches;
//   - the truth lies on both surfaces: every 5th truth sample (and each component's ends) is within
//     1e-9 of each patch (closest point: nearest point of a dense 65x65 grid, then LM);
//   - the truth is complete: (1) every point the oracle's isoline solver finds on A ∩ B is within
//     tol/10 of the truth; (2) no point of a dense 101x101 sampling of either patch lies within tol/10
//     of the other patch while being farther than tol + 2 (tol/10)/sin(angle) from the truth;
//   - bookkeeping: component kinds and counts as the family promises, separation > 0 where claimed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <unordered_map>

#include "support/adversarial.hpp"
#include "support/case_files.hpp"
#include "zonotrace/patch/case_file.hpp"
#include "support/oracle.hpp"

namespace zts = zonotrace::testing;
using zonotrace::Vec3;
using zts::Family;
using Kind = zts::TruthComponent::Kind;

namespace {

struct Grid {
  int n = 0;
  std::vector<Vec3> pts;
  double spacing = 0;   // largest 3D distance between grid neighbours
  Grid(const zts::OraclePatch& S, int n_) : n(n_) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) pts.push_back(zts::toDouble(S.eval(zts::LD(i) / (n - 1), zts::LD(j) / (n - 1))));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        if (i + 1 < n) spacing = std::max(spacing, zts::adv_detail::norm(zts::adv_detail::sub(at(i + 1, j), at(i, j))));
        if (j + 1 < n) spacing = std::max(spacing, zts::adv_detail::norm(zts::adv_detail::sub(at(i, j + 1), at(i, j))));
      }
  }
  const Vec3& at(int i, int j) const { return pts[static_cast<std::size_t>(i * n + j)]; }
  std::array<double, 2> uv(std::size_t k) const {
    return {static_cast<double>(k / static_cast<std::size_t>(n)) / (n - 1),
            static_cast<double>(k % static_cast<std::size_t>(n)) / (n - 1)};
  }
  std::size_t nearest(const Vec3& x) const {
    std::size_t best = 0;
    double bd = 1e300;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const Vec3 d = zts::adv_detail::sub(pts[k], x);
      const double dd = zts::adv_detail::dot(d, d);
      if (dd < bd) {
        bd = dd;
        best = k;
      }
    }
    return best;
  }
};

/// One LM descent from a start (the oracle's local projection); an upper bound of the distance.
double localDistance(const zts::OraclePatch& S, const Vec3& x, std::array<double, 2> start) {
  zts::LD bestD = 1e300L, bu = 0, bv = 0;
  zts::oracle_detail::localProject(S, {x[0], x[1], x[2]}, start[0], start[1], bestD, bu, bv);
  return static_cast<double>(bestD);
}

/// Distance to the patch: LM from the nearest grid point, then the oracle's multi-start search.
double patchDistance(const zts::OraclePatch& S, const Grid& g, const Vec3& x) {
  const auto uv = g.uv(g.nearest(x));
  const double d = localDistance(S, x, uv);
  if (d <= 1e-10) return d;
  return std::min(d, zts::closestPoint(S, x, uv).distance);
}

/// Spatial hash of grid points, cell size h.
struct Hash {
  double h;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells;
  static std::uint64_t key(long long i, long long j, long long k) {
    return (static_cast<std::uint64_t>(i) * 73856093ull) ^ (static_cast<std::uint64_t>(j) * 19349663ull) ^
           (static_cast<std::uint64_t>(k) * 83492791ull);
  }
  std::array<long long, 3> cell(const Vec3& x) const {
    return {static_cast<long long>(std::floor(x[0] / h)), static_cast<long long>(std::floor(x[1] / h)),
            static_cast<long long>(std::floor(x[2] / h))};
  }
  Hash(const Grid& g, double h_) : h(h_) {
    for (std::size_t k = 0; k < g.pts.size(); ++k) {
      const auto c = cell(g.pts[k]);
      cells[key(c[0], c[1], c[2])].push_back(k);
    }
  }
  /// Nearest grid point within h of x (via the 27 neighbouring cells), or npos.
  std::size_t near(const Grid& g, const Vec3& x) const {
    const auto c = cell(x);
    std::size_t best = static_cast<std::size_t>(-1);
    double bd = h * h;
    for (long long di = -1; di <= 1; ++di)
      for (long long dj = -1; dj <= 1; ++dj)
        for (long long dk = -1; dk <= 1; ++dk) {
          const auto it = cells.find(key(c[0] + di, c[1] + dj, c[2] + dk));
          if (it == cells.end()) continue;
          for (std::size_t k : it->second) {
            const Vec3 d = zts::adv_detail::sub(g.pts[k], x);
            const double dd = zts::adv_detail::dot(d, d);
            if (dd <= bd) {
              bd = dd;
              best = k;
            }
          }
        }
    return best;
  }
};

void checkOnePair(Family f, std::uint64_t seed) {
  const zts::AdversarialPair pr = zts::generate(f, seed);
  SCOPED_TRACE(pr.description);
  const double tol = pr.tolerance;
  ASSERT_FALSE(pr.truth.empty());
  // Family bookkeeping.
  switch (f) {
    case Family::LoopBesideLine:
      EXPECT_EQ(pr.count(Kind::ClosedLoop), 1);
      EXPECT_EQ(pr.count(Kind::OpenCurve), 1);
      EXPECT_GT(pr.separation, 9 * tol);
      break;
    case Family::ParallelCurves:
      EXPECT_EQ(pr.count(Kind::OpenCurve), 2);
      EXPECT_GT(pr.separation, 9 * tol);
      break;
    case Family::TwoLoops:
      EXPECT_EQ(pr.count(Kind::ClosedLoop), 2);
      EXPECT_GT(pr.separation, 9 * tol);
      break;
    case Family::TinyLoop: EXPECT_EQ(pr.count(Kind::ClosedLoop), 1); break;
    case Family::SpherePole:
    case Family::ConeApex:
      EXPECT_EQ(pr.count(Kind::ClosedLoop), 0);
      EXPECT_GE(pr.count(Kind::OpenCurve), 1);
      break;
    case Family::TangentLine: EXPECT_EQ(pr.count(Kind::OpenCurve), 1); break;
    case Family::TangentLineLoop:
      EXPECT_EQ(pr.count(Kind::ClosedLoop), 1);
      EXPECT_EQ(pr.count(Kind::OpenCurve), 1);
      EXPECT_GT(pr.separation, 9 * tol);
      break;
    case Family::TangentCircle: EXPECT_EQ(pr.count(Kind::ClosedLoop), 1); break;
  }
  // The touching families have no crossing angle (the surfaces are tangent along the truth).
  if (f != Family::TangentLine && f != Family::TangentCircle) {
    EXPECT_GT(pr.minCrossingAngle, 0.0);
  }
  // Determinism.
  const zts::AdversarialPair again = zts::generate(f, seed);
  ASSERT_EQ(again.a.points(), pr.a.points());
  ASSERT_EQ(again.b.points(), pr.b.points());
  ASSERT_EQ(again.a.weights(), pr.a.weights());
  ASSERT_EQ(again.b.weights(), pr.b.weights());

  const zts::OraclePatch oa = zts::toOracle(pr.a), ob = zts::toOracle(pr.b);
  const Grid ga(oa, 65), gb(ob, 65);
  // Truth on both surfaces.
  double worst = 0;
  for (const auto& c : pr.truth)
    for (std::size_t k = 0; k < c.samples.size(); ++k) {
      if (k % 5 != 0 && k + 1 != c.samples.size()) continue;
      const Vec3& x = c.samples[k];
      const double da = patchDistance(oa, ga, x), db = patchDistance(ob, gb, x);
      worst = std::max({worst, da, db});
      if (da > 1e-9 || db > 1e-9) {
        ADD_FAILURE() << zts::kindName(c.kind) << " sample " << k << " off the surfaces: dA=" << da << " dB=" << db;
        return;
      }
    }
  // Completeness (1): the oracle's isoline intersection samples.
  const auto samples = zts::sampleIntersection(oa, ob, 24);
  for (const auto& s : samples) {
    const double dt = pr.distanceToTruth(s.xyz);
    if (dt > tol / 10) {
      ADD_FAILURE() << "oracle intersection point (" << s.xyz[0] << "," << s.xyz[1] << "," << s.xyz[2]
                    << ") residual " << s.residual << " is " << dt << " from the truth";
      return;
    }
  }
  // Completeness (2): dense sampling of each patch against the other.
  double far = pr.minCrossingAngle > 0 ? tol + 2 * (tol / 10) / std::sin(pr.minCrossingAngle) : 0.0;
  if (pr.touchCurvature > 0) far = std::max(far, tol + std::sqrt((tol / 10) / pr.touchCurvature));
  for (int dir = 0; dir < 2; ++dir) {
    const zts::OraclePatch& X = dir == 0 ? oa : ob;
    const zts::OraclePatch& Y = dir == 0 ? ob : oa;
    const Grid gy(Y, 129);
    const Hash hash(gy, 0.75 * gy.spacing + tol);
    constexpr int N = 101;
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) {
        const Vec3 x = zts::toDouble(X.eval(zts::LD(i) / (N - 1), zts::LD(j) / (N - 1)));
        const std::size_t k = hash.near(gy, x);
        if (k == static_cast<std::size_t>(-1)) continue;   // no grid point within 0.75 spacing: farther than tol/10 from the other patch
        if (pr.distanceToTruth(x) <= far) continue;
        const double dy = localDistance(Y, x, gy.uv(k));
        if (dy <= tol / 10) {
          ADD_FAILURE() << "patch " << (dir == 0 ? "A" : "B") << " point (" << x[0] << "," << x[1] << "," << x[2]
                        << ") is " << dy << " from the other patch but " << pr.distanceToTruth(x)
                        << " from the truth";
          return;
        }
      }
  }
  std::printf("  %-12s seed %-3llu ok: %zu components, angle %.3g, separation %.3g, worst truth residual %.2e, "
              "%zu oracle points\n",
              zts::familyName(f), static_cast<unsigned long long>(seed), pr.truth.size(), pr.minCrossingAngle,
              pr.separation, worst, samples.size());
}

class AdversarialGenerator : public ::testing::TestWithParam<Family> {};

TEST_P(AdversarialGenerator, TruthLiesOnBothSurfacesAndIsComplete) {
  for (std::uint64_t seed : {1ull, 2ull, 3ull}) checkOnePair(GetParam(), seed);
}

// Every truth component lies inside both domains, over many seeds (sparse samples, each checked
// by the oracle's closest point from the best of a coarse grid): a component leaving a domain
// would make a right answer look wrong (two-loops seed 91158 once had a loop crossing v = 1).
TEST_P(AdversarialGenerator, TruthStaysInsideBothDomainsOverManySeeds) {
  const int seeds = GetParam() == Family::SpherePole || GetParam() == Family::ConeApex ? 40 : 200;
  for (int s = 0; s < seeds; ++s) {
    const std::uint64_t seed = s < 1 ? 91158 : 1000 + static_cast<std::uint64_t>(s);
    const zts::AdversarialPair pr = zts::generate(GetParam(), seed);
    const zts::OraclePatch oa = zts::toOracle(pr.a), ob = zts::toOracle(pr.b);
    const Grid ga(oa, 17), gb(ob, 17);
    for (const auto& c : pr.truth)
      for (std::size_t k = 0; k < c.samples.size(); k += 40) {
        const double da = patchDistance(oa, ga, c.samples[k]), db = patchDistance(ob, gb, c.samples[k]);
        if (da > 1e-9 || db > 1e-9) {
          ADD_FAILURE() << zts::familyName(GetParam()) << " seed " << seed << ": " << zts::kindName(c.kind)
                        << " sample " << k << " off the surfaces: dA=" << da << " dB=" << db;
          return;
        }
      }
  }
}

INSTANTIATE_TEST_SUITE_P(Families, AdversarialGenerator, ::testing::ValuesIn(zts::kEveryFamily),
                         [](const ::testing::TestParamInfo<Family>& info) {
                           std::string s = zts::familyName(info.param);
                           for (char& c : s)
                             if (c == '-') c = '_';
                           return s;
                         });

// The variants keep the surface: degree elevation and Möbius weights evaluated by the oracle
// agree with the original net at the same 3D points (elevation: same parameters).
TEST(AdversarialGeneratorVariants, ElevationAndMoebiusKeepTheSurface) {
  namespace ad = zts::adv_detail;
  ad::Net net;
  net.p = 2;
  net.q = 3;
  ad::Rng rng(7);
  for (int k = 0; k < 12; ++k) {
    net.P.push_back({rng.uni(-1, 1), rng.uni(-1, 1), rng.uni(-1, 1)});
    net.W.push_back(rng.uni(0.5, 2));
  }
  auto oracle = [](const ad::Net& n) {
    return zts::toOracle(zonotrace::BezierPatch(n.p, n.q, n.P, n.W));
  };
  const zts::OraclePatch o0 = oracle(net);
  const zts::OraclePatch o1 = oracle(ad::elevateV(ad::elevateU(ad::elevateU(net))));
  const zts::OraclePatch o2 = oracle(ad::moebius(net, 1.7, 0.6));
  const Grid g2(o2, 65);
  for (double u : {0.0, 0.13, 0.5, 0.77, 1.0})
    for (double v : {0.0, 0.31, 0.62, 1.0}) {
      const Vec3 x = zts::toDouble(o0.eval(u, v));
      const Vec3 y = zts::toDouble(o1.eval(u, v));
      EXPECT_LT(ad::norm(ad::sub(x, y)), 1e-13);
      EXPECT_LT(patchDistance(o2, g2, x), 1e-12);
    }
}


// The regression case files written from this generator (tests/data/adversarial/<family>-<seed>.json,
// see certificate_property_test.cpp, ZT_PROPERTY_CASES_OUT) parse as cases and still match the
// generator: same patches, expectation = the truth's counts and length. If the generator is changed
// on purpose, rewrite them with ZT_PROPERTY_CASES_OUT.
TEST(AdversarialGeneratorCases, CaseFilesMatchTheGenerator) {
  const std::filesystem::path dir = std::filesystem::path(ZT_CASES_DIR).parent_path() / "data" / "adversarial";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " does not exist";
  int n = 0;
  for (const auto& path : zts::caseFiles(dir.string())) {
    SCOPED_TRACE(path.string());
    const zonotrace::IntersectionCase k = zonotrace::readCaseFile(path.string());
    const std::string stem = path.stem().string();
    const auto dash = stem.rfind('-');
    ASSERT_NE(dash, std::string::npos);
    const auto fam = zts::familyFromName(stem.substr(0, dash));
    ASSERT_TRUE(fam.has_value());
    const zts::AdversarialPair pr = zts::generate(*fam, std::stoull(stem.substr(dash + 1)));
    EXPECT_EQ(k.a.points(), pr.a.points());
    EXPECT_EQ(k.b.points(), pr.b.points());
    EXPECT_EQ(k.a.weights(), pr.a.weights());
    EXPECT_EQ(k.b.weights(), pr.b.weights());
    EXPECT_EQ(k.tolerance, pr.tolerance);
    ASSERT_TRUE(k.expect.has_value());
    EXPECT_EQ(k.expect->closedLoops, pr.count(Kind::ClosedLoop));
    EXPECT_EQ(k.expect->openCurves, pr.count(Kind::OpenCurve));
    EXPECT_EQ(k.expect->isolatedPoints, pr.count(Kind::Point));
    ASSERT_TRUE(k.expect->length.has_value());
    EXPECT_NEAR(*k.expect->length, pr.length(), 1e-12 * (1 + pr.length()));
    ++n;
  }
  std::printf("  %d adversarial case files match the generator\n", n);
}

}  // namespace
