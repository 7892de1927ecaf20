#pragma once
// Private to zonotrace::io: the glTF building blocks shared by the result writer (gltf_writer.cpp)
// and the batch scene writer (scene_writer.cpp). Debian's prebuilt tinygltf: no
// TINYGLTF_IMPLEMENTATION here.
#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <ostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "zonotrace/io/tessellate.hpp"
#include "zonotrace/io/write.hpp"

namespace zonotrace::io::detail {

using tinygltf::Value;

inline Value toValue(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return Value();
    case nlohmann::json::value_t::boolean: return Value(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned: {
      const double d = j.get<double>();
      if (std::abs(d) <= static_cast<double>(std::numeric_limits<int>::max())) return Value(j.get<int>());
      return Value(d);
    }
    case nlohmann::json::value_t::number_float: return Value(j.get<double>());
    case nlohmann::json::value_t::string: return Value(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      Value::Array a;
      for (const auto& e : j) a.push_back(toValue(e));
      return Value(std::move(a));
    }
    case nlohmann::json::value_t::object: {
      Value::Object o;
      for (auto it = j.begin(); it != j.end(); ++it) o.emplace(it.key(), toValue(it.value()));
      return Value(std::move(o));
    }
    default: return Value();
  }
}

struct Box3 {
  Vec3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  bool empty() const { return lo[0] > hi[0]; }
  void add(const Vec3& p) {
    for (int k = 0; k < 3; ++k)
      if (std::isfinite(p[k])) {
        lo[k] = std::min(lo[k], p[k]);
        hi[k] = std::max(hi[k], p[k]);
      }
  }
};

/// Accumulates one buffer, its views and accessors.
class Builder {
 public:
  tinygltf::Model model;

  Builder() { model.buffers.emplace_back(); }

