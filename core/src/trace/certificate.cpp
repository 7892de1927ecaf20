#include "trace/certificate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace zonotrace::trace {
namespace {

bool insideClosed(const Param4& q, const Param4& lo, const Param4& hi) {
  for (std::size_t k = 0; k < 4; ++k)
    if (q[k] < lo[k] || q[k] > hi[k]) return false;
  return true;
}

// On the boundary: some coordinate at a bound (exactly, or within 1e-12 of the box width: the
// tracer clips ends exactly onto domain edges).
bool onBoundary(const Param4& q, const Param4& lo, const Param4& hi) {
  for (std::size_t k = 0; k < 4; ++k) {
    const double e = 1e-12 * (hi[k] - lo[k]);
    if (std::fabs(q[k] - lo[k]) <= e || std::fabs(q[k] - hi[k]) <= e) return true;
  }
  return false;
}

bool boxesDisjoint(const Param4& alo, const Param4& ahi, const Param4& blo, const Param4& bhi) {
  for (std::size_t k = 0; k < 4; ++k)
    if (ahi[k] < blo[k] || alo[k] > bhi[k]) return true;
  return false;
}

double segmentDistance(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double dd = dot(d, d);
  const double w = dd > 0 ? std::clamp(dot(x - a, d) / dd, 0.0, 1.0) : 0.0;
  return norm(x - (a + w * d));
}

}  // namespace

