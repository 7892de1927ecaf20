// One face pair: the engine per candidate patch pair, curves in face parameters, stitched
// across neighbouring patches, clipped to both faces' trims.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <optional>
#include <stdexcept>

#include <BRep_Tool.hxx>
#include <GCPnts_QuasiUniformDeflection.hxx>
#include <Geom2dAdaptor_Curve.hxx>
#include <Geom_Surface.hxx>
#include <Standard_Failure.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <nlohmann/json.hpp>

#include "zonotrace/batch/batch.hpp"
#include "zonotrace/model/occt_access.hpp"
#include "zonotrace/stitch/stitch.hpp"

namespace zonotrace::batch {

Engine parseEngine(const std::string& s) {
  if (s == "zonotrace") return Engine::Zonotrace;
  if (s == "occt") return Engine::Occt;
  throw std::invalid_argument("engine must be zonotrace or occt, got '" + s + "'");
}
const char* toString(Engine e) { return e == Engine::Zonotrace ? "zonotrace" : "occt"; }


PatchSolver makeSolver(Engine e) {
  if (e == Engine::Occt)
    return [](const BezierPatch& a, const BezierPatch& b, const IntersectOptions& o) {
      return model::occtIntersect(a, b, o.tolerance);
    };
  return [](const BezierPatch& a, const BezierPatch& b, const IntersectOptions& o) { return intersect(a, b, o); };
}

namespace {

double dist3(const Point3& a, const Point3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

struct Clipper {
  const model::Model& A;
  const model::Model& B;
  int fa, fb;
  double tol;

  model::TrimClass ca(const Point2& uv) const { return A.classify(fa, uv[0], uv[1], tol); }
  model::TrimClass cb(const Point2& st) const { return B.classify(fb, st[0], st[1], tol); }
  bool inside(const Point2& uv, const Point2& st) const {
    return ca(uv) != model::TrimClass::Outside && cb(st) != model::TrimClass::Outside;
  }
  /// A vertex of the region, or its centroid (vertex average), inside both trims.
  bool anyInside(const OverlapRegion& o) const {
    Point2 centreA{0, 0}, centreB{0, 0};
    const double n = static_cast<double>(o.uvA.size());
    for (std::size_t k = 0; k < o.uvA.size(); ++k) {
      if (inside(o.uvA[k], o.stB[k])) return true;
      centreA = {centreA[0] + o.uvA[k][0] / n, centreA[1] + o.uvA[k][1] / n};
      centreB = {centreB[0] + o.stB[k][0] / n, centreB[1] + o.stB[k][1] / n};
    }
    return inside(centreA, centreB);
  }

  static Point2 lerp2(const Point2& a, const Point2& b, double t) { return {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])}; }
  static Point3 lerp3(const Point3& a, const Point3& b, double t) {
    return {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])};
  }

  /// The crossing of the trims between vertex i (inside) and j (outside): bisection on the chord.
  void crossing(const IntersectionCurve& c, std::size_t i, std::size_t j, Point3& p, Point2& uv, Point2& st,
                std::string& label) const {
    double lo = 0, hi = 1;
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (inside(lerp2(c.uvA[i], c.uvA[j], mid), lerp2(c.stB[i], c.stB[j], mid))) lo = mid;
      else hi = mid;
      if (dist3(c.points[i], c.points[j]) * (hi - lo) < 0.1 * tol) break;
    }
    p = lerp3(c.points[i], c.points[j], lo);
    uv = lerp2(c.uvA[i], c.uvA[j], lo);
    st = lerp2(c.stB[i], c.stB[j], lo);
    label = ca(lerp2(c.uvA[i], c.uvA[j], hi)) == model::TrimClass::Outside ? "a:trim" : "b:trim";
  }

  std::string endLabel(const IntersectionCurve& c, std::size_t k, const std::string& engineLabel) const {
    // A branch point stays one where it lies on a trim (a torus cut by a bitangent plane touching
    // it on the seam: four curves end there, on the seam edge twice each side).
    if (engineLabel == "branch") return engineLabel;
    if (ca(c.uvA[k]) == model::TrimClass::OnBoundary) return "a:trim";
    if (cb(c.stB[k]) == model::TrimClass::OnBoundary) return "b:trim";
    if (engineLabel.rfind("a:", 0) == 0 || engineLabel.rfind("b:", 0) == 0) {
      const bool isA = engineLabel[0] == 'a';
      const ParamBox& bx = isA ? A.faces()[static_cast<std::size_t>(fa)].bounds : B.faces()[static_cast<std::size_t>(fb)].bounds;
      const Point2& q = isA ? c.uvA[k] : c.stB[k];
      const double e = 1e-9 * std::max({1.0, std::abs(bx.u0), std::abs(bx.u1), std::abs(bx.v0), std::abs(bx.v1)});
      if (std::abs(q[0] - bx.u0) < e || std::abs(q[0] - bx.u1) < e || std::abs(q[1] - bx.v0) < e || std::abs(q[1] - bx.v1) < e)
        return std::string(isA ? "a" : "b") + ":boundary";
      return std::string(isA ? "a" : "b") + ":patch-boundary";  // an unstitched piece end
    }
    return engineLabel.empty() ? "interior" : engineLabel;
  }

  struct Box2 {
    double x0 = HUGE_VAL, x1 = -HUGE_VAL, y0 = HUGE_VAL, y1 = -HUGE_VAL;
    bool meets(const Box2& o) const { return x0 <= o.x1 && o.x0 <= x1 && y0 <= o.y1 && o.y0 <= y1; }
    void add(const Box2& o) { x0 = std::min(x0, o.x0), x1 = std::max(x1, o.x1), y0 = std::min(y0, o.y0), y1 = std::max(y1, o.y1); }
  };
  /// A run of a trim pcurve's polygon (deflection 1e-6 of the face's parameter extent) and its box.
  struct TrimArc {
    std::vector<gp_Pnt2d> pts;
    Box2 box;
  };
  /// A face's trim pcurves as polygons in runs with their boxes, for crossings of a chord (built on
  /// first use: only face pairs with a chord outside both ends need them).
  struct FaceTrims {
    bool built = false;
    std::vector<TrimArc> arcs;
    Box2 all;               ///< of every arc
    double pu = 0, pv = 0;  ///< periods (0: not periodic)
  };
  mutable FaceTrims trimsA, trimsB;

  static void buildTrims(FaceTrims& t, const model::Model& m, int face) {
    t.built = true;
    if (m.kind() != "step" || !m.faces()[static_cast<std::size_t>(face)].trimmed) return;
    const TopoDS_Face& F = model::occtFace(m, face);
    const Handle(Geom_Surface) S = BRep_Tool::Surface(F);
    t.pu = S->IsUPeriodic() ? S->UPeriod() : 0.0;
    t.pv = S->IsVPeriodic() ? S->VPeriod() : 0.0;
    const ParamBox& fb = m.faces()[static_cast<std::size_t>(face)].bounds;
    const double deflection = 1e-6 * std::max(1e-300, std::hypot(fb.u1 - fb.u0, fb.v1 - fb.v0));
    for (TopExp_Explorer ex(F, TopAbs_EDGE); ex.More(); ex.Next()) {
      double f = 0, l = 0;
      const Handle(Geom2d_Curve) c = BRep_Tool::CurveOnSurface(TopoDS::Edge(ex.Current()), F, f, l);
      if (c.IsNull() || !(l > f)) continue;
      const Geom2dAdaptor_Curve ac(c, f, l);
      GCPnts_QuasiUniformDeflection poly(ac, deflection);
      if (!poly.IsDone() || poly.NbPoints() < 2) continue;
      constexpr int kRun = 16;  // segments per box: few chords near a trim tested segment by segment
      for (int i = 1; i < poly.NbPoints(); i += kRun) {
        TrimArc a;
        for (int k = i; k <= std::min(i + kRun, poly.NbPoints()); ++k) {
          const gp_Pnt q3 = poly.Value(k);  // the 2D adaptor's points, z = 0
          const gp_Pnt2d q(q3.X(), q3.Y());
          a.pts.push_back(q);
          a.box.add({q.X(), q.X(), q.Y(), q.Y()});
        }
        t.all.add(a.box);
        t.arcs.push_back(std::move(a));
      }
    }
  }

  /// Fractions in (0, 1) of the chord a -> b (face parameters) where it crosses one of the face's
  /// trim pcurves (in every periodic representative of the chord).
  static void crossings(const FaceTrims& t, const Point2& a, const Point2& b, std::vector<double>& out) {
    const double dx = b[0] - a[0], dy = b[1] - a[1], l2 = dx * dx + dy * dy;
    if (!(l2 > 0) || t.arcs.empty()) return;
    const int iu = t.pu > 0 ? 1 : 0, iv = t.pv > 0 ? 1 : 0;
    for (int i = -iu; i <= iu; ++i)
      for (int j = -iv; j <= iv; ++j) {
        const gp_Pnt2d A(a[0] + i * t.pu, a[1] + j * t.pv), B(b[0] + i * t.pu, b[1] + j * t.pv);
        const double e = 1e-12 * (1 + std::abs(A.X()) + std::abs(A.Y()));
        const Box2 sb{std::min(A.X(), B.X()) - e, std::max(A.X(), B.X()) + e, std::min(A.Y(), B.Y()) - e, std::max(A.Y(), B.Y()) + e};
        if (!t.all.meets(sb)) continue;
        for (const TrimArc& arc : t.arcs) {
          if (!arc.box.meets(sb)) continue;
          for (std::size_t k = 0; k + 1 < arc.pts.size(); ++k) {
            // chord A + lam (B - A) against segment P + mu (Q - P)
            const gp_Pnt2d& P = arc.pts[k];
            const gp_Pnt2d& Q = arc.pts[k + 1];
            const double ex = Q.X() - P.X(), ey = Q.Y() - P.Y();
            const double den = dx * ey - dy * ex;
            if (den == 0) continue;
            const double wx = P.X() - A.X(), wy = P.Y() - A.Y();
            const double lam = (wx * ey - wy * ex) / den, mu = (wx * dy - wy * dx) / den;
            if (mu >= 0 && mu <= 1 && lam > 1e-9 && lam < 1 - 1e-9) out.push_back(lam);
          }
        }
      }
  }

  /// The curve with a vertex added inside every stretch of a chord that lies inside both trims while
  /// both its ends lie outside (a straight piece of a plane x plane line has chords of millimetres,
  /// and a face narrower than a chord was dropped whole: seed 8 of the generated parts, 1.1 mm).
  /// The stretches are found where the chord crosses the faces' trim pcurves; the clipping then
  /// finds the crossings by bisection as for any other vertex inside.
  /// Empty when nothing was added; `insOut`: per vertex of the result (or of `c`), inside both trims.
  std::optional<IntersectionCurve> refine(const IntersectionCurve& c, std::vector<char>& insOut) const {
    const std::size_t n = c.points.size();
    std::vector<char> ins(n);
    for (std::size_t k = 0; k < n; ++k) ins[k] = inside(c.uvA[k], c.stB[k]);
    if (n < 2) {
      insOut = std::move(ins);
      return std::nullopt;
    }
    std::vector<char> rIns;
    IntersectionCurve r;
    r.closed = c.closed;
    r.tangential = c.tangential;
    r.ends = c.ends;
    bool changed = false;
    const std::size_t chords = c.closed ? n : n - 1;
    std::vector<double> lam;
    for (std::size_t k = 0; k < n; ++k) {
      r.points.push_back(c.points[k]);
      r.uvA.push_back(c.uvA[k]);
      r.stB.push_back(c.stB[k]);
      rIns.push_back(ins[k]);
      const std::size_t j = (k + 1) % n;
      if (k >= chords || ins[k] || ins[j]) continue;
      try {
        if (!trimsA.built) buildTrims(trimsA, A, fa);
        if (!trimsB.built) buildTrims(trimsB, B, fb);
        // A chord across a periodic face's seam jumps by a period in (u,v): its lerp is elsewhere.
        const auto jumps = [](const FaceTrims& t, const Point2& p, const Point2& q) {
          return (t.pu > 0 && std::abs(q[0] - p[0]) > 0.5 * t.pu) || (t.pv > 0 && std::abs(q[1] - p[1]) > 0.5 * t.pv);
        };
        if (jumps(trimsA, c.uvA[k], c.uvA[j]) || jumps(trimsB, c.stB[k], c.stB[j])) continue;
        lam.clear();
        crossings(trimsA, c.uvA[k], c.uvA[j], lam);
        crossings(trimsB, c.stB[k], c.stB[j], lam);
      } catch (const Standard_Failure&) {
        lam.clear();  // no refinement of this chord: as before
      }
      if (lam.empty()) continue;
      lam.push_back(0.0);
      lam.push_back(1.0);
      std::sort(lam.begin(), lam.end());
      for (std::size_t q = 0; q + 1 < lam.size(); ++q) {
        if (lam[q + 1] - lam[q] < 1e-12) continue;
        const double mid = 0.5 * (lam[q] + lam[q + 1]);
        const Point2 uv = lerp2(c.uvA[k], c.uvA[j], mid), st = lerp2(c.stB[k], c.stB[j], mid);
        // Strictly inside both (not in a trim's band: a curve running along a trim, a shared edge in
        // a one-model check, crosses the trim polygons again and again and is not to be cut up).
        if (ca(uv) != model::TrimClass::Inside || cb(st) != model::TrimClass::Inside) continue;
        // Only a vertex that is one: on both faces within tol (a chord's lerp in 3D and in the
        // parameters is, on a straight or gently curved piece; anything else is left as before).
        const Point3 p = lerp3(c.points[k], c.points[j], mid);
        if (!(dist3(p, A.evaluateFace(fa, uv[0], uv[1])) <= tol && dist3(p, B.evaluateFace(fb, st[0], st[1])) <= tol)) continue;
        r.points.push_back(p);
        r.uvA.push_back(uv);
        r.stB.push_back(st);
        rIns.push_back(1);
        changed = true;
      }
    }
    if (!changed) {
      insOut = std::move(ins);
      return std::nullopt;
    }
    insOut = std::move(rIns);
    return r;
  }

  void clip(const IntersectionCurve& original, std::vector<IntersectionCurve>& out) const {
    std::vector<char> ins;
    const std::optional<IntersectionCurve> refined = refine(original, ins);
    const IntersectionCurve& in = refined ? *refined : original;
    const std::size_t n = in.points.size();
    if (n == 0) return;
    std::size_t firstOut = n;
    for (std::size_t k = 0; k < n; ++k)
      if (!ins[k] && firstOut == n) firstOut = k;
    if (firstOut == n) {  // entirely inside
      IntersectionCurve c = in;
      if (!c.closed && c.ends.size() == 2) {
        c.ends[0] = endLabel(c, 0, c.ends[0]);
        c.ends[1] = endLabel(c, n - 1, c.ends[1]);
      }
      out.push_back(std::move(c));
      return;
    }
    // Walk the vertex sequence (a closed curve from an outside vertex, once around).
    std::vector<std::size_t> order;
    if (in.closed) {
      for (std::size_t k = 0; k <= n; ++k) order.push_back((firstOut + k) % n);
    } else {
      for (std::size_t k = 0; k < n; ++k) order.push_back(k);
    }
    IntersectionCurve cur;
    bool open = false;
    auto push = [&](const Point3& p, const Point2& uv, const Point2& st) {
      cur.points.push_back(p);
      cur.uvA.push_back(uv);
      cur.stB.push_back(st);
    };
    for (std::size_t m = 0; m < order.size(); ++m) {
      const std::size_t k = order[m];
      if (ins[k]) {
        if (!open) {
          cur = IntersectionCurve{};
          cur.tangential = in.tangential;
          cur.ends = {"", ""};
          if (m > 0) {  // entering: crossing between previous (outside) and k
            Point3 p;
            Point2 uv, st;
            crossing(in, k, order[m - 1], p, uv, st, cur.ends[0]);
            push(p, uv, st);
          } else {
            cur.ends[0] = "@start";
          }
          open = true;
        }
        push(in.points[k], in.uvA[k], in.stB[k]);
      } else if (open) {
        Point3 p;
        Point2 uv, st;
        crossing(in, order[m - 1], k, p, uv, st, cur.ends[1]);
        push(p, uv, st);
        open = false;
        if (cur.points.size() >= 2) out.push_back(std::move(cur));
      }
    }
    if (open) {
      cur.ends[1] = "@end";
      if (cur.points.size() >= 2) out.push_back(std::move(cur));
    }
    for (auto& c : out) {
      if (c.ends.size() != 2) continue;
      if (c.ends[0] == "@start") c.ends[0] = endLabel(c, 0, in.ends.size() == 2 ? in.ends[0] : "");
      if (c.ends[1] == "@end") c.ends[1] = endLabel(c, c.points.size() - 1, in.ends.size() == 2 ? in.ends[1] : "");
    }
  }
};

}  // namespace

