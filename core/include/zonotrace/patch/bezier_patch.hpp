#pragma once
// BezierPatch — a tensor-product Bézier patch, polynomial or rational, over [0,1]².
//
// Contract
// - Degrees p, q in 1..kMaxDegree in each direction; (p+1)(q+1) control points,
//   row-major with the u index outer: point i*(q+1)+j is P_ij (i along u, j along v),
//   as in the case format (tests/cases/FORMAT.md).
// - Weights: empty = polynomial; otherwise one finite weight > 0 per point (rational:
//   S = Σ w_ij P_ij B_i B_j / Σ w_ij B_i B_j). Positive weights keep the surface inside
//   the convex hull of its control points, which every enclosure relies on.
// - Construction validates; invalid input throws PatchError naming the field.
// - Evaluation sums the Bernstein basis (built by its convex recurrence, stable for u,v in
//   [0,1]) against homogeneous coefficients (w·P, w) precomputed at construction, rows first
//   (Σ_j B_j(v) H_ij, then Σ_i B_i(u) ·), in one allocation-free pass per call; errors are a few
//   ulps of the control-point magnitude.
// - subPatch(box) returns the patch restricted to (a superset, by at most one rounding of the
//   lower ends, of) a parameter box, reparametrised to [0,1]², by de Casteljau subdivision; coefficient errors are bounded by
//   subdivisionErrorBound() (absolute, in model units, per coordinate), which the
//   enclosures add to stay sound.
#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace zonotrace {

using Vec3 = std::array<double, 3>;

/// The largest degree accepted in either parameter direction (requests are checked against it).
inline constexpr int kMaxDegree = 24;

/// Thrown for malformed patch input; what() names the offending field, e.g. "a.weights[3]: weight must be > 0".
class PatchError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A closed parameter box [u0,u1]×[v0,v1] (inside [0,1]² for patches).
struct ParamBox {
  double u0 = 0, u1 = 1, v0 = 0, v1 = 1;
  double widthU() const { return u1 - u0; }
  double widthV() const { return v1 - v0; }
  bool contains(double u, double v) const { return u >= u0 && u <= u1 && v >= v0 && v <= v1; }
  static ParamBox unit() { return {}; }
  bool operator==(const ParamBox&) const = default;  ///< exact (the boxes are dyadic sub-rectangles)
};

/// Value and first derivatives at one parameter point.
struct SurfacePoint {
  Vec3 position{};
  Vec3 du{};   ///< ∂S/∂u
  Vec3 dv{};   ///< ∂S/∂v
};

/// Value with first and second derivatives.
struct SurfaceJet {
  Vec3 position{}, du{}, dv{}, duu{}, duv{}, dvv{};
};

class BezierPatch {
 public:
  BezierPatch() = default;
  /// Validates and builds. `field` prefixes error messages (e.g. "a").
  BezierPatch(int degreeU, int degreeV, std::vector<Vec3> points, std::vector<double> weights = {},
              const std::string& field = "patch");

  int degreeU() const { return p_; }
  int degreeV() const { return q_; }
  bool isRational() const { return !w_.empty(); }
  /// Control point P_ij (i along u in 0..p, j along v in 0..q).
  const Vec3& point(int i, int j) const { return pts_[static_cast<std::size_t>(i * (q_ + 1) + j)]; }
  /// Weight w_ij (1 for polynomial patches).
  double weight(int i, int j) const { return w_.empty() ? 1.0 : w_[static_cast<std::size_t>(i * (q_ + 1) + j)]; }
  const std::vector<Vec3>& points() const { return pts_; }
  const std::vector<double>& weights() const { return w_; }

  /// S(u,v), u,v in [0,1].
  Vec3 evaluate(double u, double v) const;
  /// S, S_u, S_v together (rational quotient rule applied).
  SurfacePoint evaluateWithDerivatives(double u, double v) const;
  /// S and its first and second partial derivatives.
  SurfaceJet evaluateJet(double u, double v) const;
  /// Unit normal S_u × S_v / |S_u × S_v|; a zero vector where the patch is degenerate.
  Vec3 normal(double u, double v) const;

  /// Splits at u = t (t in (0,1)) into the halves over [0,t] and [t,1] of u.
  std::pair<BezierPatch, BezierPatch> splitU(double t) const;
  std::pair<BezierPatch, BezierPatch> splitV(double t) const;
  /// The patch restricted to `box`, reparametrised to [0,1]²: sub(u',v') = S(u0'+u'(u1-u0'), ...),
  /// where the lower ends u0' ≤ u0, v0' ≤ v0 are the box's rounded down by at most an ulp of the
  /// local split parameter: the piece always covers the whole box (neighbours leave no gap).
  BezierPatch subPatch(const ParamBox& box) const;

  /// Bound on the absolute error of each control-point coordinate of this patch relative
  /// to the exact restriction of the original input patch (0 for an input patch; grows by
  /// subdivision). For rational patches it bounds the error of the projected points P_ij.
  double subdivisionErrorBound() const { return err_; }
  /// The same bound for the homogeneous coefficients w·P_ij (absolute) and for the weights
  /// (absolute; 0 for polynomial patches), which subdivision propagates.
  double homogeneousErrorBound() const { return errH_; }
  double weightErrorBound() const { return errW_; }
  /// Largest |coordinate| over the control points (projected points for rational patches).
  double maxAbsCoordinate() const;

 private:
  std::pair<BezierPatch, BezierPatch> split(double t, bool alongU) const;
  int p_ = 0, q_ = 0;
  std::vector<Vec3> pts_;
  std::vector<double> w_;
  std::vector<std::array<double, 4>> hom_;  // (w·P, w) per control point, for evaluation
  void buildHomogeneous();
  double err_ = 0.0;   // projected control points (what enclosures use)
  double errH_ = 0.0;  // homogeneous coefficients w·P (absolute), propagated split to split
  double errW_ = 0.0;  // weights (absolute)
  friend class BezierPatchAccess;
};

}  // namespace zonotrace
