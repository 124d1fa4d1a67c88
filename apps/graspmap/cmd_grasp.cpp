// graspmap grasp quality | grasp icr
#include <chrono>
#include <cstdio>

#include "common.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/grasp/quality.hpp"
#include "graspmap/io/contacts_csv.hpp"
#include "graspmap/io/object_io.hpp"

namespace graspmap::app {

namespace {

struct QualityArgs {
  std::string contacts;
  std::string object;
  std::string center;
  double torque_scale = 0.0;
  double mu = 0.5;
  int edges = 8;
  std::string method = "fast";
  std::string metric = "l1";
  double scale = 1.0;
  bool json = false;
};

int runQuality(const QualityArgs& a) {
  const grasp::ContactModel model{a.mu, a.edges};
  model.validate();
  const grasp::QualityMethod method = grasp::parseQualityMethod(a.method);
  if (a.metric != "l1" && a.metric != "linf") throw InputError("--metric = '" + a.metric + "': must be l1 or linf");
  Eigen::Vector3d center;
  double L = 0.0;
  if (!a.object.empty()) {
    if (!a.center.empty() || a.torque_scale != 0.0) {
      throw InputError("give either --object or --center with --torque-scale, not both");
    }
    object::ObjectOptions opt;
    opt.scale = a.scale;
    const object::ObjectModel m = io::loadObject(a.object, opt);
    for (const auto& w : m.warnings) warn(w);
    center = m.center_of_mass;
    L = m.torque_scale;
  } else {
    if (a.center.empty() || a.torque_scale == 0.0) {
      throw InputError("the centre and torque scale are needed: give --object OBJ, or --center x,y,z and --torque-scale R");
    }
    center = parseVec3(a.center, "--center");
    if (!(a.torque_scale > 0.0) || !std::isfinite(a.torque_scale)) {
      throw InputError("--torque-scale = " + std::to_string(a.torque_scale) + ": must be a finite number > 0");
    }
    L = a.torque_scale;
  }
  const auto contacts = io::readContactsCsv(a.contacts);
  const grasp::WrenchSet W = grasp::primitiveWrenches(contacts, model, center, L);
  const auto t0 = std::chrono::steady_clock::now();
  const grasp::QualityResult l1 = grasp::epsilon(W, method);
  const auto t1 = std::chrono::steady_clock::now();
  json::Object o{{"contacts", contacts.size()},
                 {"force_closure", l1.forceClosure()},
                 {"status", grasp::toString(l1.status)},
                 {"epsilon_l1", l1.epsilon},
                 {"wrenches", static_cast<long long>(W.cols())},
                 {"mu", a.mu},
                 {"edges", a.edges},
                 {"torque_scale", L},
                 {"center", toJson(center)},
                 {"method", grasp::toString(method)},
                 {"facets", l1.facets},
                 {"fell_back_to_hull", l1.fell_back},
                 {"seconds", std::chrono::duration<double>(t1 - t0).count()}};
  if (a.metric == "linf") {
    const grasp::QualityResult linf = grasp::epsilonLinf(W, a.edges, method);
    o.emplace_back("epsilon_linf", linf.epsilon);
  }
  if (a.json) {
    printJson(o);
  } else {
    std::printf("contacts        %zu (%lld primitive wrenches, mu = %g, %d cone edges, L = %.6f m)\n", contacts.size(),
                static_cast<long long>(W.cols()), a.mu, a.edges, L);
    std::printf("force closure   %s (%s)\n", l1.forceClosure() ? "yes" : "no", grasp::toString(l1.status));
    std::printf("epsilon_L1      %.12g (%s method)\n", l1.epsilon, grasp::toString(method));
    if (a.metric == "linf") std::printf("epsilon_Linf    %.12g\n", grasp::epsilonLinf(W, a.edges, method).epsilon);
  }
  return kExitOk;
}

}  // namespace

void addGraspCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners) {
  CLI::App* gc = app.add_subcommand("grasp", "Grasp analysis: force closure, quality, contact regions");
  gc->require_subcommand(1);
  static QualityArgs q;
  CLI::App* qc = gc->add_subcommand("quality", "Force closure and Ferrari-Canny epsilon of a set of contacts");
  qc->add_option("--contacts", q.contacts, "CSV: header, then x,y,z,nx,ny,nz per contact (outward normals)")->required();
  qc->add_option("--object", q.object, "Object file: centre of mass and torque scale from its model");
  qc->add_option("--scale", q.scale, "Scale of the object file's coordinates");
  qc->add_option("--center", q.center, "Centre x,y,z (instead of --object)");
  qc->add_option("--torque-scale", q.torque_scale, "Torque scale L in metres (instead of --object)");
  qc->add_option("--mu", q.mu, "Coulomb friction coefficient");
  qc->add_option("--edges", q.edges, "Friction cone edges");
  qc->add_option("--method", q.method, "fast (expanding polytope) or hull (qhull reference)");
  qc->add_option("--metric", q.metric, "l1 (default) or linf (also report epsilon_Linf)");
  qc->add_flag("--json", q.json, "Machine-readable output");
  runners.emplace_back(qc, [] { return runQuality(q); });
}

}  // namespace graspmap::app
