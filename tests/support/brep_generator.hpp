#pragma once
// A seeded generator of random mechanical parts, built with OpenCASCADE's own modelling API
// (BRepPrimAPI, BRepAlgoAPI, BRepFilletAPI), in millimetre sizes: a base solid (box, cylinder,
// cone frustum, sphere, torus, extruded polygon, revolved profile) with holes, countersinks,
// slots, pockets and grooves cut into it, bosses fused on, some edges filleted or chamfered.
// Each step that OCCT cannot do (a fillet that fails, a boolean that leaves an invalid shape) is
// skipped, so every seed gives a valid solid. The faces are planes, cylinders, cones, spheres,
// tori, surfaces of extrusion and revolution, and the B-spline blends of the fillets.
//
// Used by the real-models tests: a part against a copy of itself moved by a random rigid motion.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <BRepAlgoAPI_Cut.hxx>
#include <BRepAlgoAPI_Fuse.hxx>
#include <BRepBndLib.hxx>
#include <BRepBuilderAPI_MakePolygon.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepCheck_Analyzer.hxx>
#include <BRepFilletAPI_MakeChamfer.hxx>
#include <BRepFilletAPI_MakeFillet.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeCone.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <BRepPrimAPI_MakePrism.hxx>
#include <BRepPrimAPI_MakeRevol.hxx>
#include <BRepPrimAPI_MakeSphere.hxx>
#include <BRepPrimAPI_MakeTorus.hxx>
#include <Bnd_Box.hxx>
#include <Standard_Failure.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Shape.hxx>
#include <TopoDS_Wire.hxx>
#include <gp_Ax1.hxx>
#include <gp_Ax2.hxx>
#include <gp_Trsf.hxx>

namespace zt_test {

struct GeneratedPart {
  TopoDS_Shape shape;
  double size = 0;            ///< the base solid's largest extent (mm)
  std::vector<std::string> steps;  ///< what was built, in order (for failure messages)
};

class PartGenerator {
 public:
  explicit PartGenerator(unsigned seed) : rng_(seed) {}

  GeneratedPart make() {
    GeneratedPart p;
    const double L = uniform(10, 400);
    p.size = L;
    p.shape = base(L, p.steps);
    const int cuts = static_cast<int>(uniform(1, 5));
    for (int i = 0; i < cuts; ++i) feature(p, L);
    if (uniform(0, 1) < 0.6) blend(p, L, /*fillet=*/true);
    if (uniform(0, 1) < 0.4) blend(p, L, /*fillet=*/false);
    return p;
  }

  /// A random rigid motion about the part's bounding-box centre: rotation by 5-40 degrees about a
  /// random axis, then a shift of 1-8 % of the box diagonal in a random direction (the copies
  /// interpenetrate, so most face pairs near the middle meet).
  gp_Trsf motion(const TopoDS_Shape& s) {
    Bnd_Box box;
    BRepBndLib::Add(s, box);
    double x0, y0, z0, x1, y1, z1;
    box.Get(x0, y0, z0, x1, y1, z1);
    const double diag = std::hypot(x1 - x0, y1 - y0, z1 - z0);
    gp_Trsf R;
    R.SetRotation(gp_Ax1(gp_Pnt(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1)), direction()),
                  uniform(5, 40) * M_PI / 180);
    gp_Trsf T;
    T.SetTranslation(gp_Vec(direction()) * (uniform(0.01, 0.08) * diag));
    return T * R;
  }

 private:
  std::mt19937_64 rng_;

  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  gp_Dir direction() {
    for (;;) {
      const double x = uniform(-1, 1), y = uniform(-1, 1), z = uniform(-1, 1);
      const double n = std::hypot(x, y, z);
      if (n > 0.1 && n <= 1) return gp_Dir(x / n, y / n, z / n);
    }
  }

