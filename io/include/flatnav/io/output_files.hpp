#pragma once
// Writing output files without ever losing data (an I/O edge of every command).
//
// The rules:
// - Every output is checked before any work starts: its folder exists and is writable; it is not an
//   existing device, FIFO, socket or directory (those are refused, never replaced or written
//   through: `--out /dev/null` is bad input); it is not one of the command's inputs (the same file by
//   device and inode, however it is spelt); no two outputs are the same path.
// - A regular file is replaced atomically: the content goes to a unique temporary in the same folder
//   (mkstemp), renamed over the path only when complete. A symlink to a regular file stays a symlink:
//   its target is replaced.
// - Temporaries are removed on every error, and on SIGINT or SIGTERM once the handlers are installed.

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace flatnav::io {

/// Decimal text of a number that reads back to the same double.
[[nodiscard]] std::string format_number(double value);

/// An output a command will write: the option that names it (for messages) and its path.
struct OutputPath {
  std::string option;
  std::string path;
};

/// The checks above, before any work. Throws InputError naming the output's option.
void check_outputs(const std::vector<OutputPath>& outputs, const std::vector<std::string>& inputs);

/// Fills a unique temporary next to `path` with `write` and renames it over `path`; InputError naming
/// `path` on failure, with no temporary left behind.
void write_atomically(const std::string& path, const std::function<void(std::FILE*)>& write);
void write_file_atomically(const std::string& path, const std::string& text);

/// Removes the regular file a write to `path` would replace (a symlink's target; the link stays), if
/// there is one: a command that produces nothing leaves no earlier output at the paths it names.
void remove_output(const std::string& path);

/// Several files that belong together (one run's report): all are written to temporaries first and
/// renamed into place only when every one is complete. A SIGINT, SIGTERM, SIGHUP, SIGQUIT or SIGPIPE
/// that comes during the renames is held until the last one is done, and then ends the process: the
/// set on disk is all old or all new. What a reader sees meanwhile: the renames take microseconds,
/// and a reader who opens the files within them can find some new and some old; so can SIGKILL or a
/// power cut there, which nothing in a process can hold back.
class OutputSet {
 public:
  void add(const std::string& path, std::function<void(std::FILE*)> write);
  void add_text(const std::string& path, std::string text);
  /// Writes them all, or none (InputError, temporaries removed).
  void commit();

 private:
  struct Entry {
    std::string path;
    std::function<void(std::FILE*)> write;
  };
  std::vector<Entry> entries_;
};

/// For tests only: with the environment variable FLATNAV_TEST_HOLD_BEFORE_RENAME naming a file,
/// write_atomically and OutputSet::commit create that file once their temporaries are complete and
/// wait (up to 60 s) before renaming them, so that a test can interrupt a write at that point. With
/// FLATNAV_TEST_HOLD_BETWEEN_RENAMES naming a file, OutputSet::commit of two or more files creates it
/// after the first rename and waits until a signal is held (or 60 s); with
/// FLATNAV_TEST_HOLD_WHILE_WRITING, once the first temporary of two or more is complete and the
/// others are not written yet.

/// Installs SIGINT, SIGTERM, SIGHUP, SIGQUIT and SIGPIPE handlers that remove the temporaries being
/// written, then end the process as the signal would, and ignores SIGXFSZ (a write past the file-size
/// limit then fails with EFBIG, an error like a full disk). Call once, from main.
void remove_temporaries_on_signals();

}  // namespace flatnav::io
