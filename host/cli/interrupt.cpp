// The signal handler of `stokes` (see interrupt.h).
#include "cli/interrupt.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>

#include "film/atomic_file.h"

namespace stokes::cli {
namespace {

// The handler may run on any thread of the process (the OpenCL runtime's and OpenEXR's
// included): lock-free atomics rather than a plain volatile sig_atomic_t.
std::atomic<int> g_keep_on_sigint{0};  // a KeepRenderOnSigint is alive
std::atomic<int> g_sigints{0};         // SIGINTs received while it was
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs lock-free atomics");

void say(const char* s) {
  ssize_t ignored = ::write(STDERR_FILENO, s, std::strlen(s));
  (void)ignored;
}

const char* signal_name(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "a signal";
  }
}

extern "C" void on_signal(int sig) {
  const int saved_errno = errno;
  if (sig == SIGINT && g_keep_on_sigint.load() && g_sigints.fetch_add(1) == 0) {
    // the first Ctrl-C: finish the pass, write, exit 130
    say("\nstokes: SIGINT: finishing the pass and writing what was rendered (Ctrl-C again abandons it)\n");
    errno = saved_errno;
    return;
  }
  const int removed = remove_temporaries_in_progress();
  say("\nstokes: ");
  say(signal_name(sig));
  say(removed > 0 ? ": stopped; unfinished output files removed\n" : ": stopped\n");
  // End by the same signal, so that the parent sees how the process ended.
  struct sigaction dfl;
  std::memset(&dfl, 0, sizeof dfl);
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, sig);
  ::sigprocmask(SIG_UNBLOCK, &set, nullptr);
  ::raise(sig);
  ::_exit(128 + sig);
}

}  // namespace

void install_signal_handlers() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old;
    // nohup's SIGHUP stays ignored. SIGINT is handled even when the shell that started stokes
    // in the background ignored it: `kill -INT` is how a script stops a render and keeps it.
    if (sig == SIGHUP && ::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    // one handler at a time: a SIGTERM during the SIGINT handler waits for it
    sigaddset(&sa.sa_mask, SIGINT);
    sigaddset(&sa.sa_mask, SIGTERM);
    sigaddset(&sa.sa_mask, SIGHUP);
    sa.sa_flags = SA_RESTART;
    ::sigaction(sig, &sa, nullptr);
  }
}

KeepRenderOnSigint::KeepRenderOnSigint() {
  g_sigints.store(0);
  g_keep_on_sigint.store(1);
}

KeepRenderOnSigint::~KeepRenderOnSigint() { g_keep_on_sigint.store(0); }

bool sigint_requested() { return g_sigints.load() > 0; }

}  // namespace stokes::cli
