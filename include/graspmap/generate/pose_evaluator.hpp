#pragma once
/// The generator's per-pose pipeline as named stages (docs/map-generation.md): setup (grid,
/// orientations, workspaces, candidate cells, collider) once; then, per hand pose, the verdict of
/// each stage — workspaces reach the object, palm clear, reachable samples per finger, prototype
/// force-closure grasp, IK per finger, the whole hand against the object and itself, reachable ICR —
/// returned as a status and, for a valid pose, its record. generateMap accumulates these;
/// `graspmap pose` prints them.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "graspmap/collision/hand_collision.hpp"
#include "graspmap/generate/generate.hpp"
#include "graspmap/grasp/support_bounds.hpp"
#include "graspmap/hand/hand_model.hpp"
#include "graspmap/hand/kinematics.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/object/object_model.hpp"

namespace graspmap::generate {

/// Outcome of one hand pose: Valid, or the refusal of the first stage that rejects it, in the
/// order the stages run (docs/map-generation.md): reach, body, take, search, ICR.
enum class PoseStatus : std::uint8_t {
  Valid,
  Unreachable,     ///< reach: some finger reaches no surface sample
  PalmCollision,   ///< body: a palm box, a knuckle or a finger at rest meets the object
  IkFailed,        ///< take: a finger cannot put its fingertip on any of its contacts (last refusal)
  LinkCollision,   ///< take: a finger's phalanx meets the object at each of its contacts (last refusal)
  NoForceClosure,  ///< search: no force-closure grasp among the contacts the fingers can take
  FingersCollide,  ///< search: every force-closure grasp has two fingers meeting (last refusal)
  IcrFailed,       ///< ICR: the reachable ICR could not be built around the prototype
};
/// The number of PoseStatus values (IcrFailed is the last).
inline constexpr std::size_t kPoseStatusCount = static_cast<std::size_t>(PoseStatus::IcrFailed) + 1;
[[nodiscard]] const char* toString(PoseStatus s) noexcept;

/// What each stage saw (filled by evaluate() when asked; stages not reached stay empty).
struct PoseTrace {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  bool workspaces_reach_object = false;
  bool palm_checked = false;
  bool palm_clear = false;
  std::vector<std::size_t> reachable;  ///< per participating finger: reachable samples
  std::vector<std::size_t> takeable;    ///< per participating finger: reachable samples it can take
  bool prototype_found = false;
  std::vector<std::uint32_t> contacts;  ///< per participating finger: sample index
  double epsilon = 0.0;
  std::vector<hand::IkStatus> ik;       ///< per participating finger (up to the first failure)
  std::vector<double> ik_residual;      ///< m
  std::vector<Eigen::VectorXd> q;       ///< per participating finger, rad
  bool collision_checked = false;
  collision::CheckResult collision;
  std::string collision_part, collision_other;  ///< names of the failing part(s)
  std::vector<collision::PartReport> parts;     ///< every part's clearance (when requested)
  std::vector<std::string> rejections;          ///< why each attempt (or the palm stage) failed, in order
  std::vector<std::size_t> icr_samples;
  std::vector<std::vector<std::uint32_t>> icr_regions;  ///< per participating finger: the region's samples
  std::vector<double> icr_area;
};

/// Immutable after construction; evaluate() may run from many threads at once.
class PoseEvaluator {
 public:
  /// The setup stage: validates the options and resolves the fingers (throws InputError). Keeps a
  /// copy of the hand; `object` must outlive the evaluator.
  PoseEvaluator(const object::ObjectModel& object, const hand::HandModel& hand, const GenerateOptions& options);
  ~PoseEvaluator();
  PoseEvaluator(const PoseEvaluator&) = delete;
  PoseEvaluator& operator=(const PoseEvaluator&) = delete;

