#include "graspmap/generate/pose_evaluator.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/core/geometry.hpp"
#include "graspmap/grasp/icr.hpp"
#include "graspmap/grasp/prototype.hpp"
#include "graspmap/grasp/quality.hpp"
#include "graspmap/grasp/quality_memo.hpp"
#include "graspmap/grasp/support_bounds.hpp"
#include "graspmap/hand/reach_bound.hpp"
#include "graspmap/hand/workspace.hpp"
#include "graspmap/map/orientations.hpp"
#include "graspmap/object/neighbours.hpp"

namespace graspmap::generate {

const char* toString(PoseStatus s) noexcept {
  switch (s) {
    case PoseStatus::Valid:
      return "valid";
    case PoseStatus::Unreachable:
      return "unreachable";
    case PoseStatus::PalmCollision:
      return "palm_collision";
    case PoseStatus::NoForceClosure:
      return "no_force_closure";
    case PoseStatus::IkFailed:
      return "ik_failed";
    case PoseStatus::LinkCollision:
      return "link_collision";
    case PoseStatus::FingersCollide:
      return "fingers_collide";
    case PoseStatus::IcrFailed:
      return "icr_failed";
  }
  return "?";
}

namespace {

/// Position tolerance of the fingers' IK (m): q_goal puts the fingertip centre this close to its
/// contact's fingertip position.
constexpr double kIkTolerance = 1e-4;

/// Most fingers a grasp takes part with (the per-pose bookkeeping is on the stack).
constexpr std::size_t kMaxFingers = 16;

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a ^ (b + 0x9E3779B97F4A7C15ull + (a << 6) + (a >> 2));
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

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

/// A finger link attached to the finger's base frame: its place does not depend on the joints.
bool fixedToBase(const hand::HandModel& hand, const collision::Part& p) {
  return p.kind == collision::PartKind::Link &&
         hand.fingers[static_cast<std::size_t>(p.finger)].links[static_cast<std::size_t>(p.index)].frame < 0;
}

/// Per orientation and finger: the cells touched by the rotated workspace, as 64-bit masks over x
/// within rows (z, y) of a window of (2 rc + 1)^3 cells around the voxel centre.
struct RowBits {
  std::uint32_t word;  ///< ((dz + rc) * wn + (dy + rc)) * nw + x word
  std::int16_t x0;     ///< dx of bit 0
  std::int8_t dy, dz;
  std::uint64_t mask;
  std::uint64_t inside;  ///< the cells of mask that lie inside the workspace whole: no sample test
};

/// A finger's workspace voxels as a summed-volume table: whether an axis-aligned box of the hand
/// frame meets no occupied voxel, or lies in occupied voxels only (the voxels FingertipWorkspace::
/// contains indexes, found the same way: floor(p / resolution)).
class OccupancyBoxes {
 public:
  enum class Box { Empty, Partial, Full };
  explicit OccupancyBoxes(const hand::FingertipWorkspace& ws) : inv_(1.0 / ws.resolution()) {
    const double res = ws.resolution();
    for (int k = 0; k < 3; ++k) {
      lo_[k] = static_cast<std::int64_t>(std::llround(ws.boundsMin()[k] / res));
      n_[k] = static_cast<std::int64_t>(std::llround(ws.boundsMax()[k] / res)) - lo_[k];
    }
    sum_.assign(static_cast<std::size_t>((n_[0] + 1) * (n_[1] + 1) * (n_[2] + 1)), 0);
    for (const Eigen::Vector3d& c : ws.occupiedCentres()) {
      std::int64_t i[3];
      for (int k = 0; k < 3; ++k) i[k] = static_cast<std::int64_t>(std::floor(c[k] * inv_)) - lo_[k];
      ++sum_[at(i[0] + 1, i[1] + 1, i[2] + 1)];
    }
    for (std::int64_t z = 1; z <= n_[2]; ++z)
      for (std::int64_t y = 1; y <= n_[1]; ++y)
        for (std::int64_t x = 1; x <= n_[0]; ++x)
          sum_[at(x, y, z)] += sum_[at(x - 1, y, z)] + sum_[at(x, y - 1, z)] + sum_[at(x, y, z - 1)] -
                               sum_[at(x - 1, y - 1, z)] - sum_[at(x - 1, y, z - 1)] - sum_[at(x, y - 1, z - 1)] +
                               sum_[at(x - 1, y - 1, z - 1)];
  }
  /// Every point p of [lo, hi] has floor(p / resolution) in the voxel box [a, b]: how many of its
  /// voxels are occupied, against its size (voxels outside the grid are not).
  [[nodiscard]] Box classify(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const {
    std::int64_t a[3], b[3];
    bool inside_grid = true;
    for (int k = 0; k < 3; ++k) {
      a[k] = static_cast<std::int64_t>(std::floor(lo[k] * inv_)) - lo_[k];
      b[k] = static_cast<std::int64_t>(std::floor(hi[k] * inv_)) - lo_[k];
      inside_grid = inside_grid && a[k] >= 0 && b[k] < n_[k];
      a[k] = std::max<std::int64_t>(a[k], 0);
      b[k] = std::min<std::int64_t>(b[k], n_[k] - 1);
      if (a[k] > b[k]) return Box::Empty;
    }
    const std::int64_t count = sum_[at(b[0] + 1, b[1] + 1, b[2] + 1)] - sum_[at(a[0], b[1] + 1, b[2] + 1)] -
                               sum_[at(b[0] + 1, a[1], b[2] + 1)] - sum_[at(b[0] + 1, b[1] + 1, a[2])] +
                               sum_[at(a[0], a[1], b[2] + 1)] + sum_[at(a[0], b[1] + 1, a[2])] +
                               sum_[at(b[0] + 1, a[1], a[2])] - sum_[at(a[0], a[1], a[2])];
    if (count == 0) return Box::Empty;
    const std::int64_t size = (b[0] - a[0] + 1) * (b[1] - a[1] + 1) * (b[2] - a[2] + 1);
    return inside_grid && count == size ? Box::Full : Box::Partial;
  }

 private:
  [[nodiscard]] std::size_t at(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return static_cast<std::size_t>((z * (n_[1] + 1) + y) * (n_[0] + 1) + x);
  }
  double inv_;
  std::int64_t lo_[3] = {0, 0, 0}, n_[3] = {0, 0, 0};
  std::vector<std::int64_t> sum_;
};

}  // namespace

struct PoseEvaluator::Impl {
  const object::ObjectModel* obj = nullptr;
  const hand::HandModel* hand_model = nullptr;  ///< points to hand_copy
  hand::HandModel hand_copy;
  GenerateOptions opt;
  std::vector<int> finger_idx;
  std::size_t F = 0;
  std::vector<hand::FingertipWorkspace> ws;
  std::vector<hand::ReachBound> reach_bounds;  ///< per finger: certain IK refusals without iterating
  /// per finger: the IK's start from each workspace seed (hand::ikStart; empty when a seed has none)
  std::vector<std::vector<double>> ik_starts;
  double reach = 0.0;
  map::GraspMap empty;
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  std::vector<std::size_t> near;
  std::vector<Eigen::Quaterniond> orientations;
  std::vector<Eigen::Matrix3d> rot;
  std::vector<Eigen::AlignedBox3d> rel_boxes;
  std::vector<double> shell_lo, shell_hi;
  std::vector<Eigen::Vector3d> tips;
  std::vector<char> tip_clear;  ///< per sample: a fingertip in contact there penetrates nothing else
  double h = 0.0;
  Eigen::Vector3i cell_lo = Eigen::Vector3i::Zero(), cell_n = Eigen::Vector3i::Zero();
  std::vector<std::uint32_t> cell_first, cell_ids;
  std::vector<Eigen::Vector3i> tip_cell_coords;
  std::vector<Eigen::Vector3d> tip_cell_centres;
  double cell_radius = 0.0;
  std::vector<std::vector<RowBits>> rel_rows;
  bool cell_lists = false;
  int rc = 0, wn = 0, nw = 0;
  Eigen::AlignedBox3d reach_box;
  std::unique_ptr<collision::ObjectCollider> collider;
  object::NeighbourGraph graph;
  grasp::IcrProblem problem;
  grasp::ContactModel contact;
  grasp::SupportBounds bounds;
  collision::CheckOptions check;

  void selectFingers();
  void buildWorkspaces();
  void buildEmptyMap();
  void buildOrientationTables();
  void bucketFingertips();
  void buildWorkspaceRows();

