#include "zonotrace/trace/march.hpp"

#include <algorithm>
#include <cmath>

namespace zonotrace::trace {
namespace {

constexpr double kOvershoot = 0.25;  // the corrector may leave [0,1] by this much (to see exits)

Vec3 midpointAt(const MarchContext& c, const Param4& q) {
  return 0.5 * (c.A.evaluate(q[0], q[1]) + c.B.evaluate(q[2], q[3]));
}

bool outside(const Param4& q) {
  for (double x : q)
    if (x < -kEdgeSnap || x > 1 + kEdgeSnap) return true;
  return false;
}

double maxAbs(const Param4& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::fabs(x));
  return m;
}

// Both patches' second-order jets at one vertex: the pair (normals, tangent) and the curvature
// come from the same evaluation.
struct VertexJets {
  SurfaceJet a, b;
  PairEval e;
};

VertexJets jetsAt(const MarchContext& c, const Param4& q) {
  VertexJets v;
  v.a = c.A.evaluateJet(q[0], q[1]);
  v.b = c.B.evaluateJet(q[2], q[3]);
  v.e = pairEvalOf({v.a.position, v.a.du, v.a.dv}, {v.b.position, v.b.du, v.b.dv});
  return v;
}

// Curvature of the transversal intersection curve at a vertex along unit tangent T (march.hpp).
double curvature(const VertexJets& vj, const Vec3& T) {
  const SurfaceJet& ja = vj.a;
  const SurfaceJet& jb = vj.b;
  auto normalCurvature = [&](const SurfaceJet& j, Vec3& n) {
    n = normalized(cross(j.du, j.dv));
    SurfacePoint sp{j.position, j.du, j.dv};
    const auto v = parameterVelocity(sp, T);
    const Vec3 acc = (v[0] * v[0]) * j.duu + (2 * v[0] * v[1]) * j.duv + (v[1] * v[1]) * j.dvv;
    return dot(acc, n);
  };
  Vec3 nA, nB;
  const double kA = normalCurvature(ja, nA), kB = normalCurvature(jb, nB);
  const double cs = dot(nA, nB);
  const double s2 = dot(cross(nA, nB), cross(nA, nB));
  if (!(s2 > 0)) return 1e12;
  const double alpha = (kA - cs * kB) / s2, beta = (kB - cs * kA) / s2;
  const double k2 = alpha * alpha + beta * beta + 2 * alpha * beta * cs;
  return std::sqrt(std::max(k2, 0.0));
}

struct Projection {
  bool ok = false;
  Param4 q{};
  Vec3 p{};
};

// Newton onto the curve within the plane through p0 ⊥ n (mode picks the system).
Projection project(const MarchContext& c, const Param4& guess, const Vec3& p0, const Vec3& n, MarchMode mode) {
  NewtonProblem pr;
  pr.kind = mode == MarchMode::Transversal ? SystemKind::OnPlane : SystemKind::TangencyOnPlane;
  pr.planePoint = p0;
  pr.planeNormal = n;
  pr.lo = {-kOvershoot, -kOvershoot, -kOvershoot, -kOvershoot};
  pr.hi = {1 + kOvershoot, 1 + kOvershoot, 1 + kOvershoot, 1 + kOvershoot};
  pr.maxIterations = mode == MarchMode::Transversal ? 12 : 30;
  pr.target = 1e-5 * c.tol;
  const NewtonResult r = solveNewton(c.A, c.B, guess, pr);
  Projection out;
  out.ok = r.residualF <= 1e-2 * c.tol && std::fabs(r.residualR) <= 1e-2 * c.tol + r.residualF * 10;
  out.q = r.q;
  out.p = 0.5 * (r.pointA + r.pointB);
  return out;
}

// The chord qi→qj (points pi, pj: the vertices' midpoints) is acceptable when its midpoint lies
// within tol/2 of the curve. `start` (optional) is where the projection starts instead of the
// parameters' midpoint: the cubic Hermite midpoint from both ends' velocities lies O(h⁴) from
// the curve instead of O(h²), which saves the corrector an iteration; the verdict is the
// projection's either way.
bool chordOk(const MarchContext& c, const Param4& qi, const Vec3& pi, const Param4& qj, const Vec3& pj, MarchMode mode,
             const Param4* start = nullptr) {
  const Vec3 d = pj - pi;
  if (norm(d) < 1e-15) return true;
  const Vec3 m = 0.5 * (pi + pj);
  const Param4 qm = lerp(qi, qj, 0.5);
  const Projection pr = project(c, start != nullptr ? *start : qm, m, normalized(d), mode);
  if (!pr.ok) return false;
  if (maxAbsDiff(pr.q, qm) > std::max(maxAbsDiff(qi, qj), 1e-9)) return false;
  return norm(pr.p - m) <= 0.5 * c.tol;
}

bool cancelled(const MarchContext& c) { return c.cancel != nullptr && c.cancel->isCancelled(); }

}  // namespace

