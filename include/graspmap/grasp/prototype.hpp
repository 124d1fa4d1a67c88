#pragma once
/// Prototype force-closure grasp search for one hand pose, and which samples each finger can
/// reach from that pose (docs/grasp-analysis.md).

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <vector>

#include "graspmap/grasp/icr.hpp"
#include "graspmap/grasp/quality_search.hpp"
#include "graspmap/hand/workspace.hpp"

namespace graspmap::grasp {

class QualityMemo;  // graspmap/grasp/quality_memo.hpp

/// Samples whose fingertip-centre position p + r n (r = fingertip radius, n outward) lies in the
/// finger's workspace when the hand frame is at `hand_pose` (hand frame -> object frame).
[[nodiscard]] std::vector<char> reachableSamples(const object::SurfaceSamples& samples,
                                                 const hand::FingertipWorkspace& workspace,
                                                 const Eigen::Isometry3d& hand_pose, double fingertip_radius);

struct PrototypeOptions {
  ContactModel contact;
  int initial_tries = 48;        ///< random one-per-finger draws screened by the FC pre-test
  int improve_rounds = 2;        ///< coordinate-ascent sweeps over the fingers
  int candidates_per_round = 16; ///< replacements tried per finger and sweep
  int opposition_draws = 4;      ///< draws per other finger, the one most opposed to finger 0 kept
  /// Before the random draws, one draw per candidate c of finger 0 (in candidate order): every
  /// other finger takes its candidate most opposed to c (smallest n_c . n, the first on ties) —
  /// the thumb-opposition grasps, tried systematically (map generation; off by default).
  bool opposition_sweep = false;
  /// Improvement sweeps try every candidate of the finger (in order) instead of
  /// `candidates_per_round` random ones (map generation; off by default).
  bool sweep_all = false;
  /// Cut draws that cannot beat the best so far before rating them: the last directions that
  /// bounded or separated earlier draws (and those of the NNLS tests that refused), the
  /// fixed-direction bound (epsilonUpperBound), Frank-Wolfe steps proving epsilon below the best
  /// (supportBelow), and the expansion stopping at the best epsilon
  /// (epsilonFastAbove). The result is the same either way; off, every draw gets the exact
  /// pre-test and the full expansion (epsilonFastFullRank): the reference the tests compare with.
  bool prune = true;
  std::uint64_t seed = 1;        ///< the search is a pure function of its inputs and this seed
  /// Optional: asked of a force-closure draw before its epsilon is computed; a draw it refuses is
  /// passed over (map generation: can every finger take its contact, with the hand clear of the
  /// object?). Must be a deterministic function of the contacts.
  std::function<bool(const std::vector<std::uint32_t>& contacts)> accept;
  /// Optional: the NNLS tests and expansions through this memo (the same results, QualityMemo).
  QualityMemo* memo = nullptr;
};

struct PrototypeResult {
  bool found = false;
  std::vector<std::uint32_t> contacts;  ///< one sample per finger
  double epsilon = 0.0;
  int bounded = 0;     ///< draws cut by an upper bound of epsilon (no pre-test run)
  int separated = 0;   ///< draws proved below the best (not force closure at first) by supportBelow()
  int fc_tests = 0;    ///< NNLS pre-tests run
  int evaluations = 0; ///< epsilon evaluations
};

/// Deterministic search: optionally the opposition sweep (see PrototypeOptions), then `initial_tries` draws of one candidate per finger (finger 0 at random,
/// each other finger the best-opposed to it of `opposition_draws` random candidates), each screened
/// by the force-closure pre-test and rated by the fast epsilon; the best is improved by
/// coordinate ascent (per finger, `candidates_per_round` random replacements, keep the best).
[[nodiscard]] PrototypeResult findPrototype(const IcrProblem& problem,
                                            const std::vector<std::vector<std::uint32_t>>& candidates,
                                            const PrototypeOptions& options);

}  // namespace graspmap::grasp
