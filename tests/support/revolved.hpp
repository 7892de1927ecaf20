#pragma once
// Generator of pairs of pieces of CAD's elementary surfaces — planes, discs and annuli, cylinders
// (tubes), cones (with or without their apex), spheres (with or without a pole) and tori — at
// model sizes (10–400 units) and tolerances 1e-3 and 1e-6: the kind of data a peer library's
// intersection regression set holds (B-spline spheres, tubes and tori against planes and each
// other), built here so that the truth is known independently of the engine.
//
//   RevolvedPair generateRevolved(std::uint64_t seed);
//
// Every piece except the rectangle is a surface of revolution about the local z axis: a profile
// in the (ρ, z) half-plane — a segment (disc, cylinder, cone) or a circular arc (sphere: centre on
// the axis; torus: centre at ρ = R > r) — swept through an angle Δθ in [10°, 170°]. Its exact
// rational Bézier patch is the tensor product of the two rational quadratic arcs (Piegl & Tiller,
// The NURBS Book, §8.5): P_ij = (ρ_j cos-part_i, ρ_j sin-part_i, z_j), w_ij = wθ_i · wρ_j, with
// wθ = (1, cos(Δθ/2), 1) and the profile's own weights ((1, cos(Δφ/2), 1) for an arc; a segment
// is degree 1, or degree 2 with its midpoint when the draw elevates it). A profile end on the axis
// (ρ = 0: a sphere's pole, a cone's apex, a disc's centre) makes a collapsed edge.
//
// Truth, independent of the engine (no BezierPatch evaluation):
//   - point(α, β): the piece's own analytic parametrisation (angles and segment parameters, in
//     cos/sin), α, β in [0,1];
//   - signedDistance(x): the signed distance to the untrimmed surface in the meridian plane,
//     |x − c| − r for a sphere, hypot(ρ − R, z − zc) − r for a torus, the distance to the profile's
//     line for a segment; it is zero exactly on the surface;
//   - contains(x, slack): x's angle and profile parameter lie in the piece's ranges, widened by
//     `slack` model units.
// The intersection is sampled by sign changes of B's signed distance along a dense grid of A's
// analytic parametrisation (and A's along B's), each root found by bisection and kept when it
// lies in the other piece. That finds every transversal branch longer than the grid spacing;
// tangential contacts (double roots) are not sampled, so a result there is checked only for its
// vertices.
//
// Draws (all from one std::mt19937_64 seeded by the pair's seed):
//   - the two kinds, uniformly from the six;
//   - sizes: the model scale L log-uniform in [10, 400], radii and lengths fractions of L;
//   - coaxial pairs (35 %): both pieces about one axis, either touching along a circle in exact
//     arithmetic (20 %: a torus outside or inside a cylinder, a torus resting on a disc, a sphere
//     in a cylinder of its radius, a sphere inscribed in a cone; the contact inside B's profile
//     range or on its end, where a CAD blend meets its face) or B shifted along the axis (15 %);
//   - otherwise placement: B is turned so that its normal at a random point q makes an angle γ
//     with A's normal at a random point p (γ = 0 with no offset — touching at p — in 15 % of
//     these, γ below 0.05 rad in 15 %, uniform in [0, π] in the rest), spun about that normal,
//     and moved so that q lies at p plus an offset
//     along A's normal (below 10 tol in 10 % of the pairs, up to 0.3 L in 20 %, up to 0.05 L in
//     the rest);
//   - orientation: in 30 % of the pairs both pieces stay axis-aligned (their axes along x, y or z,
//     B's placement rounded to the nearest axis permutation), the rest turned by a random rotation;
//   - variants of each net: exact degree elevation by 1–2 in either direction, a Möbius
//     reparametrisation (w_ij *= λ^i μ^j), transposition and reversal of the parameters;
//   - the tolerance: 1e-3 or 1e-6 (absolute, model units).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "support/adversarial.hpp"