FacePairRecord intersectFacePair(const model::Model& A, const model::Model& B, const FacePairCandidates& c,
                                 const PatchSolver& solver, const IntersectOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  FacePairRecord rec;
  rec.faceA = c.faceA;
  rec.faceB = c.faceB;
  const double tol = options.tolerance;
  try {
    std::vector<stitch::Piece> pieces;
    std::vector<IsolatedPoint> isolated;
    std::size_t incomplete = 0;
    std::string firstReason;
    // The face pair's time limit and work budget are shared by its patch pairs: each gets an even
    // share of what the ones before it left (so one hard patch pair cannot starve the rest), and
    // once either is spent the rest are not started (and counted). A patch pair that spent its
    // share without finishing (a branch point, a tangency) is run again after the others, with an
    // even share of what they left among the pairs run again, when that is at least twice its
    // first share: the pairs that needed little leave most of the face pair's limits unused.
    std::uint64_t workUsed = 0;
    const Clipper clipper{A, B, c.faceA, c.faceB, tol, {}, {}};
    struct Outcome {
      IntersectionResult r;
      bool ran = false;
      bool spent = false;  ///< incomplete with its share of the time or the work used up
      double timeShare = 0;
      std::uint64_t workShare = 0;
    };
    std::vector<Outcome> outcomes(c.patchPairs.size());
    std::size_t notStarted = 0;
    std::string notStartedReason;
    bool cancelled = false;
    const auto elapsedNow = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
    const auto run = [&](std::size_t pairIndex, double timeShare, std::uint64_t workShare) {
      const auto [pa, pb] = c.patchPairs[pairIndex];
      IntersectOptions po = options;
      po.pointLikePiecesAsPoints = false;  // pieces are joined across patches below (stitch)
      po.splines = false;                  // ... so their splines would not survive the join
      po.timeLimit = timeShare;
      po.workBudget = workShare;
      const double started = elapsedNow();
      Outcome& out = outcomes[pairIndex];
      out.r = solver(A.patches()[pa].patch, B.patches()[pb].patch, po);
      out.ran = true;
      out.timeShare = timeShare;
      out.workShare = workShare;
      workUsed += out.r.stats.boxPairsTested;
      out.spent = out.r.status != ResultStatus::Complete &&
                  (out.r.stats.boxPairsTested >= workShare || (timeShare > 0 && elapsedNow() - started >= timeShare));
      if (options.cancel != nullptr && options.cancel->isCancelled()) cancelled = true;
    };
    for (std::size_t pairIndex = 0; pairIndex < c.patchPairs.size() && !cancelled; ++pairIndex) {
      const double elapsed = elapsedNow();
      const bool outOfTime = options.timeLimit > 0 && elapsed >= options.timeLimit;
      const bool outOfWork = workUsed >= options.workBudget;
      const std::size_t left = c.patchPairs.size() - pairIndex;  // this one and the ones after it
      if (outOfTime || outOfWork) {
        notStartedReason = outOfTime ? "face pair time limit" : "face pair work budget";
        notStarted = left;
        break;
      }
      run(pairIndex, options.timeLimit > 0 ? (options.timeLimit - elapsed) / static_cast<double>(left) : 0,
          std::max<std::uint64_t>(1, (options.workBudget - workUsed) / left));
    }
    if (!cancelled && notStarted == 0) {
      std::vector<std::size_t> again;
      for (std::size_t k = 0; k < outcomes.size(); ++k)
        if (outcomes[k].ran && outcomes[k].spent) again.push_back(k);
      for (std::size_t i = 0; i < again.size() && !cancelled; ++i) {
        const std::size_t left = again.size() - i;
        const double elapsed = elapsedNow();
        if ((options.timeLimit > 0 && elapsed >= options.timeLimit) || workUsed >= options.workBudget) break;
        const double timeShare = options.timeLimit > 0 ? (options.timeLimit - elapsed) / static_cast<double>(left) : 0;
        const std::uint64_t workShare = std::max<std::uint64_t>(1, (options.workBudget - workUsed) / left);
        const Outcome& first = outcomes[again[i]];
        const bool moreTime = options.timeLimit <= 0 || timeShare >= 2 * first.timeShare;
        const bool moreWork = workShare >= 2 * first.workShare;
        if (!(moreTime && moreWork)) continue;  // no more than it had: the same answer again
        run(again[i], timeShare, workShare);
      }
    }
    for (std::size_t pairIndex = 0; pairIndex < outcomes.size(); ++pairIndex) {
      if (!outcomes[pairIndex].ran) continue;
      const IntersectionResult& r = outcomes[pairIndex].r;
      const auto [pa, pb] = c.patchPairs[pairIndex];
      if (r.status != ResultStatus::Complete) {
        if (incomplete++ == 0) firstReason = r.statusReason.empty() ? "incomplete" : r.statusReason;
      }
      for (const IntersectionCurve& cv : r.curves) {
        stitch::Piece m{cv, A.patches()[pa].faceBox, B.patches()[pb].faceBox, pairIndex};
        for (auto& q : m.curve.uvA) q = A.faceParams(pa, q[0], q[1]);
        for (auto& q : m.curve.stB) q = B.faceParams(pb, q[0], q[1]);
        pieces.push_back(std::move(m));
      }
      for (const OverlapRegion& o : r.overlaps) {
        OverlapRegion m;
        for (const Point2& q : o.uvA) m.uvA.push_back(A.faceParams(pa, q[0], q[1]));
        for (const Point2& q : o.stB) m.stB.push_back(B.faceParams(pb, q[0], q[1]));
        if (!m.uvA.empty() && m.uvA.size() == m.stB.size() && clipper.anyInside(m)) {
          rec.overlaps.push_back(std::move(m));
          rec.overlapSources.push_back({pa, pb});
        }
      }
      for (const IsolatedPoint& ip : r.isolatedPoints) {
        IsolatedPoint m = ip;
        m.uvA = A.faceParams(pa, ip.uvA[0], ip.uvA[1]);
        m.stB = B.faceParams(pb, ip.stB[0], ip.stB[1]);
        isolated.push_back(m);
      }
    }
    if (notStarted > 0) {
      if (incomplete == 0) firstReason = notStartedReason;
      incomplete += notStarted;
    }
    if (cancelled) {
      const std::size_t never = static_cast<std::size_t>(std::count_if(outcomes.begin(), outcomes.end(), [](const Outcome& x) { return !x.ran; }));
      incomplete += std::max<std::size_t>(1, never);
      firstReason = "cancelled";
    }
    // Points within tol of a trim count as on it. A wider band moves the end of a curve that leaves
    // a face at a grazing angle theta by band / sin(theta): with 10 tol, screw x copy ends were up to
    // 6.3e-4 from BRepAlgoAPI_Section's, with tol 1.3e-5.
    stitch::StitchOptions so;
    so.tolerance = tol;
    so.faceA = A.faces()[static_cast<std::size_t>(c.faceA)].bounds;
    so.faceB = B.faces()[static_cast<std::size_t>(c.faceB)].bounds;
    const stitch::StitchResult st = stitch::stitch(std::move(pieces), std::move(isolated), so);
    for (const stitch::StitchedCurve& s : st.curves) {
      clipper.clip(s.curve, rec.curves);
      std::vector<std::pair<std::size_t, std::size_t>> from;
      for (std::size_t k : s.sources) from.push_back(c.patchPairs[k]);
      rec.curveSources.resize(rec.curves.size(), from);
    }
    for (const IsolatedPoint& ip : st.isolatedPoints)
      if (clipper.inside(ip.uvA, ip.stB)) rec.isolatedPoints.push_back(ip);
    if (incomplete > 0) {
      rec.status = "incomplete";
      rec.error = std::to_string(incomplete) + " of " + std::to_string(c.patchPairs.size()) +
                  " patch pairs incomplete (first: " + firstReason + ")";
    } else {
      // A curve cannot end inside a face: a piece found no partner (ends outside the trims are
      // where the neighbour patch was trimmed away, and are clipped off).
      const auto unjoined = std::count_if(st.knotEndParams.begin(), st.knotEndParams.end(),
                                          [&](const auto& e) { return clipper.inside(e.first, e.second); });
      if (unjoined > 0) {
        rec.status = "incomplete";
        rec.error = std::to_string(unjoined) + " curve ends at knot lines left unjoined by the stitching";
      }
    }
  } catch (const std::exception& e) {
    rec.status = "error";
    rec.error = e.what();
    rec.curves.clear();
    rec.curveSources.clear();
    rec.isolatedPoints.clear();
    rec.overlaps.clear();
    rec.overlapSources.clear();
  }
  rec.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rec;
}

