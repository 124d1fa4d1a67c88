#include "graspmap/hand/reach_bound.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "graspmap/core/distance_transform.hpp"

namespace graspmap::hand {

namespace {

bool isZ(const Eigen::Vector3d& a) {
  return a.x() == 0.0 && a.y() == 0.0 && a.z() == 1.0;
}

/// Off-plane parts smaller than this (m, or the sine of an angle; a YAML pi/2 of 10 digits leaves
/// 5e-12) are treated as zero: over a finger of 0.2 m their effect on the bound is below the 1e-8 m
/// added to its slack.
constexpr double kFlat = 1e-9;

}  // namespace

ReachBound::ReachBound(const Finger& finger, double cell) {
  const auto& J = finger.joints;
  const std::size_t nj = J.size();
  if (nj < 3 || !(cell > 0.0) || !std::isfinite(cell)) return;
  // The abduction joint: about the base z axis, at the base origin.
  if (!J[0].actuated() || !isZ(J[0].axis) || !J[0].origin.matrix().isIdentity(0.0)) return;
  // The flexion joint: at the same point, its axis (R1 e_z in the base frame) horizontal.
  if (!J[1].actuated() || !isZ(J[1].axis) || !J[1].origin.translation().isZero(0.0)) return;
  const Eigen::Matrix3d R1 = J[1].origin.linear();
  if (std::abs(R1(2, 2)) > kFlat) return;
  // The planar rest: rotations about z only, offsets and the tip in the plane, one actuated joint.
  int act = -1;
  for (std::size_t k = 2; k < nj; ++k) {
    const Joint& jt = J[k];
    const Eigen::Matrix3d& O = jt.origin.linear();
    if (!isZ(jt.axis) || std::abs(O(0, 2)) > kFlat || std::abs(O(1, 2)) > kFlat || std::abs(O(2, 0)) > kFlat ||
        std::abs(O(2, 1)) > kFlat || std::abs(jt.origin.translation().z()) > kFlat) {
      return;
    }
    if (jt.actuated()) {
      if (act >= 0) return;
      act = static_cast<int>(k);
    } else if (act < 0 || jt.coupled_to != act) {
      return;
    }
  }
  if (act < 0 || std::abs(finger.tip.z()) > kFlat) return;
  const double lo1 = J[1].lower, hi1 = J[1].upper;
  const double lo2 = J[static_cast<std::size_t>(act)].lower, hi2 = J[static_cast<std::size_t>(act)].upper;
  if (!(hi1 >= lo1) || !(hi2 >= lo2)) return;

  // Q(t2): the tip in the flexion frame (after joint 1's rotation), a planar chain.
  auto Q = [&](double t2) {
    Eigen::Vector2d pos = Eigen::Vector2d::Zero();
    double ang = 0.0;
    for (std::size_t k = 2; k < nj; ++k) {
      const Joint& jt = J[k];
      const Eigen::Vector3d& o = jt.origin.translation();
      pos += Eigen::Rotation2Dd(ang) * Eigen::Vector2d(o.x(), o.y());
      const double qk = jt.actuated() ? t2 : jt.ratio * t2 + jt.offset;
      ang += std::atan2(jt.origin.linear()(1, 0), jt.origin.linear()(0, 0)) + qk;
    }
    return Eigen::Vector2d(pos + Eigen::Rotation2Dd(ang) * Eigen::Vector2d(finger.tip.x(), finger.tip.y()));
  };
  // |dQ/dt2| <= sum over the joints that move with t2 of |coupling| x their lever to the tip.
  double Lq = 0.0;
  for (std::size_t k = 2; k < nj; ++k) {
    double lever = std::hypot(finger.tip.x(), finger.tip.y());
    for (std::size_t l = k + 1; l < nj; ++l)
      lever += std::hypot(J[l].origin.translation().x(), J[l].origin.translation().y());
    Lq += (J[k].actuated() ? 1.0 : std::abs(J[k].ratio)) * lever;
  }
  // The in-plane coordinates: alpha along the horizontal direction m of the flexion plane, beta
  // along the base z axis, of R1 (x, y, 0).
  const Eigen::Vector3d axis1 = R1.col(2);
  const Eigen::Vector3d m = Eigen::Vector3d(-axis1.y(), axis1.x(), 0.0).normalized();
  Eigen::Matrix2d M;
  M << m.dot(R1.col(0)), m.dot(R1.col(1)), R1(2, 0), R1(2, 1);

  // Samples: t2 first (its Q), then t1; spacings so that every reachable planar point lies within
  // eps of a sample (Rmax d1 / 2 + Lq d2 / 2 = eps).
  const double eps = 0.5 * cell;
  double rmax = 0.0;
  const int probe = 256;
  for (int i = 0; i <= probe; ++i) rmax = std::max(rmax, Q(lo2 + (hi2 - lo2) * i / probe).norm());
  rmax += Lq * 0.5 * (hi2 - lo2) / probe;  // |Q| between the probes
  if (!(rmax > 0.0)) return;
  const int n2 = std::max(2, static_cast<int>(std::ceil((hi2 - lo2) * Lq / eps)) + 1);
  const int n1 = std::max(2, static_cast<int>(std::ceil((hi1 - lo1) * rmax / eps)) + 1);
  if (static_cast<double>(n1) * n2 > 4e8) return;  // absurd geometry: no bound rather than hours

  cell_ = cell;
  radius_ = rmax;
  const int margin = 4;
  ns_ = static_cast<int>(std::ceil(rmax / cell)) + margin;
  nz_ = 2 * ns_;
  z0_ = -cell * ns_;
  std::vector<char> marked(static_cast<std::size_t>(ns_) * static_cast<std::size_t>(nz_), 0);
  double alpha_min = std::numeric_limits<double>::infinity();
  std::vector<double> c1(static_cast<std::size_t>(n1)), s1(static_cast<std::size_t>(n1));
  for (int i = 0; i < n1; ++i) {
    const double t1 = lo1 + (hi1 - lo1) * i / (n1 - 1);
    c1[static_cast<std::size_t>(i)] = std::cos(t1);
    s1[static_cast<std::size_t>(i)] = std::sin(t1);
  }
  for (int j = 0; j < n2; ++j) {
    const Eigen::Vector2d q = Q(lo2 + (hi2 - lo2) * j / (n2 - 1));
    for (int i = 0; i < n1; ++i) {
      const double c = c1[static_cast<std::size_t>(i)], s = s1[static_cast<std::size_t>(i)];
      const Eigen::Vector2d ab = M * Eigen::Vector2d(c * q.x() - s * q.y(), s * q.x() + c * q.y());
      alpha_min = std::min(alpha_min, ab.x());
      const int is = static_cast<int>(std::floor(std::abs(ab.x()) / cell));
      const int iz = static_cast<int>(std::floor((ab.y() - z0_) / cell));
      if (is < 0 || is >= ns_ || iz < 0 || iz >= nz_) continue;  // cannot happen: the raster holds the disk
      marked[static_cast<std::size_t>(iz) * static_cast<std::size_t>(ns_) + static_cast<std::size_t>(is)] = 1;
    }
  }
  // The exact distance transform of the marked cells' centres (in cells).
  const DistanceTransform edt = exactDistanceTransform(ns_, nz_, 1, marked);
  // Per cell: its centre's distance to the nearest marked centre, less the distance from a sample
  // to its cell's centre, from a reachable point to its nearest sample, and from a point of the
  // cell to the centre.
  const double h = 0.5 * std::sqrt(2.0) * cell;
  slack_ = 3.0 * h + eps + 1e-8;
  const double less = 2.0 * h + eps + 1e-8;
  // Stored in steps of a fifth of a cell, rounded down and saturated at 255 steps (a smaller
  // bound is still a bound): one byte a cell keeps the table in the caches.
  step_ = 0.2 * cell;
  lb_.resize(edt.distance2.size());
  for (std::size_t k = 0; k < lb_.size(); ++k) {
    const double b = std::sqrt(static_cast<double>(edt.distance2[k])) * cell - less;  // >= 0: samples exist
    lb_[k] = b > 0.0 ? static_cast<std::uint8_t>(std::min(255.0, std::floor(b / step_))) : std::uint8_t{0};
  }
  tiles_s_ = (ns_ + kTile - 1) / kTile;
  const int tiles_z = (nz_ + kTile - 1) / kTile;
  tiles_.resize(2 * static_cast<std::size_t>(tiles_s_) * static_cast<std::size_t>(tiles_z));
  for (std::size_t t = 0; t < tiles_.size(); t += 2) {
    tiles_[t] = 255;
    tiles_[t + 1] = 0;
  }
  for (int iz = 0; iz < nz_; ++iz)
    for (int is = 0; is < ns_; ++is) {
      const std::uint8_t v =
          lb_[static_cast<std::size_t>(iz) * static_cast<std::size_t>(ns_) + static_cast<std::size_t>(is)];
      std::uint8_t* mm =
          tiles_.data() + 2 * (static_cast<std::size_t>(iz / kTile) * static_cast<std::size_t>(tiles_s_) +
                               static_cast<std::size_t>(is / kTile));
      mm[0] = std::min(mm[0], v);
      mm[1] = std::max(mm[1], v);
    }
  to_base_ = finger.base.inverse();
  // The azimuths: a point alpha m + beta z turned by the abduction a lies at azimuth psi_m + a
  // (alpha > 0), or psi_m + a + pi (alpha < 0, when a sample comes within eps of that side).
  const double lo0 = J[0].lower, hi0 = J[0].upper;
  if (hi0 - lo0 < 2.0 * 3.141592653589793 - 1e-9) {
    azimuth_centre_ = std::atan2(m.y(), m.x()) + 0.5 * (lo0 + hi0);
    azimuth_half_ = 0.5 * (hi0 - lo0);
    both_sides_ = alpha_min < eps;
    wedge_ = true;
    centre_x_ = std::cos(azimuth_centre_);
    centre_y_ = std::sin(azimuth_centre_);
    // 1e-9 rad below the half width covers the rounding of both tests; a width too small for that
    // margin gets no shortcut (cos_inside_ > 1).
    if (azimuth_half_ > 1e-6) cos_inside_ = std::cos(std::min(azimuth_half_ - 1e-9, 3.141592653589793));
  }
}

bool ReachBound::locate(const Eigen::Vector3d& target, Eigen::Vector3d& t, double& rho, std::size_t& is,
                        std::size_t& iz) const {
  t = to_base_ * target;
  rho = std::hypot(t.x(), t.y());
  const double fs = std::floor(rho / cell_), fz = std::floor((t.z() - z0_) / cell_);
  if (!(fs < ns_ && fz >= 0.0 && fz < nz_)) return false;
  is = static_cast<std::size_t>(fs);
  iz = static_cast<std::size_t>(fz);
  return true;
}

double ReachBound::lowerBound(const Eigen::Vector3d& target) const {
  if (lb_.empty()) return 0.0;
  Eigen::Vector3d t;
  double rho = 0.0;
  std::size_t is = 0, iz = 0;
  if (!locate(target, t, rho, is, iz)) return outsideBound(rho, t.z());
  return std::max(step_ * lb_[iz * static_cast<std::size_t>(ns_) + is], wedgeBound(t, rho));
}

double ReachBound::outsideBound(double rho, double z) const {
  // Outside the raster, which holds the disk of every planar point: the distance to that disk.
  if (!std::isfinite(rho) || !std::isfinite(z)) return 0.0;
  return std::max(0.0, std::hypot(rho, z) - radius_ - 1e-8);
}

double ReachBound::lowerBoundAbove(const Eigen::Vector3d& target, double tolerance) const {
  if (lb_.empty()) return 0.0;
  Eigen::Vector3d t;
  double rho = 0.0;
  std::size_t is = 0, iz = 0;
  if (!locate(target, t, rho, is, iz)) return outsideBound(rho, t.z());
  const std::uint8_t* mm =
      tiles_.data() + 2 * ((iz / kTile) * static_cast<std::size_t>(tiles_s_) + is / static_cast<std::size_t>(kTile));
  // The cell's value lies between its tile's least and largest (the step is positive): a tile
  // above the tolerance refuses, a tile within it leaves the azimuths to decide.
  if (step_ * mm[0] > tolerance) return step_ * mm[0];
  if (step_ * mm[1] <= tolerance) return wedgeBound(t, rho);
  return std::max(step_ * lb_[iz * static_cast<std::size_t>(ns_) + is], wedgeBound(t, rho));
}

double ReachBound::wedgeBound(const Eigen::Vector3d& t, double rho) const {
  // The distance to the half-planes through the base z axis at the reachable azimuths: rho sin of
  // the angle to the nearest (rho beyond a right angle).
  if (!wedge_) return 0.0;
  if (!(rho > 0.0)) return 0.0;
  // Most targets lie well inside the reachable azimuths, where the bound below is 0: a cosine
  // decides that without atan2, remainder and sin.
  const double c = centre_x_ * t.x() + centre_y_ * t.y();
  if (c >= rho * cos_inside_ || (both_sides_ && -c >= rho * cos_inside_)) return 0.0;
  constexpr double kPi = 3.141592653589793;
  auto gap = [&](double centre) {
    const double d = std::abs(std::remainder(std::atan2(t.y(), t.x()) - centre, 2.0 * kPi));
    return std::max(0.0, d - azimuth_half_);
  };
  double delta = gap(azimuth_centre_);
  if (both_sides_) delta = std::min(delta, gap(azimuth_centre_ + kPi));
  // Less the 1e-8 m of the near-flat parts (the azimuth of a flexion axis 5e-12 off horizontal).
  return std::max(0.0, (delta >= 0.5 * kPi ? rho : rho * std::sin(delta)) - 1e-8);
}

}  // namespace graspmap::hand
