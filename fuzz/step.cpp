// Fuzz target: the STEP path (Model::load on a .step file). OCCT's reader runs in a child process
// (core/src/model/step_model.cpp): a crash or hang of OCCT there is a clean ModelError here, and
// the conversion of the transferred shape into patches and trims runs (instrumented) in this process.
#include <cstdlib>

#include "targets.hpp"
#include "zonotrace/model/model.hpp"

namespace zonotrace::fuzz {

std::string step(const std::uint8_t* data, std::size_t size) {
  const TempFile file(data, size, ".step");
  try {
    const model::Model m = model::Model::load(file.path());
    return "ok: " + std::to_string(m.faces().size()) + " faces, " + std::to_string(m.patches().size()) + " patches";
  } catch (const model::ModelError& e) {  // the documented rejection (also: the reader crashed or timed out)
    return std::string("rejected: ") + e.what();
  }
}

}  // namespace zonotrace::fuzz

#ifndef ZT_FUZZ_ENTRY_ONLY
// The reader's child gets 5 s, under libFuzzer's -timeout=10: a hanging OCCT read is the product's
// clean "timed out" error, not a fuzzer timeout.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  setenv("ZT_READER_TIMEOUT", "5", 0);
  return 0;
}
#endif
ZT_FUZZ_TARGET(step)