namespace zonotrace::testing {

enum class RevolvedKind { Rectangle, Disc, Cylinder, Cone, Sphere, Torus };

inline const char* revolvedKindName(RevolvedKind k) {
  switch (k) {
    case RevolvedKind::Rectangle: return "plane";
    case RevolvedKind::Disc: return "disc";
    case RevolvedKind::Cylinder: return "cylinder";
    case RevolvedKind::Cone: return "cone";
    case RevolvedKind::Sphere: return "sphere";
    case RevolvedKind::Torus: return "torus";
  }
  return "?";
}

/// One piece: its analytic form in a local frame, and the frame (x = R·local + t).
struct RevolvedPiece {
  RevolvedKind kind = RevolvedKind::Rectangle;
  // Rectangle: local centre 0, half sizes hx, hy in the local xy plane.
  double hx = 1, hy = 1;
  // Surfaces of revolution: angles θ0 + Δθ about local z; the profile in the (ρ, z) half-plane.
  double theta0 = 0, dTheta = 1;
  bool arcProfile = false;
  double rho0 = 0, z0 = 0, rho1 = 1, z1 = 0;      ///< segment profile ends
  double R = 0, zc = 0, r = 1, phi0 = 0, dPhi = 1;  ///< arc profile: centre (R, zc), radius r
  int segmentDegree = 1;                            ///< 1, or 2 (the segment written at degree 2)
  adv_detail::Rigid frame;

  std::array<double, 2> profileAt(double beta) const {
    if (arcProfile) {
      const double phi = phi0 + beta * dPhi;
      return {R + r * std::cos(phi), zc + r * std::sin(phi)};
    }
    return {rho0 + beta * (rho1 - rho0), z0 + beta * (z1 - z0)};
  }
  Vec3 localPoint(double alpha, double beta) const {
    if (kind == RevolvedKind::Rectangle) return {(2 * alpha - 1) * hx, (2 * beta - 1) * hy, 0};
    const double th = theta0 + alpha * dTheta;
    const auto q = profileAt(beta);
    return {q[0] * std::cos(th), q[0] * std::sin(th), q[1]};
  }
  /// The analytic parametrisation, α, β in [0,1] (not the Bézier parameters).
  Vec3 point(double alpha, double beta) const { return frame.point(localPoint(alpha, beta)); }

  Vec3 toLocal(const Vec3& x) const {
    const Vec3 d = adv_detail::sub(x, frame.t);
    Vec3 l{};
    for (int i = 0; i < 3; ++i) l[i] = frame.R[0][i] * d[0] + frame.R[1][i] * d[1] + frame.R[2][i] * d[2];
    return l;
  }

  /// Signed distance to the untrimmed surface (exact on it; |·| is the distance near it).
  double signedDistance(const Vec3& x) const {
    const Vec3 l = toLocal(x);
    if (kind == RevolvedKind::Rectangle) return l[2];
    const double rho = std::hypot(l[0], l[1]), z = l[2];
    if (arcProfile) return std::hypot(rho - R, z - zc) - r;
    const double ex = rho1 - rho0, ez = z1 - z0, len = std::hypot(ex, ez);
    return ((rho - rho0) * ez - (z - z0) * ex) / len;
  }

  /// x lies within the piece's parameter ranges, widened by `slack` (model units).
  bool contains(const Vec3& x, double slack) const {
    const Vec3 l = toLocal(x);
    if (kind == RevolvedKind::Rectangle) return std::fabs(l[0]) <= hx + slack && std::fabs(l[1]) <= hy + slack;
    const double rho = std::hypot(l[0], l[1]), z = l[2];
    // Angle about the axis, measured from the middle of the complement of [θ0, θ0 + Δθ].
    auto inRange = [](double angle, double a0, double span, double slackAngle) {
      const double gap = 2 * adv_detail::kPi - span;
      double d = std::fmod(angle - a0 + 0.5 * gap, 2 * adv_detail::kPi);
      if (d < 0) d += 2 * adv_detail::kPi;
      d -= 0.5 * gap;
      return d >= -slackAngle && d <= span + slackAngle;
    };
    if (rho > slack && !inRange(std::atan2(l[1], l[0]), theta0, dTheta, slack / rho)) return false;
    if (arcProfile) {
      const double dr = rho - R, dz = z - zc;
      if (std::hypot(dr, dz) < slack) return true;
      return inRange(std::atan2(dz, dr), phi0, dPhi, slack / r);
    }
    const double ex = rho1 - rho0, ez = z1 - z0, len2 = ex * ex + ez * ez;
    const double t = ((rho - rho0) * ex + (z - z0) * ez) / len2;
    const double s = slack / std::sqrt(len2);
    return t >= -s && t <= 1 + s;
  }

