// intersect(): certified search, then tracing; every search leaf is explained or reported.
//
// 1. Search the whole pair with leafSize kLeafSize, stopping at provably regular pairs.
// 2. Overlap leaves → overlap regions (overlap.hpp); Unresolved leaves → `unresolved`.
//    Without overlap leaves, boundary stretches the two patches share (shared_boundary.hpp) are
//    traced first: along a smooth join they are tangential and no refinement would resolve them.
// 3. For each leaf in order that no traced curve / singular point covers (coverage.hpp):
//    Newton from the leaf centre (min-norm Gauss–Newton on F, clamped to [0,1]⁴).
//    - converged (|F| ≤ tol/100) onto a new point:
//        sigma ≥ kSigmaSeed → trace the transversal branch through it (link.hpp, march.hpp);
//        else locate the tangency point and classify it (singular.hpp): isolated point,
//        branch point (its branches are traced from neighbouring leaves), tangential curve
//        (traced in tangential mode), coincident (becomes overlap).
//    - the leaf still uncovered (Newton failed, or landed on a known curve outside the leaf):
//        refine it — search that pair again with a 4× smaller leaf size and queue the children;
//        below kMinLeaf the pair is reported unresolved and the status is incomplete.
//
// What "covered" means (coverage.hpp): Through = a traced chord meets the leaf box grown only by
// 1e-9 × its width plus the chord error converted to parameters (tol / smallest sampled
// parameter speed, capped at ½ width); Near = it meets only the box grown by ½ width.
//   - Near leaves are refined like uncovered ones (step 3), so a component hiding within half a
//     leaf width of a traced curve is found: the children the curve does not reach are pruned by
//     the certified enclosures, seed the new component by Newton, or are refined again. This
//     terminates because the enclosure excess shrinks quadratically with the box while the
//     Through margin is fixed (tolerance-based).
//   - Exception, singular zones: a Near leaf within kZoneWidths leaf widths of a registered
//     singular point, or with sin(angle between normals) < kSigmaZone at its centre, and every
//     leaf passed (within ½ width) by a tangential curve or a singular point, is accepted as
//     covered with the loose slack — refinement there does not converge (the enclosures cannot
//     separate the curve from near-tangent surroundings). NOT certified: a separate component
//     within ½ leaf width of a traced curve inside a singular zone.
//   - Grazed leaves: a first-level leaf (from step 1) that is Through but whose central part
//     (box shrunk by ¼ width per side) no chord crosses is refined once, so a second component
//     in the part of the leaf the traced curve does not reach shows up in a child (Near or
//     uncovered → seeded). Children are not grazing-refined again.
//   - Residual gap (NOT certified): a second component that lies, along its whole length, in
//     leaves the traced curve crosses centrally (or, after one grazing refinement, in children
//     it passes through). For Regular leaves such a component must cross the pair's boundary,
//     but the tracer does not count boundary crossings against a certified count (that would
//     need a certified curve/patch root count on the 8 faces of each pair); so two components
//     closer than about ¼ of a (child) leaf width, running side by side, can be reported as
//     one. Tests: tests/trace/coverage_test.cpp (loops 1e-3 from a curve, parallel curves).
#include "zonotrace/trace/intersect.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <stdexcept>
#include <string>

#include "zonotrace/trace/coverage.hpp"
#include "zonotrace/trace/link.hpp"
#include "zonotrace/trace/overlap.hpp"
#include "zonotrace/trace/shared_boundary.hpp"

