#pragma once
/// The per-pose pipeline's immutable set-up product (private to lib/generate): what the
/// PoseEvaluator's constructor builds once (setup.cpp, reach_cells.cpp) and every stage reads,
/// from any number of threads. Frames: the object frame unless a name says "hand"; lengths in m.

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "graspmap/collision/hand_collision.hpp"
#include "graspmap/generate/generate.hpp"
#include "graspmap/generate/pose_evaluator.hpp"
#include "graspmap/grasp/icr.hpp"
#include "graspmap/grasp/support_bounds.hpp"
#include "graspmap/hand/hand_model.hpp"
#include "graspmap/hand/reach_bound.hpp"
#include "graspmap/hand/workspace.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/object/neighbours.hpp"
#include "graspmap/object/object_model.hpp"
#include "reach_cells.hpp"

namespace graspmap::generate::pose {

/// Position tolerance of the fingers' IK (m): q_goal puts the fingertip centre this close to its
/// contact's fingertip position.
constexpr double kIkTolerance = 1e-4;

/// Most fingers a grasp takes part with (the per-pose bookkeeping is on the stack).
constexpr std::size_t kMaxFingers = 16;

struct EvaluatorTables {
  // ---- The inputs ---------------------------------------------------------------------------------
  const object::ObjectModel* object = nullptr;  ///< the caller's; outlives the evaluator
  hand::HandModel hand;                         ///< a copy of the caller's
  GenerateOptions options;
  std::vector<int> fingers;      ///< per participating finger: its index in hand.fingers
  std::size_t finger_count = 0;  ///< fingers.size()

  // ---- The fingers (buildWorkspaces) ------------------------------------------------------------
  std::vector<hand::FingertipWorkspace> workspaces;  ///< per participating finger, hand frame
  std::vector<hand::ReachBound> reach_bounds;        ///< per finger: certain IK refusals without iterating
  /// per finger: the IK's start from each workspace seed (hand::ikStart; empty when a seed has none)
  std::vector<std::vector<double>> ik_starts;
  double reach = 0.0;  ///< the farthest workspace corner from the palm origin plus the fingertip radius

  // ---- The grid and the orientations (buildEmptyMap, buildOrientationTables) ----------------------
  map::GraspMap empty_map;                                ///< grid, fingers, object and hand records; no poses
  Eigen::Vector3d grid_origin = Eigen::Vector3d::Zero();  ///< the grid's lowest corner
  std::vector<std::size_t> near_voxels;                   ///< voxels within reach of the object's box, ascending
  std::vector<Eigen::Quaterniond> orientations;           ///< hand frame in the object frame
  std::vector<Eigen::Matrix3d> rotations;                 ///< per orientation: its rotation matrix
  /// per orientation and finger (index o * finger_count + f): the rotated workspace box, relative
  /// to the palm origin
  std::vector<Eigen::AlignedBox3d> workspace_boxes;
  /// per finger: the distances from the palm origin that its workspace voxels span
  std::vector<double> shell_min, shell_max;

  // ---- The fingertip cells (bucketFingertips, buildWorkspaceRows) ---------------------------------
  std::vector<Eigen::Vector3d> tip_centres;  ///< per sample: the fingertip centre p + r n in contact there
  std::vector<char> tip_clear;               ///< per sample: a fingertip in contact there penetrates nothing else
  double cell_edge = 0.0;                    ///< sigma / 2: every voxel centre is a cell corner
  Eigen::Vector3i cell_min = Eigen::Vector3i::Zero();    ///< the first cell holding a fingertip centre
  Eigen::Vector3i cell_count = Eigen::Vector3i::Zero();  ///< cells along each axis from cell_min
  std::vector<std::uint32_t> cell_first;                 ///< per cell (cellIndex) + 1: its first entry of cell_samples
  std::vector<std::uint32_t> cell_samples;               ///< the clear samples by cell, ascending within a cell
  std::vector<Eigen::Vector3i> tip_cells;                ///< the non-empty cells' integer coordinates
  std::vector<Eigen::Vector3d> tip_cell_centres;         ///< the non-empty cells' centres
  double cell_half_diagonal = 0.0;                       ///< sqrt(3) / 2 cell_edge
  /// per orientation and finger (o * finger_count + f): the window's cells the rotated workspace touches
  std::vector<std::vector<RowBits>> workspace_rows;
  bool cell_lists = false;        ///< the rows exist (the window fits 8-bit offsets); else every sample is tested
  int window_radius = 0;          ///< the window spans [-radius, radius] cells around a voxel centre per axis
  int window_width = 0;           ///< 2 window_radius + 1
  int window_words = 0;           ///< 64-bit words per window row
  Eigen::AlignedBox3d reach_box;  ///< the object's box grown by the fingertip radius

  // ---- The object's geometry and the grasp analysis ------------------------------------------------
  std::unique_ptr<collision::ObjectCollider> collider;
  object::NeighbourGraph neighbours;
  grasp::IcrProblem problem;
  // ---- The dense surface the reachable ICRs grow on (buildRegionSurface) ------------------------
  /// The object's samples first (by index), then the dense ones (object::densifySurface at
  /// options.icr_spacing); the object's samples alone when icr_spacing is 0 or the object is a cloud.
  object::SurfaceSamples region_samples;
  object::NeighbourGraph region_neighbours;
  grasp::IcrProblem region_problem;                 ///< over region_samples
  std::vector<Eigen::Vector3d> region_tip_centres;  ///< per region sample: the fingertip centre p + r n
  std::vector<char> region_tip_clear;               ///< per region sample: that fingertip penetrates nothing else
  grasp::ContactModel contact;
  grasp::SupportBounds support_bounds;
  collision::CheckOptions check_options;

  /// The fingertip cell holding point p.
  [[nodiscard]] Eigen::Vector3i cellOf(const Eigen::Vector3d& p) const {
    return {static_cast<int>(std::floor((p.x() - grid_origin.x()) / cell_edge)),
            static_cast<int>(std::floor((p.y() - grid_origin.y()) / cell_edge)),
            static_cast<int>(std::floor((p.z() - grid_origin.z()) / cell_edge))};
  }
  /// The index of cell a (within cell_min + [0, cell_count)) into cell_first.
  [[nodiscard]] std::size_t cellIndex(const Eigen::Vector3i& a) const {
    return static_cast<std::size_t>(a.x() - cell_min.x()) +
           static_cast<std::size_t>(cell_count.x()) *
               (static_cast<std::size_t>(a.y() - cell_min.y()) +
                static_cast<std::size_t>(cell_count.y()) * static_cast<std::size_t>(a.z() - cell_min.z()));
  }
};

/// The set-up stage: every table above from the inputs (validates the options and the fingers;
/// throws InputError). Its steps, in order, are below.
void setUp(EvaluatorTables& tables, const object::ObjectModel& object, const hand::HandModel& hand,
           const GenerateOptions& options);

// setup.cpp
void selectFingers(EvaluatorTables& t);
void buildWorkspaces(EvaluatorTables& t);
void buildEmptyMap(EvaluatorTables& t);
void buildOrientationTables(EvaluatorTables& t);
// reach_cells.cpp
void bucketFingertips(EvaluatorTables& t);
void buildRegionSurface(EvaluatorTables& t);
void buildWorkspaceRows(EvaluatorTables& t);

}  // namespace graspmap::generate::pose

/// The evaluator's private state is its tables.
struct graspmap::generate::PoseEvaluator::Impl : graspmap::generate::pose::EvaluatorTables {};
