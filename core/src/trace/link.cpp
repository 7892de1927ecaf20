#include "zonotrace/trace/link.hpp"

#include <algorithm>
#include <cmath>

namespace zonotrace::trace {
namespace {

const char* describe(EndKind k) {
  switch (k) {
    case EndKind::Stalled: return "marching stalled (step below the resolution limit)";
    case EndKind::Cancelled: return "cancelled";
    case EndKind::OutOfTime: return "time limit";
    default: return "";
  }
}

}  // namespace

TracedCurve traceBranch(const MarchContext& ctx, const Param4& seed, const Vec3& dir, MarchMode mode) {
  TracedCurve out;
  out.tangential = mode == MarchMode::Tangential;
  const MarchResult fwd = march(ctx, seed, dir, mode);
  if (fwd.end == EndKind::Closed) {
    out.q = fwd.q;
    out.closed = true;
    return out;
  }
  const MarchResult bwd = march(ctx, seed, -1.0 * dir, mode);
  out.q.assign(bwd.q.rbegin(), bwd.q.rend());
  out.q.insert(out.q.end(), fwd.q.begin() + 1, fwd.q.end());
  out.ends = {bwd.label, fwd.label};
  keepApproachOnCollapsedEdges(ctx, out.q);
  for (const MarchResult* m : {&bwd, &fwd})
    if (m->end == EndKind::Stalled || m->end == EndKind::Cancelled || m->end == EndKind::OutOfTime) {
      out.complete = false;
      out.problem = describe(m->end);
    }
  return out;
}

const std::vector<Vec3>& TracedCurve::points3(const BezierPatch& A, const BezierPatch& B) const {
  if (pointsOf_ != q) {
    points_.clear();
    points_.reserve(q.size());
    for (const Param4& q0 : q) {
      const Param4 x = clampToDomain(q0);
      points_.push_back(0.5 * (A.evaluate(x[0], x[1]) + B.evaluate(x[2], x[3])));
    }
    pointsOf_ = q;
  }
  return points_;
}

IntersectionCurve toResultCurve(const BezierPatch& A, const BezierPatch& B, const TracedCurve& c) {
  IntersectionCurve r;
  r.closed = c.closed;
  r.tangential = c.tangential;
  r.ends = c.closed ? std::vector<std::string>{} : c.ends;
  const std::vector<Vec3>& points = c.points3(A, B);
  for (std::size_t k = 0; k < c.q.size(); ++k) {
    const Param4 q = clampToDomain(c.q[k]);
    r.points.push_back({points[k][0], points[k][1], points[k][2]});
    r.uvA.push_back({q[0], q[1]});
    r.stB.push_back({q[2], q[3]});
  }
  return r;
}

bool liesOnCurves(const BezierPatch& A, const BezierPatch& B, const std::vector<TracedCurve>& curves, const Param4& q,
                  double tol3d, double paramSlack) {
  const Vec3 x = 0.5 * (A.evaluate(q[0], q[1]) + B.evaluate(q[2], q[3]));
  for (const auto& c : curves) {
    const std::size_t n = c.q.size();
    const std::size_t segs = c.closed ? n : (n > 0 ? n - 1 : 0);
    if (n == 1 && maxAbsDiff(c.q[0], q) <= paramSlack) return true;
    for (std::size_t k = 0; k < segs; ++k) {
      const Param4& p0 = c.q[k];
      const Param4& p1 = c.q[(k + 1) % n];
      // quick parameter-space rejection
      bool far = false;
      for (std::size_t i = 0; i < 4 && !far; ++i) {
        const double e = paramSlack + 0.25 * std::fabs(p1[i] - p0[i]);
        far = q[i] < std::min(p0[i], p1[i]) - e || q[i] > std::max(p0[i], p1[i]) + e;
      }
      if (far) continue;
      const Vec3 a = 0.5 * (A.evaluate(p0[0], p0[1]) + B.evaluate(p0[2], p0[3]));
      const Vec3 b = 0.5 * (A.evaluate(p1[0], p1[1]) + B.evaluate(p1[2], p1[3]));
      const Vec3 d = b - a;
      const double dd = dot(d, d);
      const double w = dd > 0 ? std::clamp(dot(x - a, d) / dd, 0.0, 1.0) : 0.0;
      // The true curve between two vertices is not straight in parameters: allow a quarter of
      // the chord's parameter extent on top of paramSlack.
      double slack = paramSlack;
      for (std::size_t i = 0; i < 4; ++i) slack = std::max(slack, paramSlack + 0.25 * std::fabs(p1[i] - p0[i]));
      if (norm(x - (a + w * d)) <= tol3d && maxAbsDiff(lerp(p0, p1, w), q) <= slack) return true;
    }
  }
  return false;
}

}  // namespace zonotrace::trace
