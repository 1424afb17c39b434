// AtomicFile: temporary file + fsync + rename(2), with a signal-safe table of the
// temporaries in progress and the removal of stale ones.
#include "film/atomic_file.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

#include "common/error.h"

namespace stokes {

namespace {

std::string errno_text(int err) { return std::strerror(err); }

const char* const kTempTag = ".stokes-tmp.";

// The temporaries in progress: a fixed table a signal handler can walk. A slot is free (0),
// being filled (1) or holds the path of a temporary that may exist (2). The handler may run
// on any thread (OpenCL and OpenEXR have their own), hence atomics, lock-free so that they
// are async-signal-safe.
constexpr int kSlots = 16;
constexpr size_t kSlotPath = 4096;
struct TempSlot {
  std::atomic<int> state{0};
  char path[kSlotPath];
};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs lock-free atomics");
TempSlot g_slots[kSlots];

int claim_slot(const std::filesystem::path& path) {
  const std::string& s = path.native();
  if (s.size() >= kSlotPath) return -2;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_slots[i].state.compare_exchange_strong(expected, 1)) {
      std::memcpy(g_slots[i].path, s.c_str(), s.size() + 1);
      g_slots[i].state.store(2);
      return i;
    }
  }
  return -1;
}

void release_slot(int slot) {
  if (slot >= 0) g_slots[slot].state.store(0);
}

bool registered(const std::string& path) {
  for (const TempSlot& s : g_slots)
    if (s.state.load() == 2 && path == s.path) return true;
  return false;
}

// "<pid>" or "<pid>.<n>", digits only; the pid, or -1.
long parse_temp_suffix(const char* s) {
  long pid = 0;
  const char* p = s;
  for (; *p >= '0' && *p <= '9'; ++p) {
    pid = pid * 10 + (*p - '0');
    if (pid > 0x7fffffffL) return -1;
  }
  if (p == s || pid <= 0) return -1;
  if (*p == '.') {
    const char* q = ++p;
    while (*p >= '0' && *p <= '9') ++p;
    if (p == q) return -1;
  }
  return *p ? -1 : pid;
}

}  // namespace

int remove_temporaries_in_progress() noexcept {
  int removed = 0;
  for (TempSlot& s : g_slots)
    if (s.state.load() == 2 && ::unlink(s.path) == 0) ++removed;
  return removed;
}

void remove_stale_temporaries(const std::filesystem::path& target) noexcept {
  try {
    const std::filesystem::path dir = target.parent_path().empty() ? std::filesystem::path(".") : target.parent_path();
    const std::string prefix = "." + target.filename().string() + kTempTag;
    DIR* d = ::opendir(dir.c_str());
    if (!d) return;
    while (const dirent* e = ::readdir(d)) {
      if (std::strncmp(e->d_name, prefix.c_str(), prefix.size()) != 0) continue;
      const long pid = parse_temp_suffix(e->d_name + prefix.size());
      if (pid < 0) continue;
      const std::string path = (dir / e->d_name).string();
      if (pid == long(::getpid())) {
        if (registered(path)) continue;  // ours, in progress
      } else if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) {
        continue;  // its process is still there (or cannot be asked): not stale
      }
      struct stat st;
      if (::lstat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode)) ::unlink(path.c_str());
    }
    ::closedir(d);
  } catch (...) {
  }
}

void check_output_writable(const std::filesystem::path& target) {
  struct stat st;
  if (!target.empty() && ::stat(target.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode)) {
    if (::access(target.c_str(), W_OK) != 0) {
      const int err = errno;
      throw InputError("cannot write " + target.string() + ": " + errno_text(err));
    }
    return;  // written directly (a device, a FIFO): nothing to create beside it
  }
  film_detail::AtomicFile probe(target);  // creates the temporary; the destructor removes it
}

void write_file_atomically(const std::filesystem::path& path, const std::string& data) {
  film_detail::AtomicFile file(path);
  file.write(data.data(), data.size());
  file.commit();
}

}  // namespace stokes

