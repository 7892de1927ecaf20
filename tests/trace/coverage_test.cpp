// Coverage is certified, not approximate: a tiny closed loop hiding next to a traced curve,
// closer than half a leaf width (the old loose coverage slack), must still be found.
//
// Input built here, independently of the tracer: A is the exact bicubic height field
//   z = h(x, y) = K (y − y0) ((x − a)² + (y − b)² − r²),   x = u, y = v, (u, v) ∈ [0,1]²,
// whose Bernstein coefficients come from the power basis by the standard conversion
//   b_ij = Σ_{k≤i, l≤j} C(i,k)/C(n,k) · C(j,l)/C(m,l) · a_kl;
// B is the plane z = 0. Truth: h = 0 is the line y = y0 (an open curve across A, u = 0 to 1)
// plus the circle of radius r about (a, b), disjoint from the line (gap b − r − y0 > 0), both
// transversal (∇h ≠ 0 on each). The gap is far below half a leaf (1/64 at leaf size 1/32).
#include <cmath>
#include <map>
#include <utility>

#include <gtest/gtest.h>

#include "zonotrace/trace/intersect.hpp"

namespace zonotrace {
namespace {

struct LoopNextToLine {
  double K, y0, a, r, gap;
  double b() const { return y0 + r + gap; }
};

double binom(int n, int k) {
  double c = 1;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

/// The bicubic height field z = sum a_kl u^k v^l over (u,v) = (x,y) in [0,1]^2, as a Bezier patch:
/// control points (i/3, j/3, b_ij) with the power-to-Bernstein conversion of the header comment.
BezierPatch bicubicFromPowerBasis(const double (&pw)[4][4]) {
  constexpr int n = 3, m = 3;
  std::vector<Vec3> pts;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= m; ++j) {
      double z = 0;
      for (int k = 0; k <= i; ++k)
        for (int l = 0; l <= j; ++l) z += binom(i, k) / binom(n, k) * binom(j, l) / binom(m, l) * pw[k][l];
      pts.push_back({static_cast<double>(i) / n, static_cast<double>(j) / m, z});
    }
  return BezierPatch(n, m, pts);
}

BezierPatch heightField(const LoopNextToLine& g) {
  constexpr int n = 3, m = 3;
  const double b = g.b();
  // q(u,v) = (u−a)² + (v−b)² − r² in the power basis, then h = K (v − y0) q.
  const std::map<std::pair<int, int>, double> q = {
      {{2, 0}, 1.0}, {{1, 0}, -2 * g.a}, {{0, 2}, 1.0}, {{0, 1}, -2 * b}, {{0, 0}, g.a * g.a + b * b - g.r * g.r}};
  double pw[n + 1][m + 1] = {};
  for (const auto& [kl, c] : q) {
    pw[kl.first][kl.second + 1] += g.K * c;
    pw[kl.first][kl.second] -= g.K * g.y0 * c;
  }
  return bicubicFromPowerBasis(pw);
}

BezierPatch planeZ0() { return BezierPatch(1, 1, {{-0.5, -0.5, 0}, {-0.5, 1.5, 0}, {1.5, -0.5, 0}, {1.5, 1.5, 0}}); }

void expectLineAndLoop(const LoopNextToLine& g) {
  const BezierPatch A = heightField(g);
  // The conversion is exact: spot-check the patch against h.
  for (double u : {0.1, 0.53, 0.9})
    for (double v : {0.2, 0.4, 0.77}) {
      const Vec3 p = A.evaluate(u, v);
      const double h = g.K * (v - g.y0) * ((u - g.a) * (u - g.a) + (v - g.b()) * (v - g.b()) - g.r * g.r);
      ASSERT_NEAR(p[2], h, 1e-9 * (1 + std::fabs(h)));
    }
  const IntersectionResult res = intersect(A, planeZ0(), {1e-6});
  ASSERT_EQ(res.status, ResultStatus::Complete) << res.statusReason;
  ASSERT_EQ(res.curves.size(), 2u) << "expected the line and the tiny loop";
  int open = 0, closed = 0;
  for (const auto& c : res.curves) {
    if (c.closed) {
      ++closed;
      double len = 0;
      for (std::size_t k = 0; k < c.points.size(); ++k) {
        const auto& p = c.points[k];
        const auto& q = c.points[(k + 1) % c.points.size()];
        len += std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]);
        EXPECT_NEAR(std::hypot(p[0] - g.a, p[1] - g.b()), g.r, 1e-3 * g.r + 1e-5);
        EXPECT_NEAR(p[2], 0.0, 1e-5);
      }
      EXPECT_NEAR(len, 2 * M_PI * g.r, 0.02 * g.r);
    } else {
      ++open;
      for (const auto& p : c.points) {
        EXPECT_NEAR(p[1], g.y0, 1e-5);
        EXPECT_NEAR(p[2], 0.0, 1e-5);
      }
      ASSERT_EQ(c.ends.size(), 2u);
    }
  }
  EXPECT_EQ(open, 1);
  EXPECT_EQ(closed, 1);
}

