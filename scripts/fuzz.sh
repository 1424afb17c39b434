#!/usr/bin/env bash
# The fuzz targets of tests/fuzz (libFuzzer + ASan + UBSan, clang), docs/testing.md.
#
#   scripts/fuzz.sh [SECONDS]   install clang if missing, configure and build build-fuzz/,
#                               replay every tests/fuzz/regressions/<target>/ input, then
#                               fuzz each target for SECONDS (default 60) from its seeds
#
# Environment: STOKES_FUZZ_TARGETS="fuzz_gltf fuzz_reradiation" picks targets (default all);
# STOKES_FUZZ_REPLAY_ONLY=1 stops after the replay; STOKES_FUZZ_DIR (default build-fuzz);
# STOKES_FUZZ_KEEP_GOING=1 goes on fuzzing after a finding (libFuzzer -fork=1 with
# -ignore_crashes/-ignore_timeouts/-ignore_ooms), for the long runs that collect several.
# A finding is any crash, sanitizer report, non-stokes exception, leak, input slower than
# -timeout=10 s or memory above -rss_limit_mb=2048. Findings are kept in
# build-fuzz/findings/ (the input, and a .log with the report); the exit status is 1 when
# there is one. New corpus units go to build-fuzz/corpus/<target>/, never into git.
set -uo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
# shellcheck source=scripts/common.sh
. scripts/common.sh

seconds=${1:-60}
dir=${STOKES_FUZZ_DIR:-build-fuzz}
timeout_s=10
rss_mb=2048
jobs=$(nproc 2>/dev/null || echo 2)

install_packages "${stokes_build_packages[@]}" clang-15 llvm-15 libclang-common-15-dev
# Debian 13 and later split the fuzzer runtime off into libclang-rt-<N>-dev.
if apt-cache policy libclang-rt-15-dev 2>/dev/null | grep -q 'Candidate: [0-9]'; then
  install_packages libclang-rt-15-dev
fi
symbolizer=$(command -v llvm-symbolizer-15 || command -v /usr/lib/llvm-15/bin/llvm-symbolizer ||
             command -v llvm-symbolizer || true)
export ASAN_SYMBOLIZER_PATH=$symbolizer UBSAN_SYMBOLIZER_PATH=$symbolizer
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

t0=$(now_s)
if [ ! -f "$dir/CMakeCache.txt" ]; then
  CC=clang-15 CXX=clang++-15 cmake -S . -B "$dir" -DSTOKES_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DBUILD_TESTING=OFF >/dev/null || exit 1
fi
cmake --build "$dir" -j "$jobs" >"$dir/build.log" 2>&1 || { tail -n 40 "$dir/build.log"; exit 1; }
echo "fuzz build: $(elapsed "$t0") s"

targets=${STOKES_FUZZ_TARGETS:-$(cd tests/fuzz && ls fuzz_*.cpp | sed 's/\.cpp$//' | tr '\n' ' ')}
findings="$dir/findings"
mkdir -p "$findings" "$dir/tmp"
# The scratch directories of the targets ($TMPDIR/stokes-fuzz-<pid>) and the FIFO that the
# regression input spectrum_file_fifo.json names (created here, never opened for writing).
export TMPDIR=$here/$dir/tmp
rm -f "$TMPDIR/stokes-fuzz-regression.fifo"
mkfifo "$TMPDIR/stokes-fuzz-regression.fifo"

status=0
summary=()
flags=(-timeout=$timeout_s -rss_limit_mb=$rss_mb)

# ---- replay: every regression input once --------------------------------------------------
for t in $targets; do
  for input in tests/fuzz/regressions/"$t"/*; do
    [ -f "$input" ] || continue
    name=$(basename "$input")
    log="$findings/regression-$t-$name.log"
    start=$(now_s)
    # the outer timeout catches what libFuzzer's own does not (a process stuck in a syscall)
    timeout -k 5 $((timeout_s * 6)) "$dir/fuzz/$t" "${flags[@]}" "$input" >"$log" 2>&1
    rc=$?
    took=$(elapsed "$start")
    ms=$(sed -n 's/^Executed .* in \([0-9]*\) ms$/\1/p' "$log" | tail -n 1)
    if [ $rc -eq 0 ] && [ -n "$ms" ] && [ "$ms" -le $((timeout_s * 1000)) ]; then
      result="ok"
      rm -f "$log"
    else
      if [ $rc -eq 0 ]; then result="slow (${ms:-?} ms > ${timeout_s} s)"
      elif [ $rc -ge 124 ] && [ $rc -le 137 ]; then result="hung (killed after ${took} s)"
      else result=$(grep -m 1 -E 'ERROR: |runtime error|stokes fuzz:' "$log" | sed 's/^==[0-9]*==//' | cut -c 1-110)
        [ -n "$result" ] || result="exit $rc"
      fi
      cp "$input" "$findings/regression-$t-$name"
      status=1
    fi
    printf '  replay %-17s %-38s %6ss  %s\n' "$t" "$name" "$took" "$result"
  done
done
[ "${STOKES_FUZZ_REPLAY_ONLY:-0}" = 1 ] && { echo "fuzz: replay only, total $(elapsed "$t0") s"; exit $status; }

# ---- fuzz each target for $seconds ---------------------------------------------------------
for t in $targets; do
  work="$dir/corpus/$t"
  mkdir -p "$work"
  log="$dir/fuzz-$t.log"
  start=$(now_s)
  crashes_before=$(ls "$findings" 2>/dev/null | grep -c "^$t-\(crash\|timeout\|oom\|leak\|slow-unit\)-" || true)
  max_len=16384
  [ "$t" = fuzz_gltf ] && max_len=65536
  more=()
  [ "${STOKES_FUZZ_KEEP_GOING:-0}" = 1 ] &&
    more=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
  timeout -k 10 $((seconds + 120)) "$dir/fuzz/$t" "${flags[@]}" "${more[@]}" -max_total_time="$seconds" \
    -max_len=$max_len -dict="tests/fuzz/dict/$t.dict" -artifact_prefix="$findings/$t-" \
    -print_final_stats=1 "$work" "tests/fuzz/corpus/$t" >"$log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  # -fork mode prints no final stats: its last status line has the executions
  [ -n "$execs" ] || execs=$(grep -oE '^#[0-9]+' "$log" | tail -n 1 | tr -d '#')
  crashes=$(ls "$findings" 2>/dev/null | grep -c "^$t-\(crash\|timeout\|oom\|leak\|slow-unit\)-" || true)
  if [ $rc -eq 0 ] && [ "$crashes" -eq "${crashes_before:-0}" ]; then
    result="no finding"
  else
    status=1
    result=$(grep -m 1 -E 'ERROR: |runtime error|stokes fuzz:' "$log" | sed 's/^==[0-9]*==//' | cut -c 1-100)
    [ -n "$result" ] || result="exit $rc"
    cp "$log" "$findings/$t-fuzz.log"
  fi
  summary+=("$(printf '  fuzz   %-17s %8s execs in %6ss  %s' "$t" "${execs:-?}" "$(elapsed "$start")" "$result")")
  printf '%s\n' "${summary[-1]}"
done
echo "fuzz: total $(elapsed "$t0") s; findings (if any) in $dir/findings/"
exit $status
