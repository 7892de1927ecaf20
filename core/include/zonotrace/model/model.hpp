#pragma once
// Model — the faces of a STEP solid or of a Catmull–Clark subdivision surface, each split into
// Bézier patches over known sub-rectangles of the face's own (u,v).
//
// Contract
// - STEP: faces are numbered from 0 in TopExp_Explorer(shape, TopAbs_FACE) order. B-spline and
//   Bézier surfaces are split at their knots (restricted to the face's UV bounds); planes,
//   cylinders, cones, spheres, tori (and other surfaces GeomConvert converts exactly) become
//   rational Bézier patches over the face's UV bounds (at most half a period per piece in a
//   periodic direction). Every patch is checked to be its face (its face box inside the face's
//   bounds, its corners and centre at their face parameters). A face that cannot be converted
//   exactly, or fails the check, keeps an `error` and no patches: it is reported, never dropped
//   silently.
// - Subdivision (.obj/.off): a Catmull–Clark control mesh; faces are OpenSubdiv's ptex faces
//   (one per quad, one per corner of a non-quad), each with the unit square as (u,v).
// - faceParams(patch, s, t) maps a patch parameter point to the face's (u,v); classify()
//   decides whether a face point lies inside the face's trimming loops: OnBoundary when it is
//   within tol2d = min(tol3d / sqrt(|S_u|² + |S_v|²), 1e-3) of a trim's pcurve (a band of at
//   most tol3d in 3D, to first order), else Inside/Outside.
//   The answer is about the surface point: on a periodic face whose pcurves span more than a
//   period, (u, v) and (u ± period, v) are one point, inside if either representative is.
//   STEP faces answer from polygons of their pcurves (deflection 1e-9 of the face's parameter
//   extent, per-chord margins, src/model/trim_polygon.hpp) and ask OpenCASCADE's exact
//   BRepClass_FaceClassifier only in the thin shell where the polygon cannot decide; the test
//   TrimClassification compares both on ~65 000 random and adversarial near-trim points.
// - tessellateFace(face, deflection) triangulates a STEP face for display (trims included).
// - Loading errors (missing file, not STEP/OBJ/OFF, unreadable, no faces) throw ModelError
//   with one clear sentence naming the file.
// - The third-party readers run in a forked child process: OCCT's STEP reader (the child sends
//   the transferred shape back, BinTools, with the loss counts) and OpenMesh's OBJ/OFF reader
//   (the child sends the points and faces). A crash, abort or hang of a reader on a bad file is
//   a ModelError naming the file and the signal (or the time limit, ZT_READER_TIMEOUT seconds,
//   default 600, after which the child is killed), and the caller survives. Assumptions: models
//   are loaded before the caller starts other threads (fork copies only the calling thread, so a
//   lock held elsewhere would stay held in the child; the batch loads them first), and glibc's
//   malloc, which is fork-safe.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "zonotrace/patch/bezier_patch.hpp"
#include "zonotrace/result/intersection_result.hpp"

