#pragma once
// Distances between our curves and OpenCASCADE's section edges, for the real-model tests.
#include <algorithm>
#include <map>
#include <numeric>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <BRepBuilderAPI_MakeVertex.hxx>
#include <BRepExtrema_DistShapeShape.hxx>
#include <BRepClass_FaceClassifier.hxx>
#include <BRep_Tool.hxx>
#include <GeomAPI_ProjectPointOnSurf.hxx>
#include <Geom_Surface.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Face.hxx>
#include <GeomAPI_ProjectPointOnCurve.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedDataMapOfShapeListOfShape.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS_Vertex.hxx>
#include <Geom_Curve.hxx>
#include <gp_Pnt.hxx>
#include <gp_Trsf.hxx>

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

/// OCCT's distance from point p to shape s (faces, edges or a compound of them); 1e300 on failure.
inline double distToShape(const Point3& p, const TopoDS_Shape& s) {
  const TopoDS_Vertex v = BRepBuilderAPI_MakeVertex(gp_Pnt(p[0], p[1], p[2]));
  BRepExtrema_DistShapeShape d(v, s);
  return d.IsDone() ? d.Value() : 1e300;
}

/// OCCT's distance from p to the trimmed face f, robust to periodic faces: the point is projected
/// onto the face's surface (GeomAPI_ProjectPointOnSurf) and the foot classified by
/// BRepClass_FaceClassifier in every periodic representative (u ± period, v ± period), since a
/// face's pcurves may lie in any of them (a torus face trimmed across its v seam has pcurves in
/// v in [-1.9, 2.0]); inside: the distance to the surface; otherwise BRepExtrema_DistShapeShape
/// (which projects into one representative only, and so can call such a face's inner points
/// 1.6 mm away from it).
inline double distToFace(const Point3& p, const TopoDS_Face& f) {
  const gp_Pnt P(p[0], p[1], p[2]);
  const Handle(Geom_Surface) s = BRep_Tool::Surface(f);
  GeomAPI_ProjectPointOnSurf proj(P, s);
  if (proj.NbPoints() > 0) {
    double u = 0, v = 0;
    proj.LowerDistanceParameters(u, v);
    const double pu = s->IsUPeriodic() ? s->UPeriod() : 0, pv = s->IsVPeriodic() ? s->VPeriod() : 0;
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j) {
        if ((i != 0 && pu == 0) || (j != 0 && pv == 0)) continue;
        BRepClass_FaceClassifier c(f, gp_Pnt2d(u + i * pu, v + j * pv), 1e-9);
        if (c.State() == TopAbs_IN || c.State() == TopAbs_ON) return proj.LowerDistance();
      }
  }
  return distToShape(p, f);
}

/// The point of the intersection of the surfaces of fa and fb nearest p (p near both): Newton on
/// the two signed distances, x <- x - [n_a n_b] G^-1 [d_a d_b] with G the Gram matrix of the unit
/// normals at the feet (GeomAPI_ProjectPointOnSurf), which converges also where the surfaces
/// meet at a small angle (alternating projections creep there at cos^2 of the angle per round).
/// A Section edge's point can be within 10 tol of both surfaces and yet 10 tol / sin(angle) from
/// their intersection; its foot is what our curves must pass near.
inline Point3 footOnIntersection(const Point3& p, const TopoDS_Face& fa, const TopoDS_Face& fb) {
  const Handle(Geom_Surface) sa = BRep_Tool::Surface(fa), sb = BRep_Tool::Surface(fb);
  gp_Pnt x(p[0], p[1], p[2]);
  const double scale = std::max({1.0, std::abs(p[0]), std::abs(p[1]), std::abs(p[2])});
  const auto signedDistance = [](const Handle(Geom_Surface)& s, const gp_Pnt& q, gp_Vec& n) {
    GeomAPI_ProjectPointOnSurf pr(q, s);
    if (pr.NbPoints() == 0) return false;
    double u = 0, v = 0;
    pr.LowerDistanceParameters(u, v);
    gp_Pnt f;
    gp_Vec du, dv;
    s->D1(u, v, f, du, dv);
    n = du.Crossed(dv);
    if (n.Magnitude() == 0) return false;
    n.Normalize();
    return true;
  };
  for (int it = 0; it < 50; ++it) {
    gp_Vec na, nb;
    if (!signedDistance(sa, x, na) || !signedDistance(sb, x, nb)) break;
    GeomAPI_ProjectPointOnSurf pa(x, sa), pb(x, sb);
    const double da = gp_Vec(pa.NearestPoint(), x).Dot(na), db = gp_Vec(pb.NearestPoint(), x).Dot(nb);
    const double c = na.Dot(nb), det = 1 - c * c;
    if (det < 1e-12) break;  // (nearly) tangent: no transversal foot
    const double alpha = (da - c * db) / det, beta = (db - c * da) / det;
    x.Translate(-alpha * na - beta * nb);
    if (std::abs(alpha) + std::abs(beta) < 1e-13 * scale) break;
  }
  return {x.X(), x.Y(), x.Z()};
}

