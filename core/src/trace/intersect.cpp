// intersect(): certified search, then tracing, then a certificate for every kept leaf pair.
// The guarantee and its assumptions are stated in intersect.hpp; this file is the procedure.
//
// 1. Search the whole pair (leaf size kLeafSize, stopping at provably Regular pairs).
//    Overlap leaves → overlap regions; boundary stretches the two patches share are traced
//    directly (shared_boundary.hpp: tangential along a blend, no refinement would separate them).
// 2. Every kept leaf L is *explained* by one of two certificates, or refined:
//    (a) spatial cover (any leaf): X = box(S_A(L.a)) ∩ box(S_B(L.b)) holds every intersection
//        point of L; if every point of X lies within tol of one output chord or point, L is
//        explained (certificate.hpp). This is how singular zones (touching points, branch
//        points, collapsed edges) are closed: they are refined until X is that small.
//    (b) crossing count (Regular leaves: normals separated, so the intersection in L is a union
//        of arcs, each with two ends on ∂L): the crossings of ∂L are isolated with a proof
//        (certify/boundary_roots.hpp) and matched one to one with the traced polylines'
//        crossings of ∂L. A root no polyline reaches seeds a trace (a missed component) or, when
//        it lies on a traced curve within tol/100, is inserted into it as a vertex.
//    A leaf that neither certificate explains is first given a seed (Newton from its centre:
//    transversal branch, or a tangency point classified by singular.hpp), then refined: searched
//    again with a 4× smaller leaf size. Below kMinLeaf it is reported unresolved.
// 3. When the queue is empty every explained leaf is checked again against the final output
//    (later traces and inserted vertices change the crossings); a leaf that no longer passes
//    is explained again. The result is complete only if every leaf passed in the last round.
// One work budget covers the whole request: every search, refinement and Krawczyk evaluation.
#include "zonotrace/trace/intersect.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <atomic>
#include <deque>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "trace/certificate.hpp"
#include "zonotrace/certify/boundary_roots.hpp"
#include "zonotrace/certify/tangential_band.hpp"
#include "zonotrace/enclose/enclosure.hpp"
#include "zonotrace/patch/case_file.hpp"
#include "zonotrace/trace/link.hpp"
#include "zonotrace/trace/overlap.hpp"
#include "zonotrace/trace/shared_boundary.hpp"

namespace zonotrace {
namespace {

using namespace trace;

constexpr double kLeafSize = 1.0 / 32;
constexpr double kMinLeaf = 1.0 / (1ull << 40);  // parameter width below which a leaf is reported
constexpr double kSigmaSeed = 1e-5;               // seeds with a smaller angle go to singular handling
constexpr int kRootRounds = 3;                     // seed-and-rematch rounds per Regular leaf
// Krawczyk evaluations one leaf may spend on its boundary before it is refined instead (new
// faces are usually easier than grinding a near-tangent crossing down).
constexpr std::uint64_t kRootWorkPerLeaf = 3000;
constexpr int kVerifyRounds = 4;                   // final verification passes
// Curves within this many tolerances of a longer one are the same curve (dropRedundantCurves).
constexpr double kRedundant = 0.1;

// Parameter margin per coordinate (u,v,s,t) equivalent to the chords' 3D error (≤ tol/2, plus
// the corrector's tol/100): 3D error / smallest parameter speed sampled on a 9×9 grid. Used only
// as the matching radius of traced crossings to certified roots (a wrong radius can only make a
// leaf fail its certificate and be refined, never pass wrongly: the matching is one to one).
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
    m[static_cast<std::size_t>(2 * k)] = tol / std::max(su, 1e-300);
    m[static_cast<std::size_t>(2 * k + 1)] = tol / std::max(sv, 1e-300);
  }
  return m;
}

Param4 centre(const BoxPair& p) {
  return {0.5 * (p.a.u0 + p.a.u1), 0.5 * (p.a.v0 + p.a.v1), 0.5 * (p.b.u0 + p.b.u1), 0.5 * (p.b.v0 + p.b.v1)};
}
Param4 lowCorner(const BoxPair& p) { return {p.a.u0, p.a.v0, p.b.u0, p.b.v0}; }
Param4 highCorner(const BoxPair& p) { return {p.a.u1, p.a.v1, p.b.u1, p.b.v1}; }
double width(const BoxPair& p) { return std::max({p.a.widthU(), p.a.widthV(), p.b.widthU(), p.b.widthV()}); }
UnresolvedPair unresolvedOf(const BoxPair& p, std::string reason) {
  return {{p.a.u0, p.a.u1, p.a.v0, p.a.v1}, {p.b.u0, p.b.u1, p.b.v0, p.b.v1}, std::move(reason)};
}

enum class LeafState { Queued, Explained, Refined, Reported };

// Tube ratio of a leaf with no measured parent.
constexpr double kNoTube = 1e300;
// Refinement near a tangential curve goes on while the tube ratio falls by this factor per level.
constexpr double kTubeShrink = 1.5;
// ... or while the second-order band's half-width falls by this factor per level (it falls as
// the pieces' size^1.5, i.e. 8× per level of quarter-size children, where the band can close;
// a band that stops narrowing is a higher-order tangency or rounding, reported as a zone), or
// while no band can be proven, the spread of the curvature's enclosure by the same factor ...
constexpr double kBandShrink = 2;
// ... or, while no band can be proven and that spread does not fall, for this many levels.
constexpr int kBandFailLevels = 2;
// Sub-ranges along the curve a band may be cut into to be checked against the output's chords.
constexpr int kMaxBandPieces = 128;
// Parts of a band that may get their own band (bandCovers), and how deep such bands may nest.
constexpr int kMaxSubBands = 256;
constexpr int kMaxBandDepth = 3;
// Work units charged per band proof (both orientations: about as many net evaluations as 16
// Krawczyk steps), so that the work budget bounds the band's cost like every other certificate's.
constexpr std::uint64_t kBandWork = 16;

struct LeafRecord {
  BoxPair pair;
  LeafKind kind = LeafKind::Singular;
  LeafState state = LeafState::Queued;
  bool byRoots = false;                         // explained by the crossing count (else spatially)
  std::vector<certify::BoundaryRoot> roots;     // cached certified roots
  bool rootsDone = false;
  std::array<bool, 8> skipFaces{};              // faces carrying a traced curve (not searched)
  std::vector<std::size_t> carriers;            // the curves running in those faces
  bool seeded = false;                          // the centre seed was tried
  std::size_t origin = 0;                       // the first-level leaf it descends from
  double parentTube = kNoTube;                  // the parent's tube ratio (tubeThinning)
  double tube = kNoTube;                        // its own, once measured
  bool byBand = false;                          // explained by the tangential band (bandCovers)
  certify::TangentialBand bandProof;            // its band, once proven (kept for re-checks)
  std::vector<certify::BandPiece> bandPieces;   // the pieces that closed its proof (for re-checks)
  double parentBand = kNoTube;                  // the parent's band half-width (inf: not proven)
  double band = kNoTube;                        // its own, once measured
  int bandFails = 0;                            // levels in a row without a band
  double alphaSpread = kNoTube;                 // without a band: the spread of α (TangentialBand)
  double parentAlphaSpread = kNoTube;           // ... and the parent's
};

constexpr std::size_t kNone = static_cast<std::size_t>(-1);

