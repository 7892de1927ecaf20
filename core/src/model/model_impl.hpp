#pragma once
// Private state of Model (OCCT handles for STEP faces; nothing for subdivision models).
#include <set>
#include <utility>
#include <vector>

#include <Geom_Surface.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Shape.hxx>

#include "trim_polygon.hpp"
#include "zonotrace/model/model.hpp"

namespace zonotrace::model {

struct Model::Impl {
  TopoDS_Shape shape;                          ///< STEP: the transferred shape (untransformed)
  std::vector<TopoDS_Face> faces;              ///< STEP: by face number
  std::vector<Handle(Geom_Surface)> surfaces;  ///< STEP: the face's surface (location applied)
  std::set<std::pair<int, int>> edgeAdjacent, vertexAdjacent;  ///< (min, max) face pairs
  std::vector<double> faceTolerance;          ///< STEP: largest edge tolerance of the face (trim classification)
  std::vector<TrimPolygon> trims;              ///< STEP: fast trim classification (exact classifier where it is undecided)
  std::vector<ParamBox> pcurveBounds;          ///< STEP: the (u,v) box of the face's pcurves (BRepTools::UVBounds), uncapped
  std::vector<BezierPatch> original;           ///< patches before transform (for projections)
  AffineMap transform{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  bool transformed = false;
};

struct ModelBuilder {
  static void loadStep(Model& m, const std::string& path);
  static void loadMesh(Model& m, const std::string& path);
  static std::string& path(Model& m) { return m.path_; }
  static std::string& kind(Model& m) { return m.kind_; }
  static std::vector<FaceInfo>& faces(Model& m) { return m.faces_; }
  static std::vector<FacePatch>& patches(Model& m) { return m.patches_; }
  static FileLosses& losses(Model& m) { return m.losses_; }
  static Model::Impl& impl(Model& m) { return *m.impl_; }
};

Vec3 applyAffine(const AffineMap& m, const Vec3& p);

}  // namespace zonotrace::model
