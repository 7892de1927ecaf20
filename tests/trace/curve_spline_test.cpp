// Curves as certified splines (trace/curve_spline.hpp).
//
// Property: on seeded adversarial pairs (tests/support/adversarial.hpp, every family) and on the
// case files, every spline segment sampled at 64 points lies within the tolerance of both
// surfaces, measured independently of the certifier: the long-double oracle evaluates
// S_A(a(τ)), S_B(b(τ)) and projects C(τ) onto each patch (Gauss-Newton from a grid and the
// edges, oracle.hpp); a(τ), b(τ) stay in [0,1]². Mutations (a tangent turned off the surfaces,
// a knot moved off them, a knot's τ shifted) that the dense samples show to be wrong must be
// rejected by the certifier. Limits (sub-intervals per segment, interior-knot depth) are tested
// at the limit and one past it. JSON round trip and backward compatibility.
//
// Environment: ZT_SPLINE_SEEDS (default 4) seeds per transversal family; ZT_SPLINE_CASE_TOL the
// case files at that tolerance instead of their own.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/adversarial.hpp"
#include "support/case_files.hpp"
#include "support/oracle.hpp"
#include "zonotrace/patch/case_file.hpp"
#include "zonotrace/trace/curve_spline.hpp"
#include "zonotrace/trace/intersect.hpp"

namespace zt = zonotrace;
namespace zts = zonotrace::testing;
using zt::Vec3;

namespace {

constexpr int kSamplesPerSegment = 64;

double dist(const Vec3& a, const Vec3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

bool inUnit(const zt::Point2& p) { return p[0] >= 0 && p[0] <= 1 && p[1] >= 0 && p[1] <= 1; }

struct Deviation {
  double mapped = 0;     ///< max |C − S(a)|, |C − S(b)| (oracle evaluation)
  double projected = 0;  ///< max distance of C to either surface (oracle projection)
  bool outside = false;  ///< a parameter sample left [0,1]²
};

// Dense samples of segment i (x = k/64, k = 0..64) against both oracle patches.
Deviation sampleSegment(const zt::CurveSpline& s, std::size_t i, const zts::OraclePatch& oa,
                        const zts::OraclePatch& ob, double acceptBelow, bool project = true) {
  Deviation d;
  for (int k = 0; k <= kSamplesPerSegment; ++k) {
    const double tau = s.tau[i] + (s.tau[i + 1] - s.tau[i]) * k / kSamplesPerSegment;
    const zt::SplinePoint p = zt::evaluateSpline(s, std::min(tau, s.tau[i + 1]));
    if (!inUnit(p.uvA) || !inUnit(p.stB)) {
      d.outside = true;
      continue;
    }
    d.mapped = std::max({d.mapped, dist(p.point, zts::toDouble(oa.eval(p.uvA[0], p.uvA[1]))),
                         dist(p.point, zts::toDouble(ob.eval(p.stB[0], p.stB[1])))});
    if (project)
      d.projected = std::max({d.projected, zts::closestPoint(oa, p.point, p.uvA, acceptBelow).distance,
                              zts::closestPoint(ob, p.point, p.stB, acceptBelow).distance});
  }
  return d;
}

int envInt(const char* name, int dflt) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : dflt;
}

struct Tally {
  std::size_t curves = 0, withSpline = 0, segments = 0, vertices = 0;
};

// Checks every spline of `r` by dense sampling; returns what it saw.
Tally checkResult(const zt::IntersectionResult& r, const zt::BezierPatch& a, const zt::BezierPatch& b,
                  const std::string& what) {
  Tally t;
  const zts::OraclePatch oa = zts::toOracle(a), ob = zts::toOracle(b);
  const double tol = r.tolerance;
  for (std::size_t c = 0; c < r.curves.size(); ++c) {
    const zt::IntersectionCurve& cv = r.curves[c];
    ++t.curves;
    t.vertices += cv.points.size();
    if (cv.spline.empty()) {
      EXPECT_FALSE(cv.splineError.empty()) << what << " curve " << c << ": no spline and no reason";
      std::printf("%s curve %zu (%zu vertices%s): no spline: %s\n", what.c_str(), c, cv.points.size(),
                  cv.tangential ? ", tangential" : "", cv.splineError.c_str());
      continue;
    }
    ++t.withSpline;
    EXPECT_TRUE(cv.splineError.empty());
    const zt::CurveSpline& s = cv.spline;
    t.segments += s.segments();
    EXPECT_LE(s.bound, tol);
    // The ends are the polyline's ends; a closed curve's spline closes C¹.
    EXPECT_EQ(s.vertex.front(), 0);
    if (cv.closed) {
      EXPECT_EQ(s.vertex.back(), 0);
      EXPECT_EQ(s.tangents.back(), s.tangents.front());
      EXPECT_EQ(s.uvATangents.back(), s.uvATangents.front());
    } else {
      EXPECT_EQ(s.vertex.back(), static_cast<long long>(cv.points.size()) - 1);
    }
    for (std::size_t i = 0; i < s.segments(); ++i) {
      const Deviation d = sampleSegment(s, i, oa, ob, tol);
      EXPECT_FALSE(d.outside) << what << " curve " << c << " segment " << i << ": parameters outside [0,1]^2";
      EXPECT_LE(d.mapped, tol * (1 + 1e-9)) << what << " curve " << c << " segment " << i;
      EXPECT_LE(d.projected, tol * (1 + 1e-9)) << what << " curve " << c << " segment " << i;
    }
  }
  return t;
}

}  // namespace

