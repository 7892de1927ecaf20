#pragma once
// Adversarial patch pairs with EXACT known truth (header-only, test support).
//
//   AdversarialPair generate(Family f, std::uint64_t seed);
//
// Deterministic: the only randomness is a std::mt19937_64 seeded from (family, seed), turned into
// doubles by bit manipulation (no std::*_distribution, whose output is implementation-defined).
// Nothing here calls the engine's evaluators or solvers; BezierPatch is only the output container.
//
// The truth is a list of components (closed loop / open curve / point), each an exact geometric
// primitive — a straight segment or a circular arc (a full circle for loops) — with an exact
// point-to-component distance and 2000 dense samples. Every family is built so that its
// intersection is exactly a union of such primitives:
//
// Height-field families (a–d). In a local frame, patch H is the height field z = f(x, y) over the
// rectangle x = X0 + Wx u, y = Y0 + Wy v, (u,v) in [0,1]^2, with f a polynomial of total degree <= 4.
// Substituting the affine x(u), y(v) gives f as a polynomial sum a_kl u^k v^l (k <= n, l <= m), and
// the standard power-to-Bernstein conversion
//     b_ij = sum_{k<=i, l<=j} C(i,k)/C(n,k) * C(j,l)/C(m,l) * a_kl
// gives the control points P_ij = (X0 + Wx i/n, Y0 + Wy j/m, b_ij) of a polynomial patch of degree
// (n, m) that equals the graph exactly (x and y are affine in u, v, so their Bernstein coefficients
// are the equally spaced values). The other patch P is the plane z = 0 over a strictly larger
// rectangle (bilinear). H ∩ P is {(x, y, 0) : f(x, y) = 0, (x, y) in H's rectangle}. With
//     L(x,y) = nL·((x,y) - p) - d     (signed distance to a line, |nL| = 1),
//     Q(x,y) = |(x,y) - c|^2 - r^2    (zero on the circle of centre c, radius r),
// the families are
//   a. loop beside a line:   f = A·L·Q, the line at distance r + gap from c (so `gap` from the
//      circle); truth = the line clipped to the rectangle (open segment) + the circle (closed loop,
//      kept fully inside the rectangle). |∇f| on the circle = 2 A r |L| >= 2 A r gap; on the line
//      |∇f| = A |Q| >= A gap (2r + gap): the minimum crossing angle is atan(2 |A| r gap).
//   b. two close parallel lines: f = A·L1·L2, L2 = L1 - sep; two open segments `sep` apart in 3D;
//      |∇f| = A sep on both: angle atan(|A| sep).
//   c. two close loops: f = A·Q1·Q2, |c1 - c2| = r1 + r2 + gap; on circle 1 |∇f| = 2 A r1 |Q2| >=
//      2 A r1 gap (2 r2 + gap) (and symmetrically).
//   d. tiny loop: f = A·Q, |∇f| = 2 A r on the circle.
//   A is chosen from a target minimum crossing angle in [1e-2, 1] rad (log-uniform); if the surface
//   would be steeper than kMaxSlope anywhere on the rectangle, the rectangle is shrunk (down to what
//   the components need), then A is capped (minCrossingAngle records the resulting angle).
//   The zero sets are disjoint, transversal curves, so the truth is exactly the listed primitives.
//
// Collapsed-edge families (e).
//   e1 (SpherePole). The rational biquadratic octant of the sphere |x| = R (a surface of revolution):
//      P_ij = R (rho_i X_j, rho_i Y_j, z_i), w_ij = a_i b_j with the quarter circles
//      (rho, z)_i = (0,1), (1,1), (1,0), a = (1, √2/2, 1) (meridian, pole to equator) and
//      (X, Y)_j = (1,0), (1,1), (0,1), b = (1, √2/2, 1) (longitude 0 to 90°). The u = 0 edge is the
//      pole (all three control points (0,0,R)). It covers exactly {|x| = R, x, y, z >= 0}.
//      The plane passes through the pole N = (0,0,R) with unit normal n = cos α e_z + sin α m,
//      m horizontal, m ⊥ t = (cos φ, sin φ, 0), φ in (0.12, π/2 - 0.12): the plane meets the sphere
//      in the circle of centre R cos α n, radius R sin α, which passes through N with tangent t
//      (into the octant). The angle between the surfaces along that circle is α (the sphere normal
//      x/R makes the constant angle arccos(n·x/R) = arccos(cos α) with n). Truth: the circle
//      restricted to x, y, z >= 0; each constraint is a + b cos θ + c sin θ >= 0 on the circle, solved
//      in closed form; the arcs between consecutive roots whose midpoint satisfies all three are
//      the open components. Exactly one of them starts at the pole.
//   e2 (ConeApex). A cone over a base Bézier curve C0(u) (degree 1 or 2) with apex K:
//      degree (p, 1): P_i0 = B_i, P_i1 = K; degree (p, 2): P_i0 = B_i, P_i1 = (B_i + K)/2, P_i2 = K.
//      Both equal S(u,v) = (1 - v) C0(u) + v K (for q = 2: (1-v)^2 + v(1-v) = 1 - v), so the v = 1 edge
//      is the apex (one control point) and the rulings are straight. With p = q = 1 it is a flat
//      triangle. A plane through K with normal n ⊥ C0(u*) - K contains the ruling at u*, and meets
//      the cone exactly in the rulings u_k with g(u_k) = n·(C0(u_k) - K) = 0 (g has degree p; the
//      second root of the quadratic is g0/(a u*), a = g0 - 2 g1 + g2). n is chosen at angle θ from the
//      cone's normal N = (C0(u*) - K) × C0'(u*) along that ruling (θ in [1e-2, 1.2]); a second root
//      too close to u* (near tangency) or to the domain edge is rejected. Truth: the segments
//      K–C0(u_k), u_k in [0,1]; two of them meet at the apex (then components are not separated).
//   The plane patch is a bilinear square in that plane, randomly offset and rotated, large enough
//   to contain the whole truth with margin.
//
// Variants applied to every family at random (all keep the 3D truth exactly):
//   - exact degree elevation of either patch by 1–3 in either direction (homogeneous coordinates:
//     Q_i = (i/(p+1)) H_{i-1} + (1 - i/(p+1)) H_i);
//   - rational Möbius reparametrisation w_ij *= λ^i μ^j, λ, μ in [0.5, 2] (the homogeneous
//     polynomial times a constant after u -> λu/((1-u) + λu): same surface, other parameters);
//   - transposing / reversing the parametrisation (moves the collapsed edge);
//   - a random rigid motion (uniform rotation + translation) of both patches and of the truth
//     (vs axis-aligned, untransformed);
//   - swapping A and B.
// Height-field families also draw (30%) lines / centre lines exactly along a parameter axis.
// Positions are random reals (non-dyadic) relative to any leaf grid.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/oracle.hpp"
#include "zonotrace/patch/bezier_patch.hpp"

