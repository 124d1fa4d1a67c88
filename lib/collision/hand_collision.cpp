// The only translation unit that includes FCL.
#include "graspmap/collision/hand_collision.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "capsule_mesh.hpp"
#include "distance_field.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/core/geometry.hpp"
#include "graspmap/hand/kinematics.hpp"

namespace graspmap::collision {

namespace {

using Bvh = fcl::BVHModel<fcl::OBBRSSd>;

/// The fine field's cap (m): above every radius it is compared with (the phalanges: 9 mm).
constexpr double kFineCap = 0.025;

/// Capsule of FCL (centred, along its local z) placed on the segment a-b.
fcl::Transform3d segmentFrame(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.translation() = 0.5 * (a + b);
  const Eigen::Vector3d d = b - a;
  if (d.norm() > 0.0) tf.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
  return tf;
}

double pointSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::sqrt(detail::pointSegmentDistanceSquared(p, a, b));
}

/// Distance from p to the solid box (0 inside).
double pointBoxDistance(const Eigen::Vector3d& p, const Eigen::Isometry3d& box, const Eigen::Vector3d& half) {
  const Eigen::Vector3d l = box.inverse() * p;
  return (l.cwiseAbs() - half).cwiseMax(0.0).norm();
}

}  // namespace

struct ObjectCollider::Impl {
  const object::ObjectModel* object = nullptr;
  bool mesh = false;
  bool closed = false;
  std::shared_ptr<Bvh> bvh;
  detail::TriangleTree tree;  ///< the exact capsule test (phalanges)
  detail::DistanceField sdf;
  bool have_sdf = false;
  /// Unsigned distance at a quarter of the grid spacing, built where the queries go.
  std::unique_ptr<detail::LazyUnsignedField> fine;
  // Clouds: samples bucketed in a uniform grid of cells of edge `cell`.
  double cell = 0.005;
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  Eigen::Vector3i n = Eigen::Vector3i::Zero();
  std::vector<std::uint32_t> first, ids;

  [[nodiscard]] bool fclCollide(const fcl::CollisionGeometryd& shape, const fcl::Transform3d& tf) const {
    fcl::CollisionRequestd req;
    fcl::CollisionResultd res;
    fcl::collide(&shape, tf, bvh.get(), fcl::Transform3d::Identity(), req, res);
    return res.isCollision();
  }
  [[nodiscard]] double fclDistance(const fcl::CollisionGeometryd& shape, const fcl::Transform3d& tf) const {
    fcl::DistanceRequestd req;
    req.enable_nearest_points = false;
    fcl::DistanceResultd res;
    fcl::distance(&shape, tf, bvh.get(), fcl::Transform3d::Identity(), req, res);
    return res.min_distance;
  }
  [[nodiscard]] double fclPenetration(const fcl::CollisionGeometryd& shape, const fcl::Transform3d& tf) const {
    fcl::CollisionRequestd req(100000, true);
    fcl::CollisionResultd res;
    fcl::collide(&shape, tf, bvh.get(), fcl::Transform3d::Identity(), req, res);
    double depth = 0.0;
    for (std::size_t i = 0; i < res.numContacts(); ++i) depth = std::max(depth, res.getContact(i).penetration_depth);
    return depth;
  }
  [[nodiscard]] bool inside(const Eigen::Vector3d& p) const {
    if (mesh) {
      if (!closed) return false;
      // The grid's sign decides where its error bound allows (exact node values, 1-Lipschitz
      // distance); the ray test decides the rest.
      if (have_sdf) {
        double sd_lo = 0.0, sd_hi = 0.0;
        sdf.bounds(p, sd_lo, sd_hi);
        if (sd_lo > 0.0) return false;
        if (sd_hi < 0.0) return true;
      }
      return object->distance->inside(p);
    }
    // Cloud: the side of the nearest sample's tangent plane.
    const auto& pts = object->samples.points;
    std::size_t best = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double d = (pts[i] - p).squaredNorm();
      if (d < bd) {
        bd = d;
        best = i;
      }
    }
    return !pts.empty() && (p - pts[best]).dot(object->samples.normals[best]) < 0.0;
  }
  /// Cloud samples in the cells overlapping the box [a, b]; f(sample index) returns true to stop.
  template <typename F>
  bool anySample(const Eigen::Vector3d& a, const Eigen::Vector3d& b, F&& f) const {
    Eigen::Vector3i ia, ib;
    for (int k = 0; k < 3; ++k) {
      ia[k] = std::max(0, static_cast<int>(std::floor((a[k] - lo[k]) / cell)));
      ib[k] = std::min(n[k] - 1, static_cast<int>(std::floor((b[k] - lo[k]) / cell)));
      if (ia[k] > ib[k]) return false;
    }
    for (int z = ia.z(); z <= ib.z(); ++z)
      for (int y = ia.y(); y <= ib.y(); ++y)
        for (int x = ia.x(); x <= ib.x(); ++x) {
          const auto c = static_cast<std::size_t>(x) + static_cast<std::size_t>(n.x()) * (static_cast<std::size_t>(y) + static_cast<std::size_t>(n.y()) * static_cast<std::size_t>(z));
          for (std::uint32_t i = first[c]; i < first[c + 1]; ++i)
            if (f(ids[i])) return true;
        }
    return false;
  }
  /// Cloud: smallest distance from a sample to the solid part (0 when a sample lies inside).
  template <typename Dist>
  double cloudDistance(Dist&& dist) const {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& p : object->samples.points) best = std::min(best, dist(p));
    return best;
  }
};