namespace zonotrace {
namespace {

using namespace trace;

constexpr double kLeafSize = 1.0 / 32;
constexpr double kMinLeaf = 1.0 / 65536;
constexpr double kSigmaSeed = 1e-5;  // seeds with a smaller angle go to singular handling
// Singular zone (the loose coverage slack is accepted there, refinement would not converge):
// within kZoneWidths leaf widths of a registered singular point, or sin(angle between the
// normals) below kSigmaZone at the leaf centre.
constexpr double kZoneWidths = 3.0;
constexpr double kSigmaZone = 1e-3;
// A first-level leaf (Regular or Singular) that is Through but whose central part no traced
// chord crosses (depth() < kGrazeDepth, coverage.hpp) is only grazed: it is refined once so that
// a second, parallel arc in it shows up in a child the traced curve does not pass through.
constexpr double kGrazeDepth = 0.25;

// Parameter margin per coordinate (u,v,s,t) equivalent to the chords' 3D error (≤ tol/2, plus
// the corrector's tol/100): 3D error / smallest parameter speed sampled on a 9×9 grid.
Param4 chordMargin(const BezierPatch& a, const BezierPatch& b, double tol) {
  Param4 m{};
  const BezierPatch* P[2] = {&a, &b};
  for (int k = 0; k < 2; ++k) {
    double su = 1e300, sv = 1e300;
    for (int i = 0; i <= 8; ++i)
      for (int j = 0; j <= 8; ++j) {
        const SurfacePoint sp = P[k]->evaluateWithDerivatives(i / 8.0, j / 8.0);
        su = std::min(su, norm(sp.du));
        sv = std::min(sv, norm(sp.dv));
      }
    // A degenerate speed (pole) gives a huge margin; LeafCoverage caps it at half the leaf width.
    m[static_cast<std::size_t>(2 * k)] = tol / std::max(su, 1e-300);
    m[static_cast<std::size_t>(2 * k + 1)] = tol / std::max(sv, 1e-300);
  }
  return m;
}

Param4 centre(const BoxPair& p) {
  return {0.5 * (p.a.u0 + p.a.u1), 0.5 * (p.a.v0 + p.a.v1), 0.5 * (p.b.u0 + p.b.u1), 0.5 * (p.b.v0 + p.b.v1)};
}
double width(const BoxPair& p) {
  return std::max({p.a.widthU(), p.a.widthV(), p.b.widthU(), p.b.widthV()});
}
UnresolvedPair unresolvedOf(const BoxPair& p, std::string reason) {
  return {{p.a.u0, p.a.u1, p.a.v0, p.a.v1}, {p.b.u0, p.b.u1, p.b.v0, p.b.v1}, std::move(reason)};
}

class Tracer {
 public:
  Tracer(const BezierPatch& a, const BezierPatch& b, const IntersectOptions& o)
      : A(a), B(b), opt(o), ctx{a, b, o.tolerance, o.cancel, &singulars}, cov(0.5, chordMargin(a, b, o.tolerance)) {}

  IntersectionResult run() {
    const auto t0 = std::chrono::steady_clock::now();
    SearchOptions so;
    so.leafSize = kLeafSize;
    so.stopAtRegular = true;
    so.tolerance = opt.tolerance;
    so.workBudget = opt.workBudget;
    so.cancel = opt.cancel;
    const SearchResult sr = findCandidatePairs(A, B, so);
    addStats(sr);
    if (!sr.complete) incomplete("search stopped (work budget or cancellation)");
    for (const Leaf& l : sr.leaves) enqueue(l);
    firstLevel = cov.size();
    // Boundary stretches the patches share (neighbouring B-rep faces; tangential along a blend)
    // are traced directly: refinement cannot separate them. Not with coincident pieces, where the
    // shared boundary is part of an overlap region.
    if (overlapLeaves.empty() && !sr.leaves.empty()) {
      for (TracedCurve& c : sharedBoundaryCurves(A, B, opt.tolerance)) addCurve(std::move(c));
    }

    while (!queue.empty()) {
      if (opt.cancel != nullptr && opt.cancel->isCancelled()) {
        incomplete("cancelled");
        for (std::size_t i : queue) res.unresolved.push_back(unresolvedOf(cov.pair(i), "cancelled"));
        break;
      }
      const std::size_t i = queue.front();
      queue.pop_front();
      explain(i);
    }

    for (const auto& c : curves) res.curves.push_back(toResultCurve(A, B, c));
    for (const Param4& q : isolated) {
      const Vec3 p = 0.5 * (A.evaluate(q[0], q[1]) + B.evaluate(q[2], q[3]));
      res.isolatedPoints.push_back({{p[0], p[1], p[2]}, {q[0], q[1]}, {q[2], q[3]}});
    }
    res.overlaps = buildOverlapRegions(A, B, overlapLeaves);
    res.tolerance = opt.tolerance;
    res.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  }

