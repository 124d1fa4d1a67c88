#pragma once
/// A memo of the exact grasp tests of combinations of samples.
///
/// The force-closure pre-test (forceClosure, NNLS) and the expansion (epsilonFastAbove) of a
/// combination of one sample per finger depend on the samples alone (their wrenches are in the
/// object frame), not on the pose that reaches them: map generation meets the same combination
/// again at neighbouring voxels (about 40 % of its NNLS tests and 30 % of its expansions on the
/// mug). The memo returns what the call would return, bit for bit: an NNLS verdict and its
/// separating direction as computed, an expansion's result only for the thresholds it is valid
/// for (epsilonFastAbove's ThresholdRange). It is a cache of a pure function, so a search that
/// uses it follows the same path and gives the same result and counters whatever the memo holds.
///
/// Direct-mapped: a slot per hash of the combination, overwritten by the next combination with
/// that hash. Not thread-safe: one memo per thread (map generation keeps one per scratch).

#include <cstdint>
#include <vector>

#include "graspmap/grasp/quality_search.hpp"

namespace graspmap::grasp {

class QualityMemo {
 public:
  static constexpr std::size_t kMaxContacts = 5;  ///< longer combinations are not memoised

  /// 2^slots_log2 slots (about 200 bytes each).
  explicit QualityMemo(int slots_log2 = 17);

  /// forceClosure(W, bounding) of `contacts`, whose wrenches W are.
  FcStatus forceClosure(const std::vector<std::uint32_t>& contacts, const WrenchSet& W,
                        Eigen::Matrix<double, 6, 1>* bounding);
  /// epsilonFastAbove(W, threshold) of `contacts`, whose wrenches W are.
  QualityResult epsilonFastAbove(const std::vector<std::uint32_t>& contacts, const WrenchSet& W, double threshold);

  struct Counters {
    std::uint64_t fc_hits = 0, fc_misses = 0, epsilon_hits = 0, epsilon_misses = 0;
  };
  [[nodiscard]] const Counters& counters() const { return counters_; }

 private:
  struct Entry {
    std::uint32_t key[kMaxContacts];
    std::uint8_t length = 0;  ///< 0: empty slot
    /// 0 unknown, 1 known without its direction (asked without one), 2 known with its direction
    std::uint8_t fc_known = 0;
    bool epsilon_known = false;
    FcStatus fc = FcStatus::NotForceClosure;
    Eigen::Matrix<double, 6, 1> bounding = Eigen::Matrix<double, 6, 1>::Zero();
    ThresholdRange range;
    QualityResult epsilon;
  };
  /// The slot of `contacts`, emptied and keyed to it when it held another combination; nullptr
  /// when the combination is too long to memoise.
  Entry* slot(const std::vector<std::uint32_t>& contacts);

  std::vector<Entry> slots_;
  std::size_t mask_ = 0;
  Counters counters_;
};

}  // namespace graspmap::grasp
