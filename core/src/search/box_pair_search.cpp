// Box-pair branch and bound (see box_pair_search.hpp for the guarantee).
//
// Pieces: each patch's boxes form a binary tree (a kd-tree of dyadic boxes). A piece holds its
// control net (de Casteljau sub-net, split at t = 1/2 so all box bounds are exact dyadic
// numbers), its enclosure, computed once however many pairs it takes part in, and its split
// direction (fixed per piece, so the children are shared by all pairs). A parent's net is
// released once its children exist.
//
// Work list: an explicit LIFO stack of pairs of piece ids (depth first; at most depth + 1
// entries), so the visiting order and the leaf order are deterministic.
//
// Per pair: (1) budget / cancellation, (2) disjointness test (counted in boxPairsTested;
// proven disjoint -> dropped, counted in boxPairsPruned), (3) overlap test when both pieces are
// not tiny, (4) with stopAtRegular: Regular leaf if the normal cones are separated, (5) if both
// boxes are at most leafSize wide in both parameters: leaf, Regular if the cones are separated,
// else Singular, (6) else split the piece with the larger 3D extent (control-net box diameter;
// only a piece still wider than leafSize somewhere) in its direction of larger 3D length
// (longest control polygon along that direction), among its directions wider than leafSize.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <utility>
#include <vector>

#include "zonotrace/enclose/enclosure.hpp"
#include "zonotrace/enclose/normal_cone.hpp"
#include "zonotrace/search/box_pair_search.hpp"

