# A scripted approach to the study cylinder (meshes/cylinder_study.obj, map maps/cylinder_study.gmap)
# from 0.3 m on +x, straight towards the object at 5 cm/s, trigger after 4 s.
# Frame: the map's object frame; metres, seconds; quaternion (w, x, y, z).
start:
  position: [0.3, 0.0, 0.0]
  orientation: [0.70710678, 0.0, -0.70710678, 0.0]   # z_hand along -x (towards the object)
condition: trigger-when-far      # manual | trigger-when-near | trigger-when-far
mapping: undistorted             # undistorted | distorted
zones: {d1: 0.10, d2: 0.03, d3: 0.12}   # the paper's study zones (default: from the map)
commands:                        # piecewise constant user velocity from time t (m/s)
  - {t: 0.0, v: [-0.05, 0.0, 0.0]}
  - {t: 3.0, v: [-0.02, 0.0, 0.0]}
trigger: 4.0                     # the trigger is pressed from this time on (s)
time_limit: 20
