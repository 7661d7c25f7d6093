#include "flatnav/io/output_files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>

#include "flatnav/io/input_error.hpp"

namespace flatnav::io {
namespace fs = std::filesystem;
namespace {

// The temporaries being written, for the signal handler. A signal handler can reach nothing but
// static storage, so this is the one piece of process-wide state in flatnav: fixed slots, written
// only outside the handler, read only inside it (async-signal-safe: unlink on plain char arrays).
constexpr int kSlots = 16;
constexpr std::size_t kPathBytes = 4096;
char g_temporary_paths[kSlots][kPathBytes];
volatile std::sig_atomic_t g_slot_used[kSlots];
// While a set's files are renamed into place, a signal is held back (its number kept here) and
// raised once the last rename is done: the set is then whole, never part old and part new.
volatile std::sig_atomic_t g_renaming_a_set = 0;
volatile std::sig_atomic_t g_deferred_signal = 0;

int register_temporary(const std::string& path) {
  if (path.size() >= kPathBytes) return -1;
  for (int i = 0; i < kSlots; ++i) {
    if (g_slot_used[i]) continue;
    std::memcpy(g_temporary_paths[i], path.c_str(), path.size() + 1);
    g_slot_used[i] = 1;
    return i;
  }
  return -1;  // more than kSlots at once: still removed on errors, not on a signal
}

void release_temporary(int slot) {
  if (slot >= 0) g_slot_used[slot] = 0;
}

extern "C" void remove_temporaries_and_reraise(int signal) {
  if (g_renaming_a_set) {
    g_deferred_signal = signal;
    return;
  }
  for (int i = 0; i < kSlots; ++i) {
    if (g_slot_used[i]) ::unlink(g_temporary_paths[i]);
  }
  std::signal(signal, SIG_DFL);
  std::raise(signal);
}

fs::path folder_of(const fs::path& p) { return p.has_parent_path() ? p.parent_path() : fs::path("."); }

/// Where a write really goes: a symlink's target, followed link by link (the links stay, a dangling
/// one included: its target is created), otherwise the path itself.
fs::path write_target(const std::string& path) {
  std::error_code ec;
  fs::path p(path);
  bool linked = false;
  for (int hops = 0; hops < 40 && fs::is_symlink(fs::symlink_status(p, ec)); ++hops) {
    const fs::path target = fs::read_symlink(p, ec);
    if (ec) break;
    p = target.is_absolute() ? target : folder_of(p) / target;
    linked = true;
  }
  if (!linked) return p;
  const fs::path resolved = fs::weakly_canonical(p, ec);
  return ec ? p : resolved;
}

/// A temporary file being filled: unique (mkstemp) in the target's folder, removed unless kept.
class Temporary {
 public:
  explicit Temporary(const fs::path& target) {
    std::string pattern = folder_of(target).string();
    pattern.append("/.").append(target.filename().string()).append(".XXXXXX");
    const int fd = ::mkstemp(pattern.data());
    if (fd < 0) throw InputError(target.string(), std::string("cannot be written: ") + std::strerror(errno));
    path_ = pattern;
    slot_ = register_temporary(path_);
    // mkstemp makes 0600; an output gets the usual permissions (0666 less the umask).
    const mode_t mask = ::umask(0);
    ::umask(mask);
    ::fchmod(fd, 0666 & ~mask);
    file_ = ::fdopen(fd, "wb");
    if (!file_) {
      ::close(fd);
      remove();
      throw InputError(target.string(), "cannot be written");
    }
    // A trajectory's CSV runs to megabytes: written a page at a time it takes thousands of system calls.
    // 64 KiB makes them a few hundred; more would cost fresh pages (and the large writes of blocks of
    // rows go past the buffer anyway).
    std::setvbuf(file_, buffer_.get(), _IOFBF, kBufferBytes);
  }
  Temporary(const Temporary&) = delete;
  Temporary& operator=(const Temporary&) = delete;
  ~Temporary() {
    if (file_) std::fclose(file_);
    remove();
  }

  std::FILE* file() { return file_; }

  /// Closes it; false when anything failed to reach the disk.
  bool close() {
    const bool ok = std::fflush(file_) == 0 && !std::ferror(file_);
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    return ok && closed;
  }

  /// Renames it over the target; afterwards there is nothing left to remove.
  bool rename_to(const fs::path& target) {
    if (std::rename(path_.c_str(), target.c_str()) != 0) return false;
    path_.clear();
    release_temporary(slot_);
    slot_ = -1;
    return true;
  }

 private:
  void remove() {
    if (!path_.empty()) ::unlink(path_.c_str());
    path_.clear();
    release_temporary(slot_);
    slot_ = -1;
  }

