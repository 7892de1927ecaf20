// Transport security and authentication (server/src/security.hpp): TLS only when on, mutual TLS,
// the bearer token on every Intersector call, the plaintext health port, configuration errors,
// JSON logs. Certificates are made here with openssl at test time (a CA, a server certificate for
// 127.0.0.1, a client certificate, and a second CA nobody trusts).
#include <nlohmann/json.hpp>

#include "grpc/health/v1/health.grpc.pb.h"
#include "security.hpp"
#include "server/server_process.hpp"

namespace zt_test {
namespace {

namespace fs = std::filesystem;
using zonotrace::server::BearerToken;
using zonotrace::server::SecurityError;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

/// A throw-away PKI in a temporary folder, made once per test process.
struct Pki {
  fs::path dir;
  std::string token;
  Pki() {
    dir = fs::temp_directory_path() / ("zt_pki_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string d = dir.string();
    const std::string ec = " -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes ";
    const std::vector<std::string> steps = {
        "openssl req -x509" + ec + "-keyout " + d + "/ca.key -out " + d + "/ca.pem -days 2 -subj /CN=zt-test-ca",
        "openssl req -x509" + ec + "-keyout " + d + "/other-ca.key -out " + d + "/other-ca.pem -days 2 -subj /CN=zt-untrusted",
        "openssl req" + ec + "-keyout " + d + "/server.key -out " + d + "/server.csr -subj /CN=localhost",
        "printf 'subjectAltName=DNS:localhost,IP:127.0.0.1\\n' > " + d + "/san.ext",
        "openssl x509 -req -in " + d + "/server.csr -CA " + d + "/ca.pem -CAkey " + d + "/ca.key -CAcreateserial -out " +
            d + "/server.pem -days 2 -extfile " + d + "/san.ext",
        "openssl req" + ec + "-keyout " + d + "/client.key -out " + d + "/client.csr -subj /CN=zt-client",
        "openssl x509 -req -in " + d + "/client.csr -CA " + d + "/ca.pem -CAkey " + d + "/ca.key -CAcreateserial -out " +
            d + "/client.pem -days 2",
        "openssl req" + ec + "-keyout " + d + "/rogue.key -out " + d + "/rogue.csr -subj /CN=zt-rogue",
        "openssl x509 -req -in " + d + "/rogue.csr -CA " + d + "/other-ca.pem -CAkey " + d +
            "/other-ca.key -CAcreateserial -out " + d + "/rogue.pem -days 2",
    };
    for (const auto& s : steps) {
      auto [rc, out] = runCommand(s);
      if (rc != 0) throw std::runtime_error("openssl step failed: " + s + "\n" + out);
    }
    token = "zt-" + std::to_string(::getpid()) + "-Secret_token.value~42";
    spit(dir / "token", token + "\n");
  }
  ~Pki() {
    std::error_code e;
    fs::remove_all(dir, e);
  }
  std::string path(const std::string& name) const { return (dir / name).string(); }
  std::string pem(const std::string& name) const { return slurp(dir / name); }
};

const Pki& pki() {
  static Pki p;
  return p;
}

std::shared_ptr<grpc::Channel> tlsChannel(const std::string& address, const std::string& rootCa,
                                          const std::string& clientCert = {}, const std::string& clientKey = {}) {
  grpc::SslCredentialsOptions o;
  o.pem_root_certs = pki().pem(rootCa);
  if (!clientCert.empty()) {
    o.pem_cert_chain = pki().pem(clientCert);
    o.pem_private_key = pki().pem(clientKey);
  }
  return grpc::CreateChannel(address, grpc::SslCredentials(o));
}

/// GetInfo's status over `channel`, with an optional authorization header (5 s deadline).
grpc::Status getInfo(const std::shared_ptr<grpc::Channel>& channel, const std::string& authorization = {}) {
  auto stub = v1::Intersector::NewStub(channel);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  if (!authorization.empty()) ctx.AddMetadata("authorization", authorization);
  v1::GetInfoResponse info;
  return stub->GetInfo(&ctx, {}, &info);
}

std::string healthOf(const std::shared_ptr<grpc::Channel>& channel) {
  auto stub = grpc::health::v1::Health::NewStub(channel);
  grpc::health::v1::HealthCheckRequest req;
  req.set_service("zonotrace.v1.Intersector");
  grpc::health::v1::HealthCheckResponse resp;
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  const grpc::Status st = stub->Check(&ctx, req, &resp);
  return st.ok() ? grpc::health::v1::HealthCheckResponse::ServingStatus_Name(resp.status())
                 : "error " + std::to_string(st.error_code());
}

std::vector<std::string> tlsArgs() {
  return {"--tls-cert", pki().path("server.pem"), "--tls-key", pki().path("server.key")};
}

TEST(Tls, OnlyTlsClientsThatTrustTheServerAreServed) {
  ServerProcess server(tlsArgs());
  EXPECT_TRUE(getInfo(tlsChannel(server.address(), "ca.pem")).ok()) << server.log();
  EXPECT_EQ(getInfo(ServerProcess::makeChannel(server.address())).error_code(), grpc::StatusCode::UNAVAILABLE)
      << "a plaintext client must not be served";
  EXPECT_EQ(getInfo(tlsChannel(server.address(), "other-ca.pem")).error_code(), grpc::StatusCode::UNAVAILABLE)
      << "a client that does not trust the server's CA must fail the handshake";
  // A whole intersection over TLS equals the plaintext answer (the shared plaintext server's).
  const auto c = zonotrace::readCaseFile(casePath("sphere-band-vs-tilted-plane"));
  v1::IntersectResponse overTls, plain;
  auto tlsStub = v1::Intersector::NewStub(tlsChannel(server.address(), "ca.pem"));
  ASSERT_TRUE(callIntersect(*tlsStub, requestFromCase(c, "tls"), &overTls).ok());
  ASSERT_TRUE(callIntersect(*sharedServer().stub(), requestFromCase(c, "plain"), &plain).ok());
  EXPECT_EQ(overTls.result().curves_size(), plain.result().curves_size());
  EXPECT_EQ(overTls.result().status(), "complete");
  EXPECT_EQ(healthOf(tlsChannel(server.address(), "ca.pem")), "SERVING");
}

TEST(Tls, MutualTlsServesOnlyClientsWithACertificateFromTheClientCa) {
  std::vector<std::string> args = tlsArgs();
  args.insert(args.end(), {"--tls-client-ca", pki().path("ca.pem")});
  ServerProcess server(args);
  EXPECT_TRUE(getInfo(tlsChannel(server.address(), "ca.pem", "client.pem", "client.key")).ok()) << server.log();
  EXPECT_NE(getInfo(tlsChannel(server.address(), "ca.pem")).error_code(), grpc::StatusCode::OK)
      << "no client certificate";
  EXPECT_NE(getInfo(tlsChannel(server.address(), "ca.pem", "rogue.pem", "rogue.key")).error_code(),
            grpc::StatusCode::OK)
      << "a client certificate from another CA";
  EXPECT_NE(getInfo(ServerProcess::makeChannel(server.address())).error_code(), grpc::StatusCode::OK);
}

TEST(Token, EveryIntersectorCallNeedsTheBearerTokenHealthDoesNot) {
  ServerProcess server({"--auth-token-file", pki().path("token")});
  const auto channel = server.channel();
  const std::string& token = pki().token;
  EXPECT_EQ(getInfo(channel).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(getInfo(channel, "Bearer wrong-token-of-some-length").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(getInfo(channel, "Bearer " + token + "x").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(getInfo(channel, "Bearer " + token.substr(0, token.size() - 1)).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(getInfo(channel, "Basic " + token).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(getInfo(channel, token).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(getInfo(channel, "Bearer " + token).ok());
  EXPECT_TRUE(getInfo(channel, "bearer " + token).ok()) << "the scheme is case-insensitive (RFC 7235)";

  // Intersect and IntersectStream: refused without the token, served with it.
  const auto c = zonotrace::readCaseFile(casePath("transversal-quadlin-vs-bicubic"));
  auto stub = server.stub();
  {
    v1::IntersectResponse resp;
    EXPECT_EQ(callIntersect(*stub, requestFromCase(c, "no-token"), &resp).error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
    grpc::ClientContext ctx;
    ctx.AddMetadata("authorization", "Bearer " + token);
    EXPECT_TRUE(stub->Intersect(&ctx, requestFromCase(c, "with-token"), &resp).ok());
    EXPECT_EQ(resp.result().status(), "complete");
  }
  for (const bool withToken : {false, true}) {
    grpc::ClientContext ctx;
    if (withToken) ctx.AddMetadata("authorization", "Bearer " + token);
    auto stream = stub->IntersectStream(&ctx);
    stream->Write(requestFromCase(c, "stream"));
    stream->WritesDone();
    v1::IntersectResponse r;
    int n = 0;
    while (stream->Read(&r)) ++n;
    const grpc::Status st = stream->Finish();
    EXPECT_EQ(st.error_code(), withToken ? grpc::StatusCode::OK : grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(n, withToken ? 1 : 0);
  }
  EXPECT_EQ(healthOf(channel), "SERVING") << "probes need no token";
  const std::string log = server.log();
  EXPECT_NE(log.find("status=UNAUTHENTICATED"), std::string::npos) << log;
  EXPECT_EQ(log.find(token), std::string::npos) << "the token must never reach the log";
  EXPECT_NE(log.find("bearer token over plaintext"), std::string::npos) << "the warning about a token in clear";
}

TEST(Token, TlsTokenAndThePlaintextHealthPortTogether) {
  std::vector<std::string> args = tlsArgs();
  args.insert(args.end(), {"--auth-token-file", pki().path("token"), "--health-listen", "127.0.0.1:0"});
  ServerProcess server(args);
  const auto at = server.stdoutText().find("health on ");
  ASSERT_NE(at, std::string::npos) << server.stdoutText();
  const std::string healthAddress = server.stdoutText().substr(at + 10, server.stdoutText().find('\n', at) - at - 10);
  const auto healthChannel = ServerProcess::makeChannel(healthAddress);
  EXPECT_EQ(healthOf(healthChannel), "SERVING");
  EXPECT_EQ(getInfo(healthChannel, "Bearer " + pki().token).error_code(), grpc::StatusCode::UNIMPLEMENTED)
      << "the health port carries no other service";
  EXPECT_TRUE(getInfo(tlsChannel(server.address(), "ca.pem"), "Bearer " + pki().token).ok());
  EXPECT_EQ(getInfo(tlsChannel(server.address(), "ca.pem")).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(server.log().find("bearer token over plaintext"), std::string::npos);
  EXPECT_EQ(server.signalAndWait(SIGTERM, std::chrono::seconds(10)), 0) << server.log();
}

/// Exit status and stderr of the server started with `args` (it must refuse to start).
std::pair<int, std::string> startFails(const std::string& args) {
  return runCommand(std::string("timeout 20 ") + ZT_SERVER_PATH + " --listen 127.0.0.1:0 " + args);
}

TEST(SecurityConfig, BadFilesAndCombinationsAreRefusedNamingTheFile) {
  const Pki& p = pki();
  spit(p.dir / "short-token", std::string(15, 'a'));
  spit(p.dir / "spaced-token", "two words in a token file\n");
  spit(p.dir / "not-pem", "hello\n");
  struct Bad {
    std::string args, mentions;
  };
  const std::vector<Bad> bad = {
      {"--tls-cert " + p.path("server.pem"), "--tls-key"},
      {"--tls-key " + p.path("server.key"), "--tls-cert"},
      {"--tls-client-ca " + p.path("ca.pem"), "--tls-client-ca needs"},
      {"--tls-cert " + p.path("not-pem") + " --tls-key " + p.path("server.key"), p.path("not-pem")},
      {"--tls-cert " + p.path("server.pem") + " --tls-key " + p.path("server.pem"), "PRIVATE KEY"},
      {"--auth-token-file " + p.path("short-token"), p.path("short-token")},
      {"--auth-token-file " + p.path("spaced-token"), p.path("spaced-token")},
      {"--auth-token-file " + p.path("missing"), "missing"},
      {"--tls-cert " + p.dir.string() + " --tls-key " + p.path("server.key"), p.dir.string()},
      {"--log-format xml", "--log-format"},
  };
  for (const Bad& b : bad) {
    auto [rc, out] = startFails(b.args);
    EXPECT_NE(rc, 0) << b.args << "\n" << out;
    EXPECT_NE(rc, 124) << "timed out instead of refusing: " << b.args;
    EXPECT_NE(out.find(b.mentions), std::string::npos) << b.args << "\n" << out;
  }
}

// Token length limits at and one past each end; the charset; one trailing newline.
TEST(SecurityConfig, TokenLimitsAtAndPastTheBounds) {
  EXPECT_THROW(BearerToken::fromString(std::string(15, 'a')), SecurityError);
  EXPECT_TRUE(BearerToken::fromString(std::string(16, 'a')).required());
  EXPECT_TRUE(BearerToken::fromString(std::string(4096, 'a')).required());
  EXPECT_THROW(BearerToken::fromString(std::string(4097, 'a')), SecurityError);
  EXPECT_TRUE(BearerToken::fromString(std::string(16, 'a') + "\r\n").acceptsHeader("Bearer " + std::string(16, 'a')));
  EXPECT_THROW(BearerToken::fromString(std::string(16, 'a') + "\n\n"), SecurityError);
  EXPECT_THROW(BearerToken::fromString(std::string(16, 'a') + "=b"), SecurityError);
  EXPECT_TRUE(BearerToken::fromString("abcdefghijklmnop==").acceptsHeader("BEARER abcdefghijklmnop=="));
  const BearerToken t = BearerToken::fromString("0123456789abcdef");
  for (const char* h : {"", "Bearer", "Bearer ", "Bearer 0123456789abcde", "Bearer 0123456789abcdeF",
                        "Bearer 0123456789abcdef ", "Bearer  0123456789abcdef", "Token 0123456789abcdef"})
    EXPECT_FALSE(t.acceptsHeader(h)) << "'" << h << "'";
  EXPECT_TRUE(t.acceptsHeader("Bearer 0123456789abcdef"));
  EXPECT_TRUE(BearerToken{}.acceptsHeader("anything")) << "no token configured: every call accepted";
  EXPECT_TRUE(zonotrace::server::constantTimeEquals("abc", "abc"));
  EXPECT_FALSE(zonotrace::server::constantTimeEquals("abc", "abcabc")) << "a repeat of the secret is not it";
  EXPECT_FALSE(zonotrace::server::constantTimeEquals("abc", ""));
}

// --log-format json: every stderr line is one JSON object with ts/level/event, request lines carry
// the same fields as the text form, client text stays escaped and bounded, and gRPC core's own
// messages (a plaintext client against a TLS port) are JSON lines too.
TEST(JsonLog, EveryLineIsOneJsonObject) {
  std::vector<std::string> args = tlsArgs();
  args.insert(args.end(), {"--log-format", "json"});
  ServerProcess server(args);
  auto stub = v1::Intersector::NewStub(tlsChannel(server.address(), "ca.pem"));
  const auto c = zonotrace::readCaseFile(casePath("transversal-quadlin-vs-bicubic"));
  v1::IntersectResponse resp;
  ASSERT_TRUE(callIntersect(*stub, requestFromCase(c, "json-ok"), &resp).ok());
  const int curves = resp.result().curves_size();
  v1::IntersectRequest bad = requestFromCase(c, "line\nbreak");
  EXPECT_EQ(callIntersect(*stub, bad, &resp).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(getInfo(ServerProcess::makeChannel(server.address())).error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(server.signalAndWait(SIGTERM, std::chrono::seconds(10)), 0);
  const std::string log = server.log();
  std::istringstream in(log);
  std::string line;
  int lines = 0, requests = 0, grpcLines = 0;
  bool sawOk = false, sawBad = false, sawStopped = false;
  while (std::getline(in, line)) {
    ++lines;
    nlohmann::json j;
    ASSERT_NO_THROW(j = nlohmann::json::parse(line)) << "not JSON: " << line;
    ASSERT_TRUE(j.is_object()) << line;
    for (const char* k : {"ts", "level", "event"}) ASSERT_TRUE(j.contains(k)) << k << " missing: " << line;
    if (j["event"] == "grpc") ++grpcLines;
    if (j["event"] == "stopped") sawStopped = true;
    if (j["event"] != "request") continue;
    ++requests;
    if (j["id"] == "json-ok") {
      sawOk = true;
      EXPECT_EQ(j["status"], "OK");
      EXPECT_EQ(j["result"], "complete");
      EXPECT_EQ(j["curves"], curves);
      EXPECT_EQ(j["deg"], std::to_string(c.a.degreeU()) + "x" + std::to_string(c.a.degreeV()) + "/" +
                              std::to_string(c.b.degreeU()) + "x" + std::to_string(c.b.degreeV()));
      EXPECT_GT(j["resp_bytes"].get<long>(), 0);
      EXPECT_GE(j["ms"].get<double>(), j["queue_ms"].get<double>());
    }
    if (j["status"] == "INVALID_ARGUMENT") {
      sawBad = true;
      EXPECT_EQ(j["id"], "line\\x0abreak");
      EXPECT_EQ(j["error"].get<std::string>().rfind("request_id:", 0), 0u) << line;
    }
  }
  EXPECT_EQ(requests, 2) << log;
  EXPECT_TRUE(sawOk && sawBad && sawStopped) << log;
  EXPECT_GE(grpcLines, 1) << "the failed handshake should be logged by gRPC core, as JSON\n" << log;
  EXPECT_GE(lines, 5);
}

// The documented clients: grpcurl with -cacert and the token header, the Python client with mutual
// TLS and --token-file; each refused without the secret it needs.
TEST(SecureClients, GrpcurlAndThePythonClient) {
  std::vector<std::string> args = tlsArgs();
  args.insert(args.end(), {"--tls-client-ca", pki().path("ca.pem"), "--auth-token-file", pki().path("token")});
  ServerProcess server(args);
  const Pki& p = pki();
  const std::string grpcurl = findTool("grpcurl", "ZT_GRPCURL");
  ASSERT_FALSE(grpcurl.empty()) << "grpcurl not found ($ZT_GRPCURL, $HOME/go/bin, PATH); scripts/setup installs it";
  const std::string tls = " -cacert " + p.path("ca.pem") + " -cert " + p.path("client.pem") + " -key " +
                          p.path("client.key") + " ";
  const std::string method = " " + server.address() + " zonotrace.v1.Intersector/GetInfo";
  auto [ok, okOut] = runCommand(grpcurl + tls + "-H 'authorization: Bearer " + p.token + "'" + method);
  EXPECT_EQ(ok, 0) << okOut;
  EXPECT_NE(okOut.find("\"version\""), std::string::npos) << okOut;
  auto [noToken, noTokenOut] = runCommand(grpcurl + tls + method);
  EXPECT_NE(noToken, 0);
  EXPECT_NE(noTokenOut.find("Unauthenticated"), std::string::npos) << noTokenOut;
  auto [plain, plainOut] = runCommand(grpcurl + " -plaintext -H 'authorization: Bearer " + p.token + "'" + method);
  EXPECT_NE(plain, 0) << plainOut;

  const std::string python = pythonClientOrFail();
  if (python.empty()) return;
  const std::string client = std::string(ZT_SOURCE_DIR) + "/clients/python";
  const std::string gen = p.path("gen"), js = p.path("py.json");
  auto [grc, gout] = runCommand(python + " " + client + "/generate_stubs.py --out " + gen);
  ASSERT_EQ(grc, 0) << gout;
  const std::string run = "ZT_PY_GEN=" + gen + " " + python + " " + client + "/example.py --server " +
                          server.address() + " -o " + p.path("py.gltf") + " --result-json " + js + " " +
                          casePath("steinmetz-cylinders") + " --check-health --tls-ca " + p.path("ca.pem");
  auto [pyOk, pyOut] = runCommand(run + " --tls-cert " + p.path("client.pem") + " --tls-key " + p.path("client.key") +
                                  " --token-file " + p.path("token"));
  ASSERT_EQ(pyOk, 0) << pyOut;
  EXPECT_NE(pyOut.find("complete"), std::string::npos) << pyOut;
  std::ifstream jr(js);
  EXPECT_EQ(nlohmann::json::parse(jr)["curves"].size(), 4u);
  auto [pyNoToken, pyNoTokenOut] = runCommand(run + " --tls-cert " + p.path("client.pem") + " --tls-key " +
                                              p.path("client.key"));
  EXPECT_EQ(pyNoToken, 1) << pyNoTokenOut;
  EXPECT_NE(pyNoTokenOut.find("UNAUTHENTICATED"), std::string::npos) << pyNoTokenOut;
  auto [pyNoCert, pyNoCertOut] = runCommand(run + " --token-file " + p.path("token"));
  EXPECT_NE(pyNoCert, 0) << pyNoCertOut;
}

}  // namespace
}  // namespace zt_test
