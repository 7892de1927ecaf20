#pragma once
// Curves as certified splines: each traced curve of a result also as a C¹ piecewise cubic
// Hermite spline (CurveSpline, result/intersection_result.hpp), in 3D, in A's (u,v) plane and in
// B's (s,t) plane over one common parameter τ.
//
// Guarantee (units: model units in 3D, raw parameters in the planes). A curve's spline, when it
// is written, satisfies for EVERY τ in [τ_0, τ_n] (not only at samples):
//   a(τ) ∈ [0,1]², b(τ) ∈ [0,1]²,
//   |C(τ) − S_A(a(τ))| ≤ bound and |C(τ) − S_B(b(τ))| ≤ bound, bound ≤ tolerance,
// for the exact cubics defined by the stored doubles (a consumer's own evaluation adds its
// rounding, a few ulps of the coordinates). So every point of the 3D spline lies within the
// tolerance of both surfaces, and the parameter splines map onto it within the tolerance: the
// same statement as for the polyline's vertices, now over the whole curve. A curve whose spline
// cannot be proven within the limits below gets none and says why (IntersectionCurve::
// splineError); an unproven spline is never written. The polyline (points, uvA, stB) is
// unchanged: the spline is an addition to it.
//
// Construction (curve_spline.cpp):
//  * τ = cumulative chord length along the polyline (for a closed curve including the closing
//    chord; its last knot is vertex 0 again). Knots are a subset of the vertices (the ends
//    always); a knot inserted between two vertices is projected onto the curve (solveOnPlane on
//    the plane through the chord's midpoint perpendicular to it) and gets τ = τ_k + |chord|/2.
//  * Derivatives at a knot. Transversal (sigma = |nA × nB| ≥ kSplineMinSine and the curve not
//    tangential): C' = the unit tangent nA × nB oriented along the polyline, a' and b' the least
//    squares parameter velocities of C' on each surface (trace::pairVelocity). Otherwise (a
//    tangential curve, a branch end, a pole, a degenerate normal): C', a', b' all from the
//    parabola through the knot and its two neighbouring polyline points (one-sided at an end:
//    the parabola through the end and the next two; the chord for a two-vertex curve).
//    Either rule gives C' and (a', b') from the same data, so S_A∘a and C move at one speed.
//    A parameter on a domain edge (0 or 1) gets its derivative component zeroed where it would
//    point out of [0,1] on a side of the knot that has a segment (a curve along an edge; an end
//    entering or leaving keeps it). Knot parameters off [0,1] by rounding are clamped. A point on
//    a collapsed edge (a pole, an apex; within kEdgeSnap) takes the free parameter of the
//    nearest polyline point off it, as the march does for its ends: the parameter spline then
//    leaves the pole the way the curve does instead of sweeping along the edge. Polyline points
//    closer than tolerance/1000 along the curve are one point for the knots.
//  * Knot selection: from each knot the segment is extended greedily over as many vertices as
//    a sampled estimate allows (|C − S(a)| at a few points ≤ tolerance/2: a choice of work only),
//    then certified; a segment that fails is halved (toward its first knot) until it is one
//    chord; a one-chord segment that fails gets an interior knot (recursively, at most
//    maxInsertionDepth levels). Cubic error ∝ h⁴ against the chord's ∝ h²: far fewer segments
//    than the polyline has vertices.
//  * Certificate per segment and per surface, in outward-rounded interval arithmetic (Interval,
//    certify::IntervalNet): with x ∈ [0,1] the segment's local parameter and the homogeneous
//    residual G(x) = (C(x) − o)·w(a(x)) − X̃(a(x)) (X̃ = w·(S − o), o = the segment's first knot:
//    the net translated by −o, interval_net.hpp), g = C − S∘a = G / w. On a sub-interval
//    T = x_c ± r, with Δa(δ) = a(x_c + δ) − a(x_c) (a cubic in δ, exactly), the homogeneous
//    jets at a(x_c) to second order (point Bernstein sums) and bounds M of the net's third
//    partials (its third differences, restricted by de Casteljau to a grid cell or the whole
//    patch: convex hull property), Taylor with Lagrange remainder along a(x_c) → a(x) gives
//      H(a(x)) = H + ∇H·Δa + ½∇²H[Δa,Δa] + R,  |R| ≤ ⅙ Σ (3 choose i) M_i |Δu|^(3−i) |Δv|^i,
//    so G(δ) = (C − o)·Q_w − Q_X is a polynomial of degree 9 in δ whose coefficients enclose
//    the true Taylor coefficients of g·w (the curvature terms of C and S∘a cancel inside each
//    coefficient), and |g| ≤ [max_± |G_0 ± r G_1| + Σ_{k≥2} |G_k| r^k + remainders] / min w.
//    The box holding a(T) (the cubic restricted to T by blossoming, hull of its Bernstein
//    coefficients) must lie in [0,1]² (so a(T) does, and the segment of the expansion with it).
//    A sub-interval whose bound exceeds the tolerance is bisected, up to maxSubintervals per
//    segment and surface. Every quantity is an interval enclosure of the exact value; no
//    constant is added or assumed.
//
// Assumptions: the spline is the cubic of the stored doubles (exact), and the patches are the
// input patches (the nets hold their exact coefficients, weights positive). Nothing is assumed
// of the tracer: a wrong vertex or tangent only makes the certificate fail.
#include <chrono>
#include <cstddef>
#include <string>

#include "zonotrace/patch/bezier_patch.hpp"
#include "zonotrace/result/intersection_result.hpp"
#include "zonotrace/search/box_pair_search.hpp"

namespace zonotrace::trace {

/// sin(angle between the surfaces) below which a knot's derivatives come from its neighbours.
inline constexpr double kSplineMinSine = 1e-4;

struct SplineOptions {
  /// Sub-intervals one segment's certificate may use per surface (bisections of [0,1]).
  int maxSubintervals = 256;
  /// Levels of interior knots between two neighbouring vertices (≤ 2^depth pieces per chord).
  int maxInsertionDepth = 6;
  /// Checked between segments: on expiry or cancellation the remaining curves get no spline
  /// (splineError "not built: time limit" / "not built: cancelled").
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
  const CancellationToken* cancel = nullptr;
};

/// What one segment's certificate found.
struct SegmentCertificate {
  bool proven = false;
  double boundA = 0, boundB = 0;  ///< proven max |C − S_A(a)|, |C − S_B(b)| (when proven)
  int subintervals = 0;           ///< used, both surfaces together
  int subintervalsA = 0, subintervalsB = 0;  ///< used per surface (the limit applies to each)
  std::string why;                ///< when not proven
};

/// Certifies segment i (knots i, i+1) of `spline` against both patches at `tolerance`.
SegmentCertificate certifySegment(const BezierPatch& A, const BezierPatch& B, const CurveSpline& spline,
                                  std::size_t i, double tolerance, const SplineOptions& options = {});

/// Builds and certifies curve.spline (cleared first); on failure the spline stays empty and
/// curve.splineError says why. Returns the number of sub-intervals certified (work).
std::size_t buildCurveSpline(const BezierPatch& A, const BezierPatch& B, IntersectionCurve& curve, double tolerance,
                             const SplineOptions& options = {});

/// buildCurveSpline for every curve of the result; sets stats.splineSegments and adds the time
/// to stats.seconds and stats.splineSeconds. The result's status is not changed: the polyline's
/// guarantee does not depend on the splines.
void buildSplines(const BezierPatch& A, const BezierPatch& B, IntersectionResult& result,
                  const SplineOptions& options = {});

}  // namespace zonotrace::trace