class Tracer {
 public:
  Tracer(const BezierPatch& a, const BezierPatch& b, const IntersectOptions& o)
      : A(a), B(b), opt(o), ctx{a, b, o.tolerance, o.cancel, &singulars}, margin(chordMargin(a, b, o.tolerance)),
        roots(a, b), bands(a, b) {
    if (o.timeLimit > 0)
      ctx.deadline = started + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                   std::chrono::duration<double>(o.timeLimit));
  }

  IntersectionResult run() {
    const auto t0 = std::chrono::steady_clock::now();
    {
      const AxisBox ba = controlPointBox(A), bb = controlPointBox(B);
      AxisBox u;
      for (std::size_t c = 0; c < 3; ++c) {
        u.lo[c] = std::min(ba.lo[c], bb.lo[c]);
        u.hi[c] = std::max(ba.hi[c], bb.hi[c]);
      }
      overlapScale = u.diameter();
    }
    const SearchResult sr = search(BoxPair{}, kLeafSize, true);
    if (!sr.complete) incomplete("search stopped (work budget or cancellation)");
    for (const Leaf& l : sr.leaves) enqueue(l);
    if (overlapLeaves.empty() && !sr.leaves.empty())
      for (TracedCurve& c : sharedBoundaryCurves(A, B, opt.tolerance)) addCurve(std::move(c));

    for (int round = 0; round < kVerifyRounds; ++round) {
      drainQueue();
      if (stopped) break;
      // Verification against the final output (points of zero size first written as points).
      if (opt.pointLikePiecesAsPoints) pointsFromPointLikeCurves();
      refreshCover();
      bool requeued = false;
      for (std::size_t i = 0; i < leaves.size(); ++i) {
        LeafRecord& L = leaves[i];
        if (L.state != LeafState::Explained) continue;
        if (stillExplained(L)) continue;
        L.state = LeafState::Queued;
        queue.push_back(i);
        requeued = true;
      }
      if (!requeued) {
        verified = true;
        break;
      }
    }
    if (!verified && !stopped) {
      for (std::size_t i : queue) report(i, "leaf not explained after the final verification rounds");
      incomplete("undecided region");
    }
    if (verified) dropStalledPiecesNotNeeded();
    finish();
    res.tolerance = opt.tolerance;
    res.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  }

 private:
  // ---- budget and bookkeeping ------------------------------------------------------------
  std::uint64_t remaining() const { return spent >= opt.workBudget ? 0 : opt.workBudget - spent; }

  SearchResult search(const BoxPair& root, double leafSize, bool stopAtRegular, double leafDiameter = 0) {
    SearchOptions so;
    so.leafSize = leafSize;
    so.leafDiameter = leafDiameter;
    so.stopAtRegular = stopAtRegular;
    so.narrowThinPieces = true;
    so.tolerance = opt.tolerance;
    so.workBudget = remaining();
    so.cancel = opt.cancel;
    so.overlapScale = overlapScale;
    SearchResult sr = findCandidatePairs(A, B, so, root);
    spent += sr.stats.boxPairsTested;
    res.stats.boxPairsTested += sr.stats.boxPairsTested;
    res.stats.boxPairsPruned += sr.stats.boxPairsPruned;
    res.stats.leaves += sr.stats.leaves;
    return sr;
  }

  void incomplete(const std::string& why) {
    res.status = ResultStatus::Incomplete;
    if (res.statusReason.find(why) == std::string::npos)
      res.statusReason += (res.statusReason.empty() ? "" : "; ") + why;
  }

  // An undecided leaf is reported as the first-level leaf it descends from (a superset), once:
  // a budget that runs out deep in a refinement would otherwise list every queued descendant.
  void report(std::size_t i, const std::string& why) {
    leaves[i].state = LeafState::Reported;
    const std::size_t o = leaves[i].origin;
    if (reportedOrigins.size() <= o) reportedOrigins.resize(o + 1, 0);
    if (reportedOrigins[o]) return;
    reportedOrigins[o] = 1;
    res.unresolved.push_back(unresolvedOf(leaves[o].pair, why));
  }

  void enqueue(const Leaf& l) {
    switch (l.kind) {
      case LeafKind::Overlap: overlapLeaves.push_back(l.pair); return;
      case LeafKind::Unresolved:
        incomplete("work budget exhausted");
        if (currentOrigin != kNone) {
          leaves.emplace_back();
          leaves.back().pair = l.pair;
          leaves.back().origin = currentOrigin;
          report(leaves.size() - 1, "work budget exhausted");
        } else {
          res.unresolved.push_back(unresolvedOf(l.pair, "work budget exhausted"));
        }
        return;
      default:
        leaves.emplace_back();
        leaves.back().pair = l.pair;
        leaves.back().kind = l.kind;
        leaves.back().origin = currentOrigin == kNone ? leaves.size() - 1 : currentOrigin;
        leaves.back().parentTube = currentOrigin == kNone ? kNoTube : currentTube;
        leaves.back().parentBand = currentOrigin == kNone ? kNoTube : currentBand;
        leaves.back().bandFails = currentOrigin == kNone ? 0 : currentBandFails;
        leaves.back().parentAlphaSpread = currentOrigin == kNone ? kNoTube : currentAlphaSpread;
        queue.push_back(leaves.size() - 1);
    }
  }

  bool overTime() const {
    return opt.timeLimit > 0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() > opt.timeLimit;
  }

  void drainQueue() {
    while (!queue.empty()) {
      const bool late = overTime();
      if ((opt.cancel != nullptr && opt.cancel->isCancelled()) || remaining() == 0 || late || outputFull) {
        const char* why = outputFull        ? "output limit (too many curves or vertices)"
                          : late            ? "time limit"
                          : remaining() == 0 ? "work budget exhausted"
                                             : "cancelled";
        incomplete(why);
        for (std::size_t i : queue) report(i, why);
        queue.clear();
        stopped = true;
        return;
      }
      const std::size_t i = queue.front();
      queue.pop_front();
      explain(i);
    }
  }

  // ---- output ------------------------------------------------------------------------------
  const std::vector<Vec3>& polyline3(const TracedCurve& c) const { return c.points3(A, B); }

  void refreshCover() {
    if (!coverDirty) return;
    std::vector<std::vector<Vec3>> lines;
    std::vector<bool> closed;
    for (const auto& c : curves) {
      lines.push_back(polyline3(c));
      closed.push_back(c.closed);
    }
    std::vector<std::vector<Vec3>> tangentialLines;
    std::vector<bool> tangentialClosed;
    for (std::size_t i = 0; i < curves.size(); ++i)
      if (curves[i].tangential) {
        tangentialLines.push_back(lines[i]);
        tangentialClosed.push_back(closed[i]);
      }
    tangentialCover = SpatialCover{};
    tangentialCover.setPolylines(std::move(tangentialLines), std::move(tangentialClosed));
    cover = SpatialCover{};
    cover.setPolylines(std::move(lines), std::move(closed));
    for (const Param4& q : isolated) cover.addPoint(pointOf(q));
    chunks.clear();
    for (const auto& c : curves) chunks.push_back(segmentChunks(c));
    coverDirty = false;
  }

  // The segment index of the curves as they are now (rebuilt with the cover, on the same flag).
  const CurveChunks& curveChunks() {
    refreshCover();
    return chunks;
  }

  Vec3 pointOf(const Param4& q) const { return 0.5 * (A.evaluate(q[0], q[1]) + B.evaluate(q[2], q[3])); }

  // A new branch that runs along an existing one (a seed on a collapsed edge, where the same 3D
  // point has many parameters) is the same curve: its interior vertices lie on the old one.
  // The test is in 3D: on a collapsed edge the parameters of one 3D point differ.
  bool duplicates(const TracedCurve& c) {
    if (curves.empty()) return false;
    refreshCover();
    const std::size_t n = c.q.size();
    for (double f : {0.0, 0.25, 0.5, 0.75, 1.0}) {
      const auto k = static_cast<std::size_t>(f * static_cast<double>(n - 1));
      if (!(cover.distance(pointOf(clampToDomain(c.q[k]))) <= opt.tolerance)) return false;
    }
    return true;
  }

  void addCurve(TracedCurve c) {
    if (c.q.empty() || outputFull) return;
    // A march that cannot leave its start in either direction traced a point, not a curve.
    // Near a tangency point on the domain's edge (the seed's direction leads out at once) that
    // point is the tangency, located and kept as an isolated point, once, through the registry.
    // Elsewhere (a curve cutting a corner of the domain) the point stays as a one-vertex piece.
    if (c.q.size() == 1) {
      Param4 qs;
      if (locateSingularPoint(A, B, c.q[0], opt.tolerance, qs) &&
          classifyTangency(A, B, qs).kind == TangencyKind::Isolated) {
        addIsolated(singulars.snap(qs, TangencyKind::Isolated).q, true);
        return;
      }
    }
    if (duplicates(c)) return;
    vertexCount += c.q.size();
    // Guard while tracing (pieces still to be merged count): twice the output limits.
    if (curves.size() + 1 > 2 * opt.maxCurves || vertexCount > 2 * opt.maxVertices) {
      outputFull = true;
      incomplete("output limit (too many curves or vertices)");
      return;
    }
    curves.push_back(std::move(c));
    coverDirty = true;
  }

  // `touching`: an isolated touching point (the surfaces tangent there, curving apart in every
  // direction), whose zone the band proves as a disc or reports (explain()).
  void addIsolated(const Param4& q, bool touchingPoint = false) {
    const auto same = [&](const Param4& p) { return maxAbsDiff(p, q) <= 1e-9; };
    if (touchingPoint && std::none_of(touching.begin(), touching.end(), same)) touching.push_back(q);
    for (const auto& p : isolated)
      if (maxAbsDiff(p, q) <= 1e-9) return;
    isolated.push_back(q);
    coverDirty = true;
  }

  // A short piece lying within δ = kRedundant·tol of the longer curves kept (a piece marched
  // along a collapsed edge at a pole or apex) is part of them: dropped. The spatial cover
  // certifies within (1 − 2 kRedundant)·tol, so every true point stays within tol of what is
  // written. (Whole duplicate branches never enter: addCurve rejects them before they count.)
  // An open traced piece whose vertices all lie within half the tolerance of its middle vertex
  // (diameter at most the tolerance) is, at that tolerance, a point: a touching point on a domain
  // edge or a curve that only cuts a corner of the domain, where the march leaves at once and
  // writes a one- or few-vertex "curve". It becomes an isolated point (kept only if no curve
  // passes within the tolerance), so the component has the kind the contract promises. Done
  // before each verification round: every explained leaf is then checked against the output
  // with the point, so the cover stays proven. Closed loops keep their kind at any size.
  void pointsFromPointLikeCurves() {
    std::vector<bool> pointLike(curves.size(), false);
    bool any = false;
    for (std::size_t i = 0; i < curves.size(); ++i) {
      const TracedCurve& c = curves[i];
      bool p = !c.closed && c.complete && !c.q.empty();
      if (p) {
        const std::vector<Vec3> line = polyline3(c);
        const Vec3 mid = line[line.size() / 2];
        for (const Vec3& x : line) p = p && norm(x - mid) <= 0.5 * opt.tolerance;
      }
      pointLike[i] = p;
      any = any || p;
    }
    if (!any) return;
    for (std::size_t i = 0; i < curves.size(); ++i)
      if (pointLike[i]) addIsolated(curves[i].q[curves[i].q.size() / 2]);
    removeCurves(pointLike);
  }

  // Removes the curves marked in `drop`. Leaves name the curves running in their faces by index:
  // renumbered, and the removed ones forgotten (such a leaf then fails its verification and is
  // decided again against the output).
  void removeCurves(const std::vector<bool>& drop) {
    std::vector<TracedCurve> kept;
    std::vector<std::size_t> newIndex(curves.size(), kNone);
    for (std::size_t i = 0; i < curves.size(); ++i) {
      if (drop[i]) continue;
      newIndex[i] = kept.size();
      kept.push_back(std::move(curves[i]));
    }
    curves = std::move(kept);
    coverDirty = true;
    for (LeafRecord& L : leaves) {
      std::vector<std::size_t> carriers;
      for (std::size_t ci : L.carriers)
        if (ci < newIndex.size() && newIndex[ci] != kNone) carriers.push_back(newIndex[ci]);
      L.carriers = std::move(carriers);
    }
  }

  // A march that stalled leaves a piece that may be a gap in the output, or only a point where
  // the surfaces come within the tolerance beside a touching curve (a seed in the band around
  // it, where the march has no direction). Once every leaf is verified, the stalled pieces are
  // taken out and every leaf checked again without them: if all are still explained, the proof
  // holds without the pieces and they are dropped; otherwise everything is put back as it was.
  void dropStalledPiecesNotNeeded() {
    std::vector<bool> stalled(curves.size(), false);
    bool any = false;
    for (std::size_t i = 0; i < curves.size(); ++i) any = (stalled[i] = !curves[i].complete) || any;
    if (!any) return;
    const std::vector<TracedCurve> savedCurves = curves;
    std::vector<std::vector<std::size_t>> savedCarriers;
    for (const LeafRecord& L : leaves) savedCarriers.push_back(L.carriers);
    removeCurves(stalled);
    refreshCover();
    bool all = true;
    for (std::size_t i = 0; i < leaves.size() && all; ++i)
      if (leaves[i].state == LeafState::Explained) all = stillExplained(leaves[i]);
    if (all) return;
    curves = savedCurves;
    coverDirty = true;
    for (std::size_t i = 0; i < leaves.size(); ++i) leaves[i].carriers = std::move(savedCarriers[i]);
    refreshCover();
  }

  void dropRedundantCurves() {
    std::vector<std::size_t> order(curves.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::vector<double> length(curves.size(), 0);
    std::vector<std::vector<Vec3>> lines(curves.size());
    for (std::size_t i = 0; i < curves.size(); ++i) {
      lines[i] = polyline3(curves[i]);
      for (std::size_t k = 1; k < lines[i].size(); ++k) length[i] += norm(lines[i][k] - lines[i][k - 1]);
    }
    std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return length[x] > length[y]; });
    SpatialCover kept;
    std::vector<std::vector<Vec3>> keptLines;
    std::vector<bool> keptClosed;
    std::vector<TracedCurve> out;
    const double delta = kRedundant * opt.tolerance;
    for (std::size_t i : order) {
      // Every vertex within δ of the kept curves and every chord shorter than δ: every point of
      // the curve is within 1.5 δ of them.
      bool redundant = !keptLines.empty();
      for (const Vec3& x : lines[i]) redundant = redundant && kept.distance(x) <= delta;
      for (std::size_t k = 1; k < lines[i].size() && redundant; ++k) redundant = norm(lines[i][k] - lines[i][k - 1]) <= delta;
      if (redundant) continue;
      keptLines.push_back(lines[i]);
      keptClosed.push_back(curves[i].closed);
      kept.setPolylines(keptLines, keptClosed);
      out.push_back(std::move(curves[i]));
    }
    curves = std::move(out);
    coverDirty = true;
  }

  void finish() {
    dropRedundantCurves();
    // A march that stalled (a seed on a collapsed edge, where the metric is singular) is a gap in
    // the output only if its piece is not part of another curve: judged after the redundant
    // pieces are gone, so the order in which seeds were traced does not matter.
    for (const auto& c : curves) {
      if (c.complete) continue;
      incomplete(c.problem);
      const Param4& q = (!c.ends.empty() && c.ends.front().empty()) ? c.q.front() : c.q.back();  // the end that stopped
      res.unresolved.push_back({{q[0], q[0], q[1], q[1]}, {q[2], q[2], q[3], q[3]}, c.problem});
    }
    // The output limits, on what is written: whole curves beyond them are dropped and said.
    std::size_t written = 0;
    for (const auto& c : curves) {
      if (res.curves.size() + 1 > opt.maxCurves || written + c.q.size() > opt.maxVertices) {
        incomplete("output limit (too many curves or vertices)");
        break;
      }
      written += c.q.size();
      res.curves.push_back(toResultCurve(A, B, c));
    }
    // A touching point on a traced curve is part of that curve, not an isolated point.
    refreshCover();
    SpatialCover linesOnly;
    {
      std::vector<std::vector<Vec3>> lines;
      std::vector<bool> closed;
      for (const auto& c : curves) {
        lines.push_back(polyline3(c));
        closed.push_back(c.closed);
      }
      linesOnly.setPolylines(std::move(lines), std::move(closed));
    }
    for (const Param4& q : isolated) {
      const Vec3 p = pointOf(q);
      if (linesOnly.distance(p) <= opt.tolerance) continue;
      bool seen = false;  // one point per touching component (3D, within the tolerance)
      for (const auto& w : res.isolatedPoints) seen = seen || norm(Vec3{w.point[0], w.point[1], w.point[2]} - p) <= opt.tolerance;
      if (seen) continue;
      res.isolatedPoints.push_back({{p[0], p[1], p[2]}, {q[0], q[1]}, {q[2], q[3]}});
    }
    res.overlaps = buildOverlapRegions(A, B, overlapLeaves);
  }

  // ---- certificates ------------------------------------------------------------------------
  // The sound enclosures of the pair's two pieces (zonotope ∩ control-point box).
  std::pair<Enclosure, Enclosure> enclosures(const BoxPair& p) const {
    return {enclose(A.subPatch(p.a), BounderKind::Zonotope), enclose(B.subPatch(p.b), BounderKind::Zonotope)};
  }
  AxisBox possibleBox(const BoxPair& p) const {
    const AxisBox ba = controlPointBox(A.subPatch(p.a));
    const AxisBox bb = controlPointBox(B.subPatch(p.b));
    AxisBox x;
    for (std::size_t c = 0; c < 3; ++c) {
      x.lo[c] = std::max(ba.lo[c], bb.lo[c]);
      x.hi[c] = std::min(ba.hi[c], bb.hi[c]);
    }
    return x;
  }

  bool spatiallyCovered(const BoxPair& p) {
    if (insideOverlap(p)) return true;
    const auto [ea, eb] = enclosures(p);
    refreshCover();
    return cover.covers(ea, eb, (1 - 2 * kRedundant) * opt.tolerance);
  }

  Param4 matchRadius(const BoxPair& p) const {
    const double w[4] = {p.a.widthU(), p.a.widthV(), p.b.widthU(), p.b.widthV()};
    Param4 r;
    for (std::size_t k = 0; k < 4; ++k) r[k] = std::min(0.25 * w[k], 4 * margin[k]) + 1e-13;
    return r;
  }

  // Roots of the leaf's boundary, computed once per leaf (the geometry does not change).
  bool leafRoots(LeafRecord& L, std::string& why) {
    if (L.rootsDone) return true;
    for (int attempt = 0; attempt < 2; ++attempt) {
      Param4 seed{};
      if (rootsOnce(L, why, seed)) return true;
      // An undecided face box is usually a curve lying in the face (an iso-line at a split
      // parameter): trace it from there; the face then carries a traced curve and is skipped.
      const std::size_t before = curves.size();
      if (std::isnan(seed[0])) return false;
      const NewtonResult nr = refineSeed(A, B, seed);
      if (!(nr.residualF <= 1e-2 * opt.tolerance) || liesOnCurves(A, B, curves, nr.q, opt.tolerance, 1e-6)) return false;
      const PairEval e = evaluatePair(A, B, nr.q);
      if (e.sigma >= kSigmaSeed) addCurve(traceBranch(ctx, nr.q, e.tangent, MarchMode::Transversal));
      else singularSeed(nr.q, nullptr);
      if (curves.size() == before) return false;
    }
    return false;
  }

  bool rootsOnce(LeafRecord& L, std::string& why, Param4& seed) {
    seed[0] = std::numeric_limits<double>::quiet_NaN();
    certify::BoundaryRootOptions ro;
    ro.workBudget = std::min<std::uint64_t>(remaining(), kRootWorkPerLeaf);
    L.carriers.clear();
    ro.skipFaces = facesCarryingCurves(curves, curveChunks(), lowCorner(L.pair), highCorner(L.pair), &L.carriers);
    L.skipFaces = ro.skipFaces;
    const certify::BoundaryRootResult rr = roots.find(L.pair, ro);
    spent += rr.work;
    res.stats.boxPairsTested += rr.work;
    if (!rr.certified) {
      why = rr.why;
      if (rr.hasUndecided) seed = rr.undecided;
      return false;
    }
    L.roots = rr.roots;
    L.rootsDone = true;
    return true;
  }

  bool crossingsMatch(const LeafRecord& L, std::vector<std::size_t>& unmatched) {
    // A face that carries a traced curve is moved out by the tracer's edge snap: the polyline
    // runs in it up to rounding and must not count as crossing it back and forth.
    Param4 lo = lowCorner(L.pair), hi = highCorner(L.pair);
    for (std::size_t k = 0; k < 4; ++k) {
      if (L.skipFaces[2 * k]) lo[k] -= kEdgeSnap;
      if (L.skipFaces[2 * k + 1]) hi[k] += kEdgeSnap;
    }
    CrossingSet cs = tracedCrossings(curves, curveChunks(), lo, hi);
    if (cs.interiorEnd) return false;
    // A curve running in a face of the box (a shared boundary verified within tol/10) is a curve
    // within tolerance, not necessarily an exact one: its crossings are not counted, and roots
    // on it are excused below (a component lying within tol of it, locally).
    const auto carried = [&](std::size_t ci) { return std::find(L.carriers.begin(), L.carriers.end(), ci) != L.carriers.end(); };
    std::erase_if(cs.crossings, [&](const Crossing& c) { return carried(c.curve); });
    const Param4 radius = matchRadius(L.pair);
    if (!matchCrossings(L.roots, cs.crossings, radius, unmatched)) return false;
    std::vector<TracedCurve> carriedCurves;
    for (std::size_t ci : L.carriers) carriedCurves.push_back(curves[ci]);
    // A root within rounding of an edge of the box that no polyline crossing reaches is a curve
    // passing the edge (touching the box at a point, or cutting its corner by less than the
    // roots' width): it is excused when a traced curve passes it.
    std::vector<std::size_t> left;
    for (std::size_t r : unmatched) {
      const certify::BoundaryRoot& root = L.roots[r];
      const double slack = *std::max_element(radius.begin(), radius.end());
      const bool excused = (root.onEdge && liesOnCurves(A, B, curves, root.mid(), opt.tolerance, slack)) ||
                           (!carriedCurves.empty() && liesOnCurves(A, B, carriedCurves, root.mid(), opt.tolerance, slack));
      if (!excused) left.push_back(r);
    }
    unmatched = std::move(left);
    return unmatched.empty();
  }

  bool stillExplained(LeafRecord& L) {
    if (L.byBand) return bandCovers(L);
    if (!L.byRoots) return spatiallyCovered(L.pair);
    std::vector<std::size_t> unmatched;
    return crossingsMatch(L, unmatched);
  }

  // A certified root that no traced crossing matches: a point of a component the tracer missed,
  // or a point of a traced curve whose polyline passes the leaf's corner on the other side.
  void useRoot(const certify::BoundaryRoot& r) {
    const Param4 q = r.mid();
    if (insertIntoCurve(q)) return;
    if (liesOnCurves(A, B, curves, q, opt.tolerance, 1e-6) || onOutputIn3D(q)) return;
    const PairEval e = evaluatePair(A, B, q);
    if (e.sigma >= kSigmaSeed) addCurve(traceBranch(ctx, q, e.tangent, MarchMode::Transversal));
    else singularSeed(q, nullptr);
  }

  // A seed whose 3D point is already on the output is not traced: on a collapsed edge every
  // parameter of the edge is that one point, and a trace from it would come back as a duplicate
  // (the whole edge maps to the apex or pole), once per leaf along the edge. This only defers: a
  // leaf that stays unexplained is refined, and a component that merely touches the output here
  // is seeded again from its roots farther away.
  bool onOutputIn3D(const Param4& q) {
    refreshCover();
    return cover.distance(pointOf(q)) <= 0.5 * opt.tolerance;
  }

  // Inserts q (a certified point of the intersection) as a vertex of the traced chord it lies on:
  // within the chord error tol/2 in 3D, and in parameters inside the chord's box grown by a
  // quarter (so the polyline is only refined, never rerouted).
  bool insertIntoCurve(const Param4& q) {
    const Vec3 x = pointOf(q);
    for (auto& c : curves) {
      if (c.tangential) continue;
      const std::size_t n = c.q.size();
      const std::size_t segs = c.closed ? n : (n > 0 ? n - 1 : 0);
      for (std::size_t k = 0; k < segs; ++k) {
        const Param4& p0 = c.q[k];
        const Param4& p1 = c.q[(k + 1) % n];
        bool between = true;
        for (std::size_t i = 0; i < 4 && between; ++i) {
          const double m = 0.25 * std::fabs(p1[i] - p0[i]) + 1e-15;
          between = q[i] >= std::min(p0[i], p1[i]) - m && q[i] <= std::max(p0[i], p1[i]) + m;
        }
        if (!between) continue;
        const Vec3 a = pointOf(p0), b = pointOf(p1);
        const Vec3 d = b - a;
        const double dd = dot(d, d);
        const double w = dd > 0 ? std::clamp(dot(x - a, d) / dd, 0.0, 1.0) : 0.0;
        if (norm(x - (a + w * d)) > 0.5 * opt.tolerance) continue;
        if (maxAbsDiff(q, p0) == 0 || maxAbsDiff(q, p1) == 0) return true;
        c.q.insert(c.q.begin() + static_cast<long>(k + 1), q);
        coverDirty = true;
        return true;
      }
    }
    return false;
  }

  void seedFromCentre(LeafRecord& L) {
    if (L.seeded) return;
    L.seeded = true;
    const NewtonResult seed = refineSeed(A, B, centre(L.pair));
    if (!(seed.residualF <= 1e-2 * opt.tolerance)) return;
    const Param4 q = seed.q;
    if (liesOnCurves(A, B, curves, q, 2 * opt.tolerance, 1e-2) || nearSingular(q) || onOutputIn3D(q)) return;
    const PairEval e = evaluatePair(A, B, q);
    if (e.sigma >= kSigmaSeed) addCurve(traceBranch(ctx, q, e.tangent, MarchMode::Transversal));
    else singularSeed(q, &L);
  }

  void explain(std::size_t i) {
    LeafRecord& L = leaves[i];
    if (insideOverlap(L.pair)) {
      // Its intersection is part of the coincident region (one of its boxes lies in an overlap
      // leaf's): it joins the overlap leaves, so that the region's outline in the other patch's
      // plane covers its box too (buildOverlapRegions snaps the outline onto the true region).
      overlapLeaves.push_back(L.pair);
      L.state = LeafState::Explained;
      L.byRoots = false;
      return;
    }
    if (spatiallyCovered(L.pair)) {
      L.state = LeafState::Explained;
      L.byRoots = false;
      return;
    }
    if (L.kind == LeafKind::Regular) {
      std::string why;
      if (!leafRoots(L, why)) {
        refine(i, why);
        return;
      }
      for (int round = 0; round < kRootRounds; ++round) {
        std::vector<std::size_t> unmatched;
        if (crossingsMatch(L, unmatched)) {
          L.state = LeafState::Explained;
          L.byRoots = true;
          return;
        }
        if (unmatched.empty()) break;  // a traced crossing without a root: refine
        const std::size_t before = curves.size();
        const bool dirtyBefore = coverDirty;
        coverDirty = false;
        for (std::size_t r : unmatched) useRoot(L.roots[r]);
        const bool changed = curves.size() != before || coverDirty;
        coverDirty = coverDirty || dirtyBefore;
        if (!changed) break;
      }
      if (std::getenv("ZT_DEBUG_CERT")) {
        const CrossingSet cs = tracedCrossings(curves, curveChunks(), lowCorner(L.pair), highCorner(L.pair));
        std::fprintf(stderr, "mismatch roots=%zu crossings=%zu interiorEnd=%d\n", L.roots.size(), cs.crossings.size(),
                     cs.interiorEnd);
        for (const auto& r : L.roots)
          std::fprintf(stderr, "  root face %d edge %d  %.17g %.17g %.17g %.17g\n", r.face, r.onEdge, r.mid()[0], r.mid()[1],
                       r.mid()[2], r.mid()[3]);
        for (const auto& c : cs.crossings)
          std::fprintf(stderr, "  cross curve %zu  %.17g %.17g %.17g %.17g\n", c.curve, c.q[0], c.q[1], c.q[2], c.q[3]);
        const Param4 rr = matchRadius(L.pair);
        std::fprintf(stderr, "  radius %g %g %g %g\n", rr[0], rr[1], rr[2], rr[3]);
      }
      refine(i, "traced crossings do not match the certified boundary roots");
      return;
    }
    // Singular leaf: seed once, then the spatial cover or refinement.
    seedFromCentre(L);
    if (spatiallyCovered(L.pair)) {
      L.state = LeafState::Explained;
      L.byRoots = false;
      return;
    }
    // Where the surfaces touch along a traced curve, first-order enclosures cannot separate a
    // second component from the curve except with leaves of the tolerance's size all along it, nor
    // prune the leaves just beside it (the surfaces are κd² apart at distance d): the band
    // (bandCovers) is the certificate for any such leaf, beside the curve or on it. A leaf on the
    // curve whose band does not close is refined while the band narrows fast enough, else it is
    // reported as a tangential zone (unless the pieces lie on either side of the curve: then
    // refinement makes the tube thin).
    if (bandCovers(L)) {
      L.state = LeafState::Explained;
      L.byRoots = false;
      L.byBand = true;
      return;
    }
    if (nearTangentialCurve(L.pair)) {
      if (!bandNarrowing(L) && !tubeThinning(L)) {
        if (std::getenv("ZT_DEBUG_CERT")) {
          const BoxPair& p = L.pair;
          std::fprintf(stderr, "zone band=%g parent=%g fails=%d a=[%.17g,%.17g]x[%.17g,%.17g] b=[%.17g,%.17g]x[%.17g,%.17g]\n", L.band,
                       L.parentBand, L.bandFails, p.a.u0, p.a.u1, p.a.v0, p.a.v1, p.b.u0, p.b.u1, p.b.v0, p.b.v1);
        }
        report(i, "tangential zone: surfaces touch along a curve; not certified at this tolerance");
        incomplete("tangential curve not certified (zone reported)");
        return;
      }
    }
    // Around an isolated touching point the band is a disc of radius ~√(ρ/λ): it closes once ρ
    // (falling as the pair's size³) is small enough, unless the rounding of the surfaces' values
    // (ρ's floor, ~ε·size) keeps the disc wider than the tolerance: a rounding-sized change of
    // the input could then make the point a loop of about that radius, and no double-precision
    // proof can tell. A disc proven at this level and its parent's that stopped narrowing, and is
    // already tighter than the leaf's first-order enclosure, is reported as a touching zone: the
    // first-order enclosures cannot separate the surfaces inside that disc either (they are
    // rounding-close there). Where no disc or only a loose one can be proven — a point on a
    // collapsed edge, where the parametrisation is singular — the spatial cover decides, as for
    // any singular leaf.
    const bool discStalled = std::isfinite(L.band) && L.parentBand != kNoTube && std::isfinite(L.parentBand) &&
                             !(L.band * kBandShrink <= L.parentBand) && L.band <= possibleBox(L.pair).diameter();
    if (discStalled && nearTouchingPoint(L.pair)) {
      report(i, "touching zone: surfaces touch at a point; not certified at this tolerance");
      incomplete("touching point not certified (zone reported)");
      return;
    }
    refine(i, "singular leaf not covered by the output");
  }

  // True if the pair's possible-intersection box (3D) comes within the tolerance of a touching point.
  bool nearTouchingPoint(const BoxPair& p) {
    if (touching.empty()) return false;
    const AxisBox x = possibleBox(p);
    for (std::size_t c = 0; c < 3; ++c)
      if (x.lo[c] > x.hi[c]) return false;
    for (const Param4& q : touching) {
      const Vec3 t = pointOf(q);
      double d2 = 0;
      for (std::size_t c = 0; c < 3; ++c) {
        const double e = std::max({x.lo[c] - t[c], t[c] - x.hi[c], 0.0});
        d2 += e * e;
      }
      if (std::sqrt(d2) <= opt.tolerance) return true;
    }
    return false;
  }

  // The second-order band (certify/tangential_band.hpp) around the nearest tangential curve: true
  // if every intersection point of the pair is proven within the tolerance of the output. Records
  // the band's half-width on the leaf (inf where no band could be proven). The band is cut along
  // the curve into parts checked against one chord each; a part too thick for that (the curve
  // bends away from the band's straight frame, or the pair is long for its curvature) gets its
  // own band over its own small box, around a base point on the curve there (refine()). The
  // pieces that closed the proof are kept for the re-checks of later rounds.
  bool bandCovers(LeafRecord& L) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const double tol = (1 - 2 * kRedundant) * opt.tolerance;
    if (!L.bandPieces.empty()) {
      refreshCover();
      bool all = true;
      for (const auto& pc : L.bandPieces) all = all && cover.coversPiece(pc.centre, pc.g1, pc.g2, pc.radius, tol);
      if (all) return true;
      L.bandPieces.clear();
    }
    if (!L.bandProof.state) {
      Param4 base;
      L.band = kInf;
      if (!tangentialBase(L.pair, base)) return false;
      L.bandProof = bands.prepare(L.pair, base, 0.25 * tol);
      spent += kBandWork;
    }
    const certify::TangentialBand& band = L.bandProof;
    if (band.valid && band.empty) return true;
    if (!band.valid) {
      L.alphaSpread = std::isfinite(band.alphaSpread) ? band.alphaSpread : kNoTube;
      if (std::getenv("ZT_DEBUG_CERT")) std::fprintf(stderr, "band: %s (w=%g, spread %g)\n", band.why.c_str(), width(L.pair), band.alphaSpread);
      return false;
    }
    L.band = band.halfWidth3D;
    if (std::getenv("ZT_DEBUG_CERT"))
      std::fprintf(stderr, "band: half-width %g (w=%g) alpha %g beta %g gamma %g rho %g\n", band.halfWidth3D, width(L.pair),
                   band.alpha, band.beta, band.gamma, band.rho);
    refreshCover();
    std::deque<certify::TangentialBand> parts{band};
    struct Part {
      const certify::TangentialBand* band;
      double b0, b1;
      int depth;
      bool ownBand;  // may get its own band (not yet tried on it or an ancestor at this depth)
    };
    std::vector<Part> todo{{&parts.front(), band.bLo, band.bHi, 0, true}};
    std::vector<certify::BandPiece> kept;
    int cuts = 0, subBands = 0;
    while (!todo.empty()) {
      Part t = todo.back();
      todo.pop_back();
      const certify::BandPiece pc = bands.piece(*t.band, t.b0, t.b1);
      if (cover.coversPiece(pc.centre, pc.g1, pc.g2, pc.radius, tol)) {
        kept.push_back(pc);
        continue;
      }
      // A part gets its own band once it is at most an eighth of its band's range (a band over
      // most of the range would be its parent again) and still too thick for a chord.
      const double across = norm(pc.g1) + norm(pc.radius);
      const bool shortPart = 8 * (t.b1 - t.b0) <= t.band->bHi - t.band->bLo;
      if (shortPart && across > 0.25 * tol && t.ownBand && t.depth < kMaxBandDepth && subBands < kMaxSubBands) {
        ++subBands;
        spent += kBandWork / 2;
        const Param4 start = bands.pieceStart(*t.band, t.b0, t.b1);
        Param4 base;
        if (!locateSingularPoint(A, B, start, opt.tolerance, base)) base = start;
        certify::TangentialBand sub = bands.refine(*t.band, t.b0, t.b1, base);
        if (sub.valid && sub.empty) continue;
        if (sub.valid && sub.halfWidth3D < 0.5 * across) {
          parts.push_back(std::move(sub));
          todo.push_back({&parts.back(), parts.back().bLo, parts.back().bHi, t.depth + 1, true});
          continue;
        }
        t.ownBand = false;  // no better band here: its halves are cut, not proven again
      }
      // Cutting shortens a piece along the curve only: one wider than the tolerance across
      // stays so unless its parts may still get their own band.
      const bool mayOwn = t.ownBand && t.depth < kMaxBandDepth && subBands < kMaxSubBands;
      if (!mayOwn && !(norm(pc.g1) < tol)) return false;
      const double bm = 0.5 * (t.b0 + t.b1);
      if (++cuts > kMaxBandPieces || !(bm > t.b0 && bm < t.b1)) return false;
      todo.push_back({t.band, t.b0, bm, t.depth, t.ownBand});
      todo.push_back({t.band, bm, t.b1, t.depth, t.ownBand});
    }
    L.bandPieces = std::move(kept);
    return true;
  }

  // Refine a pair near a tangential curve while its band narrows fast enough to close (or, for a
  // few levels, while none could be proven yet); otherwise it is reported as a tangential zone.
  bool bandNarrowing(LeafRecord& L) {
    if (!std::isfinite(L.band)) {
      // No band: refined while the enclosure of the curvature across the curve tightens about
      // its value as a band's width would (it is nonzero, the pair still too large to prove
      // it), else for at most kBandFailLevels levels.
      if (L.alphaSpread < kNoTube && L.parentAlphaSpread < kNoTube && L.alphaSpread * kBandShrink <= L.parentAlphaSpread)
        return true;
      L.bandFails += 1;
      return L.bandFails <= kBandFailLevels;
    }
    L.bandFails = 0;
    return L.parentBand == kNoTube || !std::isfinite(L.parentBand) || L.band * kBandShrink <= L.parentBand;
  }

  // A point of the tangential curves or a touching point near the pair: the nearest chord point
  // or isolated point (in parameters) to the pair's centre, moved onto the tangency by Newton
  // where that converges. Any point would keep the band sound; one on the curve keeps it thin.
  // Around an isolated touching point the band is a disc (tangential_band.hpp: M definite), so
  // the same certificate closes the zone there with pairs ~tol^(2/3) wide instead of ~tol.
  bool tangentialBase(const BoxPair& p, Param4& out) const {
    const Param4 c = centre(p);
    double best = std::numeric_limits<double>::infinity();
    Param4 nearest{};
    for (const Param4& q : touching) {
      double d2 = 0;
      for (std::size_t j = 0; j < 4; ++j) d2 += (q[j] - c[j]) * (q[j] - c[j]);
      if (d2 < best) {
        best = d2;
        nearest = q;
      }
    }
    for (const auto& cur : curves) {
      if (!cur.tangential || cur.q.empty()) continue;
      const std::size_t n = cur.q.size();
      const std::size_t segs = cur.closed ? n : n - 1;
      for (std::size_t k = 0; k < std::max<std::size_t>(segs, 1); ++k) {
        const Param4& a = cur.q[k];
        const Param4& b = cur.q[segs == 0 ? k : (k + 1) % n];
        double dd = 0, dc = 0;
        for (std::size_t j = 0; j < 4; ++j) {
          dd += (b[j] - a[j]) * (b[j] - a[j]);
          dc += (c[j] - a[j]) * (b[j] - a[j]);
        }
        const double w = dd > 0 ? std::clamp(dc / dd, 0.0, 1.0) : 0.0;
        Param4 x;
        double d2 = 0;
        for (std::size_t j = 0; j < 4; ++j) {
          x[j] = a[j] + w * (b[j] - a[j]);
          d2 += (x[j] - c[j]) * (x[j] - c[j]);
        }
        if (d2 < best) {
          best = d2;
          nearest = x;
        }
      }
    }
    if (!std::isfinite(best)) return false;
    Param4 located;
    out = locateSingularPoint(A, B, nearest, opt.tolerance, located) ? located : nearest;
    return true;
  }

  // True if refinement makes the tube around the nearest tangential chord thin faster than the
  // pieces shrink. Where the surfaces touch along the curve, the band of possible intersection
  // narrows in proportion to the pieces (tube / size stays constant): refining never reaches the
  // tolerance at an affordable cost. Where the pieces lie on either side of the curve (two faces
  // meeting tangentially along a shared boundary) the tube is the enclosures' excess, of second
  // order, and the ratio falls at every level until the spatial cover closes. So: refine while
  // the ratio falls by kTubeShrink from the parent's (a leaf with no parent measured: once).
  bool tubeThinning(LeafRecord& L) {
    const auto [ea, eb] = enclosures(L.pair);
    refreshCover();
    std::vector<bool> tangential;
    for (const auto& c : curves) tangential.push_back(c.tangential);
    const double size = std::min(ea.box.diameter(), eb.box.diameter());
    const double halfWidth = cover.tubeHalfWidth(ea, eb, tangential, opt.tolerance);
    const double ratio = halfWidth / std::max(size, 1e-300);
    L.tube = ratio;
    // Once the tube is a fraction of the tolerance thin, only the pieces' length along the curve
    // (longer than a chord) stands between them and the cover: a few more levels close it.
    return L.parentTube == kNoTube || ratio * kTubeShrink <= L.parentTube || halfWidth <= 0.25 * opt.tolerance;
  }

  // A pair whose A box (or B box) lies in one overlap leaf's: every intersection point in it is
  // a point of that overlap region (an output).
  bool insideOverlap(const BoxPair& p) const {
    const auto inside = [](const ParamBox& x, const ParamBox& y) {
      return x.u0 >= y.u0 && x.u1 <= y.u1 && x.v0 >= y.v0 && x.v1 <= y.v1;
    };
    for (const BoxPair& o : overlapLeaves)
      if (inside(p.a, o.a) || inside(p.b, o.b)) return true;
    return false;
  }

  // True if a tangential curve passes within the pair's possible-intersection box (in 3D, grown
  // by the tolerance): the pair lies in the band along the curve where the surfaces are closer
  // than the enclosures can separate, whether or not the curve's parameters pass the pair's box.
  bool nearTangentialCurve(const BoxPair& p) {
    const AxisBox x = possibleBox(p);
    for (std::size_t c = 0; c < 3; ++c)
      if (x.lo[c] > x.hi[c]) return false;
    refreshCover();
    const Vec3 mid{0.5 * (x.lo[0] + x.hi[0]), 0.5 * (x.lo[1] + x.hi[1]), 0.5 * (x.lo[2] + x.hi[2])};
    return tangentialCover.distance(mid) <= 0.5 * x.diameter() + opt.tolerance;
  }

  bool nearSingular(const Param4& q) const {
    for (const auto& s : singulars.entries())
      if (maxAbsDiff(s.q, q) <= 1e-6) return true;
    return false;
  }

  void singularSeed(const Param4& q, LeafRecord* leaf) {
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
        if (std::getenv("ZT_DEBUG_CERT"))
          std::fprintf(stderr, "coincident at %.17g %.17g %.17g %.17g lmax %g\n", qs[0], qs[1], qs[2], qs[3], info.lambdaMax);
        if (leaf != nullptr) {
          overlapLeaves.push_back(leaf->pair);
          leaf->state = LeafState::Explained;
        }
        return;
      case TangencyKind::Curve:
        if (liesOnCurves(A, B, curves, qs, 2 * opt.tolerance, 1e-2)) return;
        addCurve(traceBranch(ctx, qs, info.curveDirection, MarchMode::Tangential));
        return;
      case TangencyKind::Isolated: addIsolated(singulars.snap(qs, TangencyKind::Isolated).q, true); return;
      case TangencyKind::Branch: singulars.snap(qs, TangencyKind::Branch); addIsolated(qs); return;
    }
  }

  void refine(std::size_t i, const std::string& why) {
    if (leaves[i].state == LeafState::Explained) return;  // became an overlap leaf
    if (std::getenv("ZT_DEBUG_CERT")) {
      const BoxPair& p = leaves[i].pair;
      const AxisBox x = possibleBox(p);
      const Vec3 mid{0.5 * (x.lo[0] + x.hi[0]), 0.5 * (x.lo[1] + x.hi[1]), 0.5 * (x.lo[2] + x.hi[2])};
      refreshCover();
      std::fprintf(stderr, "refine w=%g kind=%s why=%s a=[%.9g,%.9g]x[%.9g,%.9g] b=[%.9g,%.9g]x[%.9g,%.9g] diam %g tangdist %g dist %g\n", width(p),
                   toString(leaves[i].kind), why.c_str(), p.a.u0, p.a.u1, p.a.v0, p.a.v1, p.b.u0, p.b.u1, p.b.v0, p.b.v1,
                   x.diameter(), tangentialCover.distance(mid), cover.distance(mid));
    }
    const BoxPair pair = leaves[i].pair;
    const LeafKind kind = leaves[i].kind;
    const double w = width(pair);
    if (w <= kMinLeaf) {
      report(i, why + " (at the minimum refinement size)");
      incomplete("undecided region");
      return;
    }
    leaves[i].state = LeafState::Refined;
    // Children a quarter of the pair's 3D size (pieces along a collapsed edge are not split
    // along it), down to the parameter floor. A Regular pair would come back whole from a search
    // that stops at Regular pairs.
    // A piece negligibly thin beside the other (a plane) is not split by the search: the target
    // is the size of the pieces that are.
    const auto [ea, eb] = enclosures(pair);
    const double da = ea.box.diameter(), db = eb.box.diameter();
    const double ta = normalThickness(ea, da), tb = normalThickness(eb, db);
    const double diameter = std::max(ta * kThinRatio < tb ? 0.0 : da, tb * kThinRatio < ta ? 0.0 : db);
    SearchResult sr = search(pair, kMinLeaf / 2, kind != LeafKind::Regular, diameter / 4);
    if (kind != LeafKind::Regular && sr.leaves.size() == 1 && sr.leaves[0].kind == LeafKind::Regular &&
        sr.leaves[0].pair.a == pair.a && sr.leaves[0].pair.b == pair.b) {
      // Proven Regular whole (its first search reached the leaf size through other split paths):
      // split it like any other Regular pair.
      sr = search(pair, kMinLeaf / 2, false, diameter / 4);
    }
    if (!sr.complete) incomplete("refinement search stopped (work budget or cancellation)");
    currentOrigin = leaves[i].origin;
    currentTube = leaves[i].tube;
    currentBand = leaves[i].band;
    currentBandFails = leaves[i].bandFails;
    currentAlphaSpread = leaves[i].alphaSpread;
    for (const Leaf& l : sr.leaves) {
      if (l.kind != LeafKind::Overlap && l.kind != LeafKind::Unresolved && l.pair.a == pair.a && l.pair.b == pair.b) {
        report(i, "refinement made no progress");
        incomplete("undecided region");
        continue;
      }
      enqueue(l);
    }
    currentOrigin = kNone;
  }

  const BezierPatch& A;
  const BezierPatch& B;
  IntersectOptions opt;
  SingularRegistry singulars;
  MarchContext ctx;
  Param4 margin;
  certify::BoundaryRootFinder roots;
  certify::TangentialBandCertifier bands;
  std::uint64_t spent = 0;
  std::size_t vertexCount = 0;
  bool outputFull = false;
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  std::size_t currentOrigin = kNone;  // while refining: the refined leaf's origin
  double currentTube = kNoTube;       // while refining: the refined leaf's tube ratio
  double currentBand = kNoTube;       // ... its band half-width
  int currentBandFails = 0;           // ... and its levels without a band
  double currentAlphaSpread = kNoTube;  // ... and the spread of its curvature across
  std::vector<char> reportedOrigins;
  double overlapScale = 0;
  bool stopped = false, verified = false;
  std::vector<LeafRecord> leaves;
  std::deque<std::size_t> queue;
  std::vector<TracedCurve> curves;
  std::vector<Param4> isolated;
  std::vector<Param4> touching;  // the isolated points that are touching points (subset, by parameters)
  std::vector<BoxPair> overlapLeaves;
  SpatialCover cover;
  SpatialCover tangentialCover;  // the tangential curves alone
  bool coverDirty = true;
  CurveChunks chunks;  // segmentChunks of `curves`, valid with the cover
  IntersectionResult res;
};

}  // namespace

