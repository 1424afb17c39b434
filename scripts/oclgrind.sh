#!/usr/bin/env bash
# The kernel tests on Oclgrind, the OpenCL simulator that checks every memory access,
# docs/testing.md.
#
#   scripts/oclgrind.sh [quick|TEST...]
#       install oclgrind if missing, build build/ (as dev.sh), then on the Oclgrind ICD alone,
#       with its API checks and data-race plugin: render every committed scene small (8x8,
#       1 spp; the polarised, Stokes, fluorescent and 4/16-wavelength configurations among
#       them: every wavefront kernel; each again with --kernels path), then run each kernel test (default: the list below;
#       `quick`: the two that finish in about a minute, what CI runs), and report every
#       Oclgrind error, every failed test and every render that failed or dropped a sample
#
# Oclgrind is selected through the ICD loader (OCL_ICD_VENDORS = a directory holding only
# the Oclgrind .icd), so the tests' own device choice (host/device/device.cpp: first GPU,
# else first CPU; STOKES_TEST_DEVICE) finds the Oclgrind device, the only one there.
# Logs: build/oclgrind/<test>.log (Oclgrind's reports), <test>.out (the test's output),
# <test>.xml (GoogleTest results). STOKES_OCLGRIND_TIMEOUT: seconds per test (default 2400);
# STOKES_TEST_SIZE_DIVISOR: the kernel tests' sample and ray counts divided by it (default 64).
# Oclgrind reports lines of the assembled kernel source ("input.cl"): host/device/program.cpp
# inlines the #included headers with "#line N" (no file name), so a line number refers to
# the file that holds the reported kernel or to one of the headers it includes.
# Exit status 1 when Oclgrind reported an error or a test failed.
set -uo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
# shellcheck source=scripts/common.sh
. scripts/common.sh

build_dir=${STOKES_BUILD_DIR:-build}
per_test=${STOKES_OCLGRIND_TIMEOUT:-2400}
size_divisor=${STOKES_TEST_SIZE_DIVISOR:-64}
jobs=$(nproc 2>/dev/null || echo 2)
install_packages "${stokes_build_packages[@]}" oclgrind

tests=("$@")
if [ "${tests[0]:-}" = quick ]; then
  tests=(mueller_test microfacet_eval_test)
