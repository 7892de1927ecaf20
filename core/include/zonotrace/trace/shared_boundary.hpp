#pragma once
// Shared boundary curves: a stretch of one of A's four boundary curves that is also a stretch of
// one of B's — what two neighbouring faces of a B-rep, or two patches of one face split at a knot
// line, have in common. It is an intersection curve lying on the boundary of both parameter
// domains; where the faces join smoothly (G1, a blend) it is tangential, and neither marching nor
// refinement resolves it (the surfaces stay within tolerance of each other in every box pair
// along it). Detected directly, it is traced once and marks its leaves as explained.
//
// Contract
// - For boundary curves Ca(x) of A and Cb(y) of B (x, y in [0,1]), the common stretch is the
//   hull of the end points of either curve that lie within tol/10 of the other (closest point by
//   a 65-sample scan and Gauss–Newton). It is accepted when it is longer than 10 tol and 33
//   evenly spaced points of Ca on it project onto Cb within tol/10, with y monotone.
// - The polyline: Ca split until the curve at the ¼, ½, ¾ parameters of every chord lies within
//   tol/4 of the chord (as march.hpp's chords), each vertex paired with its projection on Cb;
//   every vertex is within tol/10 of both surfaces. tangential = sin(angle between the normals)
//   < 1e-3 at every verification sample.
// - Ends are labelled by the boundary that ends the stretch ("a:u=0" …, march.hpp's labels).
// - Not certified: like a marched curve, the stretch is verified at samples, not enclosed.
#include <vector>

#include "zonotrace/trace/link.hpp"

namespace zonotrace::trace {

std::vector<TracedCurve> sharedBoundaryCurves(const BezierPatch& A, const BezierPatch& B, double tol);

}  // namespace zonotrace::trace