  struct Pose;
  bool reachStage(Scratch& sc, Pose& P, bool brute) const;
  bool bodyStage(Scratch& sc, Pose& P) const;
  bool takeable(Scratch& sc, Pose& P, std::size_t f, std::uint32_t smp) const;
  hand::IkResult fingerIk(const Pose& P, std::size_t f, std::uint32_t smp) const;
  Pose beginPose(Scratch& sc, std::size_t oi, PoseTrace* trace, const char* caller) const;
  bool accept(Scratch& sc, Pose& P, const std::vector<std::uint32_t>& contacts) const;
  bool acceptCached(Scratch& sc, Pose& P, const std::vector<std::uint32_t>& contacts) const;
  void resetPairs(Scratch& sc) const;
  bool filterTakeable(Scratch& sc, Pose& P, bool drop) const;
  bool dropSeparated(Scratch& sc, Pose& P) const;
  void traceTakeable(Scratch& sc, Pose& P) const;
  bool exhaustiveSearch(Scratch& sc, Pose& P, grasp::PrototypeResult& proto) const;
  bool fastSearch(Scratch& sc, Pose& P, grasp::PrototypeResult& proto) const;
  PoseStatus finish(Scratch& sc, Pose& P, const grasp::PrototypeResult& proto, map::PoseRecord* record,
                    bool report_parts) const;

