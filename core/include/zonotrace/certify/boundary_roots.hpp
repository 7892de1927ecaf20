#pragma once
// Certified crossings of the intersection with the boundary of a box pair.
//
// A box pair L = [u0,u1]×[v0,v1] (patch A) × [s0,s1]×[t0,t1] (patch B) is a box in R⁴; its
// boundary is 8 faces, each fixing one coordinate at a bound: on face u = u0 the crossings are
// the solutions (v,s,t) of the 3×3 system
//     G(v,s,t) = X_A(u0,v) · w_B(s,t) − X_B(s,t) · w_A(u0,v) = 0      (X homogeneous, w weight)
// whose zeros are exactly those of S_A(u0,v) = S_B(s,t) (weights are > 0 on the domains).
//
// Guarantee (when `certified`): every point of {S_A = S_B} on ∂L — except on the faces listed in
// `skipFaces` — lies in the `tight` box of exactly one returned root, and each root's `unique`
// box holds no other solution of its face system. Method: interval Krawczyk operator
// K(Y) = m − C·G(m) + (I − C·G'(Y))·(Y − m), C ≈ G'(m)⁻¹, on bisected sub-boxes Y of each face
// (Krawczyk 1969, Moore's theorem): K(Y) ∩ Y = ∅ ⇒ no root in Y; K(Y) ⊂ int Y ⇒ exactly one
// root in Y, and it lies in K(Y). A box where neither holds is bisected; a box straddling a root
// that lies on a bisection plane is inflated by a quarter of its width, so that root becomes
// interior. G and G' are enclosed by interval arithmetic with outward rounding (interval_net).
//
// Edge convention: faces are closed. A root whose tight box meets an edge of its face is marked
// `onEdge`; roots of different faces whose tight boxes meet are the same crossing and are merged
// (a crossing within rounding of an edge is counted once). Two roots of one face whose tight
// boxes meet without one lying in the other's uniqueness box make the result uncertified.
//
// Not certified (`certified` false, `why` says which): a face sub-box that is neither excluded
// nor isolated down to 1e-12 of the face width — a crossing tangent to the face, a curve lying
// inside the face, a singular face system — or the work budget ran out. The caller refines the
// pair (new faces) or reports it.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "zonotrace/patch/bezier_patch.hpp"
#include "zonotrace/search/box_pair_search.hpp"

namespace zonotrace::certify {

/// Face index: 2·coordinate + side, coordinate 0..3 = u, v, s, t, side 0 = lower bound, 1 = upper.
using FaceIndex = int;

struct BoundaryRoot {
  std::array<double, 4> lo{}, hi{};  ///< tight box in (u,v,s,t); the face's coordinate is exact
  FaceIndex face = 0;
  bool onEdge = false;
  std::array<double, 4> mid() const {
    return {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2]), 0.5 * (lo[3] + hi[3])};
  }
};

struct BoundaryRootResult {
  bool certified = false;
  std::vector<BoundaryRoot> roots;  ///< merged across faces
  std::string why;                  ///< when not certified
  /// When not certified because a face sub-box stayed undecided: its centre (u,v,s,t), a good
  /// seed (often a curve lying in the face, e.g. along an iso-line at a split parameter).
  std::array<double, 4> undecided{};
  bool hasUndecided = false;
  std::uint64_t work = 0;           ///< Krawczyk evaluations spent
};

struct BoundaryRootOptions {
  std::uint64_t workBudget = 20000;  ///< Krawczyk evaluations for the whole pair
  std::array<bool, 8> skipFaces{};   ///< faces not searched (a traced curve lies in them)
};

class BoundaryRootFinder {
 public:
  BoundaryRootFinder(const BezierPatch& a, const BezierPatch& b);
  ~BoundaryRootFinder();
  BoundaryRootFinder(const BoundaryRootFinder&) = delete;
  BoundaryRootFinder& operator=(const BoundaryRootFinder&) = delete;
  BoundaryRootResult find(const BoxPair& pair, const BoundaryRootOptions& options) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace zonotrace::certify
