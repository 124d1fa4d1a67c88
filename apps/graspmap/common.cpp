// Shared helpers of both executables (common.hpp).
#include <functional>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "common.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/version.hpp"

namespace graspmap::app {

GlobalOptions& globals() {
  static GlobalOptions g;
  return g;
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string part;
  while (std::getline(ss, part, ',')) out.push_back(part);
  return out;
}

json::Value toJson(const Eigen::Vector3d& v) { return json::Array{v.x(), v.y(), v.z()}; }

void warn(const std::string& message) {
  if (globals().quiet) return;
  std::fflush(stdout);
  std::fprintf(stderr, "warning: %s\n", message.c_str());
}

void printJson(const json::Value& v) { std::cout << v.dump(2) << '\n'; }

int runCommandLine(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners, int argc, char** argv) {
  app.require_subcommand(1);
  app.set_version_flag("--version", GRASPMAP_VERSION_STRING);
  app.add_flag("-q,--quiet", globals().quiet, "No progress and no warnings on stderr");
  // Global flags (--quiet) are accepted after the subcommand too.
  std::function<void(CLI::App*)> fall = [&](CLI::App* a) {
    for (CLI::App* sub : a->get_subcommands([](CLI::App*) { return true; })) {
      sub->fallthrough();
      fall(sub);
    }
  };
  fall(&app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitError;
  }
  try {
    for (auto& [cmd, run] : runners) {
      if (cmd->parsed()) return run();
    }
    std::fprintf(stderr, "error: no command given (see graspmap --help)\n");
    return kExitError;
  } catch (const graspmap::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitError;
  } catch (const graspmap::NotImplementedError& e) {
    std::fprintf(stderr, "error: not implemented: %s\n", e.what());
    return kExitError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: internal: %s\n", e.what());
    return kExitError;
  }
}

}  // namespace graspmap::app
