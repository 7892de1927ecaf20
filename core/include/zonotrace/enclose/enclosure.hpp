#pragma once
// Enclosures of a sub-patch (three bounders) and the disjointness test.
//
// All three bounders enclose the *exact* sub-patch: the restriction of the original input
// patch to the piece's parameter box, although the piece's control net (computed by de
// Casteljau subdivision) carries rounding errors bounded by BezierPatch::subdivisionErrorBound().
//
// ia — the axis-aligned box of the piece's (projected) control points. Sound by the convex
//   hull property (Bernstein basis >= 0 and sums to 1; for rational pieces all weights are > 0,
//   so S = Σ (w_ij B_ij / Σ w B) P_ij is again a convex combination of the projected points).
//   The box is widened by subdivisionErrorBound() (the exact control points lie within it of
//   the stored ones) and rounded outward.
//
// aa-box — affine-arithmetic evaluation of the rational patch over the box (op by op, de
//   Casteljau in ε_u, ε_v with u = (1+ε_u)/2, v = (1+ε_v)/2 on the piece), per-coordinate
//   ranges only (Figueiredo 1996). Implemented in aa_box.cpp.
//
// zonotope — Z = c + Σ_k g_k ε_k + diag(radius) η, all ε_k, η_c in [-1,1] (a 3D zonotope
//   with `count` free generators plus 3 axis generators), intersected with the ia box.
//   Construction (convex-hull argument, valid for rational pieces too):
//   Let Q_ij (i=0..p, j=0..q) be the exact projected control points of the piece and
//   a_i = 2i/p − 1, b_j = 2j/q − 1 the Greville abscissae mapped to [-1,1]. Take basis
//   functions f_k(a,b) = φ_k(a) ψ_l(b) (discrete orthogonal polynomials of degree <= 2 on
//   the grid, at most kMaxZonotopeGenerators of them) and least-squares coefficients d_k
//   (any values would do; least squares only makes the residual small). Write, exactly,
//       Q_ij = c0 + Σ_k d_k F_k(i,j) + r_ij,
//   where F_k(i,j) is the *double* value of f_k at node (i,j) as computed (the same
//   expression every time), and r_ij is whatever remains. With lo_k = min_ij F_k,
//   hi_k = max_ij F_k, m_k = (lo_k+hi_k)/2 and h_k >= max(hi_k − m_k, m_k − lo_k), each
//   F_k(i,j) = m_k + h_k ε_k for some ε_k in [-1,1]. Hence
//       Q_ij = (c0 + Σ d_k m_k) + Σ (d_k h_k) ε_k + r_ij  ∈  Z
//   as soon as radius_c >= |r_ij,c| for all i,j (plus the floating-point terms below).
//   Z is convex, so conv{Q_ij} ⊂ Z, and the piece lies in conv{Q_ij} (convex hull property),
//   hence the piece ⊂ Z.  ∎
//   Rounding: r_ij is computed in floating point; with S_c = max_ij |Q_ij,c| + |c0_c| +
//   Σ_k |d_k,c| max|F_k| every evaluation of the fit (T <= 8 terms, one subtraction) and the
//   rounded c = fl(c0 + Σ d_k m_k), g_k = fl(d_k h_k) are off by at most γ_{2T+4} S_c <=
//   (4T+16) u S_c (u = 2^-53; standard recursive-summation bound, first order, the factor 2
//   covering second-order terms). radius_c = (max|r̃_ij,c| + subdivisionErrorBound() +
//   (4T+16) u S_c)·(1+8u) + tiny, which covers the exact residual of the exact control points.
//
// Disjointness (zonotopesDisjoint): Z_A ∩ Z_B = ∅ iff c_A − c_B ∉ Z([G_A, −G_B, axes]). For
//   a direction n, if |n·(c_A − c_B)| > Σ_k |n·g_k| + Σ_c |n_c| (rA_c + rB_c) then the two are
//   separated by a plane with normal n. The candidate directions are the coordinate axes and
//   the cross products of all pairs of generators of the difference zonotope — these contain
//   all of its facet normals, so the test is exact (up to the rounding margin) for full-
//   dimensional difference zonotopes (always, as the axis radii are > 0). Rounding: every
//   computed dot product n·x differs from the exact one by <= γ_3 Σ_c |n_c||x_c|; the test
//   adds the margin (2K+16) u Σ_c |n_c| M_c, M_c = |cA_c| + |cB_c| + Σ_k |g_k,c| + rA_c + rB_c
//   (K generators), which bounds the accumulated error of both sides. Only the *computed*
//   direction n is used, so its own rounding is irrelevant.
#include <array>
#include <cstdint>

