#!/usr/bin/env bash
# mpirun -np 2 graspmap generate must write the single-run map, byte for byte (the golden box map).
set -euo pipefail
bin="$1"; src="$2"; mpirun="$3"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
"$mpirun" --allow-run-as-root --oversubscribe -np 2 "$bin" generate --object "$src/meshes/box_60mm.obj" \
  --hand "$src/config/hands/dlr_hit_ii.yaml" --config "$src/config/generate.yaml" --sigma 0.03 --orientations 24 \
  -q -o "$tmp/mpi.gmap"
cmp "$tmp/mpi.gmap" "$src/maps/box_60mm_coarse.gmap"
"$bin" diff "$tmp/mpi.gmap" "$src/maps/box_60mm_coarse.gmap"
echo "MPI map identical to the single-run golden map"
