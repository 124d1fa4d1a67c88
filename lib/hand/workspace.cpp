// OctoMap is included here only.
#include "graspmap/hand/workspace.hpp"

#include <fcntl.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/hand/kinematics.hpp"

namespace graspmap::hand {

void WorkspaceOptions::validate() const {
  if (!(resolution >= 1e-4 && resolution <= 0.1)) {
    throw InputError("workspace.resolution = " + numberText(resolution) + ": must be in [0.0001, 0.1] m");
  }
  if (!(step_fraction > 0.0 && step_fraction <= 1.0)) {
    throw InputError("workspace.step_fraction = " + numberText(step_fraction) + ": must be in (0, 1]");
  }
}

bool FingertipWorkspace::voxel(std::int64_t i, std::int64_t j, std::int64_t k) const {
  i -= lo_[0];
  j -= lo_[1];
  k -= lo_[2];
  if (i < 0 || j < 0 || k < 0 || i >= dims_[0] || j >= dims_[1] || k >= dims_[2]) return false;
  return grid_[static_cast<std::size_t>((k * dims_[1] + j) * dims_[0] + i)] != 0;
}

std::ptrdiff_t FingertipWorkspace::seedIndex(const Eigen::Vector3d& p) const {
  if (!contains(p)) return -1;
  const double inv = 1.0 / res_;  // the same cell arithmetic as contains()
  const auto i = static_cast<std::size_t>(std::floor(p.x() * inv) - static_cast<double>(lo_[0]));
  const auto j = static_cast<std::size_t>(std::floor(p.y() * inv) - static_cast<double>(lo_[1]));
  const auto k = static_cast<std::size_t>(std::floor(p.z() * inv) - static_cast<double>(lo_[2]));
  // The seeds are in grid order: the cell's rank among the occupied cells indexes them.
  const std::size_t cell = (k * static_cast<std::size_t>(dims_[1]) + j) * static_cast<std::size_t>(dims_[0]) + i;
  const std::uint64_t below = bits_[cell >> 6] & ((std::uint64_t{1} << (cell & 63)) - 1);
  return static_cast<std::ptrdiff_t>(rank_[cell >> 6] + static_cast<std::size_t>(__builtin_popcountll(below)));
}

bool FingertipWorkspace::seed(const Eigen::Vector3d& p, Eigen::VectorXd& q) const {
  const std::ptrdiff_t c = seedIndex(p);
  if (c < 0) return false;
  q = Eigen::Map<const Eigen::VectorXd>(seedValues(static_cast<std::size_t>(c)), dofs_);
  return true;
}

bool FingertipWorkspace::containsWithin(const Eigen::Vector3d& p, double margin) const {
  if (res_ <= 0.0 || !p.allFinite()) return false;
  const auto r = static_cast<std::int64_t>(std::ceil(margin / res_));
  const std::int64_t ci = static_cast<std::int64_t>(std::floor(p.x() / res_)),
                     cj = static_cast<std::int64_t>(std::floor(p.y() / res_)),
                     ck = static_cast<std::int64_t>(std::floor(p.z() / res_));
  for (std::int64_t k = ck - r; k <= ck + r; ++k)
    for (std::int64_t j = cj - r; j <= cj + r; ++j)
      for (std::int64_t i = ci - r; i <= ci + r; ++i) {
        if (!voxel(i, j, k)) continue;
        // Distance from p to the voxel box.
        const Eigen::Vector3d bmin(i * res_, j * res_, k * res_);
        const Eigen::Vector3d d = (bmin - p).cwiseMax(p - (bmin.array() + res_).matrix()).cwiseMax(0.0);
        if (d.norm() <= margin) return true;
      }
  return false;
}

double FingertipWorkspace::volume() const { return static_cast<double>(occupied_) * res_ * res_ * res_; }

std::vector<Eigen::Vector3d> FingertipWorkspace::occupiedCentres() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(occupied_);
  for (std::int64_t k = 0; k < dims_[2]; ++k)
    for (std::int64_t j = 0; j < dims_[1]; ++j)
      for (std::int64_t i = 0; i < dims_[0]; ++i)
        if (grid_[static_cast<std::size_t>((k * dims_[1] + j) * dims_[0] + i)]) {
          out.emplace_back((lo_[0] + i + 0.5) * res_, (lo_[1] + j + 0.5) * res_, (lo_[2] + k + 0.5) * res_);
        }
  return out;
}