ObjectCollider::ObjectCollider(const object::ObjectModel& object, const ColliderOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.object = &object;
  m.mesh = object.kind == object::ObjectKind::Mesh && object.mesh.has_value();
  if (m.mesh) {
    m.closed = object.watertight && object.distance != nullptr;
    const auto& mesh = *object.mesh;
    std::vector<fcl::Vector3d> vertices(mesh.vertices.begin(), mesh.vertices.end());
    std::vector<fcl::Triangle> triangles;
    triangles.reserve(mesh.faces.size());
    for (const auto& f : mesh.faces) triangles.emplace_back(f[0], f[1], f[2]);
    m.bvh = std::make_shared<Bvh>();
    m.bvh->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
    m.bvh->addSubModel(vertices, triangles);
    m.bvh->endModel();
    m.tree = detail::TriangleTree(mesh.vertices, mesh.faces);
    if (m.closed) {
      m.sdf = detail::DistanceField(object, m.tree, options.sdf_resolution, options.sdf_margin);
      m.have_sdf = true;
      m.fine = std::make_unique<detail::LazyUnsignedField>(
          m.tree, kFineCap, object.bbox.min() - Eigen::Vector3d::Constant(options.sdf_margin),
          object.bbox.sizes() + Eigen::Vector3d::Constant(2 * options.sdf_margin), 0.25 * options.sdf_resolution);
    }
    return;
  }
  if (object.samples.size() == 0) throw InputError(object.name + ": no surface samples to collide with");
  Eigen::AlignedBox3d box;
  for (const auto& p : object.samples.points) box.extend(p);
  m.lo = box.min() - Eigen::Vector3d::Constant(m.cell);
  for (int k = 0; k < 3; ++k) m.n[k] = static_cast<int>(std::ceil((box.max()[k] - m.lo[k]) / m.cell)) + 2;
  const auto cells = static_cast<std::size_t>(m.n.x()) * static_cast<std::size_t>(m.n.y()) * static_cast<std::size_t>(m.n.z());
  m.first.assign(cells + 1, 0);
  std::vector<std::size_t> of(object.samples.size());
  for (std::size_t i = 0; i < object.samples.size(); ++i) {
    const Eigen::Vector3d g = (object.samples.points[i] - m.lo) / m.cell;
    of[i] = static_cast<std::size_t>(g.x()) + static_cast<std::size_t>(m.n.x()) * (static_cast<std::size_t>(g.y()) + static_cast<std::size_t>(m.n.y()) * static_cast<std::size_t>(g.z()));
    ++m.first[of[i] + 1];
  }
  for (std::size_t c = 1; c <= cells; ++c) m.first[c] += m.first[c - 1];
  m.ids.resize(object.samples.size());
  std::vector<std::uint32_t> fill(m.first.begin(), m.first.end() - 1);
  for (std::size_t i = 0; i < object.samples.size(); ++i) m.ids[fill[of[i]]++] = static_cast<std::uint32_t>(i);
}

ObjectCollider::~ObjectCollider() = default;

bool ObjectCollider::isMesh() const { return impl_->mesh; }

