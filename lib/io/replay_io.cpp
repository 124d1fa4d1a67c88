#include "graspmap/io/replay_io.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/format.hpp"
#include "yaml_fields.hpp"

namespace graspmap::io {

namespace {

/// The document's root; InputError "source:line: malformed YAML: ..." for a syntax error.
YAML::Node loadYaml(const std::string& text, const std::string& source) {
  return detail::loadSingleDocument(text, source);
}

}  // namespace

sim::ReplayScript parseReplayScript(const std::string& text, const std::string& source) {
  detail::YamlFields y;
  y.source = source;
  const YAML::Node root = loadYaml(text, source);
  if (!root || !root.IsMap()) throw InputError(source + ": a replay script must be a YAML mapping");
  y.keys(root, "script", {"start", "condition", "mapping", "zones", "commands", "trigger", "operator", "time_limit"});
  sim::ReplayScript s;
  const YAML::Node start = root["start"];
  if (!start) throw InputError(source + ": script.start: missing (required)");
  y.keys(start, "script.start", {"position", "orientation"});
  s.start_position = y.vector(start["position"], "script.start.position", 3);
  if (start["orientation"]) {
    const Eigen::VectorXd q = y.vector(start["orientation"], "script.start.orientation", 4);
    if (q.norm() < 1e-9) y.fail(start["orientation"], "script.start.orientation", "quaternion (w, x, y, z) is zero");
    s.start_orientation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  }
  if (root["condition"]) {
    const std::string c = y.text(root["condition"], "script.condition");
    if (c == "manual") s.condition = sim::Condition::Manual;
    else if (c == "trigger-when-near") s.condition = sim::Condition::TriggerWhenNear;
    else if (c == "trigger-when-far") s.condition = sim::Condition::TriggerWhenFar;
    else y.fail(root["condition"], "script.condition", "'" + c + "': must be manual, trigger-when-near or trigger-when-far");
  }
  if (root["mapping"]) {
    const std::string m = y.text(root["mapping"], "script.mapping");
    if (m == "undistorted") s.mapping = sim::Mapping::Undistorted;
    else if (m == "distorted") s.mapping = sim::Mapping::Distorted;
    else y.fail(root["mapping"], "script.mapping", "'" + m + "': must be undistorted or distorted");
  }
  if (root["zones"]) {
    const YAML::Node z = root["zones"];
    y.keys(z, "script.zones", {"d1", "d2", "d3"});
    if (z["d1"]) s.d1 = y.number(z["d1"], "script.zones.d1");
    if (z["d2"]) s.d2 = y.number(z["d2"], "script.zones.d2");
    if (z["d3"]) s.d3 = y.number(z["d3"], "script.zones.d3");
  }
  if (root["time_limit"]) {
    s.time_limit = y.number(root["time_limit"], "script.time_limit");
    if (!(s.time_limit > 0 && s.time_limit <= 600))
      y.fail(root["time_limit"], "script.time_limit", "must be in (0, 600] s");
  }
  const bool has_cmds = static_cast<bool>(root["commands"]), has_op = static_cast<bool>(root["operator"]);
  if (has_cmds == has_op)
    throw InputError(source + ": script: give either commands (with trigger) or operator, not " +
                     (has_cmds ? "both" : "neither"));
  if (has_cmds) {
    const YAML::Node c = root["commands"];
    if (!c.IsSequence() || c.size() == 0) y.fail(c, "script.commands", "must be a non-empty list of {t, v}");
    double prev = -1.0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      const std::string f = "script.commands[" + std::to_string(i) + "]";
      y.keys(c[i], f, {"t", "v"});
      sim::TimedCommand tc;
      tc.t = y.number(c[i]["t"], f + ".t");
      tc.v = y.vector(c[i]["v"], f + ".v", 3);
      if (tc.t < 0 || tc.t <= prev) y.fail(c[i], f + ".t", "times must be >= 0 and increasing");
      if (tc.v.norm() > 2.0) y.fail(c[i], f + ".v", "speed above 2 m/s: are the units m/s?");
      prev = tc.t;
      s.commands.push_back(tc);
    }
    if (root["trigger"]) {
      s.trigger = y.number(root["trigger"], "script.trigger");
      if (*s.trigger < 0) y.fail(root["trigger"], "script.trigger", "must be >= 0 s");
    }
  } else {
    const YAML::Node o = root["operator"];
    y.keys(o, "script.operator", {"v_max", "slow_radius", "delay", "noise", "seed"});
    sim::OperatorModel m;
    // Every field is required, as everywhere else in the script.
    m.v_max = y.number(y.required(o, "v_max", "script.operator"), "script.operator.v_max");
    m.slow_radius = y.number(y.required(o, "slow_radius", "script.operator"), "script.operator.slow_radius");
    m.delay = y.number(y.required(o, "delay", "script.operator"), "script.operator.delay");
    m.noise = y.number(y.required(o, "noise", "script.operator"), "script.operator.noise");
    m.seed = y.unsignedInteger(y.required(o, "seed", "script.operator"), "script.operator.seed");
    if (!(m.v_max > 0 && m.v_max <= 2 && m.slow_radius > 0 && m.delay >= 0 && m.noise >= 0)) {
      y.fail(o, "script.operator", "need 0 < v_max <= 2, slow_radius > 0, delay >= 0, noise >= 0");
    }
    s.op = m;
    if (root["trigger"]) y.fail(root["trigger"], "script.trigger", "the operator triggers by itself");
  }
  return s;
}

