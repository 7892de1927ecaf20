#pragma once
// The whole surface/surface intersection: certified search, tracing, and a certificate for every
// kept box pair. docs/DESIGN.md "What complete means" has the proof sketch.
//
// What `complete` means (status Complete):
//  (1) every point of the true intersection {S_A(u,v) = S_B(s,t)} with (u,v), (s,t) in [0,1]²
//      lies within `tolerance` (3D, model units) of the output: a curve polyline, an isolated
//      point, or an overlap region;
//  (2) every output vertex lies within `tolerance` of both surfaces (S_A(uvA) and S_B(stB) are
//      within it of the written point), and every chord within it of the true curve;
//  (3) components farther apart than 10·tolerance come out as separate components, each with its
//      kind (closed loop, open curve, isolated point); closer ones may be joined.
// Anything the engine cannot prove within the work budget is listed in `unresolved` and the
// status is Incomplete, with the reason. There is no third state.
//
// How (intersect.cpp): every kept leaf pair is explained by one of two certificates —
//  * crossing count, for Regular pairs (normal cones separated: no tangency and no closed loop
//    inside, so every component is an arc with both ends on the pair's boundary): the crossings
//    of the 8 boundary faces are isolated by an interval Krawczyk test (certify/boundary_roots)
//    and matched one to one with the traced polylines' crossings; unmatched roots seed traces;
//  * spatial cover, for any pair: the 3D box that holds every intersection point of the pair
//    lies within `tolerance` of one output chord or point (touching points, branch points,
//    collapsed edges: such zones are refined until they are that small);
//  * tangential band, for pairs on or beside a traced tangential curve (the surfaces touch along
//    it): a second-order enclosure (certify/tangential_band.hpp: interval Hessians of F over the
//    pair, the relative curvature across the curve proven nonzero) puts every intersection point
//    of the pair in a band around the curve (parts of it proven again over their own boxes where
//    the curve bends) whose pieces lie within `tolerance` of the output's chords, or proves the
//    pair empty; pairs are refined while the band (or the enclosure of that curvature) narrows
//    fast enough to close, otherwise reported as a "tangential zone";
//  * touching disc, for pairs beside an isolated touching point (the surfaces curving apart in
//    every direction): the same second-order enclosure is then a disc around the point; one
//    that stalls wider than the tolerance (the rounding floor of the surfaces' values, reached
//    on large models at small tolerances) is reported as a "touching zone";
// a pair explained by none is refined; below the minimum size it is reported.
//
// Assumptions the guarantee rests on (each is a statement about inputs or a lemma not proven by
// the code at run time):
//  - Tracer fidelity: a traced polyline whose crossing of a Regular pair's boundary is matched to
//    a certified root follows, inside that pair, the component through that root (marching with
//    a corrector onto F = 0 and chord checks, march.hpp). One-to-one matching makes a jump between
//    components visible in every pair where the two components' crossings differ.
//  - Faces that carry a traced curve (a curve running along a patch boundary, shared_boundary.hpp)
//    are not searched for crossings: a component whose both ends lie on such a face inside one
//    leaf would be missed.
//  - Overlap regions are detected by sampling (search: a 5×5 grid within tolerance) and a leaf
//    whose seed lands on a coincident tangency joins the overlap; their boundaries are snapped,
//    not certified.
//  - Patch regularity as used by the Regular test (normal cones; normal_cone.hpp, with its own
//    rounding assumptions) and enclosure soundness (enclose/enclosure.hpp).
#include <cstddef>
#include <cstdint>

#include "zonotrace/patch/bezier_patch.hpp"
#include "zonotrace/result/intersection_result.hpp"
#include "zonotrace/search/box_pair_search.hpp"
#include "zonotrace/trace/curve_spline.hpp"

namespace zonotrace {

inline constexpr double kDefaultTolerance = 1e-6;
/// Default output limits (IntersectOptions::maxCurves / maxVertices).
inline constexpr std::size_t kMaxResultCurves = 20'000;
inline constexpr std::size_t kMaxResultVertices = 2'000'000;

struct IntersectOptions {
  double tolerance = kDefaultTolerance;   ///< absolute 3D distance, > 0
  /// Work units for the whole request: box pairs tested by every search and refinement plus
  /// Krawczyk evaluations. When it runs out the result is Incomplete with the undecided pairs.
  std::uint64_t workBudget = 4'000'000;
  /// Wall-clock seconds for the request (0: no limit). Checked between leaves and searches; on
  /// expiry the result is Incomplete ("time limit") with the undecided pairs listed.
  double timeLimit = 0;
  const CancellationToken* cancel = nullptr;
  /// Output limits: a result whose curves (after merging) would number more than maxCurves, or
  /// hold more than maxVertices vertices, is Incomplete ("output limit") with the curves that
  /// fit; tracing stops once twice the limits are traced, so a pair can never grow its answer
  /// (or its memory) without bound.
  std::size_t maxCurves = kMaxResultCurves;
  std::size_t maxVertices = kMaxResultVertices;
  /// An open piece of diameter at most `tolerance` (a touching point on a domain edge, a curve
  /// that only cuts a corner) is written as an isolated point: the kind of that component for this
  /// patch pair. A caller that joins the pieces of several patch pairs (a face split at its knots,
  /// where such a piece continues in the next patch) sets it false: the joined result keeps such
  /// pieces as curves (turning a joined curve into a point afterwards would not be re-proven).
  bool pointLikePiecesAsPoints = true;
  /// Also give every curve as a certified C¹ cubic spline (trace/curve_spline.hpp): built after
  /// the result is final, its time in stats.spline_seconds (and in stats.seconds). A curve
  /// whose spline cannot be proven within `spline`'s limits has none and a reason
  /// (IntersectionCurve::splineError); the result's status does not depend on it. The time
  /// limit and the cancellation token also apply (their fields in `spline` are set from them).
  /// Off by default: on the public cases with curves at 1e-6 it adds 0–175 % to the time of
  /// intersect (0b55d7a; up to +183 % on the faster tracer after it), +28 % at 1e-10 (segments
  /// grow as tol^-¼, vertices as tol^-½; bench/README.md).
  bool splines = false;
  trace::SplineOptions spline = {};
};

/// The tolerance floor, relative to the patches' size: below kMinRelativeTolerance × D (D the
/// diagonal of the box holding both control nets) a distance is a few ulps of the coordinates,
/// so no enclosure, root box or chord test in double precision can certify it.
inline constexpr double kMinRelativeTolerance = 1e-13;
/// kMinRelativeTolerance × D for the two patches (model units).
double minimumTolerance(const BezierPatch& a, const BezierPatch& b);

/// Throws std::invalid_argument for a non-positive or non-finite tolerance, or one below
/// minimumTolerance(a, b) (the message gives the floor).
/// Debugging aids (environment): ZT_DEBUG_CERT=1 prints every refined leaf and why to stderr;
/// ZT_DEBUG_DUMP=DIR writes each incomplete pair as a case file DIR/pairN.json.
IntersectionResult intersect(const BezierPatch& a, const BezierPatch& b, const IntersectOptions& options = {});

}  // namespace zonotrace
