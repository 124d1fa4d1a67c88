/// The body stage: the palm boxes, the fingers at rest and the grasping fingers' knuckles against
/// the object (docs/map-generation.md, "Palm and resting fingers" and "The knuckles"). None of
/// them depends on the grasp: once per pose.

#include <algorithm>
#include <string>

#include "stages.hpp"

namespace graspmap::generate::pose {

bool fixedToBase(const hand::HandModel& hand, const collision::Part& p) {
  return p.kind == collision::PartKind::Link &&
         hand.fingers[static_cast<std::size_t>(p.finger)].links[static_cast<std::size_t>(p.index)].frame < 0;
}

bool bodyStage(const EvaluatorTables& t, PoseScratch& sc, PoseState& P) {
  const hand::HandModel& hand = t.hand;
  const Eigen::Isometry3d& T = P.hand_pose;
  PoseTrace* trace = P.trace;
  // Palm and the fingers at rest against the object (grid bounds decide where they can; exact
  // otherwise).
  if (trace) trace->palm_checked = true;
  for (std::size_t b = 0; b < hand.palm.size(); ++b) {
    const hand::Box& box = hand.palm[b];
    if (t.collider->boxHits(T * box.pose, box.half_extents)) {
      if (trace) {
        trace->collision_part = "palm[" + std::to_string(b) + "]";
        trace->rejections.push_back("palm[" + std::to_string(b) + "] meets the object, clearance " +
                                    std::to_string(t.collider->boxClearance(T * box.pose, box.half_extents)) + " m");
      }
      return false;
    }
  }
  sc.rest_parts.clear();
  for (std::size_t f = 0; f < hand.fingers.size(); ++f)
    if (!sc.in_contact[f])
      collision::placeFinger(hand, T, f, hand.fingers[f].restConfiguration(), false, sc.rest_parts);
  // The grasping fingers' links fixed to their bases (the knuckles) do not move with the joints:
  // checked here once per pose, not per contact.
  sc.finger_parts = sc.rest_parts;
  for (const int hf : t.fingers) {
    const std::size_t first = sc.finger_parts.size();
    const auto& finger = hand.fingers[static_cast<std::size_t>(hf)];
    collision::placeFinger(hand, T, static_cast<std::size_t>(hf), finger.restConfiguration(), true, sc.finger_parts);
    sc.finger_parts.erase(
        std::remove_if(sc.finger_parts.begin() + static_cast<std::ptrdiff_t>(first), sc.finger_parts.end(),
                       [&](const collision::Part& p) { return !fixedToBase(hand, p); }),
        sc.finger_parts.end());
  }
  const collision::CheckResult cr = collision::checkHand(*t.collider, sc.finger_parts, t.check_options);
  if (cr.verdict != collision::Verdict::Clear) {
    if (trace) {
      const collision::Part& bad = sc.finger_parts[static_cast<std::size_t>(cr.part)];
      trace->collision_part = bad.name(hand);
      trace->rejections.push_back(trace->collision_part + (fixedToBase(hand, bad) ? " (knuckle): " : " (at rest): ") +
                                  collision::toString(cr.verdict));
    }
    return false;
  }
  if (trace) trace->palm_clear = true;
  return true;
}

}  // namespace graspmap::generate::pose
