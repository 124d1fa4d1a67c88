#include "graspmap/arm/reach.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <thread>

#include "graspmap/core/bytes.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/core/random.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/map/orientations.hpp"

namespace graspmap::arm {

namespace {

constexpr char kMagic[8] = {'G', 'M', 'R', 'E', 'A', 'C', 'H', '\0'};
constexpr std::size_t kHeader = 32;  // magic, version, reserved, payload size, payload xxh3
constexpr std::uint64_t kNoSample = std::numeric_limits<std::uint64_t>::max();

/// Joint values of FK sample `index`: a pure function of (seed, index), so that any thread count
/// samples the same configurations and a cell's first sample can be regenerated.
Eigen::VectorXd sampleConfiguration(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, std::uint64_t seed,
                                    std::uint64_t index) {
  SplitMix64 rng(seed * 0x9E3779B97F4A7C15ull + index);
  Eigen::VectorXd q(lo.size());
  for (Eigen::Index k = 0; k < lo.size(); ++k) q[k] = lo[k] + (hi[k] - lo[k]) * rng.uniform();
  return q;
}

/// Runs body(i) for i in [0, n) on `threads` threads (contiguous blocks), reporting `done` counts
/// to progress from the calling thread.
template <class Body>
void parallelFor(std::size_t n, int threads, std::atomic<std::size_t>& done, std::size_t done_before, std::size_t total,
                 const std::function<void(std::size_t, std::size_t)>& progress, Body body) {
  const std::size_t t = std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(threads), n));
  std::vector<std::thread> pool;
  for (std::size_t w = 0; w < t; ++w)
    pool.emplace_back([&, w] {
      const std::size_t a = n * w / t, b = n * (w + 1) / t;
      for (std::size_t i = a; i < b; ++i) {
        body(i);
        if ((i & 255) == 255) done.fetch_add(256, std::memory_order_relaxed);
      }
    });
  if (progress) {
    std::atomic<bool> finished{false};
    std::thread watcher([&] {
      while (!finished.load()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        if (!finished.load()) progress(done_before + std::min(done.load(), n), total);
      }
    });
    for (auto& p : pool) p.join();
    finished = true;
    watcher.join();
    progress(done_before + n, total);
  } else {
    for (auto& p : pool) p.join();
  }
}

/// A rigid transform as its translation and its unit quaternion (w first), f64.
void putIso(ByteWriter& w, const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.linear());
  for (int k = 0; k < 3; ++k) w.put<double>(t.translation()[k]);
  for (double c : {q.w(), q.x(), q.y(), q.z()}) w.put<double>(c);
}

Eigen::Isometry3d getIso(ByteReader& r) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  Eigen::Vector3d p;
  for (int k = 0; k < 3; ++k) p[k] = r.get<double>();
  const double w = r.get<double>(), x = r.get<double>(), y = r.get<double>(), z = r.get<double>();
  const Eigen::Quaterniond q(w, x, y, z);
  if (!p.allFinite() || !std::isfinite(q.norm()) || std::abs(q.norm() - 1.0) > 1e-9)
    throw InputError(r.where() + ": corrupt transform (not finite or not a unit quaternion)");
  t.linear() = q.normalized().toRotationMatrix();
  t.translation() = p;
  return t;
}

/// Bound of a name or provenance text in the file.
constexpr std::size_t kMaxText = std::size_t{1} << 20;

}  // namespace

