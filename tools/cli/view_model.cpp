// `zonotrace view`: the input (result .json, result or batch-scene .glb/.gltf) as the page's data
// (layout in view.hpp). The page does no parsing of glTF or of the result format itself, so a
// result and a scene look the same to it.
#include <tiny_gltf.h>  // Debian's shared tinygltf: no TINYGLTF_IMPLEMENTATION

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "view.hpp"
#include "zonotrace/io/tessellate.hpp"
#include "zonotrace/patch/case_file.hpp"
#include "zonotrace/result/intersection_result.hpp"

namespace zonotrace::cli::view {
namespace {

using nlohmann::json;

/// The page draws in float32 (WebGL): round to the nearest float and keep its shortest decimal
/// form, which nlohmann::json's shortest-round-trip output then prints (3-4x smaller pages).
double shortFloat(double x) {
  const float f = static_cast<float>(x);
  if (!std::isfinite(f)) return 0.0;
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, f);
  *res.ptr = '\0';
  return std::strtod(buf, nullptr);
}

struct Bounds {
  std::array<double, 3> lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::infinity()};
  std::array<double, 3> hi{-lo[0], -lo[1], -lo[2]};
  void add(const std::array<double, 3>& p) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  }
  bool empty() const { return !(lo[0] <= hi[0]); }
  std::array<double, 3> centre() const {
    if (empty()) return {0, 0, 0};
    return {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
  }
  double size() const {
    if (empty()) return 1.0;
    const double s = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    return s > 0 ? s : 1.0;
  }
};

json flat3(const std::vector<std::array<double, 3>>& pts, const std::array<double, 3>& origin) {
  json out = json::array();
  for (const auto& p : pts)
    for (int k = 0; k < 3; ++k) out.push_back(shortFloat(p[k] - origin[k]));
  return out;
}

json flat2(const std::vector<std::array<double, 2>>& pts) {
  json out = json::array();
  for (const auto& p : pts) out.push_back(shortFloat(p[0])), out.push_back(shortFloat(p[1]));
  return out;
}

double polylineLength(const std::vector<std::array<double, 3>>& pts, bool closed) {
  double len = 0;
  for (std::size_t i = 1; i < pts.size(); ++i)
    len += std::hypot(pts[i][0] - pts[i - 1][0], pts[i][1] - pts[i - 1][1], pts[i][2] - pts[i - 1][2]);
  if (closed && pts.size() > 2)
    len += std::hypot(pts[0][0] - pts.back()[0], pts[0][1] - pts.back()[1], pts[0][2] - pts.back()[2]);
  return len;
}

const char* curveKind(bool closed, bool tangential) {
  return tangential ? "tangential" : closed ? "closed" : "transversal";
}

json curveEntry(const IntersectionCurve& c, int pair, const std::array<double, 3>& origin) {
  if (c.uvA.size() != c.points.size() || c.stB.size() != c.points.size())
    throw std::runtime_error("a curve has " + std::to_string(c.points.size()) + " points but " +
                             std::to_string(c.uvA.size()) + " uv_a and " + std::to_string(c.stB.size()) + " st_b");
  return {{"pair", pair},
          {"kind", curveKind(c.closed, c.tangential)},
          {"closed", c.closed},
          {"tangential", c.tangential},
          {"ends", c.ends},
          {"length", polylineLength(c.points, c.closed)},
          {"xyz", flat3(c.points, origin)},
          {"uv", flat2(c.uvA)},
          {"st", flat2(c.stB)}};
}

json surfaceEntry(const std::string& name, const std::string& group, int face, std::array<double, 4> colour,
                  const std::vector<std::array<double, 3>>& xyz, const std::array<double, 3>& origin,
                  const std::vector<std::uint32_t>& index) {
  return {{"name", name}, {"group", group}, {"face", face}, {"color", colour},
          {"xyz", flat3(xyz, origin)}, {"index", index}};
}

json emptyData(const std::string& path, const std::string& kind) {
  return {{"source", std::filesystem::path(path).filename().string()},
          {"kind", kind},
          {"status", "complete"},
          {"status_reason", ""},
          {"tolerance", 0.0},
          {"curves", json::array()},
          {"points", json::array()},
          {"overlaps", json::array()},
          {"unresolved", json::array()},
          {"surfaces", json::array()},
          {"pairs", json::array()}};
}

