// Issue 18 on B-spline faces: seeded random face pairs built as exact multi-span B-spline surfaces
// (OCCT Geom_BSplineSurface: spans joined at random knots, knot insertion and degree elevation,
// which keep the surface exactly), each one untrimmed face in its own STEP file, moved by a random
// rigid motion, read back as the batch reads models (model::Model::load: split at the knots into
// Bézier patches), and run through the batch's face-pair path (broad phase, engine per patch pair,
// stitch, trim clipping: batch::intersectFacePair). The truth is analytic, from the construction,
// and OCCT's own point-surface projection (GeomAPI_ProjectPointOnSurf) is the judge of the
// vertices:
//  - KnotLine (a) / StraightLine (c): a generalized cylinder C(u) + v·d (C a random spline curve
//    with random knots) against a plane containing d (a multi-span B-spline plane): the
//    intersection is one straight ruling per root of n·(C(u) − C(u*)) (dense sampling and
//    bisection on OCCT's evaluation of C). (a): the plane passes through the ruling at a knot of
//    the cylinder, or its own knot line lies on it, or both; (c): neither. Each ruling must come
//    out as one open curve, once, its vertices monotone along it, its length the ruling's length,
//    and with a vertex count a straight line needs.
//  - SmallLoop (b): a paraboloid z = a x² + b y² + c xy (exact biquadratic, knots inserted across
//    the loop) against a tilted plane (a B-spline plane with knots through the loop): one closed
//    curve about 0.01 across, at tolerance 1e-3 and 1e-6, winding once around the loop's centre
//    with every step turning the same way (no jump across), its length the ellipse's (a 20 000-gon).
//  - Steinmetz (d): two perpendicular cylinders of one radius, each a full rational quadratic
//    B-spline circle (spans of at most 120° at random angles, one in three with span ends exactly
//    at the singular points z = ±r, the seam at a random angle or one in six at a singular point;
//    further knots inserted at random angles) extruded with random axial knots (one in four at the
//    singular points' y = 0): the intersection is two ellipses crossing at the two tangency
//    points, four open arcs each ending `branch` at both ends, half an ellipse each. On open faces
//    (cylinder pieces around θ = π/2): four arcs from the one singular point to the faces' edges,
//    each `branch` at that end only, their lengths from the analytic arcs.
// What the engine cannot do yet (core/src/trace, core/src/certify; counted and printed, and
// bounded, never allowed to be wrong): (1) a curve lying along one patch's edge and crossing the
// other patch's interior (the ruling on one face's knot line only, modes 1 and 2 of KnotLine) exhausts
// the budget, the edge face's crossing system having a curve of roots instead of isolated ones;
// (2) at tolerance 1e-3, a march from where the loop touches a patch pair's corner or edge within
// the tolerance stalls; (3) a tangency (singular) point of the cylinders on or near a patch
// pair's edge may exhaust the budget. The stitch's part is asserted on every face pair.
// ZT_BSPLINE_SEEDS (per family, default 24), ZT_BSPLINE_SEED (first seed, default 1),
// ZT_BSPLINE_VERBOSE=1 (every face pair), ZT_BSPLINE_DUMP=1 (a loop's vertices where it turns back),
// ZT_BSPLINE_CASES=DIR (an incomplete face pair's incomplete patch pairs as case files).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <BRepBuilderAPI_MakeFace.hxx>
#include <GeomAPI_ProjectPointOnSurf.hxx>
#include <Geom_BSplineCurve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <Precision.hxx>
#include <STEPControl_Writer.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColStd_Array2OfReal.hxx>
#include <TColgp_Array1OfPnt.hxx>
#include <TColgp_Array2OfPnt.hxx>
#include <TopoDS_Face.hxx>
#include <gp_Ax1.hxx>
#include <gp_Trsf.hxx>

#include "batch_support.hpp"
#include "zonotrace/batch/batch.hpp"
#include "zonotrace/model/model.hpp"
#include "zonotrace/patch/case_file.hpp"

using namespace zonotrace;
using zt_test::scratch;

