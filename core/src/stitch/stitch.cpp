// Stitching of patch-pair curves into face-pair curves (see stitch.hpp for the contract).
#include "zonotrace/stitch/stitch.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

namespace zonotrace::stitch {
namespace {

double dist3(const Point3& a, const Point3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

double pointSegment(const Point3& x, const Point3& a, const Point3& b) {
  const Point3 d{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  double t = dd > 0 ? ((x[0] - a[0]) * d[0] + (x[1] - a[1]) * d[1] + (x[2] - a[2]) * d[2]) / dd : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return dist3(x, Point3{a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]});
}

double distanceToCurve(const Point3& x, const IntersectionCurve& c) {
  const std::size_t n = c.points.size();
  if (n == 1) return dist3(x, c.points[0]);
  double d = INFINITY;
  const std::size_t segs = c.closed ? n : n - 1;
  for (std::size_t k = 0; k < segs; ++k) d = std::min(d, pointSegment(x, c.points[k], c.points[(k + 1) % n]));
  return d;
}

double length(const IntersectionCurve& c) {
  double s = 0;
  const std::size_t n = c.points.size();
  for (std::size_t k = 0; k + 1 < n; ++k) s += dist3(c.points[k], c.points[k + 1]);
  if (c.closed && n > 2) s += dist3(c.points[n - 1], c.points[0]);
  return s;
}

struct Bounds {
  Point3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  explicit Bounds(const IntersectionCurve& c) {
    for (const Point3& p : c.points)
      for (std::size_t i = 0; i < 3; ++i) {
        lo[i] = std::min(lo[i], p[i]);
        hi[i] = std::max(hi[i], p[i]);
      }
  }
  bool within(const Bounds& o, double grow) const {
    for (std::size_t i = 0; i < 3; ++i)
      if (lo[i] < o.lo[i] - grow || hi[i] > o.hi[i] + grow) return false;
    return true;
  }
};

// Where an end lies, from its engine label ("a:u=1": on the u = 1 edge of the pair's A patch).
enum class EndPlace { Interior, Knot, FaceEdge, Branch };
struct EndInfo {
  EndPlace place = EndPlace::Interior;
  int side = 0;       // 0: patch A, 1: patch B (Knot / FaceEdge)
  int coordinate = 0; // 0: u (or s), 1: v (or t)
  int bound = 0;      // 0: lower, 1: upper face edge (FaceEdge)
};

EndInfo classify(const std::string& label, const Piece& p, const StitchOptions& o) {
  EndInfo e;
  if (label == "branch") {
    e.place = EndPlace::Branch;
    return e;
  }
  if (label.size() != 5 || (label[0] != 'a' && label[0] != 'b') || label[1] != ':' || label[3] != '=') return e;
  e.side = label[0] == 'a' ? 0 : 1;
  e.coordinate = (label[2] == 'u' || label[2] == 's') ? 0 : 1;
  const bool upper = label[4] == '1';
  const ParamBox& box = e.side == 0 ? p.boxA : p.boxB;
  const ParamBox& face = e.side == 0 ? o.faceA : o.faceB;
  const double edge = e.coordinate == 0 ? (upper ? box.u1 : box.u0) : (upper ? box.v1 : box.v0);
  const double lo = e.coordinate == 0 ? face.u0 : face.v0, hi = e.coordinate == 0 ? face.u1 : face.v1;
  const double eps = 1e-12 * std::max({1.0, std::fabs(lo), std::fabs(hi)});
  if (std::fabs(edge - lo) <= eps || std::fabs(edge - hi) <= eps) {
    e.place = EndPlace::FaceEdge;
    e.bound = std::fabs(edge - hi) <= eps ? 1 : 0;
  } else {
    e.place = EndPlace::Knot;
  }
  return e;
}

void reverseCurve(IntersectionCurve& c) {
  std::reverse(c.points.begin(), c.points.end());
  std::reverse(c.uvA.begin(), c.uvA.end());
  std::reverse(c.stB.begin(), c.stB.end());
  if (c.ends.size() == 2) std::swap(c.ends[0], c.ends[1]);
}

// Appends x (x.front() is the junction with c.back(): kept once, c's vertex).
void append(IntersectionCurve& c, const IntersectionCurve& x) {
  c.points.insert(c.points.end(), x.points.begin() + 1, x.points.end());
  c.uvA.insert(c.uvA.end(), x.uvA.begin() + 1, x.uvA.end());
  c.stB.insert(c.stB.end(), x.stB.begin() + 1, x.stB.end());
  c.ends[1] = x.ends[1];
  c.tangential = c.tangential || x.tangential;
}

}  // namespace

StitchResult stitch(std::vector<Piece> pieces, std::vector<IsolatedPoint> isolated, const StitchOptions& o) {
  StitchResult res;
  const double tol = o.tolerance;
  std::erase_if(pieces, [](const Piece& p) { return p.curve.points.empty(); });
  for (Piece& p : pieces)
    if (!p.curve.closed && p.curve.ends.size() != 2) p.curve.ends = {"", ""};

  // 1. Short open pieces (a curve cutting a patch's corner, or passing it at a point) are no
  //    curves of their own: the pieces on either side meet within the junction distance. Their
  //    ends remain as evidence of where the curve is (a face edge, a branch point).
  std::vector<double> len(pieces.size());
  for (std::size_t i = 0; i < pieces.size(); ++i) len[i] = length(pieces[i].curve);
  std::vector<char> dropped(pieces.size(), 0);
  struct Evidence { Point3 x; EndInfo info; };
  std::vector<Evidence> evidence;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    if (pieces[i].curve.closed || len[i] > 2 * tol) continue;
    dropped[i] = 1;
    for (int e = 0; e < 2; ++e)
      evidence.push_back({e == 0 ? pieces[i].curve.points.front() : pieces[i].curve.points.back(),
                          classify(pieces[i].curve.ends[static_cast<std::size_t>(e)], pieces[i], o)});
  }
  // Copies: longest first, so a piece is compared with the ones it could be a copy of.
  std::vector<std::size_t> order(pieces.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return len[a] > len[b]; });
  std::vector<Bounds> bounds;
  for (const Piece& p : pieces) bounds.emplace_back(p.curve);
  for (std::size_t oi = 0; oi < order.size(); ++oi) {
    const std::size_t i = order[oi];
    if (dropped[i]) continue;
    for (std::size_t oj = 0; oj < oi && !dropped[i]; ++oj) {
      const std::size_t j = order[oj];
      if (dropped[j] || !bounds[i].within(bounds[j], tol)) continue;
      const bool copy = std::all_of(pieces[i].curve.points.begin(), pieces[i].curve.points.end(),
                                    [&](const Point3& x) { return distanceToCurve(x, pieces[j].curve) <= tol; });
      if (copy) {
        dropped[i] = 1;
        ++res.copiesDropped;
      }
    }
  }