// True if the boundary edge of P with parameter `dir` (0: u, 1: v) fixed at `bound` is one point
// to within a thousandth of the tolerance (its control polygon is that short).
bool edgeCollapsed(const BezierPatch& P, int dir, double bound, double tol) {
  const int p = P.degreeU(), q = P.degreeV();
  const int n = dir == 0 ? q : p;
  double length = 0;
  for (int k = 0; k < n; ++k) {
    const Vec3 a = dir == 0 ? P.point(bound == 0 ? 0 : p, k) : P.point(k, bound == 0 ? 0 : q);
    const Vec3 b = dir == 0 ? P.point(bound == 0 ? 0 : p, k + 1) : P.point(k + 1, bound == 0 ? 0 : q);
    length += norm(b - a);
  }
  return length <= 1e-3 * tol;
}

void keepApproachOnCollapsedEdges(const MarchContext& ctx, std::vector<Param4>& q) {
  if (q.size() < 2) return;
  for (const bool front : {true, false}) {
    Param4& e = front ? q.front() : q.back();
    const Param4& next = front ? q[1] : q[q.size() - 2];
    for (int k = 0; k < 4; ++k) {
      const double x = e[static_cast<std::size_t>(k)];
      const double bound = std::fabs(x) <= kEdgeSnap ? 0 : (std::fabs(x - 1) <= kEdgeSnap ? 1 : -1);
      if (bound < 0 || !edgeCollapsed(k < 2 ? ctx.A : ctx.B, k % 2, bound, ctx.tol)) continue;
      e[static_cast<std::size_t>(k ^ 1)] = next[static_cast<std::size_t>(k ^ 1)];
    }
  }
}

std::string edgeLabel(int index, double bound) {
  static const char* names[4] = {"a:u=", "a:v=", "b:s=", "b:t="};
  return std::string(names[index]) + (bound == 0 ? "0" : "1");
}

Vec3 curveDirection(const MarchContext& ctx, const Param4& q, MarchMode mode) {
  if (mode == MarchMode::Transversal) return evaluatePair(ctx.A, ctx.B, q).tangent;
  const TangencyInfo info = classifyTangency(ctx.A, ctx.B, q);
  return info.kind == TangencyKind::Curve ? info.curveDirection : Vec3{0, 0, 0};
}

