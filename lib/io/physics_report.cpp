// Statistics of physics results (include/graspmap/io/physics_report.hpp).
#include "graspmap/io/physics_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "graspmap/core/format.hpp"
#include "graspmap/io/pose_selection.hpp"

namespace graspmap::io {

namespace {

/// Average ranks (1-based) of v; ties share the mean of their ranks.
std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double mean = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) r[order[k]] = mean;
    i = j + 1;
  }
  return r;
}

double setting(const map::PhysicsResults& r, const std::string& key, double fallback) {
  for (const auto& [k, v] : r.settings) {
    if (k == key) {
      try {
        return std::stod(v);
      } catch (const std::exception&) {
        return fallback;
      }
    }
  }
  return fallback;
}

std::string g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

}  // namespace

double spearman(const std::vector<double>& a, const std::vector<double>& b) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (a.size() != b.size() || a.size() < 2) return nan;
  const std::vector<double> ra = ranks(a), rb = ranks(b);
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(ra.begin(), ra.end(), 0.0) / n, mb = std::accumulate(rb.begin(), rb.end(), 0.0) / n;
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    sab += (ra[i] - ma) * (rb[i] - mb);
    saa += (ra[i] - ma) * (ra[i] - ma);
    sbb += (rb[i] - mb) * (rb[i] - mb);
  }
  if (saa <= 0.0 || sbb <= 0.0) return nan;
  return sab / std::sqrt(saa * sbb);
}

PhysicsSummary summarizePhysics(const map::GraspMap& map, const map::PhysicsResults& results, std::size_t m) {
  PhysicsSummary s;
  s.mu = results.mu.at(m);
  const auto& set = results.results.at(m);
  s.checked = set.size();
  const double max_d = setting(results, "physics.max_displacement", 0.05);
  const double max_r = setting(results, "physics.max_rotation", 15.0 * M_PI / 180.0);
  std::array<std::size_t, map::kPhysicsFailureCodes> by_code{};
  std::vector<double> eps, ricr, worst_d, worst_m;
  std::vector<double> robust_eps, robust_ricr, robust_fraction;
  auto ricrTotal = [&](std::uint32_t pose) {
    double total = 0.0;
    for (const auto c : map.poses.at(pose).ricr_samples) total += c;
    return total;
  };
  for (const map::PhysicsPoseResult& r : set) {
    if (r.robustness_trials > 0) {
      robust_eps.push_back(map.poses.at(r.pose).epsilon);
      robust_ricr.push_back(ricrTotal(r.pose));
      robust_fraction.push_back(r.robustness());
      if (s.robust_by_held.size() < r.robustness_trials + 1u) s.robust_by_held.resize(r.robustness_trials + 1u, 0);
      ++s.robust_by_held[r.robustness_held];
    }
    s.passed += r.pass ? 1 : 0;
    if (r.failure < by_code.size()) ++by_code[r.failure];
    if (!r.pass && r.failure_direction >= 0) ++s.failed_direction[static_cast<std::size_t>(r.failure_direction)];
    if (r.torque_tested) {
      ++s.torque_tested;
      s.torque_passed += r.torque_pass ? 1 : 0;
    }
    if (!r.simulated) continue;
    eps.push_back(map.poses.at(r.pose).epsilon);
    ricr.push_back(ricrTotal(r.pose));
    worst_d.push_back(r.worstDisplacement());
    worst_m.push_back(std::max(r.worstDisplacement() / max_d, r.worstRotation() / max_r));
  }
  for (std::uint8_t c = 1; c < by_code.size(); ++c) {
    if (by_code[c] > 0) s.failures.emplace_back(map::failureName(c), by_code[c]);
  }
  s.simulated = eps.size();
  s.spearman_epsilon_displacement = spearman(eps, worst_d);
  s.spearman_ricr_displacement = spearman(ricr, worst_d);
  s.spearman_epsilon_motion = spearman(eps, worst_m);
  s.spearman_ricr_motion = spearman(ricr, worst_m);
  s.robust_poses = robust_fraction.size();
  if (!robust_fraction.empty()) {
    s.robustness_mean = std::accumulate(robust_fraction.begin(), robust_fraction.end(), 0.0) /
                        static_cast<double>(robust_fraction.size());
  }
  s.spearman_epsilon_robustness = spearman(robust_eps, robust_fraction);
  s.spearman_ricr_robustness = spearman(robust_ricr, robust_fraction);
  // Voxels with a checked pose, and with one that holds.
  const std::vector<std::size_t> voxel_of = poseVoxels(map);
  std::vector<std::uint8_t> voxel_state(map.voxel_count.size(), 0);  // 1 checked, 2 holds
  for (const map::PhysicsPoseResult& r : set) {
    std::uint8_t& v = voxel_state[voxel_of[r.pose]];
    v = std::max<std::uint8_t>(v, r.pass ? 2 : 1);
  }
  s.voxels_valid = map.validVoxels();
  for (const std::uint8_t v : voxel_state) {
    s.voxels_checked += v > 0 ? 1 : 0;
    s.voxels_holding += v > 1 ? 1 : 0;
  }
  // Deciles over every checked pose by epsilon.
  std::vector<std::size_t> order(set.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return map.poses[set[a].pose].epsilon < map.poses[set[b].pose].epsilon;
  });
  const std::size_t groups = std::min<std::size_t>(10, set.size());
  std::size_t at = 0;
  for (std::size_t gi = 0; gi < groups; ++gi) {
    const std::size_t size = set.size() / groups + (gi < set.size() % groups ? 1 : 0);
    PhysicsDecile d;
    d.poses = size;
    d.epsilon_min = map.poses[set[order[at]].pose].epsilon;
    d.epsilon_max = map.poses[set[order[at + size - 1]].pose].epsilon;
    double robust_sum = 0.0;
    for (std::size_t k = at; k < at + size; ++k) {
      d.passed += set[order[k]].pass ? 1 : 0;
      if (set[order[k]].robustness_trials == 0) continue;
      ++d.robust_poses;
      robust_sum += set[order[k]].robustness();
    }
    if (d.robust_poses > 0) d.robustness_mean = robust_sum / static_cast<double>(d.robust_poses);
    s.deciles.push_back(d);
    at += size;
  }
  return s;
}