nlohmann::json toJson(const FacePairRecord& r) {
  nlohmann::json j;
  j["face_a"] = r.faceA;
  j["face_b"] = r.faceB;
  j["status"] = r.status;
  j["error"] = r.error;
  nlohmann::json curves = nlohmann::json::array();
  for (const auto& c : r.curves) {
    nlohmann::json cj;
    cj["closed"] = c.closed;
    cj["points"] = c.points;
    cj["uv_a"] = c.uvA;
    cj["st_b"] = c.stB;
    cj["ends"] = c.ends;
    cj["tangential"] = c.tangential;
    if (&c - r.curves.data() < static_cast<std::ptrdiff_t>(r.curveSources.size()))
      cj["patch_pairs"] = r.curveSources[static_cast<std::size_t>(&c - r.curves.data())];
    curves.push_back(std::move(cj));
  }
  j["curves"] = std::move(curves);
  nlohmann::json iso = nlohmann::json::array();
  for (const auto& p : r.isolatedPoints) iso.push_back({{"point", p.point}, {"uv_a", p.uvA}, {"st_b", p.stB}});
  j["isolated_points"] = std::move(iso);
  nlohmann::json ov = nlohmann::json::array();
  for (std::size_t k = 0; k < r.overlaps.size(); ++k) {
    nlohmann::json oj{{"uv_a", r.overlaps[k].uvA}, {"st_b", r.overlaps[k].stB}};
    if (k < r.overlapSources.size()) oj["patch_pair"] = r.overlapSources[k];
    ov.push_back(std::move(oj));
  }
  j["overlaps"] = std::move(ov);
  j["seconds"] = r.seconds;
  return j;
}

