/// The take stage: which contacts each finger can take — its IK converges (q_goal) and its
/// phalanges clear the object — for the candidates some force closure may use
/// (docs/map-generation.md, "Which contacts each finger can take").

#include <algorithm>
#include <string>

#include "graspmap/core/format.hpp"
#include "stages.hpp"

namespace graspmap::generate::pose {

hand::IkResult fingerIkAt(const EvaluatorTables& t, const PoseState& P, std::size_t f, const Eigen::Vector3d& tip) {
  const auto& finger = t.hand.fingers[static_cast<std::size_t>(t.fingers[f])];
  const Eigen::Vector3d target = P.to_hand * (tip - P.centre);
  // A target farther than the tolerance from every reachable tip position cannot converge: refused
  // at once (the same verdict; a trace gets the iterated residual and q instead; without one only
  // the status is read, and q stays empty).
  if (P.trace == nullptr) {
    const double bound = t.reach_bounds[f].lowerBoundAbove(target, kIkTolerance);
    if (bound > kIkTolerance) {
      hand::IkResult out;
      out.status = hand::IkStatus::Unreachable;
      out.residual = bound;
      return out;
    }
  }
  const std::ptrdiff_t c = t.workspaces[f].seedIndex(target);
  if (c < 0) return hand::solvePositionIk(finger, target, {kIkTolerance, 200, 3});
  if (!t.ik_starts[f].empty()) {
    const std::size_t size = static_cast<std::size_t>(hand::ikStartSize(finger));
    return hand::refinePositionIkFrom(finger, target, t.ik_starts[f].data() + static_cast<std::size_t>(c) * size,
                                      kIkTolerance);
  }
  const Eigen::VectorXd seed =
      Eigen::Map<const Eigen::VectorXd>(t.workspaces[f].seedValues(static_cast<std::size_t>(c)), finger.dofs());
  return hand::refinePositionIk(finger, target, seed, kIkTolerance);
}

hand::IkResult fingerIk(const EvaluatorTables& t, const PoseState& P, std::size_t f, std::uint32_t smp) {
  return fingerIkAt(t, P, f, t.tip_centres[smp]);
}

TakeVerdict takeAt(const EvaluatorTables& t, PoseScratch& sc, PoseState& P, std::size_t f, const Eigen::Vector3d& tip,
                   hand::IkResult& ik, std::vector<collision::Part>* whole) {
  const hand::HandModel& hand = t.hand;
  const std::size_t hf = static_cast<std::size_t>(t.fingers[f]);
  ik = fingerIkAt(t, P, f, tip);
  if (ik.status != hand::IkStatus::Converged) return {TakeVerdict::IkFailed, -1};
  sc.finger_parts.clear();
  collision::placeFinger(hand, P.hand_pose, hf, ik.q, true, sc.finger_parts);
  if (whole) whole->assign(sc.finger_parts.begin(), sc.finger_parts.end());
  // The fingertip was checked with its sample (tip_clear), the knuckle with the pose (bodyStage):
  // the moving phalanges remain.
  sc.finger_parts.erase(std::remove_if(sc.finger_parts.begin(), sc.finger_parts.end(),
                                       [&](const collision::Part& p) {
                                         return p.kind == collision::PartKind::Fingertip || fixedToBase(hand, p);
                                       }),
                        sc.finger_parts.end());
  // Most refused contacts have a phalanx deep in the object: a few grid points along the axes
  // prove it before the full check (the same verdict; a trace names the part checkHand finds).
  if (P.trace == nullptr && collision::linksCertainlyHit(*t.collider, sc.finger_parts))
    return {TakeVerdict::LinkCollision, -1};
  const collision::CheckResult cr = collision::checkHand(*t.collider, sc.finger_parts, t.check_options);
  if (cr.verdict != collision::Verdict::Clear) return {TakeVerdict::LinkCollision, cr.part, cr.verdict};
  return {TakeVerdict::Clear, -1};
}

bool takeable(const EvaluatorTables& t, PoseScratch& sc, PoseState& P, std::size_t f, std::uint32_t smp) {
  std::int8_t& st = sc.take_state[f][smp];
  if (st != 0) return st > 0;
  sc.touched[f].push_back(smp);
  const auto& finger = t.hand.fingers[static_cast<std::size_t>(t.fingers[f])];
  hand::IkResult ik;
  // The whole finger goes to take_parts, for accept.
  const TakeVerdict v = takeAt(t, sc, P, f, t.tip_centres[smp], ik, &sc.take_parts[f][smp]);
  if (v.outcome == TakeVerdict::IkFailed) {
    if (P.trace) {
      P.trace->rejections.push_back(finger.name + " sample " + std::to_string(smp) + ": IK " +
                                    hand::toString(ik.status) + ", residual " + numberText(ik.residual) + " m");
    }
    P.refusal = PoseStatus::IkFailed;
    st = -1;
    return false;
  }
  if (v.outcome == TakeVerdict::LinkCollision) {
    P.refusal = PoseStatus::LinkCollision;
    if (P.trace && v.part >= 0) {
      // No clearance here (an exact distance per refused contact would dominate the trace's cost);
      // `graspmap pose` reports every part's clearance for the grasp it keeps.
      const collision::Part& bad = sc.finger_parts[static_cast<std::size_t>(v.part)];
      P.trace->rejections.push_back(finger.name + " sample " + std::to_string(smp) + ": " + bad.name(t.hand) + " " +
                                    collision::toString(v.verdict));
    }
    st = -1;
    return false;
  }
  sc.take_q[f][smp] = ik.q;
  st = 1;
  return true;
}

/// A candidate whose cone lies strictly on the negative side of a fixed direction d_k along which
/// every remaining candidate of every other finger does too is in no force-closure combination:
/// its combinations all lie on one side of a hyperplane through the origin. Dropping it can make
/// more such directions common, so this repeats until nothing changes. Exact: the force-closure
/// combinations of the lists stay, and so does the best grasp; its takeability is never asked.
bool dropSeparated(const EvaluatorTables& t, PoseScratch& sc, PoseState& P) {
  constexpr int W = grasp::SupportBounds::kWords;
  const std::size_t F = t.finger_count;
  std::uint64_t all[kMaxFingers][W];
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t f = 0; f < F; ++f) {
      for (int w = 0; w < W; ++w) all[f][w] = ~std::uint64_t{0};
      for (const std::uint32_t smp : sc.live[f]) {
        const std::uint64_t* m = t.support_bounds.separatingMask(smp);
        for (int w = 0; w < W; ++w) all[f][w] &= m[w];
      }
    }
    for (std::size_t f = 0; f < F; ++f) {
      std::uint64_t others[W];
      bool any = false;
      for (int w = 0; w < W; ++w) {
        others[w] = ~std::uint64_t{0};
        for (std::size_t g = 0; g < F; ++g)
          if (g != f) others[w] &= all[g][w];
        any = any || others[w] != 0;
      }
      if (!any) continue;
      const auto kept = std::remove_if(sc.live[f].begin(), sc.live[f].end(), [&](std::uint32_t smp) {
        const std::uint64_t* m = t.support_bounds.separatingMask(smp);
        for (int w = 0; w < W; ++w)
          if ((m[w] & others[w]) != 0) return true;
        return false;
      });
      if (kept == sc.live[f].end()) continue;
      sc.live[f].erase(kept, sc.live[f].end());
      changed = true;
      if (sc.live[f].empty()) {
        P.refusal = PoseStatus::NoForceClosure;
        if (P.trace) {
          P.trace->rejections.push_back(t.hand.fingers[static_cast<std::size_t>(t.fingers[f])].name +
                                        ": every reachable candidate is separated from the origin together with "
                                        "every candidate of the other fingers (no force closure)");
        }
        return false;
      }
      break;  // the finger's AND changed: recompute
    }
  }
  return true;
}

