#include "graspmap/grasp/prototype.hpp"

#include <algorithm>
#include <array>
#include <limits>

#include "graspmap/core/error.hpp"
#include "graspmap/core/random.hpp"
#include "graspmap/grasp/quality_memo.hpp"

namespace graspmap::grasp {

std::vector<char> reachableSamples(const object::SurfaceSamples& samples, const hand::FingertipWorkspace& ws,
                                   const Eigen::Isometry3d& hand_pose, double fingertip_radius) {
  const Eigen::Isometry3d to_hand = hand_pose.inverse();
  std::vector<char> out(samples.size(), 0);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Eigen::Vector3d tip = samples.points[i] + fingertip_radius * samples.normals[i];
    out[i] = ws.contains(to_hand * tip) ? 1 : 0;
  }
  return out;
}

PrototypeResult findPrototype(const IcrProblem& P, const std::vector<std::vector<std::uint32_t>>& candidates,
                              const PrototypeOptions& opt) {
  opt.contact.validate();
  if (opt.initial_tries < (opt.opposition_sweep ? 0 : 1) || opt.improve_rounds < 0 || opt.candidates_per_round < 0 || opt.opposition_draws < 1) {
    throw InputError("prototype search: initial_tries >= 1 (>= 0 with the opposition sweep), improve_rounds >= 0, candidates_per_round >= 0 required");
  }
  PrototypeResult best;
  for (const auto& c : candidates)
    if (c.empty()) return best;  // a finger that reaches nothing: no grasp
  SplitMix64 rng(opt.seed);
  auto pick = [&](const std::vector<std::uint32_t>& c) {
    return c[static_cast<std::size_t>(rng.next() % c.size())];
  };
  // Rating of a draw: 0 unless it is force closure with epsilon above the best so far. Draws
  // that cannot beat the best are cut as early as possible, without changing the result. Any unit
  // direction d bounds epsilon <= h(d) = max_i d.w_i: first the directions that bounded or
  // separated earlier draws, then a few fixed ones (epsilonUpperBound: <= 0 is a certain "not
  // force closure"), then a few Frank-Wolfe steps that may prove the origin outside, then the
  // exact pre-test, then the expansion, which stops as soon as its own bound falls to the best.
  constexpr int kMemory = 8;
  std::array<Eigen::Matrix<double, 6, 1>, kMemory> dirs;
  int n_dirs = 0, next_dir = 0;
  auto remember = [&](const Eigen::Matrix<double, 6, 1>& d) {
    if (!(d.squaredNorm() > 0.0)) return;
    dirs[static_cast<std::size_t>(next_dir)] = d;
    next_dir = (next_dir + 1) % kMemory;
    n_dirs = std::min(n_dirs + 1, kMemory);
  };
  auto boundedByMemory = [&](const WrenchSet& W) {
    for (int k = 0; k < n_dirs; ++k) {
      const auto& d = dirs[static_cast<std::size_t>(k)];
      double h = -std::numeric_limits<double>::infinity();
      for (Eigen::Index i = 0; i < W.cols(); ++i) h = std::max(h, d.dot(W.col(i)));
      if (h <= best.epsilon) return true;
    }
    return false;
  };
  Eigen::Matrix<double, 6, 1> sep;
  auto rate = [&](const std::vector<std::uint32_t>& contacts) {
    const WrenchSet W = sampleWrenches(P, contacts, opt.contact);
    if (opt.prune && (boundedByMemory(W) || epsilonUpperBound(W) <= best.epsilon)) {
      ++best.bounded;
      return 0.0;
    }
    if (opt.prune && supportBelow(W, best.epsilon > 0.0 ? best.epsilon - 1e-12 : 0.0, 32, &sep)) {
      ++best.separated;
      remember(sep);
      return 0.0;
    }
    ++best.fc_tests;
    Eigen::Matrix<double, 6, 1>* const bounding = opt.prune ? &sep : nullptr;
    if ((opt.memo ? opt.memo->forceClosure(contacts, W, bounding) : forceClosure(W, bounding)) !=
        FcStatus::ForceClosure) {
      if (opt.prune) remember(sep);
      return 0.0;
    }
    // The acceptance test before the expansion: a draw becomes the best only if both pass.
    if (opt.accept && !opt.accept(contacts)) return 0.0;
    ++best.evaluations;
    if (!opt.prune) {
      const QualityResult q = epsilonFastFullRank(W);
      return q.forceClosure() ? q.epsilon : 0.0;
    }
    // forceClosure() checked the rank
    const QualityResult q =
        opt.memo ? opt.memo->epsilonFastAbove(contacts, W, best.epsilon) : epsilonFastAbove(W, best.epsilon);
    remember(q.direction);
    return !q.below_threshold && q.forceClosure() ? q.epsilon : 0.0;
  };
  std::vector<std::uint32_t> current(candidates.size());
  auto consider = [&](const std::vector<std::uint32_t>& draw) {
    const double e = rate(draw);  // 0 unless accepted
    if (e > best.epsilon) {
      best.epsilon = e;
      best.contacts = draw;
      best.found = true;
      return true;
    }
    return false;
  };
  if (opt.opposition_sweep) {
    for (const std::uint32_t c0 : candidates[0]) {
      current[0] = c0;
      const Eigen::Vector3d& n0 = P.samples->normals[c0];
      for (std::size_t f = 1; f < candidates.size(); ++f) {
        double best_dot = std::numeric_limits<double>::infinity();
        for (const std::uint32_t c : candidates[f]) {
          const double d = P.samples->normals[c].dot(n0);
          if (d < best_dot) {
            best_dot = d;
            current[f] = c;
          }
        }
      }
      consider(current);
    }
  }
  for (int t = 0; t < opt.initial_tries; ++t) {
    // Finger 0 (the thumb in a precision grasp) opposes the others: each other finger takes the
    // best-opposed (most negative n_0 . n) of `opposition_draws` random candidates.
    current[0] = pick(candidates[0]);
    const Eigen::Vector3d& n0 = P.samples->normals[current[0]];
    for (std::size_t f = 1; f < candidates.size(); ++f) {
      current[f] = pick(candidates[f]);
      for (int d = 1; d < opt.opposition_draws; ++d) {
        const std::uint32_t c = pick(candidates[f]);
        if (P.samples->normals[c].dot(n0) < P.samples->normals[current[f]].dot(n0)) current[f] = c;
      }
    }
    consider(current);
  }
  if (!best.found) return best;
  for (int round = 0; round < opt.improve_rounds; ++round) {
    bool improved = false;
    for (std::size_t f = 0; f < candidates.size(); ++f) {
      current = best.contacts;
      const std::size_t tries =
          opt.sweep_all ? candidates[f].size() : static_cast<std::size_t>(opt.candidates_per_round);
      for (std::size_t k = 0; k < tries; ++k) {
        current[f] = opt.sweep_all ? candidates[f][k] : pick(candidates[f]);
        if (current[f] == best.contacts[f]) continue;
        if (consider(current)) improved = true;
      }
    }
    if (!improved) break;
  }
  return best;
}

}  // namespace graspmap::grasp