#include "zonotrace/enclose/bounder.hpp"
#include "zonotrace/patch/bezier_patch.hpp"

namespace zonotrace {

/// Axis-aligned box [lo, hi] in 3D (closed).
struct AxisBox {
  Vec3 lo{}, hi{};
  double diameter() const;  ///< Euclidean length of the diagonal
};

/// Free generators per zonotope (the fit terms u, v, uv, uu, vv, uuv, uvv, uuvv).
inline constexpr int kMaxZonotopeGenerators = 8;

/// Z = center + Σ_{k<count} gen[k] ε_k + Σ_c radius[c] e_c η_c, ε, η in [-1,1].
struct Zonotope3 {
  Vec3 center{};
  std::array<Vec3, kMaxZonotopeGenerators> gen{};
  int count = 0;
  Vec3 radius{};  ///< the axis-aligned part (residual box), >= 0
  /// Bounding box (outward rounded).
  AxisBox box() const;
};

/// What the search keeps per piece: the box is always valid (for aa-box and ia it is the whole
/// enclosure; for zonotope it is the ia box ∩ the zonotope's bounding box); `zono` is used
/// only when kind == Zonotope.
struct Enclosure {
  BounderKind kind = BounderKind::IA;
  AxisBox box;
  Zonotope3 zono;
};

/// Options of the zonotope construction (exposed for benchmarks/experiments).
struct ZonotopeFitOptions {
  int maxOrder = 2;            ///< highest degree per parameter of the fit terms (1 or 2)
  bool bilinearOnlyAtOrder1 = true;  ///< with maxOrder 1: include the uv term
  int maxTotalDegree = 4;      ///< drop terms φ_k ψ_l with k + l above this (2 → u,v,uv,uu,vv)
  /// Generators whose 1-norm is below foldRatio × (largest generator's 1-norm) are folded into
  /// the axis radius (sound: g ε ⊂ box of |g|); fewer generators make the test cheaper.
  double foldRatio = 0.0;
};

/// The ia box of a piece (projected control points, widened by the subdivision error bound,
/// outward rounded).
AxisBox controlPointBox(const BezierPatch& piece);
/// The zonotope of a piece (see the header comment for the proof).
Zonotope3 fitZonotope(const BezierPatch& piece, const ZonotopeFitOptions& options = {});
/// Affine-arithmetic evaluation over the whole piece ([0,1]² of its own parameters); ranges.
AxisBox aaBox(const BezierPatch& piece);

/// Encloses a piece (a sub-patch net carried by the search, or any patch) with the bounder.
Enclosure enclose(const BezierPatch& piece, BounderKind kind, const ZonotopeFitOptions& options = {});

/// The enclosure's extent along the piece's normal n (the cross product of the u and v
/// generators) beyond its tangent parallelogram: Σ_{k>=2} |n·g_k| + Σ_c |n_c| r_c, n a unit
/// vector. Splitting a piece shrinks this part quadratically, the parallelogram only linearly.
/// Without a zonotope (or a degenerate parallelogram): `fallback` (callers pass the diameter).
/// A heuristic for choosing splits; no bound depends on it.
double normalThickness(const Enclosure& e, double fallback);

/// True if the closed boxes are disjoint (boxes are outward rounded, so exact comparison is sound).
bool boxesDisjoint(const AxisBox& a, const AxisBox& b);
/// True only if Z_A ∩ Z_B = ∅ is proven (separating axes with rounding margin, early exit).
bool zonotopesDisjoint(const Zonotope3& a, const Zonotope3& b);
/// A box as a zonotope (3 axis generators).
Zonotope3 boxAsZonotope(const AxisBox& box);
/// The bounder's disjointness test: boxes for ia / aa-box; for zonotope boxes first, then
/// zonotope vs zonotope, then box vs zonotope both ways (so it prunes whatever ia prunes).
bool provablyDisjoint(const Enclosure& a, const Enclosure& b);

}  // namespace zonotrace
