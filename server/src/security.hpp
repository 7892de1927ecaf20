#pragma once
// Transport security and call authentication of zonotrace-server.
//
// - TLS (--tls-cert, --tls-key): the listening port speaks only TLS (gRPC's SSL server
//   credentials; a plaintext client's handshake fails, it sees UNAVAILABLE). With
//   --tls-client-ca the server also requires a client certificate signed by that CA (mutual
//   TLS; GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY).
// - Bearer token (--auth-token-file): every zonotrace.v1.Intersector call must carry the
//   metadata `authorization: Bearer <token>` (scheme case-insensitive, RFC 6750 §2.1); a call
//   without it or with another token is answered UNAUTHENTICATED before any work is queued.
//   The comparison takes time that depends on the presented token's length only, never on
//   where it differs from the real one. grpc.health.v1 is not checked: probes need no secret.
// - Health port (--health-listen): an extra plaintext port serving grpc.health.v1 only, for
//   probes that cannot speak TLS (Kubernetes' grpc probes); it carries no other service.
// Files are read once at start; any problem is a SecurityError naming the file and what is wrong.
#include <memory>
#include <stdexcept>
#include <string>

#include <grpcpp/grpcpp.h>

namespace zonotrace::server {

class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TlsFiles {
  std::string certFile, keyFile, clientCaFile;  ///< PEM; clientCaFile empty = no client certificates
  bool enabled() const { return !certFile.empty() || !keyFile.empty(); }
};

/// Insecure credentials when TLS is off; SSL credentials (with client verification when a client
/// CA is given) when on. Throws SecurityError: only one of cert/key given, a client CA without
/// TLS, a file missing, empty or not PEM.
std::shared_ptr<grpc::ServerCredentials> serverCredentials(const TlsFiles& tls);

/// The accepted bearer token, or none (every call accepted).
class BearerToken {
 public:
  BearerToken() = default;
  /// From a file holding the token (RFC 6750 b64token: 16..4096 characters of A-Z a-z 0-9 - . _ ~ + /
  /// then '='s; one trailing newline allowed). Throws SecurityError naming the file.
  static BearerToken fromFile(const std::string& path);
  /// Directly (tests); throws SecurityError as fromFile.
  static BearerToken fromString(const std::string& token, const std::string& what = "token");
  bool required() const { return !token_.empty(); }
  /// True when no token is required, or some `authorization` value of the call is `Bearer <token>`.
  bool accepts(const grpc::CallbackServerContext& context) const;
  /// The same test on one header value (exposed for tests).
  bool acceptsHeader(std::string_view value) const;

 private:
  std::string token_;
};

/// a == b in time that depends on b's length only.
bool constantTimeEquals(std::string_view secret, std::string_view presented);

}  // namespace zonotrace::server
