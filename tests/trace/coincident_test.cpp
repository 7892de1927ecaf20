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
  Vec3 twice{0, 0, 0};  // 2 x the vector area of the planar polygon
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Vec3 a = P.evaluate(poly[k][0], poly[k][1]);
    const Vec3 b = P.evaluate(poly[(k + 1) % poly.size()][0], poly[(k + 1) % poly.size()][1]);
    twice = {twice[0] + a[1] * b[2] - a[2] * b[1], twice[1] + a[2] * b[0] - a[0] * b[2], twice[2] + a[0] * b[1] - a[1] * b[0]};
  }
  return 0.5 * std::sqrt(twice[0] * twice[0] + twice[1] * twice[1] + twice[2] * twice[2]);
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

}  // namespace
}  // namespace zonotrace