MarchResult march(const MarchContext& c, const Param4& start, const Vec3& dir0, MarchMode mode) {
  MarchResult res;
  res.q.push_back(start);
  Param4 q = start;
  Vec3 P = midpointAt(c, q);
  const Vec3 P0 = P;
  Vec3 Pprev = P;  // the previous vertex's point
  Vec3 dir = dir0;
  double hPrev = 0;  // last accepted step (0: none yet)
  double travelled = 0;
  double kappaDiscrete = 0;  // tangential mode: curvature from the turning of the direction
  // Transversal mode: both patches' jets at q, evaluated once per vertex (at acceptance) and used
  // for the next step's tangent, velocity and curvature.
  const bool transversal = mode == MarchMode::Transversal;
  VertexJets vj;
  if (transversal) vj = jetsAt(c, q);

  // Collapsed edges (coordinate k at `bound`: the whole edge is one 3D point, a pole or an apex).
  struct CollapsedEdge { int k; double bound; Vec3 point; };
  std::vector<CollapsedEdge> collapsed;
  for (int k = 0; k < 4; ++k)
    for (const double bound : {0.0, 1.0}) {
      const BezierPatch& S = k < 2 ? c.A : c.B;
      if (edgeCollapsed(S, k % 2, bound, c.tol))
        collapsed.push_back({k, bound, k % 2 == 0 ? S.evaluate(bound, 0.5) : S.evaluate(0.5, bound)});
    }

  while (true) {
    if (cancelled(c)) {
      res.end = EndKind::Cancelled;
      return res;
    }
    if (std::chrono::steady_clock::now() > c.deadline) {
      res.end = EndKind::OutOfTime;
      return res;
    }
    // Arriving at a collapsed edge: within tol/4 of its point and heading there (or, after a
    // step, not moving away from it), the curve has reached it. Otherwise steps shrink without
    // end (the parameter speed along the edge grows as 1 / the distance to it), or the march
    // follows the edge itself, which solves the system exactly in parameters but is one 3D
    // point. The edge point ends the branch, with the free coordinate kept.
    for (const CollapsedEdge& ce : collapsed) {
      const Vec3 d = ce.point - P;
      if (norm(d) > 0.25 * c.tol) continue;
      const bool approaching = dot(d, dir) > 0 || (res.q.size() >= 2 && norm(ce.point - Pprev) >= norm(d));
      if (!approaching) continue;
      Param4 qe = q;
      qe[static_cast<std::size_t>(ce.k)] = ce.bound;
      if (qe != q) res.q.push_back(qe);
      res.end = EndKind::Boundary;
      res.label = edgeLabel(ce.k, ce.bound);
      return res;
    }
    if (res.q.size() >= c.maxVertices) {
      res.end = EndKind::Stalled;
      return res;
    }
    const PairEval e = transversal ? vj.e : evaluatePair(c.A, c.B, q);
    const Param4 vel = pairVelocity(e, dir);
    const double vmax = std::max(maxAbs(vel), 1e-300);
    double kappa = transversal ? curvature(vj, dir) : kappaDiscrete;
    kappa = std::max(kappa, 1e-9);
    double h = std::sqrt(2.0 * c.tol / kappa);  // sagitta κh²/8 = tol/4
    h = std::min(h, kMaxParamStep / vmax);
    if (hPrev > 0) h = std::min(h, 2 * hPrev);
    const double hMin = 1e-13 / vmax;

    // Closed loop: the start lies within about one step ahead.
    {
      const Vec3 d = P0 - P;
      const double dist = norm(d);
      if (res.q.size() >= 3 && travelled > 2 * dist && dist <= 1.2 * h && dot(d, dir) > 0.3 * dist &&
          maxAbsDiff(q, start) <= 2.5 * h * vmax + 1e-12) {
        if (chordOk(c, q, P, start, P0, mode)) {
          res.end = EndKind::Closed;
          return res;
        }
        h = std::min(h, 0.5 * dist);
      }
    }

    bool accepted = false;
    while (!accepted) {
      if (h < hMin) {
        // Stalled on a domain edge: the curve leaves the domain here (the corrector cannot step
        // across the edge). Ending it there is safe: the certificate still matches every leaf's
        // crossings, so a curve that in fact went on would leave a root unmatched and be seeded.
        for (int k = 0; k < 4; ++k) {
          const double x = q[static_cast<std::size_t>(k)];
          if (std::fabs(x) <= kEdgeSnap || std::fabs(x - 1) <= kEdgeSnap) {
            res.end = EndKind::Boundary;
            res.label = edgeLabel(k, std::fabs(x) <= kEdgeSnap ? 0 : 1);
            return res;
          }
        }
        res.end = EndKind::Stalled;
        return res;
      }
      Param4 qp;
      for (int k = 0; k < 4; ++k) qp[static_cast<std::size_t>(k)] = q[static_cast<std::size_t>(k)] + h * vel[static_cast<std::size_t>(k)];
      const Vec3 Pp = P + h * dir;
      const Projection pr = project(c, qp, Pp, dir, mode);
      if (!pr.ok) {
        h *= 0.5;
        continue;
      }
      const double step = norm(pr.p - P);
      if (step > 1.5 * h || step < 0.3 * h) {  // converged onto something else
        h *= 0.5;
        continue;
      }
      // 1. Leaving a domain: clip onto the first edge crossed.
      if (outside(pr.q)) {
        int kBest = -1;
        double lamBest = 2, bound = 0;
        for (int k = 0; k < 4; ++k) {
          const auto i = static_cast<std::size_t>(k);
          double b = -1;
          if (pr.q[i] < -kEdgeSnap) b = 0;
          if (pr.q[i] > 1 + kEdgeSnap) b = 1;
          if (b < 0) continue;
          const double den = pr.q[i] - q[i];
          const double lam = std::fabs(den) > 0 ? (b - q[i]) / den : 0;
          if (lam < lamBest) {
            lamBest = lam;
            kBest = k;
            bound = b;
          }
        }
        const Param4 q0 = lerp(q, pr.q, std::clamp(lamBest, 0.0, 1.0));
        const NewtonResult r =
            solveFixed(c.A, c.B, q0, kBest, bound, 1e-5 * c.tol,
                       mode == MarchMode::Transversal ? SystemKind::Intersection : SystemKind::Tangency);
        if (!(r.residualF <= 1e-2 * c.tol) || maxAbsDiff(r.q, q0) > 2 * maxAbsDiff(q, pr.q) + 1e-9) {
          h *= 0.5;
          continue;
        }
        Param4 qc = clampToDomain(r.q);
        // On a collapsed edge (a pole, an apex: the whole edge is one 3D point) every value of the
        // free coordinate solves the edge system, and Newton may drift along it: keep the value
        // the curve arrives with (the clip interpolation), so the polyline stays monotone there.
        {
          const int freeIndex = kBest ^ 1;  // u <-> v on A, s <-> t on B
          if (edgeCollapsed(kBest < 2 ? c.A : c.B, kBest % 2, bound, c.tol))
            qc[static_cast<std::size_t>(freeIndex)] = std::clamp(q0[static_cast<std::size_t>(freeIndex)], 0.0, 1.0);
        }
        if (norm(midpointAt(c, qc) - P) < 1e-13) {  // already on that edge
          res.q.back() = qc;
          res.end = EndKind::Boundary;
          res.label = edgeLabel(kBest, bound);
          return res;
        }
        if (!chordOk(c, q, P, qc, midpointAt(c, qc), mode)) {
          h *= 0.5;
          continue;
        }
        res.q.push_back(qc);
        res.end = EndKind::Boundary;
        res.label = edgeLabel(kBest, bound);
        return res;
      }
      const Param4 qn = clampToDomain(pr.q);  // within kEdgeSnap: on the edge
      VertexJets vjn;
      if (transversal) vjn = jetsAt(c, qn);
      Vec3 dn = transversal ? vjn.e.tangent : curveDirection(c, qn, mode);
      if (dot(dn, dir) < 0) dn = -1.0 * dn;
      // 2. A singular point in the step: orientation flip, sharp turn or vanishing sigma.
      if (transversal) {
        const PairEval& en = vjn.e;
        const Vec3 raw = en.tangent;
        const bool flip = dot(raw, dir) * dot(e.tangent, dir) < 0;
        const bool sharp = dot(raw, dir) * dot(raw, dir) < 0.75 && !flip;
        if (flip || sharp || en.sigma < kSigmaStop) {
          const double w = flip ? e.sigma / (e.sigma + en.sigma) : 1.0;
          Param4 qs;
          if (locateSingularPoint(c.A, c.B, lerp(q, qn, w), c.tol, qs) &&
              norm(midpointAt(c, qs) - P) <= 2 * h) {
            if (c.singulars != nullptr) qs = c.singulars->snap(qs, TangencyKind::Branch).q;
            if (chordOk(c, q, P, qs, midpointAt(c, qs), mode) || h < 1e-9) {
              res.q.push_back(qs);
              res.end = EndKind::Branch;
              res.label = "branch";
              return res;
            }
          }
          if (h * 0.5 >= hMin) {
            h *= 0.5;
            continue;
          }
          res.end = EndKind::Stalled;
          return res;
        }
      } else if (norm(dn) == 0) {  // tangential curve stops being tangential
        h *= 0.5;
        if (h < 1e-9) {
          res.end = EndKind::Branch;
          res.label = "branch";
          return res;
        }
        continue;
      }
      // 3. Chord check.
      const Vec3 Pn = transversal ? vjn.e.midpoint() : midpointAt(c, qn);
      Param4 hermite{};
      if (transversal) {  // q(1/2) of the cubic Hermite with end derivatives L·velocity
        const Param4 veln = pairVelocity(vjn.e, dn);
        const double L = norm(Pn - P);
        for (std::size_t k = 0; k < 4; ++k) hermite[k] = 0.5 * (q[k] + qn[k]) + 0.125 * L * (vel[k] - veln[k]);
      }
      if (!chordOk(c, q, P, qn, Pn, mode, transversal ? &hermite : nullptr)) {
        h *= 0.5;
        continue;
      }
      if (mode == MarchMode::Tangential) {
        const double turn = std::acos(std::clamp(dot(dn, dir), -1.0, 1.0));
        kappaDiscrete = turn / std::max(norm(Pn - P), 1e-300);
      }
      travelled += norm(Pn - P);
      Pprev = P;
      res.q.push_back(qn);
      q = qn;
      P = Pn;
      if (transversal) vj = vjn;
      dir = dn;
      hPrev = h;
      accepted = true;
    }
  }
}

}  // namespace zonotrace::trace
