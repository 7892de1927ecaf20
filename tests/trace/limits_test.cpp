// The request limits hold on generated inputs (tests/support/adversarial.hpp): a time limit, a
// small work budget and the output limits end in Incomplete with the reason, never in a result
// that says complete or runs on. Seeds of the slowest families (collapsed edges, close parallel
// curves), where the certificate takes longest.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "support/adversarial.hpp"
#include "zonotrace/patch/case_file.hpp"
#include "zonotrace/trace/intersect.hpp"

namespace zt = zonotrace;
namespace zts = zonotrace::testing;

TEST(RequestLimits, TimeLimitAndBudgetEndIncompleteWithTheirReason) {
  int timedOut = 0, budgeted = 0;
  for (zts::Family f : {zts::Family::SpherePole, zts::Family::ParallelCurves}) {
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      const zts::AdversarialPair pr = zts::generate(f, seed);
      zt::IntersectOptions o;
      o.tolerance = pr.tolerance;
      o.timeLimit = 0.02;
      const auto t0 = std::chrono::steady_clock::now();
      const zt::IntersectionResult r = zt::intersect(pr.a, pr.b, o);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      // The limit is checked between leaves and searches: one search may overrun it, bounded by
      // the budget; a loose wall-clock bound catches a limit that is not checked at all.
      EXPECT_LT(s, 5.0) << zts::familyName(f) << ":" << seed;
      if (r.status == zt::ResultStatus::Incomplete && r.statusReason.find("time limit") != std::string::npos) {
        ++timedOut;
        EXPECT_FALSE(r.unresolved.empty());
      }
      o.timeLimit = 0;
      o.workBudget = 2000;
      const zt::IntersectionResult rb = zt::intersect(pr.a, pr.b, o);
      EXPECT_LE(rb.stats.boxPairsTested, 2000u + 64u) << "one budget for the whole request";
      if (rb.status == zt::ResultStatus::Incomplete) ++budgeted;
    }
  }
  EXPECT_GT(timedOut, 0) << "no generated pair reached a 20 ms limit: the test no longer exercises it";
  EXPECT_GT(budgeted, 0);
}

// A sliver patch (a B-spline face's span 3.3e-9 wide in v, from a generated part) against a
// plane: marching along it takes tiny steps, and it ran 34 s past a 2 s limit while only the
// search checked the clock. The deadline is checked every marching step: the limit holds, and
// without the limit the same pair is still bounded by the output limits (not asserted here: slow).
TEST(RequestLimits, TimeLimitHoldsWhileMarchingOnASliverPatch) {
  const auto path = std::filesystem::path(ZT_CASES_DIR).parent_path() / "data" / "regression" / "sliver-patch-vs-plane.json";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  const zt::IntersectionCase c = zt::caseFromJson(nlohmann::json::parse(in));
  for (const double limit : {0.2, 1.0}) {
    zt::IntersectOptions o;
    o.tolerance = c.tolerance;
    o.timeLimit = limit;
    const auto t0 = std::chrono::steady_clock::now();
    const zt::IntersectionResult r = zt::intersect(c.a, c.b, o);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(s, limit + 1.0) << "limit " << limit;
    EXPECT_EQ(r.status, zt::ResultStatus::Incomplete);
    EXPECT_NE(r.statusReason.find("time limit"), std::string::npos) << r.statusReason;
  }
}

// The output limits at the limit and one past it, on generated pairs with a complete answer: with
// maxCurves (maxVertices) equal to the answer's count the result is the same complete answer; one
// less, Incomplete ("output limit") with only what fits.
TEST(RequestLimits, OutputLimitsAtAndOnePast) {
  int checked = 0;
  for (zts::Family f : {zts::Family::LoopBesideLine, zts::Family::TwoLoops, zts::Family::TinyLoop}) {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      const zts::AdversarialPair pr = zts::generate(f, seed);
      zt::IntersectOptions o;
      o.tolerance = pr.tolerance;
      const zt::IntersectionResult full = zt::intersect(pr.a, pr.b, o);
      if (full.status != zt::ResultStatus::Complete || full.curves.empty()) continue;
      std::size_t vertices = 0;
      for (const auto& c : full.curves) vertices += c.points.size();
      const std::string id = std::string(zts::familyName(f)) + ":" + std::to_string(seed);
      o.maxCurves = full.curves.size();
      o.maxVertices = vertices;
      const zt::IntersectionResult at = zt::intersect(pr.a, pr.b, o);
      EXPECT_EQ(at.status, zt::ResultStatus::Complete) << id << ": " << at.statusReason;
      EXPECT_EQ(at.curves.size(), full.curves.size()) << id;
      o.maxCurves = full.curves.size() - 1;
      const zt::IntersectionResult pastC = zt::intersect(pr.a, pr.b, o);
      EXPECT_EQ(pastC.status, zt::ResultStatus::Incomplete) << id;
      EXPECT_NE(pastC.statusReason.find("output limit"), std::string::npos) << id << ": " << pastC.statusReason;
      EXPECT_LE(pastC.curves.size(), o.maxCurves) << id;
      o.maxCurves = full.curves.size();
      o.maxVertices = vertices - 1;
      const zt::IntersectionResult pastV = zt::intersect(pr.a, pr.b, o);
      EXPECT_EQ(pastV.status, zt::ResultStatus::Incomplete) << id;
      std::size_t written = 0;
      for (const auto& c : pastV.curves) written += c.points.size();
      EXPECT_LE(written, vertices - 1) << id;
      ++checked;
    }
  }
  EXPECT_GE(checked, 6) << "too few generated pairs came out complete to test the limits";
}
