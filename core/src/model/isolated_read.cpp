// readInChildProcess: fork, run the reader in the child, read its answer through a pipe with a
// time limit, and turn every way the child can end into either the answer or a ModelError.
#include "isolated_read.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>

#include "zonotrace/model/model.hpp"

namespace zonotrace::model {

namespace detail {
void (*readerChildHook)() = nullptr;
}

namespace {

double readerTimeLimit() {
  const char* env = std::getenv("ZT_READER_TIMEOUT");
  char* end = nullptr;
  const double t = env ? std::strtod(env, &end) : 0;
  return env && end != env && t > 0 && std::isfinite(t) ? t : 600.0;
}

[[noreturn]] void childMain(int fd, const std::function<std::string()>& read) {
  // A crash is a crash: no inherited handler (a sanitizer's, libFuzzer's, the caller's) runs in the child.
  for (const int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(sig, SIG_DFL);
  if (detail::readerChildHook != nullptr) detail::readerChildHook();
  std::string answer;
  try {
    answer = read();
  } catch (const std::exception& e) {
    answer = std::string("E") + e.what();
  } catch (...) {
    answer = "Ethe reader threw an unknown exception";
  }
  for (std::size_t done = 0; done < answer.size();) {
    const ssize_t n = ::write(fd, answer.data() + done, answer.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) ::_exit(3);
    done += static_cast<std::size_t>(n);
  }
  ::_exit(0);  // no atexit handlers, no static destructors, no flush of the caller's stdio buffers
}

}  // namespace

std::string readInChildProcess(const std::string& path, const std::string& reader, const std::function<std::string()>& read) {
  if (const char* e = std::getenv("ZT_READER_IN_PROCESS"); e != nullptr && *e == '1') {  // debugging the reader (gdb)
    const std::string bytes = read();
    if (bytes.empty() || bytes[0] != 'O') throw ModelError(bytes.empty() ? path + ": " + reader + " failed" : bytes.substr(1));
    return bytes.substr(1);
  }
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw ModelError(path + ": cannot start " + reader + " process (pipe: " + std::strerror(errno) + ")");
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    throw ModelError(path + ": cannot start " + reader + " process (fork: " + std::strerror(err) + ")");
  }
  if (pid == 0) {
    ::close(fds[0]);
    childMain(fds[1], read);
  }
  ::close(fds[1]);
  const double limit = readerTimeLimit();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit);
  std::string bytes;
  bool timedOut = false;
  for (;;) {  // read until EOF (the child exited or died) or the deadline
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timedOut = true;
      break;
    }
    pollfd pfd{fds[0], POLLIN, 0};
    const int r = ::poll(&pfd, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (r < 0 && errno != EINTR) break;
    if (r <= 0) continue;
    char buf[1 << 16];
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    bytes.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  if (timedOut) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timedOut)
    throw ModelError(path + ": " + reader + " did not finish within " + std::to_string(static_cast<long long>(limit)) +
                     " s (ZT_READER_TIMEOUT); its process was killed");
  if (WIFSIGNALED(status)) {
    const char* name = ::strsignal(WTERMSIG(status));
    throw ModelError(path + ": " + reader + " crashed on this file (signal " + std::to_string(WTERMSIG(status)) +
                     (name ? std::string(", ") + name : std::string()) + ")");
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || bytes.empty())
    throw ModelError(path + ": " + reader + " process ended without an answer (exit status " +
                     std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  if (bytes[0] == 'E') throw ModelError(bytes.substr(1));
  if (bytes[0] != 'O') throw ModelError(path + ": " + reader + " process sent an unreadable answer");
  return bytes.substr(1);
}

}  // namespace zonotrace::model
