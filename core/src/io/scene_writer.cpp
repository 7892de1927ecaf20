// Batch scene writer: model faces as meshes, curves per face pair (layout: zonotrace/io/scene.hpp).
#include "zonotrace/io/scene.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkStringArray.h>

#include <algorithm>
#include <ostream>

#include "file_output.hpp"
#include "gltf_support.hpp"
#include "vtk_support.hpp"

namespace zonotrace::io {
namespace {

using namespace detail;

bool hasContent(const SceneCurves& p) { return !p.curves.empty() || !p.isolatedPoints.empty(); }

bool hasWires(const Scene& s) {
  return std::any_of(s.wires.begin(), s.wires.end(), [](const SceneWire& w) { return w.points.size() >= 2; });
}

std::string pairName(const SceneCurves& p) { return "faces " + std::to_string(p.faceA) + "-" + std::to_string(p.faceB); }

/// The pair as a result, so its block is exactly the "curves" block of a result vtm.
IntersectionResult pairResult(const SceneCurves& p, double tolerance) {
  IntersectionResult r;
  r.tolerance = tolerance;
  r.curves = p.curves;
  r.isolatedPoints = p.isolatedPoints;
  if (p.status != "complete") {
    r.status = ResultStatus::Incomplete;
    r.statusReason = p.error.empty() ? p.status : p.error;
  }
  return r;
}

void writeSceneVtm(const Scene& scene, const std::string& path) {
  vtkNew<vtkMultiBlockDataSet> root;
  unsigned index = 0;
  for (const auto& m : scene.models) {
    vtkNew<vtkMultiBlockDataSet> faces;
    unsigned k = 0;
    for (const auto& f : m.faces) {
      if (f.mesh.triangles.empty()) continue;
      auto pd = meshPolyData(f.mesh, "uv");
      auto faceId = named<vtkIntArray>("face");
      for (std::size_t t = 0; t < f.mesh.triangles.size(); ++t) faceId->InsertNextValue(f.face);
      pd->GetCellData()->AddArray(faceId);
      vtkFieldData* fd = pd->GetFieldData();
      addInt(fd, "face", static_cast<std::size_t>(f.face));
      addString(fd, "surface_type", f.surfaceType);
      addString(fd, "error", f.error);
      addString(fd, "model", m.path);
      setBlock(faces, k++, pd, ("face " + std::to_string(f.face)).c_str());
    }
    setBlock(root, index++, faces, m.name.c_str());
  }
  vtkNew<vtkMultiBlockDataSet> curves;
  unsigned k = 0;
  for (const auto& p : scene.pairs) {
    if (!hasContent(p)) continue;
    auto pd = curvesPolyData(pairResult(p, scene.tolerance));
    vtkFieldData* fd = pd->GetFieldData();
    addInt(fd, "face_a", static_cast<std::size_t>(p.faceA));
    addInt(fd, "face_b", static_cast<std::size_t>(p.faceB));
    addString(fd, "pair_status", p.status);
    setBlock(curves, k++, pd, pairName(p).c_str());
  }
  setBlock(root, index++, curves, "curves");
  if (hasWires(scene)) {
    auto pd = vtkSmartPointer<vtkPolyData>::New();
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    vtkNew<vtkCellArray> lines;
    auto wireId = named<vtkIntArray>("wire"), closed = named<vtkIntArray>("closed"), pieces = named<vtkIntArray>("pieces");
    for (std::size_t w = 0; w < scene.wires.size(); ++w) {
      const SceneWire& sw = scene.wires[w];
      if (sw.points.size() < 2) continue;
      const vtkIdType first = points->GetNumberOfPoints();
      for (const auto& p : sw.points) points->InsertNextPoint(p[0], p[1], p[2]);
      lines->InsertNextCell(static_cast<vtkIdType>(sw.points.size()) + (sw.closed ? 1 : 0));
      for (vtkIdType k = 0; k < static_cast<vtkIdType>(sw.points.size()); ++k) lines->InsertCellPoint(first + k);
      if (sw.closed) lines->InsertCellPoint(first);
      wireId->InsertNextValue(static_cast<int>(w));
      closed->InsertNextValue(sw.closed ? 1 : 0);
      pieces->InsertNextValue(static_cast<int>(sw.pieces));
    }
    pd->SetPoints(points);
    pd->SetLines(lines);
    for (auto* a : {wireId.Get(), closed.Get(), pieces.Get()}) pd->GetCellData()->AddArray(a);
    setBlock(root, index++, pd, "wires");
  }
  writeMultiBlock(root, path);
}

void writeSceneGltf(const Scene& scene, bool binary, std::ostream& out) {
  Box3 box;
  for (const auto& m : scene.models)
    for (const auto& f : m.faces)
      for (const auto& p : f.mesh.positions) box.add(p);
  for (const auto& p : scene.pairs) {
    for (std::size_t i = 0; i < p.curves.size(); ++i) {
      checkSameLength(p.curves[i], i);
      for (const auto& x : p.curves[i].points) box.add(x);
    }
    for (const auto& x : p.isolatedPoints) box.add(x.point);
  }
  const auto [origin, size] = originAndSize(box);

  Builder b;
  tinygltf::Node root;
  root.name = "zonotrace batch";
  root.translation = {origin[0], origin[1], origin[2]};
  nlohmann::json counts = nlohmann::json::object();
  for (const auto& m : scene.models) {
    const int material = b.addMaterial(m.name, m.colour, true);
    // Semi-transparent faces keep the curves behind them visible.
    if (m.colour[3] < 1.0) b.model.materials[static_cast<std::size_t>(material)].alphaMode = "BLEND";
    tinygltf::Node group;
    group.name = m.name;
    group.extras = toValue({{"model", m.path}});
    std::size_t drawn = 0;
    for (const auto& f : m.faces) {
      if (f.mesh.triangles.empty()) continue;
      tinygltf::Node node;
      node.name = "face " + std::to_string(f.face);
      node.mesh = b.addMesh(node.name, {trianglePrimitive(b, f.mesh, origin, "_UV", material)});
      node.extras = toValue({{"face", f.face}, {"surface_type", f.surfaceType}, {"triangles", f.mesh.triangles.size()}});
      group.children.push_back(b.addNode(std::move(node)));
      ++drawn;
    }
    counts[m.name] = drawn;
    root.children.push_back(b.addNode(std::move(group)));
  }
  tinygltf::Node curves;
  curves.name = "curves";
  const int curveMaterial = b.addMaterial("curve", {0.85, 0.08, 0.08, 1.0}, false);
  std::size_t pairs = 0;
  for (const auto& p : scene.pairs) {
    if (!hasContent(p)) continue;
    std::vector<tinygltf::Primitive> prims;
    for (const auto& c : p.curves)
      if (!c.points.empty()) prims.push_back(curvePrimitive(b, c, origin, curveMaterial));
    if (!p.isolatedPoints.empty()) prims.push_back(pointsPrimitive(b, p.isolatedPoints, origin, curveMaterial));
    if (prims.empty()) continue;  // only empty curves: nothing to draw, and a mesh needs a primitive
    tinygltf::Node node;
    node.name = pairName(p);
    node.mesh = b.addMesh(node.name, std::move(prims));
    node.extras = toValue({{"face_a", p.faceA}, {"face_b", p.faceB}, {"status", p.status},
                           {"curves", p.curves.size()}, {"isolated_points", p.isolatedPoints.size()}});
    curves.children.push_back(b.addNode(std::move(node)));
    ++pairs;
  }
  counts["curves"] = pairs;
  root.children.push_back(b.addNode(std::move(curves)));
  std::size_t wires = 0;
  if (hasWires(scene)) {
    const int wireMaterial = b.addMaterial("wire", {0.95, 0.80, 0.10, 1.0}, false);
    std::vector<tinygltf::Primitive> prims;
    for (const auto& w : scene.wires) {
      if (w.points.size() < 2) continue;
      tinygltf::Primitive prim;
      prim.mode = w.closed ? TINYGLTF_MODE_LINE_LOOP : TINYGLTF_MODE_LINE_STRIP;
      prim.attributes["POSITION"] = b.addFloats(relative(w.points, origin), 3, true);
      prim.material = wireMaterial;
      prims.push_back(std::move(prim));
    }
    wires = prims.size();
    tinygltf::Node node;
    node.name = "wires";
    node.extras = toValue({{"wires", wires}});
    node.mesh = b.addMesh(node.name, std::move(prims));
    root.children.push_back(b.addNode(std::move(node)));
  }
  counts["wires"] = wires;
  const int rootIndex = b.addNode(std::move(root));

  nlohmann::json info = scene.info.is_object() ? scene.info : nlohmann::json::object();
  info["tolerance"] = scene.tolerance;
  info["nodes"] = counts;
  info["origin"] = {origin[0], origin[1], origin[2]};
  info["model_size"] = size;
  info["positions"] =
      "float32, relative to the translation of node 'zonotrace batch' (= origin, the centre of the "
      "bounding box); add origin for model coordinates";
  info["attributes"] = "_UV = a face's own (u,v); _UV_A / _ST_B = a curve vertex's (u,v) on face I and (s,t) on face J";
  finishAndWrite(b, rootIndex, info, binary, false, out);
}

}  // namespace

void writeSceneFile(const Scene& scene, OutputFormat format, const std::string& path) {
  switch (format) {
    case OutputFormat::Vtm:
      writeVtmAtomically(path, [&](const std::string& p) { writeSceneVtm(scene, p); });
      return;
    case OutputFormat::Glb:
    case OutputFormat::Gltf:
      writeStreamAtomically(format, path, [&](std::ostream& o) { writeSceneGltf(scene, format == OutputFormat::Glb, o); });
      return;
    default:
      throw WriteError(std::string("cannot write ") + toString(format) + " to '" + path +
                       "': a scene (model faces and curves per face pair) needs vtm, glb or gltf");
  }
}

}  // namespace zonotrace::io
