#include "service.hpp"

#include <cinttypes>
#include <cstdio>
#include <exception>
#include <memory>
#include <new>
#include <sstream>
#include <stdexcept>
#include <unordered_set>
#include <utility>

#include "zonotrace/trace/intersect.hpp"

namespace zonotrace::server {

// ---------------------------------------------------------------- WorkPool

WorkPool::WorkPool(int threads, std::size_t maxQueue) : maxQueue_(maxQueue) {
  if (threads < 1) threads = 1;
  workers_.reserve(static_cast<std::size_t>(threads));
  for (int i = 0; i < threads; ++i) workers_.emplace_back([this] { loop(); });
}

WorkPool::~WorkPool() { shutdown(); }

bool WorkPool::submit(std::function<void()> job, std::function<bool()> abandoned) {
  std::vector<std::function<void()>> dead;
  bool taken = false;
  {
    std::lock_guard lock(mu_);
    if (stopping_) return false;
    if (queue_.size() >= maxQueue_) {
      for (auto it = queue_.begin(); it != queue_.end();) {
        if (it->abandoned && it->abandoned()) {
          dead.push_back(std::move(it->job));
          it = queue_.erase(it);
        } else {
          ++it;
        }
      }
    }
    if (queue_.size() < maxQueue_) {
      queue_.push_back({std::move(job), std::move(abandoned)});
      ++load_;
      taken = true;
    }
  }
  if (taken) cv_.notify_one();
  for (auto& d : dead) {  // given up by their clients: each answers at once (no search runs)
    d();
    --load_;
  }
  return taken;
}

void WorkPool::loop() {
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock lock(mu_);
      cv_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping and drained
      job = std::move(queue_.front().job);
      queue_.pop_front();
    }
    job();
    --load_;
  }
}

void WorkPool::shutdown() {
  {
    std::lock_guard lock(mu_);
    if (stopping_ && workers_.empty()) return;
    stopping_ = true;
  }
  cv_.notify_all();
  for (auto& t : workers_)
    if (t.joinable()) t.join();
  workers_.clear();
}

// ---------------------------------------------------------------- Watchdog

Watchdog::Watchdog() : thread_([this] { loop(); }) {}
Watchdog::~Watchdog() { stop(); }

Watchdog::Handle Watchdog::add(grpc::CallbackServerContext* context, CancellationToken* token) {
  std::lock_guard lock(mu_);
  entries_.push_back(Entry{context, token, context ? context->deadline() : std::chrono::system_clock::time_point::max()});
  return std::prev(entries_.end());
}

void Watchdog::remove(Handle handle) {
  std::lock_guard lock(mu_);
  entries_.erase(handle);
}

void Watchdog::cancelAll() {
  std::lock_guard lock(mu_);
  for (const Entry& e : entries_) e.token->cancel();
}