  static constexpr std::size_t kBufferBytes = std::size_t{1} << 16;
  std::string path_;
  int slot_ = -1;
  std::unique_ptr<char[]> buffer_ = std::make_unique_for_overwrite<char[]>(kBufferBytes);  // outlives file_
  std::FILE* file_ = nullptr;
};

}  // namespace

void check_outputs(const std::vector<OutputPath>& outputs, const std::vector<std::string>& inputs) {
  std::vector<fs::path> seen;
  for (const OutputPath& out : outputs) {
    if (out.path.empty()) continue;
    std::error_code ec;
    const fs::path p(out.path);
    const fs::file_status status = fs::status(p, ec);  // follows symlinks
    if (fs::exists(status)) {
      if (!fs::is_regular_file(status)) {
        throw InputError(out.option, out.path +
                                         " exists and is not a regular file (a device, FIFO or folder): "
                                         "flatnav replaces only regular files");
      }
      for (const std::string& in : inputs) {
        if (!in.empty() && fs::equivalent(fs::path(in), p, ec)) {
          throw InputError(out.option, out.path + " is the input " + in + ": writing it would destroy it");
        }
      }
    }
    const fs::path folder = folder_of(write_target(out.path));
    if (!fs::is_directory(folder, ec)) throw InputError(out.option, out.path + ": its folder does not exist");
    if (::access(folder.c_str(), W_OK) != 0) throw InputError(out.option, out.path + ": its folder is not writable");
    const fs::path canonical = fs::weakly_canonical(fs::absolute(p), ec);
    for (std::size_t i = 0; i < seen.size(); ++i) {
      if (seen[i] == canonical) throw InputError(out.option, out.path + " is also the output of another option");
    }
    seen.push_back(canonical);
  }
}

namespace {

/// Fault injection for tests: with FLATNAV_TEST_HOLD_BEFORE_RENAME naming a file, a write creates
/// that file once its temporaries are complete and then waits (up to 60 s) before renaming them into
/// place, so that a test can interrupt a write at its most delicate point every time, not by timing.
void hold_for_tests(const char* variable) {
  const char* marker = std::getenv(variable);
  if (!marker || !*marker) return;
  if (std::FILE* f = std::fopen(marker, "w")) std::fclose(f);
  for (int i = 0; i < 600 && !g_deferred_signal; ++i) ::usleep(100000);
}

void hold_before_rename_for_tests() { hold_for_tests("FLATNAV_TEST_HOLD_BEFORE_RENAME"); }

/// Renames a set's temporaries into place with signals held back, then raises a held signal.
void rename_set(std::vector<std::unique_ptr<Temporary>>& temporaries, const std::vector<fs::path>& targets,
                const std::vector<std::string>& paths) {
  g_deferred_signal = 0;
  g_renaming_a_set = 1;
  std::size_t failed = targets.size();
  std::string problem;
  for (std::size_t i = 0; i < targets.size() && failed == targets.size(); ++i) {
    if (!temporaries[i]->rename_to(targets[i])) {
      failed = i;
      problem = std::string("cannot be written: ") + std::strerror(errno);
    } else if (i == 0 && targets.size() > 1) {
      hold_for_tests("FLATNAV_TEST_HOLD_BETWEEN_RENAMES");
    }
  }
  g_renaming_a_set = 0;
  if (const int signal = g_deferred_signal) remove_temporaries_and_reraise(signal);
  if (failed < targets.size()) throw InputError(paths[failed], problem);
}

}  // namespace

void remove_output(const std::string& path) {
  std::error_code ec;
  const fs::path target = write_target(path);
  if (fs::is_regular_file(fs::status(target, ec))) fs::remove(target, ec);
}

void write_atomically(const std::string& path, const std::function<void(std::FILE*)>& write) {
  const fs::path target = write_target(path);
  Temporary temporary(target);
  write(temporary.file());
  if (!temporary.close()) throw InputError(path, "write failed (disk full?)");
  hold_before_rename_for_tests();
  if (!temporary.rename_to(target)) throw InputError(path, std::string("cannot be written: ") + std::strerror(errno));
}

void write_file_atomically(const std::string& path, const std::string& text) {
  write_atomically(path, [&](std::FILE* f) { std::fwrite(text.data(), 1, text.size(), f); });
}

void OutputSet::add(const std::string& path, std::function<void(std::FILE*)> write) {
  entries_.push_back({path, std::move(write)});
}

void OutputSet::add_text(const std::string& path, std::string text) {
  auto shared = std::make_shared<std::string>(std::move(text));
  add(path, [shared](std::FILE* f) { std::fwrite(shared->data(), 1, shared->size(), f); });
}

void OutputSet::commit() {
  std::vector<std::unique_ptr<Temporary>> temporaries;
  std::vector<fs::path> targets;
  for (const Entry& e : entries_) {
    targets.push_back(write_target(e.path));
    temporaries.push_back(std::make_unique<Temporary>(targets.back()));
    e.write(temporaries.back()->file());
    if (!temporaries.back()->close()) throw InputError(e.path, "write failed (disk full?)");
    if (temporaries.size() == 1 && entries_.size() > 1) hold_for_tests("FLATNAV_TEST_HOLD_WHILE_WRITING");
  }
  hold_before_rename_for_tests();
  std::vector<std::string> paths;
  for (const Entry& e : entries_) paths.push_back(e.path);
  rename_set(temporaries, targets, paths);
}

void remove_temporaries_on_signals() {
  for (int signal : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE}) std::signal(signal, remove_temporaries_and_reraise);
  // Past the file-size limit, a write fails with EFBIG and takes the error path (temporaries removed)
  // instead of the process dying with them.
  std::signal(SIGXFSZ, SIG_IGN);
}

}  // namespace flatnav::io
