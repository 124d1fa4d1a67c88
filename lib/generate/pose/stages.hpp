#pragma once
/// The per-pose pipeline's stages (private to lib/generate), named as docs/map-generation.md
/// names them. Each is a free function of the immutable tables, the worker's scratch and the
/// pose's state; PoseEvaluator::evaluate (pose_evaluator.cpp) alone knows their order:
///
///   prepareVoxel  (per voxel)   voxel out of reach                      reach_cells.cpp
///   reachStage                  workspaces reach the object, reachable samples  stage_reach.cpp
///   bodyStage                   palm, resting fingers, knuckles         stage_body.cpp
///   takeStage                   which contacts each finger can take     stage_take.cpp
///   fastSearch / exhaustiveSearch  the best grasp among them            stage_search.cpp
///                               (the fingers' check: fingers_check.cpp)
///   icrStage                    q_goal, the reachable ICR, the record   stage_icr.cpp
///
/// A stage returns false (or a status) when it refuses the pose; PoseState::refusal then names
/// the reason where the stage's own status does not.

#include <cstdint>
#include <vector>

#include "evaluator_tables.hpp"
#include "graspmap/grasp/prototype.hpp"
#include "graspmap/hand/kinematics.hpp"
#include "graspmap/map/map_file.hpp"
#include "pose_scratch.hpp"

namespace graspmap::generate::pose {

/// The pose of orientation oi at the prepared voxel, with the take stage's cache emptied (which
/// samples each finger can take depends on the pose), and a fresh trace (when given) of it.
/// `caller` names the entry point in the error when no voxel was prepared.
PoseState beginPose(const EvaluatorTables& t, PoseScratch& sc, std::size_t orientation, PoseTrace* trace,
                    const char* caller);

/// Per voxel: prepares the scratch for voxel v (its window of fingertip cells); false when some
/// finger has no fingertip cell within its distance shell (every pose of the voxel is Unreachable).
bool prepareVoxel(const EvaluatorTables& t, PoseScratch& sc, std::size_t voxel);

/// Workspaces reach the object, and every finger has reachable samples (sc.candidates). `brute`:
/// every sample is tested (the oracle of the cell lists).
bool reachStage(const EvaluatorTables& t, PoseScratch& sc, PoseState& P, bool brute);

/// The palm boxes, the fingers at rest and the grasping fingers' knuckles clear the object (they
/// do not depend on the grasp); places the resting fingers (sc.rest_parts).
bool bodyStage(const EvaluatorTables& t, PoseScratch& sc, PoseState& P);

/// The finger's IK to the sample's fingertip centre: from the joint sample that marked the
/// target's workspace voxel (then the joint box centre and one corner).
hand::IkResult fingerIk(const EvaluatorTables& t, const PoseState& P, std::size_t f, std::uint32_t smp);

/// fingerIk to any fingertip centre (object frame).
hand::IkResult fingerIkAt(const EvaluatorTables& t, const PoseState& P, std::size_t f, const Eigen::Vector3d& tip);

/// takeAt's verdict: Clear, or the first refusal (with the phalanx of sc.finger_parts that met the
/// object and how, when the full check found it).
struct TakeVerdict {
  enum Outcome { Clear, IkFailed, LinkCollision } outcome = Clear;
  int part = -1;
  collision::Verdict verdict = collision::Verdict::Clear;
};

/// The finger's IK to the fingertip centre `tip` converges (q into ik), and then its moving
/// phalanges clear the object. Not cached; `whole` (optional) gets every placed part of the finger.
TakeVerdict takeAt(const EvaluatorTables& t, PoseScratch& sc, PoseState& P, std::size_t f, const Eigen::Vector3d& tip,
                   hand::IkResult& ik, std::vector<collision::Part>* whole);

/// One finger and sample, cached per pose: IK converges (q_goal), the finger's phalanges clear the
/// object (its fingertip was cleared with the sample, its knuckle with the pose). Depends on
/// (pose, finger, sample) only.
bool takeable(const EvaluatorTables& t, PoseScratch& sc, PoseState& P, std::size_t f, std::uint32_t smp);

/// The candidates no force-closure combination can use leave sc.live (exact; see stage_take.cpp).
/// False (no_force_closure) when some finger is left without candidates.
bool dropSeparated(const EvaluatorTables& t, PoseScratch& sc, PoseState& P);

/// Which contacts each finger can take: sc.work, per finger, the takeable candidates of sc.live
/// (sc.candidates, less the separated ones when `drop_separated`). False when some finger can take
/// none; then P.refusal names the last refusal.
bool takeStage(const EvaluatorTables& t, PoseScratch& sc, PoseState& P, bool drop_separated);

/// The combination: every finger takes its contact and no two fingers (grasping at q_goal,
/// resting at rest) meet. The prototype search's acceptance test.
bool accept(const EvaluatorTables& t, PoseScratch& sc, PoseState& P, const std::vector<std::uint32_t>& contacts);

/// accept's verdict for contacts of sc.work (after resetPairs), the finger-against-finger part
/// decided per pair of fingers and cached per pair of contacts.
bool acceptCached(const EvaluatorTables& t, PoseScratch& sc, PoseState& P, const std::vector<std::uint32_t>& contacts);

/// acceptCached's caches, empty for the work lists of this pose.
void resetPairs(const EvaluatorTables& t, PoseScratch& sc);

/// The best grasp among the takeable contacts, by the fast search (exact: the same grasp as the
/// exhaustive one).
bool fastSearch(const EvaluatorTables& t, PoseScratch& sc, PoseState& P, grasp::PrototypeResult& proto);

/// The best grasp among the takeable contacts, by every combination (the oracle).
bool exhaustiveSearch(const EvaluatorTables& t, PoseScratch& sc, PoseState& P, grasp::PrototypeResult& proto);

/// q_goal of the accepted prototype, the reachable ICR around it and, when asked, the record.
/// `report_parts`: every part's clearance into the trace.
PoseStatus icrStage(const EvaluatorTables& t, PoseScratch& sc, PoseState& P, const grasp::PrototypeResult& proto,
                    map::PoseRecord* record, bool report_parts);

/// Finger f's workspace box rotated by `rotation` (hand frame to object frame), relative to the
/// palm origin: the reach stage's first test (EvaluatorTables::workspace_boxes holds the set's).
Eigen::AlignedBox3d workspaceBox(const EvaluatorTables& t, const Eigen::Matrix3d& rotation, std::size_t f);

/// Pose-free preparation (PoseEvaluator::preparePose): the hand frame at `position` with
/// `orientation`, any point and unit quaternion; no window of cells (the reach stage then tests
/// every sample).
void preparePose(const EvaluatorTables& t, PoseScratch& sc, const Eigen::Vector3d& position,
                 const Eigen::Quaterniond& orientation);

/// A finger link attached to the finger's base frame: its place does not depend on the joints.
bool fixedToBase(const hand::HandModel& hand, const collision::Part& part);

}  // namespace graspmap::generate::pose
