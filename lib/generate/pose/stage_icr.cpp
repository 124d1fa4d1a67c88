/// The ICR stage and the record: q_goal of the accepted prototype, the reachable independent
/// contact regions around it (docs/map-generation.md, "Reachable ICR"), the pose's record.

#include <algorithm>
#include <functional>

#include "graspmap/grasp/icr.hpp"
#include "stages.hpp"

namespace graspmap::generate::pose {

namespace {

/// Each grasping finger's q_goal into sc.q_all (the others rest), and into the trace with its IK
/// residual.
void placeGoal(const EvaluatorTables& t, PoseScratch& sc, const PoseState& P, const grasp::PrototypeResult& proto) {
  for (auto& q : sc.q_all) q.resize(0);  // fingers not taking part: rest configuration
  for (std::size_t f = 0; f < t.finger_count; ++f) {
    const Eigen::VectorXd& q = sc.take_q[f][proto.contacts[f]];
    sc.q_all[static_cast<std::size_t>(t.fingers[f])] = q;
    if (P.trace) {
      P.trace->ik.push_back(hand::IkStatus::Converged);
      P.trace->ik_residual.push_back(
          (hand::fingertipPosition(t.hand.fingers[static_cast<std::size_t>(t.fingers[f])], q) -
           P.to_hand * (t.tip_centres[proto.contacts[f]] - P.centre))
              .norm());
      P.trace->q.push_back(q);
    }
  }
}

/// The valid pose's record: the hand pose, epsilon, the regions' sizes, q_goal and the contacts.
void writeRecord(const EvaluatorTables& t, const PoseScratch& sc, const PoseState& P,
                 const grasp::PrototypeResult& proto, const grasp::IcrResult& icr, map::PoseRecord& rec) {
  rec = {};
  Eigen::Quaternionf qr = P.q.cast<float>();
  if (qr.w() < 0) qr.coeffs() = -qr.coeffs();
  rec.orientation = qr;
  rec.position = P.centre.cast<float>();
  rec.epsilon = static_cast<float>(proto.epsilon);
  for (std::size_t f = 0; f < t.finger_count; ++f) {
    rec.ricr_samples.push_back(static_cast<std::uint32_t>(icr.regions[f].size()));
    rec.ricr_area.push_back(static_cast<float>(icr.areas[f]));
    const Eigen::VectorXd& q = sc.q_all[static_cast<std::size_t>(t.fingers[f])];
    for (int k = 0; k < q.size(); ++k) rec.q_goal.push_back(static_cast<float>(q[k]));
    rec.contacts.push_back(proto.contacts[f]);
  }
  for (std::size_t f = 0; f < t.finger_count; ++f)
    rec.region.insert(rec.region.end(), icr.regions[f].begin(), icr.regions[f].end());
}

}  // namespace

PoseStatus icrStage(const EvaluatorTables& t, PoseScratch& sc, PoseState& P, const grasp::PrototypeResult& proto,
                    map::PoseRecord* record, bool report_parts) {
  const hand::HandModel& hand = t.hand;
  PoseTrace* trace = P.trace;
  placeGoal(t, sc, P, proto);
  if (trace) {
    trace->collision_checked = true;
    trace->collision = {};
  }
  if (trace && report_parts)
    trace->parts = collision::reportHand(
        *t.collider, hand, collision::placeHand(hand, P.hand_pose, sc.q_all, sc.in_contact), t.check_options);
  // The reachable ICR around the prototype, grown on the dense region surface (whose first samples
  // are the object's, so the prototype's contacts keep their indices) over the samples each finger
  // reaches (its fingertip centre in Phi, the fingertip clear of the object) and can take (IK, the
  // phalanges clear of the object): a region holds no contact its finger cannot take. The object's
  // samples answer from the take stage's cache (reached: a candidate); the dense ones are decided
  // here by the same tests. Asked only for the samples that pass the wrench test (few).
  const std::size_t coarse = t.tip_centres.size();
  for (std::size_t f = 0; f < t.finger_count; ++f) {
    std::fill(sc.allowed[f].begin(), sc.allowed[f].end(), 0);
    for (auto smp : sc.candidates[f]) sc.allowed[f][smp] = 1;
  }
  P.trace = nullptr;  // these takeability tests are not part of the search's story
  hand::IkResult ik;
  const std::function<bool(std::size_t, std::uint32_t)> take = [&](std::size_t f, std::uint32_t smp) {
    if (smp < coarse) return sc.allowed[f][smp] && takeable(t, sc, P, f, smp);
    if (!t.region_tip_clear[smp]) return false;
    const Eigen::Vector3d& tip = t.region_tip_centres[smp];
    if (!t.workspaces[f].contains(P.to_hand * (tip - P.centre))) return false;
    return takeAt(t, sc, P, f, tip, ik, nullptr).outcome == TakeVerdict::Clear;
  };
  const grasp::IcrResult icr =
      grasp::computeIcr(t.region_problem, proto.contacts, {t.options.quality_fraction, t.contact}, nullptr, &take);
  P.trace = trace;
  if (!icr.ok) return PoseStatus::IcrFailed;
  if (trace) {
    for (std::size_t f = 0; f < t.finger_count; ++f) {
      trace->icr_samples.push_back(icr.regions[f].size());
      trace->icr_regions.push_back(icr.regions[f]);
      trace->icr_area.push_back(icr.areas[f]);
    }
  }
  if (record) writeRecord(t, sc, P, proto, icr, *record);
  return PoseStatus::Valid;
}

}  // namespace graspmap::generate::pose