namespace zonotrace::testing {

enum class Family {
  LoopBesideLine, ParallelCurves, TwoLoops, TinyLoop, SpherePole, ConeApex,
  // Tangential: the height field touches the plane along a curve (f = A·ℓ², A·ℓ²·Q, A·Q²).
  TangentLine, TangentLineLoop, TangentCircle
};
/// The transversal families (the 1000-pair property test) and the touching ones (their own test:
/// a tangential curve is certified by the second-order band, which costs more per pair).
inline constexpr std::array<Family, 6> kAllFamilies{Family::LoopBesideLine, Family::ParallelCurves,
                                                    Family::TwoLoops,       Family::TinyLoop,
                                                    Family::SpherePole,     Family::ConeApex};
inline constexpr std::array<Family, 3> kTangentFamilies{Family::TangentLine, Family::TangentLineLoop,
                                                        Family::TangentCircle};
inline constexpr std::array<Family, 9> kEveryFamily{
    Family::LoopBesideLine, Family::ParallelCurves, Family::TwoLoops,        Family::TinyLoop,     Family::SpherePole,
    Family::ConeApex,       Family::TangentLine,    Family::TangentLineLoop, Family::TangentCircle};

inline const char* familyName(Family f) {
  switch (f) {
    case Family::LoopBesideLine: return "loop-line";
    case Family::ParallelCurves: return "parallel";
    case Family::TwoLoops: return "two-loops";
    case Family::TinyLoop: return "tiny-loop";
    case Family::SpherePole: return "sphere-pole";
    case Family::ConeApex: return "cone-apex";
    case Family::TangentLine: return "tangent-line";
    case Family::TangentLineLoop: return "tangent-loop";
    case Family::TangentCircle: return "tangent-circle";
  }
  return "?";
}

inline std::optional<Family> familyFromName(std::string_view s) {
  for (Family f : kEveryFamily)
    if (s == familyName(f)) return f;
  return std::nullopt;
}

namespace adv_detail {
constexpr double kPi = 3.14159265358979323846;
inline Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 mul(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 unit(const Vec3& a) { return mul(a, 1.0 / norm(a)); }
/// Some unit vector perpendicular to unit n.
inline Vec3 perpendicular(const Vec3& n) {
  const Vec3 t = std::fabs(n[0]) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  return unit(cross(n, t));
}

inline double binom(int n, int k) {
  double c = 1;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

/// Deterministic random numbers (mt19937_64 + explicit conversions).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  double u01() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }
  double uni(double a, double b) { return a + (b - a) * u01(); }
  double logu(double a, double b) { return std::exp(uni(std::log(a), std::log(b))); }
  bool coin(double p = 0.5) { return u01() < p; }
  int integer(int lo, int hi) { return lo + static_cast<int>(g_() % static_cast<std::uint64_t>(hi - lo + 1)); }
  double normal() {
    const double a = std::max(u01(), 1e-300), b = u01();
    return std::sqrt(-2 * std::log(a)) * std::cos(2 * kPi * b);
  }

 private:
  std::mt19937_64 g_;
};

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// A control net (row-major, u outer), weights empty = polynomial.
struct Net {
  int p = 1, q = 1;
  std::vector<Vec3> P;
  std::vector<double> W;
  std::size_t idx(int i, int j) const { return static_cast<std::size_t>(i * (q + 1) + j); }
  double w(int i, int j) const { return W.empty() ? 1.0 : W[idx(i, j)]; }
};

/// Exact degree elevation by one in u (homogeneous coordinates).
inline Net elevateU(const Net& a) {
  Net b;
  b.p = a.p + 1;
  b.q = a.q;
  b.P.resize(static_cast<std::size_t>((b.p + 1) * (b.q + 1)));
  if (!a.W.empty()) b.W.resize(b.P.size());
  for (int i = 0; i <= b.p; ++i)
    for (int j = 0; j <= b.q; ++j) {
      const double s = static_cast<double>(i) / b.p;  // weight of H_{i-1}
      double hw = 0;
      Vec3 hp{0, 0, 0};
      if (i >= 1) {
        hw += s * a.w(i - 1, j);
        hp = add(hp, mul(a.P[a.idx(i - 1, j)], s * a.w(i - 1, j)));
      }
      if (i <= a.p) {
        hw += (1 - s) * a.w(i, j);
        hp = add(hp, mul(a.P[a.idx(i, j)], (1 - s) * a.w(i, j)));
      }
      b.P[b.idx(i, j)] = mul(hp, 1.0 / hw);
      if (!b.W.empty()) b.W[b.idx(i, j)] = hw;
    }
  return b;
}
inline Net transpose(const Net& a) {
  Net b;
  b.p = a.q;
  b.q = a.p;
  b.P.resize(a.P.size());
  if (!a.W.empty()) b.W.resize(a.W.size());
  for (int i = 0; i <= a.p; ++i)
    for (int j = 0; j <= a.q; ++j) {
      b.P[b.idx(j, i)] = a.P[a.idx(i, j)];
      if (!a.W.empty()) b.W[b.idx(j, i)] = a.W[a.idx(i, j)];
    }
  return b;
}
inline Net elevateV(const Net& a) { return transpose(elevateU(transpose(a))); }
/// u -> 1 - u.
inline Net reverseU(const Net& a) {
  Net b = a;
  for (int i = 0; i <= a.p; ++i)
    for (int j = 0; j <= a.q; ++j) {
      b.P[b.idx(i, j)] = a.P[a.idx(a.p - i, j)];
      if (!a.W.empty()) b.W[b.idx(i, j)] = a.W[a.idx(a.p - i, j)];
    }
  return b;
}
/// Möbius reparametrisation: w_ij *= λ^i μ^j (same surface, other parametrisation).
inline Net moebius(const Net& a, double lambda, double mu) {
  Net b = a;
  b.W.resize(a.P.size());
  for (int i = 0; i <= a.p; ++i)
    for (int j = 0; j <= a.q; ++j) b.W[b.idx(i, j)] = a.w(i, j) * std::pow(lambda, i) * std::pow(mu, j);
  return b;
}

/// Rigid motion x -> R x + t.
struct Rigid {
  double R[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  Vec3 t{0, 0, 0};
  Vec3 dir(const Vec3& x) const {
    return {R[0][0] * x[0] + R[0][1] * x[1] + R[0][2] * x[2], R[1][0] * x[0] + R[1][1] * x[1] + R[1][2] * x[2],
            R[2][0] * x[0] + R[2][1] * x[1] + R[2][2] * x[2]};
  }
  Vec3 point(const Vec3& x) const { return add(dir(x), t); }
  static Rigid random(Rng& rng) {
    // Uniform rotation from a normalised Gaussian quaternion.
    double q[4];
    double n = 0;
    for (double& c : q) {
      c = rng.normal();
      n += c * c;
    }
    n = std::sqrt(n);
    const double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
    Rigid m;
    m.R[0][0] = 1 - 2 * (y * y + z * z);
    m.R[0][1] = 2 * (x * y - z * w);
    m.R[0][2] = 2 * (x * z + y * w);
    m.R[1][0] = 2 * (x * y + z * w);
    m.R[1][1] = 1 - 2 * (x * x + z * z);
    m.R[1][2] = 2 * (y * z - x * w);
    m.R[2][0] = 2 * (x * z - y * w);
    m.R[2][1] = 2 * (y * z + x * w);
    m.R[2][2] = 1 - 2 * (x * x + y * y);
    m.t = {rng.uni(-2, 2), rng.uni(-2, 2), rng.uni(-2, 2)};
    return m;
  }
};

/// Polynomial sum c_kl u^k v^l in the power basis.
struct Poly2 {
  int du = 0, dv = 0;
  std::vector<double> c{0.0};
  double at(int k, int l) const { return (k <= du && l <= dv) ? c[static_cast<std::size_t>(k * (dv + 1) + l)] : 0.0; }
  double& ref(int k, int l) { return c[static_cast<std::size_t>(k * (dv + 1) + l)]; }
  static Poly2 zero(int du, int dv) {
    Poly2 r;
    r.du = du;
    r.dv = dv;
    r.c.assign(static_cast<std::size_t>((du + 1) * (dv + 1)), 0.0);
    return r;
  }
  /// c0 + cu u + cv v
  static Poly2 affine(double c0, double cu, double cv) {
    Poly2 r = zero(1, 1);
    r.ref(0, 0) = c0;
    r.ref(1, 0) = cu;
    r.ref(0, 1) = cv;
    return r;
  }
  friend Poly2 operator*(const Poly2& a, const Poly2& b) {
    Poly2 r = zero(a.du + b.du, a.dv + b.dv);
    for (int k = 0; k <= a.du; ++k)
      for (int l = 0; l <= a.dv; ++l)
        for (int s = 0; s <= b.du; ++s)
          for (int t = 0; t <= b.dv; ++t) r.ref(k + s, l + t) += a.at(k, l) * b.at(s, t);
    return r;
  }
  friend Poly2 operator+(const Poly2& a, const Poly2& b) {
    Poly2 r = zero(std::max(a.du, b.du), std::max(a.dv, b.dv));
    for (int k = 0; k <= r.du; ++k)
      for (int l = 0; l <= r.dv; ++l) r.ref(k, l) = a.at(k, l) + b.at(k, l);
    return r;
  }
  friend Poly2 operator*(double s, const Poly2& a) {
    Poly2 r = a;
    for (double& x : r.c) x *= s;
    return r;
  }
  /// Effective degrees (trailing zero rows/columns dropped), at least 1.
  std::pair<int, int> degrees() const {
    int n = 1, m = 1;
    for (int k = 0; k <= du; ++k)
      for (int l = 0; l <= dv; ++l)
        if (at(k, l) != 0) {
          n = std::max(n, k);
          m = std::max(m, l);
        }
    return {n, m};
  }
};

/// The graph z = f over x = X0 + Wx u, y = Y0 + Wy v as an exact polynomial Bézier net.
inline Net heightField(const Poly2& f, double X0, double Wx, double Y0, double Wy) {
  const auto [n, m] = f.degrees();
  Net net;
  net.p = n;
  net.q = m;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= m; ++j) {
      double z = 0;
      for (int k = 0; k <= i; ++k)
        for (int l = 0; l <= j; ++l) z += binom(i, k) / binom(n, k) * binom(j, l) / binom(m, l) * f.at(k, l);
      net.P.push_back({X0 + Wx * i / n, Y0 + Wy * j / m, z});
    }
  return net;
}

inline Net bilinear(const Vec3& p00, const Vec3& p01, const Vec3& p10, const Vec3& p11) {
  Net n;
  n.p = n.q = 1;
  n.P = {p00, p01, p10, p11};
  return n;
}
}  // namespace adv_detail

/// One connected component of the true intersection, an exact primitive.
struct TruthComponent {
  enum class Kind { ClosedLoop, OpenCurve, Point };
  enum class Shape { Segment, Arc, Dot };
  Kind kind = Kind::OpenCurve;
  Shape shape = Shape::Segment;
  Vec3 p0{}, p1{};                              ///< Segment ends (Dot: p0)
  Vec3 center{}, e1{}, e2{};                    ///< Arc: center + radius (cos θ e1 + sin θ e2)
  double radius = 0, theta0 = 0, theta1 = 0;    ///<      θ in [theta0, theta1] (2π span for a loop)
  std::vector<Vec3> samples;                    ///< dense samples (2000), ends included

