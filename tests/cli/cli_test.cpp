// The `zonotrace` command line (ZT_CLI_PATH), run as a subprocess.
// Documented behaviour: `zonotrace intersect CASE.json [--tolerance T] [--format json] [-o FILE]`,
// `zonotrace prune CASE.json --bounder ia|aa-box|zonotope [--leaf-size W] --format json`.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "support/case_files.hpp"

namespace {

struct CliRun {
  int exitCode = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

std::filesystem::path tempDir() {
  static const auto dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("zt_cli_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

std::string readAll(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

CliRun run(const std::string& args) {
  const auto errFile = tempDir() / "stderr.txt";
  const std::string cmd = std::string("'") + ZT_CLI_PATH + "' " + args + " 2>'" + errFile.string() + "'";
  CliRun r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = ::pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = readAll(errFile);
  return r;
}

std::string write(const std::string& name, const std::string& text) {
  const auto p = tempDir() / name;
  std::ofstream(p) << text;
  return p.string();
}

std::string bicubic(const std::string& pointsOverride = "", const std::string& extra = "") {
  std::string pts;
  for (int k = 0; k < 16; ++k) {
    if (k) pts += ",";
    // Appended piece by piece: GCC 12 gives a false -Wrestrict on `"[" + std::string&&`.
    pts += '[';
    pts += std::to_string(k / 4 / 3.0);
    pts += ',';
    pts += std::to_string(k % 4 / 3.0);
    pts += ",0.1]";
  }
  return "{\"degree\":[3,3],\"points\":[" + (pointsOverride.empty() ? pts : pointsOverride) + "]" + extra + "}";
}

std::string caseText(const std::string& a, const std::string& b) {
  return "{\"name\":\"t\",\"tolerance\":1e-6,\"a\":" + a + ",\"b\":" + b + "}";
}

// Non-zero exit, and the error message is one line naming `field`.
void expectFieldError(const CliRun& r, const std::string& field) {
  EXPECT_NE(r.exitCode, 0) << "stdout: " << r.out;
  EXPECT_NE(r.err.find(field), std::string::npos) << "stderr does not name '" << field << "': " << r.err;
  std::string e = r.err;
  while (!e.empty() && e.back() == '\n') e.pop_back();
  EXPECT_EQ(e.find('\n'), std::string::npos) << "message is not one line: " << r.err;
}

}  // namespace

TEST(Cli, VersionPrintsName) {
  const CliRun r = run("--version");
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_NE((r.out + r.err).find("zonotrace"), std::string::npos) << r.out << r.err;
}

TEST(Cli, HelpExitsZero) {
  const CliRun r = run("--help");
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_NE(r.out.find("intersect"), std::string::npos) << r.out;
  const CliRun ri = run("intersect --help");
  EXPECT_EQ(ri.exitCode, 0);
  EXPECT_NE(ri.out.find("--tolerance"), std::string::npos) << ri.out;
}

TEST(Cli, NoSubcommandFails) { EXPECT_NE(run("").exitCode, 0); }

TEST(Cli, IntersectMissingFile) {
  const CliRun r = run("intersect '" + (tempDir() / "does-not-exist.json").string() + "'");
  expectFieldError(r, "does-not-exist.json");
}

TEST(Cli, IntersectNotJson) {
  const std::string f = write("notjson.json", "this is { not json");
  expectFieldError(run("intersect '" + f + "'"), "notjson.json");
}

TEST(Cli, IntersectNaNLiteralIsNotJson) {
  // JSON has no NaN: the file is rejected at parse time, naming the file.
  std::string pts;
  for (int k = 0; k < 16; ++k) pts += std::string(k ? "," : "") + (k == 5 ? "[NaN,0,0]" : "[0,0,0]");
  const std::string f = write("nan.json", caseText(bicubic(pts), bicubic()));
  expectFieldError(run("intersect '" + f + "'"), "nan.json");
}

TEST(Cli, IntersectOverflowToInfNamesField) {
  // 1e999 overflows the JSON number parser (nlohmann out_of_range 406): rejected while
  // parsing, so the one-line message names the file (no field context exists yet).
  std::string pts;
  for (int k = 0; k < 16; ++k) pts += std::string(k ? "," : "") + (k == 5 ? "[0,1e999,0]" : "[0,0,0]");
  const std::string f = write("inf.json", caseText(bicubic(pts), bicubic()));
  expectFieldError(run("intersect '" + f + "'"), "inf.json");
}

TEST(Cli, IntersectWrongPointCount) {
  const std::string f = write("count.json", caseText(bicubic(), bicubic("[0,0,0],[1,0,0],[0,1,0]")));
  expectFieldError(run("intersect '" + f + "'"), "b.points");
}

TEST(Cli, IntersectBadWeight) {
  std::string w = ",\"weights\":[1,1,1,0,1,1,1,1,1,1,1,1,1,1,1,1]";
  const std::string f = write("weight.json", caseText(bicubic("", w), bicubic()));
  expectFieldError(run("intersect '" + f + "'"), "a.weights[3]");
}

TEST(Cli, IntersectBadDegree) {
  const std::string f = write("degree.json", caseText("{\"degree\":[25,1],\"points\":[]}", bicubic()));
  expectFieldError(run("intersect '" + f + "'"), "degree");
}

TEST(Cli, IntersectMissingField) {
  const std::string f = write("missing.json", "{\"name\":\"t\",\"a\":" + bicubic() + "}");
  expectFieldError(run("intersect '" + f + "'"), "b");
}

TEST(Cli, IntersectBadTolerance) {
  const auto cs = zonotrace::testing::caseFiles(ZT_CASES_DIR);
  ASSERT_FALSE(cs.empty());
  EXPECT_NE(run("intersect '" + cs.front().string() + "' --tolerance -1").exitCode, 0);
  EXPECT_NE(run("intersect '" + cs.front().string() + "' --tolerance abc").exitCode, 0);
}

// The tolerance floor (1e-13 x the patches' size, intersect.hpp): at it the call runs, one step
// below it is a one-line error that gives the floor. The bicubic here spans 1 x 1: size √2.
TEST(Cli, IntersectToleranceFloor) {
  const std::string f = write("floor.json", caseText(bicubic(), bicubic()));
  const CliRun below = run("intersect '" + f + "' --tolerance 1e-300");
  EXPECT_EQ(below.exitCode, 1);
  EXPECT_NE(below.err.find("below the floor"), std::string::npos) << below.err;
  EXPECT_EQ(run("intersect '" + f + "' --tolerance 1.4e-13").exitCode, 1);  // just under 1e-13 * sqrt(2)
  EXPECT_EQ(run("intersect '" + f + "' --tolerance 1.5e-13 --budget 1000").exitCode, 0);
}

// Every command-line error exits 1 (as --help says), and a count that does not fit is refused,
// not wrapped: -5, 0, 2^64 and 2^64 - 1 + text; 2^64 - 1 itself is accepted.
TEST(Cli, BadOptionsExitOne) {
  const auto cs = zonotrace::testing::caseFiles(ZT_CASES_DIR);
  ASSERT_FALSE(cs.empty());
  const std::string c = "'" + cs.front().string() + "'";
  EXPECT_EQ(run("intersect " + c + " --format xyz").exitCode, 1);
  EXPECT_EQ(run("intersect " + c + " --no-such-option").exitCode, 1);
  for (const char* b : {"-5", "0", "18446744073709551616", "12abc", "1e6", ""}) {
    const CliRun r = run("intersect " + c + " --budget '" + std::string(b) + "'");
    EXPECT_EQ(r.exitCode, 1) << "--budget '" << b << "'";
    EXPECT_NE(r.err.find("budget"), std::string::npos) << r.err;
  }
  EXPECT_EQ(run("intersect " + c + " --budget 18446744073709551615 --tolerance 1e-3").exitCode, 0);
  EXPECT_EQ(run("batch x.step --budget -5").exitCode, 1);
  EXPECT_EQ(run("batch x.step --pair-time-limit nan").exitCode, 1);
  EXPECT_EQ(run("prune " + c + " --budget -5").exitCode, 1);
}

// --time-limit: a negative, non-numeric or NaN limit is refused (exit 1); a limit far below the
// case's time ends the result incomplete with the reason "time limit" (and still exit 0).
TEST(Cli, IntersectTimeLimit) {
  const std::string c = std::string("'") + ZT_CASES_DIR + "/egg-crate-ill-conditioned.json'";
  for (const char* t : {"-1", "abc", "nan", ""}) EXPECT_EQ(run("intersect " + c + " --time-limit '" + t + "'").exitCode, 1) << t;
  const CliRun r = run("intersect " + c + " --time-limit 1e-6");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("status"), "incomplete");
  EXPECT_NE(j.at("status_reason").get<std::string>().find("time limit"), std::string::npos) << j.at("status_reason");
  EXPECT_FALSE(j.at("unresolved").empty());
}

// A directory given as the input: the message names it.
TEST(Cli, IntersectDirectoryNamesThePath) {
  const CliRun r = run("intersect '" + tempDir().string() + "'");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find(tempDir().string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("directory"), std::string::npos) << r.err;
}

// Documented output: JSON result with status and curves (FORMAT.md), to stdout or -o FILE.
TEST(Cli, IntersectWritesJsonResult) {
  const auto path = std::filesystem::path(ZT_CASES_DIR) / "transversal-quadlin-vs-bicubic.json";
  const CliRun r = run("intersect '" + path.string() + "' --format json");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(r.out)) << r.out.substr(0, 500);
  EXPECT_EQ(j.value("status", ""), "complete");
  ASSERT_TRUE(j.contains("curves"));
  EXPECT_EQ(j["curves"].size(), 1u);
  for (const auto& c : j["curves"]) {
    EXPECT_EQ(c["points"].size(), c["uv_a"].size());
    EXPECT_EQ(c["points"].size(), c["st_b"].size());
  }
  const auto out = tempDir() / "result.json";
  const CliRun r2 = run("intersect '" + path.string() + "' --format json -o '" + out.string() + "'");
  ASSERT_EQ(r2.exitCode, 0) << r2.err;
  nlohmann::json j2;
  ASSERT_NO_THROW(j2 = nlohmann::json::parse(readAll(out)));
  EXPECT_EQ(j2["curves"].size(), j["curves"].size());
  // A looser tolerance is accepted.
  EXPECT_EQ(run("intersect '" + path.string() + "' --tolerance 1e-4 --format json -o '" + out.string() + "'").exitCode, 0);
}

TEST(Cli, PruneReportsJson) {
  const auto path = std::filesystem::path(ZT_CASES_DIR) / "egg-crate-loops.json";
  for (const char* b : {"ia", "aa-box", "zonotope"}) {
    const CliRun r = run("prune '" + path.string() + "' --bounder " + b + " --leaf-size 0.05 --format json");
    ASSERT_EQ(r.exitCode, 0) << b << ": " << r.err;
    EXPECT_TRUE(nlohmann::json::accept(r.out)) << b << ": " << r.out.substr(0, 300);
  }
  EXPECT_NE(run("prune '" + path.string() + "' --bounder nonsense --format json").exitCode, 0);
}
