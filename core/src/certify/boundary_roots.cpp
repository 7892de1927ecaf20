// Krawczyk root isolation on the 8 faces of a box pair (see boundary_roots.hpp).
#include "zonotrace/certify/boundary_roots.hpp"

#include <algorithm>
#include <cmath>

#include "certify/interval_net.hpp"

namespace zonotrace::certify {
namespace {

using Box3 = std::array<Interval, 3>;

// Relative width below which an undecided face sub-box ends the attempt.
constexpr double kMinRelativeWidth = 1e-12;
// Krawczyk contractions of a whole face before its search.
constexpr int kContractSteps = 4;
// Krawczyk iterations used to tighten an isolated root's box.
constexpr int kTightenSteps = 3;
// Boxes below this fraction of the face width that Krawczyk leaves undecided are tried inflated
// (a root on their boundary); larger ones are bisected first.
constexpr double kInflateBelow = 1.0 / 64;

bool invert3(const double m[3][3], double out[3][3]) {
  const double c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
  const double c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
  const double c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
  const double det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
  double scale = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) scale = std::max(scale, std::fabs(m[i][j]));
  if (!(std::fabs(det) > 1e-14 * scale * scale * scale)) return false;
  const double inv = 1.0 / det;
  out[0][0] = c00 * inv;
  out[1][0] = c01 * inv;
  out[2][0] = c02 * inv;
  out[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * inv;
  out[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * inv;
  out[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * inv;
  out[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * inv;
  out[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * inv;
  out[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * inv;
  return std::isfinite(out[0][0]) && std::isfinite(out[1][1]) && std::isfinite(out[2][2]);
}

bool interiorOf(const Interval& inner, const Interval& outer) { return inner.lo() > outer.lo() && inner.hi() < outer.hi(); }
bool meets(const Interval& a, const Interval& b) { return a.lo() <= b.hi() && b.lo() <= a.hi(); }

enum class Verdict { Excluded, Unique, Undecided };

}  // namespace

struct BoundaryRootFinder::Impl {
  const BezierPatch& pa;
  const BezierPatch& pb;
  IntervalNet a, b;
  Impl(const BezierPatch& A, const BezierPatch& B) : pa(A), pb(B), a(A), b(B) {}

  // The face system on face (coordinate k fixed at value c): G and its Jacobian over the free
  // coordinates `free` (the three others, in increasing order).
  struct System {
    std::array<Interval, 3> g;
    std::array<std::array<Interval, 3>, 3> jac;  // jac[row][free column]
  };

  System evaluate(const std::array<Interval, 4>& x, const int free[3]) const {
    const HomogeneousJet ja = a.evaluate(x[0], x[1]);
    const HomogeneousJet jb = b.evaluate(x[2], x[3]);
    System s;
    for (std::size_t c = 0; c < 3; ++c) s.g[c] = ja.h[c] * jb.h[3] - jb.h[c] * ja.h[3];
    for (int col = 0; col < 3; ++col) {
      const int k = free[col];
      for (std::size_t c = 0; c < 3; ++c) {
        Interval d;
        if (k == 0) d = ja.hu[c] * jb.h[3] - jb.h[c] * ja.hu[3];
        else if (k == 1) d = ja.hv[c] * jb.h[3] - jb.h[c] * ja.hv[3];
        else if (k == 2) d = ja.h[c] * jb.hu[3] - jb.hu[c] * ja.h[3];
        else d = ja.h[c] * jb.hv[3] - jb.hv[c] * ja.h[3];
        s.jac[c][static_cast<std::size_t>(col)] = d;
      }
    }
    return s;
  }

  // G alone (the midpoint's value: the Krawczyk operator needs no Jacobian there).
  std::array<Interval, 3> value(const std::array<Interval, 4>& x) const {
    const std::array<Interval, 4> ha = a.value(x[0], x[1]);
    const std::array<Interval, 4> hb = b.value(x[2], x[3]);
    std::array<Interval, 3> g;
    for (std::size_t c = 0; c < 3; ++c) g[c] = ha[c] * hb[3] - hb[c] * ha[3];
    return g;
  }

  // One Krawczyk test of Y (free coordinates) on the face; `kOut` receives K(Y) ∩ Y, or Y itself
  // when no contraction was computed (a singular midpoint Jacobian): it always holds every root
  // of Y, whatever the verdict.
  Verdict krawczyk(int fixedIndex, double fixedValue, const int free[3], const Box3& y, Box3& kOut) const {
    kOut = y;
    std::array<Interval, 4> xBox, xMid;
    xBox[static_cast<std::size_t>(fixedIndex)] = xMid[static_cast<std::size_t>(fixedIndex)] = Interval(fixedValue);
    double m[3];
    for (int i = 0; i < 3; ++i) {
      m[i] = y[static_cast<std::size_t>(i)].mid();
      xBox[static_cast<std::size_t>(free[i])] = y[static_cast<std::size_t>(i)];
      xMid[static_cast<std::size_t>(free[i])] = Interval(m[i]);
    }
    const System sy = evaluate(xBox, free);
    const std::array<Interval, 3> gm = value(xMid);
    // Mean-value exclusion: G(Y) ⊆ G(m) + G'(Y)(Y − m).
    for (std::size_t r = 0; r < 3; ++r) {
      Interval g = gm[r];
      for (std::size_t c = 0; c < 3; ++c) g += sy.jac[r][c] * (y[c] - Interval(m[c]));
      if (!g.containsZero()) return Verdict::Excluded;
    }
    double jm[3][3], cinv[3][3];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) jm[r][c] = sy.jac[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)].mid();
    if (!invert3(jm, cinv)) return Verdict::Undecided;
    bool unique = true;
    for (std::size_t i = 0; i < 3; ++i) {
      Interval ki(m[i]);
      for (std::size_t l = 0; l < 3; ++l) ki -= Interval(cinv[i][l]) * gm[l];
      for (std::size_t j = 0; j < 3; ++j) {
        Interval mij(i == j ? 1.0 : 0.0);
        for (std::size_t l = 0; l < 3; ++l) mij -= Interval(cinv[i][l]) * sy.jac[l][j];
        ki += mij * (y[j] - Interval(m[j]));
      }
      if (!meets(ki, y[i])) return Verdict::Excluded;
      unique = unique && interiorOf(ki, y[i]);
      kOut[i] = intersect(ki, y[i]);
    }
    return unique ? Verdict::Unique : Verdict::Undecided;
  }
};

BoundaryRootFinder::BoundaryRootFinder(const BezierPatch& a, const BezierPatch& b) : impl_(std::make_unique<Impl>(a, b)) {}
BoundaryRootFinder::~BoundaryRootFinder() = default;

BoundaryRootResult BoundaryRootFinder::find(const BoxPair& pair, const BoundaryRootOptions& options) const {
  BoundaryRootResult res;
  const double lo4[4] = {pair.a.u0, pair.a.v0, pair.b.u0, pair.b.v0};
  const double hi4[4] = {pair.a.u1, pair.a.v1, pair.b.u1, pair.b.v1};
  struct FaceRoot {
    Box3 tight, unique;
  };
  for (FaceIndex face = 0; face < 8; ++face) {
    if (options.skipFaces[static_cast<std::size_t>(face)]) continue;
    const int k = face / 2;
    const double value = (face % 2 == 0) ? lo4[k] : hi4[k];
    int free[3];
    for (int i = 0, n = 0; i < 4; ++i)
      if (i != k) free[n++] = i;
    Box3 faceBox;
    double faceWidth = 0;
    for (int i = 0; i < 3; ++i) {
      faceBox[static_cast<std::size_t>(i)] = Interval(lo4[free[i]], hi4[free[i]]);
      faceWidth = std::max(faceWidth, hi4[free[i]] - lo4[free[i]]);
    }
    std::vector<FaceRoot> roots;
    // Candidates: the certified box-pair search on the face (one box degenerate in the fixed
    // coordinate) prunes what the zonotope enclosures separate; Krawczyk decides the rest.
    std::vector<Box3> stack;
    // Most faces are far from the curve, or crossed once where the curve is nearly straight: one
    // test of the whole face settles them (the loop below records a unique root again).
    // Where it is undecided, Krawczyk contraction: every root in Y lies in K(Y) (mean value
    // theorem), so Y <- K(Y) ∩ Y loses none; iterated while it shrinks, it often isolates the one
    // crossing or empties the face before any search. (Still undecided, the search runs on the
    // whole face: a contracted box can hold a root on its boundary, which no sub-box then proves.)
    Box3 y = faceBox;
    Verdict whole = Verdict::Undecided;
    for (int it = 0; it < kContractSteps; ++it) {
      Box3 ky;
      ++res.work;
      whole = impl_->krawczyk(k, value, free, y, ky);
      if (whole != Verdict::Undecided) break;
      bool shrank = false;
      for (std::size_t i = 0; i < 3; ++i) shrank = shrank || ky[i].width() < 0.7 * y[i].width();
      y = ky;
      if (!shrank) break;
    }
    if (whole == Verdict::Excluded) continue;
    if (whole == Verdict::Unique) {
      stack.push_back(y);
    } else {
      BoxPair facePair = pair;
      double* bound[4] = {&facePair.a.u0, &facePair.a.v0, &facePair.b.u0, &facePair.b.v0};
      double* boundHi[4] = {&facePair.a.u1, &facePair.a.v1, &facePair.b.u1, &facePair.b.v1};
      *bound[k] = *boundHi[k] = value;

      SearchOptions so;
      so.leafSize = faceWidth / 64;
      so.stopAtRegular = false;
      so.detectOverlap = false;
      so.workBudget = options.workBudget > res.work ? options.workBudget - res.work : 0;
      const SearchResult sr = findCandidatePairs(impl_->pa, impl_->pb, so, facePair);
      res.work += sr.stats.boxPairsTested;
      if (!sr.complete) {
        res.why = "boundary root isolation ran out of its work budget";
        return res;
      }
      for (const Leaf& l : sr.leaves) {
        const double lo[4] = {l.pair.a.u0, l.pair.a.v0, l.pair.b.u0, l.pair.b.v0};
        const double hi[4] = {l.pair.a.u1, l.pair.a.v1, l.pair.b.u1, l.pair.b.v1};
        Box3 y;
        for (int i = 0; i < 3; ++i) y[static_cast<std::size_t>(i)] = Interval(lo[free[i]], hi[free[i]]);
        stack.push_back(y);
      }
    }
    const auto inside = [](const Box3& in, const Box3& out) {
      for (std::size_t i = 0; i < 3; ++i)
        if (!out[i].contains(in[i])) return false;
      return true;
    };
    const auto record = [&](const Box3& tight, const Box3& unique) {
      for (const FaceRoot& r : roots) {
        if (inside(tight, r.unique) || inside(r.tight, unique)) return true;  // the same root
        bool overlap = true;
        for (std::size_t i = 0; i < 3; ++i) overlap = overlap && meets(tight[i], r.tight[i]);
        if (overlap) return false;  // ambiguous
      }
      roots.push_back({tight, unique});
      return true;
    };
    while (!stack.empty()) {
      const Box3 y = stack.back();
      stack.pop_back();
      bool known = false;
      for (const FaceRoot& r : roots) known = known || inside(y, r.unique);
      if (known) continue;
      if (++res.work > options.workBudget) {
        res.why = "boundary root isolation ran out of its work budget";
        return res;
      }
      Box3 kb;
      Verdict v = impl_->krawczyk(k, value, free, y, kb);
      if (v == Verdict::Excluded) continue;
      Box3 uniqueBox = y;
      double yWidth = 0;
      for (std::size_t i = 0; i < 3; ++i) yWidth = std::max(yWidth, y[i].width());
      if (v == Verdict::Undecided && yWidth <= kInflateBelow * faceWidth) {
        // A root on the boundary of y (a bisection plane or the face's edge) is never interior:
        // try y inflated by a quarter of its width on every side.
        Box3 big;
        for (std::size_t i = 0; i < 3; ++i) {
          const double r = 0.25 * y[i].width() + 4 * std::numeric_limits<double>::epsilon() * std::fabs(y[i].mid());
          big[i] = Interval(y[i].lo() - r, y[i].hi() + r);
        }
        Box3 kbig;
        ++res.work;
        if (impl_->krawczyk(k, value, free, big, kbig) == Verdict::Unique) {
          v = Verdict::Unique;
          kb = kbig;
          uniqueBox = big;
        }
      }
      if (v == Verdict::Unique) {
        Box3 t = kb;
        for (int it = 0; it < kTightenSteps; ++it) {
          Box3 kt;
          ++res.work;
          if (impl_->krawczyk(k, value, free, t, kt) != Verdict::Unique) break;
          bool shrank = false;
          for (std::size_t i = 0; i < 3; ++i) shrank = shrank || kt[i].width() < 0.5 * t[i].width();
          t = kt;
          if (!shrank) break;
        }
        if (!record(t, uniqueBox)) {
          res.why = "two boundary roots of one face could not be separated";
          return res;
        }
        continue;
      }
      // Bisect the widest free coordinate of K(Y) ∩ Y, which holds every root of Y.
      const Box3& z = kb;
      std::size_t w = 0;
      for (std::size_t i = 1; i < 3; ++i)
        if (z[i].width() > z[w].width()) w = i;
      if (z[w].width() <= kMinRelativeWidth * faceWidth) {
        res.why = "a boundary crossing could not be isolated (tangent to a face, or a curve inside it)";
        res.hasUndecided = true;
        res.undecided[static_cast<std::size_t>(k)] = value;
        for (int i = 0; i < 3; ++i) res.undecided[static_cast<std::size_t>(free[i])] = z[static_cast<std::size_t>(i)].mid();
        return res;
      }
      const double mid = z[w].mid();
      Box3 left = z, right = z;
      left[w] = Interval(z[w].lo(), mid);
      right[w] = Interval(mid, z[w].hi());
      stack.push_back(right);
      stack.push_back(left);
    }
    // Roots of this face: keep those whose tight box meets the closed face.
    for (const FaceRoot& r : roots) {
      BoundaryRoot br;
      br.face = face;
      br.lo[static_cast<std::size_t>(k)] = br.hi[static_cast<std::size_t>(k)] = value;
      bool onFace = true;
      for (int i = 0; i < 3; ++i) {
        const Interval& x = r.tight[static_cast<std::size_t>(i)];
        const auto f = static_cast<std::size_t>(free[i]);
        br.lo[f] = x.lo();
        br.hi[f] = x.hi();
        if (x.hi() < lo4[free[i]] || x.lo() > hi4[free[i]]) onFace = false;
        if (x.lo() <= lo4[free[i]] || x.hi() >= hi4[free[i]]) br.onEdge = true;
      }
      if (onFace) res.roots.push_back(br);
    }
  }
  // Merge crossings found on two faces (within rounding of their common edge).
  std::vector<BoundaryRoot> merged;
  for (const BoundaryRoot& r : res.roots) {
    bool same = false;
    for (BoundaryRoot& m : merged) {
      bool overlap = true;
      for (std::size_t i = 0; i < 4; ++i) overlap = overlap && r.lo[i] <= m.hi[i] && m.lo[i] <= r.hi[i];
      if (overlap && r.face != m.face) {
        for (std::size_t i = 0; i < 4; ++i) {
          m.lo[i] = std::min(m.lo[i], r.lo[i]);
          m.hi[i] = std::max(m.hi[i], r.hi[i]);
        }
        m.onEdge = true;
        same = true;
        break;
      }
    }
    if (!same) merged.push_back(r);
  }
  res.roots = std::move(merged);
  res.certified = true;
  return res;
}

}  // namespace zonotrace::certify
