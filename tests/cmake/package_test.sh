#!/usr/bin/env bash
# Installs the build tree into a temporary prefix and builds two consumer projects:
# - find_package(graspmap) + graspmap::all: the whole library and its dependencies;
# - find_package(graspmap COMPONENTS fixture sim base) with every heavy dependency made unfindable
#   (CMAKE_DISABLE_FIND_PACKAGE_*): the runtime component needs Eigen and yaml-cpp only (base: the
#   old name of graspmap::core, still exported).
set -euo pipefail
build="$1"; src="$2"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
cmake -S "$src/tests/cmake/consumer" -B "$tmp/b" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null 2>"$tmp/err" || { cat "$tmp/err"; exit 1; }
ninja -C "$tmp/b" >/dev/null
out="$("$tmp/b/c")"
[ "$out" = "6" ] || { echo "the graspmap::all consumer printed '$out', expected 6"; exit 1; }
disable=()
for p in PCL CGAL assimp NLopt octomap Qhull TBB fcl MPI spdlog VTK HDF5; do disable+=("-DCMAKE_DISABLE_FIND_PACKAGE_$p=TRUE"); done
cmake -S "$src/tests/cmake/consumer_fixture" -B "$tmp/f" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" "${disable[@]}" >/dev/null 2>"$tmp/err" || { cat "$tmp/err"; exit 1; }
ninja -C "$tmp/f" >/dev/null
out="$("$tmp/f/c")"
[ "$out" = "autonomous outer" ] || { echo "fixture consumer printed '$out', expected 'autonomous outer'"; exit 1; }
# The same disabled packages make the full package fail: the test above can fail.
if cmake -S "$src/tests/cmake/consumer" -B "$tmp/n" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" "${disable[@]}" >/dev/null 2>&1; then
  echo "the graspmap::all consumer configured without PCL: the disabled-package check is not effective"; exit 1
fi
echo "package config OK (all, and fixture+sim+base without the heavy dependencies)"
