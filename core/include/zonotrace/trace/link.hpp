#pragma once
// Linking: one seed point → one whole branch (both marching directions joined), and the
// conversion of 4D vertex lists to the result's curves (3D point = midpoint of S_A and S_B,
// parameters clamped to [0,1]).
#include <string>
#include <vector>

#include "zonotrace/result/intersection_result.hpp"
#include "zonotrace/trace/march.hpp"

namespace zonotrace::trace {

struct TracedCurve {
  std::vector<Param4> q;
  bool closed = false;
  bool tangential = false;
  std::vector<std::string> ends;  ///< two labels for open curves
  bool complete = true;           ///< false if a march stalled or was cancelled
  std::string problem;            ///< why not complete
  /// The vertices' 3D points (S_A + S_B)/2 at the clamped parameters, evaluated once per change of q.
  const std::vector<Vec3>& points3(const BezierPatch& A, const BezierPatch& B) const;

 private:
  // The points of q, valid while `pointsOf_ == q` (any change of q, wherever made, is seen).
  mutable std::vector<Param4> pointsOf_;
  mutable std::vector<Vec3> points_;
};

/// Marches from seed in +dir; unless that closes the loop, also in −dir; joins the halves.
TracedCurve traceBranch(const MarchContext& ctx, const Param4& seed, const Vec3& dir, MarchMode mode);

IntersectionCurve toResultCurve(const BezierPatch& A, const BezierPatch& B, const TracedCurve& c);

/// Distance test: does q lie on an already traced curve (3D within `tol3d` of one of its chords,
/// and in parameters within `paramSlack` of that chord)?
bool liesOnCurves(const BezierPatch& A, const BezierPatch& B, const std::vector<TracedCurve>& curves, const Param4& q,
                  double tol3d, double paramSlack);

}  // namespace zonotrace::trace
