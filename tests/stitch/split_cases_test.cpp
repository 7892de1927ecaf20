// Stitching property test: every public case, its patches split at random knots into 2–9 pieces
// (de Casteljau sub-patches: the same surfaces), every piece pair intersected, the pieces mapped
// back to the unsplit parameters and stitched (zonotrace/stitch/stitch.hpp). The stitched answer
// must be the case's answer: the same closed / open / isolated counts, as many `branch` ends as
// the unsplit answer, no curve end left at a knot line, the total length within
// max(1e-4 rel, 10 tol), every vertex within tol of both surfaces and every oracle sample of the
// true intersection within 10 tol + the longest chord of the output (tests/support/oracle.hpp,
// independent of the engine). Knots are drawn uniformly or, one in three, through a vertex of the
// unsplit answer (a branch point, a loop, a tangency, an isolated point).
//
//   ZT_STITCH_SPLITS  splittings per case (default 20; the sanitizer build sets fewer)
//   ZT_STITCH_SEED    base seed (default 1)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "support/case_files.hpp"
#include "support/oracle.hpp"
#include "zonotrace/enclose/enclosure.hpp"
#include "zonotrace/patch/case_file.hpp"
#include "zonotrace/stitch/stitch.hpp"
#include "zonotrace/trace/intersect.hpp"

namespace zt = zonotrace;
namespace zts = zonotrace::testing;

