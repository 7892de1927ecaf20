// The section as a CAD user wants it (zonotrace/batch/section.hpp):
//  - the join on made-up curves: arcs of a loop in any order and direction are one closed wire,
//    three curves meeting at a point stay three wires at a junction, the join distance is the
//    rule's (not a wider one), edge tolerances widen it, and 200 000 pieces join in linear time;
//  - screw.step against a moved copy, through the command line: its wires against the connected
//    components of OpenCASCADE's BRepAlgoAPI_Section of the same shapes; the .brep and .step files
//    read back with OCCT (BRepTools::Read, STEPControl_Reader): edge and wire counts, every edge
//    within the stated distance of its curve's polyline both ways (dense sampling), consecutive
//    edges sharing their vertices, and (.brep) each edge's pcurves on both faces' surfaces;
//  - an unwritable -o path: one clear error line and exit status 1, before the job runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <random>

#include <BRepAdaptor_Curve.hxx>
#include <BRepAlgoAPI_Section.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepBuilderAPI_MakePolygon.hxx>
#include <BRepGProp.hxx>
#include <BRepBuilderAPI_Transform.hxx>
#include <BRepTools.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <Extrema_LocateExtPC.hxx>
#include <GeomAPI_ProjectPointOnCurve.hxx>
#include <GProp_GProps.hxx>
#include <GeomAdaptor_Curve.hxx>
#include <Geom2d_Curve.hxx>
#include <STEPControl_Reader.hxx>
#include <TopExp.hxx>
#include <TopoDS_Iterator.hxx>
#include <gp_Ax3.hxx>
#include <gp_Pln.hxx>

#include "batch_support.hpp"
#include "section_support.hpp"
#include "zonotrace/batch/section.hpp"
#include "zonotrace/model/occt_access.hpp"

using namespace zonotrace;
using namespace zt_test;

namespace {

constexpr double kTol = 1e-6;

/// A face pair record holding one open curve through `pts` (uv / st copies of x, y: unused by the join).
batch::FacePairRecord recordOf(int fa, int fb, std::vector<Point3> pts, std::string endA = "a:trim", std::string endB = "b:trim") {
  batch::FacePairRecord r;
  r.faceA = fa, r.faceB = fb;
  IntersectionCurve c;
  c.points = std::move(pts);
  for (const auto& p : c.points) c.uvA.push_back({p[0], p[1]}), c.stB.push_back({p[0], p[1]});
  c.ends = {std::move(endA), std::move(endB)};
  r.curves.push_back(std::move(c));
  return r;
}

std::vector<Point3> arc(double a0, double a1, int n) {
  std::vector<Point3> p;
  for (int k = 0; k <= n; ++k) {
    const double a = a0 + (a1 - a0) * k / n;
    p.push_back({std::cos(a), std::sin(a), 0});
  }
  return p;
}

TEST(SectionJoin, ArcsOfALoopInAnyOrderAndDirectionAreOneClosedWire) {
  std::vector<batch::FacePairRecord> recs;
  const int order[6] = {3, 0, 5, 1, 4, 2};
  std::mt19937 rng(3);
  std::normal_distribution<double> gauss;
  const auto jitter = [&](Point3& p) {  // 0.45 tol in a random direction
    const Point3 d{gauss(rng), gauss(rng), gauss(rng)};
    const double n = std::hypot(d[0], d[1], d[2]);
    for (std::size_t i = 0; i < 3; ++i) p[i] += 0.45 * kTol * d[i] / n;
  };
  for (int k : order) {
    auto pts = arc(k * M_PI / 3, (k + 1) * M_PI / 3, 20);
    if (k % 2 == 1) std::reverse(pts.begin(), pts.end());
    // the ends as two neighbouring face pairs find them: within tol of each other, not equal
    jitter(pts.front()), jitter(pts.back());
    recs.push_back(recordOf(0, 10 + k, std::move(pts)));
  }
  const batch::Section s = batch::joinCurves(recs, {kTol, {}, {}});
  ASSERT_EQ(s.wires.size(), 1u);
  EXPECT_TRUE(s.wires[0].closed);
  EXPECT_EQ(s.wires[0].pieces.size(), 6u);
  EXPECT_EQ(s.joins, 6u);
  EXPECT_EQ(s.freeEnds + s.junctions, 0u);
  // End to end: each piece starts where the one before it ends.
  const auto endOf = [&](const batch::WirePiece& p, bool last) {
    const auto& pts = recs[p.record].curves[p.curve].points;
    return (last != p.reversed) ? pts.back() : pts.front();
  };
  const auto& w = s.wires[0].pieces;
  for (std::size_t k = 0; k < w.size(); ++k) {
    const Point3 a = endOf(w[k], true), b = endOf(w[(k + 1) % w.size()], false);
    EXPECT_LT(std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]), 2 * kTol);
  }
  // The wire's vertices are the loop (one lap, each vertex once).
  const auto pts = batch::wirePoints(s, 0, recs);
  EXPECT_EQ(pts.size(), 6u * 20u);
  double L = 0;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const auto& a = pts[k];
    const auto& b = pts[(k + 1) % pts.size()];
    L += std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  }
  EXPECT_NEAR(L, 2 * M_PI, 0.01);
}