  /// The point at t in [0,1] (closed loop: t = 1 is t = 0).
  Vec3 at(double t) const {
    using namespace adv_detail;
    switch (shape) {
      case Shape::Segment: return add(p0, mul(sub(p1, p0), t));
      case Shape::Arc: {
        const double th = theta0 + t * (theta1 - theta0);
        return add(center, add(mul(e1, radius * std::cos(th)), mul(e2, radius * std::sin(th))));
      }
      case Shape::Dot: return p0;
    }
    return p0;
  }
  /// Exact Euclidean distance from x to the component.
  double distance(const Vec3& x) const {
    using namespace adv_detail;
    switch (shape) {
      case Shape::Segment: {
        const Vec3 d = sub(p1, p0);
        const double dd = dot(d, d);
        const double t = dd > 0 ? std::clamp(dot(sub(x, p0), d) / dd, 0.0, 1.0) : 0.0;
        return norm(sub(x, add(p0, mul(d, t))));
      }
      case Shape::Arc: {
        // Closest point of the full circle is at the polar angle of x's projection; the squared
        // distance grows with the angle difference, so off the arc the nearer end is closest.
        const Vec3 d = sub(x, center);
        const double x1 = dot(d, e1), x2 = dot(d, e2);
        const double h = dot(d, cross(e1, e2));
        const double rho = std::hypot(x1, x2);
        const double full = std::hypot(h, rho - radius);
        if (kind == Kind::ClosedLoop || rho == 0) {
          if (rho == 0 && kind != Kind::ClosedLoop) return std::min(norm(sub(x, at(0))), norm(sub(x, at(1))));
          return full;
        }
        double phi = std::atan2(x2, x1);
        phi = theta0 + std::fmod(phi - theta0 + 8 * kPi, 2 * kPi);
        if (phi <= theta1) return full;
        return std::min(norm(sub(x, at(0))), norm(sub(x, at(1))));
      }
      case Shape::Dot: return norm(sub(x, p0));
    }
    return 0;
  }
  double length() const {
    using namespace adv_detail;
    if (shape == Shape::Segment) return norm(sub(p1, p0));
    if (shape == Shape::Arc) return radius * (theta1 - theta0);
    return 0;
  }
  void resample(int n = 2000) {
    samples.clear();
    if (shape == Shape::Dot) {
      samples.push_back(p0);
      return;
    }
    for (int k = 0; k < n; ++k)
      samples.push_back(at(kind == Kind::ClosedLoop ? static_cast<double>(k) / n : static_cast<double>(k) / (n - 1)));
  }
  void transform(const adv_detail::Rigid& m) {
    p0 = m.point(p0);
    p1 = m.point(p1);
    center = m.point(center);
    e1 = m.dir(e1);
    e2 = m.dir(e2);
    resample();
  }
  static TruthComponent segment(const Vec3& a, const Vec3& b) {
    TruthComponent c;
    c.kind = Kind::OpenCurve;
    c.shape = Shape::Segment;
    c.p0 = a;
    c.p1 = b;
    c.resample();
    return c;
  }
  static TruthComponent arc(const Vec3& center, const Vec3& e1, const Vec3& e2, double r, double t0, double t1,
                            bool closed) {
    TruthComponent c;
    c.kind = closed ? Kind::ClosedLoop : Kind::OpenCurve;
    c.shape = Shape::Arc;
    c.center = center;
    c.e1 = e1;
    c.e2 = e2;
    c.radius = r;
    c.theta0 = t0;
    c.theta1 = closed ? t0 + 2 * adv_detail::kPi : t1;
    c.resample();
    return c;
  }
};

inline const char* kindName(TruthComponent::Kind k) {
  switch (k) {
    case TruthComponent::Kind::ClosedLoop: return "closed loop";
    case TruthComponent::Kind::OpenCurve: return "open curve";
    case TruthComponent::Kind::Point: return "point";
  }
  return "?";
}

struct AdversarialPair {
  Family family = Family::LoopBesideLine;
  std::uint64_t seed = 0;
  BezierPatch a, b;
  double tolerance = 1e-6;
  std::vector<TruthComponent> truth;
  double minCrossingAngle = 0;   ///< radians, smallest angle between the surfaces along the transversal truth
  /// Tangential families: near the touching truth the surfaces are ≥ κ·d² apart (d the distance
  /// from it), so a point within e of both surfaces lies within √(e/κ) of it; 0 for the others.
  double touchCurvature = 0;
  double separation = std::numeric_limits<double>::infinity();  ///< min distance between components
  std::string description;       ///< parameters and variants

