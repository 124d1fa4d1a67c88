#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to the main job on the bundled default object:
# installs what is missing, configures, builds, then runs the pipeline on the YCB mug.
# The demo shows the object and hand models, writes the fingertip workspaces, generates the mug's
# graspability map with config/generate.yaml, prints its statistics and writes the map's page for
# the browser (demo-output/view/index.html).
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
echo
echo "== graspability map of the mug (config/generate.yaml)"
"$gm" generate --object "$root/meshes/025_mug.ply" --hand "$root/config/hands/dlr_hit_ii.yaml" \
  --config "$root/config/generate.yaml" -o "$out/025_mug.gmap"
echo
"$gm" info "$out/025_mug.gmap"
echo
echo "== the map in the browser (open the file:// address below)"
"$gm" view "$out/025_mug.gmap" --object "$root/meshes/025_mug.ply" -o "$out/view"
