// zonotrace-server — the zonotrace.v1.Intersector gRPC service (see server/README.md).
#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpc/support/log.h>
#include <grpcpp/health_check_service_interface.h>

#include "grpc/health/v1/health.grpc.pb.h"
#include "service.hpp"

namespace {

/// "127.0.0.1:0" with port 43211 -> "127.0.0.1:43211".
std::string withPort(const std::string& listen, int port) {
  const auto colon = listen.rfind(':');
  const std::string host = colon == std::string::npos ? listen : listen.substr(0, colon);
  return host + ":" + std::to_string(port);
}

/// --health-check ADDR: asks ADDR's health service about zonotrace.v1.Intersector (for HEALTHCHECK).
int healthCheck(const std::string& address) {
  auto stub = grpc::health::v1::Health::NewStub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  grpc::health::v1::HealthCheckRequest req;
  req.set_service("zonotrace.v1.Intersector");
  grpc::health::v1::HealthCheckResponse resp;
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(3));
  const grpc::Status st = stub->Check(&ctx, req, &resp);
  if (!st.ok()) {
    std::fprintf(stderr, "zonotrace-server: health check of %s failed: %s\n", address.c_str(),
                 st.error_message().c_str());
    return 1;
  }
  const std::string name = grpc::health::v1::HealthCheckResponse::ServingStatus_Name(resp.status());
  std::printf("%s\n", name.c_str());
  return resp.status() == grpc::health::v1::HealthCheckResponse::SERVING ? 0 : 1;
}

/// gRPC core's own messages (e.g. a failed TLS handshake) go through our log, so that with
/// --log-format json every stderr line is still one JSON object.
std::atomic<zonotrace::server::Log*> grpcLogTarget{nullptr};
void grpcLog(gpr_log_func_args* args) {
  zonotrace::server::Log* log = grpcLogTarget.load();
  if (!log) {  // after the service (and its log) are gone
    std::fprintf(stderr, "zonotrace-server: grpc: %s\n", args->message ? args->message : "");
    return;
  }
  const char* level = args->severity == GPR_LOG_SEVERITY_ERROR ? "error"
                      : args->severity == GPR_LOG_SEVERITY_INFO ? "info" : "debug";
  log->event(level, "grpc", std::string("grpc: ") + (args->message ? args->message : ""),
                       {{"file", args->file ? args->file : ""}, {"line", args->line}});
}

}  // namespace

