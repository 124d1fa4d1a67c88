# The study scene with an arm (docs/arm.md, "Scenes"): a wheelchair-mounted Kinova Gen3 whose base
# is 0.9 m from the object, at the height of the object's frame origin, the object in front of it
# along the base's -x axis (the study's easy placement starts the hand between the two, pointing at
# the object). Far enough that some targets the selector would choose are out of the arm's reach
# (the paper's only failures, Sec. IV-C), near enough that every placement's start is reachable.
description: "Kinova Gen3 on a wheelchair, object 0.9 m in front on a table"
object_in_base:
  position: [-0.9, 0.0, 0.0]
  orientation: [1, 0, 0, 0]
reach_min_fraction: 0.5
