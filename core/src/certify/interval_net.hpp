#pragma once
// Interval enclosures of a patch's homogeneous coordinates and their first partial derivatives
// over a parameter box — the inclusion functions behind the Krawczyk test (face_roots.cpp).
//
// A patch S = X / w with X = Σ w_ij P_ij B_i^p(u) B_j^q(v), w = Σ w_ij B_i^p(u) B_j^q(v)
// (w ≡ 1 for polynomial patches). The homogeneous net H_ij = (w_ij P_ij, w_ij) is stored as
// intervals (the products w·P rounded outward), so every value below encloses the exact
// polynomial of the *input* patch, for any real (u, v) in the given intervals, also outside
// [0,1] (the Bernstein polynomials are polynomials).
//   H(U,V)   ⊆ Σ_ij H_ij · B_i^p(U) · B_j^q(V)
//   H_u(U,V) ⊆ p Σ_ij (H_{i+1,j} − H_ij) · B_i^{p−1}(U) · B_j^q(V)     (hodograph)
//   H_v(U,V) ⊆ q Σ_ij (H_{i,j+1} − H_ij) · B_i^p(U) · B_j^{q−1}(V)
//   H_uu, H_uv, H_vv likewise from the second differences (evaluate2; the tangential band
//   certificate, tangential_band.hpp, needs them)
// with B_i^n(U) ⊆ C(n,i) · U^i · (1 − U)^{n−i}, every operation in outward-rounded interval
// arithmetic (arith/interval.hpp). Inclusion isotonicity of interval arithmetic is the whole
// proof; the enclosures are exact up to rounding for point intervals and overestimate the
// range by O(width) otherwise. Binomials C(n,i) ≤ C(24,12) < 2^53 are exact doubles.
#include <array>
#include <vector>

#include "zonotrace/arith/interval.hpp"
#include "zonotrace/patch/bezier_patch.hpp"

namespace zonotrace::certify {

/// Homogeneous value (x, y, z, w) and its partials.
struct HomogeneousJet {
  std::array<Interval, 4> h, hu, hv;
};

/// The same with the second partials.
struct HomogeneousJet2 {
  std::array<Interval, 4> h, hu, hv, huu, huv, hvv;
};

class IntervalNet {
 public:
  explicit IntervalNet(const BezierPatch& patch);
  /// The patch translated by −origin: H_ij = (w_ij (P_ij − origin), w_ij), the differences
  /// rounded outward. Differences X_A w_B − X_B w_A of two patches translated alike are the
  /// same polynomials as untranslated; their enclosures near the origin are much tighter where
  /// the patches lie far from (0,0,0) (the terms |X|·w'' no longer cancel in interval arithmetic).
  IntervalNet(const BezierPatch& patch, const Vec3& origin);
  /// Encloses H, H_u, H_v over U × V.
  HomogeneousJet evaluate(const Interval& u, const Interval& v) const;
  /// Encloses H alone over U × V (the same sums as evaluate's h, without the derivatives).
  std::array<Interval, 4> value(const Interval& u, const Interval& v) const;
  /// Encloses H and its first and second partials over U × V (any real U, V).
  HomogeneousJet2 evaluate2(const Interval& u, const Interval& v) const;
  /// The same sums for U, V ⊆ [0,1] (else evaluate2) in the upward-rounding range arithmetic of
  /// evaluate (every Bernstein value ≥ 0): several times faster; the curve splines' point jets.
  HomogeneousJet2 evaluate2InUnit(const Interval& u, const Interval& v) const;
  /// The same over the box [u0,u1] × [v0,v1] (u0 < u1, v0 < v1, any reals), tight: the net is
  /// cut to the box by interval de Casteljau steps (at u1, then at u0/u1 of the left part; the
  /// same in v) and each quantity is the hull of its sub-net's (differenced) coefficients
  /// (convex hull property), divided by the box widths per derivative order. The width of each
  /// enclosure is the quantity's true variation over the box plus rounding, not Σ|coefficient|
  /// times the box width as for the Bernstein sums of evaluate2.
  HomogeneousJet2 enclose2(double u0, double u1, double v0, double v1) const;
  /// Encloses the weight w over U × V (for the positivity check of rational patches).
  Interval weight(const Interval& u, const Interval& v) const;

 private:
  HomogeneousJet evaluateImpl(const Interval& u, const Interval& v, bool withDerivatives) const;
  int p_, q_;
  std::vector<std::array<Interval, 4>> h_, du_, dv_;  // nets of H, ΔuH (p × (q+1)), ΔvH ((p+1) × q)
  // Second differences: ΔuuH ((p−1) × (q+1)), ΔuvH (p × q), ΔvvH ((p+1) × (q−1)), scaled by
  // p(p−1), pq, q(q−1); empty where the degree is 1.
  std::vector<std::array<Interval, 4>> duu_, duv_, dvv_;
};

/// The homogeneous jet over U × V as the intersection of two enclosures: the cut net's hulls
/// (enclose2: tight on large boxes; its rounding, amplified by 1/width² in the second
/// differences, dominates on small ones) and the Bernstein sums over the intervals (evaluate2:
/// overestimating by about Σ|coefficient|·degree·width, tight on small boxes). The Bernstein
/// sums alone where U or V is a point.
HomogeneousJet2 jetOver(const IntervalNet& net, const Interval& u, const Interval& v);

}  // namespace zonotrace::certify
