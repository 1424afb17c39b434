// The output files of `stokes`: no input overwritten, unwritable outputs found before any
// work, every write to a file or to standard output checked, and signals that neither lose
// a finished render nor leave temporary files behind. The real binary (STOKES_CLI_PATH),
// run through a shell or fork/exec, with real signals.
//
// The signal tests find their moment without sleeping on guesses: "rendering" is the
// progress bar on a pseudo-terminal (drawn after every pass); "writing" is the first
// modification of the EXR's hidden temporary, seen through inotify, after which the child
// is stopped (SIGSTOP) so the signal certainly lands while the temporary exists, then sent
// the signal and continued.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfIntAttribute.h>
#include <ImfStringAttribute.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/run_command.h"

namespace stokes {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

const fs::path kCliData = fs::path(STOKES_TEST_DATA_DIR) / "cli";
const fs::path kLit = kCliData / "lit.gltf";

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
std::string quote(const fs::path& p) { return quote(p.string()); }
bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    static std::atomic<int> counter{0};
    path_ = fs::temp_directory_path() /
            ("stokes-output-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" + tag);
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Every entry of `dir`, hidden ones included, sorted, joined by ", "; "(nothing)" if none.
std::string entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s.empty() ? "(nothing)" : s;
}

struct Result {
  int status = -1;
  std::string out, err;
  std::string all() const { return "--- stdout:\n" + out + "--- stderr:\n" + err; }
};

// `stokes ARGS` through the shell (ARGS already quoted; may redirect stdout itself), killed
// after `limit_s` seconds when given (status 137).
Result stokes_run(const std::string& args, int limit_s = 0) {
  char err_name[] = "/tmp/stokes-output-test-err-XXXXXX";
  const int fd = mkstemp(err_name);
  if (fd >= 0) ::close(fd);
  Result r;
  const std::string limit = limit_s > 0 ? "timeout -s KILL " + std::to_string(limit_s) + " " : "";
  std::fflush(nullptr);
  FILE* p = popen((limit + quote(test::stokes_cli()) + " " + args + " 2>" + err_name).c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.err = read_file(err_name);
  ::unlink(err_name);
  return r;
}

// The hidden temporaries beside `target` (".NAME.<anything>").
std::vector<std::string> temporaries_of(const fs::path& target) {
  std::vector<std::string> found;
  const std::string prefix = "." + target.filename().string() + ".";
  for (const auto& e : fs::directory_iterator(target.parent_path()))
    if (e.path().filename().string().rfind(prefix, 0) == 0) found.push_back(e.path().filename().string());
  return found;
}

struct Exr {
  bool ok = false;
  std::string error, complete;
  long spp = -1;
};

Exr read_exr(const fs::path& p) {
  Exr e;
  try {
    Imf::InputFile in(p.c_str());
    const Imf::Header& h = in.header();
    if (auto* a = h.findTypedAttribute<Imf::IntAttribute>("stokes:samplesPerPixel")) e.spp = a->value();
    if (auto* a = h.findTypedAttribute<Imf::StringAttribute>("stokes:complete")) e.complete = a->value();
    e.ok = in.isComplete();
    if (!e.ok) e.error = "incomplete file";
  } catch (const std::exception& x) {
    e.error = x.what();
  }
  return e;
}

// ---- child processes ------------------------------------------------------------------------

// `stokes ARGS` as a child: stdout into `out_file`, stderr into a pseudo-terminal (so that
// the progress bar shows each finished pass) when `err_file` is empty, else into it.
struct Child {
  pid_t pid = -1;
  int master = -1;
  std::string err;
  ~Child() {
    if (master >= 0) ::close(master);
    if (pid > 0) {
      int st;
      if (waitpid(pid, &st, WNOHANG) == 0) {
        ::kill(pid, SIGKILL);
        waitpid(pid, &st, 0);
      }
    }
  }
};

// `ignored`: signals the child starts with ignored (as under nohup or in a script's
// background job); the others start with their default disposition.
bool spawn(const std::vector<std::string>& args, const fs::path& out_file, const fs::path& err_file, Child* c,
           const std::vector<int>& ignored = {}) {
  std::string slave;
  if (err_file.empty()) {
    c->master = posix_openpt(O_RDWR | O_NOCTTY);
    const char* name = nullptr;
    if (c->master < 0 || grantpt(c->master) != 0 || unlockpt(c->master) != 0 || !(name = ptsname(c->master)))
      return false;
    slave = name;
  }
  std::vector<std::string> argv_s = {test::stokes_cli()};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);
  c->pid = fork();
  if (c->pid < 0) return false;
  if (c->pid == 0) {
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, SIG_DFL);  // not inherited as ignored
    for (int sig : ignored) std::signal(sig, SIG_IGN);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    const int e = err_file.empty() ? ::open(slave.c_str(), O_RDWR | O_NOCTTY)
                                   : ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int o = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int n = ::open("/dev/null", O_RDONLY);
    if (e < 0 || o < 0 || n < 0) _exit(127);
    dup2(n, 0);
    dup2(o, 1);
    dup2(e, 2);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return true;
}

