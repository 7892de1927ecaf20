#pragma once
// Private to zonotrace::io: the VTK building blocks shared by the result writer (vtk_writer.cpp)
// and the batch scene writer (scene_writer.cpp).
#include <vtkMultiBlockDataSet.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <cstddef>
#include <string>

#include "zonotrace/io/tessellate.hpp"
#include "zonotrace/io/write.hpp"

class vtkDataObject;
class vtkFieldData;

namespace zonotrace::io::detail {

/// A new, named VTK array of `components` per tuple.
template <class Array>
vtkSmartPointer<Array> named(const char* name, int components = 1) {
  auto a = vtkSmartPointer<Array>::New();
  a->SetName(name);
  a->SetNumberOfComponents(components);
  return a;
}

/// One-value field data arrays.
void addString(vtkFieldData* fd, const char* name, const std::string& value);
void addInt(vtkFieldData* fd, const char* name, std::size_t value);

/// The curves and isolated points of `r` with their parameters and the result's field data
/// (the "curves" block of the result vtm; layout in zonotrace/io/write.hpp).
vtkSmartPointer<vtkPolyData> curvesPolyData(const IntersectionResult& r);

/// A triangle mesh: point data Normals and the parameters as `paramName` (2 components).
vtkSmartPointer<vtkPolyData> meshPolyData(const SurfaceMesh& mesh, const char* paramName);

/// Sets block `index` of `mb` with its NAME.
void setBlock(vtkMultiBlockDataSet* mb, unsigned index, vtkDataObject* data, const char* name);

/// vtkXMLMultiBlockDataWriter to `path` (the .vtm and its folder of pieces); throws WriteError.
void writeMultiBlock(vtkMultiBlockDataSet* mb, const std::string& path);

}  // namespace zonotrace::io::detail