TEST(SectionJoin, ThreeCurvesMeetingAtAPointAreAJunctionNotAJoin) {
  std::vector<batch::FacePairRecord> recs;
  for (int k = 0; k < 3; ++k) {
    const double a = 2 * M_PI * k / 3;
    recs.push_back(recordOf(0, k + 1, {{1e-7 * k, 0, 0}, {0.5 * std::cos(a), 0.5 * std::sin(a), 0}, {std::cos(a), std::sin(a), 0}}));
  }
  // and a fourth curve continuing one of them: joined there (two ends), not into the junction
  recs.push_back(recordOf(0, 4, {{1, 0, 0}, {2, 0, 0}}));
  const batch::Section s = batch::joinCurves(recs, {kTol, {}, {}});
  ASSERT_EQ(s.wires.size(), 3u);
  EXPECT_EQ(s.junctions, 1u);
  EXPECT_EQ(s.joins, 1u);
  EXPECT_EQ(s.freeEnds, 3u);
  std::size_t pieces = 0;
  for (const auto& w : s.wires) {
    EXPECT_FALSE(w.closed);
    pieces += w.pieces.size();
    const bool atJunction = s.nodes[static_cast<std::size_t>(w.start)].degree == 3 || s.nodes[static_cast<std::size_t>(w.end)].degree == 3;
    EXPECT_TRUE(atJunction);
  }
  EXPECT_EQ(pieces, 4u);
}

TEST(SectionJoin, LoopsThroughABranchPointAreWiresAtAJunctionAndSliversPassThrough) {
  // A figure eight: two loops from the origin back to it (ends 0.3 tol apart).
  std::vector<batch::FacePairRecord> eight;
  for (double side : {-1.0, 1.0}) {
    auto pts = arc(0, 2 * M_PI, 40);
    for (auto& p : pts) p = {side * (1 - p[0]), p[1], 0};
    pts.back()[2] = 0.3 * kTol;
    eight.push_back(recordOf(0, side < 0 ? 1 : 2, std::move(pts), "branch", "branch"));
  }
  batch::Section s = batch::joinCurves(eight, {kTol, {}, {}});
  EXPECT_EQ(s.junctions, 1u);
  ASSERT_EQ(s.wires.size(), 2u);
  for (const auto& w : s.wires) {
    EXPECT_FALSE(w.closed);
    EXPECT_EQ(w.pieces.size(), 1u);
    EXPECT_EQ(w.start, w.end);
    EXPECT_EQ(s.nodes[static_cast<std::size_t>(w.start)].degree, 4u);
  }
  // A sliver (1e-7 long) where two curves meet: one wire of three pieces through it.
  std::vector<batch::FacePairRecord> chain{recordOf(0, 1, {{0, 0, 0}, {1, 0, 0}}), recordOf(0, 2, {{1, 0, 0}, {1 + 1e-7, 0, 0}}),
                                           recordOf(0, 3, {{1 + 2e-7, 0, 0}, {2, 0, 0}})};
  s = batch::joinCurves(chain, {kTol, {}, {}});
  ASSERT_EQ(s.wires.size(), 1u);
  EXPECT_EQ(s.wires[0].pieces.size(), 3u);
  EXPECT_EQ(s.junctions, 0u);
}

