#!/usr/bin/env bash
# Installs graspmap's build dependencies (Debian 12 packages) when missing, then configures and
# builds into ${GRASPMAP_BUILD_DIR:-build} with Ninja (and ccache when present).
# GRASPMAP_WITH_BROWSER=1 adds Chromium (headless, for the viewer's test).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${GRASPMAP_BUILD_DIR:-$root/build}"

packages=(build-essential cmake ninja-build ccache pkg-config
  libeigen3-dev libpcl-dev libcgal-dev libassimp-dev libnlopt-cxx-dev liboctomap-dev libqhull-dev
  libtbb-dev libyaml-cpp-dev libcli11-dev libspdlog-dev libgtest-dev libgmock-dev libbenchmark-dev
  libxxhash-dev libfcl-dev openmpi-bin libopenmpi-dev
  libhdf5-dev python3-h5py python3-numpy python3-pytest pybind11-dev python3-dev libjs-three liburdfdom-dev
  libmujoco-dev python3-venv python3-build)
# The viewer's browser test (tests/python/test_viewer.py) needs Chromium: scripts/test.sh asks for it.
if [ "${GRASPMAP_WITH_BROWSER:-0}" = 1 ]; then
  packages+=(chromium)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${#missing[@]} missing package(s): ${missing[*]}" >&2
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release ${GRASPMAP_CMAKE_ARGS:-} >/dev/null
ninja -C "$build" ${GRASPMAP_NINJA_TARGETS:-}