namespace {

unsigned envUnsigned(const char* name, unsigned fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != 0 ? static_cast<unsigned>(std::strtoul(v, nullptr, 10)) : fallback;
}
bool verbose() { return envUnsigned("ZT_BSPLINE_VERBOSE", 0) != 0; }

using V3 = std::array<double, 3>;
V3 add(const V3& a, const V3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 mul(double s, const V3& a) { return {s * a[0], s * a[1], s * a[2]}; }
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 cross(const V3& a, const V3& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double norm(const V3& a) { return std::sqrt(dot(a, a)); }
V3 unit(const V3& a) { return mul(1 / norm(a), a); }
V3 fromPnt(const gp_Pnt& p) { return {p.X(), p.Y(), p.Z()}; }
gp_Pnt toPnt(const V3& p) { return gp_Pnt(p[0], p[1], p[2]); }

// ---- exact B-spline surfaces ---------------------------------------------------------------

/// A B-spline surface from poles (nu × nv, row-major in u), weights (empty: polynomial) and
/// flat knot vectors.
Handle(Geom_BSplineSurface) makeSurface(int pu, int pv, const std::vector<V3>& poles, const std::vector<double>& weights,
                                        int nu, int nv, const std::vector<double>& ku, const std::vector<int>& mu,
                                        const std::vector<double>& kv, const std::vector<int>& mv) {
  TColgp_Array2OfPnt P(1, nu, 1, nv);
  TColStd_Array2OfReal W(1, nu, 1, nv);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      P.SetValue(i + 1, j + 1, toPnt(poles[static_cast<std::size_t>(i * nv + j)]));
      W.SetValue(i + 1, j + 1, weights.empty() ? 1.0 : weights[static_cast<std::size_t>(i * nv + j)]);
    }
  TColStd_Array1OfReal KU(1, static_cast<int>(ku.size())), KV(1, static_cast<int>(kv.size()));
  TColStd_Array1OfInteger MU(1, static_cast<int>(mu.size())), MV(1, static_cast<int>(mv.size()));
  for (std::size_t k = 0; k < ku.size(); ++k) {
    KU.SetValue(static_cast<int>(k) + 1, ku[k]);
    MU.SetValue(static_cast<int>(k) + 1, mu[k]);
  }
  for (std::size_t k = 0; k < kv.size(); ++k) {
    KV.SetValue(static_cast<int>(k) + 1, kv[k]);
    MV.SetValue(static_cast<int>(k) + 1, mv[k]);
  }
  if (weights.empty()) return new Geom_BSplineSurface(P, KU, KV, MU, MV, pu, pv);
  return new Geom_BSplineSurface(P, W, KU, KV, MU, MV, pu, pv);
}

/// Interior knot values in (lo, hi), at least `gap` apart and from the ends.
std::vector<double> drawValues(std::mt19937_64& rng, int count, double lo, double hi, double gap,
                               std::vector<double> keep = {}) {
  std::uniform_real_distribution<double> U(lo + gap, hi - gap);
  std::vector<double> out = keep;
  for (int tries = 0; static_cast<int>(out.size()) < count + static_cast<int>(keep.size()) && tries < 200; ++tries) {
    const double x = U(rng);
    if (std::any_of(out.begin(), out.end(), [&](double y) { return std::fabs(x - y) < gap; })) continue;
    out.push_back(x);
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// A random rigid motion: rotation about a random axis through the origin by any angle, then a shift.
gp_Trsf randomMotion(std::mt19937_64& rng, double shift) {
  std::normal_distribution<double> N(0, 1);
  std::uniform_real_distribution<double> U(-1, 1);
  V3 ax{N(rng), N(rng), N(rng)};
  ax = unit(ax);
  gp_Trsf R;
  R.SetRotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(ax[0], ax[1], ax[2])), M_PI * U(rng));
  gp_Trsf T;
  T.SetTranslation(gp_Vec(shift * U(rng), shift * U(rng), shift * U(rng)));
  return T * R;
}

std::string writeFace(const Handle(Geom_Surface)& s, const std::string& name) {
  double u0, u1, v0, v1;
  s->Bounds(u0, u1, v0, v1);
  BRepBuilderAPI_MakeFace mf(s, u0, u1, v0, v1, Precision::Confusion());
  EXPECT_TRUE(mf.IsDone()) << name;
  const std::string path = scratch(name + ".step").string();
  Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
  STEPControl_Writer w;
  w.Transfer(mf.Face(), STEPControl_AsIs);
  EXPECT_EQ(w.Write(path.c_str()), IFSelect_RetDone) << name;
  return path;
}

struct PairRun {
  batch::FacePairRecord rec;
  std::size_t patchesA = 0, patchesB = 0, patchPairs = 0;
  double seconds = 0;
  bool candidate = false;
};

/// The two one-face models through the batch's face-pair path.
PairRun runPair(const Handle(Geom_Surface)& a, const Handle(Geom_Surface)& b, const std::string& tag, double tol,
                std::uint64_t budget = 4'000'000) {
  PairRun out;
  const std::string pa = writeFace(a, tag + "_a"), pb = writeFace(b, tag + "_b");
  const model::Model A = model::Model::load(pa), B = model::Model::load(pb);
  out.patchesA = A.patches().size();
  out.patchesB = B.patches().size();
  EXPECT_EQ(A.faces().size(), 1u);
  EXPECT_EQ(B.faces().size(), 1u);
  for (const auto& f : A.faces()) EXPECT_TRUE(f.error.empty()) << "face of A not converted: " << f.error;
  for (const auto& f : B.faces()) EXPECT_TRUE(f.error.empty()) << "face of B not converted: " << f.error;
  const batch::BroadPhaseResult bp = batch::broadPhase(A, &B, tol);
  if (bp.facePairs.empty()) return out;
  out.candidate = true;
  out.patchPairs = bp.facePairs[0].patchPairs.size();
  IntersectOptions o;
  o.tolerance = tol;
  o.workBudget = budget;
  o.timeLimit = 30;  // a safety net on a loaded machine; the work budget decides
  const auto t0 = std::chrono::steady_clock::now();
  out.rec = batch::intersectFacePair(A, B, bp.facePairs[0], batch::makeSolver(batch::Engine::Zonotrace), o);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // ZT_BSPLINE_CASES=DIR: the patch pairs of an incomplete face pair that stay incomplete at the
  // whole face pair's budget, written as case files (zonotrace intersect DIR/x.json) for the engine.
  if (const char* dir = std::getenv("ZT_BSPLINE_CASES"); dir != nullptr && *dir != 0 && out.rec.status != "complete") {
    IntersectOptions po = o;
    po.pointLikePiecesAsPoints = false;
    po.timeLimit = 0;
    for (const auto& [ia, ib] : bp.facePairs[0].patchPairs) {
      const IntersectionResult r = intersect(A.patches()[ia].patch, B.patches()[ib].patch, po);
      if (r.status == ResultStatus::Complete) continue;
      const std::string name = tag + "_" + std::to_string(ia) + "_" + std::to_string(ib);
      nlohmann::json j{{"name", name},
                       {"description", "bspline_stitch_test: a patch pair of " + tag + " left " + r.statusReason},
                       {"tolerance", tol},
                       {"a", patchToJson(A.patches()[ia].patch)},
                       {"b", patchToJson(B.patches()[ib].patch)}};
      std::ofstream(std::string(dir) + "/" + name + ".json") << j.dump(1) << "\n";
    }
  }
  return out;
}

/// OCCT's distance from p to the (untrimmed) surface s; the surface's own bounds.
struct SurfaceJudge {
  Handle(Geom_Surface) s;
  GeomAPI_ProjectPointOnSurf proj;
  explicit SurfaceJudge(const Handle(Geom_Surface)& surf) : s(surf) {
    double u0, u1, v0, v1;
    s->Bounds(u0, u1, v0, v1);
    proj.Init(s, u0, u1, v0, v1);
  }
  double distance(const Point3& p) {
    proj.Perform(gp_Pnt(p[0], p[1], p[2]));
    return proj.NbPoints() > 0 ? proj.LowerDistance() : 1e300;
  }
};

/// Every vertex (up to ~64 per curve, ends always) within tol of both surfaces, by OCCT.
int verticesOffSurfaces(const batch::FacePairRecord& rec, SurfaceJudge& ja, SurfaceJudge& jb, double tol) {
  int bad = 0;
  for (const IntersectionCurve& c : rec.curves) {
    const std::size_t n = c.points.size();
    const std::size_t step = std::max<std::size_t>(1, n / 64);
    for (std::size_t k = 0; k < n; k = (k + step < n || k == n - 1) ? k + step : n - 1) {
      const double da = ja.distance(c.points[k]), db = jb.distance(c.points[k]);
      if ((da > 1.01 * tol || db > 1.01 * tol) && ++bad <= 3)
        ADD_FAILURE() << "vertex " << k << " of " << n << " off the surfaces (OCCT): d(A)=" << da << " d(B)=" << db;
      if (k == n - 1) break;
    }
  }
  return bad;
}

double polyLength(const IntersectionCurve& c) {
  double s = 0;
  const std::size_t n = c.points.size();
  for (std::size_t k = 0; k + 1 < n; ++k) s += norm(sub(c.points[k + 1], c.points[k]));
  if (c.closed && n > 2) s += norm(sub(c.points[0], c.points[n - 1]));
  return s;
}

V3 toLocal(const gp_Trsf& inv, const Point3& p) {
  gp_Pnt q(p[0], p[1], p[2]);
  q.Transform(inv);
  return fromPnt(q);
}

std::string describe(const batch::FacePairRecord& r) {
  std::string s = r.status + (r.error.empty() ? "" : " (" + r.error + ")") + ", " + std::to_string(r.curves.size()) + " curves:";
  for (const auto& c : r.curves) {
    s += std::string(" [") + (c.closed ? "closed" : "open") + " " + std::to_string(c.points.size()) + " v, L=" +
         std::to_string(polyLength(c));
    if (c.ends.size() == 2) s += " " + c.ends[0] + "/" + c.ends[1];
    s += "]";
  }
  return s;
}

struct Tally {
  int runs = 0, failed = 0, limited = 0, limitedIncomplete = 0;
  double seconds = 0;
  std::size_t patchPairs = 0;
  void print(const char* family) const {
    std::printf("[bspline] %-10s %d face pairs, %d failed, %zu patch pairs, %.2f s", family, runs, failed, patchPairs, seconds);
    if (limited > 0) std::printf("; %d at the engine's known limit, %d of them incomplete", limited, limitedIncomplete);
    else if (limitedIncomplete > 0) std::printf("; %d incomplete", limitedIncomplete);
    std::printf("\n");
  }
};

constexpr std::uint64_t kBudget = 4'000'000;      // the batch's default work budget per face pair
constexpr std::uint64_t kLimitBudget = 100'000;   // where the engine is known to need more (CI time)
constexpr std::uint64_t kSingularBudget = 200'000;  // a face pair with two singular points (CI time)

/// Counts a run as failed when it added a failure to the current test.
struct FailureWatch {
  int before;
  FailureWatch() : before(::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count()) {}
  bool failed() const { return ::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count() != before; }
};

// ---- (a), (c): rulings of a generalized cylinder cut by a plane containing its direction ---------

struct RulingCase {
  Handle(Geom_BSplineSurface) a, b;  // moved
  gp_Trsf motion, inverse;
  std::vector<V3> lineStart;  // local: C(r) for every root r
  V3 d{};                     // local ruling vector (v from 0 to 1)
  std::vector<double> sinAngle;
  std::string what;
};

/// mode: bit 0 the plane passes through a ruling at a knot of the cylinder, bit 1 the plane's own
/// knot line lies on that ruling.
bool makeRulingCase(std::uint64_t seed, int mode, RulingCase& rc) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 77);
  std::uniform_real_distribution<double> U(0, 1);
  std::normal_distribution<double> N(0, 1);
  for (int attempt = 0; attempt < 50; ++attempt) {
    const int p = 2 + static_cast<int>(rng() % 2);
    const int spans = 2 + static_cast<int>(rng() % 5);
    const std::vector<double> interior = drawValues(rng, spans - 1, 0, 1, 0.06);
    if (interior.empty()) continue;
    std::vector<double> ku{0.0};
    std::vector<int> mu{p + 1};
    for (double k : interior) {
      ku.push_back(k);
      mu.push_back(p == 3 && rng() % 4 == 0 ? 2 : 1);
    }
    ku.push_back(1.0);
    mu.push_back(p + 1);
    std::vector<double> flat;
    for (std::size_t k = 0; k < ku.size(); ++k)
      for (int m = 0; m < mu[k]; ++m) flat.push_back(ku[k]);
    const int n = static_cast<int>(flat.size()) - p - 1;
    const double W = 1 + U(rng);
    std::vector<V3> cp;  // C(u) = (W u, y(u), z(u)): x linear in u (poles at the Greville abscissae)
    for (int i = 0; i < n; ++i) {
      double g = 0;
      for (int k = 1; k <= p; ++k) g += flat[static_cast<std::size_t>(i + k)];
      g /= p;
      cp.push_back({W * g, 0.15 * N(rng), 0.4 * N(rng)});
    }
    TColgp_Array1OfPnt CP(1, n);
    for (int i = 0; i < n; ++i) CP.SetValue(i + 1, toPnt(cp[static_cast<std::size_t>(i)]));
    TColStd_Array1OfReal CK(1, static_cast<int>(ku.size()));
    TColStd_Array1OfInteger CM(1, static_cast<int>(ku.size()));
    for (std::size_t k = 0; k < ku.size(); ++k) {
      CK.SetValue(static_cast<int>(k) + 1, ku[k]);
      CM.SetValue(static_cast<int>(k) + 1, mu[k]);
    }
    const Handle(Geom_BSplineCurve) C = new Geom_BSplineCurve(CP, CK, CM, p);
    const auto Cv = [&](double u) { return fromPnt(C->Value(u)); };
    const double Ly = 0.5 + U(rng);
    const V3 d{0.3 * N(rng), Ly, 0.3 * N(rng)};
    // The plane through C(u*) containing d.
    const double ustar = (mode & 1) ? interior[rng() % interior.size()] : 0.1 + 0.8 * U(rng);
    if (!(mode & 1) && std::any_of(interior.begin(), interior.end(), [&](double k) { return std::fabs(k - ustar) < 0.01; }))
      continue;
    const V3 w{N(rng), N(rng), N(rng)};
    const V3 nrm = unit(cross(d, w));
    const V3 O = Cv(ustar);
    const auto phi = [&](double u) { return dot(nrm, sub(Cv(u), O)); };
    // Roots of phi on [0, 1] by dense sampling and bisection (the spline's own evaluation).
    std::vector<double> roots;
    const int M = 4000;
    bool ok = true;
    double prev = phi(0);
    for (int k = 1; k <= M && ok; ++k) {
      const double u0 = (k - 1.0) / M, u1 = static_cast<double>(k) / M;
      double f1 = phi(u1);
      if (std::fabs(u1 - ustar) < 0.5 / M) f1 = phi(u1);
      if (prev == 0 || (prev < 0) != (f1 < 0)) {
        double lo = u0, hi = u1, flo = prev;
        if (prev == 0) hi = u0;
        for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
          const double mid = 0.5 * (lo + hi), fm = phi(mid);
          if ((fm < 0) == (flo < 0)) {
            lo = mid;
            flo = fm;
          } else {
            hi = mid;
          }
        }
        const double r = std::fabs(0.5 * (lo + hi) - ustar) < 1e-9 ? ustar : 0.5 * (lo + hi);
        if (roots.empty() || std::fabs(r - roots.back()) > 1e-9) roots.push_back(r);
      }
      prev = f1;
    }
    // The ruling through u* itself (phi = 0 exactly there).
    if (std::none_of(roots.begin(), roots.end(), [&](double r) { return std::fabs(r - ustar) < 1e-9; })) {
      roots.push_back(ustar);
      std::sort(roots.begin(), roots.end());
    }
    // Transversal, away from the face's ends, apart from each other.
    std::vector<double> sins;
    for (std::size_t k = 0; k < roots.size() && ok; ++k) {
      const double r = roots[k];
      if (r < 0.02 || r > 0.98) ok = false;
      if (k > 0 && r - roots[k - 1] < 0.03) ok = false;
      gp_Pnt P;
      gp_Vec D1;
      C->D1(r, P, D1);
      const V3 nA = unit(cross({D1.X(), D1.Y(), D1.Z()}, d));
      const double s = norm(cross(nA, nrm));
      if (s < 0.25) ok = false;
      sins.push_back(s);
    }
    // A knot-line case must not have another root in a span next to the knot's (keeps the line
    // along the knot the only one there? no: any other root is fine, it is a ruling too).
    if (!ok || roots.size() > 6) continue;

