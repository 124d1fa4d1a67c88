// Statistics of physics results (include/graspmap/io/physics_report.hpp).
#include "graspmap/io/physics_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "graspmap/core/format.hpp"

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
  for (const map::PhysicsPoseResult& r : set) {
    s.passed += r.pass ? 1 : 0;
    if (r.failure < by_code.size()) ++by_code[r.failure];
    if (!r.pass && r.failure_direction >= 0) ++s.failed_direction[static_cast<std::size_t>(r.failure_direction)];
    if (r.torque_tested) {
      ++s.torque_tested;
      s.torque_passed += r.torque_pass ? 1 : 0;
    }
    if (!r.simulated) continue;
    const map::PoseRecord& p = map.poses.at(r.pose);
    eps.push_back(p.epsilon);
    double total = 0.0;
    for (const auto c : p.ricr_samples) total += c;
    ricr.push_back(total);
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
    for (std::size_t k = at; k < at + size; ++k) d.passed += set[order[k]].pass ? 1 : 0;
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
                     {"pass_rate", d.poses ? static_cast<double>(d.passed) / static_cast<double>(d.poses) : 0.0}});
  }
  return json::Object{{"mu", s.mu},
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
                      {"torque_passed", s.torque_passed}};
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
  return out;
}

std::string physicsCsvColumns(const map::PhysicsResults& results, std::size_t pose, bool header) {
  std::string out;
  for (std::size_t m = 0; m < results.mu.size(); ++m) {
    const std::string mu = numberText(results.mu[m]);
    if (header) {
      out += ",physics_pass_mu" + mu + ",physics_failure_mu" + mu + ",physics_worst_displacement_mu" + mu +
             ",physics_worst_rotation_mu" + mu;
      continue;
    }
    const auto& set = results.results[m];
    const auto it = std::lower_bound(results.poses.begin(), results.poses.end(), static_cast<std::uint32_t>(pose));
    if (it == results.poses.end() || *it != pose) {
      out += ",,,,";
      continue;
    }
    const map::PhysicsPoseResult& r = set[static_cast<std::size_t>(it - results.poses.begin())];
    char b[96];
    std::snprintf(b, sizeof b, ",%d,%d,%.9g,%.9g", r.pass ? 1 : 0, static_cast<int>(r.failure),
                  static_cast<double>(r.worstDisplacement()), static_cast<double>(r.worstRotation()));
    out += b;
  }
  return out;
}

}  // namespace graspmap::io
