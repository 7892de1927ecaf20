// Every case in tests/cases through the server (unary and stream) gives the same result as the
// in-process intersect() — the engine behind `zonotrace intersect` — vertex for vertex.
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "server/server_process.hpp"
#include "zonotrace/trace/intersect.hpp"

namespace zt_test {
namespace {

zonotrace::IntersectionResult inProcess(const zonotrace::IntersectionCase& c) {
  zonotrace::IntersectOptions o;
  o.tolerance = c.tolerance;
  return zonotrace::intersect(c.a, c.b, o);
}

class ServerCase : public ::testing::TestWithParam<std::string> {};

TEST_P(ServerCase, UnaryIntersectMatchesInProcess) {
  const auto c = zonotrace::readCaseFile(casePath(GetParam()));
  auto& server = sharedServer();
  auto stub = server.stub();
  v1::IntersectResponse resp;
  const grpc::Status st = callIntersect(*stub, requestFromCase(c, "case-" + GetParam()), &resp);
  ASSERT_TRUE(st.ok()) << st.error_code() << " " << st.error_message() << "\n" << server.log();
  EXPECT_EQ(resp.request_id(), "case-" + GetParam());
  EXPECT_EQ(resp.result().tolerance(), c.tolerance);
  expectSameResult(resp.result(), inProcess(c), GetParam());
  // The log has one line for this request with its id, sizes, status and time.
  const std::string log = server.log();
  const auto at = log.find("id=case-" + GetParam() + " ");
  ASSERT_NE(at, std::string::npos) << log;
  const std::string line = log.substr(at, log.find('\n', at) - at);
  EXPECT_NE(line.find("req_bytes="), std::string::npos) << line;
  EXPECT_NE(line.find("status=OK"), std::string::npos) << line;
  EXPECT_NE(line.find(" ms="), std::string::npos) << line;
}

// The same pair through the command line: `zonotrace intersect CASE --format json` and the server agree.
TEST_P(ServerCase, UnaryIntersectMatchesCommandLine) {
  const std::string out =
      (std::filesystem::temp_directory_path() / ("zt_cli_" + std::to_string(::getpid()) + ".json")).string();
  auto [rc, text] = runCommand(std::string(ZT_CLI_PATH) + " intersect " + casePath(GetParam()) +
                               " --format json -o " + out);
  ASSERT_EQ(rc, 0) << text;
  std::ifstream in(out);
  const auto cli = zonotrace::resultFromJson(nlohmann::json::parse(in));
  std::filesystem::remove(out);
  const auto c = zonotrace::readCaseFile(casePath(GetParam()));
  auto& server = sharedServer();
  auto stub = server.stub();
  v1::IntersectResponse resp;
  const grpc::Status st = callIntersect(*stub, requestFromCase(c), &resp);
  ASSERT_TRUE(st.ok()) << st.error_message();
  expectSameResult(resp.result(), cli, "zonotrace intersect " + GetParam());
}

INSTANTIATE_TEST_SUITE_P(Cases, ServerCase, ::testing::ValuesIn(caseNames()),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

// All cases over one bidirectional stream: one response per request, tagged with its id, each equal
// to the in-process result; a malformed pair in the middle gets an error response and the stream goes on.
TEST(ServerStream, AllCasesOverOneStreamTaggedByRequestId) {
  auto& server = sharedServer();
  auto stub = server.stub();
  std::map<std::string, zonotrace::IntersectionCase> cases;
  for (const auto& n : caseNames()) cases.emplace("id-" + n, zonotrace::readCaseFile(casePath(n)));

  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::minutes(10));
  auto stream = stub->IntersectStream(&ctx);
  std::map<std::string, v1::IntersectResponse> got;
  std::vector<std::string> order;
  std::thread reader([&] {
    v1::IntersectResponse r;
    while (stream->Read(&r)) {
      order.push_back(r.request_id());
      got[r.request_id()] = r;
    }
  });
  bool first = true;
  for (const auto& [id, c] : cases) {
    bool ok = stream->Write(requestFromCase(c, id));
    if (ok && first) {  // a bad pair early on
      v1::IntersectRequest bad = requestFromCase(c, "bad-one");
      bad.mutable_a()->set_points(0, std::nan(""));
      ok = stream->Write(bad);
      first = false;
    }
    if (!ok) {
      ADD_FAILURE() << "stream write failed at " << id;
      break;
    }
  }
  stream->WritesDone();
  reader.join();
  const grpc::Status st = stream->Finish();
  ASSERT_TRUE(st.ok()) << st.error_message() << "\n" << server.log();

  ASSERT_EQ(got.size(), cases.size() + 1);
  EXPECT_EQ(std::set<std::string>(order.begin(), order.end()).size(), order.size()) << "an id answered twice";
  ASSERT_TRUE(got.count("bad-one"));
  EXPECT_FALSE(got["bad-one"].has_result());
  EXPECT_EQ(got["bad-one"].error().code(), static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_EQ(got["bad-one"].error().field(), "a.points[0]") << got["bad-one"].error().message();
  for (const auto& [id, c] : cases) {
    ASSERT_TRUE(got.count(id)) << id;
    EXPECT_FALSE(got[id].has_error()) << id << ": " << got[id].error().message();
    expectSameResult(got[id].result(), inProcess(c), id);
  }
}

// Results come back in completion order: a quick pair sent after a slow one is answered first.
TEST(ServerStream, ResultsInCompletionOrder) {
  auto& server = sharedServer();
  auto stub = server.stub();
  const auto slow = zonotrace::readCaseFile(casePath("egg-crate-ill-conditioned"));
  const auto quick = zonotrace::readCaseFile(casePath("dome-apex-tangent"));
  const auto t0 = std::chrono::steady_clock::now();
  { v1::IntersectResponse r; ASSERT_TRUE(callIntersect(*stub, requestFromCase(slow), &r).ok()); }
  const double slowMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  double quickMs = 1e9;  // the best of three: the machine may be busy
  for (int i = 0; i < 3; ++i) {
    const auto t1 = std::chrono::steady_clock::now();
    v1::IntersectResponse r;
    ASSERT_TRUE(callIntersect(*stub, requestFromCase(quick), &r).ok());
    quickMs = std::min(quickMs, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count());
  }
  if (slowMs < 3 * quickMs) GTEST_SKIP() << "no case slow enough to show the order: " << slowMs << " ms vs " << quickMs;

  grpc::ClientContext ctx;
  auto stream = stub->IntersectStream(&ctx);
  ASSERT_TRUE(stream->Write(requestFromCase(slow, "slow")));
  ASSERT_TRUE(stream->Write(requestFromCase(quick, "quick")));
  stream->WritesDone();
  std::vector<std::string> order;
  v1::IntersectResponse r;
  while (stream->Read(&r)) order.push_back(r.request_id());
  ASSERT_TRUE(stream->Finish().ok());
  EXPECT_EQ(order, (std::vector<std::string>{"quick", "slow"}));
}

}  // namespace
}  // namespace zt_test

namespace zt_test {
namespace {

// options.splines: every curve's certified spline comes back in Curve.spline, number for number
// as in process (the proto carries the same doubles as the JSON); without it none, and a VTP file
// asked for with it is still written.
TEST(ServerSplines, CurveSplineMatchesInProcess) {
  const auto c = zonotrace::readCaseFile(casePath("steinmetz-cylinders"));
  auto& server = sharedServer();
  auto stub = server.stub();
  v1::IntersectRequest req = requestFromCase(c);
  req.mutable_options()->set_splines(true);
  req.mutable_options()->set_spline_samples(4);
  req.mutable_options()->add_formats(v1::OUTPUT_FORMAT_GLTF);
  v1::IntersectResponse resp;
  ASSERT_TRUE(callIntersect(*stub, req, &resp).ok()) << server.log();
  zonotrace::IntersectOptions o;
  o.tolerance = c.tolerance;
  o.splines = true;
  const zonotrace::IntersectionResult r = zonotrace::intersect(c.a, c.b, o);
  ASSERT_EQ(resp.result().curves_size(), static_cast<int>(r.curves.size()));
  std::uint64_t segments = 0;
  for (int i = 0; i < resp.result().curves_size(); ++i) {
    const v1::Curve& m = resp.result().curves(i);
    const zonotrace::CurveSpline& s = r.curves[static_cast<std::size_t>(i)].spline;
    ASSERT_TRUE(m.has_spline()) << m.spline_error();
    ASSERT_EQ(m.spline().tau_size(), static_cast<int>(s.tau.size()));
    for (std::size_t k = 0; k < s.tau.size(); ++k) {
      const int ki = static_cast<int>(k);
      EXPECT_EQ(m.spline().tau(ki), s.tau[k]);
      for (int d = 0; d < 3; ++d) {
        EXPECT_EQ(m.spline().points(3 * ki + d), s.points[k][static_cast<std::size_t>(d)]);
        EXPECT_EQ(m.spline().tangents(3 * ki + d), s.tangents[k][static_cast<std::size_t>(d)]);
      }
      for (int d = 0; d < 2; ++d) {
        EXPECT_EQ(m.spline().uv_a_tangents(2 * ki + d), s.uvATangents[k][static_cast<std::size_t>(d)]);
        EXPECT_EQ(m.spline().st_b(2 * ki + d), s.stB[k][static_cast<std::size_t>(d)]);
      }
      EXPECT_EQ(m.spline().vertex(ki), s.vertex[k]);
    }
    EXPECT_EQ(m.spline().bound(), s.bound);
    segments += s.segments();
  }
  EXPECT_EQ(resp.result().stats().spline_segments(), segments);
  ASSERT_EQ(resp.files_size(), 1);
  EXPECT_NE(resp.files(0).data().find("curve 0 spline"), std::string::npos);
  // Without the option: no spline.
  v1::IntersectResponse plain;
  ASSERT_TRUE(callIntersect(*stub, requestFromCase(c), &plain).ok());
  for (const v1::Curve& m : plain.result().curves()) EXPECT_FALSE(m.has_spline());
  EXPECT_EQ(plain.result().stats().spline_segments(), 0u);
}

}  // namespace
}  // namespace zt_test
