// The stitch contract on constructed pieces (exact polylines, labels as the engine writes them):
// seams close a curve, copies along a knot line come out once, ends meeting in threes or more are
// branch points, chains are monotone, an end at a knot without a partner is counted.
#include <gtest/gtest.h>

#include <cmath>

#include "zonotrace/stitch/stitch.hpp"

namespace zt = zonotrace;
namespace zs = zonotrace::stitch;

namespace {

constexpr double kTol = 1e-6;

// A straight piece from a to b (n + 1 vertices) with end labels; parameters follow x and y.
zs::Piece line(const zt::Point3& a, const zt::Point3& b, const std::string& e0, const std::string& e1,
               zt::ParamBox boxA, std::size_t source, int n = 8) {
  zs::Piece p;
  p.boxA = boxA;
  p.boxB = {};
  p.source = source;
  for (int k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) / n;
    const zt::Point3 x{a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])};
    p.curve.points.push_back(x);
    p.curve.uvA.push_back({x[0], x[1]});
    p.curve.stB.push_back({x[0], x[1]});
  }
  p.curve.ends = {e0, e1};
  return p;
}

zs::StitchOptions unitFaces() {
  zs::StitchOptions o;
  o.tolerance = kTol;
  return o;
}

TEST(Stitch, PiecesMeetingAtAKnotJoinInOrder) {
  // Three pieces of the line y = 0.3 across knots u = 0.4 and u = 0.7, the middle one reversed.
  std::vector<zs::Piece> in;
  in.push_back(line({0, 0.3, 0}, {0.4, 0.3, 0}, "a:u=0", "a:u=1", {0, 0.4, 0, 1}, 0));
  in.push_back(line({0.7, 0.3, 0}, {0.4, 0.3, 0}, "a:u=1", "a:u=0", {0.4, 0.7, 0, 1}, 1));
  in.push_back(line({0.7, 0.3, 0}, {1, 0.3, 0}, "a:u=0", "a:u=1", {0.7, 1, 0, 1}, 2));
  const zs::StitchResult r = zs::stitch(in, {}, unitFaces());
  ASSERT_EQ(r.curves.size(), 1u);
  const auto& c = r.curves[0].curve;
  EXPECT_FALSE(c.closed);
  EXPECT_EQ(c.points.size(), 3u * 9u - 2u);  // junction vertices kept once
  for (std::size_t k = 1; k < c.points.size(); ++k)
    EXPECT_GT(std::fabs(c.points[k][0] - c.points[0][0]), std::fabs(c.points[k - 1][0] - c.points[0][0]))
        << "vertex order not monotone at " << k;
  EXPECT_EQ(r.curves[0].sources.size(), 3u);
  EXPECT_EQ(r.knotEnds, 0u);
}

TEST(Stitch, ACurveAlongAKnotLineFromBothNeighboursComesOutOnce) {
  // The line u = 0.5 lies on the knot between two patches: both pairs return it (one reversed,
  // other vertices); it must come out once, open, not as a loop of twice the length.
  std::vector<zs::Piece> in;
  in.push_back(line({0.5, 0, 0}, {0.5, 1, 0}, "a:v=0", "a:v=1", {0, 0.5, 0, 1}, 0, 10));
  in.push_back(line({0.5, 1, 0}, {0.5, 0, 0}, "a:v=1", "a:v=0", {0.5, 1, 0, 1}, 1, 7));
  const zs::StitchResult r = zs::stitch(in, {}, unitFaces());
  ASSERT_EQ(r.curves.size(), 1u);
  EXPECT_FALSE(r.curves[0].curve.closed);
  EXPECT_EQ(r.copiesDropped, 1u);
  EXPECT_EQ(r.knotEnds, 0u);
}