TEST(SectionJoin, EndsJoinWithinTheRulesAndNoFarther) {
  // Two curves along x, the second starting `gap` after the first ends; B's faces 1 and 2 have
  // edges of tolerance `edgeTol`, A's none.
  const auto gapRun = [](double gap, const std::string& label, double edgeTol) {
    std::vector<batch::FacePairRecord> recs{recordOf(0, 1, {{0, 0, 0}, {1, 0, 0}}, "b:trim", label),
                                            recordOf(0, 2, {{1 + gap, 0, 0}, {2, 0, 0}}, label, "b:trim")};
    const batch::Section s = batch::joinCurves(recs, {kTol, {}, {0, edgeTol, edgeTol}});
    // Not joined but within kGapFactor (100) x the first rule's distance: listed as a gap, with its length.
    const double firstRule = 5 * kTol + (label[0] == 'b' ? 4 * edgeTol : 0);
    if (s.wires.size() == 2 && gap < 100 * firstRule) {
      EXPECT_EQ(s.gaps.size(), 1u) << gap;
      if (!s.gaps.empty()) {
        EXPECT_NEAR(s.gaps[0].distance, gap, 1e-12);
      }
    } else {
      EXPECT_TRUE(s.gaps.empty()) << gap;
    }
    EXPECT_EQ(s.freeEnds, 2 * s.wires.size());  // the outer ends, and the two inner ones when not joined
    EXPECT_EQ(s.joins, 2 - s.wires.size());
    return s;
  };
  // First rule, r = 2.5 tol each for ends not on a trim: joined up to 5 tol apart; the second rule
  // is for ends on trims only.
  EXPECT_EQ(gapRun(4.9 * kTol, "interior", 0).wires.size(), 1u);
  EXPECT_EQ(gapRun(5.1 * kTol, "interior", 0).wires.size(), 2u);
  // On face B's trim, whose edges have tolerance 1e-4: first rule up to 5 tol + 2 (1e-4 + 1e-4)...
  batch::Section s = gapRun(5 * kTol + 3.9e-4, "b:trim", 1e-4);
  EXPECT_EQ(s.wires.size(), 1u);
  EXPECT_EQ(s.looseJoins, 0u);
  // ...and the second rule 100 tol beyond, no farther.
  s = gapRun(5 * kTol + 4e-4 + 99 * kTol, "b:trim", 1e-4);
  EXPECT_EQ(s.wires.size(), 1u);
  EXPECT_EQ(s.looseJoins, 1u);
  EXPECT_EQ(gapRun(5 * kTol + 4e-4 + 101 * kTol, "b:trim", 1e-4).wires.size(), 2u);
  // On face A's trim: A's edge tolerances (none here) count, not B's.
  EXPECT_EQ(gapRun(104 * kTol, "a:trim", 1e-4).wires.size(), 1u);
  EXPECT_EQ(gapRun(106 * kTol, "a:trim", 1e-4).wires.size(), 2u);
  // A gap of 1 mm at tol 1e-6 is a gap in the part, not a near miss: not listed.
  EXPECT_EQ(gapRun(1e-3, "interior", 0).wires.size(), 2u);
}

TEST(SectionJoin, LooseJoinsPairMutualNearestTrimEndsOnly) {
  // Ends on trims at x = 1 (curve 0's end), 1 + 30 tol (curve 1's start), 1 + 70 tol (curve 2's
  // start): 0 and 1 are each other's nearest and join; 2's nearest is 1, taken, so 2 stays free.
  std::vector<batch::FacePairRecord> recs{recordOf(0, 1, {{0, 0, 0}, {1, 0, 0}}, "b:trim", "b:trim"),
                                          recordOf(0, 2, {{1 + 30 * kTol, 0, 0}, {1 + 30 * kTol, 1, 0}}, "b:trim", "b:trim"),
                                          recordOf(0, 3, {{1 + 70 * kTol, 0, 0}, {1 + 70 * kTol, -1, 0}}, "b:trim", "b:trim")};
  const batch::Section s = batch::joinCurves(recs, {kTol, {}, {}});
  EXPECT_EQ(s.looseJoins, 1u);
  ASSERT_EQ(s.wires.size(), 2u);
  std::size_t joined = 0;
  for (const auto& w : s.wires)
    if (w.pieces.size() == 2) {
      ++joined;
      EXPECT_EQ(std::min(recs[w.pieces[0].record].faceB, recs[w.pieces[1].record].faceB), 1);
      EXPECT_EQ(std::max(recs[w.pieces[0].record].faceB, recs[w.pieces[1].record].faceB), 2);
    }
  EXPECT_EQ(joined, 1u);
}

