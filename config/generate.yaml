# Defaults of `graspmap generate` (every key optional; command-line options override them).
# Units: metres, radians.

# Voxel edge sigma of the map grid (paper: 2 cm).
sigma: 0.02
# Hand orientations per voxel, a super-Fibonacci set on SO(3). Neighbouring orientations differ
# by at most: 517 -> 30 deg, 964 -> 25 deg, 1643 -> 20 deg (docs/map-generation.md).
orientations: 1643
# Coulomb friction coefficient and friction cone edges of the contact model.
mu: 0.5
edges: 8
# q of the reachable independent contact regions: any grasp in the regions keeps q * epsilon.
quality_fraction: 0.5
# Fingers that take part in the precision grasp (names in the hand file).
fingers: [thumb, index, middle]
# Surface sample spacing of the object (m).
sample_spacing: 0.004
# Fingertip workspace voxels (m) and the collision pre-filter grid's resolution (m; collision
# decisions are exact whatever it is, a finer grid only decides more of them cheaply). Finer
# workspace voxels mean fewer candidate contacts that IK then cannot reach exactly.
workspace_resolution: 0.002
sdf_resolution: 0.004
# Prototype grasp search per pose: random draws, improvement sweeps, replacements per sweep.
prototype_tries: 16
prototype_rounds: 1
prototype_candidates: 8
# Prototype searches per pose: a contact its finger cannot take (IK fails, or the finger then
# meets the object or another finger) is removed from that finger's candidates and the search
# runs again, up to this many times.
prototype_attempts: 6
# Prototype search: fast (the randomized search above) or exhaustive (every combination of one
# takeable candidate per finger, the best kept: the oracle of the fast search; much slower).
search: fast
# Seed of every random choice (the map is a pure function of inputs, configuration and seed).
seed: 1