  [[nodiscard]] Eigen::Vector3i cellOf(const Eigen::Vector3d& p) const {
    return {static_cast<int>(std::floor((p.x() - lo.x()) / h)), static_cast<int>(std::floor((p.y() - lo.y()) / h)),
            static_cast<int>(std::floor((p.z() - lo.z()) / h))};
  }
  [[nodiscard]] std::size_t cellIndex(const Eigen::Vector3i& a) const {
    return static_cast<std::size_t>(a.x() - cell_lo.x()) +
           static_cast<std::size_t>(cell_n.x()) *
               (static_cast<std::size_t>(a.y() - cell_lo.y()) +
                static_cast<std::size_t>(cell_n.y()) * static_cast<std::size_t>(a.z() - cell_lo.z()));
  }
};

class PoseEvaluator::Scratch {
 public:
  std::vector<std::vector<std::uint32_t>> cand;
  std::vector<std::size_t> order;
  std::vector<Eigen::AlignedBox3d> boxes;
  std::vector<double> overlap;
  std::vector<std::vector<char>> allowed;
  std::vector<std::uint64_t> occ;
  std::vector<std::size_t> occ_set;
  /// Per sample: its fingertip centre in the hand frame of the pose whose stamp it holds (the
  /// fingers' reach tests share it).
  std::vector<Eigen::Vector3d> hand_tip;
  std::vector<std::uint32_t> hand_tip_stamp;
  std::uint32_t stamp = 0;
  std::vector<Eigen::VectorXd> q_all;
  std::vector<bool> in_contact;
  std::vector<std::vector<std::uint32_t>> live;      ///< per finger: the candidates some force closure may use
  std::vector<std::vector<std::uint32_t>> work;      ///< per finger: the takeable candidates
  std::vector<std::vector<std::int8_t>> take_state;  ///< per finger and sample: 0 unknown, 1 takeable, -1 not
  std::vector<std::vector<Eigen::VectorXd>> take_q;  ///< per finger and sample: q_goal when takeable
  /// per finger and sample, when takeable: the finger's parts placed at q_goal (for accept)
  std::vector<std::vector<std::vector<collision::Part>>> take_parts;
  std::vector<std::vector<std::uint32_t>> touched;   ///< samples whose take_state is set (reset per pose)
  // The search's finger-against-finger verdicts, per pose (acceptCached): 0 unknown, 1 clear, -1 meet.
  std::vector<std::vector<std::uint32_t>> work_pos;  ///< per finger and sample: its index in work[f]
  std::vector<std::vector<std::int8_t>> rest_state;  ///< per finger and work index: against the resting fingers
  std::vector<std::int8_t> pair_state;               ///< per finger pair (a < b), work index of a * |work b| + of b
  std::vector<std::size_t> pair_first;               ///< per finger pair a * F + b: its first entry
  std::int8_t rest_rest = 0;                         ///< the resting fingers against each other
  std::vector<collision::Part> rest_parts, finger_parts;
  grasp::EnumerateCounters search_counters;
  /// The fast search's NNLS tests and expansions, per combination of samples (they do not depend
  /// on the pose; neighbouring voxels meet the same combinations): made on first use.
  std::unique_ptr<grasp::QualityMemo> memo;
  std::size_t voxel = 0;
  bool prepared = false;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3i corner = Eigen::Vector3i::Zero();
};

/// The fingers of generate.fingers, by their index in the hand; each at most once.
void PoseEvaluator::Impl::selectFingers() {
  Impl& s = *this;
  const hand::HandModel& hand = *hand_model;
  for (const auto& name : opt.fingers) {
    const int f = hand.fingerIndex(name);
    if (f < 0) throw InputError("generate.fingers: the hand '" + hand.name + "' has no finger '" + name + "'");
    if (std::find(s.finger_idx.begin(), s.finger_idx.end(), f) != s.finger_idx.end()) {
      throw InputError("generate.fingers: finger '" + name + "' is listed twice");
    }
    s.finger_idx.push_back(f);
  }
  if (s.finger_idx.size() > kMaxFingers)
    throw InputError("generate.fingers: at most " + std::to_string(kMaxFingers) + " fingers take part in a grasp");
}

/// Each finger's fingertip workspace, and the hand's reach (the farthest workspace corner plus
/// the fingertip radius).
void PoseEvaluator::Impl::buildWorkspaces() {
  Impl& s = *this;
  const hand::HandModel& hand = *hand_model;
  s.ws.resize(F);
  s.reach_bounds.resize(F);
  s.ik_starts.assign(F, {});
  // One task per finger and table (2F tasks balance better on few cores than two loops of F).
  tbb::parallel_for(std::size_t{0}, 2 * F, [&](std::size_t t) {
    const std::size_t f = t / 2;
    const auto& finger = hand.fingers[static_cast<std::size_t>(s.finger_idx[f])];
    if (t % 2 == 0) {
      s.ws[f] = hand::computeWorkspace(finger, {opt.workspace_resolution, 0.5});
      // The IK's start from each seed (the same start refinePositionIk makes from it): computed
      // once, not per target.
      const std::size_t size = static_cast<std::size_t>(hand::ikStartSize(finger));
      std::vector<double>& starts = s.ik_starts[f];
      starts.resize(s.ws[f].occupiedVoxels() * size);
      for (std::size_t c = 0; c < s.ws[f].occupiedVoxels(); ++c)
        if (!hand::ikStart(finger, s.ws[f].seedValues(c), starts.data() + c * size)) {
          starts.clear();
          break;
        }
    } else {
      s.reach_bounds[f] = hand::ReachBound(finger);
    }
  });
  for (std::size_t f = 0; f < F; ++f) {
    for (const Eigen::Vector3d& corner : boxCorners(s.ws[f].boundsMin(), s.ws[f].boundsMax()))
      s.reach = std::max(s.reach, corner.norm());
  }
  s.reach += hand.fingertip_radius;
}

/// The map's grid (the object's box grown by the reach), its object and hand records, the voxels
/// near the object and the orientation set.
void PoseEvaluator::Impl::buildEmptyMap() {
  Impl& s = *this;
  const object::ObjectModel& object = *obj;
  const hand::HandModel& hand = *hand_model;
  map::GraspMap& m = empty;
  // Grid over the object's bounding box grown by the hand's reach.
  m.sigma = opt.sigma;
  s.lo = object.bbox.min() - Eigen::Vector3d::Constant(s.reach);
  const Eigen::Vector3d size = object.bbox.sizes() + Eigen::Vector3d::Constant(2 * s.reach);
  m.dims = {static_cast<std::int32_t>(std::ceil(size.x() / opt.sigma)),
            static_cast<std::int32_t>(std::ceil(size.y() / opt.sigma)),
            static_cast<std::int32_t>(std::ceil(size.z() / opt.sigma))};
  m.origin = s.lo;
  if (m.dims.size() > 50'000'000) {
    throw InputError("generate.sigma = " + numberText(opt.sigma) + ": grid of " + std::to_string(m.dims.size()) +
                     " voxels is too large");
  }
  const std::size_t N = m.dims.size();
  m.voxel_first.assign(N, 0);
  m.voxel_count.assign(N, 0);
  for (std::size_t f = 0; f < F; ++f) {
    m.fingers.push_back(opt.fingers[f]);
    m.finger_dofs.push_back(static_cast<std::uint32_t>(hand.fingers[static_cast<std::size_t>(s.finger_idx[f])].dofs()));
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
  m.hand.name = hand.name;
  m.hand.tcp = hand.tcp;
  m.hand.proxy_spheres = proxySpheres(hand, s.finger_idx);

  for (std::size_t v = 0; v < N; ++v) {
    if (object.bbox.exteriorDistance(m.voxelCenter(v)) <= s.reach) s.near.push_back(v);
  }
  s.orientations = map::superFibonacci(opt.orientations);
}

/// Per orientation the rotation and each finger's rotated workspace box; per finger the shell of
/// distances its workspace spans.
void PoseEvaluator::Impl::buildOrientationTables() {
  Impl& s = *this;
  const std::size_t O = orientations.size();
  // Per orientation: the rotation and each finger's rotated workspace box (relative to the palm
  // origin), so that a pose's boxes are a translation away.
  s.rot.resize(O);
  s.rel_boxes.resize(O * F);
  for (std::size_t oi = 0; oi < O; ++oi) {
    s.rot[oi] = s.orientations[oi].toRotationMatrix();
    Eigen::Isometry3d R = Eigen::Isometry3d::Identity();
    R.linear() = s.rot[oi];
    for (std::size_t f = 0; f < F; ++f)
      s.rel_boxes[oi * F + f] = transformedBox(R, s.ws[f].boundsMin(), s.ws[f].boundsMax());
  }
  // Per finger: the range of distances from the palm origin to any point of its workspace voxels.
  // A fingertip centre outside that shell around a voxel centre is out of reach for every
  // orientation (exact: the shell bounds whole voxel cubes, not their centres).
  s.shell_lo.assign(F, std::numeric_limits<double>::infinity());
  s.shell_hi.assign(F, 0.0);
  for (std::size_t f = 0; f < F; ++f) {
    const double hd = 0.5 * std::sqrt(3.0) * s.ws[f].resolution();
    for (const auto& c : s.ws[f].occupiedCentres()) {
      s.shell_lo[f] = std::min(s.shell_lo[f], std::max(0.0, c.norm() - hd));
      s.shell_hi[f] = std::max(s.shell_hi[f], c.norm() + hd);
    }
  }
}

/// The fingertip centres of the samples, which of them are clear, bucketed into cells of sigma / 2.
void PoseEvaluator::Impl::bucketFingertips() {
  Impl& s = *this;
  const object::ObjectModel& object = *obj;
  const hand::HandModel& hand = *hand_model;
  // Fingertip centres (p + r n per sample) bucketed into cells of edge h = sigma / 2 aligned with
  // the map grid, so that every voxel centre is a cell corner and the cells around a voxel look
  // the same from every voxel. Per orientation and finger, the cells (relative to the voxel
  // centre) that the rotated workspace touches are listed once; a pose then tests only the
  // fingertip centres in those cells (exact pruning: every reachable one lies in a listed cell).
  const double tip_r = hand.fingertip_radius;
  s.tips.resize(object.samples.size());
  for (std::size_t i = 0; i < s.tips.size(); ++i)
    s.tips[i] = object.samples.points[i] + tip_r * object.samples.normals[i];
  // A fingertip in contact at sample i has its centre at tips[i] whatever the pose (up to the IK
  // tolerance): whether it penetrates the object elsewhere is decided once per sample, with the
  // contact tolerance shrunk by the IK tolerance so that the sphere at FK(q_goal) passes too.
  // Samples whose fingertip penetrates are no candidates at all (docs/map-generation.md).
  s.tip_clear.assign(s.tips.size(), 0);
  tbb::parallel_for(std::size_t{0}, s.tips.size(), [&](std::size_t i) {
    s.tip_clear[i] = s.collider->sphereHits(s.tips[i], tip_r - s.check.contact_tolerance + kIkTolerance) ? 0 : 1;
  });
  s.h = 0.5 * opt.sigma;
  s.cell_lo = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
  Eigen::Vector3i cell_hi = -s.cell_lo;
  for (const auto& t : s.tips) {
    s.cell_lo = s.cell_lo.cwiseMin(s.cellOf(t));
    cell_hi = cell_hi.cwiseMax(s.cellOf(t));
  }
  s.cell_n = (cell_hi - s.cell_lo).array() + 1;
  s.cell_first.assign(static_cast<std::size_t>(s.cell_n.prod()) + 1, 0);
  s.cell_ids.resize(s.tips.size());
  {
    std::vector<std::size_t> of(s.tips.size());
    for (std::size_t i = 0; i < s.tips.size(); ++i)
      if (s.tip_clear[i]) ++s.cell_first[(of[i] = s.cellIndex(s.cellOf(s.tips[i]))) + 1];
    for (std::size_t c = 1; c < s.cell_first.size(); ++c) s.cell_first[c] += s.cell_first[c - 1];
    std::vector<std::uint32_t> fill(s.cell_first.begin(), s.cell_first.end() - 1);
    for (std::size_t i = 0; i < s.tips.size(); ++i)
      if (s.tip_clear[i]) s.cell_ids[fill[of[i]]++] = static_cast<std::uint32_t>(i);  // ascending per cell
    s.cell_ids.resize(s.cell_first.back());
  }
  // The non-empty cells: integer coordinates (for the voxels' occupancy masks) and centres (for
  // the voxels' distance-shell test).
  for (std::size_t c = 0; c + 1 < s.cell_first.size(); ++c)
    if (s.cell_first[c + 1] > s.cell_first[c]) {
      const auto nx = static_cast<std::size_t>(s.cell_n.x()), ny = static_cast<std::size_t>(s.cell_n.y());
      const Eigen::Vector3i a = s.cell_lo + Eigen::Vector3i(static_cast<int>(c % nx), static_cast<int>((c / nx) % ny),
                                                            static_cast<int>(c / (nx * ny)));
      s.tip_cell_coords.push_back(a);
      s.tip_cell_centres.push_back(s.lo + s.h * (a.cast<double>().array() + 0.5).matrix());
    }
  s.cell_radius = 0.5 * std::sqrt(3.0) * s.h;
}

/// Per orientation and finger, the cells around a voxel centre that the rotated workspace touches.
void PoseEvaluator::Impl::buildWorkspaceRows() {
  Impl& s = *this;
  const std::size_t O = orientations.size();
  // Workspace voxels merged into cubes of about 5 mm (a whole number of voxels, so each voxel lies
  // in one cube); a rotated cube is covered by its axis-aligned box.
  s.rel_rows.resize(O * F);
  {
    std::vector<std::vector<Eigen::Vector3d>> cubes(F);
    std::vector<double> cube_half(F);
    for (std::size_t f = 0; f < F; ++f) {
      const double rw = s.ws[f].resolution();
      const double cw = rw * std::max(1.0, std::round(0.005 / rw));
      cube_half[f] = 0.5 * cw;
      std::vector<Eigen::Vector3i> keys;
      for (const auto& c : s.ws[f].occupiedCentres()) {
        keys.emplace_back(static_cast<int>(std::floor(c.x() / cw)), static_cast<int>(std::floor(c.y() / cw)),
                          static_cast<int>(std::floor(c.z() / cw)));
      }
      std::sort(keys.begin(), keys.end(), [](const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
        return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
      });
      keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
      for (const auto& k : keys) cubes[f].push_back(cw * (k.cast<double>().array() + 0.5).matrix());
    }
    // Offsets stay within the hand's reach: a dense window of (2 rc + 1)^3 cells marks them.
    double cube_reach = 0.0;
    for (std::size_t f = 0; f < F; ++f) cube_reach = std::max(cube_reach, std::sqrt(3.0) * cube_half[f]);
    s.rc = static_cast<int>(std::ceil((s.reach + cube_reach) / s.h)) + 2;
    // Offsets are stored in 8 bits: for a sigma so fine that the reach spans more than 127 cells
    // (sigma below ~3 mm for this hand) the lists would also be very long, and every pose tests
    // every sample instead (the same result).
    s.cell_lists = s.rc <= 127;
    s.wn = 2 * s.rc + 1;
    s.nw = (s.wn + 63) / 64;
    std::vector<OccupancyBoxes> boxes;
    for (std::size_t f = 0; f < F && s.cell_lists; ++f) boxes.emplace_back(s.ws[f]);
    if (s.cell_lists)
      tbb::parallel_for(std::size_t{0}, O, [&](std::size_t oi) {
        const Eigen::Matrix3d& R = s.rot[oi];
        const Eigen::Matrix3d A = R.cwiseAbs();
        std::vector<char> seen(static_cast<std::size_t>(wn) * wn * wn, 0);
        std::vector<std::int32_t> marked;
        for (std::size_t f = 0; f < F; ++f) {
          const Eigen::Vector3d e = A * Eigen::Vector3d::Constant(cube_half[f]) + Eigen::Vector3d::Constant(1e-9);
          marked.clear();
          for (const auto& w : cubes[f]) {
            const Eigen::Vector3d c = R * w;
            const Eigen::Vector3d a = ((c - e) / h).array().floor(), b = ((c + e) / h).array().floor();
            for (int z = static_cast<int>(a.z()); z <= static_cast<int>(b.z()); ++z)
              for (int y = static_cast<int>(a.y()); y <= static_cast<int>(b.y()); ++y)
                for (int x = static_cast<int>(a.x()); x <= static_cast<int>(b.x()); ++x) {
                  const std::int32_t idx = ((z + rc) * wn + (y + rc)) * wn + (x + rc);  // (z, y, x) order
                  if (!seen[static_cast<std::size_t>(idx)]) {
                    seen[static_cast<std::size_t>(idx)] = 1;
                    marked.push_back(idx);
                  }
                }
          }
          std::sort(marked.begin(), marked.end());
          auto& out = s.rel_rows[oi * F + f];
          for (const std::int32_t idx : marked) {
            seen[static_cast<std::size_t>(idx)] = 0;
            const int row = idx / wn, bx = idx % wn;
            const auto word = static_cast<std::uint32_t>(row * nw + bx / 64);
            if (out.empty() || out.back().word != word) {
              out.push_back({word, static_cast<std::int16_t>((bx / 64) * 64 - rc),
                             static_cast<std::int8_t>(row % wn - rc), static_cast<std::int8_t>(row / wn - rc), 0, 0});
            }
            out.back().mask |= std::uint64_t{1} << (bx % 64);
          }
          // Each listed cell against the workspace voxels: the box of its rotated cube in the
          // hand frame (grown by 1e-9 m for the round-off of the samples' cells and of their
          // hand-frame positions). A cell meeting no occupied voxel is dropped; one lying in
          // occupied voxels only passes all its samples untested (the same candidates).
          const Eigen::Matrix3d Rt = R.transpose();
          const Eigen::Vector3d half =
              Rt.cwiseAbs() * Eigen::Vector3d::Constant(0.5 * h) + Eigen::Vector3d::Constant(1e-9);
          std::size_t kept = 0;
          for (RowBits rb : out) {
            for (std::uint64_t bits = rb.mask; bits != 0; bits &= bits - 1) {
              const int b = __builtin_ctzll(bits);
              const Eigen::Vector3d mid = h * Eigen::Vector3d(rb.x0 + b + 0.5, rb.dy + 0.5, rb.dz + 0.5);
              const Eigen::Vector3d c = Rt * mid;
              const auto box = boxes[f].classify(c - half, c + half);
              const std::uint64_t bit = std::uint64_t{1} << b;
              if (box == OccupancyBoxes::Box::Empty) rb.mask &= ~bit;
              if (box == OccupancyBoxes::Box::Full) rb.inside |= bit;
            }
            if (rb.mask != 0) out[kept++] = rb;
          }
          out.resize(kept);
        }
      });
  }
}

PoseEvaluator::PoseEvaluator(const object::ObjectModel& obj, const hand::HandModel& hand, const GenerateOptions& opt)
    : impl_(std::make_unique<Impl>()) {
  opt.validate();
  Impl& s = *impl_;
  s.obj = &obj;
  s.hand_copy = hand;
  s.hand_model = &s.hand_copy;
  s.opt = opt;
  s.selectFingers();
  if (obj.samples.size() == 0) throw InputError(obj.name + ": the object has no surface samples");
  s.F = s.finger_idx.size();
  double palm_margin = 0.0;
  for (const auto& b : hand.palm) palm_margin = std::max(palm_margin, b.half_extents.norm());
  // The fingers' tables and the object's collider do not depend on each other: built side by side.
  tbb::parallel_invoke(
      [&] { s.buildWorkspaces(); },
      [&] {
        s.collider = std::make_unique<collision::ObjectCollider>(
            obj, collision::ColliderOptions{opt.sdf_resolution, std::max(0.03, palm_margin) + opt.sdf_resolution});
      });
  s.buildEmptyMap();
  s.graph = object::buildNeighbourGraph(obj.samples.points, object::defaultNeighbourRadius(obj.samples.points));
  s.problem = grasp::IcrProblem{&obj.samples, &s.graph, obj.center_of_mass, obj.torque_scale};
  s.contact = grasp::ContactModel{opt.mu, opt.edges};
  s.bounds = grasp::SupportBounds(s.problem, s.contact);

  s.buildOrientationTables();
  s.bucketFingertips();
  s.buildWorkspaceRows();
  s.reach_box = obj.bbox;
  s.reach_box.min().array() -= hand.fingertip_radius;
  s.reach_box.max().array() += hand.fingertip_radius;
}

PoseEvaluator::~PoseEvaluator() = default;

grasp::EnumerateCounters PoseEvaluator::searchCounters(const Scratch& scratch) const {
  return scratch.search_counters;
}

std::size_t PoseEvaluator::fingertipBlockedSamples() const {
  return static_cast<std::size_t>(std::count(impl_->tip_clear.begin(), impl_->tip_clear.end(), 0));
}

const map::GraspMap& PoseEvaluator::emptyMap() const {
  return impl_->empty;
}
const std::vector<std::size_t>& PoseEvaluator::nearVoxels() const {
  return impl_->near;
}
std::size_t PoseEvaluator::orientationCount() const {
  return impl_->orientations.size();
}
Eigen::Quaterniond PoseEvaluator::orientation(std::size_t i) const {
  return impl_->orientations.at(i);
}
const hand::HandModel& PoseEvaluator::hand() const {
  return *impl_->hand_model;
}
const object::ObjectModel& PoseEvaluator::object() const {
  return *impl_->obj;
}
const collision::ObjectCollider& PoseEvaluator::collider() const {
  return *impl_->collider;
}
const std::vector<int>& PoseEvaluator::fingers() const {
  return impl_->finger_idx;
}

std::optional<std::size_t> PoseEvaluator::findOrientation(const Eigen::Quaterniond& q, double tolerance) const {
  const Eigen::Quaterniond u = q.normalized();
  for (std::size_t i = 0; i < impl_->orientations.size(); ++i)
    if (impl_->orientations[i].angularDistance(u) <= tolerance) return i;
  return std::nullopt;
}

void PoseEvaluator::ScratchDeleter::operator()(Scratch* s) const noexcept {
  delete s;
}

PoseEvaluator::ScratchPtr PoseEvaluator::makeScratch() const {
  const Impl& s = *impl_;
  ScratchPtr sc(new Scratch());
  sc->cand.resize(s.F);
  sc->work.resize(s.F);
  sc->live.resize(s.F);
  sc->take_state.assign(s.F, std::vector<std::int8_t>(s.obj->samples.size(), 0));
  sc->take_q.assign(s.F, std::vector<Eigen::VectorXd>(s.obj->samples.size()));
  sc->take_parts.assign(s.F, std::vector<std::vector<collision::Part>>(s.obj->samples.size()));
  sc->touched.resize(s.F);
  sc->work_pos.assign(s.F, std::vector<std::uint32_t>(s.obj->samples.size(), 0));
  sc->rest_state.resize(s.F);
  sc->pair_first.assign(s.F * s.F, 0);
  sc->order.resize(s.F);
  sc->boxes.resize(s.F);
  sc->overlap.resize(s.F);
  sc->allowed.assign(s.F, std::vector<char>(s.obj->samples.size(), 0));
  sc->hand_tip.assign(s.obj->samples.size(), Eigen::Vector3d::Zero());
  sc->hand_tip_stamp.assign(s.obj->samples.size(), 0);
  if (s.cell_lists)
    sc->occ.assign(static_cast<std::size_t>(s.wn) * static_cast<std::size_t>(s.wn) * static_cast<std::size_t>(s.nw), 0);
  sc->q_all.resize(s.hand_model->fingers.size());
  sc->in_contact.assign(s.hand_model->fingers.size(), false);
  for (int f : s.finger_idx) sc->in_contact[static_cast<std::size_t>(f)] = true;
  return sc;
}

bool PoseEvaluator::prepareVoxel(Scratch& sc, std::size_t v) const {
  const Impl& s = *impl_;
  if (v >= s.empty.dims.size()) throw InputError("voxel " + std::to_string(v) + " is outside the grid");
  sc.voxel = v;
  sc.prepared = true;
  sc.centre = s.empty.voxelCenter(v);
  // The voxel centre is the corner (2i+1, 2j+1, 2k+1) of the fingertip cells.
  const auto ijk = s.empty.dims.ijk(v);
  sc.corner = Eigen::Vector3i(2 * static_cast<int>(ijk[0]) + 1, 2 * static_cast<int>(ijk[1]) + 1,
                              2 * static_cast<int>(ijk[2]) + 1);
  // This voxel's window: which cells around it hold fingertip centres.
  if (s.cell_lists) {
    for (const std::size_t w : sc.occ_set) sc.occ[w] = 0;
    sc.occ_set.clear();
    for (const Eigen::Vector3i& a : s.tip_cell_coords) {
      const Eigen::Vector3i d = a - sc.corner;
      if (d.cwiseAbs().maxCoeff() > s.rc) continue;
      const int bx = d.x() + s.rc;
      const auto w = static_cast<std::size_t>(((d.z() + s.rc) * s.wn + (d.y() + s.rc)) * s.nw + bx / 64);
      if (sc.occ[w] == 0) sc.occ_set.push_back(w);
      sc.occ[w] |= std::uint64_t{1} << (bx % 64);
    }
  }
  // A finger with no fingertip cell near its distance shell reaches nothing from this voxel,
  // whatever the orientation: the whole voxel is unreachable.
  for (std::size_t f = 0; f < s.F; ++f) {
    const double rlo = std::max(0.0, s.shell_lo[f] - s.cell_radius), rhi = s.shell_hi[f] + s.cell_radius;
    bool any = false;
    for (std::size_t k = 0; k < s.tip_cell_centres.size() && !any; ++k) {
      const double r2 = (s.tip_cell_centres[k] - sc.centre).squaredNorm();
      any = r2 >= rlo * rlo && r2 <= rhi * rhi;
    }
    if (!any) return false;
  }
  return true;
}

// ---- The per-pose stages (docs/map-generation.md) --------------------------------------------------

/// What the stages of one pose share.
struct PoseEvaluator::Impl::Pose {
  std::size_t oi = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d Rt = Eigen::Matrix3d::Identity();     ///< object -> hand rotation
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  ///< hand frame in the object frame
  PoseTrace* trace = nullptr;
  PoseStatus last = PoseStatus::NoForceClosure;  ///< reason of the last refusal
  /// The search's outcome into the trace, when there is one.
  void recordPrototype(const grasp::PrototypeResult& proto) const {
    if (!trace) return;
    trace->prototype_found = proto.found;
    trace->contacts = proto.contacts;
    trace->epsilon = proto.epsilon;
  }
};

/// Stages 1-2: the workspaces reach the object, and every finger has reachable samples (sc.cand).
bool PoseEvaluator::Impl::reachStage(Scratch& sc, Pose& P, bool brute) const {
  const Impl& s = *this;
  const std::size_t oi = P.oi;
  const Eigen::Vector3d& centre = P.centre;
  const Eigen::Matrix3d& Rt = P.Rt;
  PoseTrace* trace = P.trace;
  // 1. Every finger's workspace box must reach the object's box (grown by the fingertip radius).
  for (std::size_t f = 0; f < F; ++f) {
    const Eigen::AlignedBox3d& rb = s.rel_boxes[oi * F + f];
    sc.boxes[f] = Eigen::AlignedBox3d(rb.min() + centre, rb.max() + centre);
    if (!sc.boxes[f].intersects(s.reach_box)) return false;
  }
  if (trace) trace->workspaces_reach_object = true;
  // 2. Reachable samples per finger: the fingertip centres in the cells the rotated workspace
  // touches whose position lies in Phi. Most selective finger first (smallest overlap of its
  // workspace box with the object's), so that a finger without candidates ends the test early.
  for (std::size_t f = 0; f < F; ++f) {
    sc.order[f] = f;
    sc.overlap[f] = sc.boxes[f].intersection(s.reach_box).volume();
    sc.cand[f].clear();
  }
  std::sort(sc.order.begin(), sc.order.end(), [&](std::size_t x, std::size_t y) {
    return sc.overlap[x] < sc.overlap[y] || (sc.overlap[x] == sc.overlap[y] && x < y);
  });
  if (++sc.stamp == 0) {  // wrapped: no sample holds a current position
    std::fill(sc.hand_tip_stamp.begin(), sc.hand_tip_stamp.end(), 0);
    sc.stamp = 1;
  }
  bool all = true;
  for (std::size_t k = 0; k < F && (all || trace); ++k) {
    const std::size_t f = sc.order[k];
    if (brute || !s.cell_lists) {  // the oracle of the cell lists: every sample
      for (std::uint32_t smp = 0; smp < s.tips.size(); ++smp)
        if (s.tip_clear[smp] && s.ws[f].contains(Rt * (s.tips[smp] - centre))) sc.cand[f].push_back(smp);
    } else {
      for (const RowBits& rb : s.rel_rows[oi * F + f]) {
        std::uint64_t hit = rb.mask & sc.occ[rb.word];
        while (hit != 0) {
          const int b = __builtin_ctzll(hit);
          hit &= hit - 1;
          const std::size_t c =
              s.cellIndex(Eigen::Vector3i(sc.corner.x() + rb.x0 + b, sc.corner.y() + rb.dy, sc.corner.z() + rb.dz));
          if ((rb.inside >> b) & 1) {
            sc.cand[f].insert(sc.cand[f].end(), s.cell_ids.begin() + s.cell_first[c],
                              s.cell_ids.begin() + s.cell_first[c + 1]);
            continue;
          }
          for (std::uint32_t x = s.cell_first[c]; x < s.cell_first[c + 1]; ++x) {
            const std::uint32_t smp = s.cell_ids[x];
            if (sc.hand_tip_stamp[smp] != sc.stamp) {
              sc.hand_tip[smp] = Rt * (s.tips[smp] - centre);
              sc.hand_tip_stamp[smp] = sc.stamp;
            }
            if (s.ws[f].contains(sc.hand_tip[smp])) sc.cand[f].push_back(smp);
          }
        }
      }
      std::sort(sc.cand[f].begin(), sc.cand[f].end());
    }
    all = all && !sc.cand[f].empty();
  }
  if (trace) {
    trace->reachable.resize(F);
    for (std::size_t f = 0; f < F; ++f) trace->reachable[f] = sc.cand[f].size();
  }
  if (!all) return false;
  return all;
}

/// Stage 3: the palm boxes and the fingers at rest clear the object (they do not depend on the grasp).
bool PoseEvaluator::Impl::bodyStage(Scratch& sc, Pose& P) const {
  const Impl& s = *this;
  const hand::HandModel& hand = *s.hand_model;
  const Eigen::Isometry3d& T = P.T;
  PoseTrace* trace = P.trace;
  // 3. Palm and the fingers at rest against the object (grid bounds decide where they can;
  // exact otherwise): they do not depend on the grasp.
  if (trace) trace->palm_checked = true;
  for (std::size_t b = 0; b < hand.palm.size(); ++b) {
    const hand::Box& box = hand.palm[b];
    if (s.collider->boxHits(T * box.pose, box.half_extents)) {
      if (trace) {
        trace->collision_part = "palm[" + std::to_string(b) + "]";
        trace->rejections.push_back("palm[" + std::to_string(b) + "] meets the object, clearance " +
                                    std::to_string(s.collider->boxClearance(T * box.pose, box.half_extents)) + " m");
      }
      return false;
    }
  }
  sc.rest_parts.clear();
  for (std::size_t f = 0; f < hand.fingers.size(); ++f)
    if (!sc.in_contact[f])
      collision::placeFinger(hand, T, f, hand.fingers[f].restConfiguration(), false, sc.rest_parts);
  // The grasping fingers' links fixed to their bases (the knuckles) do not move with the joints:
  // checked here once per pose, not per contact.
  sc.finger_parts = sc.rest_parts;
  for (const int hf : s.finger_idx) {
    const std::size_t first = sc.finger_parts.size();
    const auto& finger = hand.fingers[static_cast<std::size_t>(hf)];
    collision::placeFinger(hand, T, static_cast<std::size_t>(hf), finger.restConfiguration(), true, sc.finger_parts);
    sc.finger_parts.erase(std::remove_if(sc.finger_parts.begin() + static_cast<std::ptrdiff_t>(first), sc.finger_parts.end(),
                                         [&](const collision::Part& p) { return !fixedToBase(hand, p); }),
                          sc.finger_parts.end());
  }
  {
    const collision::CheckResult cr = collision::checkHand(*s.collider, sc.finger_parts, s.check);
    if (cr.verdict != collision::Verdict::Clear) {
      if (trace) {
        const collision::Part& bad = sc.finger_parts[static_cast<std::size_t>(cr.part)];
        trace->collision_part = bad.name(hand);
        trace->rejections.push_back(trace->collision_part + (fixedToBase(hand, bad) ? " (knuckle): " : " (at rest): ") +
                                    collision::toString(cr.verdict));
      }
      return false;
    }
  }
  if (trace) trace->palm_clear = true;
  return true;
}

/// Stages 5-6 for one finger and sample, cached per pose: IK converges (q_goal), the finger's
/// phalanges clear the object and its fingertip penetrates nowhere beyond the contact tolerance.
/// Depends on (pose, finger, sample) only.
bool PoseEvaluator::Impl::takeable(Scratch& sc, Pose& P, std::size_t f, std::uint32_t smp) const {
  const Impl& s = *this;
  const hand::HandModel& hand = *s.hand_model;
  const Eigen::Isometry3d& T = P.T;
  std::int8_t& st = sc.take_state[f][smp];
  if (st != 0) return st > 0;
  sc.touched[f].push_back(smp);
  const std::size_t hf = static_cast<std::size_t>(s.finger_idx[f]);
  const auto& finger = hand.fingers[hf];
  const hand::IkResult ik = fingerIk(P, f, smp);
  if (ik.status != hand::IkStatus::Converged) {
    if (P.trace) {
      P.trace->rejections.push_back(finger.name + " sample " + std::to_string(smp) + ": IK " +
                                    hand::toString(ik.status) + ", residual " + numberText(ik.residual) + " m");
    }
    P.last = PoseStatus::IkFailed;
    st = -1;
    return false;
  }
  sc.finger_parts.clear();
  collision::placeFinger(hand, T, hf, ik.q, true, sc.finger_parts);
  std::vector<collision::Part>& placed = sc.take_parts[f][smp];
  placed.assign(sc.finger_parts.begin(), sc.finger_parts.end());  // the whole finger, for accept
  // The fingertip was checked with its sample (tip_clear), the knuckle with the pose (bodyStage):
  // the moving phalanges remain.
  sc.finger_parts.erase(std::remove_if(sc.finger_parts.begin(), sc.finger_parts.end(),
                                       [&](const collision::Part& p) {
                                         return p.kind == collision::PartKind::Fingertip || fixedToBase(hand, p);
                                       }),
                        sc.finger_parts.end());
  // Most refused contacts have a phalanx deep in the object: a few grid points along the axes
  // prove it before the full check (the same verdict; a trace names the part checkHand finds).
  if (P.trace == nullptr && collision::linksCertainlyHit(*s.collider, sc.finger_parts)) {
    P.last = PoseStatus::LinkCollision;
    st = -1;
    return false;
  }
  const collision::CheckResult cr = collision::checkHand(*s.collider, sc.finger_parts, s.check);
  if (cr.verdict != collision::Verdict::Clear) {
    P.last = PoseStatus::LinkCollision;
    if (P.trace) {
      // No clearance here (an exact distance per refused contact would dominate the trace's cost);
      // `graspmap pose` reports every part's clearance for the grasp it keeps.
      const collision::Part& bad = sc.finger_parts[static_cast<std::size_t>(cr.part)];
      P.trace->rejections.push_back(finger.name + " sample " + std::to_string(smp) + ": " + bad.name(hand) + " " +
                                    collision::toString(cr.verdict));
    }
    st = -1;
    return false;
  }
  sc.take_q[f][smp] = ik.q;
  st = 1;
  return true;
}

/// The pose of orientation oi at the prepared voxel, and a fresh trace (when given) of it.
PoseEvaluator::Impl::Pose PoseEvaluator::Impl::beginPose(Scratch& sc, std::size_t oi, PoseTrace* trace,
                                                         const char* caller) const {
  if (!sc.prepared) throw std::logic_error(std::string("PoseEvaluator::") + caller + ": prepareVoxel first");
  if (oi >= orientations.size())
    throw InputError("orientation " + std::to_string(oi) + " is outside the set of " +
                     std::to_string(orientations.size()));
  // Which samples each finger can take depends on the pose: the cache starts empty.
  for (std::size_t f = 0; f < F; ++f) {
    for (const std::uint32_t smp : sc.touched[f]) sc.take_state[f][smp] = 0;
    sc.touched[f].clear();
  }
  Pose P;
  P.oi = oi;
  P.centre = sc.centre;
  P.Rt = rot[oi].transpose();
  P.T.linear() = rot[oi];
  P.T.translation() = sc.centre;
  P.trace = trace;
  if (trace) {
    *trace = {};
    trace->position = sc.centre;
    trace->orientation = orientations[oi];
  }
  return P;
}

/// The finger's IK for the sample: from the joint sample that marked the target's workspace voxel
/// (then the joint box centre and one corner).
hand::IkResult PoseEvaluator::Impl::fingerIk(const Pose& P, std::size_t f, std::uint32_t smp) const {
  const auto& finger = hand_model->fingers[static_cast<std::size_t>(finger_idx[f])];
  const Eigen::Vector3d target = P.Rt * (tips[smp] - P.centre);
  // A target farther than the tolerance from every reachable tip position cannot converge: refused
  // at once (the same verdict; a trace gets the iterated residual and q instead; without one only
  // the status is read, and q stays empty).
  if (P.trace == nullptr) {
    const double bound = reach_bounds[f].lowerBoundAbove(target, kIkTolerance);
    if (bound > kIkTolerance) {
      hand::IkResult out;
      out.status = hand::IkStatus::Unreachable;
      out.residual = bound;
      return out;
    }
  }
  const std::ptrdiff_t c = ws[f].seedIndex(target);
  if (c < 0) return hand::solvePositionIk(finger, target, {kIkTolerance, 200, 3});
  if (!ik_starts[f].empty()) {
    const std::size_t size = static_cast<std::size_t>(hand::ikStartSize(finger));
    return hand::refinePositionIkFrom(finger, target, ik_starts[f].data() + static_cast<std::size_t>(c) * size,
                                      kIkTolerance);
  }
  const Eigen::VectorXd seed =
      Eigen::Map<const Eigen::VectorXd>(ws[f].seedValues(static_cast<std::size_t>(c)), finger.dofs());
  return hand::refinePositionIk(finger, target, seed, kIkTolerance);
}

/// Stage 6, the combination: every finger takes its contact and no two fingers (grasping at
/// q_goal, resting at rest) meet. The prototype search's acceptance test.
bool PoseEvaluator::Impl::accept(Scratch& sc, Pose& P, const std::vector<std::uint32_t>& contacts) const {
  const Impl& s = *this;
  const hand::HandModel& hand = *s.hand_model;
  for (std::size_t f = 0; f < F; ++f)
    if (!takeable(sc, P, f, contacts[f])) return false;
  // Finger against finger (the grasping fingers at q_goal, placed when their contacts were found
  // takeable, and those at rest, placed by bodyStage).
  sc.finger_parts = sc.rest_parts;
  for (std::size_t f = 0; f < F; ++f) {
    const auto& placed = sc.take_parts[f][contacts[f]];
    sc.finger_parts.insert(sc.finger_parts.end(), placed.begin(), placed.end());
  }
  const collision::CheckResult cr = collision::checkFingers(sc.finger_parts);
  if (cr.verdict == collision::Verdict::Clear) return true;
  P.last = PoseStatus::FingersCollide;
  if (P.trace) {
    P.trace->rejections.push_back(
                                  sc.finger_parts[static_cast<std::size_t>(cr.part)].name(hand) + " meets " +
                                  sc.finger_parts[static_cast<std::size_t>(cr.other)].name(hand));
  }
  return false;
}

/// The search's fingers' check between the takeable contacts of work (resetPairs): accept's verdict,
/// with finger against finger decided per pair of fingers and cached per pair of contacts (a set of
/// parts is clear exactly when every two of its fingers' parts are: collision::firstMeeting).
bool PoseEvaluator::Impl::acceptCached(Scratch& sc, Pose& P, const std::vector<std::uint32_t>& contacts) const {
  const Impl& s = *this;
  const hand::HandModel& hand = *s.hand_model;
  std::size_t idx[kMaxFingers];
  for (std::size_t f = 0; f < F; ++f) {
    if (!takeable(sc, P, f, contacts[f])) return false;
    idx[f] = sc.work_pos[f][contacts[f]];
  }
  // One cached verdict between two sets of parts: known clear, known to meet (found again only to
  // name the pair in a trace), or decided now.
  auto clear = [&](std::int8_t& st, std::span<const collision::Part> a, std::span<const collision::Part> b) {
    if (st > 0) return true;
    if (st < 0 && !P.trace) {
      P.last = PoseStatus::FingersCollide;
      return false;
    }
    const auto [i, j] = collision::firstMeeting(a, b);
    st = i < 0 ? 1 : -1;
    if (i < 0) return true;
    P.last = PoseStatus::FingersCollide;
    if (P.trace)
      P.trace->rejections.push_back(a[static_cast<std::size_t>(i)].name(hand) + " meets " +
                                    b[static_cast<std::size_t>(j)].name(hand));
    return false;
  };
  const std::span<const collision::Part> rest(sc.rest_parts);
  if (!clear(sc.rest_rest, rest, rest)) return false;
  for (std::size_t f = 0; f < F; ++f)
    if (!clear(sc.rest_state[f][idx[f]], sc.take_parts[f][contacts[f]], rest)) return false;
  for (std::size_t a = 0; a < F; ++a)
    for (std::size_t b = a + 1; b < F; ++b) {
      std::int8_t& st = sc.pair_state[sc.pair_first[a * F + b] + idx[a] * sc.work[b].size() + idx[b]];
      if (!clear(st, sc.take_parts[a][contacts[a]], sc.take_parts[b][contacts[b]])) return false;
    }
  return true;
}

/// The fingers' check caches of acceptCached, empty for the work lists of this pose.
void PoseEvaluator::Impl::resetPairs(Scratch& sc) const {
  std::size_t total = 0;
  for (std::size_t f = 0; f < F; ++f) {
    for (std::size_t k = 0; k < sc.work[f].size(); ++k) sc.work_pos[f][sc.work[f][k]] = static_cast<std::uint32_t>(k);
    sc.rest_state[f].assign(sc.work[f].size(), 0);
    for (std::size_t b = f + 1; b < F; ++b) {
      sc.pair_first[f * F + b] = total;
      total += sc.work[f].size() * sc.work[b].size();
    }
  }
  sc.pair_state.assign(total, 0);
  sc.rest_rest = 0;
}

/// Before stages 5-6: the candidates no force-closure combination can use leave sc.live (a copy of
/// sc.cand).
/// A candidate whose cone lies strictly on the negative side of a fixed direction d_k along which
/// every remaining candidate of every other finger does too is in no force-closure combination:
/// its combinations all lie on one side of a hyperplane through the origin. Dropping it can make
/// more such directions common, so this repeats until nothing changes. Exact: the force-closure
/// combinations of the lists stay, and so does the best grasp; its takeability is never asked.
/// False (no_force_closure) when some finger is left without candidates.
bool PoseEvaluator::Impl::dropSeparated(Scratch& sc, Pose& P) const {
  constexpr int W = grasp::SupportBounds::kWords;
  std::uint64_t all[kMaxFingers][W];
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t f = 0; f < F; ++f) {
      for (int w = 0; w < W; ++w) all[f][w] = ~std::uint64_t{0};
      for (const std::uint32_t smp : sc.live[f]) {
        const std::uint64_t* m = bounds.separatingMask(smp);
        for (int w = 0; w < W; ++w) all[f][w] &= m[w];
      }
    }
    for (std::size_t f = 0; f < F; ++f) {
      std::uint64_t others[W];
      bool any = false;
      for (int w = 0; w < W; ++w) {
        others[w] = ~std::uint64_t{0};
        for (std::size_t g = 0; g < F; ++g)
          if (g != f) others[w] &= all[g][w];
        any = any || others[w] != 0;
      }
      if (!any) continue;
      const auto kept = std::remove_if(sc.live[f].begin(), sc.live[f].end(), [&](std::uint32_t smp) {
        const std::uint64_t* m = bounds.separatingMask(smp);
        for (int w = 0; w < W; ++w)
          if ((m[w] & others[w]) != 0) return true;
        return false;
      });
      if (kept == sc.live[f].end()) continue;
      sc.live[f].erase(kept, sc.live[f].end());
      changed = true;
      if (sc.live[f].empty()) {
        P.last = PoseStatus::NoForceClosure;
        if (P.trace) {
          P.trace->rejections.push_back(hand_model->fingers[static_cast<std::size_t>(finger_idx[f])].name +
                                        ": every reachable candidate is separated from the origin together with "
                                        "every candidate of the other fingers (no force closure)");
        }
        return false;
      }
      break;  // the finger's AND changed: recompute
    }
  }
  return true;
}

/// Stages 5-6 before the search: every candidate is tested for takeability (IK, its finger clear
/// of the object); the search then runs over the contacts the fingers can take. A pose where some
/// finger can take none of its candidates is refused as soon as that is known: the fingers are
/// tested in turns, one candidate each, until every finger has a takeable contact (or one has run
/// out), so that a refused pose costs about the failing finger's candidates times the fingers,
/// not every candidate of the fingers before it. Takeability depends on (pose, finger, sample)
/// only: the sets are the same in any order.
/// A trace's count of every finger's takeable candidates (all reachable ones, dropped or not); the
/// pose's status stays the search's.
void PoseEvaluator::Impl::traceTakeable(Scratch& sc, Pose& P) const {
  if (!P.trace) return;
  const PoseStatus last = P.last;
  for (std::size_t f = 0; f < F; ++f) {
    std::size_t n = 0;
    for (const std::uint32_t smp : sc.cand[f]) n += takeable(sc, P, f, smp) ? 1 : 0;
    P.trace->takeable.push_back(n);
  }
  P.last = last;
}

bool PoseEvaluator::Impl::filterTakeable(Scratch& sc, Pose& P, bool drop) const {
  for (std::size_t f = 0; f < F; ++f) sc.live[f] = sc.cand[f];
  if (drop && !dropSeparated(sc, P)) {
    traceTakeable(sc, P);
    return false;
  }
  std::size_t next[kMaxFingers] = {};
  bool has[kMaxFingers] = {};
  for (std::size_t f = 0; f < F; ++f) sc.work[f].clear();
  bool refused = false;
  for (std::size_t open = F; open > 0 && !refused;) {
    open = 0;
    for (std::size_t f = 0; f < F && !refused; ++f) {
      if (has[f]) continue;
      if (next[f] == sc.live[f].size()) {
        refused = true;  // finger f can take none of its candidates
        break;
      }
      const std::uint32_t smp = sc.live[f][next[f]++];
      if (takeable(sc, P, f, smp)) {
        sc.work[f].push_back(smp);
        has[f] = true;
      } else {
        ++open;
      }
    }
  }
  traceTakeable(sc, P);
  if (refused) return false;
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t k = next[f]; k < sc.live[f].size(); ++k)
      if (takeable(sc, P, f, sc.live[f][k])) sc.work[f].push_back(sc.live[f][k]);
  resetPairs(sc);
  return true;
}

