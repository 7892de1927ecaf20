#pragma once
// TrimPolygon — a STEP face's trimming loops as closed polylines in the face's own (u,v), for
// fast point classification. It answers only where the answer cannot depend on how the polygon
// differs from the pcurves; everywhere else it says Undecided and the caller asks OpenCASCADE's
// exact BRepClass_FaceClassifier (which intersects a ray with every pcurve: ~100 µs a point,
// 85 % of a batch job's time before this existed).
//
// Contract
// - Every pcurve of every wire (BRepTools_WireExplorer order, edge orientation respected) is
//   sampled into chords; a chord is split until the pcurve at its ¼, ½ and ¾ parameters lies
//   within `deflection` of it (Geom2d_Line pcurves are one exact chord). Consecutive edges whose
//   ends do not meet in (u,v) (vertex tolerances, the file's edges are often only accurate to
//   ~1e-4) are joined by a bridging chord whose margin is its own length: the true boundary
//   passes through both of its ends, so it lies within that margin of the bridge and vice versa.
//   Each chord k carries a margin m_k (deflection or bridge length) with
//   "pcurves ⊂ ∪ (chord_k ⊕ disc(m_k))" and "chord_k ⊂ pcurves ⊕ disc(m_k)".
// - classify(u, v, tol2d), d_k = distance from (u,v) to chord k:
//     lower = min_k (d_k − m_k) > tol2d → Inside/Outside by the even–odd rule on the polygon
//       (the point is farther than m_k from every chord, so moving the polygon onto the pcurves
//       never sweeps over it and the parity is the pcurves' parity);
//     upper = min_k (d_k + m_k) ≤ tol2d → OnBoundary (within tol2d of a pcurve);
//     otherwise Undecided.
// - Not a proof: the ¼/½/¾ check bounds the chord error of a smooth pcurve well in practice but
//   is a sample, not an enclosure. A face whose loops do not close within 1 % of its parameter
//   extent (or with a missing pcurve) gets an unusable polygon: always Undecided.
// - Immutable after build; classify() is safe to call from several threads.
#include <cstdint>
#include <vector>

#include <TopoDS_Face.hxx>

#include "zonotrace/result/intersection_result.hpp"

namespace zonotrace::model {

class TrimPolygon {
 public:
  enum class Answer { Inside, Outside, OnBoundary, Undecided };

  TrimPolygon() = default;
  /// `deflection` > 0 in (u,v) units.
  static TrimPolygon build(const TopoDS_Face& face, double deflection);

  Answer classify(double u, double v, double tol2d) const;
  bool usable() const { return usable_; }
  std::size_t chordCount() const { return chords_.size(); }
  double largestMargin() const { return maxMargin_; }

 private:
  struct Chord {
    Point2 a, b;
    double margin = 0;
  };
  void index();

  std::vector<Chord> chords_;
  bool usable_ = false;
  double maxMargin_ = 0;
  // Uniform grid over the polygon's bounding box; each cell lists the chords whose bounding box meets it.
  double u0_ = 0, v0_ = 0, cellU_ = 1, cellV_ = 1;
  int nu_ = 1, nv_ = 1;
  std::vector<std::vector<std::uint32_t>> cells_;
};

}  // namespace zonotrace::model
