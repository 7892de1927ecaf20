// The joined section as OCCT edges and wires: B-spline fits with a deviation check, pcurves on
// the STEP faces, STEPControl_Writer / BRepTools::Write.
#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <BRepTools.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <Geom2dAPI_Interpolate.hxx>
#include <Geom2d_BSplineCurve.hxx>
#include <GeomAPI_Interpolate.hxx>
#include <Geom_BSplineCurve.hxx>
#include <Geom_Surface.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <STEPControl_Writer.hxx>
#include <Standard_Failure.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColStd_HArray1OfReal.hxx>
#include <TColgp_Array1OfPnt.hxx>
#include <TColgp_Array1OfPnt2d.hxx>
#include <TColgp_HArray1OfPnt.hxx>
#include <TColgp_HArray1OfPnt2d.hxx>
#include <TopExp_Explorer.hxx>
#include <TopLoc_Location.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Vertex.hxx>
#include <TopoDS_Wire.hxx>
#include <gp_Trsf.hxx>

#include "zonotrace/batch/section.hpp"
#include "zonotrace/model/occt_access.hpp"

namespace zonotrace::batch {

namespace {

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (auto& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return ext;
}

double dist3(const Point3& a, const Point3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

double segmentDistance(const Point3& p, const Point3& a, const Point3& b) {
  double ab[3], ap[3], t = 0, l2 = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    ab[i] = b[i] - a[i];
    ap[i] = p[i] - a[i];
    t += ab[i] * ap[i];
    l2 += ab[i] * ab[i];
  }
  t = l2 > 0 ? std::clamp(t / l2, 0.0, 1.0) : 0.0;
  return std::hypot(ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2]);
}

/// x' = R x + t as a gp_Trsf when R is a rotation (orthonormal, det +1, within 1e-9); else none.
std::optional<gp_Trsf> rigid(const model::AffineMap& m) {
  double g[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      g[i][j] = 0;
      for (int k = 0; k < 3; ++k) g[i][j] += m[static_cast<std::size_t>(4 * k + i)] * m[static_cast<std::size_t>(4 * k + j)];
      if (std::abs(g[i][j] - (i == j ? 1.0 : 0.0)) > 1e-9) return std::nullopt;
    }
  const double det = m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) + m[2] * (m[4] * m[9] - m[5] * m[8]);
  if (det < 0) return std::nullopt;
  gp_Trsf T;
  try {
      T.SetValues(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8], m[9], m[10], m[11]);
    } catch (const Standard_Failure&) {
      return std::nullopt;
    }
    return T;
  }

  /// One curve of a face pair, thinned for fitting: consecutive vertices closer than `minGap` in 3D
  /// dropped (the first and last kept), with chord-length parameters from 0.
  struct Samples {
    std::vector<Point3> p;
    std::vector<Point2> uv, st;
    std::vector<double> t;
  };

  Samples thin(const IntersectionCurve& c, double minGap) {
    Samples s;
    const std::size_t n = c.points.size();
    const bool closed = c.closed;
    for (std::size_t k = 0; k < n; ++k) {
      if (!s.p.empty() && dist3(s.p.back(), c.points[k]) < minGap) {
        if (k + 1 < n || closed) continue;
        if (s.p.size() > 1) {  // keep the last vertex, drop the one before it
          s.p.pop_back(), s.uv.pop_back(), s.st.pop_back();
        } else {
          continue;
        }
      }
      s.p.push_back(c.points[k]);
      s.uv.push_back(c.uvA[k]);
      s.st.push_back(c.stB[k]);
    }
    if (closed && s.p.size() >= 2) {  // back to the first vertex
      if (dist3(s.p.back(), s.p.front()) < minGap && s.p.size() > 2) s.p.pop_back(), s.uv.pop_back(), s.st.pop_back();
      s.p.push_back(s.p.front());
      s.uv.push_back(s.uv.front());
      s.st.push_back(s.st.front());
    }
    s.t.resize(s.p.size());
    for (std::size_t k = 1; k < s.p.size(); ++k) s.t[k] = s.t[k - 1] + dist3(s.p[k - 1], s.p[k]);
    return s;
  }

  /// A curve across a periodic face's seam jumps by a period in (u,v) between two vertices: shifted
  /// by whole periods so each step is less than half a period (the pcurve then leaves the face's
  /// parameter range on the far side of the seam, on the same surface points).
  void unwrap(std::vector<Point2>& q, const std::array<double, 2>& period) {
    for (std::size_t k = 1; k < q.size(); ++k)
      for (std::size_t d = 0; d < 2; ++d)
        if (period[d] > 0) q[k][d] -= period[d] * std::round((q[k][d] - q[k - 1][d]) / period[d]);
  }

  std::array<double, 2> periods(const model::Model& m, int face) {
    if (m.kind() != "step") return {0, 0};
    const Handle(Geom_Surface) S = BRep_Tool::Surface(model::occtFace(m, face));
    return {S->IsUPeriodic() ? S->UPeriod() : 0.0, S->IsVPeriodic() ? S->VPeriod() : 0.0};
  }

  /// Every m-th vertex and the last (the one before the last dropped when it would leave a span
  /// shorter than half the others), with their parameters in the whole piece.
  Samples everyMth(const Samples& s, std::size_t m) {
    if (m <= 1) return s;
    Samples o;
    const auto take = [&](std::size_t k) {
      o.p.push_back(s.p[k]), o.uv.push_back(s.uv[k]), o.st.push_back(s.st[k]), o.t.push_back(s.t[k]);
    };
    const std::size_t last = s.p.size() - 1;
    std::size_t k = 0;
    for (; k < last; k += m) take(k);
    if (last - (k - m) < m / 2 && o.p.size() > 1) o.p.pop_back(), o.uv.pop_back(), o.st.pop_back(), o.t.pop_back();
    take(last);
    return o;
  }

  Handle(Geom_BSplineCurve) linear3d(const Samples& s) {
    const int n = static_cast<int>(s.p.size());
    TColgp_Array1OfPnt poles(1, n);
    TColStd_Array1OfReal knots(1, n);
    TColStd_Array1OfInteger mults(1, n);
    for (int k = 1; k <= n; ++k) {
      const auto& q = s.p[static_cast<std::size_t>(k - 1)];
      poles(k) = gp_Pnt(q[0], q[1], q[2]);
      knots(k) = s.t[static_cast<std::size_t>(k - 1)];
      mults(k) = (k == 1 || k == n) ? 2 : 1;
    }
    return new Geom_BSplineCurve(poles, knots, mults, 1);
  }

  Handle(Geom2d_BSplineCurve) linear2d(const std::vector<Point2>& q, const std::vector<double>& t) {
    const int n = static_cast<int>(q.size());
    TColgp_Array1OfPnt2d poles(1, n);
    TColStd_Array1OfReal knots(1, n);
    TColStd_Array1OfInteger mults(1, n);
    for (int k = 1; k <= n; ++k) {
      poles(k) = gp_Pnt2d(q[static_cast<std::size_t>(k - 1)][0], q[static_cast<std::size_t>(k - 1)][1]);
      knots(k) = t[static_cast<std::size_t>(k - 1)];
      mults(k) = (k == 1 || k == n) ? 2 : 1;
    }
    return new Geom2d_BSplineCurve(poles, knots, mults, 1);
  }

  Handle(TColStd_HArray1OfReal) params(const std::vector<double>& t) {
    Handle(TColStd_HArray1OfReal) h = new TColStd_HArray1OfReal(1, static_cast<int>(t.size()));
    for (std::size_t k = 0; k < t.size(); ++k) h->SetValue(static_cast<int>(k + 1), t[k]);
    return h;
  }

  /// The cubic C2 interpolant (GeomAPI_Interpolate) at the given parameters; null when OCCT refuses.
  Handle(Geom_BSplineCurve) cubic3d(const Samples& s) {
    if (s.p.size() < 3) return nullptr;
    Handle(TColgp_HArray1OfPnt) pts = new TColgp_HArray1OfPnt(1, static_cast<int>(s.p.size()));
    for (std::size_t k = 0; k < s.p.size(); ++k) pts->SetValue(static_cast<int>(k + 1), gp_Pnt(s.p[k][0], s.p[k][1], s.p[k][2]));
    try {
      GeomAPI_Interpolate in(pts, params(s.t), false, 1e-15);
      in.Perform();
      if (!in.IsDone()) return nullptr;
      return in.Curve();
    } catch (const Standard_Failure&) {
      return nullptr;
    }
  }

  Handle(Geom2d_BSplineCurve) cubic2d(const std::vector<Point2>& q, const std::vector<double>& t) {
    if (q.size() < 3) return nullptr;
    Handle(TColgp_HArray1OfPnt2d) pts = new TColgp_HArray1OfPnt2d(1, static_cast<int>(q.size()));
    for (std::size_t k = 0; k < q.size(); ++k) pts->SetValue(static_cast<int>(k + 1), gp_Pnt2d(q[k][0], q[k][1]));
    try {
      Geom2dAPI_Interpolate in(pts, params(t), false, 1e-15);
      in.Perform();
      if (!in.IsDone()) return nullptr;
      return in.Curve();
    } catch (const Standard_Failure&) {
      return nullptr;
    }
  }

  /// A non-rational B-spline evaluated by de Boor from its flat knots, span found by bisection: OCCT's
  /// own evaluation finds the pole index by a linear scan of the knots (BSplCLib::PoleIndex), which
  /// made checking a curve of 16 000 vertices quadratic (5 s for screw.step's self-check).
  template <int Dim>
  struct FlatSpline {
    int degree = 1;
    std::vector<double> knots;                   ///< flat
    std::vector<std::array<double, Dim>> poles;
    std::array<double, Dim> operator()(double t) const {
      const int p = degree;
      const int n = static_cast<int>(poles.size());
      // span k with knots[k] <= t < knots[k + 1], p <= k <= n - 1
      const auto it = std::upper_bound(knots.begin() + p, knots.begin() + n, t);
      const int k = std::clamp(static_cast<int>(it - knots.begin()) - 1, p, n - 1);
      std::array<std::array<double, Dim>, 4> d{};
      for (int j = 0; j <= p; ++j) d[static_cast<std::size_t>(j)] = poles[static_cast<std::size_t>(j + k - p)];
      for (int r = 1; r <= p; ++r)
        for (int j = p; j >= r; --j) {
          const double lo = knots[static_cast<std::size_t>(j + k - p)], hi = knots[static_cast<std::size_t>(j + 1 + k - r)];
          const double a = hi > lo ? (t - lo) / (hi - lo) : 0.0;
          for (int c = 0; c < Dim; ++c)
            d[static_cast<std::size_t>(j)][static_cast<std::size_t>(c)] =
                (1 - a) * d[static_cast<std::size_t>(j - 1)][static_cast<std::size_t>(c)] + a * d[static_cast<std::size_t>(j)][static_cast<std::size_t>(c)];
        }
      return d[static_cast<std::size_t>(p)];
    }
  };

  FlatSpline<3> flat(const Handle(Geom_BSplineCurve)& c) {
    FlatSpline<3> f;
    f.degree = c->Degree();
    const TColStd_Array1OfReal& k = c->KnotSequence();
    for (int i = k.Lower(); i <= k.Upper(); ++i) f.knots.push_back(k(i));
    const TColgp_Array1OfPnt& P = c->Poles();
    for (int i = P.Lower(); i <= P.Upper(); ++i) f.poles.push_back({P(i).X(), P(i).Y(), P(i).Z()});
    return f;
  }

  FlatSpline<2> flat(const Handle(Geom2d_BSplineCurve)& c) {
    FlatSpline<2> f;
    f.degree = c->Degree();
    const TColStd_Array1OfReal& k = c->KnotSequence();
    for (int i = k.Lower(); i <= k.Upper(); ++i) f.knots.push_back(k(i));
    const TColgp_Array1OfPnt2d& P = c->Poles();
    for (int i = P.Lower(); i <= P.Upper(); ++i) f.poles.push_back({P(i).X(), P(i).Y()});
    return f;
  }

  /// What a fit deviates by, sampled at the vertices of the piece and `perSpan` - 1 points inside each
  /// of its spans: from the faces (|C(t) - S(p(t))|, each face), from the span's chord, and at the
  /// vertices from the vertex (a fit through every `m`-th vertex passes the others only near them).
  struct Deviation {
    double surface = 0, chord = 0, vertex = 0;
  };

  Deviation measure(const Samples& s, const Handle(Geom_BSplineCurve)& curve, const Handle(Geom2d_BSplineCurve)& pcA,
                    const Handle(Geom2d_BSplineCurve)& pcB, const model::Model& A, int fa, const model::Model& B, int fb, int perSpan) {
    const FlatSpline<3> c3 = flat(curve);
    const FlatSpline<2> ca = flat(pcA), cb = flat(pcB);
    Deviation d;
    for (std::size_t k = 0; k + 1 < s.t.size(); ++k)
      for (int j = 0; j <= perSpan; ++j) {
        if (j == perSpan && k + 2 < s.t.size()) continue;  // the next span's first sample
        const double t = s.t[k] + (s.t[k + 1] - s.t[k]) * j / perSpan;
        const Point3 p = c3(t);
        if (j == 0) d.vertex = std::max(d.vertex, dist3(p, s.p[k]));
        if (j == perSpan) d.vertex = std::max(d.vertex, dist3(p, s.p[k + 1]));
        d.chord = std::max(d.chord, segmentDistance(p, s.p[k], s.p[k + 1]));
        const auto uv = ca(t), st = cb(t);
        const Vec3 sa = A.evaluateFace(fa, uv[0], uv[1]), sb = B.evaluateFace(fb, st[0], st[1]);
        const double ea = dist3(p, sa), eb = dist3(p, sb);
        d.surface = std::max({d.surface, std::isnan(ea) ? HUGE_VAL : ea, std::isnan(eb) ? HUGE_VAL : eb});
      }
    return d;
  }

  }  // namespace

  bool isSectionPath(const std::string& path) {
    const std::string e = lowerExtension(path);
    return e == ".step" || e == ".stp" || e == ".brep";
  }

  std::vector<double> faceEdgeTolerances(const model::Model& m) {
    std::vector<double> out(m.faces().size(), 0.0);
    if (m.kind() != "step") return out;
    for (std::size_t f = 0; f < out.size(); ++f)
      for (TopExp_Explorer ex(model::occtFace(m, static_cast<int>(f)), TopAbs_EDGE); ex.More(); ex.Next())
        out[f] = std::max(out[f], BRep_Tool::Tolerance(TopoDS::Edge(ex.Current())));
    return out;
  }

  ExportStats writeSection(const model::Model& A, const model::Model* b, const std::optional<model::AffineMap>& transformB,
                           const std::vector<FacePairRecord>& records, const Section& section, double tol,
                           const std::string& path) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::string ext = lowerExtension(path);
    if (!isSectionPath(path)) throw std::runtime_error(path + ": the section is written as .step, .stp or .brep");
    {  // a clear reason before any work: the directory or the file cannot be written
      std::ofstream probe(path, std::ios::out | std::ios::trunc);
      if (!probe) throw std::runtime_error(path + ": cannot open for writing");
    }
    const model::Model& B = b != nullptr ? *b : A;
    // B's OCCT faces are the file's, untransformed: moved by the job's transform when it is rigid.
    std::optional<TopLoc_Location> locB;
    bool pcurvesOnB = B.kind() == "step";
    if (b != nullptr && transformB) {
      if (const auto T = rigid(*transformB)) locB = TopLoc_Location(*T);
      else pcurvesOnB = false;
    }
    const bool pcurvesOnA = A.kind() == "step";
    const auto faceOf = [&](const model::Model& m, int f, bool isB) {
      TopoDS_Face F = model::occtFace(m, f);
      if (isB && locB) F = TopoDS::Face(F.Moved(*locB));
      return F;
    };

    ExportStats st;
    BRep_Builder bb;
    std::vector<TopoDS_Vertex> nodeVertex(section.nodes.size());
    for (std::size_t n = 0; n < section.nodes.size(); ++n) {
      const Point3& q = section.nodes[n].point;
      bb.MakeVertex(nodeVertex[n], gp_Pnt(q[0], q[1], q[2]), std::max(tol, 1.01 * section.nodes[n].spread));
    }
    const double minGap = 1e-3 * tol;
    TopoDS_Compound compound;
    bb.MakeCompound(compound);
    try {
    for (const SectionWire& w : section.wires) {
      TopoDS_Wire wire;
      bb.MakeWire(wire);
      for (const WirePiece& piece : w.pieces) {
        const FacePairRecord& rec = records.at(piece.record);
        const IntersectionCurve& c = rec.curves.at(piece.curve);
        const std::string which = "curve " + std::to_string(piece.curve) + " of face pair (" + std::to_string(rec.faceA) + ", " +
                                  std::to_string(rec.faceB) + ")";
        if (c.uvA.size() != c.points.size() || c.stB.size() != c.points.size())
          throw std::runtime_error(path + ": " + which + " has points, uv_a and st_b of different lengths");
        for (std::size_t k = 0; k < c.points.size(); ++k)
          if (!std::isfinite(c.points[k][0] + c.points[k][1] + c.points[k][2] + c.uvA[k][0] + c.uvA[k][1] + c.stB[k][0] + c.stB[k][1]))
            throw std::runtime_error(path + ": " + which + " has a non-finite vertex (" + std::to_string(k) + ")");
        Samples s = thin(c, minGap);
        unwrap(s.uv, periods(A, rec.faceA));
        unwrap(s.st, periods(B, rec.faceB));
        if (s.p.size() < 2 || s.t.back() <= 0) continue;  // a curve shorter than minGap: a point of the wire
        // The cubic through every m-th vertex for the largest m = 2^j that passes the check at all
        // vertices (within tol of each; on the faces and near the chords as stated), then all
        // vertices, otherwise the polyline.
        Handle(Geom_BSplineCurve) c3;
        Handle(Geom2d_BSplineCurve) ca, cb;
        Deviation dev;
        bool cubic = false;
        // The records' own vertices off the faces (a trim crossing is a chord's lerp in 3D and in
        // the parameters, up to a few tol off a curved face): a fit is not asked to do better.
        double input = 0;
        for (std::size_t k = 0; k < s.p.size(); ++k)
          input = std::max({input, dist3(s.p[k], A.evaluateFace(rec.faceA, s.uv[k][0], s.uv[k][1])),
                            dist3(s.p[k], B.evaluateFace(rec.faceB, s.st[k][0], s.st[k][1]))});
        const double surfaceBound = std::isfinite(input) ? std::max(tol, input) : tol;
        std::size_t m = 1;
        while (s.p.size() / (2 * m) >= 4) m *= 2;
        for (; m >= 1 && !cubic; m /= 2) {
          const Samples kept = everyMth(s, m);
          c3 = cubic3d(kept);
          ca = c3.IsNull() ? nullptr : cubic2d(kept.uv, kept.t);
          cb = c3.IsNull() ? nullptr : cubic2d(kept.st, kept.t);
          if (c3.IsNull() || ca.IsNull() || cb.IsNull()) continue;
          dev = measure(s, c3, ca, cb, A, rec.faceA, B, rec.faceB, m == 1 ? 8 : 2);
          cubic = dev.surface <= surfaceBound && dev.chord <= 2 * tol && dev.vertex <= tol;
        }
        if (!cubic) {
          c3 = linear3d(s);
          ca = linear2d(s.uv, s.t);
          cb = linear2d(s.st, s.t);
          dev = measure(s, c3, ca, cb, A, rec.faceA, B, rec.faceB, 8);
        }
        ++(cubic ? st.cubicEdges : st.linearEdges);
        // Not measurable (a face point outside the face's patches: subdivision faces): no pcurves.
        const bool measured = std::isfinite(dev.surface);
        const double edgeTol = measured ? std::max(tol, 1.01 * dev.surface) : tol;
        if (measured) st.maxDeviation = std::max(st.maxDeviation, dev.surface);
        TopoDS_Edge E;
        bb.MakeEdge(E, c3, edgeTol);
        TopoDS_Vertex v0, v1;
        if (piece.nodeFirst >= 0) {
          v0 = nodeVertex[static_cast<std::size_t>(piece.nodeFirst)];
          v1 = nodeVertex[static_cast<std::size_t>(piece.nodeLast)];
        } else {  // closed by the engine: one vertex at its first point
          bb.MakeVertex(v0, gp_Pnt(s.p[0][0], s.p[0][1], s.p[0][2]), tol);
          v1 = v0;
        }
        bb.Add(E, v0.Oriented(TopAbs_FORWARD));
        bb.Add(E, v1.Oriented(TopAbs_REVERSED));
        bb.Range(E, s.t.front(), s.t.back());
        // The vertices' tolerance covers the curve's ends (a node is the mean of its ends).
        for (const auto& [v, t] : {std::pair{v0, s.t.front()}, std::pair{v1, s.t.back()}}) {
          const double d = BRep_Tool::Pnt(v).Distance(c3->Value(t));
          if (d > BRep_Tool::Tolerance(v)) bb.UpdateVertex(v, 1.01 * d);
        }
        if (pcurvesOnA && measured) {
          bb.UpdateEdge(E, ca, faceOf(A, rec.faceA, false), edgeTol);
          ++st.pcurves;
        }
        if (pcurvesOnB && measured) {
          bb.UpdateEdge(E, cb, faceOf(B, rec.faceB, b != nullptr), edgeTol);
          ++st.pcurves;
        }
        bb.SameRange(E, true);
        bb.SameParameter(E, true);
        bb.Add(wire, piece.reversed ? E.Reversed() : E);
        ++st.edges;
      }
      if (wire.NbChildren() == 0) continue;
      wire.Closed(w.closed);
      bb.Add(compound, wire);
      ++st.wires;
    }
  } catch (const Standard_Failure& e) {
    throw std::runtime_error(path + ": OpenCASCADE failed building the section's edges: " + e.GetMessageString());
  }

  bool ok = false;
  try {
    if (ext == ".brep") {
      ok = BRepTools::Write(compound, path.c_str());
    } else {
      STEPControl_Writer writer;
      ok = writer.Transfer(compound, STEPControl_AsIs) == IFSelect_RetDone && writer.Write(path.c_str()) == IFSelect_RetDone;
    }
  } catch (const Standard_Failure& e) {
    throw std::runtime_error(path + ": OpenCASCADE failed writing the section: " + e.GetMessageString());
  }
  if (!ok) throw std::runtime_error(path + ": OpenCASCADE could not write the section");
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return st;
}

}  // namespace zonotrace::batch
