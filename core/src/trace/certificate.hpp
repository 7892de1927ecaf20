#pragma once
// The two tests that explain a kept leaf pair (intersect.cpp uses them; the proof is in
// intersect.hpp "What complete means").
//
// Crossing count (Regular pairs): the points where the traced polylines cross the boundary of
// the pair's 4D box, to be matched one to one with the certified boundary roots
// (certify/boundary_roots.hpp).
//
// Spatial cover (any pair): every true intersection point of the pair lies in P = Z_A ∩ Z_B,
// Z the sound enclosures of the two pieces (zonotope ∩ control-point box, enclose/). For a chord
// a→b take the frame e1 = (b−a)/|b−a|, e2, e3 and the oriented box
//     O = { x : −h(−e_i) ≤ e_i·x ≤ h(e_i) },  h(e) ≥ h_P(e)  (support functions),
// h(e) = min over splits e = d + (e − d) of h_ZA(d) + h_ZB(e − d) (d = e, d = 0, and splits along
// the pieces' thin directions; see intersectionSupport), which contains P: for x in P,
// e·x = d·x + (e − d)·x ≤ h_ZA(d) + h_ZB(e − d). If every point of O is within `tol` of the
// chord, every intersection point of the pair is: the distance to a segment is convex, so its
// maximum over O is attained at one of O's 8 corners, which are tested. Where the two pieces lie
// on either side of the curve (a transversal crossing, or two faces meeting along a shared
// boundary) O is a thin tube around the chord, so leaves need only be small enough for the
// enclosures' excess, not for the tolerance. Supports and corners carry rounding margins.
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

/// Segments [first, last) of a polyline (segment k joins q[k] and q[(k+1) % n]) and the
/// parameter box holding their vertices, kChunkSegments at a time: a box disjoint from a leaf's
/// rules out all its segments at once.
struct SegmentChunk {
  std::size_t first = 0, last = 0;
  Param4 lo{}, hi{};
};
inline constexpr std::size_t kChunkSegments = 16;
std::vector<SegmentChunk> segmentChunks(const TracedCurve& curve);
/// segmentChunks of every curve, in order: the index the two queries below scan.
using CurveChunks = std::vector<std::vector<SegmentChunk>>;

/// Crossings of the (closed) box lo..hi by the curves' chords, and polyline ends on its boundary.
/// `chunks` must be segmentChunks of `curves` as they are now.
CrossingSet tracedCrossings(const std::vector<TracedCurve>& curves, const CurveChunks& chunks, const Param4& lo,
                            const Param4& hi);

/// Faces of the box (certify::FaceIndex order) in which a traced curve runs: two consecutive
/// vertices inside the closed box with that coordinate at the face's bound.
/// `carriers` (if given) receives the indices of those curves.
std::array<bool, 8> facesCarryingCurves(const std::vector<TracedCurve>& curves, const CurveChunks& chunks,
                                        const Param4& lo, const Param4& hi, std::vector<std::size_t>* carriers = nullptr);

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
  /// True if every point of Z_A ∩ Z_B is within tol of one chord or point (see above).
  bool covers(const Enclosure& a, const Enclosure& b, double tol) const;
  /// The smallest half-width across the chord of the oriented box O (see above), over the chords
  /// of the given curves passing near the pieces; +inf if none. Where it is not much smaller than
  /// the pieces, refinement cannot make O thin (the surfaces touch along the curve).
  double tubeHalfWidth(const Enclosure& a, const Enclosure& b, const std::vector<bool>& onlyCurves, double tol) const;
  /// True if every point of the piece { c + s·g1 + t·g2 + e : |s|,|t| ≤ 1, |e_k| ≤ radius_k }
  /// is within tol of one chord or point: the distance to one segment is convex, so its maximum
  /// over the parallelogram is at one of its 4 corners, and e adds at most |radius|.
  bool coversPiece(const Vec3& c, const Vec3& g1, const Vec3& g2, const Vec3& radius, double tol) const;
  /// Distance from p to the nearest chord or point.
  double distance(const Vec3& p) const;

 private:
  std::vector<std::vector<Vec3>> lines_;
  std::vector<bool> closed_;
  std::vector<AxisBox> lineBoxes_;
  /// Per line, the box of each run of kChunkSegments consecutive segments (their end points):
  /// the queries skip a run whose box is farther than their margin.
  static constexpr std::size_t kChunkSegments = 16;
  std::vector<std::vector<AxisBox>> chunkBoxes_;
  std::vector<Vec3> points_;
  /// Calls f(a, b) for the segments a→b (a one-point line: a = b) of every run whose box comes
  /// within `margin` of `box`, until f returns true; returns whether one did.
  template <class F>
  bool anySegmentNear(const AxisBox& box, double margin, F&& f) const;
};

}  // namespace zonotrace::trace
