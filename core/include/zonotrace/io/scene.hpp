#pragma once
// Scene writer: the faces of one or two models as triangle meshes plus the intersection curves
// grouped by face pair — the picture of a batch job (`zonotrace batch ... -o OUT.vtm|OUT.glb`).
// Plain data in, so zonotrace::io stays free of the model library: zonotrace::batch fills the
// Scene from its models and records.
//
// Faces whose mesh has no triangles are left out of both formats (VTK drops empty blocks anyway).
//
// vtm (writeSceneFile("x.vtm"): x.vtm plus the folder "x/" of .vtp pieces, as in write.hpp). Blocks:
//   <SceneModel::name> (e.g. "model_a", "model_b") — a multiblock, one polydata per face, named
//       "face N": triangles; point data Normals (unit), uv (the face's own (u,v)); cell data face
//       (int, N); field data face (int), surface_type, error, model (string: the model's path).
//   curves — a multiblock, one polydata per SceneCurves, named "faces I-J" (I on the first model,
//       J on the second, or both on the one model): the "curves" layout of write.hpp (polylines of
//       the 3D points, vertex cells for isolated points, point data uv_a / st_b in the faces' own
//       parameters and curve_id, cell data closed / tangential / kind / item_id / ends, the
//       result field data: status = complete unless the pair was not, status_reason = its error)
//       plus field data face_a, face_b (int) and pair_status (complete | incomplete | error).
//   wires (when there are any) — one polydata: a polyline per wire (the curves joined across face
//       pairs, zonotrace/batch/section.hpp), cell data wire (its index in the summary's wires),
//       closed, pieces (how many face-pair curves it joins).
// glb / gltf: one scene; root node "zonotrace batch" whose translation is the centre of the bounding
//   box of every mesh and curve; every POSITION is float32 relative to it (as in write.hpp;
//   asset.extras.zonotrace says so and holds Scene::info). Below the root:
//     one node per model (its name), children "face N": TRIANGLES with POSITION, NORMAL, _UV (face
//       (u,v)) and indices; one material per model (SceneModel::colour, alpha blended when
//       colour[3] < 1, double-sided);
//     node "curves", children "faces I-J": one primitive per curve (LINE_LOOP closed, LINE_STRIP
//       open, POINTS for a one-vertex curve) with _UV_A / _ST_B, one POINTS primitive for the
//       isolated points; material "curve" (red). Node extras: face_a, face_b, status, curves.
//     node "wires" (when there are any): one mesh, a LINE_LOOP (closed) or LINE_STRIP primitive
//       per wire, POSITION only, material "wire" (yellow); extras wires (count).
// Other formats (json, vtp) throw WriteError: they hold one result, not a scene.
#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "zonotrace/io/tessellate.hpp"
#include "zonotrace/io/write.hpp"

namespace zonotrace::io {

struct SceneFace {
  int face = -1;
  std::string surfaceType;  ///< e.g. "plane", "bspline", "subdivision"
  std::string error;        ///< why the face has no Bézier patches (it is still drawn), or empty
  SurfaceMesh mesh;         ///< params = the face's own (u,v); segmentsU/V unused (0)
};

struct SceneModel {
  std::string name;  ///< block / node name, e.g. "model_a"
  std::string path;  ///< the model file
  std::array<double, 4> colour{0.62, 0.62, 0.62, 0.45};  ///< glTF base colour (RGBA)
  std::vector<SceneFace> faces;
};

struct SceneCurves {
  int faceA = -1, faceB = -1;
  std::string status = "complete";  ///< complete | incomplete | error
  std::string error;
  std::vector<IntersectionCurve> curves;  ///< uvA / stB in the faces' own parameters
  std::vector<IsolatedPoint> isolatedPoints;
};

/// A wire: curves of neighbouring face pairs joined end to end (their (u,v) are per face: not kept).
struct SceneWire {
  std::vector<Point3> points;  ///< closed: the first point not repeated
  bool closed = false;
  std::size_t pieces = 0;
};

struct Scene {
  std::vector<SceneModel> models;
  std::vector<SceneCurves> pairs;  ///< only pairs with curves or isolated points are written
  std::vector<SceneWire> wires;    ///< wires with fewer than 2 points are not drawn
  double tolerance = 0;            ///< of the curves
  nlohmann::json info = nlohmann::json::object();  ///< glTF asset.extras.zonotrace (e.g. the job summary)
};

/// Writes `scene` as vtm, glb or gltf to `path`, all or nothing (a temporary first, as writeFile).
/// Throws WriteError "cannot write <format> to '<path>': <reason>".
void writeSceneFile(const Scene& scene, OutputFormat format, const std::string& path);

}  // namespace zonotrace::io