  /// The exact rational Bézier net (before the variants).
  adv_detail::Net net() const {
    using namespace adv_detail;
    Net n;
    if (kind == RevolvedKind::Rectangle) {
      n = bilinear(frame.point({-hx, -hy, 0}), frame.point({-hx, hy, 0}), frame.point({hx, -hy, 0}),
                   frame.point({hx, hy, 0}));
      return n;
    }
    // Angular arc: (cos θ0, sin θ0), (cos m, sin m)/cos(Δθ/2), (cos θ1, sin θ1); weights 1, cos, 1.
    const double ch = std::cos(0.5 * dTheta), m = theta0 + 0.5 * dTheta;
    const std::array<std::array<double, 2>, 3> C{{{std::cos(theta0), std::sin(theta0)},
                                                  {std::cos(m) / ch, std::sin(m) / ch},
                                                  {std::cos(theta0 + dTheta), std::sin(theta0 + dTheta)}}};
    const std::array<double, 3> wC{1, ch, 1};
    std::vector<std::array<double, 2>> Q;
    std::vector<double> wQ;
    if (arcProfile) {
      const double cp = std::cos(0.5 * dPhi), mp = phi0 + 0.5 * dPhi;
      Q = {{R + r * std::cos(phi0), zc + r * std::sin(phi0)},
           {R + r * std::cos(mp) / cp, zc + r * std::sin(mp) / cp},
           {R + r * std::cos(phi0 + dPhi), zc + r * std::sin(phi0 + dPhi)}};
      wQ = {1, cp, 1};
    } else if (segmentDegree == 2) {
      Q = {{rho0, z0}, {0.5 * (rho0 + rho1), 0.5 * (z0 + z1)}, {rho1, z1}};
      wQ = {1, 1, 1};
    } else {
      Q = {{rho0, z0}, {rho1, z1}};
      wQ = {1, 1};
    }
    n.p = 2;
    n.q = static_cast<int>(Q.size()) - 1;
    for (int i = 0; i <= n.p; ++i)
      for (int j = 0; j <= n.q; ++j) {
        const auto& c = C[static_cast<std::size_t>(i)];
        const auto& q = Q[static_cast<std::size_t>(j)];
        n.P.push_back(frame.point({q[0] * c[0], q[0] * c[1], q[1]}));
        n.W.push_back(wC[static_cast<std::size_t>(i)] * wQ[static_cast<std::size_t>(j)]);
      }
    return n;
  }

  /// Unit normal of the analytic parametrisation at (α, β), by central differences of point()
  /// (used only to place the pieces, not to judge the engine).
  Vec3 normalAt(double alpha, double beta) const {
    using namespace adv_detail;
    const double h = 1e-5;
    const Vec3 du = sub(point(alpha + h, beta), point(alpha - h, beta));
    const Vec3 dv = sub(point(alpha, beta + h), point(alpha, beta - h));
    return unit(cross(du, dv));
  }

