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

  // 1. Lengths. A short open piece (at most the junction distance 2·tol: a curve cutting a
  //    patch's corner, or crossing a patch narrower than the junction distance) is part of the
  //    curve like any other piece, but its two ends are one junction node (below).
  std::vector<double> len(pieces.size());
  for (std::size_t i = 0; i < pieces.size(); ++i) len[i] = length(pieces[i].curve);
  std::vector<char> dropped(pieces.size(), 0), isShort(pieces.size(), 0);
  for (std::size_t i = 0; i < pieces.size(); ++i) isShort[i] = !pieces[i].curve.closed && len[i] <= 2 * tol;
  // Copies: longest first, so a piece is compared with the ones it could be a copy of. A short
  // piece is a copy only of another short piece with its ends at the other's ends (every vertex
  // of a corner-cutting piece lies within tol of the piece it continues, and at a coarse
  // tolerance of the next short piece of its chain; it is neither found again).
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
      if (dropped[j] || (isShort[i] && !isShort[j]) || !bounds[i].within(bounds[j], tol)) continue;
      if (isShort[i]) {  // the same stretch, end to end (not the next short piece of a chain)
        const IntersectionCurve &a = pieces[i].curve, &b = pieces[j].curve;
        const double e = 0.1 * tol;  // both the engine's solutions on the same patch edges
        const bool same = (dist3(a.points.front(), b.points.front()) <= e && dist3(a.points.back(), b.points.back()) <= e) ||
                          (dist3(a.points.front(), b.points.back()) <= e && dist3(a.points.back(), b.points.front()) <= e);
        if (!same) continue;
      }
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
  const auto endIndex = [&](std::size_t e) { return e % 2 == 0 ? std::size_t{0} : pieces[e / 2].curve.points.size() - 1; };
  std::vector<EndInfo> infoOf(2 * pieces.size());  // by end id, classified once
  for (std::size_t e : ends) infoOf[e] = classify(pieces[e / 2].curve.ends[e % 2], pieces[e / 2], o);
  const auto endInfo = [&](std::size_t e) -> const EndInfo& { return infoOf[e]; };
  const auto isSeam = [&](std::size_t x, std::size_t y) {
    const EndInfo &a = endInfo(x), &b = endInfo(y);
    return a.place == EndPlace::FaceEdge && b.place == EndPlace::FaceEdge && a.side == b.side &&
           a.coordinate == b.coordinate && a.bound != b.bound;
  };
  // Two ends may be joined: both on knot lines, or on the two edges of a seam.
  const auto compatible = [&](std::size_t x, std::size_t y) {
    return (endInfo(x).place == EndPlace::Knot && endInfo(y).place == EndPlace::Knot) || isSeam(x, y);
  };
  const auto joinable = [&](std::size_t x) { return endInfo(x).place == EndPlace::Knot || endInfo(x).place == EndPlace::FaceEdge; };
  // The ends x and y are neighbours: each lies in the closure of the domain of the other's patch
  // pair, in both parameter planes. A coordinate in which both lie on the face's own edge is not
  // compared (the face may close onto itself there: a seam, whose two edges are one curve in 3D).
  // Slack: rounding of the mapped box edges and of the engine's edge solutions.
  const auto onFaceEdge = [&](double t, double lo, double hi) {
    const double s = 1e-9 * std::max({1.0, std::fabs(lo), std::fabs(hi)});
    return std::fabs(t - lo) <= s || std::fabs(t - hi) <= s;
  };
  const auto inside = [](double t, double lo, double hi) {
    const double s = 1e-6 * (hi - lo) + 1e-12 * std::max({1.0, std::fabs(lo), std::fabs(hi)});
    return t >= lo - s && t <= hi + s;
  };
  const auto adjacent = [&](std::size_t x, std::size_t y) {
    const IntersectionCurve &cx = pieces[x / 2].curve, &cy = pieces[y / 2].curve;
    const std::size_t kx = endIndex(x), ky = endIndex(y);
    const Piece &px = pieces[x / 2], &py = pieces[y / 2];
    for (int plane = 0; plane < 2; ++plane)
      for (int c = 0; c < 2; ++c) {
        const Point2& qx = plane == 0 ? cx.uvA[kx] : cx.stB[kx];
        const Point2& qy = plane == 0 ? cy.uvA[ky] : cy.stB[ky];
        const ParamBox& face = plane == 0 ? o.faceA : o.faceB;
        const ParamBox& bx = plane == 0 ? px.boxA : px.boxB;
        const ParamBox& by = plane == 0 ? py.boxA : py.boxB;
        const double flo = c == 0 ? face.u0 : face.v0, fhi = c == 0 ? face.u1 : face.v1;
        const std::size_t ci = static_cast<std::size_t>(c);
        if (onFaceEdge(qx[ci], flo, fhi) && onFaceEdge(qy[ci], flo, fhi)) continue;
        if (!inside(qx[ci], c == 0 ? by.u0 : by.v0, c == 0 ? by.u1 : by.v1)) return false;
        if (!inside(qy[ci], c == 0 ? bx.u0 : bx.v0, c == 0 ? bx.u1 : bx.v1)) return false;
      }
    return true;
  };
  // Junction candidates: compatible ends within 2·tol of different pieces (or the two ends of one
  // long piece: a seam), neighbours in both parameter planes. An end with no such neighbour falls
  // back to every compatible end within 2·tol.
  const std::size_t m = ends.size();
  std::vector<std::vector<std::size_t>> cand(m);  // by index into `ends`
  std::vector<char> adjacentCand(m, 0);
  for (std::size_t a = 0; a < m; ++a)
    for (std::size_t b = a + 1; b < m; ++b) {
      const std::size_t x = ends[a], y = ends[b];
      if (x / 2 == y / 2 && isShort[x / 2]) continue;
      if (!compatible(x, y) || dist3(endPoint(x), endPoint(y)) > 2 * tol) continue;
      const bool adj = adjacent(x, y);
      if (adj && !adjacentCand[a]) cand[a].clear();
      if (adj && !adjacentCand[b]) cand[b].clear();
      if (adj || !adjacentCand[a]) cand[a].push_back(b);
      if (adj || !adjacentCand[b]) cand[b].push_back(a);
      adjacentCand[a] = adjacentCand[a] || adj;
      adjacentCand[b] = adjacentCand[b] || adj;
    }
  // Groups (union-find): a short piece's two ends; junction candidates; and an end on the face's
  // edge or labelled `branch` with every end within 2·tol of it, as evidence of a branch point (or
  // of where the curve leaves the face). An end inside its patch pair without a label (a touching
  // point kept as a piece) is no evidence: at a coarse tolerance it lies within 2·tol of the
  // junctions on either side and would merge them.
  std::vector<std::size_t> parent(m);
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<std::size_t> slot(2 * pieces.size(), SIZE_MAX);  // end id -> index into `ends`
  for (std::size_t a = 0; a < m; ++a) slot[ends[a]] = a;
  for (std::size_t a = 0; a < m; ++a) {
    const std::size_t x = ends[a];
    if (isShort[x / 2]) parent[find(a)] = find(slot[x ^ 1u]);
    for (std::size_t b : cand[a]) parent[find(a)] = find(b);
    if (endInfo(x).place == EndPlace::Branch || endInfo(x).place == EndPlace::FaceEdge)
      for (std::size_t b = 0; b < m; ++b)
        if (b != a && (ends[b] / 2 != x / 2 || !isShort[x / 2]) && !(endInfo(x).place == EndPlace::FaceEdge && compatible(x, ends[b])) &&
            dist3(endPoint(x), endPoint(ends[b])) <= 2 * tol)
          parent[find(a)] = find(b);
  }
  std::vector<std::vector<std::size_t>> groups(m);
  for (std::size_t a = 0; a < m; ++a) groups[find(a)].push_back(a);

  const auto unpaired = [&](std::size_t e) {
    const IntersectionCurve& c = pieces[e / 2].curve;
    const std::size_t k = endIndex(e);
    res.knotEndParams.emplace_back(c.uvA[k], c.stB[k]);
    ++res.knotEnds;
  };
  // Branch points: the ends of the long pieces grouped by 3D distance alone (single linkage within
  // 2·tol; parameters are no guide at a singular point, where the surfaces are tangent and the
  // ends' parameters are only known to about sqrt(rounding)); a group of three or more, or one
  // holding a `branch` end (also of a short piece), is a branch point. Short pieces pass through
  // a junction and are not counted: a chain of them at a coarse tolerance is one curve.
  std::vector<char> atBranch(m, 0);
  {
    std::vector<std::size_t> bp(m);
    std::iota(bp.begin(), bp.end(), 0);
    const auto bfind = [&](std::size_t x) {
      while (bp[x] != x) x = bp[x] = bp[bp[x]];
      return x;
    };
    for (std::size_t a = 0; a < m; ++a)
      for (std::size_t b = a + 1; b < m; ++b)
        if (!isShort[ends[a] / 2] && !isShort[ends[b] / 2] && dist3(endPoint(ends[a]), endPoint(ends[b])) <= 2 * tol)
          bp[bfind(a)] = bfind(b);
    std::vector<std::vector<std::size_t>> bg(m);
    for (std::size_t a = 0; a < m; ++a)
      if (!isShort[ends[a] / 2]) bg[bfind(a)].push_back(a);
    for (const auto& g : bg) {
      if (g.empty()) continue;
      bool branch = g.size() >= 3;
      for (std::size_t a : g)
        for (std::size_t b = 0; b < m && !branch; ++b)
          branch = endInfo(ends[b]).place == EndPlace::Branch && dist3(endPoint(ends[a]), endPoint(ends[b])) <= 2 * tol;
      if (!branch) continue;
      ++res.branchPoints;
      for (std::size_t a : g) {
        atBranch[a] = 1;
        pieces[ends[a] / 2].curve.ends[ends[a] % 2] = "branch";
        for (std::size_t b = 0; b < m; ++b)  // short pieces at the branch point are no curves
          if (isShort[ends[b] / 2] && dist3(endPoint(ends[a]), endPoint(ends[b])) <= 2 * tol) dropped[ends[b] / 2] = 1;
      }
    }
  }
  std::vector<std::size_t> partner(2 * pieces.size(), SIZE_MAX);
  std::vector<char> walked(pieces.size(), 0);  // short pieces taken into a chain
  for (const auto& g : groups) {
    if (g.empty()) continue;
    // The curves meeting here: ends of long pieces (a short piece passes through the group).
    std::vector<std::size_t> external;
    bool faceEdge = false;
    for (std::size_t a : g) {
      const std::size_t x = ends[a];
      if (dropped[x / 2]) continue;
      if (!isShort[x / 2] && !atBranch[a]) external.push_back(a);
      faceEdge = faceEdge || (endInfo(x).place == EndPlace::FaceEdge && !std::any_of(cand[a].begin(), cand[a].end(), [&](std::size_t b) {
                                return isSeam(x, ends[b]);
                              }));
    }

    // Walk from an end through the short pieces of the group, nearest candidate first, until the
    // other curve's end (or a free end) is reached.
    const auto walk = [&](std::size_t from) {
      std::size_t cur = from;
      for (;;) {
        std::size_t best = SIZE_MAX;
        double bestD = INFINITY;
        for (std::size_t b : cand[cur]) {
          const std::size_t y = ends[b];
          if (partner[y] != SIZE_MAX || partner[ends[cur]] != SIZE_MAX || atBranch[b] || dropped[y / 2]) continue;
          if (isShort[y / 2] ? walked[y / 2] != 0 : false) continue;
          if (find(b) != find(cur)) continue;
          const double d = dist3(endPoint(ends[cur]), endPoint(y));
          if (d < bestD) {
            bestD = d;
            best = b;
          }
        }
        if (best == SIZE_MAX) return;
        partner[ends[cur]] = ends[best];
        partner[ends[best]] = ends[cur];
        const std::size_t y = ends[best];
        if (!isShort[y / 2]) return;
        walked[y / 2] = 1;
        cur = slot[y ^ 1u];
      }
    };
    std::vector<std::size_t> shorts;  // the group's short pieces' ends still in play
    for (std::size_t a : g)
      if (isShort[ends[a] / 2] && !dropped[ends[a] / 2]) shorts.push_back(a);
    if (external.empty() && !shorts.empty()) {
      // Only short pieces: where they all lie within tol of another curve, the curve touches a
      // patch pair's edge at a point (or cuts its corner) and continues elsewhere: copies.
      bool copies = true;
      for (std::size_t a : shorts) {
        const std::size_t i = ends[a] / 2;
        copies = copies && std::all_of(pieces[i].curve.points.begin(), pieces[i].curve.points.end(), [&](const Point3& x) {
                   for (std::size_t j = 0; j < pieces.size(); ++j) {
                     if (dropped[j] || (isShort[j] && slot[2 * j] != SIZE_MAX && find(slot[2 * j]) == find(a))) continue;
                     if (distanceToCurve(x, pieces[j].curve) <= tol) return true;
                   }
                   return false;
                 });
      }
      if (copies) {
        for (std::size_t a : shorts)
          if (!dropped[ends[a] / 2]) {
            dropped[ends[a] / 2] = 1;
            ++res.copiesDropped;
          }
        continue;
      }
      // Else a tiny curve of its own.
      std::size_t start = shorts[0];
      for (std::size_t a : shorts)
        if (!joinable(ends[a])) start = a;
      walked[ends[start] / 2] = 1;
      walk(slot[ends[start] ^ 1u]);
    } else {
      for (std::size_t a : external) walk(a);
      for (std::size_t a : shorts)
        if (!walked[ends[a] / 2]) dropped[ends[a] / 2] = 1;
    }
    if (faceEdge) continue;  // the curve leaves the face here
    for (std::size_t a : g) {
      const std::size_t x = ends[a];
      if (dropped[x / 2] || atBranch[a] || partner[x] != SIZE_MAX || endInfo(x).place != EndPlace::Knot) continue;
      unpaired(x);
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
