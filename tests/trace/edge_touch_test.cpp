// Circles that touch a patch's domain edge, generated at random: a plane against a biquadratic
// height field h(x, y) = (x − cx)² + (y − cy)² − r² whose zero set is a circle tangent to an edge
// of B's domain, from outside (the intersection is one point on that edge), from inside (a closed
// loop touching the edge), or through a corner from outside (one point, the corner).
//
// Exactness: r, cx, cy are dyadic with few bits, so every control point is an exact double and the
// circle touches the edge in the input itself, not only in the construction; rounding cannot turn
// the touching point into a short arc or a miss. Truth is analytic. The plane A is z = 0 over a
// random dyadic rectangle that contains B's square strictly (so the point is inside A), or B's
// own square (so it is on both boundaries). Half the pairs are then moved by a random rigid motion
// (inexact input: the touching point within rounding), which must give the same kinds.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "zonotrace/trace/intersect.hpp"

namespace zonotrace {
namespace {

/// (x − c)² on [0, 1] in the Bernstein basis of degree 2.
std::array<double, 3> squareBernstein(double c) { return {c * c, c * c - c, (1 - c) * (1 - c)}; }

/// The height field over the unit square (x, y = the parameters) whose zero set is the circle
/// (x − cx)² + (y − cy)² = r2; x and y exchanged when `swapXY`.
BezierPatch circleField(double cx, double cy, double r2, bool swapXY) {
  const auto a = squareBernstein(cx), b = squareBernstein(cy);
  std::vector<Vec3> pts;
  for (std::size_t i = 0; i <= 2; ++i)
    for (std::size_t j = 0; j <= 2; ++j) {
      const double x = static_cast<double>(i) / 2, y = static_cast<double>(j) / 2, z = a[i] + b[j] - r2;
      pts.push_back(swapXY ? Vec3{y, x, z} : Vec3{x, y, z});
    }
  return BezierPatch(2, 2, pts);
}

BezierPatch planeOver(double x0, double x1, double y0, double y1) {
  return BezierPatch(1, 1, {{x0, y0, 0}, {x0, y1, 0}, {x1, y0, 0}, {x1, y1, 0}});
}

enum class Touch { Outside, Inside, Corner };

struct EdgeTouchCase {
  BezierPatch a, b;
  Touch touch;
  Vec3 point;  ///< the touching point
  std::string what;
};

EdgeTouchCase make(std::mt19937_64& rng, Touch touch) {
  auto dyadic = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng) / 64.0; };
  const bool high = rng() % 2, swapXY = rng() % 2;
  double cx, cy, r2;
  Vec3 p{};
  if (touch == Touch::Corner) {
    // Centre on the diagonal outside the corner (0,0) or (1,1) at offset d, r² = 2d²: the circle
    // passes through the corner and nowhere else in the square.
    const double d = dyadic(2, 16);
    cx = cy = high ? 1 + d : -d;
    r2 = 2 * d * d;
    p = high ? Vec3{1, 1, 0} : Vec3{0, 0, 0};
  } else {
    const double r = dyadic(4, 24);  // 1/16 .. 3/8
    const double off = touch == Touch::Outside ? -r : r;  // centre outside / inside the edge x = 0 (or 1)
    cx = high ? 1 - off : off;
    // Inside, the loop must stay off the other edges: r < cy < 1 − r.
    const int rq = static_cast<int>(r * 64);
    cy = touch == Touch::Inside ? dyadic(rq + 1, 63 - rq) : dyadic(8, 56);
    r2 = r * r;
    p = {high ? 1.0 : 0.0, cy, 0};
  }
  EdgeTouchCase c;
  c.touch = touch;
  c.b = circleField(cx, cy, r2, swapXY);
  if (swapXY) std::swap(p[0], p[1]);
  c.point = p;
  c.a = rng() % 3 == 0 ? planeOver(0, 1, 0, 1)  // the point on A's boundary too
                       : planeOver(-dyadic(4, 32), 1 + dyadic(4, 32), -dyadic(4, 32), 1 + dyadic(4, 32));
  const bool swapAB = rng() % 2;  // the touched edge on A's side or on B's
  if (swapAB) std::swap(c.a, c.b);
  c.what = std::string(swapAB ? "A/B swapped, " : "") + std::string(touch == Touch::Outside ? "outside" : touch == Touch::Inside ? "inside" : "corner") +
           " c=(" + std::to_string(cx) + "," + std::to_string(cy) + ") r2=" + std::to_string(r2) +
           (swapXY ? " swapped" : "");
  return c;
}

/// The pair and the touching point moved by a random rigid motion (rotation from a normalised
/// Gaussian quaternion, translation in [−3, 3]³): the input is no longer exact, the touching point
/// is one within rounding (a miss or a sub-ulp arc at most), which must still come out as a point.
void moveRigidly(EdgeTouchCase& c, std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  double w = g(rng), x = g(rng), y = g(rng), z = g(rng);
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  w /= n, x /= n, y /= n, z /= n;
  const double R[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                          {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                          {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}};
  std::uniform_real_distribution<double> t(-3, 3);
  const Vec3 shift{t(rng), t(rng), t(rng)};
  const auto move = [&](const Vec3& p) {
    Vec3 q{};
    for (std::size_t i = 0; i < 3; ++i) q[i] = R[i][0] * p[0] + R[i][1] * p[1] + R[i][2] * p[2] + shift[i];
    return q;
  };
  const auto movePatch = [&](const BezierPatch& b) {
    std::vector<Vec3> pts;
    for (int i = 0; i <= b.degreeU(); ++i)
      for (int j = 0; j <= b.degreeV(); ++j) pts.push_back(move(b.point(i, j)));
    return BezierPatch(b.degreeU(), b.degreeV(), pts);
  };
  c.a = movePatch(c.a);
  c.b = movePatch(c.b);
  c.point = move(c.point);
  c.what += " moved";
}

double dist(const Vec3& x, const Point3& y) {
  return std::hypot(x[0] - y[0], x[1] - y[1], x[2] - y[2]);
}

TEST(EdgeTouch, RandomCirclesTouchingAnEdgeHaveTheRightKind) {
  std::mt19937_64 rng(20261215);
  int n = 0;
  for (int k = 0; k < 120; ++k) {
    const Touch touch = static_cast<Touch>(k % 3);
    EdgeTouchCase c = make(rng, touch);
    if (k >= 60) moveRigidly(c, rng);
    SCOPED_TRACE(c.what);
    IntersectOptions o;
    o.tolerance = 1e-6;
    const IntersectionResult r = intersect(c.a, c.b, o);
    ASSERT_EQ(r.status, ResultStatus::Complete) << r.statusReason;
    if (touch == Touch::Inside) {
      ASSERT_EQ(r.curves.size(), 1u);
      EXPECT_TRUE(r.curves[0].closed);
      EXPECT_TRUE(r.isolatedPoints.empty()) << "the touching point lies on the loop";
      double best = INFINITY;
      for (const auto& x : r.curves[0].points) best = std::min(best, dist(c.point, x));
      EXPECT_LE(best, 0.01) << "the loop passes near the touching point";
    } else {
      EXPECT_TRUE(r.curves.empty()) << r.curves.size() << " curves, first with " << r.curves[0].points.size()
                                    << " vertices";
      ASSERT_EQ(r.isolatedPoints.size(), 1u);
      EXPECT_LE(dist(c.point, r.isolatedPoints[0].point), o.tolerance);
    }
    ++n;
  }
  EXPECT_EQ(n, 120);
}

}  // namespace
}  // namespace zonotrace