/// Stage 4, exhaustive: every combination of one takeable candidate per finger (the oracle).
bool PoseEvaluator::Impl::exhaustiveSearch(Scratch& sc, Pose& P, grasp::PrototypeResult& proto) const {
  const Impl& s = *this;
  // The oracle: every combination of one takeable candidate per finger, the best force-closure
  // one whose fingers do not meet (ties: the first in candidate order, finger 0 most significant). Exact pruning only:
  // a combination is skipped when an upper bound of its epsilon is at most the best so far.
  proto = {};
  if (!filterTakeable(sc, P, false)) return false;  // every candidate: the oracle drops none
  std::vector<std::size_t> idx(F, 0);
  std::vector<std::uint32_t> combo(F);
  P.last = PoseStatus::NoForceClosure;
  while (true) {
    for (std::size_t f = 0; f < F; ++f) combo[f] = sc.work[f][idx[f]];
    const grasp::WrenchSet W = grasp::sampleWrenches(s.problem, combo, s.contact);
    if (grasp::epsilonUpperBound(W) > proto.epsilon && !grasp::separatedFromOrigin(W, 32) &&
        grasp::forceClosure(W) == grasp::FcStatus::ForceClosure) {
      const grasp::QualityResult q = grasp::epsilonFastAbove(W, proto.epsilon);
      if (!q.below_threshold && q.forceClosure() && q.epsilon > proto.epsilon && accept(sc, P, combo)) {
        proto.found = true;
        proto.epsilon = q.epsilon;
        proto.contacts = combo;
      }
    }
    // Next: the last finger fastest, so that "first" means lexicographic with finger 0 most
    // significant, the fast search's order of ties.
    std::size_t f = F;
    while (f > 0 && ++idx[f - 1] == sc.work[f - 1].size()) idx[--f] = 0;
    if (f == 0) break;
  }
  P.recordPrototype(proto);
  return proto.found;
}

