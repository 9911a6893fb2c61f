// Atomic output: every file is written under a temporary name in its final folder (so the
// rename stays within one file system and is atomic) and renamed when complete. A symlinked
// target is written through (the temporary goes next to the file the link points to, and
// the rename replaces that file, not the link); character devices (/dev/null, /dev/stdout)
// are written directly, since they cannot be renamed onto; other existing non-regular files
// (directories, fifos, sockets, block devices) are refused. SIGINT, SIGTERM, SIGHUP and
// SIGQUIT remove the live temporary files before the program dies of the signal.
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

#include "skinmesh/io/surface_mesh_io.hpp"
#include "write_surface_stream.hpp"

namespace skinmesh::io {

namespace fs = std::filesystem;

namespace {

// --- temporaries removed on a signal ---
// A fixed table, so the handler touches no allocator and no lock: a slot is claimed with an
// atomic compare-exchange, filled, then marked live; the handler unlinks the live ones.
constexpr int kSlots = 64;
constexpr std::size_t kSlotPath = 4096;
struct TempSlot {
  std::atomic<int> state{0};  // 0 free, 1 being filled, 2 live
  pid_t owner = 0;  // a forked child (the TetGen backend) must not remove its parent's files
  char path[kSlotPath];
};
TempSlot g_slots[kSlots];
constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};

extern "C" void remove_temporaries_and_die(int sig) {
  const pid_t self = ::getpid();
  for (TempSlot& slot : g_slots) {
    if (slot.state.load() == 2 && slot.owner == self) ::unlink(slot.path);
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

// Only where the program left the default action: an ignored signal or its own handler stays.
void install_handlers() {
  for (const int sig : kSignals) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler != SIG_DFL) continue;
    struct sigaction action {};
    action.sa_handler = remove_temporaries_and_die;
    sigemptyset(&action.sa_mask);
    ::sigaction(sig, &action, nullptr);
  }
}

// Returns the slot index, or -1 when the table is full or the path too long (then a signal
// may leave this one file behind, nothing worse).
int track_temporary(const std::string& path) {
  static std::once_flag once;
  std::call_once(once, install_handlers);
  if (path.size() + 1 > kSlotPath) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_slots[i].state.compare_exchange_strong(expected, 1)) {
      std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
      g_slots[i].owner = ::getpid();
      g_slots[i].state.store(2);
      return i;
    }
  }
  return -1;
}

void untrack_temporary(int slot) {
  if (slot >= 0) g_slots[slot].state.store(0);
}

// A hidden name in the target's folder, unique per process and call, so concurrent writers
// (threads or processes) never share a temporary file.
fs::path temporary_path(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  const std::string name = "." + target.filename().string() + "." + std::to_string(::getpid()) +
                           "." + std::to_string(counter++) + ".tmp";
  return target.parent_path() / name;
}

void remove_quietly(const fs::path& path) {
  std::error_code ignored;
  fs::remove(path, ignored);
}

// The end of path's chain of symlinks (each relative link taken from its own folder); path
// itself when it is no symlink. A loop or a chain over 40 links is an error.
fs::path follow_links(const fs::path& path) {
  fs::path current = path;
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code error;
    if (!fs::is_symlink(fs::symlink_status(current, error))) return current;
    const fs::path link = fs::read_symlink(current, error);
    if (error) return current;
    current = link.is_absolute() ? link : current.parent_path() / link;
  }
  throw OutputError(path.string(), "too many levels of symbolic links");
}

const char* kind_of(const struct stat& st) {
  if (S_ISDIR(st.st_mode)) return "a directory";
  if (S_ISFIFO(st.st_mode)) return "a fifo";
  if (S_ISSOCK(st.st_mode)) return "a socket";
  if (S_ISBLK(st.st_mode)) return "a block device";
  return "not a regular file";
}

// How one output is written: through a temporary file and a rename, or directly (device).
struct Placement {
  std::string path;  // as given, for messages
  fs::path target;   // symlinks followed
  bool direct = false;
};

// /dev/stdout and /dev/fd/N lead into /proc/self/fd, whose links name an open file, a pipe
// ("pipe:[1234]") or a terminal: the user means that open file, so it is written in place.
bool is_open_file_link(const fs::path& path) {
  const std::string text = path.string();
  return text.rfind("/proc/", 0) == 0 || text.rfind("/dev/fd/", 0) == 0;
}

Placement place(const std::string& path) {
  Placement p{path, fs::path(path), false};
  std::error_code error;
  fs::path hop = p.target;
  for (int hops = 0; hops < 40 && fs::is_symlink(fs::symlink_status(hop, error)); ++hops) {
    const fs::path link = fs::read_symlink(hop, error);
    if (error) break;
    hop = link.is_absolute() ? link : hop.parent_path() / link;
    if (is_open_file_link(hop)) {
      p.direct = true;
      return p;
    }
  }
  p.target = follow_links(p.target);
  if (p.target.filename().empty()) throw OutputError(path, "not a file name");
  struct stat st {};
  if (::stat(p.target.c_str(), &st) == 0) {
    if (S_ISCHR(st.st_mode)) {
      p.direct = true;
    } else if (!S_ISREG(st.st_mode)) {
      throw OutputError(path, std::string("exists and is ") + kind_of(st) + "; refusing to replace it");
    }
  }
  return p;
}

}  // namespace