TEST(SectionJoin, TwoHundredThousandPiecesJoinInLinearTime) {
  // A helix cut into pieces of 3 vertices, shuffled, every other one reversed: one open wire.
  const std::size_t n = 200'000;
  std::vector<Point3> v(2 * n + 1);
  for (std::size_t k = 0; k < v.size(); ++k) {
    const double a = 1e-3 * static_cast<double>(k);
    v[k] = {std::cos(a), std::sin(a), 1e-4 * a};
  }
  std::vector<std::size_t> idx(n);
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  std::shuffle(idx.begin(), idx.end(), std::mt19937(7));
  std::vector<batch::FacePairRecord> recs;
  recs.reserve(n);
  for (std::size_t k : idx) {
    std::vector<Point3> p{v[2 * k], v[2 * k + 1], v[2 * k + 2]};
    if (k % 2 == 1) std::reverse(p.begin(), p.end());
    recs.push_back(recordOf(static_cast<int>(k), static_cast<int>(k), std::move(p)));
  }
  // CPU time, not wall time: the point is "not quadratic" (all pairs of 400 000 ends would be
  // 8e10 distances, hours), which a loaded machine's wall clock would blur.
  const std::clock_t c0 = std::clock();
  const batch::Section s = batch::joinCurves(recs, {kTol, {}, {}});
  const double seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  ASSERT_EQ(s.wires.size(), 1u);
  EXPECT_FALSE(s.wires[0].closed);
  EXPECT_EQ(s.wires[0].pieces.size(), n);
  EXPECT_EQ(s.joins, n - 1);
  // In helix order, from one end to the other (either way round).
  const auto& w = s.wires[0].pieces;
  const bool up = recs[w.front().record].faceA == 0;
  for (std::size_t k = 0; k < n; ++k) ASSERT_EQ(static_cast<std::size_t>(recs[w[k].record].faceA), up ? k : n - 1 - k);
  std::cout << "join of " << n << " pieces: " << seconds << " s CPU\n";
  EXPECT_LT(seconds, 20.0);
}

// ---- the job through the command line, and the files read back ------------------------------

const std::string kScrewMove =
    "0.9444958633781813,-0.3185433245058237,0.08035990588771037,2.1,0.32494764796218734,0.9418273952713629,"
    "-0.08584977344292881,1.3,-0.04833828860589183,0.1071975182974745,0.9930619829222727,3.7";

std::string screwPath() { return std::string(ZT_STEP_DIR) + "/screw.step"; }

struct ScrewJob {
  std::vector<batch::FacePairRecord> records;
  nlohmann::json summary;
  std::string brep, step;
};

/// One run: -o .brep by the command line; the .step from the same records through writeSection.
const ScrewJob& screwJob() {
  static const ScrewJob job = [] {
    ScrewJob j;
    j.brep = scratch("screw_section.brep").string();
    j.step = scratch("screw_section.step").string();
    const CliRun r = runCli("batch " + screwPath() + " --transform-b " + kScrewMove + " --progress none -o " + j.brep, "screw_section");
    EXPECT_EQ(r.status, 0) << r.err;
    for (const auto& rj : batch::readRecords(j.brep + ".jsonl", &j.summary)) j.records.push_back(batch::recordFromJson(rj));
    return j;
  }();
  return job;
}

