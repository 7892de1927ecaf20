// Server lifecycle: GetInfo reports the flags; requests run in parallel up to --threads; SIGTERM lets
// in-flight requests finish, refuses new ones and exits 0.
#include <atomic>
#include <future>

#include "server/server_process.hpp"

namespace zt_test {
namespace {

TEST(Lifecycle, GetInfoReportsVersionLimitsAndFormats) {
  ServerProcess server({"--threads", "3", "--max-degree", "12", "--default-budget", "12345", "--max-budget",
                        "99999", "--max-message-bytes", "1048576"});
  auto stub = server.stub();
  v1::GetInfoResponse info;
  grpc::ClientContext ctx;
  ASSERT_TRUE(stub->GetInfo(&ctx, {}, &info).ok());
  EXPECT_EQ(info.version(), ZT_VERSION);
  EXPECT_EQ(info.threads(), 3u);
  EXPECT_EQ(info.max_degree(), 12u);
  EXPECT_EQ(info.default_work_budget(), 12345u);
  EXPECT_EQ(info.max_work_budget(), 99999u);
  EXPECT_EQ(info.max_message_bytes(), 1048576u);
  EXPECT_EQ(info.default_tolerance(), 1e-6);
  std::vector<int> formats(info.formats().begin(), info.formats().end());
  EXPECT_EQ(formats, (std::vector<int>{v1::OUTPUT_FORMAT_GLTF, v1::OUTPUT_FORMAT_GLB, v1::OUTPUT_FORMAT_VTP,
                                       v1::OUTPUT_FORMAT_JSON}));
  // The default budget is applied, and a budget above --max-budget is refused.
  v1::IntersectRequest req = requestFromCase(zonotrace::readCaseFile(casePath("transversal-quadlin-vs-bicubic")));
  req.mutable_options()->set_work_budget(100000);
  v1::IntersectResponse resp;
  EXPECT_EQ(callIntersect(*stub, req, &resp).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(server.signalAndWait(SIGTERM, std::chrono::seconds(10)), 0) << server.log();
}

TEST(Lifecycle, EveryFormatComesBack) {
  auto& server = sharedServer();
  auto stub = server.stub();
  v1::IntersectRequest req = requestFromCase(zonotrace::readCaseFile(casePath("sphere-band-vs-tilted-plane")));
  for (auto f : {v1::OUTPUT_FORMAT_GLTF, v1::OUTPUT_FORMAT_GLB, v1::OUTPUT_FORMAT_VTP, v1::OUTPUT_FORMAT_JSON,
                 v1::OUTPUT_FORMAT_GLTF})
    req.mutable_options()->add_formats(f);
  req.mutable_options()->set_with_surfaces(true);
  req.mutable_options()->set_with_parameter_planes(true);
  v1::IntersectResponse resp;
  const grpc::Status st = callIntersect(*stub, req, &resp);
  ASSERT_TRUE(st.ok()) << st.error_message();
  ASSERT_EQ(resp.files_size(), 4) << "one file per distinct format";
  EXPECT_EQ(resp.files(0).format(), v1::OUTPUT_FORMAT_GLTF);
  EXPECT_EQ(resp.files(0).data().front(), '{');
  EXPECT_EQ(resp.files(1).data().substr(0, 4), "glTF");
  EXPECT_NE(resp.files(2).data().find("<VTKFile"), std::string::npos);
  EXPECT_NE(resp.files(3).data().find("\"curves\""), std::string::npos);
}

/// queue_ms and ms of the log line of request `id` ({-1,-1} when missing).
std::pair<double, double> queueAndTotalMs(const std::string& log, const std::string& id) {
  const auto at = log.find(" id=" + id + " ");
  if (at == std::string::npos) return {-1, -1};
  const std::string line = log.substr(at, log.find('\n', at) - at);
  const auto num = [&](const std::string& key) {
    const auto k = line.find(" " + key + "=");
    return k == std::string::npos ? -1.0 : std::stod(line.substr(k + key.size() + 2));
  };
  return {num("queue_ms"), num("ms")};
}

/// Sends two hard requests at once to a server with `threads` workers; returns the two log lines' (queue, total).
std::array<std::pair<double, double>, 2> twoAtOnce(int threads) {
  ServerProcess server({"--threads", std::to_string(threads)});
  auto stub = server.stub();
  const auto c = zonotrace::readCaseFile(casePath("egg-crate-ill-conditioned"));
  const auto call = [&](const std::string& id) {
    v1::IntersectResponse r;
    EXPECT_TRUE(callIntersect(*stub, requestFromCase(c, id), &r).ok());
  };
  call("warm-up");
  auto f1 = std::async(std::launch::async, call, "p1"), f2 = std::async(std::launch::async, call, "p2");
  f1.get();
  f2.get();
  const std::string log = server.log();
  return {queueAndTotalMs(log, "p1"), queueAndTotalMs(log, "p2")};
}

// Concurrency is bounded by --threads, and requests beyond it wait (not fail). Judged from the server's own
// queue_ms (arrival until a worker takes the job), so the test does not depend on how busy the machine is.
TEST(Lifecycle, RequestsRunInParallelUpToThreads) {
  const auto two = twoAtOnce(2);
  for (const auto& [queue, total] : two) {
    ASSERT_GE(queue, 0);
    EXPECT_LT(queue, 0.25 * total) << "with 2 workers neither request should wait for the other";
  }
  const auto one = twoAtOnce(1);
  ASSERT_GE(one[0].first, 0);
  ASSERT_GE(one[1].first, 0);
  const double waited = std::max(one[0].first, one[1].first);
  const double other = one[0].first > one[1].first ? one[1].second : one[0].second;
  EXPECT_GT(waited, 0.5 * other) << "with 1 worker the second request waits for the first";
}

TEST(Lifecycle, SigtermFinishesInFlightRefusesNewAndExitsZero) {
  ServerProcess server({"--threads", "1"});
  auto stub = server.stub();
  // A request that takes about a second (two of them must finish inside the grace period).
  const auto c = zonotrace::readCaseFile(casePath("egg-crate-loops"));
  ASSERT_TRUE([&] { v1::IntersectResponse r; return callIntersect(*stub, requestFromCase(c), &r).ok(); }());
  // Two in flight (one running, one queued), then SIGTERM.
  auto call = [&](std::string id) {
    v1::IntersectResponse r;
    grpc::Status st = callIntersect(*stub, requestFromCase(c, id), &r);
    return std::make_pair(st, r);
  };
  auto f1 = std::async(std::launch::async, call, "inflight-1");
  auto f2 = std::async(std::launch::async, call, "inflight-2");
  // Long enough for both calls to reach the server on a loaded machine, short against the
  // request's ~1 s: one runs, one is queued when the signal comes.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(server.pid(), SIGTERM);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  // A new call on a fresh channel is refused.
  {
    auto fresh = v1::Intersector::NewStub(ServerProcess::makeChannel(server.address()));
    v1::GetInfoResponse info;
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(2));
    EXPECT_FALSE(fresh->GetInfo(&ctx, {}, &info).ok());
  }
  auto [s1, r1] = f1.get();
  auto [s2, r2] = f2.get();
  EXPECT_TRUE(s1.ok()) << s1.error_message() << "\n" << server.log();
  EXPECT_TRUE(s2.ok()) << s2.error_message() << "\n" << server.log();
  EXPECT_EQ(r1.result().status(), "complete");
  const int status = server.signalAndWait(0, std::chrono::seconds(15));
  ASSERT_NE(status, -1) << "server did not exit";
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
}

// The response cap: a server whose --max-response-bytes is the full answer's size returns it whole;
// one byte less, a clean incomplete result (status OK on the transport) naming the cap.
TEST(Lifecycle, ResponseCapAtAndOnePast) {
  const auto c = zonotrace::readCaseFile(casePath("steinmetz-cylinders"));
  std::size_t full = 0;
  {
    ServerProcess server;
    v1::IntersectResponse r;
    ASSERT_TRUE(callIntersect(*server.stub(), requestFromCase(c, "cap"), &r).ok());
    ASSERT_EQ(r.result().status(), "complete");
    full = r.ByteSizeLong();
  }
  {
    ServerProcess server({"--max-response-bytes", std::to_string(full)});
    v1::IntersectResponse r;
    ASSERT_TRUE(callIntersect(*server.stub(), requestFromCase(c, "cap"), &r).ok());
    EXPECT_EQ(r.result().status(), "complete");
    EXPECT_EQ(r.result().curves_size(), 4);
  }
  {
    ServerProcess server({"--max-response-bytes", std::to_string(full - 1)});
    v1::IntersectResponse r;
    const grpc::Status st = callIntersect(*server.stub(), requestFromCase(c, "cap"), &r);
    ASSERT_TRUE(st.ok()) << st.error_message();
    EXPECT_EQ(r.result().status(), "incomplete");
    EXPECT_EQ(r.result().curves_size(), 0);
    EXPECT_NE(r.result().status_reason().find("response too large"), std::string::npos) << r.result().status_reason();
    EXPECT_LE(r.ByteSizeLong(), full - 1);
  }
}

// A second SIGTERM ends the grace period: with --shutdown-grace 60 and a request that would run for
// seconds, the server cancels it and exits within a few seconds of the second signal.
TEST(Lifecycle, SecondSigtermCancelsInFlightAndExits) {
  ServerProcess server({"--threads", "1", "--shutdown-grace", "60"});
  auto stub = server.stub();
  const auto c = zonotrace::readCaseFile(casePath("egg-crate-ill-conditioned"));
  auto call = [&] {
    v1::IntersectResponse r;
    auto req = requestFromCase(c, "long");
    req.mutable_options()->set_work_budget(50'000'000);
    req.mutable_options()->set_tolerance(1e-9);  // far more work than the grace test can wait for
    return callIntersect(*stub, req, &r, std::chrono::seconds(120));
  };
  auto f = std::async(std::launch::async, call);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(server.pid(), SIGTERM);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto t0 = std::chrono::steady_clock::now();
  ::kill(server.pid(), SIGTERM);
  const int status = server.signalAndWait(0, std::chrono::seconds(20));
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_NE(status, -1) << "server did not exit after the second SIGTERM\n" << server.log();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  EXPECT_LT(waited, 10.0) << server.log();
  const grpc::Status st = f.get();
  EXPECT_FALSE(st.ok()) << "the long request should have been cancelled";
  EXPECT_NE(server.log().find("second signal"), std::string::npos) << server.log();
}

}  // namespace
}  // namespace zt_test