json::Value physicsSummaryJson(const PhysicsSummary& s) {
  json::Object failures;
  for (const auto& [k, v] : s.failures) failures.emplace_back(k, v);
  json::Object dirs;
  const char* names[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};
  for (std::size_t d = 0; d < 6; ++d) dirs.emplace_back(names[d], s.failed_direction[d]);
  json::Array deciles;
  for (const PhysicsDecile& d : s.deciles) {
    deciles.push_back(
        json::Object{{"epsilon_min", d.epsilon_min},
                     {"epsilon_max", d.epsilon_max},
                     {"poses", d.poses},
                     {"passed", d.passed},
                     {"pass_rate", d.poses ? static_cast<double>(d.passed) / static_cast<double>(d.poses) : 0.0},
                     {"robust_poses", d.robust_poses},
                     {"robustness_mean", d.robustness_mean}});
  }
  return json::Object{
      {"mu", s.mu},
      {"checked", s.checked},
      {"passed", s.passed},
      {"pass_rate", s.checked ? static_cast<double>(s.passed) / static_cast<double>(s.checked) : 0.0},
      {"failures", failures},
      {"first_failing_direction", dirs},
      {"epsilon_deciles", deciles},
      {"simulated", s.simulated},
      {"spearman", json::Object{{"epsilon_worst_displacement", s.spearman_epsilon_displacement},
                                {"ricr_worst_displacement", s.spearman_ricr_displacement},
                                {"epsilon_worst_motion", s.spearman_epsilon_motion},
                                {"ricr_worst_motion", s.spearman_ricr_motion}}},
      {"torque_tested", s.torque_tested},
      {"torque_passed", s.torque_passed},
      {"voxels", json::Object{{"valid", s.voxels_valid}, {"checked", s.voxels_checked}, {"holding", s.voxels_holding}}},
      {"robustness", json::Object{{"poses", s.robust_poses},
                                  {"mean", s.robustness_mean},
                                  {"poses_by_held", json::Array(s.robust_by_held.begin(), s.robust_by_held.end())},
                                  {"spearman_epsilon", s.spearman_epsilon_robustness},
                                  {"spearman_ricr", s.spearman_ricr_robustness}}}};
}

