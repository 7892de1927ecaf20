// Curves of neighbouring face pairs joined into wires: ends grouped on a grid, then walked.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <set>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "zonotrace/batch/section.hpp"

namespace zonotrace::batch {

namespace {

double dist3(const Point3& a, const Point3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

struct End {
  std::size_t curve;  ///< index into the flat curve list
  int side;           ///< 0: first vertex, 1: last vertex
  Point3 p;
  double radius;
  bool onTrim;        ///< the curve leaves one of the faces here ("a:..." / "b:...")
};

struct UnionFind {
  std::vector<std::size_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), std::size_t{0}); }
  std::size_t find(std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::size_t a, std::size_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the smaller index leads: deterministic
  }
};

struct CellKey {
  std::int64_t x, y, z;
  bool operator==(const CellKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct CellHash {
  std::size_t operator()(const CellKey& k) const {
    std::uint64_t h = static_cast<std::uint64_t>(k.x) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<std::uint64_t>(k.y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(k.z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

/// The grid cell of p (cells of side `size`); non-finite coordinates all go to cell 0.
CellKey cellOf(const Point3& p, double size) {
  const auto q = [&](double x) {
    const double f = std::floor(x / size);
    return std::isfinite(f) ? static_cast<std::int64_t>(std::clamp(f, -4e18, 4e18)) : std::int64_t{0};
  };
  return CellKey{q(p[0]), q(p[1]), q(p[2])};
}

/// Points in grid cells of side `cell`: forEachNear(p, f) calls f(index) for every point in p's
/// cell and its 26 neighbours, so every point within `cell` of p is visited (cells in dx, dy, dz
/// order, points in insertion order: deterministic).
class PointGrid {
 public:
  explicit PointGrid(double cell) : cell_(cell) {}
  void add(const Point3& p, std::size_t index) { cells_[cellOf(p, cell_)].push_back(index); }
  template <class F>
  void forEachNear(const Point3& p, F&& f) const {
    const CellKey c = cellOf(p, cell_);
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find({c.x + dx, c.y + dy, c.z + dz});
          if (it == cells_.end()) continue;
          for (std::size_t m : it->second) f(m);
        }
  }

 private:
  double cell_;
  std::unordered_map<CellKey, std::vector<std::size_t>, CellHash> cells_;
};

double edgeTol(const std::vector<double>& v, int face) {
  return face >= 0 && static_cast<std::size_t>(face) < v.size() ? v[static_cast<std::size_t>(face)] : 0.0;
}

double polyLength(const std::vector<Point3>& p, bool closed) {
  double L = 0;
  for (std::size_t k = 1; k < p.size(); ++k) L += dist3(p[k - 1], p[k]);
  if (closed && p.size() > 2) L += dist3(p.back(), p.front());
  return L;
}

}  // namespace

Section joinCurves(const std::vector<FacePairRecord>& records, const JoinOptions& o) {
  Section s;
  // Flat list of the curves that take part.
  struct Ref {
    std::size_t record, curve;
    bool closed;
  };
  std::vector<Ref> refs;
  for (std::size_t r = 0; r < records.size(); ++r)
    for (std::size_t c = 0; c < records[r].curves.size(); ++c)
      if (records[r].curves[c].points.size() >= 2) refs.push_back({r, c, records[r].curves[c].closed});
  const auto& curveOf = [&](std::size_t i) -> const IntersectionCurve& { return records[refs[i].record].curves[refs[i].curve]; };

  std::vector<End> ends;
  for (std::size_t i = 0; i < refs.size(); ++i) {
    if (refs[i].closed) continue;
    const IntersectionCurve& c = curveOf(i);
    const FacePairRecord& rec = records[refs[i].record];
    for (int side = 0; side < 2; ++side) {
      const std::string label = c.ends.size() == 2 ? c.ends[static_cast<std::size_t>(side)] : std::string();
      double e = 0;
      const bool onA = label.rfind("a:", 0) == 0, onB = label.rfind("b:", 0) == 0;
      if (onA) e = edgeTol(o.edgeToleranceA, rec.faceA);
      else if (onB) e = edgeTol(o.edgeToleranceB, rec.faceB);
      ends.push_back({i, side, side == 0 ? c.points.front() : c.points.back(), 2.5 * o.tolerance + 2 * e, onA || onB});
    }
  }

  // Group the ends: single linkage over a grid of cells of the largest join distance.
  UnionFind uf(ends.size());
  double cell = 0;
  for (const End& e : ends) cell = std::max(cell, 2 * e.radius);
  if (cell > 0 && !ends.empty()) {
    PointGrid grid(cell);
    for (std::size_t k = 0; k < ends.size(); ++k) grid.add(ends[k].p, k);
    for (std::size_t k = 0; k < ends.size(); ++k)
      grid.forEachNear(ends[k].p, [&](std::size_t m) {
        if (m > k && dist3(ends[k].p, ends[m].p) <= ends[k].radius + ends[m].radius) uf.unite(k, m);
      });
  }

  // Loose joins: an end on a trim that is alone in its group, and the nearest such end of another
  // curve, when each is the other's nearest and they are within r_p + r_q + kLooseJoin tol.
  std::vector<char> loose(ends.size(), 0);
  {
    std::vector<std::size_t> count(ends.size(), 0);
    for (std::size_t k = 0; k < ends.size(); ++k) ++count[uf.find(k)];
    std::vector<std::size_t> cand;
    double lcell = 0;
    for (std::size_t k = 0; k < ends.size(); ++k)
      if (ends[k].onTrim && count[uf.find(k)] == 1) {
        cand.push_back(k);
        lcell = std::max(lcell, 2 * ends[k].radius + kLooseJoin * o.tolerance);
      }
    if (cand.size() > 1 && lcell > 0) {
      PointGrid grid(lcell);
      for (std::size_t k : cand) grid.add(ends[k].p, k);
      std::vector<std::size_t> nearest(ends.size(), SIZE_MAX);
      for (std::size_t k : cand) {
        double best = HUGE_VAL;
        grid.forEachNear(ends[k].p, [&](std::size_t m) {
          if (ends[m].curve == ends[k].curve) return;
          const double d = dist3(ends[k].p, ends[m].p);
          if (d <= ends[k].radius + ends[m].radius + kLooseJoin * o.tolerance && (d < best || (d == best && m < nearest[k])))
            best = d, nearest[k] = m;
        });
      }
      for (std::size_t k : cand) {
        const std::size_t m = nearest[k];
        if (m != SIZE_MAX && m > k && nearest[m] == k) {
          uf.unite(k, m);
          loose[k] = loose[m] = 1;
        }
      }
    }
  }

  // Nodes: one per group, numbered in the order of their first end.
  std::vector<long> nodeOfRoot(ends.size(), -1);
  std::vector<long> nodeOfEnd(ends.size(), -1);
  std::vector<std::vector<std::size_t>> endsOfNode;
  for (std::size_t k = 0; k < ends.size(); ++k) {
    const std::size_t r = uf.find(k);
    if (nodeOfRoot[r] < 0) {
      nodeOfRoot[r] = static_cast<long>(endsOfNode.size());
      endsOfNode.emplace_back();
    }
    nodeOfEnd[k] = nodeOfRoot[r];
    endsOfNode[static_cast<std::size_t>(nodeOfRoot[r])].push_back(k);
  }
  s.nodes.resize(endsOfNode.size());
  for (std::size_t n = 0; n < endsOfNode.size(); ++n) {
    SectionNode& node = s.nodes[n];
    node.ends = endsOfNode[n].size();
    Point3 m{0, 0, 0};
    for (std::size_t k : endsOfNode[n])
      for (std::size_t d = 0; d < 3; ++d) m[d] += ends[k].p[d] / static_cast<double>(node.ends);
    node.point = m;
    for (std::size_t k : endsOfNode[n]) {
      node.spread = std::max(node.spread, dist3(m, ends[k].p));
      node.loose = node.loose || loose[k];
    }
    if (node.loose) ++s.looseJoins;
  }

  // End index of (curve, side): ends are pushed two per open curve, in curve order.
  std::vector<std::size_t> firstEnd(refs.size(), SIZE_MAX);
  for (std::size_t k = 0; k < ends.size(); k += 2) firstEnd[ends[k].curve] = k;
  const auto otherEnd = [](std::size_t k) { return k ^ 1u; };

  // Short curves with both ends in one group that has other ends: not counted in that group's
  // degree; taken into the wire through it when the group otherwise joins two ends.
  std::vector<char> sliver(refs.size(), 0);
  std::vector<std::vector<std::size_t>> sliversAt(s.nodes.size());
  std::vector<std::size_t> degree(s.nodes.size(), 0);
  for (std::size_t i = 0; i < refs.size(); ++i) {
    if (firstEnd[i] == SIZE_MAX) continue;
    const long n0 = nodeOfEnd[firstEnd[i]], n1 = nodeOfEnd[firstEnd[i] + 1];
    // Short: no longer than its two ends' join distances (a loop through the group, a circle
    // traced from a branch point back to it, is a curve of that node twice, not a sliver).
    const auto shortCurve = [&] {
      return polyLength(curveOf(i).points, false) <= 2 * (ends[firstEnd[i]].radius + ends[firstEnd[i] + 1].radius);
    };
    if (n0 == n1 && s.nodes[static_cast<std::size_t>(n0)].ends > 2 && shortCurve()) {
      sliver[i] = 1;
      sliversAt[static_cast<std::size_t>(n0)].push_back(i);
    } else {
      degree[static_cast<std::size_t>(n0)] += 1;
      degree[static_cast<std::size_t>(n1)] += 1;
    }
  }
  for (std::size_t n = 0; n < s.nodes.size(); ++n) {
    s.nodes[n].degree = degree[n];
    if (degree[n] == 1) ++s.freeEnds;
    else if (degree[n] == 2) ++s.joins;
    else if (degree[n] >= 3) ++s.junctions;
  }

  // Near misses: each free end and the nearest other free end within kGapFactor (r_p + r_q).
  {
    std::vector<std::size_t> free;
    std::vector<double> radius(s.nodes.size(), 0);
    for (std::size_t n = 0; n < s.nodes.size(); ++n) {
      for (std::size_t k : endsOfNode[n]) radius[n] = std::max(radius[n], ends[k].radius);
      if (degree[n] == 1) free.push_back(n);
    }
    double gcell = 0;
    for (std::size_t n : free) gcell = std::max(gcell, 2 * kGapFactor * radius[n]);
    if (gcell > 0 && free.size() > 1) {
      PointGrid grid(gcell);
      for (std::size_t n : free) grid.add(s.nodes[n].point, n);
      std::set<std::pair<long, long>> seen;
      for (std::size_t n : free) {
        std::size_t best = SIZE_MAX;
        double bestD = HUGE_VAL;
        grid.forEachNear(s.nodes[n].point, [&](std::size_t m) {
          const double d = dist3(s.nodes[n].point, s.nodes[m].point);
          if (m != n && d <= kGapFactor * (radius[n] + radius[m]) && d < bestD) best = m, bestD = d;
        });
        if (best == SIZE_MAX) continue;
        const std::pair<long, long> key{static_cast<long>(std::min(n, best)), static_cast<long>(std::max(n, best))};
        if (!seen.insert(key).second) continue;
        s.gaps.push_back({key.first, key.second, bestD});
      }
    }
  }

  std::vector<char> used(refs.size(), 0);
  const auto piece = [&](std::size_t i, bool reversed) {
    WirePiece p{refs[i].record, refs[i].curve, reversed, -1, -1};
    if (firstEnd[i] != SIZE_MAX) p.nodeFirst = nodeOfEnd[firstEnd[i]], p.nodeLast = nodeOfEnd[firstEnd[i] + 1];
    return p;
  };
  // The non-sliver ends of a node, for walking through a node of degree 2.
  const auto passThrough = [&](SectionWire& w, std::size_t node) {
    for (std::size_t i : sliversAt[node])
      if (!used[i]) {
        used[i] = 1;
        w.pieces.push_back(piece(i, false));
      }
  };
  // Walk from end k (the start of the curve's traversal) until a node of degree != 2 or back to `stopNode`.
  const auto walk = [&](SectionWire& w, std::size_t k, long stopNode) {
    for (;;) {
      const std::size_t i = ends[k].curve;
      used[i] = 1;
      w.pieces.push_back(piece(i, ends[k].side == 1));
      const std::size_t far = otherEnd(k);
      const long n = nodeOfEnd[far];
      if (degree[static_cast<std::size_t>(n)] != 2 || n == stopNode) return n;
      passThrough(w, static_cast<std::size_t>(n));
      std::size_t next = SIZE_MAX;
      for (std::size_t m : endsOfNode[static_cast<std::size_t>(n)])
        if (m != far && !sliver[ends[m].curve] && !used[ends[m].curve]) {
          next = m;
          break;
        }
      if (next == SIZE_MAX) return n;  // the other end is this curve's own (a loop) or done
      k = next;
    }
  };

  // Open wires: from every node that is not a plain join.
  for (std::size_t n = 0; n < s.nodes.size(); ++n) {
    if (degree[n] == 2) continue;
    for (std::size_t k : endsOfNode[n]) {
      const std::size_t i = ends[k].curve;
      if (used[i] || sliver[i]) continue;
      SectionWire w;
      w.start = static_cast<long>(n);
      w.end = walk(w, k, -1);
      s.wires.push_back(std::move(w));
    }
  }
  // What is left runs through joins only: closed wires (also single curves whose ends meet).
  for (std::size_t i = 0; i < refs.size(); ++i) {
    if (used[i] || sliver[i]) continue;
    SectionWire w;
    w.closed = true;
    if (refs[i].closed) {
      used[i] = 1;
      w.pieces.push_back(piece(i, false));
    } else {
      const std::size_t k = firstEnd[i];
      passThrough(w, static_cast<std::size_t>(walk(w, k, nodeOfEnd[k])));
    }
    s.wires.push_back(std::move(w));
  }
  // Slivers not taken into a wire (at junctions or free ends): wires of their own.
  for (std::size_t n = 0; n < s.nodes.size(); ++n)
    for (std::size_t i : sliversAt[n])
      if (!used[i]) {
        used[i] = 1;
        SectionWire w;
        w.pieces.push_back(piece(i, false));
        w.start = w.end = static_cast<long>(n);
        s.wires.push_back(std::move(w));
      }
  return s;
}

std::vector<Point3> wirePoints(const Section& s, std::size_t wire, const std::vector<FacePairRecord>& records) {
  std::vector<Point3> out;
  const SectionWire& w = s.wires.at(wire);
  for (const WirePiece& p : w.pieces) {
    const auto& pts = records.at(p.record).curves.at(p.curve).points;
    std::vector<Point3> q(pts.begin(), pts.end());
    if (p.reversed) std::reverse(q.begin(), q.end());
    out.insert(out.end(), q.begin() + (out.empty() ? 0 : 1), q.end());
  }
  // Joined into a loop: the last vertex is the first one again (within the join distance).
  const auto& first = records.at(w.pieces.front().record).curves.at(w.pieces.front().curve);
  if (w.closed && !first.closed && out.size() > 2) out.pop_back();
  return out;
}

nlohmann::json toJson(const Section& s, const std::vector<FacePairRecord>& records, const JoinOptions& o) {
  nlohmann::json j;
  j["rule"] = "ends p, q joined when |p - q| <= r_p + r_q, r = 2.5 tol + 2 (edge tolerance of the face whose trim the end is on)";
  j["tolerance"] = o.tolerance;
  j["count"] = s.wires.size();
  std::size_t closed = 0;
  for (const auto& w : s.wires) closed += w.closed ? 1 : 0;
  j["closed"] = closed;
  j["joins"] = s.joins;
  nlohmann::json looseJoins = nlohmann::json::array();
  for (const SectionNode& n : s.nodes)
    if (n.loose) looseJoins.push_back({{"point", n.point}, {"distance", 2 * n.spread}});
  j["loose_joins"] = std::move(looseJoins);  // two trim ends joined by the second rule (header)
  j["free_ends"] = s.freeEnds;
  nlohmann::json junctions = nlohmann::json::array();
  std::vector<long> junctionId(s.nodes.size(), -1);
  for (std::size_t n = 0; n < s.nodes.size(); ++n)
    if (s.nodes[n].degree >= 3) {
      junctionId[n] = static_cast<long>(junctions.size());
      junctions.push_back({{"point", s.nodes[n].point}, {"curves", s.nodes[n].degree}, {"spread", s.nodes[n].spread}});
    }
  j["junctions"] = std::move(junctions);
  nlohmann::json gaps = nlohmann::json::array();
  for (const SectionGap& g : s.gaps)
    gaps.push_back({{"points", {s.nodes[static_cast<std::size_t>(g.a)].point, s.nodes[static_cast<std::size_t>(g.b)].point}},
                    {"distance", g.distance}});
  j["gaps"] = std::move(gaps);  // free ends nearer than kGapFactor x their join distance: look there
  nlohmann::json wires = nlohmann::json::array();
  for (std::size_t k = 0; k < s.wires.size(); ++k) {
    const SectionWire& w = s.wires[k];
    nlohmann::json wj;
    wj["closed"] = w.closed;
    nlohmann::json pieces = nlohmann::json::array(), pairs = nlohmann::json::array();
    std::set<std::pair<int, int>> seen;
    for (const WirePiece& p : w.pieces) {
      const FacePairRecord& r = records.at(p.record);
      pieces.push_back({{"face_a", r.faceA}, {"face_b", r.faceB}, {"curve", p.curve}, {"reversed", p.reversed}});
      if (seen.insert({r.faceA, r.faceB}).second) pairs.push_back({r.faceA, r.faceB});
    }
    wj["pieces"] = std::move(pieces);
    wj["face_pairs"] = std::move(pairs);
    const std::vector<Point3> pts = wirePoints(s, k, records);
    wj["length"] = polyLength(pts, w.closed);
    if (!w.closed && !pts.empty()) {
      wj["start_point"] = pts.front();
      wj["end_point"] = pts.back();
      // Where the wire ends: "free" (no other curve there) or the junction's index.
      const auto endKind = [&](long n) {
        if (n < 0) return nlohmann::json(nullptr);
        if (junctionId[static_cast<std::size_t>(n)] >= 0) return nlohmann::json({{"junction", junctionId[static_cast<std::size_t>(n)]}});
        return nlohmann::json("free");
      };
      wj["start"] = endKind(w.start);
      wj["end"] = endKind(w.end);
    }
    wires.push_back(std::move(wj));
  }
  j["wires"] = std::move(wires);
  return j;
}

}  // namespace zonotrace::batch
