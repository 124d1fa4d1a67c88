#!/usr/bin/env bash
# The fuzz corpus under AddressSanitizer + UndefinedBehaviorSanitizer (with float-cast-overflow), the
# CI step after scripts/test.sh (.ci/run). Configures the `asan` preset into
# ${GRASPMAP_ASAN_BUILD_DIR:-build-asan}, builds only what the `fuzz` ctest label needs (fuzz_test,
# which pulls in the instrumented libraries, `graspmap` and `graspmap-full` for the CLI targets; not
# the other test programs) and runs `ctest -L fuzz`. Any sanitizer report fails: it aborts the
# process (a failing case or test), and a report that reached a log without failing a test fails
# the step here. Times and findings: docs/sanitizers.md, docs/robustness.md.
# The build dependencies must be installed (scripts/setup.sh, which scripts/test.sh runs). Extra
# arguments go to ctest (e.g. -R FuzzCli).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${GRASPMAP_ASAN_BUILD_DIR:-$root/build-asan}"
jobs="$(nproc)"

# shellcheck source=scripts/sanitizer-env.sh
. "$root/scripts/sanitizer-env.sh"

cd "$root"
start=$(date +%s)
cmake --preset asan -B "$build" ${GRASPMAP_CMAKE_ARGS:-} >/dev/null
# fuzz_test depends on graspmap, which depends on graspmap_full (apps/CMakeLists.txt): one target.
ninja -C "$build" -j "$jobs" fuzz_test
built=$(date +%s)
echo "fuzz-asan: configured and built fuzz_test, graspmap, graspmap-full in $((built - start)) s"

cd "$build"
# (The listing is captured first: `grep -q` would close the pipe early, and pipefail fail on it.)
listed="$(ctest -N -L fuzz)"
if ! grep -q 'Test *#' <<<"$listed"; then
  echo "fuzz-asan: error: no test carries the fuzz label in $build" >&2
  exit 1
fi
ctest --output-on-failure -j "$jobs" -L fuzz "$@"
# Belt and braces: every report aborts (halt_on_error, -fno-sanitize-recover), so a report that
# shows up in the log of a passing test means the options above were lost on the way.
log="$build/Testing/Temporary/LastTest.log"
if [ -f "$log" ] && grep -E -n 'ERROR: (Address|Leak)Sanitizer|runtime error:|SUMMARY: (Address|Leak|UndefinedBehavior)Sanitizer' "$log"; then
  echo "fuzz-asan: error: a sanitizer report in $log" >&2
  exit 1
fi
echo "fuzz-asan: the fuzz label passed under ASan + UBSan in $(($(date +%s) - built)) s"