bool ObjectCollider::capsuleHitsExact(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) const {
  const Impl& m = *impl_;
  if (m.mesh) return m.tree.anyWithin(a, b, r) || m.inside(a);  // the surface within r, or wholly inside
  const Eigen::Vector3d lo = a.cwiseMin(b) - Eigen::Vector3d::Constant(r), hi = a.cwiseMax(b) + Eigen::Vector3d::Constant(r);
  const auto& pts = m.object->samples.points;
  return m.anySample(lo, hi, [&](std::uint32_t i) { return pointSegmentDistance(pts[i], a, b) <= r; }) || m.inside(a);
}

bool ObjectCollider::boxHitsExact(const Eigen::Isometry3d& pose, const Eigen::Vector3d& half) const {
  const Impl& m = *impl_;
  if (m.mesh) {
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.linear() = pose.linear();
    tf.translation() = pose.translation();
    return m.fclCollide(fcl::Boxd(2.0 * half), tf) || m.inside(pose.translation());
  }
  Eigen::AlignedBox3d ab;
  for (const Eigen::Vector3d& corner : boxCorners(-half, half)) ab.extend(pose * corner);
  const auto& pts = m.object->samples.points;
  return m.anySample(ab.min(), ab.max(), [&](std::uint32_t i) { return pointBoxDistance(pts[i], pose, half) <= 0.0; }) ||
         m.inside(pose.translation());
}

bool ObjectCollider::sphereHitsExact(const Eigen::Vector3d& c, double r) const {
  const Impl& m = *impl_;
  if (m.mesh) return m.object->distance->distance(c) <= r || m.inside(c);
  const auto& pts = m.object->samples.points;
  const Eigen::Vector3d e = Eigen::Vector3d::Constant(r);
  return m.anySample(c - e, c + e, [&](std::uint32_t i) { return (pts[i] - c).norm() <= r; }) || m.inside(c);
}

namespace {

enum class Grid : std::uint8_t { Clear, Hit, Unsure };

/// Segment [a, b] swept by radius r against the grid bounds, by bisection: a piece whose midpoint
/// lies farther than r + half its length from the surface is clear; a point closer than r is a hit.
Grid capsuleByGrid(const detail::DistanceField& sdf, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, int depth) {
  const Eigen::Vector3d mid = 0.5 * (a + b);
  const double half = 0.5 * (b - a).norm();
  double lo = 0.0, hi = 0.0;
  sdf.bounds(mid, lo, hi);
  if (lo > r + half) return Grid::Clear;
  if (hi < r) return Grid::Hit;
  if (depth == 0 || half < 0.001) return Grid::Unsure;
  const Grid g1 = capsuleByGrid(sdf, a, mid, r, depth - 1);
  if (g1 == Grid::Hit) return g1;
  const Grid g2 = capsuleByGrid(sdf, mid, b, r, depth - 1);
  if (g2 == Grid::Hit) return g2;
  return g1 == Grid::Clear && g2 == Grid::Clear ? Grid::Clear : Grid::Unsure;
}

/// The same with the fine unsigned field, for a capsule the signed grid left open: a piece whose
/// axis midpoint has a surface point closer than r is a hit (the capsule meets the surface); a
/// piece farther than r + half its length from the surface meets no triangle, so it is wholly
/// inside (a hit) or wholly outside (clear), which the signed grid's sign at the midpoint decides
/// where its bound allows.
Grid capsuleByFine(const detail::DistanceField& sdf, const detail::LazyUnsignedField& fine, const Eigen::Vector3d& a,
                   const Eigen::Vector3d& b, double r, int depth) {
  const Eigen::Vector3d mid = 0.5 * (a + b);
  const double half = 0.5 * (b - a).norm();
  double ulo = 0.0, uhi = 0.0;
  if (!fine.bounds(mid, ulo, uhi)) return Grid::Unsure;
  if (uhi < r && uhi < fine.cap()) return Grid::Hit;  // below the cap, the bound is u's own
  if (ulo > r + half) {
    double lo = 0.0, hi = 0.0;
    sdf.bounds(mid, lo, hi);
    if (lo > 0.0) return Grid::Clear;
    if (hi < 0.0) return Grid::Hit;
    return Grid::Unsure;
  }
  if (depth == 0 || half < 0.00025) return Grid::Unsure;
  const Grid g1 = capsuleByFine(sdf, fine, a, mid, r, depth - 1);
  if (g1 == Grid::Hit) return g1;
  const Grid g2 = capsuleByFine(sdf, fine, mid, b, r, depth - 1);
  if (g2 == Grid::Hit) return g2;
  return g1 == Grid::Clear && g2 == Grid::Clear ? Grid::Clear : Grid::Unsure;
}

/// A box (pose, half extents) by bisection along its longest axis: a piece whose centre lies
/// farther than its half diagonal from the surface is clear; a centre inside the solid is a hit.
Grid boxByGrid(const detail::DistanceField& sdf, const Eigen::Isometry3d& pose, const Eigen::Vector3d& half, int depth) {
  double lo = 0.0, hi = 0.0;
  sdf.bounds(pose.translation(), lo, hi);
  if (lo > half.norm()) return Grid::Clear;
  if (hi < 0.0) return Grid::Hit;
  int k = 0;
  half.maxCoeff(&k);
  if (depth == 0 || half[k] < 0.003) return Grid::Unsure;
  Eigen::Vector3d h2 = half;
  h2[k] *= 0.5;
  Grid out = Grid::Clear;
  for (const double side : {-1.0, 1.0}) {
    Eigen::Isometry3d sub = pose;
    sub.translation() += pose.linear().col(k) * (side * h2[k]);
    const Grid g = boxByGrid(sdf, sub, h2, depth - 1);
    if (g == Grid::Hit) return g;
    if (g == Grid::Unsure) out = Grid::Unsure;
  }
  return out;
}

}  // namespace

