// Seeded property test on pieces of CAD's elementary surfaces at model sizes (planes, discs,
// cylinders, cones, spheres, tori; 10–400 units; tolerance 1e-3 or 1e-6): the generator is
// tests/support/revolved.hpp, its truth the pieces' analytic forms, never the engine.
//
// Every pair must RETURN: intersect() runs with the engine's default work budget and a time
// limit (the request's own option), and must come back within that limit plus a grace of 50 %
// and 10 s, whatever its status. A result that says complete must be RIGHT:
//   (a) coverage: every sampled truth point (sign changes of one piece's signed distance along a
//       dense grid of the other's parametrisation, kept inside both pieces) lies within
//       1.01 tol + 1e-12 L of the output (chords, closing chords, isolated points, overlaps are
//       not expected: the generator's pieces never coincide over an area);
//   (b) vertices: |A(uv_a) − p| ≤ tol and |B(st_b) − p| ≤ tol by the oracle's own rational
//       Bernstein sums, uv_a, st_b in [0,1]², and p within tol of both analytic surfaces;
//   (c) chords: every chord's midpoint within tol of both analytic surfaces (the engine checks
//       its chords at their midpoints: DESIGN.md);
//   (d) no component twice: no stretch longer than 20 tol of one curve within 2 tol of another,
//       and no isolated point within 2 tol of a curve (a curve through a pole or an apex comes
//       out once). Not on pairs drawn touching exactly: there one rounding of the nets can make
//       the contact two curves a rounding apart (a plane on a cone cuts it in two rulings), and
//       the contract lets components closer than 10 tol come out joined or apart.
// The fraction answered incomplete is reported; it is not asserted (near-tangent draws can be
// undecidable within the budget, and then incomplete is the right answer).
//
// Environment (read here, so they work in both builds; see tests/CMakeLists.txt):
//   ZT_REVOLVED_SEED   base seed (default 1)
//   ZT_REVOLVED_COUNT  number of pairs (default 40; 8 in the sanitizer build)
//   ZT_REVOLVED_ONLY   one seed, run alone and verbosely
//   ZT_REVOLVED_DEADLINE  time limit per pair in seconds (default 10; 60 under the sanitizers)
//   ZT_REVOLVED_CASES_OUT  directory: write failing and incomplete pairs there as case files
// Long mode (new seeds): ZT_REVOLVED_SEED=$RANDOM ZT_REVOLVED_COUNT=2000
//   build/tests/zt_test_trace --gtest_filter='RevolvedProperty*'   (scripts/revolved-sweep)
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/oracle.hpp"
#include "support/revolved.hpp"
#include "zonotrace/trace/intersect.hpp"

namespace zt = zonotrace;
namespace zts = zonotrace::testing;
using zt::Vec3;