void Watchdog::stop() {
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void Watchdog::loop() {
  std::unique_lock lock(mu_);
  while (!stopping_) {
    const auto now = std::chrono::system_clock::now();
    for (const Entry& e : entries_)
      if (!e.token->isCancelled() && (now >= e.deadline || (e.context && e.context->IsCancelled()))) e.token->cancel();
    cv_.wait_for(lock, std::chrono::milliseconds(1));
  }
}

// ---------------------------------------------------------------- helpers

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// The status of a request whose token was cancelled: deadline or client/shutdown cancel.
grpc::Status cancelledStatus(grpc::CallbackServerContext* context, double ms) {
  char buf[96];
  if (context && std::chrono::system_clock::now() >= context->deadline()) {
    std::snprintf(buf, sizeof buf, "deadline exceeded; the search was stopped after %.1f ms", ms);
    return {grpc::StatusCode::DEADLINE_EXCEEDED, buf};
  }
  std::snprintf(buf, sizeof buf, "cancelled; the search was stopped after %.1f ms", ms);
  return {grpc::StatusCode::CANCELLED, buf};
}

const char* codeName(grpc::StatusCode c) {
  switch (c) {
    case grpc::StatusCode::OK: return "OK";
    case grpc::StatusCode::CANCELLED: return "CANCELLED";
    case grpc::StatusCode::UNKNOWN: return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND: return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS: return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED: return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED: return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE: return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED: return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL: return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE: return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS: return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED: return "UNAUTHENTICATED";
    default: return "?";
  }
}

/// The client gave the call up: cancelled, or past its deadline.
bool abandoned(grpc::CallbackServerContext* context) {
  return context->IsCancelled() || std::chrono::system_clock::now() >= context->deadline();
}

const grpc::Status kBusy(grpc::StatusCode::RESOURCE_EXHAUSTED,
                         "server busy: the request queue is full (--max-queue); retry with backoff");

// ---------------------------------------------------------------- unary Intersect

class UnaryCall final : public grpc::ServerUnaryReactor {
 public:
  UnaryCall(IntersectorService& service, grpc::CallbackServerContext* context, const v1::IntersectRequest* request,
            v1::IntersectResponse* response)
      : service_(service), context_(context), request_(request), response_(response),
        t0_(std::chrono::steady_clock::now()) {
    id_ = request_->request_id().empty() ? service_.makeId() : request_->request_id();
    std::string field;
    if (grpc::Status bad = service_.validate(*request_, &valid_, &field); !bad.ok()) {
      finish(bad);
      return;
    }
    if (!service_.pool().submit([this] { run(); }, [this] { return abandoned(context_); })) finish(kBusy);
  }
  void OnCancel() override { token_.cancel(); }
  void OnDone() override { delete this; }

 private:
  void run() {
    queueMs_ = msSince(t0_);
    grpc::Status status = service_.process(context_, valid_, response_, token_, id_);
    response_->set_request_id(id_);
    finish(status);
  }
  void finish(const grpc::Status& status) {
    service_.logRequest("Intersect", id_, context_->peer(), *request_,
                        status.ok() ? response_->ByteSizeLong() : 0, status, status.ok() ? response_ : nullptr,
                        msSince(t0_), queueMs_);
    Finish(status);
  }
  IntersectorService& service_;
  grpc::CallbackServerContext* context_;
  const v1::IntersectRequest* request_;
  ValidatedRequest valid_;
  v1::IntersectResponse* response_;
  std::chrono::steady_clock::time_point t0_;
  double queueMs_ = 0;
  std::string id_;
  CancellationToken token_;
};

// ---------------------------------------------------------------- bidirectional IntersectStream

class StreamCall final : public grpc::ServerBidiReactor<v1::IntersectRequest, v1::IntersectResponse> {
 public:
  StreamCall(IntersectorService& service, grpc::CallbackServerContext* context)
      : service_(service), context_(context), maxInflight_(2 * service.config().threads + 2) {
    std::lock_guard lock(mu_);
    reading_ = true;
    StartRead(&readBuf_);
  }

  void OnReadDone(bool ok) override {
    std::unique_lock lock(mu_);
    reading_ = false;
    if (!ok || cancelled_) {
      readsDone_ = true;
      maybeFinishLocked();
      return;
    }
    auto job = std::make_shared<Job>();
    job->request = std::move(readBuf_);
    readBuf_.Clear();
    job->id = job->request.request_id().empty() ? service_.makeId() : job->request.request_id();
    job->t0 = std::chrono::steady_clock::now();
    if (received_ == service_.config().maxStreamPairs) {
      // One pair past the limit: it gets the error, nothing more is read, and the stream ends with
      // the same status once the pairs in flight are answered.
      overLimit_ = grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                                "request_stream: this stream has carried " + std::to_string(received_) +
                                    " pairs, this server's limit (--max-stream-pairs); open a new stream for more");
      answerWithErrorLocked(*job, overLimit_, "request_stream");
      readsDone_ = true;
      maybeFinishLocked();
      return;
    }
    ++received_;
    std::string field;
    if (grpc::Status bad = service_.validate(job->request, &job->valid, &field); !bad.ok()) {
      answerWithErrorLocked(*job, bad, field);  // never queued
    } else {
      ++inflight_;
      jobs_.insert(job.get());
      if (!service_.pool().submit([this, job] { run(job); }, [this] { return abandoned(context_); })) {
      --inflight_;
      jobs_.erase(job.get());
        answerWithErrorLocked(*job, kBusy, "");
      }
    }
    if (inflight_ < maxInflight_) {
      reading_ = true;
      StartRead(&readBuf_);
    }
  }

  void OnWriteDone(bool ok) override {
    std::lock_guard lock(mu_);
    writing_.reset();
    if (!ok) cancelLocked();
    startWriteLocked();
    maybeFinishLocked();
  }

  void OnCancel() override {
    std::lock_guard lock(mu_);
    cancelLocked();
    maybeFinishLocked();
  }

  void OnDone() override {
    bool del;
    {
      std::lock_guard lock(mu_);
      done_ = true;
      del = inflight_ == 0;
    }
    if (del) delete this;
  }

 private:
  struct Job {
    v1::IntersectRequest request;
    ValidatedRequest valid;
    std::string id;
    CancellationToken token;
    std::chrono::steady_clock::time_point t0;
  };

  void run(const std::shared_ptr<Job>& job) {
    const double queueMs = msSince(job->t0);
    {
      std::lock_guard lock(mu_);
      if (cancelled_) job->token.cancel();
    }
    auto resp = std::make_unique<v1::IntersectResponse>();
    const grpc::Status status = service_.process(context_, job->valid, resp.get(), job->token, job->id);
    resp->set_request_id(job->id);
    if (!status.ok()) {
      resp->clear_result();
      resp->clear_files();
      resp->mutable_error()->set_code(static_cast<int>(status.error_code()));
      resp->mutable_error()->set_message(status.error_message());
    }
    service_.logRequest("IntersectStream", job->id, context_->peer(), job->request,
                        status.ok() ? resp->ByteSizeLong() : 0, status, status.ok() ? resp.get() : nullptr,
                        msSince(job->t0), queueMs);
    bool del = false;
    {
      std::lock_guard lock(mu_);
      --inflight_;
      jobs_.erase(job.get());
      if (!done_) {
        const bool streamStopped = status.error_code() == grpc::StatusCode::CANCELLED ||
                                   status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED;
        if (!cancelled_ && !finishing_ && !streamStopped) {
          outq_.push_back(std::move(resp));
          startWriteLocked();
        }
        if (!reading_ && !readsDone_ && !cancelled_ && !finishing_) {
          reading_ = true;
          StartRead(&readBuf_);
        }
        maybeFinishLocked();
      }
      del = done_ && inflight_ == 0;
    }
    if (del) delete this;
  }

  /// Queues the response of a pair refused before it ran (busy, over the stream limit) and logs it.
  void answerWithErrorLocked(const Job& job, const grpc::Status& status, const std::string& field) {
    auto resp = std::make_unique<v1::IntersectResponse>();
    resp->set_request_id(job.id);
    resp->mutable_error()->set_code(static_cast<int>(status.error_code()));
    resp->mutable_error()->set_message(status.error_message());
    resp->mutable_error()->set_field(field);
    service_.logRequest("IntersectStream", job.id, context_->peer(), job.request, 0, status, nullptr,
                        msSince(job.t0));
    outq_.push_back(std::move(resp));
    startWriteLocked();
  }

  void cancelLocked() {
    cancelled_ = true;
    for (Job* j : jobs_) j->token.cancel();
  }

  void startWriteLocked() {
    if (writing_ || outq_.empty() || cancelled_ || finishing_) return;
    writing_ = std::move(outq_.front());
    outq_.pop_front();
    StartWrite(writing_.get());
  }

  void maybeFinishLocked() {
    if (finishing_ || inflight_ > 0 || reading_ || writing_) return;
    if (cancelled_) {
      finishing_ = true;
      Finish(std::chrono::system_clock::now() >= context_->deadline()
                 ? grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED, "deadline exceeded; the stream's searches were stopped")
                 : grpc::Status(grpc::StatusCode::CANCELLED, "cancelled; the stream's searches were stopped"));
    } else if (readsDone_ && outq_.empty()) {
      finishing_ = true;
      Finish(overLimit_);
    }
  }

  IntersectorService& service_;
  grpc::CallbackServerContext* context_;
  const int maxInflight_;
  std::mutex mu_;
  v1::IntersectRequest readBuf_;
  bool reading_ = false, readsDone_ = false, cancelled_ = false, finishing_ = false, done_ = false;
  int inflight_ = 0;
  std::uint64_t received_ = 0;       ///< pairs taken from this stream
  grpc::Status overLimit_;           ///< OK, or RESOURCE_EXHAUSTED once past --max-stream-pairs
  std::unordered_set<Job*> jobs_;
  std::deque<std::unique_ptr<v1::IntersectResponse>> outq_;
  std::unique_ptr<v1::IntersectResponse> writing_;
};

