// TrimPolygon: pcurve polygons with per-chord margins, a uniform grid, even–odd classification.
#include "trim_polygon.hpp"

#include <algorithm>
#include <cmath>

#include <BRepAdaptor_Curve2d.hxx>
#include <BRepTools.hxx>
#include <BRepTools_WireExplorer.hxx>
#include <BRep_Tool.hxx>
#include <Standard_Failure.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Wire.hxx>

namespace zonotrace::model {
namespace {

constexpr std::size_t kMaxChords = 2'000'000;  // beyond this the face keeps the exact classifier only
constexpr int kMaxDepth = 40;

Point2 value(const BRepAdaptor_Curve2d& c, double t) {
  const gp_Pnt2d p = c.Value(t);
  return {p.X(), p.Y()};
}

double distToSegment(const Point2& p, const Point2& a, const Point2& b) {
  const double ex = b[0] - a[0], ey = b[1] - a[1];
  const double px = p[0] - a[0], py = p[1] - a[1];
  const double l2 = ex * ex + ey * ey;
  const double t = l2 > 0 ? std::clamp((px * ex + py * ey) / l2, 0.0, 1.0) : 0.0;
  return std::hypot(px - t * ex, py - t * ey);
}

/// Appends the pcurve's points for parameters in (t0, t1] (t0's point is already in `out`),
/// splitting [t0, t1] until the ¼, ½, ¾ points lie within `defl` of the chord.
void sample(const BRepAdaptor_Curve2d& c, double t0, const Point2& p0, double t1, const Point2& p1, double defl,
            int depth, std::vector<Point2>& out, bool& overflow) {
  if (overflow) return;
  bool flat = depth >= kMaxDepth;
  if (!flat) {
    flat = true;
    for (double f : {0.25, 0.5, 0.75})
      if (distToSegment(value(c, t0 + f * (t1 - t0)), p0, p1) > defl) {
        flat = false;
        break;
      }
  }
  if (flat) {
    out.push_back(p1);
    if (out.size() > kMaxChords) overflow = true;
    return;
  }
  const double tm = 0.5 * (t0 + t1);
  const Point2 pm = value(c, tm);
  sample(c, t0, p0, tm, pm, defl, depth + 1, out, overflow);
  sample(c, tm, pm, t1, p1, defl, depth + 1, out, overflow);
}

}  // namespace

TrimPolygon TrimPolygon::build(const TopoDS_Face& faceIn, double deflection) {
  TrimPolygon poly;
  TopoDS_Face face = faceIn;
  face.Orientation(TopAbs_FORWARD);  // the pcurves' (u,v) do not depend on it; the edge order does
  double u0, u1, v0, v1;
  BRepTools::UVBounds(face, u0, u1, v0, v1);
  const double extent = std::max(u1 - u0, v1 - v0);
  if (!(extent > 0) || !std::isfinite(extent)) return poly;
  try {
    for (TopExp_Explorer wx(face, TopAbs_WIRE); wx.More(); wx.Next()) {
      std::vector<Point2> loop;                 // the wire's points in order
      std::vector<std::size_t> edgeStart;       // where each edge's points begin in `loop`
      bool overflow = false;
      for (BRepTools_WireExplorer ex(TopoDS::Wire(wx.Current()), face); ex.More(); ex.Next()) {
        const TopoDS_Edge& e = ex.Current();
        double f = 0, l = 0;
        if (BRep_Tool::CurveOnSurface(e, face, f, l).IsNull()) return poly;  // no pcurve: unusable
        const BRepAdaptor_Curve2d c(e, face);
        const bool reversed = e.Orientation() == TopAbs_REVERSED;
        const double ta = reversed ? l : f, tb = reversed ? f : l;
        edgeStart.push_back(loop.size());
        const Point2 pa = value(c, ta), pb = value(c, tb);
        loop.push_back(pa);
        if (c.GetType() == GeomAbs_Line) {
          loop.push_back(pb);
          continue;
        }
        constexpr int kPieces = 8;  // a first split so a closed or S-shaped pcurve is not one chord
        Point2 prev = pa;
        for (int k = 1; k <= kPieces; ++k) {
          const double t = ta + (tb - ta) * k / kPieces;
          const Point2 p = k == kPieces ? pb : value(c, t);
          sample(c, ta + (tb - ta) * (k - 1) / kPieces, prev, t, p, deflection, 0, loop, overflow);
          prev = p;
        }
        if (overflow) return poly;
      }
      if (loop.size() < 2) continue;
      // Chords: within an edge (margin = deflection); from one edge's end to the next one's start
      // and from the last back to the first (bridges, margin = their length).
      std::vector<char> bridgeAfter(loop.size(), 0);
      for (std::size_t s : edgeStart)
        if (s > 0) bridgeAfter[s - 1] = 1;
      bridgeAfter.back() = 1;
      for (std::size_t k = 0; k < loop.size(); ++k) {
        const Point2& a = loop[k];
        const Point2& b = loop[(k + 1) % loop.size()];
        Chord ch{a, b, deflection};
        if (bridgeAfter[k]) {
          const double gap = std::hypot(b[0] - a[0], b[1] - a[1]);
          if (gap > 0.01 * extent) return poly;  // the loop does not close in (u,v)
          ch.margin = std::max(deflection, gap);
        }
        if (a == b) continue;
        poly.maxMargin_ = std::max(poly.maxMargin_, ch.margin);
        poly.chords_.push_back(ch);
      }
    }
  } catch (const Standard_Failure&) {
    poly.chords_.clear();
    return poly;
  }
  if (poly.chords_.empty()) return poly;
  poly.index();
  poly.usable_ = true;
  return poly;
}

void TrimPolygon::index() {
  double a0 = INFINITY, a1 = -INFINITY, b0 = INFINITY, b1 = -INFINITY;
  for (const Chord& c : chords_) {
    a0 = std::min({a0, c.a[0], c.b[0]});
    a1 = std::max({a1, c.a[0], c.b[0]});
    b0 = std::min({b0, c.a[1], c.b[1]});
    b1 = std::max({b1, c.a[1], c.b[1]});
  }
  const int n = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(chords_.size()))), 1, 512);
  nu_ = nv_ = n;
  u0_ = a0;
  v0_ = b0;
  cellU_ = std::max((a1 - a0) / n, 1e-300);
  cellV_ = std::max((b1 - b0) / n, 1e-300);
  cells_.assign(static_cast<std::size_t>(nu_) * static_cast<std::size_t>(nv_), {});
  auto col = [&](double u) { return std::clamp(static_cast<int>(std::floor((u - u0_) / cellU_)), 0, nu_ - 1); };
  auto row = [&](double v) { return std::clamp(static_cast<int>(std::floor((v - v0_) / cellV_)), 0, nv_ - 1); };
  for (std::uint32_t k = 0; k < chords_.size(); ++k) {
    const Chord& c = chords_[k];
    for (int j = row(std::min(c.a[1], c.b[1])); j <= row(std::max(c.a[1], c.b[1])); ++j)
      for (int i = col(std::min(c.a[0], c.b[0])); i <= col(std::max(c.a[0], c.b[0])); ++i)
        cells_[static_cast<std::size_t>(j) * static_cast<std::size_t>(nu_) + static_cast<std::size_t>(i)].push_back(k);
  }
}

