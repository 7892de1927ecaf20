#pragma once
// Test helpers: a real zonotrace-server child process on a free loopback port, a client stub,
// case files as requests, and the comparison of a wire result with an in-process one.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include "convert.hpp"
#include "zonotrace/patch/case_file.hpp"
#include "zonotrace/result/intersection_result.hpp"
#include "zonotrace/v1/intersector.grpc.pb.h"

extern char** environ;

namespace zt_test {

namespace v1 = zonotrace::v1;

/// zonotrace-server started with `args` plus --listen 127.0.0.1:0; the port is read from its stdout.
class ServerProcess {
 public:
  explicit ServerProcess(std::vector<std::string> args = {}) {
    static int counter = 0;
    logPath_ = (std::filesystem::temp_directory_path() /
                ("zt_server_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".log"))
                   .string();
    int out[2];
    if (::pipe(out) != 0) throw std::runtime_error("pipe failed");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, out[1], 1);
    posix_spawn_file_actions_addclose(&fa, out[0]);
    posix_spawn_file_actions_addopen(&fa, 2, logPath_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<std::string> argv = {ZT_SERVER_PATH, "--listen", "127.0.0.1:0"};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    const int rc = ::posix_spawn(&pid_, ZT_SERVER_PATH, &fa, nullptr, cargv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    ::close(out[1]);
    if (rc != 0) throw std::runtime_error("cannot start " + std::string(ZT_SERVER_PATH));
    // Read "zonotrace-server: listening on 127.0.0.1:PORT\n" (and, with --health-listen, the
    // "health on" line after it; 10 s at most).
    const bool healthLine = std::find(args.begin(), args.end(), "--health-listen") != args.end();
    const auto complete = [&](const std::string& text) {
      return text.find('\n') != std::string::npos &&
             (!healthLine || (text.find("health on ") != std::string::npos && text.back() == '\n'));
    };
    std::string line;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!complete(line) && std::chrono::steady_clock::now() < until) {
      pollfd p{out[0], POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      char buf[256];
      const ssize_t n = ::read(out[0], buf, sizeof buf);
      if (n <= 0) break;
      line.append(buf, static_cast<std::size_t>(n));
    }
    ::close(out[0]);
    const auto at = line.find("listening on ");
    if (at == std::string::npos)
      throw std::runtime_error("zonotrace-server did not report its port; output: '" + line + "' log: " + log());
    address_ = line.substr(at + 13, line.find('\n', at) - at - 13);
    stdout_ = line;
    channel_ = makeChannel(address_);
  }
  ~ServerProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    std::error_code ec;
    std::filesystem::remove(logPath_, ec);
  }
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  static std::shared_ptr<grpc::Channel> makeChannel(const std::string& address) {
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(-1);
    args.SetMaxSendMessageSize(-1);
    return grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args);
  }

  const std::string& address() const { return address_; }
  /// What the server printed on stdout at start ("listening on …", "health on …").
  const std::string& stdoutText() const { return stdout_; }
  pid_t pid() const { return pid_; }
  std::shared_ptr<grpc::Channel> channel() const { return channel_; }
  std::unique_ptr<v1::Intersector::Stub> stub() const { return v1::Intersector::NewStub(channel_); }
  std::string log() const {
    std::ifstream in(logPath_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  /// True while the process runs.
  bool alive() const { return pid_ > 0 && ::waitpid(pid_, nullptr, WNOHANG) == 0; }
  /// Sends `sig` and waits (up to `timeout`) for the exit; returns the wait status, or -1 on timeout.
  int signalAndWait(int sig, std::chrono::milliseconds timeout) {
    ::kill(pid_, sig);
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return status;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
  std::string address_, stdout_;
  std::string logPath_;
  std::shared_ptr<grpc::Channel> channel_;
};

/// One server per test process (each test runs in its own process under ctest).
inline ServerProcess& sharedServer() {
  static ServerProcess server({"--threads", "2"});
  return server;
}

inline std::vector<std::string> caseNames() {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(ZT_CASES_DIR))
    if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

inline std::string casePath(const std::string& name) { return std::string(ZT_CASES_DIR) + "/" + name + ".json"; }

inline v1::IntersectRequest requestFromCase(const zonotrace::IntersectionCase& c, const std::string& id = {}) {
  v1::IntersectRequest r;
  zonotrace::server::patchToProto(c.a, r.mutable_a());
  zonotrace::server::patchToProto(c.b, r.mutable_b());
  r.mutable_options()->set_tolerance(c.tolerance);
  r.set_request_id(id);
  return r;
}

/// The status of a plain Intersect call (with an optional deadline).
inline grpc::Status callIntersect(v1::Intersector::Stub& stub, const v1::IntersectRequest& req,
                                  v1::IntersectResponse* resp,
                                  std::chrono::milliseconds deadline = std::chrono::milliseconds(600'000)) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + deadline);
  return stub.Intersect(&ctx, req, resp);
}

/// Largest |x - y| over two flat arrays of the same size (infinity on a size mismatch).
inline double maxDiff(const google::protobuf::RepeatedField<double>& flat, const double* data, std::size_t n) {
  if (static_cast<std::size_t>(flat.size()) != n) return INFINITY;
  double m = 0;
  for (std::size_t i = 0; i < n; ++i) m = std::max(m, std::abs(flat[static_cast<int>(i)] - data[i]));
  return m;
}

/// The wire result equals the in-process one: status, counts, flags, ends and every vertex (3D, uv, st),
/// bit for bit (doubles cross protobuf unchanged and the engine is deterministic).
inline void expectSameResult(const v1::Result& wire, const zonotrace::IntersectionResult& local,
                             const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(wire.status(), zonotrace::toString(local.status));
  ASSERT_EQ(wire.curves_size(), static_cast<int>(local.curves.size()));
  for (int k = 0; k < wire.curves_size(); ++k) {
    SCOPED_TRACE("curve " + std::to_string(k));
    const auto& w = wire.curves(k);
    const auto& l = local.curves[static_cast<std::size_t>(k)];
    EXPECT_EQ(w.closed(), l.closed);
    EXPECT_EQ(w.tangential(), l.tangential);
    EXPECT_EQ(std::vector<std::string>(w.ends().begin(), w.ends().end()), l.ends);
    EXPECT_EQ(maxDiff(w.points(), l.points.empty() ? nullptr : l.points[0].data(), 3 * l.points.size()), 0.0);
    EXPECT_EQ(maxDiff(w.uv_a(), l.uvA.empty() ? nullptr : l.uvA[0].data(), 2 * l.uvA.size()), 0.0);
    EXPECT_EQ(maxDiff(w.st_b(), l.stB.empty() ? nullptr : l.stB[0].data(), 2 * l.stB.size()), 0.0);
  }
  ASSERT_EQ(wire.isolated_points_size(), static_cast<int>(local.isolatedPoints.size()));
  for (int k = 0; k < wire.isolated_points_size(); ++k) {
    const auto& l = local.isolatedPoints[static_cast<std::size_t>(k)];
    EXPECT_EQ(maxDiff(wire.isolated_points(k).point(), l.point.data(), 3), 0.0);
    EXPECT_EQ(maxDiff(wire.isolated_points(k).uv_a(), l.uvA.data(), 2), 0.0);
    EXPECT_EQ(maxDiff(wire.isolated_points(k).st_b(), l.stB.data(), 2), 0.0);
  }
  EXPECT_EQ(wire.overlaps_size(), static_cast<int>(local.overlaps.size()));
  EXPECT_EQ(wire.unresolved_size(), static_cast<int>(local.unresolved.size()));
}

/// Runs a shell command; returns {exit code, stdout+stderr}.
inline std::pair<int, std::string> runCommand(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return {-1, "popen failed"};
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

/// The server keeps serving: GetInfo answers and a small valid Intersect returns OK.
inline void expectStillServing(ServerProcess& server) {
  auto stub = server.stub();
  v1::GetInfoResponse info;
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  ASSERT_TRUE(stub->GetInfo(&ctx, v1::GetInfoRequest{}, &info).ok()) << server.log();
  const auto c = zonotrace::readCaseFile(casePath("transversal-quadlin-vs-bicubic"));
  v1::IntersectResponse resp;
  const grpc::Status st = callIntersect(*stub, requestFromCase(c, "still-serving"), &resp, std::chrono::seconds(60));
  ASSERT_TRUE(st.ok()) << st.error_message() << "\n" << server.log();
  EXPECT_EQ(resp.request_id(), "still-serving");
  EXPECT_TRUE(server.alive());
}

/// Polls GetInfo until no request is running or queued; returns the time it took (or -1 ms on timeout).
inline std::chrono::milliseconds waitIdle(ServerProcess& server, std::chrono::milliseconds timeout) {
  auto stub = server.stub();
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < timeout) {
    v1::GetInfoResponse info;
    grpc::ClientContext ctx;
    if (stub->GetInfo(&ctx, v1::GetInfoRequest{}, &info).ok() && info.active_requests() == 0)
      return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return std::chrono::milliseconds(-1);
}

/// Polls GetInfo until exactly `n` requests are running or queued (10 s at most); false on timeout.
inline bool waitActive(ServerProcess& server, std::uint32_t n) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < until) {
    v1::GetInfoResponse info;
    grpc::ClientContext ctx;
    if (server.stub()->GetInfo(&ctx, v1::GetInfoRequest{}, &info).ok() && info.active_requests() == n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

/// A tool from $HOME/go/bin, the PATH, or the env variable `envVar`; empty when missing.
inline std::string findTool(const std::string& name, const char* envVar) {
  if (const char* e = std::getenv(envVar); e && *e) return e;
  if (const char* home = std::getenv("HOME")) {
    const std::string p = std::string(home) + "/go/bin/" + name;
    if (::access(p.c_str(), X_OK) == 0) return p;
  }
  auto [rc, out] = runCommand("command -v " + name);
  if (rc == 0 && !out.empty()) return out.substr(0, out.find('\n'));
  return {};
}

/// The Python of the client venv (clients/python/.venv or $ZT_PYTHON); empty, with a test failure
/// saying how to create it, when missing.
inline std::string pythonClientOrFail() {
  std::string python;
  if (const char* e = std::getenv("ZT_PYTHON"); e && *e) python = e;
  else python = std::string(ZT_SOURCE_DIR) + "/clients/python/.venv/bin/python";
  if (::access(python.c_str(), X_OK) != 0) {
    ADD_FAILURE() << "no Python venv at " << python << ". Create it with:\n  python3 -m venv clients/python/.venv && "
                     "clients/python/.venv/bin/pip install -r clients/python/requirements.txt";
    return {};
  }
  return python;
}

}  // namespace zt_test