/// A stream refused before it started (no token): finishes at once, reads nothing.
class RefusedStream final : public grpc::ServerBidiReactor<v1::IntersectRequest, v1::IntersectResponse> {
 public:
  explicit RefusedStream(const grpc::Status& status) { Finish(status); }
  void OnDone() override { delete this; }
};

}  // namespace

// ---------------------------------------------------------------- IntersectorService

IntersectorService::IntersectorService(const ServerConfig& config)
    : config_(config), log_(config.logFormat), pool_(config.threads, config.maxQueue) {}

grpc::Status IntersectorService::authorize(const char* method, grpc::CallbackServerContext* context) {
  if (config_.token.accepts(*context)) return grpc::Status::OK;
  grpc::Status refused(grpc::StatusCode::UNAUTHENTICATED,
                       "missing or wrong bearer token: send the metadata 'authorization: Bearer <token>'");
  logRequest(method, "-", context->peer(), v1::IntersectRequest{}, 0, refused, nullptr, 0);
  return refused;
}

IntersectorService::~IntersectorService() { shutdown(); }

void IntersectorService::cancelInFlight() {
  abandon_.store(true);
  watchdog_.cancelAll();
}

void IntersectorService::shutdown() {
  pool_.shutdown();
  watchdog_.stop();
}