namespace {

#ifdef ZT_TEST_SANITIZED
constexpr int kDefaultCount = 8;
constexpr double kDefaultDeadline = 60;
#else
constexpr int kDefaultCount = 40;
constexpr double kDefaultDeadline = 10;
#endif

std::string env(const char* name, const std::string& dflt = "") {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : dflt;
}

double dist(const Vec3& a, const Vec3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

double pointSegment(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 d{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  double t = dd > 0 ? ((x[0] - a[0]) * d[0] + (x[1] - a[1]) * d[1] + (x[2] - a[2]) * d[2]) / dd : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return dist(x, Vec3{a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]});
}

double pointCurve(const Vec3& x, const zt::IntersectionCurve& c) {
  const auto& P = c.points;
  double d = std::numeric_limits<double>::infinity();
  if (P.size() == 1) return dist(x, P[0]);
  for (std::size_t i = 0; i + 1 < P.size(); ++i) d = std::min(d, pointSegment(x, P[i], P[i + 1]));
  if (c.closed && P.size() > 2) d = std::min(d, pointSegment(x, P.back(), P.front()));
  return d;
}

double distanceToOutput(const Vec3& x, const zt::IntersectionResult& r) {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& c : r.curves) d = std::min(d, pointCurve(x, c));
  for (const auto& p : r.isolatedPoints) d = std::min(d, dist(x, p.point));
  return d;
}

std::string g(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

struct Verdict {
  bool complete = false;
  bool wrong = false;
  bool late = false;
  std::string why;
  double seconds = 0;
  std::size_t truthPoints = 0;
  std::string reason;
};

/// The checks of the header comment on one complete result.
std::string checkComplete(const zts::RevolvedPair& pr, const zt::IntersectionResult& r,
                          const std::vector<Vec3>& truth) {
  const double tol = pr.tolerance;
  const double eps = 1e-12 * pr.scale;
  const zts::OraclePatch oa = zts::toOracle(pr.a), ob = zts::toOracle(pr.b);
  std::ostringstream why;
  if (!r.overlaps.empty()) return "an overlap region where the pieces only cross";
  // (a) coverage.
  for (const Vec3& x : truth) {
    const double d = distanceToOutput(x, r);
    if (d > 1.01 * tol + eps) {
      why << "truth point (" << g(x[0]) << ", " << g(x[1]) << ", " << g(x[2]) << ") is " << g(d / tol)
          << " tol from the output (" << r.curves.size() << " curves, " << r.isolatedPoints.size() << " points)";
      return why.str();
    }
  }
  // (b) vertices and (c) chords.
  auto onSurfaces = [&](const Vec3& p, const zt::Point2& uv, const zt::Point2& st, const char* what) -> std::string {
    const double slackParam = 1e-12;
    if (uv[0] < -slackParam || uv[0] > 1 + slackParam || uv[1] < -slackParam || uv[1] > 1 + slackParam ||
        st[0] < -slackParam || st[0] > 1 + slackParam || st[1] < -slackParam || st[1] > 1 + slackParam)
      return std::string(what) + " outside a domain";
    const double ea = dist(p, zts::toDouble(oa.eval(uv[0], uv[1])));
    const double eb = dist(p, zts::toDouble(ob.eval(st[0], st[1])));
    const double fa = std::fabs(pr.pieceA.signedDistance(p)), fb = std::fabs(pr.pieceB.signedDistance(p));
    const double lim = tol * (1 + 1e-9) + eps;
    if (ea > lim || eb > lim || fa > lim || fb > lim)
      return std::string(what) + " off the surfaces: |A(uv)-p| " + g(ea / tol) + " tol, |B(st)-p| " + g(eb / tol) +
             " tol, analytic " + g(fa / tol) + " / " + g(fb / tol) + " tol";
    return {};
  };
  for (std::size_t c = 0; c < r.curves.size(); ++c) {
    const auto& C = r.curves[c];
    for (std::size_t i = 0; i < C.points.size(); ++i) {
      const std::string e = onSurfaces(C.points[i], C.uvA[i], C.stB[i], "vertex");
      if (!e.empty()) return "curve " + std::to_string(c) + " " + e;
    }
    const std::size_t n = C.points.size();
    const std::size_t chords = C.closed && n > 2 ? n : (n > 0 ? n - 1 : 0);
    for (std::size_t i = 0; i < chords; ++i) {
      const Vec3& p = C.points[i];
      const Vec3& q = C.points[(i + 1) % n];
      const Vec3 m{0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), 0.5 * (p[2] + q[2])};
      const double fa = std::fabs(pr.pieceA.signedDistance(m)), fb = std::fabs(pr.pieceB.signedDistance(m));
      if (fa > tol * (1 + 1e-9) + eps || fb > tol * (1 + 1e-9) + eps)
        return "curve " + std::to_string(c) + " chord " + std::to_string(i) + " midpoint " + g(std::max(fa, fb) / tol) +
               " tol off a surface";
    }
  }
  for (const auto& p : r.isolatedPoints) {
    const std::string e = onSurfaces(p.point, p.uvA, p.stB, "isolated point");
    if (!e.empty()) return e;
    for (std::size_t c = 0; c < r.curves.size() && !pr.touching; ++c)
      if (pointCurve(p.point, r.curves[c]) <= 2 * tol)
        return "isolated point within 2 tol of curve " + std::to_string(c) + " (a component twice)";
  }
  // (d) no curve twice: the length of curve i's chords with both ends within 2 tol of curve j.
  for (std::size_t i = 0; i < r.curves.size() && !pr.touching; ++i)
    for (std::size_t j = 0; j < r.curves.size(); ++j) {
      if (i == j) continue;
      const auto& P = r.curves[i].points;
      double along = 0;
      bool prevNear = false;
      for (std::size_t k = 0; k < P.size(); ++k) {
        const bool nearJ = pointCurve(P[k], r.curves[j]) <= 2 * tol;
        if (nearJ && prevNear) along += dist(P[k - 1], P[k]);
        prevNear = nearJ;
      }
      if (along > 20 * tol)
        return "curves " + std::to_string(i) + " and " + std::to_string(j) + " run together over " + g(along / tol) +
               " tol (a component twice)";
    }
  return {};
}

Verdict runPair(const zts::RevolvedPair& pr, double deadline) {
  Verdict v;
  zt::IntersectOptions opt;
  opt.tolerance = pr.tolerance;
  opt.timeLimit = deadline;
  const auto t0 = std::chrono::steady_clock::now();
  zt::IntersectionResult r;
  try {
    r = zt::intersect(pr.a, pr.b, opt);
  } catch (const std::exception& e) {
    v.wrong = true;
    v.why = std::string("threw: ") + e.what();
    return v;
  }
  v.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  v.late = v.seconds > 1.5 * deadline + 10;
  if (v.late) v.why = "returned after " + g(v.seconds) + " s (limit " + g(deadline) + " s)";
  v.complete = r.status == zt::ResultStatus::Complete;
  v.reason = r.statusReason;
  const std::vector<Vec3> truth = zts::sampleRevolvedIntersection(pr);
  v.truthPoints = truth.size();
  if (!v.complete) return v;
  const std::string e = checkComplete(pr, r, truth);
  if (!e.empty()) {
    v.wrong = true;
    v.why = e;
  }
  return v;
}

void writeCase(const zts::RevolvedPair& pr, const std::string& note) {
  const std::string dir = env("ZT_REVOLVED_CASES_OUT");
  if (dir.empty()) return;
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/revolved-" + std::to_string(pr.seed) + ".json") << zts::toCaseJson(pr, note).dump(1) << "\n";
}

}  // namespace

