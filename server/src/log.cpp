#include "log.hpp"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <sstream>

#include "convert.hpp"

namespace zonotrace::server {

std::string utcTimestamp() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t secs = std::chrono::system_clock::to_time_t(now);
  const long long millis =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char ts[40];
  const std::size_t n = std::strftime(ts, sizeof ts, "%Y-%m-%dT%H:%M:%S", &tm);
  std::snprintf(ts + n, sizeof ts - n, ".%03lldZ", millis);
  return ts;
}

void Log::write(const std::string& line) {
  std::lock_guard lock(mu_);
  std::fwrite(line.data(), 1, line.size(), stderr);
  std::fputc('\n', stderr);
  std::fflush(stderr);
}

void Log::event(const char* level, const char* event, const std::string& message, const nlohmann::json& fields) {
  if (format_ == LogFormat::Text) {
    write("zonotrace-server: " + message);
    return;
  }
  nlohmann::ordered_json j;
  j["ts"] = utcTimestamp();
  j["level"] = level;
  j["event"] = event;
  j["message"] = logSafe(message, 4096);
  for (const auto& [k, v] : fields.items()) j[k] = v;
  write(j.dump(-1, ' ', true));
}

void Log::request(const RequestRecord& r) {
  // Client text first through logSafe: ASCII only, bounded (so the JSON dump cannot throw on bad UTF-8).
  const std::string id = logSafe(r.id, 128, true), peer = logSafe(r.peer, 128, true);
  const std::string deg = std::to_string(r.degree[0]) + "x" + std::to_string(r.degree[1]) + "/" +
                          std::to_string(r.degree[2]) + "x" + std::to_string(r.degree[3]);
  const bool failed = std::string_view(r.status) != "OK";
  if (format_ == LogFormat::Json) {
    nlohmann::ordered_json j;
    j["ts"] = utcTimestamp();
    j["level"] = failed ? "warning" : "info";
    j["event"] = "request";
    j["method"] = r.method;
    j["id"] = id;
    j["peer"] = peer;
    j["deg"] = deg;
    j["req_bytes"] = r.requestBytes;
    j["resp_bytes"] = r.responseBytes;
    j["status"] = r.status;
    if (r.result) {
      j["result"] = *r.result;
      j["curves"] = r.curves;
    }
    j["ms"] = r.ms;
    j["queue_ms"] = r.queueMs;
    if (failed) j["error"] = logSafe(r.error, 1024);
    write(j.dump(-1, ' ', true));
    return;
  }
  std::ostringstream line;
  line << utcTimestamp() << ' ' << r.method << " id=" << id << " peer=" << peer << " deg=" << deg
       << " req_bytes=" << r.requestBytes << " resp_bytes=" << r.responseBytes << " status=" << r.status;
  if (r.result) line << " result=" << *r.result << " curves=" << r.curves;
  char buf[64];
  std::snprintf(buf, sizeof buf, " ms=%.2f queue_ms=%.2f", r.ms, r.queueMs);
  line << buf;
  if (failed) line << " error=\"" << logSafe(r.error, 1024) << '"';
  write(line.str());
}

}  // namespace zonotrace::server
