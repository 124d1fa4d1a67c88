#pragma once
// Shared helpers of the graspmap subcommands: option parsing of vectors, output and exit codes.

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "graspmap/core/json.hpp"
#include "graspmap/core/number_list.hpp"  // parseVec3, parsePose, ... for the options

namespace graspmap::app {

/// Exit codes: 0 success, 1 "different" (diff), 2 error (bad input, failed work).
inline constexpr int kExitOk = 0;
inline constexpr int kExitError = 2;

struct GlobalOptions {
  bool quiet = false;
};
GlobalOptions& globals();

json::Value toJson(const Eigen::Vector3d& v);

/// "a,b,c" -> {"a", "b", "c"}.
std::vector<std::string> splitList(const std::string& text);

/// Warnings go to stderr as "warning: ..." unless --quiet.
void warn(const std::string& message);

void printJson(const json::Value& v);

/// Registers one subcommand; `run` returns the exit code.
using Runner = std::function<int()>;
void addObjectCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners);
void addHandCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners);
void addMapCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners);      ///< generate, batch, merge
void addMapInfoCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners);  ///< info, export, diff (light)
void addRuntimeCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners);
void addGraspCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners);
void addPoseCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners);

/// Global flags, parsing, dispatch and the error contract (one line on stderr, exit 2) of both
/// executables.
int runCommandLine(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners, int argc, char** argv);

}  // namespace graspmap::app