TEST(RevolvedProperty, EveryPairReturnsAndCompleteResultsAreRight) {
  const double deadline = std::stod(env("ZT_REVOLVED_DEADLINE", std::to_string(kDefaultDeadline)));
  std::vector<std::uint64_t> seeds;
  if (const std::string only = env("ZT_REVOLVED_ONLY"); !only.empty()) {
    seeds.push_back(std::stoull(only));
  } else {
    const std::uint64_t base = std::stoull(env("ZT_REVOLVED_SEED", "1"));
    const int count = std::stoi(env("ZT_REVOLVED_COUNT", std::to_string(kDefaultCount)));
    for (int i = 0; i < count; ++i) seeds.push_back(base + static_cast<std::uint64_t>(i));
  }
  const bool verbose = seeds.size() == 1;
  std::vector<Verdict> verdicts(seeds.size());
  std::atomic<std::size_t> next{0};
  std::mutex logMutex;
  const unsigned workers = std::max(1u, std::min<unsigned>(std::thread::hardware_concurrency(),
                                                           static_cast<unsigned>(seeds.size())));
  std::vector<std::thread> pool;
  for (unsigned w = 0; w < workers; ++w)
    pool.emplace_back([&] {
      for (std::size_t i; (i = next++) < seeds.size();) {
        const zts::RevolvedPair pr = zts::generateRevolved(seeds[i]);
        verdicts[i] = runPair(pr, deadline);
        const Verdict& v = verdicts[i];
        if (verbose || v.wrong || v.late || !v.complete) {
          std::lock_guard<std::mutex> lock(logMutex);
          std::printf("%s: %s %.2f s, %zu truth points%s%s%s\n", pr.description.c_str(),
                      v.wrong ? "WRONG" : (v.complete ? "complete" : "incomplete"), v.seconds, v.truthPoints,
                      v.complete ? "" : (" (" + v.reason + ")").c_str(), v.why.empty() ? "" : ": ",
                      v.why.c_str());
          if (v.wrong || v.late || !v.complete) writeCase(pr, v.wrong ? v.why : v.reason);
        }
      }
    });
  for (auto& t : pool) t.join();

  int complete = 0, wrong = 0, late = 0, crossing = 0;
  double total = 0, slowest = 0;
  std::uint64_t slowestSeed = 0;
  std::map<std::string, int> reasons;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const Verdict& v = verdicts[i];
    complete += v.complete;
    crossing += v.truthPoints > 0;
    wrong += v.wrong;
    late += v.late;
    total += v.seconds;
    if (v.seconds > slowest) {
      slowest = v.seconds;
      slowestSeed = seeds[i];
    }
    if (!v.complete && !v.wrong) ++reasons[v.reason.substr(0, 40)];
    EXPECT_FALSE(v.wrong) << "seed " << seeds[i] << ": " << v.why;
    EXPECT_FALSE(v.late) << "seed " << seeds[i] << ": " << v.why;
  }
  std::printf("revolved pieces: %zu pairs, %d complete, %d incomplete (%.1f %%), %d wrong, %d late; "
              "%d with sampled truth; %.1f s total, slowest seed %llu %.1f s\n",
              seeds.size(), complete, static_cast<int>(seeds.size()) - complete,
              100.0 * (static_cast<double>(seeds.size()) - complete) / static_cast<double>(seeds.size()), wrong, late,
              crossing, total, static_cast<unsigned long long>(slowestSeed), slowest);
  for (const auto& [why, n] : reasons) std::printf("  incomplete: %d × %s\n", n, why.c_str());
}