/// Stage 4, fast: over the takeable contacts, the opposition sweep (each thumb contact with the
/// most opposed contact of every other finger), the random draws, then coordinate ascent that
/// tries every contact of one finger at a time; a draw becomes the best only if the fingers do not
/// meet (docs/map-generation.md).
bool PoseEvaluator::Impl::fastSearch(Scratch& sc, Pose& P, grasp::PrototypeResult& proto) const {
  const Impl& s = *this;
  if (!filterTakeable(sc, P, true)) return false;
  grasp::PrototypeOptions po;
  po.contact = s.contact;
  po.initial_tries = s.opt.prototype_tries;
  po.improve_rounds = s.opt.prototype_rounds;
  po.candidates_per_round = s.opt.prototype_candidates;
  po.opposition_sweep = true;
  po.sweep_all = s.opt.prototype_candidates == 0;
  po.accept = [&](const std::vector<std::uint32_t>& c) { return acceptCached(sc, P, c); };
  po.seed = mix(mix(s.opt.seed, sc.voxel), P.oi);
  if (!sc.memo) sc.memo = std::make_unique<grasp::QualityMemo>();
  po.memo = sc.memo.get();
  P.last = PoseStatus::NoForceClosure;
  proto = grasp::findPrototype(s.problem, sc.work, po);
  // Then every combination the support bounds cannot rule out (exact: the best there is). The
  // enumeration asks the fingers' check first, of combinations not yet known to be force closure:
  // its refusals neither name the pose's status nor fill the trace (the heuristic's refusals, of
  // force-closure draws, do).
  const auto accept_quietly = [&](const std::vector<std::uint32_t>& c) {
    const PoseStatus last = P.last;
    PoseTrace* const trace = P.trace;
    P.trace = nullptr;
    const bool ok = acceptCached(sc, P, c);
    P.last = last;
    P.trace = trace;
    return ok;
  };
  proto = grasp::enumerateBest(s.problem, s.bounds, sc.work, s.contact, accept_quietly, proto, &sc.search_counters,
                               sc.memo.get());
  P.recordPrototype(proto);
  return proto.found;
}