std::optional<bool> ObjectCollider::capsuleHitsByGrid(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) const {
  const Impl& m = *impl_;
  if (!m.have_sdf) return std::nullopt;
  Grid g = capsuleByGrid(m.sdf, a, b, r, 8);
  if (g == Grid::Unsure && m.fine) g = capsuleByFine(m.sdf, *m.fine, a, b, r, 10);
  if (g == Grid::Unsure) return std::nullopt;
  return g == Grid::Hit;
}

std::optional<bool> ObjectCollider::boxHitsByGrid(const Eigen::Isometry3d& pose, const Eigen::Vector3d& half) const {
  const Impl& m = *impl_;
  if (!m.have_sdf) return std::nullopt;
  // One level only: below it FCL's box-triangle test is cheaper than more grid queries
  // (bench: BM_CollisionPalm*).
  const Grid g = boxByGrid(m.sdf, pose, half, 0);
  if (g == Grid::Unsure) return std::nullopt;
  return g == Grid::Hit;
}

std::optional<bool> ObjectCollider::sphereHitsByGrid(const Eigen::Vector3d& c, double r) const {
  double lo = 0.0, hi = 0.0;
  if (!gridBounds(c, lo, hi)) return std::nullopt;
  if (hi < r) return true;
  if (lo > r) return false;
  return std::nullopt;
}

bool ObjectCollider::capsuleHits(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) const {
  const auto g = capsuleHitsByGrid(a, b, r);
  return g ? *g : capsuleHitsExact(a, b, r);
}

bool ObjectCollider::boxHits(const Eigen::Isometry3d& pose, const Eigen::Vector3d& half) const {
  const auto g = boxHitsByGrid(pose, half);
  return g ? *g : boxHitsExact(pose, half);
}

bool ObjectCollider::sphereHits(const Eigen::Vector3d& c, double r) const {
  const auto g = sphereHitsByGrid(c, r);
  return g ? *g : sphereHitsExact(c, r);
}

double ObjectCollider::capsuleClearance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) const {
  const Impl& m = *impl_;
  if (!m.mesh) {
    if (m.inside(a)) return -r;
    return m.cloudDistance([&](const Eigen::Vector3d& p) { return pointSegmentDistance(p, a, b); }) - r;
  }
  const double len = (b - a).norm();
  if (!capsuleHitsExact(a, b, r)) return len > 0.0 ? m.fclDistance(fcl::Capsuled(r, len), segmentFrame(a, b)) : m.object->distance->distance(a) - r;
  if (!m.closed) return len > 0.0 ? -m.fclPenetration(fcl::Capsuled(r, len), segmentFrame(a, b)) : m.object->distance->distance(a) - r;
  // Depth: r minus the smallest signed distance along the axis (sampled every 0.25 mm).
  const int k = std::max(1, static_cast<int>(std::ceil(len / 0.00025)));
  double sd = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= k; ++i) sd = std::min(sd, m.object->distance->signedDistance(a + (b - a) * (static_cast<double>(i) / k)));
  return std::min(0.0, sd - r);
}