  double distanceToTruth(const Vec3& x) const {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& c : truth) d = std::min(d, c.distance(x));
    return d;
  }
  int count(TruthComponent::Kind k) const {
    int n = 0;
    for (const auto& c : truth) n += c.kind == k;
    return n;
  }
  double length() const {
    double L = 0;
    for (const auto& c : truth) L += c.length();
    return L;
  }
};

namespace adv_detail {

/// Smallest distance between two different components: over dense samples of i, the exact distance
/// to j, refined by a ternary search around the best sample.
inline double componentSeparation(const std::vector<TruthComponent>& comps) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < comps.size(); ++i)
    for (std::size_t j = 0; j < comps.size(); ++j) {
      if (i == j) continue;
      const auto& ci = comps[i];
      const auto& cj = comps[j];
      const int n = static_cast<int>(ci.samples.size());
      int bk = 0;
      double bd = std::numeric_limits<double>::infinity();
      for (int k = 0; k < n; ++k) {
        const double d = cj.distance(ci.samples[static_cast<std::size_t>(k)]);
        if (d < bd) {
          bd = d;
          bk = k;
        }
      }
      if (n > 1) {
        const bool closed = ci.kind == TruthComponent::Kind::ClosedLoop;
        const double step = 1.0 / (closed ? n : n - 1);
        double lo = (bk - 1) * step, hi = (bk + 1) * step;
        if (!closed) {
          lo = std::max(lo, 0.0);
          hi = std::min(hi, 1.0);
        }
        for (int it = 0; it < 100; ++it) {
          const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
          if (cj.distance(ci.at(m1)) < cj.distance(ci.at(m2)))
            hi = m2;
          else
            lo = m1;
        }
        bd = std::min(bd, cj.distance(ci.at(0.5 * (lo + hi))));
      }
      best = std::min(best, bd);
    }
  return best;
}

inline std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

/// The plane z = 0 over a rectangle strictly containing [X0, X0+Wx] x [Y0, Y0+Wy].
inline Net planeAround(Rng& rng, double X0, double Wx, double Y0, double Wy) {
  const double W = std::max(Wx, Wy);
  const double x0 = X0 - rng.uni(0.05, 0.6) * W, x1 = X0 + Wx + rng.uni(0.05, 0.6) * W;
  const double y0 = Y0 - rng.uni(0.05, 0.6) * W, y1 = Y0 + Wy + rng.uni(0.05, 0.6) * W;
  return bilinear({x0, y0, 0}, {x0, y1, 0}, {x1, y0, 0}, {x1, y1, 0});
}

/// A bilinear square in the plane through `origin` with unit normal n, centred at `centre`
/// (in the plane), half side h, rotated by a random angle in the plane.
inline Net squareInPlane(Rng& rng, const Vec3& n, const Vec3& centre, double h) {
  const Vec3 f1 = perpendicular(n), f2 = cross(n, f1);
  const double g = rng.uni(0, 2 * kPi);
  const Vec3 a1 = add(mul(f1, std::cos(g)), mul(f2, std::sin(g)));
  const Vec3 a2 = add(mul(f1, -std::sin(g)), mul(f2, std::cos(g)));
  auto corner = [&](double s1, double s2) { return add(centre, add(mul(a1, s1 * h), mul(a2, s2 * h))); };
  return bilinear(corner(-1, -1), corner(-1, 1), corner(1, -1), corner(1, 1));
}

/// Liang–Barsky: the part of the line p + s d inside [x0,x1]x[y0,y1] (z = 0).
inline std::pair<Vec3, Vec3> clipLine(const Vec3& p, const Vec3& d, double x0, double x1, double y0, double y1) {
  double lo = -1e300, hi = 1e300;
  auto clip = [&](double pc, double dc, double a, double b) {
    if (dc == 0) return;
    double s0 = (a - pc) / dc, s1 = (b - pc) / dc;
    if (s0 > s1) std::swap(s0, s1);
    lo = std::max(lo, s0);
    hi = std::min(hi, s1);
  };
  clip(p[0], d[0], x0, x1);
  clip(p[1], d[1], y0, y1);
  return {add(p, mul(d, lo)), add(p, mul(d, hi))};
}