/// Stage 7 and the record: q_goal of the accepted prototype, the reachable ICR around it.
PoseStatus PoseEvaluator::Impl::finish(Scratch& sc, Pose& P, const grasp::PrototypeResult& proto,
                                       map::PoseRecord* record, bool report_parts) const {
  const Impl& s = *this;
  const hand::HandModel& hand = *s.hand_model;
  const Eigen::Isometry3d& T = P.T;
  const Eigen::Matrix3d& Rt = P.Rt;
  const Eigen::Vector3d& centre = P.centre;
  PoseTrace* trace = P.trace;
  const std::size_t oi = P.oi;
  for (auto& q : sc.q_all) q.resize(0);  // fingers not taking part: rest configuration
  for (std::size_t f = 0; f < F; ++f) {
    const Eigen::VectorXd& q = sc.take_q[f][proto.contacts[f]];
    sc.q_all[static_cast<std::size_t>(s.finger_idx[f])] = q;
    if (trace) {
      trace->ik.push_back(hand::IkStatus::Converged);
      trace->ik_residual.push_back(
          (hand::fingertipPosition(hand.fingers[static_cast<std::size_t>(s.finger_idx[f])], q) -
           Rt * (s.tips[proto.contacts[f]] - centre))
              .norm());
      trace->q.push_back(q);
    }
  }
  if (trace) {
    trace->collision_checked = true;
    trace->collision = {};
  }
  if (trace && report_parts)
    trace->parts =
        collision::reportHand(*s.collider, hand, collision::placeHand(hand, T, sc.q_all, sc.in_contact), s.check);
  // 7. Reachable ICR around the prototype, over the samples each finger reaches (in Phi) and can
  // take (IK, the finger clear of the object): a region holds no contact its finger cannot take.
  // Takeability is asked only for the samples that pass the wrench test (few).
  for (std::size_t f = 0; f < F; ++f) {
    std::fill(sc.allowed[f].begin(), sc.allowed[f].end(), 0);
    for (auto smp : sc.cand[f]) sc.allowed[f][smp] = 1;
  }
  P.trace = nullptr;  // these takeability tests are not part of the search's story
  const std::function<bool(std::size_t, std::uint32_t)> take = [&](std::size_t f, std::uint32_t smp) {
    return takeable(sc, P, f, smp);
  };
  const grasp::IcrResult icr =
      grasp::computeIcr(s.problem, proto.contacts, {s.opt.quality_fraction, s.contact}, &sc.allowed, &take);
  P.trace = trace;
  if (!icr.ok) return PoseStatus::IcrFailed;
  if (trace) {
    for (std::size_t f = 0; f < F; ++f) {
      trace->icr_samples.push_back(icr.regions[f].size());
      trace->icr_regions.push_back(icr.regions[f]);
      trace->icr_area.push_back(icr.areas[f]);
    }
  }
  if (record) {
    map::PoseRecord& rec = *record;
    rec = {};
    Eigen::Quaternionf qr = s.orientations[oi].cast<float>();
    if (qr.w() < 0) qr.coeffs() = -qr.coeffs();
    rec.orientation = qr;
    rec.position = centre.cast<float>();
    rec.epsilon = static_cast<float>(proto.epsilon);
    for (std::size_t f = 0; f < F; ++f) {
      rec.ricr_samples.push_back(static_cast<std::uint32_t>(icr.regions[f].size()));
      rec.ricr_area.push_back(static_cast<float>(icr.areas[f]));
      const Eigen::VectorXd& q = sc.q_all[static_cast<std::size_t>(s.finger_idx[f])];
      for (int k = 0; k < q.size(); ++k) rec.q_goal.push_back(static_cast<float>(q[k]));
      rec.contacts.push_back(proto.contacts[f]);
    }
  }
  return PoseStatus::Valid;
}