std::string physicsSummaryText(const PhysicsSummary& s) {
  std::string out;
  char b[256];
  std::snprintf(b, sizeof b, "physics mu %s  passed %zu of %zu (%.1f%%)\n", numberText(s.mu).c_str(), s.passed,
                s.checked, s.checked ? 100.0 * static_cast<double>(s.passed) / static_cast<double>(s.checked) : 0.0);
  out += b;
  if (!s.failures.empty()) {
    out += "  failures     ";
    for (std::size_t i = 0; i < s.failures.size(); ++i) {
      out += (i ? ", " : "") + s.failures[i].first + " " + std::to_string(s.failures[i].second);
    }
    out += "\n";
  }
  out += "  by epsilon   ";
  for (std::size_t i = 0; i < s.deciles.size(); ++i) {
    const PhysicsDecile& d = s.deciles[i];
    std::snprintf(b, sizeof b, "%s[%s, %s] %.0f%%", i ? "  " : "", g(d.epsilon_min).c_str(), g(d.epsilon_max).c_str(),
                  d.poses ? 100.0 * static_cast<double>(d.passed) / static_cast<double>(d.poses) : 0.0);
    out += b;
  }
  out += "\n";
  std::snprintf(
      b, sizeof b,
      "  spearman     epsilon vs worst displacement %.3f, s_ricr %.3f; vs worst motion %.3f, s_ricr %.3f (%zu poses)\n",
      s.spearman_epsilon_displacement, s.spearman_ricr_displacement, s.spearman_epsilon_motion, s.spearman_ricr_motion,
      s.simulated);
  out += b;
  if (s.torque_tested > 0) {
    std::snprintf(b, sizeof b, "  torque test  passed %zu of %zu\n", s.torque_passed, s.torque_tested);
    out += b;
  }
  std::snprintf(b, sizeof b, "  voxels       %zu of %zu checked voxels hold a pose (%zu valid voxels)\n",
                s.voxels_holding, s.voxels_checked, s.voxels_valid);
  out += b;
  if (s.robust_poses > 0) {
    std::snprintf(b, sizeof b, "  robustness   %zu poses, mean %.3f; by executions held", s.robust_poses,
                  s.robustness_mean);
    out += b;
    for (std::size_t h = 0; h < s.robust_by_held.size(); ++h) {
      std::snprintf(b, sizeof b, " %zu:%zu", h, s.robust_by_held[h]);
      out += b;
    }
    std::snprintf(b, sizeof b, "; spearman vs epsilon %.3f, vs s_ricr %.3f\n", s.spearman_epsilon_robustness,
                  s.spearman_ricr_robustness);
    out += b;
    out += "  robust by eps";
    for (std::size_t i = 0; i < s.deciles.size(); ++i) {
      const PhysicsDecile& d = s.deciles[i];
      if (d.robust_poses == 0) {
        out += "  -";
        continue;
      }
      std::snprintf(b, sizeof b, "  %.2f", d.robustness_mean);
      out += b;
    }
    out += "\n";
  }
  return out;
}

std::string physicsCsvColumns(const map::PhysicsResults& results, std::size_t pose, bool header) {
  std::string out;
  for (std::size_t m = 0; m < results.mu.size(); ++m) {
    const std::string mu = numberText(results.mu[m]);
    if (header) {
      out += ",physics_pass_mu" + mu + ",physics_failure_mu" + mu + ",physics_worst_displacement_mu" + mu +
             ",physics_worst_rotation_mu" + mu + ",physics_robustness_mu" + mu;
      continue;
    }
    const auto& set = results.results[m];
    const auto it = std::lower_bound(results.poses.begin(), results.poses.end(), static_cast<std::uint32_t>(pose));
    if (it == results.poses.end() || *it != pose) {
      out += ",,,,,";
      continue;
    }
    const map::PhysicsPoseResult& r = set[static_cast<std::size_t>(it - results.poses.begin())];
    char b[96];
    std::snprintf(b, sizeof b, ",%d,%d,%.9g,%.9g", r.pass ? 1 : 0, static_cast<int>(r.failure),
                  static_cast<double>(r.worstDisplacement()), static_cast<double>(r.worstRotation()));
    out += b;
    if (r.robustness_trials > 0) {
      std::snprintf(b, sizeof b, ",%.9g", r.robustness());
      out += b;
    } else {
      out += ",";
    }
  }
  return out;
}

}  // namespace graspmap::io