TEST(SectionJob, ScrewWiresAreTheConnectedPiecesOfOcctsSection) {
  const ScrewJob& j = screwJob();
  ASSERT_FALSE(j.records.empty());
  const nlohmann::json& w = j.summary.at("wires");
  std::size_t curves = 0;
  for (const auto& r : j.records) curves += r.curves.size();
  std::size_t pieces = 0;
  for (const auto& wj : w.at("wires")) pieces += wj.at("pieces").size();
  EXPECT_EQ(pieces, curves);  // every curve in exactly one wire
  EXPECT_LT(w.at("count").get<std::size_t>(), curves);  // and some joined across face pairs

  const model::Model m = model::Model::load(screwPath());
  gp_Trsf T;
  const model::AffineMap a = model::parseAffineMap(kScrewMove);
  T.SetValues(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[10], a[11]);
  const TopoDS_Shape moved = BRepBuilderAPI_Transform(model::occtShape(m), T, true).Shape();
  BRepAlgoAPI_Section sec(model::occtShape(m), moved, false);
  sec.Approximation(true);
  sec.Build();
  ASSERT_TRUE(sec.IsDone());
  const auto [count, closed] = components(sec.Shape());
  EXPECT_EQ(w.at("count").get<std::size_t>(), count);
  EXPECT_EQ(w.at("closed").get<std::size_t>(), closed);
  // And every 50th vertex of each wire within 10 tol of the Section's edges.
  std::vector<EdgeGeom> secEdges;
  for (TopExp_Explorer ex(sec.Shape(), TopAbs_EDGE); ex.More(); ex.Next()) {
    const TopoDS_Edge e = TopoDS::Edge(ex.Current());
    EdgeGeom g;
    g.c = BRep_Tool::Curve(e, g.f, g.l);
    g.tol = BRep_Tool::Tolerance(e);
    if (!g.c.IsNull()) secEdges.push_back(g);
  }
  const std::vector<double> et = batch::faceEdgeTolerances(m);
  const batch::Section joined = batch::joinCurves(j.records, {kTol, et, et});
  ASSERT_EQ(joined.wires.size(), w.at("wires").size());
  for (std::size_t k = 0; k < joined.wires.size(); ++k) {
    const auto pts = batch::wirePoints(joined, k, j.records);
    for (std::size_t i = 0; i < pts.size(); i += 50) EXPECT_LT(distToEdges(secEdges, pts[i]), 10 * kTol);
  }
}

/// The edges of a read-back shape in file order (compound → wires → edges, or compound → edges).
std::vector<TopoDS_Edge> edgesInOrder(const TopoDS_Shape& s, std::size_t& wires) {
  std::vector<TopoDS_Edge> out;
  for (TopoDS_Iterator it(s); it.More(); it.Next()) {
    const TopoDS_Shape& c = it.Value();
    if (c.ShapeType() == TopAbs_EDGE) out.push_back(TopoDS::Edge(c));
    else if (c.ShapeType() == TopAbs_WIRE) {
      ++wires;
      for (TopoDS_Iterator e(c); e.More(); e.Next()) out.push_back(TopoDS::Edge(e.Value()));
    } else {
      std::size_t w = 0;
      const auto inner = edgesInOrder(c, w);
      wires += w;
      out.insert(out.end(), inner.begin(), inner.end());
    }
  }
  return out;
}

