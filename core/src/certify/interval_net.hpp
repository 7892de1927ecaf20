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

class IntervalNet {
 public:
  explicit IntervalNet(const BezierPatch& patch);
  /// Encloses H, H_u, H_v over U × V.
  HomogeneousJet evaluate(const Interval& u, const Interval& v) const;
  /// Encloses the weight w over U × V (for the positivity check of rational patches).
  Interval weight(const Interval& u, const Interval& v) const;

 private:
  int p_, q_;
  std::vector<std::array<Interval, 4>> h_, du_, dv_;  // nets of H, ΔuH (p × (q+1)), ΔvH ((p+1) × q)
};

}  // namespace zonotrace::certify