TEST(CurveSpline, DenseSamplesOfAdversarialPairsLieWithinTolerance) {
  // Every transversal family at seeds 1..N; of the touching families (whose intersect() takes
  // seconds on most seeds) the seeds that run in a fraction of one, with a tangential curve each.
  const int seeds = envInt("ZT_SPLINE_SEEDS", 4);
  std::vector<std::pair<zts::Family, int>> pairs;
  for (zts::Family f : zts::kAllFamilies)
    for (int s = 1; s <= seeds; ++s) pairs.emplace_back(f, s);
  pairs.emplace_back(zts::Family::TangentLine, 3);
  pairs.emplace_back(zts::Family::TangentLineLoop, 1);
  Tally all;
  std::size_t tangential = 0;
  for (const auto& [f, s] : pairs) {
    const zts::AdversarialPair pr = zts::generate(f, static_cast<std::uint64_t>(s));
    zt::IntersectOptions o;
    o.tolerance = pr.tolerance;
    o.timeLimit = 20;
    o.splines = true;
    const auto t0 = std::chrono::steady_clock::now();
    const zt::IntersectionResult r = zt::intersect(pr.a, pr.b, o);
    const auto t1 = std::chrono::steady_clock::now();
    const Tally t = checkResult(r, pr.a, pr.b, std::string(zts::familyName(f)) + ":" + std::to_string(s));
    const auto t2 = std::chrono::steady_clock::now();
    std::printf("%-14s %d: %zu curves, %zu vertices, %zu segments; intersect %.3f s (splines %.3f s), check %.3f s\n",
                zts::familyName(f), s, t.curves, t.vertices, t.segments,
                std::chrono::duration<double>(t1 - t0).count(), r.stats.splineSeconds,
                std::chrono::duration<double>(t2 - t1).count());
    for (const auto& c : r.curves) tangential += c.tangential && !c.spline.empty();
    all.curves += t.curves;
    all.withSpline += t.withSpline;
    all.segments += t.segments;
    all.vertices += t.vertices;
  }
  std::printf("adversarial: %zu curves, %zu with a spline (%zu tangential); %zu segments for %zu vertices\n",
              all.curves, all.withSpline, tangential, all.segments, all.vertices);
  EXPECT_GE(tangential, 1u) << "no tangential curve was checked";
  ASSERT_GT(all.curves, 0u);
  // Not vacuous: nearly every curve is a certified spline, with far fewer segments than vertices.
  EXPECT_GE(all.withSpline * 10, all.curves * 9);
  EXPECT_LT(all.segments * 3, all.vertices);
}

