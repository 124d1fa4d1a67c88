#pragma once
/// The (reachable) independent contact regions of a prototype grasp given as contact points, as
/// `graspmap grasp icr` computes them: the contacts snapped to the object's nearest surface samples,
/// the samples' neighbour graph, and for the reachable ICR the samples each finger reaches from a
/// hand pose (its fingertip workspace). Object frame; SI units.

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "graspmap/grasp/icr.hpp"
#include "graspmap/grasp/wrench.hpp"
#include "graspmap/hand/hand_model.hpp"
#include "graspmap/object/object_model.hpp"

namespace graspmap::grasp {

/// One contact per finger at most: the map format and the region search are sized for 16.
inline constexpr std::size_t kMaxIcrContacts = 16;

/// The hand whose fingers make the contacts, for the reachable ICR.
struct IcrHand {
  const hand::HandModel* hand = nullptr;
  std::vector<std::string> fingers;                       ///< one per contact, in contact order
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity(); ///< hand frame in the object frame
  double workspace_resolution = 0.003;                    ///< m
};

struct ContactIcr {
  IcrResult icr;
  std::vector<std::uint32_t> prototype;  ///< per contact: the nearest surface sample
  std::vector<double> snap_distances;    ///< per contact: its distance to that sample (m)
};

/// Snaps each contact to its nearest surface sample and computes the regions from that prototype;
/// with `hand`, each finger's region is restricted to the samples it reaches from hand->pose.
/// Throws InputError for more than kMaxIcrContacts contacts, a finger list whose length is not the
/// contact count, or a finger the hand does not have. A prototype that is not force closure is
/// `icr.ok == false` with the reason in `icr.failure`.
[[nodiscard]] ContactIcr computeContactIcr(const object::ObjectModel& object, const std::vector<Contact>& contacts,
                                           const IcrOptions& options, const IcrHand* hand = nullptr);

}  // namespace graspmap::grasp