  /// The map's grid (origin, sigma, dims), fingers, object and hand records; no poses.
  [[nodiscard]] const map::GraspMap& emptyMap() const;
  /// Voxels within the hand's reach of the object, ascending.
  [[nodiscard]] const std::vector<std::size_t>& nearVoxels() const;
  [[nodiscard]] std::size_t orientationCount() const;
  [[nodiscard]] Eigen::Quaterniond orientation(std::size_t index) const;
  /// Index of the set's orientation equal to q up to `tolerance` rad (either sign of q), if any.
  [[nodiscard]] std::optional<std::size_t> findOrientation(const Eigen::Quaterniond& q, double tolerance = 1e-5) const;
  [[nodiscard]] const hand::HandModel& hand() const;
  [[nodiscard]] const object::ObjectModel& object() const;
  [[nodiscard]] const collision::ObjectCollider& collider() const;
  /// Hand finger index of each participating finger (GenerateOptions::fingers order).
  [[nodiscard]] const std::vector<int>& fingers() const;

  /// Per-thread scratch memory (one per worker).
  class Scratch;
  struct ScratchDeleter {
    void operator()(Scratch* s) const noexcept;
  };
  using ScratchPtr = std::unique_ptr<Scratch, ScratchDeleter>;
  [[nodiscard]] ScratchPtr makeScratch() const;
  /// Per-voxel stage: prepares the scratch for voxel v; false when no orientation can reach the
  /// object from it (every one of its poses is Unreachable).
  bool prepareVoxel(Scratch& scratch, std::size_t voxel) const;
  /// Per-pose stage for the voxel last prepared: exactly what generateMap stores or counts.
  /// `brute_candidates`: test every sample for reachability (the oracle of the cell lists).
  /// `report_parts`: fill trace->parts with every part's clearance (slow: for diagnostics).
  PoseStatus evaluate(Scratch& scratch, std::size_t orientation, map::PoseRecord* record, PoseTrace* trace = nullptr,
                      bool brute_candidates = false, bool report_parts = false) const;
  /// The same checks for a grasp given by the caller (one sample index per participating finger)
  /// instead of the search's: is each contact reachable (in Phi, fingertip clear), can its finger
  /// take it (IK, phalanges clear), do the fingers meet, is it force closure (epsilon), and its
  /// reachable ICR. trace->parts holds every part's clearance at the IK solutions found (also when
  /// a finger cannot take its contact, so that the reason is visible). Answers "why is this grasp
  /// not in the map?" (`graspmap pose --contacts`).
  PoseStatus evaluateGrasp(Scratch& scratch, std::size_t orientation, const std::vector<std::uint32_t>& contacts,
                           map::PoseRecord* record, PoseTrace* trace) const;
  /// A hand pose anywhere (not only the grid's voxel centres and the set's orientations): prepares
  /// the scratch for the hand frame at `position` (object frame, m; inside the grid or not) with
  /// `orientation` (unit: |norm - 1| <= 1e-9), for evaluatePose or evaluatePoseGrasp. Throws
  /// InputError for a non-finite position or a non-unit quaternion.
  void preparePose(Scratch& scratch, const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation) const;
  /// evaluate's stages at the pose last prepared by preparePose. The voxel's window of fingertip
  /// cells and the rows of the set's orientations are the grid's: the reach stage tests every
  /// sample instead (evaluate's oracle, the same candidates). At a voxel centre and an orientation
  /// of the set (bit for bit) the verdict, the trace and the record are evaluate's.
  PoseStatus evaluatePose(Scratch& scratch, map::PoseRecord* record, PoseTrace* trace = nullptr,
                          bool report_parts = false) const;
  /// evaluateGrasp's checks at the pose last prepared by preparePose.
  PoseStatus evaluatePoseGrasp(Scratch& scratch, const std::vector<std::uint32_t>& contacts, map::PoseRecord* record,
                               PoseTrace* trace) const;
  /// The fast search's enumeration counters summed over every evaluate() on this scratch.
  [[nodiscard]] grasp::EnumerateCounters searchCounters(const Scratch& scratch) const;
  /// Surface samples whose fingertip sphere, in contact there, penetrates the object elsewhere:
  /// no candidate of any pose.
  [[nodiscard]] std::size_t fingertipBlockedSamples() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace graspmap::generate
