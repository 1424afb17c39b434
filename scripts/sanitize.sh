#!/usr/bin/env bash
# The host code under AddressSanitizer + UndefinedBehaviorSanitizer (gcc), docs/testing.md.
#
#   scripts/sanitize.sh      install what is missing, configure and build build-asan/ (Debug
#                            flags -O1 -g, -fsanitize=address,undefined, UB is fatal), then run
#                            the loader, command-line and film tests under ctest
#
# The tests: scene_test spectra_test reradiation_test cli_test film_test stokes_output_test
# camera_filter_test, and every hostile_*_test and output_safety_test that exists.
# STOKES_ASAN_DIR (default build-asan); extra arguments go to ctest (e.g. -R scene).
#
# The OpenCL runtime is dlopen()ed through the ICD loader (PoCL, LLVM): it is not built with
# the sanitizers and keeps its allocations to process exit, so leak reports from inside it
# are suppressed (scripts/lsan.supp); stokes's own leaks, overflows, use-after-free
# and UB fail the test.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
# shellcheck source=scripts/common.sh
. scripts/common.sh

dir=${STOKES_ASAN_DIR:-build-asan}
jobs=$(nproc 2>/dev/null || echo 2)
install_packages "${stokes_build_packages[@]}" ninja-build

t0=$(now_s)
flags="-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
# Ninja builds the several targets below in parallel (make builds one target after another)
generator=()
[ -f "$dir/CMakeCache.txt" ] || generator=(-G Ninja)
cmake -S . -B "$dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS_DEBUG="$flags" -DCMAKE_C_FLAGS_DEBUG="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null

tests=(scene_test spectra_test reradiation_test cli_test film_test stokes_output_test camera_filter_test)
for src in tests/hostile_*_test.cpp tests/output_safety_test.cpp; do
  [ -f "$src" ] && tests+=("$(basename "$src" .cpp)")
done
# the tests and the command they run (cli_test, stokes_output_test run build-asan/stokes)
cmake --build "$dir" -j "$jobs" --target stokes "${tests[@]}"
echo "sanitizer build: $(elapsed "$t0") s"

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$here/scripts/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
t1=$(now_s)
status=0
# every case of those executables: tests/CMakeLists.txt labels each case with its executable
labels="^($(IFS='|'; echo "${tests[*]}"))\$"
log="$dir/sanitizer-tests.log"
set +e
ctest --test-dir "$dir" -j "$jobs" --output-on-failure -L "$labels" "$@" 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
set -e
# LeakSanitizer's own tracer sometimes crashes while it stops a process's threads at exit
# ("LeakSanitizer has encountered a fatal error", after the test passed; seen with PoCL's
# worker threads on a loaded machine): that is no finding, so the failed cases run once
# more; a real finding fails again.
if [ "$status" -ne 0 ] && grep -q "LeakSanitizer has encountered a fatal error" "$log"; then
  echo "sanitizers: LeakSanitizer's tracer crashed (not a finding); the failed cases once more"
  status=0
  ctest --test-dir "$dir" --output-on-failure --rerun-failed || status=$?
fi
echo "sanitizer tests (${#tests[@]} executables): $(elapsed "$t1") s; total $(elapsed "$t0") s"
exit $status
