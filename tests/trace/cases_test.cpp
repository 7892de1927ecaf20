// Per-case acceptance tests of zonotrace::intersect, checked against the independent oracle
// (tests/support/oracle.hpp), never against the engine's own evaluator or solvers.
//
// For every tests/cases/*.json:
//   - status complete; closed loops / open curves / isolated points / overlap exactly as expected;
//   - total 3D length (closed loops include the closing chord) within max(1e-4 rel, 10 tol);
//   - every vertex: A(uv_a) and B(st_b) (oracle evaluation) within tol of the vertex, and the
//     vertex within tol of each surface (oracle closestPoint); uv/st in [0,1]²; the three
//     representations have equal vertex counts;
//   - every chord midpoint (including a closed loop's closing chord) within tol of both surfaces;
//   - closed loops do not repeat their first vertex;
//   - completeness: every oracle sample point lies within 10 tol + (longest chord) of the output
//     (a curve polyline or an isolated point), or inside an overlap region.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "support/case_files.hpp"
#include "support/oracle.hpp"
#include "zonotrace/patch/case_file.hpp"
#include "zonotrace/result/intersection_result.hpp"
#include "zonotrace/trace/intersect.hpp"

namespace zt = zonotrace;
namespace zts = zonotrace::testing;

namespace {

using P3 = std::array<double, 3>;
using P2 = std::array<double, 2>;

double dist3(const P3& a, const P3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }
double dist3(const P3& a, const zts::LV3& b) {
  return static_cast<double>(std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2])));
}

double pointSegment(const P3& x, const P3& a, const P3& b) {
  const P3 d{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  double t = dd > 0 ? ((x[0] - a[0]) * d[0] + (x[1] - a[1]) * d[1] + (x[2] - a[2]) * d[2]) / dd : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return dist3(x, P3{a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]});
}

double pointSegment2(const P2& x, const P2& a, const P2& b) {
  const double dx = b[0] - a[0], dy = b[1] - a[1], dd = dx * dx + dy * dy;
  double t = dd > 0 ? ((x[0] - a[0]) * dx + (x[1] - a[1]) * dy) / dd : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(x[0] - a[0] - t * dx, x[1] - a[1] - t * dy);
}

// Inside the polygon (even-odd rule) or within `slack` of its boundary.
bool inPolygon(const P2& x, const std::vector<P2>& poly, double slack) {
  if (poly.size() < 3) return false;
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if (pointSegment2(x, poly[j], poly[i]) <= slack) return true;
    if ((poly[i][1] > x[1]) != (poly[j][1] > x[1]) &&
        x[0] < (poly[j][0] - poly[i][0]) * (x[1] - poly[i][1]) / (poly[j][1] - poly[i][1]) + poly[i][0])
      in = !in;
  }
  return in;
}

bool inUnit(const P2& p) { return p[0] >= 0 && p[0] <= 1 && p[1] >= 0 && p[1] <= 1; }

class IntersectCase : public ::testing::TestWithParam<std::string> {};

