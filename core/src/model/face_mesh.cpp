// Display triangulation of a STEP face: BRepMesh on the trimmed TopoDS_Face, then the model's transform.
#include <BRepMesh_IncrementalMesh.hxx>
#include <BRep_Tool.hxx>
#include <Poly_Triangulation.hxx>
#include <Standard_Failure.hxx>
#include <TopLoc_Location.hxx>

#include <cmath>
#include <string>
#include <utility>

#include "model_impl.hpp"

namespace zonotrace::model {
namespace {

Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

double norm(const Vec3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

/// Normals map by the inverse transpose of R. Its direction is cof(R) · sign(det R), so no
/// inverse is formed; a mirroring map (det < 0) also flips the triangles' winding (see below).
struct NormalMap {
  std::array<double, 9> m{1, 0, 0, 0, 1, 0, 0, 0, 1};
  bool mirrors = false;

  explicit NormalMap(const AffineMap& a) {
    auto r = [&](int i, int j) { return a[static_cast<std::size_t>(4 * i + j)]; };
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
        m[static_cast<std::size_t>(3 * i + j)] = r(i1, j1) * r(i2, j2) - r(i1, j2) * r(i2, j1);
      }
    const double det = r(0, 0) * m[0] + r(0, 1) * m[1] + r(0, 2) * m[2];
    mirrors = det < 0;
    if (mirrors)
      for (auto& x : m) x = -x;
  }
  Vec3 apply(const Vec3& n) const {
    return {m[0] * n[0] + m[1] * n[1] + m[2] * n[2], m[3] * n[0] + m[4] * n[1] + m[5] * n[2],
            m[6] * n[0] + m[7] * n[1] + m[8] * n[2]};
  }
};

}  // namespace

FaceMesh tessellateStepFace(const Model::Impl& I, int face, double deflection) {
  const TopoDS_Face& f = I.faces.at(static_cast<std::size_t>(face));
  FaceMesh out;
  Handle(Poly_Triangulation) tri;
  TopLoc_Location loc;
  try {
    // Absolute deflection; 0.25 rad keeps small fillets and holes round at a coarse deflection.
    BRepMesh_IncrementalMesh mesher(f, deflection, Standard_False, 0.25, Standard_False);
    tri = BRep_Tool::Triangulation(f, loc);
  } catch (const Standard_Failure&) {
    return out;  // documented: no triangles when OCCT cannot mesh the face
  }
  if (tri.IsNull() || tri->NbTriangles() == 0) return out;
  const gp_Trsf place = loc.Transformation();
  const Handle(Geom_Surface)& surf = I.surfaces[static_cast<std::size_t>(face)];
  const bool reversed = f.Orientation() == TopAbs_REVERSED;
  const int n = tri->NbNodes();
  out.positions.reserve(static_cast<std::size_t>(n));
  out.normals.reserve(static_cast<std::size_t>(n));
  out.params.reserve(static_cast<std::size_t>(n));
  for (int k = 1; k <= n; ++k) {
    const gp_Pnt P = tri->Node(k).Transformed(place);
    out.positions.push_back({P.X(), P.Y(), P.Z()});
    Vec3 normal{0, 0, 0};
    if (tri->HasUVNodes()) {
      const gp_Pnt2d uv = tri->UVNode(k);
      out.params.push_back({uv.X(), uv.Y()});
      // The exact surface normal; the surface (I.surfaces) already has the face's location applied.
      if (!surf.IsNull()) {
        try {
          gp_Pnt S;
          gp_Vec du, dv;
          surf->D1(uv.X(), uv.Y(), S, du, dv);
          const gp_Vec c = du.Crossed(dv);
          // Nearly parallel derivatives (a pole, an apex): leave it to the fallback below.
          if (c.Magnitude() > 1e-9 * du.Magnitude() * dv.Magnitude()) normal = {c.X(), c.Y(), c.Z()};
        } catch (const Standard_Failure&) {
        }
      }
    } else {
      out.params.push_back({NAN, NAN});
    }
    if (reversed) normal = {-normal[0], -normal[1], -normal[2]};
    out.normals.push_back(normal);
  }
  out.triangles.reserve(static_cast<std::size_t>(tri->NbTriangles()));
  for (int t = 1; t <= tri->NbTriangles(); ++t) {
    int a = 0, b = 0, c = 0;
    tri->Triangle(t).Get(a, b, c);
    if (reversed) std::swap(b, c);  // the mesh follows the surface; a reversed face points the other way
    out.triangles.push_back({static_cast<std::uint32_t>(a - 1), static_cast<std::uint32_t>(b - 1),
                             static_cast<std::uint32_t>(c - 1)});
  }
  if (I.transformed) {
    const NormalMap nm(I.transform);
    for (auto& p : out.positions) p = applyAffine(I.transform, p);
    for (auto& v : out.normals) v = nm.apply(v);
    if (nm.mirrors)
      for (auto& t : out.triangles) std::swap(t[1], t[2]);
  }
  // Where the surface normal vanishes (a pole, a cone's apex): the area-weighted normal of the
  // triangles around the vertex, which already carries orientation and transform.
  std::vector<Vec3> weighted(out.positions.size(), Vec3{0, 0, 0});
  for (const auto& t : out.triangles) {
    const Vec3 &p0 = out.positions[t[0]], &p1 = out.positions[t[1]], &p2 = out.positions[t[2]];
    const Vec3 w = cross({p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]}, {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]});
    for (const auto k : t)
      for (int c = 0; c < 3; ++c) weighted[k][static_cast<std::size_t>(c)] += w[static_cast<std::size_t>(c)];
  }
  for (std::size_t k = 0; k < out.normals.size(); ++k) {
    Vec3& v = out.normals[k];
    double len = norm(v);
    if (!(len > 0) || !std::isfinite(len)) {
      v = weighted[k];
      len = norm(v);
    }
    if (!(len > 0) || !std::isfinite(len)) v = {0, 0, 1}, len = 1;
    v = {v[0] / len, v[1] / len, v[2] / len};
  }
  return out;
}

FaceMesh Model::tessellateFace(int face, double deflection) const {
  if (face < 0 || static_cast<std::size_t>(face) >= faces_.size())
    throw ModelError(path_ + ": tessellateFace: no face " + std::to_string(face));
  if (!(deflection > 0) || !std::isfinite(deflection))
    throw ModelError(path_ + ": tessellateFace: deflection must be finite and > 0");
  if (kind_ != "step")
    throw ModelError(path_ + ": tessellateFace: face " + std::to_string(face) +
                     " is a subdivision face: tessellate its Bezier patches");
  return tessellateStepFace(*impl_, face, deflection);
}

}  // namespace zonotrace::model
