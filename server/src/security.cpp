#include "security.hpp"

#include <fstream>
#include <sstream>

namespace zonotrace::server {

namespace {

std::string readFile(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SecurityError(std::string(what) + " " + path + ": cannot be read");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw SecurityError(std::string(what) + " " + path + ": read error");
  return std::move(ss).str();
}

/// A PEM file's text; refuses what is obviously not PEM here, so the message names the file
/// (gRPC's own error for a bad file is a core log line and a server that does not start).
std::string readPem(const std::string& path, const char* what, const char* expected) {
  std::string pem = readFile(path, what);
  if (pem.size() > (1u << 20)) throw SecurityError(std::string(what) + " " + path + ": larger than 1 MiB");
  if (pem.find("-----BEGIN ") == std::string::npos || pem.find(expected) == std::string::npos)
    throw SecurityError(std::string(what) + " " + path + ": not a PEM file with " + expected);
  return pem;
}

bool isB64TokenChar(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '.' ||
         c == '_' || c == '~' || c == '+' || c == '/';
}

}  // namespace

std::shared_ptr<grpc::ServerCredentials> serverCredentials(const TlsFiles& tls) {
  if (!tls.enabled()) {
    if (!tls.clientCaFile.empty()) throw SecurityError("--tls-client-ca needs --tls-cert and --tls-key");
    return grpc::InsecureServerCredentials();
  }
  if (tls.certFile.empty() || tls.keyFile.empty())
    throw SecurityError("TLS needs both --tls-cert and --tls-key");
  grpc::SslServerCredentialsOptions options;
  options.pem_key_cert_pairs.push_back(
      {readPem(tls.keyFile, "--tls-key", "PRIVATE KEY"), readPem(tls.certFile, "--tls-cert", "CERTIFICATE")});
  if (!tls.clientCaFile.empty()) {
    options.pem_root_certs = readPem(tls.clientCaFile, "--tls-client-ca", "CERTIFICATE");
    options.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  } else {
    options.client_certificate_request = GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE;
  }
  return grpc::SslServerCredentials(options);
}

BearerToken BearerToken::fromString(const std::string& text, const std::string& what) {
  std::string token = text;
  if (token.size() >= 2 && token.compare(token.size() - 2, 2, "\r\n") == 0) token.resize(token.size() - 2);
  else if (!token.empty() && token.back() == '\n') token.pop_back();
  std::size_t n = 0;
  while (n < token.size() && isB64TokenChar(token[n])) ++n;
  std::size_t end = n;
  while (end < token.size() && token[end] == '=') ++end;
  if (end != token.size())
    throw SecurityError(what + ": a bearer token is letters, digits and - . _ ~ + / (then '='s) on one line; "
                        "byte " + std::to_string(end) + " is not");
  if (token.size() < 16 || token.size() > 4096)
    throw SecurityError(what + ": a bearer token must have 16 to 4096 characters, this one has " +
                        std::to_string(token.size()));
  BearerToken t;
  t.token_ = std::move(token);
  return t;
}

BearerToken BearerToken::fromFile(const std::string& path) {
  return fromString(readFile(path, "--auth-token-file"), "--auth-token-file " + path);
}

bool constantTimeEquals(std::string_view secret, std::string_view presented) {
  // Touches every presented byte and reads the secret cyclically, so the time depends on
  // presented.size() only; the length difference is folded into the same accumulator.
  unsigned diff = secret.size() == presented.size() ? 0u : 1u;
  if (secret.empty()) return presented.empty();
  for (std::size_t i = 0; i < presented.size(); ++i)
    diff |= static_cast<unsigned char>(secret[i % secret.size()]) ^ static_cast<unsigned char>(presented[i]);
  return diff == 0;
}

bool BearerToken::acceptsHeader(std::string_view value) const {
  if (token_.empty()) return true;
  constexpr std::string_view scheme = "bearer ";
  if (value.size() < scheme.size()) return false;
  for (std::size_t i = 0; i < scheme.size(); ++i) {
    const char c = value[i];
    if ((c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c) != scheme[i]) return false;
  }
  return constantTimeEquals(token_, value.substr(scheme.size()));
}

bool BearerToken::accepts(const grpc::CallbackServerContext& context) const {
  if (token_.empty()) return true;
  bool ok = false;
  const auto range = context.client_metadata().equal_range("authorization");
  for (auto it = range.first; it != range.second; ++it)
    ok |= acceptsHeader(std::string_view(it->second.data(), it->second.size()));
  return ok;
}

}  // namespace zonotrace::server
