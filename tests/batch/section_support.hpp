#pragma once
// Distances between our curves and OpenCASCADE's section edges, for the real-model tests.
#include <algorithm>
#include <cmath>
#include <vector>

#include <BRepBuilderAPI_MakeVertex.hxx>
#include <BRepExtrema_DistShapeShape.hxx>
#include <BRep_Builder.hxx>
#include <GeomAPI_ProjectPointOnCurve.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Vertex.hxx>
#include <Geom_Curve.hxx>
#include <gp_Pnt.hxx>

#include "zonotrace/result/intersection_result.hpp"

namespace zt_test {

using zonotrace::IntersectionCurve;
using zonotrace::Point3;

struct EdgeGeom {
  Handle(Geom_Curve) c;
  double f = 0, l = 0;
  double tol = 0;  ///< BRep_Tool::Tolerance: how far OCCT says the edge curve may be from its faces
};

inline double distToEdges(const std::vector<EdgeGeom>& edges, const Point3& p) {
  double best = INFINITY;
  const gp_Pnt P(p[0], p[1], p[2]);
  for (const auto& e : edges) {
    best = std::min({best, P.Distance(e.c->Value(e.f)), P.Distance(e.c->Value(e.l))});
    GeomAPI_ProjectPointOnCurve proj(P, e.c, e.f, e.l);
    if (proj.NbPoints() > 0) best = std::min(best, proj.LowerDistance());
  }
  return best;
}

/// The faces of `s` as a compound: distances to it are distances to the boundary surface.
/// (BRepExtrema_DistShapeShape against a solid is 0 for a point inside the solid.)
inline TopoDS_Compound facesOf(const TopoDS_Shape& s) {
  TopoDS_Compound c;
  BRep_Builder b;
  b.MakeCompound(c);
  for (TopExp_Explorer ex(s, TopAbs_FACE); ex.More(); ex.Next()) b.Add(c, ex.Current());
  return c;
}

/// OCCT's distance from point p to shape s (faces, edges or a compound of them); 1e300 on failure.
inline double distToShape(const Point3& p, const TopoDS_Shape& s) {
  const TopoDS_Vertex v = BRepBuilderAPI_MakeVertex(gp_Pnt(p[0], p[1], p[2]));
  BRepExtrema_DistShapeShape d(v, s);
  return d.IsDone() ? d.Value() : 1e300;
}

inline double polylineLength(const IntersectionCurve& c) {
  double L = 0;
  for (std::size_t k = 1; k < c.points.size(); ++k)
    L += std::hypot(c.points[k][0] - c.points[k - 1][0], c.points[k][1] - c.points[k - 1][1], c.points[k][2] - c.points[k - 1][2]);
  if (c.closed && c.points.size() > 2) {
    const auto& a = c.points.front();
    const auto& b = c.points.back();
    L += std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  }
  return L;
}

inline double distToPolylines(const std::vector<IntersectionCurve>& cs, const Point3& p) {
  double best = INFINITY;
  for (const auto& c : cs) {
    const std::size_t n = c.points.size();
    for (std::size_t k = 0; k + 1 < n + (c.closed ? 1 : 0); ++k) {
      const auto& a = c.points[k];
      const auto& b = c.points[(k + 1) % n];
      double ab[3], ap[3], t = 0, l2 = 0;
      for (int i = 0; i < 3; ++i) {
        ab[i] = b[static_cast<std::size_t>(i)] - a[static_cast<std::size_t>(i)];
        ap[i] = p[static_cast<std::size_t>(i)] - a[static_cast<std::size_t>(i)];
        t += ab[i] * ap[i];
        l2 += ab[i] * ab[i];
      }
      t = l2 > 0 ? std::clamp(t / l2, 0.0, 1.0) : 0.0;
      best = std::min(best, std::hypot(ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2]));
    }
    if (n == 1) best = std::min(best, std::hypot(p[0] - c.points[0][0], p[1] - c.points[0][1], p[2] - c.points[0][2]));
  }
  return best;
}

}  // namespace zt_test
