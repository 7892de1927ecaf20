// glTF 2.0 / GLB writer (Debian's prebuilt tinygltf: no TINYGLTF_IMPLEMENTATION here).
// Layout: see zonotrace/io/write.hpp.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <sstream>

#include "gltf_support.hpp"
#include "zonotrace/io/format_writers.hpp"
#include "zonotrace/io/tessellate.hpp"

namespace zonotrace::io {
namespace {

using namespace detail;
using tinygltf::Value;

std::vector<float> plane3(const std::vector<Point2>& pts) {
  std::vector<float> out;
  out.reserve(pts.size() * 3);
  for (const auto& p : pts) out.insert(out.end(), {static_cast<float>(p[0]), static_cast<float>(p[1]), 0.0f});
  return out;
}

std::string curveName(std::size_t i, const IntersectionCurve& c) {
  std::string name = "curve " + std::to_string(i) + (c.closed ? " (closed" : " (open");
  if (c.tangential) name += ", tangential";
  return name + ")";
}

}  // namespace

void writeGltf(const IntersectionResult& r, const WriteOptions& options, bool binary, std::ostream& out) {
  if (options.withSurfaces && (!options.a || !options.b))
    throw WriteError("withSurfaces needs both patches (WriteOptions::a and ::b)");

  std::optional<SurfaceMesh> meshA, meshB;
  if (options.withSurfaces) {
    meshA = tessellate(*options.a, options.tolerance, options.maxSegments);
    meshB = tessellate(*options.b, options.tolerance, options.maxSegments);
  }

  Box3 box;
  for (std::size_t i = 0; i < r.curves.size(); ++i) {
    checkSameLength(r.curves[i], i);
    for (const auto& p : r.curves[i].points) box.add(p);
  }
  for (const auto& p : r.isolatedPoints) box.add(p.point);
  for (const auto* m : {meshA ? &*meshA : nullptr, meshB ? &*meshB : nullptr})
    if (m)
      for (const auto& p : m->positions) box.add(p);
  Vec3 half;
  const auto [origin, size] = originAndSize(box, &half);

  Builder b;
  tinygltf::Node root;
  root.name = "zonotrace result";
  root.translation = {origin[0], origin[1], origin[2]};

  const int curveMaterial = r.curves.empty() && r.isolatedPoints.empty()
                                ? -1
                                : b.addMaterial("curve", {0.85, 0.08, 0.08, 1.0}, false);

  for (std::size_t i = 0; i < r.curves.size(); ++i) {
    const auto& c = r.curves[i];
    tinygltf::Node node;
    node.name = curveName(i, c);
    nlohmann::json extras = {{"curve", i}, {"closed", c.closed}, {"tangential", c.tangential},
                             {"ends", c.ends}, {"vertices", c.points.size()}};
    node.extras = toValue(extras);
    if (!c.points.empty()) {
      node.mesh = b.addMesh("curve " + std::to_string(i), {curvePrimitive(b, c, origin, curveMaterial)});
    }
    root.children.push_back(b.addNode(std::move(node)));
  }
  // The certified splines, sampled (WriteOptions::splineSamples per segment; the polyline nodes
  // above stay the traced vertices).
  for (std::size_t i = 0; options.splineSamples > 0 && i < r.curves.size(); ++i) {
    const CurveSpline& sp = r.curves[i].spline;
    if (sp.segments() == 0) continue;
    IntersectionCurve sampled;  // open: a closed spline's last sample is its first
    for (const SplinePoint& p : sampleSpline(sp, options.splineSamples)) {
      sampled.points.push_back(p.point);
      sampled.uvA.push_back(p.uvA);
      sampled.stB.push_back(p.stB);
    }
    tinygltf::Node node;
    node.name = "curve " + std::to_string(i) + " spline";
    node.extras = toValue({{"curve", i}, {"segments", sp.segments()}, {"samples_per_segment", options.splineSamples},
                           {"bound", sp.bound}});
    node.mesh = b.addMesh(node.name, {curvePrimitive(b, sampled, origin, curveMaterial)});
    root.children.push_back(b.addNode(std::move(node)));
  }
  for (std::size_t i = 0; i < r.isolatedPoints.size(); ++i) {
    tinygltf::Node node;
    node.name = "isolated point " + std::to_string(i);
    node.mesh = b.addMesh(node.name, {pointsPrimitive(b, {r.isolatedPoints[i]}, origin, curveMaterial)});
    root.children.push_back(b.addNode(std::move(node)));
  }

  if (options.withSurfaces) {
    struct Item {
      const SurfaceMesh* mesh;
      const char* name;
      const char* attr;
      std::array<double, 4> colour;
    };
    for (const Item& it : {Item{&*meshA, "patch A", "_UV_A", {0.25, 0.45, 0.85, 1.0}},
                           Item{&*meshB, "patch B", "_ST_B", {0.95, 0.6, 0.2, 1.0}}}) {
      const tinygltf::Primitive prim =
          trianglePrimitive(b, *it.mesh, origin, it.attr, b.addMaterial(it.name, it.colour, true));
      tinygltf::Node node;
      node.name = it.name;
      node.mesh = b.addMesh(it.name, {prim});
      node.extras = toValue({{"segments", {it.mesh->segmentsU, it.mesh->segmentsV}},
                             {"triangles", it.mesh->triangles.size()}});
      root.children.push_back(b.addNode(std::move(node)));
    }
  }

  if (options.withParameterPlanes) {
    const int outlineMaterial = b.addMaterial("parameter plane outline", {0.2, 0.2, 0.2, 1.0}, false);
    const int planeCurveMaterial = curveMaterial >= 0 ? curveMaterial : outlineMaterial;
    for (int which = 0; which < 2; ++which) {
      std::vector<tinygltf::Primitive> prims;
      tinygltf::Primitive outline;
      outline.mode = TINYGLTF_MODE_LINE_LOOP;
      outline.attributes["POSITION"] = b.addFloats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, 3, true);
      outline.material = outlineMaterial;
      prims.push_back(outline);
      for (const auto& c : r.curves) {
        if (c.points.empty()) continue;
        tinygltf::Primitive prim;
        prim.mode = curveMode(c);
        prim.attributes["POSITION"] = b.addFloats(plane3(which == 0 ? c.uvA : c.stB), 3, true);
        prim.material = planeCurveMaterial;
        prims.push_back(prim);
      }
      if (!r.isolatedPoints.empty()) {
        std::vector<Point2> pts;
        for (const auto& p : r.isolatedPoints) pts.push_back(which == 0 ? p.uvA : p.stB);
        tinygltf::Primitive prim;
        prim.mode = TINYGLTF_MODE_POINTS;
        prim.attributes["POSITION"] = b.addFloats(plane3(pts), 3, true);
        prim.material = planeCurveMaterial;
        prims.push_back(prim);
      }
      tinygltf::Node node;
      node.name = which == 0 ? "parameter plane A" : "parameter plane B";
      node.mesh = b.addMesh(node.name, std::move(prims));
      // Beside the model (to its +x side), as large as the model.
      node.translation = {half[0] + (0.25 + 1.25 * which) * size, -0.5 * size, 0.0};
      node.scale = {size, size, size};
      node.extras = toValue({{"positions", which == 0 ? "(u,v,0) of patch A, scaled by the model size"
                                                      : "(s,t,0) of patch B, scaled by the model size"},
                             {"primitives", "0: unit square outline; then one per curve in order; "
                                            "last: isolated points (if any)"}});
      root.children.push_back(b.addNode(std::move(node)));
    }
  }

  const int rootIndex = b.addNode(std::move(root));
  nlohmann::json info = {
      {"status", toString(r.status)},
      {"tolerance", r.tolerance},
      {"stats",
       {{"box_pairs_tested", r.stats.boxPairsTested},
        {"box_pairs_pruned", r.stats.boxPairsPruned},
        {"leaves", r.stats.leaves},
        {"seconds", r.stats.seconds}}},
      {"curves", r.curves.size()},
      {"isolated_points", r.isolatedPoints.size()},
      {"overlaps", r.overlaps.size()},
      {"unresolved", r.unresolved.size()},
      {"origin", {origin[0], origin[1], origin[2]}},
      {"model_size", size},
      {"positions",
       "float32, relative to the translation of node 'zonotrace result' (= origin, the centre of the "
       "bounding box); add origin for model coordinates"},
      {"attributes", "_UV_A = (u,v) on patch A, _ST_B = (s,t) on patch B, of the same vertex"}};
  if (!r.statusReason.empty()) info["status_reason"] = r.statusReason;
  finishAndWrite(b, rootIndex, info, binary, options.jsonIndent >= 0, out);
}

}  // namespace zonotrace::io