std::string IntersectorService::makeId() { return "srv-" + std::to_string(nextId_.fetch_add(1)); }

grpc::ServerUnaryReactor* IntersectorService::Intersect(grpc::CallbackServerContext* context,
                                                        const v1::IntersectRequest* request,
                                                        v1::IntersectResponse* response) {
  if (grpc::Status st = authorize("Intersect", context); !st.ok()) {
    auto* reactor = context->DefaultReactor();
    reactor->Finish(st);
    return reactor;
  }
  return new UnaryCall(*this, context, request, response);
}

grpc::ServerBidiReactor<v1::IntersectRequest, v1::IntersectResponse>* IntersectorService::IntersectStream(
    grpc::CallbackServerContext* context) {
  if (grpc::Status st = authorize("IntersectStream", context); !st.ok()) return new RefusedStream(st);
  return new StreamCall(*this, context);
}

grpc::ServerUnaryReactor* IntersectorService::GetInfo(grpc::CallbackServerContext* context,
                                                      const v1::GetInfoRequest* /*request*/,
                                                      v1::GetInfoResponse* response) {
  if (grpc::Status st = authorize("GetInfo", context); !st.ok()) {
    auto* reactor = context->DefaultReactor();
    reactor->Finish(st);
    return reactor;
  }
  response->set_version(ZT_VERSION);
  response->set_max_degree(static_cast<std::uint32_t>(config_.limits.maxDegree));
  response->set_max_message_bytes(config_.limits.maxMessageBytes);
  response->set_default_work_budget(config_.limits.defaultWorkBudget);
  response->set_max_work_budget(config_.limits.maxWorkBudget);
  response->set_default_tolerance(config_.limits.defaultTolerance);
  for (auto f : supportedFormats()) response->add_formats(f);
  response->set_threads(static_cast<std::uint32_t>(config_.threads));
  response->set_active_requests(static_cast<std::uint32_t>(pool_.load()));
  response->set_requests_served(served_.load());
  response->set_max_stream_pairs(config_.maxStreamPairs);
  response->set_max_response_bytes(config_.limits.maxResponseBytes);
  auto* reactor = context->DefaultReactor();
  reactor->Finish(grpc::Status::OK);
  return reactor;
}

grpc::Status IntersectorService::validate(const v1::IntersectRequest& request, ValidatedRequest* out,
                                          std::string* errorField) const {
  try {
    *out = validateRequest(request, config_.limits);
  } catch (const RequestError& e) {
    *errorField = e.field;
    return toStatus(e);
  }
  return grpc::Status::OK;
}

