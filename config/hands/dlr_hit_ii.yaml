# DLR-HIT Hand II (Liu et al., IROS 2008), a kinematic description for graspmap.
#
# Written for this project from the published figures collected in DESIGN.md section 6:
# finger base poses as given in the public description package hithand_ros
# (hithand_description/urdf/hithand.xacro); joint ranges and phalanx lengths from the
# DLR-HIT Hand II papers. Nothing of that package's files is copied.
#
# Frames: hand base frame with z_hand from the palm towards the fingertips. Each finger:
#   base (abduction, about the base z axis, +-15 deg)
#   proximal flexion at the base rotated by rpy (pi/2, 0, 0), 0..85 deg, phalanx 55 mm along x
#   middle flexion 55 mm along the proximal x axis, 0..65 deg, phalanx 25 mm along x
#   distal flexion 25 mm further with rpy (0, 0, -pi/2), coupled 1:1 to the middle joint;
#   the distal phalanx (25 mm) continues along the distal frame's y axis to the fingertip.
# Angles in radians, lengths in metres. rpy: URDF convention R = Rz(yaw) Ry(pitch) Rx(roll).
#
# Collision model (approximations of ours, documented in docs/hand-format.md): the fingertip is a
# sphere of 10 mm radius whose centre is the end of the distal phalanx; the palm is one box; every
# phalanx is a capsule (knuckle at the finger base, proximal and middle 9 mm, distal 8.5 mm ending
# inside the fingertip sphere); the thumb's knuckle capsule reaches back to the palm's side.
# TCP: the centroid of the five finger base origins (the palm centre between the finger bases),
# rounded to the millimetre. Fingers that take no part in a grasp rest at `rest` (ring and little:
# curled, flexion joints at their upper limits).
#
# Joint torque limits (N m, the physics check's actuators; docs/physics.md "Torque limits"): no
# per-joint torque of the DLR-HIT Hand II is published that we could find. What is published is the
# fingertip force: "the fingertip force can reach 10 N" (Liu et al., "Multisensory five-finger
# dexterous hand: The DLR/HIT Hand II", IROS 2008, abstract). The limits are the torques that hold
# 10 N at the fingertip centre of the stretched finger, perpendicular to it: abduction and proximal
# flexion 10 N x (55 + 25 + 25) mm = 1.05 N m; the middle actuator, which drives the middle and the
# coupled distal joint 1:1, 10 N x (50 + 25) mm = 0.75 N m (its lever summed over both joints).
name: dlr_hit_ii
source: "DLR-HIT Hand II; finger base poses from hithand_ros hithand_description/urdf/hithand.xacro (DESIGN.md section 6)"
fingertip_radius: 0.010
tcp: [0.011, 0.006, 0.102]
palm:
  - center: [0.012, 0.0, 0.047]
    size: [0.040, 0.100, 0.090]
