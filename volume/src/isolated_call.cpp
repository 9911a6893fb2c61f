#include "skinmesh/volume/isolated_call.hpp"

#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>

namespace skinmesh::volume {

namespace {

// The child sends messages of a kind byte, an 8-byte length and the bytes: any number of
// partial results, then one result or one error text.
constexpr char kResult = 'R';
constexpr char kException = 'X';
constexpr char kPartial = 'P';
constexpr std::size_t kHeaderSize = 1 + sizeof(std::uint64_t);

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

bool send_message(int fd, char kind, const std::string& bytes) {
  char header[kHeaderSize];
  header[0] = kind;
  const std::uint64_t size = bytes.size();
  std::memcpy(header + 1, &size, sizeof size);
  return write_all(fd, header, sizeof header) && write_all(fd, bytes.data(), bytes.size());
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

void apply_limits(const IsolationLimits& limits) {
  if (limits.seconds > 0) ::alarm(limits.seconds);  // SIGALRM's default action ends the child
  if (limits.memory_mb > 0) {
    const rlim_t bytes = static_cast<rlim_t>(limits.memory_mb) * 1024 * 1024;
    const rlimit limit{bytes, bytes};
    ::setrlimit(RLIMIT_AS, &limit);
  }
}

[[noreturn]] void run_child(const std::function<std::string(const SendPartial&)>& work,
                            const IsolationLimits& limits, int result_fd, int log_fd) {
  // The library's printouts go to the log, not to our caller's terminal or test output.
  ::dup2(log_fd, STDOUT_FILENO);
  ::dup2(log_fd, STDERR_FILENO);
  apply_limits(limits);
  const SendPartial send_partial = [result_fd](const std::string& bytes) {
    send_message(result_fd, kPartial, bytes);
  };
  char kind = kResult;
  std::string message;
  try {
    message = work(send_partial);
  } catch (const std::bad_alloc&) {
    kind = kException;
    message = "out of memory";  // what() would only say "std::bad_alloc"
  } catch (const std::exception& e) {
    kind = kException;
    message = e.what();
  } catch (int code) {
    kind = kException;
    message = "error code " + std::to_string(code);
  } catch (...) {
    kind = kException;
    message = "unknown exception";
  }
  std::fflush(stdout);
  std::fflush(stderr);
  const bool sent = send_message(result_fd, kind, message);
  ::close(result_fd);
  // _exit: the parent's objects (and its unflushed stdio buffers) are not ours to finish.
  ::_exit(sent ? 0 : 3);
}

// Splits what the child sent into the outcome's payload, error and last partial result; a
// message cut short (the child died while writing it) is dropped.
void read_messages(const std::string& stream, IsolatedOutcome& outcome, bool child_exited_cleanly) {
  std::size_t at = 0;
  while (stream.size() - at >= kHeaderSize) {
    const char kind = stream[at];
    std::uint64_t size = 0;
    std::memcpy(&size, stream.data() + at + 1, sizeof size);
    if (stream.size() - at - kHeaderSize < size) break;
    std::string bytes = stream.substr(at + kHeaderSize, size);
    at += kHeaderSize + size;
    if (kind == kPartial) {
      outcome.has_partial = true;
      outcome.partial = std::move(bytes);
    } else if (child_exited_cleanly && kind == kResult) {
      outcome.finished = true;
      outcome.payload = std::move(bytes);
    } else if (child_exited_cleanly && kind == kException) {
      outcome.error = std::move(bytes);
    }
  }
}

}  // namespace

IsolatedOutcome run_isolated(const std::function<std::string(const SendPartial&)>& work,
                             const IsolationLimits& limits) {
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
    run_child(work, limits, fds[1], ::fileno(log));
  }
  ::close(fds[1]);
  const std::string stream = read_all(fds[0]);
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }

  IsolatedOutcome outcome;
  outcome.log = read_file(log);
  std::fclose(log);
  if (WIFSIGNALED(status)) {
    outcome.signal = WTERMSIG(status);
    if (outcome.signal == SIGALRM && limits.seconds > 0) outcome.timed_out_after = limits.seconds;
  } else if (WIFEXITED(status)) {
    outcome.exit_code = WEXITSTATUS(status);
  }
  read_messages(stream, outcome, outcome.signal == 0 && outcome.exit_code == 0);
  return outcome;
}

IsolatedOutcome run_isolated(const std::function<std::string()>& work) {
  return run_isolated([&work](const SendPartial&) { return work(); }, IsolationLimits{});
}

std::string describe_failure(const IsolatedOutcome& outcome) {
  if (!outcome.error.empty()) return "failed: " + outcome.error;
  if (outcome.timed_out_after > 0) return "timed out after " + std::to_string(outcome.timed_out_after) + " s";
  if (outcome.signal != 0) {
    return "crashed (signal " + std::to_string(outcome.signal) + ", " +
           ::strsignal(outcome.signal) + ")";
  }
  if (outcome.exit_code != 0) return "exited with code " + std::to_string(outcome.exit_code);
  return "ended without a result";
}

}  // namespace skinmesh::volume
