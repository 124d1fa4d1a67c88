/// The set-up stage: the fingers, their workspaces, the empty map and the orientation tables, once
/// per evaluator (the fingertip cells are in reach_cells.cpp); and a worker's scratch.

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "evaluator_tables.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/core/geometry.hpp"
#include "graspmap/map/orientations.hpp"
#include "pose_scratch.hpp"

namespace graspmap::generate::pose {

namespace {

Eigen::AlignedBox3d transformedBox(const Eigen::Isometry3d& T, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  Eigen::AlignedBox3d out;
  for (const Eigen::Vector3d& corner : boxCorners(lo, hi)) out.extend(T * corner);
  return out;
}

/// Spheres covering the rigid body of the hand — the palm boxes and the capsules fixed to a finger
/// base (the knuckles) — the runtime's collision proxy (docs/collision.md: the fingers are
/// pre-shaped during the approach and their final configuration is checked offline). Capsules:
/// spheres of the capsule's radius every radius / 2 along the axis; boxes: spheres of the smallest
/// half extent on the inner lattice, every half of that radius.
std::vector<Eigen::Vector4f> proxySpheres(const hand::HandModel& hand, const std::vector<int>& fingers) {
  std::vector<Eigen::VectorXd> q(hand.fingers.size());
  for (int f : fingers)
    q[static_cast<std::size_t>(f)] = Eigen::VectorXd::Zero(hand.fingers[static_cast<std::size_t>(f)].dofs());
  const auto parts = collision::placeHand(hand, Eigen::Isometry3d::Identity(), q, {});
  std::vector<Eigen::Vector4f> out;
  for (const auto& p : parts) {
    if (p.kind == collision::PartKind::Fingertip) continue;
    if (p.kind == collision::PartKind::Link &&
        hand.fingers[static_cast<std::size_t>(p.finger)].links[static_cast<std::size_t>(p.index)].frame >= 0) {
      continue;  // moves with the finger joints
    }
    if (p.kind == collision::PartKind::Palm) {
      const double r = p.half.minCoeff();
      int n[3];
      for (int k = 0; k < 3; ++k) n[k] = std::max(0, static_cast<int>(std::ceil((p.half[k] - r) / (0.5 * r))));
      for (int i = -n[0]; i <= n[0]; ++i)
        for (int j = -n[1]; j <= n[1]; ++j)
          for (int k = -n[2]; k <= n[2]; ++k) {
            Eigen::Vector3d u(n[0] ? (p.half.x() - r) * i / n[0] : 0.0, n[1] ? (p.half.y() - r) * j / n[1] : 0.0,
                              n[2] ? (p.half.z() - r) * k / n[2] : 0.0);
            const Eigen::Vector3d c = p.box * u;
            out.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()),
                             static_cast<float>(r));
          }
      continue;
    }
    const double len = (p.b - p.a).norm();
    const int k = std::max(1, static_cast<int>(std::ceil(len / (0.5 * p.radius))));
    for (int i = 0; i <= k; ++i) {
      const Eigen::Vector3d c = p.a + (p.b - p.a) * (static_cast<double>(i) / k);
      out.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()),
                       static_cast<float>(p.radius));
      if (len == 0.0) break;
    }
  }
  return out;
}

}  // namespace

/// The fingers of generate.fingers, by their index in the hand; each at most once.
void selectFingers(EvaluatorTables& t) {
  for (const auto& name : t.options.fingers) {
    const int f = t.hand.fingerIndex(name);
    if (f < 0) throw InputError("generate.fingers: the hand '" + t.hand.name + "' has no finger '" + name + "'");
    if (std::find(t.fingers.begin(), t.fingers.end(), f) != t.fingers.end()) {
      throw InputError("generate.fingers: finger '" + name + "' is listed twice");
    }
    t.fingers.push_back(f);
  }
  if (t.fingers.size() > kMaxFingers)
    throw InputError("generate.fingers: at most " + std::to_string(kMaxFingers) + " fingers take part in a grasp");
}

