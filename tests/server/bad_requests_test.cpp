// The bad-request table: each malformed or over-limit request gets its documented status code, a
// message (and google.rpc.BadRequest detail) naming the field, and the server keeps serving.
#include <functional>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "server/server_process.hpp"

namespace zt_test {
namespace {

struct BadCase {
  std::string name;
  std::function<void(v1::IntersectRequest&)> mutate;
  grpc::StatusCode code;
  std::string field;  ///< expected BadRequest field (and message prefix)
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

v1::IntersectRequest baseRequest() {
  return requestFromCase(zonotrace::readCaseFile(casePath("rational-cylinder-vs-bicubic")), "bad");
}

std::vector<BadCase> badCases() {
  using C = grpc::StatusCode;
  return {
      {"NaNCoordinate", [](auto& r) { r.mutable_a()->set_points(4, std::nan("")); }, C::INVALID_ARGUMENT,
       "a.points[1]"},
      {"InfiniteCoordinate", [](auto& r) { r.mutable_b()->set_points(0, INFINITY); }, C::INVALID_ARGUMENT,
       "b.points[0]"},
      {"WrongPointCount", [](auto& r) { for (int i = 0; i < 3; ++i) r.mutable_b()->mutable_points()->RemoveLast(); },
       C::INVALID_ARGUMENT, "b.points"},
      {"PointsNotTriples", [](auto& r) { r.mutable_b()->mutable_points()->RemoveLast(); }, C::INVALID_ARGUMENT,
       "b.points"},
      {"WrongWeightCount", [](auto& r) { r.mutable_a()->mutable_weights()->RemoveLast(); }, C::INVALID_ARGUMENT,
       "a.weights"},
      {"Degree1000", [](auto& r) { r.mutable_a()->set_degree_u(1000); }, C::RESOURCE_EXHAUSTED, "a.degree_u"},
      {"DegreeZero", [](auto& r) { r.mutable_b()->set_degree_v(0); }, C::INVALID_ARGUMENT, "b.degree_v"},
      {"ZeroWeights",
       [](auto& r) { for (auto& w : *r.mutable_a()->mutable_weights()) w = 0; }, C::INVALID_ARGUMENT, "a.weights[0]"},
      {"NegativeWeight", [](auto& r) { r.mutable_a()->set_weights(2, -1); }, C::INVALID_ARGUMENT, "a.weights[2]"},
      {"NaNWeight", [](auto& r) { r.mutable_a()->set_weights(1, std::nan("")); }, C::INVALID_ARGUMENT,
       "a.weights[1]"},
      {"EmptyPatch", [](auto& r) { r.mutable_a()->Clear(); }, C::INVALID_ARGUMENT, "a"},
      {"MissingPatch", [](auto& r) { r.clear_b(); }, C::INVALID_ARGUMENT, "b"},
      {"NegativeTolerance", [](auto& r) { r.mutable_options()->set_tolerance(-1e-6); }, C::INVALID_ARGUMENT,
       "options.tolerance"},
      {"NaNTolerance", [](auto& r) { r.mutable_options()->set_tolerance(std::nan("")); }, C::INVALID_ARGUMENT,
       "options.tolerance"},
      {"ToleranceBelowFloor", [](auto& r) { r.mutable_options()->set_tolerance(1e-300); }, C::INVALID_ARGUMENT,
       "options.tolerance"},
      {"BudgetOverLimit", [](auto& r) { r.mutable_options()->set_work_budget(1ull << 62); }, C::RESOURCE_EXHAUSTED,
       "options.work_budget"},
      {"UnknownFormat", [](auto& r) { r.mutable_options()->add_formats(static_cast<v1::OutputFormat>(99)); },
       C::INVALID_ARGUMENT, "options.formats[0]"},
  };
}

class BadRequest : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadRequest, DocumentedStatusNamingTheFieldAndServerKeepsServing) {
  const BadCase& bc = GetParam();
  auto& server = sharedServer();
  auto stub = server.stub();
  v1::IntersectRequest req = baseRequest();
  bc.mutate(req);
  v1::IntersectResponse resp;
  const grpc::Status st = callIntersect(*stub, req, &resp, std::chrono::seconds(30));
  EXPECT_EQ(st.error_code(), bc.code) << st.error_message();
  EXPECT_EQ(st.error_message().rfind(bc.field + ":", 0), 0u) << "message should start with the field: "
                                                            << st.error_message();
  google::rpc::Status details;
  ASSERT_TRUE(details.ParseFromString(st.error_details())) << "no google.rpc.Status in the details";
  EXPECT_EQ(details.code(), static_cast<int>(bc.code));
  ASSERT_EQ(details.details_size(), 1);
  google::rpc::BadRequest bad;
  ASSERT_TRUE(details.details(0).UnpackTo(&bad));
  ASSERT_EQ(bad.field_violations_size(), 1);
  EXPECT_EQ(bad.field_violations(0).field(), bc.field);
  expectStillServing(server);
}

INSTANTIATE_TEST_SUITE_P(Table, BadRequest, ::testing::ValuesIn(badCases()),
                         [](const auto& info) { return info.param.name; });

// A 100 MB request is refused by the transport with RESOURCE_EXHAUSTED (limit --max-message-bytes).
TEST(BadRequestLimits, HundredMegabyteMessageIsResourceExhausted) {
  auto& server = sharedServer();
  auto stub = server.stub();
  v1::IntersectRequest req = baseRequest();
  auto* pts = req.mutable_a()->mutable_points();
  pts->Resize(100 * 1000 * 1000 / 8, 1.0);  // 12.5 M doubles = 100 MB
  v1::IntersectResponse resp;
  const grpc::Status st = callIntersect(*stub, req, &resp, std::chrono::seconds(60));
  EXPECT_EQ(st.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << st.error_message();
  expectStillServing(server);
}

// --max-degree lowers the degree limit below kMaxDegree: degree 9 is over a limit of 8.
TEST(BadRequestLimits, DegreeAboveMaxDegreeFlagIsResourceExhausted) {
  ServerProcess server({"--max-degree", "8", "--threads", "1"});
  auto stub = server.stub();
  const auto c = zonotrace::readCaseFile(casePath("high-degree-9x9-vs-7x7"));
  v1::IntersectResponse resp;
  const grpc::Status st = callIntersect(*stub, requestFromCase(c), &resp, std::chrono::seconds(30));
  EXPECT_EQ(st.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << st.error_message();
  EXPECT_EQ(st.error_message().rfind("a.degree_u: degree 9 exceeds", 0), 0u) << st.error_message();
  v1::GetInfoResponse info;
  grpc::ClientContext ctx;
  ASSERT_TRUE(stub->GetInfo(&ctx, {}, &info).ok());
  EXPECT_EQ(info.max_degree(), 8u);
  expectStillServing(server);
}

// Deadline 1 ms on the hard case: DEADLINE_EXCEEDED, and the server stops working on it at once.
TEST(BadRequestDeadline, OneMillisecondOnHardCase) {
  auto& server = sharedServer();
  auto stub = server.stub();
  const auto c = zonotrace::readCaseFile(casePath("egg-crate-ill-conditioned"));
  v1::IntersectResponse resp;
  const grpc::Status st = callIntersect(*stub, requestFromCase(c, "late"), &resp, std::chrono::milliseconds(1));
  EXPECT_EQ(st.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << st.error_message();
  const auto idle = waitIdle(server, std::chrono::seconds(5));
  EXPECT_GE(idle.count(), 0) << "the server still works on the expired request";
  EXPECT_LT(idle.count(), 250) << "the server took too long to stop";
  expectStillServing(server);
}

// A deadline that passes while the engine runs: the server's log shows the request stopped soon after it.
TEST(BadRequestDeadline, DeadlineDuringSearchStopsTheEngine) {
  auto& server = sharedServer();
  auto stub = server.stub();
  const auto c = zonotrace::readCaseFile(casePath("egg-crate-ill-conditioned"));
  const auto t0 = std::chrono::steady_clock::now();
  {
    v1::IntersectResponse r;
    ASSERT_TRUE(callIntersect(*stub, requestFromCase(c), &r).ok());
  }
  const auto fullMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (fullMs < 60) GTEST_SKIP() << "the hard case takes only " << fullMs << " ms";
  const auto deadline = std::chrono::milliseconds(static_cast<int>(fullMs / 3));
  v1::IntersectResponse resp;
  const grpc::Status st = callIntersect(*stub, requestFromCase(c, "mid-search"), &resp, deadline);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << st.error_message();
  const auto idle = waitIdle(server, std::chrono::seconds(5));
  EXPECT_GE(idle.count(), 0);
  EXPECT_LT(idle.count(), 100) << "full run " << fullMs << " ms, deadline " << deadline.count() << " ms";
  const std::string log = server.log();
  EXPECT_NE(log.find("id=mid-search"), std::string::npos) << log;
  expectStillServing(server);
}

// request_id: 128 printable bytes pass; 129 bytes, a newline or a space are INVALID_ARGUMENT
// naming request_id; the log gets exactly one line per request, with the id escaped and bounded.
TEST(BadRequestId, LimitsAndOneLogLineEach) {
  auto& server = sharedServer();
  auto stub = server.stub();
  const auto call = [&](const std::string& id) {
    v1::IntersectRequest req = baseRequest();
    req.set_request_id(id);
    v1::IntersectResponse resp;
    return callIntersect(*stub, req, &resp, std::chrono::seconds(30));
  };
  const std::string atLimit(128, 'k');
  EXPECT_TRUE(call(atLimit).ok());
  for (const std::string& bad : {std::string(129, 'k'), std::string("forged\n2026-01-01T00:00:00Z Intersect id=x status=OK"),
                                 std::string("two words"), std::string(60000, 'z')}) {
    const grpc::Status st = call(bad);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << bad.substr(0, 40);
    EXPECT_EQ(st.error_message().rfind("request_id:", 0), 0u) << st.error_message();
  }
  const std::string log = server.log();
  EXPECT_EQ(log.find("\n2026-01-01T00:00:00Z"), std::string::npos) << "a newline in the id forged a log line";
  EXPECT_NE(log.find("id=forged\\x0a2026"), std::string::npos);
  EXPECT_NE(log.find("id=two\\x20words"), std::string::npos);
  EXPECT_NE(log.find("...(60000 bytes)"), std::string::npos);
  std::size_t longest = 0, start = 0;
  for (std::size_t e = log.find('\n'); e != std::string::npos; start = e + 1, e = log.find('\n', start))
    longest = std::max(longest, e - start);
  EXPECT_LT(longest, 4096u) << "a log line grew with the id";
  expectStillServing(server);
}

// The client cancels a stream with hard pairs in flight: CANCELLED, the queued and running pairs stop.
TEST(BadRequestDeadline, ClientCancelMidStream) {
  auto& server = sharedServer();
  auto stub = server.stub();
  const auto c = zonotrace::readCaseFile(casePath("egg-crate-ill-conditioned"));
  grpc::ClientContext ctx;
  auto stream = stub->IntersectStream(&ctx);
  for (int i = 0; i < 6; ++i) ASSERT_TRUE(stream->Write(requestFromCase(c, std::string("s").append(std::to_string(i)))));
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  ctx.TryCancel();
  v1::IntersectResponse r;
  while (stream->Read(&r)) {
  }
  const grpc::Status st = stream->Finish();
  EXPECT_EQ(st.error_code(), grpc::StatusCode::CANCELLED) << st.error_message();
  const auto idle = waitIdle(server, std::chrono::seconds(5));
  EXPECT_GE(idle.count(), 0) << "the server still works on the cancelled stream";
  EXPECT_LT(idle.count(), 250);
  expectStillServing(server);
}

}  // namespace
}  // namespace zt_test
