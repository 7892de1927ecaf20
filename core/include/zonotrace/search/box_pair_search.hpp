#pragma once
// Certified box-pair search (branch and bound over pairs of parameter boxes).
//
// Guarantee: every point (u,v,s,t) with S_A(u,v) = S_B(s,t) exactly lies in the union of the
// returned leaves, unless status says the budget ran out — then the undecided pairs are
// returned as Unresolved leaves, never dropped. A pair is discarded only when the chosen
// bounder proves the two sub-patches' enclosures disjoint, with rounding accounted for.
//
// Deterministic: the same input and options give the same leaves in the same order.
// No recursion (explicit work list), memory bounded by the work budget.
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "zonotrace/enclose/bounder.hpp"
#include "zonotrace/patch/bezier_patch.hpp"

namespace zonotrace {

/// A pair (box of A, box of B) in the two parameter planes.
struct BoxPair {
  ParamBox a;
  ParamBox b;
};

enum class LeafKind {
  /// Normal cones of the two pieces separated (enclose/normal_cone.hpp): the surfaces are
  /// transversal everywhere in the pair and no closed loop lies inside, so every curve piece
  /// in the pair is an arc crossing the pair's boundary (there may be more than one arc).
  Regular,
  Singular,    ///< reached the minimum size without being proven regular
  /// A 5x5 sample grid (corners included) of one piece lies within `tolerance` of the other
  /// patch, normals parallel, and both pieces are not tiny (shortest boundary chord >=
  /// min(30 sqrt(tolerance·D), 0.05 D), D the diameter of both patches), so a tangential band
  /// cannot pass for an overlap. Pairs are kept (never discarded) either way.
  Overlap,
  Unresolved,  ///< the work budget ran out before this pair was decided
};
const char* toString(LeafKind kind);

struct Leaf {
  BoxPair pair;
  LeafKind kind = LeafKind::Singular;
};

/// Cooperative cancellation: the search (and tracing) poll it and stop early, marking the result incomplete.
struct CancellationToken {
  std::atomic<bool> cancelled{false};
  void cancel() { cancelled.store(true, std::memory_order_relaxed); }
  bool isCancelled() const { return cancelled.load(std::memory_order_relaxed); }
};

/// See SearchOptions::narrowThinPieces.
inline constexpr double kThinRatio = 16;

struct SearchOptions {
  BounderKind bounder = BounderKind::Zonotope;
  /// Every surviving pair is split until both of its boxes are at most this wide in each
  /// parameter (the comparison rule of `zonotrace prune`).
  double leafSize = 1.0 / 64.0;
  /// If > 0, a piece whose control-net box diameter (3D, model units) is at most this is not
  /// split either: leaves are then small in space, not in parameters (a piece along a collapsed
  /// edge is not split along the edge, where it has no extent).
  double leafDiameter = 0;
  /// If true, a pair proven Regular becomes a leaf as soon as it is (used by `intersect`).
  bool stopAtRegular = false;
  /// If true (used by `intersect`), a piece less than 1/kThinRatio as thick as its partner
  /// (enclose/enclosure.hpp, normalThickness: its enclosure's extent along its normal beyond the
  /// tangent parallelogram, the part splitting shrinks quadratically) is not split: against a
  /// plane, or any much flatter partner, a pair then holds one flat piece, narrowed to the part
  /// of it whose sub-pieces' enclosures are not proven disjoint from the other piece, instead of
  /// every small piece of it that the curved one overlaps. Leaves may then be small on one side
  /// only. False: both pieces reach `leafSize` (the comparison rule of `zonotrace prune`).
  bool narrowThinPieces = false;
  /// Absolute 3D distance used for overlap detection.
  double tolerance = 1e-6;
  /// Maximum number of box pairs tested (enclosure + disjointness test) before giving up.
  std::uint64_t workBudget = 4'000'000;
  const CancellationToken* cancel = nullptr;
  /// Test pairs of pieces at most 1/4 wide for coincidence (Overlap leaves).
  bool detectOverlap = true;
  /// Diameter D of both whole patches for the overlap size threshold; 0: that of the root pair
  /// searched (set it when searching a sub-pair, as refinement does).
  double overlapScale = 0;
};

struct SearchStats {
  std::uint64_t boxPairsTested = 0;
  std::uint64_t boxPairsPruned = 0;
  std::uint64_t leaves = 0;
  double seconds = 0.0;
};

struct SearchResult {
  std::vector<Leaf> leaves;
  SearchStats stats;
  bool complete = true;  ///< false when the budget or the cancellation stopped the search
};

/// Searches the pair (root.a of A, root.b of B); by default the whole domains.
SearchResult findCandidatePairs(const BezierPatch& a, const BezierPatch& b, const SearchOptions& options,
                                const BoxPair& root = {});

}  // namespace zonotrace
