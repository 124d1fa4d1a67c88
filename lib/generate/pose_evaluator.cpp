/// The per-pose pipeline's conductor: the evaluator's accessors and the order of the stages
/// (lib/generate/pose/stages.hpp lists them, each in a file of its own).

#include "graspmap/generate/pose_evaluator.hpp"

#include <algorithm>
#include <string>

#include "graspmap/core/error.hpp"
#include "graspmap/grasp/quality.hpp"
#include "pose/evaluator_tables.hpp"
#include "pose/pose_scratch.hpp"
#include "pose/stages.hpp"

namespace graspmap::generate {

const char* toString(PoseStatus s) noexcept {
  switch (s) {
    case PoseStatus::Valid:
      return "valid";
    case PoseStatus::Unreachable:
      return "unreachable";
    case PoseStatus::PalmCollision:
      return "palm_collision";
    case PoseStatus::IkFailed:
      return "ik_failed";
    case PoseStatus::LinkCollision:
      return "link_collision";
    case PoseStatus::NoForceClosure:
      return "no_force_closure";
    case PoseStatus::FingersCollide:
      return "fingers_collide";
    case PoseStatus::IcrFailed:
      return "icr_failed";
  }
  return "?";
}

PoseEvaluator::PoseEvaluator(const object::ObjectModel& obj, const hand::HandModel& hand, const GenerateOptions& opt)
    : impl_(std::make_unique<Impl>()) {
  pose::setUp(*impl_, obj, hand, opt);
}

PoseEvaluator::~PoseEvaluator() = default;

grasp::EnumerateCounters PoseEvaluator::searchCounters(const Scratch& scratch) const {
  return scratch.search_counters;
}

std::size_t PoseEvaluator::fingertipBlockedSamples() const {
  return static_cast<std::size_t>(std::count(impl_->tip_clear.begin(), impl_->tip_clear.end(), 0));
}

const map::GraspMap& PoseEvaluator::emptyMap() const {
  return impl_->empty_map;
}
const std::vector<std::size_t>& PoseEvaluator::nearVoxels() const {
  return impl_->near_voxels;
}
std::size_t PoseEvaluator::orientationCount() const {
  return impl_->orientations.size();
}
Eigen::Quaterniond PoseEvaluator::orientation(std::size_t i) const {
  return impl_->orientations.at(i);
}
const hand::HandModel& PoseEvaluator::hand() const {
  return impl_->hand;
}
const object::ObjectModel& PoseEvaluator::object() const {
  return *impl_->object;
}
const collision::ObjectCollider& PoseEvaluator::collider() const {
  return *impl_->collider;
}
const std::vector<int>& PoseEvaluator::fingers() const {
  return impl_->fingers;
}

std::optional<std::size_t> PoseEvaluator::findOrientation(const Eigen::Quaterniond& q, double tolerance) const {
  const Eigen::Quaterniond u = q.normalized();
  for (std::size_t i = 0; i < impl_->orientations.size(); ++i)
    if (impl_->orientations[i].angularDistance(u) <= tolerance) return i;
  return std::nullopt;
}

void PoseEvaluator::ScratchDeleter::operator()(Scratch* s) const noexcept {
  delete s;
}

PoseEvaluator::ScratchPtr PoseEvaluator::makeScratch() const {
  ScratchPtr sc(new Scratch());
  pose::initScratch(*impl_, *sc);
  return sc;
}

bool PoseEvaluator::prepareVoxel(Scratch& sc, std::size_t v) const {
  return pose::prepareVoxel(*impl_, sc, v);
}

void PoseEvaluator::preparePose(Scratch& sc, const Eigen::Vector3d& position, const Eigen::Quaterniond& q) const {
  pose::preparePose(*impl_, sc, position, q);
}

namespace pose {

PoseState beginPose(const EvaluatorTables& t, PoseScratch& sc, std::size_t oi, PoseTrace* trace, const char* caller) {
  if (!sc.prepared) throw std::logic_error(std::string("PoseEvaluator::") + caller + ": prepareVoxel first");
  if (!sc.free_pose && oi >= t.orientations.size())
    throw InputError("orientation " + std::to_string(oi) + " is outside the set of " +
                     std::to_string(t.orientations.size()));
  for (std::size_t f = 0; f < t.finger_count; ++f) {
    for (const std::uint32_t smp : sc.touched[f]) sc.take_state[f][smp] = 0;
    sc.touched[f].clear();
  }
  PoseState P;
  P.orientation = sc.free_pose ? sc.seed_orientation : oi;
  P.free = sc.free_pose;
  P.q = sc.free_pose ? sc.free_orientation : t.orientations[oi];
  const Eigen::Matrix3d R = sc.free_pose ? sc.free_orientation.toRotationMatrix() : t.rotations[oi];
  P.centre = sc.centre;
  P.to_hand = R.transpose();
  P.hand_pose.linear() = R;
  P.hand_pose.translation() = sc.centre;
  P.trace = trace;
  if (trace) {
    *trace = {};
    trace->position = sc.centre;
    trace->orientation = P.q;
  }
  return P;
}

}  // namespace pose

namespace {

/// evaluateGrasp's contacts one by one: reachable (fingertip clear, in Phi), then takeable; the
/// IK solutions found into the trace and sc.q_all. The first refusal's status, or Valid.
PoseStatus checkGivenContacts(const pose::EvaluatorTables& t, pose::PoseScratch& sc, pose::PoseState& P,
                              const std::vector<std::uint32_t>& contacts) {
  PoseTrace* trace = P.trace;
  PoseStatus status = PoseStatus::Valid;
  for (auto& q : sc.q_all) q.resize(0);
  for (std::size_t f = 0; f < t.finger_count; ++f) {
    const std::uint32_t smp = contacts[f];
    const std::size_t hf = static_cast<std::size_t>(t.fingers[f]);
    const std::string& name = t.hand.fingers[hf].name;
    const hand::IkResult ik = pose::fingerIk(t, P, f, smp);
    trace->ik.push_back(ik.status);
    trace->ik_residual.push_back(ik.residual);
    trace->q.push_back(ik.q);
    if (ik.status == hand::IkStatus::Converged) sc.q_all[hf] = ik.q;
    if (!t.tip_clear[smp]) {
      trace->rejections.push_back(name + " sample " + std::to_string(smp) +
                                  ": the fingertip sphere in contact there penetrates the object elsewhere");
      if (status == PoseStatus::Valid) status = PoseStatus::Unreachable;
      continue;
    }
    if (!std::binary_search(sc.candidates[f].begin(), sc.candidates[f].end(), smp)) {
      trace->rejections.push_back(name + " sample " + std::to_string(smp) + ": outside the finger's workspace Phi");
      if (status == PoseStatus::Valid) status = PoseStatus::Unreachable;
      continue;
    }
    if (!pose::takeable(t, sc, P, f, smp) && status == PoseStatus::Valid) status = P.refusal;
  }
  return status;
}

}  // namespace

namespace {

PoseStatus runGrasp(const pose::EvaluatorTables& t, pose::PoseScratch& sc, std::size_t oi,
                    const std::vector<std::uint32_t>& contacts, map::PoseRecord* record, PoseTrace* trace,
                    const char* caller) {
  if (contacts.size() != t.finger_count)
    throw InputError("the grasp has " + std::to_string(contacts.size()) + " contacts; " +
                     std::to_string(t.finger_count) + " fingers take part");
  for (const std::uint32_t c : contacts)
    if (c >= t.tip_centres.size())
      throw InputError("contact sample " + std::to_string(c) + " is outside the object's " +
                       std::to_string(t.tip_centres.size()) + " samples");
  PoseTrace local;
  if (trace == nullptr) trace = &local;
  pose::PoseState P = pose::beginPose(t, sc, oi, trace, caller);
  trace->contacts = contacts;
  if (!pose::reachStage(t, sc, P, false)) return PoseStatus::Unreachable;
  if (!pose::bodyStage(t, sc, P)) return PoseStatus::PalmCollision;
  const PoseStatus status = checkGivenContacts(t, sc, P, contacts);
  trace->collision_checked = true;
  trace->parts = collision::reportHand(
      *t.collider, t.hand, collision::placeHand(t.hand, P.hand_pose, sc.q_all, sc.in_contact), t.check_options);
  if (status != PoseStatus::Valid) return status;
  if (!pose::accept(t, sc, P, contacts)) return P.refusal;
  const grasp::WrenchSet W = grasp::sampleWrenches(t.problem, contacts, t.contact);
  const grasp::QualityResult q = grasp::epsilonFast(W);
  trace->epsilon = q.epsilon;
  if (!q.forceClosure()) {
    trace->rejections.push_back(std::string("the grasp is not force closure (") + grasp::toString(q.status) + ")");
    return PoseStatus::NoForceClosure;
  }
  trace->prototype_found = true;
  grasp::PrototypeResult proto;
  proto.found = true;
  proto.epsilon = q.epsilon;
  proto.contacts = contacts;
  trace->ik.clear();
  trace->ik_residual.clear();
  trace->q.clear();
  return pose::icrStage(t, sc, P, proto, record, false);
}

PoseStatus run(const pose::EvaluatorTables& t, pose::PoseScratch& sc, std::size_t oi, map::PoseRecord* record,
               PoseTrace* trace, bool brute, bool report_parts, const char* caller) {
  pose::PoseState P = pose::beginPose(t, sc, oi, trace, caller);
  if (!pose::reachStage(t, sc, P, brute)) return PoseStatus::Unreachable;
  if (!pose::bodyStage(t, sc, P)) return PoseStatus::PalmCollision;
  // Which candidates each finger can take depends on (pose, finger, sample) only: decided once
  // per pose, cached, before the search, which runs over those contacts only. The oracle drops no
  // candidate; the fast search first drops those no force closure can use.
  const bool exhaustive = t.options.search == SearchMode::Exhaustive;
  if (!pose::takeStage(t, sc, P, !exhaustive)) return P.refusal;
  grasp::PrototypeResult proto;
  const bool found = exhaustive ? pose::exhaustiveSearch(t, sc, P, proto) : pose::fastSearch(t, sc, P, proto);
  if (!found) return P.refusal;
  return pose::icrStage(t, sc, P, proto, record, report_parts);
}

/// The entry point matches the preparation: evaluate and evaluateGrasp after prepareVoxel,
/// evaluatePose and evaluatePoseGrasp after preparePose.
void checkPrepared(const pose::PoseScratch& sc, bool free, const char* caller) {
  if (sc.prepared && sc.free_pose != free)
    throw std::logic_error(std::string("PoseEvaluator::") + caller + ": the scratch was prepared by " +
                           (sc.free_pose ? "preparePose" : "prepareVoxel"));
}

}  // namespace

PoseStatus PoseEvaluator::evaluateGrasp(Scratch& sc, std::size_t oi, const std::vector<std::uint32_t>& contacts,
                                        map::PoseRecord* record, PoseTrace* trace) const {
  checkPrepared(sc, false, "evaluateGrasp");
  return runGrasp(*impl_, sc, oi, contacts, record, trace, "evaluateGrasp");
}

PoseStatus PoseEvaluator::evaluate(Scratch& sc, std::size_t oi, map::PoseRecord* record, PoseTrace* trace, bool brute,
                                   bool report_parts) const {
  checkPrepared(sc, false, "evaluate");
  return run(*impl_, sc, oi, record, trace, brute, report_parts, "evaluate");
}

PoseStatus PoseEvaluator::evaluatePose(Scratch& sc, map::PoseRecord* record, PoseTrace* trace,
                                       bool report_parts) const {
  checkPrepared(sc, true, "evaluatePose");
  return run(*impl_, sc, 0, record, trace, false, report_parts, "evaluatePose");
}

PoseStatus PoseEvaluator::evaluatePoseGrasp(Scratch& sc, const std::vector<std::uint32_t>& contacts,
                                            map::PoseRecord* record, PoseTrace* trace) const {
  checkPrepared(sc, true, "evaluatePoseGrasp");
  return runGrasp(*impl_, sc, 0, contacts, record, trace, "evaluatePoseGrasp");
}

}  // namespace graspmap::generate