// Reads whatever the pty has (non-blocking); false once the child closed it.
bool read_pty(Child* c) {
  if (c->master < 0) return false;
  char buf[4096];
  for (;;) {
    pollfd p{c->master, POLLIN, 0};
    if (poll(&p, 1, 0) <= 0) return true;
    const ssize_t n = ::read(c->master, buf, sizeof buf);
    if (n > 0)
      c->err.append(buf, size_t(n));
    else if (n == 0 || errno != EINTR)
      return false;
  }
}

// Waits (reading the pty) until `done` holds or the deadline passes.
bool wait_until(Child* c, std::chrono::seconds limit, const std::function<bool()>& done) {
  const auto deadline = Clock::now() + limit;
  while (!done()) {
    if (Clock::now() > deadline) return false;
    read_pty(c);
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

bool wait_for_exit(Child* c, std::chrono::seconds limit, int* status) {
  const auto deadline = Clock::now() + limit;
  while (Clock::now() < deadline) {
    read_pty(c);
    const pid_t w = waitpid(c->pid, status, WNOHANG);
    if (w == c->pid) {
      read_pty(c);
      c->pid = -1;
      return true;
    }
    std::this_thread::sleep_for(10ms);
  }
  return false;
}

// Watches `dir` for the first write into a hidden temporary of `target` (".NAME.*").
class TempWriteWatch {
 public:
  TempWriteWatch(const fs::path& dir, const fs::path& target)
      : fd_(inotify_init1(IN_NONBLOCK | IN_CLOEXEC)), prefix_("." + target.filename().string() + ".") {
    if (fd_ >= 0) inotify_add_watch(fd_, dir.c_str(), IN_MODIFY);
  }
  ~TempWriteWatch() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool ok() const { return fd_ >= 0; }
  // The temporary's name once one was written to, else "".
  std::string poll_written() {
    alignas(inotify_event) char buf[8192];
    for (;;) {
      const ssize_t n = ::read(fd_, buf, sizeof buf);
      if (n <= 0) return "";
      for (char* p = buf; p < buf + n;) {
        const auto* ev = reinterpret_cast<const inotify_event*>(p);
        if (ev->len > 0 && std::string(ev->name).rfind(prefix_, 0) == 0) return ev->name;
        p += sizeof(inotify_event) + ev->len;
      }
    }
  }

 private:
  int fd_;
  std::string prefix_;
};

// Waits until the child writes the temporary of `target`, stops it there (SIGSTOP, until
// it is seen stopped) and checks that the temporary still exists. Its name, or "" with
// `*why` set.
std::string stop_in_write(Child* c, TempWriteWatch& watch, const fs::path& dir, std::chrono::seconds limit,
                          std::string* why) {
  std::string name;
  auto ended = [&] {
    siginfo_t info;
    info.si_pid = 0;
    return waitid(P_PID, id_t(c->pid), &info, WEXITED | WNOHANG | WNOWAIT) != 0 || info.si_pid != 0;
  };
  if (!wait_until(c, limit, [&] { return !(name = watch.poll_written()).empty() || ended(); })) {
    *why = "no write into a temporary within " + std::to_string(limit.count()) + " s";
    return "";
  }
  if (name.empty()) {
    *why = "stokes ended before writing a temporary";
    return "";
  }
  ::kill(c->pid, SIGSTOP);
  int st = 0;
  if (waitpid(c->pid, &st, WUNTRACED) != c->pid || !WIFSTOPPED(st)) {
    *why = "stokes ended instead of stopping in the write";
    return "";
  }
  if (!fs::exists(dir / name)) {
    *why = "the write of " + name + " was over before stokes could be stopped";
    return "";
  }
  return name;
}

std::string describe(int st) {
  if (WIFEXITED(st)) return "exit status " + std::to_string(WEXITSTATUS(st));
  if (WIFSIGNALED(st)) return std::string("killed by ") + strsignal(WTERMSIG(st));
  return "status " + std::to_string(st);
}

// A render big enough that writing its EXR takes a while (~10 MB of floats to compress).
std::vector<std::string> write_heavy_render(const fs::path& exr, long spp) {
  return {"render", kLit.string(), "-o", exr.string(), "--res", "512x512", "--spp", std::to_string(spp)};
}

// ---- 1. an output that is an input -----------------------------------------------------------

TEST(OutputIsInput, GlbNamedLikeTheOutputIsRefusedAndKept) {
  TempDir dir("same-scene");
  const fs::path scene = dir / "x.exr";
  fs::copy_file(fs::path(STOKES_TEST_DATA_DIR) / "scene" / "primitives.glb", scene);
  const std::string before = read_file(scene);
  const Result r = stokes_run("render " + quote(scene) + " -o " + quote(scene) + " --res 8x8 --spp 1 --quiet");
  EXPECT_EQ(r.status, 2) << r.all();
  EXPECT_TRUE(contains(r.err, "same file")) << r.all();
  EXPECT_EQ(read_file(scene), before) << "the scene was overwritten\n" << r.all();
  EXPECT_EQ(entries(dir.path()), "x.exr") << r.all();
}

TEST(OutputIsInput, ThroughAnotherNameOrAHardLink) {
  TempDir dir("same-scene-link");
  const fs::path scene = dir / "scene.exr";
  fs::copy_file(fs::path(STOKES_TEST_DATA_DIR) / "scene" / "primitives.glb", scene);
  fs::create_hard_link(scene, dir / "link.exr");
  const std::string before = read_file(scene);
  // the same path spelt differently, and a second name of the same inode
  for (const fs::path& out : {dir.path() / "." / "scene.exr", dir / "link.exr"}) {
    const Result r = stokes_run("render " + quote(scene) + " -o " + quote(out) + " --res 8x8 --spp 1 --quiet");
    EXPECT_EQ(r.status, 2) << out << "\n" << r.all();
    EXPECT_TRUE(contains(r.err, out.string()) && contains(r.err, scene.string()))
        << "the message must name both files\n" << r.all();
  }
  EXPECT_EQ(read_file(scene), before);
  EXPECT_EQ(entries(dir.path()), "link.exr, scene.exr");
}

TEST(OutputIsInput, PreviewOrPolarisationViewIsTheScene) {
  TempDir dir("same-preview");
  const fs::path glb = fs::path(STOKES_TEST_DATA_DIR) / "scene" / "primitives.glb";
  for (const char* scene_name : {"r.png", "r.dop.png", "r.aolp.png", "r.circular.png"}) {
    const fs::path scene = dir / scene_name;
    fs::copy_file(glb, scene, fs::copy_options::overwrite_existing);
    const Result r = stokes_run("render " + quote(scene) + " -o " + quote(dir / "r.exr") +
                                " --res 8x8 --spp 1 --quiet --polvis");
    EXPECT_EQ(r.status, 2) << scene_name << "\n" << r.all();
    EXPECT_TRUE(contains(r.err, "same file") && contains(r.err, scene.string())) << r.all();
    EXPECT_EQ(read_file(scene), read_file(glb)) << scene_name << " was overwritten";
    EXPECT_FALSE(fs::exists(dir / "r.exr")) << scene_name;
    fs::remove(scene);
  }
}

// A file the scene names (here its buffer, named like the preview) is an input too.
TEST(OutputIsInput, AFileTheSceneNamesIsNotOverwritten) {
  TempDir dir("same-buffer");
  std::string gltf = read_file(fs::path(STOKES_TEST_DATA_DIR) / "scene" / "external.gltf");
  const size_t at = gltf.find("external.bin");
  ASSERT_NE(at, std::string::npos);
  gltf.replace(at, std::string("external.bin").size(), "r.png");
  {
    std::ofstream(dir / "r.gltf") << gltf;
  }
  fs::copy_file(fs::path(STOKES_TEST_DATA_DIR) / "scene" / "external.bin", dir / "r.png");
  const std::string before = read_file(dir / "r.png");
  const Result r = stokes_run("render " + quote(dir / "r.gltf") + " -o " + quote(dir / "r.exr") +
                              " --res 8x8 --spp 1 --quiet");
  EXPECT_EQ(r.status, 2) << r.all();
  EXPECT_TRUE(contains(r.err, "same file") && contains(r.err, "r.png")) << r.all();
  EXPECT_EQ(read_file(dir / "r.png"), before) << "the scene's buffer was overwritten\n" << r.all();
  EXPECT_EQ(entries(dir.path()), "r.gltf, r.png") << r.all();
}

TEST(OutputIsInput, ReradiationMatrixOverItsInputOrTwoOutputsOneFile) {
  TempDir dir("same-csv");
  const fs::path csv = dir / "m.csv";
  fs::copy_file(fs::path(STOKES_SOURCE_DIR) / "data" / "fluorescence" / "bispectral_BFC450" / "CIBA12_donaldson.csv",
                csv);
  const std::string before = read_file(csv);
  Result r = stokes_run("reradiation " + quote(csv) + " --matrix " + quote(csv));
  EXPECT_EQ(r.status, 2) << r.all();
  EXPECT_TRUE(contains(r.err, "same file")) << r.all();
  EXPECT_EQ(read_file(csv), before) << "the input matrix was overwritten";
  r = stokes_run("reradiation bfc450:CIBA12 --matrix " + quote(dir / "a.csv") + " --spectra " +
                 quote(dir.path() / "." / "a.csv"));
  EXPECT_EQ(r.status, 2) << r.all();
  EXPECT_TRUE(contains(r.err, "same file")) << r.all();
  EXPECT_EQ(entries(dir.path()), "m.csv") << r.all();
}

// ---- 2. outputs that cannot be written, found before any work --------------------------------

// A directory this process cannot create files in: a read-only one of ours, or /sys for root.
fs::path unwritable_dir(const TempDir& dir) {
  fs::create_directories(dir / "ro");
  fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
  if (::access((dir / "ro").c_str(), W_OK) != 0) return dir / "ro";
  return "/sys";  // root writes anywhere else
}

TEST(OutputCheckedFirst, UnwritableDirectoryFailsBeforeRendering) {
  TempDir dir("ro-dir");
  const fs::path ro = unwritable_dir(dir);
  const fs::path exr = ro / "OUT.exr";
  // a render of hours: only a check before it answers within the time limit
  const Result r =
      stokes_run("render " + quote(kLit) + " -o " + quote(exr) + " --res 64x64 --spp 1000000 --quiet", 30);
  EXPECT_EQ(r.status, 1) << r.all();
  EXPECT_TRUE(contains(r.err, "cannot write " + exr.string())) << r.all();
  EXPECT_TRUE(contains(r.err, ro.string())) << r.all();
  EXPECT_EQ(r.out, "") << r.all();
  if (ro != "/sys") EXPECT_EQ(entries(ro), "(nothing)");
}

TEST(OutputCheckedFirst, PolarisationViewThatCannotBeWrittenFailsBeforeRendering) {
  TempDir dir("view-is-dir");
  fs::create_directories(dir / "OUT.aolp.png");
  const Result r = stokes_run("render " + quote(kLit) + " -o " + quote(dir / "OUT.exr") +
                              " --res 64x64 --spp 1000000 --quiet --polvis",
                              30);
  EXPECT_EQ(r.status, 1) << r.all();
  EXPECT_TRUE(contains(r.err, "cannot write " + (dir / "OUT.aolp.png").string())) << r.all();
  EXPECT_EQ(entries(dir.path()), "OUT.aolp.png") << "a failed render left files\n" << r.all();
}

// ---- 4. every write checked, standard output included -----------------------------------------

TEST(CheckedWrites, StandardOutputOnAFullDevice) {
  struct Case {
    const char* what;
    std::string args;
  };
  const std::vector<Case> cases = {
      {"info", "info " + quote(kLit)},
      {"reradiation spectra", "reradiation bfc450:CIBA12"},
      {"help", "--help"},
      {"render help", "render --help"},
      {"version", "--version"},
  };
  for (const Case& c : cases) {
    const Result r = stokes_run(c.args + " >/dev/full");
    EXPECT_EQ(r.status, 1) << c.what << "\n" << r.all();
    EXPECT_TRUE(contains(r.err, "stokes: error: cannot write standard output")) << c.what << "\n" << r.all();
  }
}

TEST(CheckedWrites, RenderSummaryOnAFullDevice) {
  TempDir dir("render-full");
  const Result r = stokes_run("render " + quote(kLit) + " -o " + quote(dir / "OUT.exr") +
                              " --res 8x8 --spp 1 --quiet >/dev/full");
  EXPECT_EQ(r.status, 1) << r.all();
  EXPECT_TRUE(contains(r.err, "cannot write standard output")) << r.all();
  EXPECT_EQ(entries(dir.path()), "OUT.exr, OUT.png") << "the images themselves were written";
}

TEST(CheckedWrites, ReradiationFilesOnAFullDevice) {
  for (const char* opt : {"--matrix", "--spectra"}) {
    const Result r = stokes_run(std::string("reradiation bfc450:CIBA12 ") + opt + " /dev/full");
    EXPECT_EQ(r.status, 1) << opt << "\n" << r.all();
    EXPECT_TRUE(contains(r.err, "stokes: error: cannot write /dev/full")) << opt << "\n" << r.all();
  }
}

TEST(CheckedWrites, ReradiationFilesAreWholeAndAlone) {
  TempDir dir("rerad-ok");
  const Result r = stokes_run("reradiation bfc450:CIBA12 --matrix " + quote(dir / "m.csv") + " --spectra " +
                              quote(dir / "s.csv"));
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_EQ(entries(dir.path()), "m.csv, s.csv");
  const std::string m = read_file(dir / "m.csv"), s = read_file(dir / "s.csv");
  EXPECT_TRUE(contains(m, "em_nm\\ex_nm,") && m.back() == '\n') << m.substr(0, 200);
  EXPECT_TRUE(contains(s, "lambda_nm,diagonal,absorbed,reemitted,emission,total\n") && s.back() == '\n');
}

// ---- 3. signals ------------------------------------------------------------------------------

TEST(Signals, FirstSigintDuringTheWriteLetsTheWriteComplete) {
  TempDir dir("sigint-write");
  const fs::path exr = dir / "OUT.exr";
  TempDir logs("sigint-write-logs");
  TempWriteWatch watch(dir.path(), exr);
  ASSERT_TRUE(watch.ok()) << std::strerror(errno);
  Child c;
  const long spp = 2;
  auto args = write_heavy_render(exr, spp);
  args.push_back("--quiet");
  ASSERT_TRUE(spawn(args, logs / "out.txt", logs / "err.txt", &c));
  std::string why;
  const std::string temp = stop_in_write(&c, watch, dir.path(), 90s, &why);
  ASSERT_FALSE(temp.empty()) << why << "\n" << read_file(logs / "err.txt");
  ::kill(c.pid, SIGINT);
  ::kill(c.pid, SIGCONT);
  int st = 0;
  ASSERT_TRUE(wait_for_exit(&c, 60s, &st)) << "stokes did not finish after SIGINT";
  const std::string all = "--- stdout:\n" + read_file(logs / "out.txt") + "--- stderr:\n" + read_file(logs / "err.txt");
  ASSERT_TRUE(WIFEXITED(st)) << describe(st) << " during the write of " << temp << "\n" << all;
  EXPECT_EQ(WEXITSTATUS(st), 130) << all;
  EXPECT_TRUE(contains(all, "interrupted")) << all;
  EXPECT_EQ(entries(dir.path()), "OUT.exr, OUT.png") << all;
  const Exr e = read_exr(exr);
  ASSERT_TRUE(e.ok) << e.error;
  EXPECT_EQ(e.spp, spp);
  EXPECT_EQ(e.complete, "true");
}

class FatalSignal : public ::testing::TestWithParam<int> {};

TEST_P(FatalSignal, DuringTheWriteRemovesTheTemporaryAndEndsByIt) {
  const int sig = GetParam();
  TempDir dir("sigterm-write");
  const fs::path exr = dir / "OUT.exr";
  TempDir logs("sigterm-write-logs");
  TempWriteWatch watch(dir.path(), exr);
  ASSERT_TRUE(watch.ok());
  Child c;
  auto args = write_heavy_render(exr, 1);
  args.push_back("--quiet");
  ASSERT_TRUE(spawn(args, logs / "out.txt", logs / "err.txt", &c));
  std::string why;
  const std::string temp = stop_in_write(&c, watch, dir.path(), 90s, &why);
  ASSERT_FALSE(temp.empty()) << why << "\n" << read_file(logs / "err.txt");
  const auto t0 = Clock::now();
  ::kill(c.pid, sig);
  ::kill(c.pid, SIGCONT);
  int st = 0;
  ASSERT_TRUE(wait_for_exit(&c, 30s, &st)) << "stokes did not end after " << strsignal(sig);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  const std::string all = "--- stderr:\n" + read_file(logs / "err.txt");
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == sig) << describe(st) << "\n" << all;
  EXPECT_LT(s, 5.0) << "not prompt";
  EXPECT_EQ(entries(dir.path()), "(nothing)") << strsignal(sig) << " during the write of " << temp << " left files\n" << all;
}

INSTANTIATE_TEST_SUITE_P(Signals, FatalSignal, ::testing::Values(SIGTERM, SIGHUP),
                         [](const ::testing::TestParamInfo<int>& i) { return std::string(i.param == SIGTERM ? "SIGTERM" : "SIGHUP"); });

TEST(Signals, SigtermWhileRenderingEndsPromptlyAndLeavesNothing) {
  TempDir dir("sigterm-render");
  const fs::path exr = dir / "OUT.exr";
  TempDir logs("sigterm-render-logs");
  Child c;
  ASSERT_TRUE(spawn({"render", kLit.string(), "-o", exr.string(), "--res", "16x16", "--spp", "1000000"},
                    logs / "out.txt", "", &c));
  ASSERT_TRUE(wait_until(&c, 90s, [&] { return contains(c.err, "Msamples/s"); })) << c.err;
  const auto t0 = Clock::now();
  ::kill(c.pid, SIGTERM);
  int st = 0;
  ASSERT_TRUE(wait_for_exit(&c, 30s, &st)) << c.err;
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 5.0);
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGTERM) << describe(st) << "\n" << c.err;
  EXPECT_EQ(entries(dir.path()), "(nothing)") << c.err;
}