bool clipSegment(const Param4& p, const Param4& q, const Param4& lo, const Param4& hi, double& t0, double& t1) {
  t0 = 0;
  t1 = 1;
  for (std::size_t k = 0; k < 4; ++k) {
    const double d = q[k] - p[k];
    if (d == 0) {
      if (p[k] < lo[k] || p[k] > hi[k]) return false;
      continue;
    }
    double a = (lo[k] - p[k]) / d, b = (hi[k] - p[k]) / d;
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  return true;
}

std::vector<SegmentChunk> segmentChunks(const TracedCurve& curve) {
  std::vector<SegmentChunk> out;
  const auto& q = curve.q;
  const std::size_t n = q.size();
  const std::size_t segs = curve.closed ? n : (n > 0 ? n - 1 : 0);
  for (std::size_t k0 = 0; k0 < segs; k0 += kChunkSegments) {
    SegmentChunk c;
    c.first = k0;
    c.last = std::min(segs, k0 + kChunkSegments);
    c.lo = c.hi = q[k0];
    for (std::size_t k = k0 + 1; k <= c.last; ++k)
      for (std::size_t i = 0; i < 4; ++i) {
        c.lo[i] = std::min(c.lo[i], q[k % n][i]);
        c.hi[i] = std::max(c.hi[i], q[k % n][i]);
      }
    out.push_back(c);
  }
  return out;
}

CrossingSet tracedCrossings(const std::vector<TracedCurve>& curves, const CurveChunks& chunks, const Param4& lo,
                            const Param4& hi) {
  CrossingSet out;
  const double same = 1e-12 * std::max(maxAbsDiff(lo, hi), 1e-300);
  for (std::size_t ci = 0; ci < curves.size(); ++ci) {
    const auto& q = curves[ci].q;
    const std::size_t n = q.size();
    if (n == 0) continue;
    // Crossings in polyline order; two consecutive ones at the same point (an entry followed by
    // an exit: the polyline touches the box at a point, e.g. a vertex on a face, or an end on the
    // boundary whose next chord leaves at once) are one crossing, as the certified roots count
    // such a touching point once.
    std::vector<Crossing> mine;
    const auto push = [&](const Param4& x, const Param4& ext) {
      if (!mine.empty() && maxAbsDiff(mine.back().q, x) <= same) return;
      mine.push_back({x, ci, ext});
    };
    const auto end = [&](const Param4& e) {
      if (!insideClosed(e, lo, hi)) return;
      if (onBoundary(e, lo, hi)) push(e, {});
      else out.interiorEnd = true;
    };
    if (!curves[ci].closed) end(q.front());
    for (const SegmentChunk& chunk : chunks[ci]) {
      if (boxesDisjoint(chunk.lo, chunk.hi, lo, hi)) continue;  // none of its segments meets the box
      for (std::size_t k = chunk.first; k < chunk.last; ++k) {
        const Param4& a = q[k];
        const Param4& b = q[(k + 1) % n];
        double t0, t1;
        if (!clipSegment(a, b, lo, hi, t0, t1)) continue;
        const Param4 ext = {std::fabs(b[0] - a[0]), std::fabs(b[1] - a[1]), std::fabs(b[2] - a[2]), std::fabs(b[3] - a[3])};
        if (t0 > 0) push(lerp(a, b, t0), ext);
        if (t1 < 1) push(lerp(a, b, t1), ext);
      }
    }
    if (!curves[ci].closed && n > 1) end(q.back());
    if (curves[ci].closed && mine.size() > 1 && maxAbsDiff(mine.front().q, mine.back().q) <= same) mine.pop_back();
    out.crossings.insert(out.crossings.end(), mine.begin(), mine.end());
  }
  return out;
}

std::array<bool, 8> facesCarryingCurves(const std::vector<TracedCurve>& curves, const CurveChunks& chunks,
                                        const Param4& lo, const Param4& hi, std::vector<std::size_t>* carriers) {
  std::array<bool, 8> faces{};
  for (std::size_t ci = 0; ci < curves.size(); ++ci) {
    const auto& c = curves[ci];
    const std::array<bool, 8> before = faces;
    const std::size_t n = c.q.size();
    for (const SegmentChunk& chunk : chunks[ci]) {
      if (boxesDisjoint(chunk.lo, chunk.hi, lo, hi)) continue;  // no vertex of it inside the box
      for (std::size_t k = chunk.first; k < chunk.last && k + 1 < n; ++k) {
        const Param4& a = c.q[k];
        const Param4& b = c.q[k + 1];
        if (!insideClosed(a, lo, hi) && !insideClosed(b, lo, hi)) continue;
        for (std::size_t i = 0; i < 4; ++i) {
          const double e = kEdgeSnap;
          if (std::fabs(a[i] - lo[i]) <= e && std::fabs(b[i] - lo[i]) <= e) faces[2 * i] = true;
          if (std::fabs(a[i] - hi[i]) <= e && std::fabs(b[i] - hi[i]) <= e) faces[2 * i + 1] = true;
        }
      }
    }
    if (carriers != nullptr && faces != before) carriers->push_back(ci);
  }
  return faces;
}

bool matchCrossings(const std::vector<certify::BoundaryRoot>& roots, const std::vector<Crossing>& crossings,
                    const Param4& radius, std::vector<std::size_t>& unmatchedRoots) {
  const std::size_t nr = roots.size(), nc = crossings.size();
  std::vector<std::vector<std::size_t>> adj(nr);
  for (std::size_t r = 0; r < nr; ++r)
    for (std::size_t c = 0; c < nc; ++c) {
      bool near = true;
      for (std::size_t k = 0; k < 4 && near; ++k) {
        const double x = crossings[c].q[k];
        const double rad = radius[k] + 0.25 * crossings[c].chordExtent[k];
        near = x >= roots[r].lo[k] - rad && x <= roots[r].hi[k] + rad;
      }
      if (near) adj[r].push_back(c);
    }
  // Maximum bipartite matching (augmenting paths; the sets are small).
  std::vector<long> matchOfCrossing(nc, -1);
  std::vector<char> seen;
  const auto augment = [&](auto&& self, std::size_t r) -> bool {
    for (std::size_t c : adj[r]) {
      if (seen[c]) continue;
      seen[c] = 1;
      if (matchOfCrossing[c] < 0 || self(self, static_cast<std::size_t>(matchOfCrossing[c]))) {
        matchOfCrossing[c] = static_cast<long>(r);
        return true;
      }
    }
    return false;
  };
  std::size_t matched = 0;
  unmatchedRoots.clear();
  for (std::size_t r = 0; r < nr; ++r) {
    seen.assign(nc, 0);
    if (augment(augment, r)) ++matched;
    else unmatchedRoots.push_back(r);
  }
  return matched == nc;
}

void SpatialCover::setPolylines(std::vector<std::vector<Vec3>> polylines, std::vector<bool> closed) {
  lines_ = std::move(polylines);
  closed_ = std::move(closed);
  lineBoxes_.clear();
  chunkBoxes_.clear();
  for (const auto& l : lines_) {
    AxisBox b{{1e300, 1e300, 1e300}, {-1e300, -1e300, -1e300}};
    for (const Vec3& p : l)
      for (std::size_t c = 0; c < 3; ++c) {
        b.lo[c] = std::min(b.lo[c], p[c]);
        b.hi[c] = std::max(b.hi[c], p[c]);
      }
    lineBoxes_.push_back(b);
    const std::size_t n = l.size();
    const std::size_t segs = closed_[lineBoxes_.size() - 1] ? n : (n > 0 ? n - 1 : 0);
    std::vector<AxisBox> chunks;
    for (std::size_t k0 = 0; k0 < std::max<std::size_t>(segs, n == 1 ? 1 : 0); k0 += kChunkSegments) {
      AxisBox cb{l[k0], l[k0]};
      const std::size_t k1 = std::min(segs, k0 + kChunkSegments);
      for (std::size_t k = k0; k <= k1 && n > 0; ++k)
        for (std::size_t c = 0; c < 3; ++c) {
          cb.lo[c] = std::min(cb.lo[c], l[k % n][c]);
          cb.hi[c] = std::max(cb.hi[c], l[k % n][c]);
        }
      chunks.push_back(cb);
    }
    chunkBoxes_.push_back(std::move(chunks));
  }
}

template <class F>
bool SpatialCover::anySegmentNear(const AxisBox& box, double margin, F&& f) const {
  const auto near = [&](const AxisBox& b) {
    for (std::size_t c = 0; c < 3; ++c)
      if (box.lo[c] > b.hi[c] + margin || box.hi[c] < b.lo[c] - margin) return false;
    return true;
  };
  for (std::size_t li = 0; li < lines_.size(); ++li) {
    if (!near(lineBoxes_[li])) continue;
    const auto& l = lines_[li];
    const std::size_t n = l.size();
    if (n == 1) {
      if (f(l[0], l[0])) return true;
      continue;
    }
    const std::size_t segs = closed_[li] ? n : (n > 0 ? n - 1 : 0);
    const auto& chunks = chunkBoxes_[li];
    for (std::size_t j = 0; j < chunks.size(); ++j) {
      if (!near(chunks[j])) continue;
      const std::size_t k1 = std::min(segs, (j + 1) * kChunkSegments);
      for (std::size_t k = j * kChunkSegments; k < k1; ++k)
        if (f(l[k], l[(k + 1) % n])) return true;
    }
  }
  return false;
}

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Upper bound of e·x over the enclosure (zonotope when present, and its box), with a rounding
// margin: every product and sum below is within a few ulps of its magnitude sum M.
double support(const Enclosure& enc, const Vec3& e) {
  double boxH = 0, boxM = 0;
  for (std::size_t c = 0; c < 3; ++c) {
    const double v = e[c] >= 0 ? e[c] * enc.box.hi[c] : e[c] * enc.box.lo[c];
    boxH += v;
    boxM += std::fabs(v);
  }
  double h = boxH + 8 * kEps * boxM;
  if (enc.kind == BounderKind::Zonotope) {
    const Zonotope3& z = enc.zono;
    double s = dot(e, z.center), m = std::fabs(s);
    for (int k = 0; k < z.count; ++k) {
      const double g = std::fabs(dot(e, z.gen[static_cast<std::size_t>(k)]));
      s += g;
      m += g;
    }
    for (std::size_t c = 0; c < 3; ++c) {
      const double r = std::fabs(e[c]) * z.radius[c];
      s += r;
      m += r;
    }
    h = std::min(h, s + (4.0 * (z.count + 8)) * kEps * m);
  }
  return h;
}

// The direction across the piece in which its zonotope is thinnest, approximately: the normal of
// the two generators spanning the largest parallelogram (the tangent plane for a smooth piece).
// Any direction would keep the bound below sound; this one makes it tight.
Vec3 thinDirection(const Enclosure& enc) {
  if (enc.kind != BounderKind::Zonotope || enc.zono.count < 2) return {0, 0, 0};
  Vec3 best{0, 0, 0};
  double area = 0;
  for (int i = 0; i < enc.zono.count; ++i)
    for (int j = i + 1; j < enc.zono.count; ++j) {
      const Vec3 n = cross(enc.zono.gen[static_cast<std::size_t>(i)], enc.zono.gen[static_cast<std::size_t>(j)]);
      const double a = norm(n);
      if (a > area) {
        area = a;
        best = n;
      }
    }
  return area > 0 ? (1.0 / area) * best : Vec3{0, 0, 0};
}

// Upper bound of e·x over P = Z_A ∩ Z_B. For any split e = d + (e − d), e·x = d·x + (e − d)·x, so
//     h_P(e) <= h_A(d) + h_B(e − d)
// (d = e and d = 0 give min(h_A(e), h_B(e))). Where the two pieces are thin slabs meeting at a
// small angle, the minimum of the two supports is as wide as the pieces, while splitting e along
// their thin directions nA, nB, e = a nA + b nB + c t (t ⟂ nA, nB), bounds the width of the wedge
// by (a·thickness_A + b·thickness_B) with a, b ~ 1/sin(angle): tight to the tolerance whatever the
// leaves' size. d is formed in floating point and e − d is rounded, so e ≠ d + fl(e − d) by at
// most u|fl(e − d)_c| per coordinate; that residual times max|x_c| over P's bounding box `xb`
// is added.
double intersectionSupport(const Enclosure& ea, const Enclosure& eb, const Vec3& nA, const Vec3& nB, const AxisBox& xb,
                           const Vec3& e) {
  double h = std::min(support(ea, e), support(eb, e));
  const Vec3 t = cross(nA, nB);
  const double tt = dot(t, t);
  if (!(tt > 1e-24)) return h;
  // Solve e = a nA + b nB + c t by Cramer's rule on the Gram matrix of (nA, nB) (t is ⟂ both).
  const double g11 = dot(nA, nA), g12 = dot(nA, nB), g22 = dot(nB, nB);
  const double det = g11 * g22 - g12 * g12;
  if (!(det > 0)) return h;
  const double ea1 = dot(e, nA), eb1 = dot(e, nB);
  const double a = (ea1 * g22 - eb1 * g12) / det, b = (eb1 * g11 - ea1 * g12) / det, c = dot(e, t) / tt;
  const auto split = [&](const Vec3& d) {
    const Vec3 rest = e - d;
    double slack = 0;
    for (std::size_t k = 0; k < 3; ++k)
      slack += 2 * kEps * std::fabs(rest[k]) * std::max(std::fabs(xb.lo[k]), std::fabs(xb.hi[k]));
    // The two supports may be large with opposite signs (a, b ~ 1/sin angle): their sum's rounding.
    const double sa = support(ea, d), sb = support(eb, rest);
    return sa + sb + slack + 2 * kEps * (std::fabs(sa) + std::fabs(sb) + slack);
  };
  h = std::min(h, split(a * nA + c * t));
  h = std::min(h, split(a * nA));
  (void)b;
  return h;
}

// An orthonormal frame with e1 along d (d ≠ 0).
void frame(const Vec3& d, Vec3& e1, Vec3& e2, Vec3& e3) {
  e1 = normalized(d);
  const Vec3 helper = std::fabs(e1[0]) < 0.6 ? Vec3{1, 0, 0} : (std::fabs(e1[1]) < 0.6 ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
  e2 = normalized(cross(e1, helper));
  e3 = cross(e1, e2);
}

}  // namespace

bool SpatialCover::covers(const Enclosure& ea, const Enclosure& eb, double tol) const {
  AxisBox box;
  for (std::size_t c = 0; c < 3; ++c) {
    box.lo[c] = std::max(ea.box.lo[c], eb.box.lo[c]);
    box.hi[c] = std::min(ea.box.hi[c], eb.box.hi[c]);
    if (box.lo[c] > box.hi[c]) return true;  // disjoint boxes: no intersection point to cover
  }
  double scale = tol;
  for (std::size_t c = 0; c < 3; ++c) scale = std::max({scale, std::fabs(box.lo[c]), std::fabs(box.hi[c])});
  // Corners and distances are computed in floating point: a margin of a few ulps of the scale.
  const double limit = tol - 64 * kEps * scale;
  if (!(limit > 0)) return false;
  const Vec3 nA = thinDirection(ea), nB = thinDirection(eb);
  // Whether every corner of O (P's enclosing box in the frame e1,e2,e3) lies within `limit` of
  // the segment a→b (a point: a = b); true also when O is empty (then P is empty: covered). The
  // faces are bounded one axis at a time, each checked before the next is computed: a corner's
  // coordinate along an axis differs from the nearest segment point's by at most its distance,
  // so a bound farther than `limit` beyond the segment's own range on that axis already decides
  // (most candidate chords are shorter than the pair, and fail on the first axis).
  const auto cornersNear = [&](const Vec3& e1, const Vec3& e2, const Vec3& e3, const Vec3& a, const Vec3& b) {
    const Vec3 axes[3] = {e1, e2, e3};
    double lo[3], hi[3];
    for (int i = 0; i < 3; ++i) {
      hi[i] = intersectionSupport(ea, eb, nA, nB, box, axes[i]);
      lo[i] = -intersectionSupport(ea, eb, nA, nB, box, -1.0 * axes[i]);
      if (lo[i] > hi[i]) return true;
      const double pa = dot(axes[i], a), pb = dot(axes[i], b);
      if (lo[i] < std::min(pa, pb) - limit || hi[i] > std::max(pa, pb) + limit) return false;
    }
    Vec3 corner[8];
    for (int k = 0; k < 8; ++k) {
      const double t0 = (k & 1) ? hi[0] : lo[0], t1 = (k & 2) ? hi[1] : lo[1], t2 = (k & 4) ? hi[2] : lo[2];
      corner[k] = t0 * e1 + t1 * e2 + t2 * e3;
    }
    for (const Vec3& x : corner)
      if (!(segmentDistance(x, a, b) <= limit)) return false;
    return true;
  };
  const auto near = [&](const AxisBox& b) {
    for (std::size_t c = 0; c < 3; ++c)
      if (box.lo[c] > b.hi[c] + tol || box.hi[c] < b.lo[c] - tol) return false;
    return true;
  };
  for (const Vec3& p : points_) {
    if (!near(AxisBox{p, p})) continue;
    if (cornersNear({1, 0, 0}, {0, 1, 0}, {0, 0, 1}, p, p)) return true;
  }
  return anySegmentNear(box, tol, [&](const Vec3& a, const Vec3& b) {
    for (std::size_t c = 0; c < 3; ++c)
      if (box.lo[c] > std::max(a[c], b[c]) + tol || box.hi[c] < std::min(a[c], b[c]) - tol) return false;
    Vec3 e1, e2, e3;
    const Vec3 d = b - a;
    if (norm(d) > 0) frame(d, e1, e2, e3);
    else e1 = {1, 0, 0}, e2 = {0, 1, 0}, e3 = {0, 0, 1};
    return cornersNear(e1, e2, e3, a, b);
  });
}

double SpatialCover::tubeHalfWidth(const Enclosure& ea, const Enclosure& eb, const std::vector<bool>& only,
                                   double tol) const {
  double best = std::numeric_limits<double>::infinity();
  const Vec3 nA = thinDirection(ea), nB = thinDirection(eb);
  AxisBox xb;
  for (std::size_t c = 0; c < 3; ++c) {
    xb.lo[c] = std::max(ea.box.lo[c], eb.box.lo[c]);
    xb.hi[c] = std::min(ea.box.hi[c], eb.box.hi[c]);
  }
  for (std::size_t li = 0; li < lines_.size(); ++li) {
    if (li >= only.size() || !only[li]) continue;
    const auto& l = lines_[li];
    const std::size_t n = l.size();
    const std::size_t segs = closed_[li] ? n : (n > 0 ? n - 1 : 0);
    for (std::size_t k = 0; k < segs; ++k) {
      const Vec3& a = l[k];
      const Vec3& b = l[(k + 1) % n];
      bool far = false;
      for (std::size_t c = 0; c < 3 && !far; ++c)
        far = std::max(ea.box.lo[c], eb.box.lo[c]) > std::max(a[c], b[c]) + tol ||
              std::min(ea.box.hi[c], eb.box.hi[c]) < std::min(a[c], b[c]) - tol;
      if (far || !(norm(b - a) > 0)) continue;
      Vec3 e1, e2, e3;
      frame(b - a, e1, e2, e3);
      double w = 0;
      for (const Vec3& e : {e2, e3}) {
        const double hi = intersectionSupport(ea, eb, nA, nB, xb, e) - dot(e, a);
        const double lo = -intersectionSupport(ea, eb, nA, nB, xb, -1.0 * e) - dot(e, a);
        w = std::max({w, std::fabs(hi), std::fabs(lo)});
      }
      best = std::min(best, w);
    }
  }
  return best;
}

bool SpatialCover::coversPiece(const Vec3& c, const Vec3& g1, const Vec3& g2, const Vec3& radius, double tol) const {
  Vec3 corner[4];
  AxisBox box;
  double scale = tol;
  for (int k = 0; k < 4; ++k) {
    corner[k] = c + ((k & 1) ? 1.0 : -1.0) * g1 + ((k & 2) ? 1.0 : -1.0) * g2;
    for (std::size_t i = 0; i < 3; ++i) {
      box.lo[i] = k == 0 ? corner[k][i] : std::min(box.lo[i], corner[k][i]);
      box.hi[i] = k == 0 ? corner[k][i] : std::max(box.hi[i], corner[k][i]);
    }
  }
  for (std::size_t i = 0; i < 3; ++i) scale = std::max({scale, std::fabs(c[i]) + std::fabs(g1[i]) + std::fabs(g2[i])});
  // Corners (two sums per coordinate) and distances in floating point: a few ulps of the scale.
  const double limit = tol - norm(radius) - 64 * kEps * scale;
  if (!(limit > 0)) return false;
  const auto within = [&](const Vec3& a, const Vec3& b) {
    for (const Vec3& x : corner)
      if (!(segmentDistance(x, a, b) <= limit)) return false;
    return true;
  };
  for (const Vec3& p : points_)
    if (within(p, p)) return true;
  // Every corner within `limit` of the segment puts the segment within `limit` of the piece's box.
  return anySegmentNear(box, limit, [&](const Vec3& a, const Vec3& b) {
    for (std::size_t i = 0; i < 3; ++i)
      if (box.lo[i] > std::max(a[i], b[i]) + limit || box.hi[i] < std::min(a[i], b[i]) - limit) return false;
    return within(a, b);
  });
}

double SpatialCover::distance(const Vec3& p) const {
  double d = 1e300;
  for (const Vec3& x : points_) d = std::min(d, norm(p - x));
  // A run whose box is farther than the best distance so far cannot hold a nearer segment.
  const auto boxDistance = [&](const AxisBox& b) {
    double s = 0;
    for (std::size_t c = 0; c < 3; ++c) {
      const double e = std::max({b.lo[c] - p[c], p[c] - b.hi[c], 0.0});
      s += e * e;
    }
    return std::sqrt(s);
  };
  for (std::size_t li = 0; li < lines_.size(); ++li) {
    const auto& l = lines_[li];
    const std::size_t n = l.size();
    if (n == 1) d = std::min(d, norm(p - l[0]));
    const std::size_t segs = closed_[li] ? n : (n > 0 ? n - 1 : 0);
    const auto& chunks = chunkBoxes_[li];
    for (std::size_t j = 0; j < chunks.size() && segs > 0; ++j) {
      if (boxDistance(chunks[j]) >= d) continue;
      const std::size_t k1 = std::min(segs, (j + 1) * kChunkSegments);
      for (std::size_t k = j * kChunkSegments; k < k1; ++k) d = std::min(d, segmentDistance(p, l[k], l[(k + 1) % n]));
    }
  }
  return d;
}

}  // namespace zonotrace::trace