namespace zonotrace {

const char* toString(LeafKind kind) {
  switch (kind) {
    case LeafKind::Regular: return "regular";
    case LeafKind::Singular: return "singular";
    case LeafKind::Overlap: return "overlap";
    case LeafKind::Unresolved: return "unresolved";
  }
  return "unknown";
}

namespace {

double dist(const Vec3& a, const Vec3& b) {
  const double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
  return std::sqrt(x * x + y * y + z * z);
}
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Vec3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

// Largest aspect ratio (longer / shorter control polygon) a split across the normal's turning
// direction may produce.
constexpr double kMaxAspect = 16;

double angleBetween(const Vec3& a, const Vec3& b) {
  const double na = norm(a), nb = norm(b);
  if (!(na > 0) || !(nb > 0)) return 0;
  return std::atan2(norm(cross(a, b)), a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
}

// Angle the net's corner normals (cross products of the corner edges of the control net) turn
// along u (dir 0) or v (dir 1): a cheap estimate of the normal's variation, used to choose the
// split direction only (no bound depends on it).
double normalTurning(const BezierPatch& net, int dir) {
  const int p = net.degreeU(), q = net.degreeV();
  const auto P = [&](int i, int j) { return net.point(i, j); };
  const auto sub = [](const Vec3& a, const Vec3& b) { return Vec3{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; };
  const Vec3 n00 = cross(sub(P(1, 0), P(0, 0)), sub(P(0, 1), P(0, 0)));
  const Vec3 np0 = cross(sub(P(p, 0), P(p - 1, 0)), sub(P(p, 1), P(p, 0)));
  const Vec3 n0q = cross(sub(P(1, q), P(0, q)), sub(P(0, q), P(0, q - 1)));
  const Vec3 npq = cross(sub(P(p, q), P(p - 1, q)), sub(P(p, q), P(p, q - 1)));
  return dir == 0 ? std::max(angleBetween(n00, np0), angleBetween(n0q, npq))
                  : std::max(angleBetween(n00, n0q), angleBetween(np0, npq));
}

struct Piece {
  BezierPatch net;
  ParamBox box;
  Enclosure enc;
  double diameter = 0;   // control-net box diagonal
  double minEdge = 0;    // shortest corner-to-corner boundary chord (3D)
  double thickness = 0;  // enclosure extent along the piece's normal beyond its tangent parallelogram
  int splitDir = -1;     // 0: u, 1: v, -1: at leaf size
  int child[2] = {-1, -1};
  NormalCone ballCone, narrowCone;  // computed when first needed (and before the net is released)
  bool ballDone = false, narrowDone = false;
};

class Search {
 public:
  Search(const BezierPatch& a, const BezierPatch& b, const SearchOptions& o) : A_{a}, B_{b}, opt_(o) {}

  SearchResult run(const BoxPair& root) {
    const auto t0 = std::chrono::steady_clock::now();
    SearchResult res;
    const int ra = makePiece(pa_, A_.subPatchOrSelf(root.a), root.a);
    const int rb = makePiece(pb_, B_.subPatchOrSelf(root.b), root.b);
    {
      AxisBox u = controlPointBox(pa_[static_cast<std::size_t>(ra)].net);
      const AxisBox bb = controlPointBox(pb_[static_cast<std::size_t>(rb)].net);
      for (std::size_t c = 0; c < 3; ++c) {
        u.lo[c] = std::min(u.lo[c], bb.lo[c]);
        u.hi[c] = std::max(u.hi[c], bb.hi[c]);
      }
      // The size scale of "not tiny" is the whole patches' (a refinement searches a small root
      // pair: its own diameter would let tiny near-tangent pieces pass for an overlap).
      const double D = opt_.overlapScale > 0 ? opt_.overlapScale : u.diameter();
      overlapMinEdge_ = std::min(30.0 * std::sqrt(opt_.tolerance * D), 0.05 * D);
    }
    std::vector<std::pair<int, int>> stack;
    stack.emplace_back(ra, rb);
    std::uint64_t sincePoll = 0;
    bool stopped = false;
    while (!stack.empty()) {
      const auto [ia, ib] = stack.back();
      stack.pop_back();
      if (!stopped) {
        if (++sincePoll >= 1000) {
          sincePoll = 0;
          if (opt_.cancel && opt_.cancel->isCancelled()) stopped = true;
        }
        if (res.stats.boxPairsTested >= opt_.workBudget) stopped = true;
      }
      if (stopped) {
        res.leaves.push_back({{pa_[static_cast<std::size_t>(ia)].box, pb_[static_cast<std::size_t>(ib)].box},
                              LeafKind::Unresolved});
        res.complete = false;
        continue;
      }
      ++res.stats.boxPairsTested;
      Piece& PA = pa_[static_cast<std::size_t>(ia)];
      Piece& PB = pb_[static_cast<std::size_t>(ib)];
      if (provablyDisjoint(PA.enc, PB.enc)) {
        ++res.stats.boxPairsPruned;
        continue;
      }
      const BoxPair pair{PA.box, PB.box};
      if (overlapCandidate(PA, PB) && (liesOn(B_, PB.box, A_, PA.box) || liesOn(A_, PA.box, B_, PB.box))) {
        res.leaves.push_back({pair, LeafKind::Overlap});
        continue;
      }
      const bool canA = PA.splitDir >= 0, canB = PB.splitDir >= 0;
      if (opt_.stopAtRegular || (!canA && !canB)) {
        const bool regular = conesSeparated(PA, PB);
        if (regular) {
          res.leaves.push_back({pair, LeafKind::Regular});
          continue;
        }
        if (!canA && !canB) {
          res.leaves.push_back({pair, LeafKind::Singular});
          continue;
        }
      }
      // The pieces a split can help: with narrowThinPieces, not one 16x thinner than its partner.
      const bool thinA = opt_.narrowThinPieces && PA.thickness * kThinRatio < PB.thickness;
      const bool thinB = opt_.narrowThinPieces && PB.thickness * kThinRatio < PA.thickness;
      const bool useA = canA && !thinA, useB = canB && !thinB;
      if (!useA && !useB) {
        // Neither split helps: the thick piece is at its leaf size, the other is flat beside it.
        // The flat piece (the one that could split) is narrowed to the part that can meet the
        // thick one.
        BoxPair leaf = pair;
        const bool any = canA ? narrow(pa_, ia, PB, leaf.a, res.stats) : narrow(pb_, ib, PA, leaf.b, res.stats);
        if (!any) continue;  // every part of the flat piece is proven disjoint from the other
        res.leaves.push_back({leaf, conesSeparated(PA, PB) ? LeafKind::Regular : LeafKind::Singular});
        continue;
      }
      const bool splitA = useA && (!useB || PA.diameter >= PB.diameter);
      if (splitA) {
        const auto [c0, c1] = children(pa_, ia);
        stack.emplace_back(c1, ib);
        stack.emplace_back(c0, ib);
      } else {
        const auto [c0, c1] = children(pb_, ib);
        stack.emplace_back(ia, c1);
        stack.emplace_back(ia, c0);
      }
    }
    res.stats.leaves = res.leaves.size();
    res.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  }

 private:
  struct PatchRef {
    const BezierPatch& patch;
    BezierPatch subPatchOrSelf(const ParamBox& b) const {
      if (b.u0 == 0 && b.u1 == 1 && b.v0 == 0 && b.v1 == 1) return patch;
      return patch.subPatch(b);
    }
    operator const BezierPatch&() const { return patch; }
  };

  int makePiece(std::deque<Piece>& pool, BezierPatch net, const ParamBox& box) {
    Piece pc;
    pc.box = box;
    pc.enc = enclose(net, opt_.bounder);
    pc.diameter = controlPointBox(net).diameter();
    pc.thickness = normalThickness(pc.enc, pc.diameter);
    const int p = net.degreeU(), q = net.degreeV();
    pc.minEdge = std::min(std::min(dist(net.point(0, 0), net.point(p, 0)), dist(net.point(0, q), net.point(p, q))),
                          std::min(dist(net.point(0, 0), net.point(0, q)), dist(net.point(p, 0), net.point(p, q))));
    const bool big = opt_.leafDiameter <= 0 || pc.diameter > opt_.leafDiameter;
    const bool su = big && box.widthU() > opt_.leafSize, sv = big && box.widthV() > opt_.leafSize;
    if (su || sv) {
      double lu = 0, lv = 0;  // longest control polygon along u / along v
      for (int j = 0; j <= q; ++j) {
        double s = 0;
        for (int i = 0; i < p; ++i) s += dist(net.point(i, j), net.point(i + 1, j));
        lu = std::max(lu, s);
      }
      for (int i = 0; i <= p; ++i) {
        double s = 0;
        for (int j = 0; j < q; ++j) s += dist(net.point(i, j), net.point(i, j + 1));
        lv = std::max(lv, s);
      }
      pc.splitDir = (su && (!sv || lu >= lv)) ? 0 : 1;
      if (su && sv) {
        // Where the normal turns much faster in one direction (a cylinder-like piece), split across
        // that direction: the normal cones separate (a Regular pair) after fewer splits than
        // halving the longer side would take. The aspect ratio stays at most kMaxAspect, so the
        // pieces still shrink in 3D.
        const double tu = normalTurning(net, 0), tv = normalTurning(net, 1);
        if (tu > 2 * tv && lu * kMaxAspect >= lv) pc.splitDir = 0;
        else if (tv > 2 * tu && lv * kMaxAspect >= lu) pc.splitDir = 1;
      }
    }
    pc.net = std::move(net);
    pool.push_back(std::move(pc));
    return static_cast<int>(pool.size() - 1);
  }

  // The bounding box of the sub-pieces of `flat` (down to `other`'s diameter, at most
  // kMaxNarrowTests tested) whose enclosures are not proven disjoint from `other`'s; false if
  // there is none. Every solution of the pair has its `flat` parameters in the box (the dropped
  // sub-pieces hold none), so the pair may be replaced by the narrowed one.
  bool narrow(std::deque<Piece>& pool, int flat, const Piece& other, ParamBox& box, SearchStats& stats) {
    constexpr std::uint64_t kMaxNarrowTests = 256;
    std::vector<int> todo{flat};
    bool any = false;
    std::uint64_t tests = 0;
    ParamBox hull{1, 0, 1, 0};
    const auto keep = [&](const ParamBox& b) {
      hull = any ? ParamBox{std::min(hull.u0, b.u0), std::max(hull.u1, b.u1), std::min(hull.v0, b.v0), std::max(hull.v1, b.v1)} : b;
      any = true;
    };
    while (!todo.empty()) {
      const int id = todo.back();
      todo.pop_back();
      const Piece& pc = pool[static_cast<std::size_t>(id)];
      if (tests >= kMaxNarrowTests) {
        keep(pc.box);
        continue;
      }
      ++tests;
      if (provablyDisjoint(pc.enc, other.enc)) continue;
      if (pc.splitDir < 0 || pc.diameter <= other.diameter) {
        keep(pc.box);
        continue;
      }
      const auto [c0, c1] = children(pool, id);
      todo.push_back(c1);
      todo.push_back(c0);
    }
    stats.boxPairsTested += tests;
    if (any) box = hull;
    return any;
  }

  // The cheap ball cones first; the narrower ones only when those overlap. `a` is a piece of A,
  // `b` of B.
  bool conesSeparated(Piece& a, Piece& b) {
    ballCone(a, A_);
    ballCone(b, B_);
    if (zonotrace::conesSeparated(a.ballCone, b.ballCone)) return true;
    narrowCone(a, A_);
    narrowCone(b, B_);
    return zonotrace::conesSeparated(a.narrowCone, b.narrowCone);
  }
  // A split piece's net is released (its children hold the geometry); its cones, needed only for
  // some pieces, are computed from the net cut out of the whole patch again: subPatch covers the
  // box (a superset by one rounding) and carries its own error bound, so the cone is as sound.
  template <class F>
  void withNet(const Piece& pc, const PatchRef& whole, F&& f) {
    if (pc.net.degreeU() > 0) {
      f(pc.net);
      return;
    }
    f(whole.subPatchOrSelf(pc.box));
  }
  void ballCone(Piece& pc, const PatchRef& whole) {
    if (pc.ballDone) return;
    withNet(pc, whole, [&](const BezierPatch& net) { pc.ballCone = normalCone(net, ConeMethod::Ball); });
    pc.ballDone = true;
  }
  void narrowCone(Piece& pc, const PatchRef& whole) {
    if (pc.narrowDone) return;
    withNet(pc, whole, [&](const BezierPatch& net) {  // one net for both cones
      if (!pc.ballDone) pc.ballCone = normalCone(net, ConeMethod::Ball);
      pc.ballDone = true;
      pc.narrowCone = narrower(pc.ballCone, normalCone(net, ConeMethod::Pairwise));
    });
    pc.narrowDone = true;
  }

  std::pair<int, int> children(std::deque<Piece>& pool, int id) {
    Piece* pc = &pool[static_cast<std::size_t>(id)];
    if (pc->child[0] < 0) {
      const ParamBox b = pc->box;
      std::pair<BezierPatch, BezierPatch> halves;
      ParamBox b0 = b, b1 = b;
      if (pc->splitDir == 0) {
        halves = pc->net.splitU(0.5);
        b0.u1 = b1.u0 = 0.5 * (b.u0 + b.u1);
      } else {
        halves = pc->net.splitV(0.5);
        b0.v1 = b1.v0 = 0.5 * (b.v0 + b.v1);
      }
      pc->net = BezierPatch();  // children hold the geometry from now on (withNet)
      const int c0 = makePiece(pool, std::move(halves.first), b0);
      const int c1 = makePiece(pool, std::move(halves.second), b1);
      pc = &pool[static_cast<std::size_t>(id)];
      pc->child[0] = c0;
      pc->child[1] = c1;
    }
    return {pc->child[0], pc->child[1]};
  }

  bool overlapCandidate(const Piece& a, const Piece& b) const {
    if (!opt_.detectOverlap) return false;
    const double maxW = 0.25;
    if (a.box.widthU() > maxW || a.box.widthV() > maxW || b.box.widthU() > maxW || b.box.widthV() > maxW) return false;
    return a.minEdge >= overlapMinEdge_ && b.minEdge >= overlapMinEdge_;
  }

  // Closest point of Y (over [0,1]², started inside yb) to x: Gauss–Newton with clamping.
  double project(const BezierPatch& Y, const ParamBox& yb, const Vec3& x, double& u, double& v, Vec3& nY) const {
    // start: best of a 3x3 grid of yb
    double best = 1e300;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const double su = yb.u0 + 0.5 * i * yb.widthU(), sv = yb.v0 + 0.5 * j * yb.widthV();
        const double d = dist(Y.evaluate(su, sv), x);
        if (d < best) {
          best = d;
          u = su;
          v = sv;
        }
      }
    double d = best;
    for (int it = 0; it < 12; ++it) {
      const SurfacePoint sp = Y.evaluateWithDerivatives(u, v);
      const Vec3 r{x[0] - sp.position[0], x[1] - sp.position[1], x[2] - sp.position[2]};
      d = norm(r);
      nY = cross(sp.du, sp.dv);
      const double a11 = sp.du[0] * sp.du[0] + sp.du[1] * sp.du[1] + sp.du[2] * sp.du[2];
      const double a12 = sp.du[0] * sp.dv[0] + sp.du[1] * sp.dv[1] + sp.du[2] * sp.dv[2];
      const double a22 = sp.dv[0] * sp.dv[0] + sp.dv[1] * sp.dv[1] + sp.dv[2] * sp.dv[2];
      const double b1 = sp.du[0] * r[0] + sp.du[1] * r[1] + sp.du[2] * r[2];
      const double b2 = sp.dv[0] * r[0] + sp.dv[1] * r[1] + sp.dv[2] * r[2];
      const double det = a11 * a22 - a12 * a12;
      if (!(det > 0) || d <= 0.05 * opt_.tolerance) break;
      const double du = (a22 * b1 - a12 * b2) / det, dv = (a11 * b2 - a12 * b1) / det;
      const double nu = std::clamp(u + du, 0.0, 1.0), nv = std::clamp(v + dv, 0.0, 1.0);
      if (nu == u && nv == v) break;
      u = nu;
      v = nv;
    }
    return d;
  }

  // True if a 5x5 sample grid (corners included) of X over xb lies within tolerance of Y with
  // parallel normals (the sample centre first, for a cheap rejection).
  bool liesOn(const BezierPatch& X, const ParamBox& xb, const BezierPatch& Y, const ParamBox& yb) const {
    constexpr int n = 5;
    for (int k = -1; k < n * n; ++k) {
      const int i = k < 0 ? n / 2 : k / n, j = k < 0 ? n / 2 : k % n;
      const double s = xb.u0 + xb.widthU() * i / (n - 1), t = xb.v0 + xb.widthV() * j / (n - 1);
      const SurfacePoint sp = X.evaluateWithDerivatives(s, t);
      double u = 0, v = 0;
      Vec3 nY{};
      if (!(project(Y, yb, sp.position, u, v, nY) <= opt_.tolerance)) return false;
      const Vec3 nX = cross(sp.du, sp.dv);
      const double sinAngle = norm(cross(nX, nY)) / (norm(nX) * norm(nY));
      if (!(sinAngle <= 1e-4)) return false;
    }
    return true;
  }

  PatchRef A_, B_;
  const SearchOptions& opt_;
  std::deque<Piece> pa_, pb_;
  double overlapMinEdge_ = 0;
};

}  // namespace

SearchResult findCandidatePairs(const BezierPatch& a, const BezierPatch& b, const SearchOptions& options,
                                const BoxPair& root) {
  Search s(a, b, options);
  return s.run(root);
}

}  // namespace zonotrace
