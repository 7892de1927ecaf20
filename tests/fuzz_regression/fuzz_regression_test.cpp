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