  std::string describe() const {
    using adv_detail::fmt;
    std::string s = revolvedKindName(kind);
    if (kind == RevolvedKind::Rectangle) return s + " " + fmt("%.4g", 2 * hx) + "x" + fmt("%.4g", 2 * hy);
    s += " dθ " + fmt("%.3g", dTheta);
    if (arcProfile)
      s += " R " + fmt("%.4g", R) + " r " + fmt("%.4g", r) + " φ0 " + fmt("%.3g", phi0) + " dφ " + fmt("%.3g", dPhi);
    else
      s += " (" + fmt("%.4g", rho0) + "," + fmt("%.4g", z0) + ")-(" + fmt("%.4g", rho1) + "," + fmt("%.4g", z1) +
           ") deg " + std::to_string(segmentDegree);
    return s;
  }
};

struct RevolvedPair {
  std::uint64_t seed = 0;
  RevolvedPiece pieceA, pieceB;
  BezierPatch a, b;
  double tolerance = 1e-6;
  double scale = 1;   ///< L, model units
  /// The pieces touch exactly (at a point, or along a circle or a ruling): one rounding of the
  /// nets can turn the contact into two crossing curves a rounding apart, so how many curves the
  /// output has there is not decided by the truth.
  bool touching = false;
  std::string description;
};

namespace rev_detail {

inline RevolvedPiece randomPiece(adv_detail::Rng& rng, RevolvedKind kind, double L) {
  using adv_detail::kPi;
  RevolvedPiece p;
  p.kind = kind;
  p.theta0 = rng.uni(-kPi, kPi);
  p.dTheta = rng.uni(10, 170) * kPi / 180;
  switch (kind) {
    case RevolvedKind::Rectangle:
      p.hx = rng.uni(0.2, 1.0) * L;
      p.hy = rng.uni(0.2, 1.0) * L;
      break;
    case RevolvedKind::Disc: {
      const double outer = rng.uni(0.2, 1.0) * L;
      p.rho0 = rng.coin(0.4) ? 0.0 : rng.uni(0.05, 0.7) * outer;
      p.rho1 = outer;
      p.z0 = p.z1 = 0;
      break;
    }
    case RevolvedKind::Cylinder: {
      const double r = rng.uni(0.05, 0.5) * L, h = rng.uni(0.2, 1.0) * L;
      p.rho0 = p.rho1 = r;
      p.z0 = -0.5 * h;
      p.z1 = 0.5 * h;
      break;
    }
    case RevolvedKind::Cone: {
      const double h = rng.uni(0.2, 1.0) * L, half = rng.uni(10, 60) * kPi / 180;
      const double t0 = rng.coin(0.4) ? 0.0 : rng.uni(0.1, 0.6);
      p.rho0 = t0 * h * std::tan(half);
      p.z0 = t0 * h;
      p.rho1 = h * std::tan(half);
      p.z1 = h;
      break;
    }
    case RevolvedKind::Sphere: {
      p.arcProfile = true;
      p.R = 0;
      p.r = rng.uni(0.1, 0.6) * L;
      p.zc = 0;
      // Latitudes in [-90°, 90°]; 40 % of the pieces reach a pole.
      const double span = rng.uni(20, 170) * kPi / 180;
      if (rng.coin(0.4)) {
        p.phi0 = rng.coin() ? 0.5 * kPi - span : -0.5 * kPi;
      } else {
        p.phi0 = rng.uni(-0.5 * kPi, 0.5 * kPi - span);
      }
      p.dPhi = span;
      break;
    }
    case RevolvedKind::Torus: {
      p.arcProfile = true;
      p.R = rng.uni(0.2, 0.6) * L;
      p.r = rng.uni(0.1, 0.8) * p.R;
      p.zc = 0;
      p.phi0 = rng.uni(-kPi, kPi);
      p.dPhi = rng.uni(20, 170) * kPi / 180;
      break;
    }
  }
  if (kind != RevolvedKind::Rectangle && !p.arcProfile) p.segmentDegree = rng.coin(0.3) ? 2 : 1;
  return p;
}

/// Rodrigues' rotation about unit axis k with sine s and cosine c: I + s K + (1 − c) K², t = 0.
inline adv_detail::Rigid rodrigues(const Vec3& k, double s, double c) {
  adv_detail::Rigid m;
  const double K[3][3] = {{0, -k[2], k[1]}, {k[2], 0, -k[0]}, {-k[1], k[0], 0}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double kk = 0;
      for (int l = 0; l < 3; ++l) kk += K[i][l] * K[l][j];
      m.R[i][j] = (i == j ? 1.0 : 0.0) + s * K[i][j] + (1 - c) * kk;
    }
  return m;
}

/// Rotation taking unit a onto unit b (Rodrigues), as a Rigid with t = 0.
inline adv_detail::Rigid rotationOnto(const Vec3& a, const Vec3& b) {
  using namespace adv_detail;
  Rigid m;
  const Vec3 v = cross(a, b);
  const double c = dot(a, b), s = norm(v);
  if (s < 1e-12) {
    if (c > 0) return m;
    // Half turn about any axis perpendicular to a.
    const Vec3 k = unit(perpendicular(a));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m.R[i][j] = 2 * k[i] * k[j] - (i == j ? 1.0 : 0.0);
    return m;
  }
  return rodrigues(mul(v, 1 / s), s, c);
}

/// Rotation by `angle` about unit axis k.
inline adv_detail::Rigid rotationAbout(const Vec3& k, double angle) {
  return rodrigues(k, std::sin(angle), std::cos(angle));
}

inline adv_detail::Rigid compose(const adv_detail::Rigid& a, const adv_detail::Rigid& b) {  // a ∘ b
  adv_detail::Rigid m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      m.R[i][j] = 0;
      for (int l = 0; l < 3; ++l) m.R[i][j] += a.R[i][l] * b.R[l][j];
    }
  m.t = a.point(b.t);
  return m;
}

/// The signed permutation matrix nearest to R (rows: the largest entry of each, kept a rotation).
inline adv_detail::Rigid nearestAxisRotation(const adv_detail::Rigid& r) {
  adv_detail::Rigid m;
  std::array<int, 3> col{};
  std::array<bool, 3> used{};
  for (int i = 0; i < 3; ++i) {
    int best = -1;
    for (int j = 0; j < 3; ++j)
      if (!used[static_cast<std::size_t>(j)] && (best < 0 || std::fabs(r.R[i][j]) > std::fabs(r.R[i][best]))) best = j;
    used[static_cast<std::size_t>(best)] = true;
    col[static_cast<std::size_t>(i)] = best;
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m.R[i][j] = 0;
  for (int i = 0; i < 2; ++i) {
    const int j = col[static_cast<std::size_t>(i)];
    m.R[i][j] = r.R[i][j] < 0 ? -1.0 : 1.0;
  }
  // Third row = first × second keeps det = +1.
  for (int j = 0; j < 3; ++j) {
    const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
    m.R[2][j] = m.R[0][j1] * m.R[1][j2] - m.R[0][j2] * m.R[1][j1];
  }
  return m;
}

inline adv_detail::Net applyVariants(adv_detail::Rng& rng, adv_detail::Net n, std::string& d) {
  using namespace adv_detail;
  if (rng.coin(0.3)) {
    const int k = rng.integer(1, 2);
    for (int i = 0; i < k; ++i) n = elevateU(n);
    d += " +" + std::to_string(k) + "u";
  }
  if (rng.coin(0.3)) {
    const int k = rng.integer(1, 2);
    for (int i = 0; i < k; ++i) n = elevateV(n);
    d += " +" + std::to_string(k) + "v";
  }
  if (rng.coin(0.25)) {
    const double lambda = rng.logu(0.5, 2), mu = rng.logu(0.5, 2);
    n = moebius(n, lambda, mu);
    d += " moebius";
  }
  if (rng.coin(0.3)) {
    n = transpose(n);
    d += " T";
  }
  if (rng.coin(0.3)) {
    n = reverseU(n);
    d += " R";
  }
  return n;
}

}  // namespace rev_detail

/// Coaxial pieces touching along a circle (the contact of a fillet with its neighbours, a
/// sphere in a cylinder or a cone): A and B are redrawn about one axis so that, in exact
/// arithmetic, they are tangent along the circle; the contact lies inside both profile ranges or,
/// in half the draws, on the end of B's profile range (where a CAD blend meets its face).
/// Returns the description of the configuration.
inline std::string coaxialTangent(adv_detail::Rng& rng, double L, RevolvedPiece& A, RevolvedPiece& B) {
  using adv_detail::fmt;
  using adv_detail::kPi;
  const int config = rng.integer(0, 3);
  const bool onEdge = rng.coin();
  // B's arc profile over [phi0, phi0 + dPhi] holding the contact angle c inside or at one end.
  auto around = [&](RevolvedPiece& P, double c) {
    P.dPhi = rng.uni(30, 160) * kPi / 180;
    if (onEdge)
      P.phi0 = rng.coin() ? c : c - P.dPhi;
    else
      P.phi0 = c - rng.uni(0.2, 0.8) * P.dPhi;
  };
  A = RevolvedPiece{};
  B = RevolvedPiece{};
  A.theta0 = rng.uni(-kPi, kPi);
  A.dTheta = rng.uni(30, 170) * kPi / 180;
  B.theta0 = A.theta0 + rng.uni(-0.3, 0.3) * A.dTheta;
  B.dTheta = rng.uni(30, 170) * kPi / 180;
  std::string d;
  switch (config) {
    case 0: {  // cylinder radius rc, torus outside (R = rc + r) or inside (R = rc - r)
      const double rc = rng.uni(0.2, 0.5) * L, h = rng.uni(0.4, 1.0) * L;
      A.kind = RevolvedKind::Cylinder;
      A.rho0 = A.rho1 = rc;
      A.z0 = -0.5 * h;
      A.z1 = 0.5 * h;
      B.kind = RevolvedKind::Torus;
      B.arcProfile = true;
      const bool outside = rng.coin();
      B.r = rng.uni(0.05, outside ? 0.4 : 0.45) * rc;
      B.R = outside ? rc + B.r : rc - B.r;
      B.zc = rng.uni(-0.3, 0.3) * h;
      around(B, outside ? kPi : 0.0);
      d = std::string("cylinder with a torus ") + (outside ? "outside" : "inside");
      break;
    }
    case 1: {  // disc z = 0, torus resting on it (zc = ±r)
      B.kind = RevolvedKind::Torus;
      B.arcProfile = true;
      B.R = rng.uni(0.2, 0.6) * L;
      B.r = rng.uni(0.1, 0.8) * B.R;
      const bool above = rng.coin();
      B.zc = above ? B.r : -B.r;
      around(B, above ? -0.5 * kPi : 0.5 * kPi);
      A.kind = RevolvedKind::Disc;
      A.rho0 = rng.coin(0.3) ? 0.0 : rng.uni(0.1, 0.8) * B.R;
      A.rho1 = B.R * rng.uni(1.1, 1.8);
      d = std::string("disc with a torus ") + (above ? "above" : "below");
      break;
    }
    case 2: {  // sphere rs, cylinder radius rs: the equator
      const double rs = rng.uni(0.1, 0.5) * L;
      B.kind = RevolvedKind::Sphere;
      B.arcProfile = true;
      B.r = rs;
      around(B, 0.0);
      B.phi0 = std::max(B.phi0, -0.5 * kPi);
      B.dPhi = std::min(B.dPhi, 0.5 * kPi - B.phi0);
      A.kind = RevolvedKind::Cylinder;
      A.rho0 = A.rho1 = rs;
      A.z0 = -rng.uni(0.1, 1.0) * rs;
      A.z1 = rng.uni(0.1, 1.0) * rs;
      d = "sphere in a cylinder of its radius";
      break;
    }
    default: {  // cone of half angle α, sphere inscribed: centre (0, zs), radius zs sin α
      const double alpha = rng.uni(15, 60) * kPi / 180, h = rng.uni(0.4, 1.0) * L;
      A.kind = RevolvedKind::Cone;
      const double t0 = rng.coin(0.4) ? 0.0 : rng.uni(0.05, 0.3);
      A.rho0 = t0 * h * std::tan(alpha);
      A.z0 = t0 * h;
      A.rho1 = h * std::tan(alpha);
      A.z1 = h;
      // The contact is at height zs cos²α: inside the cone's z range.
      const double zContact = rng.uni(std::max(t0, 0.1) + 0.1, 0.9) * h;
      const double zs = zContact / (std::cos(alpha) * std::cos(alpha));
      B.kind = RevolvedKind::Sphere;
      B.arcProfile = true;
      B.zc = zs;
      B.r = zs * std::sin(alpha);
      around(B, -alpha);
      B.phi0 = std::max(B.phi0, -0.5 * kPi);
      B.dPhi = std::min(B.dPhi, 0.5 * kPi - B.phi0);
      d = "sphere in a cone of half angle " + fmt("%.3g", alpha);
      break;
    }
  }
  return "coaxial tangent: " + d + (onEdge ? ", contact on B's profile end" : ", contact inside");
}

/// Pair `seed` (deterministic).
inline RevolvedPair generateRevolved(std::uint64_t seed) {
  using namespace adv_detail;
  using namespace rev_detail;
  Rng rng(splitmix64(seed ^ 0x5EB0'17EDull));
  RevolvedPair out;
  out.seed = seed;
  constexpr std::array<RevolvedKind, 6> kinds{RevolvedKind::Rectangle, RevolvedKind::Disc,   RevolvedKind::Cylinder,
                                              RevolvedKind::Cone,      RevolvedKind::Sphere, RevolvedKind::Torus};
  const RevolvedKind ka = kinds[static_cast<std::size_t>(rng.integer(0, 5))];
  const RevolvedKind kb = kinds[static_cast<std::size_t>(rng.integer(0, 5))];
  const double L = rng.logu(10, 400);
  out.scale = L;
  out.tolerance = rng.coin() ? 1e-3 : 1e-6;
  const bool axisAligned = rng.coin(0.3);

  RevolvedPiece A = randomPiece(rng, ka, L), B = randomPiece(rng, kb, L);
  if (!axisAligned) {
    A.frame = Rigid::random(rng);
    A.frame.t = {rng.uni(-L, L), rng.uni(-L, L), rng.uni(-L, L)};
  } else {
    A.frame.t = {rng.uni(-L, L), rng.uni(-L, L), rng.uni(-L, L)};
  }
  std::string d = "revolved seed " + std::to_string(seed) + ": L " + fmt("%.4g", L) + " tol " +
                  fmt("%.0e", out.tolerance) + (axisAligned ? " axis-aligned" : " rotated");
  // The nets with their variants, A and B swapped at random: the pair.
  const auto finish = [&](RevolvedPiece& pa, RevolvedPiece& pb) {
    d += "; A " + pa.describe();
    Net na = applyVariants(rng, pa.net(), d);
    d += "; B " + pb.describe();
    Net nb = applyVariants(rng, pb.net(), d);
    if (rng.coin()) {
      std::swap(pa, pb);
      std::swap(na, nb);
      d += "; swapped";
    }
    out.pieceA = pa;
    out.pieceB = pb;
    out.a = BezierPatch(na.p, na.q, na.P, na.W, "a");
    out.b = BezierPatch(nb.p, nb.q, nb.P, nb.W, "b");
    out.description = d;
    return out;
  };
  const double mode = rng.u01();
  if (mode < 0.35) {
    // Coaxial: both pieces about A's axis (B shifted along it, or touching A along a circle).
    const Rigid frame = A.frame;
    if (mode < 0.2) {
      out.touching = true;
      d += " " + coaxialTangent(rng, L, A, B);
      A.frame = B.frame = frame;
    } else {
      if (A.kind == RevolvedKind::Rectangle) A = randomPiece(rng, RevolvedKind::Disc, L);
      if (B.kind == RevolvedKind::Rectangle) B = randomPiece(rng, RevolvedKind::Disc, L);
      A.frame = B.frame = frame;
      const double shift = rng.uni(-0.3, 0.3) * L;
      B.frame.t = add(frame.t, frame.dir({0, 0, shift}));
      d += " coaxial, B shifted " + fmt("%.4g", shift);
    }
    return finish(A, B);
  }
  // B: its point q (local) with local normal nq goes to A's point p, normal at angle γ to A's.
  const double ap = rng.uni(0.15, 0.85), bp = rng.uni(0.15, 0.85);
  const double aq = rng.uni(0.15, 0.85), bq = rng.uni(0.15, 0.85);
  const Vec3 p = A.point(ap, bp), np = A.normalAt(ap, bp);
  const Vec3 qLocal = B.localPoint(aq, bq);
  const Vec3 nqLocal = B.normalAt(aq, bq);  // B.frame is the identity here
  // Touching at p exactly (γ = 0, no offset) in 15 % of these pairs, nearly in 15 %.
  // (Two planar pieces touching would be coplanar: an overlap, which this generator does not judge.)
  const bool planar = (A.kind == RevolvedKind::Rectangle || A.kind == RevolvedKind::Disc) &&
                      (B.kind == RevolvedKind::Rectangle || B.kind == RevolvedKind::Disc);
  const double touch = planar ? 1.0 : rng.u01();
  const double gamma = touch < 0.15 ? 0.0 : (touch < 0.3 ? rng.uni(0, 0.05) : rng.uni(0, kPi));
  out.touching = touch < 0.15;
  const Vec3 axis = unit(cross(np, perpendicular(np)));
  const Vec3 target = rotationAbout(unit(cross(np, axis)), gamma).dir(np);
  Rigid rot = compose(rotationAbout(target, rng.uni(-kPi, kPi)), rotationOnto(nqLocal, target));
  if (axisAligned) rot = nearestAxisRotation(rot);
  const double draw = rng.u01();
  const double offset = touch < 0.15 ? 0.0
                        : draw < 0.1   ? rng.uni(-10, 10) * out.tolerance
                        : draw < 0.3 ? rng.uni(-0.3, 0.3) * L
                                     : rng.uni(-0.05, 0.05) * L;
  const Vec3 at = add(p, mul(np, offset));
  rot.t = sub(at, rot.dir(qLocal));
  if (axisAligned) {
    // Keep the placement on a coarse grid of the scale too (axis-aligned and "round" numbers).
    for (double& c : rot.t) c = std::round(c / (L / 64)) * (L / 64);
  }
  B.frame = rot;

  d += " γ " + fmt("%.3g", gamma) + " offset " + fmt("%.4g", offset);
  return finish(A, B);
}

/// Points of the true intersection: roots of B's signed distance along the n×n grid lines of A's
/// analytic parametrisation (bisection to the last bit) that lie in B, and the same with A and B
/// swapped.
inline std::vector<Vec3> sampleRevolvedIntersection(const RevolvedPair& pr, int n = 200) {
  std::vector<Vec3> out;
  auto oneWay = [&](const RevolvedPiece& X, const RevolvedPiece& Y) {
    std::vector<double> f(static_cast<std::size_t>((n + 1) * (n + 1)));
    auto at = [&](int i, int j) -> double& { return f[static_cast<std::size_t>(i * (n + 1) + j)]; };
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j) at(i, j) = Y.signedDistance(X.point(double(i) / n, double(j) / n));
    auto root = [&](double a0, double b0, double a1, double b1, double f0) {
      double lo = 0, hi = 1;
      for (int k = 0; k < 60; ++k) {
        const double m = 0.5 * (lo + hi);
        const double fm = Y.signedDistance(X.point(a0 + m * (a1 - a0), b0 + m * (b1 - b0)));
        if ((fm < 0) == (f0 < 0))
          lo = m;
        else
          hi = m;
      }
      const double m = 0.5 * (lo + hi);
      const Vec3 x = X.point(a0 + m * (a1 - a0), b0 + m * (b1 - b0));
      if (Y.contains(x, 0)) out.push_back(x);
    };
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j) {
        const double f0 = at(i, j);
        if (i < n && (f0 < 0) != (at(i + 1, j) < 0))
          root(double(i) / n, double(j) / n, double(i + 1) / n, double(j) / n, f0);
        if (j < n && (f0 < 0) != (at(i, j + 1) < 0))
          root(double(i) / n, double(j) / n, double(i) / n, double(j + 1) / n, f0);
      }
  };
  oneWay(pr.pieceA, pr.pieceB);
  oneWay(pr.pieceB, pr.pieceA);
  return out;
}

inline nlohmann::json toCaseJson(const RevolvedPair& pr, const std::string& note = "") {
  nlohmann::json j;
  j["name"] = "revolved-" + std::to_string(pr.seed);
  j["description"] = "Revolved-pieces generator (tests/support/revolved.hpp) " + pr.description +
                     (note.empty() ? "" : ". " + note);
  j["tolerance"] = pr.tolerance;
  j["a"] = patchJson(pr.a);
  j["b"] = patchJson(pr.b);
  return j;
}

}  // namespace zonotrace::testing
