#!/usr/bin/env bash
# Build spmhd (Release) and run the whole ctest suite. Installs the Debian packages first if missing.
#   scripts/test.sh              build/ and every test
#   scripts/test.sh --sanitize   build-sanitize/ with -DSPMHD_SANITIZE=ON (AddressSanitizer and
#                                UndefinedBehaviorSanitizer) and the tests labelled "sanitize", a fast
#                                subset (README, "Sanitizers"); any sanitizer report fails its test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
if [ "${1:-}" = "--sanitize" ]; then
  cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=Release -DSPMHD_SANITIZE=ON
  cmake --build build-sanitize -j2
  # A memory error or undefined behaviour stops the process with a report (non-zero exit). Leak
  # checking is off here: Open MPI's start-up allocations can only be suppressed with the slow
  # unwinder (10 s per process); to check one run for leaks, see README "Sanitizers".
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:strict_string_checks=1:detect_stack_use_after_return=1}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
  export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/scripts/lsan.supp:print_suppressions=0}
  export OMPI_MCA_mca_base_component_disable_dlclose=1  # keep MCA plugins mapped: reports name their frames
  ctest --test-dir build-sanitize --output-on-failure -L sanitize -j2
  exit
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2
ctest --test-dir build --output-on-failure -j2