constexpr double kMaxSlope = 200.0;   ///< steepest height field slope allowed (|∇f|)

/// The rectangle of a height-field family: size W (shrinks), aspect and placement fractions fixed.
struct Rect {
  double ax, ay, fx, fy;   // Wx = W ax, Wy = W ay; the anchor point sits at fraction (fx, fy)
  double X0(double W, double anchorX) const { return anchorX - fx * W * ax; }
  double Y0(double W, double anchorY) const { return anchorY - fy * W * ay; }
  /// Largest distance from (px,py) to the rectangle's corners.
  double reach(double W, double anchorX, double anchorY, double px, double py) const {
    const double x0 = X0(W, anchorX), y0 = Y0(W, anchorY);
    double d = 0;
    for (double x : {x0, x0 + W * ax})
      for (double y : {y0, y0 + W * ay}) d = std::max(d, std::hypot(x - px, y - py));
    return d;
  }
  /// Smallest distance from the anchor to the rectangle's boundary.
  double margin(double W) const { return W * std::min({fx * ax, (1 - fx) * ax, fy * ay, (1 - fy) * ay}); }
};

}  // namespace adv_detail

/// Generates pair `seed` of family `f` (deterministic).
inline AdversarialPair generate(Family f, std::uint64_t seed) {
  using namespace adv_detail;
  Rng rng(splitmix64(seed ^ (0xA24BAED4963EE407ull * (static_cast<std::uint64_t>(f) + 1))));
  AdversarialPair out;
  out.family = f;
  out.seed = seed;
  const double tol = 1e-6;
  out.tolerance = tol;
  Net netA, netB;   // A: the "interesting" patch (height field / sphere / cone), B: the plane
  std::string d = std::string(familyName(f)) + " seed " + std::to_string(seed) + ":";

  if (f == Family::SpherePole) {
    const double R = rng.logu(0.3, 3.0);
    const double alpha = rng.logu(0.02, 1.2);
    const double phi = rng.uni(0.12, kPi / 2 - 0.12);
    const double sigma = rng.coin() ? 1.0 : -1.0;
    const double s = std::sqrt(0.5);
    const double rho[3] = {0, 1, 1}, zz[3] = {1, 1, 0}, aw[3] = {1, s, 1};
    const double X[3] = {1, 1, 0}, Y[3] = {0, 1, 1}, bw[3] = {1, s, 1};
    netA.p = netA.q = 2;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        netA.P.push_back({R * rho[i] * X[j], R * rho[i] * Y[j], R * zz[i]});
        netA.W.push_back(aw[i] * bw[j]);
      }
    const Vec3 t{std::cos(phi), std::sin(phi), 0};
    const Vec3 m = mul(Vec3{std::sin(phi), -std::cos(phi), 0}, sigma);
    const Vec3 n = add(Vec3{0, 0, std::cos(alpha)}, mul(m, std::sin(alpha)));
    const Vec3 c = mul(n, R * std::cos(alpha));
    const double r = R * std::sin(alpha);
    const Vec3 e1 = t, e2 = cross(n, e1);
    // Constraints x_k(θ) = c_k + r cos θ e1_k + r sin θ e2_k >= 0, k = 0,1,2.
    std::vector<double> roots{0.0};
    for (int k = 0; k < 3; ++k) {
      const double a0 = c[k], b0 = r * e1[k], c0 = r * e2[k];
      const double amp = std::hypot(b0, c0);
      if (amp > 0 && std::fabs(a0) <= amp) {
        const double base = std::atan2(c0, b0), w = std::acos(std::clamp(-a0 / amp, -1.0, 1.0));
        for (double th : {base + w, base - w}) roots.push_back(std::fmod(th + 8 * kPi, 2 * kPi));
      }
    }
    std::sort(roots.begin(), roots.end());
    roots.push_back(roots.front() + 2 * kPi);
    auto inside = [&](double th) {
      const Vec3 x = add(c, add(mul(e1, r * std::cos(th)), mul(e2, r * std::sin(th))));
      return x[0] > 0 && x[1] > 0 && x[2] > 0;
    };
    std::vector<std::pair<double, double>> arcs;
    for (std::size_t k = 0; k + 1 < roots.size(); ++k) {
      const double lo = roots[k], hi = roots[k + 1];
      if (hi - lo < 1e-9 || !inside(0.5 * (lo + hi))) continue;
      if (!arcs.empty() && std::fabs(arcs.back().second - lo) < 1e-15)
        arcs.back().second = hi;
      else
        arcs.push_back({lo, hi});
    }
    if (arcs.size() > 1 && std::fabs(arcs.back().second - 2 * kPi - arcs.front().first) < 1e-15) {
      arcs.front().first = arcs.back().first - 2 * kPi;
      arcs.pop_back();
    }
    for (const auto& [lo, hi] : arcs) out.truth.push_back(TruthComponent::arc(c, e1, e2, r, lo, hi, false));
    out.minCrossingAngle = alpha;
    const Vec3 off = mul(add(mul(perpendicular(n), rng.uni(-1, 1)), mul(cross(n, perpendicular(n)), rng.uni(-1, 1))),
                         0.07 * r);
    netB = squareInPlane(rng, n, add(c, off), r * rng.uni(1.25, 2.0));
    d += " R=" + fmt("%.6g", R) + " alpha=" + fmt("%.6g", alpha) + " phi=" + fmt("%.6g", phi) +
         " sigma=" + fmt("%+.0f", sigma) + " arcs=" + std::to_string(arcs.size());
  } else if (f == Family::ConeApex) {
    const double S = rng.logu(0.2, 3.0);
    int p = rng.integer(1, 2);
    const int q = rng.integer(1, 2);
    std::vector<Vec3> B;
    Vec3 K{};
    double ustar = 0, theta = 0;
    std::vector<double> us;
    Vec3 n{};
    for (int attempt = 0;; ++attempt) {
      if (attempt == 60) p = 1;   // a line base has one ruling in the plane: always acceptable
      B.clear();
      B.push_back(mul(Vec3{-1, rng.uni(-0.3, 0.3), rng.uni(-0.2, 0.2)}, S));
      if (p == 2) B.push_back(mul(Vec3{rng.uni(-0.3, 0.3), (rng.coin() ? 1 : -1) * rng.uni(0.4, 1.0), rng.uni(-0.3, 0.3)}, S));
      B.push_back(mul(Vec3{1, rng.uni(-0.3, 0.3), rng.uni(-0.2, 0.2)}, S));
      K = mul(Vec3{rng.uni(-0.5, 0.5), rng.uni(-0.5, 0.5), rng.uni(0.6, 1.5)}, S);
      auto C0 = [&](double u) {
        if (p == 1) return add(mul(B[0], 1 - u), mul(B[1], u));
        return add(add(mul(B[0], (1 - u) * (1 - u)), mul(B[1], 2 * u * (1 - u))), mul(B[2], u * u));
      };
      auto C0d = [&](double u) {
        if (p == 1) return sub(B[1], B[0]);
        return add(mul(sub(B[1], B[0]), 2 * (1 - u)), mul(sub(B[2], B[1]), 2 * u));
      };
      auto coneNormal = [&](double u) { return unit(cross(sub(C0(u), K), C0d(u))); };
      ustar = rng.uni(0.15, 0.85);
      theta = rng.logu(0.01, 1.2);
      const Vec3 dr = unit(sub(C0(ustar), K));
      const Vec3 N = coneNormal(ustar);
      n = add(mul(N, std::cos(theta)), mul(cross(dr, N), (rng.coin() ? 1 : -1) * std::sin(theta)));
      us = {ustar};
      double minAngle = theta;
      bool ok = true;
      if (p == 2) {
        std::vector<double> g;
        for (const auto& b : B) g.push_back(dot(n, sub(b, K)));
        const double a = g[0] - 2 * g[1] + g[2];
        if (std::fabs(a) > 1e-12 * (std::fabs(g[0]) + std::fabs(g[1]) + std::fabs(g[2]))) {
          const double u2 = g[0] / (a * ustar);
          if (u2 > -0.05 && u2 < 1.05) {
            if (u2 < 0.05 || u2 > 0.95 || std::fabs(u2 - ustar) < 0.1) ok = false;
            else {
              const double ang = std::acos(std::min(1.0, std::fabs(dot(n, coneNormal(u2)))));
              if (ang < 0.01) ok = false;
              us.push_back(u2);
              minAngle = std::min(minAngle, ang);
            }
          }
        }
      }
      if (!ok) continue;
      out.minCrossingAngle = minAngle;
      double Lmax = 0;
      for (double u : us) {
        out.truth.push_back(TruthComponent::segment(K, C0(u)));
        Lmax = std::max(Lmax, norm(sub(C0(u), K)));
      }
      const Vec3 f1 = perpendicular(n), f2 = cross(n, f1);
      const Vec3 off = mul(add(mul(f1, rng.uni(-1, 1)), mul(f2, rng.uni(-1, 1))), 0.14 * Lmax);
      netB = squareInPlane(rng, n, add(K, off), Lmax * rng.uni(1.3, 1.8));
      break;
    }
    netA.p = p;
    netA.q = q;
    for (int i = 0; i <= p; ++i) {
      netA.P.push_back(B[static_cast<std::size_t>(i)]);
      if (q == 2) netA.P.push_back(mul(add(B[static_cast<std::size_t>(i)], K), 0.5));
      netA.P.push_back(K);
    }
    d += " S=" + fmt("%.6g", S) + " degree=(" + std::to_string(p) + "," + std::to_string(q) + ") u*=" +
         fmt("%.6g", ustar) + " theta=" + fmt("%.6g", theta) + " rulings=" + std::to_string(us.size());
  } else {
    // Height-field families. Parameters are redrawn (up to 400 times) until the target angle is
    // reachable within kMaxSlope to at least kMinAngle; the last draw is kept otherwise.
    constexpr double kMinAngle = 5e-3;
    double theta = 0, sgnA = 1, ax = 0, ay = 0, W = 1, beta = 0, bx = 1, by = 0;
    Rect rect{1, 1, 0.5, 0.5};
    double A = 1, Wmin = 0, gradMin = 1;   // |∇f| >= A gradMin on the truth
    double r = 0, gap = 0, r2 = 0, sep = 0;
    int attempts = 0;
    for (; attempts < 400; ++attempts) {
      theta = rng.logu(1e-2, 1.0);
      sgnA = rng.coin() ? 1.0 : -1.0;
      rect = Rect{rng.uni(0.6, 1.4), rng.uni(0.6, 1.4), rng.uni(0.25, 0.75), rng.uni(0.25, 0.75)};
      ax = rng.uni(-0.5, 0.5);   // the anchor point (local)
      ay = rng.uni(-0.5, 0.5);
      W = rng.logu(0.05, 1.5);
      // Direction of the lines / of the centres' line: random, or (30%) exactly along a parameter
      // axis (then the line runs along a row of any leaf grid).
      if (rng.coin(0.3)) {
        const int k = rng.integer(0, 3);
        beta = k * kPi / 2;
        bx = k == 0 ? 1.0 : (k == 2 ? -1.0 : 0.0);
        by = k == 1 ? 1.0 : (k == 3 ? -1.0 : 0.0);
      } else {
        beta = rng.uni(0, 2 * kPi);
        bx = std::cos(beta);
        by = std::sin(beta);
      }
      std::function<double(double)> steepPerA;   // bound of |∇f|/A over the rectangle of size W
      if (f == Family::LoopBesideLine) {
        r = rng.logu(20 * tol, 1e-2);
        gap = rng.logu(10 * tol, 1e-2);
        gradMin = 2 * r * gap;
        Wmin = 1.2 * (r + gap) / 0.15;
        steepPerA = [&](double w) {
          const double D = rect.reach(w, ax, ay, ax, ay);
          return D * D + 2 * D * (D + r + gap);
        };
      } else if (f == Family::ParallelCurves) {
        sep = rng.logu(10 * tol, 1e-2);
        gradMin = sep;
        Wmin = std::max(0.05, 10 * sep);
        steepPerA = [&](double w) { return 2 * rect.reach(w, ax, ay, ax, ay) + sep; };
      } else if (f == Family::TwoLoops) {
        r = rng.logu(20 * tol, 1e-2);
        r2 = rng.logu(20 * tol, 1e-2);
        gap = rng.logu(10 * tol, 1e-2);
        gradMin = std::min(2 * r * gap * (2 * r2 + gap), 2 * r2 * gap * (2 * r + gap));
        // The loops reach L/2 + max(r1, r2) from the anchor (L = r1 + r2 + gap), the rectangle's
        // boundary is at least 0.15 W away: keep 20 % to spare. (0.6 (2 (r1 + r2) + gap) / 0.15
        // let a loop much larger than the other cross the boundary: two-loops seed 91158.)
        Wmin = 1.2 * (0.5 * (r + r2 + gap) + std::max(r, r2)) / 0.15;
        // the anchor is the midpoint of the centres c1 = anchor - L/2 b, c2 = anchor + L/2 b
        steepPerA = [&](double w) {
          const double L = r + r2 + gap;
          const double D1 = rect.reach(w, ax, ay, ax - 0.5 * L * bx, ay - 0.5 * L * by);
          const double D2 = rect.reach(w, ax, ay, ax + 0.5 * L * bx, ay + 0.5 * L * by);
          return 2 * D1 * D1 * D2 + 2 * D2 * D2 * D1;
        };
      } else if (f == Family::TangentLine) {
        // No crossing angle: the curvature across the line is 2A, drawn below.
        gradMin = 0;
        Wmin = 0.05;
        steepPerA = [&](double w) { return 2 * rect.reach(w, ax, ay, ax, ay); };
      } else if (f == Family::TangentLineLoop) {
        // A transversal loop of radius r at `gap` beside the tangential line: |∇f| = A ℓ² |∇Q| on it.
        r = rng.logu(20 * tol, 1e-2);
        gap = rng.logu(10 * tol, 1e-2);
        gradMin = 2 * r * gap * gap;
        Wmin = 1.2 * (r + gap) / 0.15;
        steepPerA = [&](double w) {
          const double D = rect.reach(w, ax, ay, ax, ay) + r + gap;
          return 4 * D * D * D;
        };
      } else if (f == Family::TangentCircle) {
        r = rng.logu(1e-3, 0.1);
        gradMin = 0;
        Wmin = 1.3 * r / 0.15;
        steepPerA = [&](double w) {
          const double D = rect.reach(w, ax, ay, ax, ay);
          return 4 * D * D * D;
        };
      } else {  // TinyLoop
        r = rng.logu(20 * tol, 1e-3);
        gradMin = 2 * r;
        Wmin = 1.3 * r / 0.15;
        steepPerA = [&](double w) { return 2 * rect.reach(w, ax, ay, ax, ay); };
      }
      // Tangential families: the curvature across the tangential curve (f's second derivative
      // there, 2A resp. 8Ar²) is drawn instead of a crossing angle.
      const bool touching = f == Family::TangentLine || f == Family::TangentCircle;
      A = f == Family::TangentLine     ? rng.logu(0.2, 5.0)
          : f == Family::TangentCircle ? rng.logu(0.2, 5.0) / (4 * r * r)
                                       : std::tan(theta) / gradMin;
      W = std::max(W, Wmin);
      while (A * steepPerA(W) > kMaxSlope && W * 0.85 >= Wmin) W *= 0.85;
      if (A * steepPerA(W) > kMaxSlope) A = kMaxSlope / steepPerA(W);
      out.minCrossingAngle = std::atan(A * gradMin);
      if (touching || out.minCrossingAngle >= kMinAngle) break;
    }
    if (f == Family::LoopBesideLine || f == Family::TangentLineLoop) d += " r=" + fmt("%.6g", r) + " gap=" + fmt("%.6g", gap);
    if (f == Family::TangentCircle) d += " r=" + fmt("%.6g", r);
    if (f == Family::ParallelCurves) d += " sep=" + fmt("%.6g", sep);
    if (f == Family::TwoLoops) d += " r1=" + fmt("%.6g", r) + " r2=" + fmt("%.6g", r2) + " gap=" + fmt("%.6g", gap);
    if (f == Family::TinyLoop) d += " r=" + fmt("%.6g", r);
    d += " draws=" + std::to_string(attempts + 1);
    A *= sgnA;
    // |f| ≥ κ d² near the touching curve (d ≤ its neighbourhood; a factor 2 to spare for the loop).
    if (f == Family::TangentLine) out.touchCurvature = std::fabs(A);
    if (f == Family::TangentLineLoop) out.touchCurvature = 0.5 * std::fabs(A) * gap * (2 * r + gap);
    if (f == Family::TangentCircle) out.touchCurvature = std::fabs(A) * r * r;
    const double Wx = W * rect.ax, Wy = W * rect.ay;
    const double X0 = rect.X0(W, ax), Y0 = rect.Y0(W, ay);
    // Coordinates relative to a point (px, py), as affine polynomials in (u, v).
    auto relX = [&](double px) { return Poly2::affine(X0 - px, Wx, 0); };
    auto relY = [&](double py) { return Poly2::affine(Y0 - py, 0, Wy); };
    const Vec3 nL{-by, bx, 0};
    Poly2 F;
    if (f == Family::LoopBesideLine) {
      // Circle at the anchor; the line at distance r + gap along nL.
      const Poly2 Xc = relX(ax), Yc = relY(ay);
      const Poly2 L = nL[0] * Xc + nL[1] * Yc + Poly2::affine(-(r + gap), 0, 0);
      const Poly2 Q = Xc * Xc + Yc * Yc + Poly2::affine(-r * r, 0, 0);
      F = A * (L * Q);
      const Vec3 pl{ax + (r + gap) * nL[0], ay + (r + gap) * nL[1], 0};
      const auto [s0, s1] = clipLine(pl, {bx, by, 0}, X0, X0 + Wx, Y0, Y0 + Wy);
      out.truth.push_back(TruthComponent::segment(s0, s1));
      out.truth.push_back(TruthComponent::arc({ax, ay, 0}, {1, 0, 0}, {0, 1, 0}, r, 0, 0, true));
    } else if (f == Family::ParallelCurves) {
      // L1 through the anchor - sep/2 nL, L2 = L1 - sep.
      const Poly2 Xc = relX(ax), Yc = relY(ay);
      const Poly2 L1 = nL[0] * Xc + nL[1] * Yc + Poly2::affine(0.5 * sep, 0, 0);
      const Poly2 L2 = L1 + Poly2::affine(-sep, 0, 0);
      F = A * (L1 * L2);
      for (double s : {-0.5 * sep, 0.5 * sep}) {
        const auto [s0, s1] = clipLine({ax + s * nL[0], ay + s * nL[1], 0}, {bx, by, 0}, X0, X0 + Wx, Y0, Y0 + Wy);
        out.truth.push_back(TruthComponent::segment(s0, s1));
      }
    } else if (f == Family::TwoLoops) {
      const double L = r + r2 + gap;
      const double c1x = ax - 0.5 * L * bx, c1y = ay - 0.5 * L * by, c2x = ax + 0.5 * L * bx, c2y = ay + 0.5 * L * by;
      const Poly2 X1 = relX(c1x), Y1 = relY(c1y), X2 = relX(c2x), Y2 = relY(c2y);
      const Poly2 Q1 = X1 * X1 + Y1 * Y1 + Poly2::affine(-r * r, 0, 0);
      const Poly2 Q2 = X2 * X2 + Y2 * Y2 + Poly2::affine(-r2 * r2, 0, 0);
      F = A * (Q1 * Q2);
      out.truth.push_back(TruthComponent::arc({c1x, c1y, 0}, {1, 0, 0}, {0, 1, 0}, r, 0, 0, true));
      out.truth.push_back(TruthComponent::arc({c2x, c2y, 0}, {1, 0, 0}, {0, 1, 0}, r2, 0, 0, true));
    } else if (f == Family::TangentLine) {
      // The line through the anchor along b; f = A ℓ² ≥ 0 touches z = 0 along it.
      const Poly2 L = nL[0] * relX(ax) + nL[1] * relY(ay);
      F = A * (L * L);
      const auto [s0, s1] = clipLine({ax, ay, 0}, {bx, by, 0}, X0, X0 + Wx, Y0, Y0 + Wy);
      out.truth.push_back(TruthComponent::segment(s0, s1));
    } else if (f == Family::TangentLineLoop) {
      const Poly2 Xc = relX(ax), Yc = relY(ay);
      const Poly2 L = nL[0] * Xc + nL[1] * Yc + Poly2::affine(-(r + gap), 0, 0);
      const Poly2 Q = Xc * Xc + Yc * Yc + Poly2::affine(-r * r, 0, 0);
      F = A * (L * L * Q);
      const Vec3 pl{ax + (r + gap) * nL[0], ay + (r + gap) * nL[1], 0};
      const auto [s0, s1] = clipLine(pl, {bx, by, 0}, X0, X0 + Wx, Y0, Y0 + Wy);
      out.truth.push_back(TruthComponent::segment(s0, s1));
      out.truth.push_back(TruthComponent::arc({ax, ay, 0}, {1, 0, 0}, {0, 1, 0}, r, 0, 0, true));
    } else if (f == Family::TangentCircle) {
      const Poly2 Xc = relX(ax), Yc = relY(ay);
      const Poly2 Q = Xc * Xc + Yc * Yc + Poly2::affine(-r * r, 0, 0);
      F = A * (Q * Q);
      out.truth.push_back(TruthComponent::arc({ax, ay, 0}, {1, 0, 0}, {0, 1, 0}, r, 0, 0, true));
    } else {
      const Poly2 Xc = relX(ax), Yc = relY(ay);
      F = A * (Xc * Xc + Yc * Yc + Poly2::affine(-r * r, 0, 0));
      out.truth.push_back(TruthComponent::arc({ax, ay, 0}, {1, 0, 0}, {0, 1, 0}, r, 0, 0, true));
    }
    netA = heightField(F, X0, Wx, Y0, Wy);
    netB = planeAround(rng, X0, Wx, Y0, Wy);
    d += " theta_target=" + fmt("%.4g", theta) + " angle=" + fmt("%.4g", out.minCrossingAngle) + " A=" +
         fmt("%.6g", A) + " W=" + fmt("%.6g", W) + " beta=" + fmt("%.6g", beta);
  }

  // Variants: elevation, Möbius weights, transposition/reversal, rigid motion, swap.
  auto vary = [&](Net& net, const char* which) {
    if (rng.coin(0.25)) {
      net = transpose(net);
      d += std::string(" ") + which + ":transpose";
    }
    if (rng.coin(0.25)) {
      net = reverseU(net);
      d += std::string(" ") + which + ":reverse-u";
    }
    int eu = rng.coin(0.4) ? rng.integer(1, 3) : 0, ev = rng.coin(0.4) ? rng.integer(1, 3) : 0;
    for (int k = 0; k < eu; ++k) net = elevateU(net);
    for (int k = 0; k < ev; ++k) net = elevateV(net);
    if (eu || ev) d += std::string(" ") + which + ":elevate+" + std::to_string(eu) + "," + std::to_string(ev);
    if (rng.coin(0.3)) {
      const double lambda = rng.logu(0.5, 2.0), mu = rng.logu(0.5, 2.0);
      net = moebius(net, lambda, mu);
      d += std::string(" ") + which + ":moebius(" + fmt("%.4g", lambda) + "," + fmt("%.4g", mu) + ")";
    }
    d += std::string(" ") + which + ":deg(" + std::to_string(net.p) + "," + std::to_string(net.q) + ")";
  };
  vary(netA, "surf");
  vary(netB, "plane");
  if (rng.coin()) {
    const Rigid m = Rigid::random(rng);
    for (auto* net : {&netA, &netB})
      for (auto& pt : net->P) pt = m.point(pt);
    for (auto& c : out.truth) c.transform(m);
    d += " rigid";
  } else {
    d += " axis-aligned";
  }
  const bool swap = rng.coin();
  if (swap) std::swap(netA, netB);
  d += swap ? " swapped" : "";
  out.a = BezierPatch(netA.p, netA.q, netA.P, netA.W, "a");
  out.b = BezierPatch(netB.p, netB.q, netB.P, netB.W, "b");
  out.separation = componentSeparation(out.truth);
  out.description = d;
  return out;
}

