// `zonotrace view` (issue 17), run as a subprocess: the page is one file holding its data, with no
// reference to anything outside it; bad input exits 1. The page's behaviour in a browser is tested
// by tests/viewer/run.mjs (ctest Viewer.*).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

namespace {

struct ViewRun {
  int exitCode = -1;
  std::string out, err;
};

std::filesystem::path dir() {
  static const auto d = [] {
    auto p = std::filesystem::temp_directory_path() / ("zt_view_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(p);
    return p;
  }();
  return d;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

ViewRun run(const std::string& args) {
  const auto errFile = dir() / "stderr.txt";
  const std::string cmd = std::string("'") + ZT_CLI_PATH + "' " + args + " 2>'" + errFile.string() + "'";
  ViewRun r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = ::pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(errFile);
  return r;
}

std::string caseFile(const std::string& name) { return std::string(ZT_CASES_DIR) + "/" + name + ".json"; }

/// The data the page carries (the text of <script id="zt-data">).
nlohmann::json pageData(const std::string& page) {
  const std::string open = "<script type=\"application/json\" id=\"zt-data\">";
  const auto a = page.find(open);
  if (a == std::string::npos) return nullptr;
  const auto b = page.find("</script>", a);
  return nlohmann::json::parse(page.substr(a + open.size(), b - a - open.size()));
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(CliView, HelpDescribesThePage) {
  const ViewRun r = run("view --help");
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_NE(r.out.find("self-contained HTML page"), std::string::npos);
  EXPECT_NE(r.out.find("--serve"), std::string::npos);
  EXPECT_NE(r.out.find("--case"), std::string::npos);
}

TEST(CliView, PageHoldsTheResultAndNothingOutsideIt) {
  const auto json = (dir() / "steinmetz.json").string(), html = (dir() / "steinmetz.html").string();
  ASSERT_EQ(run("intersect '" + caseFile("steinmetz-cylinders") + "' -o '" + json + "'").exitCode, 0);
  const ViewRun r = run("view '" + json + "' --case '" + caseFile("steinmetz-cylinders") + "' -o '" + html + "'");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string page = slurp(html);
  const auto data = pageData(page);
  const auto result = nlohmann::json::parse(slurp(json));
  ASSERT_TRUE(data.is_object());
  EXPECT_EQ(data["curves"].size(), result["curves"].size());
  EXPECT_EQ(data["points"].size(), result["isolated_points"].size());
  EXPECT_EQ(data["surfaces"].size(), 2u);  // --case: both patches
  for (std::size_t i = 0; i < data["curves"].size(); ++i)
    EXPECT_EQ(data["curves"][i]["xyz"].size(), 3 * result["curves"][i]["points"].size());
  // Offline: no external script, style sheet, image or font.
  for (const char* ref : {"<script src", "<link rel=\"stylesheet\"", "<img", "@import", "url(http"})
    EXPECT_EQ(page.find(ref), std::string::npos) << ref;
  EXPECT_EQ(count(page, "</script>"), 2u);  // the data element and the script, nothing else closes one
}

TEST(CliView, TextInTheDataCannotEndItsScriptElement) {
  const auto json = (dir() / "hostile.json").string();
  std::ofstream(json) << R"({"status":"incomplete","status_reason":"</script><script>alert(1)</script><!--",)"
                      << R"("curves":[],"isolated_points":[],"overlaps":[]})";
  const ViewRun r = run("view '" + json + "'");  // to standard output
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(count(r.out, "</script>"), 2u);
  EXPECT_EQ(pageData(r.out)["status_reason"], "</script><script>alert(1)</script><!--");
}

TEST(CliView, BadInputExitsOne) {
  const auto notResult = (dir() / "not-a-result.json").string();
  std::ofstream(notResult) << R"({"curves": 3})";
  for (const std::string& args : {std::string("view /no/such/file.json"), "view '" + notResult + "'",
                                  "view '" + caseFile("steinmetz-cylinders") + "' --port 70000 --serve",
                                  "view '" + (dir() / "x.txt").string() + "'"}) {
    if (args.find("x.txt") != std::string::npos) std::ofstream(dir() / "x.txt") << "{}";
    const ViewRun r = run(args);
    EXPECT_EQ(r.exitCode, 1) << args;
    EXPECT_FALSE(r.err.empty()) << args;
  }
  const ViewRun r = run("view '" + notResult + "'");
  EXPECT_NE(r.err.find("zonotrace: error: "), std::string::npos) << r.err;
}

}  // namespace