Scene parseScene(const std::string& text, const std::string& source) {
  detail::YamlFields y;
  y.source = source;
  const YAML::Node root = loadYaml(text, source);
  y.keys(root, "scene", {"description", "object_in_base", "reach_min_fraction"});
  Scene s;
  if (root["description"]) s.description = y.text(root["description"], "scene.description");
  const YAML::Node o = y.required(root, "object_in_base", "scene");
  y.keys(o, "scene.object_in_base", {"position", "orientation"});
  const Eigen::Vector3d p = y.vec3(y.required(o, "position", "scene.object_in_base"), "scene.object_in_base.position");
  const YAML::Node qn = y.required(o, "orientation", "scene.object_in_base");
  const Eigen::VectorXd q = y.vector(qn, "scene.object_in_base.orientation", 4);
  if (std::abs(q.norm() - 1.0) > 1e-6)
    y.fail(qn, "scene.object_in_base.orientation",
           "norm " + numberText(q.norm()) + " (must be a unit quaternion w, x, y, z)");
  s.object_in_base = Eigen::Translation3d(p) * Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  if (root["reach_min_fraction"]) {
    s.min_fraction = y.number(root["reach_min_fraction"], "scene.reach_min_fraction");
    if (!(s.min_fraction >= 0.0 && s.min_fraction <= 1.0))
      y.fail(root["reach_min_fraction"], "scene.reach_min_fraction",
             numberText(s.min_fraction) + " (must be in [0, 1])");
  }
  return s;
}

std::string trajectoryCsv(const std::vector<sim::StepRecord>& trace) {
  std::string out = "t,x,y,z,qw,qx,qy,qz,zone,alpha,vux,vuy,vuz,vrx,vry,vrz,target,lambda,wx,wy,wz,blocked\n";
  char buf[512];
  for (const auto& r : trace) {
    std::snprintf(
        buf, sizeof buf,
        "%.3f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%s,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%lld,%.9g,%.9g,%.9g,%.9g,%d\n",
        r.t, r.p.x(), r.p.y(), r.p.z(), r.q.w(), r.q.x(), r.q.y(), r.q.z(), fixture::toString(r.zone), r.alpha,
        r.v_user.x(), r.v_user.y(), r.v_user.z(), r.v_res.x(), r.v_res.y(), r.v_res.z(),
        static_cast<long long>(r.target), r.lambda, r.wrist.x(), r.wrist.y(), r.wrist.z(), r.blocked ? 1 : 0);
    out += buf;
  }
  return out;
}

