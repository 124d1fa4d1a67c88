#include "graspmap/physics/results_rows.hpp"

#include <algorithm>
#include <cstdio>
#include <map>

#include "graspmap/core/format.hpp"

namespace graspmap::physics {

namespace {

std::string g6(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

PoseRow poseRow(const map::GraspMap& m, const std::vector<std::size_t>& voxel_of, std::size_t pose, double mu) {
  const map::PoseRecord& p = m.poses[pose];
  PoseRow row;
  row.pose = pose;
  row.voxel = voxel_of[pose];
  row.epsilon = static_cast<double>(p.epsilon);
  for (const auto c : p.ricr_samples) row.ricr_samples += c;
  row.mu = mu;
  return row;
}

map::PhysicsPoseResult physicsRecord(std::size_t pose, const GraspCheckResult& r, const RobustnessResult* robust) {
  map::PhysicsPoseResult p;
  p.pose = static_cast<std::uint32_t>(pose);
  p.pass = r.pass;
  p.failure = static_cast<std::uint8_t>(r.failure);
  p.failure_direction = static_cast<std::int8_t>(r.failure_direction);
  p.simulated = r.simulated;
  p.torque_tested = r.torque_tested;
  p.torque_pass = r.torque_pass;
  p.torque_failure = static_cast<std::uint8_t>(r.torque_failure);
  p.torque_failure_direction = static_cast<std::int8_t>(r.torque_failure_direction);
  p.contacts = static_cast<std::uint16_t>(std::min(r.contacts_closed, 65535));
  p.penetration_start = static_cast<float>(r.penetration_start);
  p.penetration_goal = static_cast<float>(r.penetration_goal);
  p.closing_displacement = static_cast<float>(r.closing_displacement);
  p.closing_rotation = static_cast<float>(r.closing_rotation);
  p.closing_settle_time = static_cast<float>(r.closing_settle_time);
  p.pregrasp_backoff = static_cast<float>(r.maxPregraspBackoff());
  p.pregrasp_opening = static_cast<float>(r.maxPregraspOpening());
  for (std::size_t d = 0; d < 6; ++d) {
    p.displacement[d] = static_cast<float>(r.pushes[d].max_displacement);
    p.rotation[d] = static_cast<float>(r.pushes[d].max_rotation);
    p.settle_time[d] = static_cast<float>(r.pushes[d].settle_time);
    p.torque_displacement[d] = static_cast<float>(r.torques[d].max_displacement);
    p.torque_rotation[d] = static_cast<float>(r.torques[d].max_rotation);
  }
  if (robust) {
    p.robustness_trials = static_cast<std::uint8_t>(robust->trials);  // 1 to 255 (RobustnessOptions)
    p.robustness_held = static_cast<std::uint8_t>(robust->held);
  }
  return p;
}

std::string physicsCsvHeader(bool torque, bool robust) {
  std::string csv =
      "pose,voxel,epsilon,ricr_samples,mu,pass,failure,failure_direction,reason,penetration_start_m,"
      "penetration_goal_m,pregrasp_backoff_m,pregrasp_opening,closing_displacement_m,closing_rotation_rad,closing_"
      "settle_s,contacts,steps";
  for (const char* d : kDirectionNames) {
    csv += std::string(",displacement") + d + "_m,rotation" + d + "_rad,settle" + d + "_s";
  }
  if (torque) {
    csv += ",torque_pass,torque_reason";
    for (const char* d : kDirectionNames) {
      csv += std::string(",torque_displacement") + d + "_m,torque_rotation" + d + "_rad";
    }
  }
  if (robust) csv += ",robustness_trials,robustness_held,robustness";
  return csv + "\n";
}

std::string physicsCsvRow(const PoseRow& row, const GraspCheckResult& r, bool torque, const RobustnessResult* robust) {
  const std::string direction =
      r.failure_direction >= 0 ? kDirectionNames[static_cast<std::size_t>(r.failure_direction)] : "";
  std::string line = std::to_string(row.pose) + "," + std::to_string(row.voxel) + "," + g6(row.epsilon) + "," +
                     std::to_string(row.ricr_samples) + "," + numberText(row.mu) + "," + (r.pass ? "1" : "0") + "," +
                     std::to_string(static_cast<int>(r.failure)) + "," + direction + ",\"" + r.reason + "\"," +
                     g6(r.penetration_start) + "," + g6(r.penetration_goal) + "," + g6(r.maxPregraspBackoff()) + "," +
                     g6(r.maxPregraspOpening()) + "," + g6(r.closing_displacement) + "," + g6(r.closing_rotation) +
                     "," + g6(r.closing_settle_time) + "," + std::to_string(r.contacts_closed) + "," +
                     std::to_string(r.steps);
  // append, not "," + ...: GCC 12 -Wrestrict false positives on the temporaries
  for (const PushResult& pr : r.pushes) {
    line.append(",").append(g6(pr.max_displacement)).append(",").append(g6(pr.max_rotation));
    line.append(",").append(g6(pr.settle_time));
  }
  if (torque) {  // the columns of every pose, also one refused before simulating
    line.append(r.torque_pass ? ",1" : ",0").append(",\"").append(r.torque_reason).append("\"");
    for (const PushResult& t : r.torques)
      line.append(",").append(g6(t.max_displacement)).append(",").append(g6(t.max_rotation));
  }
  if (robust) {
    line.append(",").append(std::to_string(robust->trials)).append(",").append(std::to_string(robust->held));
    line.append(",").append(g6(robust->fraction()));
  }
  return line + "\n";
}

json::Object physicsJsonRow(const PoseRow& row, const GraspCheckResult& r, bool torque,
                            const RobustnessResult* robust) {
  json::Array pushes;
  for (std::size_t d = 0; d < 6; ++d) {
    const PushResult& pr = r.pushes[d];
    pushes.push_back(json::Object{{"direction", kDirectionNames[d]},
                                  {"max_displacement", pr.max_displacement},
                                  {"max_rotation", pr.max_rotation},
                                  {"settle_time", pr.settle_time},
                                  {"settled", pr.settled}});
  }
  json::Object jr{{"pose", row.pose},
                  {"voxel", row.voxel},
                  {"epsilon", row.epsilon},
                  {"pass", r.pass},
                  {"failure", toString(r.failure)},
                  {"reason", r.reason},
                  {"simulated", r.simulated},
                  {"penetration_start", r.penetration_start},
                  {"penetration_goal", r.penetration_goal},
                  {"pregrasp_backoff", r.maxPregraspBackoff()},
                  {"pregrasp_opening", r.maxPregraspOpening()},
                  {"closing_displacement", r.closing_displacement},
                  {"closing_rotation", r.closing_rotation},
                  {"closing_settle_time", r.closing_settle_time},
                  {"contacts", r.contacts_closed},
                  {"steps", r.steps},
                  {"pushes", pushes}};
  if (torque) {
    json::Array torques;
    for (std::size_t d = 0; d < 6; ++d) {
      torques.push_back(json::Object{{"direction", kDirectionNames[d]},
                                     {"max_displacement", r.torques[d].max_displacement},
                                     {"max_rotation", r.torques[d].max_rotation}});
    }
    jr.emplace_back("torque_pass", r.torque_pass);
    jr.emplace_back("torque_reason", r.torque_reason);
    jr.emplace_back("torques", torques);
  }
  if (robust) {
    std::map<std::string, std::size_t> failed;
    for (const Failure f : robust->failures) {
      if (f != Failure::None) ++failed[toString(f)];
    }
    json::Object fj;
    for (const auto& [k, v] : failed) fj.emplace_back(k, v);
    jr.emplace_back(
        "robustness",
        json::Object{
            {"trials", robust->trials}, {"held", robust->held}, {"fraction", robust->fraction()}, {"failures", fj}});
  }
  return jr;
}

}  // namespace graspmap::physics