/// Each finger's fingertip workspace, and the hand's reach (the farthest workspace corner plus
/// the fingertip radius).
void buildWorkspaces(EvaluatorTables& t) {
  const std::size_t F = t.finger_count;
  t.workspaces.resize(F);
  t.reach_bounds.resize(F);
  t.ik_starts.assign(F, {});
  // One task per finger and table (2F tasks balance better on few cores than two loops of F).
  tbb::parallel_for(std::size_t{0}, 2 * F, [&](std::size_t task) {
    const std::size_t f = task / 2;
    const auto& finger = t.hand.fingers[static_cast<std::size_t>(t.fingers[f])];
    if (task % 2 == 0) {
      t.workspaces[f] = hand::computeWorkspace(finger, {t.options.workspace_resolution, 0.5});
      // The IK's start from each seed (the same start refinePositionIk makes from it): computed
      // once, not per target.
      const std::size_t size = static_cast<std::size_t>(hand::ikStartSize(finger));
      std::vector<double>& starts = t.ik_starts[f];
      starts.resize(t.workspaces[f].occupiedVoxels() * size);
      for (std::size_t c = 0; c < t.workspaces[f].occupiedVoxels(); ++c)
        if (!hand::ikStart(finger, t.workspaces[f].seedValues(c), starts.data() + c * size)) {
          starts.clear();
          break;
        }
    } else {
      t.reach_bounds[f] = hand::ReachBound(finger);
    }
  });
  for (std::size_t f = 0; f < F; ++f) {
    for (const Eigen::Vector3d& corner : boxCorners(t.workspaces[f].boundsMin(), t.workspaces[f].boundsMax()))
      t.reach = std::max(t.reach, corner.norm());
  }
  t.reach += t.hand.fingertip_radius;
}

/// The map's grid (the object's box grown by the reach), its object and hand records, the voxels
/// near the object and the orientation set.
void buildEmptyMap(EvaluatorTables& t) {
  const object::ObjectModel& object = *t.object;
  const GenerateOptions& opt = t.options;
  map::GraspMap& m = t.empty_map;
  // Grid over the object's bounding box grown by the hand's reach.
  m.sigma = opt.sigma;
  t.grid_origin = object.bbox.min() - Eigen::Vector3d::Constant(t.reach);
  const Eigen::Vector3d size = object.bbox.sizes() + Eigen::Vector3d::Constant(2 * t.reach);
  m.dims = {static_cast<std::int32_t>(std::ceil(size.x() / opt.sigma)),
            static_cast<std::int32_t>(std::ceil(size.y() / opt.sigma)),
            static_cast<std::int32_t>(std::ceil(size.z() / opt.sigma))};
  m.origin = t.grid_origin;
  if (m.dims.size() > 50'000'000) {
    throw InputError("generate.sigma = " + numberText(opt.sigma) + ": grid of " + std::to_string(m.dims.size()) +
                     " voxels is too large");
  }
  const std::size_t N = m.dims.size();
  m.voxel_first.assign(N, 0);
  m.voxel_count.assign(N, 0);
  for (std::size_t f = 0; f < t.finger_count; ++f) {
    m.fingers.push_back(opt.fingers[f]);
    m.finger_dofs.push_back(static_cast<std::uint32_t>(t.hand.fingers[static_cast<std::size_t>(t.fingers[f])].dofs()));
  }
  m.object.center_of_mass = object.center_of_mass;
  m.object.gravity = object.gravity;
  m.object.cylinder_radius = object.cylinder.radius;
  m.object.cylinder_h_top = object.cylinder.h_top;
  m.object.cylinder_h_bottom = object.cylinder.h_bottom;
  m.object.bbox_min = object.bbox.min();
  m.object.bbox_max = object.bbox.max();
  m.object.torque_scale = object.torque_scale;
  for (std::size_t smp = 0; smp < object.samples.size(); ++smp) {
    m.object.sample_points.push_back(object.samples.points[smp].cast<float>());
    m.object.sample_normals.push_back(object.samples.normals[smp].cast<float>());
  }
  m.hand.name = t.hand.name;
  m.hand.tcp = t.hand.tcp;
  m.hand.proxy_spheres = proxySpheres(t.hand, t.fingers);

  for (std::size_t v = 0; v < N; ++v) {
    if (object.bbox.exteriorDistance(m.voxelCenter(v)) <= t.reach) t.near_voxels.push_back(v);
  }
  t.orientations = map::superFibonacci(opt.orientations);
}

