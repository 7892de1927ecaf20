#pragma once
// Reading back what the VTK writers wrote (VTK's own XML readers): a .vtp becomes the
// IntersectionResult again (points, uv_a, st_b, flags, ends, isolated points, status, stats —
// the overlap and unresolved polygons are not in a .vtp, only their counts), and a .vtm is
// summarised block by block (readVtmFile: a result's .vtm; readVtmBlocks: any .vtm, e.g. a batch
// scene). Used by the writer tests and by anyone checking a file.
// Throws ReadError naming the file (or "<string>") and what is wrong.
#include <iosfwd>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "zonotrace/io/tessellate.hpp"
#include "zonotrace/result/intersection_result.hpp"
#include "zonotrace/search/box_pair_search.hpp"

namespace zonotrace::io {

class ReadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// From the text of a .vtp (as write(…, Vtp, …) produced it).
IntersectionResult readVtpString(const std::string& vtp);
IntersectionResult readVtpFile(const std::string& path);

/// One polydata block of a .vtm.
struct VtmPolyBlock {
  std::string name;   ///< e.g. "curves", "search_leaves/a"
  long points = 0, verts = 0, lines = 0, polys = 0;
  std::vector<std::string> pointArrays, cellArrays, fieldArrays;
  std::vector<Vec3> coordinates;                    ///< all points
  std::vector<std::vector<long>> cells;             ///< point ids of every cell (verts, lines, polys order)
  std::map<std::string, std::vector<double>> pointData;  ///< numeric point arrays, flattened
  std::map<std::string, std::vector<double>> cellData;   ///< numeric cell arrays, flattened
};

struct VtmContents {
  IntersectionResult curves;          ///< the "curves" block read back as a result
  std::vector<VtmPolyBlock> blocks;   ///< every polydata leaf, depth first, with its path as name
  const VtmPolyBlock* find(const std::string& name) const;
};

VtmContents readVtmFile(const std::string& path);

/// Every polydata leaf of any .vtm (e.g. a batch scene, zonotrace/io/scene.hpp), depth first,
/// named by its block path ("model_a/face 3", "curves/faces 0-2"); no block is required.
std::vector<VtmPolyBlock> readVtmBlocks(const std::string& path);

}  // namespace zonotrace::io
