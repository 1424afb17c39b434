#include "cli/outputs.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include "common/error.h"
#include "film/atomic_file.h"

namespace stokes::cli {
namespace {

namespace fs = std::filesystem;

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ea, eb;
  const bool a_exists = fs::exists(a, ea), b_exists = fs::exists(b, eb);
  if (a_exists && b_exists) {
    std::error_code ec;
    const bool eq = fs::equivalent(a, b, ec);
    if (!ec) return eq;
  } else if (a_exists != b_exists) {
    return false;  // one is there, the other not: not the same file now
  }
  std::error_code ca, cb;
  const fs::path aa = fs::absolute(a, ca).lexically_normal(), ab = fs::absolute(b, cb).lexically_normal();
  if (ca || cb) return a.lexically_normal() == b.lexically_normal();
  const fs::path wa = fs::weakly_canonical(aa, ca), wb = fs::weakly_canonical(ab, cb);
  return ca || cb ? aa == ab : wa == wb;
}

}  // namespace

void check_outputs(const std::vector<fs::path>& inputs, const std::vector<fs::path>& outputs) {
  for (size_t o = 0; o < outputs.size(); ++o) {
    for (const fs::path& in : inputs)
      if (same_file(outputs[o], in))
        throw UsageError("the output " + outputs[o].string() + " is the same file as the input " + in.string() +
                         ": writing it would destroy the input (choose another output name)");
    for (size_t p = 0; p < o; ++p)
      if (same_file(outputs[o], outputs[p]))
        throw UsageError("the outputs " + outputs[p].string() + " and " + outputs[o].string() +
                         " are the same file");
  }
  for (const fs::path& out : outputs) check_output_writable(out);
}

bool close_stdout(std::string* why) {
  errno = 0;
  const bool flushed = std::fflush(stdout) == 0;
  const int flush_errno = errno;
  const bool had_error = std::ferror(stdout) != 0;
  errno = 0;
  const bool closed = std::fclose(stdout) == 0;
  const int close_errno = errno;
  if (flushed && !had_error && closed) return true;
  const int err = !flushed ? flush_errno : (!closed ? close_errno : 0);
  *why = err ? std::strerror(err) : std::string("a write failed");
  return false;
}

}  // namespace stokes::cli
