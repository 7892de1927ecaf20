// Every request limit of the server at the limit and one past it, on servers with small limits:
// degree (--max-degree), work budget (--max-budget), message size (--max-message-bytes), pairs per
// stream (--max-stream-pairs) and the queue (--max-queue). At the limit the request is served; one
// past, it gets RESOURCE_EXHAUSTED naming the limit, and the server keeps serving.
// (request_id 128/129 bytes, the tolerance floor and the response cap are in bad_requests_test.cpp
// and lifecycle_test.cpp.)
#include <cmath>
#include <future>

#include "server/server_process.hpp"

namespace zt_test {
namespace {

constexpr int kMaxDegree = 5;
constexpr std::uint64_t kMaxBudget = 50'000;
constexpr std::uint64_t kMaxMessage = 65'536;
constexpr int kMaxStream = 3;

/// A plane z = 0 written at degree (p, q) (a degree-elevated bilinear net: the control points on
/// the uniform grid) against the plane x = 0.37 at degree (1, 1): one straight line.
v1::IntersectRequest planesAtDegree(int p, int q, const std::string& id) {
  v1::IntersectRequest r;
  r.set_request_id(id);
  v1::Patch* a = r.mutable_a();
  a->set_degree_u(static_cast<std::uint32_t>(p));
  a->set_degree_v(static_cast<std::uint32_t>(q));
  for (int i = 0; i <= p; ++i)
    for (int j = 0; j <= q; ++j) {
      a->add_points(static_cast<double>(i) / p);
      a->add_points(static_cast<double>(j) / q);
      a->add_points(0);
    }
  v1::Patch* b = r.mutable_b();
  b->set_degree_u(1);
  b->set_degree_v(1);
  for (const double y : {-0.1, 1.1})
    for (const double z : {-0.5, 0.5}) {
      b->add_points(0.37);
      b->add_points(y);
      b->add_points(z);
    }
  r.mutable_options()->set_tolerance(1e-6);
  return r;
}

ServerProcess& limitedServer() {
  static ServerProcess server({"--threads", "1", "--max-degree", std::to_string(kMaxDegree),
                               "--max-budget", std::to_string(kMaxBudget), "--default-budget", "20000",
                               "--max-message-bytes", std::to_string(kMaxMessage), "--max-stream-pairs",
                               std::to_string(kMaxStream)});
  return server;
}

void expectServed(const v1::IntersectRequest& req, const std::string& what) {
  auto stub = limitedServer().stub();
  v1::IntersectResponse resp;
  const grpc::Status st = callIntersect(*stub, req, &resp, std::chrono::seconds(60));
  ASSERT_TRUE(st.ok()) << what << ": " << st.error_message();
  EXPECT_EQ(resp.result().status(), "complete") << what;
  EXPECT_EQ(resp.result().curves_size(), 1) << what;
}

void expectRefused(const v1::IntersectRequest& req, const std::string& field, const std::string& what) {
  auto stub = limitedServer().stub();
  v1::IntersectResponse resp;
  const grpc::Status st = callIntersect(*stub, req, &resp, std::chrono::seconds(60));
  EXPECT_EQ(st.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << what << ": " << st.error_message();
  if (!field.empty()) {
    EXPECT_EQ(st.error_message().rfind(field + ":", 0), 0u) << what << ": " << st.error_message();
  }
}

TEST(Limits, DegreeAtAndOnePastEveryDirection) {
  expectServed(planesAtDegree(kMaxDegree, kMaxDegree, "deg-at"), "degree at the limit");
  expectRefused(planesAtDegree(kMaxDegree + 1, 1, "deg-past-u"), "a.degree_u", "degree_u one past");
  expectRefused(planesAtDegree(1, kMaxDegree + 1, "deg-past-v"), "a.degree_v", "degree_v one past");
  v1::IntersectRequest swapped = planesAtDegree(kMaxDegree + 1, 2, "deg-past-b");
  std::swap(*swapped.mutable_a(), *swapped.mutable_b());
  expectRefused(swapped, "b.degree_u", "B's degree one past");
  expectStillServing(limitedServer());
}

TEST(Limits, WorkBudgetAtAndOnePast) {
  v1::IntersectRequest req = planesAtDegree(2, 2, "budget-at");
  req.mutable_options()->set_work_budget(kMaxBudget);
  expectServed(req, "budget at the limit");
  req.mutable_options()->set_work_budget(kMaxBudget + 1);
  expectRefused(req, "options.work_budget", "budget one past");
}

// The transport's limit, byte exact: a request grown to exactly --max-message-bytes with repeated
// (de-duplicated) format entries is served, one byte more is refused.
TEST(Limits, MessageSizeAtAndOneBytePast) {
  v1::IntersectRequest req = planesAtDegree(1, 1, "bytes");
  while (req.ByteSizeLong() < kMaxMessage) req.mutable_options()->add_formats(v1::OUTPUT_FORMAT_JSON);
  ASSERT_EQ(req.ByteSizeLong(), kMaxMessage);
  {
    auto stub = limitedServer().stub();
    v1::IntersectResponse resp;
    const grpc::Status st = callIntersect(*stub, req, &resp, std::chrono::seconds(60));
    ASSERT_TRUE(st.ok()) << st.error_message();
    EXPECT_EQ(resp.files_size(), 1) << "the repeated format is written once";
  }
  req.mutable_options()->add_formats(v1::OUTPUT_FORMAT_JSON);
  ASSERT_EQ(req.ByteSizeLong(), kMaxMessage + 1);
  expectRefused(req, "", "one byte past the message limit");
  expectStillServing(limitedServer());
}

// --max-stream-pairs: N pairs answered, the (N+1)-th gets an error naming request_stream, nothing
// after it is read, and the stream ends RESOURCE_EXHAUSTED.
TEST(Limits, StreamPairsAtAndOnePast) {
  auto stub = limitedServer().stub();
  for (const int n : {kMaxStream, kMaxStream + 2}) {
    SCOPED_TRACE("pairs sent: " + std::to_string(n));
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    auto stream = stub->IntersectStream(&ctx);
    for (int i = 0; i < n; ++i) stream->Write(planesAtDegree(2, 2, "pair-" + std::to_string(i)));
    stream->WritesDone();
    int ok = 0, refused = 0;
    v1::IntersectResponse r;
    while (stream->Read(&r)) {
      if (r.has_error()) {
        ++refused;
        EXPECT_EQ(r.error().code(), static_cast<int>(grpc::StatusCode::RESOURCE_EXHAUSTED));
        EXPECT_EQ(r.error().field(), "request_stream");
        EXPECT_EQ(r.request_id(), "pair-" + std::to_string(kMaxStream));
      } else {
        ++ok;
        EXPECT_EQ(r.result().status(), "complete");
      }
    }
    const grpc::Status st = stream->Finish();
    EXPECT_EQ(ok, kMaxStream);
    if (n == kMaxStream) {
      EXPECT_TRUE(st.ok()) << st.error_message();
      EXPECT_EQ(refused, 0);
    } else {
      EXPECT_EQ(st.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << st.error_message();
      EXPECT_NE(st.error_message().find("--max-stream-pairs"), std::string::npos) << st.error_message();
      EXPECT_EQ(refused, 1) << "only the first pair past the limit is answered";
    }
  }
  v1::GetInfoResponse info;
  grpc::ClientContext ctx;
  ASSERT_TRUE(stub->GetInfo(&ctx, {}, &info).ok());
  EXPECT_EQ(info.max_stream_pairs(), static_cast<std::uint64_t>(kMaxStream));
  expectStillServing(limitedServer());
}

// --max-queue 1 with one worker: one running and one waiting are taken, a third is refused busy.
TEST(Limits, QueueAtAndOnePast) {
  ServerProcess server({"--threads", "1", "--max-queue", "1"});
  const auto hard = zonotrace::readCaseFile(casePath("egg-crate-ill-conditioned"));
  v1::IntersectRequest slow = requestFromCase(hard, "slow");
  // A request that runs until its deadline keeps the single worker busy.
  auto running = std::async(std::launch::async, [&] {
    auto stub = server.stub();
    v1::IntersectResponse resp;
    return callIntersect(*stub, slow, &resp, std::chrono::milliseconds(3000)).error_code();
  });
  waitActive(server, 1);
  auto queued = std::async(std::launch::async, [&] {
    auto stub = server.stub();
    v1::IntersectResponse resp;
    return callIntersect(*stub, planesAtDegree(1, 1, "queued"), &resp, std::chrono::seconds(30)).error_code();
  });
  waitActive(server, 2);
  v1::IntersectResponse resp;
  const grpc::Status third = callIntersect(*server.stub(), planesAtDegree(1, 1, "third"), &resp);
  EXPECT_EQ(third.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << third.error_message();
  EXPECT_NE(third.error_message().find("--max-queue"), std::string::npos) << third.error_message();
  const grpc::StatusCode slowCode = running.get();
  EXPECT_TRUE(slowCode == grpc::StatusCode::OK || slowCode == grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_EQ(queued.get(), grpc::StatusCode::OK) << "the one waiting request is served";
  expectStillServing(server);
}

// Found by the soak (server/bench/soak.sh, FLOOD=1): calls whose clients gave up (1 ms deadlines)
// held queue slots until a worker popped them, so live requests were refused as busy; and invalid
// requests waited for a worker before they were checked. Now: with the one worker busy and the
// queue full of abandoned calls, a live request is still queued and served, and an invalid one is
// answered INVALID_ARGUMENT at once, whatever the queue.
TEST(Limits, AbandonedCallsDoNotHoldQueueSlotsAndBadRequestsDoNotQueue) {
  ServerProcess server({"--threads", "1", "--max-queue", "2"});
  const auto hard = zonotrace::readCaseFile(casePath("egg-crate-ill-conditioned"));
  auto running = std::async(std::launch::async, [&] {
    v1::IntersectResponse resp;
    return callIntersect(*server.stub(), requestFromCase(hard, "slow"), &resp, std::chrono::milliseconds(4000))
        .error_code();
  });
  waitActive(server, 1);
  // Abandoned calls: 20 ms deadlines, sent while the worker is busy (they fill the queue, then expire).
  std::vector<std::future<grpc::StatusCode>> dead;
  for (int i = 0; i < 6; ++i)
    dead.push_back(std::async(std::launch::async, [&, i] {
      v1::IntersectResponse resp;
      return callIntersect(*server.stub(), planesAtDegree(1, 1, "dead-" + std::to_string(i)), &resp,
                           std::chrono::milliseconds(20))
          .error_code();
    }));
  for (auto& d : dead) {
    const grpc::StatusCode c = d.get();
    EXPECT_TRUE(c == grpc::StatusCode::DEADLINE_EXCEEDED || c == grpc::StatusCode::RESOURCE_EXHAUSTED) << c;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  v1::IntersectRequest bad = planesAtDegree(1, 1, "bad");
  bad.mutable_a()->set_points(0, std::nan(""));
  v1::IntersectResponse resp;
  const auto t0 = std::chrono::steady_clock::now();
  const grpc::Status badStatus = callIntersect(*server.stub(), bad, &resp, std::chrono::seconds(30));
  const double badMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(badStatus.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << badStatus.error_message();
  EXPECT_LT(badMs, 1000) << "an invalid request is answered before it queues";
  const grpc::Status live = callIntersect(*server.stub(), planesAtDegree(1, 1, "live"), &resp, std::chrono::seconds(30));
  EXPECT_TRUE(live.ok()) << "a live request behind abandoned ones must be queued, not refused: " << live.error_message();
  EXPECT_EQ(resp.result().status(), "complete");
  running.get();
  expectStillServing(server);
}

// A result larger than --max-response-bytes gets no output files (the server stops writing them
// once the response is over the cap, instead of building them only to drop them): the answer is
// the clean incomplete one, under the cap.
TEST(Limits, FilesAreNotWrittenForAResultOverTheResponseCap) {
  ServerProcess server({"--max-response-bytes", "2000", "--log-format", "json"});
  const auto c = zonotrace::readCaseFile(casePath("sphere-band-vs-tilted-plane"));
  v1::IntersectRequest req = requestFromCase(c, "over-cap");
  req.mutable_options()->add_formats(v1::OUTPUT_FORMAT_VTP);
  req.mutable_options()->set_with_surfaces(true);
  v1::IntersectResponse resp;
  ASSERT_TRUE(callIntersect(*server.stub(), req, &resp).ok());
  EXPECT_EQ(resp.result().status(), "incomplete");
  EXPECT_NE(resp.result().status_reason().find("--max-response-bytes"), std::string::npos);
  EXPECT_EQ(resp.files_size(), 0);
  EXPECT_LE(resp.ByteSizeLong(), 2000u);
}

}  // namespace
}  // namespace zt_test
