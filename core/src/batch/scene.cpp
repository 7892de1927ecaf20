// The picture of a batch job: models → face meshes, records → curves per face pair → io::writeSceneFile.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "zonotrace/batch/batch.hpp"
#include "zonotrace/batch/section.hpp"
#ifdef ZT_HAVE_IO
#include "zonotrace/io/scene.hpp"
#include "zonotrace/io/tessellate.hpp"
#endif

namespace zonotrace::batch {

#ifdef ZT_HAVE_IO
namespace {

/// Diagonal of the control points' bounding box of every patch of the models (an upper bound of
/// the models' size: the patches lie in their control hulls).
double modelsSize(const model::Model& a, const model::Model* b) {
  Vec3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (const model::Model* m : {&a, b}) {
    if (m == nullptr) continue;
    for (const auto& fp : m->patches())
      for (const auto& p : fp.patch.points())
        for (std::size_t k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  }
  if (lo[0] > hi[0]) return 1.0;
  return std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

/// A subdivision face is untrimmed and exactly its Bézier patches: their grids, joined, with the
/// parameters mapped to the face's (u,v). (model::Model::tessellateFace is for STEP faces.)
io::SurfaceMesh patchesMesh(const model::Model& m, const model::FaceInfo& f, double deflection) {
  io::SurfaceMesh out;
  for (std::size_t p : f.patches) {
    const io::SurfaceMesh g = io::tessellate(m.patches()[p].patch, deflection, 32);
    const auto offset = static_cast<std::uint32_t>(out.positions.size());
    out.positions.insert(out.positions.end(), g.positions.begin(), g.positions.end());
    out.normals.insert(out.normals.end(), g.normals.begin(), g.normals.end());
    for (const auto& st : g.params) out.params.push_back(m.faceParams(p, st[0], st[1]));
    for (const auto& t : g.triangles) out.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  }
  return out;
}

io::SceneModel sceneModel(const model::Model& m, const std::string& name, std::array<double, 4> colour,
                          double deflection) {
  io::SceneModel sm;
  sm.name = name;
  sm.path = m.path();
  sm.colour = colour;
  for (const auto& f : m.faces()) {
    io::SceneFace sf;
    sf.face = f.index;
    sf.surfaceType = f.surfaceType;
    sf.error = f.error;
    if (m.kind() == "step") {
      model::FaceMesh fm = m.tessellateFace(f.index, deflection);
      sf.mesh.positions = std::move(fm.positions);
      sf.mesh.normals = std::move(fm.normals);
      sf.mesh.params = std::move(fm.params);
      sf.mesh.triangles = std::move(fm.triangles);
    } else {
      sf.mesh = patchesMesh(m, f, deflection);
    }
    sm.faces.push_back(std::move(sf));
  }
  return sm;
}

}  // namespace
#endif

void writeScene(const model::Model& a, const model::Model* b, const std::vector<FacePairRecord>& records,
                double tolerance, const nlohmann::json& summary, const std::string& path) {
#ifdef ZT_HAVE_IO
  io::OutputFormat format;
  try {
    format = io::formatFromExtension(path);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  const double deflection = 1e-3 * modelsSize(a, b);
  io::Scene scene;
  scene.tolerance = tolerance;
  scene.info = {{"summary", summary}};
  scene.models.push_back(sceneModel(a, "model_a", {0.62, 0.62, 0.62, 0.45}, deflection));
  if (b != nullptr) scene.models.push_back(sceneModel(*b, "model_b", {0.30, 0.50, 0.90, 0.45}, deflection));
  for (const auto& r : records) {
    io::SceneCurves c;
    c.faceA = r.faceA;
    c.faceB = r.faceB;
    c.status = r.status;
    c.error = r.error;
    c.curves = r.curves;
    c.isolatedPoints = r.isolatedPoints;
    scene.pairs.push_back(std::move(c));
  }
  // The curves joined across face pairs (as in the summary; section.hpp).
  JoinOptions jo;
  jo.tolerance = tolerance;
  jo.edgeToleranceA = faceEdgeTolerances(a);
  jo.edgeToleranceB = faceEdgeTolerances(b != nullptr ? *b : a);
  const Section section = joinCurves(records, jo);
  for (std::size_t w = 0; w < section.wires.size(); ++w)
    scene.wires.push_back({wirePoints(section, w, records), section.wires[w].closed, section.wires[w].pieces.size()});
  io::writeSceneFile(scene, format, path);  // io::WriteError is a std::runtime_error
#else
  (void)a, (void)b, (void)records, (void)tolerance, (void)summary;
  throw std::runtime_error("cannot write " + path + ": built without the writers (zonotrace::io)");
#endif
}

}  // namespace zonotrace::batch