    // Surface A: poles C_i + v_j d, degree 1 in v; v knots inserted (exactly) at random.
    std::vector<V3> poles;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < 2; ++j) poles.push_back(add(cp[static_cast<std::size_t>(i)], mul(j, d)));
    Handle(Geom_BSplineSurface) A = makeSurface(p, 1, poles, {}, n, 2, ku, mu, {0.0, 1.0}, {2, 2});
    const int vknots = static_cast<int>(rng() % 4);
    for (double v : drawValues(rng, vknots, 0, 1, 0.08)) A->InsertVKnot(v, 1, 1e-15);
    if (rng() % 3 == 0) A->IncreaseDegree(p, 2);

    // Surface B: the plane O + s e1 + t e2, e2 along d, s = 0 the ruling through u*.
    const V3 e2 = unit(d), e1 = cross(nrm, e2);
    double s0 = INFINITY, s1 = -INFINITY, t0 = INFINITY, t1 = -INFINITY;
    for (const V3& q : poles) {
      s0 = std::min(s0, dot(sub(q, O), e1));
      s1 = std::max(s1, dot(sub(q, O), e1));
      t0 = std::min(t0, dot(sub(q, O), e2));
      t1 = std::max(t1, dot(sub(q, O), e2));
    }
    s0 -= 0.1 + 0.2 * U(rng);
    s1 += 0.1 + 0.2 * U(rng);
    t0 -= 0.1 + 0.2 * U(rng);
    t1 += 0.1 + 0.2 * U(rng);
    std::vector<V3> bp;
    for (double s : {s0, s1})
      for (double t : {t0, t1}) bp.push_back(add(O, add(mul(s, e1), mul(t, e2))));
    Handle(Geom_BSplineSurface) B = makeSurface(1, 1, bp, {}, 2, 2, {s0, s1}, {2, 2}, {t0, t1}, {2, 2});
    const int bdeg = static_cast<int>(rng() % 3);
    if (bdeg > 0) B->IncreaseDegree(1 + bdeg, 1 + static_cast<int>(rng() % 2));
    std::vector<double> sk = drawValues(rng, static_cast<int>(rng() % 3), s0, s1, 0.05 * (s1 - s0),
                                        (mode & 2) ? std::vector<double>{0.0} : std::vector<double>{});
    if (!(mode & 2)) std::erase_if(sk, [&](double s) { return std::fabs(s) < 0.01; });
    for (double s : sk) B->InsertUKnot(s, 1, 1e-15);
    for (double t : drawValues(rng, static_cast<int>(rng() % 3), t0, t1, 0.05 * (t1 - t0))) B->InsertVKnot(t, 1, 1e-15);

    rc.motion = randomMotion(rng, 2.0);
    rc.inverse = rc.motion.Inverted();
    A->Transform(rc.motion);
    B->Transform(rc.motion);
    rc.a = A;
    rc.b = B;
    rc.d = d;
    rc.lineStart.clear();
    for (double r : roots) rc.lineStart.push_back(Cv(r));
    rc.sinAngle = sins;
    char buf[200];
    std::snprintf(buf, sizeof buf, "degree %d, %d spans, u*=%.4f%s, %zu rulings, %d v knots, plane knots %zu%s", p, spans,
                  ustar, (mode & 1) ? " (a knot)" : "", roots.size(), vknots, sk.size(), (mode & 2) ? " (one on the ruling)" : "");
    rc.what = buf;
    return true;
  }
  return false;
}