grpc::Status IntersectorService::process(grpc::CallbackServerContext* context, const ValidatedRequest& v,
                                         v1::IntersectResponse* response, CancellationToken& token,
                                         const std::string& id) {
  response->set_request_id(id);  // first: the response cap below counts it
  const auto t0 = std::chrono::steady_clock::now();
  if (abandon_.load()) token.cancel();
  if (token.isCancelled() || (context && (context->IsCancelled() || std::chrono::system_clock::now() >= context->deadline())))
    return cancelledStatus(context, msSince(t0));

  const Watchdog::Handle handle = watchdog_.add(context, &token);
  struct Unregister {
    Watchdog& w;
    Watchdog::Handle h;
    ~Unregister() { w.remove(h); }
  } unregister{watchdog_, handle};

  IntersectionResult result;
  try {
    IntersectOptions options;
    options.tolerance = v.tolerance;
    options.workBudget = v.workBudget;
    options.cancel = &token;
    options.splines = v.splines;
    result = intersect(v.a, v.b, options);
  } catch (const std::bad_alloc&) {
    return {grpc::StatusCode::RESOURCE_EXHAUSTED, "out of memory while intersecting; lower options.work_budget"};
  } catch (const std::invalid_argument& e) {
    return {grpc::StatusCode::INVALID_ARGUMENT, e.what()};
  } catch (const std::exception& e) {
    return {grpc::StatusCode::INTERNAL, std::string("intersect failed: ") + e.what()};
  }
  if (token.isCancelled()) return cancelledStatus(context, msSince(t0));

  resultToProto(result, response->mutable_result());
  // Files are written only while the response stays under the cap: a result already over it
  // gets none (they would be dropped below anyway, after costing their full size in memory).
  for (const v1::OutputFormat f : v.formats) {
    if (response->ByteSizeLong() > config_.limits.maxResponseBytes) break;
    io::OutputFormat format{};
    ioFormat(f, &format);
    io::WriteOptions wo;
    wo.withSurfaces = v.withSurfaces;
    wo.withParameterPlanes = v.withParameterPlanes;
    wo.splineSamples = v.splineSamples;
    wo.a = &v.a;
    wo.b = &v.b;
    wo.jsonIndent = -1;
    std::ostringstream os;
    try {
      io::write(result, format, wo, os);
    } catch (const std::exception& e) {
      return {grpc::StatusCode::INTERNAL, "writing " + v1::OutputFormat_Name(f) + ": " + e.what()};
    }
    v1::OutputFile* file = response->add_files();
    file->set_format(f);
    file->set_data(std::move(os).str());
  }
  if (const std::size_t bytes = response->ByteSizeLong(); bytes > config_.limits.maxResponseBytes) {
    // Never a transport error on the client's side: a clean incomplete answer that says why.
    v1::Result* r = response->mutable_result();
    const std::size_t curves = static_cast<std::size_t>(r->curves_size()), unresolved = static_cast<std::size_t>(r->unresolved_size());
    r->clear_curves();
    r->clear_isolated_points();
    r->clear_overlaps();
    r->clear_unresolved();
    response->clear_files();
    r->set_status("incomplete");
    std::string why = "response too large: " + std::to_string(bytes) + " bytes exceed this server's limit of " +
                      std::to_string(config_.limits.maxResponseBytes) + " (--max-response-bytes); " +
                      std::to_string(curves) + " curves, " + std::to_string(unresolved) +
                      " unresolved boxes and the files were dropped (use a coarser tolerance, fewer formats, or "
                      "IntersectStream on smaller pieces)";
    if (!r->status_reason().empty()) why += "; " + r->status_reason();
    r->set_status_reason(why);
  }
  return grpc::Status::OK;
}

void IntersectorService::logRequest(const char* method, const std::string& id, const std::string& peer,
                                    const v1::IntersectRequest& request, std::size_t responseBytes, const grpc::Status& status,
                                    const v1::IntersectResponse* response, double ms, double queueMs) {
  served_.fetch_add(1);
  RequestRecord r;
  r.method = method;
  r.id = id;
  r.peer = peer;
  r.degree[0] = static_cast<int>(request.a().degree_u());
  r.degree[1] = static_cast<int>(request.a().degree_v());
  r.degree[2] = static_cast<int>(request.b().degree_u());
  r.degree[3] = static_cast<int>(request.b().degree_v());
  r.requestBytes = request.ByteSizeLong();
  r.responseBytes = responseBytes;
  r.status = codeName(status.error_code());
  if (!status.ok()) r.error = status.error_message();
  if (response && response->has_result()) {
    r.result = response->result().status();
    r.curves = response->result().curves_size();
  }
  r.ms = ms;
  r.queueMs = queueMs;
  log_.request(r);
}

}  // namespace zonotrace::server
