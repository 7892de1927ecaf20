#pragma once
// The fuzz targets' entry points, shared by the libFuzzer executables (fuzz/*.cpp) and the
// regression test of their findings (tests/fuzz_regression, normal gcc build).
//
// Each takes arbitrary bytes, runs them through the same reader the product uses, and returns
// a one-line description of the outcome ("ok: ..." or "rejected: <the reader's message>").
// A clean rejection is the documented exception of that reader; anything else (another
// exception type, a crash, a sanitizer report, a leak, a hang) escapes and is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

namespace zonotrace::fuzz {

/// A case file (tests/cases/FORMAT.md): nlohmann::json parse, then caseFromJson; a parsed case
/// is written back with patchToJson and must read back as the same patches.
std::string caseJson(const std::uint8_t* data, std::size_t size);
/// A serialized zonotrace.v1.IntersectRequest: validateRequest with the server's default limits,
/// then (valid) intersect with a small budget and deadline, resultToProto and the requested files,
/// as IntersectorService::process does.
std::string request(const std::uint8_t* data, std::size_t size);
/// An OBJ file through Model::load (OpenMesh, OpenSubdiv, the patch conversion).
std::string obj(const std::uint8_t* data, std::size_t size);
/// A STEP file through Model::load (OCCT's reader in a child process, then the face conversion).
std::string step(const std::uint8_t* data, std::size_t size);

/// Writes `data` to a fresh file with extension `ext` under $TMPDIR (each call its own name, so
/// parallel fuzz jobs do not collide) and removes it when destroyed.
class TempFile {
 public:
  TempFile(const std::uint8_t* data, std::size_t size, const std::string& ext);
  ~TempFile();
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace zonotrace::fuzz

// libFuzzer's entry, defined in each target file unless the file is compiled into the regression test.
#ifndef ZT_FUZZ_ENTRY_ONLY
#define ZT_FUZZ_TARGET(fn)                                                          \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    (void)zonotrace::fuzz::fn(data, size);                                          \
    return 0;                                                                       \
  }
#else
#define ZT_FUZZ_TARGET(fn)
#endif
