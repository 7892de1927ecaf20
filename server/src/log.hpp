#pragma once
// The server's log on stderr: one line per event, as text or as JSON (--log-format).
//
// Contract
// - Every line is one event; no client-supplied byte can end a line early or make one long:
//   client text (request id, peer, error messages) goes through logSafe() (printable ASCII,
//   \xNN escapes, cut at 128 bytes, 1024 for errors) before it is written in either format.
// - Json: each line is one JSON object (RFC 8259, ASCII only) with at least "ts" (UTC,
//   ISO 8601 with milliseconds), "level" ("info" | "warning" | "error") and "event"; a request
//   adds the fields of RequestRecord under the same names as the text form.
// - Text: requests as `TS METHOD id=… peer=… deg=PxQ/PxQ req_bytes=… resp_bytes=… status=… [result=…
//   curves=…] ms=… queue_ms=… [error="…"]`, other events as `zonotrace-server: MESSAGE`.
// Thread-safe: lines are written whole under one mutex and flushed.
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace zonotrace::server {

enum class LogFormat { Text, Json };

/// What one answered request leaves in the log.
struct RequestRecord {
  const char* method = "";
  std::string id, peer;          ///< raw, from the client: escaped when written
  int degree[4] = {0, 0, 0, 0};  ///< A's (p, q), B's (p, q) as requested
  std::uint64_t requestBytes = 0, responseBytes = 0;
  const char* status = "OK";     ///< gRPC code name
  std::string error;             ///< status message (raw) when not OK
  std::optional<std::string> result;  ///< result status when a result was returned
  int curves = 0;
  double ms = 0, queueMs = 0;
};

class Log {
 public:
  explicit Log(LogFormat format = LogFormat::Text) : format_(format) {}
  LogFormat format() const { return format_; }
  /// A server event. `message` is server text (not escaped); `fields` are added to the JSON object
  /// (ignored in text form, where the message says it all).
  void event(const char* level, const char* event, const std::string& message,
             const nlohmann::json& fields = nlohmann::json::object());
  void request(const RequestRecord& record);

 private:
  void write(const std::string& line);
  LogFormat format_;
  std::mutex mu_;
};

/// "2026-12-13T12:58:35.219Z" for now.
std::string utcTimestamp();

}  // namespace zonotrace::server