// A closed outline of the parameter box [u0,u1]x[v0,v1] on the patch (8 samples per edge).
std::vector<std::array<double, 3>> boxOutline(const BezierPatch& p, const std::array<double, 4>& b) {
  std::vector<std::array<double, 3>> out;
  const int n = 8;
  const std::array<std::array<double, 2>, 5> corners{{{b[0], b[2]}, {b[1], b[2]}, {b[1], b[3]}, {b[0], b[3]}, {b[0], b[2]}}};
  for (int e = 0; e < 4; ++e)
    for (int i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) / n;
      out.push_back(p.evaluate(corners[e][0] + t * (corners[e + 1][0] - corners[e][0]),
                               corners[e][1] + t * (corners[e + 1][1] - corners[e][1])));
    }
  return out;
}

// ---- result .json ------------------------------------------------------------------------------------

json fromResult(const IntersectionResult& r, const std::string& path, const std::optional<IntersectionCase>& c) {
  std::optional<io::SurfaceMesh> meshA, meshB;
  if (c) {
    meshA = io::tessellate(c->a, 0.0, 64);
    meshB = io::tessellate(c->b, 0.0, 64);
  }
  Bounds box;
  for (const auto& curve : r.curves)
    for (const auto& p : curve.points) box.add(p);
  for (const auto& p : r.isolatedPoints) box.add(p.point);
  for (const auto* m : {meshA ? &*meshA : nullptr, meshB ? &*meshB : nullptr})
    if (m)
      for (const auto& p : m->positions) box.add(p);
  const auto origin = box.centre();

  json d = emptyData(path, "result");
  d["status"] = toString(r.status);
  d["status_reason"] = r.statusReason;
  d["tolerance"] = r.tolerance;
  d["origin"] = origin;
  d["size"] = box.size();
  json pair = {{"name", "A x B"}, {"face_a", -1}, {"face_b", -1}, {"status", toString(r.status)},
               {"curves", json::array()}, {"points", json::array()}};
  for (std::size_t i = 0; i < r.curves.size(); ++i) {
    d["curves"].push_back(curveEntry(r.curves[i], 0, origin));
    pair["curves"].push_back(i);
  }
  for (std::size_t i = 0; i < r.isolatedPoints.size(); ++i) {
    const auto& p = r.isolatedPoints[i];
    d["points"].push_back({{"pair", 0}, {"xyz", flat3({p.point}, origin)}, {"uv", flat2({p.uvA})}, {"st", flat2({p.stB})}});
    pair["points"].push_back(i);
  }
  for (const auto& o : r.overlaps) {
    std::vector<std::array<double, 3>> xyz;
    if (c)
      for (const auto& uv : o.uvA) xyz.push_back(c->a.evaluate(uv[0], uv[1]));
    d["overlaps"].push_back({{"pair", 0}, {"uv", flat2(o.uvA)}, {"st", flat2(o.stB)}, {"xyz", flat3(xyz, origin)}});
  }
  for (const auto& u : r.unresolved) {
    const auto xyz = c ? boxOutline(c->a, u.a) : std::vector<std::array<double, 3>>{};
    d["unresolved"].push_back({{"pair", 0}, {"a", u.a}, {"b", u.b}, {"reason", u.reason}, {"xyz", flat3(xyz, origin)}});
  }
  d["pairs"].push_back(pair);
  if (c) {
    for (int k = 0; k < 2; ++k) {
      const io::SurfaceMesh& m = k == 0 ? *meshA : *meshB;
      std::vector<std::uint32_t> index;
      for (const auto& t : m.triangles) index.insert(index.end(), t.begin(), t.end());
      // The colours of the glTF writer: A blue, B orange.
      d["surfaces"].push_back(surfaceEntry(k == 0 ? "patch A" : "patch B", k == 0 ? "a" : "b", -1,
                                           k == 0 ? std::array<double, 4>{0.25, 0.45, 0.85, 0.35}
                                                  : std::array<double, 4>{0.95, 0.6, 0.2, 0.35},
                                           m.positions, origin, index));
    }
  }
  d["counts"] = {{"curves", r.curves.size()},
                 {"points", r.isolatedPoints.size()},
                 {"overlaps", r.overlaps.size()},
                 {"unresolved", r.unresolved.size()},
                 {"pairs", 1}};
  return d;
}

