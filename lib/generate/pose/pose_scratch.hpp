#pragma once
/// The per-pose pipeline's mutable state (private to lib/generate): one PoseScratch per worker
/// thread, reused from pose to pose, and the PoseState that the stages of one pose share.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "graspmap/collision/hand_collision.hpp"
#include "graspmap/generate/pose_evaluator.hpp"
#include "graspmap/grasp/prototype.hpp"
#include "graspmap/grasp/quality_memo.hpp"
#include "graspmap/grasp/support_bounds.hpp"

namespace graspmap::generate::pose {

struct EvaluatorTables;

/// One worker's memory (initScratch sizes it for the tables). Per finger means per participating
/// finger; per sample, per surface sample of the object.
struct PoseScratch {
  // ---- The prepared voxel (prepareVoxel) ----------------------------------------------------------
  std::size_t voxel = 0;
  bool prepared = false;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< the voxel centre: the palm origin of its poses
  Eigen::Vector3i corner = Eigen::Vector3i::Zero();  ///< the voxel centre as a corner of the fingertip cells
  std::vector<std::uint64_t> window_occupancy;       ///< the window's cells that hold fingertip centres
  std::vector<std::size_t> window_occupied_words;    ///< the words of window_occupancy set (to clear them)
  /// Prepared by preparePose: a hand pose off the grid (any position, `free_orientation`), whose
  /// reach stage tests every sample; `voxel` is then the grid voxel nearest to the position and
  /// `seed_orientation` the set's orientation nearest to free_orientation (the search's seed only).
  bool free_pose = false;
  Eigen::Quaterniond free_orientation = Eigen::Quaterniond::Identity();
  std::size_t seed_orientation = 0;

  // ---- The reach stage ------------------------------------------------------------------------------
  std::vector<std::vector<std::uint32_t>> candidates;  ///< per finger: the reachable samples, ascending
  std::vector<std::size_t> order;                      ///< the fingers, most selective first
  std::vector<Eigen::AlignedBox3d> boxes;              ///< per finger: the workspace box at this pose
  std::vector<double> overlap;                         ///< per finger: its box's overlap with the object's, m^3
  /// Per sample: its fingertip centre in the hand frame of the pose whose stamp it holds (the
  /// fingers' reach tests share it).
  std::vector<Eigen::Vector3d> hand_tip;
  std::vector<std::uint32_t> hand_tip_stamp;
  std::uint32_t stamp = 0;

  // ---- The body stage -------------------------------------------------------------------------------
  std::vector<bool> in_contact;               ///< per hand finger: it takes part in the grasp
  std::vector<collision::Part> rest_parts;    ///< the fingers at rest, placed at this pose
  std::vector<collision::Part> finger_parts;  ///< the parts a check is building

  // ---- The take stage -------------------------------------------------------------------------------
  std::vector<std::vector<std::uint32_t>> live;      ///< per finger: the candidates some force closure may use
  std::vector<std::vector<std::uint32_t>> work;      ///< per finger: the takeable candidates
  std::vector<std::vector<std::int8_t>> take_state;  ///< per finger and sample: 0 unknown, 1 takeable, -1 not
  std::vector<std::vector<Eigen::VectorXd>> take_q;  ///< per finger and sample: q_goal when takeable
  /// per finger and sample, when takeable: the finger's parts placed at q_goal (for accept)
  std::vector<std::vector<std::vector<collision::Part>>> take_parts;
  std::vector<std::vector<std::uint32_t>> touched;  ///< samples whose take_state is set (reset per pose)

  // ---- The fingers' check (acceptCached): 0 unknown, 1 clear, -1 meet, per pose ---------------------
  std::vector<std::vector<std::uint32_t>> work_pos;  ///< per finger and sample: its index in work[f]
  std::vector<std::vector<std::int8_t>> rest_state;  ///< per finger and work index: against the resting fingers
  std::vector<std::int8_t> pair_state;               ///< per finger pair (a < b), work index of a * |work b| + of b
  std::vector<std::size_t> pair_first;               ///< per finger pair a * F + b: its first entry
  std::int8_t rest_rest = 0;                         ///< the resting fingers against each other

  // ---- The search -----------------------------------------------------------------------------------
  grasp::EnumerateCounters search_counters;  ///< summed over every pose of this scratch
  /// The fast search's NNLS tests and expansions, per combination of samples (they do not depend
  /// on the pose; neighbouring voxels meet the same combinations): made on first use.
  std::unique_ptr<grasp::QualityMemo> memo;

  // ---- The ICR stage --------------------------------------------------------------------------------
  std::vector<Eigen::VectorXd> q_all;      ///< per hand finger: q_goal, or empty for the rest configuration
  std::vector<std::vector<char>> allowed;  ///< per finger and sample: a region may hold it
};

/// Sizes a fresh scratch for the tables.
void initScratch(const EvaluatorTables& tables, PoseScratch& scratch);

/// What the stages of one pose share.
struct PoseState {
  /// Index into EvaluatorTables::orientations (for a free pose: the nearest one, the search's seed)
  std::size_t orientation = 0;
  bool free = false;  ///< a pose off the grid (PoseScratch::free_pose): no per-orientation tables
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  ///< hand frame in the object frame
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();       ///< the palm origin (the voxel centre, or the free position)
  Eigen::Matrix3d to_hand = Eigen::Matrix3d::Identity();  ///< object -> hand rotation
  Eigen::Isometry3d hand_pose = Eigen::Isometry3d::Identity();  ///< hand frame in the object frame
  PoseTrace* trace = nullptr;                                   ///< what each stage saw, when asked
  PoseStatus refusal = PoseStatus::NoForceClosure;              ///< reason of the last refusal
  /// The search's outcome into the trace, when there is one.
  void recordPrototype(const grasp::PrototypeResult& proto) const {
    if (!trace) return;
    trace->prototype_found = proto.found;
    trace->contacts = proto.contacts;
    trace->epsilon = proto.epsilon;
  }
};

}  // namespace graspmap::generate::pose

/// The public scratch type is the pipeline's.
class graspmap::generate::PoseEvaluator::Scratch : public graspmap::generate::pose::PoseScratch {};
