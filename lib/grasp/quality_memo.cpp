#include "graspmap/grasp/quality_memo.hpp"

#include <algorithm>

#include "graspmap/core/error.hpp"

namespace graspmap::grasp {

QualityMemo::QualityMemo(int slots_log2) {
  if (slots_log2 < 1 || slots_log2 > 26)
    throw InputError("QualityMemo: slots_log2 = " + std::to_string(slots_log2) + " is outside 1..26");
  slots_.resize(std::size_t{1} << slots_log2);
  mask_ = slots_.size() - 1;
}

QualityMemo::Entry* QualityMemo::slot(const std::vector<std::uint32_t>& contacts) {
  const std::size_t n = contacts.size();
  if (n == 0 || n > kMaxContacts) return nullptr;
  // splitmix64's finaliser over the samples in order (the combination is ordered: finger f's
  // sample at place f, and the tests' wrenches follow that order).
  std::uint64_t h = 0x9e3779b97f4a7c15ULL * (n + 1);
  for (const std::uint32_t c : contacts) {
    h ^= c + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    h ^= h >> 30;
    h *= 0xbf58476d1ce4e5b9ULL;
    h ^= h >> 27;
    h *= 0x94d049bb133111ebULL;
    h ^= h >> 31;
  }
  Entry& e = slots_[static_cast<std::size_t>(h) & mask_];
  if (e.length == n && std::equal(contacts.begin(), contacts.end(), e.key)) return &e;
  e.length = static_cast<std::uint8_t>(n);
  std::copy(contacts.begin(), contacts.end(), e.key);
  e.fc_known = 0;
  e.epsilon_known = false;
  return &e;
}

FcStatus QualityMemo::forceClosure(const std::vector<std::uint32_t>& contacts, const WrenchSet& W,
                                   Eigen::Matrix<double, 6, 1>* bounding) {
  Entry* e = slot(contacts);
  if (e == nullptr) return grasp::forceClosure(W, bounding);
  // A verdict asked without a direction answers a later question that wants none. The call sets
  // the direction always (zero for force closure): a hit does too.
  if (e->fc_known == 2 || (e->fc_known == 1 && bounding == nullptr)) {
    ++counters_.fc_hits;
    if (bounding != nullptr) *bounding = e->bounding;
    return e->fc;
  }
  ++counters_.fc_misses;
  e->fc = grasp::forceClosure(W, bounding);
  e->fc_known = bounding != nullptr ? 2 : 1;
  if (bounding != nullptr) e->bounding = *bounding;
  return e->fc;
}

QualityResult QualityMemo::epsilonFastAbove(const std::vector<std::uint32_t>& contacts, const WrenchSet& W,
                                            double threshold) {
  Entry* e = slot(contacts);
  if (e == nullptr) return grasp::epsilonFastAbove(W, threshold);
  if (e->epsilon_known && e->range.contains(threshold)) {
    ++counters_.epsilon_hits;
    return e->epsilon;
  }
  ++counters_.epsilon_misses;
  e->epsilon = grasp::epsilonFastAbove(W, threshold, &e->range);
  e->epsilon_known = true;
  return e->epsilon;
}

}  // namespace graspmap::grasp
