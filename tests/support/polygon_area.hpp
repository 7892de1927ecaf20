#pragma once
// The area of a planar polygon given by its 3D vertices (test support): half the norm of
// Σ p_k × p_{k+1} (the vector area; exact for planar polygons, independent of the origin).
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

namespace zonotrace::testing {

inline double planarPolygonArea(const std::vector<std::array<double, 3>>& p) {
  std::array<double, 3> twice{0, 0, 0};
  for (std::size_t k = 0; k < p.size(); ++k) {
    const auto& a = p[k];
    const auto& b = p[(k + 1) % p.size()];
    twice = {twice[0] + a[1] * b[2] - a[2] * b[1], twice[1] + a[2] * b[0] - a[0] * b[2], twice[2] + a[0] * b[1] - a[1] * b[0]};
  }
  return 0.5 * std::sqrt(twice[0] * twice[0] + twice[1] * twice[1] + twice[2] * twice[2]);
}

}  // namespace zonotrace::testing
