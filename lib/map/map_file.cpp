#include "graspmap/map/map_file.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <string_view>

#include "graspmap/core/bytes.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/map/nearest.hpp"

namespace graspmap::map {

static_assert(std::endian::native == std::endian::little, "the map format is little-endian; add byte swapping");

namespace {

constexpr char kMagic[8] = {'G', 'R', 'A', 'S', 'P', 'M', 'A', 'P'};
constexpr std::size_t kHeaderSize = 64;
constexpr std::size_t kEntrySize = 32;
constexpr std::size_t kAlign = 64;

enum SectionId : std::uint32_t {
  kGrid = 1,
  kObject = 2,
  kVoxels = 3,
  kPoses = 4,
  kNearest = 5,
  kProvenance = 6,
  kFingers = 7,
  kHand = 8,
  kRegions = 9
};

const char* sectionName(std::uint32_t id) {
  switch (id) {
    case kGrid: return "GRID";
    case kObject: return "OBJECT";
    case kVoxels: return "VOXELS";
    case kPoses: return "POSES";
    case kNearest: return "NEAREST";
    case kProvenance: return "PROVENANCE";
    case kFingers: return "FINGERS";
    case kHand: return "HAND";
    case kRegions:
      return "REGIONS";
  }
  return "UNKNOWN";
}

void putVec(ByteWriter& w, const Eigen::Vector3d& v) {
  for (int k = 0; k < 3; ++k) w.put<double>(v[k]);
}
void putVecf(ByteWriter& w, const Eigen::Vector3f& v) {
  for (int k = 0; k < 3; ++k) w.put<float>(v[k]);
}
Eigen::Vector3d getVec(ByteReader& r) {
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) v[k] = r.get<double>();
  return v;
}
Eigen::Vector3f getVecf(ByteReader& r) {
  Eigen::Vector3f v;
  for (int k = 0; k < 3; ++k) v[k] = r.get<float>();
  return v;
}

std::size_t poseRecordSize(std::size_t fingers, std::size_t dofs) { return 4 * (4 + 3 + 1) + fingers * 12 + dofs * 4; }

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

/// nx ny nz does not fit in 64 bits (a crafted grid whose product would wrap).
bool gridOverflows(const GridDims& d) {
  const std::uint64_t xy = static_cast<std::uint64_t>(d.nx) * static_cast<std::uint64_t>(d.ny);  // < 2^62
  return d.nz > 0 && xy > std::numeric_limits<std::uint64_t>::max() / static_cast<std::uint64_t>(d.nz);
}

}  // namespace

