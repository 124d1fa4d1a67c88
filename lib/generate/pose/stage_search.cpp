/// The search stage: the best force-closure grasp among the contacts the fingers can take whose
/// fingers do not meet (docs/map-generation.md, "The best grasp among them"), by the fast search
/// or by the exhaustive oracle. Both run after the take stage (sc.work).

#include "graspmap/grasp/quality_memo.hpp"
#include "graspmap/grasp/quality_search.hpp"
#include "stages.hpp"

namespace graspmap::generate::pose {

namespace {

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a ^ (b + 0x9E3779B97F4A7C15ull + (a << 6) + (a >> 2));
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

/// Every combination of one takeable candidate per finger, the best force-closure one whose
/// fingers do not meet (ties: the first in candidate order, finger 0 most significant). Exact
/// pruning only: a combination is skipped when an upper bound of its epsilon is at most the best
/// so far.
bool exhaustiveSearch(const EvaluatorTables& t, PoseScratch& sc, PoseState& P, grasp::PrototypeResult& proto) {
  const std::size_t F = t.finger_count;
  proto = {};
  std::vector<std::size_t> idx(F, 0);
  std::vector<std::uint32_t> combo(F);
  P.refusal = PoseStatus::NoForceClosure;
  while (true) {
    for (std::size_t f = 0; f < F; ++f) combo[f] = sc.work[f][idx[f]];
    const grasp::WrenchSet W = grasp::sampleWrenches(t.problem, combo, t.contact);
    if (grasp::epsilonUpperBound(W) > proto.epsilon && !grasp::separatedFromOrigin(W, 32) &&
        grasp::forceClosure(W) == grasp::FcStatus::ForceClosure) {
      const grasp::QualityResult q = grasp::epsilonFastAbove(W, proto.epsilon);
      if (!q.below_threshold && q.forceClosure() && q.epsilon > proto.epsilon && accept(t, sc, P, combo)) {
        proto.found = true;
        proto.epsilon = q.epsilon;
        proto.contacts = combo;
      }
    }
    // Next: the last finger fastest, so that "first" means lexicographic with finger 0 most
    // significant, the fast search's order of ties.
    std::size_t f = F;
    while (f > 0 && ++idx[f - 1] == sc.work[f - 1].size()) idx[--f] = 0;
    if (f == 0) break;
  }
  P.recordPrototype(proto);
  return proto.found;
}

/// Over the takeable contacts: the opposition sweep (each thumb contact with the most opposed
/// contact of every other finger), the random draws, then coordinate ascent that tries every
/// contact of one finger at a time; a draw becomes the best only if the fingers do not meet. Then
/// every combination the support bounds cannot rule out (exact: the best there is).
bool fastSearch(const EvaluatorTables& t, PoseScratch& sc, PoseState& P, grasp::PrototypeResult& proto) {
  grasp::PrototypeOptions po;
  po.contact = t.contact;
  po.initial_tries = t.options.prototype_tries;
  po.improve_rounds = t.options.prototype_rounds;
  po.candidates_per_round = t.options.prototype_candidates;
  po.opposition_sweep = true;
  po.sweep_all = t.options.prototype_candidates == 0;
  po.accept = [&](const std::vector<std::uint32_t>& c) { return acceptCached(t, sc, P, c); };
  po.seed = mix(mix(t.options.seed, sc.voxel), P.orientation);
  if (!sc.memo) sc.memo = std::make_unique<grasp::QualityMemo>();
  po.memo = sc.memo.get();
  P.refusal = PoseStatus::NoForceClosure;
  proto = grasp::findPrototype(t.problem, sc.work, po);
  // The enumeration asks the fingers' check first, of combinations not yet known to be force
  // closure: its refusals neither name the pose's status nor fill the trace (the heuristic's
  // refusals, of force-closure draws, do).
  const auto accept_quietly = [&](const std::vector<std::uint32_t>& c) {
    const PoseStatus refusal = P.refusal;
    PoseTrace* const trace = P.trace;
    P.trace = nullptr;
    const bool ok = acceptCached(t, sc, P, c);
    P.refusal = refusal;
    P.trace = trace;
    return ok;
  };
  proto = grasp::enumerateBest(t.problem, t.support_bounds, sc.work, t.contact, accept_quietly, proto,
                               &sc.search_counters, sc.memo.get());
  P.recordPrototype(proto);
  return proto.found;
}

}  // namespace graspmap::generate::pose
