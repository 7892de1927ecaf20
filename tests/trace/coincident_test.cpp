// Coincident input (a patch against itself, or against its own sub-patch re-parametrised) must end
// as an overlap region quickly, never as a search that blows up or a pile of curves.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <fstream>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <random>
#include <vector>
#include <string>

#include <nlohmann/json.hpp>

#include "support/polygon_area.hpp"
#include "zonotrace/patch/case_file.hpp"
#include "zonotrace/trace/intersect.hpp"

namespace zonotrace {
namespace {

IntersectionResult selfIntersect(const std::string& caseName) {
  const IntersectionCase k = readCaseFile(std::string(ZT_CASES_DIR) + "/" + caseName + ".json");
  IntersectOptions o;
  o.tolerance = k.tolerance;
  return intersect(k.a, k.a, o);
}

class SelfIntersection : public ::testing::TestWithParam<const char*> {};

TEST_P(SelfIntersection, IsOneOverlapCoveringTheWholeDomain) {
  const auto t0 = std::chrono::steady_clock::now();
  const IntersectionResult r = selfIntersect(GetParam());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.status, ResultStatus::Complete) << r.statusReason;
  EXPECT_TRUE(r.curves.empty());
  EXPECT_TRUE(r.isolatedPoints.empty());
  ASSERT_EQ(r.overlaps.size(), 1u);
  // The whole of A coincides with itself: the region's polygon in A's plane spans [0,1]².
  double lo[2] = {1, 1}, hi[2] = {0, 0};
  for (const Point2& p : r.overlaps[0].uvA)
    for (int c = 0; c < 2; ++c) {
      lo[c] = std::min(lo[c], p[static_cast<std::size_t>(c)]);
      hi[c] = std::max(hi[c], p[static_cast<std::size_t>(c)]);
    }
  EXPECT_LE(lo[0], 1e-9);
  EXPECT_LE(lo[1], 1e-9);
  EXPECT_GE(hi[0], 1 - 1e-9);
  EXPECT_GE(hi[1], 1 - 1e-9);
  EXPECT_LT(seconds, 30.0) << "coincident input must not blow up the search";
  std::printf("[ self ] %s: %.3f s, %llu pairs tested\n", GetParam(), seconds,
              static_cast<unsigned long long>(r.stats.boxPairsTested));
}

INSTANTIATE_TEST_SUITE_P(Cases, SelfIntersection,
                         ::testing::Values("egg-crate-loops", "sphere-band-vs-tilted-plane", "high-degree-9x9-vs-7x7"));

// Two rectangles in one plane, overlapping in part, at a random rigid motion; each as a bilinear
// patch or exactly degree-elevated (an affine map: equally spaced control points), its parameters
// possibly transposed or reversed. The coincident region is the intersection rectangle (exact
// area); each of the region's two outlines, mapped to 3D through its own patch, must enclose that
// area, and nothing else is output but its boundary curves.
struct PlaneRect {
  double x0, y0, w, h;
  int p, q;
  bool transpose, reverseU;
};

BezierPatch rectPatch(const PlaneRect& r, const std::array<Vec3, 3>& frame, const Vec3& origin) {
  std::vector<Vec3> pts;
  for (int i = 0; i <= r.p; ++i)
    for (int j = 0; j <= r.q; ++j) {
      double s = static_cast<double>(i) / r.p, t = static_cast<double>(j) / r.q;
      if (r.reverseU) s = 1 - s;
      if (r.transpose) std::swap(s, t);
      const double x = r.x0 + r.w * s, y = r.y0 + r.h * t;
      pts.push_back({origin[0] + x * frame[0][0] + y * frame[1][0], origin[1] + x * frame[0][1] + y * frame[1][1],
                     origin[2] + x * frame[0][2] + y * frame[1][2]});
    }
  return BezierPatch(r.p, r.q, pts);
}

double outlineArea(const BezierPatch& P, const std::vector<Point2>& poly) {
  std::vector<Vec3> pts;
  for (const Point2& q : poly) pts.push_back(P.evaluate(q[0], q[1]));
  return testing::planarPolygonArea(pts);
}

TEST(PartlyCoincidentPlanes, BothOutlinesEncloseTheExactOverlap) {
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> u01(0, 1);
  for (int seed = 0; seed < 200; ++seed) {
    // A random orthonormal frame (Gram–Schmidt on random vectors) and origin.
    Vec3 e0{u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5}, e1{u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5};
    const auto normalize = [](Vec3 v) {
      const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      return Vec3{v[0] / n, v[1] / n, v[2] / n};
    };
    e0 = normalize(e0);
    const double d = e1[0] * e0[0] + e1[1] * e0[1] + e1[2] * e0[2];
    e1 = normalize({e1[0] - d * e0[0], e1[1] - d * e0[1], e1[2] - d * e0[2]});
    const Vec3 origin{u01(rng) * 4 - 2, u01(rng) * 4 - 2, u01(rng) * 4 - 2};
    const auto randomRect = [&](double x0, double y0) {
      return PlaneRect{x0, y0, 0.5 + u01(rng), 0.5 + u01(rng), 1 + static_cast<int>(u01(rng) * 3), 1 + static_cast<int>(u01(rng) * 3),
                       u01(rng) < 0.5, u01(rng) < 0.5};
    };
    const PlaneRect ra = randomRect(0, 0);
    // B's corner inside A away from A's edges, so the overlap is a proper rectangle.
    const PlaneRect rb = randomRect(ra.w * (0.1 + 0.7 * u01(rng)), ra.h * (0.1 + 0.7 * u01(rng)));
    const double ox = std::min(ra.w, rb.x0 + rb.w) - rb.x0, oy = std::min(ra.h, rb.y0 + rb.h) - rb.y0;
    const BezierPatch A = rectPatch(ra, {e0, e1, Vec3{}}, origin), B = rectPatch(rb, {e0, e1, Vec3{}}, origin);
    IntersectOptions o;
    o.tolerance = 1e-6;
    if (const char* dump = std::getenv("ZT_COINCIDENT_DUMP"))
      std::ofstream(std::string(dump) + "/coplanar-" + std::to_string(seed) + ".json")
          << nlohmann::json{{"name", "coplanar-" + std::to_string(seed)}, {"tolerance", o.tolerance}, {"a", patchToJson(A)},
                            {"b", patchToJson(B)},
                            {"expect", {{"closed_loops", 0}, {"open_curves", 0}, {"isolated_points", 0}, {"overlap", true}}}}
                 .dump();
    const auto t0 = std::chrono::steady_clock::now();
    const IntersectionResult r = intersect(A, B, o);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    SCOPED_TRACE("seed " + std::to_string(seed));
    if (std::getenv("ZT_COINCIDENT_VERBOSE"))
      std::printf("seed %d: %.3f s %s (%s) %zu curves %zu points %zu overlaps, deg A %d,%d%s%s B %d,%d%s%s, %llu pairs\n", seed, sec,
                  toString(r.status), r.statusReason.c_str(), r.curves.size(), r.isolatedPoints.size(), r.overlaps.size(), ra.p, ra.q,
                  ra.transpose ? " T" : "", ra.reverseU ? " R" : "", rb.p, rb.q, rb.transpose ? " T" : "", rb.reverseU ? " R" : "",
                  static_cast<unsigned long long>(r.stats.boxPairsTested));
    EXPECT_EQ(r.status, ResultStatus::Complete) << r.statusReason;
    ASSERT_EQ(r.overlaps.size(), 1u);
    EXPECT_TRUE(r.isolatedPoints.empty());
    const double exact = ox * oy, perimeter = 2 * (ox + oy);
    EXPECT_NEAR(outlineArea(A, r.overlaps[0].uvA), exact, perimeter * o.tolerance);
    EXPECT_NEAR(outlineArea(B, r.overlaps[0].stB), exact, perimeter * o.tolerance);
  }
}

// Two overlapping pieces of one curved surface (a random bicubic height field, cut out by exact
// de Casteljau subdivision at random parameters): partly coincident, as faces split from one
// surface are. The coincident region is the common parameter rectangle, known exactly in each
// piece's own parameters; each outline's bounding box must be that rectangle within 2 tol in 3D
// (outlines are staircases of leaf boxes snapped onto the region, so only their extent is exact).
TEST(PartlyCoincidentPieces, OutlinesSpanTheCommonParameterRectangle) {
  std::mt19937_64 rng(1215);
  std::uniform_real_distribution<double> u01(0, 1);
  for (int seed = 0; seed < 50; ++seed) {
    std::vector<Vec3> pts;
    for (int i = 0; i <= 3; ++i)
      for (int j = 0; j <= 3; ++j) pts.push_back({i / 3.0, j / 3.0, 0.3 * (u01(rng) - 0.5)});
    const BezierPatch S(3, 3, pts);
    // A = S on [0, a1] x [0, b1], B = S on [c0, 1] x [d0, 1], overlapping in [c0, a1] x [d0, b1].
    const double a1 = 0.55 + 0.35 * u01(rng), b1 = 0.55 + 0.35 * u01(rng);
    const double c0 = 0.1 + 0.35 * u01(rng), d0 = 0.1 + 0.35 * u01(rng);
    const BezierPatch A = S.subPatch({0, a1, 0, b1}), B = S.subPatch({c0, 1, d0, 1});
    IntersectOptions o;
    o.tolerance = 1e-6;
    const IntersectionResult r = intersect(A, B, o);
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_EQ(r.status, ResultStatus::Complete) << r.statusReason;
    ASSERT_EQ(r.overlaps.size(), 1u);
    EXPECT_TRUE(r.isolatedPoints.empty()) << r.isolatedPoints.size() << " isolated points";
    const auto extent = [](const std::vector<Point2>& poly) {
      std::array<double, 4> e{1e300, -1e300, 1e300, -1e300};
      for (const Point2& p : poly) e = {std::min(e[0], p[0]), std::max(e[1], p[0]), std::min(e[2], p[1]), std::max(e[3], p[1])};
      return e;
    };
    const auto ea = extent(r.overlaps[0].uvA), eb = extent(r.overlaps[0].stB);
    // Within 2 tol in 3D: a piece's parameter speed is at least its width in S's parameters
    // (|S_u|, |S_v| >= 1 for a height field over the unit square).
    const double tol2 = 2 * o.tolerance;
    EXPECT_NEAR(ea[0], c0 / a1, tol2 / a1);
    EXPECT_NEAR(ea[1], 1.0, tol2 / a1);
    EXPECT_NEAR(ea[2], d0 / b1, tol2 / b1);
    EXPECT_NEAR(ea[3], 1.0, tol2 / b1);
    EXPECT_NEAR(eb[0], 0.0, tol2 / (1 - c0));
    EXPECT_NEAR(eb[1], (a1 - c0) / (1 - c0), tol2 / (1 - c0));
    EXPECT_NEAR(eb[2], 0.0, tol2 / (1 - d0));
    EXPECT_NEAR(eb[3], (b1 - d0) / (1 - d0), tol2 / (1 - d0));
  }
}

}  // namespace
}  // namespace zonotrace
