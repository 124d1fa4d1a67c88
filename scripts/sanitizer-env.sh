# Sourced by scripts/sanitize.sh and scripts/fuzz-asan.sh: the sanitizer runtime options of a run
# in build-asan (docs/sanitizers.md). Every sanitizer report aborts the process (a failing test);
# leaks are reported at exit. Leaks in uninstrumented third-party libraries are suppressed, each
# by the narrowest frame that names them, in scripts/lsan.supp (the reason beside each entry).
# fast_unwind_on_malloc=0: Debian's libraries have no frame pointers, so the fast unwinder stops
# at the first frame inside one (an assimp leak's stack then names only libassimp.so.5) and a
# suppression could only name the whole library; the slow unwinder reaches the function that
# lsan.supp names. It costs time where allocations are many: Fuzz.HandYaml (yaml-cpp) took
# 139-148 s with it and 26 s without, the fuzz label 365-383 s against 211 s (docs/sanitizers.md).
_graspmap_scripts="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:fast_unwind_on_malloc=0${GRASPMAP_ASAN_OPTIONS:+:$GRASPMAP_ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$_graspmap_scripts/lsan.supp:print_suppressions=0"
unset _graspmap_scripts