TEST(Signals, SecondSigintDuringTheWriteRemovesTheTemporary) {
  TempDir dir("sigint2-write");
  const fs::path exr = dir / "OUT.exr";
  TempDir logs("sigint2-write-logs");
  TempWriteWatch watch(dir.path(), exr);
  ASSERT_TRUE(watch.ok());
  Child c;
  ASSERT_TRUE(spawn(write_heavy_render(exr, 1000000), logs / "out.txt", "", &c));
  // the first Ctrl-C while rendering: the render stops after the pass and is written ...
  ASSERT_TRUE(wait_until(&c, 90s, [&] { return contains(c.err, "Msamples/s"); })) << c.err;
  ::kill(c.pid, SIGINT);
  // ... and the second one comes during that write
  std::string why;
  const std::string temp = stop_in_write(&c, watch, dir.path(), 60s, &why);
  ASSERT_FALSE(temp.empty()) << why << "\n" << c.err;
  ::kill(c.pid, SIGINT);
  ::kill(c.pid, SIGCONT);
  int st = 0;
  ASSERT_TRUE(wait_for_exit(&c, 30s, &st)) << c.err;
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGINT) << describe(st) << "\n" << c.err;
  EXPECT_EQ(entries(dir.path()), "(nothing)") << "the second SIGINT during the write of " << temp
                                              << " left files\n" << c.err;
}