TEST_P(IntersectCase, Matches) {
  const auto path = std::filesystem::path(ZT_CASES_DIR) / (GetParam() + ".json");
  const nlohmann::json j = zts::loadJson(path);
  const zt::IntersectionCase c = zt::caseFromJson(j);
  ASSERT_TRUE(c.expect.has_value());
  const auto& ex = *c.expect;
  const double tol = c.tolerance;
  const zts::OraclePatch A = zts::OraclePatch::fromJson(j["a"]);
  const zts::OraclePatch B = zts::OraclePatch::fromJson(j["b"]);

  zt::IntersectOptions opts;
  opts.tolerance = tol;
  const auto t0 = std::chrono::steady_clock::now();
  const zt::IntersectionResult r = zt::intersect(c.a, c.b, opts);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  int closed = 0, open = 0;
  std::size_t vertices = 0;
  for (const auto& cv : r.curves) {
    (cv.closed ? closed : open)++;
    vertices += cv.points.size();
  }
  std::printf("[case] %-34s intersect %.3f s: %d closed, %d open, %zu isolated, %zu overlaps, %zu vertices, status %s\n",
              GetParam().c_str(), seconds, closed, open, r.isolatedPoints.size(), r.overlaps.size(), vertices,
              zt::toString(r.status));

  // Status and topology: every public case is complete, the tangential line of
  // cylinder-plane-tangent-line included (proven by the second-order band, docs/DESIGN.md).
  EXPECT_EQ(r.status, zt::ResultStatus::Complete) << r.statusReason;
  EXPECT_TRUE(r.unresolved.empty()) << r.unresolved.size() << " unresolved pairs";
  EXPECT_EQ(closed, ex.closedLoops);
  EXPECT_EQ(open, ex.openCurves);
  EXPECT_EQ(static_cast<int>(r.isolatedPoints.size()), ex.isolatedPoints);
  EXPECT_EQ(!r.overlaps.empty(), ex.overlap);

  // Per-curve accuracy, checked with the oracle only.
  double length = 0, maxChord = 0;
  for (std::size_t ci = 0; ci < r.curves.size(); ++ci) {
    const auto& cv = r.curves[ci];
    const std::string where = "curve " + std::to_string(ci);
    ASSERT_EQ(cv.points.size(), cv.uvA.size()) << where;
    ASSERT_EQ(cv.points.size(), cv.stB.size()) << where;
    ASSERT_GE(cv.points.size(), cv.closed ? 3u : 2u) << where;
    if (cv.closed) {
      EXPECT_TRUE(cv.ends.empty()) << where;
      EXPECT_GT(dist3(cv.points.front(), cv.points.back()), 0.0) << where << ": closed loop repeats its first vertex";
      EXPECT_NE(cv.uvA.front(), cv.uvA.back()) << where << ": closed loop repeats its first vertex (uv_a)";
    } else {
      EXPECT_EQ(cv.ends.size(), 2u) << where;
    }
    int bad = 0;
    for (std::size_t k = 0; k < cv.points.size(); ++k) {
      const P3& x = cv.points[k];
      const P2 &uv = cv.uvA[k], &st = cv.stB[k];
      const bool ok = inUnit(uv) && inUnit(st);
      EXPECT_TRUE(ok) << where << " vertex " << k << ": uv/st outside [0,1]^2";
      const double ea = dist3(x, A.eval(std::clamp(uv[0], 0.0, 1.0), std::clamp(uv[1], 0.0, 1.0)));
      const double eb = dist3(x, B.eval(std::clamp(st[0], 0.0, 1.0), std::clamp(st[1], 0.0, 1.0)));
      const double pa = zts::closestPoint(A, x, uv, tol).distance;
      const double pb = zts::closestPoint(B, x, st, tol).distance;
      if (ea > tol || eb > tol || pa > tol || pb > tol) {
        if (++bad <= 5)
          ADD_FAILURE() << where << " vertex " << k << ": |A(uv)-x|=" << ea << " |B(st)-x|=" << eb
                        << " d(x,A)=" << pa << " d(x,B)=" << pb << " tol " << tol;
      }
    }
    EXPECT_EQ(bad, 0) << where << ": vertices off the surfaces";
    // Chords (the closing chord of a loop included): midpoint within tol of both surfaces.
    const std::size_t n = cv.points.size();
    const std::size_t chords = cv.closed ? n : n - 1;
    int badMid = 0;
    for (std::size_t k = 0; k < chords; ++k) {
      const std::size_t k2 = (k + 1) % n;
      const P3 &x0 = cv.points[k], &x1 = cv.points[k2];
      const double len = dist3(x0, x1);
      length += len;
      maxChord = std::max(maxChord, len);
      const P3 mid{(x0[0] + x1[0]) / 2, (x0[1] + x1[1]) / 2, (x0[2] + x1[2]) / 2};
      const P2 uvm{(cv.uvA[k][0] + cv.uvA[k2][0]) / 2, (cv.uvA[k][1] + cv.uvA[k2][1]) / 2};
      const P2 stm{(cv.stB[k][0] + cv.stB[k2][0]) / 2, (cv.stB[k][1] + cv.stB[k2][1]) / 2};
      const double da = zts::closestPoint(A, mid, uvm, tol).distance;
      const double db = zts::closestPoint(B, mid, stm, tol).distance;
      if (da > tol || db > tol) {
        if (++badMid <= 5)
          ADD_FAILURE() << where << " chord " << k << (k + 1 == n ? " (closing)" : "") << ": midpoint d(A)=" << da
                        << " d(B)=" << db << " tol " << tol << " chord length " << len;
      }
    }
    EXPECT_EQ(badMid, 0) << where << ": chord midpoints off the surfaces";
  }
  for (std::size_t k = 0; k < r.isolatedPoints.size(); ++k) {
    const auto& ip = r.isolatedPoints[k];
    EXPECT_TRUE(inUnit(ip.uvA) && inUnit(ip.stB)) << "isolated point " << k;
    EXPECT_LE(dist3(ip.point, A.eval(ip.uvA[0], ip.uvA[1])), tol) << "isolated point " << k;
    EXPECT_LE(dist3(ip.point, B.eval(ip.stB[0], ip.stB[1])), tol) << "isolated point " << k;
    EXPECT_LE(zts::closestPoint(A, ip.point, ip.uvA, tol).distance, tol) << "isolated point " << k;
    EXPECT_LE(zts::closestPoint(B, ip.point, ip.stB, tol).distance, tol) << "isolated point " << k;
  }
  for (std::size_t k = 0; k < r.overlaps.size(); ++k) {
    const auto& ov = r.overlaps[k];
    EXPECT_GE(ov.uvA.size(), 3u) << "overlap " << k;
    EXPECT_GE(ov.stB.size(), 3u) << "overlap " << k;
    for (const auto& uv : ov.uvA) {
      EXPECT_TRUE(inUnit(uv)) << "overlap " << k;
      const P3 x = zts::toDouble(A.eval(std::clamp(uv[0], 0.0, 1.0), std::clamp(uv[1], 0.0, 1.0)));
      EXPECT_LE(zts::closestPoint(B, x, {0.5, 0.5}, tol).distance, tol) << "overlap " << k << " uv_a vertex (" << uv[0] << "," << uv[1] << ") off B";
    }
    for (const auto& st : ov.stB) {
      EXPECT_TRUE(inUnit(st)) << "overlap " << k;
      const P3 x = zts::toDouble(B.eval(std::clamp(st[0], 0.0, 1.0), std::clamp(st[1], 0.0, 1.0)));
      EXPECT_LE(zts::closestPoint(A, x, {0.5, 0.5}, tol).distance, tol) << "overlap " << k << " st_b vertex (" << st[0] << "," << st[1] << ") off A";
    }
  }

  if (ex.length) {
    const double allowed = std::max(1e-4 * *ex.length, 10 * tol);
    EXPECT_NEAR(length, *ex.length, allowed) << "total polyline length";
  }

  // Completeness against the oracle: no branch missed.
  const auto t1 = std::chrono::steady_clock::now();
  const auto samples = zts::sampleIntersection(A, B, 64);
  const double oracleSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  const double reach = 10 * tol + maxChord;
  int missed = 0;
  for (const auto& s : samples) {
    bool covered = false;
    for (const auto& ov : r.overlaps)
      if (inPolygon(s.uv, ov.uvA, 1e-6) || inPolygon(s.st, ov.stB, 1e-6)) covered = true;
    for (const auto& ip : r.isolatedPoints)
      if (!covered && dist3(s.xyz, ip.point) <= reach) covered = true;
    for (const auto& cv : r.curves) {
      if (covered) break;
      const std::size_t n = cv.points.size();
      if (n == 1 && dist3(s.xyz, cv.points[0]) <= reach) covered = true;
      const std::size_t chords = cv.closed ? n : (n ? n - 1 : 0);
      for (std::size_t k = 0; k < chords && !covered; ++k)
        if (pointSegment(s.xyz, cv.points[k], cv.points[(k + 1) % n]) <= reach) covered = true;
    }
    if (!covered && ++missed <= 5)
      ADD_FAILURE() << "oracle intersection point (" << s.xyz[0] << "," << s.xyz[1] << "," << s.xyz[2] << ") uv_a ("
                    << s.uv[0] << "," << s.uv[1] << ") st_b (" << s.st[0] << "," << s.st[1]
                    << ") is not within " << reach << " of the output" << (s.tangential ? " [tangential]" : "");
  }
  EXPECT_EQ(missed, 0) << missed << " of " << samples.size() << " oracle samples not covered: a branch was missed";
  std::printf("[case] %-34s oracle %.3f s: %zu samples, length %.12g (expected %s), max chord %.3g\n",
              GetParam().c_str(), oracleSeconds, samples.size(), length,
              ex.length ? std::to_string(*ex.length).c_str() : "n/a", maxChord);
}

INSTANTIATE_TEST_SUITE_P(Cases, IntersectCase, ::testing::ValuesIn(zts::caseNames(ZT_CASES_DIR)),
                         [](const auto& info) { return zts::gtestName(info.param); });

}  // namespace
