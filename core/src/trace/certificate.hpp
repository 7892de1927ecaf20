#pragma once
// The two tests that explain a kept leaf pair (intersect.cpp uses them; the proof is in
// intersect.hpp "What complete means").
//
// Crossing count (Regular pairs): the points where the traced polylines cross the boundary of
// the pair's 4D box, to be matched one to one with the certified boundary roots
// (certify/boundary_roots.hpp).
//
// Spatial cover (any pair): every true intersection point of the pair lies in X = box(A piece)
// ∩ box(B piece) (both sound 3D enclosures); if every point of X is within `tol` of one output
// chord (or point), the pair is covered. The distance to a segment is convex, so its maximum
// over the box X is attained at one of X's 8 corners: testing the corners is exact.
#include <array>
#include <cstddef>
#include <vector>

#include "zonotrace/certify/boundary_roots.hpp"
#include "zonotrace/enclose/enclosure.hpp"
#include "zonotrace/trace/link.hpp"

namespace zonotrace::trace {

/// A point where a traced polyline crosses the boundary of a pair's box.
struct Crossing {
  Param4 q{};
  std::size_t curve = 0;
  /// Parameter extent of the chord the crossing lies on: the true curve between the chord's two
  /// vertices (both on the curve) is not straight in parameters, so the true crossing lies within
  /// a fraction of this of q.
  Param4 chordExtent{};
};

struct CrossingSet {
  std::vector<Crossing> crossings;
  bool interiorEnd = false;  ///< a polyline ends strictly inside the box (not on its boundary)
};

/// Crossings of the (closed) box lo..hi by the curves' chords, and polyline ends on its boundary.
CrossingSet tracedCrossings(const std::vector<TracedCurve>& curves, const Param4& lo, const Param4& hi);

/// Faces of the box (certify::FaceIndex order) in which a traced curve runs: two consecutive
/// vertices inside the closed box with that coordinate at the face's bound.
std::array<bool, 8> facesCarryingCurves(const std::vector<TracedCurve>& curves, const Param4& lo, const Param4& hi);

/// Maximum one-to-one matching of roots and crossings, a root and a crossing being close when
/// they are within `radius` + ¼ of the crossing's chord extent (per coordinate). Returns true if
/// every crossing is matched; `unmatchedRoots` receives the indices of the roots left over.
bool matchCrossings(const std::vector<certify::BoundaryRoot>& roots, const std::vector<Crossing>& crossings,
                    const Param4& radius, std::vector<std::size_t>& unmatchedRoots);

/// True if the segment p→q meets the closed 4D box lo..hi; [t0,t1] ⊆ [0,1] is the part inside.
bool clipSegment(const Param4& p, const Param4& q, const Param4& lo, const Param4& hi, double& t0, double& t1);

/// The output in 3D, for the spatial cover: polylines (as written to the result) and points.
class SpatialCover {
 public:
  void setPolylines(std::vector<std::vector<Vec3>> polylines, std::vector<bool> closed);
  void addPoint(const Vec3& p) { points_.push_back(p); }
  /// True if every point of the box is within tol of one chord or point.
  bool covers(const AxisBox& box, double tol) const;
  /// Distance from p to the nearest chord or point.
  double distance(const Vec3& p) const;

 private:
  std::vector<std::vector<Vec3>> lines_;
  std::vector<bool> closed_;
  std::vector<AxisBox> lineBoxes_;
  std::vector<Vec3> points_;
};

}  // namespace zonotrace::trace
