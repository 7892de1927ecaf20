// Every fuzz finding (tests/data/fuzz/<target>/) through the fuzz target's own entry point
// (fuzz/<target>.cpp, compiled here without libFuzzer): each must end in a clean rejection or a
// result. A crash, a sanitizer report or an exception escaping the entry fails the test.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "targets.hpp"
#ifdef ZT_FUZZ_HAVE_REQUEST
#include <unistd.h>

#include <sstream>

#include "zonotrace/io/write.hpp"
#endif

namespace {

using Entry = std::string (*)(const std::uint8_t*, std::size_t);

void runAll(const std::string& target, Entry entry) {
  const std::filesystem::path dir = std::filesystem::path(ZT_FUZZ_DATA_DIR) / target;
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().filename() == "README.md") continue;
    std::ifstream in(e.path(), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::string outcome;
    EXPECT_NO_THROW(outcome = entry(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size())) << e.path();
    EXPECT_TRUE(outcome.rfind("ok", 0) == 0 || outcome.rfind("rejected", 0) == 0) << e.path() << ": " << outcome;
    std::cout << "  " << e.path().filename().string() << ": " << outcome.substr(0, 160) << "\n";
    ++n;
  }
  EXPECT_GT(n, 0u) << dir << " holds no inputs";
}

}  // namespace

TEST(FuzzRegression, CaseJson) { runAll("case_json", zonotrace::fuzz::caseJson); }
#ifdef ZT_FUZZ_HAVE_MODEL
TEST(FuzzRegression, Obj) { runAll("obj", zonotrace::fuzz::obj); }
TEST(FuzzRegression, Step) { runAll("step", zonotrace::fuzz::step); }
#endif
#ifdef ZT_FUZZ_HAVE_REQUEST
TEST(FuzzRegression, Request) { runAll("request", zonotrace::fuzz::request); }
#endif

#ifdef ZT_FUZZ_HAVE_REQUEST
// The request finding, deterministically: an incomplete result cut by its 0.2 s time limit held
// a curve with one vertex, and the .vtp writer made a one-point VTK line cell, on which
// vtkXMLPolyDataWriter dereferenced null (SEGV in vtkPolyData::GetCellType). Every writer must
// take curves and overlap outlines of one and of zero points.
TEST(FuzzRegression, WritersTakeOneAndZeroPointCurves) {
  zonotrace::IntersectionResult r;
  r.status = zonotrace::ResultStatus::Incomplete;
  r.statusReason = "time limit";
  r.curves.resize(3);
  r.curves[0].points = {{0.5, 0.5, 0}};
  r.curves[0].uvA = {{0.5, 0.5}};
  r.curves[0].stB = {{0.25, 0.5}};
  r.curves[1].closed = true;
  r.curves[1].points = {{0.1, 0.1, 0}};
  r.curves[1].uvA = {{0.1, 0.1}};
  r.curves[1].stB = {{0.1, 0.2}};
  r.overlaps.resize(2);
  r.overlaps[0].uvA = {{0.3, 0.3}};
  r.overlaps[0].stB = {{0.3, 0.3}};
  const zonotrace::BezierPatch a(1, 1, {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}});
  zonotrace::io::WriteOptions wo;
  wo.withSurfaces = true;
  wo.withParameterPlanes = true;
  wo.a = &a;
  wo.b = &a;
  for (const auto f : {zonotrace::io::OutputFormat::Json, zonotrace::io::OutputFormat::Gltf, zonotrace::io::OutputFormat::Glb,
                       zonotrace::io::OutputFormat::Vtp}) {
    std::ostringstream os;
    EXPECT_NO_THROW(zonotrace::io::write(r, f, wo, os)) << zonotrace::io::toString(f);
    EXPECT_FALSE(os.str().empty()) << zonotrace::io::toString(f);
  }
  const auto dir = std::filesystem::temp_directory_path() / ("zt-fuzz-vtm-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  EXPECT_NO_THROW(zonotrace::io::writeFile(r, wo, (dir / "short.vtm").string()));  // vtm: a file and its pieces
  EXPECT_TRUE(std::filesystem::exists(dir / "short.vtm"));
  std::filesystem::remove_all(dir);
}
#endif