  // 2. Junctions among the open ends of the kept pieces. End id = 2·piece + (0 front, 1 back).
  std::vector<std::size_t> ends;
  for (std::size_t i = 0; i < pieces.size(); ++i)
    if (!dropped[i] && !pieces[i].curve.closed) {
      ends.push_back(2 * i);
      ends.push_back(2 * i + 1);
    }
  const auto endPoint = [&](std::size_t e) -> const Point3& {
    const auto& pts = pieces[e / 2].curve.points;
    return e % 2 == 0 ? pts.front() : pts.back();
  };
  std::vector<EndInfo> infoOf(2 * pieces.size());  // by end id, classified once
  for (std::size_t e : ends) infoOf[e] = classify(pieces[e / 2].curve.ends[e % 2], pieces[e / 2], o);
  const auto endInfo = [&](std::size_t e) -> const EndInfo& { return infoOf[e]; };
  // Single linkage within 2·tol (union-find over the ends).
  std::vector<std::size_t> parent(ends.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (std::size_t a = 0; a < ends.size(); ++a)
    for (std::size_t b = a + 1; b < ends.size(); ++b)
      if (dist3(endPoint(ends[a]), endPoint(ends[b])) <= 2 * tol) parent[find(a)] = find(b);
  std::vector<std::vector<std::size_t>> groups(ends.size());
  for (std::size_t a = 0; a < ends.size(); ++a) groups[find(a)].push_back(a);

  const auto unpaired = [&](std::size_t e) {
    const IntersectionCurve& c = pieces[e / 2].curve;
    const std::size_t k = e % 2 == 0 ? 0 : c.points.size() - 1;
    res.knotEndParams.emplace_back(c.uvA[k], c.stB[k]);
    ++res.knotEnds;
  };
  std::vector<std::size_t> partner(2 * pieces.size(), SIZE_MAX);
  for (const auto& g : groups) {
    if (g.empty()) continue;
    bool branch = g.size() >= 3, faceEdge = false;
    for (std::size_t a : g) branch = branch || endInfo(ends[a]).place == EndPlace::Branch;
    for (const Evidence& ev : evidence)
      for (std::size_t a : g)
        if (dist3(ev.x, endPoint(ends[a])) <= 2 * tol) {
          branch = branch || ev.info.place == EndPlace::Branch;
          faceEdge = faceEdge || ev.info.place == EndPlace::FaceEdge;
        }
    if (branch) {
      for (std::size_t a : g) pieces[ends[a] / 2].curve.ends[ends[a] % 2] = "branch";
      ++res.branchPoints;
      continue;
    }
    if (g.size() == 1) {  // an end; on a knot line only a stitching failure, unless at the face's edge
      if (endInfo(ends[g[0]]).place == EndPlace::Knot && !faceEdge) unpaired(ends[g[0]]);
      continue;
    }
    const EndInfo e0 = endInfo(ends[g[0]]), e1 = endInfo(ends[g[1]]);
    const bool knots = e0.place == EndPlace::Knot && e1.place == EndPlace::Knot;
    const bool seam = e0.place == EndPlace::FaceEdge && e1.place == EndPlace::FaceEdge && e0.side == e1.side &&
                      e0.coordinate == e1.coordinate && e0.bound != e1.bound;
    if (knots || seam) {
      partner[ends[g[0]]] = ends[g[1]];
      partner[ends[g[1]]] = ends[g[0]];
    } else if (!faceEdge) {
      for (std::size_t a : g)
        if (endInfo(ends[a]).place == EndPlace::Knot) unpaired(ends[a]);
    }
  }

  // 3. Chains. Start from pieces with a free end (open chains), then the remaining cycles.
  std::vector<char> used(pieces.size(), 0);
  const auto walk = [&](std::size_t start, bool startReversed) {
    StitchedCurve out;
    IntersectionCurve cur = pieces[start].curve;
    if (startReversed) reverseCurve(cur);
    used[start] = 1;
    out.sources.push_back(pieces[start].source);
    std::size_t tailEnd = 2 * start + (startReversed ? 0 : 1);  // the end at cur.back()
    bool closed = false;
    for (;;) {
      const std::size_t next = partner[tailEnd];
      if (next == SIZE_MAX) break;
      const std::size_t pi = next / 2;
      if (pi == start && next == 2 * start + (startReversed ? 1 : 0)) {
        closed = true;
        break;
      }
      if (used[pi]) break;
      IntersectionCurve x = pieces[pi].curve;
      if (next % 2 == 1) reverseCurve(x);  // enter through its back: walk it backwards
      append(cur, x);
      used[pi] = 1;
      if (std::find(out.sources.begin(), out.sources.end(), pieces[pi].source) == out.sources.end())
        out.sources.push_back(pieces[pi].source);
      tailEnd = next ^ 1u;
    }
    if (closed && cur.points.size() >= 3) {
      cur.points.pop_back();  // the junction with the start, kept as the first vertex
      cur.uvA.pop_back();
      cur.stB.pop_back();
      cur.closed = true;
      cur.ends.clear();
    }
    out.curve = std::move(cur);
    return out;
  };
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    if (dropped[i] || used[i]) continue;
    if (pieces[i].curve.closed) {
      used[i] = 1;
      res.curves.push_back({pieces[i].curve, {pieces[i].source}});
      continue;
    }
    const bool frontFree = partner[2 * i] == SIZE_MAX, backFree = partner[2 * i + 1] == SIZE_MAX;
    if (frontFree) res.curves.push_back(walk(i, false));
    else if (backFree) res.curves.push_back(walk(i, true));
  }
  for (std::size_t i = 0; i < pieces.size(); ++i)
    if (!dropped[i] && !used[i]) res.curves.push_back(walk(i, false));  // cycles

  // Isolated points: once, and not on a curve.
  for (const IsolatedPoint& ip : isolated) {
    const bool onCurve = std::any_of(res.curves.begin(), res.curves.end(),
                                     [&](const StitchedCurve& c) { return distanceToCurve(ip.point, c.curve) <= tol; });
    const bool dup = std::any_of(res.isolatedPoints.begin(), res.isolatedPoints.end(),
                                 [&](const IsolatedPoint& q) { return dist3(q.point, ip.point) <= 2 * tol; });
    if (!onCurve && !dup) res.isolatedPoints.push_back(ip);
  }
  return res;
}

}  // namespace zonotrace::stitch