TEST(CurveSpline, DenseSamplesOfCaseFilesLieWithinTolerance) {
  // ZT_SPLINE_CASE_TOL: every case at that tolerance instead of its own (a longer check).
  const char* env = std::getenv("ZT_SPLINE_CASE_TOL");
  const double tolerance = env && *env ? std::atof(env) : 0.0;
  for (const auto& path : zts::caseFiles(zts::casesDir())) {
    const zt::IntersectionCase c = zt::caseFromJson(zts::loadJson(path));
    if (c.name == "egg-crate-ill-conditioned" || c.name == "high-degree-9x9-vs-7x7") continue;  // slow; bench/README
    zt::IntersectOptions o;
    o.tolerance = tolerance > 0 ? tolerance : c.tolerance;
    o.splines = true;
    const zt::IntersectionResult r = zt::intersect(c.a, c.b, o);
    const Tally t = checkResult(r, c.a, c.b, c.name);
    std::printf("%-34s curves %zu (splines %zu)  vertices %zu  segments %zu\n", c.name.c_str(), t.curves, t.withSpline,
                t.vertices, t.segments);
  }
}

namespace {

// The sphere band against a tilted plane (a transversal closed loop), intersected once.
struct SphereBand {
  zt::IntersectionCase c;
  zt::IntersectionResult r;
  SphereBand() {
    c = zt::caseFromJson(zts::loadJson(zts::casesDir() + "/sphere-band-vs-tilted-plane.json"));
    zt::IntersectOptions o;
    o.tolerance = c.tolerance;
    o.splines = true;
    r = zt::intersect(c.a, c.b, o);
  }
  const zt::CurveSpline& spline() const { return r.curves.at(0).spline; }
};

const SphereBand& sphereBand() {
  static const SphereBand s;
  return s;
}

Vec3 unitNormal(const zt::BezierPatch& p, const zt::Point2& uv) { return p.normal(uv[0], uv[1]); }

}  // namespace

TEST(CurveSpline, CertifierRejectsMutatedSplines) {
  const SphereBand& sb = sphereBand();
  ASSERT_EQ(sb.r.curves.size(), 1u);
  const zt::CurveSpline& s0 = sb.spline();
  ASSERT_GE(s0.segments(), 2u);
  const double tol = sb.r.tolerance;
  const zts::OraclePatch oa = zts::toOracle(sb.c.a), ob = zts::toOracle(sb.c.b);
  const std::size_t i = s0.segments() / 2;  // segment i (knots i, i+1) and i−1 share knot i
  for (std::size_t k = 0; k < s0.segments(); ++k)
    ASSERT_TRUE(zt::trace::certifySegment(sb.c.a, sb.c.b, s0, k, tol).proven) << k;

  struct Mutation {
    std::string name;
    std::function<void(zt::CurveSpline&)> apply;
  };
  const Vec3 n = unitNormal(sb.c.a, s0.uvA[i]);
  const double h = s0.tau[i + 1] - s0.tau[i];
  const std::vector<Mutation> mutations = {
      // The 3D tangent turned off the surface: the cubic leaves it by h·|δ|·4/27 at x = 1/3.
      {"tangent off the surface", [&](zt::CurveSpline& s) {
         const double delta = 3 * tol * 27 / (4 * h);
         for (int c = 0; c < 3; ++c) s.tangents[i][c] += delta * n[c];
       }},
      // The same tangent turned by just enough that the worst sample is ~1.2 tol off.
      {"tangent slightly off", [&](zt::CurveSpline& s) {
         const double delta = 1.2 * tol * 27 / (4 * h);
         for (int c = 0; c < 3; ++c) s.tangents[i][c] += delta * n[c];
       }},
      // The parameter tangent scaled: S_A(a(τ)) runs ahead of C(τ).
      {"uv tangent scaled", [&](zt::CurveSpline& s) {
         s.uvATangents[i][0] *= 1.5;
         s.uvATangents[i][1] *= 1.5;
       }},
      // The knot moved off both surfaces by 3 tol.
      {"knot moved", [&](zt::CurveSpline& s) {
         for (int c = 0; c < 3; ++c) s.points[i][c] += 3 * tol * n[c];
       }},
      // The knot's τ shifted by 40 % of its segment: the derivatives no longer match the speed.
      {"knot tau shifted", [&](zt::CurveSpline& s) { s.tau[i] += 0.4 * (s.tau[i + 1] - s.tau[i]); }},
  };
  for (const Mutation& m : mutations) {
    zt::CurveSpline s = s0;
    m.apply(s);
    // The dense samples say which segments became wrong; each of those must be rejected.
    bool anyWrong = false;
    for (std::size_t k : {i - 1, i}) {
      const Deviation d = sampleSegment(s, k, oa, ob, -1.0, false);
      const bool wrong = d.outside || d.mapped > tol;
      anyWrong = anyWrong || wrong;
      const zt::trace::SegmentCertificate sc = zt::trace::certifySegment(sb.c.a, sb.c.b, s, k, tol);
      if (wrong) {
        EXPECT_FALSE(sc.proven) << m.name << ": segment " << k << " deviates " << d.mapped / tol << " tol";
      }
      if (sc.proven) {
        EXPECT_LE(std::max(sc.boundA, sc.boundB), tol);
      }
    }
    EXPECT_TRUE(anyWrong) << m.name << ": the mutation should make a segment wrong";
  }
}