void checkRulings(const char* family, const std::vector<int>& modes, double tol) {
  const unsigned count = envUnsigned("ZT_BSPLINE_SEEDS", 24), first = envUnsigned("ZT_BSPLINE_SEED", 1);
  Tally tally;
  for (unsigned seed = first; seed < first + count; ++seed) {
    const int mode = modes[seed % modes.size()];
    RulingCase rc;
    ASSERT_TRUE(makeRulingCase(seed, mode, rc)) << "seed " << seed;
    SCOPED_TRACE(std::string(family) + " seed " + std::to_string(seed) + ": " + rc.what);
    const FailureWatch watch;
    // The ruling on one face's knot line only (on one patch's edge, inside the other patch) is
    // beyond the engine (see the note at the top): always so on the plane's knot line (mode 2),
    // in 3 of 20 seeds on the cylinder's (mode 1, seeds 25-84); a smaller budget; complete must be
    // right, incomplete is counted. On both faces' knot lines (mode 3) it must be complete.
    const bool limit = mode == 1 || mode == 2;
    const PairRun run = runPair(rc.a, rc.b, std::string(family) + "_" + std::to_string(seed), tol, limit ? kLimitBudget : kBudget);
    ++tally.runs;
    tally.seconds += run.seconds;
    tally.patchPairs += run.patchPairs;
    ASSERT_TRUE(run.candidate);
    const batch::FacePairRecord& rec = run.rec;
    if (limit) {
      ++tally.limited;
      if (rec.status != "complete") {
        ++tally.limitedIncomplete;
        SurfaceJudge ja(rc.a), jb(rc.b);
        verticesOffSurfaces(rec, ja, jb, tol);
        if (verbose()) std::printf("[bspline] %s seed %u (known limit): %s -> %s\n", family, seed, rc.what.c_str(), describe(rec).c_str());
        continue;
      }
    }
    EXPECT_EQ(rec.status, "complete") << rec.error;
    EXPECT_EQ(rec.curves.size(), rc.lineStart.size()) << describe(rec);
    const double trueLength = norm(rc.d);
    std::vector<int> hits(rc.lineStart.size(), 0);
    for (const IntersectionCurve& c : rec.curves) {
      EXPECT_FALSE(c.closed) << "a ruling came out closed: " << describe(rec);
      if (c.points.empty()) continue;
      // Which ruling: the one nearest to the curve's middle vertex.
      const V3 mid = toLocal(rc.inverse, c.points[c.points.size() / 2]);
      std::size_t best = 0;
      double bestD = INFINITY;
      const V3 e = unit(rc.d);
      const auto lineDist = [&](const V3& x, std::size_t r) {
        const V3 q = sub(x, rc.lineStart[r]);
        return norm(sub(q, mul(dot(q, e), e)));
      };
      for (std::size_t r = 0; r < rc.lineStart.size(); ++r)
        if (lineDist(mid, r) < bestD) {
          bestD = lineDist(mid, r);
          best = r;
        }
      ++hits[best];
      // On the ruling (a point within tol of both surfaces is within tol / sin(angle) of their line),
      // monotone along it, the ruling's length.
      const double near = 2 * tol / rc.sinAngle[best];
      double worst = 0, back = 0;
      const double sign = dot(sub(toLocal(rc.inverse, c.points.back()), toLocal(rc.inverse, c.points.front())), e) >= 0 ? 1 : -1;
      double prevLam = 0;
      for (std::size_t k = 0; k < c.points.size(); ++k) {
        const V3 x = toLocal(rc.inverse, c.points[k]);
        worst = std::max(worst, lineDist(x, best));
        const double lam = dot(sub(x, rc.lineStart[best]), e);
        if (k > 0) back = std::max(back, -sign * (lam - prevLam));
        prevLam = lam;
      }
      EXPECT_LT(worst, near) << "a vertex off ruling " << best;
      EXPECT_LT(back, tol) << "vertex order goes back along ruling " << best << " (traced there and back)";
      EXPECT_NEAR(polyLength(c), trueLength, 20 * tol) << "ruling " << best << ": " << describe(rec);
      // A straight line: its vertices are where the pieces meet (patch edges) and the trace's
      // steps; a few per patch pair it crosses is what it needs, not thousands.
      EXPECT_LE(c.points.size(), 20 * (run.patchesA + run.patchesB) + 50) << "vertex count of ruling " << best;
      ASSERT_EQ(c.ends.size(), 2u);
      for (const auto& end : c.ends) {
        EXPECT_NE(end, "branch");
        EXPECT_EQ(end.find("patch-boundary"), std::string::npos) << "an unstitched piece end: " << describe(rec);
      }
    }
    for (std::size_t r = 0; r < hits.size(); ++r) EXPECT_EQ(hits[r], 1) << "ruling " << r << ": " << describe(rec);
    SurfaceJudge ja(rc.a), jb(rc.b);
    verticesOffSurfaces(rec, ja, jb, tol);
    if (watch.failed()) ++tally.failed;
    if (verbose() || watch.failed())
      std::printf("[bspline] %s seed %u: %s; %zu x %zu patches, %zu patch pairs, %.3f s -> %s\n", family, seed, rc.what.c_str(),
                  run.patchesA, run.patchesB, run.patchPairs, run.seconds, describe(rec).c_str());
  }
  tally.print(family);
}

TEST(BSplineStitch, KnotLineRulingComesOutOnceAsAnOpenCurve) {
  checkRulings("knot-line", {1, 2, 3}, 1e-6);
}

TEST(BSplineStitch, StraightLineIsTracedOnceNotThereAndBack) {
  checkRulings("straight", {0}, 1e-6);
}

// ---- (b): a small loop across knot lines ---------------------------------------------------------

/// Bernstein coefficients of a polynomial sum_i m[i] x^i of degree n on [0, 1].
std::vector<double> toBernstein(const std::vector<double>& m) {
  const int n = static_cast<int>(m.size()) - 1;
  const auto binom = [](int a, int b) {
    double r = 1;
    for (int k = 1; k <= b; ++k) r = r * (a - b + k) / k;
    return r;
  };
  std::vector<double> b(m.size(), 0);
  for (int k = 0; k <= n; ++k)
    for (int i = 0; i <= k; ++i) b[static_cast<std::size_t>(k)] += binom(k, i) / binom(n, i) * m[static_cast<std::size_t>(i)];
  return b;
}

