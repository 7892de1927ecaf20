// Shared boundaries: two patches of one surface cut along a parameter line (a knot line, or two
// faces of a B-rep that join smoothly) meet exactly along that line, tangentially; a crease meets
// along the shared edge transversally. Truth comes from the uncut surface, evaluated here.
#include <cmath>

#include <gtest/gtest.h>

#include "zonotrace/trace/intersect.hpp"

namespace zonotrace {
namespace {

// A smooth, curved bicubic (height field with a twist) over [0,2]x[0,1].
BezierPatch wavySurface() {
  std::vector<Vec3> pts;
  for (int i = 0; i <= 3; ++i)
    for (int j = 0; j <= 3; ++j) {
      const double x = 2.0 * i / 3, y = j / 3.0;
      pts.push_back({x + 0.05 * y * y, y, 0.3 * std::sin(1.7 * x + 0.4) * std::cos(2.1 * y) + 0.1 * x * y});
    }
  return BezierPatch(3, 3, pts, {}, "wavy");
}

double dist(const Point3& a, const Vec3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

TEST(SharedBoundary, SmoothJoinIsOneTangentialCurveOnTheCutLine) {
  const BezierPatch P = wavySurface();
  const BezierPatch A = P.subPatch({0, 0.5, 0, 1}), B = P.subPatch({0.5, 1, 0, 1});
  IntersectOptions o;
  o.tolerance = 1e-6;
  const IntersectionResult r = intersect(A, B, o);
  EXPECT_EQ(r.status, ResultStatus::Complete) << r.statusReason;
  ASSERT_EQ(r.curves.size(), 1u);
  const IntersectionCurve& c = r.curves[0];
  EXPECT_FALSE(c.closed);
  EXPECT_TRUE(c.tangential);
  double vmin = 1, vmax = 0, worst = 0;
  for (std::size_t k = 0; k < c.points.size(); ++k) {
    // On A's edge u = 1 and B's edge s = 0, i.e. P's line u = 0.5, at P's v = A's v.
    EXPECT_NEAR(c.uvA[k][0], 1.0, 1e-12);
    EXPECT_NEAR(c.stB[k][0], 0.0, 1e-12);
    EXPECT_NEAR(c.uvA[k][1], c.stB[k][1], 1e-6);
    worst = std::max(worst, dist(c.points[k], P.evaluate(0.5, c.uvA[k][1])));
    vmin = std::min(vmin, c.uvA[k][1]);
    vmax = std::max(vmax, c.uvA[k][1]);
  }
  EXPECT_LT(worst, o.tolerance);
  EXPECT_DOUBLE_EQ(vmin, 0.0);
  EXPECT_DOUBLE_EQ(vmax, 1.0);
  // Chords within the tolerance of the true line: check midpoints against P's line, densely.
  for (std::size_t k = 0; k + 1 < c.points.size(); ++k) {
    const Vec3 m{0.5 * (c.points[k][0] + c.points[k + 1][0]), 0.5 * (c.points[k][1] + c.points[k + 1][1]),
                 0.5 * (c.points[k][2] + c.points[k + 1][2])};
    double best = INFINITY;
    for (int s = 0; s <= 20; ++s) {
      const double v = c.uvA[k][1] + (c.uvA[k + 1][1] - c.uvA[k][1]) * s / 20.0;
      best = std::min(best, dist({m[0], m[1], m[2]}, P.evaluate(0.5, v)));
    }
    EXPECT_LT(best, o.tolerance) << "chord " << k;
  }
}

TEST(SharedBoundary, PartialStretchEndsWhereTheShorterBoundaryEnds) {
  const BezierPatch P = wavySurface();
  const BezierPatch A = P.subPatch({0, 0.5, 0, 1}), B = P.subPatch({0.5, 1, 0.25, 0.75});
  IntersectOptions o;
  o.tolerance = 1e-6;
  const IntersectionResult r = intersect(A, B, o);
  EXPECT_EQ(r.status, ResultStatus::Complete) << r.statusReason;
  ASSERT_EQ(r.curves.size(), 1u);
  const IntersectionCurve& c = r.curves[0];
  ASSERT_EQ(c.ends.size(), 2u);
  EXPECT_EQ(c.ends[0], "b:t=0");
  EXPECT_EQ(c.ends[1], "b:t=1");
  EXPECT_NEAR(c.uvA.front()[1], 0.25, 1e-9);
  EXPECT_NEAR(c.uvA.back()[1], 0.75, 1e-9);
  for (std::size_t k = 0; k < c.points.size(); ++k)
    EXPECT_LT(dist(c.points[k], P.evaluate(0.5, c.uvA[k][1])), o.tolerance);
}

TEST(SharedBoundary, CreaseIsTransversalAlongTheEdge) {
  // A: the plane z = 0 over [0,1]²; B: the plane through A's edge x = 1, rising at 45°.
  const BezierPatch A(1, 1, {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}}, {}, "flat");
  const BezierPatch B(1, 1, {{1, 0, 0}, {1, 1, 0}, {2, 0, 1}, {2, 1, 1}}, {}, "ramp");
  const IntersectionResult r = intersect(A, B, IntersectOptions{});
  EXPECT_EQ(r.status, ResultStatus::Complete) << r.statusReason;
  ASSERT_EQ(r.curves.size(), 1u);
  EXPECT_FALSE(r.curves[0].tangential);
  for (const auto& p : r.curves[0].points) {
    EXPECT_NEAR(p[0], 1.0, 1e-9);
    EXPECT_NEAR(p[2], 0.0, 1e-9);
  }
}

TEST(SharedBoundary, BoundariesTenTolerancesApartDoNotMeet) {
  const double gap = 1e-5;
  const BezierPatch A(1, 1, {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}}, {}, "left");
  const BezierPatch B(1, 1, {{1 + gap, 0, 0}, {1 + gap, 1, 0}, {2, 0, 0}, {2, 1, 0}}, {}, "right");
  IntersectOptions o;
  o.tolerance = 1e-6;
  const IntersectionResult r = intersect(A, B, o);
  EXPECT_EQ(r.status, ResultStatus::Complete) << r.statusReason;
  EXPECT_TRUE(r.curves.empty());
}

}  // namespace
}  // namespace zonotrace
