// Interval arithmetic with outward rounding; policy in interval.hpp / rounding.hpp.
#include "zonotrace/arith/interval.hpp"

#include <algorithm>
#include <cmath>
#include <ostream>

#include "zonotrace/arith/rounding.hpp"

namespace zonotrace {

namespace r = rounding;
namespace {
constexpr double kInf = r::kInf;
constexpr double kMax = std::numeric_limits<double>::max();
}  // namespace

void Interval::setNonFinitePoint(double x) noexcept {
  if (std::isnan(x)) {
    lo_ = -kInf;
    hi_ = kInf;
  } else {  // an infinite "point" is not a real: the half-line beyond DBL_MAX
    lo_ = x > 0 ? kMax : -kInf;
    hi_ = x > 0 ? kInf : -kMax;
  }
}

Interval::Interval(double lo, double hi) noexcept : lo_(lo), hi_(hi) {
  if (std::isnan(lo) || std::isnan(hi)) {
    lo_ = -kInf;
    hi_ = kInf;
  } else if (lo > hi || lo == kInf || hi == -kInf) {
    lo_ = kInf;
    hi_ = -kInf;
  }
}

bool Interval::isEntire() const noexcept { return lo_ == -kInf && hi_ == kInf; }
bool Interval::isBounded() const noexcept {
  return !isEmpty() && std::isfinite(lo_) && std::isfinite(hi_);
}

double Interval::mid() const noexcept {
  if (isEmpty()) return std::numeric_limits<double>::quiet_NaN();
  if (isEntire()) return 0.0;
  if (lo_ == -kInf) return -kMax;
  if (hi_ == kInf) return kMax;
  const double m = 0.5 * lo_ + 0.5 * hi_;  // no overflow; halving is exact unless subnormal
  return std::clamp(m, lo_, hi_);
}

double Interval::rad() const noexcept {
  if (isEmpty()) return std::numeric_limits<double>::quiet_NaN();
  const double m = mid();
  return std::max(r::subUp(m, lo_), r::subUp(hi_, m));
}

double Interval::width() const noexcept {
  if (isEmpty()) return std::numeric_limits<double>::quiet_NaN();
  return r::subUp(hi_, lo_);
}

double Interval::mag() const noexcept {
  if (isEmpty()) return std::numeric_limits<double>::quiet_NaN();
  return std::max(std::fabs(lo_), std::fabs(hi_));
}

double Interval::mig() const noexcept {
  if (isEmpty()) return std::numeric_limits<double>::quiet_NaN();
  if (containsZero()) return 0.0;
  return std::min(std::fabs(lo_), std::fabs(hi_));
}

bool Interval::contains(const Interval& o) const noexcept {
  if (o.isEmpty()) return true;
  return lo_ <= o.lo_ && o.hi_ <= hi_;
}

Interval Interval::operator-() const noexcept {
  if (isEmpty()) return *this;
  return Interval(-hi_, -lo_, Raw{});
}

Interval& Interval::operator/=(const Interval& b) noexcept { return *this = *this / b; }

Interval inv(const Interval& x) noexcept { return Interval(1.0) / x; }

Interval operator/(const Interval& a, const Interval& b) noexcept {
  if (a.isEmpty() || b.isEmpty()) return Interval::empty();
  const double al = a.lo(), ah = a.hi(), bl = b.lo(), bh = b.hi();
  if (bl == 0.0 && bh == 0.0) return Interval::empty();
  if (b.containsZero()) {
    if (a.containsZero() || (bl < 0.0 && bh > 0.0)) return Interval::entire();
    if (bl == 0.0) {  // b = [0, bh], bh > 0
      if (ah < 0.0) return makeIntervalUnchecked(-kInf, r::divUp(ah, bh));
      return makeIntervalUnchecked(r::divDown(al, bh), kInf);  // al > 0
    }
    // b = [bl, 0], bl < 0
    if (ah < 0.0) return makeIntervalUnchecked(r::divDown(ah, bl), kInf);
    return makeIntervalUnchecked(-kInf, r::divUp(al, bl));
  }
  if (!a.isBounded() || !b.isBounded()) {
    // Avoid inf/inf corners: a * [1/bh, 1/bl] (sound, slightly wider).
    const Interval rb = makeIntervalUnchecked(r::divDown(1.0, bh), r::divUp(1.0, bl));
    return a * rb;
  }
  const double lo =
      std::min({r::divDown(al, bl), r::divDown(al, bh), r::divDown(ah, bl), r::divDown(ah, bh)});
  const double hi =
      std::max({r::divUp(al, bl), r::divUp(al, bh), r::divUp(ah, bl), r::divUp(ah, bh)});
  return makeIntervalUnchecked(lo, hi);
}

Interval sqr(const Interval& x) noexcept {
  if (x.isEmpty()) return x;
  const double m = x.mig(), M = x.mag();
  return makeIntervalUnchecked(r::mulDown(m, m), r::mulUp(M, M));
}

Interval sqrt(const Interval& x) noexcept {
  if (x.isEmpty() || x.hi() < 0.0) return Interval::empty();
  const double lo = std::max(x.lo(), 0.0);
  return makeIntervalUnchecked(r::sqrtDown(lo), r::sqrtUp(x.hi()));
}

namespace {
// a^n for a >= 0, n >= 1, rounded down (dir < 0) or up (dir > 0); monotone in every step.
double powNonneg(double a, int n, int dir) noexcept {
  double result = 1.0, base = a;
  unsigned e = static_cast<unsigned>(n);
  while (true) {
    if (e & 1u) result = dir < 0 ? r::mulDown(result, base) : r::mulUp(result, base);
    e >>= 1u;
    if (e == 0) break;
    base = dir < 0 ? r::mulDown(base, base) : r::mulUp(base, base);
  }
  return result;
}
}  // namespace

Interval pown(const Interval& x, int n) noexcept {
  if (x.isEmpty()) return x;
  if (n == 0) return Interval(1.0);
  if (n < 0) {
    if (n == std::numeric_limits<int>::min()) return inv(pown(sqr(x), -(n / 2)));
    return inv(pown(x, -n));
  }
  if (n == 1) return x;
  if (n % 2 == 0) {
    return makeIntervalUnchecked(powNonneg(x.mig(), n, -1), powNonneg(x.mag(), n, +1));
  }
  // odd power: monotone increasing
  const double lo = x.lo() < 0.0 ? -powNonneg(-x.lo(), n, +1) : powNonneg(x.lo(), n, -1);
  const double hi = x.hi() < 0.0 ? -powNonneg(-x.hi(), n, -1) : powNonneg(x.hi(), n, +1);
  return makeIntervalUnchecked(lo, hi);
}

Interval exp(const Interval& x) noexcept {
  if (x.isEmpty()) return x;
  double lo = r::downN(std::exp(x.lo()), r::kLibmUlps);
  double hi = x.hi() == kInf ? kInf : r::upN(std::exp(x.hi()), r::kLibmUlps);
  if (x.lo() == -kInf || lo < 0.0) lo = 0.0;
  return makeIntervalUnchecked(lo, hi);
}

Interval log(const Interval& x) noexcept {
  if (x.isEmpty() || x.hi() <= 0.0) return Interval::empty();
  const double lo = x.lo() <= 0.0 ? -kInf : r::downN(std::log(x.lo()), r::kLibmUlps);
  const double hi = x.hi() == kInf ? kInf : r::upN(std::log(x.hi()), r::kLibmUlps);
  return makeIntervalUnchecked(lo, hi);
}

Interval abs(const Interval& x) noexcept {
  if (x.isEmpty()) return x;
  return makeIntervalUnchecked(x.mig(), x.mag());
}

Interval hull(const Interval& a, const Interval& b) noexcept {
  if (a.isEmpty()) return b;
  if (b.isEmpty()) return a;
  return makeIntervalUnchecked(std::min(a.lo(), b.lo()), std::max(a.hi(), b.hi()));
}

Interval intersect(const Interval& a, const Interval& b) noexcept {
  if (a.isEmpty() || b.isEmpty()) return Interval::empty();
  const double lo = std::max(a.lo(), b.lo()), hi = std::min(a.hi(), b.hi());
  if (lo > hi) return Interval::empty();
  return makeIntervalUnchecked(lo, hi);
}

Interval widen(const Interval& x, int ulps) noexcept {
  if (x.isEmpty()) return x;
  const double lo = x.lo() == -kInf ? -kInf : r::downN(x.lo(), ulps);
  const double hi = x.hi() == kInf ? kInf : r::upN(x.hi(), ulps);
  return makeIntervalUnchecked(lo, hi);
}

std::ostream& operator<<(std::ostream& os, const Interval& x) {
  if (x.isEmpty()) return os << "[empty]";
  return os << '[' << x.lo() << ", " << x.hi() << ']';
}

}  // namespace zonotrace
