/// The reach stage: the workspaces reach the object, and every finger has reachable samples
/// (docs/map-generation.md, "Workspaces reach the object" and "Reachable samples").

#include <algorithm>

#include "stages.hpp"

namespace graspmap::generate::pose {

namespace {

/// Finger f's reachable samples from the cells its rotated workspace touches (the rows ANDed with
/// the voxel's window): whole cells that lie inside the workspace, else each sample's hand-frame
/// position against the workspace voxels.
void reachableFromCells(const EvaluatorTables& t, PoseScratch& sc, const PoseState& P, std::size_t f) {
  std::vector<std::uint32_t>& out = sc.candidates[f];
  for (const RowBits& rb : t.workspace_rows[P.orientation * t.finger_count + f]) {
    std::uint64_t hit = rb.mask & sc.window_occupancy[rb.word];
    while (hit != 0) {
      const int b = __builtin_ctzll(hit);
      hit &= hit - 1;
      const std::size_t c =
          t.cellIndex(Eigen::Vector3i(sc.corner.x() + rb.x0 + b, sc.corner.y() + rb.dy, sc.corner.z() + rb.dz));
      if ((rb.inside >> b) & 1) {
        out.insert(out.end(), t.cell_samples.begin() + t.cell_first[c], t.cell_samples.begin() + t.cell_first[c + 1]);
        continue;
      }
      for (std::uint32_t x = t.cell_first[c]; x < t.cell_first[c + 1]; ++x) {
        const std::uint32_t smp = t.cell_samples[x];
        if (sc.hand_tip_stamp[smp] != sc.stamp) {
          sc.hand_tip[smp] = P.to_hand * (t.tip_centres[smp] - P.centre);
          sc.hand_tip_stamp[smp] = sc.stamp;
        }
        if (t.workspaces[f].contains(sc.hand_tip[smp])) out.push_back(smp);
      }
    }
  }
  std::sort(out.begin(), out.end());
}

}  // namespace

bool reachStage(const EvaluatorTables& t, PoseScratch& sc, PoseState& P, bool brute) {
  const std::size_t F = t.finger_count;
  PoseTrace* trace = P.trace;
  // Every finger's workspace box must reach the object's box (grown by the fingertip radius).
  for (std::size_t f = 0; f < F; ++f) {
    const Eigen::AlignedBox3d rb =
        P.free ? workspaceBox(t, P.hand_pose.linear(), f) : t.workspace_boxes[P.orientation * F + f];
    sc.boxes[f] = Eigen::AlignedBox3d(rb.min() + P.centre, rb.max() + P.centre);
    if (!sc.boxes[f].intersects(t.reach_box)) return false;
  }
  if (trace) trace->workspaces_reach_object = true;
  // Reachable samples per finger: the fingertip centres in the cells the rotated workspace
  // touches whose position lies in Phi. Most selective finger first (smallest overlap of its
  // workspace box with the object's), so that a finger without candidates ends the test early.
  for (std::size_t f = 0; f < F; ++f) {
    sc.order[f] = f;
    sc.overlap[f] = sc.boxes[f].intersection(t.reach_box).volume();
    sc.candidates[f].clear();
  }
  std::sort(sc.order.begin(), sc.order.end(), [&](std::size_t x, std::size_t y) {
    return sc.overlap[x] < sc.overlap[y] || (sc.overlap[x] == sc.overlap[y] && x < y);
  });
  if (++sc.stamp == 0) {  // wrapped: no sample holds a current position
    std::fill(sc.hand_tip_stamp.begin(), sc.hand_tip_stamp.end(), 0);
    sc.stamp = 1;
  }
  bool all = true;
  for (std::size_t k = 0; k < F && (all || trace); ++k) {
    const std::size_t f = sc.order[k];
    // The oracle of the cell lists, and a pose off the grid (the rows and the window are the
    // grid's): every sample.
    if (brute || P.free || !t.cell_lists) {
      for (std::uint32_t smp = 0; smp < t.tip_centres.size(); ++smp)
        if (t.tip_clear[smp] && t.workspaces[f].contains(P.to_hand * (t.tip_centres[smp] - P.centre)))
          sc.candidates[f].push_back(smp);
    } else {
      reachableFromCells(t, sc, P, f);
    }
    all = all && !sc.candidates[f].empty();
  }
  if (trace) {
    trace->reachable.resize(F);
    for (std::size_t f = 0; f < F; ++f) trace->reachable[f] = sc.candidates[f].size();
  }
  return all;
}

}  // namespace graspmap::generate::pose