// The loop sits in the leaf row next to the line's (the line passes only near its leaves).
TEST(Coverage, TinyLoopBesideCurveIsFound) { expectLineAndLoop({1000, 0.4, 0.53, 0.002, 0.001}); }

// Line and loop share A's leaf row (y in [13/32, 14/32]).
TEST(Coverage, TinyLoopInTheCurvesLeafRowIsFound) { expectLineAndLoop({1000, 0.41, 0.53, 0.004, 0.002}); }

// Smaller and closer still, away from the middle of the patch.
TEST(Coverage, SmallerLoopCloserToCurveIsFound) { expectLineAndLoop({3000, 0.404, 0.7, 0.0015, 0.0008}); }

// Point 2 of the coverage argument (Regular leaves): two nearly parallel curves a fraction of
// a leaf apart, h = K (y − y0)(y − y1 − c x) — both lines cross A from u = 0 to u = 1,
// transversal (∇h = ±K (y1 + c x − y0) ≠ 0 on them), disjoint for y1 > y0.
std::size_t countParallelLines(double K, double y0, double y1, double c) {
  constexpr int n = 3, m = 3;
  double pw[n + 1][m + 1] = {};
  // (v − y0)(v − y1 − c u) = v² − (y0 + y1) v − c u v + y0 y1 + c y0 u
  pw[0][2] = K;
  pw[0][1] = -K * (y0 + y1);
  pw[1][1] = -K * c;
  pw[0][0] = K * y0 * y1;
  pw[1][0] = K * c * y0;
  const IntersectionResult res = intersect(bicubicFromPowerBasis(pw), planeZ0(), {1e-6});
  EXPECT_EQ(res.status, ResultStatus::Complete) << res.statusReason;
  for (const auto& cv : res.curves) {
    EXPECT_FALSE(cv.closed);
    // Each vertex lies on one of the two lines.
    for (const auto& p : cv.points)
      EXPECT_LT(std::min(std::fabs(p[1] - y0), std::fabs(p[1] - y1 - c * p[0])), 1e-5);
  }
  return res.curves.size();
}

TEST(Coverage, TwoNearlyParallelCurvesInOneLeafRowAreBothFound) {
  EXPECT_EQ(countParallelLines(100, 0.41, 0.414, 0.002), 2u);
  EXPECT_EQ(countParallelLines(100, 0.6, 0.605, -0.003), 2u);
}
TEST(Coverage, TwoParallelCurvesInOppositeBandsOfOneLeafRow) {
  EXPECT_EQ(countParallelLines(100, 0.41, 0.424, 0.0), 2u);
  EXPECT_EQ(countParallelLines(100, 0.4098, 0.434, 0.001), 2u);
}

}  // namespace
}  // namespace zonotrace