TEST(CurveSpline, SubintervalLimitAtTheLimitAndOnePast) {
  const SphereBand& sb = sphereBand();
  const zt::CurveSpline& s = sb.spline();
  const double tol = sb.r.tolerance;
  // The segment whose certificate needs the most sub-intervals on one surface.
  std::size_t best = 0;
  int need = 0;
  for (std::size_t k = 0; k < s.segments(); ++k) {
    const auto sc = zt::trace::certifySegment(sb.c.a, sb.c.b, s, k, tol);
    ASSERT_TRUE(sc.proven);
    const int n = std::max(sc.subintervalsA, sc.subintervalsB);
    if (n > need) {
      need = n;
      best = k;
    }
  }
  ASSERT_GE(need, 2) << "no segment needs a bisection";
  zt::trace::SplineOptions at;
  at.maxSubintervals = need;
  EXPECT_TRUE(zt::trace::certifySegment(sb.c.a, sb.c.b, s, best, tol, at).proven);
  zt::trace::SplineOptions past;
  past.maxSubintervals = need - 1;
  const auto sc = zt::trace::certifySegment(sb.c.a, sb.c.b, s, best, tol, past);
  EXPECT_FALSE(sc.proven);
  EXPECT_NE(sc.why.find("sub-interval limit"), std::string::npos) << sc.why;
}

TEST(CurveSpline, InteriorKnotDepthAtTheLimitAndOnePast) {
  // A long open arc given by its two ends only: one chord, so every knot between is an
  // interior knot; the depth it needs is read off its shortest segment.
  const SphereBand& sb = sphereBand();
  const zt::IntersectionCurve& loop = sb.r.curves.at(0);
  const std::size_t n = loop.points.size();
  zt::IntersectionCurve arc;
  for (std::size_t k : {std::size_t{0}, n / 6}) {
    arc.points.push_back(loop.points[k]);
    arc.uvA.push_back(loop.uvA[k]);
    arc.stB.push_back(loop.stB[k]);
  }
  arc.ends = {"x", "y"};
  const double tol = sb.r.tolerance;
  zt::trace::SplineOptions deep;
  deep.maxInsertionDepth = 12;
  zt::trace::buildCurveSpline(sb.c.a, sb.c.b, arc, tol, deep);
  ASSERT_FALSE(arc.spline.empty()) << arc.splineError;
  double shortest = arc.spline.tau.back();
  for (std::size_t k = 0; k < arc.spline.segments(); ++k)
    shortest = std::min(shortest, arc.spline.tau[k + 1] - arc.spline.tau[k]);
  const int depth = static_cast<int>(std::lround(std::log2(arc.spline.tau.back() / shortest)));
  ASSERT_GE(depth, 2);
  zt::trace::SplineOptions at;
  at.maxInsertionDepth = depth;
  zt::trace::buildCurveSpline(sb.c.a, sb.c.b, arc, tol, at);
  EXPECT_FALSE(arc.spline.empty()) << arc.splineError;
  EXPECT_TRUE(arc.splineError.empty());
  zt::trace::SplineOptions past;
  past.maxInsertionDepth = depth - 1;
  zt::trace::buildCurveSpline(sb.c.a, sb.c.b, arc, tol, past);
  EXPECT_TRUE(arc.spline.empty());
  EXPECT_NE(arc.splineError.find("interior knots"), std::string::npos) << arc.splineError;
}

