// The tangential band (certify/tangential_band.hpp) against independent truth: on the touching
// families of the adversarial generator (a height field touching a plane along a line, a line with
// a transversal loop beside it, a tangential circle; random rigid motions, elevation, Möbius
// weights), random box pairs around points of the true intersection must never be called empty,
// and the point must lie in the band's pieces (over the whole range along the curve, and in one of
// 8 sub-ranges, and in the band proven over the sub-range alone: refine()). Points of the transversal loop are intersection points to rounding (Newton on
// F = 0); points on the touching curve only to √(rounding / curvature), which is the slack allowed
// for them. A second test: the band closes (is thinner than 1e-7) on pairs 1e-4 wide on a
// touching line, so the test above is not vacuous.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "support/adversarial.hpp"
#include "zonotrace/certify/tangential_band.hpp"
#include "zonotrace/trace/newton.hpp"
#include "zonotrace/trace/pair_eval.hpp"
#include "zonotrace/trace/singular.hpp"

namespace zonotrace {
namespace {

namespace zts = zonotrace::testing;
using trace::operator-;
using trace::operator+;
using trace::operator*;
using trace::dot;
using trace::norm;
using Family = zts::Family;

// (u,v) of a surface point x: the best of a 41×41 grid, then Gauss–Newton on |S(u,v) − x|².
std::array<double, 2> project(const BezierPatch& P, const Vec3& x) {
  double bu = 0.5, bv = 0.5, bd = 1e300;
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 40; ++j) {
      const Vec3 p = P.evaluate(i / 40.0, j / 40.0);
      const double d = norm(p - x);
      if (d < bd) bd = d, bu = i / 40.0, bv = j / 40.0;
    }
  for (int it = 0; it < 30; ++it) {
    const SurfacePoint sp = P.evaluateWithDerivatives(bu, bv);
    const Vec3 r = sp.position - x;
    const double a = dot(sp.du, sp.du), b = dot(sp.du, sp.dv), c = dot(sp.dv, sp.dv);
    const double g1 = dot(sp.du, r), g2 = dot(sp.dv, r), det = a * c - b * b;
    if (!(det > 0)) break;
    bu = std::clamp(bu - (c * g1 - b * g2) / det, 0.0, 1.0);
    bv = std::clamp(bv - (a * g2 - b * g1) / det, 0.0, 1.0);
  }
  return {bu, bv};
}

// Distance from x to the parallelogram c ± g1 ± g2 (exact: inside projection, else the edges).
double parallelogramDistance(const Vec3& x, const certify::BandPiece& p) {
  const Vec3 d = x - p.centre;
  const double a = dot(p.g1, p.g1), b = dot(p.g1, p.g2), c = dot(p.g2, p.g2);
  const double det = a * c - b * b;
  if (det > 1e-300 * (a * c + 1e-300)) {
    const double s = (c * dot(d, p.g1) - b * dot(d, p.g2)) / det, t = (a * dot(d, p.g2) - b * dot(d, p.g1)) / det;
    if (std::fabs(s) <= 1 && std::fabs(t) <= 1) return norm(d - (s * p.g1 + t * p.g2));
  }
  const auto seg = [&](const Vec3& u, const Vec3& v) {
    const Vec3 e = v - u;
    const double ee = dot(e, e);
    const double w = ee > 0 ? std::clamp(dot(x - u, e) / ee, 0.0, 1.0) : 0.0;
    return norm(x - (u + w * e));
  };
  const Vec3 k00 = p.centre - p.g1 - p.g2, k10 = p.centre + p.g1 - p.g2, k01 = p.centre - p.g1 + p.g2,
             k11 = p.centre + p.g1 + p.g2;
  return std::min({seg(k00, k10), seg(k10, k11), seg(k11, k01), seg(k01, k00)});
}

struct Counts {
  int points = 0, bands = 0, closed = 0, subBands = 0;
};

void checkPair(const zts::AdversarialPair& pr, std::mt19937_64& rng, Counts& n) {
  SCOPED_TRACE(std::string(zts::familyName(pr.family)) + ":" + std::to_string(pr.seed) + " " + pr.description);
  const certify::TangentialBandCertifier cert(pr.a, pr.b);
  // The touching component is truth[0] in every touching family (the loop, if any, is truth[1]).
  const auto& touching = pr.truth[0];
  std::vector<trace::Param4> onCurve;
  for (std::size_t k = 0; k < touching.samples.size(); k += 20) {
    const Vec3& x = touching.samples[k];
    const auto ua = project(pr.a, x), sb = project(pr.b, x);
    trace::Param4 q{ua[0], ua[1], sb[0], sb[1]}, located;
    if (trace::locateSingularPoint(pr.a, pr.b, q, pr.tolerance, located)) q = located;
    onCurve.push_back(q);
  }
  std::uniform_real_distribution<double> U(0, 1);
  for (std::size_t ci = 0; ci < pr.truth.size(); ++ci) {
    const auto& comp = pr.truth[ci];
    const bool isTouching = ci == 0;
    const double slack = 1e-12 + (isTouching ? std::sqrt(1e-15 / pr.touchCurvature) : 0.0);
    for (int k = 0; k < 12; ++k) {
      const Vec3& x0 = comp.samples[static_cast<std::size_t>(U(rng) * static_cast<double>(comp.samples.size() - 1))];
      const auto ua = project(pr.a, x0), sb = project(pr.b, x0);
      const trace::NewtonResult nr = trace::refineSeed(pr.a, pr.b, {ua[0], ua[1], sb[0], sb[1]});
      if (!(nr.residualF <= 1e-13)) continue;
      const trace::Param4 q = nr.q;
      const Vec3 x = pr.a.evaluate(q[0], q[1]);
      // Base point: the nearest located point of the touching curve.
      trace::Param4 base = onCurve.front();
      double bd = 1e300;
      for (const auto& c : onCurve) {
        double d = 0;
        for (std::size_t j = 0; j < 4; ++j) d += (c[j] - q[j]) * (c[j] - q[j]);
        if (d < bd) bd = d, base = c;
      }
      const double w = std::exp(std::log(1e-5) + U(rng) * (std::log(3e-3) - std::log(1e-5)));
      double lo[4], hi[4];
      for (std::size_t j = 0; j < 4; ++j) {
        lo[j] = std::max(0.0, q[j] - U(rng) * w);
        hi[j] = std::min(1.0, lo[j] + w);
        if (hi[j] < q[j]) hi[j] = q[j];
      }
      const BoxPair pair{{lo[0], hi[0], lo[1], hi[1]}, {lo[2], hi[2], lo[3], hi[3]}};
      ++n.points;
      const certify::TangentialBand band = cert.prepare(pair, base, 0.0);
      if (!band.valid) continue;
      ASSERT_FALSE(band.empty) << "a true intersection point (component " << ci << ") lies in a pair called empty, w=" << w;
      ++n.bands;
      if (band.halfWidth3D < 1e-7) ++n.closed;
      const certify::BandPiece whole = cert.piece(band, band.bLo, band.bHi);
      EXPECT_LE(parallelogramDistance(x, whole), norm(whole.radius) + slack)
          << "point of component " << ci << " outside the band's whole piece, w=" << w;
      double best = 1e300, allowed = 0;
      for (int s = 0; s < 8; ++s) {
        const double b0 = band.bLo + (band.bHi - band.bLo) * s / 8, b1 = s == 7 ? band.bHi : band.bLo + (band.bHi - band.bLo) * (s + 1) / 8;
        const certify::BandPiece p = cert.piece(band, b0, b1);
        const double d = parallelogramDistance(x, p) - norm(p.radius);
        if (d < best) best = d, allowed = slack;
      }
      EXPECT_LE(best, allowed) << "point of component " << ci << " in none of the band's 8 sub-pieces, w=" << w;
      // The same 8 parts, each with its own band (refine) around a point of the curve there: the
      // point lies in the part holding its b, so in that part's band.
      double bestSub = 1e300;
      int subValid = 0;
      for (int s = 0; s < 8; ++s) {
        const double b0 = band.bLo + (band.bHi - band.bLo) * s / 8, b1 = s == 7 ? band.bHi : band.bLo + (band.bHi - band.bLo) * (s + 1) / 8;
        trace::Param4 start = cert.pieceStart(band, b0, b1), subBase;
        if (!trace::locateSingularPoint(pr.a, pr.b, start, pr.tolerance, subBase)) subBase = start;
        const certify::TangentialBand sub = cert.refine(band, b0, b1, subBase);
        if (!sub.valid) {
          bestSub = -1;  // a part without a band: nothing to check (the tracer then cuts the part)
          continue;
        }
        if (sub.empty) continue;
        ++subValid;
        const certify::BandPiece p = cert.piece(sub, sub.bLo, sub.bHi);
        bestSub = std::min(bestSub, parallelogramDistance(x, p) - norm(p.radius));
      }
      n.subBands += subValid;
      EXPECT_LE(bestSub, slack) << "point of component " << ci << " in none of the 8 parts' own bands, w=" << w;
    }
  }
}

TEST(TangentialBand, TruePointsLieInTheBandOnRandomTouchingPairs) {
  std::mt19937_64 rng(20261215);
  Counts n;
  for (Family f : zts::kTangentFamilies)
    for (std::uint64_t seed = 1; seed <= 8; ++seed) checkPair(zts::generate(f, seed), rng, n);
  std::printf("  tangential band: %d points, %d valid bands, %d of them thinner than 1e-7, %d parts' own bands\n", n.points,
              n.bands, n.closed, n.subBands);
  EXPECT_GT(n.bands, n.points / 4) << "the band was proven on too few pairs for the test to mean much";
  EXPECT_GT(n.subBands, n.bands) << "the parts' own bands were proven too rarely for the test to mean much";
}

// A touching line at the scale where the band closes: pairs 1e-4 wide around points of the line.
TEST(TangentialBand, ClosesOnSmallPairsOfATouchingLine) {
  std::mt19937_64 rng(7);
  int closed = 0, tried = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const zts::AdversarialPair pr = zts::generate(Family::TangentLine, seed);
    const certify::TangentialBandCertifier cert(pr.a, pr.b);
    const Vec3& x = pr.truth[0].samples[pr.truth[0].samples.size() / 2];
    const auto ua = project(pr.a, x), sb = project(pr.b, x);
    trace::Param4 q{ua[0], ua[1], sb[0], sb[1]};
    if (!trace::locateSingularPoint(pr.a, pr.b, q, pr.tolerance, q)) continue;
    const double w = 1e-4;
    const BoxPair pair{{q[0] - w / 2, q[0] + w / 2, q[1] - w / 2, q[1] + w / 2}, {q[2] - w / 2, q[2] + w / 2, q[3] - w / 2, q[3] + w / 2}};
    const certify::TangentialBand band = cert.prepare(pair, q, 0.0);
    ++tried;
    closed += band.valid && !band.empty && band.halfWidth3D < 1e-7;
  }
  EXPECT_GE(tried, 6);
  EXPECT_GE(closed, tried / 2) << closed << " of " << tried << " bands closed";
}

}  // namespace
}  // namespace zonotrace
