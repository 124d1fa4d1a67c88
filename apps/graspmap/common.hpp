#pragma once
// Shared helpers of the graspmap subcommands: option parsing of vectors, output and exit codes.

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "graspmap/core/json.hpp"
#include "graspmap/core/number_list.hpp"  // parseVec3, parsePose, ... for the options
#include "graspmap/map/map_file.hpp"
#include "graspmap/map/mapped_map.hpp"
#include "graspmap/map/physics_results.hpp"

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

// ---- Option registration shared by the subcommands -------------------------------------------------

/// --json: the command's output as one JSON document on stdout.
CLI::Option* addJsonFlag(CLI::App* command, bool& flag, const std::string& description = "Machine-readable output");

/// -o,--output: the command's output file or directory.
template <class T>
CLI::Option* addOutput(CLI::App* command, T& path, const std::string& description) {
  return command->add_option("-o,--output", path, description);
}

/// --hand FILE and --hand-extra FILE: a hand description, YAML or URDF; a URDF's extra YAML
/// defaults to FILE's stem + .hand.yaml beside it (io::readHandFiles, docs/hand-format.md).
CLI::Option* addHandOption(CLI::App* command, std::string& hand, std::string& extra, const std::string& description);
/// The --hand-extra value for io::readHandFiles: none when not given.
[[nodiscard]] std::optional<std::string> handExtra(const std::string& extra);

/// --scale: of the object file's coordinates (checked by the object loader: object.scale).
CLI::Option* addScale(CLI::App* command, double& scale,
                      const std::string& description = "Scale of the object file's coordinates");

/// CLI11 checks whose refusal is an InputError, like every other input error of the tools: one line
/// "error: NAME = VALUE: RULE" on stderr, exit 2 (runCommandLine). A value CLI11 cannot convert
/// passes the check and is refused by CLI11's own conversion.
/// An integer option in [lo, hi] ("--participants = 0: must be in [1, 1000]").
CLI::Validator inRange(const std::string& name, long long lo, long long hi);
/// One of the given words ("--nearest = 'x': must be edt or brute").
CLI::Validator oneOf(const std::string& name, const std::vector<std::string>& choices);

/// Warnings go to stderr as "warning: ..." unless --quiet.
void warn(const std::string& message);

void printJson(const json::Value& v);

/// The map file `path`, loaded and kept until the process ends (never destroyed: a light command
/// prints and exits, and freeing a large map's small blocks one by one is a sizeable part of its
/// time: docs/PERFORMANCE.md, "Light commands"). The maps stay reachable, so that a leak checker
/// does not report them.
const map::GraspMap& loadMapUntilExit(const std::string& path);
/// The map file `path` mapped and checked whole (map::MappedMap: the same checks and messages as
/// loadMap), its pose records read when asked; kept until the process ends, as above.
const map::MappedMap& mappedMapUntilExit(const std::string& path);

/// Reads the physics results file `path` (graspmap physics -o) and checks that it belongs to the map
/// file `map_path` (already loaded as `map`): InputError naming both otherwise.
[[nodiscard]] map::PhysicsResults loadPhysicsForMap(const std::string& path, const std::string& map_path,
                                                    const map::GraspMap& map);
/// The same for a map known by its pose count (a map::MappedMap, whose records are not decoded).
[[nodiscard]] map::PhysicsResults loadPhysicsForMap(const std::string& path, const std::string& map_path,
                                                    std::size_t map_poses);
/// The index of friction `mu` in the results (the first one when not given); InputError naming the
/// file's values when it holds no such result set.
[[nodiscard]] std::size_t physicsMuIndex(const map::PhysicsResults& r, const std::optional<double>& mu,
                                         const std::string& path);

/// A top-level command: its name, its one-line description (the help's) and whether the light
/// executable runs it itself (main_light.cpp) or hands it to graspmap-full.
struct CommandInfo {
  const char* name;
  const char* description;
  bool light;
};
/// Every top-level command, in the order of the help (commands.cpp).
const std::vector<CommandInfo>& commands();
/// The command of that name; nullptr when there is none.
const CommandInfo* findCommand(const std::string& name);
/// Adds the top-level command `name` of the table with its description (logic_error if not in it).
CLI::App* addCommand(CLI::App& app, const std::string& name);
/// The name of `names` that `word` most likely misspells (at most 2 edits, 1 for words of up to 4
/// letters; a neighbour swap is one edit), or the only name it begins; "" when none is close.
[[nodiscard]] std::string closestName(const std::string& word, const std::vector<std::string>& names);

/// Registers one subcommand; `run` returns the exit code.
using Runner = std::function<int()>;
void addObjectCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners);
void addHandCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners);
void addMapCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners);      ///< generate, batch, merge
void addMapInfoCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners);  ///< info, export, diff (light)
void addRuntimeCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners);
void addGraspCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners);
void addPoseCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners);
void addLookupCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners);  ///< lookup (light)
void addArmCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners);  ///< arm info, arm query
void addViewCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners);  ///< view (graspmap-full)
void addPhysicsCommands(CLI::App& app,
                        std::vector<std::pair<CLI::App*, Runner>>& runners);  ///< physics (graspmap-full, MuJoCo)

/// Global flags, parsing, dispatch and the error contract of both executables: every error, CLI11's
/// usage errors and a mistyped command ("did you mean") included, is one line "error: ..." on
/// stderr and exit 2; --help and --version print on stdout and exit 0.
int runCommandLine(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners, int argc, char** argv);

/// The tools' CLI11 application, titled with the version.
CLI::App makeApp();

/// The top-level help, --version and the usage errors of a command line that names no command (or
/// a mistyped one), from the command table alone: what the light executable answers without
/// running graspmap-full.
int runTopLevel(int argc, char** argv);

}  // namespace graspmap::app