// ---- .glb / .gltf (result or batch scene, as core/src/io writes them) ---------------------------------

json toJson(const tinygltf::Value& v) {
  if (v.IsBool()) return v.Get<bool>();
  if (v.IsInt()) return v.Get<int>();
  if (v.IsNumber()) return v.GetNumberAsDouble();
  if (v.IsString()) return v.Get<std::string>();
  if (v.IsArray()) {
    json a = json::array();
    for (std::size_t i = 0; i < v.ArrayLen(); ++i) a.push_back(toJson(v.Get(static_cast<int>(i))));
    return a;
  }
  if (v.IsObject()) {
    json o = json::object();
    for (const auto& key : v.Keys()) o[key] = toJson(v.Get(key));
    return o;
  }
  return nullptr;
}

class GltfReader {
 public:
  GltfReader(const tinygltf::Model& m, std::string path) : m_(m), path_(std::move(path)) {}

  /// Accessor `index` as doubles (float32 or unsigned integer components), `components` per element.
  std::vector<double> read(int index, int components) const {
    const auto& acc = m_.accessors.at(static_cast<std::size_t>(index));
    if (tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(acc.type)) != components)
      fail("accessor " + std::to_string(index) + " has the wrong type");
    const auto& view = m_.bufferViews.at(static_cast<std::size_t>(acc.bufferView));
    const auto& buf = m_.buffers.at(static_cast<std::size_t>(view.buffer));
    const int size = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(acc.componentType));
    const std::size_t stride = view.byteStride ? view.byteStride : static_cast<std::size_t>(size * components);
    const std::size_t base = view.byteOffset + acc.byteOffset;
    if (acc.count > 0 && base + (acc.count - 1) * stride + static_cast<std::size_t>(size * components) > buf.data.size())
      fail("accessor " + std::to_string(index) + " runs past its buffer");
    std::vector<double> out;
    out.reserve(acc.count * static_cast<std::size_t>(components));
    for (std::size_t i = 0; i < acc.count; ++i)
      for (int k = 0; k < components; ++k) {
        const unsigned char* p = buf.data.data() + base + i * stride + static_cast<std::size_t>(k * size);
        switch (acc.componentType) {
          case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); out.push_back(f); break; }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { std::uint32_t u; std::memcpy(&u, p, 4); out.push_back(u); break; }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { std::uint16_t u; std::memcpy(&u, p, 2); out.push_back(u); break; }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: out.push_back(*p); break;
          default: fail("accessor " + std::to_string(index) + ": unsupported component type");
        }
      }
    return out;
  }

  std::vector<std::array<double, 3>> positions(const tinygltf::Primitive& prim) const {
    const auto v = read(attribute(prim, "POSITION"), 3);
    std::vector<std::array<double, 3>> out(v.size() / 3);
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
    return out;
  }
  std::vector<std::array<double, 2>> params(const tinygltf::Primitive& prim, const char* name) const {
    const auto it = prim.attributes.find(name);
    if (it == prim.attributes.end()) return {};
    const auto v = read(it->second, 2);
    std::vector<std::array<double, 2>> out(v.size() / 2);
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = {v[2 * i], v[2 * i + 1]};
    return out;
  }
  int attribute(const tinygltf::Primitive& prim, const char* name) const {
    const auto it = prim.attributes.find(name);
    if (it == prim.attributes.end()) fail(std::string("a primitive has no ") + name);
    return it->second;
  }
  const tinygltf::Mesh* mesh(const tinygltf::Node& n) const {
    return n.mesh >= 0 ? &m_.meshes.at(static_cast<std::size_t>(n.mesh)) : nullptr;
  }
  const tinygltf::Node& node(int i) const { return m_.nodes.at(static_cast<std::size_t>(i)); }
  std::array<double, 4> colour(int material) const {
    if (material < 0) return {0.6, 0.6, 0.6, 0.35};
    const auto& c = m_.materials.at(static_cast<std::size_t>(material)).pbrMetallicRoughness.baseColorFactor;
    return {c.at(0), c.at(1), c.at(2), std::min(c.at(3), 0.35)};  // always see-through: curves lie on them
  }
  [[noreturn]] void fail(const std::string& what) const { throw std::runtime_error("'" + path_ + "': " + what); }

 private:
  const tinygltf::Model& m_;
  std::string path_;
};

