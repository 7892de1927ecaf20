#pragma once
// Normal cones of a piece and the Sederberg–Meyers separability test used to classify a
// box pair as Regular.
//
// For S = X/w (X, w polynomial; w ≡ 1 for polynomial pieces), S_u ∝ D_u = w X_u − w_u X and
// S_v ∝ D_v = w X_v − w_v X with positive factor 1/w², so the normal direction is that of
// D_u × D_v. Each of X, w, X_u, w_u, X_v, w_v is a polynomial with a Bézier net (the
// hodograph nets p ΔX in u, q ΔX in v), so by the convex hull property it lies in the ball
// around its net's box centre of radius max distance to a net point. Ball arithmetic
// ((c1+δ1)(c2+δ2) = c1 c2 + δ, |δ| <= |c1| r2 + r1 |c2| + r1 r2) then gives a ball
// B(n0, ρ) ∋ D_u × D_v over the whole piece. If ρ < |n0| every normal of the piece makes
// an angle <= asin(ρ/|n0|) with n0 (the cone). Rounding: every vector, ball radius, centre
// and product is computed in outward-rounded interval arithmetic (the computed centres are off
// from the exact ones by at most their interval's radius, which is added to the ball's radius);
// the net's own error against the exact restriction enters as BezierPatch's homogeneous and
// weight error bounds. The separation test uses an outward-rounded lower bound of the angle
// between the axes and upper bounds of the half-angles (libm's atan2/asin within 2 ulps).
//
// A second, usually tighter cone (normal_cone.cpp, pairwiseCone): D_u and D_v are nonnegative
// combinations of their Bernstein coefficients (the hodograph nets; for rational pieces those of
// w X_u − w_u X, degree (2p−1, 2q)), so D_u × D_v lies in the convex cone of the pairwise
// crosses; its half-angle is bounded in double with a priori error terms (stated there). It is
// exact for planar pieces and as wide as the normal's turning otherwise; normalCone returns the
// narrower of the two valid cones (each contains every normal), the pairwise one only up to
// 2048 crosses.
//
// Two pieces whose cones, taken as lines (±n), are separated — the angle between the axes
// exceeds the sum of the half-angles — are everywhere transversal (no tangency) and can
// contain no closed intersection loop (Sederberg & Meyers 1988: a closed loop on both
// pieces would force parallel normals at some point, by the mean value argument on the loop).
// Hence every intersection curve component in such a pair is an arc that crosses the
// boundary of the pair (a patch boundary or a box edge): that is what Regular guarantees.
#include "zonotrace/patch/bezier_patch.hpp"

namespace zonotrace {

struct NormalCone {
  Vec3 axis{};              ///< n0 (not normalised)
  double sinHalfAngle = 1;  ///< ρ/|n0|; the cone is valid only if < 1
  bool valid = false;
};

/// Which cone normalCone computes: the ball cone (cheap), the pairwise cone (several times the
/// cost; invalid above 2048 crosses), or the narrower of the two.
enum class ConeMethod { Ball, Pairwise, Narrowest };
/// The narrower of two valid cones of the same piece (both contain every normal).
NormalCone narrower(const NormalCone& a, const NormalCone& b);
/// Bounds the normal directions of a piece (over its whole [0,1]² parameter domain).
NormalCone normalCone(const BezierPatch& piece, ConeMethod method = ConeMethod::Narrowest);
/// True only if no normal of cone a is parallel (or antiparallel) to a normal of cone b.
bool conesSeparated(const NormalCone& a, const NormalCone& b);

}  // namespace zonotrace
