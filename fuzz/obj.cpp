// Fuzz target: the OBJ reader (Model::load on a .obj file: OpenMesh, OpenSubdiv Far, the patches).
#include "targets.hpp"
#include "zonotrace/model/model.hpp"

namespace zonotrace::fuzz {

std::string obj(const std::uint8_t* data, std::size_t size) {
  const TempFile file(data, size, ".obj");
  try {
    const model::Model m = model::Model::load(file.path());
    return "ok: " + std::to_string(m.patches().size()) + " patches";
  } catch (const model::ModelError& e) {  // the documented rejection
    return std::string("rejected: ") + e.what();
  }
}

}  // namespace zonotrace::fuzz

ZT_FUZZ_TARGET(obj)
