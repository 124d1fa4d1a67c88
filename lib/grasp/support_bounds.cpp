#include "graspmap/grasp/support_bounds.hpp"

#include <algorithm>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <cmath>
#include <limits>
#include <numbers>

#include "graspmap/grasp/quality_memo.hpp"
#include "graspmap/grasp/quality_search.hpp"

namespace graspmap::grasp {

namespace {

/// n points on the unit sphere, the golden-angle spiral.
std::vector<Eigen::Vector3d> sphere(int n) {
  std::vector<Eigen::Vector3d> out;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(1.0 - z * z), a = golden * i;
    out.emplace_back(r * std::cos(a), r * std::sin(a), z);
  }
  return out;
}

/// The fixed unit directions of wrench space: pure forces, pure torques, and force + torque
/// pairs at 45 degrees (force i with torque 37 i + 11 mod 64, two signs of the torque).
std::vector<Eigen::Matrix<double, 6, 1>> directions() {
  const auto s = sphere(64);
  std::vector<Eigen::Matrix<double, 6, 1>> d;
  for (const auto& u : s) d.push_back((Eigen::Matrix<double, 6, 1>() << u, Eigen::Vector3d::Zero()).finished());
  for (const auto& u : s) d.push_back((Eigen::Matrix<double, 6, 1>() << Eigen::Vector3d::Zero(), u).finished());
  const double c = std::sqrt(0.5);
  for (int sign : {1, -1})
    for (int i = 0; i < 64; ++i) {
      const Eigen::Vector3d& t = s[static_cast<std::size_t>((37 * i + 11) % 64)];
      d.push_back((Eigen::Matrix<double, 6, 1>() << c * s[static_cast<std::size_t>(i)], sign * c * t).finished());
    }
  return d;
}

}  // namespace

SupportBounds::SupportBounds(const IcrProblem& problem, const ContactModel& contact) {
  const auto d = directions();
  const std::size_t n = problem.samples->size();
  h_.resize(n * kDirections);
  edges_ = contact.edges;
  wrenches_.resize(6, static_cast<Eigen::Index>(n) * edges_);
  for (std::size_t s = 0; s < n; ++s) {
    const WrenchSet W = sampleWrenches(problem, {static_cast<std::uint32_t>(s)}, contact);
    wrenches_.middleCols(static_cast<Eigen::Index>(s) * edges_, edges_) = W;
    for (int k = 0; k < kDirections; ++k) {
      double h = -std::numeric_limits<double>::infinity();
      for (Eigen::Index i = 0; i < W.cols(); ++i) h = std::max(h, d[static_cast<std::size_t>(k)].dot(W.col(i)));
      h_[s * kDirections + static_cast<std::size_t>(k)] = h;
    }
  }
  zero_.resize(n * kWords);
  for (std::size_t s = 0; s < n; ++s) mask(static_cast<std::uint32_t>(s), 0.0, zero_.data() + s * kWords);
}

namespace {

/// Bit b of out[b / 64] set when h[b] < t, for b < 64 * words (two comparisons per instruction
/// where SSE2 is available; the same bits, a NaN compares false either way).
void bitsBelow(const double* h, int words, double t, std::uint64_t* out) {
#if defined(__SSE2__)
  const __m128d tt = _mm_set1_pd(t);
  for (int w = 0; w < words; ++w) {
    std::uint64_t m = 0;
    for (int b = 0; b < 64; b += 2)
      m |= static_cast<std::uint64_t>(_mm_movemask_pd(_mm_cmplt_pd(_mm_loadu_pd(h + 64 * w + b), tt))) << b;
    out[w] = m;
  }
#else
  for (int w = 0; w < words; ++w) {
    std::uint64_t m = 0;
    for (int b = 0; b < 64; ++b) m |= static_cast<std::uint64_t>(h[64 * w + b] < t) << b;
    out[w] = m;
  }
#endif
}

}  // namespace

void SupportBounds::mask(std::uint32_t sample, double threshold, std::uint64_t* out) const {
  bitsBelow(h_.data() + static_cast<std::size_t>(sample) * kDirections, kWords, threshold - 1e-12, out);
}

