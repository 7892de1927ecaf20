#pragma once
// Interval: a closed interval [lo, hi] of doubles with outward rounding on every operation.
//
// Rounding policy: see rounding.hpp. In short, each bound is computed in round-to-nearest and
// widened outward by one ulp with std::nextafter, except where an error-free transform
// (TwoSum / FMA residual) proves the rounded bound already lies on the correct side (so exact
// results, e.g. integer arithmetic, stay exact). Negation, hull, intersect are exact.
// exp and log are widened by rounding::kLibmUlps (4) ulps, assuming a libm error < 1 ulp.
//
// Special values:
//  * empty: lo = +inf, hi = -inf. Produced by Interval::empty(), a disjoint intersect, sqrt or
//    log of an interval entirely outside the domain, and x / [0,0]. Any operation with an empty
//    operand gives empty.
//  * entire: [-inf, +inf]. Bounds are reals, infinities mean "unbounded"; an infinite bound is
//    never a member (so [0,0] * entire = [0,0]).
//  * NaN: a NaN given to a constructor gives entire (a NaN stands for "unknown value" — entire
//    keeps downstream pruning sound, whereas empty would wrongly discard). Interval(lo, hi) with
//    lo > hi gives empty. Any internal NaN bound (e.g. from inf - inf) is turned into entire.
//  * Division by an interval containing 0: the result is the hull of the possible quotients.
//    If 0 is interior to the divisor, or the dividend contains 0, the result is entire; if 0 is
//    an endpoint of the divisor and the dividend is of one sign, the result is the half-line
//    (e.g. [1,2]/[0,4] = [0.25, +inf]). Division by [0,0] gives empty (no real quotient).
//  * sqrt and log ignore the part of the argument outside the domain (as in IEEE 1788):
//    sqrt([-1,4]) = [0,2], log([-1,1]) = [-inf, 0].
//
// Thread safety: a value type without shared state.
#include <cmath>
#include <iosfwd>
#include <limits>

#include "zonotrace/arith/rounding.hpp"

namespace zonotrace {

class Interval {
 public:
  /// The point interval [0,0].
  constexpr Interval() noexcept : lo_(0.0), hi_(0.0) {}
  /// Point interval [x,x]; NaN gives entire; +inf gives [DBL_MAX, +inf], -inf [-inf, -DBL_MAX].
  Interval(double x) noexcept  // NOLINT(google-explicit-constructor): doubles promote freely
      : lo_(x), hi_(x) {
    if (!std::isfinite(x)) setNonFinitePoint(x);
  }
  /// [lo, hi]; NaN in either gives entire, lo > hi gives empty.
  Interval(double lo, double hi) noexcept;

  static Interval empty() noexcept { return Interval(rounding::kInf, -rounding::kInf, Raw{}); }
  static Interval entire() noexcept { return Interval(-rounding::kInf, rounding::kInf, Raw{}); }
  /// Constants that are not doubles (e.g. 0.1): use widen(Interval(0.1), 1) or hull().

  double lo() const noexcept { return lo_; }
  double hi() const noexcept { return hi_; }
  bool isEmpty() const noexcept { return lo_ > hi_; }
  bool isEntire() const noexcept;
  bool isBounded() const noexcept;
  bool isPoint() const noexcept { return lo_ == hi_; }

  /// Midpoint (rounded to nearest; lies in the interval). Empty: NaN; entire: 0;
  /// half-unbounded: the finite bound moved to +-DBL_MAX side (i.e. +-DBL_MAX).
  double mid() const noexcept;
  /// Upper bound r with [mid - r, mid + r] ⊇ this (exact arithmetic). Empty: NaN.
  double rad() const noexcept;
  /// hi - lo rounded up. Empty: NaN; unbounded: +inf.
  double width() const noexcept;
  /// Magnitude max|x| and mignitude min|x|. Empty: NaN.
  double mag() const noexcept;
  double mig() const noexcept;

  bool contains(double x) const noexcept { return lo_ <= x && x <= hi_; }
  /// Subset test; the empty set is contained in everything.
  bool contains(const Interval& other) const noexcept;
  bool containsZero() const noexcept { return lo_ <= 0.0 && 0.0 <= hi_; }

  Interval operator-() const noexcept;
  inline Interval& operator+=(const Interval& b) noexcept;
  inline Interval& operator-=(const Interval& b) noexcept;
  inline Interval& operator*=(const Interval& b) noexcept;
  Interval& operator/=(const Interval& b) noexcept;

