#include "graspmap/map/grasp_map.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <string>

#include "graspmap/core/error.hpp"
#include "graspmap/map/nearest.hpp"
#include "map_checks.hpp"

namespace graspmap::map {

namespace {

/// |‖x‖ − 1| allowed for the unit vectors and quaternions stored as f32 (about 800 f32 ulps at 1).
constexpr double kUnitTolerance = 1e-4;
/// |‖g‖ − 1| allowed for the f64 gravity direction.
constexpr double kGravityUnitTolerance = 1e-6;
/// A pose's position may lie this far (times 1 + |centre|, m) outside its voxel: f32 rounding.
constexpr double kPositionSlack = 1e-6;
/// Relative tolerance of a stored nearest distance (f32) against sigma sqrt(d2).
constexpr double kDistanceTolerance = 1e-6;
/// Where a map's geometry may lie: every coordinate of the grid origin and of the object record
/// within this distance of the object frame's origin (m), the voxel edge in [kMinSigma, kMaxSigma].
/// Far beyond any hand's work; what the runtime derives from them (the selector's line of voxels,
/// the replay's contact grid) stays bounded.
constexpr double kMaxCoordinate = 1000.0;
constexpr double kMinSigma = 1e-4, kMaxSigma = 1.0;

std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", x);
  return b;
}

template <typename V>
std::string vec(const V& v) {
  std::string s = "(";
  for (Eigen::Index k = 0; k < v.size(); ++k) s += (k ? ", " : "") + num(static_cast<double>(v[k]));
  return s + ")";
}

std::string quat(const Eigen::Quaternionf& q) {
  return vec(Eigen::Vector4f(q.w(), q.x(), q.y(), q.z()));
}

std::string voxelName(const GridDims& d, std::size_t v) {
  const auto a = d.ijk(v);
  return "voxel " + std::to_string(v) + " (" + std::to_string(a[0]) + "," + std::to_string(a[1]) + "," +
         std::to_string(a[2]) + ")";
}

}  // namespace

bool PoseRecord::operator==(const PoseRecord& o) const {
  return orientation.coeffs() == o.orientation.coeffs() && position == o.position && epsilon == o.epsilon &&
         ricr_samples == o.ricr_samples && ricr_area == o.ricr_area && q_goal == o.q_goal && contacts == o.contacts;
}

bool HandRecord::operator==(const HandRecord& o) const {
  return name == o.name && tcp == o.tcp && proxy_spheres == o.proxy_spheres;
}

bool ObjectRecord::operator==(const ObjectRecord& o) const {
  return center_of_mass == o.center_of_mass && gravity == o.gravity && cylinder_radius == o.cylinder_radius &&
         cylinder_h_top == o.cylinder_h_top && cylinder_h_bottom == o.cylinder_h_bottom && bbox_min == o.bbox_min &&
         bbox_max == o.bbox_max && torque_scale == o.torque_scale && sample_points == o.sample_points &&
         sample_normals == o.sample_normals && region_points == o.region_points && region_normals == o.region_normals;
}

bool GraspMap::operator==(const GraspMap& o) const {
  return origin == o.origin && sigma == o.sigma && dims.nx == o.dims.nx && dims.ny == o.dims.ny &&
         dims.nz == o.dims.nz && fingers == o.fingers && finger_dofs == o.finger_dofs && voxel_first == o.voxel_first &&
         voxel_count == o.voxel_count && poses == o.poses && nearest == o.nearest &&
         nearest_distance == o.nearest_distance && zone_inscribed == o.zone_inscribed &&
         zone_circumscribed == o.zone_circumscribed && object == o.object && hand == o.hand &&
         provenance == o.provenance;
}

Eigen::Vector3d GraspMap::voxelCenter(std::size_t idx) const {
  const auto a = dims.ijk(idx);
  return origin + sigma * (Eigen::Vector3d(a[0], a[1], a[2]) + Eigen::Vector3d::Constant(0.5));
}

