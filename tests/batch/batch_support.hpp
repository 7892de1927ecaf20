#pragma once
// Helpers for the batch tests: small STEP models made with OCCT, CLI runs, record comparison.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <STEPControl_Writer.hxx>
#include <nlohmann/json.hpp>

#include "zonotrace/batch/batch.hpp"

namespace zt_test {

// Per process: two test runs on one machine (ctest -j, or a CI clone beside a developer's run)
// must not write each other's record files.
inline std::filesystem::path scratch(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("zt_batch_tests_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d / name;
}

/// A cylinder r=1, h=2 on the z axis (3 faces: lateral, two caps) written as STEP.
inline std::string cylinderStep() {
  const std::string p = scratch("cylinder.step").string();
  if (!std::filesystem::exists(p)) {
    STEPControl_Writer w;
    w.Transfer(BRepPrimAPI_MakeCylinder(1.0, 2.0).Shape(), STEPControl_AsIs);
    w.Write(p.c_str());
  }
  return p;
}

/// A box 2×1.5×1 written as STEP (6 plane faces).
inline std::string boxStep() {
  const std::string p = scratch("box.step").string();
  if (!std::filesystem::exists(p)) {
    STEPControl_Writer w;
    w.Transfer(BRepPrimAPI_MakeBox(2.0, 1.5, 1.0).Shape(), STEPControl_AsIs);
    w.Write(p.c_str());
  }
  return p;
}

struct CliRun {
  int status = -1;
  std::string err;
};

/// Runs the `zonotrace` binary with `args` (shell-quoted by the caller), stderr captured.
inline CliRun runCli(const std::string& args, const std::string& tag) {
  const auto errFile = scratch(tag + ".stderr").string();
  const std::string cmd = std::string(ZT_CLI_PATH) + " " + args + " 2>" + errFile;
  const int raw = std::system(cmd.c_str());
  CliRun r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(errFile);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  return r;
}

/// The face-pair records of a JSON Lines file without their timing ("seconds").
inline std::vector<nlohmann::json> recordsWithoutTiming(const std::string& path) {
  auto recs = zonotrace::batch::readRecords(path);
  for (auto& r : recs) r.erase("seconds");
  return recs;
}

}  // namespace zt_test