TEST(Signals, StartedWithSigintAndSighupIgnoredSighupStaysIgnoredAndSigintStillKeepsTheRender) {
  TempDir dir("ignored");
  const fs::path exr = dir / "OUT.exr";
  TempDir logs("ignored-logs");
  Child c;
  ASSERT_TRUE(spawn({"render", kLit.string(), "-o", exr.string(), "--res", "16x16", "--spp", "1000000"},
                    logs / "out.txt", "", &c, {SIGINT, SIGHUP}));
  ASSERT_TRUE(wait_until(&c, 90s, [&] { return contains(c.err, "Msamples/s"); })) << c.err;
  ::kill(c.pid, SIGHUP);  // nohup: ignored
  std::this_thread::sleep_for(300ms);
  int st = 0;
  ASSERT_EQ(waitpid(c.pid, &st, WNOHANG), 0) << "SIGHUP ended stokes under nohup: " << describe(st) << "\n" << c.err;
  ::kill(c.pid, SIGINT);  // `kill -INT` on a script's background job: stop and keep
  ASSERT_TRUE(wait_for_exit(&c, 30s, &st)) << c.err;
  ASSERT_TRUE(WIFEXITED(st)) << describe(st) << "\n" << c.err;
  EXPECT_EQ(WEXITSTATUS(st), 130) << c.err;
  EXPECT_EQ(entries(dir.path()), "OUT.exr, OUT.png") << c.err;
  const Exr e = read_exr(exr);
  ASSERT_TRUE(e.ok) << e.error;
  EXPECT_EQ(e.complete, "false");
}