 private:
  void addStats(const SearchResult& sr) {
    res.stats.boxPairsTested += sr.stats.boxPairsTested;
    res.stats.boxPairsPruned += sr.stats.boxPairsPruned;
    res.stats.leaves += sr.stats.leaves;
  }
  void incomplete(const std::string& why) {
    res.status = ResultStatus::Incomplete;
    if (res.statusReason.find(why) == std::string::npos)
      res.statusReason += (res.statusReason.empty() ? "" : "; ") + why;
  }
  void enqueue(const Leaf& l) {
    switch (l.kind) {
      case LeafKind::Overlap: overlapLeaves.push_back(l.pair); return;
      case LeafKind::Unresolved:
        res.unresolved.push_back(unresolvedOf(l.pair, "work budget exhausted"));
        incomplete("work budget exhausted");
        return;
      default: {
        queue.push_back(cov.add(l.pair));
        kinds.push_back(l.kind);
      }
    }
  }

  void addCurve(TracedCurve c) {
    cov.markPolyline(c.q, c.closed, c.tangential);
    if (!c.complete) {
      incomplete(c.problem);
      const Param4& q = c.q.back();
      res.unresolved.push_back({{q[0], q[0], q[1], q[1]}, {q[2], q[2], q[3], q[3]}, c.problem});
    }
    curves.push_back(std::move(c));
  }

  void explain(std::size_t i) {
    const BoxPair pair = cov.pair(i);
    if (cov.covered(i)) {
      if (i < firstLevel && cov.depth(i) < kGrazeDepth) refine(i);
      return;
    }
    const NewtonResult seed = refineSeed(A, B, centre(pair));
    if (seed.residualF <= 1e-2 * opt.tolerance) {
      const Param4 q = seed.q;
      if (!liesOnCurves(A, B, curves, q, 2 * opt.tolerance, 1e-2) && !nearSingular(q)) {
        const PairEval e = evaluatePair(A, B, q);
        if (e.sigma >= kSigmaSeed) {
          addCurve(traceBranch(ctx, q, e.tangent, MarchMode::Transversal));
        } else {
          singularSeed(q, i);
        }
      }
    }
    if (cov.covered(i)) return;
    if (cov.near(i) && singularZone(pair)) {
      cov.setCovered(i);  // loose slack accepted (documented limit)
      return;
    }
    refine(i);
  }

  bool singularZone(const BoxPair& p) const {
    const double r = kZoneWidths * width(p);
    for (const auto& s : singulars.entries()) {
      const double d = std::max({p.a.u0 - s.q[0], s.q[0] - p.a.u1, p.a.v0 - s.q[1], s.q[1] - p.a.v1,
                                 p.b.u0 - s.q[2], s.q[2] - p.b.u1, p.b.v0 - s.q[3], s.q[3] - p.b.v1});
      if (d <= r) return true;
    }
    return evaluatePair(A, B, centre(p)).sigma < kSigmaZone;
  }

  bool nearSingular(const Param4& q) const {
    for (const auto& s : singulars.entries())
      if (maxAbsDiff(s.q, q) <= 1e-6) return true;
    return false;
  }

  void singularSeed(const Param4& q, std::size_t leaf) {
    Param4 qs;
    if (!locateSingularPoint(A, B, q, opt.tolerance, qs)) {
      // Close to, but not at, a tangency: march as transversal; marching ends at the singular point.
      const PairEval e = evaluatePair(A, B, q);
      if (e.sigma > 0) addCurve(traceBranch(ctx, q, e.tangent, MarchMode::Transversal));
      return;
    }
    const TangencyInfo info = classifyTangency(A, B, qs);
    switch (info.kind) {
      case TangencyKind::Coincident:
        overlapLeaves.push_back(cov.pair(leaf));
        cov.setCovered(leaf);
        return;
      case TangencyKind::Curve: {
        if (liesOnCurves(A, B, curves, qs, 2 * opt.tolerance, 1e-2)) return;
        addCurve(traceBranch(ctx, qs, info.curveDirection, MarchMode::Tangential));
        return;
      }
      case TangencyKind::Isolated: {
        const auto& e = singulars.snap(qs, TangencyKind::Isolated);
        bool known = false;
        for (const auto& p : isolated) known = known || maxAbsDiff(p, e.q) <= 1e-6;
        if (!known) isolated.push_back(e.q);
        cov.markPoint(e.q, true);
        return;
      }
      case TangencyKind::Branch: {
        const auto& e = singulars.snap(qs, TangencyKind::Branch);
        cov.markPoint(e.q, true);
        return;
      }
    }
  }

