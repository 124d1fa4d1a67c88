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
# Spacing (m) of the dense surface the contact regions grow on (0: on the surface samples below).
icr_spacing: 0.001
# Fingers that take part in the precision grasp (names in the hand file).
fingers: [thumb, index, middle]
# Surface sample spacing of the object (m).
sample_spacing: 0.004
# Fingertip workspace voxels (m) and the collision pre-filter grid's resolution (m; collision
# decisions are exact whatever it is, a finer grid only decides more of them cheaply). Finer
# workspace voxels mean fewer candidate contacts that IK then cannot reach exactly.
workspace_resolution: 0.002
sdf_resolution: 0.004
# Prototype grasp search per pose, over the contacts each finger can take (docs/map-generation.md):
# after the opposition sweep (each thumb contact with the most opposed contact of every other
# finger), this many random draws, then this many coordinate-ascent sweeps, each trying for one
# finger at a time this many replacements (0: every contact of the finger).
prototype_tries: 16
prototype_rounds: 2
prototype_candidates: 0
# Prototype search: fast (the search above) or exhaustive (every combination of one
# takeable candidate per finger, the best kept: the oracle of the fast search; much slower).
search: fast
# Seed of every random choice (the map is a pure function of inputs, configuration and seed).
seed: 1