bool PoseRecord::operator==(const PoseRecord& o) const {
  return orientation.coeffs() == o.orientation.coeffs() && position == o.position && epsilon == o.epsilon &&
         ricr_samples == o.ricr_samples && ricr_area == o.ricr_area && q_goal == o.q_goal && contacts == o.contacts &&
         region == o.region;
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
  return origin == o.origin && sigma == o.sigma && dims.nx == o.dims.nx && dims.ny == o.dims.ny && dims.nz == o.dims.nz &&
         fingers == o.fingers && finger_dofs == o.finger_dofs && voxel_first == o.voxel_first &&
         voxel_count == o.voxel_count && poses == o.poses && nearest == o.nearest &&
         nearest_distance == o.nearest_distance && zone_inscribed == o.zone_inscribed &&
         zone_circumscribed == o.zone_circumscribed && object == o.object && hand == o.hand && provenance == o.provenance;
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
  const auto& p = poses[i];
  return p.position.cast<double>() + p.orientation.cast<double>().toRotationMatrix() * hand.tcp;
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
void validateRegion(const GraspMap& m, const PoseRecord& p, const std::string& where, const Inconsistent& fail) {
  const std::size_t surface = m.object.region_points.size();
  if (surface == 0) {
    if (!p.region.empty()) fail(where + ": stores region points, but the map has no region surface");
    return;
  }
  std::uint64_t total = 0;
  for (const auto s : p.ricr_samples) total += s;
  if (total != p.region.size())
    fail(where + ": ricr_samples sum to " + std::to_string(total) + ", but " + std::to_string(p.region.size()) +
         " region points are stored");
  std::size_t at = 0;
  for (std::size_t f = 0; f < m.fingers.size(); ++f) {
    bool holds_contact = false;
    for (std::uint32_t k = 0; k < p.ricr_samples[f]; ++k, ++at) {
      const std::uint32_t s = p.region[at];
      if (s >= surface)
        fail(where + ": region point " + std::to_string(s) + " of " + m.fingers[f] + " is not one of the " +
             std::to_string(surface) + " region samples");
      if (k > 0 && !(s > p.region[at - 1])) fail(where + ": region points of " + m.fingers[f] + " are not ascending");
      holds_contact = holds_contact || s == p.contacts[f];
    }
    if (!holds_contact)
      fail(where + ": the region of " + m.fingers[f] + " does not hold its contact sample " +
           std::to_string(p.contacts[f]));
  }
}

/// Every pose, named by its index and its voxel: a unit quaternion with w >= 0 (DESIGN.md
/// section 2), a position in its voxel (the generator evaluates voxel centres), a force-closure
/// grasp (epsilon > 0), regions no larger than the sample set, finite areas and joint values.
void validatePoses(const GraspMap& m, const Inconsistent& fail) {
  const std::size_t n = m.dims.size(), samples = m.object.sample_points.size();
  const std::size_t region_samples = std::max(samples, m.object.region_points.size());
  const std::uint32_t dofs = m.totalDofs();
  for (std::size_t v = 0; v < n; ++v) {
    const Eigen::Vector3d centre = m.voxelCenter(v);
    const double slack = kPositionSlack * (1.0 + centre.cwiseAbs().maxCoeff());
    for (std::uint32_t k = 0; k < m.voxel_count[v]; ++k) {
      const std::size_t i = m.voxel_first[v] + k;
      const PoseRecord& p = m.poses[i];
      const auto where = [&] { return "pose " + std::to_string(i) + " (" + voxelName(m.dims, v) + ")"; };
      if (p.ricr_samples.size() != m.fingers.size() || p.ricr_area.size() != m.fingers.size() ||
          p.q_goal.size() != dofs || p.contacts.size() != m.fingers.size()) {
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
        fail(where() + ": position = " + vec(p.position) + " lies outside its voxel (centre " + vec(centre) +
             ", edge " + num(m.sigma) + ")");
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
      validateRegion(m, p, where(), fail);
    }
  }
}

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

void GraspMap::validate(const std::string& src) const {
  const Inconsistent fail{src};
  if (!(sigma > 0.0) || !std::isfinite(sigma)) fail("sigma = " + num(sigma) + ": must be a finite number > 0");
  if (!(sigma >= kMinSigma && sigma <= kMaxSigma))
    fail("sigma = " + num(sigma) + ": must be in [" + num(kMinSigma) + ", " + num(kMaxSigma) + "] m");
  if (dims.nx <= 0 || dims.ny <= 0 || dims.nz <= 0) fail("grid dimensions must be positive");
  if (gridOverflows(dims)) fail("grid dimensions overflow the voxel count");
  if (!origin.allFinite()) fail("origin = " + vec(origin) + ": must be finite");
  if (!(origin.cwiseAbs().maxCoeff() <= kMaxCoordinate))
    fail("origin = " + vec(origin) + ": must lie within " + num(kMaxCoordinate) + " m of the object frame's origin");
  if (!hand.tcp.allFinite()) fail("hand TCP = " + vec(hand.tcp) + ": must be finite");
  for (std::size_t s = 0; s < hand.proxy_spheres.size(); ++s) {
    const auto& sp = hand.proxy_spheres[s];
    if (!sp.allFinite() || !(sp.w() >= 0.0f)) {
      fail("hand proxy sphere " + std::to_string(s) + " = " + vec(sp) + ": must be finite with a radius >= 0");
    }
  }
  const std::size_t n = dims.size();
  if (voxel_first.size() != n || voxel_count.size() != n || nearest.size() != n || nearest_distance.size() != n) {
    fail("per-voxel arrays do not match the grid (" + std::to_string(n) + " voxels)");
  }
  if (fingers.size() != finger_dofs.size()) fail("finger names and dofs differ in length");
  std::uint64_t next = 0;
  for (std::size_t v = 0; v < n; ++v) {
    if (voxel_count[v] == 0) continue;
    if (voxel_first[v] != next) fail("poses of voxel " + std::to_string(v) + " are not contiguous in voxel order");
    next += voxel_count[v];
  }
  if (next != poses.size())
    fail("voxel pose counts sum to " + std::to_string(next) + ", not " + std::to_string(poses.size()));

  validateObject(object, fail);
  validatePoses(*this, fail);

  // Zones: radii of the spheres inscribed in and circumscribing a box.
  if (!std::isfinite(zone_inscribed) || !(zone_inscribed >= 0.0))
    fail("zone_inscribed = " + num(zone_inscribed) + ": must be finite and >= 0");
  if (!std::isfinite(zone_circumscribed) || !(zone_circumscribed >= 0.0)) {
    fail("zone_circumscribed = " + num(zone_circumscribed) + ": must be finite and >= 0");
  }
  if (zone_inscribed > zone_circumscribed) {
    fail("zone_inscribed = " + num(zone_inscribed) + " > zone_circumscribed = " + num(zone_circumscribed) +
         ": the inscribed sphere cannot be larger than the circumscribed one");
  }
  validateNearest(*this, fail);
  // One value per key: a repeated key is two answers to one question (info --json would print a
  // duplicate key, diff would compare the first value only).
  std::set<std::string> keys;
  for (const auto& kv : provenance)
    if (!keys.insert(kv.first).second) fail("provenance key '" + kv.first + "' appears twice");
}

std::string serializeMap(const GraspMap& m) {
  m.validate("map");
  std::vector<std::pair<std::uint32_t, std::string>> sections;
  {
    ByteWriter w;
    putVec(w, m.origin);
    w.put<double>(m.sigma);
    w.put<std::int32_t>(m.dims.nx);
    w.put<std::int32_t>(m.dims.ny);
    w.put<std::int32_t>(m.dims.nz);
    w.put<std::uint32_t>(static_cast<std::uint32_t>(m.fingers.size()));
    w.put<std::uint32_t>(m.totalDofs());
    w.put<std::uint32_t>(static_cast<std::uint32_t>(poseRecordSize(m.fingers.size(), m.totalDofs())));
    w.put<std::uint64_t>(m.dims.size());
    w.put<std::uint64_t>(m.validVoxels());
    w.put<std::uint64_t>(m.poses.size());
    w.put<double>(m.zone_inscribed);
    w.put<double>(m.zone_circumscribed);
    sections.emplace_back(kGrid, std::move(w.buf));
  }
  {
    ByteWriter w;
    for (std::size_t f = 0; f < m.fingers.size(); ++f) {
      w.put<std::uint32_t>(m.finger_dofs[f]);
      w.put<std::uint32_t>(static_cast<std::uint32_t>(m.fingers[f].size()));
      w.buf += m.fingers[f];
    }
    sections.emplace_back(kFingers, std::move(w.buf));
  }
  {
    ByteWriter w;
    const auto& o = m.object;
    putVec(w, o.center_of_mass);
    putVec(w, o.gravity);
    w.put<double>(o.cylinder_radius);
    w.put<double>(o.cylinder_h_top);
    w.put<double>(o.cylinder_h_bottom);
    putVec(w, o.bbox_min);
    putVec(w, o.bbox_max);
    w.put<double>(o.torque_scale);
    w.put<std::uint64_t>(o.sample_points.size());
    for (std::size_t i = 0; i < o.sample_points.size(); ++i) {
      putVecf(w, o.sample_points[i]);
      putVecf(w, o.sample_normals[i]);
    }
    sections.emplace_back(kObject, std::move(w.buf));
  }
  {
    ByteWriter w;
    w.buf.reserve(m.dims.size() * 8);
    for (std::size_t v = 0; v < m.dims.size(); ++v) {
      w.put<std::uint32_t>(m.voxel_first[v]);
      w.put<std::uint32_t>(m.voxel_count[v]);
    }
    sections.emplace_back(kVoxels, std::move(w.buf));
  }
  {
    ByteWriter w;
    w.buf.reserve(m.poses.size() * poseRecordSize(m.fingers.size(), m.totalDofs()));
    for (const auto& p : m.poses) {
      w.put<float>(p.orientation.w());
      w.put<float>(p.orientation.x());
      w.put<float>(p.orientation.y());
      w.put<float>(p.orientation.z());
      putVecf(w, p.position);
      w.put<float>(p.epsilon);
      for (auto s : p.ricr_samples) w.put<std::uint32_t>(s);
      for (auto a : p.ricr_area) w.put<float>(a);
      for (auto q : p.q_goal) w.put<float>(q);
      for (auto c : p.contacts) w.put<std::uint32_t>(c);
    }
    sections.emplace_back(kPoses, std::move(w.buf));
  }
  {
    ByteWriter w;
    putVec(w, m.hand.tcp);
    w.put<std::uint32_t>(static_cast<std::uint32_t>(m.hand.proxy_spheres.size()));
    w.put<std::uint32_t>(static_cast<std::uint32_t>(m.hand.name.size()));
    w.buf += m.hand.name;
    for (const auto& sp : m.hand.proxy_spheres)
      for (int k = 0; k < 4; ++k) w.put<float>(sp[k]);
    sections.emplace_back(kHand, std::move(w.buf));
  }
  {
    ByteWriter w;
    for (std::size_t v = 0; v < m.dims.size(); ++v) {
      w.put<std::int32_t>(m.nearest[v]);
      w.put<float>(m.nearest_distance[v]);
    }
    sections.emplace_back(kNearest, std::move(w.buf));
  }
  {
    std::string text;
    for (const auto& [k, v] : m.provenance) {
      if (k.find_first_of("=\n") != std::string::npos || v.find('\n') != std::string::npos) {
        throw InputError("map: provenance key '" + k + "' or its value contains '=' or a newline");
      }
      text += k + "=" + v + "\n";
    }
    sections.emplace_back(kProvenance, std::move(text));
  }
  {
    ByteWriter w;
    const auto& o = m.object;
    w.put<std::uint64_t>(o.region_points.size());
    for (std::size_t i = 0; i < o.region_points.size(); ++i) {
      putVecf(w, o.region_points[i]);
      putVecf(w, o.region_normals[i]);
    }
    std::uint64_t total = 0;
    for (const auto& p : m.poses) total += p.region.size();
    w.put<std::uint64_t>(total);
    for (const auto& p : m.poses)
      for (const auto s : p.region) w.put<std::uint32_t>(s);
    sections.emplace_back(kRegions, std::move(w.buf));
  }
  // Layout: header, table, then sections at 64-byte boundaries.
  const std::size_t table = kHeaderSize;
  std::size_t offset = table + sections.size() * kEntrySize;
  std::vector<std::size_t> offsets;
  for (const auto& [id, bytes] : sections) {
    offset = (offset + kAlign - 1) / kAlign * kAlign;
    offsets.push_back(offset);
    offset += bytes.size();
  }
  const std::size_t total = (offset + kAlign - 1) / kAlign * kAlign;
  std::string out(total, '\0');
  ByteWriter tw;
  for (std::size_t s = 0; s < sections.size(); ++s) {
    tw.put<std::uint32_t>(sections[s].first);
    tw.put<std::uint32_t>(0);
    tw.put<std::uint64_t>(offsets[s]);
    tw.put<std::uint64_t>(sections[s].second.size());
    tw.put<std::uint64_t>(XXH3_64bits(sections[s].second.data(), sections[s].second.size()));
    std::memcpy(out.data() + offsets[s], sections[s].second.data(), sections[s].second.size());
  }
  std::memcpy(out.data() + table, tw.buf.data(), tw.buf.size());
  ByteWriter hw;
  hw.buf.append(kMagic, 8);
  hw.put<std::uint32_t>(kFormatVersion);
  hw.put<std::uint32_t>(kHeaderSize);
  hw.put<std::uint64_t>(total);
  hw.put<std::uint32_t>(static_cast<std::uint32_t>(sections.size()));
  hw.put<std::uint32_t>(0);
  hw.put<std::uint64_t>(table);
  hw.put<std::uint64_t>(XXH3_64bits(tw.buf.data(), tw.buf.size()));
  hw.put<std::uint64_t>(XXH3_64bits(hw.buf.data(), hw.buf.size()));  // bytes [0, 48)
  std::memcpy(out.data(), hw.buf.data(), hw.buf.size());
  return out;
}

namespace {

/// The spans of the sections, each checked against its table entry.
using Sections = std::map<std::uint32_t, std::pair<const char*, std::size_t>>;

/// The frame of a map file: header, section table and zero padding, all checksummed and checked
/// before any section is read; every section the format needs is present.
Sections readFrame(const char* data, std::size_t size, const std::string& src) {
  if (size < kHeaderSize) {
    throw InputError(src + ": truncated: " + std::to_string(size) + " bytes, smaller than the 64-byte header");
  }
  if (std::memcmp(data, kMagic, 8) != 0) throw InputError(src + ": not a graspmap file (bad magic)");
  ByteReader h(data + 8, kHeaderSize - 8, src + ": header");
  const auto version = h.get<std::uint32_t>();
  const auto header_size = h.get<std::uint32_t>();
  const auto file_size = h.get<std::uint64_t>();
  const auto count = h.get<std::uint32_t>();
  const auto header_reserved = h.get<std::uint32_t>();
  const auto table = h.get<std::uint64_t>();
  const auto table_hash = h.get<std::uint64_t>();
  const auto header_hash = h.get<std::uint64_t>();
  if (XXH3_64bits(data, 48) != header_hash) throw InputError(src + ": corrupted: header checksum mismatch");
  if (header_reserved != 0) {
    throw InputError(src + ": corrupted: reserved header field at byte 28 is " + std::to_string(header_reserved) +
                     ", not zero");
  }
  if (h.get<std::uint64_t>() != 0) throw InputError(src + ": corrupted: reserved header bytes are not zero");
  if (version > kFormatVersion) {
    throw InputError(src + ": format version " + std::to_string(version) + " is newer than this tool's " +
                     std::to_string(kFormatVersion) + ": upgrade graspmap");
  }
  if (version == 1) {
    throw InputError(src + ": format version 1 is older than this tool's " + std::to_string(kFormatVersion) +
                     " (its grasps were not checked against the whole hand and carry no contacts): regenerate the map "
                     "with graspmap generate");
  }
  if (version == 2) {
    throw InputError(src + ": format version 2 is older than this tool's " + std::to_string(kFormatVersion) +
                     " (its contact regions grew on the coarse surface samples and carry no region points): "
                     "regenerate the map with graspmap generate");
  }
  if (version < 1) throw InputError(src + ": unsupported format version " + std::to_string(version));
  if (header_size != kHeaderSize)
    throw InputError(src + ": corrupted: header size " + std::to_string(header_size) + ", format version " +
                     std::to_string(version) + "'s is " + std::to_string(kHeaderSize));
  if (file_size != size) {
    throw InputError(src + (size < file_size ? ": truncated: " : ": corrupted: ") + std::to_string(size) +
                     " bytes, the header says " + std::to_string(file_size));
  }
  if (count > 64 || table > size || count * kEntrySize > size - table) throw InputError(src + ": corrupted: section table out of range");
  if (XXH3_64bits(data + table, count * kEntrySize) != table_hash) throw InputError(src + ": corrupted: section table checksum mismatch");
  Sections sec;
  ByteReader t(data + table, count * kEntrySize, src + ": section table");
  for (std::uint32_t s = 0; s < count; ++s) {
    const auto id = t.get<std::uint32_t>();
    const auto entry_reserved = t.get<std::uint32_t>();
    const auto off = t.get<std::uint64_t>();
    const auto len = t.get<std::uint64_t>();
    const auto hash = t.get<std::uint64_t>();
    if (off > size || len > size - off) throw InputError(src + ": corrupted: section " + sectionName(id) + " out of range");
    if (XXH3_64bits(data + off, len) != hash) {
      throw InputError(src + ": corrupted: checksum mismatch in section " + std::string(sectionName(id)));
    }
    if (entry_reserved != 0) {
      throw InputError(src + ": corrupted: reserved field of section table entry " + std::to_string(s) + " (" +
                       sectionName(id) + ") is " + std::to_string(entry_reserved) + ", not zero");
    }
    if (sec.count(id))
      throw InputError(src + ": corrupted: section " + std::string(sectionName(id)) + " appears twice in the table");
    // A section of this version's ids only: one the reader would skip could hold what diff and
    // every command then ignore (a newer writer raises the version).
    if (std::string_view(sectionName(id)) == "UNKNOWN")
      throw InputError(src + ": corrupted: section id " + std::to_string(id) + " is not one of format version " +
                       std::to_string(version) + "'s");
    sec[id] = {data + off, len};
  }
  // Every byte outside the header, table and sections is zero padding: with this check a single
  // flipped byte anywhere in the file is detected.
  {
    std::vector<std::pair<std::size_t, std::size_t>> used{{0, kHeaderSize}, {table, table + count * kEntrySize}};
    for (const auto& [id, span] : sec) {
      const auto off = static_cast<std::size_t>(span.first - data);
      used.emplace_back(off, off + span.second);
    }
    std::sort(used.begin(), used.end());
    std::size_t pos = 0;
    for (const auto& [a, b] : used) {
      for (std::size_t i = pos; i < a; ++i)
        if (data[i] != 0) throw InputError(src + ": corrupted: non-zero padding at byte " + std::to_string(i));
      pos = std::max(pos, b);
    }
    for (std::size_t i = pos; i < size; ++i)
      if (data[i] != 0) throw InputError(src + ": corrupted: non-zero padding at byte " + std::to_string(i));
  }
  for (std::uint32_t id : {kGrid, kFingers, kObject, kVoxels, kPoses, kNearest, kProvenance, kHand, kRegions}) {
    if (!sec.count(id)) throw InputError(src + ": corrupted: section " + std::string(sectionName(id)) + " is missing");
  }
  return sec;
}

/// The counts GRID declares; the sections after it are checked against them.
struct GridCounts {
  std::uint32_t fingers = 0, dofs = 0, record = 0;
  std::uint64_t voxels = 0, valid_voxels = 0, poses = 0;
};

/// GRID (the lattice, the pose layout and the counts) and FINGERS.
GridCounts readGrid(ByteReader g, ByteReader f, std::size_t size, GraspMap& m, const std::string& src) {
  m.origin = getVec(g);
  m.sigma = g.get<double>();
  m.dims.nx = g.get<std::int32_t>();
  m.dims.ny = g.get<std::int32_t>();
  m.dims.nz = g.get<std::int32_t>();
  GridCounts c;
  const auto fingers = c.fingers = g.get<std::uint32_t>();
  const auto dofs = c.dofs = g.get<std::uint32_t>();
  const auto record = c.record = g.get<std::uint32_t>();
  const auto voxels = c.voxels = g.get<std::uint64_t>();
  c.valid_voxels = g.get<std::uint64_t>();  // derived from VOXELS, checked below
  const auto poses = c.poses = g.get<std::uint64_t>();
  m.zone_inscribed = g.get<double>();
  m.zone_circumscribed = g.get<double>();
  g.expectEnd();
  // Each voxel takes 16 bytes (VOXELS and NEAREST) and each pose its record: counts beyond the file
  // are refused before any product of them can wrap.
  if (m.dims.nx <= 0 || m.dims.ny <= 0 || m.dims.nz <= 0 || gridOverflows(m.dims) || voxels != m.dims.size() ||
      voxels > size / 16) {
    throw InputError(src + ": corrupted: bad grid");
  }
  if (fingers > 16 || dofs > 256 || record != poseRecordSize(fingers, dofs)) throw InputError(src + ": corrupted: bad pose layout");
  if (poses > size / record) throw InputError(src + ": corrupted: pose count exceeds the file");
  for (std::uint32_t i = 0; i < fingers; ++i) {
    m.finger_dofs.push_back(f.get<std::uint32_t>());
    m.fingers.push_back(f.bytes(f.get<std::uint32_t>()));
  }
  f.expectEnd();
  return c;
}

/// OBJECT: the object's record and its surface samples.
void readObject(ByteReader o, GraspMap& m, const std::string& src) {
  m.object.center_of_mass = getVec(o);
  m.object.gravity = getVec(o);
  m.object.cylinder_radius = o.get<double>();
  m.object.cylinder_h_top = o.get<double>();
  m.object.cylinder_h_bottom = o.get<double>();
  m.object.bbox_min = getVec(o);
  m.object.bbox_max = getVec(o);
  m.object.torque_scale = o.get<double>();
  const auto ns = o.get<std::uint64_t>();
  if (ns > o.left() / 24) throw InputError(src + ": corrupted: object sample count exceeds its section");
  for (std::uint64_t i = 0; i < ns; ++i) {
    m.object.sample_points.push_back(getVecf(o));
    m.object.sample_normals.push_back(getVecf(o));
  }
  o.expectEnd();
}

/// VOXELS, POSES and NEAREST, whose sizes follow from the grid counts.
void readRecords(const Sections& sec, const GridCounts& counts, GraspMap& m, const std::string& src) {
  auto reader = [&](std::uint32_t id) {
    const auto& span = sec.at(id);
    return ByteReader(span.first, span.second, src + ": section " + sectionName(id));
  };
  const std::uint64_t voxels = counts.voxels, poses = counts.poses;
  const std::uint32_t fingers = counts.fingers, dofs = counts.dofs;
  if (sec.at(kVoxels).second != voxels * 8 || sec.at(kNearest).second != voxels * 8 ||
      sec.at(kPoses).second != poses * counts.record) {
    throw InputError(src + ": corrupted: section sizes do not match the grid and pose counts");
  }
  ByteReader v = reader(kVoxels);
  m.voxel_first.resize(voxels);
  m.voxel_count.resize(voxels);
  for (std::size_t i = 0; i < voxels; ++i) {
    m.voxel_first[i] = v.get<std::uint32_t>();
    m.voxel_count[i] = v.get<std::uint32_t>();
  }
  if (counts.valid_voxels != m.validVoxels()) {
    throw InputError(src + ": corrupted: GRID counts " + std::to_string(counts.valid_voxels) +
                     " valid voxels, VOXELS holds " + std::to_string(m.validVoxels()));
  }
  ByteReader p = reader(kPoses);
  m.poses.resize(poses);
  for (auto& r : m.poses) {
    const float w = p.get<float>(), x = p.get<float>(), y = p.get<float>(), z = p.get<float>();
    r.orientation = Eigen::Quaternionf(w, x, y, z);
    r.position = getVecf(p);
    r.epsilon = p.get<float>();
    r.ricr_samples.resize(fingers);
    r.ricr_area.resize(fingers);
    r.q_goal.resize(dofs);
    for (auto& s : r.ricr_samples) s = p.get<std::uint32_t>();
    for (auto& a : r.ricr_area) a = p.get<float>();
    for (auto& q : r.q_goal) q = p.get<float>();
    r.contacts.resize(fingers);
    for (auto& c : r.contacts) c = p.get<std::uint32_t>();
  }
  ByteReader nr = reader(kNearest);
  m.nearest.resize(voxels);
  m.nearest_distance.resize(voxels);
  for (std::size_t i = 0; i < voxels; ++i) {
    m.nearest[i] = nr.get<std::int32_t>();
    m.nearest_distance[i] = nr.get<float>();
  }
}

/// REGIONS: the region surface and every pose's region points (their count per pose and finger is
/// in POSES).
void readRegions(ByteReader r, GraspMap& m, const std::string& src) {
  const auto ns = r.get<std::uint64_t>();
  if (ns > r.left() / 24) throw InputError(src + ": corrupted: region surface count exceeds its section");
  m.object.region_points.reserve(ns);
  m.object.region_normals.reserve(ns);
  for (std::uint64_t i = 0; i < ns; ++i) {
    m.object.region_points.push_back(getVecf(r));
    m.object.region_normals.push_back(getVecf(r));
  }
  const auto total = r.get<std::uint64_t>();
  if (total != r.left() / 4 || r.left() % 4 != 0)
    throw InputError(src + ": corrupted: REGIONS point count does not match its section");
  std::uint64_t expected = 0;
  if (ns > 0)
    for (const auto& p : m.poses)
      for (const auto s : p.ricr_samples) expected += s;
  if (total != expected)
    throw InputError(src + ": corrupted: REGIONS holds " + std::to_string(total) + " region points, POSES counts " +
                     std::to_string(expected));
  if (total == 0) return;
  for (auto& p : m.poses) {
    std::uint64_t n = 0;
    for (const auto s : p.ricr_samples) n += s;
    p.region.resize(n);
    for (auto& s : p.region) s = r.get<std::uint32_t>();
  }
  r.expectEnd();
}

/// HAND: the TCP, the hand's name and its proxy spheres.
void readHand(ByteReader hr, GraspMap& m, const std::string& src) {
  m.hand.tcp = getVec(hr);
  const auto nsph = hr.get<std::uint32_t>();
  const auto name_len = hr.get<std::uint32_t>();
  m.hand.name = hr.bytes(name_len);
  if (nsph != hr.left() / 16 || hr.left() % 16 != 0) throw InputError(src + ": corrupted: HAND sphere count does not match its section");
  for (std::uint32_t i = 0; i < nsph; ++i) {
    Eigen::Vector4f sp;
    for (int k = 0; k < 4; ++k) sp[k] = hr.get<float>();
    m.hand.proxy_spheres.push_back(sp);
  }
}

/// PROVENANCE: newline-terminated key=value lines.
void readProvenance(const std::pair<const char*, std::size_t>& span, GraspMap& m, const std::string& src) {
  const auto& [pv, plen] = span;
  std::string text(pv, plen);
  std::size_t pos = 0;
  while (pos < text.size()) {
    const auto nl = text.find('\n', pos);
    if (nl == std::string::npos) throw InputError(src + ": corrupted: provenance is not newline-terminated");
    const std::string line = text.substr(pos, nl - pos);
    const auto eq = line.find('=');
    if (eq == std::string::npos) throw InputError(src + ": corrupted: provenance line without '='");
    m.provenance.emplace_back(line.substr(0, eq), line.substr(eq + 1));
    pos = nl + 1;
  }
}

GraspMap decode(const char* data, std::size_t size, const std::string& src) {
  const Sections sec = readFrame(data, size, src);
  auto reader = [&](std::uint32_t id) {
    const auto& span = sec.at(id);
    return ByteReader(span.first, span.second, src + ": section " + sectionName(id));
  };
  GraspMap m;
  const GridCounts counts = readGrid(reader(kGrid), reader(kFingers), size, m, src);
  readObject(reader(kObject), m, src);
  readRecords(sec, counts, m, src);
  readHand(reader(kHand), m, src);
  readRegions(reader(kRegions), m, src);
  readProvenance(sec.at(kProvenance), m, src);
  m.validate(src);
  return m;
}

}  // namespace

std::string xxh3Hex(const std::string& bytes) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(XXH3_64bits(bytes.data(), bytes.size())));
  return buf;
}

GraspMap parseMap(const std::string& bytes, const std::string& source) { return decode(bytes.data(), bytes.size(), source); }

GraspMap loadMap(const std::string& path) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer (it is refused below as not regular).
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw InputError(path + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputError(path + ": not a regular file");
  }
  noteInput(path);
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size == 0) {
    ::close(fd);
    throw InputError(path + ": truncated: empty file");
  }
  void* data = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (data == MAP_FAILED) throw InputError(path + ": cannot map: " + std::strerror(errno));
  try {
    GraspMap m = decode(static_cast<const char*>(data), size, path);
    ::munmap(data, size);
    return m;
  } catch (...) {
    ::munmap(data, size);
    throw;
  }
}

void writeMap(const GraspMap& map, const std::string& path) { writeFileAtomic(path, serializeMap(map)); }

}  // namespace graspmap::map