struct LoopCase {
  Handle(Geom_BSplineSurface) a, b;
  gp_Trsf motion, inverse;
  V3 centre{};             // local (x, y, z) of the loop's centre
  double qa = 0, qb = 0, qc = 0, rho2 = 0;  // the loop: qa dx² + qb dy² + qc dx dy = rho2 (in xy)
  double p = 0, q = 0, h = 0;               // the plane z = h + p x + q y
  double length = 0;
  std::string what;
};

LoopCase makeLoopCase(std::uint64_t seed) {
  std::mt19937_64 rng(seed * 0xD1B54A32D192ED03ull + 5);
  std::uniform_real_distribution<double> U(0, 1);
  LoopCase lc;
  // z = a x² + b y² + c xy on [-X, X] × [-Y, Y] (x = -X + 2X u, y = -Y + 2Y v).
  const double a = 0.5 + 1.5 * U(rng), b = 0.5 + 1.5 * U(rng);
  const double c = (2 * U(rng) - 1) * 1.6 * std::sqrt(a * b);
  const double X = 0.4 + 0.6 * U(rng), Y = 0.4 + 0.6 * U(rng);
  // Polynomial in (u, v): coefficients m[i][j] of u^i v^j.
  double mz[3][3] = {};
  // x = -X + 2X u, y = -Y + 2Y v
  mz[0][0] = a * X * X + b * Y * Y + c * X * Y;
  mz[1][0] = -4 * a * X * X - 2 * c * X * Y;
  mz[2][0] = 4 * a * X * X;
  mz[0][1] = -4 * b * Y * Y - 2 * c * X * Y;
  mz[0][2] = 4 * b * Y * Y;
  mz[1][1] = 4 * c * X * Y;
  // Bernstein in u, then in v.
  double bz[3][3];
  for (int j = 0; j < 3; ++j) {
    const auto col = toBernstein({mz[0][j], mz[1][j], mz[2][j]});
    for (int i = 0; i < 3; ++i) bz[i][j] = col[static_cast<std::size_t>(i)];
  }
  for (int i = 0; i < 3; ++i) {
    const auto row = toBernstein({bz[i][0], bz[i][1], bz[i][2]});
    for (int j = 0; j < 3; ++j) bz[i][j] = row[static_cast<std::size_t>(j)];
  }
  std::vector<V3> poles;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) poles.push_back({-X + X * i, -Y + Y * j, bz[i][j]});
  Handle(Geom_BSplineSurface) A = makeSurface(2, 2, poles, {}, 3, 3, {0.0, 1.0}, {3, 3}, {0.0, 1.0}, {3, 3});
  // The loop's centre, and its size (about 0.01 across).
  const double xc = (2 * U(rng) - 1) * 0.5 * X, yc = (2 * U(rng) - 1) * 0.5 * Y;
  const double uc = (xc + X) / (2 * X), vc = (yc + Y) / (2 * Y);
  const double across = 0.008 + 0.006 * U(rng);
  // Plane tangent-parallel at the centre: p, q the gradient there; the loop is Q(d) = rho2.
  lc.p = 2 * a * xc + c * yc;
  lc.q = 2 * b * yc + c * xc;
  lc.qa = a;
  lc.qb = b;
  lc.qc = c;
  const double lmax = 0.5 * (a + b + std::hypot(a - b, c));  // largest eigenvalue of Q
  const double lmin = 0.5 * (a + b - std::hypot(a - b, c));
  // Across its shorter axis the loop is 2 sqrt(rho2 / lmax); set the mean of the two axes.
  const double r = 0.5 * across;
  lc.rho2 = r * r * std::sqrt(lmax * lmin);
  const double zc = a * xc * xc + b * yc * yc + c * xc * yc;
  lc.h = zc + lc.rho2 - lc.p * xc - lc.q * yc;
  lc.centre = {xc, yc, zc + lc.rho2};
  // Knots of A across the loop: at its centre, or within its extent, 1-3 per direction.
  const double extU = std::sqrt(lc.rho2 / lmin) / (2 * X), extV = std::sqrt(lc.rho2 / lmin) / (2 * Y);
  std::vector<double> kuA, kvA;
  const auto knotsAcross = [&](double centre, double ext, std::vector<double>& out) {
    const int n = 1 + static_cast<int>(rng() % 3);
    for (int k = 0; k < n; ++k) {
      double x = (k == 0 && rng() % 2 == 0) ? centre : centre + (2 * U(rng) - 1) * 0.9 * ext;
      if (std::any_of(out.begin(), out.end(), [&](double y) { return std::fabs(x - y) < 0.1 * ext; })) continue;
      out.push_back(x);
    }
    for (double x : drawValues(rng, static_cast<int>(rng() % 3), 0, 1, 0.05))
      if (std::fabs(x - centre) > 2 * ext) out.push_back(x);
  };
  knotsAcross(uc, extU, kuA);
  knotsAcross(vc, extV, kvA);
  for (double k : kuA) A->InsertUKnot(k, 1 + static_cast<int>(rng() % 2), 1e-15);
  for (double k : kvA) A->InsertVKnot(k, 1 + static_cast<int>(rng() % 2), 1e-15);
  // The plane z = h + p x + q y as a B-spline over (x, y) with its own knots through the loop.
  const double bx0 = -X - 0.2, bx1 = X + 0.2, by0 = -Y - 0.2, by1 = Y + 0.2;
  std::vector<V3> bp;
  for (double x : {bx0, bx1})
    for (double y : {by0, by1}) bp.push_back({x, y, lc.h + lc.p * x + lc.q * y});
  Handle(Geom_BSplineSurface) B = makeSurface(1, 1, bp, {}, 2, 2, {bx0, bx1}, {2, 2}, {by0, by1}, {2, 2});
  if (rng() % 2) B->IncreaseDegree(2, 2);
  std::vector<double> ksB, ktB;
  knotsAcross(xc, extU * 2 * X, ksB);
  knotsAcross(yc, extV * 2 * Y, ktB);
  std::erase_if(ksB, [&](double s) { return s <= bx0 + 0.01 || s >= bx1 - 0.01; });
  std::erase_if(ktB, [&](double t) { return t <= by0 + 0.01 || t >= by1 - 0.01; });
  // (the uniform extras above were drawn on [0, 1]: map them into the plane's range)
  for (double& s : ksB)
    if (std::fabs(s - xc) > 2 * extU * 2 * X) s = bx0 + s * (bx1 - bx0);
  for (double& t : ktB)
    if (std::fabs(t - yc) > 2 * extV * 2 * Y) t = by0 + t * (by1 - by0);
  std::sort(ksB.begin(), ksB.end());
  std::sort(ktB.begin(), ktB.end());
  ksB.erase(std::unique(ksB.begin(), ksB.end(), [](double x, double y) { return std::fabs(x - y) < 1e-9; }), ksB.end());
  ktB.erase(std::unique(ktB.begin(), ktB.end(), [](double x, double y) { return std::fabs(x - y) < 1e-9; }), ktB.end());
  for (double k : ksB)
    if (k > bx0 + 0.01 && k < bx1 - 0.01) B->InsertUKnot(k, 1, 1e-15);
  for (double k : ktB)
    if (k > by0 + 0.01 && k < by1 - 0.01) B->InsertVKnot(k, 1, 1e-15);
  // The loop's length: the ellipse Q(d) = rho2 lifted onto the plane, a 20 000-gon.
  const int M = 20000;
  V3 prev{};
  for (int k = 0; k <= M; ++k) {
    const double th = 2 * M_PI * k / M, cs = std::cos(th), sn = std::sin(th);
    const double rr = std::sqrt(lc.rho2 / (a * cs * cs + b * sn * sn + c * cs * sn));
    const double x = xc + rr * cs, y = yc + rr * sn;
    const V3 P{x, y, lc.h + lc.p * x + lc.q * y};
    if (k > 0) lc.length += norm(sub(P, prev));
    prev = P;
  }
  lc.motion = randomMotion(rng, 1.0);
  lc.inverse = lc.motion.Inverted();
  A->Transform(lc.motion);
  B->Transform(lc.motion);
  lc.a = A;
  lc.b = B;
  char buf[200];
  std::snprintf(buf, sizeof buf, "loop %.4f across at (u,v)=(%.4f,%.4f); knots A u %zu v %zu, B s %zu t %zu", across, uc, vc, kuA.size(),
                kvA.size(), ksB.size(), ktB.size());
  lc.what = buf;
  return lc;
}