namespace {

using P3 = std::array<double, 3>;

double dist3(const P3& a, const P3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }
double pointSegment(const P3& x, const P3& a, const P3& b) {
  const P3 d{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  double t = dd > 0 ? ((x[0] - a[0]) * d[0] + (x[1] - a[1]) * d[1] + (x[2] - a[2]) * d[2]) / dd : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return dist3(x, P3{a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]});
}

int envInt(const char* name, int fallback) {
  const char* s = std::getenv(name);
  return s != nullptr ? std::atoi(s) : fallback;
}

// Knots of [0,1] in one direction: `count` interior values, sorted, at least 0.02 apart and from
// the ends; a third of them through `special` values (coordinates of the unsplit answer).
std::vector<double> drawKnots(std::mt19937_64& rng, int count, const std::vector<double>& special) {
  std::uniform_real_distribution<double> uni(0.02, 0.98);
  std::vector<double> k;
  for (int tries = 0; static_cast<int>(k.size()) < count && tries < 100; ++tries) {
    double x = uni(rng);
    if (!special.empty() && rng() % 3 == 0) x = special[rng() % special.size()];
    if (x < 0.02 || x > 0.98) continue;
    if (std::any_of(k.begin(), k.end(), [&](double y) { return std::fabs(x - y) < 0.02; })) continue;
    k.push_back(x);
  }
  std::sort(k.begin(), k.end());
  k.insert(k.begin(), 0.0);
  k.push_back(1.0);
  return k;
}

std::vector<zt::ParamBox> grid(const std::vector<double>& ku, const std::vector<double>& kv) {
  std::vector<zt::ParamBox> boxes;
  for (std::size_t i = 0; i + 1 < ku.size(); ++i)
    for (std::size_t j = 0; j + 1 < kv.size(); ++j) boxes.push_back({ku[i], ku[i + 1], kv[j], kv[j + 1]});
  return boxes;
}

// Pieces per direction with nu·nv in [1, 9].
void drawCounts(std::mt19937_64& rng, int& nu, int& nv) {
  do {
    nu = 1 + static_cast<int>(rng() % 3);
    nv = 1 + static_cast<int>(rng() % 3);
  } while (nu * nv > 9);
}

class SplitCase : public ::testing::TestWithParam<std::string> {};

TEST_P(SplitCase, StitchedAnswerIsTheCaseAnswer) {
  const auto path = std::filesystem::path(ZT_CASES_DIR) / (GetParam() + ".json");
  const nlohmann::json j = zts::loadJson(path);
  const zt::IntersectionCase c = zt::caseFromJson(j);
  ASSERT_TRUE(c.expect.has_value());
  const auto& ex = *c.expect;
  const double tol = c.tolerance;
  const zts::OraclePatch OA = zts::OraclePatch::fromJson(j["a"]);
  const zts::OraclePatch OB = zts::OraclePatch::fromJson(j["b"]);
  const auto samples = zts::sampleIntersection(OA, OB, 64);
  const bool tangentialCase = GetParam() == "cylinder-plane-tangent-line";

  zt::IntersectOptions opts;
  opts.tolerance = tol;
  opts.splines = false;  // stitched pieces carry none (DESIGN.md "Curves as splines")
  const zt::IntersectionResult whole = zt::intersect(c.a, c.b, opts);
  int wholeBranchEnds = 0;
  std::vector<double> su, sv, ss, st;  // special knot values: the unsplit answer's coordinates
  for (const auto& cv : whole.curves) {
    for (const auto& e : cv.ends) wholeBranchEnds += e == "branch";
    for (std::size_t k = 0; k < cv.points.size(); k += std::max<std::size_t>(1, cv.points.size() / 8)) {
      su.push_back(cv.uvA[k][0]);
      sv.push_back(cv.uvA[k][1]);
      ss.push_back(cv.stB[k][0]);
      st.push_back(cv.stB[k][1]);
    }
    if (!cv.closed && !cv.points.empty()) {
      su.push_back(cv.uvA.back()[0]);
      sv.push_back(cv.uvA.back()[1]);
      ss.push_back(cv.stB.back()[0]);
      st.push_back(cv.stB.back()[1]);
    }
  }
  for (const auto& ip : whole.isolatedPoints) {
    su.push_back(ip.uvA[0]);
    sv.push_back(ip.uvA[1]);
    ss.push_back(ip.stB[0]);
    st.push_back(ip.stB[1]);
  }

  const int splits = envInt("ZT_STITCH_SPLITS", 20);
  const auto seed0 = static_cast<std::uint64_t>(envInt("ZT_STITCH_SEED", 1));
  const std::uint64_t nameHash = std::hash<std::string>{}(GetParam());
  int failures = 0;
  double seconds = 0;
  for (int k = 0; k < splits; ++k) {
    std::mt19937_64 rng(nameHash ^ (seed0 * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(k)));
    int au, av, bu, bv;
    do {
      drawCounts(rng, au, av);
      drawCounts(rng, bu, bv);
    } while (au * av * bu * bv == 1);
    const auto boxesA = grid(drawKnots(rng, au - 1, su), drawKnots(rng, av - 1, sv));
    const auto boxesB = grid(drawKnots(rng, bu - 1, ss), drawKnots(rng, bv - 1, st));
    std::string what = GetParam() + " split " + std::to_string(k) + " (" + std::to_string(au) + "x" +
                       std::to_string(av) + " / " + std::to_string(bu) + "x" + std::to_string(bv) + ")";
    SCOPED_TRACE(what);

    const auto t0 = std::chrono::steady_clock::now();
    std::vector<zt::stitch::Piece> pieces;
    std::vector<zt::IsolatedPoint> isolated;
    std::size_t overlaps = 0, incomplete = 0;
    std::string reason;
    std::size_t pairIndex = 0;
    for (const auto& ba : boxesA)
      for (const auto& bb : boxesB) {
        const zt::BezierPatch pa = c.a.subPatch(ba), pb = c.b.subPatch(bb);
        ++pairIndex;
        if (zt::boxesDisjoint(zt::controlPointBox(pa), zt::controlPointBox(pb))) continue;
        zt::IntersectOptions pieceOpts = opts;
        pieceOpts.pointLikePiecesAsPoints = false;  // the pieces are joined by stitch()
        const zt::IntersectionResult r = zt::intersect(pa, pb, pieceOpts);
        if (r.status != zt::ResultStatus::Complete) {
          ++incomplete;
          reason = r.statusReason;
        }
        overlaps += r.overlaps.size();
        const auto toFace = [](const zt::ParamBox& b, const zt::Point2& q) {
          return zt::Point2{b.u0 + q[0] * (b.u1 - b.u0), b.v0 + q[1] * (b.v1 - b.v0)};
        };
        for (const auto& cv : r.curves) {
          zt::stitch::Piece p{cv, ba, bb, pairIndex};
          for (auto& q : p.curve.uvA) q = toFace(ba, q);
          for (auto& q : p.curve.stB) q = toFace(bb, q);
          pieces.push_back(std::move(p));
        }
        for (auto ip : r.isolatedPoints) {
          ip.uvA = toFace(ba, ip.uvA);
          ip.stB = toFace(bb, ip.stB);
          isolated.push_back(ip);
        }
      }
    zt::stitch::StitchOptions so;
    so.tolerance = tol;
    const std::vector<zt::stitch::Piece> input = pieces;
    const zt::stitch::StitchResult res = zt::stitch::stitch(std::move(pieces), std::move(isolated), so);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const int before = ::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count();
    if (!tangentialCase) {
      EXPECT_EQ(incomplete, 0u) << reason;
    }
    EXPECT_EQ(overlaps > 0, ex.overlap);
    int closed = 0, open = 0, branchEnds = 0;
    double length = 0, maxChord = 0;
    for (const auto& sc : res.curves) {
      const auto& cv = sc.curve;
      (cv.closed ? closed : open)++;
      for (const auto& e : cv.ends) branchEnds += e == "branch";
      const std::size_t n = cv.points.size();
      const std::size_t chords = cv.closed ? n : n - 1;
      for (std::size_t i = 0; i < chords; ++i) {
        const double len = dist3(cv.points[i], cv.points[(i + 1) % n]);
        length += len;
        maxChord = std::max(maxChord, len);
      }
      int bad = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const double da = zts::closestPoint(OA, cv.points[i], cv.uvA[i], tol).distance;
        const double db = zts::closestPoint(OB, cv.points[i], cv.stB[i], tol).distance;
        if ((da > tol || db > tol) && ++bad <= 3)
          ADD_FAILURE() << "vertex " << i << " off the surfaces: d(A)=" << da << " d(B)=" << db;
      }
    }
    if (!ex.overlap) {
      EXPECT_EQ(closed, ex.closedLoops);
      EXPECT_EQ(open, ex.openCurves);
      EXPECT_EQ(static_cast<int>(res.isolatedPoints.size()), ex.isolatedPoints);
      EXPECT_EQ(branchEnds, wholeBranchEnds) << "branch points lost or made by the stitching";
      EXPECT_EQ(res.knotEnds, 0u) << "curve ends left at knot lines";
      if (ex.length) {
        EXPECT_NEAR(length, *ex.length, std::max(1e-4 * *ex.length, 10 * tol)) << "total length";
      }
      const double reach = 10 * tol + maxChord;
      int missed = 0;
      for (const auto& s : samples) {
        bool covered = std::any_of(res.isolatedPoints.begin(), res.isolatedPoints.end(),
                                   [&](const zt::IsolatedPoint& ip) { return dist3(s.xyz, ip.point) <= reach; });
        for (const auto& sc : res.curves) {
          const auto& cv = sc.curve;
          const std::size_t n = cv.points.size();
          if (covered) break;
          if (n == 1) covered = dist3(s.xyz, cv.points[0]) <= reach;
          for (std::size_t i = 0; i + (cv.closed ? 0 : 1) < n && !covered; ++i)
            covered = pointSegment(s.xyz, cv.points[i], cv.points[(i + 1) % n]) <= reach;
        }
        missed += !covered;
      }
      EXPECT_EQ(missed, 0) << missed << " of " << samples.size() << " oracle samples not covered";
    }
    if (::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count() != before) {
      ++failures;
      std::printf("[split] %s: %d closed, %d open, %zu isolated, %d branch ends, %zu copies dropped, %zu knot ends\n",
                  what.c_str(), closed, open, res.isolatedPoints.size(), branchEnds, res.copiesDropped, res.knotEnds);
      if (std::getenv("ZT_STITCH_VERBOSE"))
        for (const auto& p : input) {
          const auto& cv = p.curve;
          std::printf("  piece pair %zu: %zu vertices%s ends [%s %s] A [%g,%g]x[%g,%g] B [%g,%g]x[%g,%g]\n    front (%.9g %.9g %.9g) back (%.9g %.9g %.9g)\n",
                      p.source, cv.points.size(), cv.closed ? " closed" : "", cv.ends.size() == 2 ? cv.ends[0].c_str() : "",
                      cv.ends.size() == 2 ? cv.ends[1].c_str() : "", p.boxA.u0, p.boxA.u1, p.boxA.v0, p.boxA.v1, p.boxB.u0,
                      p.boxB.u1, p.boxB.v0, p.boxB.v1, cv.points.front()[0], cv.points.front()[1], cv.points.front()[2],
                      cv.points.back()[0], cv.points.back()[1], cv.points.back()[2]);
        }
    }
  }
  std::printf("[split] %-34s %d splittings, %d failed, %.2f s\n", GetParam().c_str(), splits, failures, seconds);
}

INSTANTIATE_TEST_SUITE_P(Cases, SplitCase, ::testing::ValuesIn(zts::caseNames(ZT_CASES_DIR)),
                         [](const auto& info) { return zts::gtestName(info.param); });

}  // namespace