double ObjectCollider::boxClearance(const Eigen::Isometry3d& pose, const Eigen::Vector3d& half) const {
  const Impl& m = *impl_;
  if (!m.mesh) {
    if (m.inside(pose.translation())) return -half.minCoeff();
    return m.cloudDistance([&](const Eigen::Vector3d& p) { return pointBoxDistance(p, pose, half); });
  }
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.linear() = pose.linear();
  tf.translation() = pose.translation();
  const fcl::Boxd box(2.0 * half);
  if (!boxHitsExact(pose, half)) return m.fclDistance(box, tf);
  return -m.fclPenetration(box, tf);
}

double ObjectCollider::sphereClearance(const Eigen::Vector3d& c, double r) const {
  const Impl& m = *impl_;
  if (!m.mesh) {
    const double d = m.cloudDistance([&](const Eigen::Vector3d& p) { return (p - c).norm(); });
    return m.inside(c) ? -(r + d) : d - r;
  }
  const double d = m.object->distance->distance(c);
  return m.inside(c) ? -(r + d) : d - r;
}

const char* toString(PartKind k) noexcept {
  switch (k) {
    case PartKind::Palm: return "palm";
    case PartKind::Link: return "link";
    case PartKind::Fingertip: return "fingertip";
  }
  return "?";
}

const char* toString(Verdict v) noexcept {
  switch (v) {
    case Verdict::Clear: return "clear";
    case Verdict::PalmHitsObject: return "palm_hits_object";
    case Verdict::LinkHitsObject: return "link_hits_object";
    case Verdict::FingertipHitsObject: return "fingertip_hits_object";
    case Verdict::FingersCollide: return "fingers_collide";
  }
  return "?";
}

std::string Part::name(const hand::HandModel& hand) const {
  if (kind == PartKind::Palm) return "palm[" + std::to_string(index) + "]";
  const std::string f = finger >= 0 && finger < static_cast<int>(hand.fingers.size()) ? hand.fingers[static_cast<std::size_t>(finger)].name : "?";
  if (kind == PartKind::Fingertip) return f + ".tip";
  return f + ".link[" + std::to_string(index) + "]";
}

std::vector<Part> placeHand(const hand::HandModel& hand, const Eigen::Isometry3d& T, const std::vector<Eigen::VectorXd>& q,
                            const std::vector<bool>& contact) {
  std::vector<Part> parts;
  for (std::size_t b = 0; b < hand.palm.size(); ++b) {
    Part p;
    p.kind = PartKind::Palm;
    p.index = static_cast<int>(b);
    p.box = T * hand.palm[b].pose;
    p.half = hand.palm[b].half_extents;
    parts.push_back(p);
  }
  for (std::size_t f = 0; f < hand.fingers.size(); ++f) {
    const hand::Finger& finger = hand.fingers[f];
    const Eigen::VectorXd qf = f < q.size() && q[f].size() == finger.dofs() ? q[f] : finger.restConfiguration();
    placeFinger(hand, T, f, qf, f < contact.size() && contact[f], parts);
  }
  return parts;
}

void placeFinger(const hand::HandModel& hand, const Eigen::Isometry3d& T, std::size_t f, const Eigen::VectorXd& qf, bool in_contact,
                 std::vector<Part>& parts) {
  const hand::Finger& finger = hand.fingers.at(f);
  const hand::FingerPose fp = hand::forwardKinematics(finger, qf);
  for (std::size_t l = 0; l < finger.links.size(); ++l) {
    const hand::Capsule& cap = finger.links[l];
    const Eigen::Isometry3d Tf = cap.frame < 0 ? finger.base : fp.frames[static_cast<std::size_t>(cap.frame)];
    Part p;
    p.kind = PartKind::Link;
    p.finger = static_cast<int>(f);
    p.index = static_cast<int>(l);
    p.a = T * (Tf * cap.a);
    p.b = T * (Tf * cap.b);
    p.radius = cap.radius;
    parts.push_back(p);
  }
  if (hand.fingertip_radius > 0.0) {
    Part p;
    p.kind = PartKind::Fingertip;
    p.finger = static_cast<int>(f);
    p.a = p.b = T * fp.tip;
    p.radius = hand.fingertip_radius;
    p.in_contact = in_contact;
    parts.push_back(p);
  }
}

double segmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  // Closest points of two segments (Ericson, Real-Time Collision Detection, 5.1.9).
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  constexpr double tiny = 1e-18;
  if (a <= tiny && e <= tiny) return r.norm();
  if (a <= tiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= tiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > tiny ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + d1 * s) - (q0 + d2 * t)).norm();
}

