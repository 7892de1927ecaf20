#include "zonotrace/io/tessellate.hpp"

#include <OpenMesh/Core/IO/MeshIO.hh>  // before the mesh headers (STACK.md §4)
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace zonotrace::io {
namespace {

struct DoubleTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Normal);
  FaceAttributes(OpenMesh::Attributes::Normal);
};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

double norm(const Vec3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

double controlNetDiagonal(const BezierPatch& patch) {
  Vec3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (const auto& p : patch.points())
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  return norm({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
}

}  // namespace

std::array<int, 2> tessellationSegments(const BezierPatch& patch, double tolerance, int maxSegments) {
  if (!(tolerance > 0) || !std::isfinite(tolerance))
    throw std::invalid_argument("tessellation tolerance must be finite and > 0");
  maxSegments = std::max(1, maxSegments);
  // Sample the second derivatives on a grid fine enough for the degree (a sampled maximum is an
  // estimate, which is all a display mesh needs).
  const int samples = std::clamp(2 * std::max(patch.degreeU(), patch.degreeV()) + 3, 5, 33);
  double maxUU = 0, maxVV = 0;
  for (int i = 0; i < samples; ++i)
    for (int j = 0; j < samples; ++j) {
      const double u = static_cast<double>(i) / (samples - 1), v = static_cast<double>(j) / (samples - 1);
      const SurfaceJet jet = patch.evaluateJet(u, v);
      const double suu = norm(jet.duu), svv = norm(jet.dvv), suv = norm(jet.duv);
      if (std::isfinite(suu)) maxUU = std::max(maxUU, suu + suv);
      if (std::isfinite(svv)) maxVV = std::max(maxVV, svv + suv);
    }
  auto count = [&](double second, int degree) {
    const double n = std::ceil(std::sqrt(second / (8.0 * tolerance)));
    const int lo = std::max(2, degree);
    if (!(n < static_cast<double>(maxSegments))) return maxSegments;
    return std::clamp(std::max(lo, static_cast<int>(n)), 1, maxSegments);
  };
  return {count(maxUU, patch.degreeU()), count(maxVV, patch.degreeV())};
}

SurfaceMesh tessellate(const BezierPatch& patch, double tolerance, int maxSegments) {
  if (!(tolerance > 0)) {
    tolerance = 1e-3 * controlNetDiagonal(patch);
    if (!(tolerance > 0)) tolerance = 1e-3;
  }
  const auto [nu, nv] = tessellationSegments(patch, tolerance, maxSegments);

  TriMesh mesh;
  std::vector<TriMesh::VertexHandle> handles;
  SurfaceMesh out;
  out.segmentsU = nu;
  out.segmentsV = nv;
  const std::size_t count = static_cast<std::size_t>(nu + 1) * static_cast<std::size_t>(nv + 1);
  handles.reserve(count);
  out.positions.reserve(count);
  out.params.reserve(count);
  std::vector<Vec3> exactNormals;
  exactNormals.reserve(count);
  for (int i = 0; i <= nu; ++i)
    for (int j = 0; j <= nv; ++j) {
      const double u = static_cast<double>(i) / nu, v = static_cast<double>(j) / nv;
      const Vec3 p = patch.evaluate(u, v);
      out.positions.push_back(p);
      out.params.push_back({u, v});
      exactNormals.push_back(patch.normal(u, v));
      handles.push_back(mesh.add_vertex(TriMesh::Point(p[0], p[1], p[2])));
    }
  auto index = [nv = nv](int i, int j) { return static_cast<std::uint32_t>(i * (nv + 1) + j); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      // Counter-clockwise in (u,v), so the face normal follows S_u × S_v.
      const std::array<std::uint32_t, 3> t1{index(i, j), index(i + 1, j), index(i + 1, j + 1)};
      const std::array<std::uint32_t, 3> t2{index(i, j), index(i + 1, j + 1), index(i, j + 1)};
      for (const auto& t : {t1, t2}) {
        out.triangles.push_back(t);
        mesh.add_face(handles[t[0]], handles[t[1]], handles[t[2]]);
      }
    }
  mesh.update_face_normals();
  mesh.update_vertex_normals();

  out.normals.resize(count);
  for (std::size_t k = 0; k < count; ++k) {
    Vec3 n = exactNormals[k];
    double len = norm(n);
    if (!(len > 0.5) || !std::isfinite(len)) {
      const auto& m = mesh.normal(handles[k]);
      n = {m[0], m[1], m[2]};
      len = norm(n);
      if (!(len > 0) || !std::isfinite(len)) n = {0, 0, 1}, len = 1;
    }
    out.normals[k] = {n[0] / len, n[1] / len, n[2] / len};
  }
  return out;
}

}  // namespace zonotrace::io
