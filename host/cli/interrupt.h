#pragma once
// Signals and the output files of `stokes`.
//
// From install_signal_handlers() on (main(), before any command runs), SIGINT, SIGTERM and
// SIGHUP remove every temporary output file in progress (remove_temporaries_in_progress(),
// film/atomic_file.h) and end the process by the same signal, with its default disposition
// (a shell shows status 128 + N: 130, 143, 129). SIGHUP ignored when stokes started (nohup)
// stays ignored; SIGINT and SIGTERM are handled even if they were ignored (a script's
// background job starts with SIGINT ignored, and `kill -INT` still stops its render and
// keeps it).
//
// While a KeepRenderOnSigint is alive (the rendering and writing of `stokes render`), the
// first SIGINT only asks to stop: sigint_requested() turns true and the render finishes its
// current pass and writes what it has. A second SIGINT, SIGTERM or SIGHUP still abandon the
// run as above. SIGKILL cannot be caught: the temporaries it leaves are removed by the next
// write of the same output (remove_stale_temporaries()).
//
// The handler uses only async-signal-safe calls (unlink, write, sigaction, sigprocmask,
// raise, _exit) and lock-free atomics.

namespace stokes::cli {

void install_signal_handlers();

// The first SIGINT requests a stop instead of ending the process, for the object's lifetime.
class KeepRenderOnSigint {
 public:
  KeepRenderOnSigint();
  ~KeepRenderOnSigint();
  KeepRenderOnSigint(const KeepRenderOnSigint&) = delete;
  KeepRenderOnSigint& operator=(const KeepRenderOnSigint&) = delete;
};

// Whether a SIGINT asked to stop (since the last KeepRenderOnSigint began).
bool sigint_requested();

}  // namespace stokes::cli
