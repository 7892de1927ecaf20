// Random parts (tests/support/brep_generator.hpp: OCCT-built solids with holes, slots, pockets,
// grooves, bosses, fillets and chamfers, 10-400 mm) against copies of themselves moved by random
// rigid motions, at the absolute tolerance 1e-6:
//  - every face converts, every face pair finishes within its limits (complete, or incomplete
//    with its reason; never an error), the job's exit status says which;
//  - ours against BRepAlgoAPI_Section, with OCCT as the judge: every vertex of ours within
//    10 tol of the Section's edges or, where the Section has no edge, within tol of both of its
//    record's trimmed faces (projection onto each surface, OCCT's face classifier in every
//    periodic representative: section_support.hpp); every point of the Section's edges, moved
//    onto the true intersection of its two faces, within 10 tol of ours wherever that point lies
//    on both trimmed faces (unless the job left a pair incomplete: then counted and printed).
//    Points near curve ends are bounded loosely: the two answers cut a curve at a trim
//    differently (pcurves against 3D edges), by (trim band) / sin(angle) where it leaves a face
//    at a grazing angle, and an end may be as far off the trimmed face as the file says its
//    trims are from its edges (the faces' edge tolerances; OCCT's fillets reach 0.2 mm).
// ZT_BREP_MODELS (default 4), ZT_BREP_SEED (first seed, default 1), ZT_BREP_VERBOSE=1.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <thread>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include <BRepAdaptor_Curve.hxx>
#include <BRepAlgoAPI_Section.hxx>
#include <BRepBuilderAPI_MakeVertex.hxx>
#include <BRepBuilderAPI_Transform.hxx>
#include <BRepExtrema_DistShapeShape.hxx>
#include <BRep_Tool.hxx>
#include <GCPnts_QuasiUniformDeflection.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPControl_Writer.hxx>
#include <TopoDS_Vertex.hxx>

#include "batch_support.hpp"
#include "section_support.hpp"
#include "support/brep_generator.hpp"
#include "zonotrace/model/occt_access.hpp"

using namespace zonotrace;
using namespace zt_test;

