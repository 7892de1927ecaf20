#pragma once
// Result writers: one interface for JSON, glTF 2.0 (.gltf / .glb) and VTK XML (.vtp / .vtm).
//
//   write(result, format, options, stream)   — everything except vtm (see below)
//   writeFile(result, format, options, path) — every format; throws WriteError on any failure
//
// Formats
// - json: the result format of tests/cases/FORMAT.md, exactly toJson(result) (pretty-printed).
// - gltf / glb (tinygltf): one scene, one root node "zonotrace result" whose translation is the
//   centre of the result's bounding box (curves, isolated points and, when written, both patches).
//   Every POSITION is float32 *relative to that translation*, so float32 keeps ~1e-7 of the model
//   size instead of ~1e-7 of the absolute coordinates; the translation itself is a double. This is
//   recorded in asset.extras.zonotrace ("origin", "positions"). Below the root node:
//     "curve K (closed)" / "curve K (open)" / "curve K (open, tangential)" … — mesh with one primitive,
//        LINE_LOOP for closed curves, LINE_STRIP for open ones (POINTS for a curve of one vertex),
//        attributes POSITION (float32 VEC3, with min/max), _UV_A and _ST_B (float32 VEC2: (u,v) on A
//        and (s,t) on B of the same vertex). Node extras: closed, tangential, ends, vertices.
//     "curve K spline" (curves with a certified spline, WriteOptions::splineSamples > 0) — the
//        spline sampled at splineSamples points per segment (x = k/n on each, then the last knot),
//        one LINE_STRIP with POSITION, _UV_A, _ST_B (a closed curve's last sample is its first);
//        node extras: curve, segments, samples_per_segment, bound. The curve nodes above stay the
//        traced polyline vertices.
//     "isolated point K" — a POINTS primitive with POSITION, _UV_A, _ST_B.
//     "patch A", "patch B" (withSurfaces, needs options.a / options.b) — TRIANGLES with POSITION,
//        NORMAL (unit, from S_u × S_v), _UV_A resp. _ST_B and indices; material "patch A" (blue) /
//        "patch B" (orange), both double-sided.
//     "parameter plane A", "parameter plane B" (withParameterPlanes) — the unit square outline
//        (LINE_LOOP) plus every curve as (u,v,0) resp. (s,t,0) (and isolated points as POINTS),
//        placed to the right of the model: node translation beside the bounding box, node scale =
//        model size (the largest bounding-box extent), so the plane is as large as the model.
//   Status, status reason, tolerance, stats and counts are in asset.extras.zonotrace (also the
//   overlaps' and unresolved pairs' counts; their polygons are not drawn in glTF).
// - vtp (VTK vtkPolyData, XML appended binary): points = the curves' 3D vertices then the isolated
//   points; one polyline cell per curve (a closed curve repeats its first point id at the end of its
//   cell), one vertex cell per isolated point. Point data: uv_a, st_b (double, 2 components),
//   curve_id (int; -1 for isolated points). Cell data: closed, tangential (char 0/1), kind
//   (char: 0 curve, 1 isolated point), item_id (int: curve or isolated point index), ends (string,
//   space-separated). Field data: status, status_reason (string), tolerance, seconds (double),
//   box_pairs_tested, box_pairs_pruned, leaves (uint64), curves, isolated_points, overlaps,
//   unresolved (int counts).
// - vtm (vtkMultiBlockDataSet): writeFile("x.vtm") writes x.vtm plus a folder "x/" holding one .vtp
//   per block (VTK's layout; the .vtm references them by relative path). Blocks, by name:
//     curves            — exactly the vtp above
//     surface_a/_b      — tessellated patches with point data Normals and uv_a / st_b (only when
//                         options.a / options.b are given; withSurfaces is not needed for vtm)
//     parameter_plane_a — the curves in (u,v,0), the isolated points, the overlap boundaries
//                         (closed polylines, kind 2), the unit square outline (kind 3); point
//                         data curve_id, cell data kind/item_id as in curves
//     parameter_plane_b — the same in (s,t,0)
//     splines           — (only when some curve has a spline) each certified spline twice: sampled
//                         (WriteOptions::splineSamples points per segment, ≥ 1 here) as one
//                         polyline cell (kind 5), and its knots as vertex cells (kind 6) carrying the
//                         whole spline exactly. Point data: uv_a, st_b, tau (double), curve_id,
//                         tangent (3), uv_a_tangent, st_b_tangent (2; zero on samples), vertex (the
//                         polyline vertex of a knot, -1 for an interior knot or a sample); cell data
//                         kind, item_id (the curve); field data bound (per curve, in order).
//     search_leaves     — (only when options.searchLeaves is not empty) a multiblock of two
//                         polydata, "a" and "b": the kept box pairs as quads, A's boxes in
//                         (u,v,0), B's in (s,t,0); cell data pair_id (index in searchLeaves)
//   The pieces are "x/x_N.vtp" (VTK's naming; N = flat block index). VTK omits an empty block
//   (a result with no curves and no points has no "curves" piece), so the result's field data
//   (status, stats, counts) is also on parameter_plane_a and _b, which are never empty. The
//   parameter planes also hold unresolved pairs' boxes as closed polylines (kind 4).
//   Every block lies in its own coordinates (3D model units or raw parameters); parameter planes
//   are not moved, so show one plane at a time (tools/paraview/render_vtm.py puts them in separate
//   viewports). vtm cannot be written to a stream (it is several files): write() throws WriteError
//   "vtm needs a file path"; use writeFile.
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "zonotrace/patch/bezier_patch.hpp"
#include "zonotrace/result/intersection_result.hpp"
#include "zonotrace/search/box_pair_search.hpp"