PoseStatus PoseEvaluator::evaluateGrasp(Scratch& sc, std::size_t oi, const std::vector<std::uint32_t>& contacts,
                                        map::PoseRecord* record, PoseTrace* trace) const {
  const Impl& s = *impl_;
  if (contacts.size() != s.F)
    throw InputError("the grasp has " + std::to_string(contacts.size()) + " contacts; " + std::to_string(s.F) +
                     " fingers take part");
  for (const std::uint32_t c : contacts)
    if (c >= s.tips.size())
      throw InputError("contact sample " + std::to_string(c) + " is outside the object's " +
                       std::to_string(s.tips.size()) + " samples");
  PoseTrace local;
  if (trace == nullptr) trace = &local;
  Impl::Pose P = s.beginPose(sc, oi, trace, "evaluateGrasp");
  trace->contacts = contacts;
  if (!s.reachStage(sc, P, false)) return PoseStatus::Unreachable;
  if (!s.bodyStage(sc, P)) return PoseStatus::PalmCollision;
  const hand::HandModel& hand = *s.hand_model;
  PoseStatus status = PoseStatus::Valid;
  // Every finger's contact: reachable, then takeable; the parts at the IK solutions found.
  for (auto& q : sc.q_all) q.resize(0);
  for (std::size_t f = 0; f < s.F; ++f) {
    const std::uint32_t smp = contacts[f];
    const std::size_t hf = static_cast<std::size_t>(s.finger_idx[f]);
    const std::string& name = hand.fingers[hf].name;
    const hand::IkResult ik = s.fingerIk(P, f, smp);
    trace->ik.push_back(ik.status);
    trace->ik_residual.push_back(ik.residual);
    trace->q.push_back(ik.q);
    if (ik.status == hand::IkStatus::Converged) sc.q_all[hf] = ik.q;
    if (!s.tip_clear[smp]) {
      trace->rejections.push_back(name + " sample " + std::to_string(smp) +
                                  ": the fingertip sphere in contact there penetrates the object elsewhere");
      if (status == PoseStatus::Valid) status = PoseStatus::Unreachable;
      continue;
    }
    if (!std::binary_search(sc.cand[f].begin(), sc.cand[f].end(), smp)) {
      trace->rejections.push_back(name + " sample " + std::to_string(smp) + ": outside the finger's workspace Phi");
      if (status == PoseStatus::Valid) status = PoseStatus::Unreachable;
      continue;
    }
    if (!s.takeable(sc, P, f, smp) && status == PoseStatus::Valid) status = P.last;
  }
  trace->collision_checked = true;
  trace->parts =
      collision::reportHand(*s.collider, hand, collision::placeHand(hand, P.T, sc.q_all, sc.in_contact), s.check);
  if (status != PoseStatus::Valid) return status;
  if (!s.accept(sc, P, contacts)) return P.last;
  const grasp::WrenchSet W = grasp::sampleWrenches(s.problem, contacts, s.contact);
  const grasp::QualityResult q = grasp::epsilonFast(W);
  trace->epsilon = q.epsilon;
  if (!q.forceClosure()) {
    trace->rejections.push_back(std::string("the grasp is not force closure (") + grasp::toString(q.status) + ")");
    return PoseStatus::NoForceClosure;
  }
  trace->prototype_found = true;
  grasp::PrototypeResult proto;
  proto.found = true;
  proto.epsilon = q.epsilon;
  proto.contacts = contacts;
  trace->ik.clear();
  trace->ik_residual.clear();
  trace->q.clear();
  return s.finish(sc, P, proto, record, false);
}

PoseStatus PoseEvaluator::evaluate(Scratch& sc, std::size_t oi, map::PoseRecord* record, PoseTrace* trace, bool brute,
                                   bool report_parts) const {
  const Impl& s = *impl_;
  Impl::Pose P = s.beginPose(sc, oi, trace, "evaluate");
  if (!s.reachStage(sc, P, brute)) return PoseStatus::Unreachable;
  if (!s.bodyStage(sc, P)) return PoseStatus::PalmCollision;
  // 5.-6. then 4. Which candidates each finger can take — IK converges (q_goal) and its phalanges
  // clear the object (its fingertip was cleared with the sample) — depends on (pose, finger,
  // sample) only: decided once per pose and cached, for every candidate. The prototype search then
  // runs over those contacts only; a draw becomes its best only if the fingers do not meet.
  grasp::PrototypeResult proto;
  const bool found =
      s.opt.search == SearchMode::Exhaustive ? s.exhaustiveSearch(sc, P, proto) : s.fastSearch(sc, P, proto);
  if (!found) return P.last;
  return s.finish(sc, P, proto, record, report_parts);
}

}  // namespace graspmap::generate