// ---- 3b. temporaries of processes that could not clean up (SIGKILL) ------------------------------

pid_t dead_pid() {
  const pid_t p = fork();
  if (p == 0) _exit(0);
  int st;
  waitpid(p, &st, 0);
  return p;
}

void touch(const fs::path& p) { std::ofstream(p) << "partial"; }

TEST(StaleTemporaries, ThoseOfDeadProcessesAreRemovedByTheNextRender) {
  TempDir dir("stale");
  const std::string dead = std::to_string(dead_pid()), alive = std::to_string(::getpid());
  for (const std::string& n : {".OUT.exr.stokes-tmp." + dead, ".OUT.png.stokes-tmp." + dead + ".3",
                               ".OUT.exr.stokes-tmp." + alive, ".OUT.exr.stokes-tmp.x" + dead, ".other.exr.stokes-tmp." + dead})
    touch(dir / n);
  const Result r = stokes_run("render " + quote(kLit) + " -o " + quote(dir / "OUT.exr") + " --res 8x8 --spp 1 --quiet");
  ASSERT_EQ(r.status, 0) << r.all();
  // kept: a live process's, one not of the writer's form, one of another output
  EXPECT_EQ(entries(dir.path()), ".OUT.exr.stokes-tmp." + alive + ", .OUT.exr.stokes-tmp.x" + dead +
                                     ", .other.exr.stokes-tmp." + dead + ", OUT.exr, OUT.png");
}