namespace {

unsigned envUnsigned(const char* name, unsigned fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != 0 ? static_cast<unsigned>(std::strtoul(v, nullptr, 10)) : fallback;
}

double dist3(const Point3& a, const Point3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

struct ModelOutcome {
  std::size_t pairs = 0, incomplete = 0, curves = 0, ourPoints = 0, extraOnShapes = 0, sectionPoints = 0, missed = 0;
  double ourSeconds = 0, sectionSeconds = 0, worstOurs = 0, worstTheirs = 0, worstEnd = 0, maxPairSeconds = 0;
  bool skipped = false;  ///< OCCT could not build the part
};

constexpr double kTol = 1e-6;
constexpr double kPairTimeLimit = 10;
// Near a curve end the two answers may differ by (trim band) / sin(angle): loosely bounded.
constexpr double kEndRadius = 2e-3;

ModelOutcome runModel(unsigned seed) {
  ModelOutcome out;
  // The part is built and written in a child process: OCCT's fillet builder can crash on its own
  // input (a null location in ChFi3d_Builder::StartSol, seen once in ~400 parts), and that must not
  // take the test down; such a seed is reported and skipped (it says nothing about our engine).
  const std::string path = scratch("generated_" + std::to_string(seed) + ".step").string();
  const std::string info = path + ".info";
  std::filesystem::remove(path);
  const pid_t child = ::fork();
  if (child == 0) {
    Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));  // the writer's statistics
    PartGenerator gen(seed);
    const GeneratedPart part = gen.make();
    const gp_Trsf T = gen.motion(part.shape);
    std::string steps;
    for (const auto& st : part.steps) steps += (steps.empty() ? "" : ", ") + st;
    std::ofstream(info) << part.size << "\n" << matrixText(T) << "\n" << steps << "\n";
    STEPControl_Writer w;
    w.Transfer(part.shape, STEPControl_AsIs);
    std::_Exit(w.Write(path.c_str()) == IFSelect_RetDone ? 0 : 1);
  }
  int built = 0;
  const auto started = std::chrono::steady_clock::now();
  while (::waitpid(child, &built, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() - started > std::chrono::seconds(120)) {
      ::kill(child, SIGKILL);
      ::waitpid(child, &built, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!WIFEXITED(built) || WEXITSTATUS(built) != 0) {
    std::cout << "seed " << seed << ": OCCT could not build the part (generator "
              << (WIFSIGNALED(built) ? "killed by signal " + std::to_string(WTERMSIG(built)) : std::string("failed"))
              << "), skipped\n";
    out.skipped = true;
    return out;
  }
  GeneratedPart part;
  std::string what, motionText;
  gp_Trsf T;
  {
    std::ifstream in(info);
    in >> part.size;
    in.ignore();
    std::getline(in, motionText);
    std::getline(in, what);
    const model::AffineMap a = model::parseAffineMap(motionText);
    T.SetValues(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[10], a[11]);
  }
  SCOPED_TRACE("seed " + std::to_string(seed) + " (size " + std::to_string(part.size) + " mm: " + what + ")");
  // OCCT's section of what we read back (the same faces our job sees), one thread, timed.
  const model::Model m = model::Model::load(path);
  const auto t0 = std::chrono::steady_clock::now();
  const TopoDS_Shape moved = BRepBuilderAPI_Transform(model::occtShape(m), T, true).Shape();
  BRepAlgoAPI_Section sec(model::occtShape(m), moved, false);
  sec.SetRunParallel(false);
  sec.Approximation(true);
  sec.Build();
  out.sectionSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(sec.IsDone());

  // Ours, in process, on one thread (timed the same way: the file is read by both).
  batch::JobOptions o;
  o.modelA = path;
  o.transformB = model::AffineMap{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) (*o.transformB)[static_cast<std::size_t>(4 * r + c)] = T.Value(r + 1, c + 1);
  o.tolerance = kTol;
  o.pairTimeLimit = kPairTimeLimit;
  o.threads = 1;
  o.progress = batch::ProgressMode::None;
  o.output = scratch("generated_" + std::to_string(seed) + ".jsonl").string();
  std::ostringstream err;
  const auto t1 = std::chrono::steady_clock::now();
  const int status = batch::runJob(o, err);
  out.ourSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  EXPECT_NE(status, 1) << err.str();
  nlohmann::json sum;
  const auto recs = batch::readRecords(o.output, &sum);
  EXPECT_EQ(sum["face_errors_a"].size(), 0u) << sum["face_errors_a"].dump();
  EXPECT_EQ(recs.size(), sum["candidate_face_pairs"].get<std::size_t>());
  std::vector<IntersectionCurve> curves;
  std::vector<std::pair<int, int>> pairOf;
  for (const auto& rj : recs) {
    const batch::FacePairRecord r = batch::recordFromJson(rj);
    ++out.pairs;
    EXPECT_NE(r.status, "error") << "faces " << r.faceA << "," << r.faceB << ": " << r.error;
    if (r.status != "complete") ++out.incomplete;
    // A face pair stops at its limit; the stitch and trim clipping after it are linear in the output.
    out.maxPairSeconds = std::max(out.maxPairSeconds, r.seconds);
    EXPECT_LT(r.seconds, kPairTimeLimit + 5) << "faces " << r.faceA << "," << r.faceB;
    for (const auto& c : r.curves) {
      curves.push_back(c);
      pairOf.emplace_back(r.faceA, r.faceB);
    }
  }
  EXPECT_EQ(status, out.incomplete > 0 ? 2 : 0);
  out.curves = curves.size();

  std::vector<EdgeGeom> sectionEdges;
  std::vector<Point3> ends;
  struct SectionPoint {
    Point3 p;
    TopoDS_Face fa, fb;  ///< the faces of each part the Section's edge lies on
  };
  std::vector<SectionPoint> sectionPoints;
  for (TopExp_Explorer ex(sec.Shape(), TopAbs_EDGE); ex.More(); ex.Next()) {
    const TopoDS_Edge& e = TopoDS::Edge(ex.Current());
    EdgeGeom g;
    g.c = BRep_Tool::Curve(e, g.f, g.l);
    if (g.c.IsNull()) continue;
    TopoDS_Shape fa, fb;
    const bool onFaces = sec.HasAncestorFaceOn1(e, fa) && sec.HasAncestorFaceOn2(e, fb);
    sectionEdges.push_back(g);
    ends.push_back({g.c->Value(g.f).X(), g.c->Value(g.f).Y(), g.c->Value(g.f).Z()});
    ends.push_back({g.c->Value(g.l).X(), g.c->Value(g.l).Y(), g.c->Value(g.l).Z()});
    BRepAdaptor_Curve ac(e);
    GCPnts_QuasiUniformDeflection s(ac, 1e-4 * part.size);
    if (onFaces) {  // (an edge of both parts, where faces touch along an existing edge, has no face pair)
      for (int k = 1; k <= s.NbPoints(); ++k)
        sectionPoints.push_back({{s.Value(k).X(), s.Value(k).Y(), s.Value(k).Z()}, TopoDS::Face(fa), TopoDS::Face(fb)});
      // and evenly in the parameter: a deflection sampling of a straight edge is its two ends only,
      // which lie near the ends of ours even when ours lacks the edge (seed 8, 12 seeds: a 1.1 mm
      // plane x plane edge whose face pair has no curve).
      for (int k = 1; k < 16; ++k) {
        const gp_Pnt q = ac.Value(ac.FirstParameter() + (ac.LastParameter() - ac.FirstParameter()) * k / 16);
        sectionPoints.push_back({{q.X(), q.Y(), q.Z()}, TopoDS::Face(fa), TopoDS::Face(fb)});
      }
    }
  }
  for (const auto& c : curves)
    if (!c.closed && !c.points.empty()) {
      ends.push_back(c.points.front());
      ends.push_back(c.points.back());
    }
  const auto nearEnd = [&](const Point3& p) {
    return std::any_of(ends.begin(), ends.end(), [&](const Point3& e) { return dist3(p, e) < kEndRadius; });
  };
  // Distances to the faces (a point inside a solid is at distance 0 from the solid): to the
  // record's own two faces for ours, to the Section edge's two faces for its points.
  std::vector<TopoDS_Face> movedFaces;
  for (TopExp_Explorer ex(moved, TopAbs_FACE); ex.More(); ex.Next()) movedFaces.push_back(TopoDS::Face(ex.Current()));
  const auto distToPairFaces = [&](const Point3& p, std::pair<int, int> fp) {
    return std::max(distToFace(p, model::occtFace(m, fp.first)), distToFace(p, movedFaces.at(static_cast<std::size_t>(fp.second))));
  };
  const bool verbose = envUnsigned("ZT_BREP_VERBOSE", 0) != 0;
  if (verbose) std::cout << "  zonotrace batch " << path << " --transform-b " << matrixText(T) << "\n";
  // Ours → the Section (or OCCT's distance where the Section has nothing).
  for (std::size_t ci = 0; ci < curves.size(); ++ci) {
    const auto& c = curves[ci];
    const std::size_t step = std::max<std::size_t>(1, c.points.size() / 30);
    for (std::size_t k = 0; k < c.points.size(); k += step) {
      ++out.ourPoints;
      double d = distToEdges(sectionEdges, c.points[k]);
      const bool end = nearEnd(c.points[k]);
      if (d >= 10 * kTol) {
        // On both faces: within tol of both surfaces, and inside both trims (at an end, on the
        // trim within its band, so within a few tol of the trimmed face, or as far as the file
        // says its trims may be from its edges: the faces' edge tolerances).
        const double ds = distToPairFaces(c.points[k], pairOf[ci]);
        const double trimSlack =
            std::max(10 * kTol, std::max(maxEdgeTolerance(model::occtFace(m, pairOf[ci].first)),
                                         maxEdgeTolerance(movedFaces.at(static_cast<std::size_t>(pairOf[ci].second)))));
        if (ds <= (end ? trimSlack : kTol)) {
          ++out.extraOnShapes;
          d = 0;
        } else if (verbose) {
          std::cout << "  seed " << seed << " faces " << pairOf[ci].first << "," << pairOf[ci].second << " vertex " << k
                    << ": " << d << " from the Section, " << ds << " from the pair's faces\n";
        }
      }
      double& w = end ? out.worstEnd : out.worstOurs;
      w = std::max(w, d);
    }
  }
  // The Section → ours: each Section point's foot on the true intersection of its two faces'
  // surfaces, where that foot lies on both trimmed faces, must be within 10 tol of ours.
  for (const auto& sp : sectionPoints) {
    if (distToPolylines(curves, sp.p) < 10 * kTol) continue;
    const Point3 p = footOnIntersection(sp.p, sp.fa, sp.fb);
    const double d = distToPolylines(curves, p);
    if (d < 10 * kTol) continue;
    if (std::max(distToFace(p, sp.fa), distToFace(p, sp.fb)) > kTol) continue;  // not a point of both trimmed faces
    ++out.sectionPoints;
    if (nearEnd(p)) {
      out.worstEnd = std::max(out.worstEnd, d);
      continue;
    }
    ++out.missed;
    out.worstTheirs = std::max(out.worstTheirs, d);
    if (verbose) std::cout << "  seed " << seed << " Section point (" << p[0] << "," << p[1] << "," << p[2] << ") " << d << " from ours\n";
  }
  EXPECT_LT(out.worstOurs, 10 * kTol) << "a vertex of ours is on neither the Section nor both shapes";
  if (out.incomplete == 0) {
    EXPECT_EQ(out.missed, 0u) << "the Section has curve points that ours misses";
  }
  EXPECT_LT(out.worstEnd, kEndRadius);
  // The joined wires against the Section's connected pieces (printed, not asserted: the Section
  // can split a curve at a tangency or miss one, and then its pieces differ from ours).
  const auto [secPieces, secClosed] = components(sec.Shape());
  std::cout << "seed " << seed << ": wires " << sum["wires"]["count"] << " (" << sum["wires"]["closed"] << " closed, "
            << sum["wires"]["junctions"].size() << " junctions, " << sum["wires"]["free_ends"] << " free ends) vs the Section's "
            << secPieces << " connected pieces (" << secClosed << " closed)\n";
  std::cout << "seed " << seed << " [" << what << ", " << part.size << " mm]: " << sum["faces_a"] << " faces, "
            << out.pairs << " face pairs (" << out.incomplete << " incomplete), " << out.curves << " curves; ours "
            << out.ourSeconds << " s (slowest pair " << out.maxPairSeconds << " s) vs Section " << out.sectionSeconds
            << " s; worst ours->Section " << out.worstOurs << " (" << out.extraOnShapes << " of " << out.ourPoints
            << " points only on both shapes), Section points missed " << out.missed << " (worst " << out.worstTheirs
            << "), worst near ends " << out.worstEnd << "\n";
  return out;
}

TEST(GeneratedModels, EveryPairFinishesAndAgreesWithTheSection) {
  const unsigned count = envUnsigned("ZT_BREP_MODELS", 4), first = envUnsigned("ZT_BREP_SEED", 1);
  double ours = 0, theirs = 0;
  std::size_t pairs = 0, incomplete = 0, skipped = 0;
  for (unsigned s = first; s < first + count; ++s) {
    const ModelOutcome o = runModel(s);
    if (o.skipped) {
      ++skipped;
      continue;
    }
    ours += o.ourSeconds;
    theirs += o.sectionSeconds;
    pairs += o.pairs;
    incomplete += o.incomplete;
  }
  EXPECT_LT(skipped, count) << "no generated part could be built";
  std::cout << count << " generated models (" << skipped << " not buildable by OCCT): " << pairs << " face pairs, " << incomplete << " incomplete; ours "
            << ours << " s vs BRepAlgoAPI_Section " << theirs << " s (ratio " << ours / theirs << ")\n";
}

}  // namespace
