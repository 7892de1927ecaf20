// VTK XML writers: .vtp (curves) and .vtm (curves, surfaces, parameter planes, search leaves).
// Layout: see zonotrace/io/write.hpp.
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCharArray.h>
#include <vtkCompositeDataSet.h>
#include <vtkDoubleArray.h>
#include <vtkErrorCode.h>
#include <vtkFieldData.h>
#include <vtkInformation.h>
#include <vtkIntArray.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkTypeUInt64Array.h>
#include <vtkXMLMultiBlockDataWriter.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <cstring>
#include <initializer_list>
#include <ostream>

#include "vtk_support.hpp"
#include "zonotrace/io/format_writers.hpp"
#include "zonotrace/io/tessellate.hpp"

namespace zonotrace::io {
namespace detail {

// vtkErrorCode::GetStringFromErrorCode lives in CommonMisc, which zonotrace::io does not link.
std::string vtkErrorText(unsigned long code) {
  switch (code) {
    case vtkErrorCode::FileNotFoundError: return "file not found";
    case vtkErrorCode::CannotOpenFileError: return "cannot open the file";
    case vtkErrorCode::NoFileNameError: return "no file name";
    case vtkErrorCode::OutOfDiskSpaceError: return "out of disk space";
    case vtkErrorCode::NoError: return "the writer reported failure";
    default: return "error code " + std::to_string(code) + (code < vtkErrorCode::FirstVTKErrorCode ? std::string(" (") + std::strerror(static_cast<int>(code)) + ")" : "");
  }
}

enum Kind : char {
  kCurve = 0,
  kIsolatedPoint = 1,
  kOverlapBoundary = 2,
  kOutline = 3,
  kUnresolvedBox = 4,
  kSplineSamples = 5,
  kSplineKnot = 6
};

void addString(vtkFieldData* fd, const char* name, const std::string& value) {
  auto a = named<vtkStringArray>(name);
  a->InsertNextValue(value);
  fd->AddArray(a);
}

void addUInt64(vtkFieldData* fd, const char* name, std::uint64_t value) {
  auto a = named<vtkTypeUInt64Array>(name);
  a->InsertNextValue(value);
  fd->AddArray(a);
}

void addDouble(vtkFieldData* fd, const char* name, double value) {
  auto a = named<vtkDoubleArray>(name);
  a->InsertNextValue(value);
  fd->AddArray(a);
}

void addInt(vtkFieldData* fd, const char* name, std::size_t value) {
  auto a = named<vtkIntArray>(name);
  a->InsertNextValue(static_cast<int>(value));
  fd->AddArray(a);
}

void addResultFieldData(vtkPolyData* pd, const IntersectionResult& r) {
  vtkFieldData* fd = pd->GetFieldData();
  addString(fd, "status", toString(r.status));
  addString(fd, "status_reason", r.statusReason);
  addDouble(fd, "tolerance", r.tolerance);
  addUInt64(fd, "box_pairs_tested", r.stats.boxPairsTested);
  addUInt64(fd, "box_pairs_pruned", r.stats.boxPairsPruned);
  addUInt64(fd, "leaves", r.stats.leaves);
  addDouble(fd, "seconds", r.stats.seconds);
  addInt(fd, "curves", r.curves.size());
  addInt(fd, "isolated_points", r.isolatedPoints.size());
  addInt(fd, "overlaps", r.overlaps.size());
  addInt(fd, "unresolved", r.unresolved.size());
}

void checkCurves(const IntersectionResult& r) {
  for (std::size_t i = 0; i < r.curves.size(); ++i) {
    const auto& c = r.curves[i];
    if (c.uvA.size() != c.points.size() || c.stB.size() != c.points.size())
      throw WriteError("curve " + std::to_string(i) + ": points, uv_a and st_b differ in length (" +
                       std::to_string(c.points.size()) + ", " + std::to_string(c.uvA.size()) + ", " +
                       std::to_string(c.stB.size()) + ")");
  }
}

/// Appends the line cell of the n points from `first` (closed: back to the first); false when
/// n = 0 (no cell: the caller adds no cell data either). VTK line cells need two points: a
/// one-point cell made vtkXMLPolyDataWriter dereference null in GetCellType (fuzz finding: an
/// incomplete result stopped by its time limit held a one-vertex curve), so a single point is a
/// zero-length segment.
bool insertPolyline(vtkCellArray* lines, vtkIdType first, vtkIdType n, bool closed) {
  if (n == 0) return false;
  if (n == 1) {
    const vtkIdType ids[2] = {first, first};
    lines->InsertNextCell(2, ids);
    return true;
  }
  lines->InsertNextCell(n + (closed ? 1 : 0));
  for (vtkIdType k = 0; k < n; ++k) lines->InsertCellPoint(first + k);
  if (closed) lines->InsertCellPoint(first);
  return true;
}

std::string joinEnds(const std::vector<std::string>& ends) {
  std::string s;
  for (const auto& e : ends) s += (s.empty() ? "" : " ") + e;
  return s;
}

/// The curves block (= the .vtp): 3D polylines and isolated-point vertices with their parameters.
vtkSmartPointer<vtkPolyData> curvesPolyData(const IntersectionResult& r) {
  checkCurves(r);
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  auto uvA = named<vtkDoubleArray>("uv_a", 2);
  auto stB = named<vtkDoubleArray>("st_b", 2);
  auto curveId = named<vtkIntArray>("curve_id");
  vtkNew<vtkCellArray> lines, verts;
  auto closedL = named<vtkCharArray>("closed"), tangL = named<vtkCharArray>("tangential"), kindL = named<vtkCharArray>("kind");
  auto itemL = named<vtkIntArray>("item_id");
  auto endsL = named<vtkStringArray>("ends");
  auto closedV = named<vtkCharArray>("closed"), tangV = named<vtkCharArray>("tangential"), kindV = named<vtkCharArray>("kind");
  auto itemV = named<vtkIntArray>("item_id");
  auto endsV = named<vtkStringArray>("ends");

  for (std::size_t i = 0; i < r.curves.size(); ++i) {
    const auto& c = r.curves[i];
    const vtkIdType first = points->GetNumberOfPoints();
    for (std::size_t k = 0; k < c.points.size(); ++k) {
      points->InsertNextPoint(c.points[k].data());
      uvA->InsertNextTuple(c.uvA[k].data());
      stB->InsertNextTuple(c.stB[k].data());
      curveId->InsertNextValue(static_cast<int>(i));
    }
    const auto n = static_cast<vtkIdType>(c.points.size());
    if (!insertPolyline(lines, first, n, c.closed)) continue;
    closedL->InsertNextValue(c.closed ? 1 : 0);
    tangL->InsertNextValue(c.tangential ? 1 : 0);
    kindL->InsertNextValue(kCurve);
    itemL->InsertNextValue(static_cast<int>(i));
    endsL->InsertNextValue(joinEnds(c.ends));
  }
  for (std::size_t i = 0; i < r.isolatedPoints.size(); ++i) {
    const auto& p = r.isolatedPoints[i];
    const vtkIdType id = points->InsertNextPoint(p.point.data());
    uvA->InsertNextTuple(p.uvA.data());
    stB->InsertNextTuple(p.stB.data());
    curveId->InsertNextValue(-1);
    verts->InsertNextCell(1, &id);
    closedV->InsertNextValue(0);
    tangV->InsertNextValue(0);
    kindV->InsertNextValue(kIsolatedPoint);
    itemV->InsertNextValue(static_cast<int>(i));
    endsV->InsertNextValue("");
  }
  pd->SetPoints(points);
  pd->SetVerts(verts);
  pd->SetLines(lines);
  pd->GetPointData()->AddArray(uvA);
  pd->GetPointData()->AddArray(stB);
  pd->GetPointData()->AddArray(curveId);
  // vtkPolyData orders cells verts, lines, polys, strips: the vertex cells' data come first.
  auto concat = [](auto first, auto second) {
    for (vtkIdType k = 0; k < second->GetNumberOfTuples(); ++k) first->InsertNextValue(second->GetValue(k));
    return first;
  };
  pd->GetCellData()->AddArray(concat(closedV, closedL));
  pd->GetCellData()->AddArray(concat(tangV, tangL));
  pd->GetCellData()->AddArray(concat(kindV, kindL));
  pd->GetCellData()->AddArray(concat(itemV, itemL));
  pd->GetCellData()->AddArray(concat(endsV, endsL));
  addResultFieldData(pd, r);
  return pd;
}

/// The splines block (write.hpp): the knots as vertex cells with the whole spline data, the
/// spline sampled as one polyline cell per curve. Null when no curve has a spline.
vtkSmartPointer<vtkPolyData> splinesPolyData(const IntersectionResult& r, int samplesPerSegment) {
  bool any = false;
  for (const auto& c : r.curves) any = any || !c.spline.empty();
  if (!any) return nullptr;
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  auto uvA = named<vtkDoubleArray>("uv_a", 2), stB = named<vtkDoubleArray>("st_b", 2);
  auto tau = named<vtkDoubleArray>("tau"), tangent = named<vtkDoubleArray>("tangent", 3);
  auto uvAT = named<vtkDoubleArray>("uv_a_tangent", 2), stBT = named<vtkDoubleArray>("st_b_tangent", 2);
  auto curveId = named<vtkIntArray>("curve_id"), vertex = named<vtkIntArray>("vertex");
  auto bound = named<vtkDoubleArray>("bound");
  vtkNew<vtkCellArray> lines, verts;
  auto kindV = named<vtkCharArray>("kind"), kindL = named<vtkCharArray>("kind");
  auto itemV = named<vtkIntArray>("item_id"), itemL = named<vtkIntArray>("item_id");
  const auto add = [&](const Point3& p, const Point2& a, const Point2& b, double t, const Point3& dp,
                       const Point2& da, const Point2& db, int curve, long long v) {
    const vtkIdType id = points->InsertNextPoint(p.data());
    uvA->InsertNextTuple(a.data());
    stB->InsertNextTuple(b.data());
    tau->InsertNextValue(t);
    tangent->InsertNextTuple(dp.data());
    uvAT->InsertNextTuple(da.data());
    stBT->InsertNextTuple(db.data());
    curveId->InsertNextValue(curve);
    vertex->InsertNextValue(static_cast<int>(v));
    return id;
  };
  for (std::size_t i = 0; i < r.curves.size(); ++i) {
    const CurveSpline& s = r.curves[i].spline;
    bound->InsertNextValue(s.bound);
    if (s.empty()) continue;
    const int ci = static_cast<int>(i);
    for (std::size_t k = 0; k < s.tau.size(); ++k) {
      const vtkIdType id = add(s.points[k], s.uvA[k], s.stB[k], s.tau[k], s.tangents[k], s.uvATangents[k],
                               s.stBTangents[k], ci, s.vertex[k]);
      verts->InsertNextCell(1, &id);
      kindV->InsertNextValue(kSplineKnot);
      itemV->InsertNextValue(ci);
    }
    const int per = std::max(samplesPerSegment, 1);
    const std::vector<SplinePoint> pts = sampleSpline(s, per);
    const vtkIdType first = points->GetNumberOfPoints();
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const std::size_t seg = std::min(k / static_cast<std::size_t>(per), s.segments() == 0 ? 0 : s.segments() - 1);
      const double t = s.segments() == 0 ? s.tau[0]
                                         : s.tau[seg] + (s.tau[seg + 1] - s.tau[seg]) *
                                                            (static_cast<double>(k) / per - static_cast<double>(seg));
      add(pts[k].point, pts[k].uvA, pts[k].stB, t, {0, 0, 0}, {0, 0}, {0, 0}, ci, -1);
    }
    if (!insertPolyline(lines, first, static_cast<vtkIdType>(pts.size()), false)) continue;
    kindL->InsertNextValue(kSplineSamples);
    itemL->InsertNextValue(ci);
  }
  pd->SetPoints(points);
  pd->SetVerts(verts);
  pd->SetLines(lines);
  for (vtkDataArray* a : std::initializer_list<vtkDataArray*>{uvA, stB, tau, tangent, uvAT, stBT, curveId, vertex})
    pd->GetPointData()->AddArray(a);
  for (vtkIdType k = 0; k < kindL->GetNumberOfTuples(); ++k) {
    kindV->InsertNextValue(kindL->GetValue(k));
    itemV->InsertNextValue(itemL->GetValue(k));
  }
  pd->GetCellData()->AddArray(kindV);
  pd->GetCellData()->AddArray(itemV);
  pd->GetFieldData()->AddArray(bound);
  return pd;
}

/// One parameter plane (which = 0: A's (u,v), 1: B's (s,t)) as polydata in (p0, p1, 0).
vtkSmartPointer<vtkPolyData> parameterPlanePolyData(const IntersectionResult& r, int which) {
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  auto curveId = named<vtkIntArray>("curve_id");
  vtkNew<vtkCellArray> lines, verts;
  auto kindL = named<vtkCharArray>("kind"), kindV = named<vtkCharArray>("kind");
  auto itemL = named<vtkIntArray>("item_id"), itemV = named<vtkIntArray>("item_id");
  auto closedPolyline = [&](const std::vector<Point2>& pts, bool closed, int id, Kind kind, int item) {
    const vtkIdType first = points->GetNumberOfPoints();
    for (const auto& p : pts) {
      points->InsertNextPoint(p[0], p[1], 0.0);
      curveId->InsertNextValue(id);
    }
    if (!insertPolyline(lines, first, static_cast<vtkIdType>(pts.size()), closed)) return;
    kindL->InsertNextValue(kind);
    itemL->InsertNextValue(item);
  };
  for (std::size_t i = 0; i < r.curves.size(); ++i) {
    const auto& c = r.curves[i];
    closedPolyline(which == 0 ? c.uvA : c.stB, c.closed, static_cast<int>(i), kCurve, static_cast<int>(i));
  }
  for (std::size_t i = 0; i < r.overlaps.size(); ++i)
    closedPolyline(which == 0 ? r.overlaps[i].uvA : r.overlaps[i].stB, true, -1, kOverlapBoundary, static_cast<int>(i));
  for (std::size_t i = 0; i < r.unresolved.size(); ++i) {
    const auto& b = which == 0 ? r.unresolved[i].a : r.unresolved[i].b;  // u0,u1,v0,v1
    closedPolyline({{b[0], b[2]}, {b[1], b[2]}, {b[1], b[3]}, {b[0], b[3]}}, true, -1, kUnresolvedBox,
                   static_cast<int>(i));
  }
  closedPolyline({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, true, -1, kOutline, 0);
  for (std::size_t i = 0; i < r.isolatedPoints.size(); ++i) {
    const auto& p = which == 0 ? r.isolatedPoints[i].uvA : r.isolatedPoints[i].stB;
    const vtkIdType id = points->InsertNextPoint(p[0], p[1], 0.0);
    curveId->InsertNextValue(-1);
    verts->InsertNextCell(1, &id);
    kindV->InsertNextValue(kIsolatedPoint);
    itemV->InsertNextValue(static_cast<int>(i));
  }
  pd->SetPoints(points);
  pd->SetVerts(verts);
  pd->SetLines(lines);
  pd->GetPointData()->AddArray(curveId);
  for (vtkIdType k = 0; k < kindL->GetNumberOfTuples(); ++k) {
    kindV->InsertNextValue(kindL->GetValue(k));
    itemV->InsertNextValue(itemL->GetValue(k));
  }
  pd->GetCellData()->AddArray(kindV);
  pd->GetCellData()->AddArray(itemV);
  addString(pd->GetFieldData(), "plane", which == 0 ? "A (u,v)" : "B (s,t)");
  // Also here: VTK's vtm writer drops an empty "curves" block, and the planes are never empty.
  addResultFieldData(pd, r);
  return pd;
}

vtkSmartPointer<vtkPolyData> meshPolyData(const SurfaceMesh& mesh, const char* paramName) {
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  auto normals = named<vtkDoubleArray>("Normals", 3);
  auto params = named<vtkDoubleArray>(paramName, 2);
  for (std::size_t k = 0; k < mesh.positions.size(); ++k) {
    points->InsertNextPoint(mesh.positions[k].data());
    normals->InsertNextTuple(mesh.normals[k].data());
    params->InsertNextTuple(mesh.params[k].data());
  }
  vtkNew<vtkCellArray> polys;
  for (const auto& t : mesh.triangles) {
    const vtkIdType ids[3] = {t[0], t[1], t[2]};
    polys->InsertNextCell(3, ids);
  }
  pd->SetPoints(points);
  pd->SetPolys(polys);
  pd->GetPointData()->SetNormals(normals);
  pd->GetPointData()->AddArray(params);
  return pd;
}

vtkSmartPointer<vtkPolyData> surfacePolyData(const BezierPatch& patch, const WriteOptions& options, const char* paramName) {
  const SurfaceMesh mesh = tessellate(patch, options.tolerance, options.maxSegments);
  auto pd = meshPolyData(mesh, paramName);
  vtkNew<vtkIntArray> segs;
  segs->SetName("segments");
  segs->InsertNextValue(mesh.segmentsU);
  segs->InsertNextValue(mesh.segmentsV);
  pd->GetFieldData()->AddArray(segs);
  return pd;
}

vtkSmartPointer<vtkPolyData> leavesPolyData(const std::vector<BoxPair>& leaves, int which) {
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> polys;
  auto pairId = named<vtkIntArray>("pair_id");
  for (std::size_t i = 0; i < leaves.size(); ++i) {
    const ParamBox& b = which == 0 ? leaves[i].a : leaves[i].b;
    const vtkIdType first = points->GetNumberOfPoints();
    points->InsertNextPoint(b.u0, b.v0, 0.0);
    points->InsertNextPoint(b.u1, b.v0, 0.0);
    points->InsertNextPoint(b.u1, b.v1, 0.0);
    points->InsertNextPoint(b.u0, b.v1, 0.0);
    const vtkIdType ids[4] = {first, first + 1, first + 2, first + 3};
    polys->InsertNextCell(4, ids);
    pairId->InsertNextValue(static_cast<int>(i));
  }
  pd->SetPoints(points);
  pd->SetPolys(polys);
  pd->GetCellData()->AddArray(pairId);
  return pd;
}

void setBlock(vtkMultiBlockDataSet* mb, unsigned index, vtkDataObject* data, const char* name) {
  mb->SetBlock(index, data);
  mb->GetMetaData(index)->Set(vtkCompositeDataSet::NAME(), name);
}

void writeMultiBlock(vtkMultiBlockDataSet* mb, const std::string& path) {
  vtkNew<vtkXMLMultiBlockDataWriter> writer;
  writer->SetInputData(mb);
  writer->SetFileName(path.c_str());
  if (writer->Write() != 1 || writer->GetErrorCode() != 0)
    throw WriteError(std::string("VTK could not write the vtm: ") + vtkErrorText(writer->GetErrorCode()));
}

}  // namespace detail

using namespace detail;

void writeVtp(const IntersectionResult& r, const WriteOptions&, std::ostream& out) {
  auto pd = curvesPolyData(r);
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetInputData(pd);
  writer->WriteToOutputStringOn();
  if (writer->Write() != 1 || writer->GetErrorCode() != 0)
    throw WriteError(std::string("VTK could not write the vtp: ") +
                     vtkErrorText(writer->GetErrorCode()));
  const std::string s = writer->GetOutputString();
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
  if (!out) throw WriteError("writing vtp failed: the output stream reported an error");
}

void writeVtmDirect(const IntersectionResult& r, const WriteOptions& options, const std::string& path) {
  vtkNew<vtkMultiBlockDataSet> mb;
  unsigned index = 0;
  setBlock(mb, index++, curvesPolyData(r), "curves");
  if (options.a) setBlock(mb, index++, surfacePolyData(*options.a, options, "uv_a"), "surface_a");
  if (options.b) setBlock(mb, index++, surfacePolyData(*options.b, options, "st_b"), "surface_b");
  setBlock(mb, index++, parameterPlanePolyData(r, 0), "parameter_plane_a");
  setBlock(mb, index++, parameterPlanePolyData(r, 1), "parameter_plane_b");
  if (auto sp = splinesPolyData(r, options.splineSamples)) setBlock(mb, index++, sp, "splines");
  if (!options.searchLeaves.empty()) {
    vtkNew<vtkMultiBlockDataSet> leaves;
    setBlock(leaves, 0, leavesPolyData(options.searchLeaves, 0), "a");
    setBlock(leaves, 1, leavesPolyData(options.searchLeaves, 1), "b");
    setBlock(mb, index++, leaves, "search_leaves");
  }
  writeMultiBlock(mb, path);
}

}  // namespace zonotrace::io
