#include "graspmap/grasp/icr_contacts.hpp"

#include "graspmap/core/error.hpp"
#include "graspmap/grasp/prototype.hpp"
#include "graspmap/hand/workspace.hpp"
#include "graspmap/object/neighbours.hpp"

namespace graspmap::grasp {

ContactIcr computeContactIcr(const object::ObjectModel& m, const std::vector<Contact>& contacts,
                             const IcrOptions& options, const IcrHand* hand) {
  options.validate();
  if (contacts.size() > kMaxIcrContacts) {
    throw InputError("icr: " + std::to_string(contacts.size()) + " contacts (limit " +
                     std::to_string(kMaxIcrContacts) + ": one per finger)");
  }
  std::vector<int> finger_index;
  if (hand) {
    if (hand->fingers.size() != contacts.size()) {
      throw InputError("icr.fingers: " + std::to_string(hand->fingers.size()) + " fingers for " +
                       std::to_string(contacts.size()) + " contacts (one per contact)");
    }
    for (const auto& n : hand->fingers) {
      const int i = hand->hand->fingerIndex(n);
      if (i < 0) throw InputError("icr.fingers: the hand has no finger '" + n + "'");
      finger_index.push_back(i);
    }
  }
  ContactIcr out;
  for (const auto& c : contacts) {
    const std::uint32_t s = object::nearestPoint(m.samples.points, c.position);
    out.prototype.push_back(s);
    out.snap_distances.push_back((m.samples.points[s] - c.position).norm());
  }
  std::vector<std::vector<char>> allowed;
  if (hand) {
    hand::WorkspaceOptions wopt;
    wopt.resolution = hand->workspace_resolution;
    for (const int i : finger_index) {
      const hand::FingertipWorkspace ws = hand::computeWorkspace(hand->hand->fingers[static_cast<std::size_t>(i)], wopt);
      allowed.push_back(reachableSamples(m.samples, ws, hand->pose, hand->hand->fingertip_radius));
    }
  }
  const object::NeighbourGraph graph =
      object::buildNeighbourGraph(m.samples.points, object::defaultNeighbourRadius(m.samples.points));
  const IcrProblem problem{&m.samples, &graph, m.center_of_mass, m.torque_scale};
  out.icr = computeIcr(problem, out.prototype, options, hand ? &allowed : nullptr);
  return out;
}

}  // namespace graspmap::grasp