namespace {

/// A trace's count of every finger's takeable candidates (all reachable ones, dropped or not); the
/// pose's refusal stays the search's.
void traceTakeable(const EvaluatorTables& t, PoseScratch& sc, PoseState& P) {
  if (!P.trace) return;
  const PoseStatus refusal = P.refusal;
  for (std::size_t f = 0; f < t.finger_count; ++f) {
    std::size_t n = 0;
    for (const std::uint32_t smp : sc.candidates[f]) n += takeable(t, sc, P, f, smp) ? 1 : 0;
    P.trace->takeable.push_back(n);
  }
  P.refusal = refusal;
}

}  // namespace

/// Every live candidate is tested for takeability; the search then runs over the contacts the
/// fingers can take. A pose where some finger can take none of its candidates is refused as soon
/// as that is known: the fingers are tested in turns, one candidate each, until every finger has a
/// takeable contact (or one has run out), so that a refused pose costs about the failing finger's
/// candidates times the fingers, not every candidate of the fingers before it. Takeability depends
/// on (pose, finger, sample) only: the sets are the same in any order.
bool takeStage(const EvaluatorTables& t, PoseScratch& sc, PoseState& P, bool drop_separated) {
  const std::size_t F = t.finger_count;
  for (std::size_t f = 0; f < F; ++f) sc.live[f] = sc.candidates[f];
  if (drop_separated && !dropSeparated(t, sc, P)) {
    traceTakeable(t, sc, P);
    return false;
  }
  std::size_t next[kMaxFingers] = {};
  bool has[kMaxFingers] = {};
  for (std::size_t f = 0; f < F; ++f) sc.work[f].clear();
  bool refused = false;
  for (std::size_t open = F; open > 0 && !refused;) {
    open = 0;
    for (std::size_t f = 0; f < F && !refused; ++f) {
      if (has[f]) continue;
      if (next[f] == sc.live[f].size()) {
        refused = true;  // finger f can take none of its candidates
        break;
      }
      const std::uint32_t smp = sc.live[f][next[f]++];
      if (takeable(t, sc, P, f, smp)) {
        sc.work[f].push_back(smp);
        has[f] = true;
      } else {
        ++open;
      }
    }
  }
  traceTakeable(t, sc, P);
  if (refused) return false;
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t k = next[f]; k < sc.live[f].size(); ++k)
      if (takeable(t, sc, P, f, sc.live[f][k])) sc.work[f].push_back(sc.live[f][k]);
  resetPairs(t, sc);
  return true;
}

}  // namespace graspmap::generate::pose