// The generator itself: the net is the analytic piece (dense samples of the Bézier patch by the
// oracle lie on the analytic surface and inside the piece), so a failure above is the engine's.
TEST(RevolvedGenerator, NetsAreTheAnalyticPieces) {
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    const zts::RevolvedPair pr = zts::generateRevolved(seed);
    const zts::OraclePatch oa = zts::toOracle(pr.a), ob = zts::toOracle(pr.b);
    for (int i = 0; i <= 8; ++i)
      for (int j = 0; j <= 8; ++j) {
        const Vec3 xa = zts::toDouble(oa.eval(i / 8.0L, j / 8.0L));
        const Vec3 xb = zts::toDouble(ob.eval(i / 8.0L, j / 8.0L));
        ASSERT_LE(std::fabs(pr.pieceA.signedDistance(xa)), 1e-11 * pr.scale) << pr.description;
        ASSERT_LE(std::fabs(pr.pieceB.signedDistance(xb)), 1e-11 * pr.scale) << pr.description;
        ASSERT_TRUE(pr.pieceA.contains(xa, 1e-9 * pr.scale)) << pr.description;
        ASSERT_TRUE(pr.pieceB.contains(xb, 1e-9 * pr.scale)) << pr.description;
      }
    // And the analytic parametrisation stays on its own surface.
    for (int i = 0; i <= 4; ++i)
      for (int j = 0; j <= 4; ++j)
        ASSERT_LE(std::fabs(pr.pieceA.signedDistance(pr.pieceA.point(i / 4.0, j / 4.0))), 1e-11 * pr.scale);
  }
}

// The truth sampler finds what it should on a pair with a known answer: a plane through the
// centre of a sphere piece that covers a whole hemisphere band gives points at distance r.
TEST(RevolvedGenerator, SamplerFindsAKnownCircle) {
  zts::RevolvedPair pr;
  pr.scale = 100;
  pr.tolerance = 1e-6;
  auto& s = pr.pieceA;
  s.kind = zts::RevolvedKind::Sphere;
  s.arcProfile = true;
  s.R = 0;
  s.r = 30;
  s.phi0 = -1.0;
  s.dPhi = 2.0;
  s.theta0 = 0.1;
  s.dTheta = 2.5;
  auto& p = pr.pieceB;
  p.kind = zts::RevolvedKind::Rectangle;
  p.hx = p.hy = 50;
  const auto pts = zts::sampleRevolvedIntersection(pr, 100);
  ASSERT_GT(pts.size(), 50u);
  for (const Vec3& x : pts) {
    EXPECT_NEAR(std::hypot(x[0], x[1], x[2]), 30, 1e-9);
    EXPECT_NEAR(x[2], 0, 1e-9);
  }
}
