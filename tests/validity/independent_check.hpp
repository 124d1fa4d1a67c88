#pragma once
// Independent re-check of the hand poses stored in a graspability map (test oracle).
//
// It shares nothing with the generator's collision code (lib/collision, FCL, the signed-distance
// pre-filter): every part of the hand (palm boxes, link capsules, fingertip spheres) is rebuilt
// from the hand model with hand::forwardKinematics, and its penetration of the closed object mesh
// is decided by two dense point tests of our own:
//  (a) a lattice of spacing <= lattice_spacing filling the part's whole volume, each lattice point
//      tested with the CGAL ray-parity inside test (object::MeshDistance::inside). The lattice is
//      visited through a binary subdivision of its index box: a cell whose bounding ball holds no
//      mesh surface (unsigned distance of its centre > its radius) lies entirely on one side, so
//      one inside test decides all its points; only points within a cell's radius of the surface
//      are tested one by one. This is exact for the lattice points, not an approximation.
//  (b) dense points of the mesh surface (every vertex, every edge and the inside of every face at
//      spacing <= surface_spacing), held in a uniform grid, tested analytically for lying inside
//      the part. This catches thin walls that fit between lattice points.
// Any point of (a) inside the object or of (b) inside the part is a penetration.

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "graspmap/hand/hand_model.hpp"
#include "graspmap/hand/kinematics.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/object/mesh.hpp"
#include "graspmap/object/signed_distance.hpp"

namespace graspmap::validity {

struct CheckOptions {
  double lattice_spacing = 0.0005;           ///< m, volume lattice of each part (rule: <= 0.5 mm)
  double surface_spacing = 0.0004;           ///< m, mesh surface points (rule: <= 0.5 mm)
  double contact_tolerance = 1e-4;           ///< m, |FK tip - (sample + r n)|
  double tip_penetration_tolerance = 5e-4;   ///< m, the participating fingertip is shrunk by it
  /// m, every solid part is shrunk by it: poses and q_goal are stored as float (rounding moves a
  /// part by ~1e-8 m), so an exactly touching part must not count as penetrating.
  double solid_epsilon = 1e-6;
  double joint_tolerance = 1e-6;             ///< rad, float storage of q_goal
  double finger_clearance_tolerance = 1e-9;  ///< m, parts of different fingers
  bool use_lattice = true;                   ///< test (a)
  bool use_surface_points = true;            ///< test (b)
  int threads = 2;
};

struct Failure {
  std::size_t pose = 0;
  std::int64_t voxel = -1;
  std::array<std::int32_t, 3> ijk{-1, -1, -1};
  std::string part;
  std::string what;
  [[nodiscard]] std::string str() const {
    std::ostringstream s;
    s << "pose " << pose << " (voxel " << voxel << " [" << ijk[0] << " " << ijk[1] << " " << ijk[2] << "]): " << part
      << ": " << what;
    return s.str();
  }
};

struct Report {
  std::size_t poses_checked = 0;
  std::size_t poses_failed = 0;
  std::size_t parts_tested = 0;      ///< parts near the object (both point tests run)
  std::size_t lattice_queries = 0;   ///< inside/distance queries of test (a)
  std::size_t surface_points_tested = 0;
  std::vector<Failure> failures;
};

/// A solid part of the hand in the object frame: a capsule (a sphere when a == b) or a box.
struct Part {
  enum class Kind { Capsule, Box } kind = Kind::Capsule;
  std::string name;
  int finger = -1;  ///< index into HandModel::fingers; -1 for the palm
  bool fingertip = false;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = 0.0;
  Eigen::Isometry3d box_pose = Eigen::Isometry3d::Identity();  ///< box frame in the object frame
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();

