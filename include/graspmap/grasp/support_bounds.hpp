#pragma once
/// Upper bounds of epsilon for combinations of contacts, from per-sample support values in fixed
/// directions, and the exact best-grasp enumeration they prune (docs/map-generation.md).
///
/// For any unit direction d in wrench space, epsilon(W) <= h_W(d) = max_i d . w_i (the ball of
/// radius epsilon lies inside conv W; Ferrari & Canny 1992). A combination's wrench set is the
/// union of its contacts' cone-edge wrenches, so h_W(d) = max over the contacts c of h_c(d), and
/// every h_c(d) depends on the sample alone (its position, normal, the centre of mass and the
/// torque scale): it is computed once per object. A combination all of whose contacts have
/// h_c(d_k) <= t for one k has epsilon <= t and cannot beat a best of t.

#include <cstdint>
#include <functional>
#include <vector>

#include "graspmap/grasp/icr.hpp"
#include "graspmap/grasp/prototype.hpp"

namespace graspmap::grasp {

class SupportBounds {
 public:
  static constexpr int kWords = 4;
  static constexpr int kDirections = 64 * kWords;  ///< 64 force, 64 torque and 128 mixed directions

  SupportBounds() = default;
  SupportBounds(const IcrProblem& problem, const ContactModel& contact);

  /// Bit k of out[0..kWords) is set when h_s(d_k) < threshold - 1e-12 (strictly below the best).
  void mask(std::uint32_t sample, double threshold, std::uint64_t* out) const;
  /// mask(sample, 0), computed once: bit k set when the sample's cone lies strictly on the negative
  /// side of d_k. A combination whose contacts share such a bit is not force closure.
  [[nodiscard]] const std::uint64_t* separatingMask(std::uint32_t sample) const {
    return zero_.data() + static_cast<std::size_t>(sample) * kWords;
  }
  /// h_s(d_k), k < kDirections.
  [[nodiscard]] double support(std::uint32_t sample, int k) const {
    return h_[static_cast<std::size_t>(sample) * kDirections + static_cast<std::size_t>(k)];
  }
  [[nodiscard]] std::size_t samples() const { return h_.size() / kDirections; }
  /// h_s(d) = max over the sample's cone-edge wrenches of d . w, any d.
  [[nodiscard]] double supportAlong(std::uint32_t sample, const Eigen::Matrix<double, 6, 1>& d) const;
  /// The sample's cone-edge wrenches: `edges()` columns.
  [[nodiscard]] auto coneWrenches(std::uint32_t sample) const {
    return wrenches_.middleCols(static_cast<Eigen::Index>(sample) * edges_, edges_);
  }
  [[nodiscard]] int edges() const { return edges_; }

 private:
  std::vector<double> h_;
  std::vector<std::uint64_t> zero_;  ///< mask(s, 0) per sample
  WrenchSet wrenches_;  ///< the samples' cone-edge wrenches, `edges_` columns each
  int edges_ = 0;
};

struct EnumerateCounters {
  std::uint64_t combinations = 0;  ///< combinations visited
  std::uint64_t pruned = 0;        ///< cut by the support masks
  std::uint64_t evaluated = 0;     ///< not cut: the acceptance test asked
  std::uint64_t refused = 0;       ///< of those, refused by the acceptance test (no exact test run)
};

/// The best force-closure combination of one candidate per finger whose epsilon exceeds
/// `best.epsilon` (pass a search's result to start from it, or {} to start from 0), in candidate
/// order (ties: the first), with `accept` asked first of every combination the masks leave (only
/// an accepted one can become the best; keep it cheap). Exact: the support masks only cut
/// combinations whose epsilon cannot exceed the best so far, and the accepted rest are tested like
/// the exhaustive search (upper bound, Frank-Wolfe steps against the best, NNLS, expansion above
/// the best). Returns the improved `best` (unchanged when nothing beats it).
[[nodiscard]] PrototypeResult enumerateBest(const IcrProblem& problem, const SupportBounds& bounds,
                                            const std::vector<std::vector<std::uint32_t>>& candidates,
                                            const ContactModel& contact,
                                            const std::function<bool(const std::vector<std::uint32_t>&)>& accept,
                                            PrototypeResult best, EnumerateCounters* counters = nullptr,
                                            QualityMemo* memo = nullptr);

}  // namespace graspmap::grasp