FacePairRecord recordFromJson(const nlohmann::json& j) {
  FacePairRecord r;
  r.faceA = j.at("face_a").get<int>();
  r.faceB = j.at("face_b").get<int>();
  r.status = j.at("status").get<std::string>();
  r.error = j.value("error", std::string());
  for (const auto& cj : j.at("curves")) {
    IntersectionCurve c;
    c.closed = cj.at("closed").get<bool>();
    c.tangential = cj.value("tangential", false);
    c.points = cj.at("points").get<std::vector<Point3>>();
    c.uvA = cj.at("uv_a").get<std::vector<Point2>>();
    c.stB = cj.at("st_b").get<std::vector<Point2>>();
    c.ends = cj.at("ends").get<std::vector<std::string>>();
    r.curves.push_back(std::move(c));
    r.curveSources.push_back(cj.value("patch_pairs", std::vector<std::pair<std::size_t, std::size_t>>{}));
  }
  for (const auto& pj : j.value("isolated_points", nlohmann::json::array())) {
    IsolatedPoint p;
    p.point = pj.at("point").get<Point3>();
    p.uvA = pj.at("uv_a").get<Point2>();
    p.stB = pj.at("st_b").get<Point2>();
    r.isolatedPoints.push_back(p);
  }
  for (const auto& oj : j.value("overlaps", nlohmann::json::array())) {
    OverlapRegion o;
    o.uvA = oj.at("uv_a").get<std::vector<Point2>>();
    o.stB = oj.at("st_b").get<std::vector<Point2>>();
    r.overlaps.push_back(std::move(o));
    r.overlapSources.push_back(oj.value("patch_pair", std::pair<std::size_t, std::size_t>{}));
  }
  r.seconds = j.value("seconds", 0.0);
  return r;
}

}  // namespace zonotrace::batch
