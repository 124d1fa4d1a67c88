#!/usr/bin/env bash
# mpirun -np 2 graspmap physics must write the single run's results file and CSV, byte for byte
# (docs/physics.md, "--shard I/N and MPI ranks"), robustness included; --shard under mpirun is refused.
set -euo pipefail
bin="$1"; src="$2"; mpirun="$3"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
args=(physics "$src/maps/cylinder_study.gmap" --object "$src/meshes/cylinder_study.obj"
      --hand "$src/config/hands/dlr_hit_ii.yaml" --poses 17,835,4957,1434,5320 --mu 0.3,0.5
      --robustness --robustness-trials 2 --threads 1)
"$mpirun" --allow-run-as-root --oversubscribe -np 2 "$bin" "${args[@]}" -o "$tmp/mpi.gphys" --csv "$tmp/mpi.csv" \
  > "$tmp/mpi.out"
"$bin" "${args[@]}" -o "$tmp/one.gphys" --csv "$tmp/one.csv" --json > /dev/null
cmp "$tmp/mpi.gphys" "$tmp/one.gphys"
cmp "$tmp/mpi.csv" "$tmp/one.csv"
grep -q "physics mu 0.3  passed" "$tmp/mpi.out"
grep -q "robustness   5 poses" "$tmp/mpi.out"
if "$mpirun" --allow-run-as-root --oversubscribe -np 2 "$bin" "${args[@]}" --shard 0/2 -o "$tmp/bad.gphys" \
    2> "$tmp/bad.err"; then
  echo "--shard under mpirun was accepted"; exit 1
fi
grep -q "error: --shard and mpirun do not combine" "$tmp/bad.err"
test ! -e "$tmp/bad.gphys"
echo "MPI physics results identical to the single run's"