namespace stokes::film_detail {

AtomicFile::AtomicFile(const std::filesystem::path& target) : target_(target) {
  if (target_.empty()) throw InputError("cannot write an output file with an empty name");
  const std::filesystem::path name = target_.filename();
  if (name.empty() || name == "." || name == "..")
    throw_error("the path names a directory, not a file");
  struct stat st;
  if (::stat(target_.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) throw_error("a directory of that name exists");
    if (!S_ISREG(st.st_mode)) {
      // A device or FIFO: renaming over it would replace it; write to it instead.
      fd_ = ::open(target_.c_str(), O_WRONLY | O_CLOEXEC);
      if (fd_ < 0) throw_error(errno_text(errno));
      direct_ = true;
      return;
    }
  }
  // A symbolic link to a file stays a link: the file it points to is replaced.
  real_ = target_;
  struct stat lst;
  if (::lstat(target_.c_str(), &lst) == 0 && S_ISLNK(lst.st_mode)) {
    std::error_code ec;
    std::filesystem::path resolved = std::filesystem::canonical(target_, ec);
    if (!ec) real_ = std::move(resolved);
  }
  const std::filesystem::path dir = real_.parent_path();
  const std::string shown_dir = dir.empty() ? std::string(".") : dir.string();
  remove_stale_temporaries(real_);
  const std::string base = "." + real_.filename().string() + kTempTag + std::to_string(getpid());
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::filesystem::path candidate = dir / (attempt == 0 ? base : base + "." + std::to_string(attempt));
    // Listed before it exists, so that a signal cannot come between creating and listing.
    const int slot = claim_slot(candidate);
    if (slot == -2) throw_error("the path is too long");
    if (slot < 0) throw_error("too many output files in progress at once");
    const int fd = ::open(candidate.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      fd_ = fd;
      slot_ = slot;
      temp_ = std::move(candidate);
      return;
    }
    const int err = errno;
    release_slot(slot);
    if (err != EEXIST) {
      std::error_code ec;
      if (err == ENOENT && !std::filesystem::is_directory(dir.empty() ? "." : dir, ec))
        throw_error("directory '" + shown_dir + "' does not exist");
      if (err == EACCES || err == EROFS || err == EPERM)
        throw_error("cannot create a file in directory '" + shown_dir + "': " + errno_text(err));
      throw_error(errno_text(err));
    }
  }
  throw_error("cannot find a free temporary file name");
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (!temp_.empty()) {
    ::unlink(temp_.c_str());
    temp_.clear();
  }
  release_slot(slot_);
  slot_ = -1;
}

void AtomicFile::throw_error(const std::string& reason) const {
  throw InputError("cannot write " + target_.string() + ": " + reason);
}

void AtomicFile::fail(const std::string& reason) {
  if (error_.empty()) error_ = reason.empty() ? std::string("unknown error") : reason;
}

void AtomicFile::fail_errno(const char* what) {
  const int err = errno;
  fail(std::string(what) + ": " + errno_text(err));
}

bool AtomicFile::write(const void* data, size_t size) {
  if (failed() || fd_ < 0) return false;
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd_, p, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail_errno("write failed");
      return false;
    }
    if (n == 0) {
      fail("write failed: no progress");
      return false;
    }
    p += n;
    size -= size_t(n);
    pos_ += (unsigned long long)n;
  }
  return true;
}

bool AtomicFile::seek(unsigned long long pos) {
  if (failed() || fd_ < 0) return false;
  if (::lseek(fd_, off_t(pos), SEEK_SET) == off_t(-1)) {
    fail_errno("seek failed");
    return false;
  }
  pos_ = pos;
  return true;
}

void AtomicFile::commit() {
  if (committed_) return;
  if (!failed() && !direct_ && fd_ >= 0 && ::fsync(fd_) != 0) fail_errno("fsync failed");
  if (fd_ >= 0) {
    const int rc = ::close(fd_);
    fd_ = -1;
    if (rc != 0 && !failed()) fail_errno("close failed");
  }
  if (!failed() && !direct_ && ::rename(temp_.c_str(), real_.c_str()) != 0) {
    const int err = errno;
    fail(err == EISDIR || err == ENOTEMPTY || err == EEXIST
             ? std::string("a directory of that name exists")
             : errno_text(err));
  }
  if (failed()) {
    discard();
    throw_error(error_);
  }
  committed_ = true;
  temp_.clear();
  release_slot(slot_);
  slot_ = -1;
  if (direct_) return;
  // Make the rename itself durable; failing that is no reason to report an error.
  const std::filesystem::path dir = real_.parent_path();
  const int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

}  // namespace stokes::film_detail
