// The readers run in a child process (core/src/model/isolated_read.hpp): a reader that
// crashes, aborts or hangs, or a garbage file, is a clean ModelError naming the file, and this
// process goes on loading models.
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "zonotrace/model/model.hpp"

using namespace zonotrace::model;

namespace {

std::string writeFile(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / ("zt-step-iso-" + std::to_string(::getpid()) + "-" + name)).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string loadError(const std::string& path) {
  try {
    Model::load(path);
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}

/// Sets the child hook for one test and restores everything after it.
struct Hook {
  explicit Hook(void (*fn)()) { detail::readerChildHook = fn; }
  ~Hook() {
    detail::readerChildHook = nullptr;
    ::unsetenv("ZT_READER_TIMEOUT");
  }
};

const std::string kScrew = std::string(ZT_STEP_DIR) + "/screw.step";

}  // namespace

TEST(StepIsolation, ReaderCrashIsAnErrorNamingFileAndSignal) {
  const Hook hook([] { std::raise(SIGSEGV); });
  const std::string err = loadError(kScrew);
  EXPECT_NE(err.find(kScrew), std::string::npos) << err;
  EXPECT_NE(err.find("crashed"), std::string::npos) << err;
  EXPECT_NE(err.find("signal " + std::to_string(SIGSEGV)), std::string::npos) << err;
}

TEST(StepIsolation, ReaderAbortIsAnError) {
  const Hook hook([] { std::abort(); });
  const std::string err = loadError(kScrew);
  EXPECT_NE(err.find("signal " + std::to_string(SIGABRT)), std::string::npos) << err;
}

TEST(StepIsolation, ReaderHangIsKilledAfterTheTimeLimit) {
  const Hook hook([] {
    for (;;) ::pause();
  });
  ::setenv("ZT_READER_TIMEOUT", "1", 1);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string err = loadError(kScrew);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(err.find("did not finish within 1 s"), std::string::npos) << err;
  EXPECT_LT(s, 10.0);
}

TEST(StepIsolation, GarbageAndTruncatedFilesAreErrors) {
  const std::string garbage = writeFile("garbage.step", "ISO-10303-21;\nHEADER;\n\x01\x02 #1 = ((((( ;\nEND-ISO-10303-21;\n");
  const std::string err = loadError(garbage);
  EXPECT_NE(err.find(garbage), std::string::npos) << err;
  std::filesystem::remove(garbage);
  std::string screw;
  {
    std::ifstream in(kScrew, std::ios::binary);
    screw.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string cut = writeFile("cut.step", screw.substr(0, screw.size() / 2));
  EXPECT_NE(loadError(cut).find("truncated"), std::string::npos);
  std::filesystem::remove(cut);
}

TEST(StepIsolation, TheCallerGoesOnLoadingAfterAFailedRead) {
  {
    const Hook hook([] { std::raise(SIGSEGV); });
    EXPECT_FALSE(loadError(kScrew).empty());
  }
  const Model m = Model::load(kScrew);  // the same file, read normally in a new child
  EXPECT_GT(m.convertedFaceCount(), 0u);
  EXPECT_EQ(m.fileLosses().facesLost, 0u);
}

// The mesh reader too: Debian's OpenMesh asserts on "f /7" (a face with only a texture index),
// which aborted the whole process before the reader ran in a child (fuzz finding).
TEST(ReaderIsolation, OpenMeshAssertionOnABadObjIsAnError) {
  const std::string path = std::string(ZT_STEP_DIR) + "/../fuzz/obj/face-without-vertex-index.obj";
  const std::string err = loadError(path);
  EXPECT_NE(err.find(path), std::string::npos) << err;
  EXPECT_NE(err.find("OpenMesh"), std::string::npos) << err;
}

TEST(ReaderIsolation, MeshReaderCrashIsAnErrorAndTheNextLoadWorks) {
  const std::string obj = std::string(ZT_EXAMPLES_DIR) + "/rounded_box.obj";
  {
    const Hook hook([] { std::raise(SIGSEGV); });
    const std::string err = loadError(obj);
    EXPECT_NE(err.find("crashed"), std::string::npos) << err;
  }
  const Model m = Model::load(obj);
  EXPECT_GT(m.convertedFaceCount(), 0u);
}
