// `zonotrace view --serve`: the page over HTTP on the loopback interface only (127.0.0.1), one
// request at a time. Enough for a browser on the same machine; nothing else is served.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ostream>
#include <stdexcept>
#include <string>

#include "view.hpp"

namespace zonotrace::cli::view {
namespace {

void sendAll(int fd, const std::string& bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    // MSG_NOSIGNAL: a browser that hangs up early must not kill us with SIGPIPE.
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) {
      if (n < 0 && errno == EINTR) continue;
      return;
    }
    sent += static_cast<std::size_t>(n);
  }
}

std::string response(const char* status, const char* type, const std::string& body, bool withBody) {
  std::string head = std::string("HTTP/1.0 ") + status + "\r\nContent-Type: " + type +
                     "\r\nContent-Length: " + std::to_string(body.size()) +
                     "\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n";
  return withBody ? head + body : head;
}

void answer(int fd, const std::string& page) {
  std::string req;
  char buf[4096];
  // The request line and headers (a GET has no body); give up past 64 KiB.
  while (req.find("\r\n\r\n") == std::string::npos && req.size() < 65536) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    req.append(buf, static_cast<std::size_t>(n));
  }
  const std::size_t sp1 = req.find(' '), sp2 = sp1 == std::string::npos ? sp1 : req.find(' ', sp1 + 1);
  if (sp2 == std::string::npos) {
    sendAll(fd, response("400 Bad Request", "text/plain", "bad request\n", true));
    return;
  }
  const std::string method = req.substr(0, sp1), target = req.substr(sp1 + 1, sp2 - sp1 - 1);
  const std::string path = target.substr(0, target.find('?'));
  if (method != "GET" && method != "HEAD")
    sendAll(fd, response("405 Method Not Allowed", "text/plain", "only GET\n", true));
  else if (path == "/" || path == "/index.html")
    sendAll(fd, response("200 OK", "text/html; charset=utf-8", page, method == "GET"));
  else
    sendAll(fd, response("404 Not Found", "text/plain", "not found\n", method == "GET"));
}

}  // namespace

void serve(const std::string& page, int port, std::ostream& announce) {
  if (port < 0 || port > 65535) throw std::invalid_argument("--port: must be in 0..65535");
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);  // never other interfaces
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, 16) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw std::runtime_error("cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + why);
  }
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  announce << "serving http://127.0.0.1:" << ntohs(addr.sin_port) << "/ (Ctrl-C stops)" << std::endl;
  for (;;) {
    const int client = ::accept(fd, nullptr, nullptr);
    if (client < 0) {
      if (errno == EINTR || errno == ECONNABORTED) continue;
      throw std::runtime_error(std::string("accept: ") + std::strerror(errno));
    }
    // A client that stops sending must not hold the only thread forever.
    timeval tv{5, 0};
    ::setsockopt(client, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    ::setsockopt(client, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
    answer(client, page);
    ::shutdown(client, SHUT_WR);
    ::close(client);
  }
}

}  // namespace zonotrace::cli::view