TEST(StaleTemporaries, SigkillDuringTheWriteLeavesARecognisableTemporaryTheNextRunRemoves) {
  TempDir dir("sigkill");
  const fs::path exr = dir / "OUT.exr";
  TempDir logs("sigkill-logs");
  TempWriteWatch watch(dir.path(), exr);
  ASSERT_TRUE(watch.ok());
  Child c;
  auto args = write_heavy_render(exr, 1);
  args.push_back("--quiet");
  ASSERT_TRUE(spawn(args, logs / "out.txt", logs / "err.txt", &c));
  const pid_t pid = c.pid;
  std::string why;
  const std::string temp = stop_in_write(&c, watch, dir.path(), 90s, &why);
  ASSERT_FALSE(temp.empty()) << why;
  ::kill(c.pid, SIGKILL);
  int st = 0;
  ASSERT_TRUE(wait_for_exit(&c, 30s, &st));
  EXPECT_EQ(temp, ".OUT.exr.stokes-tmp." + std::to_string(pid));
  EXPECT_EQ(entries(dir.path()), temp) << "SIGKILL cannot be caught: the temporary stays";
  const Result r = stokes_run("render " + quote(kLit) + " -o " + quote(exr) + " --res 8x8 --spp 1 --quiet");
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_EQ(entries(dir.path()), "OUT.exr, OUT.png") << r.all();
}

}  // namespace
}  // namespace stokes