  TopoDS_Shape base(double L, std::vector<std::string>& steps) {
    const int kind = static_cast<int>(uniform(0, 7));
    const gp_Ax2 ax(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1));
    switch (kind) {
      case 0:
        steps.push_back("box");
        return BRepPrimAPI_MakeBox(gp_Pnt(-L / 2, -L / 3, -L / 4), L, L * uniform(0.3, 0.9), L * uniform(0.2, 0.6)).Shape();
      case 1:
        steps.push_back("cylinder");
        return BRepPrimAPI_MakeCylinder(ax, L * uniform(0.2, 0.5), L).Shape();
      case 2:
        steps.push_back("cone frustum");
        return BRepPrimAPI_MakeCone(ax, L * uniform(0.3, 0.5), L * uniform(0.05, 0.25), L).Shape();
      case 3:
        steps.push_back("sphere");
        return BRepPrimAPI_MakeSphere(gp_Pnt(0, 0, 0), L / 2).Shape();
      case 4:
        steps.push_back("torus");
        return BRepPrimAPI_MakeTorus(ax, L * 0.35, L * uniform(0.08, 0.15)).Shape();
      case 5: {  // a convex polygon extruded
        steps.push_back("extruded polygon");
        BRepBuilderAPI_MakePolygon poly;
        const int n = static_cast<int>(uniform(3, 8));
        const double phase = uniform(0, 2 * M_PI);
        for (int i = 0; i < n; ++i) {
          const double a = phase + 2 * M_PI * (i + uniform(-0.2, 0.2)) / n;
          poly.Add(gp_Pnt(L / 2 * std::cos(a), L / 2 * std::sin(a), 0));
        }
        poly.Close();
        const TopoDS_Face f = BRepBuilderAPI_MakeFace(poly.Wire());
        return BRepPrimAPI_MakePrism(f, gp_Vec(0, 0, L * uniform(0.2, 0.8))).Shape();
      }
      default: {  // a stepped profile revolved about z (a turned part)
        steps.push_back("revolved profile");
        BRepBuilderAPI_MakePolygon poly;
        poly.Add(gp_Pnt(0, 0, 0));
        double z = 0;
        const int n = static_cast<int>(uniform(2, 5));
        for (int i = 0; i < n; ++i) {
          const double r = L * uniform(0.1, 0.45);
          poly.Add(gp_Pnt(r, 0, z));
          z += L / n;
          poly.Add(gp_Pnt(r * uniform(0.8, 1.2), 0, z));
        }
        poly.Add(gp_Pnt(0, 0, z));
        poly.Close();
        const TopoDS_Face f = BRepBuilderAPI_MakeFace(poly.Wire());
        return BRepPrimAPI_MakeRevol(f, gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), uniform(0.3, 1) < 0.7 ? 2 * M_PI : uniform(1, 5)).Shape();
      }
    }
  }

  static bool valid(const TopoDS_Shape& s) {
    if (s.IsNull()) return false;
    TopTools_IndexedMapOfShape faces;
    TopExp::MapShapes(s, TopAbs_FACE, faces);
    return faces.Extent() > 0 && BRepCheck_Analyzer(s).IsValid();
  }

  /// A hole, countersink, slot, spherical pocket, toroidal groove or boss, placed at random
  /// inside the part's bounding box, along a random axis.
  void feature(GeneratedPart& p, double L) {
    Bnd_Box box;
    BRepBndLib::Add(p.shape, box);
    double x0, y0, z0, x1, y1, z1;
    box.Get(x0, y0, z0, x1, y1, z1);
    const gp_Pnt c(uniform(x0, x1), uniform(y0, y1), uniform(z0, z1));
    const bool axisAligned = uniform(0, 1) < 0.6;
    const gp_Dir d = axisAligned ? gp_Dir(0, 0, 1) : direction();
    const gp_Ax2 ax(c.Translated(gp_Vec(d) * (-L)), d);
    const double r = L * uniform(0.02, 0.12);
    const int kind = static_cast<int>(uniform(0, 6));
    TopoDS_Shape tool;
    std::string what;
    bool fuse = false;
    try {
      switch (kind) {
        case 0: tool = BRepPrimAPI_MakeCylinder(ax, r, 3 * L).Shape(); what = "hole"; break;
        case 1: tool = BRepPrimAPI_MakeCone(ax, r * 0.3, r * 1.5, 3 * L).Shape(); what = "conical hole"; break;
        case 2: {
          const gp_Ax2 bx(c.Translated(gp_Vec(-r, -2 * r, -L)), gp_Dir(0, 0, 1));
          tool = BRepPrimAPI_MakeBox(bx, 2 * r, 4 * r + uniform(0, L / 2), 2 * L).Shape();
          what = "slot";
          break;
        }
        case 3: tool = BRepPrimAPI_MakeSphere(c, 1.5 * r).Shape(); what = "spherical pocket"; break;
        case 4: tool = BRepPrimAPI_MakeTorus(gp_Ax2(c, d), 3 * r, r * uniform(0.2, 0.6)).Shape(); what = "groove"; break;
        default:
          tool = BRepPrimAPI_MakeCylinder(gp_Ax2(c, d), r, L * uniform(0.05, 0.3)).Shape();
          what = "boss";
          fuse = true;
          break;
      }
      const TopoDS_Shape next = fuse ? BRepAlgoAPI_Fuse(p.shape, tool).Shape() : BRepAlgoAPI_Cut(p.shape, tool).Shape();
      if (valid(next)) {
        p.shape = next;
        p.steps.push_back(what + (axisAligned ? " (axis-aligned)" : " (oblique)"));
      }
    } catch (const Standard_Failure&) {
    }
  }

  /// Fillets (or chamfers) on a random ~15 % of the edges, radius 0.5-3 % of the part's size.
  void blend(GeneratedPart& p, double L, bool fillet) {
    TopTools_IndexedMapOfShape edges;
    TopExp::MapShapes(p.shape, TopAbs_EDGE, edges);
    std::vector<int> chosen;
    for (int i = 1; i <= edges.Extent(); ++i)
      if (uniform(0, 1) < 0.15) chosen.push_back(i);
    if (chosen.empty()) return;
    const double r = L * uniform(0.005, 0.03);
    try {
      TopoDS_Shape next;
      if (fillet) {
        BRepFilletAPI_MakeFillet f(p.shape);
        for (int i : chosen) f.Add(r, TopoDS::Edge(edges(i)));
        f.Build();
        if (!f.IsDone()) return;
        next = f.Shape();
      } else {
        BRepFilletAPI_MakeChamfer f(p.shape);
        for (int i : chosen) f.Add(r, TopoDS::Edge(edges(i)));
        f.Build();
        if (!f.IsDone()) return;
        next = f.Shape();
      }
      if (valid(next)) {
        p.shape = next;
        p.steps.push_back(std::string(fillet ? "fillet " : "chamfer ") + std::to_string(chosen.size()) + " edges");
      }
    } catch (const Standard_Failure&) {
    }
  }
};

}  // namespace zt_test
