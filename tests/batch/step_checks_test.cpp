// Real STEP models (written by other CAD systems): the one-model B-rep check and the
// two-model comparison with OpenCASCADE's BRepAlgoAPI_Section.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>

#include <BRepAdaptor_Curve.hxx>
#include <BRepAlgoAPI_Section.hxx>
#include <BRepBndLib.hxx>
#include <Bnd_Box.hxx>
#include <BRepBuilderAPI_MakeVertex.hxx>
#include <BRepBuilderAPI_Transform.hxx>
#include <BRepExtrema_DistShapeShape.hxx>
#include <BRep_Tool.hxx>
#include <GCPnts_AbscissaPoint.hxx>
#include <GCPnts_QuasiUniformDeflection.hxx>
#include <GeomAPI_ProjectPointOnCurve.hxx>
#include <Geom_Curve.hxx>
#include <Geom_Line.hxx>
#include <TopoDS_Vertex.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <gp_Trsf.hxx>

#include "batch_support.hpp"
#include "section_support.hpp"
#include "zonotrace/model/occt_access.hpp"

using namespace zonotrace;
using namespace zt_test;

namespace {

std::vector<EdgeGeom> sharedEdges(const model::Model& m, int a, int b) {
  TopTools_IndexedMapOfShape ea, eb;
  TopExp::MapShapes(model::occtFace(m, a), TopAbs_EDGE, ea);
  TopExp::MapShapes(model::occtFace(m, b), TopAbs_EDGE, eb);
  std::vector<EdgeGeom> out;
  for (int i = 1; i <= ea.Extent(); ++i) {
    if (!eb.Contains(ea(i))) continue;
    const TopoDS_Edge& e = TopoDS::Edge(ea(i));
    if (BRep_Tool::Degenerated(e)) continue;
    EdgeGeom g;
    g.c = BRep_Tool::Curve(e, g.f, g.l);
    g.tol = BRep_Tool::Tolerance(e);
    if (!g.c.IsNull()) out.push_back(g);
  }
  // Faces that share only a vertex (e.g. at a pole or an apex) may touch there: the shared
  // vertices count as zero-length "edges".
  TopTools_IndexedMapOfShape va, vb;
  TopExp::MapShapes(model::occtFace(m, a), TopAbs_VERTEX, va);
  TopExp::MapShapes(model::occtFace(m, b), TopAbs_VERTEX, vb);
  for (int i = 1; i <= va.Extent(); ++i) {
    if (!vb.Contains(va(i))) continue;
    EdgeGeom g;
    g.c = new Geom_Line(BRep_Tool::Pnt(TopoDS::Vertex(va(i))), gp_Dir(1, 0, 0));
    g.tol = BRep_Tool::Tolerance(TopoDS::Vertex(va(i)));
    out.push_back(g);
  }
  return out;
}

std::vector<batch::Engine> engines() {
  return {batch::Engine::Occt, batch::Engine::Zonotrace};
}

/// The one-model B-rep check at tolerance `tol`: no curve between non-adjacent faces, every
/// (sampled) curve point of an adjacent pair within `bound(edgeTol)` of the pair's shared edges.
void checkOneModel(const std::string& file, double tol, batch::Engine engine,
                   const std::function<double(double)>& bound, const char* boundName) {
  const std::string path = std::string(ZT_STEP_DIR) + "/" + file;
  const model::Model m = model::Model::load(path);
  char tolText[32];
  std::snprintf(tolText, sizeof tolText, "%.17g", tol);
  const auto out = zt_test::scratch("one_" + file + "_" + batch::toString(engine) + "_" + tolText + ".jsonl").string();
  const auto r = zt_test::runCli("batch " + path + " --progress none --tolerance " + tolText + " --engine " +
                                     batch::toString(engine) + " -o " + out,
                                 "one");
  ASSERT_NE(r.status, 1) << r.err;
  nlohmann::json sum;
  const auto recs = batch::readRecords(out, &sum);
  ASSERT_EQ(recs.size(), sum["candidate_face_pairs"].get<std::size_t>());
  double worst = 0, worstOverBound = 0;
  std::size_t adjacentWithCurves = 0, incomplete = 0, within10tol = 0, checked = 0;
  for (const auto& rj : recs) {
    const batch::FacePairRecord rec = batch::recordFromJson(rj);
    if (rec.status != "complete") ++incomplete;
    const int adj = m.adjacency(rec.faceA, rec.faceB);
    if (adj == 0) {
      EXPECT_TRUE(rec.curves.empty()) << batch::toString(engine) << ": faces " << rec.faceA << "," << rec.faceB
                                      << " are not adjacent but meet (" << rec.curves.size() << " curves)";
      continue;
    }
    // Adjacent (edge or vertex): the curves run along the shared edges.
    std::vector<EdgeGeom> edges = sharedEdges(m, rec.faceA, rec.faceB);
    if (!rec.curves.empty()) ++adjacentWithCurves;
    double edgeTol = 0;
    for (const auto& e : edges) edgeTol = std::max(edgeTol, e.tol);
    for (const auto& c : rec.curves) {
      ASSERT_FALSE(edges.empty()) << "faces " << rec.faceA << "," << rec.faceB;
      const std::size_t step = std::max<std::size_t>(1, c.points.size() / 40);
      for (std::size_t k = 0; k < c.points.size(); k += step) {
        const double d = distToEdges(edges, c.points[k]);
        worst = std::max(worst, d);
        worstOverBound = std::max(worstOverBound, d / bound(edgeTol));
        // The reference engine (GeomInt_IntSS per patch pair) is reported, not held to the bound:
        // its curve between linkrods faces 6 and 25 is 7.9e-4 off the shared edge (a fact about the peer).
        if (engine == batch::Engine::Zonotrace) {
          EXPECT_LT(d, bound(edgeTol)) << batch::toString(engine) << ": faces " << rec.faceA << "," << rec.faceB
                                       << " point " << k;
        }
        if (d < 10 * tol) ++within10tol;
        ++checked;
      }
    }
  }
  std::cout << file << " [" << batch::toString(engine) << ", tolerance " << tol << "]: " << sum["faces_a"]
            << " faces, " << sum["patches_a"] << " patches, candidate face pairs " << sum["candidate_face_pairs"]
            << " of " << sum["all_face_pairs"] << ", patch pairs " << sum["candidate_patch_pairs"] << " of "
            << sum["all_patch_pairs"] << ", curves " << sum["curves"] << " on " << adjacentWithCurves
            << " adjacent pairs, incomplete " << incomplete << ", worst distance to the shared edge " << worst << " ("
            << within10tol << " of " << checked << " points within 10 tol; worst / (" << boundName << ") "
            << worstOverBound << "), " << sum["seconds"] << " s\n";
}

double modelEdgeTolerance(const std::string& file) {
  const model::Model m = model::Model::load(std::string(ZT_STEP_DIR) + "/" + file);
  double t = 0;
  for (TopExp_Explorer ex(model::occtShape(m), TopAbs_EDGE); ex.More(); ex.Next())
    t = std::max(t, BRep_Tool::Tolerance(TopoDS::Edge(ex.Current())));
  return t;
}

struct OneModel : ::testing::TestWithParam<const char*> {};

// At 1e-6, far below the accuracy of these files' edges (BRep_Tool::Tolerance up to 3e-4): the
// edge curve is only within its own tolerance of the faces (where two faces meet at a small angle
// the true intersection moves by edgeTol / sin(angle)), so the bound is 10 x max(tol, edgeTol);
// the test prints how many points are within 10 tol itself.
TEST_P(OneModel, NoCurveBetweenNonAdjacentFacesAndCurvesFollowSharedEdges) {
  const double tol = 1e-6;
  for (batch::Engine engine : engines())
    checkOneModel(GetParam(), tol, engine, [&](double edgeTol) { return 10 * std::max(tol, edgeTol); },
                  "10 max(tol, edge tol)");
}

// At the model's own tolerance (its largest edge tolerance, the accuracy the file was written
// with), every curve point lies within 10 x tol of OCCT's edge geometry: the bound, literally.
TEST_P(OneModel, AtTheModelsOwnToleranceCurvesAreWithinTenTolOfTheSharedEdges) {
  const double tol = modelEdgeTolerance(GetParam());
  ASSERT_GT(tol, 0);
  checkOneModel(GetParam(), tol, batch::Engine::Zonotrace, [&](double) { return 10 * tol; }, "10 tol");
}

INSTANTIATE_TEST_SUITE_P(RealModels, OneModel, ::testing::Values("screw.step", "linkrods.step"));

// A model and a moved copy of it, interpenetrating. The screw's copy is rotated 20 degrees about
// (0.3,0.2,1) through the origin and shifted by (2.1,1.3,3.7) (the README picture); other models
// are rotated 20 degrees about that direction through their bounding-box centre and shifted by
// 3 % of the box diagonal along (1,0.5,0.2) (as bench/bench_batch.cpp does).
struct TwoModels : ::testing::TestWithParam<const char*> {};

TEST_P(TwoModels, MatchesBRepAlgoAPISection) {
  const double tol = 1e-6;
  const std::string file = GetParam();
  const std::string path = std::string(ZT_STEP_DIR) + "/" + file;
  const model::Model m = model::Model::load(path);
  gp_Trsf T;
  if (file == "screw.step") {
    T.SetRotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(0.3, 0.2, 1.0)), 20.0 * M_PI / 180.0);
    gp_Trsf Tt;
    Tt.SetTranslation(gp_Vec(2.1, 1.3, 3.7));
    T = Tt * T;
  } else {
    Bnd_Box box;
    BRepBndLib::Add(model::occtShape(m), box);
    double x0, y0, z0, x1, y1, z1;
    box.Get(x0, y0, z0, x1, y1, z1);
    T.SetRotation(gp_Ax1(gp_Pnt(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1)), gp_Dir(0.3, 0.2, 1.0)),
                  20.0 * M_PI / 180.0);
    gp_Trsf Tt;
    Tt.SetTranslation(gp_Vec(gp_Dir(1.0, 0.5, 0.2)) * (0.03 * std::hypot(x1 - x0, y1 - y0, z1 - z0)));
    T = Tt * T;
  }
  const std::string M = matrixText(T);
  // OpenCASCADE's answer, timed.
  const auto t0 = std::chrono::steady_clock::now();
  const TopoDS_Shape moved = BRepBuilderAPI_Transform(model::occtShape(m), T, true).Shape();
  BRepAlgoAPI_Section sec(model::occtShape(m), moved, false);
  sec.Approximation(true);
  sec.Build();
  const double occtSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(sec.IsDone());
  double occtLength = 0;
  std::vector<Point3> occtPoints;
  for (TopExp_Explorer ex(sec.Shape(), TopAbs_EDGE); ex.More(); ex.Next()) {
    BRepAdaptor_Curve c(TopoDS::Edge(ex.Current()));
    occtLength += GCPnts_AbscissaPoint::Length(c);
    GCPnts_QuasiUniformDeflection s(c, 1e-3);
    for (int k = 1; k <= s.NbPoints(); ++k) occtPoints.push_back({s.Value(k).X(), s.Value(k).Y(), s.Value(k).Z()});
  }
  ASSERT_GT(occtLength, 0) << "the two copies do not meet: choose another placement";
  // Both engines at 1e-6 (the bounds: 10 tol away from the trim ends, 2e-3 near them, see below).
  // Not at a loose tolerance: where a curve leaves a face at a grazing angle theta, its end moves by
  // (trim band) / sin(theta) along it, and both the band (tol) and OCCT's edges (3e-4 here) are then
  // large: at 3e-4 one screw curve end is 0.026 from the Section's (theta ~ 0.7 degrees).
  struct Run {
    batch::Engine engine;
    double tol;
  };
  for (const Run& run : {Run{batch::Engine::Occt, tol}, Run{batch::Engine::Zonotrace, tol}}) {
    const batch::Engine engine = run.engine;
    char tolText[32];
    std::snprintf(tolText, sizeof tolText, "%.17g", run.tol);
    const auto out = zt_test::scratch("two_" + file + "_" + batch::toString(engine) + "_" + tolText + ".jsonl").string();
    const auto t1 = std::chrono::steady_clock::now();
    const auto r = zt_test::runCli("batch " + path + " " + path + " --progress none --tolerance " + tolText +
                                       " --engine " + batch::toString(engine) + " --transform-b " + M + " -o " + out,
                                   "two");
    const double ourSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    ASSERT_NE(r.status, 1) << r.err;
    std::vector<IntersectionCurve> curves;
    std::vector<std::string> pairOf;  // face pair of each curve, for the messages
    double length = 0;
    for (const auto& rj : batch::readRecords(out))
      for (auto& c : batch::recordFromJson(rj).curves) {
        length += polylineLength(c);
        curves.push_back(std::move(c));
        pairOf.push_back(rj["face_a"].dump() + "," + rj["face_b"].dump());
      }
    std::cout << file << " x moved copy [" << batch::toString(engine) << ", tolerance " << run.tol << "]: length " << length << " vs OCCT "
              << occtLength << " (rel " << std::abs(length - occtLength) / occtLength << "), " << ourSeconds
              << " s vs BRepAlgoAPI_Section " << occtSeconds << " s (ratio " << ourSeconds / occtSeconds << ")\n";
    // The certified engine is held to the bound; the reference engine (GeomInt_IntSS per patch
    // pair) is reported only: on linkrods x copy it misses a curve (rel 1.4e-3), a fact about the peer.
    if (engine != batch::Engine::Zonotrace) {
      std::cout << "  (reference engine: not asserted)\n";
      continue;
    }
    EXPECT_NEAR(length, occtLength, 1e-3 * occtLength) << batch::toString(engine);
    // Every point of either result near the other's curves.
    std::vector<EdgeGeom> sectionEdges;
    for (TopExp_Explorer ex(sec.Shape(), TopAbs_EDGE); ex.More(); ex.Next()) {
      EdgeGeom g;
      g.c = BRep_Tool::Curve(TopoDS::Edge(ex.Current()), g.f, g.l);
      if (!g.c.IsNull()) sectionEdges.push_back(g);
    }
    // Away from the trims every point must agree within 10 tol. Where a curve leaves a face the
    // two answers cut it at slightly different places: we classify against the pcurves, OCCT
    // against its 3D edges, and the file's edges are only accurate to ~3e-4 (more along a curve
    // that leaves a face at a grazing angle). Points within 2e-3 of a curve end are measured
    // separately and only bounded loosely.
    std::vector<Point3> ends;
    for (const auto& c : curves)
      if (!c.closed && !c.points.empty()) {
        ends.push_back(c.points.front());
        ends.push_back(c.points.back());
      }
    auto nearEnd = [&](const Point3& p) {
      for (const auto& e : ends)
        if (std::hypot(p[0] - e[0], p[1] - e[1], p[2] - e[2]) < 2e-3) return true;
      return false;
    };
    double worstOurs = 0, worstTheirs = 0, worstOursEnd = 0, worstTheirsEnd = 0;
    std::string worstWhere = "-";
    // The Section's edges are approximations (Approximation(true)) with their own error: where one
    // of our points is farther than 10 tol from them, OCCT's own distance decides — the point
    // counts as agreeing if it lies within tol of both shapes (BRepExtrema_DistShapeShape).
    int offEdgesOnShapes = 0;
    double worstOffShape = 0;
    // Distances to the faces, not to the solids (a point inside a solid is at distance 0 from it).
    const auto onBothShapes = [&](const Point3& p) {
      const double d = std::max(distToFaces(p, model::occtShape(m)), distToFaces(p, moved));
      worstOffShape = std::max(worstOffShape, d);
      return d <= run.tol;
    };
    for (std::size_t ci = 0; ci < curves.size(); ++ci) {
      const auto& c = curves[ci];
      const std::size_t step = std::max<std::size_t>(1, c.points.size() / 50);
      for (std::size_t k = 0; k < c.points.size(); k = (k + step < c.points.size() || k + 1 == c.points.size()) ? k + step : c.points.size() - 1) {
        double d = distToEdges(sectionEdges, c.points[k]);
        if (d >= 10 * run.tol && onBothShapes(c.points[k])) {
          ++offEdgesOnShapes;
          d = 0;
        }
        double& w = nearEnd(c.points[k]) || k == 0 || k + 1 == c.points.size() ? worstOursEnd : worstOurs;
        if (d > w) {
          w = d;
          if (&w == &worstOursEnd) worstWhere = "faces " + pairOf[ci] + ", vertex " + std::to_string(k) + " of " + std::to_string(c.points.size());
        }
      }
    }
    for (const auto& p : occtPoints) {
      const double d = distToPolylines(curves, p);
      (nearEnd(p) ? worstTheirsEnd : worstTheirs) = std::max(nearEnd(p) ? worstTheirsEnd : worstTheirs, d);
    }
    std::cout << "  worst distance ours->OCCT " << worstOurs << " (at trim ends " << worstOursEnd << ", " << worstWhere << "), OCCT->ours "
              << worstTheirs << " (at trim ends " << worstTheirsEnd << "); " << offEdgesOnShapes
              << " of our points > 10 tol from the Section's edges lie on both shapes (worst " << worstOffShape << ")\n";
    EXPECT_LT(worstOurs, 10 * run.tol) << batch::toString(engine);
    EXPECT_LT(worstTheirs, 10 * run.tol) << batch::toString(engine);
    EXPECT_LT(worstOursEnd, 2e-3) << batch::toString(engine);
    EXPECT_LT(worstTheirsEnd, 2e-3) << batch::toString(engine);
  }
}

INSTANTIATE_TEST_SUITE_P(RealModels, TwoModels, ::testing::Values("screw.step", "linkrods.step"));

}  // namespace
