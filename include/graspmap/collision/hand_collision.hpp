#pragma once
/// Collision of the whole hand with the object and with itself (DESIGN.md section 3 step 4):
/// palm boxes, every phalanx capsule, the fingertip spheres, each finger against the others.
/// Exact against the mesh (FCL: shapes against a bounding-volume hierarchy of the triangles, plus
/// the mesh's inside test for a part wholly inside the solid); a signed-distance grid answers
/// first where it can decide soundly. Point clouds: the object is its surface samples (a part
/// collides when a sample lies in it or its reference point is inside by the nearest sample's
/// normal; docs/collision.md). Frames: object frame, metres.
/// FCL and CGAL stay in lib/collision; this header needs Eigen only.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/hand/hand_model.hpp"
#include "graspmap/object/object_model.hpp"

namespace graspmap::collision {

struct ColliderOptions {
  double sdf_resolution = 0.004;  ///< pre-filter grid spacing (m)
  double sdf_margin = 0.05;       ///< grid extends this far beyond the object's box (m)
};

/// Immutable after construction and shared between threads.
class ObjectCollider {
 public:
  ObjectCollider(const object::ObjectModel& object, const ColliderOptions& options = {});
  ~ObjectCollider();
  ObjectCollider(const ObjectCollider&) = delete;
  ObjectCollider& operator=(const ObjectCollider&) = delete;

  /// Solid capsule (segment a-b, radius r) meets the object (touching counts).
  [[nodiscard]] bool capsuleHits(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) const;
  /// Solid box (pose: centre and axes; half extents) meets the object.
  [[nodiscard]] bool boxHits(const Eigen::Isometry3d& pose, const Eigen::Vector3d& half) const;
  /// Solid sphere meets the object.
  [[nodiscard]] bool sphereHits(const Eigen::Vector3d& c, double r) const;
  /// The same three without the grid pre-filter (the exact test alone; for tests and `pose`).
  /// The grid's answer alone: a certain hit or a certain miss, or nothing where its error bound
  /// (or the object: no grid for point clouds and open meshes) leaves the question open.
  [[nodiscard]] std::optional<bool> capsuleHitsByGrid(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) const;
  [[nodiscard]] std::optional<bool> boxHitsByGrid(const Eigen::Isometry3d& pose, const Eigen::Vector3d& half) const;
  [[nodiscard]] std::optional<bool> sphereHitsByGrid(const Eigen::Vector3d& c, double r) const;
  /// The signed grid's sound bounds lo <= sd(p) <= hi (sphereHitsByGrid's); false without a grid.
  bool gridBounds(const Eigen::Vector3d& p, double& lo, double& hi) const;
  [[nodiscard]] bool capsuleHitsExact(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) const;
  [[nodiscard]] bool boxHitsExact(const Eigen::Isometry3d& pose, const Eigen::Vector3d& half) const;
  [[nodiscard]] bool sphereHitsExact(const Eigen::Vector3d& c, double r) const;

  /// Signed clearance of a part (diagnostics, slower): distance to the surface when the part is
  /// clear (> 0), minus the penetration depth when it is not (<= 0).
  [[nodiscard]] double capsuleClearance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) const;
  [[nodiscard]] double boxClearance(const Eigen::Isometry3d& pose, const Eigen::Vector3d& half) const;
  [[nodiscard]] double sphereClearance(const Eigen::Vector3d& c, double r) const;

