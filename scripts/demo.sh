#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to the main job on the bundled default object:
# installs what is missing, configures, builds, then runs the pipeline on the YCB mug.
# Map generation is not built yet (issue: map generation); until it is, the demo runs what
# exists - the object model and the hand model with its fingertip workspaces - and never
# writes a fake map.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${GRASPMAP_BUILD_DIR:-$root/build}"
out="${GRASPMAP_DEMO_OUT:-$root/demo-output}"
GRASPMAP_NINJA_TARGETS=graspmap "$root/scripts/setup.sh"
gm="$build/apps/graspmap"
mkdir -p "$out"
echo "== object model of the bundled YCB mug (meshes/025_mug.ply)"
"$gm" object info "$root/meshes/025_mug.ply"
echo
echo "== hand model (config/hands/dlr_hit_ii.yaml)"
"$gm" hand info "$root/config/hands/dlr_hit_ii.yaml"
echo
echo "== fingertip workspaces as OctoMap files (view with octovis)"
"$gm" hand workspace "$root/config/hands/dlr_hit_ii.yaml" -o "$out/workspaces"