double partDistance(const Part& p, const Part& q) {
  if (p.kind == PartKind::Palm || q.kind == PartKind::Palm) throw std::logic_error("partDistance: palm boxes are not supported");
  return std::max(0.0, segmentDistance(p.a, p.b, q.a, q.b) - p.radius - q.radius);
}

namespace {

/// A tip in contact touches the surface: only a penetration beyond the tolerance counts.
double sphereRadius(const Part& p, const CheckOptions& o) {
  return p.in_contact ? p.radius - o.contact_tolerance : p.radius;
}

std::optional<bool> partHitsByGrid(const ObjectCollider& object, const Part& p, const CheckOptions& o) {
  switch (p.kind) {
    case PartKind::Palm: return object.boxHitsByGrid(p.box, p.half);
    case PartKind::Link: return object.capsuleHitsByGrid(p.a, p.b, p.radius);
    case PartKind::Fingertip: return object.sphereHitsByGrid(p.a, sphereRadius(p, o));
  }
  return false;
}

bool partHitsExact(const ObjectCollider& object, const Part& p, const CheckOptions& o) {
  switch (p.kind) {
    case PartKind::Palm: return object.boxHitsExact(p.box, p.half);
    case PartKind::Link: return object.capsuleHitsExact(p.a, p.b, p.radius);
    case PartKind::Fingertip: return object.sphereHitsExact(p.a, sphereRadius(p, o));
  }
  return false;
}

Verdict objectVerdict(PartKind k) {
  switch (k) {
    case PartKind::Palm: return Verdict::PalmHitsObject;
    case PartKind::Link: return Verdict::LinkHitsObject;
    case PartKind::Fingertip: return Verdict::FingertipHitsObject;
  }
  return Verdict::Clear;
}

}  // namespace

CheckResult checkHand(const ObjectCollider& object, const std::vector<Part>& parts, const CheckOptions& options) {
  // Two passes with the same answer as testing each part exactly: first the grid's certain
  // answers (a certain hit anywhere ends the check before any exact test), then the exact tests
  // of the parts the grid left open. Within a pass: palm, links, fingertips, each in order.
  constexpr std::size_t kSmall = 64;
  std::array<bool, kSmall> open_small{};
  std::vector<bool> open_large(parts.size() > kSmall ? parts.size() : 0, false);
  auto open = [&](std::size_t i) -> bool { return parts.size() > kSmall ? open_large[i] : open_small[i]; };
  auto setOpen = [&](std::size_t i) {
    if (parts.size() > kSmall) {
      open_large[i] = true;
    } else {
      open_small[i] = true;
    }
  };
  constexpr PartKind kOrder[] = {PartKind::Palm, PartKind::Link, PartKind::Fingertip};
  for (PartKind kind : kOrder)
    for (std::size_t i = 0; i < parts.size(); ++i) {
      if (parts[i].kind != kind) continue;
      const auto g = partHitsByGrid(object, parts[i], options);
      if (!g) {
        setOpen(i);
      } else if (*g) {
        return {objectVerdict(kind), static_cast<int>(i), -1};
      }
    }
  for (PartKind kind : kOrder)
    for (std::size_t i = 0; i < parts.size(); ++i)
      if (parts[i].kind == kind && open(i) && partHitsExact(object, parts[i], options))
        return {objectVerdict(kind), static_cast<int>(i), -1};
  return checkFingers(parts);
}

bool ObjectCollider::gridBounds(const Eigen::Vector3d& p, double& lo, double& hi) const {
  const Impl& m = *impl_;
  if (!m.have_sdf) return false;
  m.sdf.bounds(p, lo, hi);
  return true;
}

