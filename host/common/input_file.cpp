#include "common/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <new>

#include "common/error.h"

namespace stokes {

std::string byte_limit_text(uint64_t bytes) {
  if (bytes >= (uint64_t(1) << 30) && bytes % (uint64_t(1) << 30) == 0)
    return std::to_string(bytes >> 30) + " GiB";
  if (bytes >= (uint64_t(1) << 20) && bytes % (uint64_t(1) << 20) == 0)
    return std::to_string(bytes >> 20) + " MiB";
  return std::to_string(bytes) + " bytes";
}

namespace {

std::string stat_problem(const struct stat& st, uint64_t max_bytes) {
  if (!S_ISREG(st.st_mode))
    return S_ISDIR(st.st_mode) ? "not a regular file (a directory)" : "not a regular file";
  if (st.st_size < 0 || uint64_t(st.st_size) > max_bytes)
    return "is " + std::to_string(static_cast<long long>(st.st_size)) + " bytes, more than the limit of " +
           byte_limit_text(max_bytes);
  return "";
}

std::string errno_problem(int e) {
  if (e == ENOENT || e == ENOTDIR) return "file not found";
  if (e == EACCES || e == EPERM) return "permission denied";
  return std::string("cannot open file (") + std::strerror(e) + ")";
}

// Reads into `out` (a std::string or std::vector<unsigned char>); "" or the problem.
template <class Buffer>
std::string read_into(const std::filesystem::path& path, uint64_t max_bytes, Buffer& out) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return errno_problem(errno);
  if (std::string p = stat_problem(st, max_bytes); !p.empty()) return p;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) return errno_problem(errno);
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  // The name may have been replaced between stat and open: check what was opened.
  if (::fstat(fd, &st) != 0) return std::string("cannot stat file (") + std::strerror(errno) + ")";
  if (std::string p = stat_problem(st, max_bytes); !p.empty()) return p;
  const size_t size = size_t(st.st_size);
  try {
    out.resize(size);
  } catch (const std::bad_alloc&) {
    return "out of host memory reading " + std::to_string(size) + " bytes";
  }
  size_t got = 0;
  while (got < size) {
    const ssize_t n = ::read(fd, reinterpret_cast<char*>(&out[0]) + got, size - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      return std::string("read error (") + std::strerror(errno) + ")";
    }
    if (n == 0) break;  // shrank while reading
    got += size_t(n);
  }
  out.resize(got);
  return "";
}

}  // namespace

std::string input_file_problem(const std::filesystem::path& path, uint64_t max_bytes) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return errno_problem(errno);
  return stat_problem(st, max_bytes);
}

std::string read_input_file(const std::filesystem::path& path, uint64_t max_bytes) {
  std::string out;
  if (std::string p = read_into(path, max_bytes, out); !p.empty()) throw InputError(path.string() + ": " + p);
  return out;
}

std::string read_input_file_prefix(const std::filesystem::path& path, size_t n) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) return "";
  struct stat st;
  std::string out;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
    out.resize(n);
    const ssize_t got = ::read(fd, &out[0], n);
    out.resize(got > 0 ? size_t(got) : 0);
  }
  ::close(fd);
  return out;
}

bool read_input_file(const std::filesystem::path& path, uint64_t max_bytes, std::vector<unsigned char>* out,
                     std::string* problem) {
  std::string p = read_into(path, max_bytes, *out);
  if (problem) *problem = p;
  return p.empty();
}

}  // namespace stokes

namespace stokes {

std::string printable_token(const std::string& text, size_t max_chars) {
  std::string out;
  for (size_t i = 0; i < text.size(); ++i) {
    if (out.size() >= max_chars) return out + "...";
    const unsigned char c = static_cast<unsigned char>(text[i]);
    out += (c >= 0x20 && c < 0x7f) ? char(c) : '?';
  }
  return out;
}

}  // namespace stokes