TrimPolygon::Answer TrimPolygon::classify(double u, double v, double tol2d) const {
  if (!usable_ || !(tol2d >= 0) || !std::isfinite(u) || !std::isfinite(v)) return Answer::Undecided;
  const Point2 p{u, v};
  auto colOf = [&](double x) { return static_cast<int>(std::floor((x - u0_) / cellU_)); };
  auto rowOf = [&](double y) { return static_cast<int>(std::floor((y - v0_) / cellV_)); };
  // Distance bounds from the chords near p; a chord not listed near p is farther than R from it,
  // so d_k − m_k > tol2d and d_k + m_k > tol2d hold for it anyway.
  const double R = tol2d + maxMargin_;
  double lower = INFINITY, upper = INFINITY;
  const int i0 = std::max(colOf(u - R), 0), i1 = std::min(colOf(u + R), nu_ - 1);
  const int j0 = std::max(rowOf(v - R), 0), j1 = std::min(rowOf(v + R), nv_ - 1);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i)
      for (std::uint32_t k : cells_[static_cast<std::size_t>(j) * static_cast<std::size_t>(nu_) + static_cast<std::size_t>(i)]) {
        const Chord& c = chords_[k];
        const double d = distToSegment(p, c.a, c.b);
        lower = std::min(lower, d - c.margin);
        upper = std::min(upper, d + c.margin);
      }
  if (upper <= tol2d) return Answer::OnBoundary;
  if (!(lower > tol2d)) return Answer::Undecided;
  // Even–odd rule, ray from p towards +u. Each crossing is counted in the one cell whose column
  // holds its u (clamped to the chord's own u range, the range its cells were chosen by), so a
  // chord listed in several cells of the row is counted once.
  const int j = rowOf(v);
  if (j < 0 || j >= nv_) return Answer::Outside;
  bool inside = false;
  for (int i = std::max(colOf(u), 0); i < nu_; ++i)
    for (std::uint32_t k : cells_[static_cast<std::size_t>(j) * static_cast<std::size_t>(nu_) + static_cast<std::size_t>(i)]) {
      const Chord& c = chords_[k];
      if ((c.a[1] > v) == (c.b[1] > v)) continue;
      double x = c.a[0] + (v - c.a[1]) * (c.b[0] - c.a[0]) / (c.b[1] - c.a[1]);
      x = std::clamp(x, std::min(c.a[0], c.b[0]), std::max(c.a[0], c.b[0]));
      if (std::clamp(colOf(x), 0, nu_ - 1) != i || !(x > u)) continue;
      inside = !inside;
    }
  return inside ? Answer::Inside : Answer::Outside;
}

}  // namespace zonotrace::model
