/// The fingers' check of a combination of contacts: every finger takes its contact and no two
/// fingers meet — directly (accept) or per pair of fingers with cached verdicts (acceptCached,
/// the search's).

#include <span>
#include <string>

#include "stages.hpp"

namespace graspmap::generate::pose {

bool accept(const EvaluatorTables& t, PoseScratch& sc, PoseState& P, const std::vector<std::uint32_t>& contacts) {
  const hand::HandModel& hand = t.hand;
  for (std::size_t f = 0; f < t.finger_count; ++f)
    if (!takeable(t, sc, P, f, contacts[f])) return false;
  // Finger against finger (the grasping fingers at q_goal, placed when their contacts were found
  // takeable, and those at rest, placed by bodyStage).
  sc.finger_parts = sc.rest_parts;
  for (std::size_t f = 0; f < t.finger_count; ++f) {
    const auto& placed = sc.take_parts[f][contacts[f]];
    sc.finger_parts.insert(sc.finger_parts.end(), placed.begin(), placed.end());
  }
  const collision::CheckResult cr = collision::checkFingers(sc.finger_parts);
  if (cr.verdict == collision::Verdict::Clear) return true;
  P.refusal = PoseStatus::FingersCollide;
  if (P.trace) {
    P.trace->rejections.push_back(sc.finger_parts[static_cast<std::size_t>(cr.part)].name(hand) + " meets " +
                                  sc.finger_parts[static_cast<std::size_t>(cr.other)].name(hand));
  }
  return false;
}

/// A set of parts is clear exactly when every two of its fingers' parts are
/// (collision::firstMeeting): the verdicts are cached per pair of fingers and contacts.
bool acceptCached(const EvaluatorTables& t, PoseScratch& sc, PoseState& P, const std::vector<std::uint32_t>& contacts) {
  const hand::HandModel& hand = t.hand;
  const std::size_t F = t.finger_count;
  std::size_t idx[kMaxFingers];
  for (std::size_t f = 0; f < F; ++f) {
    if (!takeable(t, sc, P, f, contacts[f])) return false;
    idx[f] = sc.work_pos[f][contacts[f]];
  }
  // One cached verdict between two sets of parts: known clear, known to meet (found again only to
  // name the pair in a trace), or decided now.
  auto clear = [&](std::int8_t& st, std::span<const collision::Part> a, std::span<const collision::Part> b) {
    if (st > 0) return true;
    if (st < 0 && !P.trace) {
      P.refusal = PoseStatus::FingersCollide;
      return false;
    }
    const auto [i, j] = collision::firstMeeting(a, b);
    st = i < 0 ? 1 : -1;
    if (i < 0) return true;
    P.refusal = PoseStatus::FingersCollide;
    if (P.trace)
      P.trace->rejections.push_back(a[static_cast<std::size_t>(i)].name(hand) + " meets " +
                                    b[static_cast<std::size_t>(j)].name(hand));
    return false;
  };
  const std::span<const collision::Part> rest(sc.rest_parts);
  if (!clear(sc.rest_rest, rest, rest)) return false;
  for (std::size_t f = 0; f < F; ++f)
    if (!clear(sc.rest_state[f][idx[f]], sc.take_parts[f][contacts[f]], rest)) return false;
  for (std::size_t a = 0; a < F; ++a)
    for (std::size_t b = a + 1; b < F; ++b) {
      std::int8_t& st = sc.pair_state[sc.pair_first[a * F + b] + idx[a] * sc.work[b].size() + idx[b]];
      if (!clear(st, sc.take_parts[a][contacts[a]], sc.take_parts[b][contacts[b]])) return false;
    }
  return true;
}

void resetPairs(const EvaluatorTables& t, PoseScratch& sc) {
  const std::size_t F = t.finger_count;
  std::size_t total = 0;
  for (std::size_t f = 0; f < F; ++f) {
    for (std::size_t k = 0; k < sc.work[f].size(); ++k) sc.work_pos[f][sc.work[f][k]] = static_cast<std::uint32_t>(k);
    sc.rest_state[f].assign(sc.work[f].size(), 0);
    for (std::size_t b = f + 1; b < F; ++b) {
      sc.pair_first[f * F + b] = total;
      total += sc.work[f].size() * sc.work[b].size();
    }
  }
  sc.pair_state.assign(total, 0);
  sc.rest_rest = 0;
}

}  // namespace graspmap::generate::pose
