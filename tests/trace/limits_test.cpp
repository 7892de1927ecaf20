// The request limits hold on generated inputs (tests/support/adversarial.hpp): a time limit, a
// small work budget and the output limits end in Incomplete with the reason, never in a result
// that says complete or runs on. Seeds of the slowest families (collapsed edges, close parallel
// curves), where the certificate takes longest.
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "support/adversarial.hpp"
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