double minimumTolerance(const BezierPatch& a, const BezierPatch& b) {
  AxisBox u = controlPointBox(a);
  const AxisBox bb = controlPointBox(b);
  for (std::size_t c = 0; c < 3; ++c) {
    u.lo[c] = std::min(u.lo[c], bb.lo[c]);
    u.hi[c] = std::max(u.hi[c], bb.hi[c]);
  }
  return kMinRelativeTolerance * u.diameter();
}

IntersectionResult intersect(const BezierPatch& a, const BezierPatch& b, const IntersectOptions& options) {
  if (!std::isfinite(options.tolerance) || !(options.tolerance > 0))
    throw std::invalid_argument("tolerance must be a finite number > 0 (got " + std::to_string(options.tolerance) + ")");
  if (const double floor = minimumTolerance(a, b); options.tolerance < floor) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "tolerance %.3g is below the floor %.3g (1e-13 x the patches' size %.3g): double "
                  "precision cannot certify it", options.tolerance, floor, floor / kMinRelativeTolerance);
    throw std::invalid_argument(buf);
  }
  const auto started = std::chrono::steady_clock::now();
  Tracer t(a, b, options);
  IntersectionResult r = t.run();
  if (options.splines) {
    trace::SplineOptions so = options.spline;
    so.cancel = options.cancel;
    if (options.timeLimit > 0)
      so.deadline = started + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                  std::chrono::duration<double>(options.timeLimit));
    trace::buildSplines(a, b, r, so);
  }
  if (const char* dir = std::getenv("ZT_DEBUG_DUMP"); dir && r.status != ResultStatus::Complete) {
    static std::atomic<int> n{0};
    nlohmann::json j = {{"name", "dump"}, {"tolerance", options.tolerance}, {"a", patchToJson(a)}, {"b", patchToJson(b)},
                        {"expect", {{"closed_loops", 0}, {"open_curves", 0}, {"isolated_points", 0}, {"overlap", false}}}};
    std::ofstream(std::string(dir) + "/pair" + std::to_string(n++) + ".json") << j.dump();
  }
  return r;
}

}  // namespace zonotrace