  /// The object is a mesh (exact geometry) rather than a cloud's samples.
  [[nodiscard]] bool isMesh() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

enum class PartKind : std::uint8_t { Palm, Link, Fingertip };
[[nodiscard]] const char* toString(PartKind k) noexcept;

/// One collision primitive of a placed hand, in the object frame.
struct Part {
  PartKind kind = PartKind::Link;
  int finger = -1;  ///< hand finger index; -1 for a palm box
  int index = 0;    ///< palm box index, or link index within the finger (fingertip: 0)
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();  ///< capsule axis; sphere: a = b = centre
  double radius = 0.0;
  Eigen::Isometry3d box = Eigen::Isometry3d::Identity();  ///< palm box pose
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
  /// Fingertip of a finger in contact: the sphere touches the surface there and may not
  /// penetrate by more than the contact tolerance.
  bool in_contact = false;
  [[nodiscard]] std::string name(const hand::HandModel& hand) const;  ///< e.g. "index.link[2]", "palm[0]", "thumb.tip"
};

/// The collision primitives of the hand at pose T (hand frame in the object frame) with the
/// actuated joint values q[f] of every hand finger (empty: the finger's rest configuration).
/// `contact[f]` marks the fingers whose tips are in contact.
[[nodiscard]] std::vector<Part> placeHand(const hand::HandModel& hand, const Eigen::Isometry3d& T,
                                          const std::vector<Eigen::VectorXd>& q, const std::vector<bool>& contact);

/// The parts of hand finger f alone (links, then the fingertip) at actuated joint values q.
void placeFinger(const hand::HandModel& hand, const Eigen::Isometry3d& T, std::size_t f, const Eigen::VectorXd& q,
                 bool in_contact, std::vector<Part>& out);

struct CheckOptions {
  /// A fingertip in contact may come closer to the surface than its radius by this much (m).
  double contact_tolerance = 0.0005;
};

enum class Verdict : std::uint8_t { Clear, PalmHitsObject, LinkHitsObject, FingertipHitsObject, FingersCollide };
[[nodiscard]] const char* toString(Verdict v) noexcept;

struct CheckResult {
  Verdict verdict = Verdict::Clear;
  int part = -1;   ///< index into the parts of the first failure
  int other = -1;  ///< FingersCollide: the other part
};

/// Object first (palm, links, tips in that order), then finger against finger (parts of different
/// fingers, capsules and spheres; the palm is not tested against the fingers). Stops at the first
/// failure. Deterministic.
[[nodiscard]] CheckResult checkHand(const ObjectCollider& object, const std::vector<Part>& parts,
                                    const CheckOptions& options = {});

/// A quick certain hit among the link capsules of `parts`: true when the signed-distance grid
/// proves, at one of five points along some link's axis (the middle, the ends, the quarters), that
/// the sphere of the capsule's radius there meets the object — then that capsule does, and
/// checkHand's verdict is LinkHitsObject or an earlier part's hit (the search only asks whether
/// the parts are clear). False proves nothing.
[[nodiscard]] bool linksCertainlyHit(const ObjectCollider& object, const std::vector<Part>& parts);

/// Finger against finger only: parts of different fingers (capsules and spheres) that meet.
[[nodiscard]] CheckResult checkFingers(const std::vector<Part>& parts);

/// checkFingers' pair test between two sets of parts: the first (i in a, j in b) of different
/// fingers that meet (palm boxes skipped), or {-1, -1}. A set of parts is clear finger against
/// finger exactly when every two of its fingers' sets are: the search caches these verdicts per
/// pair of contacts.
[[nodiscard]] std::pair<int, int> firstMeeting(std::span<const Part> a, std::span<const Part> b);

/// Every part's verdict with its clearance (for `graspmap pose`).
struct PartReport {
  std::string name;
  PartKind kind;
  bool collides = false;
  double clearance = 0.0;  ///< m: > 0 distance to the object, <= 0 minus the penetration depth
};
[[nodiscard]] std::vector<PartReport> reportHand(const ObjectCollider& object, const hand::HandModel& hand,
                                                 const std::vector<Part>& parts, const CheckOptions& options = {});

/// Distance between the two parts' solids (>= 0; 0 when they meet). Palm boxes are not supported.
[[nodiscard]] double partDistance(const Part& p, const Part& q);

/// Closest distance between segments [p0, p1] and [q0, q1] (m).
[[nodiscard]] double segmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                                     const Eigen::Vector3d& q1);

}  // namespace graspmap::collision