TEST(Stitch, FourEndsAtOnePointAreABranchPoint) {
  // Two crossing lines split by the knots through their crossing point (0.5, 0.5): four pieces
  // end there; a greedy join would make two bent curves (or a loop). They stay four, each with a
  // branch end at the crossing.
  std::vector<zs::Piece> in;
  in.push_back(line({0, 0, 0}, {0.5, 0.5, 0}, "a:u=0", "a:u=1", {0, 0.5, 0, 0.5}, 0));
  in.push_back(line({0.5, 0.5, 0}, {1, 1, 0}, "a:u=0", "a:u=1", {0.5, 1, 0.5, 1}, 1));
  in.push_back(line({1, 0, 0}, {0.5, 0.5, 0}, "a:u=1", "a:u=0", {0.5, 1, 0, 0.5}, 2));
  in.push_back(line({0.5, 0.5, 0}, {0, 1, 0}, "a:u=1", "a:u=0", {0, 0.5, 0.5, 1}, 3));
  const zs::StitchResult r = zs::stitch(in, {}, unitFaces());
  ASSERT_EQ(r.curves.size(), 4u);
  EXPECT_EQ(r.branchPoints, 1u);
  for (const auto& c : r.curves) {
    const bool branchEnd = c.curve.ends[0] == "branch" || c.curve.ends[1] == "branch";
    EXPECT_TRUE(branchEnd);
  }
}

TEST(Stitch, ASeamClosesTheCurve) {
  // A circle around a closed surface: one patch pair covers the whole face, its curve runs from
  // the u = 0 edge to the u = 1 edge, which are the same 3D points (the seam).
  zs::Piece p;
  p.boxA = {};
  p.source = 0;
  const int n = 32;
  for (int k = 0; k <= n; ++k) {
    const double u = static_cast<double>(k) / n, a = 2 * M_PI * u;
    p.curve.points.push_back({std::cos(a), std::sin(a), 0.25});
    p.curve.uvA.push_back({u, 0.25});
    p.curve.stB.push_back({u, 0.5});
  }
  p.curve.points.back() = p.curve.points.front();  // the seam: u = 1 is u = 0
  p.curve.ends = {"a:u=0", "a:u=1"};
  const zs::StitchResult r = zs::stitch({p}, {}, unitFaces());
  ASSERT_EQ(r.curves.size(), 1u);
  EXPECT_TRUE(r.curves[0].curve.closed);
  EXPECT_EQ(r.curves[0].curve.points.size(), static_cast<std::size_t>(n));  // first vertex not repeated
  EXPECT_TRUE(r.curves[0].curve.ends.empty());
}

TEST(Stitch, AnEndAtAKnotWithoutPartnerIsCounted) {
  std::vector<zs::Piece> in;
  in.push_back(line({0, 0.3, 0}, {0.4, 0.3, 0}, "a:u=0", "a:u=1", {0, 0.4, 0, 1}, 0));
  const zs::StitchResult r = zs::stitch(in, {}, unitFaces());
  ASSERT_EQ(r.curves.size(), 1u);
  EXPECT_EQ(r.knotEnds, 1u);  // the u = 0.4 end: the neighbour's piece is missing
}

TEST(Stitch, ACornerPieceShorterThanTheJunctionIsBridged) {
  // The curve cuts the corner of a third patch by less than the junction distance: the pieces on
  // either side join across it, and the short piece is no curve of its own.
  std::vector<zs::Piece> in;
  in.push_back(line({0, 0.3, 0}, {0.4, 0.3, 0}, "a:u=0", "a:u=1", {0, 0.4, 0, 1}, 0));
  in.push_back(line({0.4, 0.3, 0}, {0.4 + 0.5 * kTol, 0.3, 0}, "a:u=0", "a:v=1", {0.4, 1, 0, 0.3}, 1, 1));
  in.push_back(line({0.4 + 0.5 * kTol, 0.3, 0}, {1, 0.3, 0}, "a:v=0", "a:u=1", {0.4, 1, 0.3, 1}, 2));
  const zs::StitchResult r = zs::stitch(in, {}, unitFaces());
  ASSERT_EQ(r.curves.size(), 1u);
  EXPECT_EQ(r.knotEnds, 0u);
}

TEST(Stitch, IsolatedPointsOnceAndNotOnACurve) {
  std::vector<zs::Piece> in;
  in.push_back(line({0, 0.3, 0}, {1, 0.3, 0}, "a:u=0", "a:u=1", {}, 0));
  zt::IsolatedPoint onCurve{{0.5, 0.3, 0}, {0.5, 0.3}, {0.5, 0.3}};
  zt::IsolatedPoint apart{{0.5, 0.8, 0}, {0.5, 0.8}, {0.5, 0.8}};
  const zs::StitchResult r = zs::stitch(in, {onCurve, apart, apart}, unitFaces());
  ASSERT_EQ(r.isolatedPoints.size(), 1u);
  EXPECT_EQ(r.isolatedPoints[0].point[1], 0.8);
}

}  // namespace