namespace zonotrace::io {

enum class OutputFormat { Json, Gltf, Glb, Vtp, Vtm };

/// "json", "gltf", "glb", "vtp", "vtm".
const char* toString(OutputFormat format);
/// The file extension with its dot: ".json", ".gltf", ...
const char* extension(OutputFormat format);
/// Case-insensitive "json"|"gltf"|"glb"|"vtp"|"vtm"; throws std::invalid_argument naming the choices.
OutputFormat formatFromString(std::string_view name);
/// From the path's extension (case-insensitive); throws std::invalid_argument for an unknown one.
OutputFormat formatFromExtension(const std::string& path);

/// Thrown by write/writeFile: what() names the format, the path (for files) and the reason.
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct WriteOptions {
  /// glTF: add both patches, tessellated (needs a and b). vtm writes the surfaces whenever a/b are given.
  bool withSurfaces = false;
  /// glTF: add both parameter planes beside the model. vtm always writes them.
  bool withParameterPlanes = false;
  /// The intersected patches (for surfaces). Not owned; must outlive the call.
  const BezierPatch* a = nullptr;
  const BezierPatch* b = nullptr;
  /// The kept leaves of the box-pair search, drawn by vtm in block search_leaves.
  std::vector<BoxPair> searchLeaves;
  /// Chord tolerance (model units) of the surface tessellation; <= 0 means 1e-3 of the patch size.
  /// The result's own tolerance (1e-6) is far too fine for display meshes.
  double tolerance = 0.0;
  /// Segments per parameter direction of a tessellated patch are capped at this (>= 1).
  int maxSegments = 96;
  /// Points per segment at which glTF and vtm draw the certified splines (0: glTF draws none;
  /// vtm still writes the knots). Display only: the spline data is exact in JSON, vtm and proto.
  int splineSamples = 16;
  /// JSON indent (json and the .gltf text); -1 writes one line.
  int jsonIndent = 2;
};

/// Writes `result` in `format` to `out`. Throws WriteError (vtm to a stream, missing patches
/// for withSurfaces, a failing stream, or a library error).
void write(const IntersectionResult& result, OutputFormat format, const WriteOptions& options, std::ostream& out);

/// Writes to `path` (for vtm also the folder of pieces next to it). The data goes to a temporary
/// file in the same folder first and is renamed over `path` only when complete, so a failure never
/// leaves a truncated file behind. Throws WriteError "cannot write <format> to '<path>': <reason>".
void writeFile(const IntersectionResult& result, OutputFormat format, const WriteOptions& options,
               const std::string& path);

/// writeFile with the format taken from the path's extension.
void writeFile(const IntersectionResult& result, const WriteOptions& options, const std::string& path);

}  // namespace zonotrace::io
