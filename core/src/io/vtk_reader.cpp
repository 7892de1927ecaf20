// Reading .vtp/.vtm back with VTK's XML readers (see zonotrace/io/read.hpp).
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCompositeDataSet.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkInformation.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkXMLMultiBlockDataReader.h>
#include <vtkXMLPolyDataReader.h>

#include <filesystem>
#include <functional>
#include <sstream>

#include "zonotrace/io/read.hpp"

namespace zonotrace::io {
namespace {

std::string fieldString(vtkPolyData* pd, const char* name) {
  auto* a = vtkStringArray::SafeDownCast(pd->GetFieldData()->GetAbstractArray(name));
  return a && a->GetNumberOfValues() > 0 ? a->GetValue(0) : std::string();
}

double fieldNumber(vtkPolyData* pd, const char* name, double fallback = 0) {
  auto* a = pd->GetFieldData()->GetArray(name);
  return a && a->GetNumberOfTuples() > 0 ? a->GetTuple1(0) : fallback;
}

vtkDataArray* requireArray(vtkDataSetAttributes* data, const char* name, int components, const std::string& where) {
  auto* a = data->GetArray(name);
  if (!a) throw ReadError(where + ": no array '" + name + "'");
  if (a->GetNumberOfComponents() != components)
    throw ReadError(where + ": array '" + name + "' has " + std::to_string(a->GetNumberOfComponents()) +
                    " components, expected " + std::to_string(components));
  return a;
}

/// Status, tolerance and stats from the field data.
IntersectionResult statusFromFieldData(vtkPolyData* pd, const std::string& where) {
  if (!pd) throw ReadError(where + ": not polydata");
  IntersectionResult r;
  const std::string status = fieldString(pd, "status");
  if (status != "complete" && status != "incomplete")
    throw ReadError(where + ": field data 'status' is '" + status + "'");
  r.status = status == "complete" ? ResultStatus::Complete : ResultStatus::Incomplete;
  r.statusReason = fieldString(pd, "status_reason");
  r.tolerance = fieldNumber(pd, "tolerance", 1e-6);
  r.stats.boxPairsTested = static_cast<std::uint64_t>(fieldNumber(pd, "box_pairs_tested"));
  r.stats.boxPairsPruned = static_cast<std::uint64_t>(fieldNumber(pd, "box_pairs_pruned"));
  r.stats.leaves = static_cast<std::uint64_t>(fieldNumber(pd, "leaves"));
  r.stats.seconds = fieldNumber(pd, "seconds");
  return r;
}

IntersectionResult resultFromPolyData(vtkPolyData* pd, const std::string& where) {
  IntersectionResult r = statusFromFieldData(pd, where);

  if (pd->GetNumberOfPoints() == 0) return r;
  vtkPointData* ptd = pd->GetPointData();
  vtkDataArray* uv = requireArray(ptd, "uv_a", 2, where);
  vtkDataArray* st = requireArray(ptd, "st_b", 2, where);
  vtkCellData* cd = pd->GetCellData();
  vtkDataArray* closed = requireArray(cd, "closed", 1, where);
  vtkDataArray* tangential = requireArray(cd, "tangential", 1, where);
  auto* ends = vtkStringArray::SafeDownCast(cd->GetAbstractArray("ends"));

  auto point = [&](vtkIdType id) {
    Point3 p;
    pd->GetPoint(id, p.data());
    return p;
  };
  vtkNew<vtkIdList> ids;
  const vtkIdType nverts = pd->GetNumberOfVerts();
  for (vtkIdType c = 0; c < nverts; ++c) {
    pd->GetVerts()->GetCellAtId(c, ids);
    for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) {
      const vtkIdType id = ids->GetId(k);
      r.isolatedPoints.push_back({point(id), {uv->GetComponent(id, 0), uv->GetComponent(id, 1)},
                                  {st->GetComponent(id, 0), st->GetComponent(id, 1)}});
    }
  }
  const vtkIdType nlines = pd->GetNumberOfLines();
  for (vtkIdType c = 0; c < nlines; ++c) {
    pd->GetLines()->GetCellAtId(c, ids);
    IntersectionCurve curve;
    const vtkIdType cell = nverts + c;
    curve.closed = closed->GetTuple1(cell) != 0;
    curve.tangential = tangential->GetTuple1(cell) != 0;
    vtkIdType n = ids->GetNumberOfIds();
    if (curve.closed && n >= 3 && ids->GetId(n - 1) == ids->GetId(0)) --n;
    for (vtkIdType k = 0; k < n; ++k) {
      const vtkIdType id = ids->GetId(k);
      curve.points.push_back(point(id));
      curve.uvA.push_back({uv->GetComponent(id, 0), uv->GetComponent(id, 1)});
      curve.stB.push_back({st->GetComponent(id, 0), st->GetComponent(id, 1)});
    }
    if (ends && cell < ends->GetNumberOfValues()) {
      std::istringstream words(ends->GetValue(cell));
      for (std::string w; words >> w;) curve.ends.push_back(w);
    }
    r.curves.push_back(std::move(curve));
  }
  return r;
}

VtmPolyBlock summarise(vtkPolyData* pd, const std::string& name) {
  VtmPolyBlock b;
  b.name = name;
  b.points = static_cast<long>(pd->GetNumberOfPoints());
  b.verts = static_cast<long>(pd->GetNumberOfVerts());
  b.lines = static_cast<long>(pd->GetNumberOfLines());
  b.polys = static_cast<long>(pd->GetNumberOfPolys());
  for (vtkIdType k = 0; k < pd->GetNumberOfPoints(); ++k) {
    Vec3 p;
    pd->GetPoint(k, p.data());
    b.coordinates.push_back(p);
  }
  vtkNew<vtkIdList> ids;
  for (vtkCellArray* cells : {pd->GetVerts(), pd->GetLines(), pd->GetPolys(), pd->GetStrips()}) {
    if (!cells) continue;
    for (vtkIdType c = 0; c < cells->GetNumberOfCells(); ++c) {
      cells->GetCellAtId(c, ids);
      std::vector<long> cell;
      for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) cell.push_back(static_cast<long>(ids->GetId(k)));
      b.cells.push_back(std::move(cell));
    }
  }
  auto collect = [](vtkFieldData* data, std::vector<std::string>& names, std::map<std::string, std::vector<double>>* values) {
    for (int i = 0; i < data->GetNumberOfArrays(); ++i) {
      vtkAbstractArray* a = data->GetAbstractArray(i);
      if (!a || !a->GetName()) continue;
      names.emplace_back(a->GetName());
      if (auto* d = vtkDataArray::SafeDownCast(a); d && values) {
        auto& v = (*values)[a->GetName()];
        for (vtkIdType t = 0; t < d->GetNumberOfTuples(); ++t)
          for (int c = 0; c < d->GetNumberOfComponents(); ++c) v.push_back(d->GetComponent(t, c));
      }
    }
  };
  collect(pd->GetPointData(), b.pointArrays, &b.pointData);
  collect(pd->GetCellData(), b.cellArrays, &b.cellData);
  collect(pd->GetFieldData(), b.fieldArrays, nullptr);
  return b;
}