fingers:
  - name: thumb
    base: {xyz: [0.06217593, 0.044372912, 0.078734808], rpy: [0.22581, -1.083656, 0.411355]}
    joints:
      - {name: abduction, axis: [0, 0, 1], limits: [-0.2617993878, 0.2617993878], torque_limit: 1.05}
      - {name: proximal, origin: {rpy: [1.5707963268, 0, 0]}, axis: [0, 0, 1], limits: [0.0, 1.4835298642], torque_limit: 1.05}
      - {name: middle, origin: {xyz: [0.055, 0, 0]}, axis: [0, 0, 1], limits: [0.0, 1.1344640138], torque_limit: 0.75}
      - name: distal
        origin: {xyz: [0.025, 0, 0], rpy: [0, 0, -1.5707963268]}
        axis: [0, 0, 1]
        coupling: {joint: middle, ratio: 1.0, offset: 0.0}
    tip: [0, 0.025, 0]
    links:
      - {frame: base, from: [-0.0329, 0.0151, 0.0192], to: [0.008, 0, 0], radius: 0.009}
      - {frame: proximal, from: [0.008, 0, 0], to: [0.055, 0, 0], radius: 0.009}
      - {frame: middle, from: [0, 0, 0], to: [0.025, 0, 0], radius: 0.009}
      - {frame: distal, from: [0, 0, 0], to: [0, 0.014, 0], radius: 0.0085}
  - name: index
    base: {xyz: [-0.002529881, 0.03680013, 0.107783545], rpy: [3.054326, -1.570796, 0]}
    joints:
      - {name: abduction, axis: [0, 0, 1], limits: [-0.2617993878, 0.2617993878], torque_limit: 1.05}
      - {name: proximal, origin: {rpy: [1.5707963268, 0, 0]}, axis: [0, 0, 1], limits: [0.0, 1.4835298642], torque_limit: 1.05}
      - {name: middle, origin: {xyz: [0.055, 0, 0]}, axis: [0, 0, 1], limits: [0.0, 1.1344640138], torque_limit: 0.75}
      - name: distal
        origin: {xyz: [0.025, 0, 0], rpy: [0, 0, -1.5707963268]}
        axis: [0, 0, 1]
        coupling: {joint: middle, ratio: 1.0, offset: 0.0}
    tip: [0, 0.025, 0]
    links:
      - {frame: base, from: [-0.02, 0, 0], to: [0.008, 0, 0], radius: 0.009}
      - {frame: proximal, from: [0.008, 0, 0], to: [0.055, 0, 0], radius: 0.009}
      - {frame: middle, from: [0, 0, 0], to: [0.025, 0, 0], radius: 0.009}
      - {frame: distal, from: [0, 0, 0], to: [0, 0.014, 0], radius: 0.0085}
  - name: middle
    base: {xyz: [-0.0037, 0.01, 0.117783545], rpy: [-3.141593, -1.570796, 0]}
    joints:
      - {name: abduction, axis: [0, 0, 1], limits: [-0.2617993878, 0.2617993878], torque_limit: 1.05}
      - {name: proximal, origin: {rpy: [1.5707963268, 0, 0]}, axis: [0, 0, 1], limits: [0.0, 1.4835298642], torque_limit: 1.05}
      - {name: middle, origin: {xyz: [0.055, 0, 0]}, axis: [0, 0, 1], limits: [0.0, 1.1344640138], torque_limit: 0.75}
      - name: distal
        origin: {xyz: [0.025, 0, 0], rpy: [0, 0, -1.5707963268]}
        axis: [0, 0, 1]
        coupling: {joint: middle, ratio: 1.0, offset: 0.0}
    tip: [0, 0.025, 0]
    links:
      - {frame: base, from: [-0.02, 0, 0], to: [0.008, 0, 0], radius: 0.009}
      - {frame: proximal, from: [0.008, 0, 0], to: [0.055, 0, 0], radius: 0.009}
      - {frame: middle, from: [0, 0, 0], to: [0.025, 0, 0], radius: 0.009}
      - {frame: distal, from: [0, 0, 0], to: [0, 0.014, 0], radius: 0.0085}
  - name: ring
    base: {xyz: [0, -0.01680013, 0.11258354], rpy: [-3.054326, -1.570796, 0]}
    joints:
      - {name: abduction, axis: [0, 0, 1], limits: [-0.2617993878, 0.2617993878], torque_limit: 1.05}
      - {name: proximal, origin: {rpy: [1.5707963268, 0, 0]}, axis: [0, 0, 1], limits: [0.0, 1.4835298642], torque_limit: 1.05}
      - {name: middle, origin: {xyz: [0.055, 0, 0]}, axis: [0, 0, 1], limits: [0.0, 1.1344640138], torque_limit: 0.75}
      - name: distal
        origin: {xyz: [0.025, 0, 0], rpy: [0, 0, -1.5707963268]}
        axis: [0, 0, 1]
        coupling: {joint: middle, ratio: 1.0, offset: 0.0}
    tip: [0, 0.025, 0]
    rest: [0, 1.4835298642, 1.1344640138]
    links:
      - {frame: base, from: [-0.02, 0, 0], to: [0.008, 0, 0], radius: 0.009}
      - {frame: proximal, from: [0.008, 0, 0], to: [0.055, 0, 0], radius: 0.009}
      - {frame: middle, from: [0, 0, 0], to: [0.025, 0, 0], radius: 0.009}
      - {frame: distal, from: [0, 0, 0], to: [0, 0.014, 0], radius: 0.0085}
  - name: little
    base: {xyz: [0.000971571, -0.0433963, 0.093583545], rpy: [-2.96706, -1.570796, 0]}
    joints:
      - {name: abduction, axis: [0, 0, 1], limits: [-0.2617993878, 0.2617993878], torque_limit: 1.05}
      - {name: proximal, origin: {rpy: [1.5707963268, 0, 0]}, axis: [0, 0, 1], limits: [0.0, 1.4835298642], torque_limit: 1.05}
      - {name: middle, origin: {xyz: [0.055, 0, 0]}, axis: [0, 0, 1], limits: [0.0, 1.1344640138], torque_limit: 0.75}
      - name: distal
        origin: {xyz: [0.025, 0, 0], rpy: [0, 0, -1.5707963268]}
        axis: [0, 0, 1]
        coupling: {joint: middle, ratio: 1.0, offset: 0.0}
    tip: [0, 0.025, 0]
    rest: [0, 1.4835298642, 1.1344640138]
    links:
      - {frame: base, from: [-0.02, 0, 0], to: [0.008, 0, 0], radius: 0.009}
      - {frame: proximal, from: [0.008, 0, 0], to: [0.055, 0, 0], radius: 0.009}
      - {frame: middle, from: [0, 0, 0], to: [0.025, 0, 0], radius: 0.009}
      - {frame: distal, from: [0, 0, 0], to: [0, 0.014, 0], radius: 0.0085}
