#!/usr/bin/env bash
# Installs the build tree into a temporary prefix and builds a small consumer project with
# find_package(graspmap): the exported targets and the package config must work.
set -euo pipefail
build="$1"; src="$2"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
cmake -S "$src/tests/cmake/consumer" -B "$tmp/b" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null 2>"$tmp/err" || { cat "$tmp/err"; exit 1; }
ninja -C "$tmp/b" >/dev/null
out="$("$tmp/b/c")"
[ "$out" = "6" ] || { echo "consumer printed '$out', expected 6"; exit 1; }
echo "package config OK"
