// Catmull–Clark control mesh (OBJ/OFF via OpenMesh) → bicubic patches (OpenSubdiv Far, B-spline
// end caps around extraordinary vertices) → Bézier patches over sub-squares of the ptex faces.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <opensubdiv/far/patchTable.h>
#include <opensubdiv/far/patchTableFactory.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/ptexIndices.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <cstdint>
#include <cstring>
#include <memory>

#include "isolated_read.hpp"
#include "model_impl.hpp"

namespace zonotrace::model {
namespace {

using namespace OpenSubdiv;

struct Vertex {
  double p[3] = {0, 0, 0};
  void Clear(void* = nullptr) { p[0] = p[1] = p[2] = 0; }
  void AddWithWeight(const Vertex& s, double w) {
    p[0] += w * s.p[0];
    p[1] += w * s.p[1];
    p[2] += w * s.p[2];
  }
};

Vec3 lin(const Vec3& a, double wa, const Vec3& b, double wb, const Vec3& c, double wc, const Vec3& d, double wd) {
  return {wa * a[0] + wb * b[0] + wc * c[0] + wd * d[0], wa * a[1] + wb * b[1] + wc * c[1] + wd * d[1],
          wa * a[2] + wb * b[2] + wc * c[2] + wd * d[2]};
}

/// Uniform cubic B-spline segment → cubic Bézier control points.
std::array<Vec3, 4> bsplineToBezier(const std::array<Vec3, 4>& b) {
  return {lin(b[0], 1.0 / 6, b[1], 4.0 / 6, b[2], 1.0 / 6, b[3], 0), lin(b[0], 0, b[1], 4.0 / 6, b[2], 2.0 / 6, b[3], 0),
          lin(b[0], 0, b[1], 2.0 / 6, b[2], 4.0 / 6, b[3], 0), lin(b[0], 0, b[1], 1.0 / 6, b[2], 4.0 / 6, b[3], 1.0 / 6)};
}

}  // namespace

void ModelBuilder::loadMesh(Model& m, const std::string& path) {
  // OpenMesh's reader in a child process (isolated_read.hpp): Debian builds OpenMesh with its
  // assertions on, and "f /7" (a face with a texture index only) aborts inside OBJReader.cc
  // (fuzz finding, tests/data/fuzz/obj/face-without-vertex-index.obj). The child sends back what
  // the conversion needs: the points (as OpenMesh stores them, float) and the faces' vertex indices.
  const std::string bytes = readInChildProcess(path, "OpenMesh's mesh reader", [&] {
    omerr().disable();
    omout().disable();
    omlog().disable();
    OpenMesh::PolyMesh_ArrayKernelT<> mesh;
    if (!OpenMesh::IO::read_mesh(mesh, path)) return "E" + path + ": not a readable OBJ/OFF mesh";
    if (mesh.n_faces() == 0) return "E" + path + ": the mesh has no faces";
    std::vector<std::int64_t> head{static_cast<std::int64_t>(mesh.n_vertices()), static_cast<std::int64_t>(mesh.n_faces())};
    std::vector<double> points;
    for (const auto& v : mesh.vertices())
      for (int k = 0; k < 3; ++k) points.push_back(mesh.point(v)[k]);
    std::vector<int> counts, ids;
    for (const auto& f : mesh.faces()) {
      int n = 0;
      for (const auto& v : mesh.fv_range(f)) {
        ids.push_back(v.idx());
        ++n;
      }
      counts.push_back(n);
    }
    head.push_back(static_cast<std::int64_t>(ids.size()));
    std::string out = "O";
    const auto put = [&out](const auto& vec) {
      out.append(reinterpret_cast<const char*>(vec.data()), vec.size() * sizeof(vec[0]));
    };
    put(head);
    put(points);
    put(counts);
    put(ids);
    return out;
  });
  std::int64_t head[3] = {0, 0, 0};
  if (bytes.size() < sizeof head) throw ModelError(path + ": the mesh reader process sent an unreadable answer");
  std::memcpy(head, bytes.data(), sizeof head);
  const auto nVerts = static_cast<std::size_t>(head[0]), nFaces = static_cast<std::size_t>(head[1]),
             nIds = static_cast<std::size_t>(head[2]);
  if (head[0] < 0 || head[1] <= 0 || head[2] < 0 ||
      bytes.size() != sizeof head + 3 * nVerts * sizeof(double) + nFaces * sizeof(int) + nIds * sizeof(int))
    throw ModelError(path + ": the mesh reader process sent an unreadable answer");
  std::vector<double> points(3 * nVerts);
  std::vector<int> vertsPerFace(nFaces), indices(nIds);
  std::size_t at = sizeof head;
  const auto take = [&](auto& vec) {
    std::memcpy(vec.data(), bytes.data() + at, vec.size() * sizeof(vec[0]));
    at += vec.size() * sizeof(vec[0]);
  };
  take(points);
  take(vertsPerFace);
  take(indices);
  Far::TopologyDescriptor desc;
  desc.numVertices = static_cast<int>(nVerts);
  desc.numFaces = static_cast<int>(nFaces);
  desc.numVertsPerFace = vertsPerFace.data();
  desc.vertIndicesPerFace = indices.data();
  Sdc::Options sdc;
  sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
  std::unique_ptr<Far::TopologyRefiner> refiner(Far::TopologyRefinerFactory<Far::TopologyDescriptor>::Create(
      desc, Far::TopologyRefinerFactory<Far::TopologyDescriptor>::Options(Sdc::SCHEME_CATMARK, sdc)));
  if (!refiner) throw ModelError(path + ": OpenSubdiv rejects the mesh topology (non-manifold?)");
  const int level = 3;
  refiner->RefineAdaptive(Far::TopologyRefiner::AdaptiveOptions(level));
  Far::PatchTableFactory::Options po(level);
  po.SetEndCapType(Far::PatchTableFactory::Options::ENDCAP_BSPLINE_BASIS);
  po.SetPatchPrecision<double>();
  std::unique_ptr<Far::PatchTable> pt(Far::PatchTableFactory::Create(*refiner, po));

  const int nRefined = refiner->GetNumVerticesTotal();
  std::vector<Vertex> verts(static_cast<std::size_t>(nRefined + pt->GetNumLocalPoints()));
  for (std::size_t v = 0; v < nVerts; ++v)
    for (std::size_t k = 0; k < 3; ++k) verts[v].p[k] = points[3 * v + k];
  Far::PrimvarRefinerReal<double> primvar(*refiner);
  Vertex* src = verts.data();
  for (int l = 1; l <= refiner->GetMaxLevel(); ++l) {
    Vertex* dst = src + refiner->GetLevel(l - 1).GetNumVertices();
    primvar.Interpolate(l, src, dst);
    src = dst;
  }
  if (const auto* st = pt->GetLocalPointStencilTable<double>()) st->UpdateValues(verts.data(), verts.data() + nRefined);

  const int nPtex = Far::PtexIndices(*refiner).GetNumFaces();
  auto& faces = ModelBuilder::faces(m);
  auto& patches = ModelBuilder::patches(m);
  faces.resize(static_cast<std::size_t>(nPtex));
  for (int f = 0; f < nPtex; ++f) {
    faces[static_cast<std::size_t>(f)].index = f;
    faces[static_cast<std::size_t>(f)].surfaceType = "subdivision";
    faces[static_cast<std::size_t>(f)].bounds = ParamBox::unit();
    faces[static_cast<std::size_t>(f)].trimmed = false;
  }
  for (int a = 0; a < pt->GetNumPatchArrays(); ++a) {
    const Far::PatchDescriptor d = pt->GetPatchArrayDescriptor(a);
    for (int p = 0; p < pt->GetNumPatches(a); ++p) {
      const Far::PatchParam pp = pt->GetPatchParam(a, p);
      auto& face = faces.at(static_cast<std::size_t>(pp.GetFaceId()));
      if (d.GetType() != Far::PatchDescriptor::REGULAR) {
        face.error = "OpenSubdiv patch type " + std::to_string(static_cast<int>(d.GetType())) + " is not bicubic";
        continue;
      }
      const Far::ConstIndexArray cv = pt->GetPatchVertices(a, p);
      std::array<std::array<Vec3, 4>, 4> P;  // P[j][i]: row j along v, column i along u
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i) {
          const Vertex& v = verts[static_cast<std::size_t>(cv[4 * j + i])];
          P[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)] = {v.p[0], v.p[1], v.p[2]};
        }
      // Boundary patches: reflect the phantom rows/columns (P_-1 = 2 P_0 - P_1), as Far's basis does.
      const unsigned bnd = pp.GetBoundary();
      auto refl = [](const Vec3& a, const Vec3& b) { return Vec3{2 * a[0] - b[0], 2 * a[1] - b[1], 2 * a[2] - b[2]}; };
      for (int i = 0; i < 4; ++i) {
        const auto k = static_cast<std::size_t>(i);
        if (bnd & 1u) P[0][k] = refl(P[1][k], P[2][k]);
        if (bnd & 4u) P[3][k] = refl(P[2][k], P[1][k]);
      }
      for (int j = 0; j < 4; ++j) {
        auto& row = P[static_cast<std::size_t>(j)];
        if (bnd & 8u) row[0] = refl(row[1], row[2]);
        if (bnd & 2u) row[3] = refl(row[2], row[1]);
      }
      // Tensor conversion: along u per row, then along v per column.
      for (auto& row : P) row = bsplineToBezier(row);
      std::vector<Vec3> pts(16);
      for (int i = 0; i < 4; ++i) {
        const auto k = static_cast<std::size_t>(i);
        const auto col = bsplineToBezier({P[0][k], P[1][k], P[2][k], P[3][k]});
        for (int j = 0; j < 4; ++j) pts[static_cast<std::size_t>(i * 4 + j)] = col[static_cast<std::size_t>(j)];
      }
      FacePatch fp;
      fp.face = pp.GetFaceId();
      fp.indexInFace = static_cast<int>(face.patches.size());
      fp.patch = BezierPatch(3, 3, std::move(pts), {}, "face " + std::to_string(fp.face));
      double u0 = 0, v0 = 0, u1 = 1, v1 = 1;
      pp.Unnormalize(u0, v0);
      pp.Unnormalize(u1, v1);
      fp.faceBox = {u0, u1, v0, v1};
      fp.affineMap = true;
      face.patches.push_back(patches.size());
      patches.push_back(std::move(fp));
    }
  }
  for (auto& f : faces)
    if (!f.error.empty()) {
      for (std::size_t p : f.patches) patches[p].face = -1;
      f.patches.clear();
    }
  // Ptex faces sharing a control-mesh edge or vertex are neighbours; record them for adjacency().
  Model::Impl& I = impl(m);
  const auto& lvl = refiner->GetLevel(0);
  std::vector<int> ptexOfFace(static_cast<std::size_t>(lvl.GetNumFaces()) + 1, 0);
  for (int f = 0; f < lvl.GetNumFaces(); ++f) {
    const int nv = lvl.GetFaceVertices(f).size();
    ptexOfFace[static_cast<std::size_t>(f) + 1] = ptexOfFace[static_cast<std::size_t>(f)] + (nv == 4 ? 1 : nv);
  }
  for (int v = 0; v < lvl.GetNumVertices(); ++v) {
    const auto fs = lvl.GetVertexFaces(v);
    std::vector<int> ids;
    for (int k = 0; k < fs.size(); ++k)
      for (int q = ptexOfFace[static_cast<std::size_t>(fs[k])]; q < ptexOfFace[static_cast<std::size_t>(fs[k]) + 1]; ++q) ids.push_back(q);
    for (std::size_t x = 0; x < ids.size(); ++x)
      for (std::size_t y = x + 1; y < ids.size(); ++y)
        if (ids[x] != ids[y]) I.vertexAdjacent.insert({std::min(ids[x], ids[y]), std::max(ids[x], ids[y])});
  }
  for (const auto& p : patches) I.original.push_back(p.patch);
}

}  // namespace zonotrace::model
