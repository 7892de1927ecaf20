#pragma once
// Stitching: one face pair's curves from the answers of its patch pairs.
//
// A face (a B-spline surface split at its knots, a closed surface cut at its seam) is several
// Bézier patches; each patch pair's curves end where the curve leaves that pair's patches. The
// stitch joins those pieces back into the face pair's curves.
//
// Input: pieces, each one curve of one patch pair with its parameters mapped to the faces'
// (u,v) and (s,t), and the boxes that pair's two patches cover in the face parameters.
// Contract (tolerance = the patch pairs' 3D tolerance; every input vertex within it of both
// surfaces, as the engine guarantees; "near" = within 2·tolerance in 3D, the junction distance):
//   1. Short pieces: an open piece no longer than the junction distance (a curve cutting a
//      patch's corner, crossing a patch narrower than that, or touching a patch pair's edge at a
//      point) is a piece like any other, but it is no curve end of its own: it passes through
//      the junction it lies in. At a coarse tolerance several follow each other (a loop ten
//      tolerances across, split at knots a tolerance apart): they are chained, never dropped in
//      a way that leaves a gap wider than the junction distance.
//   2. Copies: a piece whose every vertex lies within `tolerance` of a longer piece's polyline
//      (3D) is that curve found again (a curve along a knot line is returned by both
//      neighbouring patch pairs, a curve seeded twice) and is dropped; a short piece only as a
//      copy of another short piece whose ends are its ends (within tolerance/10), or when a
//      group of short pieces has no curve end to pass between and lies within `tolerance` of
//      another curve (a touching point); an isolated point within `tolerance` of a curve or of
//      an earlier isolated point is dropped.
//   3. Branch points: the ends of the long pieces are grouped by 3D distance alone (single
//      linkage, near; parameters are no guide at a singular point, where the surfaces are
//      tangent); a group in which three or more pieces end (a piece with both ends in the group
//      passes through it), or near an end labelled `branch`, is a branch point: each of its ends
//      is labelled `branch`, none is joined, and the short pieces near it are dropped.
//   4. Junctions: an end is *joinable* if it lies on its patch's edge at an interior knot line
//      of the face, or on the face's boundary at a seam (a pair of ends on opposite edges of the
//      same face). Two ends are junction candidates if both are joinable alike (knot and knot,
//      or the two edges of a seam), near, and of different pieces (or the two ends of one long
//      piece at a seam only: a piece leaving a knot line and coming back to it 3e-6 away, a loop's
//      bulge past the knot, is not a loop); parameters do not decide (near a patch corner a curve passing it
//      diagonally ends a little past the neighbour's box). From each curve end a chain is walked
//      through the short pieces of its junction, nearest candidate first, depth first: a short
//      piece that leads to no other curve end (a touching point at a corner) is given up for the
//      next candidate; where no curve end is reached, the nearest-first walk to a free end.
//   5. Chains of joined pieces become one curve, oriented so that the vertex order is monotone
//      along it (each piece is reversed as needed; at a junction the two pieces' end vertices,
//      both the engine's solutions on the knot line, are within the junction distance, and one
//      of them is kept); a chain whose two ends join each other is a closed curve (its first
//      vertex not repeated).
//   6. A chain of short pieces only, or a closed piece at most 2·tolerance across, whose every
//      vertex lies within 10·tolerance of another curve is that curve's touching point or cut
//      corner and is dropped (components closer than 10·tolerance may be joined; where the
//      surfaces cross at a small angle θ a point within tolerance of both lies up to
//      tolerance / sin θ from the curve). Unjoined ends keep their labels (in the patch's terms:
//      "a:u=1", ...); `knotEnds` counts the knot-line ends of the output curves left without a
//      partner where no face edge is near (a stitching failure the caller reports).
// Assumption: the two pieces of one curve that meet at a knot line end within 2·tolerance of
// each other. Each end is the engine's solution on its patch's edge (residual below
// 1e-2·tolerance), so it holds unless the curve crosses the knot line at a grazing angle θ with
// 1e-2·tolerance / sin θ above about a tolerance; then the ends stay unjoined and are counted in
// `knotEnds` (reported, never silently wrong). A walk through a junction's short pieces takes
// the nearest candidate: the ends of one junction are the same point up to the engine's
// solution accuracy, far below the junction distance, except at a singular point (a branch
// point, decided by rule 3 first).
// Deterministic: the output depends only on the order of the pieces.
#include <cstddef>
#include <utility>
#include <vector>

#include "zonotrace/patch/bezier_patch.hpp"
#include "zonotrace/result/intersection_result.hpp"

namespace zonotrace::stitch {

/// One patch pair's curve in the face parameters.
struct Piece {
  IntersectionCurve curve;
  ParamBox boxA, boxB;     ///< what the pair's patches cover in the face parameters
  std::size_t source = 0;  ///< the caller's index of the patch pair
};

struct StitchOptions {
  double tolerance = 1e-6;
  ParamBox faceA, faceB;  ///< the faces' parameter bounds (edges here are the face boundary)
};

struct StitchedCurve {
  IntersectionCurve curve;
  std::vector<std::size_t> sources;  ///< patch pairs it came from, in order along the curve, once each
};

struct StitchResult {
  std::vector<StitchedCurve> curves;
  std::vector<IsolatedPoint> isolatedPoints;
  std::size_t copiesDropped = 0;  ///< pieces dropped as copies of another
  std::size_t branchPoints = 0;   ///< groups of ends made branch points
  std::size_t knotEnds = 0;       ///< joinable ends left without a partner
  /// Where those ends are: (uvA, stB) in the face parameters (a caller with trims may ignore the
  /// ones outside them: the neighbour patch there was trimmed away).
  std::vector<std::pair<Point2, Point2>> knotEndParams;
};

StitchResult stitch(std::vector<Piece> pieces, std::vector<IsolatedPoint> isolated, const StitchOptions& options);

}  // namespace zonotrace::stitch
