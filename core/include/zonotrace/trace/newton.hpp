#pragma once
// Newton-type solvers onto the intersection set F(q) = S_A(u,v) − S_B(s,t) = 0, q = (u,v,s,t).
//
// All of them are one projected, damped Gauss–Newton iteration on a residual R(q) ∈ R^m
// (m ≤ 8) over the free coordinates of q:
//   step d = argmin |J d + R|² + mu|d|²   (minimum-norm when m < #free: the 3×4 seed system),
//   coordinates sitting on a bound whose step points outward are frozen (active set),
//   q ← clamp(q + λ d) with λ halved until |R| decreases (monotone, so it cannot cycle).
// The iteration runs until |R| ≤ target, the step is below 1e-15, or |R| stagnates; the caller
// judges the result by the returned residuals (it never trusts "converged" alone).
//
// Systems (rows of R):
//   Intersection        F (3)                         — seeds: lands on the nearest curve point
//   OnPlane             F (3), N·(M(q) − P0) (1)      — marching corrector; M = (S_A+S_B)/2
//   Tangency            F (3), nA·S_Bs, nA·S_Bt (2)   — singular points / tangential curves:
//                       zero exactly where the surfaces meet with parallel normals
//   Tangency + plane    the 5 rows above and the plane row (tangential-curve corrector)
// A coordinate can be fixed (clip onto a domain edge: solve with u = 0, ...).
// Cost per iteration: both patches with first derivatives once (the Jacobian) and value-only
// line-search trials for the F and plane rows; the tangency rows' Jacobian is analytic, from
// both patches' second derivatives (no finite differences).
#include <array>

#include "zonotrace/trace/pair_eval.hpp"

namespace zonotrace::trace {

enum class SystemKind { Intersection, OnPlane, Tangency, TangencyOnPlane };

struct NewtonProblem {
  SystemKind kind = SystemKind::Intersection;
  Vec3 planePoint{}, planeNormal{};       ///< for the *OnPlane kinds (normal: unit)
  std::array<bool, 4> fixed{false, false, false, false};
  std::array<double, 4> lo{0, 0, 0, 0}, hi{1, 1, 1, 1};  ///< box the iterate is projected onto
  int maxIterations = 40;
  double target = 0;  ///< stop when |R| ≤ target (0: run to stagnation)
};

struct NewtonResult {
  Param4 q{};
  double residualF = 0;  ///< |S_A − S_B| at q
  double residualR = 0;  ///< |R| at q (all rows of the system)
  int iterations = 0;
  Vec3 pointA{}, pointB{};  ///< S_A(u,v) and S_B(s,t) at q (the evaluation the residuals came from)
};

NewtonResult solveNewton(const BezierPatch& A, const BezierPatch& B, const Param4& q0, const NewtonProblem& problem);

/// Seed refinement: Intersection system from q0, clamped to [0,1]⁴, run to stagnation.
NewtonResult refineSeed(const BezierPatch& A, const BezierPatch& B, const Param4& q0);
/// Marching corrector: F = 0 and the plane through `p0` perpendicular to `n`; the iterate may
/// leave [0,1]⁴ by `overshoot` so that the caller sees where the curve exits.
NewtonResult solveOnPlane(const BezierPatch& A, const BezierPatch& B, const Param4& q0, const Vec3& p0, const Vec3& n,
                          double overshoot, double target);
/// Clip: F = 0 with coordinate `index` fixed at `value`, others clamped to [0,1].
NewtonResult solveFixed(const BezierPatch& A, const BezierPatch& B, Param4 q0, int index, double value, double target,
                        SystemKind kind = SystemKind::Intersection);
/// The tangency residual nA·S_Bs, nA·S_Bt (unit nA) at q, as a norm.
double tangencyResidual(const BezierPatch& A, const BezierPatch& B, const Param4& q);

}  // namespace zonotrace::trace
