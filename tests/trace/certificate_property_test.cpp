// Seeded property test of intersect()'s certificate: a result that says "complete" must be RIGHT.
//
// Pairs come from the adversarial generator (tests/support/adversarial.hpp), whose truth is exact
// (segments and circular arcs). For each pair, intersect() runs with the engine's default work
// budget (and a watchdog deadline that cancels it). A complete
// result is WRONG when any of these fails (all evaluation by the engine-independent oracle):
//   (a) coverage: every truth sample lies within 1.1 tol + 2 e/sin(angle) of the output (chords of
//       the curves, closed loops including the closing chord, isolated points), e = the largest
//       vertex-to-surface error of the output, angle = the pair's minimum crossing angle;
//   (b) vertices: |A(uv_a) - p| <= tol and |B(st_b) - p| <= tol, uv_a/st_b in [0,1]^2, and p within
//       tol + 2 (eA + eB)/sin(angle) of the truth (no spurious curves or points); no overlaps;
//   (c) topology: when the truth components are more than 10 tol apart, exactly as many closed
//       loops / open curves / isolated points as the truth (a curve through a collapsed edge counts
//       once; no isolated point at a pole a curve passes through). Otherwise (branches meeting at a
//       cone apex) at most as many curves as the truth and no extra isolated points.
//
// Environment:
//   ZT_PROPERTY_SEED   base seed (default 1); family f uses seeds base, base+1, ...
//   ZT_PROPERTY_COUNT  number of pairs (default 1000), split evenly over the 6 families
//   ZT_PROPERTY_ONLY   "family:seed", e.g. "loop-line:17": run that pair alone, verbosely
//   ZT_PROPERTY_FAMILIES  comma-separated family names: run only those (each still gets COUNT/6)
//   ZT_PROPERTY_BUDGET IntersectOptions.workBudget (default: the engine's, IntersectOptions{})
//   ZT_PROPERTY_DEADLINE  seconds before a pair is cancelled (default 60; counted incomplete)
//   ZT_PROPERTY_THREADS   workers running the engine (default: the hardware's threads)
//   ZT_PROPERTY_CASES_OUT directory: write the wrong pairs there as case files (FORMAT.md), at most
//                      ZT_PROPERTY_CASES_MAX (default 10)
// With the engine's default budget, the fraction answered incomplete for want of work (the budget,
// an undecided region; not the watchdog, which depends on the machine's load) must stay under 1 %:
// work units are deterministic, so this is a property of the seeds, not of timing. With a budget
// given (the sanitizer build's shorter run) incomplete results are only counted.
// Long mode (new seeds): ZT_PROPERTY_SEED=$RANDOM ZT_PROPERTY_COUNT=20000
//   build/tests/zt_test_trace --gtest_filter=CertificateProperty*
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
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

#include "support/adversarial.hpp"
#include "support/oracle.hpp"
#include "zonotrace/trace/intersect.hpp"

namespace zt = zonotrace;
namespace zts = zonotrace::testing;
using zt::Vec3;
using zts::Family;
using Kind = zts::TruthComponent::Kind;

