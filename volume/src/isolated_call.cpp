#include "isolated_call.hpp"

#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <stdexcept>

namespace skinmesh::volume::detail {

namespace {

// First byte of the message the child sends: what follows is the result or an error text.
constexpr char kResult = 'R';
constexpr char kException = 'X';

bool write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

std::string read_all(int fd) {
  std::string data;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (n == 0) break;
    data.append(buffer, static_cast<std::size_t>(n));
  }
  return data;
}

std::string read_file(std::FILE* file) {
  std::string text;
  std::rewind(file);
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, file)) > 0) text.append(buffer, n);
  return text;
}

[[noreturn]] void run_child(const std::function<std::string()>& work, int result_fd, int log_fd) {
  // The library's printouts go to the log, not to our caller's terminal or test output.
  ::dup2(log_fd, STDOUT_FILENO);
  ::dup2(log_fd, STDERR_FILENO);
  std::string message;
  try {
    message = kResult + work();
  } catch (const std::exception& e) {
    message = std::string(1, kException) + e.what();
  } catch (int code) {
    message = std::string(1, kException) + "error code " + std::to_string(code);
  } catch (...) {
    message = std::string(1, kException) + "unknown exception";
  }
  std::fflush(stdout);
  std::fflush(stderr);
  const bool sent = write_all(result_fd, message.data(), message.size());
  ::close(result_fd);
  // _exit: the parent's objects (and its unflushed stdio buffers) are not ours to finish.
  ::_exit(sent ? 0 : 3);
}

}  // namespace

IsolatedOutcome run_isolated(const std::function<std::string()>& work) {
  // The log is a file, not a pipe, so a chatty child cannot block on it while the parent
  // waits on the result pipe.
  std::FILE* log = std::tmpfile();
  if (log == nullptr) throw std::runtime_error("cannot create a temporary log file");
  int fds[2];
  if (::pipe(fds) != 0) {
    std::fclose(log);
    throw std::runtime_error(std::string("pipe failed: ") + std::strerror(errno));
  }
  // Whatever the parent has buffered must not be written twice (once by the child).
  std::fflush(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    std::fclose(log);
    throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // The child dies with its parent (e.g. a benchmark child stopped by its time limit)
    // rather than meshing on for nobody.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(4);  // the parent is already gone
    ::close(fds[0]);
    run_child(work, fds[1], ::fileno(log));
  }
  ::close(fds[1]);
  const std::string message = read_all(fds[0]);
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }

  IsolatedOutcome outcome;
  outcome.log = read_file(log);
  std::fclose(log);
  if (WIFSIGNALED(status)) {
    outcome.signal = WTERMSIG(status);
  } else if (WIFEXITED(status)) {
    outcome.exit_code = WEXITSTATUS(status);
  }
  if (outcome.signal == 0 && outcome.exit_code == 0 && !message.empty()) {
    if (message[0] == kResult) {
      outcome.finished = true;
      outcome.payload = message.substr(1);
    } else {
      outcome.error = message.substr(1);
    }
  }
  return outcome;
}

std::string describe_failure(const IsolatedOutcome& outcome) {
  if (!outcome.error.empty()) return "failed: " + outcome.error;
  if (outcome.signal != 0) {
    return "crashed (signal " + std::to_string(outcome.signal) + ", " +
           ::strsignal(outcome.signal) + ")";
  }
  if (outcome.exit_code != 0) return "exited with code " + std::to_string(outcome.exit_code);
  return "ended without a result";
}

}  // namespace skinmesh::volume::detail