bool linksCertainlyHit(const ObjectCollider& object, const std::vector<Part>& parts) {
  // A point is a certain hit when the grid's upper bound there is below the radius
  // (sphereHitsByGrid). The midpoints first; a link whose midpoint lies farther than the radius
  // plus half the axis has no such point (sd is 1-Lipschitz and the bounds are sound), so its
  // other points are not asked: the same answer.
  constexpr std::size_t kSmall = 16;
  std::array<char, kSmall> open_small{};
  std::vector<char> open_large(parts.size() > kSmall ? parts.size() : 0, 0);
  char* open = parts.size() > kSmall ? open_large.data() : open_small.data();
  double lo = 0.0, hi = 0.0;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const Part& p = parts[i];
    if (p.kind != PartKind::Link) continue;
    if (!object.gridBounds(0.5 * (p.a + p.b), lo, hi)) return false;  // no grid: nothing is certain
    if (hi < p.radius) return true;
    open[i] = lo > p.radius + 0.5 * (p.b - p.a).norm() ? 0 : 1;
  }
  constexpr double kRest[] = {0.0, 1.0, 0.25, 0.75};
  for (const double t : kRest)
    for (std::size_t i = 0; i < parts.size(); ++i) {
      if (!open[i]) continue;
      const Part& p = parts[i];
      object.gridBounds(p.a + (p.b - p.a) * t, lo, hi);
      if (hi < p.radius) return true;
    }
  return false;
}

CheckResult checkFingers(const std::vector<Part>& parts) {
  // Each part's bounding sphere (axis midpoint; half the axis plus the radius) skips the pairs
  // that are certainly apart before the segment distance: the same answer, cheaper.
  constexpr std::size_t kSmall = 64;
  std::array<Eigen::Vector3d, kSmall> centre_small;
  std::array<double, kSmall> reach_small{};
  std::vector<Eigen::Vector3d> centre_large(parts.size() > kSmall ? parts.size() : 0);
  std::vector<double> reach_large(centre_large.size());
  Eigen::Vector3d* centre = parts.size() > kSmall ? centre_large.data() : centre_small.data();
  double* reach = parts.size() > kSmall ? reach_large.data() : reach_small.data();
  for (std::size_t i = 0; i < parts.size(); ++i) {
    centre[i] = 0.5 * (parts[i].a + parts[i].b);
    reach[i] = 0.5 * (parts[i].b - parts[i].a).norm() + parts[i].radius;
  }
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (parts[i].kind == PartKind::Palm) continue;
    for (std::size_t j = i + 1; j < parts.size(); ++j) {
      if (parts[j].kind == PartKind::Palm || parts[j].finger == parts[i].finger) continue;
      const double apart = reach[i] + reach[j] + 1e-9;
      if ((centre[i] - centre[j]).squaredNorm() > apart * apart) continue;
      if (segmentDistance(parts[i].a, parts[i].b, parts[j].a, parts[j].b) <= parts[i].radius + parts[j].radius) {
        return {Verdict::FingersCollide, static_cast<int>(i), static_cast<int>(j)};
      }
    }
  }
  return {};
}

std::pair<int, int> firstMeeting(std::span<const Part> a, std::span<const Part> b) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Part& p = a[i];
    if (p.kind == PartKind::Palm) continue;
    const Eigen::Vector3d cp = 0.5 * (p.a + p.b);
    const double rp = 0.5 * (p.b - p.a).norm() + p.radius;
    for (std::size_t j = 0; j < b.size(); ++j) {
      const Part& q = b[j];
      if (q.kind == PartKind::Palm || q.finger == p.finger) continue;
      const double apart = rp + 0.5 * (q.b - q.a).norm() + q.radius + 1e-9;
      if ((cp - 0.5 * (q.a + q.b)).squaredNorm() > apart * apart) continue;
      if (segmentDistance(p.a, p.b, q.a, q.b) <= p.radius + q.radius) return {static_cast<int>(i), static_cast<int>(j)};
    }
  }
  return {-1, -1};
}

std::vector<PartReport> reportHand(const ObjectCollider& object, const hand::HandModel& hand, const std::vector<Part>& parts,
                                   const CheckOptions& options) {
  std::vector<PartReport> out;
  for (const Part& p : parts) {
    PartReport r;
    r.name = p.name(hand);
    r.kind = p.kind;
    switch (p.kind) {
      case PartKind::Palm: r.clearance = object.boxClearance(p.box, p.half); break;
      case PartKind::Link: r.clearance = object.capsuleClearance(p.a, p.b, p.radius); break;
      case PartKind::Fingertip: r.clearance = object.sphereClearance(p.a, p.radius); break;
    }
    switch (p.kind) {
      case PartKind::Palm: r.collides = object.boxHitsExact(p.box, p.half); break;
      case PartKind::Link: r.collides = object.capsuleHitsExact(p.a, p.b, p.radius); break;
      case PartKind::Fingertip:
        r.collides = object.sphereHitsExact(p.a, p.in_contact ? p.radius - options.contact_tolerance : p.radius);
        break;
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace graspmap::collision
