#!/usr/bin/env bash
# The test command of the README and of CI: installs the dependencies, checks formatting, builds (Release),
# and runs the whole test suite with ctest. `scripts/test.sh --sanitize` runs it under ASan + UBSan instead.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mode="${1:-}"
"$root/scripts/install-deps.sh"
"$root/scripts/check-format.sh"
if [ "$mode" = "--sanitize" ]; then
  build="${UMBRA_BUILD_DIR:-$root/build-asan}"
  "$root/scripts/build.sh" --sanitize
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp"
else
  build="${UMBRA_BUILD_DIR:-$root/build}"
  "$root/scripts/build.sh"
fi
cd "$build"
ctest --output-on-failure -j "$(nproc)" --timeout 600
