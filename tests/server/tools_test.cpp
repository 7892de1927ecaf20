// Standard tooling against the real server: grpcurl (reflection, a call, health), the C++ health
// stub, and the Python client in clients/python (end to end, every case).
#include <nlohmann/json.hpp>

#include "grpc/health/v1/health.grpc.pb.h"
#include "server/server_process.hpp"
#include "zonotrace/trace/intersect.hpp"

namespace zt_test {
namespace {

using nlohmann::json;

std::string grpcurlOrFail() {
  const std::string g = findTool("grpcurl", "ZT_GRPCURL");
  if (g.empty())
    ADD_FAILURE() << "grpcurl not found (looked at $ZT_GRPCURL, $HOME/go/bin, PATH). Install it with:\n"
                     "  GOBIN=$HOME/go/bin go install github.com/fullstorydev/grpcurl/cmd/grpcurl@v1.9.4";
  return g;
}

std::string tempFile(const std::string& name) {
  return (std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_" + name)).string();
}

json patchJson(const v1::Patch& p) {
  return {{"degree_u", p.degree_u()},
          {"degree_v", p.degree_v()},
          {"points", std::vector<double>(p.points().begin(), p.points().end())},
          {"weights", std::vector<double>(p.weights().begin(), p.weights().end())}};
}

zonotrace::IntersectionResult inProcess(const zonotrace::IntersectionCase& c) {
  zonotrace::IntersectOptions o;
  o.tolerance = c.tolerance;
  return zonotrace::intersect(c.a, c.b, o);
}

/// Compares a JSON result (FORMAT.md form, as written by the Python client) with the in-process result.
void expectSameJsonResult(const json& j, const zonotrace::IntersectionResult& local, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(j.at("status").get<std::string>(), zonotrace::toString(local.status));
  ASSERT_EQ(j.at("curves").size(), local.curves.size());
  for (std::size_t k = 0; k < local.curves.size(); ++k) {
    const auto& jc = j["curves"][k];
    const auto& lc = local.curves[k];
    EXPECT_EQ(jc.at("closed").get<bool>(), lc.closed);
    ASSERT_EQ(jc.at("points").size(), lc.points.size());
    for (std::size_t i = 0; i < lc.points.size(); ++i) {
      for (int d = 0; d < 3; ++d) ASSERT_EQ(jc["points"][i][d].get<double>(), lc.points[i][d]) << "curve " << k;
      for (int d = 0; d < 2; ++d) ASSERT_EQ(jc["uv_a"][i][d].get<double>(), lc.uvA[i][d]) << "curve " << k;
      for (int d = 0; d < 2; ++d) ASSERT_EQ(jc["st_b"][i][d].get<double>(), lc.stB[i][d]) << "curve " << k;
    }
  }
  EXPECT_EQ(j.at("isolated_points").size(), local.isolatedPoints.size());
  EXPECT_EQ(j.at("overlaps").size(), local.overlaps.size());
}

TEST(Grpcurl, ListsServicesByReflection) {
  const std::string g = grpcurlOrFail();
  if (g.empty()) return;
  auto& server = sharedServer();
  auto [rc, out] = runCommand(g + " -plaintext " + server.address() + " list");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("zonotrace.v1.Intersector"), std::string::npos) << out;
  EXPECT_NE(out.find("grpc.health.v1.Health"), std::string::npos) << out;
  auto [rc2, methods] = runCommand(g + " -plaintext " + server.address() + " list zonotrace.v1.Intersector");
  ASSERT_EQ(rc2, 0) << methods;
  for (const char* m : {"Intersect", "IntersectStream", "GetInfo"})
    EXPECT_NE(methods.find(std::string("zonotrace.v1.Intersector.") + m), std::string::npos) << methods;
  auto [rc3, desc] = runCommand(g + " -plaintext " + server.address() + " describe zonotrace.v1.Patch");
  ASSERT_EQ(rc3, 0) << desc;
  EXPECT_NE(desc.find("repeated double points = 3;"), std::string::npos) << desc;
}

TEST(Grpcurl, CallsIntersectAndGetInfo) {
  const std::string g = grpcurlOrFail();
  if (g.empty()) return;
  auto& server = sharedServer();
  const auto c = zonotrace::readCaseFile(casePath("sphere-band-vs-tilted-plane"));
  const v1::IntersectRequest r = requestFromCase(c);
  const json body = {{"a", patchJson(r.a())},
                     {"b", patchJson(r.b())},
                     {"options", {{"tolerance", c.tolerance}, {"formats", {"OUTPUT_FORMAT_JSON"}}}},
                     {"request_id", "from-grpcurl"}};
  const std::string reqFile = tempFile("grpcurl_req.json");
  std::ofstream(reqFile) << body.dump();
  auto [rc, out] = runCommand(g + " -plaintext -max-msg-sz 268435456 -d @ " + server.address() +
                              " zonotrace.v1.Intersector/Intersect < " + reqFile);
  std::filesystem::remove(reqFile);
  ASSERT_EQ(rc, 0) << out;
  const json resp = json::parse(out);
  EXPECT_EQ(resp.value("requestId", resp.value("request_id", "")), "from-grpcurl");
  const auto local = inProcess(c);
  ASSERT_EQ(resp["result"].value("curves", json::array()).size(), local.curves.size()) << out.substr(0, 2000);
  for (std::size_t k = 0; k < local.curves.size(); ++k) {
    const auto& pts = resp["result"]["curves"][k]["points"];
    ASSERT_EQ(pts.size(), 3 * local.curves[k].points.size());
    for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_EQ(pts[i].get<double>(), local.curves[k].points[i / 3][i % 3]);
  }
  ASSERT_EQ(resp["files"].size(), 1u);
  EXPECT_EQ(resp["files"][0]["format"], "OUTPUT_FORMAT_JSON");

  auto [rc2, info] = runCommand(g + " -plaintext " + server.address() + " zonotrace.v1.Intersector/GetInfo");
  ASSERT_EQ(rc2, 0) << info;
  const json ji = json::parse(info);
  EXPECT_EQ(ji.value("version", ""), ZT_VERSION);
  EXPECT_EQ(ji.value("max_degree", ji.value("maxDegree", 0)), zonotrace::kMaxDegree) << info;
}

TEST(Grpcurl, BadRequestShowsStatusAndField) {
  const std::string g = grpcurlOrFail();
  if (g.empty()) return;
  auto& server = sharedServer();
  auto [rc, out] = runCommand(g + " -plaintext -d '{\"a\":{\"degree_u\":1000,\"degree_v\":1},\"b\":{}}' " +
                              server.address() + " zonotrace.v1.Intersector/Intersect");
  EXPECT_NE(rc, 0) << out;
  EXPECT_NE(out.find("ResourceExhausted"), std::string::npos) << out;
  EXPECT_NE(out.find("a.degree_u"), std::string::npos) << out;
}

TEST(Grpcurl, HealthCheckAnswersServing) {
  const std::string g = grpcurlOrFail();
  if (g.empty()) return;
  auto& server = sharedServer();
  for (const std::string service : {"zonotrace.v1.Intersector", ""}) {
    auto [rc, out] = runCommand(g + " -plaintext -d '{\"service\":\"" + service + "\"}' " + server.address() +
                                " grpc.health.v1.Health/Check");
    ASSERT_EQ(rc, 0) << out;
    EXPECT_EQ(json::parse(out).value("status", ""), "SERVING") << out;
  }
}

TEST(Health, CppStubAnswersServing) {
  auto& server = sharedServer();
  auto health = grpc::health::v1::Health::NewStub(server.channel());
  grpc::health::v1::HealthCheckRequest req;
  req.set_service("zonotrace.v1.Intersector");
  grpc::health::v1::HealthCheckResponse resp;
  grpc::ClientContext ctx;
  ASSERT_TRUE(health->Check(&ctx, req, &resp).ok());
  EXPECT_EQ(resp.status(), grpc::health::v1::HealthCheckResponse::SERVING);
}

// clients/python/example.py on every case: the glTF is saved, and its result (saved as JSON) equals
// the in-process result vertex for vertex. Needs the venv (see clients/python/README.md).
TEST(PythonClient, ExampleOnEveryCaseMatchesInProcess) {
  const std::string python = pythonClientOrFail();
  if (python.empty()) return;
  auto& server = sharedServer();
  const std::string dir = tempFile("pyclient");
  std::filesystem::create_directories(dir);
  const std::string client = std::string(ZT_SOURCE_DIR) + "/clients/python";
  auto [grc, gout] = runCommand(python + " " + client + "/generate_stubs.py --out " + dir + "/gen");
  ASSERT_EQ(grc, 0) << gout;
  for (const auto& name : caseNames()) {
    SCOPED_TRACE(name);
    const std::string gltf = dir + "/" + name + ".gltf", js = dir + "/" + name + ".json";
    auto [rc, out] = runCommand("ZT_PY_GEN=" + dir + "/gen " + python + " " + client + "/example.py --server " +
                                server.address() + " --check-health -o " + gltf + " --result-json " + js + " " +
                                casePath(name));
    ASSERT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("SERVING"), std::string::npos) << out;
    std::ifstream g(gltf);
    ASSERT_TRUE(g.good()) << "no glTF saved";
    const json gj = json::parse(g);
    EXPECT_EQ(gj["asset"]["version"], "2.0");
    std::ifstream jr(js);
    expectSameJsonResult(json::parse(jr), inProcess(zonotrace::readCaseFile(casePath(name))), name);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace zt_test

namespace zt_test {
namespace {

// `zonotrace-server --health-check ADDR` (the Docker HEALTHCHECK) exits 0 and prints SERVING.
TEST(Health, HealthCheckModeOfTheBinary) {
  auto& server = sharedServer();
  auto [rc, out] = runCommand(std::string(ZT_SERVER_PATH) + " --health-check " + server.address());
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("SERVING"), std::string::npos) << out;
  auto [rc2, out2] = runCommand(std::string(ZT_SERVER_PATH) + " --health-check 127.0.0.1:1");
  EXPECT_NE(rc2, 0) << out2;
}

}  // namespace
}  // namespace zt_test