/// The engine-independent oracle's view of a patch (tests/support/oracle.hpp).
inline OraclePatch toOracle(const BezierPatch& b) {
  OraclePatch o;
  o.p = b.degreeU();
  o.q = b.degreeV();
  for (const auto& x : b.points()) o.P.push_back({x[0], x[1], x[2]});
  if (b.isRational())
    for (double w : b.weights()) o.W.push_back(w);
  else
    o.W.assign(o.P.size(), 1);
  return o;
}

inline nlohmann::json patchJson(const BezierPatch& b) {
  nlohmann::json j;
  j["degree"] = {b.degreeU(), b.degreeV()};
  j["points"] = nlohmann::json::array();
  for (const auto& x : b.points()) j["points"].push_back({x[0], x[1], x[2]});
  if (b.isRational()) j["weights"] = b.weights();
  return j;
}

/// A case file (tests/cases/FORMAT.md) for the pair; `expect` is filled from the truth.
inline nlohmann::json toCaseJson(const AdversarialPair& pr, const std::string& note = "") {
  nlohmann::json j;
  j["name"] = std::string(familyName(pr.family)) + "-" + std::to_string(pr.seed);
  j["description"] = "Adversarial generator (tests/support/adversarial.hpp) " + pr.description +
                     (note.empty() ? "" : ". " + note);
  j["tolerance"] = pr.tolerance;
  j["a"] = patchJson(pr.a);
  j["b"] = patchJson(pr.b);
  j["expect"] = {{"closed_loops", pr.count(TruthComponent::Kind::ClosedLoop)},
                 {"open_curves", pr.count(TruthComponent::Kind::OpenCurve)},
                 {"isolated_points", pr.count(TruthComponent::Kind::Point)},
                 {"overlap", false},
                 {"length", pr.length()},
                 {"reference", "exact by construction (segments and circular arcs), see tests/support/adversarial.hpp; "
                               "minimum crossing angle " + adv_detail::fmt("%.3g", pr.minCrossingAngle) +
                               " rad, component separation " + adv_detail::fmt("%.3g", pr.separation)}};
  return j;
}

}  // namespace zonotrace::testing