IntersectionCurve curveFrom(const GltfReader& g, const tinygltf::Primitive& prim, const json& extras) {
  IntersectionCurve c;
  c.points = g.positions(prim);
  c.uvA = g.params(prim, "_UV_A");
  c.stB = g.params(prim, "_ST_B");
  c.closed = extras.is_object() && extras.contains("closed") ? extras["closed"].get<bool>()
                                                               : prim.mode == TINYGLTF_MODE_LINE_LOOP;
  c.tangential = extras.is_object() && extras.value("tangential", false);
  if (extras.is_object() && extras.contains("ends")) c.ends = extras["ends"].get<std::vector<std::string>>();
  if (c.uvA.empty()) c.uvA.assign(c.points.size(), {0, 0});
  if (c.stB.empty()) c.stB.assign(c.points.size(), {0, 0});
  return c;
}

void addSurface(json& d, const GltfReader& g, const tinygltf::Node& n, const std::string& name, const std::string& group,
                int face) {
  const auto* mesh = g.mesh(n);
  if (!mesh) return;
  for (const auto& prim : mesh->primitives) {
    if (prim.mode != TINYGLTF_MODE_TRIANGLES || prim.indices < 0) continue;
    std::vector<std::uint32_t> index;
    for (double i : g.read(prim.indices, 1)) index.push_back(static_cast<std::uint32_t>(i));
    d["surfaces"].push_back(surfaceEntry(name, group, face, g.colour(prim.material), g.positions(prim), {0, 0, 0}, index));
  }
}

