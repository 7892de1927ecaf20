// STEP → Bézier patches, checked against OpenCASCADE's own surface evaluation.
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>

#include <BRepAdaptor_Surface.hxx>
#include <BRepClass_FaceClassifier.hxx>
#include <BRepTools.hxx>
#include <Geom2dAPI_ProjectPointOnCurve.hxx>
#include <Geom2d_Curve.hxx>
#include <TopoDS_Edge.hxx>
#include <BRep_Tool.hxx>
#include <Geom_Surface.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>

#include "zonotrace/model/model.hpp"
#include "zonotrace/model/occt_access.hpp"

using namespace zonotrace;
using namespace zonotrace::model;

namespace {

double dist(const Vec3& a, const gp_Pnt& b) { return std::hypot(a[0] - b.X(), a[1] - b.Y(), a[2] - b.Z()); }

struct Expect {
  const char* file;
  std::size_t faces;
};

class StepConversion : public ::testing::TestWithParam<Expect> {};

TEST_P(StepConversion, PatchesMatchOcctSurfaceEvaluation) {
  const std::string path = std::string(ZT_STEP_DIR) + "/" + GetParam().file;
  const Model m = Model::load(path);
  ASSERT_EQ(m.faces().size(), GetParam().faces);
  // Face numbering is TopExp_Explorer order.
  int n = 0;
  for (TopExp_Explorer ex(occtShape(m), TopAbs_FACE); ex.More(); ex.Next(), ++n)
    EXPECT_TRUE(ex.Current().IsSame(occtFace(m, n)));
  double worst = 0, worstRel = 0;
  for (const FaceInfo& f : m.faces()) {
    ASSERT_TRUE(f.error.empty()) << "face " << f.index << ": " << f.error;
    ASSERT_FALSE(f.patches.empty());
    Handle(Geom_Surface) s = BRep_Tool::Surface(occtFace(m, f.index));
    double area = 0;  // the patches' face boxes tile the face's UV bounds
    for (std::size_t p : f.patches) {
      const FacePatch& fp = m.patches()[p];
      EXPECT_EQ(fp.face, f.index);
      EXPECT_LE(fp.faceBox.u0, fp.faceBox.u1);
      area += fp.faceBox.widthU() * fp.faceBox.widthV();
      const double scale = std::max(1.0, fp.patch.maxAbsCoordinate());
      for (int i = 0; i <= 6; ++i)
        for (int j = 0; j <= 6; ++j) {
          const double si = i / 6.0, tj = j / 6.0;
          const Vec3 P = fp.patch.evaluate(si, tj);
          const Point2 uv = m.faceParams(p, si, tj);
          EXPECT_GE(uv[0], f.bounds.u0 - 1e-9 * scale);
          EXPECT_LE(uv[0], f.bounds.u1 + 1e-9 * scale);
          EXPECT_GE(uv[1], f.bounds.v0 - 1e-9 * scale);
          EXPECT_LE(uv[1], f.bounds.v1 + 1e-9 * scale);
          const double d = dist(P, s->Value(uv[0], uv[1]));
          worst = std::max(worst, d);
          worstRel = std::max(worstRel, d / scale);
          EXPECT_LT(d, 1e-9 * scale) << "face " << f.index << " (" << f.surfaceType << ") patch " << p << " at " << si << "," << tj;
        }
    }
    EXPECT_NEAR(area, f.bounds.widthU() * f.bounds.widthV(), 1e-9 * std::max(1.0, area)) << "face " << f.index;
  }
  std::cout << GetParam().file << ": " << m.faces().size() << " faces, " << m.patches().size()
            << " patches, worst |patch - OCCT surface| = " << worst << " (relative " << worstRel << ")\n";
}

INSTANTIATE_TEST_SUITE_P(RealModels, StepConversion,
                         ::testing::Values(Expect{"screw.step", 10}, Expect{"linkrods.step", 37}));

// The affine (B-spline) map is a genuine check: OCCT evaluates at the mapped (u,v), independently.
TEST(StepConversion, BsplinePatchesAreAffineInFaceParameters) {
  const Model m = Model::load(std::string(ZT_STEP_DIR) + "/linkrods.step");
  int bspline = 0;
  for (const FaceInfo& f : m.faces())
    if (f.surfaceType == "bspline") {
      ++bspline;
      for (std::size_t p : f.patches) EXPECT_TRUE(m.patches()[p].affineMap);
    }
  EXPECT_EQ(bspline, 18);
}

TEST(StepConversion, AnalyticFacesAreExactRationalPatches) {
  const Model m = Model::load(std::string(ZT_STEP_DIR) + "/screw.step");
  int torus = 0, cone = 0;
  for (const FaceInfo& f : m.faces()) {
    if (f.surfaceType == "torus") ++torus;
    if (f.surfaceType == "cone") ++cone;
    if (f.surfaceType == "torus" || f.surfaceType == "cylinder" || f.surfaceType == "cone") {
      for (std::size_t p : f.patches) EXPECT_TRUE(m.patches()[p].patch.isRational());
    }
  }
  EXPECT_EQ(torus, 3);
  EXPECT_EQ(cone, 2);
}

TEST(ModelErrors, ClearErrorsForBadFiles) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("zt_model_errors_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto expectError = [](const std::string& path, const std::string& part) {
    try {
      (void)Model::load(path);
      ADD_FAILURE() << "no error for " << path;
    } catch (const ModelError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expectError((dir / "missing.step").string(), "no such file");
  { std::ofstream((dir / "text.step").string()) << "hello world\n"; }
  expectError((dir / "text.step").string(), "not a STEP file");
  { std::ofstream((dir / "x.txt").string()) << "hello\n"; }
  expectError((dir / "x.txt").string(), "not a STEP");
  {  // truncated: the first half of a real file
    std::ifstream in(std::string(ZT_STEP_DIR) + "/screw.step", std::ios::binary);
    std::string all((std::istreambuf_iterator<char>(in)), {});
    std::ofstream((dir / "cut.step").string(), std::ios::binary) << all.substr(0, all.size() / 2);
  }
  expectError((dir / "cut.step").string(), "truncated");
  {  // a valid STEP file without any face
    std::ofstream((dir / "empty.step").string())
        << "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION((''),'2;1');\nFILE_NAME('e','',(''),(''),'','','');\n"
           "FILE_SCHEMA(('AUTOMOTIVE_DESIGN'));\nENDSEC;\nDATA;\nENDSEC;\nEND-ISO-10303-21;\n";
  }
  expectError((dir / "empty.step").string(), "no");
}

TEST(AffineMapParsing, TwelveNumbers) {
  const AffineMap m = parseAffineMap("1,0,0,5, 0,1,0,0, 0,0,1,-2");
  EXPECT_EQ(m[3], 5);
  EXPECT_EQ(m[11], -2);
  EXPECT_THROW(parseAffineMap("1,2,3"), std::invalid_argument);
  EXPECT_THROW(parseAffineMap("1,0,0,0,0,1,0,0,0,0,1,x"), std::invalid_argument);
}



// Trim classification (Model::classify: pcurve polygons, exact BRepClass_FaceClassifier only in a
// thin shell around the trims) against BRepClass_FaceClassifier on every point: random points in
// each face's bounds, and points placed adversarially at ±0.5…±100 tol2d across every pcurve.
class TrimClassification : public ::testing::TestWithParam<const char*> {};

TEST_P(TrimClassification, AgreesWithBRepClassEverywhere) {
  const Model m = Model::load(std::string(ZT_STEP_DIR) + "/" + GetParam());
  const double tol3d = 1e-5;
  std::mt19937_64 rng(7);
  std::size_t points = 0, mismatches = 0, near = 0, onWithinTol = 0;
  for (const FaceInfo& f : m.faces()) {
    if (!f.error.empty()) continue;
    const TopoDS_Face& face = occtFace(m, f.index);
    Handle(Geom_Surface) s = BRep_Tool::Surface(face);
    auto check = [&](double u, double v) {
      gp_Pnt P;
      gp_Vec du, dv;
      s->D1(u, v, P, du, dv);
      const double tol2d = std::min(tol3d / std::max(std::hypot(du.Magnitude(), dv.Magnitude()), 1e-300), 1e-3);
      // The contract is about the surface point: on a periodic face, (u, v) and (u + period, v)
      // are one point, on the face if BRepClass puts either representative inside the pcurves.
      double pu0, pu1, pv0, pv1;
      BRepTools::UVBounds(face, pu0, pu1, pv0, pv1);
      const double pu = s->IsUPeriodic() ? s->UPeriod() : 0, pv = s->IsVPeriodic() ? s->VPeriod() : 0;
      TrimClass want = TrimClass::Outside;
      for (int i = -1; i <= 1 && want != TrimClass::Inside; ++i)
        for (int j = -1; j <= 1 && want != TrimClass::Inside; ++j) {
          if ((i != 0 && pu == 0) || (j != 0 && pv == 0)) continue;
          const double a = u + i * pu, b = v + j * pv;
          if ((i != 0 || j != 0) && (a < pu0 - tol2d || a > pu1 + tol2d || b < pv0 - tol2d || b > pv1 + tol2d)) continue;
          BRepClass_FaceClassifier exact(face, gp_Pnt2d(a, b), tol2d);
          if (exact.State() == TopAbs_IN) want = TrimClass::Inside;
          else if (exact.State() == TopAbs_ON) want = TrimClass::OnBoundary;
        }
      const TrimClass got = m.classify(f.index, u, v, tol3d);
      ++points;
      // OnBoundary means "within tol2d of a pcurve" (model.hpp); BRepClass's own ON band is
      // narrower, so an ON answer is checked against the distance to the pcurves instead.
      if (got == TrimClass::OnBoundary && want != TrimClass::OnBoundary) {
        double d = INFINITY;
        for (TopExp_Explorer ex(face, TopAbs_EDGE); ex.More(); ex.Next()) {
          double a = 0, b = 0;
          Handle(Geom2d_Curve) c = BRep_Tool::CurveOnSurface(TopoDS::Edge(ex.Current()), face, a, b);
          if (c.IsNull()) continue;
          d = std::min({d, c->Value(a).Distance(gp_Pnt2d(u, v)), c->Value(b).Distance(gp_Pnt2d(u, v))});
          Geom2dAPI_ProjectPointOnCurve proj(gp_Pnt2d(u, v), c, a, b);
          if (proj.NbPoints() > 0) d = std::min(d, proj.LowerDistance());
        }
        if (d <= tol2d * (1 + 1e-6)) {
          ++onWithinTol;
          return tol2d;
        }
      }
      if (got != want) {
        if (++mismatches <= 10)
          ADD_FAILURE() << GetParam() << " face " << f.index << " (" << u << ", " << v << "): got "
                        << static_cast<int>(got) << ", BRepClass " << static_cast<int>(want);
      }
      return tol2d;
    };
    std::uniform_real_distribution<double> U(f.bounds.u0, f.bounds.u1), V(f.bounds.v0, f.bounds.v1);
    for (int k = 0; k < 300; ++k) check(U(rng), V(rng));
    for (TopExp_Explorer ex(face, TopAbs_EDGE); ex.More(); ex.Next()) {
      const TopoDS_Edge& e = TopoDS::Edge(ex.Current());
      double a = 0, b = 0;
      Handle(Geom2d_Curve) c = BRep_Tool::CurveOnSurface(e, face, a, b);
      if (c.IsNull()) continue;
      for (int k = 0; k <= 12; ++k) {
        gp_Pnt2d p;
        gp_Vec2d t;
        c->D1(a + (b - a) * (k + 0.37) / 13.4, p, t);
        if (t.Magnitude() < 1e-12) continue;
        const gp_Vec2d n(-t.Y() / t.Magnitude(), t.X() / t.Magnitude());
        const double tol2d = check(p.X(), p.Y());
        for (double sgn : {-1.0, 1.0})
          for (double x : {0.5, 0.99, 1.01, 1.5, 3.0, 10.0, 100.0}) {
            check(p.X() + sgn * x * tol2d * n.X(), p.Y() + sgn * x * tol2d * n.Y());
            ++near;
          }
      }
    }
  }
  std::cout << GetParam() << ": " << points << " points (" << near << " within 100 tol2d of a trim), "
            << mismatches << " disagree with BRepClass_FaceClassifier (" << onWithinTol
            << " more are on the trim by the tol2d rule where BRepClass's narrower band says in/out)\n";
  EXPECT_EQ(mismatches, 0u);
}

INSTANTIATE_TEST_SUITE_P(RealModels, TrimClassification, ::testing::Values("screw.step", "linkrods.step"));

}  // namespace