  static Part capsule(std::string n, int f, const Eigen::Vector3d& p, const Eigen::Vector3d& q, double r) {
    Part x;
    x.kind = Kind::Capsule;
    x.name = std::move(n);
    x.finger = f;
    x.a = p;
    x.b = q;
    x.radius = r;
    return x;
  }
  static Part box(std::string n, const Eigen::Isometry3d& pose, const Eigen::Vector3d& half) {
    Part x;
    x.kind = Kind::Box;
    x.name = std::move(n);
    x.box_pose = pose;
    x.half_extents = half;
    return x;
  }
};

// ---------------------------------------------------------------------------------------------
// Elementary geometry (our own, no library).

inline double pointSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double L2 = d.squaredNorm();
  const double t = L2 > 0.0 ? std::clamp((p - a).dot(d) / L2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

/// Distance between segments [p0, p1] and [q0, q1] (Ericson, Real-Time Collision Detection 5.1.9).
inline double segmentSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                                     const Eigen::Vector3d& q1) {
  constexpr double kEps = 1e-18;
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= kEps && e <= kEps) return r.norm();
  if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double bb = d1.dot(d2), denom = a * e - bb * bb;
      s = denom > 0.0 ? std::clamp((bb * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (bb * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((bb - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

/// How deep x lies inside the part shrunk by `shrink` (> 0: strictly inside, by that margin).
inline double insideDepth(const Part& part, double shrink, const Eigen::Vector3d& x) {
  if (part.kind == Part::Kind::Capsule) return (part.radius - shrink) - pointSegmentDistance(x, part.a, part.b);
  const Eigen::Vector3d l = part.box_pose.inverse() * x;
  double depth = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) depth = std::min(depth, (part.half_extents[i] - shrink) - std::abs(l[i]));
  return depth;
}

inline Eigen::AlignedBox3d partBounds(const Part& part, double shrink) {
  Eigen::AlignedBox3d box;
  if (part.kind == Part::Kind::Capsule) {
    const Eigen::Vector3d r = Eigen::Vector3d::Constant(std::max(0.0, part.radius - shrink));
    box.extend(part.a - r);
    box.extend(part.a + r);
    box.extend(part.b - r);
    box.extend(part.b + r);
  } else {
    const Eigen::Vector3d h = (part.half_extents.array() - shrink).max(0.0).matrix();
    const Eigen::Vector3d e = part.box_pose.linear().cwiseAbs() * h;
    box.extend(part.box_pose.translation() - e);
    box.extend(part.box_pose.translation() + e);
  }
  return box;
}

// ---------------------------------------------------------------------------------------------

class IndependentChecker {
 public:
  /// `mesh` must be the closed object mesh the map was made for (object frame, metres).
  IndependentChecker(const object::TriangleMesh& mesh, const hand::HandModel& hand, CheckOptions options = {})
      : hand_(hand), options_(options), distance_(mesh, /*closed=*/true) {
    for (const auto& v : mesh.vertices) bbox_.extend(v);
    buildSurfacePoints(mesh);
  }

  [[nodiscard]] const CheckOptions& options() const { return options_; }
  [[nodiscard]] std::size_t surfacePointCount() const { return points_.size(); }
  [[nodiscard]] const Eigen::AlignedBox3d& objectBounds() const { return bbox_; }
  [[nodiscard]] const object::MeshDistance& meshDistance() const { return distance_; }

  /// Statistics of one penetration query.
  struct QueryStats {
    std::size_t lattice_queries = 0, surface_points = 0;
    bool near = false;  ///< the part's bounding box meets the object's
  };

  /// Penetration of the object by `part` shrunk by `shrink`: a description ("lattice point ... is
  /// inside the object" / "mesh surface point ... lies ... inside the part"), or nothing.
  [[nodiscard]] std::optional<std::string> penetration(const Part& part, double shrink, QueryStats* stats = nullptr) const {
    QueryStats local;
    QueryStats& st = stats ? *stats : local;
    const Eigen::AlignedBox3d pb = partBounds(part, shrink);
    if (!pb.intersects(bbox_)) return std::nullopt;  // first rejection: bounding boxes apart
    st.near = true;
    if (options_.use_lattice) {
      Eigen::Vector3d hit;
      if (latticePenetration(part, shrink, hit, st)) {
        std::ostringstream s;
        s.precision(4);
        s << "lattice point (" << hit.transpose() << ") of the part is inside the object, "
          << distance_.distance(hit) * 1000.0 << " mm below the surface";
        return s.str();
      }
    }
    if (options_.use_surface_points) {
      double deepest = 0.0;
      Eigen::Vector3d where = Eigen::Vector3d::Zero();
      std::size_t count = 0;
      forSurfacePointsIn(pb, [&](const Eigen::Vector3d& x) {
        ++st.surface_points;
        const double d = insideDepth(part, shrink, x);
        if (d > 0.0) {
          ++count;
          if (d > deepest) {
            deepest = d;
            where = x;
          }
        }
      });
      if (count > 0) {
        std::ostringstream s;
        s.precision(4);
        s << count << " mesh surface point(s) inside the part, the deepest (" << where.transpose() << ") "
          << (deepest + shrink) * 1000.0 << " mm inside its surface";
        return s.str();
      }
    }
    return std::nullopt;
  }

  /// Oracle of the lattice culling: every lattice point of the part (inside the object's bounding
  /// box) tested with the inside test, no subdivision. Slow; for tests of the checker.
  [[nodiscard]] bool bruteLatticePenetration(const Part& part, double shrink) const {
    const Lattice lat = makeLattice(part, shrink);
    for (int k = 0; k < lat.n[2]; ++k)
      for (int j = 0; j < lat.n[1]; ++j)
        for (int i = 0; i < lat.n[0]; ++i) {
          const Eigen::Vector3d l = lat.local(i, j, k);
          if (!lat.member(l)) continue;
          const Eigen::Vector3d w = lat.to_world * l;
          if (bbox_.contains(w) && distance_.inside(w)) return true;
        }
    return false;
  }

  /// The hand's parts for one hand pose T (hand frame in the object frame) and the joint values
  /// (actuated) of every finger of the hand.
  [[nodiscard]] std::vector<Part> handParts(const Eigen::Isometry3d& T, const std::vector<Eigen::VectorXd>& q) const {
    std::vector<Part> parts;
    for (std::size_t i = 0; i < hand_.palm.size(); ++i) {
      parts.push_back(Part::box("palm box " + std::to_string(i), T * hand_.palm[i].pose, hand_.palm[i].half_extents));
    }
    for (std::size_t f = 0; f < hand_.fingers.size(); ++f) {
      const hand::Finger& finger = hand_.fingers[f];
      const hand::FingerPose fp = hand::forwardKinematics(finger, q[f]);
      for (std::size_t c = 0; c < finger.links.size(); ++c) {
        const hand::Capsule& cap = finger.links[c];
        const Eigen::Isometry3d F =
            cap.frame < 0 ? finger.base : fp.frames.at(static_cast<std::size_t>(cap.frame));
        const std::string frame = cap.frame < 0 ? "base" : finger.joints[static_cast<std::size_t>(cap.frame)].name;
        parts.push_back(Part::capsule(finger.name + " link " + std::to_string(c) + " [" + frame + "]",
                                      static_cast<int>(f), T * (F * cap.a), T * (F * cap.b), cap.radius));
      }
      const Eigen::Vector3d tip = T * fp.tip;
      parts.push_back(Part::capsule(finger.name + " fingertip", static_cast<int>(f), tip, tip, hand_.fingertip_radius));
      parts.back().fingertip = true;
    }
    return parts;
  }

  /// Checks one stored pose against rules (1)-(5); appends its failures.
  void checkPose(const map::GraspMap& m, std::size_t i, std::int64_t voxel, std::vector<Failure>& out,
                 Report* report = nullptr) const {
    const map::PoseRecord& p = m.poses[i];
    auto fail = [&](const std::string& part, const std::string& what) {
      Failure f;
      f.pose = i;
      f.voxel = voxel;
      if (voxel >= 0) f.ijk = m.dims.ijk(static_cast<std::size_t>(voxel));
      f.part = part;
      f.what = what;
      out.push_back(std::move(f));
    };
    auto num = [](double v) {
      std::ostringstream s;
      s.precision(6);
      s << v;
      return s.str();
    };
    // (5) quality.
    if (!(p.epsilon > 0.0f)) fail("grasp", "epsilon " + num(p.epsilon) + " is not > 0");
    // Pose and joint layout.
    if (p.contacts.size() != m.fingers.size()) {
      fail("grasp", std::to_string(p.contacts.size()) + " contacts for " + std::to_string(m.fingers.size()) + " fingers");
      return;
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = p.orientation.cast<double>().normalized().toRotationMatrix();
    T.translation() = p.position.cast<double>();
    if (std::abs(static_cast<double>(p.orientation.norm()) - 1.0) > 1e-4) fail("pose", "orientation is not a unit quaternion");
    if (p.orientation.w() < 0.0f) fail("pose", "stored quaternion has w < 0");

    std::vector<Eigen::VectorXd> q(hand_.fingers.size());
    std::vector<int> contact_of(hand_.fingers.size(), -1);  // index into m.fingers
    for (std::size_t f = 0; f < hand_.fingers.size(); ++f) q[f] = hand_.fingers[f].restConfiguration();
    std::size_t q0 = 0;
    for (std::size_t mf = 0; mf < m.fingers.size(); ++mf) {
      const int f = hand_.fingerIndex(m.fingers[mf]);
      if (f < 0) {
        fail(m.fingers[mf], "finger of the map is not in the hand");
        return;
      }
      const hand::Finger& finger = hand_.fingers[static_cast<std::size_t>(f)];
      const auto dofs = static_cast<std::size_t>(finger.dofs());
      if (q0 + dofs > p.q_goal.size()) {
        fail(finger.name, "q_goal too short");
        return;
      }
      Eigen::VectorXd qf(finger.dofs());
      for (std::size_t k = 0; k < dofs; ++k) qf[static_cast<Eigen::Index>(k)] = p.q_goal[q0 + k];
      q0 += dofs;
      // (4) joint limits.
      const Eigen::VectorXd lo = finger.lowerLimits(), hi = finger.upperLimits();
      for (Eigen::Index k = 0; k < qf.size(); ++k) {
        if (qf[k] < lo[k] - options_.joint_tolerance || qf[k] > hi[k] + options_.joint_tolerance) {
          fail(finger.name, "joint " + finger.joints[static_cast<std::size_t>(finger.actuated[static_cast<std::size_t>(k)])].name +
                                " = " + num(qf[k]) + " rad outside its limits [" + num(lo[k]) + ", " + num(hi[k]) + "]");
        }
      }
      q[static_cast<std::size_t>(f)] = qf;
      contact_of[static_cast<std::size_t>(f)] = static_cast<int>(mf);
    }
    if (q0 != p.q_goal.size()) fail("grasp", "q_goal has " + std::to_string(p.q_goal.size()) + " values, expected " + std::to_string(q0));

    const std::vector<Part> parts = handParts(T, q);
    const double r = hand_.fingertip_radius;
    for (const Part& part : parts) {
      const bool tip = part.fingertip;
      const int mf = part.finger >= 0 ? contact_of[static_cast<std::size_t>(part.finger)] : -1;
      double shrink = options_.solid_epsilon;
      if (tip && mf >= 0) {
        // (2) the participating fingertip touches the surface at its contact sample.
        const std::uint32_t s = p.contacts[static_cast<std::size_t>(mf)];
        if (s >= m.object.sample_points.size()) {
          fail(part.name, "contact sample index " + std::to_string(s) + " out of range");
        } else {
          const Eigen::Vector3d sp = m.object.sample_points[s].cast<double>();
          const Eigen::Vector3d sn = m.object.sample_normals[s].cast<double>().normalized();
          const double centre_dist = (part.a - sp).norm();
          const double off = (part.a - (sp + r * sn)).norm();
          if (std::abs(centre_dist - r) > options_.contact_tolerance || off > options_.contact_tolerance) {
            fail(part.name, "does not touch its contact sample " + std::to_string(s) + ": centre at " +
                                num(centre_dist * 1000.0) + " mm from it (r = " + num(r * 1000.0) +
                                " mm), " + num(off * 1000.0) + " mm from sample + r n");
          }
        }
        shrink = options_.tip_penetration_tolerance;
      }
      // (1), (2): penetration of the object.
      QueryStats st;
      if (const auto what = penetration(part, shrink, &st)) {
        fail(part.name, "penetrates the object" + std::string(shrink > options_.solid_epsilon ? " beyond the contact tolerance" : "") +
                            ": " + *what);
      }
      if (report) {
        report->lattice_queries += st.lattice_queries;
        report->surface_points_tested += st.surface_points;
        report->parts_tested += st.near ? 1 : 0;
      }
    }
    // (3) parts of different fingers do not overlap.
    for (std::size_t u = 0; u < parts.size(); ++u) {
      for (std::size_t v = u + 1; v < parts.size(); ++v) {
        const Part& A = parts[u];
        const Part& B = parts[v];
        if (A.finger < 0 || B.finger < 0 || A.finger == B.finger) continue;
        const double d = segmentSegmentDistance(A.a, A.b, B.a, B.b);
        const double need = A.radius + B.radius - options_.finger_clearance_tolerance;
        if (!(d > need)) {
          fail(A.name, "overlaps " + B.name + ": axis distance " + num(d * 1000.0) + " mm <= radii sum " +
                           num((A.radius + B.radius) * 1000.0) + " mm");
        }
      }
    }
  }

  /// Re-checks every stored pose (in parallel over poses); failures sorted by pose.
  [[nodiscard]] Report checkMap(const map::GraspMap& m) const {
    std::vector<std::int64_t> voxel_of(m.poses.size(), -1);
    for (std::size_t v = 0; v < m.voxel_first.size() && v < m.voxel_count.size(); ++v) {
      for (std::uint32_t k = 0; k < m.voxel_count[v]; ++k) {
        const std::size_t i = m.voxel_first[v] + k;
        if (i < voxel_of.size()) voxel_of[i] = static_cast<std::int64_t>(v);
      }
    }
    Report total;
    total.poses_checked = m.poses.size();
    std::atomic<std::size_t> next{0};
    std::mutex mutex;
    auto work = [&] {
      Report local;
      std::vector<Failure> failures;
      for (std::size_t i = next++; i < m.poses.size(); i = next++) checkPose(m, i, voxel_of[i], failures, &local);
      const std::lock_guard<std::mutex> lock(mutex);
      total.parts_tested += local.parts_tested;
      total.lattice_queries += local.lattice_queries;
      total.surface_points_tested += local.surface_points_tested;
      total.failures.insert(total.failures.end(), failures.begin(), failures.end());
    };
    const int n = std::max(1, options_.threads);
    std::vector<std::thread> pool;
    for (int t = 1; t < n; ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    std::stable_sort(total.failures.begin(), total.failures.end(),
                     [](const Failure& x, const Failure& y) { return x.pose < y.pose; });
    std::vector<std::size_t> failed;
    for (const auto& f : total.failures) failed.push_back(f.pose);
    failed.erase(std::unique(failed.begin(), failed.end()), failed.end());
    total.poses_failed = failed.size();
    return total;
  }

 private:
  // --- Test (b): mesh surface points in a uniform grid. ---
  void buildSurfacePoints(const object::TriangleMesh& mesh) {
    const double s = options_.surface_spacing;
    std::vector<Eigen::Vector3d> pts(mesh.vertices.begin(), mesh.vertices.end());
    auto segment = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q, bool ends) {
      const int n = std::max(1, static_cast<int>(std::ceil((q - p).norm() / s)));
      for (int k = ends ? 0 : 1; k <= (ends ? n : n - 1); ++k) pts.push_back(p + (q - p) * (static_cast<double>(k) / n));
    };
    for (const auto& f : mesh.faces) {
      Eigen::Vector3d V[3] = {mesh.vertices[f[0]], mesh.vertices[f[1]], mesh.vertices[f[2]]};
      for (int e = 0; e < 3; ++e) segment(V[e], V[(e + 1) % 3], false);
      // Rows parallel to the longest edge AB, from AB towards C, at most s apart.
      int longest = 0;
      for (int e = 1; e < 3; ++e) {
        if ((V[(e + 1) % 3] - V[e]).norm() > (V[(longest + 1) % 3] - V[longest]).norm()) longest = e;
      }
      const Eigen::Vector3d A = V[longest], B = V[(longest + 1) % 3], C = V[(longest + 2) % 3];
      const double ab = (B - A).norm();
      if (ab <= 0.0) continue;
      const double h = (B - A).cross(C - A).norm() / ab;
      const int rows = std::max(1, static_cast<int>(std::ceil(h / s)));
      for (int k = 1; k < rows; ++k) {
        const double t = static_cast<double>(k) / rows;
        segment(A + t * (C - A), B + t * (C - B), false);
      }
    }
    // Uniform grid (cell 4 mm), compressed rows.
    cell_ = 0.004;
    lo_ = bbox_.min() - Eigen::Vector3d::Constant(1e-6);
    for (int i = 0; i < 3; ++i) {
      n_[i] = std::max(1, static_cast<int>(std::ceil((bbox_.max()[i] + 1e-6 - lo_[i]) / cell_)));
    }
    const std::size_t cells = static_cast<std::size_t>(n_[0]) * static_cast<std::size_t>(n_[1]) * static_cast<std::size_t>(n_[2]);
    std::vector<std::size_t> cell_of(pts.size());
    start_.assign(cells + 1, 0);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      cell_of[i] = cellIndex(cellCoord(pts[i]));
      ++start_[cell_of[i] + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
    points_.resize(pts.size());
    std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < pts.size(); ++i) points_[fill[cell_of[i]]++] = pts[i];
  }

  [[nodiscard]] std::array<int, 3> cellCoord(const Eigen::Vector3d& p) const {
    std::array<int, 3> c{};
    for (int i = 0; i < 3; ++i) c[static_cast<std::size_t>(i)] = std::clamp(static_cast<int>(std::floor((p[i] - lo_[i]) / cell_)), 0, n_[i] - 1);
    return c;
  }
  [[nodiscard]] std::size_t cellIndex(const std::array<int, 3>& c) const {
    return static_cast<std::size_t>(c[0]) +
           static_cast<std::size_t>(n_[0]) * (static_cast<std::size_t>(c[1]) + static_cast<std::size_t>(n_[1]) * static_cast<std::size_t>(c[2]));
  }

  template <class F>
  void forSurfacePointsIn(const Eigen::AlignedBox3d& box, F&& fn) const {
    const std::array<int, 3> a = cellCoord(box.min()), b = cellCoord(box.max());
    for (int z = a[2]; z <= b[2]; ++z)
      for (int y = a[1]; y <= b[1]; ++y)
        for (int x = a[0]; x <= b[0]; ++x) {
          const std::size_t c = cellIndex({x, y, z});
          for (std::size_t i = start_[c]; i < start_[c + 1]; ++i) {
            if (box.contains(points_[i])) fn(points_[i]);
          }
        }
  }

  // --- Test (a): lattice of the part's volume, inside test against the mesh. ---
  struct Lattice {
    Eigen::Isometry3d to_world = Eigen::Isometry3d::Identity();
    Eigen::Vector3d lo = Eigen::Vector3d::Zero(), step = Eigen::Vector3d::Zero();
    std::array<int, 3> n{};  ///< points per axis
    bool capsule = true;
    double L = 0.0, R = 0.0;  ///< capsule: core [0, L] on local z, radius R
    Eigen::Vector3d half = Eigen::Vector3d::Zero();  ///< box

    [[nodiscard]] Eigen::Vector3d local(int i, int j, int k) const {
      return lo + Eigen::Vector3d(i * step.x(), j * step.y(), k * step.z());
    }
    [[nodiscard]] double coreDistance(const Eigen::Vector3d& l) const {
      const double z = std::clamp(l.z(), 0.0, L);
      return Eigen::Vector3d(l.x(), l.y(), l.z() - z).norm();
    }
    [[nodiscard]] bool member(const Eigen::Vector3d& l) const {
      if (capsule) return coreDistance(l) <= R;
      return std::abs(l.x()) <= half.x() && std::abs(l.y()) <= half.y() && std::abs(l.z()) <= half.z();
    }
  };

  [[nodiscard]] Lattice makeLattice(const Part& part, double shrink) const {
    Lattice lat;
    Eigen::Vector3d extent;
    if (part.kind == Part::Kind::Capsule) {
      lat.capsule = true;
      lat.R = std::max(0.0, part.radius - shrink);
      const Eigen::Vector3d d = part.b - part.a;
      lat.L = d.norm();
      const Eigen::Vector3d z = lat.L > 0.0 ? Eigen::Vector3d(d / lat.L) : Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d x = z.unitOrthogonal(), y = z.cross(x);
      lat.to_world.linear().col(0) = x;
      lat.to_world.linear().col(1) = y;
      lat.to_world.linear().col(2) = z;
      lat.to_world.translation() = part.a;
      lat.lo = Eigen::Vector3d(-lat.R, -lat.R, -lat.R);
      extent = Eigen::Vector3d(2 * lat.R, 2 * lat.R, lat.L + 2 * lat.R);
    } else {
      lat.capsule = false;
      lat.half = (part.half_extents.array() - shrink).max(0.0).matrix();
      lat.to_world = part.box_pose;
      lat.lo = -lat.half;
      extent = 2.0 * lat.half;
    }
    for (int i = 0; i < 3; ++i) {
      const int segs = std::max(1, static_cast<int>(std::ceil(extent[i] / options_.lattice_spacing)));
      lat.n[static_cast<std::size_t>(i)] = segs + 1;
      lat.step[i] = extent[i] / segs;
    }
    return lat;
  }

  bool latticePenetration(const Part& part, double shrink, Eigen::Vector3d& hit, QueryStats& st) const {
    const Lattice lat = makeLattice(part, shrink);
    std::array<int, 3> a{0, 0, 0}, b{lat.n[0] - 1, lat.n[1] - 1, lat.n[2] - 1};
    return cell(lat, a, b, hit, st);
  }

  /// Any lattice point of the part in the index box [a, b] inside the object?
  bool cell(const Lattice& lat, const std::array<int, 3>& a, const std::array<int, 3>& b, Eigen::Vector3d& hit,
            QueryStats& st) const {
    const Eigen::Vector3d la = lat.local(a[0], a[1], a[2]), lb = lat.local(b[0], b[1], b[2]);
    const Eigen::Vector3d lc = 0.5 * (la + lb);
    const double h = 0.5 * (lb - la).norm();
    // The cell holds no point of the part.
    if (lat.capsule && lat.coreDistance(lc) > lat.R + h) return false;
    const Eigen::Vector3d c = lat.to_world * lc;
    // The cell's ball misses the object's bounding box: nothing of it is inside the object.
    const Eigen::Vector3d hv = Eigen::Vector3d::Constant(h);
    if (!Eigen::AlignedBox3d(c - hv, c + hv).intersects(bbox_)) return false;
    const std::size_t count = static_cast<std::size_t>(b[0] - a[0] + 1) * static_cast<std::size_t>(b[1] - a[1] + 1) *
                              static_cast<std::size_t>(b[2] - a[2] + 1);
    if (count > 1) {
      ++st.lattice_queries;
      if (distance_.distance(c) > h) {
        // No surface in the cell's ball: all of it lies on the side of its centre.
        ++st.lattice_queries;
        if (!distance_.inside(c)) return false;
        for (int k = a[2]; k <= b[2]; ++k)
          for (int j = a[1]; j <= b[1]; ++j)
            for (int i = a[0]; i <= b[0]; ++i) {
              const Eigen::Vector3d l = lat.local(i, j, k);
              if (lat.member(l)) {
                hit = lat.to_world * l;
                return true;
              }
            }
        return false;
      }
    }
    if (count <= 8) {
      for (int k = a[2]; k <= b[2]; ++k)
        for (int j = a[1]; j <= b[1]; ++j)
          for (int i = a[0]; i <= b[0]; ++i) {
            const Eigen::Vector3d l = lat.local(i, j, k);
            if (!lat.member(l)) continue;
            const Eigen::Vector3d w = lat.to_world * l;
            if (!bbox_.contains(w)) continue;
            ++st.lattice_queries;
            if (distance_.inside(w)) {
              hit = w;
              return true;
            }
          }
      return false;
    }
    // Split the longest index range.
    int axis = 0;
    for (int i = 1; i < 3; ++i) {
      if (b[static_cast<std::size_t>(i)] - a[static_cast<std::size_t>(i)] > b[static_cast<std::size_t>(axis)] - a[static_cast<std::size_t>(axis)]) axis = i;
    }
    const auto ax = static_cast<std::size_t>(axis);
    const int mid = (a[ax] + b[ax]) / 2;
    std::array<int, 3> b1 = b, a2 = a;
    b1[ax] = mid;
    a2[ax] = mid + 1;
    return cell(lat, a, b1, hit, st) || cell(lat, a2, b, hit, st);
  }

  hand::HandModel hand_;
  CheckOptions options_;
  object::MeshDistance distance_;
  Eigen::AlignedBox3d bbox_;
  // Surface points grid.
  double cell_ = 0.004;
  Eigen::Vector3d lo_ = Eigen::Vector3d::Zero();
  std::array<int, 3> n_{1, 1, 1};
  std::vector<std::size_t> start_;
  std::vector<Eigen::Vector3d> points_;
};

}  // namespace graspmap::validity