namespace {

TEST(Stitch, AChainOfShortPiecesAtACoarseToleranceIsOneCurve) {
  // At tolerance 1e-3 a line crosses three patches narrower than the junction distance (knots
  // 8e-4 apart): each short piece is part of the curve. Dropping them left a gap of 2.4e-3 > 2 tol
  // between the long pieces and two ends unjoined.
  zs::StitchOptions o;
  o.tolerance = 1e-3;
  const double k[] = {0.4, 0.4008, 0.4016, 0.4024};
  std::vector<zs::Piece> in;
  in.push_back(line({0, 0.3, 0}, {k[0], 0.3, 0}, "a:u=0", "a:u=1", {0, k[0], 0, 1}, 0));
  for (int i = 0; i < 3; ++i)  // the short ones, every other reversed
    in.push_back(i % 2 == 0 ? line({k[i], 0.3, 0}, {k[i + 1], 0.3, 0}, "a:u=0", "a:u=1", {k[i], k[i + 1], 0, 1}, 1u + i, 2)
                            : line({k[i + 1], 0.3, 0}, {k[i], 0.3, 0}, "a:u=1", "a:u=0", {k[i], k[i + 1], 0, 1}, 1u + i, 2));
  in.push_back(line({1, 0.3, 0}, {k[3], 0.3, 0}, "a:u=1", "a:u=0", {k[3], 1, 0, 1}, 4));
  const zs::StitchResult r = zs::stitch(in, {}, o);
  ASSERT_EQ(r.curves.size(), 1u);
  EXPECT_EQ(r.knotEnds, 0u);
  const auto& c = r.curves[0].curve;
  double length = 0;
  for (std::size_t i = 1; i < c.points.size(); ++i) {
    const double step = c.points[i][0] - c.points[i - 1][0];
    EXPECT_GE(step * (c.points.back()[0] - c.points.front()[0]), 0.0) << "vertex order not monotone at " << i;
    length += std::fabs(step);
  }
  EXPECT_NEAR(length, 1.0, 1e-12);
  EXPECT_EQ(r.curves[0].sources.size(), 5u);
}

TEST(Stitch, FourEndsAtASingularPointOnASeamAreABranchPointWhateverTheirParameters) {
  // Face A is closed in u (a seam at u = 0 ≡ 1); a tangency point X of the two faces lies on that
  // seam and on B's knot s = 0.5. The four branches' ends there carry B's knot labels, and at a
  // tangency their A parameters are only known to about 1e-7 (here 7e-8 off the seam): by their
  // parameters, the ends in A's first patch and those in its last are no neighbours, and joining
  // each pair made two curves through X. By 3D distance they are one branch point.
  zs::StitchOptions o;
  o.tolerance = 1e-6;
  const zt::Point3 X{0, 0, 1};
  std::vector<zs::Piece> in;
  const double off = 7e-8;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) {
      zs::Piece p;
      p.boxA = a == 0 ? zt::ParamBox{0, 0.5, 0, 1} : zt::ParamBox{0.5, 1, 0, 1};
      p.boxB = b == 0 ? zt::ParamBox{0, 0.5, 0, 1} : zt::ParamBox{0.5, 1, 0, 1};
      p.source = static_cast<std::size_t>(2 * a + b);
      const zt::Point3 far{a == 0 ? 0.3 : -0.3, b == 0 ? -0.3 : 0.3, 0.9};
      for (int k = 0; k <= 8; ++k) {
        const double t = k / 8.0;
        p.curve.points.push_back({X[0] + t * (far[0] - X[0]), X[1] + t * (far[1] - X[1]), X[2] + t * (far[2] - X[2])});
        p.curve.uvA.push_back({a == 0 ? off + 0.2 * t : 1 - off - 0.2 * t, 0.5 + 0.2 * t * (b == 0 ? -1 : 1)});
        p.curve.stB.push_back({b == 0 ? 0.5 - 0.2 * t : 0.5 + 0.2 * t, 0.5});
      }
      p.curve.ends = {b == 0 ? "b:s=1" : "b:s=0", ""};
      in.push_back(std::move(p));
    }
  const zs::StitchResult r = zs::stitch(in, {}, o);
  ASSERT_EQ(r.curves.size(), 4u);
  EXPECT_EQ(r.branchPoints, 1u);
  for (const auto& c : r.curves) EXPECT_EQ(c.curve.ends[0], "branch");
  EXPECT_EQ(r.knotEnds, 0u);
}

}  // namespace
