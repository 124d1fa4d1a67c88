#pragma once
/// A certain lower bound of the distance from a target to the fingertip positions a finger can
/// reach within its joint limits, so that the IK of a target that no joint values can meet is
/// refused without iterating (docs/map-generation.md, stage 5).
///
/// It applies to the common finger structure of the bundled hands: an abduction joint about the
/// base z axis at the base origin; then a flexion joint at the same point whose axis is
/// perpendicular to it; then joints about axes parallel to the flexion axis, one of them actuated
/// and the others coupled to it, with every offset and the tip in the flexion plane. The tip is
/// then Rz(a) R1 Rz(t1) Q(t2): its distance from the base z axis and its height are |alpha| and
/// beta of the planar point M rot(t1) Q(t2), and the map p -> (|p_xy|, p_z) is 1-Lipschitz. The
/// set of those planar points is sampled densely, rasterised, and a Euclidean distance transform
/// gives per cell a distance that, less every sampling and rasterisation error, bounds the
/// distance of every target whose (|p_xy|, p_z) falls in the cell. The abduction limits add the
/// distance to the half-planes through the z axis at the reachable azimuths; the larger of the two
/// is the bound. Other fingers get no bound (0).

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "graspmap/hand/hand_model.hpp"

namespace graspmap::hand {

class ReachBound {
 public:
  ReachBound() = default;  ///< applies to no finger: every bound is 0
  /// `cell`: the raster's cell edge (m); the bound's slack is about 1.5 cells.
  explicit ReachBound(const Finger& finger, double cell = 1e-4);

  /// Whether the finger has the structure above (else lowerBound is always 0).
  [[nodiscard]] bool applies() const { return !lb_.empty(); }
  /// At most the distance from `target` (in the hand frame, like fingertipPosition) to every
  /// fingertip position within the joint limits; 0 when nothing is known.
  [[nodiscard]] double lowerBound(const Eigen::Vector3d& target) const;
  /// A lower bound that exceeds `tolerance` exactly when lowerBound(target) does (the IK's
  /// refusal test), mostly without reading the fine table: tiles of 8 x 8 cells keep their least
  /// and largest values, and a tile all above or all within the tolerance decides.
  [[nodiscard]] double lowerBoundAbove(const Eigen::Vector3d& target, double tolerance) const;
  /// The largest amount by which a bound can fall short of the distance (m), for the report.
  [[nodiscard]] double slack() const { return slack_; }

 private:
  Eigen::Isometry3d to_base_ = Eigen::Isometry3d::Identity();  ///< hand frame -> finger base frame
  double cell_ = 0.0, z0_ = 0.0, radius_ = 0.0, slack_ = 0.0;
  int ns_ = 0, nz_ = 0;  ///< cells along |p_xy| (from 0) and along p_z (from z0_)
  double step_ = 0.0;
  std::vector<std::uint8_t> lb_;  ///< per cell: the bound for every point in it, in steps
  static constexpr int kTile = 8;
  int tiles_s_ = 0;                  ///< tiles along |p_xy|
  std::vector<std::uint8_t> tiles_;  ///< per tile of kTile x kTile cells: least and largest lb_
  [[nodiscard]] double outsideBound(double rho, double z) const;
  /// The target in the base frame, its distance from the base z axis and, when it lies in the
  /// raster, its cell (false outside).
  bool locate(const Eigen::Vector3d& target, Eigen::Vector3d& t, double& rho, std::size_t& is, std::size_t& iz) const;
  bool wedge_ = false, both_sides_ = false;
  double azimuth_centre_ = 0.0, azimuth_half_ = 0.0;  ///< reachable azimuths (alpha > 0 side)
  /// The centre azimuth's unit vector and cos(azimuth_half_ - 1e-9): a direction whose cosine to it
  /// is at least that lies certainly inside the reachable azimuths (wedgeBound 0 without atan2).
  double centre_x_ = 1.0, centre_y_ = 0.0, cos_inside_ = 2.0;
  [[nodiscard]] double wedgeBound(const Eigen::Vector3d& t_base, double rho) const;
};

}  // namespace graspmap::hand