/// Edge against its piece's polyline, both ways: `samples` points of the edge within `bound` of
/// the polyline; every vertex and chord midpoint of the polyline within `bound` of the edge.
void expectEdgeOnCurve(const TopoDS_Edge& e, const IntersectionCurve& c, double bound, int samples) {
  BRepAdaptor_Curve ac(e);
  for (int k = 0; k <= samples; ++k) {
    const gp_Pnt P = ac.Value(ac.FirstParameter() + (ac.LastParameter() - ac.FirstParameter()) * k / samples);
    ASSERT_LT(distToPolylines({c}, {P.X(), P.Y(), P.Z()}), bound) << "edge sample " << k;
  }
  // From the polyline to the edge: a local projection (Extrema_LocateExtPC) seeded at the vertex's
  // chord-length share of the edge's range (the fit's parameters), a global one if that fails.
  double f = 0, l = 0;
  const Handle(Geom_Curve) g = BRep_Tool::Curve(e, f, l);
  const GeomAdaptor_Curve ga(g, f, l);
  std::vector<double> share(c.points.size(), 0.0);
  for (std::size_t k = 1; k < c.points.size(); ++k)
    share[k] = share[k - 1] + std::hypot(c.points[k][0] - c.points[k - 1][0], c.points[k][1] - c.points[k - 1][1],
                                         c.points[k][2] - c.points[k - 1][2]);
  const auto onEdge = [&](const Point3& p, double at) {
    const gp_Pnt P(p[0], p[1], p[2]);
    double d = std::min(P.Distance(g->Value(f)), P.Distance(g->Value(l)));
    Extrema_LocateExtPC loc(P, ga, f + (l - f) * std::clamp(at, 0.0, 1.0), 1e-12);
    if (loc.IsDone()) d = std::min(d, std::sqrt(loc.SquareDistance()));
    if (d >= bound) {
      GeomAPI_ProjectPointOnCurve proj(P, g, f, l);
      if (proj.NbPoints() > 0) d = std::min(d, proj.LowerDistance());
    }
    return d;
  };
  const std::size_t n = c.points.size();
  const double L = share.back() > 0 ? share.back() : 1.0;
  for (std::size_t k = 0; k < n; ++k) {
    ASSERT_LT(onEdge(c.points[k], share[k] / L), bound) << "polyline vertex " << k;
    if (k + 1 < n) {
      const Point3 m{(c.points[k][0] + c.points[k + 1][0]) / 2, (c.points[k][1] + c.points[k + 1][1]) / 2,
                     (c.points[k][2] + c.points[k + 1][2]) / 2};
      ASSERT_LT(onEdge(m, (share[k] + share[k + 1]) / (2 * L)), bound) << "chord midpoint " << k;
    }
  }
}

TEST(SectionJob, BrepReadBackHasTheWiresEdgesAndPcurves) {
  const ScrewJob& j = screwJob();
  const nlohmann::json& file = j.summary.at("section_file");
  ASSERT_FALSE(file.contains("error")) << file.dump();
  TopoDS_Shape s;
  BRep_Builder bb;
  ASSERT_TRUE(BRepTools::Read(s, j.brep.c_str(), bb));
  std::size_t wires = 0;
  const std::vector<TopoDS_Edge> edges = edgesInOrder(s, wires);
  const nlohmann::json& w = j.summary.at("wires");
  EXPECT_EQ(wires, w.at("count").get<std::size_t>());
  EXPECT_EQ(wires, file.at("wires").get<std::size_t>());
  ASSERT_EQ(edges.size(), file.at("edges").get<std::size_t>());
  // Edge k is the k-th piece of the wires, in order; consecutive ones share a vertex.
  std::size_t k = 0;
  for (const auto& wj : w.at("wires")) {
    const std::size_t first = k;
    for (const auto& pj : wj.at("pieces")) {
      ASSERT_LT(k, edges.size());
      const batch::FacePairRecord* rec = nullptr;
      for (const auto& r : j.records)
        if (r.faceA == pj.at("face_a").get<int>() && r.faceB == pj.at("face_b").get<int>()) rec = &r;
      ASSERT_NE(rec, nullptr);
      const IntersectionCurve& c = rec->curves.at(pj.at("curve").get<std::size_t>());
      SCOPED_TRACE("edge " + std::to_string(k) + " (face pair " + std::to_string(rec->faceA) + ", " + std::to_string(rec->faceB) + ")");
      // The cubic is kept within 2 tol of the chords; the polyline within tol of the curve.
      expectEdgeOnCurve(edges[k], c, 2 * kTol + 1e-12, 400);
      if (k > first) {
        TopoDS_Vertex common;
        EXPECT_TRUE(TopExp::CommonVertex(edges[k - 1], edges[k], common));
      }
      // Two pcurves, on the surfaces of face A and of face B (moved): the 3D curve on each
      // within the edge's tolerance, which is at most a few tol.
      const double etol = BRep_Tool::Tolerance(edges[k]);
      EXPECT_LE(etol, 3 * kTol);
      int pcurves = 0;
      for (int i = 1; i <= 2; ++i) {
        Handle(Geom2d_Curve) pc;
        Handle(Geom_Surface) surf;
        TopLoc_Location loc;
        double f = 0, l = 0;
        BRep_Tool::CurveOnSurface(edges[k], pc, surf, loc, f, l, i);
        if (pc.IsNull()) continue;
        ++pcurves;
        BRepAdaptor_Curve ac(edges[k]);
        for (int q = 0; q <= 200; ++q) {
          const double t = f + (l - f) * q / 200;
          const gp_Pnt2d uv = pc->Value(t);
          const gp_Pnt onSurf = surf->Value(uv.X(), uv.Y()).Transformed(loc.Transformation());
          ASSERT_LE(onSurf.Distance(ac.Value(t)), etol * 1.0001) << "pcurve " << i << " sample " << q;
        }
      }
      EXPECT_EQ(pcurves, 2);
      ++k;
    }
    if (wj.at("closed").get<bool>() && k - first > 1) {
      TopoDS_Vertex common;
      EXPECT_TRUE(TopExp::CommonVertex(edges[k - 1], edges[first], common));
    }
  }
  EXPECT_EQ(k, edges.size());
}