Eigen::AlignedBox3d workspaceBox(const EvaluatorTables& t, const Eigen::Matrix3d& rotation, std::size_t f) {
  Eigen::Isometry3d R = Eigen::Isometry3d::Identity();
  R.linear() = rotation;
  return transformedBox(R, t.workspaces[f].boundsMin(), t.workspaces[f].boundsMax());
}

/// Per orientation the rotation and each finger's rotated workspace box; per finger the shell of
/// distances its workspace spans.
void buildOrientationTables(EvaluatorTables& t) {
  const std::size_t O = t.orientations.size();
  const std::size_t F = t.finger_count;
  // Per orientation: the rotation and each finger's rotated workspace box (relative to the palm
  // origin), so that a pose's boxes are a translation away.
  t.rotations.resize(O);
  t.workspace_boxes.resize(O * F);
  for (std::size_t oi = 0; oi < O; ++oi) {
    t.rotations[oi] = t.orientations[oi].toRotationMatrix();
    for (std::size_t f = 0; f < F; ++f) t.workspace_boxes[oi * F + f] = workspaceBox(t, t.rotations[oi], f);
  }
  // Per finger: the range of distances from the palm origin to any point of its workspace voxels.
  // A fingertip centre outside that shell around a voxel centre is out of reach for every
  // orientation (exact: the shell bounds whole voxel cubes, not their centres).
  t.shell_min.assign(F, std::numeric_limits<double>::infinity());
  t.shell_max.assign(F, 0.0);
  for (std::size_t f = 0; f < F; ++f) {
    const double hd = 0.5 * std::sqrt(3.0) * t.workspaces[f].resolution();
    for (const auto& c : t.workspaces[f].occupiedCentres()) {
      t.shell_min[f] = std::min(t.shell_min[f], std::max(0.0, c.norm() - hd));
      t.shell_max[f] = std::max(t.shell_max[f], c.norm() + hd);
    }
  }
}

/// The dense surface of the reachable ICRs: the object's samples, then (meshes, icr_spacing > 0)
/// the dense samples around them; its neighbour graph, its ICR problem (the same centre and torque
/// scale) and each sample's fingertip centre and clearance, decided as bucketFingertips decides the
/// object samples' (theirs are copied).
void buildRegionSurface(EvaluatorTables& t) {
  const object::ObjectModel& object = *t.object;
  if (t.options.icr_spacing > 0.0 && object.mesh) {
    try {
      t.region_samples =
          object::densifySurface(*object.mesh, object.samples, {t.options.icr_spacing, t.options.seed, 24});
    } catch (const InputError& e) {
      throw InputError(std::string("generate.icr_spacing: ") + e.what());
    }
  } else {
    t.region_samples = object.samples;
  }
  const std::vector<Eigen::Vector3d>& points = t.region_samples.points;
  map::ObjectRecord& record = t.empty_map.object;
  for (std::size_t i = 0; i < points.size(); ++i) {
    record.region_points.push_back(points[i].cast<float>());
    record.region_normals.push_back(t.region_samples.normals[i].cast<float>());
  }
  t.region_neighbours = object::buildNeighbourGraph(points, object::defaultNeighbourRadius(points));
  t.region_problem =
      grasp::IcrProblem{&t.region_samples, &t.region_neighbours, object.center_of_mass, object.torque_scale};
  const double tip_r = t.hand.fingertip_radius;
  const std::size_t n = points.size(), coarse = object.samples.size();
  t.region_tip_centres.resize(n);
  t.region_tip_clear.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) t.region_tip_centres[i] = points[i] + tip_r * t.region_samples.normals[i];
  std::copy(t.tip_clear.begin(), t.tip_clear.end(), t.region_tip_clear.begin());
  tbb::parallel_for(coarse, n, [&](std::size_t i) {
    t.region_tip_clear[i] =
        t.collider->sphereHits(t.region_tip_centres[i], tip_r - t.check_options.contact_tolerance + kIkTolerance) ? 0
                                                                                                                  : 1;
  });
}