  void refine(std::size_t i) {
    const BoxPair pair = cov.pair(i);
    const double w = width(pair);
    if (w <= kMinLeaf) {
      res.unresolved.push_back(unresolvedOf(pair, "leaf not explained at the minimum refinement size"));
      incomplete("undecided region");
      return;
    }
    SearchOptions so;
    so.leafSize = w / 4;
    // A Regular pair would come back whole (no progress): split it down to the leaf size.
    so.stopAtRegular = kinds[i] != LeafKind::Regular;
    so.tolerance = opt.tolerance;
    so.workBudget = opt.workBudget;
    so.cancel = opt.cancel;
    SearchResult sr = findCandidatePairs(A, B, so, pair);
    addStats(sr);
    if (so.stopAtRegular && sr.leaves.size() == 1 && sr.leaves[0].kind == LeafKind::Regular &&
        sr.leaves[0].pair.a == pair.a && sr.leaves[0].pair.b == pair.b) {
      // The whole pair is Regular after all (its first search reached the leaf size through other
      // split paths, whose accumulated subdivision-error margins widened the normal cones): that is
      // progress — now split it like any other Regular pair.
      kinds[i] = LeafKind::Regular;
      so.stopAtRegular = false;
      sr = findCandidatePairs(A, B, so, pair);
      addStats(sr);
    }
    if (!sr.complete) incomplete("refinement search stopped (work budget or cancellation)");
    for (const Leaf& l : sr.leaves) {
      Leaf child = l;
      // A child equal to its parent would loop forever. (A Regular child as wide as its parent but
      // split in another parameter is fine: its own refinement runs without stopAtRegular.)
      const bool same = child.pair.a == pair.a && child.pair.b == pair.b;
      if ((same || (width(child.pair) >= w && child.kind != LeafKind::Regular)) && child.kind != LeafKind::Overlap &&
          child.kind != LeafKind::Unresolved) {
        res.unresolved.push_back(unresolvedOf(child.pair, "refinement made no progress"));
        incomplete("undecided region");
        continue;
      }
      const std::size_t before = cov.size();
      enqueue(child);
      if (cov.size() > before) markChild(cov.size() - 1);
    }
  }

  void markChild(std::size_t j) {
    // A fresh leaf is covered if an existing chord or singular point passes through it.
    for (const auto& c : curves) {
      const std::size_t n = c.q.size();
      const std::size_t segs = c.closed ? n : n - 1;
      for (std::size_t k = 0; k < segs; ++k)
        if (cov.markOne(j, c.q[k], c.q[(k + 1) % n], c.tangential)) return;
      if (n == 1 && cov.markOne(j, c.q[0], c.q[0], c.tangential)) return;
    }
    for (const auto& s : singulars.entries())
      if (cov.markOne(j, s.q, s.q, true)) return;
  }

  const BezierPatch& A;
  const BezierPatch& B;
  IntersectOptions opt;
  SingularRegistry singulars;
  MarchContext ctx;
  LeafCoverage cov;
  std::vector<LeafKind> kinds;  // per coverage index
  std::size_t firstLevel = 0;   // coverage indices below this come from the first search
  std::deque<std::size_t> queue;
  std::vector<TracedCurve> curves;
  std::vector<Param4> isolated;
  std::vector<BoxPair> overlapLeaves;
  IntersectionResult res;
};

}  // namespace

IntersectionResult intersect(const BezierPatch& a, const BezierPatch& b, const IntersectOptions& options) {
  if (!std::isfinite(options.tolerance) || !(options.tolerance > 0))
    throw std::invalid_argument("tolerance must be a finite number > 0 (got " + std::to_string(options.tolerance) + ")");
  Tracer t(a, b, options);
  return t.run();
}

}  // namespace zonotrace