double SupportBounds::supportAlong(std::uint32_t sample, const Eigen::Matrix<double, 6, 1>& d) const {
  double h = -std::numeric_limits<double>::infinity();
  const Eigen::Index first = static_cast<Eigen::Index>(sample) * edges_;
  for (Eigen::Index i = first; i < first + edges_; ++i) h = std::max(h, d.dot(wrenches_.col(i)));
  return h;
}

PrototypeResult enumerateBest(const IcrProblem& problem, const SupportBounds& bounds,
                              const std::vector<std::vector<std::uint32_t>>& candidates, const ContactModel& contact,
                              const std::function<bool(const std::vector<std::uint32_t>&)>& accept,
                              PrototypeResult best, EnumerateCounters* counters, QualityMemo* memo) {
  const std::size_t F = candidates.size();
  for (const auto& c : candidates)
    if (c.empty()) return best;
  // Per candidate: kWords words of the fixed directions, then kLearntWords words of the directions learnt
  // from this enumeration's own tests (a separating direction, the bounding direction of an
  // expansion stopped below the best, the nearest facet of a new best): any unit direction
  // bounds epsilon, so learning keeps the enumeration exact.
  constexpr int FW = SupportBounds::kWords;
  constexpr int kLearntWords = 2;
  constexpr int W = FW + kLearntWords;
  constexpr int kLearnt = 64 * kLearntWords;
  // The candidates' cone-edge wrenches side by side (candidate k of the fingers in turn: columns
  // k E .. k E + E - 1), so that a learnt direction's supports are one matrix-vector product; and
  // per candidate the supports along the learnt directions, so that a new best only re-thresholds.
  const int E = bounds.edges();
  std::vector<std::size_t> first(F + 1, 0);
  for (std::size_t f = 0; f < F; ++f) first[f + 1] = first[f] + candidates[f].size();
  const std::size_t N = first[F];
  Eigen::Matrix<double, 6, Eigen::Dynamic> Wc(6, static_cast<Eigen::Index>(N) * E);
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t i = 0; i < candidates[f].size(); ++i)
      Wc.middleCols(static_cast<Eigen::Index>(first[f] + i) * E, E) = bounds.coneWrenches(candidates[f][i]);
  std::vector<double> hl(N * kLearnt, std::numeric_limits<double>::infinity());  // per candidate, per slot
  Eigen::Matrix<double, 1, Eigen::Dynamic> along(1, Wc.cols());
  int next_slot = 0;
  std::vector<std::vector<std::uint64_t>> masks(F);
  auto refresh = [&] {
    for (std::size_t f = 0; f < F; ++f) {
      masks[f].resize(candidates[f].size() * W);
      for (std::size_t i = 0; i < candidates[f].size(); ++i) {
        std::uint64_t* m = masks[f].data() + i * W;
        bounds.mask(candidates[f][i], best.epsilon, m);
        bitsBelow(hl.data() + (first[f] + i) * kLearnt, kLearntWords, best.epsilon - 1e-12, m + FW);
      }
    }
  };
  auto learn = [&](const Eigen::Matrix<double, 6, 1>& d) {
    const double len = d.norm();
    if (!(len > 0.0) || !d.allFinite()) return;
    const int slot = next_slot;
    next_slot = (next_slot + 1) % kLearnt;
    along.noalias() = (d / len).transpose() * Wc;
    const std::uint64_t bit = std::uint64_t{1} << (slot % 64);
    for (std::size_t f = 0; f < F; ++f)
      for (std::size_t i = 0; i < candidates[f].size(); ++i) {
        const std::size_t k = first[f] + i;
        const double h = along.segment(static_cast<Eigen::Index>(k) * E, E).maxCoeff();
        hl[k * kLearnt + static_cast<std::size_t>(slot)] = h;
        std::uint64_t& m = masks[f][i * W + FW + slot / 64];
        m = h < best.epsilon - 1e-12 ? (m | bit) : (m & ~bit);
      }
  };
  refresh();
  std::vector<std::size_t> idx(F, 0);
  std::vector<std::uint32_t> combo(F);
  // The best's place in candidate order (for ties); a start outside the lists comes after all.
  std::vector<std::size_t> best_at(F, std::numeric_limits<std::size_t>::max());
  if (best.found && best.contacts.size() == F) {
    std::vector<std::size_t> at(F);
    bool inside = true;
    for (std::size_t f = 0; f < F && inside; ++f) {
      const auto it = std::find(candidates[f].begin(), candidates[f].end(), best.contacts[f]);
      inside = it != candidates[f].end();
      at[f] = static_cast<std::size_t>(it - candidates[f].begin());
    }
    if (inside) best_at = at;
  }
  // prefix[f]: AND of the masks of fingers 0..f-1's current candidates (prefix[0] all ones). The
  // last finger's candidates are scanned against prefix[L] in a tight loop: a combination is cut
  // when its masks share a set bit.
  const std::size_t L = F - 1, nL = candidates[L].size();
  std::vector<std::uint64_t> prefix((F + 1) * W, ~std::uint64_t{0});
  auto setPrefix = [&](std::size_t from) {
    for (std::size_t f = from; f < L; ++f)
      for (int w = 0; w < W; ++w) prefix[(f + 1) * W + w] = prefix[f * W + w] & masks[f][idx[f] * W + w];
  };
  setPrefix(0);
  EnumerateCounters cnt;
  Eigen::Matrix<double, 6, 1> sep;
  while (true) {
    {
      const std::uint64_t* p = prefix.data() + L * W;
      const std::uint64_t* m = masks[L].data();
      std::size_t j = idx[L];
      for (; j < nL; ++j) {
        const std::uint64_t* mj = m + j * W;
        std::uint64_t any = 0;
        for (int w = 0; w < W; ++w) any |= p[w] & mj[w];
        if (any == 0) break;
      }
      cnt.combinations += j - idx[L];
      cnt.pruned += j - idx[L];
      idx[L] = j;
    }
    if (idx[L] < nL) {
      ++cnt.combinations;
      for (std::size_t f = 0; f < F; ++f) combo[f] = candidates[f][idx[f]];
      ++cnt.evaluated;
      // The acceptance test first: it is cheaper than the exact tests (the caller caches its
      // verdicts), and a refused combination could never become the best.
      if (accept && !accept(combo)) {
        ++cnt.refused;
      } else {
        const WrenchSet Wr = sampleWrenches(problem, combo, contact);
        // A combination must beat the best, or tie it and come first in candidate order (finger 0
        // most significant): the result is then the first of the best whatever the start.
        const double reach = best.found ? best.epsilon - 1e-12 : best.epsilon;
        if (epsilonUpperBound(Wr) > reach) {
          // Every exact test ends with a bounding direction — a certain "epsilon below the best"
          // (Frank-Wolfe steps), "not force closure" (NNLS), or the expansion's — learnt, it
          // prunes the combinations it bounds too.
          if (supportBelow(Wr, best.epsilon > 0.0 ? best.epsilon - 1e-12 : 0.0, 32, &sep) ||
              (memo ? memo->forceClosure(combo, Wr, &sep) : forceClosure(Wr, &sep)) != FcStatus::ForceClosure) {
            learn(sep);
          } else {
            const QualityResult q = memo ? memo->epsilonFastAbove(combo, Wr, reach) : epsilonFastAbove(Wr, reach);
            const bool beats = q.epsilon > best.epsilon;
            const bool first_tie = best.found && q.epsilon == best.epsilon &&
                                   std::lexicographical_compare(idx.begin(), idx.end(), best_at.begin(), best_at.end());
            if (!q.below_threshold && q.forceClosure() && (beats || first_tie)) {
              best.found = true;
              best.epsilon = q.epsilon;
              best.contacts = combo;
              best_at = idx;
              if (beats) refresh();
            }
            learn(q.direction);
          }
          setPrefix(0);
        }
      }
      ++idx[L];
      continue;
    }
    // The last finger is done: the next candidate of the fingers before it (odometer, the last
    // finger fastest), prefixes rebuilt from the finger that changed.
    idx[L] = 0;
    std::size_t f = L;
    while (f > 0 && ++idx[f - 1] == candidates[f - 1].size()) idx[--f] = 0;
    if (f == 0) break;
    setPrefix(f - 1);
  }
  if (counters) {
    counters->combinations += cnt.combinations;
    counters->pruned += cnt.pruned;
    counters->evaluated += cnt.evaluated;
    counters->refused += cnt.refused;
  }
  return best;
}

}  // namespace graspmap::grasp