namespace {

std::string env(const char* name, const std::string& dflt = "") {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : dflt;
}

double dist(const Vec3& a, const Vec3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }
double dist(const Vec3& a, const zts::LV3& b) { return dist(a, zts::toDouble(b)); }

double pointSegment(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 d{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  double t = dd > 0 ? ((x[0] - a[0]) * d[0] + (x[1] - a[1]) * d[1] + (x[2] - a[2]) * d[2]) / dd : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return dist(x, Vec3{a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]});
}

std::string g(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

struct Verdict {
  bool wrong = false;
  std::vector<std::string> why;
  void fail(const std::string& s) {
    wrong = true;
    if (why.size() < 6) why.push_back(s);
  }
};

Verdict check(const zts::AdversarialPair& pr, const zt::IntersectionResult& res) {
  Verdict v;
  const double tol = pr.tolerance;
  // How far from the truth a point within e of both surfaces can be: e / sin(angle) across a
  // transversal curve, √(e/κ) beside a touching one (AdversarialPair::touchCurvature).
  const double sinA = std::sin(pr.minCrossingAngle);
  const auto reach = [&](double e) {
    double r = pr.minCrossingAngle > 0 ? 2 * e / sinA : 0.0;
    if (pr.touchCurvature > 0) r = std::max(r, std::sqrt(2 * e / pr.touchCurvature));
    return r;
  };
  const zts::OraclePatch oa = zts::toOracle(pr.a), ob = zts::toOracle(pr.b);
  auto inUnit = [](const zt::Point2& p) {
    return p[0] >= -1e-12 && p[0] <= 1 + 1e-12 && p[1] >= -1e-12 && p[1] <= 1 + 1e-12;
  };
  // (b) vertices.
  double eMax = 0;
  int badVertex = 0, spurious = 0;
  double worstSpurious = 0;
  auto vertex = [&](const Vec3& p, const zt::Point2& uv, const zt::Point2& st, const std::string& where) {
    if (!inUnit(uv) || !inUnit(st)) {
      if (badVertex++ == 0) v.fail(where + ": parameters outside [0,1]^2");
      return;
    }
    const double eA = dist(p, oa.eval(uv[0], uv[1])), eB = dist(p, ob.eval(st[0], st[1]));
    eMax = std::max({eMax, eA, eB});
    if (!(eA <= tol * (1 + 1e-9)) || !(eB <= tol * (1 + 1e-9))) {
      if (badVertex++ == 0) v.fail(where + ": |A(uv)-p| = " + g(eA) + ", |B(st)-p| = " + g(eB) + " > tol");
      return;
    }
    const double dt = pr.distanceToTruth(p);
    const double allow = tol + reach(eA + eB);
    if (!(dt <= allow)) {
      ++spurious;
      if (dt > worstSpurious) worstSpurious = dt;
      if (spurious == 1)
        v.fail(where + " at (" + g(p[0]) + "," + g(p[1]) + "," + g(p[2]) + ") is " + g(dt) +
               " from the truth (allowed " + g(allow) + "): spurious");
    }
  };
  int loops = 0, open = 0;
  std::vector<std::pair<Vec3, Vec3>> chords;
  for (std::size_t c = 0; c < res.curves.size(); ++c) {
    const auto& cv = res.curves[c];
    (cv.closed ? loops : open)++;
    if (cv.points.size() != cv.uvA.size() || cv.points.size() != cv.stB.size()) {
      v.fail("curve " + std::to_string(c) + ": points/uv_a/st_b sizes differ");
      continue;
    }
    for (std::size_t k = 0; k < cv.points.size(); ++k)
      vertex(cv.points[k], cv.uvA[k], cv.stB[k], "curve " + std::to_string(c) + " vertex " + std::to_string(k));
    for (std::size_t k = 0; k + 1 < cv.points.size(); ++k) chords.push_back({cv.points[k], cv.points[k + 1]});
    if (cv.closed && cv.points.size() > 1) chords.push_back({cv.points.back(), cv.points.front()});
    if (cv.points.size() == 1) chords.push_back({cv.points[0], cv.points[0]});
  }
  for (std::size_t k = 0; k < res.isolatedPoints.size(); ++k) {
    const auto& ip = res.isolatedPoints[k];
    vertex(ip.point, ip.uvA, ip.stB, "isolated point " + std::to_string(k));
    chords.push_back({ip.point, ip.point});
  }
  if (spurious > 1) v.why.back() += " (" + std::to_string(spurious) + " such vertices, worst " + g(worstSpurious) + ")";
  if (!res.overlaps.empty()) v.fail(std::to_string(res.overlaps.size()) + " overlap region(s); the truth has none");

  // (a) coverage, nearest chord tracked along each component's ordered samples.
  const double thr = 1.1 * tol + reach(eMax);
  for (std::size_t ci = 0; ci < pr.truth.size(); ++ci) {
    const auto& comp = pr.truth[ci];
    std::size_t hint = 0, missing = 0, firstMissing = 0;
    double worst = 0;
    for (std::size_t s = 0; s < comp.samples.size(); ++s) {
      const Vec3& x = comp.samples[s];
      double best = 1e300;
      if (!chords.empty()) {
        const std::size_t lo = hint >= 8 ? hint - 8 : 0, hi = std::min(chords.size(), hint + 9);
        for (std::size_t k = lo; k < hi; ++k) {
          const double d = pointSegment(x, chords[k].first, chords[k].second);
          if (d < best) {
            best = d;
            hint = k;
          }
        }
        if (best > thr)
          for (std::size_t k = 0; k < chords.size(); ++k) {
            const double d = pointSegment(x, chords[k].first, chords[k].second);
            if (d < best) {
              best = d;
              hint = k;
            }
          }
      }
      if (!(best <= thr)) {
        if (missing++ == 0) firstMissing = s;
        worst = std::max(worst, best);
      }
    }
    if (missing)
      v.fail("truth component " + std::to_string(ci) + " (" + zts::kindName(comp.kind) + ", length " +
             g(comp.length()) + "): " + std::to_string(missing) + "/" + std::to_string(comp.samples.size()) +
             " samples farther than " + g(thr) + " from the output (worst " + g(worst) + ", first at sample " +
             std::to_string(firstMissing) + ")");
  }

  // (c) topology.
  const int tLoops = pr.count(Kind::ClosedLoop), tOpen = pr.count(Kind::OpenCurve), tPts = pr.count(Kind::Point);
  const int pts = static_cast<int>(res.isolatedPoints.size());
  const std::string got = "got loops/open/points = " + std::to_string(loops) + "/" + std::to_string(open) + "/" +
                          std::to_string(pts) + ", truth " + std::to_string(tLoops) + "/" + std::to_string(tOpen) +
                          "/" + std::to_string(tPts);
  if (pr.separation > 10 * tol) {
    if (loops != tLoops || open != tOpen || pts != tPts) v.fail("topology: " + got);
  } else if (loops + open > tLoops + tOpen || pts > tPts) {
    v.fail("topology (components within 10 tol): " + got);
  }
  return v;
}

/// Runs intersect() with a watchdog that cancels it after `deadline` seconds.
zt::IntersectionResult runWithDeadline(const zts::AdversarialPair& pr, std::uint64_t budget, double deadline,
                                       double& seconds) {
  zt::CancellationToken token;
  zt::IntersectOptions opt;
  opt.tolerance = pr.tolerance;
  opt.workBudget = budget;
  opt.cancel = &token;
  opt.splines = false;  // what is tested here is the polyline; the splines: curve_spline_test.cpp
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  std::thread watchdog([&] {
    std::unique_lock<std::mutex> lock(m);
    if (!cv.wait_for(lock, std::chrono::duration<double>(deadline), [&] { return done; })) token.cancel();
  });
  const auto t0 = std::chrono::steady_clock::now();
  zt::IntersectionResult res;
  try {
    res = zt::intersect(pr.a, pr.b, opt);
  } catch (...) {
    {
      std::lock_guard<std::mutex> lock(m);
      done = true;
    }
    cv.notify_all();
    watchdog.join();
    throw;
  }
  seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  {
    std::lock_guard<std::mutex> lock(m);
    done = true;
  }
  cv.notify_all();
  watchdog.join();
  return res;
}

struct FamilyStats {
  int count = 0, right = 0, incomplete = 0, wrong = 0;
  int cancelled = 0;  // incomplete because the watchdog cancelled the pair (machine-dependent)
  double seconds = 0, maxSeconds = 0;
  std::uint64_t slowestSeed = 0;
  std::map<std::string, int> incompleteReasons;
  std::map<std::string, std::vector<std::uint64_t>> incompleteSeeds;  // the first few per reason
};

struct Slow {
  double seconds;
  Family f;
  std::uint64_t seed;
  bool complete;
};

std::string summary(const zt::IntersectionResult& r) {
  std::ostringstream os;
  os << zt::toString(r.status);
  if (!r.statusReason.empty()) os << " (" << r.statusReason << ")";
  os << ", " << r.curves.size() << " curves [";
  for (const auto& c : r.curves) os << (c.closed ? "closed:" : "open:") << c.points.size() << " ";
  os << "], " << r.isolatedPoints.size() << " isolated, " << r.overlaps.size() << " overlaps, "
     << r.unresolved.size() << " unresolved, " << r.stats.boxPairsTested << " box pairs";
  return os.str();
}

// Runs `count` pairs (env `countVar`, default `defaultCount`) split over `famList`; asserts none
// complete and wrong, and fewer than `maxIncompletePct` % incomplete within the default budget
// (watchdog cancellations, which the machine's load decides, counted apart).
void runProperty(const std::vector<Family>& famList, const char* countVar, const char* defaultCount,
                 double maxIncompletePct, const std::vector<std::pair<Family, std::uint64_t>>* fixedJobs = nullptr) {
  const std::uint64_t base = std::stoull(env("ZT_PROPERTY_SEED", "1"));
  const int count = std::stoi(env(countVar, defaultCount));
  const std::uint64_t defaultBudget = zt::IntersectOptions{}.workBudget;
  const bool engineBudget = env("ZT_PROPERTY_BUDGET").empty();
  const std::uint64_t budget = engineBudget ? defaultBudget : std::stoull(env("ZT_PROPERTY_BUDGET"));
  const double deadline = std::stod(env("ZT_PROPERTY_DEADLINE", "60"));
  const std::string only = env("ZT_PROPERTY_ONLY");
  const std::string families = env("ZT_PROPERTY_FAMILIES");
  const std::string casesOut = env("ZT_PROPERTY_CASES_OUT");
  const int casesMax = std::stoi(env("ZT_PROPERTY_CASES_MAX", "10"));

  std::vector<std::pair<Family, std::uint64_t>> jobs;
  if (!only.empty()) {
    const auto colon = only.find(':');
    ASSERT_NE(colon, std::string::npos) << "ZT_PROPERTY_ONLY=family:seed";
    const auto fam = zts::familyFromName(only.substr(0, colon));
    ASSERT_TRUE(fam.has_value()) << "unknown family " << only.substr(0, colon);
    jobs.push_back({*fam, std::stoull(only.substr(colon + 1))});
  } else if (fixedJobs != nullptr) {
    jobs.assign(fixedJobs->begin(), fixedJobs->begin() + std::min<std::ptrdiff_t>(count, std::ssize(*fixedJobs)));
  } else {
    const int nf = static_cast<int>(famList.size());
    for (int fi = 0; fi < nf; ++fi) {
      const std::string name = zts::familyName(famList[static_cast<std::size_t>(fi)]);
      if (!families.empty() && ("," + families + ",").find("," + name + ",") == std::string::npos) continue;
      const int n = count / nf + (fi < count % nf ? 1 : 0);
      for (int k = 0; k < n; ++k) jobs.push_back({famList[static_cast<std::size_t>(fi)], base + k});
    }
  }

  std::map<Family, FamilyStats> stats;
  std::vector<std::string> wrongList;
  std::vector<Slow> slow;
  int written = 0;
  const auto t0 = std::chrono::steady_clock::now();
  // The engine runs on `threads` workers (each pair alone on one thread, as in a batch job);
  // the checks then run in order.
  struct Outcome {
    zt::IntersectionResult res;
    double sec = 0;
    std::string exception;
  };
  std::vector<Outcome> outcomes(jobs.size());
  {
    const unsigned threads =
        static_cast<unsigned>(std::stoul(env("ZT_PROPERTY_THREADS", std::to_string(std::max(1u, std::thread::hardware_concurrency())))));
    std::atomic<std::size_t> next{0};
    std::vector<std::thread> workers;
    for (unsigned w = 0; w < std::max(1u, threads); ++w)
      workers.emplace_back([&] {
        for (std::size_t i = next++; i < jobs.size(); i = next++) {
          const zts::AdversarialPair pr = zts::generate(jobs[i].first, jobs[i].second);
          try {
            outcomes[i].res = runWithDeadline(pr, budget, deadline, outcomes[i].sec);
          } catch (const std::exception& e) {
            outcomes[i].exception = e.what();
          }
        }
      });
    for (auto& t : workers) t.join();
  }
  for (std::size_t ji = 0; ji < jobs.size(); ++ji) {
    const auto& [fam, seed] = jobs[ji];
    const zts::AdversarialPair pr = zts::generate(fam, seed);
    const double sec = outcomes[ji].sec;
    const zt::IntersectionResult& res = outcomes[ji].res;
    const std::string& exception = outcomes[ji].exception;
    auto& st = stats[fam];
    ++st.count;
    st.seconds += sec;
    if (sec > st.maxSeconds) {
      st.maxSeconds = sec;
      st.slowestSeed = seed;
    }
    slow.push_back({sec, fam, seed, res.status == zt::ResultStatus::Complete});
    const std::string id = std::string(zts::familyName(fam)) + ":" + std::to_string(seed);
    if (!only.empty()) {
      std::printf("%s\n  %s\n  %.3f s: %s\n", id.c_str(), pr.description.c_str(), sec, summary(res).c_str());
      for (std::size_t c = 0; c < pr.truth.size(); ++c)
        std::printf("  truth %zu: %s, length %.6g\n", c, zts::kindName(pr.truth[c].kind), pr.truth[c].length());
      std::printf("  min crossing angle %.3g, separation %.3g\n", pr.minCrossingAngle, pr.separation);
      for (std::size_t c = 0; c < res.curves.size(); ++c) {
        const auto& cv = res.curves[c];
        if (cv.points.empty()) continue;
        double len = 0;
        for (std::size_t k = 0; k + 1 < cv.points.size(); ++k) len += dist(cv.points[k], cv.points[k + 1]);
        std::string ends;
        for (const auto& e : cv.ends) ends += e + " ";
        std::printf("  curve %zu: %s, %zu vertices, length %.6g, ends [%s], uvA (%.6g,%.6g)->(%.6g,%.6g), "
                    "stB (%.6g,%.6g)->(%.6g,%.6g)\n",
                    c, cv.closed ? "closed" : "open", cv.points.size(), len, ends.c_str(), cv.uvA.front()[0],
                    cv.uvA.front()[1], cv.uvA.back()[0], cv.uvA.back()[1], cv.stB.front()[0], cv.stB.front()[1],
                    cv.stB.back()[0], cv.stB.back()[1]);
      }
      for (const auto& ip : res.isolatedPoints)
        std::printf("  isolated point (%.9g,%.9g,%.9g), %.3g from the truth\n", ip.point[0], ip.point[1], ip.point[2],
                    pr.distanceToTruth(ip.point));
    }
    Verdict v;
    if (!exception.empty()) {
      v.fail("intersect threw: " + exception);
    } else if (res.status != zt::ResultStatus::Complete) {
      ++st.incomplete;
      if (res.statusReason.find("cancelled") != std::string::npos) ++st.cancelled;
      std::string reason = res.statusReason.substr(0, res.statusReason.find_first_of(":(0123456789"));
      st.incompleteReasons[reason]++;
      if (st.incompleteSeeds[reason].size() < 4) st.incompleteSeeds[reason].push_back(seed);
      if (!only.empty()) std::printf("  incomplete: %s\n", res.statusReason.c_str());
      continue;
    } else {
      v = check(pr, res);
    }
    if (!v.wrong) {
      ++st.right;
      if (!only.empty()) std::printf("  complete and right\n");
      continue;
    }
    ++st.wrong;
    std::string msg = "WRONG " + id + " (ZT_PROPERTY_ONLY=" + id + ")\n    " + pr.description + "\n    result: " +
                      summary(res);
    for (const auto& w : v.why) msg += "\n    - " + w;
    wrongList.push_back(msg);
    if (!casesOut.empty() && written < casesMax) {
      std::filesystem::create_directories(casesOut);
      std::string note = "The engine (at the time of writing) said complete but was wrong:";
      for (const auto& w : v.why) note += " " + w + ";";
      std::ofstream(std::filesystem::path(casesOut) / (std::string(zts::familyName(fam)) + "-" + std::to_string(seed) +
                                                       ".json"))
          << zts::toCaseJson(pr, note).dump(1) << "\n";
      ++written;
    }
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  int n = 0, right = 0, inc = 0, wrong = 0, cancelled = 0;
  std::printf("\nCertificateProperty: base seed %llu, %zu pairs, workBudget %llu, deadline %.0f s\n",
              static_cast<unsigned long long>(base), jobs.size(), static_cast<unsigned long long>(budget), deadline);
  std::printf("  %-12s %6s %15s %11s %6s %9s %9s  %s\n", "family", "count", "complete-right", "incomplete", "WRONG",
              "mean s", "max s", "(slowest seed) incomplete reasons");
  for (Family f : zts::kEveryFamily) {
    if (!stats.count(f)) continue;
    const auto& s = stats[f];
    std::string reasons;
    for (const auto& [r, k] : s.incompleteReasons) {
      reasons.append(" ").append(r).append("x").append(std::to_string(k)).append(" (e.g.");
      for (std::uint64_t sd : s.incompleteSeeds.at(r)) reasons.append(" ").append(std::to_string(sd));
      reasons += ")";
    }
    std::printf("  %-12s %6d %15d %11d %6d %9.4f %9.3f  (%llu)%s\n", zts::familyName(f), s.count, s.right,
                s.incomplete, s.wrong, s.seconds / std::max(1, s.count), s.maxSeconds,
                static_cast<unsigned long long>(s.slowestSeed), reasons.c_str());
    n += s.count;
    right += s.right;
    inc += s.incomplete;
    cancelled += s.cancelled;
    wrong += s.wrong;
  }
  std::printf("  %-12s %6d %15d %11d %6d   total %.1f s\n", "all", n, right, inc, wrong, total);
  std::printf("  incomplete fraction %.2f%% (goal < 1%%); %d of them cancelled by the %.0f s watchdog\n",
              100.0 * inc / std::max(1, n), cancelled, deadline);
  std::sort(slow.begin(), slow.end(), [](const Slow& a, const Slow& b) { return a.seconds > b.seconds; });
  std::printf("  slowest pairs:");
  for (std::size_t k = 0; k < std::min<std::size_t>(8, slow.size()); ++k)
    std::printf(" %s:%llu %.2fs%s", zts::familyName(slow[k].f), static_cast<unsigned long long>(slow[k].seed),
                slow[k].seconds, slow[k].complete ? "" : "(inc)");
  std::printf("\n");
  for (const auto& w : wrongList) std::printf("%s\n", w.c_str());
  EXPECT_EQ(wrong, 0) << wrong << " complete result(s) were wrong; see the WRONG lines above";
  if (engineBudget && only.empty()) {
    EXPECT_LT(100.0 * (inc - cancelled), maxIncompletePct * n)
        << inc - cancelled << " of " << n << " pairs incomplete within the engine's default work budget";
  }
}

TEST(CertificateProperty, CompleteResultsAreRight) {
  runProperty({zts::kAllFamilies.begin(), zts::kAllFamilies.end()}, "ZT_PROPERTY_COUNT", "1000", 1.0);
}

// Touching surfaces (a tangential line, a loop beside one, a tangential circle): a complete answer
// is proven by the second-order band (certify/tangential_band.hpp); where the band does not close
// within the budget the answer is an honest `incomplete`. None may be complete and wrong; at most
// the stated share incomplete (measured on seeds 1–20 per family: see bench/README.md).
TEST(CertificateProperty, TangentialCompleteResultsAreRight) {
  if (!env("ZT_PROPERTY_ONLY").empty()) return;  // a single pair runs in the test above
  runProperty({zts::kTangentFamilies.begin(), zts::kTangentFamilies.end()}, "ZT_PROPERTY_TANGENT_COUNT", "9", 25.0);
}

// Touching pairs that each needed one of the band's mechanisms to end complete (measured when
// they were added; fastest first): the b range bounded by the x box (a curve leaving through the
// domain's edge: tangent-line 7, 8), stalled pieces dropped after a re-check without them
// (tangent-loop 15), parts with their own band and translated nets (tangent-circle 3, 1). Each
// must be complete and right. ZT_PROPERTY_REGRESSION_COUNT: the first N only (the sanitizer build).
TEST(CertificateProperty, TangentialRegressionPairsAreCompleteAndRight) {
  if (!env("ZT_PROPERTY_ONLY").empty()) return;  // a single pair runs in the first test
  const std::vector<std::pair<Family, std::uint64_t>> pairs = {
      {Family::TangentLine, 7}, {Family::TangentLine, 8}, {Family::TangentLineLoop, 15},
      {Family::TangentCircle, 3}, {Family::TangentCircle, 1}};
  runProperty({zts::kTangentFamilies.begin(), zts::kTangentFamilies.end()}, "ZT_PROPERTY_REGRESSION_COUNT", "5", 1e-9,
              &pairs);
}

}  // namespace