int main(int argc, char** argv) {
  // Block SIGINT/SIGTERM in every thread (gRPC's included, which start later); one thread sigwait()s.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  zonotrace::server::ServerConfig config;
  config.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string listen = "127.0.0.1:50051";
  double shutdownGrace = 10.0;
  std::uint64_t maxMessageBytes = 64ull << 20;

  CLI::App app{"zonotrace-server: the zonotrace.v1.Intersector gRPC service (certified surface/surface\n"
               "intersection of Bezier patches), with the standard health service and server reflection."};
  app.set_version_flag("--version", std::string("zonotrace-server ") + ZT_VERSION);
  app.add_option("--listen", listen, "address:port to listen on (port 0 picks a free port, printed on stdout)")
      ->capture_default_str();
  app.add_option("--threads", config.threads, "intersections run in parallel (worker threads)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  app.add_option("--max-queue", config.maxQueue, "requests waiting for a worker before RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 20));
  app.add_option("--max-stream-pairs", config.maxStreamPairs,
                 "pairs one IntersectStream call may carry (the next is refused with RESOURCE_EXHAUSTED)")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 40));
  app.add_option("--max-message-bytes", maxMessageBytes,
                 "largest request message accepted; larger ones get RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t{1024}, std::uint64_t{2147483647}));
  app.add_option("--max-response-bytes", config.limits.maxResponseBytes,
                 "largest response; above it the answer is a clean 'incomplete' result without curves or files")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t{256}, std::uint64_t{2147483647}));
  app.add_option("--max-degree", config.limits.maxDegree,
                 "largest patch degree accepted in either direction (RESOURCE_EXHAUSTED above)")
      ->capture_default_str()
      ->check(CLI::Range(1, zonotrace::kMaxDegree));
  app.add_option("--default-budget", config.limits.defaultWorkBudget,
                 "work budget (box pairs tested) when a request gives 0")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--max-budget", config.limits.maxWorkBudget,
                 "largest work budget a request may ask for (RESOURCE_EXHAUSTED above)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--shutdown-grace", shutdownGrace,
                 "seconds in-flight requests may take to finish after SIGTERM/SIGINT before they are cancelled")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  zonotrace::server::TlsFiles tls;
  app.add_option("--tls-cert", tls.certFile, "PEM certificate chain: serve TLS only (needs --tls-key)")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-key", tls.keyFile, "PEM private key of --tls-cert")->check(CLI::ExistingFile);
  app.add_option("--tls-client-ca", tls.clientCaFile,
                 "PEM CA certificates: require a client certificate signed by one of them (mutual TLS)")
      ->check(CLI::ExistingFile);
  std::string tokenFile;
  app.add_option("--auth-token-file", tokenFile,
                 "file holding a bearer token: every Intersector call must send 'authorization: Bearer <token>'")
      ->check(CLI::ExistingFile);
  std::string healthListen;
  app.add_option("--health-listen", healthListen,
                 "extra plaintext address:port serving only grpc.health.v1 (for probes that cannot speak TLS)");
  std::string logFormat = "text";
  app.add_option("--log-format", logFormat, "stderr log: one text line or one JSON object per event")
      ->capture_default_str()
      ->check(CLI::IsMember({"text", "json"}));
  std::string healthAddress;
  app.add_option("--health-check", healthAddress,
                 "client mode: check the health of the server at this address and exit 0 if SERVING (for HEALTHCHECK)");
  CLI11_PARSE(app, argc, argv);
  if (!healthAddress.empty()) return healthCheck(healthAddress);
  config.limits.maxMessageBytes = maxMessageBytes;
  config.logFormat = logFormat == "json" ? zonotrace::server::LogFormat::Json : zonotrace::server::LogFormat::Text;
  if (config.limits.defaultWorkBudget > config.limits.maxWorkBudget) {
    std::cerr << "zonotrace-server: --default-budget must not exceed --max-budget\n";
    return 2;
  }
  std::shared_ptr<grpc::ServerCredentials> credentials;
  try {
    credentials = zonotrace::server::serverCredentials(tls);
    if (!tokenFile.empty()) config.token = zonotrace::server::BearerToken::fromFile(tokenFile);
  } catch (const zonotrace::server::SecurityError& e) {
    std::cerr << "zonotrace-server: " << e.what() << "\n";
    return 2;
  }

  zonotrace::server::IntersectorService service(config);
  zonotrace::server::Log& log = service.log();
  grpcLogTarget = &log;
  gpr_set_log_function(grpcLog);
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(listen, credentials, &port);
  builder.RegisterService(&service);
  builder.SetMaxReceiveMessageSize(static_cast<int>(maxMessageBytes));
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || port == 0) {
    log.event("error", "listen_failed", "cannot listen on " + listen, {{"address", listen}});
    return 1;
  }
  // The probe port: its own server, so it carries the default health service and nothing else.
  std::unique_ptr<grpc::Server> healthServer;
  int healthPort = 0;
  if (!healthListen.empty()) {
    grpc::ServerBuilder hb;
    hb.AddListeningPort(healthListen, grpc::InsecureServerCredentials(), &healthPort);
    healthServer = hb.BuildAndStart();
    if (!healthServer || healthPort == 0) {
      log.event("error", "listen_failed", "cannot listen on " + healthListen + " (--health-listen)",
                {{"address", healthListen}});
      server->Shutdown();
      return 1;
    }
  }
  auto setServing = [&](bool serving) {
    for (grpc::Server* s : {server.get(), healthServer.get()}) {
      if (!s) continue;
      s->GetHealthCheckService()->SetServingStatus("zonotrace.v1.Intersector", serving);
      s->GetHealthCheckService()->SetServingStatus(serving);
    }
  };
  setServing(true);

  const std::string bound = withPort(listen, port);
  std::printf("zonotrace-server: listening on %s\n", bound.c_str());
  if (healthServer) std::printf("zonotrace-server: health on %s\n", withPort(healthListen, healthPort).c_str());
  std::fflush(stdout);
  const char* security = !tls.enabled() ? "plaintext" : tls.clientCaFile.empty() ? "tls" : "mutual-tls";
  char summary[512];
  std::snprintf(summary, sizeof summary,
                "%s: listening on %s (%s%s), threads=%d, max-queue=%zu, max-message-bytes=%llu, max-degree=%d, "
                "default-budget=%llu, max-budget=%llu",
                ZT_VERSION, bound.c_str(), security, config.token.required() ? ", bearer token" : "", config.threads,
                config.maxQueue, static_cast<unsigned long long>(maxMessageBytes), config.limits.maxDegree,
                static_cast<unsigned long long>(config.limits.defaultWorkBudget),
                static_cast<unsigned long long>(config.limits.maxWorkBudget));
  log.event("info", "listening", summary,
            {{"version", ZT_VERSION}, {"address", bound}, {"security", security},
             {"bearer_token", config.token.required()},
             {"health_address", healthServer ? withPort(healthListen, healthPort) : std::string()},
             {"threads", config.threads}, {"max_queue", config.maxQueue}, {"max_message_bytes", maxMessageBytes},
             {"max_degree", config.limits.maxDegree}, {"default_budget", config.limits.defaultWorkBudget},
             {"max_budget", config.limits.maxWorkBudget}});
  if (config.token.required() && !tls.enabled())
    log.event("warning", "token_in_clear",
              "a bearer token over plaintext crosses the network readable by anyone on the path; use --tls-cert/--tls-key");

  std::atomic<bool> stopped{false};
  std::thread signalThread([&] {
    int sig = 0;
    sigwait(&signals, &sig);
    char msg[160];
    std::snprintf(msg, sizeof msg, "%s: shutting down (in-flight requests get %.1f s; a second signal cancels them now)",
                  sig == SIGTERM ? "SIGTERM" : "SIGINT", shutdownGrace);
    log.event("info", "shutdown", msg, {{"signal", sig == SIGTERM ? "SIGTERM" : "SIGINT"}, {"grace_s", shutdownGrace}});
    setServing(false);
    // Refuses new calls at once; in-flight ones may finish until the deadline, then they are cancelled
    // (their tokens fire through OnCancel, so the engine stops within milliseconds).
    std::thread shutdownThread([&] {
      server->Shutdown(std::chrono::system_clock::now() +
                       std::chrono::milliseconds(static_cast<long long>(shutdownGrace * 1000)));
      if (healthServer) healthServer->Shutdown(std::chrono::system_clock::now());
      stopped = true;
    });
    // A second SIGTERM/SIGINT during the grace period ends it: every request is cancelled now.
    const timespec poll{0, 50'000'000};
    bool cancelled = false;
    while (!stopped) {
      if (sigtimedwait(&signals, nullptr, &poll) > 0 && !cancelled) {
        log.event("warning", "cancel_in_flight", "second signal: cancelling in-flight requests now");
        service.cancelInFlight();
        cancelled = true;
      }
    }
    shutdownThread.join();
  });
  server->Wait();
  signalThread.join();
  service.shutdown();  // runs what is still queued (cancelled calls return at once), joins the workers
  server.reset();
  healthServer.reset();
  log.event("info", "stopped", "stopped");
  grpcLogTarget = nullptr;
  return 0;
}
