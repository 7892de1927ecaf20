// Stitching of patch-pair curves into face-pair curves (see stitch.hpp for the contract).
#include "zonotrace/stitch/stitch.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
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
  // Junction candidates: compatible ends within 2·tol of different pieces (or the two ends of one
  // long piece: a seam). Parameters do not decide: near a patch corner a curve passing the corner
  // diagonally ends a little past the neighbour's box (3e-5 at tolerance 1e-3), and at a tangency
  // the ends' parameters are only known to about 1e-7.
  const std::size_t m = ends.size();
  std::vector<std::vector<std::size_t>> cand(m);  // by index into `ends`
  for (std::size_t a = 0; a < m; ++a)
    for (std::size_t b = a + 1; b < m; ++b) {
      const std::size_t x = ends[a], y = ends[b];
      if (x / 2 == y / 2 && (isShort[x / 2] || !isSeam(x, y))) continue;  // a piece closes only at a seam
      if (!compatible(x, y) || dist3(endPoint(x), endPoint(y)) > 2 * tol) continue;
      cand[a].push_back(b);
      cand[b].push_back(a);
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
      // A piece with both ends in the group (its chord within the junction distance: at a coarse
      // tolerance, a piece just longer than 2·tol between two junctions) passes through it.
      std::size_t meeting = 0;
      for (std::size_t a : g) meeting += bfind(slot[ends[a] ^ 1u]) != bfind(a);
      bool branch = meeting >= 3;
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
  std::vector<char> faceEdgeGroup(m, 0);       // by group root: a face-edge end is in the group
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

    // Walk from an end through the short pieces of the group, nearest candidate first, to another
    // curve's end; a short piece that leads nowhere (a touching point at a corner, entered first as
    // the nearest) is given up and the next candidate tried (depth first, within a step budget).
    // Where no curve end is reached (the curve leaves the face through short pieces), the greedy
    // nearest-first walk to a free end.
    const auto free = [&](std::size_t cur, std::size_t b) {
      const std::size_t y = ends[b];
      return partner[y] == SIZE_MAX && partner[ends[cur]] == SIZE_MAX && !atBranch[b] && !dropped[y / 2] &&
             !(isShort[y / 2] && walked[y / 2] != 0) && find(b) == find(cur);
    };
    const auto byDistance = [&](std::size_t cur) {
      std::vector<std::pair<double, std::size_t>> c;
      for (std::size_t b : cand[cur])
        if (free(cur, b)) c.emplace_back(dist3(endPoint(ends[cur]), endPoint(ends[b])), b);
      std::sort(c.begin(), c.end());
      return c;
    };
    const auto link = [&](std::size_t cur, std::size_t b) {
      partner[ends[cur]] = ends[b];
      partner[ends[b]] = ends[cur];
    };
    const auto unlink = [&](std::size_t cur, std::size_t b) { partner[ends[cur]] = partner[ends[b]] = SIZE_MAX; };
    std::size_t steps = 0;
    const std::function<bool(std::size_t)> toCurveEnd = [&](std::size_t cur) -> bool {
      for (const auto& [d, b] : byDistance(cur)) {
        if (++steps > 10000) return false;
        const std::size_t y = ends[b];
        link(cur, b);
        if (!isShort[y / 2]) return true;
        walked[y / 2] = 1;
        if (toCurveEnd(slot[y ^ 1u])) return true;
        walked[y / 2] = 0;
        unlink(cur, b);
      }
      return false;
    };
    const auto walk = [&](std::size_t from) {
      steps = 0;
      if (toCurveEnd(from)) return;
      for (std::size_t cur = from;;) {
        const auto c = byDistance(cur);
        if (c.empty()) return;
        const std::size_t b = c.front().second, y = ends[b];
        link(cur, b);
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
    faceEdgeGroup[find(g[0])] = faceEdge ? 1 : 0;  // the curve leaves the face here
  }

  // 3. Chains. Start from pieces with a free end (open chains), then the remaining cycles.
  std::vector<char> used(pieces.size(), 0);
  struct ChainEnds {
    std::size_t head = SIZE_MAX, tail = SIZE_MAX;  // end ids at the curve's front and back (open)
    bool allShort = true;
  };
  std::vector<ChainEnds> chainEnds;
  const auto walk = [&](std::size_t start, bool startReversed) {
    StitchedCurve out;
    ChainEnds ce;
    ce.head = 2 * start + (startReversed ? 1 : 0);
    ce.allShort = isShort[start] != 0;
    IntersectionCurve cur = pieces[start].curve;
    // A piece's spline belongs to its patch pair's parameters and its own polyline: a stitched
    // curve has none (the face pair's curves are built from the joined polylines).
    cur.spline = {};
    cur.splineError.clear();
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
      ce.allShort = ce.allShort && isShort[pi] != 0;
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
    ce.tail = tailEnd;
    if (out.curve.closed) ce.head = ce.tail = SIZE_MAX;
    chainEnds.push_back(ce);
    return out;
  };
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    if (dropped[i] || used[i]) continue;
    if (pieces[i].curve.closed) {
      used[i] = 1;
      res.curves.push_back({pieces[i].curve, {pieces[i].source}});
      chainEnds.push_back({SIZE_MAX, SIZE_MAX, len[i] <= 4 * tol});  // a loop within the junction distance across: a point
      continue;
    }
    const bool frontFree = partner[2 * i] == SIZE_MAX, backFree = partner[2 * i + 1] == SIZE_MAX;
    if (frontFree) res.curves.push_back(walk(i, false));
    else if (backFree) res.curves.push_back(walk(i, true));
  }
  for (std::size_t i = 0; i < pieces.size(); ++i)
    if (!dropped[i] && !used[i]) res.curves.push_back(walk(i, false));  // cycles

  // 4. A chain of short pieces only (or a closed piece at most 2·tol across), every vertex within
  //    10·tol of another curve, is a touching point or a cut corner of that curve found again and
  //    is dropped: components closer than 10·tol may be joined (the engine's contract), and where
  //    the surfaces cross at a small angle θ (a small loop is nearly tangent) a point within tol of
  //    both lies up to tol / sin θ from the curve. Then the ends left free on knot
  //    lines (not at a branch point, not where the curve leaves the face) are counted.
  for (std::size_t c = res.curves.size(); c-- > 0;) {
    if (!chainEnds[c].allShort) continue;
    const IntersectionCurve& x = res.curves[c].curve;
    const bool copy = std::all_of(x.points.begin(), x.points.end(), [&](const Point3& q) {
      for (std::size_t d = 0; d < res.curves.size(); ++d)
        if (d != c && !chainEnds[d].allShort && distanceToCurve(q, res.curves[d].curve) <= 10 * tol) return true;
      return false;
    });
    if (copy) {
      res.curves.erase(res.curves.begin() + static_cast<std::ptrdiff_t>(c));
      chainEnds.erase(chainEnds.begin() + static_cast<std::ptrdiff_t>(c));
      ++res.copiesDropped;
    }
  }
  for (const ChainEnds& ce : chainEnds)
    for (const std::size_t e : {ce.head, ce.tail}) {
      if (e == SIZE_MAX || partner[e] != SIZE_MAX || slot[e] == SIZE_MAX) continue;
      if (atBranch[slot[e]] || endInfo(e).place != EndPlace::Knot || faceEdgeGroup[find(slot[e])]) continue;
      unpaired(e);
    }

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