/// The largest BRep_Tool::Tolerance of the face's edges: how far the file says its trims (the
/// pcurves against the 3D edges) may be off. A fillet OCCT approximates can have edges 0.2 mm off.
inline double maxEdgeTolerance(const TopoDS_Face& f) {
  double t = 0;
  for (TopExp_Explorer ex(f, TopAbs_EDGE); ex.More(); ex.Next()) t = std::max(t, BRep_Tool::Tolerance(TopoDS::Edge(ex.Current())));
  return t;
}

/// The smallest distToFace over the faces of s.
inline double distToFaces(const Point3& p, const TopoDS_Shape& s) {
  double best = 1e300;
  for (TopExp_Explorer ex(s, TopAbs_FACE); ex.More(); ex.Next()) best = std::min(best, distToFace(p, TopoDS::Face(ex.Current())));
  return best;
}

/// T as `zonotrace batch --transform-b` takes it: twelve numbers, 3x4 row-major, %.17g.
inline std::string matrixText(const gp_Trsf& T) {
  std::string M;
  for (int r = 1; r <= 3; ++r)
    for (int c = 1; c <= 4; ++c) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.17g", T.Value(r, c));
      if (!M.empty()) M += ',';
      M += buf;
    }
  return M;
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

/// Connected components of a compound of edges by shared vertices (as BRepAlgoAPI_Section shares
/// them): (component count, how many are closed: every vertex on exactly two edge ends).
inline std::pair<std::size_t, std::size_t> components(const TopoDS_Shape& s) {
  TopTools_IndexedDataMapOfShapeListOfShape vToE;
  TopExp::MapShapesAndAncestors(s, TopAbs_VERTEX, TopAbs_EDGE, vToE);
  TopTools_IndexedMapOfShape edges;
  TopExp::MapShapes(s, TopAbs_EDGE, edges);
  std::vector<int> parent(static_cast<std::size_t>(edges.Extent()) + 1);
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  std::vector<char> open(parent.size(), 0);
  std::vector<std::pair<int, int>> vertexDegree;  // (first edge, degree)
  for (int v = 1; v <= vToE.Extent(); ++v) {
    const TopTools_ListOfShape& es = vToE(v);
    int first = -1, degree = 0;
    for (const auto& e : es) {
      const int i = edges.FindIndex(e);
      ++degree;
      if (first < 0) first = i;
      else parent[static_cast<std::size_t>(find(i))] = find(first);
    }
    // a closed edge lists its vertex twice
    vertexDegree.push_back({first, degree});
  }
  for (const auto& [e, d] : vertexDegree)
    if (d != 2) open[static_cast<std::size_t>(e)] = 1;
  std::map<int, bool> comp;  // root -> closed
  for (int i = 1; i <= edges.Extent(); ++i) comp.emplace(find(i), true);
  for (const auto& [e, d] : vertexDegree)
    if (d != 2) comp[find(e)] = false;
  std::size_t closed = 0;
  for (const auto& [root, c] : comp) closed += c ? 1 : 0;
  return {comp.size(), closed};
}

}  // namespace zt_test