elif [ ${#tests[@]} -eq 0 ]; then
  tests=(mueller_test sampling_test bsdf_sampling_test microfacet_eval_test fluorescence_kernel_test
         traversal_test)
fi
t0=$(now_s)
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" -j "$jobs" --target stokes "${tests[@]}" >/dev/null || exit 1

icd=$(dpkg -L oclgrind 2>/dev/null | grep -m 1 'liboclgrind-rt-icd\.so$')
[ -n "$icd" ] || { echo "oclgrind: liboclgrind-rt-icd.so not found" >&2; exit 1; }
out="$build_dir/oclgrind"
mkdir -p "$out/vendors"
echo "$icd" > "$out/vendors/oclgrind.icd"
export OCL_ICD_VENDORS=$here/$out/vendors
unset OCL_ICD_FILENAMES STOKES_TEST_DEVICE
# API checks and the data-race plugin; out-of-bounds accesses are always checked. The
# uninitialised-memory plugin only with STOKES_OCLGRIND_UNINITIALIZED=1: in Oclgrind 21.10
# it stops with "OCLGRIND FATAL ERROR (Uninitialized.cpp:194) Work item needed to access
# private memory!" at the first sincos(x, &c) (kernels/mueller.h), which ends the process.
export OCLGRIND_CHECK_API=1 OCLGRIND_DATA_RACES=1
[ "${STOKES_OCLGRIND_UNINITIALIZED:-0}" = 1 ] && export OCLGRIND_UNINITIALIZED=1
# a fresh kernel cache: binaries cached for PoCL are not Oclgrind's
export XDG_CACHE_HOME=$here/$out/cache

status=0
error_pattern='^(OCLGRIND FATAL|Invalid|Uninitiali[sz]ed|Read-write|Write-write|Work-group divergence|Oclgrind - OpenCL runtime error|.*data race)'
# oclgrind_errors LOG: how many errors Oclgrind reported in LOG
oclgrind_errors() { if [ -s "$1" ]; then grep -cE "$error_pattern" "$1"; else echo 0; fi; }
# distinct_errors LOG: one line per distinct error (kind, kernel, source line), counted
distinct_errors() {
  grep -E -A 12 "$error_pattern" "$1" |
    awk '/^(OCLGRIND FATAL|Invalid|Uninit|Read-write|Write-write|Work-group|Oclgrind -|.*data race)/ { kind = $0 }
         /^\tKernel:/ { kernel = $2 }
         /^  At line|At line/ { print "      " kind " | kernel " kernel " | " $0 }' |
    sed -E 's/[[:space:]]+/ /g; s/ at (global|local|private|constant) memory address 0x[0-9a-f]+//' |
    sort | uniq -c | sort -rn | head -n 40
}

# The renders: each committed scene once as it is (its own polarisation and fluorescence),
# and the configurations the scenes alone do not reach. A render must exit 0, drop no
# sample and trace no invalid ray.
renders=()
for f in scenes/*.gltf docs/examples/*.gltf tests/data/cameras/thin_lens.gltf tests/data/cameras/orthographic.gltf; do renders+=("$(basename "$f" .gltf)|$f"); done
renders+=("glass-stokes|scenes/glass.gltf --stokes" "states-stokes-polvis|scenes/states.gltf --stokes --polvis"
          "cornell_fluorescent-stokes|scenes/cornell_fluorescent.gltf --stokes"
          "cornell-n4|scenes/cornell.gltf --wavelengths 4" "metals_glass-n16|scenes/metals_glass.gltf --wavelengths 16"
          "cornell-depth1|scenes/cornell.gltf --max-depth 1")
# ... each also through the other schedule than the device's own (Oclgrind's device is not a
# CPU, so `auto` runs the wavefront stages): the path kernel, kernels/trace.cl
for r in "${renders[@]}"; do renders+=("${r%%|*}-path|${r#*|} --kernels path"); done
mkdir -p "$out/renders"
for r in "${renders[@]}"; do
  name=${r%%|*}
  read -r -a args <<< "${r#*|}"
  log="$out/renders/$name.log"
  rm -f "$log"
  start=$(now_s)
  OCLGRIND_LOG="$here/$log" timeout -k 10 "$per_test" "$build_dir/stokes" render "${args[@]}" --res 8x8 --spp 1 \
    --quiet -o "$out/renders/$name.exr" >"$out/renders/$name.out" 2>&1
  rc=$?
  took=$(elapsed "$start")
  errors=$(oclgrind_errors "$log")
  result="exit $rc"
  if [ $rc -ne 0 ]; then status=1
  elif grep -q "with a NaN or infinite value dropped\|not traced (" "$out/renders/$name.out"; then
    result="exit 0, $(grep -o '[0-9]* samples\? with a NaN[^,]*\|[0-9]* rays\? not traced' "$out/renders/$name.out" |
      head -n 2 | tr '\n' ' ')"
    status=1
  fi
  [ "$errors" -eq 0 ] || status=1
  printf '  oclgrind render %-30s %7ss  %-40s %s Oclgrind error(s)\n' "$name" "$took" "$result" "$errors"
  [ "$errors" -eq 0 ] || distinct_errors "$log"
  [ $rc -eq 0 ] || tail -n 3 "$out/renders/$name.out" | sed 's/^/      /'
done

for t in "${tests[@]}"; do
  rm -f "$out/$t.log" "$out/$t.xml"
  start=$(now_s)
  # the statistical tests' sample and ray counts divided (tests/support/device_fixture.h);
  # the million-triangle build is the host's, its traversal the same kernel as the others'
  STOKES_TEST_SIZE_DIVISOR=$size_divisor OCLGRIND_LOG="$here/$out/$t.log" timeout -k 10 "$per_test" \
    stdbuf -o0 -e0 "$build_dir/tests/$t" --gtest_output="xml:$out/$t.xml" \
    --gtest_filter=-BvhBuild.OneMillionTrianglesBuildAndTraverse >"$out/$t.out" 2>&1
  rc=$?
  took=$(elapsed "$start")
  errors=$(oclgrind_errors "$out/$t.log")
  if [ -f "$out/$t.xml" ]; then
    failed=$(sed -n 's/.*<testsuites [^>]*failures="\([0-9]*\)".*/\1/p' "$out/$t.xml" | head -n 1)
    ran=$(sed -n 's/.*<testsuites tests="\([0-9]*\)".*/\1/p' "$out/$t.xml" | head -n 1)
    result="${ran:-?} tests, ${failed:-?} failed"
    [ "${failed:-1}" = 0 ] || status=1
    [ $rc -eq 0 ] || { result="$result; exit $rc after the tests"; status=1; }
  elif [ $rc -eq 124 ] || [ $rc -eq 137 ]; then
    result="timed out after ${per_test} s ($(grep -c '^\[       OK \]' "$out/$t.out") passed, $(grep -c '^\[  FAILED  \]' "$out/$t.out") failed)"
    status=1
  else
    result="exit $rc before the results were written"; status=1
  fi
  [ "$errors" -eq 0 ] || status=1
  printf '  oclgrind %-26s %7ss  %-40s %s Oclgrind error(s)\n' "$t" "$took" "$result" "$errors"
  [ "$errors" -eq 0 ] || distinct_errors "$out/$t.log"
done
echo "oclgrind: total $(elapsed "$t0") s; logs in $out/"
exit $status