TEST(SectionJob, StepReadBackHasTheEdges) {
  const ScrewJob& j = screwJob();
  const model::Model A = model::Model::load(screwPath());
  model::Model B = model::Model::load(screwPath());
  const model::AffineMap T = model::parseAffineMap(kScrewMove);
  B.transform(T);
  batch::JoinOptions jo{kTol, batch::faceEdgeTolerances(A), batch::faceEdgeTolerances(B)};
  const batch::Section sec = batch::joinCurves(j.records, jo);
  const batch::ExportStats st = batch::writeSection(A, &B, T, j.records, sec, kTol, j.step);
  EXPECT_EQ(st.edges, j.summary.at("section_file").at("edges").get<std::size_t>());
  STEPControl_Reader reader;
  ASSERT_EQ(reader.ReadFile(j.step.c_str()), IFSelect_RetDone);
  reader.TransferRoots();
  const TopoDS_Shape s = reader.OneShape();
  std::size_t wires = 0;
  const std::vector<TopoDS_Edge> edges = edgesInOrder(s, wires);
  ASSERT_EQ(edges.size(), st.edges);
  // A STEP curve set keeps the edges in order (not the wires): edge k is piece k.
  std::size_t k = 0;
  for (const auto& w : sec.wires)
    for (const auto& p : w.pieces) {
      SCOPED_TRACE("edge " + std::to_string(k));
      expectEdgeOnCurve(edges[k++], j.records[p.record].curves[p.curve], 2 * kTol + 1e-12, 100);
    }
}

// The rounded box (Catmull-Clark, 54 ptex faces) cut by a plane: one piece per ptex face the plane
// crosses, joined into one closed wire; the .brep holds it as one closed wire of as many edges, each
// edge ending where the next begins (no pcurves: subdivision faces are not OCCT faces).
TEST(SectionJob, SubdivisionPtexPiecesAreOneClosedWire) {
  const std::string out = scratch("rounded_box_section.brep").string();
  const std::string ex = ZT_EXAMPLES_DIR;
  const CliRun r = runCli("batch " + ex + "/rounded_box.obj " + ex + "/plane.obj --progress none -o " + out, "rounded_box");
  ASSERT_EQ(r.status, 0) << r.err;
  nlohmann::json sum;
  std::vector<batch::FacePairRecord> recs;
  for (const auto& rj : batch::readRecords(out + ".jsonl", &sum)) recs.push_back(batch::recordFromJson(rj));
  std::size_t curves = 0;
  for (const auto& rec : recs) curves += rec.curves.size();
  ASSERT_GT(curves, 4u);
  const nlohmann::json& w = sum.at("wires");
  ASSERT_EQ(w.at("count").get<int>(), 1);
  EXPECT_EQ(w.at("closed").get<int>(), 1);
  EXPECT_EQ(w.at("wires")[0].at("pieces").size(), curves);
  TopoDS_Shape s;
  BRep_Builder bb;
  ASSERT_TRUE(BRepTools::Read(s, out.c_str(), bb));
  std::size_t wires = 0;
  const std::vector<TopoDS_Edge> edges = edgesInOrder(s, wires);
  EXPECT_EQ(wires, 1u);
  ASSERT_EQ(edges.size(), curves);
  for (std::size_t k = 0; k < edges.size(); ++k) {
    TopoDS_Vertex common;
    EXPECT_TRUE(TopExp::CommonVertex(edges[k], edges[(k + 1) % edges.size()], common)) << k;
  }
  const auto [count, closed] = components(s);
  EXPECT_EQ(count, 1u);
  EXPECT_EQ(closed, 1u);
}

