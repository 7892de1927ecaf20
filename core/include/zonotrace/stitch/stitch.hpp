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
// surfaces, as the engine guarantees):
//   1. Copies: a piece whose every vertex lies within `tolerance` of another piece's polyline
//      (3D), and which is not longer, is that curve found again (a curve along a knot line is
//      returned by both neighbouring patch pairs, a curve seeded twice) and is dropped; so is an
//      isolated point within `tolerance` of a curve or of an earlier isolated point.
//   2. Junctions: the open ends are grouped by 3D distance (single linkage within
//      2·tolerance). An end is *joinable* if it lies on its patch's edge at an interior knot line
//      of the face (not on the face's own boundary), or on the face's boundary at a seam (the
//      opposite edge maps to the same 3D points: a group of exactly two such ends on opposite
//      edges). A group of exactly two joinable ends joins them (the first piece's vertex is kept
//      once); a group with three or more ends, or with an end labelled `branch`, is a branch
//      point: each of its ends is labelled `branch` and none is joined.
//   3. Chains of joined pieces become one curve, oriented so that the vertex order is monotone
//      along it (each piece is reversed as needed); a chain whose two ends join each other is a
//      closed curve (its first vertex not repeated).
//   4. Unjoined ends keep their labels (in the patch's terms: "a:u=1", ...); `knotEnds` counts
//      the joinable ends left without a partner (a stitching failure the caller reports).
// Assumption: the two pieces of one curve that meet at a knot line end within 2·tolerance of
// each other. Each end is the engine's solution on its patch's edge (residual below
// 1e-2·tolerance), so it holds unless the curve crosses the knot line at a grazing angle θ with
// 1e-2·tolerance / sin θ above about a tolerance; then the ends stay unjoined and are counted in
// `knotEnds` (reported, never silently wrong).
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