  friend bool operator==(const Interval& a, const Interval& b) noexcept {
    return (a.isEmpty() && b.isEmpty()) || (a.lo_ == b.lo_ && a.hi_ == b.hi_);
  }

 private:
  struct Raw {};
  constexpr Interval(double lo, double hi, Raw) noexcept : lo_(lo), hi_(hi) {}
  void setNonFinitePoint(double x) noexcept;  // NaN, ±inf (see the constructor)
  friend inline Interval makeIntervalUnchecked(double lo, double hi) noexcept;
  double lo_;
  double hi_;
};

/// Builds [lo, hi] turning NaN bounds into entire (used by the implementation).
inline Interval makeIntervalUnchecked(double lo, double hi) noexcept {
  if (std::isnan(lo) || std::isnan(hi)) return Interval::entire();
  return Interval(lo, hi, Interval::Raw{});
}

// +, − and × are inline (they dominate the certificate's inner loops); the rest in interval.cpp.
inline Interval operator+(const Interval& a, const Interval& b) noexcept {
  if (a.isEmpty() || b.isEmpty()) return Interval::empty();
  return makeIntervalUnchecked(rounding::addDown(a.lo(), b.lo()), rounding::addUp(a.hi(), b.hi()));
}

inline Interval operator-(const Interval& a, const Interval& b) noexcept {
  if (a.isEmpty() || b.isEmpty()) return Interval::empty();
  return makeIntervalUnchecked(rounding::subDown(a.lo(), b.hi()), rounding::subUp(a.hi(), b.lo()));
}

inline Interval operator*(const Interval& a, const Interval& b) noexcept {
  namespace r = rounding;
  if (a.isEmpty() || b.isEmpty()) return Interval::empty();
  const double al = a.lo(), ah = a.hi(), bl = b.lo(), bh = b.hi();
  // The nine sign cases (Moore): the extreme products are known from the signs, so two directed
  // products suffice except when both intervals contain 0 in their interior.
  if (al >= 0) {
    if (bl >= 0) return makeIntervalUnchecked(r::mulDown(al, bl), r::mulUp(ah, bh));
    if (bh <= 0) return makeIntervalUnchecked(r::mulDown(ah, bl), r::mulUp(al, bh));
    return makeIntervalUnchecked(r::mulDown(ah, bl), r::mulUp(ah, bh));
  }
  if (ah <= 0) {
    if (bl >= 0) return makeIntervalUnchecked(r::mulDown(al, bh), r::mulUp(ah, bl));
    if (bh <= 0) return makeIntervalUnchecked(r::mulDown(ah, bh), r::mulUp(al, bl));
    return makeIntervalUnchecked(r::mulDown(al, bh), r::mulUp(al, bl));
  }
  if (bl >= 0) return makeIntervalUnchecked(r::mulDown(al, bh), r::mulUp(ah, bh));
  if (bh <= 0) return makeIntervalUnchecked(r::mulDown(ah, bl), r::mulUp(al, bl));
  const double lo1 = r::mulDown(al, bh), lo2 = r::mulDown(ah, bl);
  const double hi1 = r::mulUp(al, bl), hi2 = r::mulUp(ah, bh);
  return makeIntervalUnchecked(lo1 < lo2 ? lo1 : lo2, hi1 > hi2 ? hi1 : hi2);
}

Interval operator/(const Interval& a, const Interval& b) noexcept;

inline Interval& Interval::operator+=(const Interval& b) noexcept { return *this = *this + b; }
inline Interval& Interval::operator-=(const Interval& b) noexcept { return *this = *this - b; }
inline Interval& Interval::operator*=(const Interval& b) noexcept { return *this = *this * b; }

Interval sqr(const Interval& x) noexcept;
Interval sqrt(const Interval& x) noexcept;
/// x^n for any integer n (n = 0 gives [1,1] for nonempty x; n < 0 is 1 / x^-n).
Interval pown(const Interval& x, int n) noexcept;
Interval inv(const Interval& x) noexcept;
Interval exp(const Interval& x) noexcept;
Interval log(const Interval& x) noexcept;
Interval abs(const Interval& x) noexcept;

Interval hull(const Interval& a, const Interval& b) noexcept;
Interval intersect(const Interval& a, const Interval& b) noexcept;
/// Widens each finite bound outward by n ulps.
Interval widen(const Interval& x, int ulps) noexcept;

std::ostream& operator<<(std::ostream& os, const Interval& x);

}  // namespace zonotrace