void checkLoops(double tol) {
  const unsigned count = envUnsigned("ZT_BSPLINE_SEEDS", 24), first = envUnsigned("ZT_BSPLINE_SEED", 1);
  Tally tally;
  const std::string family = "loop-" + std::string(tol < 1e-4 ? "1e-6" : "1e-3");
  for (unsigned seed = first; seed < first + count; ++seed) {
    const LoopCase lc = makeLoopCase(seed);
    SCOPED_TRACE(family + " seed " + std::to_string(seed) + ": " + lc.what);
    const FailureWatch watch;
    const PairRun run = runPair(lc.a, lc.b, family + "_" + std::to_string(seed), tol);
    ++tally.runs;
    tally.seconds += run.seconds;
    tally.patchPairs += run.patchPairs;
    ASSERT_TRUE(run.candidate);
    const batch::FacePairRecord& rec = run.rec;
    if (rec.status != "complete") {
      // The engine may leave a patch pair incomplete (a march stalled at a patch corner): never
      // wrong, but not the answer either; counted, and bounded below.
      ++tally.limitedIncomplete;
      std::printf("[bspline] %s seed %u incomplete: %s -> %s\n", family.c_str(), seed, lc.what.c_str(), describe(rec).c_str());
      SurfaceJudge ja(lc.a), jb(lc.b);
      verticesOffSurfaces(rec, ja, jb, tol);
      continue;
    }
    ASSERT_EQ(rec.curves.size(), 1u) << describe(rec);
    const IntersectionCurve& c = rec.curves[0];
    EXPECT_TRUE(c.closed) << describe(rec);
    // Winding: the angle about the centre (in the xy of the construction: the loop is an ellipse
    // centred there, so the angle is monotone along it) turns one way, once.
    const std::size_t n = c.points.size();
    std::vector<double> steps, radius;
    double turn = 0, against = 0;
    std::size_t againstAt = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const V3 x = toLocal(lc.inverse, c.points[k]), y = toLocal(lc.inverse, c.points[(k + 1) % n]);
      double dth = std::atan2(y[1] - lc.centre[1], y[0] - lc.centre[0]) - std::atan2(x[1] - lc.centre[1], x[0] - lc.centre[0]);
      while (dth > M_PI) dth -= 2 * M_PI;
      while (dth < -M_PI) dth += 2 * M_PI;
      if (k + 1 < n || c.closed) turn += dth;
      steps.push_back(dth);
      radius.push_back(std::hypot(x[0] - lc.centre[0], x[1] - lc.centre[1]));
    }
    const double sign = turn >= 0 ? 1 : -1;
    for (std::size_t k = 0; k + (c.closed ? 0 : 1) < n; ++k) {
      // Backwards along the loop, in 3D (about the angle times the distance from the centre).
      const double back = -sign * steps[k] * radius[k];
      if (back > against) {
        against = back;
        againstAt = k;
      }
    }
    if (c.closed) {
      EXPECT_NEAR(std::fabs(turn), 2 * M_PI, 1e-6) << "the loop does not wind once around its centre";
    }
    // Two pieces meet at a knot line within the junction distance (2 tol): no step goes back by more.
    EXPECT_LT(against, 2 * tol) << "vertex order turns back at vertex " << againstAt << " of " << n << " (a jump across the loop)";
    if (std::getenv("ZT_BSPLINE_DUMP"))
      for (std::size_t k = (againstAt > 6 ? againstAt - 6 : 0); k < std::min(n, againstAt + 6); ++k) {
        const V3 x = toLocal(lc.inverse, c.points[k]);
        std::printf("   v%zu th %.9f r %.9g  uv (%.9g %.9g) st (%.9g %.9g)\n", k, std::atan2(x[1] - lc.centre[1], x[0] - lc.centre[0]),
                    std::hypot(x[0] - lc.centre[0], x[1] - lc.centre[1]), c.uvA[k][0], c.uvA[k][1], c.stB[k][0], c.stB[k][1]);
      }
    EXPECT_NEAR(polyLength(c), lc.length, std::max(1e-4 * lc.length, 10 * tol)) << describe(rec);
    SurfaceJudge ja(lc.a), jb(lc.b);
    verticesOffSurfaces(rec, ja, jb, tol);
    if (watch.failed()) ++tally.failed;
    if (verbose() || watch.failed())
      std::printf("[bspline] %s seed %u: %s; %zu x %zu patches, %zu patch pairs, %.3f s, true length %.6g -> %s\n", family.c_str(), seed,
                  lc.what.c_str(), run.patchesA, run.patchesB, run.patchPairs, run.seconds, lc.length, describe(rec).c_str());
  }
  tally.print(family.c_str());
  // At 1e-6 the engine finishes every patch pair. At 1e-3 (the loop only ten tolerances across)
  // a march from a point where the loop touches a patch pair's corner or edge within the
  // tolerance stalls ("step below the resolution limit") and that pair is incomplete: the
  // engine's limit (core/src/trace), counted and bounded here; a complete answer must be right.
  const int allowed = tol < 1e-4 ? std::max(1, tally.runs / 20) : std::max(1, tally.runs / 2);
  EXPECT_LE(tally.limitedIncomplete, allowed) << "too many loops incomplete";
}

TEST(BSplineStitch, SmallLoopAcrossKnotLinesAtTolerance1em3) { checkLoops(1e-3); }
TEST(BSplineStitch, SmallLoopAcrossKnotLinesAtTolerance1em6) { checkLoops(1e-6); }

// ---- (d): perpendicular cylinders as multi-span B-spline faces ------------------------------

/// A full circle of radius r in the (x, z) plane, angle θ from +x towards +z, as a rational
/// quadratic B-spline: spans between the given angles (θ0 < ... < θ0 + 2π, each at most 120°),
/// double knots at the span ends, knot values the angles. Poles (x, z), weights.
void circleSpline(double r, const std::vector<double>& angles, std::vector<std::array<double, 2>>& poles,
                  std::vector<double>& weights, std::vector<double>& knots, std::vector<int>& mults, bool closed) {
  poles.clear();
  weights.clear();
  knots = angles;
  mults.assign(angles.size(), 2);
  mults.front() = mults.back() = 3;
  for (std::size_t k = 0; k + 1 < angles.size(); ++k) {
    const double a0 = angles[k], a1 = angles[k + 1], h = 0.5 * (a1 - a0), m = 0.5 * (a0 + a1);
    if (k == 0) {
      poles.push_back({r * std::cos(a0), r * std::sin(a0)});
      weights.push_back(1);
    }
    poles.push_back({r * std::cos(m) / std::cos(h), r * std::sin(m) / std::cos(h)});
    weights.push_back(std::cos(h));
    if (closed && k + 2 == angles.size()) {  // the last pole is the first one (exactly: the seam closes)
      poles.push_back(poles.front());
    } else {
      poles.push_back({r * std::cos(a1), r * std::sin(a1)});
    }
    weights.push_back(1);
  }
}

struct SteinmetzCase {
  Handle(Geom_BSplineSurface) a, b;
  gp_Trsf motion, inverse;
  double r = 1, ellipse = 0;
  bool singularOnKnot = false;  ///< a knot line of either face passes through a singular point
  std::string what;
};

