#pragma once
// The zonotrace.v1.Intersector service on gRPC's callback API.
//
// Threading model
// - gRPC's callback API runs the RPC handlers (reactors) on its own small set of event-engine
//   threads; a handler never blocks there. Each pair to intersect becomes a job in WorkPool, a
//   fixed pool of --threads workers with a bounded queue (--max-queue). So at most --threads
//   intersections use CPU at once, further requests wait in FIFO order (rather than failing, as a
//   sync server with a thread quota would), and a full queue answers RESOURCE_EXHAUSTED.
// - One huge request cannot starve the others beyond one worker: its work budget is capped
//   (--max-work-budget) and the other workers keep serving.
// - Cancellation: every running job registers its CancellationToken with the Watchdog, one thread
//   that every millisecond checks ServerContext::IsCancelled() and the call deadline and calls
//   token.cancel(); the reactor's OnCancel() cancels too. The core polls the token, so a late or
//   cancelled request stops using CPU within milliseconds.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <list>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "convert.hpp"
#include "log.hpp"
#include "security.hpp"
#include "zonotrace/search/box_pair_search.hpp"
#include "zonotrace/v1/intersector.grpc.pb.h"

namespace zonotrace::server {

/// A fixed pool of worker threads with a bounded FIFO queue.
class WorkPool {
 public:
  WorkPool(int threads, std::size_t maxQueue);
  ~WorkPool();
  WorkPool(const WorkPool&) = delete;
  WorkPool& operator=(const WorkPool&) = delete;
  /// False (job not taken) when the queue is full or the pool is stopping. `abandoned` says
  /// whether the job's call has been given up by its client (cancelled, past its deadline): when
  /// the queue is full, such queued jobs are run at once on the caller's thread (they only
  /// answer CANCELLED / DEADLINE_EXCEEDED) so that they never hold the slot of a live request.
  bool submit(std::function<void()> job, std::function<bool()> abandoned = {});
  /// Jobs queued or running.
  std::size_t load() const { return load_.load(); }
  int threads() const { return static_cast<int>(workers_.size()); }
  /// Runs every queued job, then joins the workers.
  void shutdown();

 private:
  void loop();
  mutable std::mutex mu_;
  std::condition_variable cv_;
  struct Queued {
    std::function<void()> job;
    std::function<bool()> abandoned;
  };
  std::deque<Queued> queue_;
  std::vector<std::thread> workers_;
  std::size_t maxQueue_;
  bool stopping_ = false;
  std::atomic<std::size_t> load_{0};
};

/// Cancels the tokens of running jobs whose call was cancelled or is past its deadline.
class Watchdog {
 public:
  struct Entry {
    grpc::CallbackServerContext* context;
    CancellationToken* token;
    std::chrono::system_clock::time_point deadline;
  };
  using Handle = std::list<Entry>::iterator;
  Watchdog();
  ~Watchdog();
  Handle add(grpc::CallbackServerContext* context, CancellationToken* token);
  void remove(Handle handle);
  /// Cancels every registered token now (a second shutdown signal).
  void cancelAll();
  void stop();

 private:
  void loop();
  std::mutex mu_;
  std::condition_variable cv_;
  std::list<Entry> entries_;
  bool stopping_ = false;
  std::thread thread_;
};

struct ServerConfig {
  Limits limits;
  int threads = 2;
  std::size_t maxQueue = 1024;
  /// Pairs one IntersectStream call may carry; the next one is answered RESOURCE_EXHAUSTED
  /// (field "request_stream") and the stream ends with that status.
  std::uint64_t maxStreamPairs = 100'000;
  BearerToken token;                   ///< required on every Intersector call when set (security.hpp)
  LogFormat logFormat = LogFormat::Text;
};

class IntersectorService final : public v1::Intersector::CallbackService {
 public:
  explicit IntersectorService(const ServerConfig& config);
  ~IntersectorService() override;

  grpc::ServerUnaryReactor* Intersect(grpc::CallbackServerContext* context, const v1::IntersectRequest* request,
                                      v1::IntersectResponse* response) override;
  grpc::ServerBidiReactor<v1::IntersectRequest, v1::IntersectResponse>* IntersectStream(
      grpc::CallbackServerContext* context) override;
  grpc::ServerUnaryReactor* GetInfo(grpc::CallbackServerContext* context, const v1::GetInfoRequest* request,
                                    v1::GetInfoResponse* response) override;

  /// Checks a request before it is queued (so a bad one never waits for a worker). On failure
  /// returns the status, with `errorField` set to the offending field.
  grpc::Status validate(const v1::IntersectRequest& request, ValidatedRequest* out, std::string* errorField) const;
  /// Intersects one validated pair, filling `response` (result and files). Never throws.
  grpc::Status process(grpc::CallbackServerContext* context, const ValidatedRequest& request,
                       v1::IntersectResponse* response, CancellationToken& token, const std::string& id);
  /// One log line on stderr (log.hpp): method, id, sizes (degrees, bytes), status, ms (arrival to
  /// answer) and queue_ms (arrival until a worker took it).
  void logRequest(const char* method, const std::string& id, const std::string& peer,
                  const v1::IntersectRequest& request,
                  std::size_t responseBytes, const grpc::Status& status, const v1::IntersectResponse* response,
                  double ms, double queueMs = 0);
  /// A fresh id for requests that came without one.
  std::string makeId();

  /// OK, or UNAUTHENTICATED (logged) when the call lacks the configured bearer token.
  grpc::Status authorize(const char* method, grpc::CallbackServerContext* context);

  WorkPool& pool() { return pool_; }
  Log& log() { return log_; }
  const ServerConfig& config() const { return config_; }
  /// Finishes queued jobs and stops the worker and watchdog threads (after Server::Wait()).
  void shutdown();
  /// Ends the grace period: every running request is cancelled now and queued ones are cancelled
  /// when a worker takes them (they answer CANCELLED at once).
  void cancelInFlight();

 private:
  ServerConfig config_;
  Log log_;
  WorkPool pool_;
  Watchdog watchdog_;
  std::mutex logMu_;
  std::atomic<std::uint64_t> served_{0};
  std::atomic<std::uint64_t> nextId_{1};
  std::atomic<bool> abandon_{false};
};

}  // namespace zonotrace::server