std::string trajectorySvg(const std::vector<sim::StepRecord>& trace, const Eigen::Vector3d& c,
                          const fixture::FixtureConfig& z, const Eigen::Vector3d* target) {
  const double W = 900, H = 420, pad = 40;
  std::string s =
      "<svg xmlns='http://www.w3.org/2000/svg' width='900' height='420' font-family='sans-serif' font-size='12'>\n"
      "<rect width='900' height='420' fill='white'/>\n";
  char b[512];
  // Left: top view (x, y) centred on p_cm, scale to d_out * 1.3 or the path extent.
  double R = z.dOut() * 1.1;
  for (const auto& r : trace) R = std::max(R, 1.05 * (r.p - c).head<2>().norm());
  const double cx = 200, cy = 210, scale = 170 / R;
  auto X = [&](double x) { return cx + (x - c.x()) * scale; };
  auto Yv = [&](double y) { return cy - (y - c.y()) * scale; };
  s += "<text x='20' y='20' font-weight='bold'>top view of the TCP path (x right, y up), object frame</text>\n";
  const std::pair<double, const char*> rings[] = {{z.d1, "#e8f5e9"}, {z.d1 + z.d2, "#fff8e1"}, {z.dOut(), "#e3f2fd"}};
  for (int i = 2; i >= 0; --i) {
    std::snprintf(b, sizeof b, "<circle cx='%.1f' cy='%.1f' r='%.1f' fill='%s' stroke='#999'/>\n", cx, cy,
                  rings[i].first * scale, rings[i].second);
    s += b;
  }
  std::snprintf(
      b, sizeof b,
      "<text x='%.1f' y='%.1f' fill='#555'>autonomous d1=%.2f, buffer %.2f, interpolation d_out=%.2f m</text>\n", 20.0,
      400.0, z.d1, z.d1 + z.d2, z.dOut());
  s += b;
  s += "<polyline fill='none' stroke='#c62828' stroke-width='1.5' points='";
  const std::size_t stride = std::max<std::size_t>(1, trace.size() / 1500);
  for (std::size_t i = 0; i < trace.size(); i += stride) {
    std::snprintf(b, sizeof b, "%.1f,%.1f ", X(trace[i].p.x()), Yv(trace[i].p.y()));
    s += b;
  }
  s += "'/>\n";
  std::snprintf(b, sizeof b, "<circle cx='%.1f' cy='%.1f' r='3' fill='black'/><text x='%.1f' y='%.1f'>p_cm</text>\n",
                cx, cy, cx + 5, cy - 5);
  s += b;
  if (target) {
    std::snprintf(b, sizeof b,
                  "<circle cx='%.1f' cy='%.1f' r='4' fill='none' stroke='#2e7d32' stroke-width='2'/><text x='%.1f' "
                  "y='%.1f' fill='#2e7d32'>target</text>\n",
                  X(target->x()), Yv(target->y()), X(target->x()) + 6, Yv(target->y()) + 12);
    s += b;
  }
  if (!trace.empty()) {
    std::snprintf(b, sizeof b, "<text x='%.1f' y='%.1f'>start</text>\n", X(trace.front().p.x()) + 4,
                  Yv(trace.front().p.y()) - 4);
    s += b;
  }
  // Right: alpha and distance to p_cm over time.
  const double T = trace.empty() ? 1.0 : std::max(trace.back().t, 1e-3);
  double dmax = z.dOut();
  for (const auto& r : trace) dmax = std::max(dmax, (r.p - c).norm());
  const double x0 = 460, x1 = W - pad;
  auto panel = [&](double y0, double y1, const char* title, auto value, double vmax, const char* colour) {
    std::snprintf(b, sizeof b,
                  "<rect x='%.0f' y='%.0f' width='%.0f' height='%.0f' fill='none' stroke='#999'/><text x='%.0f' "
                  "y='%.0f' font-weight='bold'>%s</text>\n",
                  x0, y0, x1 - x0, y1 - y0, x0, y0 - 6, title);
    s += b;
    std::snprintf(b, sizeof b,
                  "<text x='%.0f' y='%.0f' fill='#555'>%.2f</text><text x='%.0f' y='%.0f' fill='#555'>0</text><text "
                  "x='%.0f' y='%.0f' fill='#555'>%.1f s</text>\n",
                  x0 - 34, y0 + 10, vmax, x0 - 14, y1, x1 - 30, y1 + 14, T);
    s += b;
    s += std::string("<polyline fill='none' stroke='") + colour + "' stroke-width='1.5' points='";
    for (std::size_t i = 0; i < trace.size(); i += stride) {
      std::snprintf(b, sizeof b, "%.1f,%.1f ", x0 + (x1 - x0) * trace[i].t / T,
                    y1 - (y1 - y0) * std::clamp(value(trace[i]) / vmax, 0.0, 1.0));
      s += b;
    }
    s += "'/>\n";
  };
  panel(
      50, 190, "alpha (blend factor, Eq. 9)", [](const sim::StepRecord& r) { return r.alpha; }, 1.0, "#1565c0");
  panel(
      240, 380, "TCP distance |p - p_cm| (m)", [&](const sim::StepRecord& r) { return (r.p - c).norm(); }, dmax,
      "#6a1b9a");
  // Zone boundaries on the distance panel.
  for (double d : {z.d1, z.d1 + z.d2, z.dOut()}) {
    const double yy = 380 - 140 * d / dmax;
    std::snprintf(b, sizeof b, "<line x1='%.0f' y1='%.1f' x2='%.0f' y2='%.1f' stroke='#bbb' stroke-dasharray='4 3'/>\n",
                  x0, yy, x1, yy);
    s += b;
  }
  s += "</svg>\n";
  (void)H;
  return s;
}

void writeTrajectoryCsv(const std::vector<sim::StepRecord>& trace, const std::string& path) {
  writeFileAtomic(path, trajectoryCsv(trace));
}

void writeTrajectorySvg(const std::vector<sim::StepRecord>& trace, const Eigen::Vector3d& p_cm,
                        const fixture::FixtureConfig& zones, const Eigen::Vector3d* target_tcp,
                        const std::string& path) {
  writeFileAtomic(path, trajectorySvg(trace, p_cm, zones, target_tcp));
}

}  // namespace graspmap::io