/// Cylinder about the y axis (A: (r cos θ, y, r sin θ)) or the x axis (B: (x, r cos θ, r sin θ)).
/// `range` empty: the full circle, seam at a random angle; else the arc θ in [range[0], range[1]].
Handle(Geom_BSplineSurface) cylinderSpline(std::mt19937_64& rng, double r, bool alongY, std::string& what, bool& singularOnKnot,
                                           const std::vector<double>& range = {}) {
  std::uniform_real_distribution<double> U(0, 1);
  // Span ends: a seam at a random angle (one in six at a singular point), span ends through the
  // singular points θ = π/2, 3π/2 one in three.
  const bool full = range.empty();
  const double seam = !full ? range[0] : rng() % 6 == 0 ? (rng() % 2 ? M_PI / 2 : 1.5 * M_PI) : 2 * M_PI * U(rng);
  const double span = full ? 2 * M_PI : range[1] - range[0];
  std::vector<double> angles{seam, seam + span};
  if (rng() % 3 == 0)
    for (double s : {M_PI / 2, 1.5 * M_PI}) {
      double a = s;
      while (a <= seam + 1e-9) a += 2 * M_PI;
      if (a < seam + span - 1e-9) angles.push_back(a);
    }
  const int extra = static_cast<int>(rng() % 4);
  for (int k = 0; k < extra; ++k) angles.push_back(seam + span * U(rng));
  std::sort(angles.begin(), angles.end());
  angles.erase(std::unique(angles.begin(), angles.end(), [](double x, double y) { return y - x < 0.05; }), angles.end());
  if (angles.back() < seam + span) angles.back() = seam + span;
  // At most 120° per span (split the long ones in the middle).
  for (std::size_t k = 0; k + 1 < angles.size();)
    if (angles[k + 1] - angles[k] > 2 * M_PI / 3) angles.insert(angles.begin() + static_cast<std::ptrdiff_t>(k) + 1, 0.5 * (angles[k] + angles[k + 1]));
    else ++k;
  std::vector<std::array<double, 2>> cp;
  std::vector<double> w, ku;
  std::vector<int> mu;
  circleSpline(r, angles, cp, w, ku, mu, full);
  const double L0 = -(1.2 + 0.8 * U(rng)) * r, L1 = (1.2 + 0.8 * U(rng)) * r;
  std::vector<V3> poles;
  std::vector<double> weights;
  for (std::size_t i = 0; i < cp.size(); ++i)
    for (double y : {L0, L1}) {
      poles.push_back(alongY ? V3{cp[i][0], y, cp[i][1]} : V3{y, cp[i][0], cp[i][1]});
      weights.push_back(w[i]);
    }
  Handle(Geom_BSplineSurface) S =
      makeSurface(2, 1, poles, weights, static_cast<int>(cp.size()), 2, ku, mu, {L0, L1}, {2, 2});
  // Knots inserted at random angles (inside spans: the parameter is not the angle there, the
  // surface is the same), and along the axis, one in four through the singular points' y = 0.
  const int ins = static_cast<int>(rng() % 3);
  for (int k = 0; k < ins; ++k) {
    const double t = angles.front() + (angles.back() - angles.front()) * U(rng);
    if (std::none_of(angles.begin(), angles.end(), [&](double x) { return std::fabs(x - t) < 0.03; })) S->InsertUKnot(t, 1, 1e-15);
  }
  std::vector<double> kv = drawValues(rng, static_cast<int>(rng() % 3), L0, L1, 0.1 * r);
  if (rng() % 4 == 0 && std::none_of(kv.begin(), kv.end(), [](double y) { return std::fabs(y) < 0.1; })) kv.push_back(0.0);
  for (double y : kv) S->InsertVKnot(y, 1, 1e-15);
  // A knot line through a singular point: a span end at θ = π/2 or 3π/2, or the axial knot y = 0.
  singularOnKnot = std::any_of(kv.begin(), kv.end(), [](double y) { return y == 0.0; });
  for (double a : angles) {
    const double q = std::fmod(a, M_PI);
    if (std::fabs(q - M_PI / 2) < 1e-12) singularOnKnot = true;
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s: %s %.3f, %zu spans, %d inserted, %zu axial knots", alongY ? "A" : "B", full ? "seam" : "from", seam,
                angles.size() - 1, ins, kv.size());
  what = buf;
  return S;
}

SteinmetzCase makeSteinmetzCase(std::uint64_t seed) {
  std::mt19937_64 rng(seed * 0xA24BAED4963EE407ull + 11);
  std::uniform_real_distribution<double> U(0, 1);
  SteinmetzCase sc;
  sc.r = 0.5 + U(rng);
  std::string wa, wb;
  bool ka = false, kb = false;
  Handle(Geom_BSplineSurface) A = cylinderSpline(rng, sc.r, true, wa, ka), B = cylinderSpline(rng, sc.r, false, wb, kb);
  sc.singularOnKnot = ka || kb;
  // Half an ellipse with semi-axes r√2 and r: (r cos θ, r cos θ, r sin θ), θ in [π/2, 3π/2].
  const int M = 40000;
  V3 prev{};
  for (int k = 0; k <= M; ++k) {
    const double th = M_PI / 2 + M_PI * k / M;
    const V3 P{sc.r * std::cos(th), sc.r * std::cos(th), sc.r * std::sin(th)};
    if (k > 0) sc.ellipse += norm(sub(P, prev));
    prev = P;
  }
  sc.motion = randomMotion(rng, 1.0);
  sc.inverse = sc.motion.Inverted();
  A->Transform(sc.motion);
  B->Transform(sc.motion);
  sc.a = A;
  sc.b = B;
  sc.what = "r=" + std::to_string(sc.r) + "; " + wa + "; " + wb;
  return sc;
}

