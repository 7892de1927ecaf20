#pragma once
// Where the intersection can be inside a box pair that a tangential curve passes: a second-order
// enclosure, so that the band around the curve is certified thin without leaves of the
// tolerance's size (first-order enclosures of the two pieces cannot separate points where the
// surfaces are only δ²-apart, δ the distance from the curve).
//
// Setting. F̃(q) = X_A(u,v)·w_B(s,t) − X_B(s,t)·w_A(u,v) (homogeneous, zero exactly where
// S_A = S_B: weights > 0), q = (x, y), x = (u,v), y = (s,t). A base point q* near the tangential
// curve (any point: only the tightness depends on how close it is), Q the hull of the pair's 4D
// box and q*, Δ = q − q*. Per component, Taylor with Lagrange remainder on the segment q*→q ⊂ Q:
//     F̃(q) = F̃(q*) + J̃*Δ + ½ Δᵀ H̃ Δ,   H̃ ∈ [H] (interval Hessians over Q, interval_net.hpp).
// Frame: n ≈ the common normal at q*, E = (e1, e2) ⟂ n (any floating-point n, E with [E n]
// invertible). Split Δy = D·Δx + z with D = −(EᵀJ̃y)⁻¹ EᵀJ̃x (floating point: any D is exact here,
// since z is defined by the split). For a solution q of F̃ = 0:
//   (1) tangential rows: G z = −(EᵀF̃* + R₁Δx + ½ EᵀΔᵀHΔ), G = EᵀJ̃y, R₁ = EᵀJ̃x + G D ≈ 0,
//       so z is second order small (z ∈ the interval solution, ∩ Δy − DΔx);
//   (2) normal row, with K = [I; D], N = [0; I], Δ = KΔx + Nz:
//       Δxᵀ M Δx = −2(n·F̃* + r·Δx + c·z) − 2ΔxᵀC z − zᵀN̄z,
//       M = KᵀH_nK (the relative second fundamental form), C = KᵀH_nN, N̄ = NᵀH_nN, H_n = Σ n_c H_c,
//       r = J̃xᵀn + DᵀJ̃yᵀn and c = J̃yᵀn (both ≈ 0 at a tangency). |right side| ≤ ρ.
// In the eigenframe P = (p1, p2) of mid(M) (Δx = a p1 + b p2; p1 across the curve, |λ| large;
// p2 along it, λ ≈ 0) with α, β, γ the entries of PᵀMP:
//       |α| a² ≤ ρ + 2|β||a||b| + |γ| b²   ⇒   |a| ≤ A(|b|) = (β̄|b| + √(β̄²b² + α̲(γ̄b² + ρ)))/α̲.
// Where M is definite (α̲ and γ̲ of one sign, γ̲ > β̄²/α̲: an isolated touching point, the surfaces
// curving apart in every direction), the same form bounds b too: |b| ≤ √(ρ / (γ̲ − β̄²/α̲)), and
// the band is a disc around x* whose radius falls as ℓ^1.5.
// So every intersection point of the pair has A's parameters in the thin region
// {x* + a p1 + b p2 : b ∈ [b], |a| ≤ A(|b|)}, and its 3D point lies in the pieces returned by
// `piece` (mean-value form of S_A over a box holding that region). Every step is interval
// arithmetic with outward rounding over the input patches' exact polynomials; the only
// floating-point quantities (n, E, D, P, the pieces' centres) are exact by construction
// (they define the split) or carry their rounding in the pieces' radii.
//
// Size: A(|b|) ≈ √(γ̄/α)·|b| + √(ρ/α) with γ̄ and ρ growing as the pair's size ℓ (and ℓ³): the band's
// half-width falls as ℓ^1.5, so the pairs that prove a band of width tol are ~tol^(2/3) long,
// not tol. Where α's enclosure contains 0 (a higher-order tangency, or the pair too large for
// its curvature to dominate) no band is returned.
//
// Parts (refine): the band's part with b ∈ [b0, b1] lies in a 4D box of its own (x within the
// part's parallelogram, y = y* + D·Δx + z there), and a band proven over that box around a base
// point on the curve there holds for every intersection point of the part. It follows the
// curve's local direction (a curve bending in the parameter plane leaves the straight frame by
// b²·curvature) and its Δ ranges are the part's: the same γ̄ times a shorter b. Hessians over any
// box inside the parent's hull Q are also enclosed by the parent's: the two are intersected.
//
// Enclosures of the jets over a box are the intersection of two: the net cut to the box (tight
// while the box is not small: its rounding, ~ε·|coefficients|·n², is divided by width² in the
// second differences) and the Bernstein sums over the intervals (overestimating by about
// Σ|coefficients|·n·width: tight on small boxes).
#include <limits>
#include <memory>
#include <string>

#include "zonotrace/patch/bezier_patch.hpp"
#include "zonotrace/search/box_pair_search.hpp"

namespace zonotrace::certify {

/// { centre + s·g1 + t·g2 + e : |s|, |t| ≤ 1, |e_c| ≤ radius_c } in 3D.
struct BandPiece {
  Vec3 centre{}, g1{}, g2{}, radius{};
};

struct BandState;  // the proven bounds piece() needs (tangential_band.cpp)

struct TangentialBand {
  bool valid = false;  ///< false: no band could be proven (`why` says why)
  bool empty = false;  ///< valid and the pair holds no intersection point at all
  std::string why;
  double bLo = 0, bHi = 0;   ///< range of b (along the curve) over the pair's A box
  double halfWidth3D = 0;    ///< upper bound of the band's 3D half-width across the curve
  double alpha = 0, beta = 0, gamma = 0, rho = 0;  ///< the bounds above (α̲, β̄, γ̄, ρ), for diagnostics
  /// Where α's enclosure holds 0: its radius over |its midpoint| (≥ 1; falls with the pair's
  /// size where the curvature across is nonzero, stays where the tangency is of higher order).
  double alphaSpread = std::numeric_limits<double>::infinity();
  std::shared_ptr<const BandState> state;          ///< for piece(); the geometry never changes
};

class TangentialBandCertifier {
 public:
  TangentialBandCertifier(const BezierPatch& a, const BezierPatch& b);
  ~TangentialBandCertifier();
  TangentialBandCertifier(const TangentialBandCertifier&) = delete;
  TangentialBandCertifier& operator=(const TangentialBandCertifier&) = delete;

  /// Proves the band for `pair` around `base` (A's and B's parameters). Either patch may carry
  /// the band's parameters x; the one given first is tried first and the other only when its
  /// band is not under `goodEnough` (3D half-width): the thinner is returned.
  TangentialBand prepare(const BoxPair& pair, const std::array<double, 4>& base, double goodEnough) const;
  /// The 3D points of the band's part with b ∈ [b0, b1] ⊆ [bLo, bHi] lie in the returned piece.
  BandPiece piece(const TangentialBand& band, double b0, double b1) const;
  /// A band over the band's part with b ∈ [b0, b1] alone (every intersection point of that part
  /// lies in it), proven around `base` (A's and B's parameters; any finite point, ideally on the
  /// curve there) with the same patch as x. Thinner than the part where the curve bends.
  TangentialBand refine(const TangentialBand& band, double b0, double b1, const std::array<double, 4>& base) const;
  /// The band's centre line at the middle of [b0, b1] (A's and B's parameters): where to start
  /// looking for refine()'s base point.
  std::array<double, 4> pieceStart(const TangentialBand& band, double b0, double b1) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace zonotrace::certify