namespace zonotrace::model {

class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class TrimClass { Inside, Outside, OnBoundary };

/// One Bézier patch of a face. `patch` is in model coordinates (after any transform).
struct FacePatch {
  BezierPatch patch;
  int face = -1;
  int indexInFace = 0;
  ParamBox faceBox;      ///< the face (u,v) rectangle the patch covers (corner images)
  bool affineMap = true; ///< face (u,v) is an affine image of the patch (s,t) (else: exact projection)
};

struct FaceInfo {
  int index = -1;
  std::string surfaceType;        ///< "plane", "cylinder", "cone", "sphere", "torus", "bspline", "bezier", "revolution", "extrusion", "subdivision", ...
  ParamBox bounds;                ///< the face's (u,v) bounds (not [0,1]² in general)
  std::vector<std::size_t> patches;  ///< indices into Model::patches()
  std::string error;              ///< non-empty: not converted (why), no patches
  bool trimmed = true;            ///< false: the face is its whole parameter rectangle
};

/// A display triangulation of one face, in model coordinates (after any transform).
struct FaceMesh {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;   ///< unit, one per position, on the face's material-outside side (its orientation)
  std::vector<Point2> params;  ///< the face (u,v) of each position
  std::vector<std::array<std::uint32_t, 3>> triangles;  ///< counter-clockwise seen from the normals' side
};

/// What a STEP file declares that did not reach the model (a file cut short inside its DATA
/// section, entities missing or dangling). Such faces are not in faces(): only counted.
struct FileLosses {
  /// Faces the file's shells refer to that are missing from it (unresolved references), plus
  /// face entities OpenCASCADE read but could not transfer into the shape.
  std::size_t facesLost = 0;
  /// Entities OpenCASCADE reported load failures for (unresolved references, bad parameters).
  std::size_t entitiesFailed = 0;
};

/// 3×4 row-major [R|t]: x' = R x + t.
using AffineMap = std::array<double, 12>;
/// Parses "r00,r01,r02,t0,r10,...": exactly twelve finite comma-separated numbers; throws std::invalid_argument.
AffineMap parseAffineMap(const std::string& text);

class Model {
 public:
  Model();
  ~Model();
  Model(Model&&) noexcept;
  Model& operator=(Model&&) noexcept;

  /// Reads a STEP (.step/.stp) or mesh (.obj/.off) file. Throws ModelError.
  static Model load(const std::string& path);

  const std::string& path() const { return path_; }
  const std::string& kind() const { return kind_; }  ///< "step" or "subdivision"
  const std::vector<FaceInfo>& faces() const { return faces_; }
  const std::vector<FacePatch>& patches() const { return patches_; }
  std::size_t convertedFaceCount() const;
  /// STEP: faces and entities of the file lost on reading (all zero for a sound file and for meshes).
  const FileLosses& fileLosses() const { return losses_; }

  /// Applies x' = R x + t to every patch (the trims live in (u,v) and do not change).
  void transform(const AffineMap& m);

  /// The face (u,v) of patch point (s,t) in [0,1]².
  Point2 faceParams(std::size_t patch, double s, double t) const;
  /// Point of the face's surface at face (u,v), in model coordinates (after transform).
  Vec3 evaluateFace(int face, double u, double v) const;
  /// Where face (u,v) lies w.r.t. the face's trimming loops; `tol3d` is widened to (u,v) locally.
  TrimClass classify(int face, double u, double v, double tol3d) const;
  /// Display triangulation of STEP face `face` (OpenCASCADE BRepMesh_IncrementalMesh on the trimmed
  /// face, so holes and outer loops show), chord deviation at most `deflection` (model units, > 0)
  /// and angular deviation at most 0.25 rad. Also for faces that were not converted to patches.
  /// Positions and normals include transform(). No triangles when OCCT cannot mesh the face.
  /// Not thread-safe: OCCT keeps the triangulation in the face (call it from one thread).
  /// Subdivision faces are untrimmed and exactly their Bézier patches: tessellate those instead
  /// (io::tessellate) — for them this throws ModelError.
  FaceMesh tessellateFace(int face, double deflection) const;
  /// 2 = the faces share an edge, 1 = share only a vertex, 0 = disjoint boundaries.
  int adjacency(int faceA, int faceB) const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::string path_, kind_;
  std::vector<FaceInfo> faces_;
  std::vector<FacePatch> patches_;
  FileLosses losses_;
  std::unique_ptr<Impl> impl_;
  friend struct ModelBuilder;
};

/// The reference engine: OpenCASCADE's GeomInt_IntSS on the two patches as Geom_BezierSurface
/// (not certified; for cross-checks and while the certified engine is unavailable).
IntersectionResult occtIntersect(const BezierPatch& a, const BezierPatch& b, double tolerance);

namespace detail {
/// Tests only: when set, called in a reader's child process before it reads (to simulate OCCT or
/// OpenMesh crashing or hanging there). Never set in the product.
extern void (*readerChildHook)();
}  // namespace detail

}  // namespace zonotrace::model
