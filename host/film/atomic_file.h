#pragma once
// Output files written under a temporary name in the target's directory and renamed over
// the target once complete (AtomicFile, internal to the film module and the command line),
// and what the command line needs to keep those temporaries from being left behind.
//
// Temporary names: "<dir>/.<name>.stokes-tmp.<pid>" (".<n>" appended if that exists), so a
// temporary left by a process that could not clean up (SIGKILL, a crash, a power cut) is
// recognisable: the next AtomicFile for the same target removes those whose process is gone.
// Every temporary in progress is listed in a fixed table that remove_temporaries_in_progress()
// empties from a signal handler.
#include <cstddef>
#include <filesystem>
#include <string>

namespace stokes {

// Unlinks every temporary file an AtomicFile of this process has open. Async-signal-safe
// (unlink(2) on a fixed table, lock-free atomics); for signal handlers. Returns how many
// it removed.
int remove_temporaries_in_progress() noexcept;

// Removes "<dir>/.<name>.stokes-tmp.<pid>[.<n>]" regular files beside `target` whose
// process no longer exists (or is this one without having the file open). Errors ignored.
void remove_stale_temporaries(const std::filesystem::path& target) noexcept;

// Fails now when `target` could certainly not be written: its directory is missing or not
// writable (checked by creating and removing a temporary of the writer's naming), or a
// directory of that name exists. Removes stale temporaries of `target` on the way.
// Throws InputError "cannot write <target>: <reason>".
void check_output_writable(const std::filesystem::path& target);

// Writes `data` to `path` through an AtomicFile (every write, fsync and close checked).
// Throws InputError "cannot write <path>: <reason>".
void write_file_atomically(const std::filesystem::path& path, const std::string& data);

}  // namespace stokes

namespace stokes::film_detail {

class AtomicFile {
 public:
  // Creates the temporary (mode 0666 less the umask) after removing stale ones. A target
  // that exists and is neither a regular file nor a directory (a character device, a FIFO)
  // is written directly, without a temporary; a symbolic link to a file is kept and the
  // file it names replaced. Throws InputError "cannot write <target>:
  // <reason>".
  explicit AtomicFile(const std::filesystem::path& target);
  // Without commit(): closes and removes the temporary.
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& temp_path() const { return temp_; }

  // Sequential and positioned writing; the first failure is remembered (failed(),
  // error()) and makes every later call and commit() fail. They return false on failure.
  bool write(const void* data, size_t size);
  bool seek(unsigned long long pos);
  unsigned long long position() const { return pos_; }
  bool failed() const { return !error_.empty(); }
  const std::string& error() const { return error_; }
  // Records a failure found by the caller (e.g. an encoder's error).
  void fail(const std::string& reason);

  // fsync, close and rename over the target. Throws InputError "cannot write <target>:
  // <reason>" (with the first recorded failure, if any); the temporary is then removed.
  void commit();

  // "cannot write <target>: <reason>"
  [[noreturn]] void throw_error(const std::string& reason) const;

 private:
  void fail_errno(const char* what);
  void discard() noexcept;

  std::filesystem::path target_, real_, temp_;  // real_: target_ with a final link resolved
  int fd_ = -1;
  int slot_ = -1;        // in the table of temporaries in progress
  bool direct_ = false;  // writing the (special) target itself
  unsigned long long pos_ = 0;
  std::string error_;
  bool committed_ = false;
};

}  // namespace stokes::film_detail