json fromGltf(const std::string& path) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  const bool binary = std::filesystem::path(path).extension() == ".glb";
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                         : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  if (!ok) throw std::runtime_error("cannot read '" + path + "': " + (err.empty() ? "not glTF" : err));
  const GltfReader g(model, path);
  const json info = toJson(model.asset.extras).value("zonotrace", json::object());

  // The writers put everything under one root node, whose translation is the origin of the float32
  // positions: keep them relative (the page draws about the origin anyway).
  const tinygltf::Node* root = nullptr;
  for (const auto& n : model.nodes)
    if (n.name == "zonotrace result" || n.name == "zonotrace batch") root = &n;
  if (!root) g.fail("no node 'zonotrace result' or 'zonotrace batch' (not written by zonotrace)");
  const bool scene = root->name == "zonotrace batch";

  json d = emptyData(path, scene ? "scene" : "result");
  std::array<double, 3> origin{0, 0, 0};
  for (std::size_t k = 0; k < 3 && k < root->translation.size(); ++k) origin[k] = root->translation[k];
  d["origin"] = origin;
  d["size"] = info.value("model_size", 1.0);
  d["status"] = info.value("status", std::string("complete"));
  d["status_reason"] = info.value("status_reason", std::string());
  d["tolerance"] = info.value("tolerance", 0.0);
  const std::array<double, 3> zero{0, 0, 0};

  if (!scene) {
    json pair = {{"name", "A x B"}, {"face_a", -1}, {"face_b", -1}, {"status", d["status"]},
                 {"curves", json::array()}, {"points", json::array()}};
    for (int child : root->children) {
      const auto& n = g.node(child);
      const json extras = toJson(n.extras);
      if (n.name.rfind("curve ", 0) == 0) {
        const auto* mesh = g.mesh(n);
        IntersectionCurve c;
        if (mesh && !mesh->primitives.empty()) c = curveFrom(g, mesh->primitives[0], extras);
        pair["curves"].push_back(d["curves"].size());
        d["curves"].push_back(curveEntry(c, 0, zero));
      } else if (n.name.rfind("isolated point ", 0) == 0) {
        const auto* mesh = g.mesh(n);
        if (!mesh || mesh->primitives.empty()) continue;
        const auto& prim = mesh->primitives[0];
        const auto xyz = g.positions(prim);
        const auto uv = g.params(prim, "_UV_A"), st = g.params(prim, "_ST_B");
        for (std::size_t i = 0; i < xyz.size(); ++i) {
          pair["points"].push_back(d["points"].size());
          d["points"].push_back({{"pair", 0}, {"xyz", flat3({xyz[i]}, zero)},
                                 {"uv", flat2({i < uv.size() ? uv[i] : std::array<double, 2>{0, 0}})},
                                 {"st", flat2({i < st.size() ? st[i] : std::array<double, 2>{0, 0}})}});
        }
      } else if (n.name == "patch A" || n.name == "patch B") {
        addSurface(d, g, n, n.name, n.name == "patch A" ? "a" : "b", -1);
      }
    }
    d["pairs"].push_back(pair);
    d["counts"] = {{"curves", info.value("curves", d["curves"].size())},
                   {"points", info.value("isolated_points", d["points"].size())},
                   {"overlaps", info.value("overlaps", 0)},
                   {"unresolved", info.value("unresolved", 0)},
                   {"pairs", 1}};
    return d;
  }

  // Batch scene: one group node per model ("face N" children), then "curves" with "faces I-J" children.
  for (int child : root->children) {
    const auto& group = g.node(child);
    if (group.name == "curves") {
      for (int pc : group.children) {
        const auto& n = g.node(pc);
        const json extras = toJson(n.extras);
        const auto* mesh = g.mesh(n);
        const int pairIndex = static_cast<int>(d["pairs"].size());
        json pair = {{"name", n.name}, {"face_a", extras.value("face_a", -1)}, {"face_b", extras.value("face_b", -1)},
                     {"status", extras.value("status", std::string("complete"))},
                     {"curves", json::array()}, {"points", json::array()}};
        const std::size_t isolated = extras.value("isolated_points", std::size_t{0});
        if (mesh) {
          const std::size_t nCurves = mesh->primitives.size() - (isolated > 0 ? 1 : 0);
          for (std::size_t i = 0; i < mesh->primitives.size(); ++i) {
            const auto& prim = mesh->primitives[i];
            if (i < nCurves) {
              pair["curves"].push_back(d["curves"].size());
              d["curves"].push_back(curveEntry(curveFrom(g, prim, nullptr), pairIndex, zero));
            } else {
              const auto xyz = g.positions(prim);
              const auto uv = g.params(prim, "_UV_A"), st = g.params(prim, "_ST_B");
              for (std::size_t k = 0; k < xyz.size(); ++k) {
                pair["points"].push_back(d["points"].size());
                d["points"].push_back({{"pair", pairIndex}, {"xyz", flat3({xyz[k]}, zero)},
                                       {"uv", flat2({k < uv.size() ? uv[k] : std::array<double, 2>{0, 0}})},
                                       {"st", flat2({k < st.size() ? st[k] : std::array<double, 2>{0, 0}})}});
              }
            }
          }
        }
        d["pairs"].push_back(pair);
      }
    } else {
      for (int fc : group.children) {
        const auto& n = g.node(fc);
        addSurface(d, g, n, group.name + " " + n.name, group.name, toJson(n.extras).value("face", -1));
      }
    }
  }
  d["counts"] = {{"curves", d["curves"].size()}, {"points", d["points"].size()}, {"overlaps", 0},
                 {"unresolved", 0}, {"pairs", d["pairs"].size()}};
  return d;
}

}  // namespace

json readViewData(const std::string& path, const std::optional<std::string>& casePath) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (ext == ".glb" || ext == ".gltf") {
    if (casePath) throw std::invalid_argument("--case: only for a .json result (a .glb carries its own surfaces)");
    return fromGltf(path);
  }
  if (ext != ".json")
    throw std::invalid_argument("cannot view '" + path + "': use a result .json, or a .glb / .gltf result or batch scene");
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open '" + path + "'");
  IntersectionResult r;
  try {
    r = resultFromJson(json::parse(in));
  } catch (const json::exception& e) {
    throw std::runtime_error("'" + path + "' is not a result file (tests/cases/FORMAT.md): " + e.what());
  }
  std::optional<IntersectionCase> c;
  if (casePath) c = readCaseFile(*casePath);
  return fromResult(r, path, c);
}

}  // namespace zonotrace::cli::view