void walk(vtkMultiBlockDataSet* mb, const std::string& prefix, VtmContents& out, vtkPolyData*& curves) {
  for (unsigned i = 0; i < mb->GetNumberOfBlocks(); ++i) {
    const char* raw = mb->HasMetaData(i) ? mb->GetMetaData(i)->Get(vtkCompositeDataSet::NAME()) : nullptr;
    const std::string name = prefix + (raw ? raw : ("block" + std::to_string(i)));
    vtkDataObject* block = mb->GetBlock(i);
    if (auto* child = vtkMultiBlockDataSet::SafeDownCast(block)) {
      walk(child, name + "/", out, curves);
    } else if (auto* pd = vtkPolyData::SafeDownCast(block)) {
      out.blocks.push_back(summarise(pd, name));
      if (name == "curves") curves = pd;
    }
  }
}

}  // namespace

IntersectionResult readVtpString(const std::string& vtp) {
  if (vtp.find("<VTKFile") == std::string::npos) throw ReadError("<string>: not a VTK XML file");
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->ReadFromInputStringOn();
  reader->SetInputString(vtp);
  reader->Update();
  if (reader->GetErrorCode() != 0) throw ReadError("<string>: vtkXMLPolyDataReader failed");
  return resultFromPolyData(reader->GetOutput(), "<string>");
}

IntersectionResult readVtpFile(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw ReadError("'" + path + "': no such file");
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  if (reader->GetErrorCode() != 0) throw ReadError("'" + path + "': vtkXMLPolyDataReader failed");
  return resultFromPolyData(reader->GetOutput(), "'" + path + "'");
}

const VtmPolyBlock* VtmContents::find(const std::string& name) const {
  for (const auto& b : blocks)
    if (b.name == name) return &b;
  return nullptr;
}

namespace {

/// The multiblock of a .vtm (the reader owns it; keep the reader alive while using it).
vtkMultiBlockDataSet* readMultiBlock(vtkXMLMultiBlockDataReader* reader, const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw ReadError("'" + path + "': no such file");
  reader->SetFileName(path.c_str());
  reader->Update();
  auto* mb = vtkMultiBlockDataSet::SafeDownCast(reader->GetOutput());
  if (reader->GetErrorCode() != 0 || !mb) throw ReadError("'" + path + "': vtkXMLMultiBlockDataReader failed");
  return mb;
}

}  // namespace

std::vector<VtmPolyBlock> readVtmBlocks(const std::string& path) {
  vtkNew<vtkXMLMultiBlockDataReader> reader;
  vtkMultiBlockDataSet* mb = readMultiBlock(reader, path);
  VtmContents out;
  vtkPolyData* curves = nullptr;
  walk(mb, "", out, curves);
  return std::move(out.blocks);
}

VtmContents readVtmFile(const std::string& path) {
  vtkNew<vtkXMLMultiBlockDataReader> reader;
  vtkMultiBlockDataSet* mb = readMultiBlock(reader, path);
  VtmContents out;
  vtkPolyData* curves = nullptr;
  walk(mb, "", out, curves);
  if (curves) {
    out.curves = resultFromPolyData(curves, "'" + path + "' block curves");
    return out;
  }
  // VTK's writer omits an empty block: a result without curves or points has no "curves" piece;
  // its status and stats are in the parameter planes' field data.
  std::function<vtkPolyData*(vtkMultiBlockDataSet*)> findPlane = [&](vtkMultiBlockDataSet* m) -> vtkPolyData* {
    for (unsigned i = 0; i < m->GetNumberOfBlocks(); ++i) {
      const char* raw = m->HasMetaData(i) ? m->GetMetaData(i)->Get(vtkCompositeDataSet::NAME()) : nullptr;
      if (raw && std::string(raw) == "parameter_plane_a") return vtkPolyData::SafeDownCast(m->GetBlock(i));
    }
    return nullptr;
  };
  vtkPolyData* plane = findPlane(mb);
  if (!plane) throw ReadError("'" + path + "': neither block 'curves' nor 'parameter_plane_a'");
  out.curves = statusFromFieldData(plane, "'" + path + "' block parameter_plane_a");
  return out;
}

}  // namespace zonotrace::io