OutputError::OutputError(std::string path, const std::string& reason)
    : std::runtime_error("cannot write " + path + ": " + reason), path_(std::move(path)) {}

std::string resolve_output_path(const std::string& path) { return follow_links(fs::path(path)).string(); }

void check_output_target(const std::string& path) { place(path); }

bool is_character_device(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  const bool a_exists = ::stat(a.c_str(), &sa) == 0, b_exists = ::stat(b.c_str(), &sb) == 0;
  if (a_exists && b_exists) return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  if (a_exists != b_exists) return false;
  // Neither exists yet: the same name once "./", "..", and symlinked folders are resolved.
  std::error_code ea, eb;
  const fs::path ca = fs::weakly_canonical(fs::absolute(follow_links(a)), ea);
  const fs::path cb = fs::weakly_canonical(fs::absolute(follow_links(b)), eb);
  if (ea || eb) return fs::absolute(a).lexically_normal() == fs::absolute(b).lexically_normal();
  return ca == cb;
}

void write_atomically_together(const std::vector<AtomicOutput>& outputs) {
  // Every target is checked before anything is written, so a refused one leaves no file.
  std::vector<Placement> placements;
  for (const AtomicOutput& output : outputs) placements.push_back(place(output.path));
  struct Temp {
    fs::path path;
    int slot = -1;
  };
  std::vector<Temp> temps;
  auto drop_temps = [&temps](std::size_t from) {
    for (std::size_t i = from; i < temps.size(); ++i) {
      remove_quietly(temps[i].path);
      untrack_temporary(temps[i].slot);
    }
  };
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const Placement& p = placements[i];
    if (p.direct) {
      temps.push_back({p.target, -1});  // written in place: nothing to remove or rename
    } else {
      const fs::path temp = temporary_path(p.target);
      temps.push_back({temp, track_temporary(temp.string())});
    }
    try {
      outputs[i].write(temps.back().path.string());
    } catch (const OutputError&) {
      if (p.direct) temps.back().path.clear();
      drop_temps(0);
      throw;
    } catch (const std::exception& e) {
      if (p.direct) temps.back().path.clear();
      drop_temps(0);
      throw OutputError(p.path, e.what());
    } catch (...) {
      if (p.direct) temps.back().path.clear();
      drop_temps(0);
      throw;
    }
    if (p.direct) temps.back().path.clear();
  }
  // All written: rename them one after the other. A rename within one folder fails only on
  // an unusual file system; the outputs renamed before it then stay (their old contents are
  // gone already), the rest are removed.
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    if (placements[i].direct) continue;
    std::error_code error;
    fs::rename(temps[i].path, placements[i].target, error);
    untrack_temporary(temps[i].slot);
    if (error) {
      remove_quietly(temps[i].path);
      drop_temps(i + 1);
      throw OutputError(placements[i].path, error.message());
    }
  }
}

void write_atomically(const std::string& path,
                      const std::function<void(const std::string& temp_path)>& write) {
  write_atomically_together({AtomicOutput{path, write}});
}

namespace detail {

namespace {

// Opens file, lets fill write to it and checks that every byte reached it: close() flushes,
// and a full disk or an I/O error shows up as a failed stream there.
void write_stream(const std::string& file, const std::function<void(std::ostream&)>& fill) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(std::strerror(errno));
  fill(out);
  out.close();
  if (!out) throw std::runtime_error("write failed (disk full or I/O error)");
}

}  // namespace

void write_stream_atomically(const std::string& path, const std::function<void(std::ostream&)>& fill) {
  write_atomically(path, [&fill](const std::string& temp) { write_stream(temp, fill); });
}

void write_streams_atomically(const std::vector<std::pair<std::string, std::function<void(std::ostream&)>>>& files) {
  std::vector<AtomicOutput> outputs;
  for (const auto& [path, fill] : files) {
    outputs.push_back({path, [&fill = fill](const std::string& temp) { write_stream(temp, fill); }});
  }
  write_atomically_together(outputs);
}

void put_number(std::ostream& out, double value) {
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, value);
  out.write(text, result.ptr - text);
}

std::string xml_escaped(const std::string& text) {
  std::string escaped;
  for (const char c : text) {
    switch (c) {
      case '&': escaped += "&amp;"; break;
      case '<': escaped += "&lt;"; break;
      case '>': escaped += "&gt;"; break;
      case '"': escaped += "&quot;"; break;
      default: escaped += c;
    }
  }
  return escaped;
}

void put_point(std::ostream& out, const double* p) {
  put_number(out, p[0]);
  out << ' ';
  put_number(out, p[1]);
  out << ' ';
  put_number(out, p[2]);
}

}  // namespace detail

void write_text_file(const std::string& path, const std::string& text) {
  detail::write_stream_atomically(path, [&text](std::ostream& out) { out << text; });
}

}  // namespace skinmesh::io
