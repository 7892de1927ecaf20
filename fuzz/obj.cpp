// Fuzz target: the OBJ reader (Model::load on a .obj file: OpenMesh's reader in a child process,
// then OpenSubdiv Far and the patches here).
#include <cstdlib>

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

#ifndef ZT_FUZZ_ENTRY_ONLY
// The reader's child gets 5 s, under libFuzzer's -timeout=10 (a hang is the product's clean error).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  setenv("ZT_READER_TIMEOUT", "5", 0);
  return 0;
}
#endif
ZT_FUZZ_TARGET(obj)