void ReachOptions::validate() const {
  if (!(resolution >= 0.005 && resolution <= 1.0))
    throw InputError("reach.resolution = " + numberText(resolution) + ": must be in [0.005, 1] m");
  if (orientations < 1 || orientations > 10000)
    throw InputError("reach.orientations = " + std::to_string(orientations) + ": must be in [1, 10000]");
  if (samples < 1 || samples > 1'000'000'000ull)
    throw InputError("reach.samples = " + std::to_string(samples) + ": must be in [1, 1e9]");
  if (checks < 1 || checks > 9) throw InputError("reach.checks = " + std::to_string(checks) + ": must be in [1, 9]");
  if (threads < 0 || threads > 1024)
    throw InputError("reach.threads = " + std::to_string(threads) + ": must be in [0, 1024]");
}

std::size_t ReachMap::binOf(const Eigen::Quaterniond& q) const {
  std::size_t best = 0;
  double d = -1.0;
  for (std::size_t b = 0; b < bins.size(); ++b) {
    const double c = std::abs(bins[b].dot(q));
    if (c > d) {
      d = c;
      best = b;
    }
  }
  return best;
}

namespace {

/// The first moving joint, with its frame (before its motion) in the base frame; nullptr when none.
const ArmJoint* firstMovingJoint(const Arm& arm, Eigen::Isometry3d& frame) {
  frame = Eigen::Isometry3d::Identity();
  for (const ArmJoint& j : arm.joints) {
    frame = frame * j.origin;
    if (j.moves()) return &j;
  }
  return nullptr;
}

}  // namespace

bool isAxial(const Arm& arm) {
  Eigen::Isometry3d t;
  const ArmJoint* j = firstMovingJoint(arm, t);
  if (j == nullptr) return false;
  const Eigen::Vector3d axis = t.linear() * j->axis;
  const bool unlimited = j->type == JointType::Continuous ||
                         (j->type == JointType::Revolute && j->upper - j->lower >= 2.0 * std::numbers::pi);
  return unlimited && std::abs(std::abs(axis.z()) - 1.0) < 1e-12 && t.translation().head<2>().norm() < 1e-12;
}

Eigen::Isometry3d ReachMap::cellFrame(const Eigen::Isometry3d& hand, double* angle) const {
  if (!axial) {
    if (angle) *angle = 0.0;
    return hand;
  }
  const double phi = std::atan2(hand.translation().y(), hand.translation().x());
  if (angle) *angle = phi;
  return Eigen::Isometry3d(Eigen::AngleAxisd(-phi, Eigen::Vector3d::UnitZ())) * hand;
}

double ReachMap::lookup(const Eigen::Isometry3d& hand_in_base) const {
  const Eigen::Isometry3d hand = cellFrame(hand_in_base);
  const Eigen::Vector3d g = (hand.translation() - origin) / resolution;
  if (!(g.x() >= 0 && g.y() >= 0 && g.z() >= 0 && g.x() < dims.nx && g.y() < dims.ny && g.z() < dims.nz)) return 0.0;
  const std::size_t v =
      dims.index(static_cast<std::int32_t>(g.x()), static_cast<std::int32_t>(g.y()), static_cast<std::int32_t>(g.z()));
  return value[v * bins.size() + binOf(Eigen::Quaterniond(hand.linear()))] / 255.0;
}

Eigen::Vector3d ReachMap::voxelCenter(std::size_t voxel) const {
  const auto ijk = dims.ijk(voxel);
  return origin + resolution * Eigen::Vector3d(ijk[0] + 0.5, ijk[1] + 0.5, ijk[2] + 0.5);
}

std::size_t ReachMap::reachedCells() const {
  return static_cast<std::size_t>(std::count_if(value.begin(), value.end(), [](std::uint8_t v) { return v > 0; }));
}

bool ReachMap::operator==(const ReachMap& o) const {
  return serializeReachMap(*this) == serializeReachMap(o);
}

ReachMap buildReachMap(const Arm& arm, const ReachOptions& options, ReachStats* stats,
                       const std::function<void(std::size_t, std::size_t)>& progress) {
  options.validate();
  arm.validate(arm.name);
  ReachMap m;
  m.arm = arm;
  m.resolution = options.resolution;
  // The grid: a cube around the base holding every point the hand frame can reach (the sum of the
  // chain's link offsets and the mount's).
  double reach = arm.mount.translation().norm();
  for (const ArmJoint& j : arm.joints) reach += j.origin.translation().norm();
  const int n = std::max(1, static_cast<int>(std::ceil(2.0 * reach / m.resolution)));
  m.axial = isAxial(arm);
  if (m.axial) {  // (r, z): r in [0, reach], one voxel across, z as the cube
    m.dims = {std::max(1, static_cast<int>(std::ceil(reach / m.resolution))), 1, n};
    m.origin = Eigen::Vector3d(0.0, -0.5 * m.resolution, -0.5 * n * m.resolution);
  } else {
    m.dims = {n, n, n};
    m.origin = Eigen::Vector3d::Constant(-0.5 * n * m.resolution);
  }
  // The first moving joint turns the arm about +z or -z: its sign, to turn a sample's configuration
  // onto the radial half-plane.
  double first_sign = 1.0;
  {
    Eigen::Isometry3d t;
    if (const ArmJoint* j = firstMovingJoint(arm, t)) first_sign = (t.linear() * j->axis).z() < 0 ? -1.0 : 1.0;
  }
  for (const auto& q : map::superFibonacci(options.orientations))
    m.bins.push_back(q.w() < 0 ? Eigen::Quaterniond(-q.coeffs()) : q);
  const std::size_t B = m.bins.size(), cells = m.dims.size() * B;
  const int threads =
      options.threads > 0 ? options.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const Eigen::VectorXd lo = arm.lowerLimits(), hi = arm.upperLimits();

  // 1. Forward-kinematics sampling: per cell, the first sample (by index) that lands in it.
  std::vector<std::atomic<std::uint64_t>> first(cells);
  for (auto& f : first) f.store(kNoSample, std::memory_order_relaxed);
  std::atomic<std::size_t> done{0};
  const std::size_t total_guess = options.samples * 2;
  parallelFor(options.samples, threads, done, 0, total_guess, progress, [&](std::size_t s) {
    const Eigen::Isometry3d t = m.cellFrame(forwardKinematics(arm, sampleConfiguration(lo, hi, options.seed, s)));
    const Eigen::Vector3d g = (t.translation() - m.origin) / m.resolution;
    if (!(g.x() >= 0 && g.y() >= 0 && g.z() >= 0 && g.x() < m.dims.nx && g.y() < m.dims.ny && g.z() < m.dims.nz))
      return;
    const std::size_t v = m.dims.index(static_cast<std::int32_t>(g.x()), static_cast<std::int32_t>(g.y()),
                                       static_cast<std::int32_t>(g.z()));
    std::atomic<std::uint64_t>& f = first[v * B + m.binOf(Eigen::Quaterniond(t.linear()))];
    std::uint64_t cur = f.load(std::memory_order_relaxed);
    while (s < cur && !f.compare_exchange_weak(cur, s, std::memory_order_relaxed)) {
    }
  });

  // 2. IK verification of each sampled cell's test poses, from its first sample's configuration.
  std::vector<std::size_t> sampled;
  for (std::size_t c = 0; c < cells; ++c)
    if (first[c].load(std::memory_order_relaxed) != kNoSample) sampled.push_back(c);
  m.value.assign(cells, 0);
  std::vector<std::uint8_t> solved_count(sampled.size(), 0);
  IkOptions ik;
  ik.restarts = 0;
  ik.max_iterations = 100;
  done = 0;
  const std::size_t total = options.samples + sampled.size();
  parallelFor(sampled.size(), threads, done, options.samples, total, progress, [&](std::size_t i) {
    const std::size_t c = sampled[i], v = c / B, b = c % B;
    Eigen::VectorXd seed = sampleConfiguration(lo, hi, options.seed, first[c].load(std::memory_order_relaxed));
    if (m.axial) {  // the sample turned onto the radial half-plane, as its cell stores it
      double phi = 0.0;
      (void)m.cellFrame(forwardKinematics(arm, seed), &phi);
      seed[0] = std::remainder(seed[0] - first_sign * phi, 2.0 * std::numbers::pi);
    }
    const Eigen::Vector3d centre = m.voxelCenter(v);
    int ok = 0;
    for (int k = 0; k < options.checks; ++k) {
      // Check 0 is the cell's centre; the others the centres of its octants, in a fixed order.
      Eigen::Vector3d p = centre;
      if (k > 0) {  // in the axial form the cell is a ring: its test poses lie on the radial half-plane
        const int o = (k - 1) % 8;
        p += 0.25 * m.resolution *
             Eigen::Vector3d((o & 1) ? 1 : -1, m.axial ? 0.0 : ((o & 2) ? 1 : -1), (o & 4) ? 1 : -1);
      }
      Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
      target.linear() = m.bins[b].toRotationMatrix();
      target.translation() = p;
      if (solveIk(arm, target, seed, ik).status == IkStatus::Converged) ++ok;
    }
    solved_count[i] = static_cast<std::uint8_t>(ok);
    m.value[c] = static_cast<std::uint8_t>(std::lround(255.0 * ok / options.checks));
  });

  m.provenance = {
      {"reach.resolution", numberText(options.resolution)},
      {"reach.orientations", std::to_string(options.orientations)},
      {"reach.samples", std::to_string(options.samples)},
      {"reach.checks", std::to_string(options.checks)},
      {"reach.seed", std::to_string(options.seed)},
      {"reach.method", m.axial ? "fk-sampling+ik-verification, axial (r, z)" : "fk-sampling+ik-verification"}};
  if (stats) {
    stats->samples = options.samples;
    stats->cells = cells;
    stats->sampled_cells = sampled.size();
    stats->reached_cells = m.reachedCells();
    stats->checks = sampled.size() * static_cast<std::size_t>(options.checks);
    stats->solved = 0;
    for (auto s : solved_count) stats->solved += s;
  }
  return m;
}

std::string serializeReachMap(const ReachMap& m) {
  ByteWriter w;
  w.putText(m.arm.name);
  w.putText(m.arm.base_link);
  w.putText(m.arm.flange_link);
  w.putText(m.arm.source);
  w.put<std::uint32_t>(static_cast<std::uint32_t>(m.arm.joints.size()));
  for (const ArmJoint& j : m.arm.joints) {
    w.putText(j.name);
    w.put<std::uint8_t>(static_cast<std::uint8_t>(j.type));
    putIso(w, j.origin);
    for (int k = 0; k < 3; ++k) w.put<double>(j.axis[k]);
    w.put<double>(j.lower);
    w.put<double>(j.upper);
  }
  putIso(w, m.arm.mount);
  w.put<std::uint8_t>(m.axial ? 1 : 0);
  for (int k = 0; k < 3; ++k) w.put<double>(m.origin[k]);
  w.put<double>(m.resolution);
  w.put<std::int32_t>(m.dims.nx);
  w.put<std::int32_t>(m.dims.ny);
  w.put<std::int32_t>(m.dims.nz);
  w.put<std::uint32_t>(static_cast<std::uint32_t>(m.bins.size()));
  for (const auto& q : m.bins)
    for (double c : {q.w(), q.x(), q.y(), q.z()}) w.put<double>(c);
  w.put<std::uint64_t>(m.value.size());
  w.buf.append(reinterpret_cast<const char*>(m.value.data()), m.value.size());
  w.put<std::uint32_t>(static_cast<std::uint32_t>(m.provenance.size()));
  for (const auto& [k, v] : m.provenance) {
    w.putText(k);
    w.putText(v);
  }
  ByteWriter h;
  h.buf.append(kMagic, 8);
  h.put<std::uint32_t>(kReachFormatVersion);
  h.put<std::uint32_t>(0);
  h.put<std::uint64_t>(w.buf.size());
  h.put<std::uint64_t>(std::strtoull(map::xxh3Hex(w.buf).c_str(), nullptr, 16));
  return h.buf + w.buf;
}

ReachMap parseReachMap(const std::string& bytes, const std::string& src) {
  if (bytes.size() < kHeader)
    throw InputError(src + ": truncated (" + std::to_string(bytes.size()) + " bytes, no header)");
  if (std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw InputError(src + ": not a graspmap reachability file (bad magic)");
  ByteReader h(bytes, src);
  h.skip(8);
  const auto version = h.get<std::uint32_t>();
  if (version > kReachFormatVersion)
    throw InputError(src + ": format version " + std::to_string(version) + " is newer than this tool's " +
                     std::to_string(kReachFormatVersion));
  if (version < 1) throw InputError(src + ": format version 0 is not a reachability file version");
  (void)h.get<std::uint32_t>();
  const auto size = h.get<std::uint64_t>();
  const auto hash = h.get<std::uint64_t>();
  if (bytes.size() - kHeader != size)
    throw InputError(src + (bytes.size() - kHeader < size ? ": truncated (" : ": trailing bytes (") +
                     std::to_string(bytes.size() - kHeader) + " payload bytes, the header says " +
                     std::to_string(size) + ")");
  const std::string payload = bytes.substr(kHeader);
  if (std::strtoull(map::xxh3Hex(payload).c_str(), nullptr, 16) != hash)
    throw InputError(src + ": corrupted: payload checksum mismatch");
  ByteReader r(payload, src);
  ReachMap m;
  m.arm.name = r.text(kMaxText);
  m.arm.base_link = r.text(kMaxText);
  m.arm.flange_link = r.text(kMaxText);
  m.arm.source = r.text(kMaxText);
  const auto joints = r.get<std::uint32_t>();
  if (joints > 1000) throw InputError(src + ": corrupt: " + std::to_string(joints) + " joints");
  for (std::uint32_t i = 0; i < joints; ++i) {
    ArmJoint j;
    j.name = r.text(kMaxText);
    const auto type = r.get<std::uint8_t>();
    if (type > static_cast<std::uint8_t>(JointType::Fixed)) throw InputError(src + ": corrupt joint type");
    j.type = static_cast<JointType>(type);
    j.origin = getIso(r);
    for (int k = 0; k < 3; ++k) j.axis[k] = r.get<double>();
    j.lower = r.get<double>();
    j.upper = r.get<double>();
    m.arm.joints.push_back(j);
  }
  m.arm.mount = getIso(r);
  m.arm.validate(src);
  const auto axial = r.get<std::uint8_t>();
  if (axial > 1) throw InputError(src + ": corrupt axial flag");
  m.axial = axial == 1;
  if (m.axial && !isAxial(m.arm))
    throw InputError(src + ": corrupt: an axial map of an arm whose first joint does not turn it about z");
  for (int k = 0; k < 3; ++k) m.origin[k] = r.get<double>();
  m.resolution = r.get<double>();
  m.dims.nx = r.get<std::int32_t>();
  m.dims.ny = r.get<std::int32_t>();
  m.dims.nz = r.get<std::int32_t>();
  // The voxel count is checked in floating point: the sizes' product in 64 bits can wrap (2^21 x
  // 2^21 x 2^22 is 0), and an empty array would then pass for a huge grid.
  constexpr double kMaxVoxels = 4294967296.0;  // 2^32
  if (!m.origin.allFinite() || !(m.resolution > 0) || !std::isfinite(m.resolution) || m.dims.nx <= 0 ||
      m.dims.ny <= 0 || m.dims.nz <= 0 ||
      static_cast<double>(m.dims.nx) * static_cast<double>(m.dims.ny) * static_cast<double>(m.dims.nz) > kMaxVoxels)
    throw InputError(src + ": corrupt grid (" + std::to_string(m.dims.nx) + " x " + std::to_string(m.dims.ny) + " x " +
                     std::to_string(m.dims.nz) + " voxels; at most 2^32)");
  const auto nb = r.get<std::uint32_t>();
  if (nb < 1 || nb > 10000) throw InputError(src + ": corrupt: " + std::to_string(nb) + " orientation bins");
  for (std::uint32_t b = 0; b < nb; ++b) {
    const double w = r.get<double>(), x = r.get<double>(), y = r.get<double>(), z = r.get<double>();
    const Eigen::Quaterniond q(w, x, y, z);
    if (!std::isfinite(q.norm()) || std::abs(q.norm() - 1.0) > 1e-9)
      throw InputError(src + ": corrupt orientation bin");
    m.bins.push_back(q);
  }
  const auto nv = r.get<std::uint64_t>();
  if (nv != m.dims.size() * nb)
    throw InputError(src + ": corrupt: " + std::to_string(nv) + " cells for " + std::to_string(m.dims.size()) +
                     " voxels x " + std::to_string(nb) + " bins");
  r.need(nv);
  m.value.assign(r.current(), r.current() + nv);
  r.skip(nv);
  const auto np = r.get<std::uint32_t>();
  if (np > 1000) throw InputError(src + ": corrupt provenance");
  for (std::uint32_t i = 0; i < np; ++i) {
    std::string k = r.text(kMaxText);
    m.provenance.emplace_back(std::move(k), r.text(kMaxText));
  }
  r.expectEnd();
  return m;
}

ReachMap loadReachMap(const std::string& path) {
  return parseReachMap(readFile(path, std::size_t{4} << 30), path);
}

}  // namespace graspmap::arm