TEST(CurveSpline, JsonRoundTripAndOldResults) {
  const SphereBand& sb = sphereBand();
  const nlohmann::json j = zt::toJson(sb.r);
  ASSERT_TRUE(j.at("curves").at(0).contains("spline"));
  EXPECT_EQ(j.at("stats").at("spline_segments").get<std::uint64_t>(), sb.spline().segments());
  const zt::IntersectionResult back = zt::resultFromJson(nlohmann::json::parse(j.dump()));
  const zt::CurveSpline& s = back.curves.at(0).spline;
  const zt::CurveSpline& s0 = sb.spline();
  EXPECT_EQ(s.tau, s0.tau);
  EXPECT_EQ(s.points, s0.points);
  EXPECT_EQ(s.tangents, s0.tangents);
  EXPECT_EQ(s.uvA, s0.uvA);
  EXPECT_EQ(s.uvATangents, s0.uvATangents);
  EXPECT_EQ(s.stB, s0.stB);
  EXPECT_EQ(s.stBTangents, s0.stBTangents);
  EXPECT_EQ(s.vertex, s0.vertex);
  EXPECT_EQ(s.bound, s0.bound);
  EXPECT_EQ(back.stats.splineSegments, sb.r.stats.splineSegments);
  // A result without the key (older writers) reads with no spline.
  nlohmann::json old = j;
  old["curves"][0].erase("spline");
  old["stats"].erase("spline_seconds");
  old["stats"].erase("spline_segments");
  const zt::IntersectionResult r0 = zt::resultFromJson(old);
  EXPECT_TRUE(r0.curves.at(0).spline.empty());
  EXPECT_EQ(r0.curves.at(0).points, sb.r.curves.at(0).points);
  // Malformed spline data is refused.
  nlohmann::json bad = j;
  bad["curves"][0]["spline"]["tangents"].erase(0);
  EXPECT_THROW(zt::resultFromJson(bad), std::invalid_argument);
  // The failure reason round-trips.
  zt::IntersectionResult withError = sb.r;
  withError.curves[0].spline = {};
  withError.curves[0].splineError = "not built: time limit";
  EXPECT_EQ(zt::resultFromJson(zt::toJson(withError)).curves.at(0).splineError, "not built: time limit");
}

TEST(CurveSpline, OffByDefaultMeansNoSplineKeys) {
  const SphereBand& sb = sphereBand();
  zt::IntersectOptions o;
  EXPECT_FALSE(o.splines);
  o.tolerance = sb.c.tolerance;
  const zt::IntersectionResult r = zt::intersect(sb.c.a, sb.c.b, o);
  ASSERT_EQ(r.curves.size(), 1u);
  EXPECT_TRUE(r.curves[0].spline.empty());
  EXPECT_TRUE(r.curves[0].splineError.empty());
  const nlohmann::json j = zt::toJson(r);
  EXPECT_FALSE(j.at("curves").at(0).contains("spline"));
  EXPECT_FALSE(j.at("stats").contains("spline_segments"));
  // The polyline is the same with or without splines.
  EXPECT_EQ(r.curves[0].points, sb.r.curves[0].points);
}

TEST(CurveSpline, SamplingHitsTheKnots) {
  const zt::CurveSpline& s = sphereBand().spline();
  const std::vector<zt::SplinePoint> pts = zt::sampleSpline(s, 4);
  ASSERT_EQ(pts.size(), 4 * s.segments() + 1);
  for (std::size_t i = 0; i <= s.segments(); ++i) EXPECT_EQ(pts[4 * i].point, s.points[i]);
  const zt::SplinePoint mid = zt::evaluateSpline(s, s.tau[1]);
  EXPECT_EQ(mid.point, s.points[1]);
  EXPECT_EQ(mid.uvA, s.uvA[1]);
}
