#pragma once
// Marching along one branch of the intersection from a point on it, in one direction.
//
// Transversal mode (sigma > 0): tangent T = nA × nB / |nA × nB|, oriented once at the start
// and kept (T_new·T_old > 0). Step h from the curvature κ of the intersection curve so that the
// chord sagitta κh²/8 ≤ tol/4, capped so that no parameter moves more than kMaxParamStep in a
// step. κ: the curvature vector k ⊥ T lies in span(nA, nB) and k·nA = II_A(T,T), k·nB = II_B(T,T).
// Predictor P + hT (3D) with the 4D velocity; corrector Newton on F = 0 plus the plane through
// the predicted point ⊥ T. Every chord is verified: its midpoint, projected onto the curve
// (Newton on the plane ⊥ chord through it), must lie within tol/2; else h is halved.
// Ends: (1) the corrector leaves [0,1]⁴ → clip exactly onto that edge (solve with the parameter
// fixed) and label it "a:u=0" …; a curve running ALONG an edge (parameter within 1e-10 of it)
// is clamped and followed, not cut; (2) back within a step of the start → closed loop;
// (3) the tangent orientation flips or sigma < kSigmaStop → a singular point is located
// (tangency Newton), the branch ends exactly there, label "branch".
// Tangential mode: the surfaces are tangent along the curve; direction = null direction of the
// height-difference Hessian (singular.hpp), corrector = tangency system plus the plane.
#include <chrono>
#include <string>
#include <vector>

#include "zonotrace/search/box_pair_search.hpp"
#include "zonotrace/trace/singular.hpp"

namespace zonotrace::trace {

inline constexpr double kSigmaStop = 1e-6;       ///< sin(angle) below which marching stops
inline constexpr double kMaxParamStep = 1.0 / 40;  ///< largest parameter change per step
inline constexpr double kEdgeSnap = 1e-10;       ///< parameters this close to an edge are on it

enum class MarchMode { Transversal, Tangential };
enum class EndKind { Boundary, Branch, Closed, Stalled, Cancelled, OutOfTime };

struct MarchContext {
  const BezierPatch& A;
  const BezierPatch& B;
  double tol;
  const CancellationToken* cancel = nullptr;
  SingularRegistry* singulars = nullptr;
  std::size_t maxVertices = 2'000'000;
  /// The request's deadline, checked every step (a march on a degenerate pair can take many
  /// tiny steps: 34 s on a zero-width patch with a 2 s limit before this was checked).
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
};

struct MarchResult {
  std::vector<Param4> q;  ///< vertices, the start first
  EndKind end = EndKind::Stalled;
  std::string label;      ///< "a:u=0", …, "branch"; empty for Closed
};

/// Marches from `start` (on the curve) with initial direction `dir` (unit, ≈ ±tangent).
MarchResult march(const MarchContext& ctx, const Param4& start, const Vec3& dir, MarchMode mode);

/// Unit curve direction at q in the given mode (zero if undefined there).
Vec3 curveDirection(const MarchContext& ctx, const Param4& q, MarchMode mode);

/// True if the boundary edge of P with parameter `dir` (0: u, 1: v) fixed at `bound` (0 or 1) is
/// one point to within a thousandth of `tol` (a pole, an apex).
bool edgeCollapsed(const BezierPatch& P, int dir, double bound, double tol);

/// An end of the polyline q on a collapsed edge takes the free coordinate of its neighbour: every
/// value names the same 3D point, and the neighbour's keeps the polyline from sweeping along the
/// edge in parameter space (where its crossings of leaf boundaries would not be the curve's).
void keepApproachOnCollapsedEdges(const MarchContext& ctx, std::vector<Param4>& q);

/// "a:u=0" … "b:t=1" for coordinate index 0..3 and bound 0/1.
std::string edgeLabel(int index, double bound);

}  // namespace zonotrace::trace