// A square plate (100 mm) with two holes that leave a 0.2 mm strip at x = 37.3 between them, cut by
// a tilted plane: the line crosses the strip between two of the engine's vertices (a straight
// line's chords are about a millimetre long), both outside the trims. The strip's piece must be
// kept (it was dropped: the clipping looked at vertices only): as many curves as OCCT's Section has
// connected pieces, and the same length.
TEST(SectionJob, AStripNarrowerThanAChordIsKept) {
  const auto rect = [](double x0, double y0, double x1, double y1) {
    return BRepBuilderAPI_MakePolygon(gp_Pnt(x0, y0, 0), gp_Pnt(x1, y0, 0), gp_Pnt(x1, y1, 0), gp_Pnt(x0, y1, 0), true).Wire();
  };
  BRepBuilderAPI_MakeFace plate(gp_Pln(), rect(0, 0, 100, 100));
  const double x = 37.3, w = 0.2;
  for (const TopoDS_Wire& hole : {rect(1, 1, x - w / 2, 99), rect(x + w / 2, 1, 99, 99)}) plate.Add(TopoDS::Wire(hole.Reversed()));
  const TopoDS_Face A = plate.Face();
  const TopoDS_Face B = BRepBuilderAPI_MakeFace(gp_Pln(gp_Ax3(gp_Pnt(0, 37.3, 0), gp_Dir(0.05, 1, 0.3))), -300, 300, -300, 300).Face();
  const std::string pa = scratch("strip_plate.step").string(), pb = scratch("strip_plane.step").string();
  for (const auto& [shape, path] : {std::pair{TopoDS_Shape(A), pa}, std::pair{TopoDS_Shape(B), pb}}) {
    STEPControl_Writer wr;
    wr.Transfer(shape, STEPControl_AsIs);
    ASSERT_EQ(wr.Write(path.c_str()), IFSelect_RetDone);
  }
  const std::string out = scratch("strip.jsonl").string();
  const CliRun r = runCli("batch " + pa + " " + pb + " --progress none -o " + out, "strip");
  ASSERT_EQ(r.status, 0) << r.err;
  double ours = 0;
  std::size_t curves = 0;
  for (const auto& rj : batch::readRecords(out)) {
    for (const auto& c : batch::recordFromJson(rj).curves) {
      ours += polylineLength(c);
      ++curves;
    }
  }
  BRepAlgoAPI_Section sec(A, B);
  sec.Build();
  ASSERT_TRUE(sec.IsDone());
  GProp_GProps g;
  BRepGProp::LinearProperties(sec.Shape(), g);
  EXPECT_NEAR(ours, g.Mass(), 10 * kTol);  // each end may lie up to 1.1 tol past its trim (the band); without the strip: 0.2 short
  EXPECT_EQ(curves, components(sec.Shape()).first);
  EXPECT_EQ(curves, 3u);  // 1 mm at each side of the plate and the strip's 0.2 mm
}

TEST(SectionJob, UnwritableOutputIsOneClearErrorBeforeTheJob) {
  for (const std::string ext : {".step", ".brep"}) {
    const std::string bad = "/nonexistent_zt_dir/section" + ext;
    const auto t0 = std::chrono::steady_clock::now();
    const CliRun r = runCli("batch " + screwPath() + " --transform-b " + kScrewMove + " --progress none -o " + bad, "unwritable");
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("zonotrace batch: error: " + bad + ": cannot open for writing"), std::string::npos) << r.err;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  }
  // A job that fails after the check (a model that does not exist) leaves no empty section file.
  const std::string out = scratch("never_written.step").string();
  std::filesystem::remove(out);
  const CliRun r = runCli("batch /nonexistent_zt_dir/model.step -o " + out, "no_model");
  EXPECT_EQ(r.status, 1);
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