std::size_t GraspMap::validVoxels() const {
  std::size_t n = 0;
  for (auto c : voxel_count) n += c > 0 ? 1 : 0;
  return n;
}

Eigen::Vector3d GraspMap::poseTcp(std::size_t i) const {
  return poseTcp(poses[i]);
}

Eigen::Vector3d GraspMap::poseTcp(const PoseRecord& p) const {
  return p.position.cast<double>() + p.orientation.cast<double>().toRotationMatrix() * hand.tcp;
}

std::string GraspMap::provenanceValue(const std::string& key) const {
  for (const auto& [k, v] : provenance) {
    if (k == key) return v;
  }
  return "";
}

std::uint32_t GraspMap::totalDofs() const {
  std::uint32_t n = 0;
  for (auto d : finger_dofs) n += d;
  return n;
}

namespace {

/// Throws "<src>: inconsistent map: <what>".
struct Inconsistent {
  const std::string& src;
  [[noreturn]] void operator()(const std::string& what) const { throw InputError(src + ": inconsistent map: " + what); }
};

/// The object record (DESIGN.md section 3 step 1): finite, gravity and normals unit, a box with
/// min <= max, an inscribed cylinder of non-negative size, a torque scale > 0.
void validateObject(const ObjectRecord& ob, const Inconsistent& fail) {
  if (!ob.center_of_mass.allFinite()) fail("object center_of_mass = " + vec(ob.center_of_mass) + ": must be finite");
  if (!ob.gravity.allFinite() || !(std::abs(ob.gravity.norm() - 1.0) <= kGravityUnitTolerance)) {
    fail("object gravity = " + vec(ob.gravity) + ": must be a unit vector");
  }
  for (const auto& [name, x] : {std::pair<const char*, double>{"cylinder_radius", ob.cylinder_radius},
                                {"cylinder_h_top", ob.cylinder_h_top},
                                {"cylinder_h_bottom", ob.cylinder_h_bottom}}) {
    if (!std::isfinite(x) || !(x >= 0.0))
      fail(std::string("object ") + name + " = " + num(x) + ": must be finite and >= 0");
  }
  if (!ob.bbox_min.allFinite() || !ob.bbox_max.allFinite() || !(ob.bbox_min.array() <= ob.bbox_max.array()).all()) {
    fail("object bbox " + vec(ob.bbox_min) + " .. " + vec(ob.bbox_max) + ": must be finite with min <= max");
  }
  if (!std::isfinite(ob.torque_scale) || !(ob.torque_scale > 0.0)) {
    fail("object torque_scale = " + num(ob.torque_scale) + ": must be finite and > 0");
  }
  if (!(ob.bbox_min.cwiseAbs().maxCoeff() <= kMaxCoordinate && ob.bbox_max.cwiseAbs().maxCoeff() <= kMaxCoordinate)) {
    fail("object bbox " + vec(ob.bbox_min) + " .. " + vec(ob.bbox_max) + ": must lie within " + num(kMaxCoordinate) +
         " m of the origin");
  }
  // The samples are float copies of points of the object whose box this is: inside it up to the
  // rounding of a float (a sample far outside turns the runtime's contact tests meaningless).
  const double slack = 1e-6 * (1.0 + std::max(ob.bbox_min.cwiseAbs().maxCoeff(), ob.bbox_max.cwiseAbs().maxCoeff()));
  const Eigen::Vector3d lo = ob.bbox_min.array() - slack, hi = ob.bbox_max.array() + slack;
  if (!((ob.center_of_mass.array() >= lo.array()).all() && (ob.center_of_mass.array() <= hi.array()).all())) {
    fail("object center_of_mass = " + vec(ob.center_of_mass) + " lies outside the object's bbox " + vec(ob.bbox_min) +
         " .. " + vec(ob.bbox_max));
  }
  const double diagonal = (ob.bbox_max - ob.bbox_min).norm() + slack;
  for (const auto& [name, x] : {std::pair<const char*, double>{"cylinder_radius", ob.cylinder_radius},
                                {"cylinder_h_top", ob.cylinder_h_top},
                                {"cylinder_h_bottom", ob.cylinder_h_bottom}}) {
    if (!(x <= diagonal))
      fail(std::string("object ") + name + " = " + num(x) + ": larger than the object's bbox (diagonal " +
           num(diagonal) + " m)");
  }
  if (ob.sample_points.size() != ob.sample_normals.size()) fail("object sample points and normals differ in length");
  for (std::size_t s = 0; s < ob.sample_points.size(); ++s) {
    if (!ob.sample_points[s].allFinite())
      fail("object sample " + std::to_string(s) + " point = " + vec(ob.sample_points[s]) + ": must be finite");
    const Eigen::Vector3d p = ob.sample_points[s].cast<double>();
    if (!((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all())) {
      fail("object sample " + std::to_string(s) + " point = " + vec(ob.sample_points[s]) +
           " lies outside the object's bbox " + vec(ob.bbox_min) + " .. " + vec(ob.bbox_max));
    }
    const Eigen::Vector3f& nrm = ob.sample_normals[s];
    if (!nrm.allFinite() || !(std::abs(nrm.cast<double>().norm() - 1.0) <= kUnitTolerance)) {
      fail("object sample " + std::to_string(s) + " normal = " + vec(nrm) + ": must be a unit vector");
    }
  }
  // The region surface: empty, or the samples above followed by dense ones, as those are.
  if (ob.region_points.size() != ob.region_normals.size()) fail("object region points and normals differ in length");
  if (ob.region_points.empty()) return;
  if (ob.region_points.size() < ob.sample_points.size())
    fail("object region surface has " + std::to_string(ob.region_points.size()) + " samples, fewer than the " +
         std::to_string(ob.sample_points.size()) + " object samples it starts with");
  for (std::size_t s = 0; s < ob.region_points.size(); ++s) {
    const Eigen::Vector3f &pt = ob.region_points[s], &nrm = ob.region_normals[s];
    if (s < ob.sample_points.size() && (pt != ob.sample_points[s] || nrm != ob.sample_normals[s]))
      fail("object region sample " + std::to_string(s) + " is not object sample " + std::to_string(s));
    const Eigen::Vector3d p = pt.cast<double>();
    if (!pt.allFinite() || !((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all()))
      fail("object region sample " + std::to_string(s) + " point = " + vec(pt) + " lies outside the object's bbox " +
           vec(ob.bbox_min) + " .. " + vec(ob.bbox_max));
    if (!nrm.allFinite() || !(std::abs(nrm.cast<double>().norm() - 1.0) <= kUnitTolerance))
      fail("object region sample " + std::to_string(s) + " normal = " + vec(nrm) + ": must be a unit vector");
  }
}

/// A pose's region points (when the map has a region surface): ricr_samples[f] ascending indices
/// per finger into it, finger f's holding the prototype's contact.
template <class Where>
void validateRegion(const GraspMap& m, const PoseRecord& p, const Where& where, const Inconsistent& fail) {
  const std::size_t surface = m.object.region_points.size();
  if (surface == 0) {
    if (!p.region.empty()) fail(where() + ": stores region points, but the map has no region surface");
    return;
  }
  std::uint64_t total = 0;
  for (const auto s : p.ricr_samples) total += s;
  if (total != p.region.size())
    fail(where() + ": ricr_samples sum to " + std::to_string(total) + ", but " + std::to_string(p.region.size()) +
         " region points are stored");
  std::size_t at = 0;
  for (std::size_t f = 0; f < m.fingers.size(); ++f) {
    bool holds_contact = false;
    for (std::uint32_t k = 0; k < p.ricr_samples[f]; ++k, ++at) {
      const std::uint32_t s = p.region[at];
      if (s >= surface)
        fail(where() + ": region point " + std::to_string(s) + " of " + m.fingers[f] + " is not one of the " +
             std::to_string(surface) + " region samples");
      if (k > 0 && !(s > p.region[at - 1])) fail(where() + ": region points of " + m.fingers[f] + " are not ascending");
      holds_contact = holds_contact || s == p.contacts[f];
    }
    if (!holds_contact)
      fail(where() + ": the region of " + m.fingers[f] + " does not hold its contact sample " +
           std::to_string(p.contacts[f]));
  }
}

}  // namespace

namespace detail {

/// One pose, named by its index and its voxel: a unit quaternion with w >= 0 (DESIGN.md
/// section 2), a position in its voxel (the generator evaluates voxel centres), a force-closure
/// grasp (epsilon > 0), regions no larger than the sample set, finite areas and joint values.
void validatePose(const GraspMap& m, const std::string& src, std::size_t v, std::size_t i, const PoseRecord& p) {
  const Inconsistent fail{src};
  const std::size_t samples = m.object.sample_points.size();
  const std::size_t region_samples = std::max(samples, m.object.region_points.size());
  const Eigen::Vector3d centre = m.voxelCenter(v);
  const double slack = kPositionSlack * (1.0 + centre.cwiseAbs().maxCoeff());
  const auto where = [&] { return "pose " + std::to_string(i) + " (" + voxelName(m.dims, v) + ")"; };
  if (p.ricr_samples.size() != m.fingers.size() || p.ricr_area.size() != m.fingers.size() ||
      p.q_goal.size() != m.totalDofs() || p.contacts.size() != m.fingers.size()) {
    fail("pose " + std::to_string(i) + " has the wrong number of per-finger values");
  }
  for (const auto c : p.contacts)
    if (c >= samples)
      fail("pose " + std::to_string(i) + " names contact sample " + std::to_string(c) + " of " +
           std::to_string(samples));
  const Eigen::Vector4f q = p.orientation.coeffs();  // x, y, z, w
  if (!q.allFinite() || !(std::abs(q.cast<double>().norm() - 1.0) <= kUnitTolerance)) {
    fail(where() + ": orientation (w, x, y, z) = " + quat(p.orientation) +
         ": must be a unit quaternion (|norm - 1| <= " + num(kUnitTolerance) + ")");
  }
  if (!(p.orientation.w() >= 0.0f))
    fail(where() + ": orientation (w, x, y, z) = " + quat(p.orientation) + ": stored with w >= 0");
  if (!p.position.allFinite()) fail(where() + ": position = " + vec(p.position) + ": must be finite");
  if (!((p.position.cast<double>() - centre).cwiseAbs().maxCoeff() <= 0.5 * m.sigma + slack)) {
    fail(where() + ": position = " + vec(p.position) + " lies outside its voxel (centre " + vec(centre) + ", edge " +
         num(m.sigma) + ")");
  }
  if (!std::isfinite(p.epsilon) || !(p.epsilon > 0.0f)) {
    fail(where() + ": epsilon = " + num(p.epsilon) +
         ": a stored grasp is force closure, epsilon must be finite and > 0");
  }
  for (std::size_t f = 0; f < m.fingers.size(); ++f) {
    if (p.ricr_samples[f] > region_samples) {
      fail(where() + ": ricr_samples[" + m.fingers[f] + "] = " + std::to_string(p.ricr_samples[f]) +
           ": more than the " + std::to_string(region_samples) + " samples of the region surface");
    }
    if (!std::isfinite(p.ricr_area[f]) || !(p.ricr_area[f] >= 0.0f)) {
      fail(where() + ": ricr_area[" + m.fingers[f] + "] = " + num(p.ricr_area[f]) + ": must be finite and >= 0");
    }
  }
  for (std::size_t j = 0; j < p.q_goal.size(); ++j)
    if (!std::isfinite(p.q_goal[j]))
      fail(where() + ": q_goal[" + std::to_string(j) + "] = " + num(p.q_goal[j]) + ": must be finite");
  validateRegion(m, p, where, fail);  // the name is built only for a message
}

}  // namespace detail

namespace {

/// The nearest table (DESIGN.md section 3 step 5, as generate::finalizeMap writes it): a valid
/// voxel names itself at distance 0; every other voxel names a valid voxel at the least squared
/// distance (any of tied ones), checked against this module's exact distance transform; -1 with
/// distance -1 only when the map has no valid voxel. The distance is sigma sqrt(d2) between voxel
/// centres.
void validateNearest(const GraspMap& m, const Inconsistent& fail) {
  const std::size_t n = m.dims.size();
  std::vector<char> valid(n, 0);
  std::size_t valid_count = 0;
  for (std::size_t v = 0; v < n; ++v) {
    valid[v] = m.voxel_count[v] > 0 ? 1 : 0;
    valid_count += valid[v];
  }
  for (std::size_t v = 0; v < n; ++v) {
    if (m.nearest[v] < -1 || m.nearest[v] >= static_cast<std::int64_t>(n)) {
      fail("nearest index of " + voxelName(m.dims, v) + " = " + std::to_string(m.nearest[v]) + " out of range");
    }
    if (valid_count == 0) {
      if (m.nearest[v] != -1 || m.nearest_distance[v] != -1.0f) {
        fail(voxelName(m.dims, v) + ": nearest = " + std::to_string(m.nearest[v]) + " at distance " +
             num(m.nearest_distance[v]) + ": the map has no valid voxel, must be -1 at distance -1");
      }
      continue;
    }
    if (m.nearest[v] < 0) {
      fail(voxelName(m.dims, v) + ": nearest = -1, but the map has " + std::to_string(valid_count) + " valid voxels");
    }
    const auto nv = static_cast<std::size_t>(m.nearest[v]);
    if (m.voxel_count[nv] == 0)
      fail("nearest voxel of " + voxelName(m.dims, v) + " has no pose: " + voxelName(m.dims, nv));
    if (valid[v] && nv != v)
      fail(voxelName(m.dims, v) + " holds poses, but its nearest is " + voxelName(m.dims, nv) + ", not itself");
  }
  if (valid_count == 0) return;
  const NearestTable exact = nearestValidEdt(m.dims, valid);
  for (std::size_t v = 0; v < n; ++v) {
    const auto nv = static_cast<std::size_t>(m.nearest[v]);
    const auto a = m.dims.ijk(v), b = m.dims.ijk(nv);
    const std::int64_t dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    const std::int64_t d2 = dx * dx + dy * dy + dz * dz;
    if (d2 != exact.distance2[v]) {
      fail(voxelName(m.dims, v) + ": nearest is " + voxelName(m.dims, nv) + " at " +
           num(m.sigma * std::sqrt(static_cast<double>(d2))) + " m, but " +
           voxelName(m.dims, static_cast<std::size_t>(exact.nearest[v])) + " holds poses at " +
           num(m.sigma * std::sqrt(static_cast<double>(exact.distance2[v]))) + " m");
    }
    const double expect = static_cast<float>(m.sigma * std::sqrt(static_cast<double>(d2)));
    if (!(std::abs(m.nearest_distance[v] - expect) <= kDistanceTolerance * (m.sigma + expect))) {
      fail(voxelName(m.dims, v) + ": nearest_distance = " + num(m.nearest_distance[v]) + ", but its nearest " +
           voxelName(m.dims, nv) + " is " + num(expect) + " m away");
    }
  }
}

}  // namespace

namespace detail {

void validateBeforePoses(const GraspMap& m, const std::string& src, std::size_t pose_count) {
  const Inconsistent fail{src};
  const Eigen::Vector3d& origin = m.origin;
  const double sigma = m.sigma;
  const GridDims& dims = m.dims;
  if (!(sigma > 0.0) || !std::isfinite(sigma)) fail("sigma = " + num(sigma) + ": must be a finite number > 0");
  if (!(sigma >= kMinSigma && sigma <= kMaxSigma))
    fail("sigma = " + num(sigma) + ": must be in [" + num(kMinSigma) + ", " + num(kMaxSigma) + "] m");
  if (dims.nx <= 0 || dims.ny <= 0 || dims.nz <= 0) fail("grid dimensions must be positive");
  if (dims.overflows()) fail("grid dimensions overflow the voxel count");
  if (!origin.allFinite()) fail("origin = " + vec(origin) + ": must be finite");
  if (!(origin.cwiseAbs().maxCoeff() <= kMaxCoordinate))
    fail("origin = " + vec(origin) + ": must lie within " + num(kMaxCoordinate) + " m of the object frame's origin");
  if (!m.hand.tcp.allFinite()) fail("hand TCP = " + vec(m.hand.tcp) + ": must be finite");
  for (std::size_t s = 0; s < m.hand.proxy_spheres.size(); ++s) {
    const auto& sp = m.hand.proxy_spheres[s];
    if (!sp.allFinite() || !(sp.w() >= 0.0f)) {
      fail("hand proxy sphere " + std::to_string(s) + " = " + vec(sp) + ": must be finite with a radius >= 0");
    }
  }
  const std::size_t n = dims.size();
  if (m.voxel_first.size() != n || m.voxel_count.size() != n || m.nearest.size() != n ||
      m.nearest_distance.size() != n) {
    fail("per-voxel arrays do not match the grid (" + std::to_string(n) + " voxels)");
  }
  if (m.fingers.size() != m.finger_dofs.size()) fail("finger names and dofs differ in length");
  std::uint64_t next = 0;
  for (std::size_t v = 0; v < n; ++v) {
    if (m.voxel_count[v] == 0) continue;
    if (m.voxel_first[v] != next) fail("poses of voxel " + std::to_string(v) + " are not contiguous in voxel order");
    next += m.voxel_count[v];
  }
  if (next != pose_count)
    fail("voxel pose counts sum to " + std::to_string(next) + ", not " + std::to_string(pose_count));
  validateObject(m.object, fail);
}

void validateAfterPoses(const GraspMap& m, const std::string& src) {
  const Inconsistent fail{src};
  // Zones: radii of the spheres inscribed in and circumscribing a box.
  if (!std::isfinite(m.zone_inscribed) || !(m.zone_inscribed >= 0.0))
    fail("zone_inscribed = " + num(m.zone_inscribed) + ": must be finite and >= 0");
  if (!std::isfinite(m.zone_circumscribed) || !(m.zone_circumscribed >= 0.0)) {
    fail("zone_circumscribed = " + num(m.zone_circumscribed) + ": must be finite and >= 0");
  }
  if (m.zone_inscribed > m.zone_circumscribed) {
    fail("zone_inscribed = " + num(m.zone_inscribed) + " > zone_circumscribed = " + num(m.zone_circumscribed) +
         ": the inscribed sphere cannot be larger than the circumscribed one");
  }
  validateNearest(m, fail);
  // One value per key: a repeated key is two answers to one question (info --json would print a
  // duplicate key, diff would compare the first value only).
  std::set<std::string> keys;
  for (const auto& kv : m.provenance)
    if (!keys.insert(kv.first).second) fail("provenance key '" + kv.first + "' appears twice");
}

}  // namespace detail

void GraspMap::validate(const std::string& src) const {
  detail::validateBeforePoses(*this, src, poses.size());
  // Every pose, in voxel order (the poses of a voxel are contiguous: checked above).
  for (std::size_t v = 0; v < dims.size(); ++v)
    for (std::uint32_t k = 0; k < voxel_count[v]; ++k) {
      const std::size_t i = voxel_first[v] + k;
      detail::validatePose(*this, src, v, i, poses[i]);
    }
  detail::validateAfterPoses(*this, src);
}

}  // namespace graspmap::map
