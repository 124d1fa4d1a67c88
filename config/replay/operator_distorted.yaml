# The simulated operator of docs/runtime.md approaching from the side with the distorted mapping.
start:
  position: [0.15, 0.26, 0.0]
  orientation: [0.70710678, 0.0, -0.70710678, 0.0]
condition: trigger-when-near
mapping: distorted
zones: {d1: 0.10, d2: 0.03, d3: 0.12}
operator: {v_max: 0.05, slow_radius: 0.08, delay: 0.3, noise: 0.3, seed: 7}