void setUp(EvaluatorTables& t, const object::ObjectModel& object, const hand::HandModel& hand,
           const GenerateOptions& options) {
  options.validate();
  t.object = &object;
  t.hand = hand;
  t.options = options;
  selectFingers(t);
  if (object.samples.size() == 0) throw InputError(object.name + ": the object has no surface samples");
  t.finger_count = t.fingers.size();
  double palm_margin = 0.0;
  for (const auto& b : hand.palm) palm_margin = std::max(palm_margin, b.half_extents.norm());
  // The fingers' tables and the object's collider do not depend on each other: built side by side.
  tbb::parallel_invoke([&] { buildWorkspaces(t); },
                       [&] {
                         t.collider = std::make_unique<collision::ObjectCollider>(
                             object, collision::ColliderOptions{options.sdf_resolution,
                                                                std::max(0.03, palm_margin) + options.sdf_resolution});
                       });
  buildEmptyMap(t);
  t.neighbours =
      object::buildNeighbourGraph(object.samples.points, object::defaultNeighbourRadius(object.samples.points));
  t.problem = grasp::IcrProblem{&object.samples, &t.neighbours, object.center_of_mass, object.torque_scale};
  t.contact = grasp::ContactModel{options.mu, options.edges};
  t.support_bounds = grasp::SupportBounds(t.problem, t.contact);

  buildOrientationTables(t);
  bucketFingertips(t);
  buildWorkspaceRows(t);
  buildRegionSurface(t);
  t.reach_box = object.bbox;
  t.reach_box.min().array() -= hand.fingertip_radius;
  t.reach_box.max().array() += hand.fingertip_radius;
}

void initScratch(const EvaluatorTables& t, PoseScratch& sc) {
  const std::size_t F = t.finger_count;
  const std::size_t samples = t.object->samples.size();
  sc.candidates.resize(F);
  sc.work.resize(F);
  sc.live.resize(F);
  sc.take_state.assign(F, std::vector<std::int8_t>(samples, 0));
  sc.take_q.assign(F, std::vector<Eigen::VectorXd>(samples));
  sc.take_parts.assign(F, std::vector<std::vector<collision::Part>>(samples));
  sc.touched.resize(F);
  sc.work_pos.assign(F, std::vector<std::uint32_t>(samples, 0));
  sc.rest_state.resize(F);
  sc.pair_first.assign(F * F, 0);
  sc.order.resize(F);
  sc.boxes.resize(F);
  sc.overlap.resize(F);
  sc.allowed.assign(F, std::vector<char>(samples, 0));
  sc.hand_tip.assign(samples, Eigen::Vector3d::Zero());
  sc.hand_tip_stamp.assign(samples, 0);
  if (t.cell_lists)
    sc.window_occupancy.assign(static_cast<std::size_t>(t.window_width) * static_cast<std::size_t>(t.window_width) *
                                   static_cast<std::size_t>(t.window_words),
                               0);
  sc.q_all.resize(t.hand.fingers.size());
  sc.in_contact.assign(t.hand.fingers.size(), false);
  for (int f : t.fingers) sc.in_contact[static_cast<std::size_t>(f)] = true;
}

}  // namespace graspmap::generate::pose
