#!/usr/bin/env bash
# Sets everything up on a fresh Debian 12 machine and runs the whole test suite through CTest.
#   scripts/test.sh              build/ and the suite
#   scripts/test.sh --sanitize   the same built with AddressSanitizer and UndefinedBehaviorSanitizer
#                                into build-asan/: any memory error, leak or undefined behaviour
#                                fails its test
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
sanitize=0
case "${1:-}" in
  "") ;;
  --sanitize) sanitize=1 ;;
  *) echo "usage: scripts/test.sh [--sanitize]" >&2; exit 2 ;;
esac
"$root/scripts/install-deps.sh"
timeout=900
if [ $sanitize -eq 1 ]; then
  export ILME_BUILD_DIR="${ILME_BUILD_DIR:-$root/build-asan}"
  export ILME_SANITIZE=address,undefined
  # Every process the tests start (ilme itself) reports to stderr and fails on the first error;
  # leaks of the libraries Ilme loads but does not own are in scripts/lsan.supp.
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
  timeout=2700
fi
"$root/scripts/build.sh"
build="${ILME_BUILD_DIR:-$root/build}"
cd "$build"
ctest --output-on-failure --parallel "$(nproc)" --timeout "$timeout"