TEST(BSplineStitch, PerpendicularCylindersAreFourBranchesBetweenTwoBranchPoints) {
  const unsigned count = envUnsigned("ZT_BSPLINE_SEEDS", 24), first = envUnsigned("ZT_BSPLINE_SEED", 1);
  Tally tally;
  const double tol = 1e-6;
  for (unsigned seed = first; seed < first + count; ++seed) {
    const SteinmetzCase sc = makeSteinmetzCase(seed);
    SCOPED_TRACE("steinmetz seed " + std::to_string(seed) + ": " + sc.what);
    const FailureWatch watch;
    // A singular point on a knot line (on a patch pair's edge or corner) is beyond the engine
    // within its default budget (see the note at the top): a smaller budget, and such a pair may
    // end incomplete (counted); its curves must still be the four arcs.
    const PairRun run = runPair(sc.a, sc.b, "steinmetz_" + std::to_string(seed), tol, kSingularBudget);
    ++tally.runs;
    tally.seconds += run.seconds;
    tally.patchPairs += run.patchPairs;
    ASSERT_TRUE(run.candidate);
    const batch::FacePairRecord& rec = run.rec;
    if (sc.singularOnKnot) ++tally.limited;
    if (rec.status != "complete") {
      ++tally.limitedIncomplete;
      std::printf("[bspline] steinmetz seed %u incomplete (%s): %s\n", seed, sc.singularOnKnot ? "a singular point on a knot line" : "singular points inside the patches", rec.error.c_str());
    }
    EXPECT_EQ(rec.curves.size(), 4u) << describe(rec);
    const V3 top{0, 0, sc.r}, bottom{0, 0, -sc.r};
    double total = 0;
    for (const IntersectionCurve& c : rec.curves) {
      EXPECT_FALSE(c.closed) << describe(rec);
      if (c.points.empty()) continue;
      total += polyLength(c);
      EXPECT_NEAR(polyLength(c), sc.ellipse, 1e-4 * sc.ellipse) << "an arc is not half an ellipse: " << describe(rec);
      ASSERT_EQ(c.ends.size(), 2u);
      EXPECT_EQ(c.ends[0], "branch") << describe(rec);
      EXPECT_EQ(c.ends[1], "branch") << describe(rec);
      // From one tangency point to the other, on both cylinders (analytic), on one of the planes x = ±y.
      const V3 f = toLocal(sc.inverse, c.points.front()), b = toLocal(sc.inverse, c.points.back());
      const double ends = std::min(std::max(norm(sub(f, top)), norm(sub(b, bottom))), std::max(norm(sub(f, bottom)), norm(sub(b, top))));
      EXPECT_LT(ends, 1e-3 * sc.r) << "an arc does not run between the two singular points";
      double worst = 0;
      for (const Point3& p : c.points) {
        const V3 x = toLocal(sc.inverse, p);
        worst = std::max({worst, std::fabs(std::hypot(x[0], x[2]) - sc.r), std::fabs(std::hypot(x[1], x[2]) - sc.r)});
      }
      EXPECT_LT(worst, 1.01 * tol) << "a vertex off a cylinder";
    }
    EXPECT_NEAR(total, 4 * sc.ellipse, 4e-4 * sc.ellipse);
    SurfaceJudge ja(sc.a), jb(sc.b);
    verticesOffSurfaces(rec, ja, jb, tol);
    if (watch.failed()) ++tally.failed;
    if (verbose() || watch.failed())
      std::printf("[bspline] steinmetz seed %u: %s; %zu x %zu patches, %zu patch pairs, %.3f s -> %s\n", seed, sc.what.c_str(),
                  run.patchesA, run.patchesB, run.patchPairs, run.seconds, describe(rec).c_str());
  }
  std::printf("[bspline] steinmetz  %d face pairs, %d failed, %zu patch pairs, %.2f s; %d with a singular point on a knot line; %d incomplete\n",
              tally.runs, tally.failed, tally.patchPairs, tally.seconds, tally.limited, tally.limitedIncomplete);
  // The engine's singular points (tangency of the two cylinders) are its own limit, not the
  // stitch's: an incomplete face pair is counted (its curves are checked all the same), and bounded.
  EXPECT_LE(tally.limitedIncomplete, tally.runs / 4) << "more than a quarter of the face pairs incomplete";
}

// (d) on open faces: two cylinder pieces, θ in [α0, α1] and [β0, β1] around π/2 (random, each
// 30°-80° either side), so one singular point z = r: four arcs from it to the faces' edges, each
// `branch` at that end only, their lengths ∫ r sqrt(2 sin²θ + cos²θ) dθ over the ranges where the
// arc lies on both faces (ellipse x = y: θ = φ; ellipse x = −y: φ = π − θ).
TEST(BSplineStitch, PerpendicularCylinderPiecesAreFourBranchesFromOneBranchPoint) {
  const unsigned count = envUnsigned("ZT_BSPLINE_SEEDS", 24), first = envUnsigned("ZT_BSPLINE_SEED", 1);
  const double tol = 1e-6;
  int runs = 0, failed = 0, incomplete = 0, onKnot = 0;
  double seconds = 0;
  for (unsigned seed = first; seed < first + count; ++seed) {
    std::mt19937_64 rng(seed * 0x9FB21C651E98DF25ull + 3);
    std::uniform_real_distribution<double> U(0, 1);
    const double r = 0.5 + U(rng);
    const double deg = M_PI / 180;
    const std::vector<double> ra{M_PI / 2 - (30 + 50 * U(rng)) * deg, M_PI / 2 + (30 + 50 * U(rng)) * deg};
    const std::vector<double> rb{M_PI / 2 - (30 + 50 * U(rng)) * deg, M_PI / 2 + (30 + 50 * U(rng)) * deg};
    std::string wa, wb;
    bool ka = false, kb = false;
    Handle(Geom_BSplineSurface) A = cylinderSpline(rng, r, true, wa, ka, ra), B = cylinderSpline(rng, r, false, wb, kb, rb);
    const auto arc = [&](double t0, double t1) {  // the arc length over θ in [t0, t1] (Simpson, 2000 steps)
      const int M = 2000;
      double sum = 0;
      for (int k = 0; k <= M; ++k) {
        const double t = t0 + (t1 - t0) * k / M, f = r * std::sqrt(2 * std::sin(t) * std::sin(t) + std::cos(t) * std::cos(t));
        sum += f * (k == 0 || k == M ? 1 : (k % 2 ? 4 : 2));
      }
      return sum * (t1 - t0) / (3 * M);
    };
    std::vector<double> truth{arc(M_PI / 2, std::min(ra[1], rb[1])), arc(std::max(ra[0], rb[0]), M_PI / 2),
                              arc(M_PI / 2, std::min(ra[1], M_PI - rb[0])), arc(std::max(ra[0], M_PI - rb[1]), M_PI / 2)};
    std::sort(truth.begin(), truth.end());
    const gp_Trsf T = randomMotion(rng, 1.0), inv = T.Inverted();
    A->Transform(T);
    B->Transform(T);
    const std::string what = "r=" + std::to_string(r) + "; " + wa + "; " + wb;
    SCOPED_TRACE("steinmetz-open seed " + std::to_string(seed) + ": " + what);
    const FailureWatch watch;
    const PairRun run = runPair(A, B, "steinmetz_open_" + std::to_string(seed), tol, kSingularBudget);
    ++runs;
    seconds += run.seconds;
    onKnot += ka || kb;
    ASSERT_TRUE(run.candidate);
    const batch::FacePairRecord& rec = run.rec;
    if (rec.status != "complete") {
      ++incomplete;
      std::printf("[bspline] steinmetz-open seed %u incomplete: %s\n", seed, rec.error.c_str());
    }
    ASSERT_EQ(rec.curves.size(), 4u) << describe(rec);
    std::vector<double> lengths;
    for (const IntersectionCurve& c : rec.curves) {
      EXPECT_FALSE(c.closed);
      lengths.push_back(polyLength(c));
      ASSERT_EQ(c.ends.size(), 2u);
      EXPECT_EQ((c.ends[0] == "branch") + (c.ends[1] == "branch"), 1) << "one end at the singular point: " << describe(rec);
      const V3 atBranch = toLocal(inv, c.ends[0] == "branch" ? c.points.front() : c.points.back());
      EXPECT_LT(norm(sub(atBranch, V3{0, 0, r})), 1e-3 * r) << "the branch end is not the singular point";
      double worst = 0;
      for (const Point3& p : c.points) {
        const V3 x = toLocal(inv, p);
        worst = std::max({worst, std::fabs(std::hypot(x[0], x[2]) - r), std::fabs(std::hypot(x[1], x[2]) - r)});
      }
      EXPECT_LT(worst, 1.01 * tol) << "a vertex off a cylinder";
    }
    std::sort(lengths.begin(), lengths.end());
    for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(lengths[k], truth[k], 1e-4 * truth[k] + 10 * tol) << "arc " << k << ": " << describe(rec);
    SurfaceJudge ja(A), jb(B);
    verticesOffSurfaces(rec, ja, jb, tol);
    if (watch.failed()) ++failed;
    if (verbose() || watch.failed())
      std::printf("[bspline] steinmetz-open seed %u: %s; %zu x %zu patches, %zu patch pairs, %.3f s -> %s\n", seed, what.c_str(), run.patchesA,
                  run.patchesB, run.patchPairs, run.seconds, describe(rec).c_str());
  }
  std::printf("[bspline] steinmetz-open %d face pairs, %d failed, %.2f s; %d with the singular point on a knot line; %d incomplete\n", runs,
              failed, seconds, onKnot, incomplete);
  EXPECT_LE(incomplete, runs / 4) << "more than a quarter of the face pairs incomplete";
}

}  // namespace