Eigen::Vector3d FingertipWorkspace::boundsMin() const { return lo_.cast<double>() * res_; }
Eigen::Vector3d FingertipWorkspace::boundsMax() const { return (lo_ + dims_).cast<double>() * res_; }

std::string FingertipWorkspace::octreeBinary() const {
  octomap::OcTree tree(res_);
  for (const auto& c : occupiedCentres()) {
    tree.updateNode(octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z())), true,
                    true);
  }
  tree.updateInnerOccupancy();
  tree.prune();
  std::ostringstream out;
  {
    // liboctomap prints progress (" done.") on stderr while writing; a library must not
    // (batch logs), so stderr is pointed at /dev/null for the call. Not thread-safe with other
    // writers to fd 2; only the CLI's single-threaded writer calls this.
    std::fflush(stderr);
    const int saved = ::dup(2);
    const int devnull = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved >= 0 && devnull >= 0) ::dup2(devnull, 2);
    tree.writeBinary(out);
    std::fflush(stderr);
    if (saved >= 0) {
      ::dup2(saved, 2);
      ::close(saved);
    }
    if (devnull >= 0) ::close(devnull);
  }
  return out.str();
}

FingertipWorkspace computeWorkspace(const Finger& finger, const WorkspaceOptions& opt) {
  opt.validate();
  const int n = finger.dofs();
  if (n == 0) throw InputError("finger '" + finger.name + "' has no actuated joint");
  const Eigen::VectorXd lo = finger.lowerLimits(), hi = finger.upperLimits();
  // Lever arm of each actuated joint: a bound on the distance from its axis to the fingertip.
  std::vector<int> counts(n);
  const double max_step = opt.step_fraction * opt.resolution;
  double total_d = 1.0;  // in double: a fine resolution on a long finger overflows 64 bits
  for (int a = 0; a < n; ++a) {
    double lever = finger.tip.norm();
    for (std::size_t j = finger.actuated[a] + 1; j < finger.joints.size(); ++j) lever += finger.joints[j].origin.translation().norm();
    // Coupled joints further down move with this one: their rotation adds at most ratio * lever.
    double gain = 1.0;
    for (std::size_t j = finger.actuated[a] + 1; j < finger.joints.size(); ++j)
      if (finger.joints[j].coupled_to == finger.actuated[a]) gain += std::abs(finger.joints[j].ratio);
    const double range = hi[a] - lo[a];
    const double steps = std::ceil(range * lever * gain / max_step);
    counts[a] = range == 0.0 ? 1 : static_cast<int>(std::min(std::max(1.0, steps), 1e9)) + 1;
    total_d *= counts[a];
  }
  if (!(total_d <= 50e6)) {
    throw InputError("workspace of finger '" + finger.name + "': a joint grid of about " + numberText(total_d) +
                     " samples (limit 50000000) at resolution " + numberText(opt.resolution) +
                     " m is too fine: raise the workspace resolution (--resolution, or generate.workspace_resolution "
                     "in a configuration)");
  }
  const auto total = static_cast<std::size_t>(total_d);

  std::vector<Eigen::Vector3d> tips;
  tips.reserve(total);
  std::vector<int> idx(n, 0);
  Eigen::VectorXd q(n);
  Eigen::Vector3d bmin = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), bmax = -bmin;
  for (std::size_t s = 0; s < total; ++s) {
    for (int a = 0; a < n; ++a) q[a] = counts[a] == 1 ? lo[a] : lo[a] + (hi[a] - lo[a]) * idx[a] / (counts[a] - 1);
    const Eigen::Vector3d t = fingertipPosition(finger, q);
    tips.push_back(t);
    bmin = bmin.cwiseMin(t);
    bmax = bmax.cwiseMax(t);
    for (int a = 0; a < n; ++a) {
      if (++idx[a] < counts[a]) break;
      idx[a] = 0;
    }
  }
  FingertipWorkspace ws;
  ws.res_ = opt.resolution;
  ws.samples_ = total;
  for (int k = 0; k < 3; ++k) {
    ws.lo_[k] = static_cast<std::int64_t>(std::floor(bmin[k] / ws.res_));
    ws.dims_[k] = static_cast<std::int64_t>(std::floor(bmax[k] / ws.res_)) - ws.lo_[k] + 1;
  }
  ws.grid_.assign(static_cast<std::size_t>(ws.dims_.prod()), 0);
  ws.dofs_ = n;
  constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> seed_of(ws.grid_.size(), kNone);  // per cell: its seed, in sample order
  std::vector<std::size_t> seed_sample;  // per occupied cell: the joint sample nearest its centre
  std::vector<double> seed_dist;
  for (std::size_t s = 0; s < tips.size(); ++s) {
    const Eigen::Vector3d& t = tips[s];
    const std::int64_t i = static_cast<std::int64_t>(std::floor(t.x() / ws.res_)) - ws.lo_[0];
    const std::int64_t j = static_cast<std::int64_t>(std::floor(t.y() / ws.res_)) - ws.lo_[1];
    const std::int64_t k = static_cast<std::int64_t>(std::floor(t.z() / ws.res_)) - ws.lo_[2];
    const auto c = static_cast<std::size_t>((k * ws.dims_[1] + j) * ws.dims_[0] + i);
    const Eigen::Vector3d centre((ws.lo_[0] + i + 0.5) * ws.res_, (ws.lo_[1] + j + 0.5) * ws.res_, (ws.lo_[2] + k + 0.5) * ws.res_);
    const double d = (t - centre).squaredNorm();
    if (!ws.grid_[c]) {
      ws.grid_[c] = 1;
      ++ws.occupied_;
      seed_of[c] = static_cast<std::uint32_t>(seed_sample.size());
      seed_sample.push_back(s);
      seed_dist.push_back(d);
    } else if (d < seed_dist[seed_of[c]]) {
      seed_sample[seed_of[c]] = s;
      seed_dist[seed_of[c]] = d;
    }
  }
  // The occupancy bits with their ranks, and the seeds' joint values (recovered from the sample
  // index: the joint grid order of the loop above), stored in the cells' grid order.
  ws.bits_.assign((ws.grid_.size() + 63) / 64, 0);
  ws.rank_.assign(ws.bits_.size(), 0);
  ws.seeds_.resize(seed_sample.size() * static_cast<std::size_t>(n));
  std::size_t rank = 0;
  for (std::size_t c = 0; c < ws.grid_.size(); ++c) {
    if (c % 64 == 0) ws.rank_[c / 64] = static_cast<std::uint32_t>(rank);
    if (!ws.grid_[c]) continue;
    ws.bits_[c / 64] |= std::uint64_t{1} << (c % 64);
    std::size_t rest = seed_sample[seed_of[c]];
    for (int a = 0; a < n; ++a) {
      const auto ia = static_cast<int>(rest % static_cast<std::size_t>(counts[a]));
      rest /= static_cast<std::size_t>(counts[a]);
      ws.seeds_[rank * static_cast<std::size_t>(n) + static_cast<std::size_t>(a)] =
          counts[a] == 1 ? lo[a] : lo[a] + (hi[a] - lo[a]) * ia / (counts[a] - 1);
    }
    ++rank;
  }
  return ws;
}

namespace {
std::unique_ptr<octomap::OcTree> readTree(const std::string& bytes) {
  std::istringstream in(bytes);
  auto tree = std::make_unique<octomap::OcTree>(0.1);
  if (!tree->readBinary(in)) throw InputError("not a readable OctoMap binary (.bt) stream");
  return tree;
}
}  // namespace

std::size_t countOctreeLeaves(const std::string& bt_bytes) {
  auto tree = readTree(bt_bytes);
  tree->expand();
  std::size_t n = 0;
  for (auto it = tree->begin_leafs(); it != tree->end_leafs(); ++it)
    if (tree->isNodeOccupied(*it)) ++n;
  return n;
}

bool octreeOccupied(const std::string& bt_bytes, const Eigen::Vector3d& p) {
  auto tree = readTree(bt_bytes);
  const octomap::OcTreeNode* node =
      tree->search(octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  return node != nullptr && tree->isNodeOccupied(node);
}

}  // namespace graspmap::hand