  /// A float accessor of `components` (2 or 3) per element, optionally with min/max.
  int addFloats(const std::vector<float>& data, int components, bool bounds) {
    const int view = addView(data.data(), data.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
    tinygltf::Accessor acc;
    acc.bufferView = view;
    acc.byteOffset = 0;
    acc.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    acc.count = data.size() / static_cast<std::size_t>(components);
    acc.type = components == 2 ? TINYGLTF_TYPE_VEC2 : TINYGLTF_TYPE_VEC3;
    if (bounds) {
      acc.minValues.assign(static_cast<std::size_t>(components), HUGE_VAL);
      acc.maxValues.assign(static_cast<std::size_t>(components), -HUGE_VAL);
      for (std::size_t i = 0; i < data.size(); ++i) {
        const auto k = i % static_cast<std::size_t>(components);
        acc.minValues[k] = std::min(acc.minValues[k], static_cast<double>(data[i]));
        acc.maxValues[k] = std::max(acc.maxValues[k], static_cast<double>(data[i]));
      }
    }
    model.accessors.push_back(std::move(acc));
    return static_cast<int>(model.accessors.size() - 1);
  }

  int addIndices(const std::vector<std::uint32_t>& idx) {
    const int view = addView(idx.data(), idx.size() * sizeof(std::uint32_t), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    tinygltf::Accessor acc;
    acc.bufferView = view;
    acc.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    acc.count = idx.size();
    acc.type = TINYGLTF_TYPE_SCALAR;
    model.accessors.push_back(std::move(acc));
    return static_cast<int>(model.accessors.size() - 1);
  }

  int addMaterial(const std::string& name, std::array<double, 4> colour, bool doubleSided) {
    tinygltf::Material m;
    m.name = name;
    m.pbrMetallicRoughness.baseColorFactor = {colour[0], colour[1], colour[2], colour[3]};
    m.pbrMetallicRoughness.metallicFactor = 0.0;
    m.pbrMetallicRoughness.roughnessFactor = 0.7;
    m.doubleSided = doubleSided;
    model.materials.push_back(std::move(m));
    return static_cast<int>(model.materials.size() - 1);
  }

  int addMesh(const std::string& name, std::vector<tinygltf::Primitive> prims) {
    tinygltf::Mesh mesh;
    mesh.name = name;
    mesh.primitives = std::move(prims);
    model.meshes.push_back(std::move(mesh));
    return static_cast<int>(model.meshes.size() - 1);
  }

  int addNode(tinygltf::Node node) {
    model.nodes.push_back(std::move(node));
    return static_cast<int>(model.nodes.size() - 1);
  }

  bool hasData() const { return !model.buffers[0].data.empty(); }

 private:
  int addView(const void* bytes, std::size_t size, int target) {
    auto& data = model.buffers[0].data;
    while (data.size() % 4 != 0) data.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = data.size();
    view.byteLength = size;
    view.target = target;
    const auto* p = static_cast<const unsigned char*>(bytes);
    data.insert(data.end(), p, p + size);
    model.bufferViews.push_back(view);
    return static_cast<int>(model.bufferViews.size() - 1);
  }
};

inline std::vector<float> relative(const std::vector<Point3>& pts, const Vec3& origin) {
  std::vector<float> out;
  out.reserve(pts.size() * 3);
  for (const auto& p : pts)
    for (int k = 0; k < 3; ++k) out.push_back(static_cast<float>(p[static_cast<std::size_t>(k)] - origin[static_cast<std::size_t>(k)]));
  return out;
}

inline std::vector<float> flat2(const std::vector<Point2>& pts) {
  std::vector<float> out;
  out.reserve(pts.size() * 2);
  for (const auto& p : pts) out.insert(out.end(), {static_cast<float>(p[0]), static_cast<float>(p[1])});
  return out;
}

inline int curveMode(const IntersectionCurve& c) {
  if (c.points.size() < 2) return TINYGLTF_MODE_POINTS;
  return c.closed ? TINYGLTF_MODE_LINE_LOOP : TINYGLTF_MODE_LINE_STRIP;
}

inline void checkSameLength(const IntersectionCurve& c, std::size_t i) {
  if (c.uvA.size() != c.points.size() || c.stB.size() != c.points.size())
    throw WriteError("curve " + std::to_string(i) + ": points, uv_a and st_b differ in length (" +
                     std::to_string(c.points.size()) + ", " + std::to_string(c.uvA.size()) + ", " +
                     std::to_string(c.stB.size()) + ")");
}

/// A TRIANGLES primitive of `mesh`: POSITION relative to `origin`, unit NORMAL, the mesh's
/// parameters as attribute `paramAttribute` (e.g. "_UV_A"), uint32 indices.
inline tinygltf::Primitive trianglePrimitive(Builder& b, const SurfaceMesh& mesh, const Vec3& origin,
                                             const char* paramAttribute, int material) {
  std::vector<float> normals;
  normals.reserve(mesh.normals.size() * 3);
  for (const auto& n : mesh.normals) {
    // Renormalise in float so the validator's unit-length check holds exactly enough.
    const float x = static_cast<float>(n[0]), y = static_cast<float>(n[1]), z = static_cast<float>(n[2]);
    const float len = std::sqrt(x * x + y * y + z * z);
    normals.insert(normals.end(), {x / len, y / len, z / len});
  }
  std::vector<std::uint32_t> idx;
  idx.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles) idx.insert(idx.end(), t.begin(), t.end());
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] = b.addFloats(relative(mesh.positions, origin), 3, true);
  prim.attributes["NORMAL"] = b.addFloats(normals, 3, false);
  prim.attributes[paramAttribute] = b.addFloats(flat2(mesh.params), 2, false);
  prim.indices = b.addIndices(idx);
  prim.material = material;
  return prim;
}

/// One curve as LINE_LOOP / LINE_STRIP / POINTS (curveMode) with POSITION relative to `origin`,
/// _UV_A and _ST_B. The curve must not be empty.
inline tinygltf::Primitive curvePrimitive(Builder& b, const IntersectionCurve& c, const Vec3& origin, int material) {
  tinygltf::Primitive prim;
  prim.mode = curveMode(c);
  prim.attributes["POSITION"] = b.addFloats(relative(c.points, origin), 3, true);
  prim.attributes["_UV_A"] = b.addFloats(flat2(c.uvA), 2, false);
  prim.attributes["_ST_B"] = b.addFloats(flat2(c.stB), 2, false);
  prim.material = material;
  return prim;
}

/// Isolated points as one POINTS primitive with POSITION, _UV_A, _ST_B.
inline tinygltf::Primitive pointsPrimitive(Builder& b, const std::vector<IsolatedPoint>& pts, const Vec3& origin,
                                           int material) {
  std::vector<Point3> xyz;
  std::vector<Point2> uv, st;
  for (const auto& p : pts) {
    xyz.push_back(p.point);
    uv.push_back(p.uvA);
    st.push_back(p.stB);
  }
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_POINTS;
  prim.attributes["POSITION"] = b.addFloats(relative(xyz, origin), 3, true);
  prim.attributes["_UV_A"] = b.addFloats(flat2(uv), 2, false);
  prim.attributes["_ST_B"] = b.addFloats(flat2(st), 2, false);
  prim.material = material;
  return prim;
}

/// The centre of `box` (origin of the float32 positions) and the largest extent (1 when empty).
inline std::pair<Vec3, double> originAndSize(const Box3& box, Vec3* halfExtent = nullptr) {
  Vec3 origin{0, 0, 0}, half{0.5, 0.5, 0.5};
  if (!box.empty())
    for (std::size_t k = 0; k < 3; ++k) {
      origin[k] = 0.5 * (box.lo[k] + box.hi[k]);
      half[k] = 0.5 * (box.hi[k] - box.lo[k]);
    }
  double size = 2.0 * std::max({half[0], half[1], half[2]});
  if (!(size > 0) || !std::isfinite(size)) size = 1.0;
  if (halfExtent != nullptr) *halfExtent = half;
  return {origin, size};
}

/// Makes `rootNode` the one node of the default scene, sets the asset (extras.zonotrace = `info`)
/// and writes .gltf (binary = false) or .glb to `out`. Throws WriteError.
inline void finishAndWrite(Builder& b, int rootNode, const nlohmann::json& info, bool binary, bool pretty,
                           std::ostream& out) {
  tinygltf::Scene scene;
  scene.name = "zonotrace";
  scene.nodes = {rootNode};
  b.model.scenes.push_back(scene);
  b.model.defaultScene = 0;
  b.model.asset.version = "2.0";
  b.model.asset.generator = std::string("zonotrace ") + ZT_VERSION;
  b.model.asset.extras = toValue({{"zonotrace", info}});
  if (!b.hasData()) b.model.buffers.clear();  // an empty buffer is invalid glTF
  tinygltf::TinyGLTF gltf;
  if (!gltf.WriteGltfSceneToStream(&b.model, out, pretty, binary))
    throw WriteError(std::string("tinygltf could not write the ") + (binary ? "glb" : "gltf"));
  if (!out) throw WriteError(std::string("writing ") + (binary ? "glb" : "gltf") + " failed: the output stream reported an error");
}

}  // namespace zonotrace::io::detail
